"""An independent check of the coupled model in irregular seas (docs/theory.md sections 14.3 and 14.8): each
quantity that the kernel assembles, recomputed here another way from its definition.

- The wave along the hull (eq. 14.24's first line): the per-station sums of ``irregular_coupled.wave_sums``, on
  the arrays that ``run_conditions`` builds, against eq. 14.6 written out here, and against
  ``irregular_waves.elevation``, at x = x_s - x_G; Smith's factor of each component (eq. 10.3b) integrated here in
  horizontal strips of the calm section from the offsets (not by Green's theorem on the polygon, as the library
  does); the elevation at G.
- The diffraction force and moment (eq. 14.24 with STF's term, eq. 10.5b): the heave force against the sum over
  components of Re(a_n F_n exp(i chi_n)) from the table, and the pitch moment's speed term against its
  convention-free form -U int f_3 dt (STF's time factor written as a time integral), in head seas and in
  following seas where the ship overtakes components inside the table (omega_e < 0).
- The horizontal pressure's pitch moment (eq. 10.3c) from levers integrated in strips.
- Cummins' radiation at speed (eq. 14.25) in the assembled kernel: its steady force on a prescribed harmonic
  heave and pitch, the memory states at their steady state found from the kernel's own state equations, against
  STF's eq. 10.5a written out here with the fits' A(w), B(w); the mass rows M + A_inf against the rigid-body mass.
- The record's statistics (the state rows after Theta) against the stored time series, the largest |roll|
  against the samples, and the realized H_s against 4 sigma of ``elevation`` at G.
- ``studies.irregular.exceedance`` against a hand computation on made-up outcomes.
"""

import math
import warnings
from dataclasses import replace

import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid, simpson
from scipy.stats import beta

from shiproll.descriptions.constants import GRAVITY
from shiproll.descriptions.coupled import RunSettings, load_model_file
from shiproll.descriptions.presets import COUPLED, preset_path
from shiproll.descriptions.seas import SeaState
from shiproll.models import coupled as kernel
from shiproll.models import irregular_coupled
from shiproll.models.irregular_waves import WaveComponents, elevation
from shiproll.models.restoring import HydrostaticRestoring
from shiproll.solvers import batch
from shiproll.studies import irregular
from shiproll.studies.coupled import resolve_model
from shiproll.studies.coupled_design import without_tank


@pytest.fixture(scope="module")
def ship():
    return resolve_model(without_tank(load_model_file(preset_path("trawler", COUPLED))))


def _components(frequency, seed, scale=0.05):
    """A realization on given frequencies [rad/s]: random amplitudes around ``scale`` [m] and phases."""
    rng = np.random.default_rng(seed)
    w = np.asarray(frequency, float)
    return WaveComponents(w, scale * (0.5 + rng.random(w.size)), rng.uniform(0, 2 * math.pi, w.size), (w[0], w[-1]),
                          float(w[1] - w[0]))


class _Built(Exception):
    pass


def _built(model, waves, speed, heading, monkeypatch, *, compile_rhs=False, run=None):
    """What ``run_conditions`` hands the integrator for ``waves`` at ``speed`` U [m/s]: the seas' arrays
    (``seas``), the parameter columns (``p``), the initial states (``y0``) and, with ``compile_rhs``, the compiled
    right-hand side (``rhs``); nothing is integrated."""
    got = {}
    make_rhs = irregular_coupled.irregular_rhs

    def keep_rhs(tabulated, seas, radiation, controlled=False):
        got["seas"] = seas
        return make_rhs(tabulated, seas, radiation, controlled) if compile_rhs else None

    def stop(rhs, parallel):
        got["rhs"] = rhs

        def run_block(y0, p, omega, **settings):
            got["y0"], got["p"] = y0, p
            raise _Built
        return run_block

    monkeypatch.setattr(irregular_coupled, "irregular_rhs", keep_rhs)
    monkeypatch.setattr(irregular, "_integrator", stop)
    settings = irregular.IrregularSettings(duration=100.0, ramp=5.0, realizations=len(waves))
    with warnings.catch_warnings(), pytest.raises(_Built):
        warnings.simplefilter("ignore")  # components beyond the table's diffraction: the test wants them
        irregular.run_conditions([irregular.Condition(model, speed / math.sqrt(GRAVITY * model.length), waves)],
                                 heading, settings, run=run)
    monkeypatch.undo()
    return got


