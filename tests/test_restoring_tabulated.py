"""The exact restoring from its section table (``shiproll.models.restoring.TabulatedRestoring``,
docs/theory.md section 10.3), against the direct clipping evaluation of the wetted hull
(``HydrostaticRestoring.forces``, its own Python path) and against what the hull's GZ curve says.

Targets (issue 17): over the states maps visit and beyond (heel 0 to the hull's angle of vanishing
stability, heave +-1 m, pitch +-12 deg, A_w 0-1.5 m, lambda 0.5-4 L, any wave phase) the heave force
within 0.5 % of W, the pitch moment within 0.5 % of W L / 10, the roll moment within 1 % of itself or
0.1 % of W GM (1 rad), whichever is larger; the GM on the wave within 1 % or 2 mm; the calm-water GZ
with heave and pitch balanced (the balance of the tabulated restoring) equal to ``hull gz``'s to 1 mm
up to the angle of vanishing stability."""

import math
from importlib.resources import files

import numpy as np
import pytest

from shiproll.descriptions.coupled import load_model_file
from shiproll.descriptions.hull import HullOffsets
from shiproll.models.hydrostatics import trapezoid_weights
from shiproll.models.restoring import HydrostaticRestoring, TabulatedRestoring, floating_hull, froude_krylov_pitch_levers
from shiproll.studies import coupled as study
from shiproll.studies.hull import gz_curve


@pytest.fixture(scope="module")
def ship():
    model_file = load_model_file(files("shiproll") / "data" / "trawler_model.toml")
    model = study.resolve_model(model_file)
    return model_file, model, model.restoring.tabulated()


def random_states(rng, n, vanishing, max_amplitude, wave_length):
    """(n, 5) rows (z, phi, theta, A, chi) through the issue's box; A below the breaking limit H / lambda = 1/7."""
    return np.column_stack([rng.uniform(-1.0, 1.0, n), rng.uniform(0.0, vanishing, n),
                            rng.uniform(-1.0, 1.0, n) * math.radians(12.0),
                            rng.uniform(0.0, min(max_amplitude, wave_length / 14.0), n), rng.uniform(0.0, 2 * math.pi, n)])


def test_the_tabulated_restoring_is_the_direct_clipping_on_random_states(ship):
    """400 states at each of 6 wave lengths (0.5 to 4 L) and calm water, against the direct Python path: Z, M, K
    within the issue's bounds (the table's own error is about a third of them, docs/theory.md section 10.3)."""
    _, model, table = ship
    direct = model.restoring
    weight, length, gm = direct.hull.weight, model.length, model.roll.gm
    rng = np.random.default_rng(20261223)
    for ratio in (None, 0.5, 1.0, 1.6, 2.3, 3.1, 4.0):
        wave_length = None if ratio is None else ratio * length
        states = random_states(rng, 400, model.capsize_angle, 0.0 if ratio is None else 1.5, wave_length or 1.0)
        fast = table.forces_batch(states, wave_length)
        slow = np.array([direct.forces(z, phi, theta, chi, wave_length, a) for z, phi, theta, a, chi in states])
        error = np.abs(fast - slow)
        assert error[:, 0].max() < 5e-3 * weight, ratio
        assert error[:, 2].max() < 5e-3 * weight * length / 10, ratio
        allowed = np.maximum(0.01 * np.abs(slow[:, 1]), 1e-3 * weight * gm)
        assert np.all(error[:, 1] < allowed), (ratio, states[np.argmax(error[:, 1] / allowed)])


