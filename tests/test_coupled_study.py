"""Maps and time series of the coupled model (shiproll.studies.coupled): exact Floquet bands of the
roll-mathieu kind, fast against scipy, mirror symmetry, the empty tank, and the model files."""

import json
import math
import re
from dataclasses import replace

import numpy as np
import pytest
import xarray as xr
from numba import njit

from shiproll.descriptions.coupled import load_model_file, parse_axis
from shiproll.errors import ShiprollInputError
from shiproll.studies import coupled as study
from shiproll.models.mathieu import ship_form_coefficients
from shiproll.solvers.floquet import numerical_jacobian
from shiproll.solvers.hill import largest_multiplier
from shiproll.studies.mathieu import ship_form_margin

MATHIEU = """
[model]
kind = "roll-mathieu"
[ship]
natural_frequency = 0.86
damping_ratio = 0.03
gm = 0.37
gm_variation_per_amplitude = 0.3
[waves]
froude_number = 0.0
[simulation]
periods = 200
initial_heel_deg = 1.0
"""


def model_file(tmp_path, text, name="model.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.fixture(scope="module")
def trawler(tmp_path_factory):
    """The default model with the flat damping ratio 0.05 given explicitly: these tests are about the
    integrators and maps, whose reference points were chosen with it (the hull's Ikeda damping, the
    default, is tested in test_ikeda_speed.py)."""
    from importlib.resources import files

    data = files("shiproll") / "data"
    folder = tmp_path_factory.mktemp("flat_damping")
    (folder / "trawler_hull.toml").write_text((data / "trawler_hull.toml").read_text())
    text = (data / "trawler_model.toml").read_text().replace('\nroll_damping = "ikeda"\n', "\nroll_damping_ratio = 0.05\n")
    (folder / "trawler_model.toml").write_text(text)
    model = load_model_file(folder / "trawler_model.toml")
    return model, study.resolve_model(model)


def test_roll_mathieu_map_matches_the_exact_floquet_bands(tmp_path):
    """The time-domain map of the 1-DOF kind against the damped Mathieu equation's exact stability
    (Hill's monodromy, Conceição & Neves eq. 7 and Appendix 1): same state wherever the exact margin
    is not within a grid cell of the boundary."""
    mf = load_model_file(model_file(tmp_path, MATHIEU))
    model = study.resolve_model(mf)
    ratios, amplitudes = np.linspace(1.6, 2.4, 33), np.linspace(0.05, 1.0, 12)
    ds = study.stability_map(model, ratios, amplitudes, 0.0, math.pi, run=mf.run)
    h = 0.3 * amplitudes / 0.37
    margin = ship_form_margin(ratios[None, :], h[:, None], 0.03)
    exact = (margin > 0).astype(int)
    timed = (ds["state"].values >= 1).astype(int)
    assert exact.sum() > 20  # the first tongue is on the map
    # a point whose exact state differs from a neighbour's is within one cell of the boundary
    near = np.zeros_like(exact, dtype=bool)
    for axis in (0, 1):
        for shift in (1, -1):
            near |= np.roll(exact, shift, axis=axis) != exact
    assert np.all((timed == exact) | near)
    assert np.mean(timed == exact) > 0.97
    floquet = study.stability_map(model, ratios, amplitudes, 0.0, math.pi, run=mf.run, method="floquet")
    assert np.all((floquet["state"].values == exact) | near)
    assert np.all(floquet["state"].values[margin > 0.05] == 1) and np.all(floquet["state"].values[margin < -0.05] == 0)


def test_floquet_growth_rate_is_the_exact_damped_mathieu_exponent(tmp_path):
    """growth_rate = w_e ln|mu| / 2 pi: on calm water the roll's decay rate -zeta w4, and on the wave
    the exponent of the damped Mathieu equation's exact largest multiplier (Hill's monodromy,
    Conceição & Neves Appendix 1); positive exactly where the map says unstable."""
    mf = load_model_file(model_file(tmp_path, MATHIEU))
    model = study.resolve_model(mf)
    ratios, amplitudes = np.linspace(1.6, 2.4, 9), np.array([0.0, 0.4, 0.8])
    ds = study.floquet_map(model, ratios, amplitudes, 0.0, math.pi, monodromy_steps=400)
    w4, zeta = 0.86, 0.03
    np.testing.assert_allclose(ds["growth_rate"].values[0], -zeta * w4, rtol=1e-7)
    c, p, r = ship_form_coefficients(ratios[None, :], (0.3 * amplitudes / 0.37)[:, None], zeta)
    exact = ratios * w4 * np.log(largest_multiplier(c, p, r)) / (2 * math.pi)
    np.testing.assert_allclose(ds["growth_rate"].values, exact, rtol=0, atol=1e-7)
    assert ds.attrs["mean_growth_rate"] == pytest.approx(exact.mean(), abs=1e-7)
    assert ds.attrs["largest_growth_rate"] == pytest.approx(exact.max(), abs=1e-7) and exact.max() > 0
    state, growth = ds["state"].values, ds["growth_rate"].values
    assert (state == study.UNSTABLE).sum() >= 3 and (growth[state == study.UNSTABLE] > 0).all()
    assert (growth[state == study.STABLE] < 0).all()


def test_a_failed_floquet_cell_is_recorded_and_left_out_of_the_mean_growth_rate(tmp_path, monkeypatch):
    """A cell whose monodromy integration blows up (made to, here) is state 3 with no growth rate, and
    the map's mean growth rate is the mean over the other cells."""
    model = study.resolve_model(load_model_file(model_file(tmp_path, MATHIEU)))
    ratios, amplitudes = np.array([2.0, 2.2]), np.array([0.4])
    plain = study.floquet_map(model, ratios, amplitudes, 0.0, math.pi)
    real = study.batch.integrate_batch

    def blowing_up(rhs, y0, p, omega, **kwargs):
        result = real(rhs, y0, p, omega, **kwargs)
        if y0.shape[0] == study.kernel.N_VARIATIONAL:  # the monodromy period: the first cell's columns blow up
            result.final[study.kernel.N_STATE:, 0] = np.nan
        return result

    monkeypatch.setattr(study.batch, "integrate_batch", blowing_up)
    ds = study.floquet_map(model, ratios, amplitudes, 0.0, math.pi)
    assert ds["state"].values.tolist() == [[study.FAILED, plain["state"].values[0, 1]]]
    assert np.isnan(ds["growth_rate"].values[0, 0]) and ds.attrs["failed_fraction"] == 0.5
    assert ds.attrs["mean_growth_rate"] == ds.attrs["largest_growth_rate"] == plain["growth_rate"].values[0, 1]


def test_calm_water_growth_rate_of_ship_and_tank_is_their_slowest_mode(trawler):
    """On calm water the roll-tank variational equation has constant coefficients: its Floquet
    exponent is the largest real part of the eigenvalues of the right-hand side's Jacobian at rest
    (central differences of the compiled right-hand side taken one point at a time, with the same
    tabulated restoring as the monodromy: the direct restoring's upright slope differs from the
    table's by 2e-4 of itself, docs/theory.md section 10.3), with and without the tank. The Jacobian's
    roll-tank rows do not see heave and pitch at rest (port-starboard symmetry)."""
    _, with_tank = trawler
    bare = replace(with_tank, tank=None, kind="heave-roll-pitch")
    ratios = np.array([1.8, 2.3])
    rates = {}
    for model in (with_tank, bare):
        column = study.parameter_columns(model, ratios, np.zeros(2), 0.3, math.pi)[:, :1]
        compiled = study.right_hand_sides(model)[0]

        def rhs(t, y):
            dydt = np.empty((8, 1))
            compiled(np.array([t]), np.ascontiguousarray(np.reshape(y, (8, 1))), dydt, column)
            return dydt[:, 0]

        jac = numerical_jacobian(rhs, 0.0, np.zeros(8))
        roll_tank, heave_pitch = [1, 3, 5, 7], [0, 2, 4, 6]
        assert np.abs(jac[np.ix_(roll_tank, heave_pitch)]).max() < 1e-6 * np.abs(jac[np.ix_(roll_tank, roll_tank)]).max()
        modes = roll_tank if model.tank is not None else [1, 5]
        expected = np.linalg.eigvals(jac[np.ix_(modes, modes)]).real.max()
        ds = study.floquet_map(model, ratios, np.array([0.0]), 0.3, math.pi, monodromy_steps=400)
        np.testing.assert_allclose(ds["growth_rate"].values[0], expected, rtol=1e-5)
        rates[model.tank is not None] = expected
    assert rates[True] < rates[False] < 0  # the tuned tank damps the roll faster than the ship alone


def test_fast_and_scipy_paths_classify_alike_and_agree_in_amplitude(trawler):
    """An unstable point (a parametric roll of about 6 deg after 40 periods) and a stable one, the
    compiled path with its early termination against the scipy reference run to the end (Fn 0.3, the
    forward-speed radiation: the tongue at 2.2-2.55 w4). On the paper's polynomial: the integrators are
    compared here, at the polynomial's cost (the scipy path's exact restoring clips every section at
    every call, minutes for these two points; the tabulated restoring against the clipping is
    tests/test_restoring_tabulated.py, its right-hand side against the reference one
    tests/test_froude_krylov_decay.py)."""
    mf, model = trawler
    bare = replace(model, tank=None, kind="heave-roll-pitch", restoring_mode="neves-rodriguez")
    run = replace(mf.run, periods=40, record_periods=8)
    ratios, amplitudes = np.array([2.55, 2.75]), np.array([1.0])
    fast = study.stability_map(bare, ratios, amplitudes, 0.3, math.pi, run=run)
    slow = study.stability_map(bare, ratios, amplitudes, 0.3, math.pi, run=run, integrator="scipy")
    np.testing.assert_array_equal(fast["state"].values, slow["state"].values)
    assert fast["state"].values.tolist() == [[study.UNSTABLE, study.STABLE]]
    for name in ("roll_amplitude", "heave_amplitude", "pitch_amplitude"):
        np.testing.assert_allclose(fast[name].values, slow[name].values, rtol=0.01, atol=1e-6)


def test_the_scipy_reference_gives_the_kernels_states_on_a_map_with_every_outcome(tmp_path):
    """The roll-mathieu kind with a softening restoring over the first tongue: stable points (dying out,
    stopped early by the kernel), unstable ones (a steady roll: softening detunes the growth) and
    capsized ones; the scipy path, which runs every point to the end, gives every state the same."""
    mf = load_model_file(model_file(tmp_path, MATHIEU.replace("gm_variation_per_amplitude = 0.3",
                                                              "gm_variation_per_amplitude = 0.3\nc3 = -1.5")))
    model = study.resolve_model(mf)
    ratios, amplitudes = np.array([1.7, 1.9, 2.0, 2.3]), np.array([0.1, 0.4, 1.0])
    fast = study.stability_map(model, ratios, amplitudes, 0.0, math.pi, run=mf.run)
    slow = study.stability_map(model, ratios, amplitudes, 0.0, math.pi, run=mf.run, integrator="scipy")
    assert {study.STABLE, study.UNSTABLE, study.CAPSIZED} <= set(fast["state"].values.ravel().tolist())
    np.testing.assert_array_equal(fast["state"].values, slow["state"].values)
    assert fast.attrs["integrated_fraction"] < slow.attrs["integrated_fraction"] <= 1.0
    capsized = fast["state"].values == study.CAPSIZED  # both stop in the step that holds the event
    np.testing.assert_array_equal(fast["periods_integrated"].values[capsized], slow["periods_integrated"].values[capsized])
    assert np.all(slow["periods_integrated"].values[~capsized] == 200)


def _same_map(a, b, where):
    """Every variable of two maps the same bit for bit at the cells ``where``."""
    for name in a.data_vars:
        np.testing.assert_array_equal(a[name].values[where], b[name].values[where], err_msg=name)


@pytest.mark.parametrize("case", ["roll-mathieu", "bare", "tank", "exact"])
def test_early_termination_changes_no_state(tmp_path, trawler, case):
    """A small time-domain map of each kind of model (the roll-mathieu kind; the default ship without
    and with its tank, the polynomial restoring; without tank, the exact restoring) with and without
    early termination: the same state everywhere; the points it did not stop the same bits in every
    variable; the ones it stopped (their roll died out: stable) with a roll and tank amplitude under
    1e-6 rad and the heave and pitch amplitudes of the full run within 1e-6 (m, rad)."""
    mf, model = trawler
    run = mf.run
    ratios, amplitudes = np.array([1.6, 2.0, 2.25, 2.8]), np.array([0.2, 0.6])
    if case == "roll-mathieu":
        mf = load_model_file(model_file(tmp_path, MATHIEU))
        model, run = study.resolve_model(mf), mf.run
    elif case == "bare":
        model = replace(model, tank=None, kind="heave-roll-pitch")
    elif case == "exact":
        model = replace(model, tank=None, kind="heave-roll-pitch", restoring_mode="exact")
        ratios, amplitudes, run = np.array([1.6, 2.25, 2.8]), np.array([0.6]), replace(run, periods=120, record_periods=30)
    early = study.stability_map(model, ratios, amplitudes, 0.3, math.pi, run=run)
    full = study.stability_map(model, ratios, amplitudes, 0.3, math.pi, run=run, early_termination=False)
    np.testing.assert_array_equal(early["state"].values, full["state"].values)
    periods = json.loads(early.attrs["solver_settings"])["periods"]
    stopped = early["periods_integrated"].values < full["periods_integrated"].values  # by early termination
    assert stopped.any() and np.all(early["state"].values[stopped] == study.STABLE)
    _same_map(early, full, ~stopped)  # a capsize (or a linear roll past every bound) stops either way
    for name in ("roll_amplitude", "tank_amplitude"):  # its last period's: under the floor it stopped at
        assert np.all(early[name].values[stopped] < study.ROLL_FLOOR), name
    for name in ("heave_amplitude", "pitch_amplitude"):  # settled: its period repeats to 1e-6 (m, rad)
        np.testing.assert_allclose(early[name].values[stopped], full[name].values[stopped], rtol=0, atol=1e-6,
                                   err_msg=name)
    assert early.attrs["integrated_fraction"] == pytest.approx(early["periods_integrated"].values.mean() / periods)


def test_a_died_out_roll_is_watched_over_two_and_a_half_roll_periods_anywhere_on_the_table(trawler):
    """The early stop's watch of DIED_OUT_PERIODS encounter periods is at least 2.5 roll periods up to
    the hydrodynamic table's highest w_e (w_e / w4 = 3.9 for the default ship), so that one roll cycle's
    zero crossings never pass for a roll that died out."""
    _, model = trawler
    highest = model.radiation.frequency[-1] / model.natural_frequency
    assert 3.8 < highest < 4.0
    stop = study.died_out(np.array([highest * model.natural_frequency]))
    assert stop.periods / highest >= 2.5 and stop.quiet_rows == (1, 3) and stop.periodic_rows == (0, 2, 4, 6)


def test_a_point_stops_only_once_heave_and_pitch_repeat_their_period(trawler):
    """From a roll already under the floor (1e-8 rad), the heave and pitch transient from rest decides when
    the point stops: later than the 10-period watch, once they repeat their encounter period to 1e-6 (m,
    rad), and then with the heave and pitch amplitudes of the run to the end."""
    mf, model = trawler
    bare = replace(model, tank=None, kind="heave-roll-pitch")
    run = replace(mf.run, initial_heel=1e-8)
    early = study.stability_map(bare, np.array([2.8]), np.array([0.6]), 0.3, math.pi, run=run)
    full = study.stability_map(bare, np.array([2.8]), np.array([0.6]), 0.3, math.pi, run=run, early_termination=False)
    assert study.DIED_OUT_PERIODS + 5 < early["periods_integrated"].item() < 100
    for name in ("heave_amplitude", "pitch_amplitude"):
        np.testing.assert_allclose(early[name].values, full[name].values, rtol=0, atol=1e-6, err_msg=name)


def test_early_termination_saves_most_of_a_map_where_the_roll_dies_out(trawler):
    """The default ship with its tank over w_e / w4 1.5 ... 3 and A_w up to 0.5 m: every point stable,
    and early termination integrates less than half of the point-periods."""
    mf, model = trawler
    ds = study.stability_map(model, np.linspace(1.5, 3.0, 7), np.array([0.1, 0.3, 0.5]), 0.3, math.pi, run=mf.run)
    assert np.all(ds["state"].values == study.STABLE)
    assert ds.attrs["integrated_fraction"] < 0.5


@pytest.mark.parametrize("restoring", ["polynomial", "exact"])
def test_a_balanced_start_holds_heave_and_pitch_at_rest_on_the_heeled_hull(trawler, restoring):
    """Heeled 20 deg in calm water, the balanced start's heave and pitch (solved on the reference path's
    restoring) leave no heave force or pitch moment in the compiled right-hand side (its accelerations
    times the mass matrix, the tank's inertia coupling included), where G at its calm height, level,
    leaves a heave force to balance; a rest start at an initial heave starts there."""
    from shiproll.descriptions.coupled import RunSettings

    _, model = trawler
    if restoring == "exact":
        model = replace(model, tank=None, kind="heave-roll-pitch", restoring_mode="exact")
    p = study.parameter_columns(model, np.array([2.0, 2.4]), np.zeros(2), 0.3, math.pi)
    rhs = study.right_hand_sides(model)[0]
    weight = model.roll.weight

    def forces(run):
        y0 = study.initial_states(model, p, run)
        dydt = np.empty_like(y0)
        rhs(np.zeros(2), y0, dydt, p)
        mass, _ = study.kernel.assembled_system(np.zeros(2), y0, p)  # the inertia: the same whatever the restoring
        return y0, np.einsum("nij,jn->in", mass, dydt[4:])

    heel = math.radians(20.0)
    y0, force = forces(RunSettings(initial_heel=heel, start="balanced"))
    assert np.all(np.abs(force[0]) < 1e-9 * weight) and np.all(np.abs(force[2]) < 1e-9 * weight * model.length)
    assert np.all(y0[1] == heel) and np.all(y0[3:] == 0.0) and np.all(y0[0] != 0.0)
    rest, pushed = forces(RunSettings(initial_heel=heel))
    assert np.all(rest[[0, 2]] == 0.0) and np.all(np.abs(pushed[0]) > 1e-3 * weight)
    heaved, _ = forces(RunSettings(initial_heel=heel, initial_heave=0.3))
    assert np.all(heaved[0] == 0.3) and np.all(heaved[2] == 0.0)


def test_the_exact_restorings_heeled_balance_is_the_hulls_own(trawler):
    """What --start balanced is for: at 20 deg of heel the exact restoring balances the ship in heave and
    pitch where the hull's own balance (hull gz, sinkage and trim free) puts it, G's heave being minus
    its sinkage (to 1 cm and 0.01 deg: the tabulated restoring's heave force is good to 0.5 % of W)."""
    from shiproll.studies.hull import gz_curve

    mf, model = trawler
    exact = replace(model, tank=None, kind="heave-roll-pitch", restoring_mode="exact")
    loading = mf.ship.ship.loading
    hull = gz_curve(loading.offsets, loading.kg, np.array([20.0]), displacement=loading.displacement, free_trim=True)
    p = study.parameter_columns(exact, np.array([2.41]), np.zeros(1), 0.3, math.pi)
    z, theta = study.heeled_balance(exact, p[:, 0], math.radians(20.0))
    assert z == pytest.approx(-hull["sinkage_of_g"].item(), abs=0.01)
    assert math.degrees(theta) == pytest.approx(hull["trim"].item(), abs=0.01)


def test_a_start_in_heave_needs_a_hull_and_a_map_needs_a_heel(tmp_path):
    from shiproll.descriptions.coupled import RunSettings

    mf = load_model_file(model_file(tmp_path, MATHIEU))
    model = study.resolve_model(mf)
    p = study.parameter_columns(model, np.array([2.0]), np.array([0.5]), 0.0, math.pi)
    for run, key in ((RunSettings(initial_heave=0.2), "initial_heave"), (RunSettings(start="balanced"), "start")):
        with pytest.raises(ShiprollInputError, match=rf"^{key}: the roll-mathieu model has no heave or pitch"):
            study.initial_states(model, p, run)
    with pytest.raises(ShiprollInputError, match="^initial_heel_deg: a map needs a nonzero roll disturbance"):
        study.stability_map(model, np.array([2.0]), np.array([0.5]), 0.0, math.pi, run=RunSettings(initial_heel=0.0))
    with pytest.raises(ShiprollInputError, match="^initial_heave: a balanced start sets the heave itself"):
        RunSettings(initial_heave=0.1, start="balanced")


def test_initial_heel_plus_and_minus_give_mirrored_roll(trawler):
    mf, model = trawler
    run = replace(mf.run, periods=40, record_periods=5)
    up = study.simulate(model, 2.05, 0.8, 0.3, math.pi, run=replace(run, initial_heel=math.radians(3.0)))
    down = study.simulate(model, 2.05, 0.8, 0.3, math.pi, run=replace(run, initial_heel=math.radians(-3.0)))
    np.testing.assert_allclose(down["roll"].values, -up["roll"].values, atol=1e-12)
    np.testing.assert_allclose(down["tank"].values, -up["tank"].values, atol=1e-12)
    np.testing.assert_allclose(down["heave"].values, up["heave"].values, atol=1e-12)
    np.testing.assert_allclose(down["pitch"].values, up["pitch"].values, atol=1e-12)


def test_an_empty_tank_gives_the_bare_ship(trawler):
    mf, model = trawler
    run = replace(mf.run, periods=40, record_periods=5)
    empty = replace(model, tank=replace(model.tank, tank=replace(model.tank.tank, fluid_density=1e-9)))
    bare = replace(model, tank=None, kind="heave-roll-pitch")
    a = study.simulate(empty, 2.05, 0.8, 0.3, math.pi, run=run)
    b = study.simulate(bare, 2.05, 0.8, 0.3, math.pi, run=run)
    for name in ("roll", "heave", "pitch"):
        np.testing.assert_allclose(a[name].values, b[name].values, atol=1e-8)


def test_no_wave_no_motion_and_roll_decays_in_calm_water(trawler):
    mf, model = trawler
    run = replace(mf.run, periods=60, record_periods=10)
    ds = study.stability_map(model, np.array([2.0]), np.array([0.0]), 0.3, math.pi, run=run)
    assert ds["state"].item() == study.STABLE
    assert ds["heave_amplitude"].item() < 1e-9 and ds["pitch_amplitude"].item() < 1e-9
    assert ds["previous_roll_amplitude"].item() > ds["roll_amplitude"].item() > 0


@pytest.mark.parametrize("text, key", [
    ("[model]\nkind = 'heave-roll'\n", "kind"),
    ("[model]\nkind = 'roll-mathieu'\n[ship]\nnatural_frequency = 0.8\ndamping_ratio = 0.05\ngm = 0.4\n", "gm_variation_per_amplitude"),
    (MATHIEU + "[map]\nfrequency_ratio = [2.0, 1.0, 5]\n", "frequency_ratio"),
    (MATHIEU + "[map]\nwave_amplitude = [0.0, 1.0, 0]\n", "wave_amplitude"),
    (MATHIEU + "[map]\nwave_amplitude = [-0.5, 1.0, 5]\n", "wave_amplitude"),
    (MATHIEU.replace("froude_number = 0.0", "amplitude = -1.0"), "amplitude"),
    (MATHIEU.replace("kind = \"roll-mathieu\"", "kind = \"roll-tank\""), "[tank]"),
    (MATHIEU + "[tank]\nduct_width = 1.0\n", "[tank]"),
])
def test_bad_model_files_name_the_key(tmp_path, text, key):
    with pytest.raises(ShiprollInputError, match=re.escape(key)) as err:
        load_model_file(model_file(tmp_path, text))
    assert "\n" not in str(err.value)


@pytest.mark.parametrize("spec", ["1:2", "2:1:5", "1:2:0", "a:b:c", "1:1:3", "1:2:2.5"])
def test_bad_axes(spec):
    with pytest.raises(ShiprollInputError, match="--frequency-ratio"):
        parse_axis(spec, "--frequency-ratio", "command line")


def test_a_tank_wider_than_the_ship_is_an_error(tmp_path):
    from importlib.resources import files

    text = (files("shiproll") / "data" / "trawler_model.toml").read_text().replace("duct_width = 3.6", "duct_width = 6.0")
    text = text.replace('hull = "trawler_hull.toml"', f'hull = "{files("shiproll") / "data" / "trawler_hull.toml"}"')
    with pytest.raises(ShiprollInputError, match="does not fit in the hull"):
        study.resolve_model(load_model_file(model_file(tmp_path, text)))


def test_chebyshev_interpolation_reproduces_polynomials_of_its_degree():
    """Through n Chebyshev points the interpolant of a polynomial of degree n - 1 is that polynomial
    (Berrut & Trefethen 2004, section 3): the Chebyshev polynomials T_0 ... T_23 of the wave length
    mapped onto [-1, 1], between and beyond the nodes' span, to rounding; at a node, the node's
    value exactly."""
    lo, hi, n = 20.0, 120.0, 24
    nodes, _ = study.chebyshev_points(lo, hi, n)

    def chebyshev(x):  # T_k(u), u the length mapped onto [-1, 1]: (len(x), n)
        u = (2.0 * np.asarray(x) - (lo + hi)) / (hi - lo)
        return np.cos(np.arange(n)[None, :] * np.arccos(u)[:, None])

    at = np.linspace(lo, hi, 97)
    np.testing.assert_allclose(study.chebyshev_interpolation(lo, hi, chebyshev(nodes), at), chebyshev(at), rtol=0,
                               atol=1e-13)
    assert np.array_equal(study.chebyshev_interpolation(lo, hi, chebyshev(nodes), nodes[[0, 7, 23]]),
                          chebyshev(nodes)[[0, 7, 23]])


def test_restoring_table_repeats_bit_for_bit(trawler):
    """Interpolated over the wave length (more lengths than TABLE_NODES), the restoring is the same to
    the last bit call after call (scipy's BarycentricInterpolator, which multiplies out its weights
    in a random order, changed them from call to call and process to process, and with them a
    sweep's maps)."""
    _, model = trawler
    we = np.linspace(1.5, 3.0, study.TABLE_NODES + 1) * model.natural_frequency
    _, lengths = study.wave_for_encounter(we, 0.3, math.pi, model.length)
    first = study.restoring_table(model, lengths)
    assert np.array_equal(first, study.restoring_table(model, lengths[::-1])[:, ::-1])
    assert first.tobytes() == study.restoring_table(model, lengths).tobytes()


def test_restoring_table_over_wave_length_interpolates_the_direct_fits(trawler):
    """The map's restoring (fits at Chebyshev nodes in the wave length, interpolated) against direct
    fits at the map's own wave lengths: forces over the fit box within the stated bounds."""
    from shiproll.models import coupled as k

    _, model = trawler
    we = np.linspace(1.3, 3.6, 30) * model.natural_frequency
    _, lengths = study.wave_for_encounter(we, 0.3, math.pi, model.length)
    table = study.restoring_table(model, lengths)
    picks = np.arange(1, lengths.size, 4)
    direct = study.restoring_table(model, lengths[picks], nodes=10_000)
    rng = np.random.default_rng(0)
    box = model.fit_box
    states = np.column_stack([rng.uniform(-1, 1, (300, 3)) * np.array(box[:3]), rng.uniform(0, 1, 300),
                              rng.uniform(0, 2 * math.pi, 300)])
    worst = np.zeros(3)
    for j, pick in enumerate(picks):
        a = np.array([k.restoring_reference(*s, direct[:, j].reshape(3, -1)) for s in states])
        b = np.array([k.restoring_reference(*s, table[:, pick].reshape(3, -1)) for s in states])
        worst = np.maximum(worst, np.abs(a - b).max(axis=0) / np.abs(a).max(axis=0))
    assert np.all(worst < [0.001, 0.025, 0.002])
    assert np.any(worst > 0)  # interpolated, not fitted: the bound is not vacuous


def _near_boundary(state):
    near = np.zeros_like(state, dtype=bool)
    for axis in (0, 1):
        for shift in (1, -1):
            near |= np.roll(state, shift, axis=axis) != state
    return near


@pytest.mark.parametrize("with_tank", [False, True])
def test_floquet_and_time_domain_maps_agree_on_the_onset_within_one_cell(trawler, with_tank):
    _, model = trawler
    if not with_tank:
        model = replace(model, tank=None, kind="heave-roll-pitch")
    # the tongue at Fn 0.3 with the forward-speed radiation (2.2-2.55 w4; 1.95-2.3 at zero-speed radiation)
    ratios, amplitudes = np.linspace(2.1, 2.6, 11), np.linspace(0.3, 1.0, 8)
    timed = study.stability_map(model, ratios, amplitudes, 0.3, math.pi)
    onset = study.stability_map(model, ratios, amplitudes, 0.3, math.pi, method="floquet")
    a, b = (timed["state"].values >= 1).astype(int), onset["state"].values.astype(int)
    assert np.all((a == b) | _near_boundary(a))
    if not with_tank:
        assert a.sum() >= 5  # the bare ship's tongue is on this grid


def test_wave_for_encounter_inverts_the_encounter_relation():
    from shiproll.descriptions.waves import encounter_frequency

    for heading in (math.pi, 0.0):
        fn = 0.3 if heading == math.pi else 0.1
        we = np.linspace(0.3, 3.0 if heading == math.pi else 1.7, 9)
        omega, length = study.wave_for_encounter(we, fn, heading, 21.0)
        speed = fn * math.sqrt(9.80665 * 21.0)
        np.testing.assert_allclose(np.abs(encounter_frequency(omega, speed, heading)), we, rtol=1e-12)
        np.testing.assert_allclose(length, 2 * math.pi * 9.80665 / omega**2, rtol=1e-12)
    with pytest.raises(ShiprollInputError, match="following seas"):
        study.wave_for_encounter(np.array([5.0]), 0.3, 0.0, 21.0)


def test_diffraction_enters_as_the_tables_complex_force(trawler):
    from shiproll.models import coupled as k

    _, model = trawler
    model = replace(model, radiation_mode="zero-speed")  # the table's force as it is (at speed: tests/test_forward_speed.py)
    p = study.parameter_columns(model, np.array([2.2]), np.array([0.7]), 0.3, math.pi)
    omega, _ = study.wave_for_encounter(p[k.P_OMEGA], 0.3, math.pi, model.length)
    force = model.radiation.diffraction_at(omega[0], math.pi)
    for chi in np.linspace(0, 2 * math.pi, 7):
        expected = (0.7 * force * np.exp(1j * chi)).real  # f = Re(A F e^{i chi})
        heave = 0.7 * (p[k.P_D3C, 0] * math.cos(chi) + p[k.P_D3S, 0] * math.sin(chi))
        pitch = 0.7 * (p[k.P_D5C, 0] * math.cos(chi) + p[k.P_D5S, 0] * math.sin(chi))
        assert heave == pytest.approx(expected[0], rel=1e-12, abs=1e-9)
        assert pitch == pytest.approx(expected[2], rel=1e-12, abs=1e-9)


@pytest.mark.parametrize("heading, sign", [(math.pi, 1.0), (0.0, -1.0)])
def test_a_long_wave_is_contoured_in_the_direction_it_travels(trawler, heading, sign):
    """In a wave eight ship lengths long the ship follows the surface: heave ~ eta at G = A cos chi and
    pitch (bow down) ~ minus the slope, -A k sin chi. Head seas (crests from bow to stern, chi = -w_e t)
    give pitch ~ +A k sin(w_e t), following seas the opposite sign."""
    _, model = trawler
    bare = replace(model, tank=None, kind="heave-roll-pitch")
    omega = math.sqrt(9.80665 * 2 * math.pi / (8 * 21.0))
    ratio = omega / model.natural_frequency  # Fn = 0: w_e = w
    from shiproll.descriptions.coupled import RunSettings

    ds = study.simulate(bare, ratio, 0.3, 0.0, heading, run=RunSettings(periods=30, record_periods=5))
    t = ds["time"].values
    late = t > t[-1] / 2
    we = ds.attrs["encounter_frequency"]
    k_wave = 2 * math.pi / (8 * 21.0)
    heave_cos = 2 * np.mean(ds["heave"].values[late] * np.cos(we * t[late]))
    pitch_sin = 2 * np.mean(ds["pitch"].values[late] * np.sin(we * t[late]))
    assert heave_cos == pytest.approx(0.3, rel=0.1)
    # the size within 30 % (the pitch resonance and the hydrostatic Froude-Krylov raise it); the sign exactly
    assert sign * pitch_sin == pytest.approx(0.3 * k_wave, rel=0.3)


def test_roll_of_the_hull_model_decays_at_the_ships_natural_frequency(trawler):
    """Calm water, a small heel: the coupled model rolls at w4 = sqrt(Delta GM / (I + a44)) of its roll
    description (0.860 rad/s for the default ship)."""
    from shiproll.descriptions.coupled import RunSettings

    _, model = trawler
    bare = replace(model, tank=None, kind="heave-roll-pitch")
    ds = study.simulate(bare, 2.0, 0.0, 0.0, math.pi, run=RunSettings(periods=40, record_periods=5,
                                                                      initial_heel=math.radians(1.0)))
    t, roll = ds["time"].values, ds["roll"].values
    crossings = t[:-1][np.diff(np.sign(roll)) != 0]
    measured = math.pi / np.mean(np.diff(crossings))
    damped = model.natural_frequency * math.sqrt(1 - model.roll.damping_ratio**2)
    assert measured == pytest.approx(damped, rel=0.01)


def test_classification_by_the_roll_envelope_against_the_threshold():
    """Unstable: the roll of the last record window is over 1 deg and not half of the one before, or
    it grows by more than 10 % at any size above 1e-6 rad; stable: it halves (dying out), stays a small
    roll under 1 deg, or is gone; stopped early (settled) stable; capsized and failed as recorded (a
    capsize of a model without a capsize angle, a linear roll past every bound, is unstable); a
    completed point without a finite roll failed."""
    from shiproll.solvers import batch

    d = math.radians
    cases = [  # (last window, the one before, status, expected state)
        (d(0.5), d(1.0), batch.COMPLETED, study.STABLE),  # dying out under the threshold
        (d(1.5), d(1.6), batch.COMPLETED, study.UNSTABLE),  # settled over it (a beat's window-to-window dip)
        (d(1.5), d(3.5), batch.COMPLETED, study.STABLE),  # over it but less than half the window before: dying
        (0.02, 0.04, batch.COMPLETED, study.UNSTABLE),  # over it and exactly half the window before: not dying
        (d(30.0), d(34.0), batch.COMPLETED, study.UNSTABLE),  # a large steady roll in a beating window
        (d(0.4), d(0.3), batch.COMPLETED, study.UNSTABLE),  # small but growing by a third
        (d(0.46), d(0.4), batch.COMPLETED, study.UNSTABLE),  # small, growing by 15 %
        (1.1 * 0.01 * 0.5, 0.01 * 0.5, batch.COMPLETED, study.STABLE),  # small, growing by exactly 10 %: not growing
        (d(0.8), d(0.78), batch.COMPLETED, study.STABLE),  # a small roll that holds under the threshold
        (study.UNSTABLE_ROLL, study.UNSTABLE_ROLL, batch.COMPLETED, study.STABLE),  # at the threshold, not over it
        (1e-8, 1e-9, batch.COMPLETED, study.STABLE),  # growing, but below the floor: gone
        (d(5.0), d(5.0), batch.SETTLED, study.STABLE),  # stopped early: died out whatever its records
        (0.3, 0.3, batch.CAPSIZED, study.CAPSIZED),
        (0.0, 0.0, batch.FAILED, study.FAILED),
        (np.nan, np.nan, batch.COMPLETED, study.FAILED),
    ]
    last, before, status, expected = (np.array(c) for c in zip(*cases))
    n = last.size
    records = {name: np.zeros((8, n)) for name in ("maxima", "minima", "previous_maxima", "previous_minima", "mean", "final")}
    records["maxima"][1], records["minima"][1] = last, -last
    records["previous_maxima"][1], records["previous_minima"][1] = before, -before
    result = batch.BatchResult(status=status, event_time=np.zeros(n), sample_times=None, samples=None, **records)
    np.testing.assert_array_equal(study.classify(result), expected)
    no_capsize = np.where(status == batch.CAPSIZED, study.UNSTABLE, expected)
    np.testing.assert_array_equal(study.classify(result, capsizes=False), no_capsize)


@njit(cache=True)
def _beating_roll_rhs(t, y, dydt, p):
    """Rows (phi', phi): phi'' + 2 zeta w0 phi' + w0^2 phi = f (cos(w0 t) + cos(w1 t)), two close
    frequencies: a steady roll whose envelope beats at w1 - w0. p rows (zeta, w0, w1, f)."""
    for j in range(t.shape[0]):
        zeta, w0, w1, f = p[0, j], p[1, j], p[2, j], p[3, j]
        dydt[0, j] = -2.0 * zeta * w0 * y[0, j] - w0 * w0 * y[1, j] + f * (math.cos(w0 * t[j]) + math.cos(w1 * t[j]))
        dydt[1, j] = y[0, j]


def test_a_modulated_steady_roll_is_unstable():
    """A steady roll forced at w0 and 1.05 w0 (w_e = 2 w0: a beat of 40 encounter periods), its envelope
    between about 4 and 19 deg for ever: the last two windows of 20 periods see it fall by 10 %, which a
    window-to-window ratio rule on them (below 0.98: dying out) called stable; on the map's record
    windows (50 periods, the map's step and length) it is unstable, with the beat's largest swing as its
    amplitude."""
    from shiproll.solvers import batch
    from shiproll.solvers.settings import FIXED_STEP

    zeta, w0, f = 0.05, 0.43, 0.02 * 0.43**2
    p = np.array([[zeta], [w0], [1.05 * w0], [f]])
    steps, periods = FIXED_STEP.steps_per_period, FIXED_STEP.periods
    result = batch.integrate_batch(_beating_roll_rhs, np.zeros((2, 1)), p, np.array([2 * w0]), angle_index=1,
                                   capsize_angle=np.inf, steps_per_period=steps, periods=periods,
                                   record_periods=FIXED_STEP.record_periods, store_every=1)
    roll = result.samples[1:, 1, 0].reshape(periods, steps)
    short = np.array([np.ptp(roll[k:k + 20]) for k in range(0, periods, 20)])
    assert short[-1] < 0.98 * short[-2]  # the last two windows of 20 periods: "dying out" by their ratio
    steady = f / w0**2 * (1 / (2 * zeta) + 1 / abs(1 - 1.05**2 + 2j * zeta * 1.05))  # the two responses in phase
    assert result.status[0] == batch.COMPLETED
    assert study.classify(result).tolist() == [study.UNSTABLE]
    assert 0.5 * (result.maxima[1, 0] - result.minima[1, 0]) == pytest.approx(steady, rel=0.02)


def test_a_roll_that_dies_out_is_stable_and_one_that_capsizes_is_capsized(tmp_path):
    """The roll-mathieu kind with a softening restoring (GZ = GM (phi - phi^3), vanishing at 1 rad): far
    outside the first tongue the roll dies out (stable, stopped early), deep inside it grows to the
    angle of vanishing stability (capsized, stopped there)."""
    mf = load_model_file(model_file(tmp_path, MATHIEU.replace("gm_variation_per_amplitude = 0.3",
                                                              "gm_variation_per_amplitude = 0.3\nc3 = -1.0")))
    model = study.resolve_model(mf)
    ds = study.stability_map(model, np.array([1.5, 1.9]), np.array([0.05, 1.0]), 0.0, math.pi, run=mf.run)
    assert ds["state"].values.tolist() == [[study.STABLE, study.STABLE], [study.STABLE, study.CAPSIZED]]
    assert np.all(ds["periods_integrated"].values < 200)  # each stopped: died out or capsized
    assert math.isfinite(ds["event_time"].values[1, 1]) and np.isnan(ds["event_time"].values[0, 0])


def test_a_failed_cell_is_counted_apart_and_not_in_the_unstable_area(tmp_path, monkeypatch):
    """A cell inside the first tongue whose integration is made to fail (a NaN parameter) is state 3:
    the unstable area drops by its cell, the failed fraction counts it; a map of failed cells only has
    no unstable area."""
    mf = load_model_file(model_file(tmp_path, MATHIEU))
    model = study.resolve_model(mf)
    ratios, amplitudes = np.linspace(1.8, 2.2, 5), np.array([0.6, 0.8, 1.0])
    plain = study.stability_map(model, ratios, amplitudes, 0.0, math.pi, run=mf.run)
    assert plain["state"].values[1, 2] == study.UNSTABLE  # the cell that will fail
    real = study.parameter_columns

    def failing(model, ratio, amplitude, *args):
        p = real(model, ratio, amplitude, *args)
        p[study.kernel.P_M44, 1 * ratios.size + 2] = np.nan
        return p

    monkeypatch.setattr(study, "parameter_columns", failing)
    ds = study.stability_map(model, ratios, amplitudes, 0.0, math.pi, run=mf.run)
    state = ds["state"].values
    assert state[1, 2] == study.FAILED and (np.delete(state.ravel(), 7) == np.delete(plain["state"].values.ravel(), 7)).all()
    cell = 0.1 * 0.2
    assert ds.attrs["unstable_area"] == pytest.approx(np.isin(state, (study.UNSTABLE, study.CAPSIZED)).sum() * cell)
    assert ds.attrs["unstable_area"] == pytest.approx(plain.attrs["unstable_area"] - cell)
    assert ds.attrs["failed_fraction"] == pytest.approx(1 / 15)
    only_failed = study._summarise(xr.Dataset({"state": (("wave_amplitude", "frequency_ratio"), np.full((2, 2), 3, np.int8))},
                                              coords={"frequency_ratio": [1.8, 2.0], "wave_amplitude": [0.1, 0.3]}))
    assert math.isnan(only_failed.attrs["unstable_area"]) and only_failed.attrs["failed_fraction"] == 1.0


def _records(last, before):
    """Completed points whose roll spans [lo, hi] over the last record window (``last``: a (lo, hi)
    pair per point) and over the one before (``before``)."""
    from shiproll.solvers import batch

    last, before = np.array(last, float).T, np.array(before, float).T
    n = last.shape[1]
    records = {name: np.zeros((8, n)) for name in ("maxima", "minima", "previous_maxima", "previous_minima", "mean", "final")}
    records["minima"][1], records["maxima"][1] = last
    records["previous_minima"][1], records["previous_maxima"][1] = before
    return batch.BatchResult(status=np.full(n, batch.COMPLETED), event_time=np.full(n, np.nan), sample_times=None,
                             samples=None, **records)


def test_a_roll_about_a_steady_list_is_classified_by_its_amplitude_not_its_offset():
    """A ship with a steady list (wind, a tank's air pressure) rolls about the list: the roll amplitude
    is half the range of phi over a window, whatever its mean. Dying out about a 0.31 rad list
    (amplitude 0.01 after 0.03): stable; a list with no roll left: stable; holding 0.05 about
    0.3 rad, to port or to starboard: unstable."""
    last = [(0.30, 0.32), (0.2, 0.2), (0.25, 0.35), (-0.35, -0.25)]
    before = [(0.28, 0.34), (0.2, 0.2), (0.25, 0.35), (-0.35, -0.25)]
    np.testing.assert_array_equal(study.classify(_records(last, before)),
                                  [study.STABLE, study.STABLE, study.UNSTABLE, study.UNSTABLE])


def test_unstable_area_counted_by_hand_on_a_map_with_every_state():
    """Cells 0.2 (w_e / w4) by 0.2 m: 0.04 m each. Unstable 3 cells, capsized 2, failed 1 (no result:
    in neither, counted apart), stable 6: the unstable area is 5 x 0.04 = 0.20 m."""
    S, U, C, F = study.STABLE, study.UNSTABLE, study.CAPSIZED, study.FAILED
    state = np.array([[S, U, C, S], [S, U, U, F], [S, S, C, S]], dtype=np.int8)
    ds = study._summarise(xr.Dataset({"state": (("wave_amplitude", "frequency_ratio"), state)},
                                     coords={"frequency_ratio": [1.8, 2.0, 2.2, 2.4], "wave_amplitude": [0.1, 0.3, 0.5]}))
    assert ds.attrs["unstable_area"] == pytest.approx(5 * 0.2 * 0.2, rel=1e-12)
    assert (ds.attrs["unstable_fraction"], ds.attrs["capsized_fraction"], ds.attrs["failed_fraction"]) == \
        (pytest.approx(3 / 12), pytest.approx(2 / 12), pytest.approx(1 / 12))


def test_linear_start_of_the_upright_response_is_its_small_amplitude_periodic_state(trawler):
    """At a small wave amplitude the heave-pitch response is linear: the frequency-domain start of the
    Floquet maps is then the periodic state itself (the settling changes it by under 1 %; the change
    grows in proportion to the amplitude, the quadratic terms of the restoring)."""
    from shiproll.models import coupled as k
    from shiproll.solvers.batch import integrate_batch

    _, model = trawler
    bare = replace(model, tank=None, kind="heave-roll-pitch")
    p = study.parameter_columns(bare, np.array([1.7, 2.2, 2.8]), np.array([0.002]), 0.3, math.pi)
    start = study.linear_heave_pitch(p)
    settled = integrate_batch(k.coupled_rhs, start, p, p[k.P_OMEGA], angle_index=1, capsize_angle=np.inf,
                              steps_per_period=48, periods=30, record_periods=1)
    for row in (0, 2, 4, 6):
        scale = np.abs(start[row]).max()
        np.testing.assert_allclose(settled.final[row], start[row], atol=0.01 * scale)


def test_dynamic_gm_variation_tends_to_the_quasi_static_one_in_long_waves(trawler):
    """In a wave four ship lengths long the ship follows the surface almost quasi-statically: the GM
    variation along the coupled model's upright response (exact restoring) is the hull's quasi-static
    one balanced on the wave (studies.ship.gm_variation) within 1.5 mm; the polynomial's own error
    there is about 1 cm of GM (docs/theory.md section 11.6)."""
    from shiproll.descriptions.waves import RegularWave
    from shiproll.studies.ship import gm_variation

    mf, model = trawler
    bare = replace(model, tank=None, kind="heave-roll-pitch")
    omega = math.sqrt(9.80665 * 2 * math.pi / (4 * 21.0))
    ratio = omega / model.natural_frequency
    quasi = gm_variation(mf.ship.ship.loading, RegularWave(frequency=omega, amplitude=0.3))
    exact = study.dynamic_gm_variation(replace(bare, restoring_mode="exact"), [ratio], 0.3, 0.0, math.pi)
    polynomial = study.dynamic_gm_variation(bare, [ratio], 0.3, 0.0, math.pi)
    assert exact["delta_gm"][0] == pytest.approx(quasi.delta_gm, abs=1.5e-3)
    assert exact["gm_mean"][0] - model.roll.gm == pytest.approx(quasi.mean_shift, abs=1.5e-3)
    assert polynomial["delta_gm"][0] == pytest.approx(quasi.delta_gm, abs=0.012)


def test_the_maps_restoring_keeps_the_upright_roll_stiffness_of_the_hull(trawler):
    """The maps' fit box (studies.coupled.FIT_BOX) trades the largest motions against the upright
    roll stiffness, which sets where the tongues are: the calm K_phi of the maps' polynomial is -W GM
    of the hull within 0.5 % at every wave length met (the fit's states near equilibrium; without
    them it is 2-3 % off in this box)."""
    from shiproll.models import coupled as k

    _, model = trawler
    we = np.linspace(1.5, 3.0, 7) * model.natural_frequency
    _, lengths = study.wave_for_encounter(we, 0.3, math.pi, model.length)
    table = study.restoring_table(model, lengths)
    phi = [n for n, row in enumerate(k.TERMS.tolist()) if tuple(row[:5]) == (0, 1, 0, 0, 0)][0]
    stiffness = -table[k.N_TERMS + phi] / model.roll.roll_stiffness
    np.testing.assert_allclose(stiffness, 1.0, atol=0.005)


def test_radiation_enters_at_the_encounter_frequency_with_its_couplings(trawler):
    from shiproll.models import coupled as k

    _, model = trawler
    model = replace(model, radiation_mode="zero-speed")  # the table's as they are (at speed: tests/test_forward_speed.py)
    p = study.parameter_columns(model, np.array([1.7, 2.6]), np.array([0.5, 0.5]), 0.3, math.pi)
    for i in range(2):
        added, damping = model.radiation.at(p[k.P_OMEGA, i])
        assert p[k.P_M33, i] == pytest.approx(model.roll.displacement + added[0, 0], rel=1e-12)
        assert p[k.P_M55, i] == pytest.approx(model.pitch_inertia + added[2, 2], rel=1e-12)
        assert (p[k.P_M35, i], p[k.P_M53, i]) == (pytest.approx(added[0, 2]), pytest.approx(added[2, 0]))
        assert (p[k.P_B35, i], p[k.P_B53, i]) == (pytest.approx(damping[0, 2]), pytest.approx(damping[2, 0]))
        assert p[k.P_M44, i] == pytest.approx(model.roll.total_inertia)  # the roll's own, at w4
    assert abs(added[0, 2] - added[2, 0]) > 1e-3 * abs(added[0, 2])  # a swap would show


def test_validity_flags_mark_the_fit_box_and_the_tank_model(trawler):
    from shiproll.models.coupled_tank import P_TAU_MAX, tank_parameters

    _, model = trawler
    box = model.fit_box
    tau_max = tank_parameters(model.tank.tank, model.tank.lx, model.tank.lz)[P_TAU_MAX]
    inside = np.array([0.5 * box[0], 0.5 * box[1], 0.5 * box[2], 0.5 * tau_max, 0, 0, 0, 0])
    extremes = np.column_stack([inside] * 5)
    extremes[0, 1] = 1.01 * box[0]
    extremes[1, 2] = 1.01 * box[1]
    extremes[2, 3] = 1.01 * box[2]
    extremes[3, 4] = 1.01 * tau_max
    flags = study.validity_flags(replace(model, restoring_mode="neves-rodriguez"), extremes)
    assert flags["outside_fit_box"][0].tolist() == [False, True, True, True, False]
    assert flags["tank_beyond_model"][0].tolist() == [False, False, False, False, True]
    assert model.restoring_mode == "exact"  # the default: no fit box
    assert "outside_fit_box" not in study.validity_flags(model, extremes)


@pytest.mark.parametrize("with_tank", [False, True])
def test_floquet_settings_give_the_multipliers_of_a_long_fine_settling(trawler, with_tank):
    """The Floquet map's short settling (at most 8 periods at 12 steps, each point stopped where its orbit
    repeats to 1 % of the wave, monodromy at 16) against 12 whole periods at 48 steps: multipliers within 0.03,
    no state changed but where the multiplier is within that of 1; the early stop saves periods, and moves
    the multipliers by less than 0.01 against the whole 8 periods."""
    _, model = trawler
    if not with_tank:
        model = replace(model, tank=None, kind="heave-roll-pitch")
    ratios, amplitudes = np.linspace(1.8, 2.6, 9), np.array([0.3, 0.6, 0.9])
    quick = study.stability_map(model, ratios, amplitudes, 0.3, math.pi, method="floquet")
    fine = study.stability_map(model, ratios, amplitudes, 0.3, math.pi, method="floquet", settle_periods=12,
                               settle_steps=48, monodromy_steps=48, settle_tolerance=None)
    whole = study.stability_map(model, ratios, amplitudes, 0.3, math.pi, method="floquet", settle_tolerance=None)
    np.testing.assert_allclose(quick["largest_multiplier"].values, fine["largest_multiplier"].values, atol=0.03)
    np.testing.assert_allclose(quick["largest_multiplier"].values, whole["largest_multiplier"].values, atol=0.01)
    assert whole.attrs["settle_periods_run"] == 8.0
    assert quick.attrs["settle_periods_run"] < 0.9 * 8.0
    marginal = np.abs(fine["largest_multiplier"].values - 1.0) < 0.03
    np.testing.assert_array_equal(quick["state"].values[~marginal], fine["state"].values[~marginal])
    assert marginal.mean() < 0.15  # the check still covers most of the map


@pytest.mark.parametrize("with_tank", [False, True])
def test_floquet_multipliers_of_the_exact_restorings_upright_variational_form_are_the_generic_forms(
        trawler, with_tank, monkeypatch):
    """The exact restoring's variational form (the restoring once, at the state, with its roll stiffness from the
    upright table: kernel.tabulated_upright_variational) gives the multipliers of the generic one (the whole right-hand
    side per perturbation column, one-sided differences over 1e-7: kernel.variational_of) to 1e-8, on a map with
    unstable cells (they differ by 6e-9 without the tank and 2.5e-9 with it: the generic form's own O(step) terms)."""
    from shiproll.models import coupled as kernel

    _, model = trawler
    if not with_tank:
        model = replace(model, tank=None, kind="heave-roll-pitch")
    rhs, upright = study.right_hand_sides(model)

    @njit
    def generic(t, y, dydt, p):
        kernel.variational_of(rhs, t, y, dydt, p)

    ratios, amplitudes = np.linspace(1.9, 2.7, 5), np.array([0.4, 1.0])
    fast = study.floquet_map(model, ratios, amplitudes, 0.3, math.pi)["largest_multiplier"].values
    monkeypatch.setattr(study, "right_hand_sides", lambda m: (rhs, generic))
    reference = study.floquet_map(model, ratios, amplitudes, 0.3, math.pi)["largest_multiplier"].values
    assert np.any(reference > 1.0) and np.any(reference < 1.0)
    np.testing.assert_allclose(fast, reference, rtol=0, atol=1e-8)


def test_a_hull_loading_other_than_the_bundled_one_gets_its_own_bem_table(trawler, monkeypatch):
    """The bundled table belongs to the default ship's loading only; another KG (or hull) is computed
    with Capytaine at the bundled table's frequencies (here intercepted: the run itself takes a minute)."""
    from shiproll.models.hydrostatics import hydrostatics
    from shiproll.studies import hydrodynamics as hd

    mf, _ = trawler
    loading = mf.ship.ship.loading
    calls = []
    monkeypatch.setattr(hd, "capytaine_coefficients", lambda *args, **kwargs: calls.append(args) or "computed")
    statics = hydrostatics(loading.offsets, loading.kg, loading.draft, loading.displacement, loading.density)
    assert study._hull_table(loading, statics) is not None and not calls  # the bundled loading: no BEM run
    heavier = replace(loading, kg=loading.kg + 0.1)
    assert study._hull_table(heavier, hydrostatics(heavier.offsets, heavier.kg, heavier.draft, heavier.displacement,
                                                   heavier.density)) == "computed"
    assert calls[0][1] == pytest.approx(loading.kg + 0.1) and np.array_equal(calls[0][2], hd.TRAWLER_FREQUENCIES)


def test_the_upright_response_stops_at_the_first_period_where_heave_and_pitch_repeat(trawler):
    """The early stop of the upright heave-pitch response (``upright_response`` with a tolerance f) against its
    definition read off the whole run's states at every period's end: a point stops at the end of the first
    period n where, at n and at n - 1, heave repeats its value one period before to f A_w, pitch to f k A_w (the
    wave slope) and their rates to those times w_e; a point where that never holds runs to the end (A_w here above
    the centimetre the tolerance is floored at)."""
    from shiproll.solvers import batch

    _, model = trawler
    model = replace(model, tank=None, kind="heave-roll-pitch")
    k = study.kernel
    ratios, amplitudes = np.repeat(np.linspace(1.6, 3.0, 6), 2), np.tile([0.3, 0.9], 6)
    p = study.parameter_columns(model, ratios, amplitudes, 0.3, math.pi)
    periods, steps, fraction = 10, study.SETTLE_STEPS, study.SETTLE_TOLERANCE
    early = study.upright_response(model, p, periods, steps, tolerance=fraction)
    whole = study.upright_response(model, p, periods, steps, store_every=steps)
    at_ends = whole.samples[:, [0, 2, 4, 6]]  # (periods + 1, 4, n): t = 0, T, ..., 10 T
    heave = fraction * p[k.P_AMPLITUDE]
    pitch = heave * p[k.P_WAVENUMBER]
    tolerance = np.stack([heave, pitch, heave * p[k.P_OMEGA], pitch * p[k.P_OMEGA]])
    repeats = np.all(np.abs(np.diff(at_ends, axis=0)) <= tolerance, axis=1)  # (periods, n): at the end of 1 ... 10
    twice = repeats[1:] & repeats[:-1]  # at the end of 2 ... 10
    expected = np.where(twice.any(axis=0), np.argmax(twice, axis=0) + 2, 0)
    stopped = early.status == batch.SETTLED
    np.testing.assert_array_equal(np.where(stopped, early.steps // steps, 0), expected)
    assert stopped.sum() >= 6 and not stopped.all()  # both outcomes on the map