def _kernel_sums(got, times, column=0):
    """``wave_sums``' out (times, stations + 4) for one column: the stations' elevations, the heave diffraction
    force, the pitch diffraction moment, the horizontal pressure's pitch moment, the elevation at G."""
    sigma, coef_cos, coef_sin = (np.ascontiguousarray(a, dtype=float) for a in got["seas"])
    p = np.ascontiguousarray(got["p"])
    n, rows = sigma.shape[1], coef_cos.shape[2]
    sea = int(p[irregular_coupled.P_SEA, column])
    out = np.empty((len(times), rows + 1))
    turned_cos, turned_sin, row = np.empty(n), np.empty(n), np.empty(rows + 1)
    for j, t in enumerate(times):
        irregular_coupled.wave_sums(t, p, column, sigma, coef_cos, coef_sin, np.cos(sigma[sea] * t),
                                    np.sin(sigma[sea] * t), turned_cos, turned_sin, row)
        out[j] = row
    return out


def _phases(waves, times, speed, heading):
    """chi_n(t) (times, N) from eq. 14.6 matched to eta = a cos(k (x - x_G) - chi): with x' = x - x_G and
    s = cos(beta), a cos(k x' s - w_e t + eps) = a cos(k x' - chi) needs chi = -s (eps - w_e t)
    (cos is even), w_e = w - k U s."""
    s = math.cos(heading)
    k = waves.frequency**2 / GRAVITY
    we = waves.frequency - k * speed * s
    return -s * (waves.phase - np.multiply.outer(times, we)), we


def _strips(hull, wave_numbers, samples=4000):
    """Smith's factors kappa (eq. 10.3b) and the horizontal pressure's levers nu (eq. 10.3c), (waves, stations),
    integrated over the calm section in horizontal strips from the offsets: the full breadth b(z) = 2 y(z) at
    each height z above the keel, kappa = 1 - (k / B) int b exp(k (z - T)) dz (B = b(T); 1 on a dry station),
    nu = k int b (z - KG) exp(k (z - T)) dz."""
    draft, kg = hull.draft, float(hull.centre_of_gravity[2])
    kappa = np.ones((len(wave_numbers), len(hull.offsets.sections)))
    levers = np.zeros_like(kappa)
    for i, (z, y) in enumerate(hull.offsets.sections):
        z, y = np.asarray(z, float), np.asarray(y, float)
        if z[0] >= draft:
            continue
        heights = np.linspace(z[0], draft, samples)
        breadth = 2.0 * np.interp(heights, z, y)
        for j, k in enumerate(wave_numbers):
            decay = np.exp(k * (heights - draft))
            if breadth[-1] > 0:
                kappa[j, i] = max(0.0, 1.0 - k / breadth[-1] * np.trapezoid(breadth * decay, heights))
            levers[j, i] = k * np.trapezoid(breadth * (heights - kg) * decay, heights)
    return kappa, levers


# head seas at 2.9 m/s; following seas at 2.0 m/s with components from 1 to 8 rad/s, those above g / U = 4.9 rad/s
# overtaken by the ship (omega_e < 0)
WAVES_ALONG = [("head", 2.9, math.pi, np.linspace(0.5, 3.2, 30)), ("following", 2.0, 0.0, np.linspace(1.0, 8.0, 30))]
TIMES = np.array([7.3, 19.1, 55.5])  # [s], after the ramp of _built (5 s)