def test_the_gm_on_the_wave_is_the_direct_ones(ship):
    """The GM on the wave, -(dK/dphi at phi = 0) / W with the ship balanced in heave and pitch on the wave (by the
    direct path), on waves of 0.8 to 3.5 L with amplitudes 0.3 to 1.2 m at 8 phases each: within 1 % or 2 mm of the
    direct clipping's (the GM variation that parametric roll hangs on is 0.02-0.07 m on the default ship)."""
    from scipy.optimize import root

    _, model, table = ship
    direct = model.restoring
    weight, length = direct.hull.weight, model.length
    small = 1e-4  # [rad] K is odd in phi: K / phi is dK/dphi there to 1e-8 for the direct path
    step = table.heel_step  # the table's slope at upright: the central difference over its first heel interval
    checked = 0
    for ratio in (0.8, 1.2, 2.0, 3.5):
        wave_length = ratio * length
        for amplitude in (0.3, 0.6, 1.2):
            if 2 * amplitude > wave_length / 7:
                continue
            for chi in np.linspace(0.0, 2 * math.pi, 8, endpoint=False):
                def unbalanced(x):
                    z_force, _, m_moment = direct.forces(x[0], 0.0, x[1], chi, wave_length, amplitude)
                    return [z_force / weight, m_moment / (weight * length)]

                z, theta = root(unbalanced, [0.0, 0.0], options={"xtol": 1e-12}).x
                exact = -direct.forces(z, small, theta, chi, wave_length, amplitude)[1] / small / weight
                tabulated = -(table.forces(z, step, theta, chi, wave_length, amplitude)[1]
                              - table.forces(z, -step, theta, chi, wave_length, amplitude)[1]) / (2 * step) / weight
                assert abs(tabulated - exact) < max(0.01 * abs(exact), 2e-3), (ratio, amplitude, chi)
                checked += 1
    assert checked == 88


def test_the_calm_water_gz_is_the_hull_commands_to_a_millimetre(ship):
    """Heave and pitch balanced by the tabulated restoring (the balance ``--start balanced`` solves), -K / W is the
    GZ of ``shiproll hull gz`` (sinkage and trim free) within 1 mm from upright to the angle of vanishing stability
    (75 deg on the default ship), so the coupled model capsizes where the hull says it does."""
    model_file, model, _ = ship
    loading = model_file.ship.ship.loading
    heels = np.arange(0.0, 76.0, 5.0)
    hull = gz_curve(loading.offsets, loading.kg, heels, loading.draft, loading.displacement, loading.density,
                    free_trim=True)
    p = study.parameter_columns(model, np.array([2.0]), np.zeros(1), 0.0, math.pi)
    forces = study._kernel_restoring(model, p[:, 0])
    for heel, gz in zip(heels, hull["gz"].values):
        z, theta = study.heeled_balance(model, p[:, 0], math.radians(heel))
        roll_moment = forces(z, math.radians(heel), theta, 0.0, 0.0)[1]
        assert -roll_moment / model.roll.weight == pytest.approx(gz, abs=1e-3), heel


def node_values(table, node):
    """The six values (A, A y, A z, their level derivatives) of ``table`` at its heel ``node``: the first
    node of each heel interval (entries 0-5), and the second one's at the last node (entries 0-5 plus 6-11)."""
    if node < table.table.shape[0]:
        return table.table[node, :, :, :6], table.level_low[node], table.level_step[node]
    last = table.table[node - 1]
    return last[:, :, :6] + last[:, :, 6:], table.level_low[node - 1], table.level_step[node - 1]


def test_the_table_derivatives_are_the_waterline_chord_and_its_moments(ship):
    """The table's level derivatives against central differences of its own values (built by the clipping) on
    every station at both heel nodes of every interval: dA/dh is the waterline chord, d(A y)/dh and d(A z)/dh the
    chord times its midpoint (where the chord is smooth in h: away from a vertex of the section, which the
    difference would cross)."""
    _, _, table = ship
    fine = TabulatedRestoring(table.restoring, heel_step=table.heel_step, levels=4 * (table.table.shape[2] - 1) + 1)
    t = fine.table
    step = fine.level_step[:, :, None, None]
    for first in (0, 6):  # the interval's first heel node, then the difference to its second
        values = t[..., first:first + 3] + (t[..., :3] if first else 0.0)
        slopes = t[..., first + 3:first + 6] + (t[..., 3:6] if first else 0.0)
        # nodes 4 i of the fine table are the nodes i of the default table; 4 i +- 1 lie a quarter interval away
        difference = (values[:, :, 2:-1:4] - values[:, :, 0:-3:4]) / (2 * step)
        derivative = slopes[:, :, 1:-2:4]
        scale = np.abs(derivative).max(axis=(0, 2), keepdims=True) + 1e-12
        close = np.abs(difference - derivative) < 1e-3 * scale
        assert close.mean() > 0.97  # the rest: intervals that hold a vertex, where the chord has a kink
    np.testing.assert_array_equal(t[:, :, ::4], table.table)


def test_a_rectangular_section_tabulates_as_its_closed_form():
    """A box barge 4 m wide and 3 m deep, 20 m long: upright, A = B h, chord B, A z = B h^2 / 2; heeled 10 deg
    wall-sided (the waterline on both sides), the chord is B / cos(phi); a table that skips nothing reproduces
    them at any level between the nodes (cubic Hermite in h is exact for the quadratic A z)."""
    x = np.linspace(0.0, 20.0, 5)
    sections = tuple((np.array([0.0, 3.0]), np.array([2.0, 2.0])) for _ in x)
    box = HullOffsets(x, sections, name="box barge")
    restoring = HydrostaticRestoring(floating_hull(box, 1.0, draft=1.5))
    table = TabulatedRestoring(restoring, heel_step=math.radians(5.0), levels=41)
    for node, phi in ((0, 0.0), (2, math.radians(10.0)), (table.table.shape[0], math.pi)):
        values, low, step = node_values(table, node)
        levels = low[2] + step[2] * np.arange(41)
        if phi == 0.0:  # upright, from the keel (the levels of the first interval)
            wet = (levels > 0.0) & (levels < 3.0)
            np.testing.assert_allclose(values[2, wet, 0], 4.0 * levels[wet], rtol=1e-12)
            np.testing.assert_allclose(values[2, wet, 2], 2.0 * levels[wet] ** 2, rtol=1e-12)
            np.testing.assert_allclose(values[2, wet, 3], 4.0, rtol=1e-12)
            np.testing.assert_allclose(values[2, wet, 5], 4.0 * levels[wet], rtol=1e-12)  # chord times its height h
        elif phi == math.pi:  # capsized: wet where -z <= h, from the deck down to z = -h
            wet = (levels > -3.0) & (levels < 0.0)
            np.testing.assert_allclose(values[2, wet, 0], 4.0 * (3.0 + levels[wet]), rtol=1e-12)
            np.testing.assert_allclose(values[2, wet, 2], 2.0 * (9.0 - levels[wet] ** 2), rtol=1e-12)
            np.testing.assert_allclose(values[2, wet, 3], 4.0, rtol=1e-12)
            np.testing.assert_allclose(values[2, wet, 5], -4.0 * levels[wet], rtol=1e-12)
        else:
            wall_sided = (levels > 2.0 * math.sin(phi) + 0.01) & (levels < 3.0 * math.cos(phi) - 0.4)
            assert wall_sided.sum() > 10
            np.testing.assert_allclose(values[2, wall_sided, 3], 4.0 / math.cos(phi), rtol=1e-12)
        if phi in (0.0, math.pi):
            assert not np.any(values[:, :, [1, 4]])  # upright and capsized A y is exactly zero
    # between nodes: the barge heaved by 0.37 m upright, the buoyancy lost is rho g B L 0.37 m
    z_force = table.forces(0.37, 0.0, 0.0)[0]
    assert z_force == pytest.approx(-restoring.hull.density * 9.80665 * 4.0 * 20.0 * 0.37, rel=1e-9)
    # between heel nodes (wall-sided at 7.5 deg, the waterline far from the corners, where the Hermite polynomial in h
    # is exact): the linear blend of the section's closed forms at the nodes 5 and 10 deg around it, at the state's
    # waterline height h (wet where y s + z c <= h: A = B h / c, A y = -s B^3 / (12 c), A z = (B h^2 + s^2 B^3 / 12)
    # / (2 c^2) for B = 4 m), assembled about G as the kernel does
    phi, draft = math.radians(7.5), 1.5
    hull = restoring.hull
    kg, rho_g = hull.centre_of_gravity[2], hull.density * 9.80665
    z = (draft - kg) * (1 - math.cos(phi))  # the inclined waterline through the calm one's centre
    h = draft - z - kg * (1 - math.cos(phi))
    area = first_y = first_z = 0.0
    for node in (math.radians(5.0), math.radians(10.0)):
        s, c = math.sin(node), math.cos(node)
        area += 0.5 * 4.0 * h / c
        first_y += 0.5 * -s * 64.0 / 12 / c
        first_z += 0.5 * (4.0 * h**2 + s**2 * 64.0 / 12) / (2 * c**2)
    volume, lever_y, lever_z = 20.0 * area, 20.0 * first_y, 20.0 * (first_z - area * kg)
    expected = (rho_g * volume - hull.weight, rho_g * (lever_y * math.cos(phi) - lever_z * math.sin(phi)))
    tabulated = table.forces(z, phi, 0.0)
    np.testing.assert_allclose(tabulated[:2], expected, rtol=1e-10, atol=1e-9 * hull.weight)
    # and so near the wall-sided formula, K = -W GZ, GZ = (GM + BM tan^2(phi) / 2) sin(phi), BM = B^2 / (12 T),
    # KB = T / 2 (exact for a box while the deck and bilge stay clear), to the blend's error at a 5 deg step
    bm = 16.0 / (12 * draft)
    gz = (draft / 2 + bm - kg + bm * math.tan(phi) ** 2 / 2) * math.sin(phi)
    assert -tabulated[1] / hull.weight == pytest.approx(gz, rel=1e-2)
    np.testing.assert_allclose(trapezoid_weights(x), [2.5, 5.0, 5.0, 5.0, 2.5])