@pytest.mark.parametrize("label, speed, heading, frequency", WAVES_ALONG)
def test_the_elevation_along_the_hull_is_eq_14_6_without_smiths_factor(ship, monkeypatch, label, speed, heading,
                                                                       frequency):
    flat = replace(ship, restoring=HydrostaticRestoring(ship.restoring.hull, pressure_decay=False))  # kappa = 1
    waves = [_components(frequency, 1), _components(frequency, 2)]
    got = _built(flat, waves, speed, heading, monkeypatch)
    assert TIMES.min() > got["p"][irregular_coupled.P_RAMP, 0]
    x = ship.restoring.geometry.x - ship.restoring.hull.centre_of_gravity[0]
    stations = x.size
    s = math.cos(heading)
    for column, wave in enumerate(waves):
        out = _kernel_sums(got, TIMES, column)
        k = wave.frequency**2 / GRAVITY
        we = wave.frequency - k * speed * s
        if label == "following":
            assert np.sum(we < 0) >= 5  # overtaken components in the sum
        # eq. 14.6: sum a_n cos(k_n x cos(beta) - w_e,n t + eps_n)
        angle = (k * s)[None, None, :] * x[None, :, None] - we * TIMES[:, None, None] + wave.phase
        own = np.sum(wave.amplitude * np.cos(angle), axis=-1)
        scale = np.abs(own).max()
        np.testing.assert_allclose(out[:, :stations], own, rtol=0, atol=1e-12 * scale)
        np.testing.assert_allclose(out[:, :stations], elevation(wave, x[None, :], TIMES[:, None], speed, heading),
                                   rtol=0, atol=1e-12 * scale)
        np.testing.assert_allclose(out[:, stations + 3], elevation(wave, 0.0, TIMES, speed, heading), rtol=0,
                                   atol=1e-12 * scale)


@pytest.mark.parametrize("label, speed, heading, frequency", WAVES_ALONG)
def test_each_component_along_the_hull_carries_its_own_smith_factor(ship, monkeypatch, label, speed, heading,
                                                                    frequency):
    waves = [_components(frequency, 3)]
    got = _built(ship, waves, speed, heading, monkeypatch)
    x = ship.restoring.geometry.x - ship.restoring.hull.centre_of_gravity[0]
    k = frequency**2 / GRAVITY
    kappa, _ = _strips(ship.restoring.hull, k)
    assert kappa.min() < 0.5  # the factors matter here (short waves)
    chi, _ = _phases(waves[0], TIMES, speed, heading)
    own = np.sum(waves[0].amplitude * kappa.T[None] * np.cos(k[None, None, :] * x[None, :, None] - chi[:, None, :]),
                 axis=-1)
    out = _kernel_sums(got, TIMES)
    # the strips' quadrature error (1e-6 of kappa seen), far below the factors' own effect (up to 0.5 m here)
    np.testing.assert_allclose(out[:, :x.size], own, rtol=0, atol=1e-5 * np.abs(own).max())
    np.testing.assert_allclose(out[:, x.size + 3], elevation(waves[0], 0.0, TIMES, speed, heading), rtol=0,
                               atol=1e-12 * np.abs(own).max())


# head seas at 2.9 m/s; following seas at 4.0 m/s, where components above g / U = 2.45 rad/s, inside the table's
# diffraction frequencies (0.4 to 3.4 rad/s), are overtaken; none met below the table's lowest frequency 0.3 rad/s
# (there STF's term is held at that frequency: test_stf_term_is_held_at_the_tables_lowest_frequency)
DIFFRACTION_CASES = [("head", 2.9, math.pi, np.linspace(0.45, 3.35, 30)),
                     ("following", 4.0, 0.0, np.r_[np.linspace(0.6, 1.9, 15), np.linspace(3.0, 3.35, 15)])]


@pytest.mark.parametrize("label, speed, heading, frequency", DIFFRACTION_CASES)
def test_diffraction_is_the_tables_per_component_with_stf_as_a_time_integral(ship, monkeypatch, label, speed,
                                                                              heading, frequency):
    # STF's speed term of the pitch diffraction moment (eq. 10.5b), written with their time factor, is in the time
    # domain f5(t) - U int f3 dt, the integral in the ship's time. That holds whichever way a component's phase
    # runs: for a component the ship overtakes (omega_e < 0) chi_n runs backwards, and the integral of
    # Re(F e^{i chi}) is Re(F e^{i chi} / (i sigma_n)) with sigma_n the signed rate of chi_n. The zero-speed
    # diffraction F(omega) itself is a function of the phase chi along the hull (the incident orbital motion at
    # the absolute frequency, whatever the ship's speed), not conjugated for an overtaken component.
    waves = [_components(frequency, 5)]
    got = _built(ship, waves, speed, heading, monkeypatch)
    stations = ship.restoring.geometry.x.size
    along = math.pi if math.cos(heading) < 0 else 0.0
    table = np.array([ship.radiation.diffraction_at(w, along) for w in frequency])  # (N, 3), zero speed at omega
    a = waves[0].amplitude
    times = np.linspace(8.0, 60.0, 1001)
    chi, we = _phases(waves[0], times, speed, heading)
    if label == "following":
        assert np.sum(we < 0) >= 5
    heave = np.sum(a * (table[:, 0] * np.exp(1j * chi)).real, axis=-1)
    pitch_zero_speed = np.sum(a * (table[:, 2] * np.exp(1j * chi)).real, axis=-1)
    out = _kernel_sums(got, times)
    np.testing.assert_allclose(out[:, stations], heave, rtol=0, atol=1e-12 * np.abs(heave).max())
    speed_term = out[:, stations + 1] - pitch_zero_speed
    fine = np.linspace(times[0], times[-1], 200_001)
    chi_fine, _ = _phases(waves[0], fine, speed, heading)
    heave_fine = np.sum(a * (table[:, 0] * np.exp(1j * chi_fine)).real, axis=-1)
    integral = np.interp(times, fine, -speed * cumulative_trapezoid(heave_fine, fine, initial=0.0))
    scale = np.abs(speed_term).max()
    np.testing.assert_allclose(speed_term - speed_term[0], integral, rtol=0, atol=1e-6 * scale)
    # the overtaken components carry weight: with their phase taken as running forwards (sigma_n = |omega_e,n|)
    # the speed term would be off by far more than the tolerance
    if label == "following":
        overtaken = we < 0
        flipped = np.sum((a * (2j * speed / we * table[:, 0] * np.exp(1j * chi)).real)[:, overtaken], axis=-1)
        assert np.abs(flipped).max() > 1e3 * 1e-6 * scale


@pytest.mark.parametrize("label, speed, heading, frequency", DIFFRACTION_CASES)
def test_horizontal_pressure_pitch_moment_per_component_is_eq_10_3c(ship, monkeypatch, label, speed, heading,
                                                                    frequency):
    waves = [_components(frequency, 6)]
    got = _built(ship, waves, speed, heading, monkeypatch)
    hull = ship.restoring.hull
    x_abs = ship.restoring.geometry.x
    x = x_abs - hull.centre_of_gravity[0]
    k = frequency**2 / GRAVITY
    _, levers = _strips(hull, k)
    weights = np.zeros_like(x_abs)  # the trapezoid rule over the stations
    weights[1:] += 0.5 * np.diff(x_abs)
    weights[:-1] += 0.5 * np.diff(x_abs)
    chi, _ = _phases(waves[0], TIMES, speed, heading)
    # M_h = rho g sum_n a_n sum_s w_s nu_sn sin(k_n x'_s - chi_n)
    own = hull.density * GRAVITY * np.sum(
        waves[0].amplitude * np.sum(weights * levers * np.sin(k[:, None] * x[None, :] - chi[..., None]), axis=-1),
        axis=-1)
    out = _kernel_sums(got, TIMES)
    np.testing.assert_allclose(out[:, x.size + 2], own, rtol=0, atol=1e-5 * np.abs(own).max())