def test_symmetries_folding_and_the_ends_of_the_table(ship):
    """K is odd in the heel, Z and M even, exactly (the table holds half the heels); a heel past 180 deg is one
    below it to the other side; a hull lifted clear of the water has Z = -W, K = M = 0, one pushed wholly under
    has Z = rho g V_total - W (the sections beyond the table are dry or full: exact); a NaN state gives NaN forces
    (the integrator records it as a failure)."""
    _, model, table = ship
    state = (0.2, 0.3, 0.05, 0.41, 2.0)
    wave_length = 30.0
    plus = table.forces(state[0], state[1], state[2], state[4], wave_length, state[3])
    minus = table.forces(state[0], -state[1], state[2], state[4], wave_length, state[3])
    assert minus == pytest.approx((plus[0], -plus[1], plus[2]), rel=1e-13, abs=1e-6)
    past = table.forces(0.0, math.radians(200.0), 0.0)
    other = table.forces(0.0, -math.radians(160.0), 0.0)
    assert past == pytest.approx(other, rel=1e-9, abs=1e-6)
    assert table.forces(0.0, 0.1 + 2 * math.pi, 0.0) == pytest.approx(table.forces(0.0, 0.1, 0.0), rel=1e-9, abs=1e-6)
    weight = model.restoring.hull.weight
    lifted = table.forces(20.0, 0.1, 0.0)
    assert lifted == (pytest.approx(-weight, rel=1e-12), 0.0, 0.0)
    full = model.restoring.geometry.immersion(100.0).volume
    sunk = table.forces(-20.0, 0.1, 0.0)
    assert sunk[0] == pytest.approx(model.restoring.hull.density * 9.80665 * full - weight, rel=1e-12)
    assert all(math.isnan(f) for f in table.forces(math.nan, 0.1, 0.0))
    assert all(math.isnan(f) for f in table.forces(0.0, math.inf, 0.0))