@pytest.mark.parametrize("speed", [0.0, 2.9, 4.3])
def test_the_kernels_radiation_at_speed_is_stf_at_steady_state(ship, monkeypatch, speed):
    # Prescribed z = Re(Z e^{iwt}), theta = Re(T e^{iwt}) and Theta = Re(T e^{iwt} / (iw)); the kernel's memory
    # states at the steady state of their own equations (found here by probing the kernel: their rates are linear
    # in the states and the motion); the kernel's heave and pitch force from its accelerations times its mass rows,
    # less the restoring (the same state at U = 0, at rest, memory empty), less the infinite-frequency added mass
    # (its mass rows less the rigid-body mass) times the prescribed acceleration. That must be STF's eq. 10.5a with
    # the fits' zero-speed A(w) = A_inf + Im K(jw) / w, B(w) = Re K(jw).
    waves = [_components([1.0, 2.0], 0, scale=0.0)]  # no wave
    got = _built(ship, waves, speed, math.pi, monkeypatch, compile_rhs=True, run=RunSettings(initial_heel=0.0))
    rhs, p0, y0 = got["rhs"], got["p"][:, :1], got["y0"][:, :1]
    _, _, fits = irregular.radiation_system(ship)
    n_r = y0.shape[0] - kernel.N_STATE - 1 - irregular_coupled.N_STATISTICS
    rad = slice(kernel.N_STATE, kernel.N_STATE + n_r)
    theta_row = kernel.N_STATE + n_r

    def evaluate(states, p=p0):
        y = np.ascontiguousarray(states)
        dydt = np.zeros_like(y)
        rhs(np.zeros(y.shape[1]), y, dydt, np.ascontiguousarray(np.repeat(p, y.shape[1], axis=1)))
        return dydt

    # the memory's rates d xi / dt = G [xi; z, theta, z', theta', Theta], G by unit probes (the kernel is linear there)
    motion_rows = [0, 2, 4, 6, theta_row]
    probes = np.zeros((y0.shape[0], n_r + len(motion_rows)))
    for j in range(n_r):
        probes[kernel.N_STATE + j, j] = 1.0
    for j, row in enumerate(motion_rows):
        probes[row, n_r + j] = 1e-3  # small: the rates are linear, and the restoring stays near upright
    rates = evaluate(probes)[rad]
    memory_matrix = rates[:, :n_r]
    motion_matrix = rates[:, n_r:] / 1e-3
    mass = np.array([[p0[kernel.P_M33, 0], p0[kernel.P_M35, 0]], [p0[kernel.P_M53, 0], p0[kernel.P_M55, 0]]])
    rigid = np.diag([ship.roll.displacement, ship.pitch_inertia])
    at_rest = p0.copy()
    at_rest[[irregular_coupled.P_SPEED, kernel.P_B35, kernel.P_B53]] = 0.0
    for w, heave, pitch in ((0.6, 0.05, 0.004 * np.exp(0.7j)), (1.4, 0.02, 0.006 * np.exp(-1.9j)),
                            (2.6, 0.04, 0.002 * np.exp(2.6j))):
        motion = np.array([heave, pitch, 1j * w * heave, 1j * w * pitch, pitch / (1j * w)])
        memory = np.linalg.solve(1j * w * np.eye(n_r) - memory_matrix, motion_matrix @ motion)
        force = []
        for phase in (0.0, math.pi / 2):  # f(0) = Re F, f(pi / 2w) = -Im F
            state = np.zeros((y0.shape[0], 1))
            state[motion_rows, 0] = (motion * np.exp(1j * phase)).real
            state[rad, 0] = (memory * np.exp(1j * phase)).real
            static = state.copy()
            static[[4, 6, theta_row], 0] = 0.0
            static[rad, 0] = 0.0
            moving, resting = evaluate(state), evaluate(static, at_rest)
            total = mass @ (moving[[4, 6], 0] - resting[[4, 6], 0])
            prescribed = (-w**2 * np.array([heave, pitch]) * np.exp(1j * phase)).real
            force.append(total - (mass - rigid) @ prescribed)
        force = force[0] - 1j * force[1]
        a0, b0 = {}, {}
        for entry, fit in fits.items():
            k_hat = (fit.cr @ np.linalg.solve(1j * w * np.eye(fit.order) - fit.ar, fit.br)).item()
            a0[entry], b0[entry] = fit.added_mass_infinity + k_hat.imag / w, k_hat.real
        u = speed
        added = np.array([[a0[3, 3], a0[3, 5] - u / w**2 * b0[3, 3]],
                          [a0[5, 3] + u / w**2 * b0[3, 3], a0[5, 5] + (u / w)**2 * a0[3, 3]]])
        damping = np.array([[b0[3, 3], b0[3, 5] + u * a0[3, 3]],
                            [b0[5, 3] - u * a0[3, 3], b0[5, 5] + (u / w)**2 * b0[3, 3]]])
        stf = -(-w**2 * added + 1j * w * damping) @ np.array([heave, pitch])
        np.testing.assert_allclose(force, stf, rtol=0, atol=1e-10 * np.abs(stf).max())  # 1e-15 seen


def test_record_statistics_are_those_of_the_stored_time_series(ship, monkeypatch):
    # The means and standard deviations the kernel integrates as states over the record (the rows after Theta)
    # against Simpson's rule on the states stored at every step over the same window; the elevation at G against
    # eq. 14.6 (``elevation``) at G; the largest |roll| against the samples of the record.
    fn = 0.2
    speed = fn * math.sqrt(GRAVITY * ship.length)
    sea = SeaState("jonswap", significant_height=2.0, peak_period=7.0)
    settings = irregular.IrregularSettings(duration=80.0, ramp=10.0, realizations=3, components=30, seed=4)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # 30 components do not resolve the record
        condition = irregular.sea_condition(ship, sea, fn, math.pi, settings, 4)

    def storing(rhs, parallel):
        def run_block(y0, p, omega, **kw):
            return batch.integrate_batch(rhs, y0, p, omega, parallel=False, store_every=1, **kw)
        return run_block

    monkeypatch.setattr(irregular, "_integrator", storing)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        out = irregular.run_conditions([condition], math.pi, settings)
    result = out["result"]
    outcome = irregular._outcomes(out)
    assert np.all(result.status == batch.COMPLETED)
    for j, wave in enumerate(condition.waves):
        t = result.sample_times[:, j]
        in_record = t >= out["ramp"] - 1e-9
        times = t[in_record]
        assert times[-1] - times[0] == pytest.approx(out["record"], rel=1e-12)
        for row in range(3):  # heave, roll, pitch (no tank: its angle stays 0)
            series = result.samples[in_record, row, j]
            mean = simpson(series, x=times) / out["record"]
            std = math.sqrt(simpson(series**2, x=times) / out["record"] - mean**2)
            # the state rows start recording where t >= the ramp's end, a stage time that the step before shares
            # (its last stage): up to dt / 6 of the first sample's square more or less, 6e-4 of the roll's std here
            # (it starts near the initial heel); any other error in the rows is far larger
            assert outcome["std"][row, j] == pytest.approx(std, rel=2e-3)
            assert abs(outcome["mean"][row, j] - mean) < 2e-3 * std
        at_g = elevation(wave, 0.0, times, speed, math.pi)
        hs = 4.0 * math.sqrt(simpson(at_g**2, x=times) / out["record"] - (simpson(at_g, x=times) / out["record"])**2)
        assert 4.0 * outcome["std"][4, j] == pytest.approx(hs, rel=1e-3)
        assert 0.7 * sea.significant_height < hs < 1.3 * sea.significant_height
        # the record's largest |roll|: the integrator's extremes of the steps after the ramp
        roll = np.abs(result.samples[in_record, 1, j])[1:]
        assert outcome["roll_max"][j] == roll.max()
        assert roll.max() < np.abs(result.samples[:, 1, j]).max()  # the 2 deg start is outside the record