def test_the_wave_along_the_hull_is_the_decayed_cosine_by_angle_addition(ship):
    """The per-station wave rows, kappa_s cos(k (x_s - x_G)) and kappa_s sin(...), give the elevation
    kappa_s A cos(k (x_s - x_G) - chi) of the direct path at any phase; calm water has none."""
    _, model, table = ship
    wave_length, amplitude = 37.0, 0.8
    wave_cos, wave_sin = table.wave_factors(wave_length)
    x = model.restoring.geometry.x - model.restoring.hull.centre_of_gravity[0]
    kappa = model.restoring.decay_factors(wave_length)
    for chi in (0.0, 1.1, 4.0):
        np.testing.assert_allclose(amplitude * (wave_cos * math.cos(chi) + wave_sin * math.sin(chi)),
                                   kappa * amplitude * np.cos(2 * math.pi / wave_length * x - chi), atol=1e-14)
    assert not np.any(table.wave_factors(None)[0]) and not np.any(table.wave_factors(None)[1])


def test_the_exact_restorings_linear_terms_are_the_calm_stiffness_and_the_first_harmonic(ship):
    """The Floquet start's linear terms of the exact restoring: the calm heave stiffness is rho g A_wp (the
    waterplane of the calm draft) and the pitch stiffness about G W GM_L + rho g A_wp (x_F - x_G)^2
    (hydrostatics), within 0.5 %; the first-harmonic heave force and pitch moment per metre of wave amplitude are
    the linear strip sums rho g sum_s w_s B_s kappa_s e^{-i k (x_s - x_G)} (times -(x_s - x_G) for the pitch moment,
    bow down), B_s the calm waterline breadth (eq. 10.3b), with the horizontal pressure's moment (eq. 10.3c),
    within 0.5 % of the largest."""
    from shiproll.models.hydrostatics import hydrostatics

    model_file, model, _ = ship
    loading, length = model_file.ship.ship.loading, model.length
    statics = hydrostatics(loading.offsets, loading.kg, loading.draft, loading.displacement, loading.density)
    rho_g = loading.density * 9.80665
    waterplane = statics["waterplane_area"]
    p = study.parameter_columns(model, np.array([0.5, 2.0]), np.array([0.1, 0.1]), 0.0, math.pi)
    stiffness, unit = study.exact_linear_terms(model, p)
    assert stiffness[0, 0, 0] == pytest.approx(rho_g * waterplane, rel=5e-3)
    pitch = model.roll.weight * statics["gm_l"] + rho_g * waterplane * (statics["lcf"] - statics["lcb"]) ** 2
    assert stiffness[0, 1, 1] == pytest.approx(pitch, rel=5e-3)
    hull = model.restoring.hull
    breadth = np.array([2 * hull.offsets.half_breadth(i, hull.draft) for i in range(len(hull.offsets.sections))])
    x = hull.offsets.stations - hull.centre_of_gravity[0]
    for i in range(2):
        wave_length = 2 * math.pi / p[study.kernel.P_WAVENUMBER, i]
        # F = a cos chi + b sin chi from eta_s = A kappa_s cos(k x_s - chi): a = sum c_s cos(k x_s), b = sum c_s sin(k x_s)
        strip = rho_g * trapezoid_weights(hull.offsets.stations) * breadth * model.restoring.decay_factors(wave_length)
        phase = np.exp(-1j * 2 * math.pi / wave_length * x)
        heave, pitch = np.sum(strip * phase), -np.sum(strip * x * phase)
        # and the horizontal pressure's moment (eq. 10.3c): rho g sum_s w_s nu_s sin(k x_s - chi), nu_s of each calm section
        k = 2 * math.pi / wave_length
        nu = rho_g * trapezoid_weights(hull.offsets.stations) * froude_krylov_pitch_levers(
            hull.offsets, hull.draft, hull.centre_of_gravity[2], k)
        pitch += np.sum(nu * np.sin(k * x)) + 1j * np.sum(nu * np.cos(k * x))  # a - i b of a cos chi + b sin chi
        assert abs(unit[i, 0] - heave) < 5e-3 * abs(heave), wave_length
        assert abs(unit[i, 1] - pitch) < 5e-3 * max(abs(pitch), abs(heave) * length / 10), wave_length


def test_the_paper_restoring_is_named_neves_rodriguez_and_polynomial_still_reads_with_a_warning(tmp_path):
    """The model file's restoring: "exact" by default, "neves-rodriguez" the paper's form; the old name
    "polynomial" reads as "neves-rodriguez" with one warning naming the new name; anything else is an error that
    names the file, the key and the choices."""
    import shutil

    from shiproll.errors import ShiprollInputError, ShiprollWarning

    source = files("shiproll") / "data"
    for name in ("trawler_model.toml", "trawler_hull.toml"):
        shutil.copy(source / name, tmp_path / name)
    text = (tmp_path / "trawler_model.toml").read_text()
    assert 'restoring = "exact"' in text
    assert load_model_file(tmp_path / "trawler_model.toml").restoring == "exact"
    for value, expected in (("neves-rodriguez", "neves-rodriguez"), ("polynomial", "neves-rodriguez")):
        (tmp_path / "m.toml").write_text(text.replace('restoring = "exact"', f'restoring = "{value}"'))
        with pytest.warns(ShiprollWarning) if value == "polynomial" else _no_warning() as caught:
            assert load_model_file(tmp_path / "m.toml").restoring == expected
        if value == "polynomial":
            assert len(caught) == 1 and "'neves-rodriguez'" in str(caught[0].message)
    (tmp_path / "m.toml").write_text(text.replace('restoring = "exact"', 'restoring = "cubic"'))
    with pytest.raises(ShiprollInputError, match=r"m\.toml \[model\]: restoring: expected one of \['exact', "
                                                 r"'neves-rodriguez'\], received 'cubic'"):
        load_model_file(tmp_path / "m.toml")


def _no_warning():
    import warnings
    from contextlib import contextmanager

    @contextmanager
    def none():
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            yield caught
        assert not caught, [str(w.message) for w in caught]

    return none()


def test_the_upright_table_is_the_general_lookup_at_zero_heel_and_its_roll_derivative(ship):
    """Upright (phi = 0: the Floquet map's orbit) the compact upright table gives the general lookup's Z, K, M
    (the same interpolant, a third of the reads) to rounding, and dK/dphi = rho g d(M_y)/dphi - rho g (M_z - V z_G)
    equal to the general lookup's one-sided difference over 1e-7 rad to O(step) (its blend is linear over the
    first heel interval), on random upright states and waves; and that slope is the hull's, the direct clipping's
    K / phi at 1e-4 rad, to the table's GM error (docs/theory.md section 10.3)."""
    from shiproll.models._restoring_kernel import tabulated_restoring, upright_restoring

    _, model, table = ship
    direct = model.restoring
    weight, gm = direct.hull.weight, model.roll.gm
    rng = np.random.default_rng(7)
    general, upright = table.kernel_arguments(), table.upright_arguments()
    stations = table.weights.size
    offsets, fractions = np.empty(stations, dtype=np.uint64), np.empty(stations)
    step = 1e-7
    for wave_length in (0.9 * model.length, 2.2 * model.length):
        wave_cos, wave_sin = table.wave_factors(wave_length)
        for z, theta, amplitude, chi in zip(rng.uniform(-0.5, 0.5, 30), rng.uniform(-0.1, 0.1, 30),
                                            rng.uniform(0.0, 1.0, 30), rng.uniform(0.0, 2 * math.pi, 30)):
            trig = (math.cos(chi), math.sin(chi))
            fast = upright_restoring(*upright, wave_cos, wave_sin, amplitude, z, theta, *trig, math.cos(theta),
                                     math.sin(theta), offsets, fractions)
            at = [tabulated_restoring(*general, wave_cos, wave_sin, amplitude, z, phi, theta, *trig, math.cos(phi),
                                      math.sin(phi), math.cos(theta), math.sin(theta), offsets, fractions)
                  for phi in (0.0, step)]
            np.testing.assert_allclose(fast[:3], at[0], rtol=1e-12, atol=1e-9 * weight)
            assert fast[3] == pytest.approx((at[1][1] - at[0][1]) / step, rel=1e-5)
            slope = direct.forces(z, 1e-4, theta, chi, wave_length, amplitude)[1] / 1e-4
            assert abs(fast[3] - slope) < max(0.01 * abs(slope), 2e-3 * weight), (z, theta, amplitude, chi)
    assert upright[0].shape == (stations, table.table.shape[2], 6)