def test_exceedance_counts_capsize_as_exceeding_leaves_failed_out_and_carries_the_exposure():
    # two conditions of 8 made-up records each, thresholds 10 and 20 deg; capsized (status 1, roll_max inf) exceeds
    # both, failed (status 2, roll_max NaN) is no trial
    deg = math.radians
    roll = np.array([[5, 12, 25, np.inf, 8, np.nan, 19, 21], [np.nan, np.nan, 11, 3, np.inf, np.inf, 30, 9.5]], float)
    status = np.array([[0, 0, 0, 1, 0, 2, 0, 0], [2, 2, 0, 0, 1, 1, 0, 0]])
    roll = np.radians(roll)
    record, exposure = 600.0, 3 * 3600.0
    out = irregular.exceedance(roll, status, (deg(10.0), deg(20.0)), record, exposure, 0.95, "clopper-pearson")
    n = np.array([7, 6])
    # condition 0: 12, 25, cap, 19, 21 > 10 and 25, cap, 21 > 20; condition 1: 11, cap, cap, 30 and cap, cap, 30
    k = np.array([[5, 3], [4, 3]])
    np.testing.assert_array_equal(out["trials"], n)
    np.testing.assert_array_equal(out["failed"], [1, 2])
    np.testing.assert_array_equal(out["capsized"], [1, 2])
    np.testing.assert_array_equal(out["exceeded"], k)
    m = exposure / record
    p = k / n[:, None]
    np.testing.assert_allclose(out["record_probability"], p, rtol=1e-15)
    np.testing.assert_allclose(out["probability"], 1 - (1 - p) ** m, rtol=1e-12)
    low = beta.ppf(0.025, k, n[:, None] - k + 1)
    high = beta.ppf(0.975, k + 1, n[:, None] - k)
    np.testing.assert_allclose(out["ci_low"], 1 - (1 - low) ** m, rtol=1e-12)
    np.testing.assert_allclose(out["ci_high"], 1 - (1 - high) ** m, rtol=1e-12)
    capsized = np.array([1, 2])
    np.testing.assert_allclose(out["capsize_probability"], 1 - (1 - capsized / n) ** m, rtol=1e-12)
    np.testing.assert_allclose(out["capsize_ci_high"], 1 - (1 - beta.ppf(0.975, capsized + 1, n - capsized)) ** m,
                               rtol=1e-12)
    # an exposure shorter than a record: the record's own share
    short = irregular.exceedance(roll, status, (deg(10.0),), record, 0.5 * record, 0.95, "clopper-pearson")
    np.testing.assert_allclose(short["probability"][:, 0], k[:, 0] / n, rtol=1e-15)


def test_zero_speed_radiation_still_meets_the_waves_at_the_ships_speed(ship, monkeypatch):
    # radiation = "zero-speed" leaves out STF's speed terms (docs/theory.md 10.5), not the ship's speed: the regular
    # model (parameter_columns) takes w_e from the Froude number whatever the radiation
    frequency = np.linspace(0.5, 3.0, 10)
    speed = 0.3 * math.sqrt(GRAVITY * ship.length)
    got = _built(replace(ship, radiation_mode="zero-speed"), [_components(frequency, 1)], speed, math.pi,
                 monkeypatch)
    np.testing.assert_allclose(-got["seas"][0][0], frequency + frequency**2 / GRAVITY * speed, rtol=1e-12)


def test_stf_term_is_held_at_the_tables_lowest_frequency(ship):
    # a following-sea component met at almost its own speed (|omega_e| -> 0): STF's (U / i w_e) F3 would grow
    # without bound; it is taken at the table's lowest frequency instead (docs/theory.md 14.8)
    from shiproll.models.forward_speed import diffraction_at_speed

    speed, lowest = 4.0, float(ship.radiation.frequency[0])
    w = np.array([GRAVITY / speed * 0.98])  # omega_e = w (1 - w U / g) = 0.02 w, far below the table
    _, cc, cs, _ = irregular.sea_coefficients(ship, w, speed, 0.0)
    stations = ship.restoring.geometry.x.size
    force = diffraction_at_speed(ship.radiation.diffraction_at(w[0], 0.0), speed, lowest, 1.0)
    assert cc[stations + 1, 0] == pytest.approx(force[2].real, rel=1e-12)
    assert cs[stations + 1, 0] == pytest.approx(-force[2].imag, rel=1e-12)