def test_states_on_their_own_waves_are_the_one_wave_batch(ship):
    """``forces_on_waves`` (each state with its own wave rows, as the coupled model's parameter columns carry them)
    gives ``forces_batch`` on each wave, the horizontal pressure's pitch moment included; a wrong shape is a
    one-line error."""
    from shiproll.errors import ShiprollInputError

    _, model, table = ship
    rng = np.random.default_rng(3)
    states = random_states(rng, 20, 0.6, 1.0, 1.5 * model.length)
    lengths = np.where(np.arange(20) % 2, 1.5, 0.8) * model.length
    rows = np.array([np.concatenate([*table.wave_factors(length), model.restoring.horizontal_pitch_moment(length)])
                     for length in lengths])
    each = table.forces_on_waves(states, rows)
    for parity, length in ((0, 0.8 * model.length), (1, 1.5 * model.length)):
        np.testing.assert_array_equal(each[parity::2], table.forces_batch(states[parity::2], length))
    with pytest.raises(ShiprollInputError, match=r"wave_rows: expected shape \(20, 84\), received \(20, 83\)"):
        table.forces_on_waves(states, rows[:, 1:])


def test_the_coupled_kernels_heeled_roll_stiffness_is_the_slope_of_its_roll_moment(ship):
    """Off the upright orbit the compiled right-hand side's roll stiffness (``rhs.restoring_and_stiffness``,
    the one-sided difference over VARIATIONAL_STEP) is dK/dphi of the tabulated restoring it integrates: the
    central difference of ``forces_on_waves`` (the same states, each on its point's wave) over +-1e-5 rad,
    at heels inside heel intervals (the blend is smooth there), both sides, calm water and waves, to 1e-5 (they
    differ by 4e-7: the one-sided difference's O(step) term)."""
    from shiproll.models import coupled as kernel

    _, model, table = ship
    rng = np.random.default_rng(17)
    n = 24
    p = np.ascontiguousarray(study.parameter_columns(model, rng.uniform(0.6, 2.6, n), rng.uniform(0.0, 1.0, n),
                                                     0.2, math.pi))
    p[kernel.P_AMPLITUDE, :4] = 0.0  # calm water too
    rhs = study.right_hand_sides(model)[0]
    t = rng.uniform(0.0, 20.0, n)
    y = np.zeros((kernel.N_STATE, n))
    y[0], y[2] = rng.uniform(-0.5, 0.5, n), rng.uniform(-0.1, 0.1, n)
    y[1] = (rng.integers(1, 60, n) + 0.5) * table.heel_step * np.where(np.arange(n) % 2, -1.0, 1.0)
    w = np.empty((kernel.N_SCRATCH, n))
    kernel._trigonometry(t, y, p, w)
    stiffness = np.empty(n)
    rhs.restoring_and_stiffness(y, p, w, stiffness)

    chi = p[kernel.P_DIRECTION] * p[kernel.P_OMEGA] * t + p[kernel.P_PHASE]
    rows = np.ascontiguousarray(p[kernel.P_WAVE_FACTORS:].T)
    h = 1e-5

    def roll_moment(phi):
        states = np.column_stack([y[0], phi, y[2], p[kernel.P_AMPLITUDE], chi])
        return table.forces_on_waves(states, rows)[:, 1]

    assert roll_moment(y[1]) == pytest.approx(w[kernel.S_RESTORING + 1], rel=1e-12, abs=1e-9 * model.roll.weight)
    slope = (roll_moment(y[1] + h) - roll_moment(y[1] - h)) / (2 * h)
    np.testing.assert_allclose(stiffness, slope, rtol=1e-5, atol=1e-6 * model.roll.weight)
