"""IMO second-generation parametric roll, Level 2 (MSC.1/Circ.1627): the effective wave, the 1-DOF
roll on the wave (exact Mathieu threshold, energy, the compiled kernel against scipy), C1 and C2 of
the default ship, their trends with KG, the KG shift of the wave tables, bad input."""

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.integrate import quad

from shiproll.descriptions.constants import GRAVITY
from shiproll.descriptions.files import load_study
from shiproll.descriptions.presets import preset_path
from shiproll.descriptions.sgisc import load_parametric_roll_level2_constants
from shiproll.errors import ShiprollInputError
from shiproll.models.effective_wave import effective_wave_height, grim_ratio, two_parameter_spectrum
from shiproll.models.wave_gz_roll import crest_harmonics, gz_on_wave
from shiproll.solvers.wave_gz_roll import largest_roll_batch, largest_roll_reference
from shiproll.studies.hull import gm_along_wave
from shiproll.studies.mathieu import critical_gm_ratio
from shiproll.studies.sgisc_level2 import (level2_against_kg, level2_tables, level2_verdict, parametric_roll_level2,
                                           speed_cases)

pytestmark = pytest.mark.filterwarnings("ignore:roll damping")  # the default ship's C_m is outside Ikeda's ranges

CONSTANTS = load_parametric_roll_level2_constants()
SERVICE_SPEED = 0.30 * math.sqrt(GRAVITY * 20.979)  # Fn 0.30 of the default ship (its model file's speed)


@pytest.fixture(scope="module")
def ship():
    return load_study(preset_path("trawler")).ship


@pytest.fixture(scope="module")
def tables(ship):
    return level2_tables(ship)


# --- constants --------------------------------------------------------------------------------------

def test_wave_case_table_is_self_consistent():
    """The weights sum to 1 and lambda_i = g (1.0864 T_z)^2 / 2 pi with g = 9.81 for T_z = 3.5 ... 18.5 s:
    the table is the marginal of a scatter table over T_z (a typo in a value would break one of these)."""
    assert CONSTANTS.case_weights.sum() == pytest.approx(1.0, abs=1e-9)
    tz = np.arange(3.5, 19.0, 1.0)
    np.testing.assert_allclose(CONSTANTS.case_wave_lengths, 9.81 * (1.0864 * tz) ** 2 / (2 * math.pi), rtol=3e-5)
    assert np.all(np.diff(CONSTANTS.case_wave_heights) > 0)
    np.testing.assert_array_equal(CONSTANTS.sea_state_periods, tz)


def test_constants_file_errors_name_the_key(tmp_path):
    text = (preset_path("trawler").parent / "sgisc_parametric_roll.toml").read_text()
    bad = tmp_path / "c.toml"
    bad.write_text(text.replace("r_pr2 = 0.025", "r_pr2 = -1"))
    with pytest.raises(ShiprollInputError, match=r"\[level2_limits\] r_pr2"):
        load_parametric_roll_level2_constants(bad)
    bad.write_text(text.replace("weights = [0.000013, 0.001654", "weights = [0.100013, 0.001654", 1))
    with pytest.raises(ShiprollInputError, match="summing to 1"):
        load_parametric_roll_level2_constants(bad)


# --- effective wave -----------------------------------------------------------------------------------

def test_grim_ratio_limits():
    length = 120.0
    resonant = math.sqrt(2 * math.pi * GRAVITY / length)  # k L = 2 pi
    assert float(grim_ratio(resonant, length)) == pytest.approx(1.0, abs=1e-12)
    assert float(grim_ratio(resonant * (1 + 1e-5), length)) == pytest.approx(1.0, abs=1e-4)
    assert abs(float(grim_ratio(0.01, length))) < 1e-6  # a swell far longer than the ship: no effective wave
    # the least-squares projection of cos(k x) on cos(2 pi x / L) over the length, by quadrature
    w = 0.7 * resonant
    k = w**2 / GRAVITY
    projection = 2 / length * quad(lambda x: math.cos(k * x) * math.cos(2 * math.pi * x / length), -length / 2, length / 2)[0]
    assert float(grim_ratio(w, length)) == pytest.approx(projection, rel=1e-9)


def test_spectrum_area_and_effective_height_by_quadrature():
    hs, tz, length = 4.41, 8.5, 80.0
    m0 = quad(lambda w: two_parameter_spectrum(w, hs, tz), 0.0, np.inf, limit=200)[0]
    assert m0 == pytest.approx(hs**2 / 16, rel=1e-8)
    eff = quad(lambda w: two_parameter_spectrum(w, hs, tz) * grim_ratio(w, length) ** 2, 1e-3, 20.0, limit=400)[0]
    assert effective_wave_height(hs, tz, length) == pytest.approx(4.0 * math.sqrt(eff), rel=1e-5)
    assert effective_wave_height(hs, tz, length) < hs  # a filtered share of the sea


# --- the roll on the wave -------------------------------------------------------------------------------

def _mathieu_table(h, n_crests=10, gm=0.5, heel_max_deg=80.0, step_deg=0.25, c3=0.0):
    """GZ = GM (1 + h cos xi) phi - c3 phi^3 tabulated as the Level 2 roll takes it."""
    heels = np.arange(0.0, math.radians(heel_max_deg) + 1e-12, math.radians(step_deg))
    xi = 2 * math.pi * np.arange(n_crests) / n_crests
    gz = gm * (1 + h * np.cos(xi))[:, None] * heels[None, :] - c3 * heels[None, :] ** 3
    return crest_harmonics(gz), math.radians(step_deg)


def test_trigonometric_interpolation_is_exact_for_resolved_harmonics():
    heels = np.linspace(0.0, 1.0, 5)
    for n in (9, 10):
        xi = 2 * math.pi * np.arange(n) / n
        f = lambda x: 0.3 + 0.2 * np.cos(x) - 0.1 * np.sin(2 * x) + 0.05 * np.cos(4 * x)  # noqa: E731
        table = crest_harmonics(f(xi)[:, None] * heels[None, :])
        for x in (0.0, 0.4, 2.9, 5.5):
            assert gz_on_wave(table, 0.25, 0.5, x) == pytest.approx(f(x) * 0.5, abs=1e-13)
            assert gz_on_wave(table, 0.25, -0.5, x) == pytest.approx(-f(x) * 0.5, abs=1e-13)  # odd in heel
    assert math.isnan(gz_on_wave(table, 0.25, 1.01, 0.0))  # beyond the table: capsize


def _run(table, step, xi_rate, zeta, phi0=math.radians(5.0), periods=80, inertia=2.0e5, weight=1.7e6, gm=0.5,
         b2=0.0, b3=0.0):
    omega4 = math.sqrt(weight * gm / inertia)
    b1 = 2 * zeta * math.sqrt(inertia * weight * gm)
    duration = periods * 2 * math.pi / omega4
    dt = min(2 * math.pi / abs(xi_rate), 2 * math.pi / omega4) / 60
    steps = int(math.ceil(duration / dt))
    largest, capsized = largest_roll_batch(table[None], step, np.zeros(1, np.int64), np.array([xi_rate]), inertia, b1, b2,
                                           b3, weight, phi0, np.array([duration / steps]), np.array([steps], np.int64))
    return largest[0], capsized[0], omega4, b1, duration


def test_free_roll_without_damping_keeps_its_amplitude():
    """Energy: a calm-water linear GZ and no damping: the largest roll is the initial heel."""
    table, step = _mathieu_table(0.0)
    largest, capsized, *_ = _run(table, step, 1.3, 0.0)
    assert not capsized and largest == pytest.approx(math.radians(5.0), rel=1e-6)


@pytest.mark.parametrize("term", range(3))
def test_each_damping_term_dissipates(term):
    """Energy: with a constant GZ each damping term alone (B1, B2 or B3 > 0) lets the roll only decay:
    the largest roll over the record is the initial heel (a term of the wrong sign would grow it)."""
    table, step = _mathieu_table(0.0)
    b = [0.0, 0.0, 0.0]
    b[term] = (2.0e4, 2.0e5, 2.0e6)[term]
    largest, capsized, *_ = _run(table, step, 1.0, 0.0, b2=b[1], b3=b[2]) if term else _run(table, step, 1.0, 0.01)
    assert not capsized and largest == pytest.approx(math.radians(5.0), rel=1e-9)
    assert largest <= math.radians(5.0) * (1 + 1e-12)


@pytest.mark.parametrize("frequency_ratio", [2.0, 2.3])
def test_roll_grows_exactly_above_the_damped_mathieu_threshold(frequency_ratio):
    """With GZ = GM (1 + h cos w_e t) phi the roll is the damped Mathieu equation of Conceição & Neves
    eq. 7: below the exact threshold h_c it dies out, above it it grows until it leaves the table."""
    zeta = 0.03
    h_c = critical_gm_ratio(frequency_ratio, zeta)
    table, step = _mathieu_table(0.0)
    omega4 = _run(table, step, 1.0, zeta)[2]
    for factor, grows in ((0.85, False), (1.15, True)):
        table, step = _mathieu_table(factor * h_c)
        largest, capsized, *_ = _run(table, step, frequency_ratio * omega4, zeta, periods=200)
        assert capsized == grows
        if not grows:
            assert largest == pytest.approx(math.radians(5.0), rel=1e-3)


def test_compiled_roll_against_scipy_with_every_coefficient():
    """Cross-method: RK4 kernel vs DOP853 with B1, B2, B3, a cubic GZ term and a varying GZ, head-seas
    direction (negative xi rate)."""
    table, step = _mathieu_table(0.35, c3=0.2)
    inertia, weight = 2.0e5, 1.7e6
    largest, capsized, omega4, b1, duration = _run(table, step, -2.0 * math.sqrt(weight * 0.5 / inertia), 0.01,
                                                   b2=3.0e4, b3=1.0e4, periods=30)
    reference = largest_roll_reference(table, step, -2.0 * omega4, inertia, b1, 3.0e4, 1.0e4, weight, math.radians(5.0),
                                       duration)
    assert not capsized and math.degrees(largest) > 10.0  # a grown parametric roll, limited by the damping
    assert largest == pytest.approx(reference, rel=2e-4)


# --- C1 and C2 of the default ship ----------------------------------------------------------------------

def test_c1_conditions_by_hand(ship, tables):
    """C1's numbers recomputed for wave case 1 from gm_along_wave directly and the circular's formulas."""
    ds = level2_verdict(ship, tables, SERVICE_SPEED)
    lo = ship.loading
    wave = gm_along_wave(lo.offsets, lo.kg, 22.574, 0.700, 10, displacement=lo.displacement)
    gm_mean = float(wave["gm"].mean())
    delta = 0.5 * float(wave["gm"].max() - wave["gm"].min())
    assert float(ds["case_gm"][0]) == pytest.approx(gm_mean, rel=1e-12)
    assert float(ds["case_ratio"][0]) == pytest.approx(delta / gm_mean, rel=1e-12)
    t_phi = float(ds["roll_period"])
    v_pr = abs(2 * 22.574 / t_phi * math.sqrt(gm_mean / float(ds["gm"])) - math.sqrt(GRAVITY * 22.574 / (2 * math.pi)))
    assert float(ds["case_v_pr"][0]) == pytest.approx(v_pr, rel=1e-12)
    fails = not (gm_mean > 0 and (delta / gm_mean < float(ds["r_pr"]) or v_pr > SERVICE_SPEED))
    assert float(ds["case_c1"][0]) == float(fails)
    assert float(ds["c1"]) == pytest.approx(float(CONSTANTS.case_weights @ ds["case_c1"].values))


def test_c2_averages_seven_speed_cases(ship, tables):
    ds = level2_verdict(ship, tables, SERVICE_SPEED)
    assert ds.attrs["criteria"].endswith("Level 2") and "Level 1" not in ds.attrs["criteria"]  # a Level 2 run says so
    assert [h for h, _ in speed_cases(SERVICE_SPEED, CONSTANTS)] == ["head"] * 3 + ["zero speed"] + ["following"] * 3
    omega = math.sqrt(2 * math.pi * GRAVITY / 20.979)
    k = 2 * math.pi / 20.979
    np.testing.assert_allclose(ds["encounter_frequency"].values[:4], omega + k * np.array([1.0, 0.866, 0.5, 0.0]) * SERVICE_SPEED)
    np.testing.assert_allclose(ds["encounter_frequency"].values[4:], np.abs(omega - k * np.array([1.0, 0.866, 0.5]) * SERVICE_SPEED))
    manual = (CONSTANTS.sea_state_weights @ ds["exceeds"].values.astype(float)).mean()
    assert float(ds["c2"]) == pytest.approx(manual)
    assert 0 <= float(ds["c1"]) <= 1 and 0 <= float(ds["c2"]) <= 1


def test_c2_by_hand_where_one_speed_case_is_in_resonance(ship, tables):
    """At KG 2.96 m a speed case rolls past the limit (at the default KG none does, and a mean, a sum
    or a largest of the seven cases all read 0). C2 by hand, the circular's formula: each of the seven
    cases (head seas at V_S, 0.866 V_S and 0.5 V_S, zero speed, following seas at the same three)
    gives C2x = sum_j W_j C_j over the sea states, C_j = 1 where the largest roll passes 25 deg or
    the ship capsizes; C2 = (sum of the seven C2x) / 7. No sea state's GZ table ends early, so no
    case of C2 is undetermined here."""
    assert tables.table_problems == ()
    ds = level2_verdict(ship, tables, SERVICE_SPEED, kg=2.96)
    speeds = SERVICE_SPEED * np.array([1.0, 0.866, 0.5, 0.0, 1.0, 0.866, 0.5])
    np.testing.assert_allclose(ds["speed"].values, speeds, rtol=1e-12)
    largest = ds["largest_roll"].values  # (sea states, 7) [deg]
    weights = CONSTANTS.sea_state_weights
    c2x = [sum(w for w, roll in zip(weights, largest[:, k]) if roll > 25.0 or math.isinf(roll)) for k in range(7)]
    assert sum(x > 0 for x in c2x) >= 1 and max(c2x) > 0.5  # a case in resonance over most sea states ...
    assert float(ds["c2"]) == pytest.approx(sum(c2x) / 7, rel=1e-12)  # ... weighs 1/7 of C2
    np.testing.assert_allclose(ds["c2_case"].values, c2x, rtol=1e-12, atol=0)


def test_kg_shift_of_the_tables_against_a_direct_computation(ship, tables):
    """The wave tables computed at the loading's KG and shifted to KG + 0.2 m give the same C1 table
    and largest rolls as tables computed there (GM to 2 mm)."""
    kg = ship.loading.kg + 0.2
    shifted = level2_verdict(ship, tables, SERVICE_SPEED, kg=kg)
    moved = replace(ship, loading=replace(ship.loading, kg=kg))
    direct = level2_verdict(moved, level2_tables(moved), SERVICE_SPEED)
    np.testing.assert_allclose(shifted["case_gm"].values, direct["case_gm"].values, atol=2e-3)
    assert float(shifted["c1"]) == float(direct["c1"]) and float(shifted["c2"]) == float(direct["c2"])
    np.testing.assert_allclose(shifted["largest_roll"].values, direct["largest_roll"].values, rtol=0.05)


def test_c1_falls_when_kg_falls_and_c2_is_not_monotone(ship, tables):
    """C1 falls with KG (GM rises, dGM / GM falls). C2 falls from a tender loading to the stiff one, but
    not monotonically: the roll period moves with KG, and a speed case in resonance at one KG is out of
    it at the next (Grinnaert et al. 2016 found restricted and allowed bands of KG in C2 too)."""
    sweep = level2_against_kg(ship, [2.72, 2.86, 2.96, 3.02], SERVICE_SPEED, tables=tables)
    for name in ("c1", "c2"):
        assert np.all((sweep[name].values >= 0) & (sweep[name].values <= 1))
    c1, c2 = sweep["c1"].values, sweep["c2"].values
    assert np.all(np.diff(c1) >= 0), c1
    assert c1[-1] > CONSTANTS.r_pr1 and c1[0] == 0.0  # a ship this tender fails C1; the loading passes it
    assert c2[2] > c2[0] == 0.0 and c2[3] < c2[2]  # one speed case in resonance at KG 2.96 m only ...
    assert 0.99 / 7 < c2[2] <= 1 / 7 + 1e-12  # ... over (almost) all sea states: C2 is the mean of the 7 cases
    # vulnerable only where both checks fail: at 2.96 m C2 fails and C1 passes, at 3.02 m the reverse
    assert c1[2] <= CONSTANTS.r_pr1 < c1[3] and c2[3] <= CONSTANTS.r_pr2 < c2[2]
    np.testing.assert_array_equal(sweep["vulnerable"].values, [0.0, 0.0, 0.0, 0.0])
    assert math.isnan(sweep.attrs["critical_kg"])


def test_a_ship_that_cannot_roll_parametrically_passes(ship, tables):
    """Stiff (KG 0.3 m lower) and heavily damped (zeta 0.25): no wave case fails C1 and no roll grows."""
    ds = level2_verdict(ship, tables, SERVICE_SPEED, kg=ship.loading.kg - 0.3, damping_ratio=0.25)
    assert float(ds["c1"]) == 0.0 and float(ds["c2"]) == 0.0 and not bool(ds["vulnerable"])
    assert np.all(ds["largest_roll"].values <= 5.0 + 1e-9)  # the initial heel only decays


def test_whole_check_and_its_dataset(ship, tables):
    ds = parametric_roll_level2(ship, SERVICE_SPEED, bilge_keel_length=5.0, bilge_keel_breadth=0.2)
    assert set(ds["largest_roll"].dims) == {"sea_state", "speed_case"}
    assert ds["case_gm"].attrs["units"] == "m" and ds["largest_roll"].attrs["units"] == "deg"
    provenance = ds.attrs["constants_checked_against_the_circular"]
    assert provenance.startswith("no: level2_limits") and "Grinnaert" in provenance
    assert provenance.endswith("level2_sea_states, level2_roll_simulation shiproll's own (not the circular's; see their sources)")
    assert "Ikeda" in ds.attrs["roll_damping"] and float(ds["roll_damping_quadratic"]) > 0
    plain = level2_verdict(ship, tables, SERVICE_SPEED)
    assert float(ds["roll_damping_linear"]) + float(ds["roll_damping_quadratic"]) > \
        float(plain["roll_damping_linear"]) + float(plain["roll_damping_quadratic"])  # keels add damping


def test_equivalent_linear_damping_by_the_energy_of_a_cycle():
    """B_eq of B1 phi' + B2 phi'|phi'| + B3 phi'^3, all nonzero: pi a^2 w B_eq is the work of the
    damping moment over one cycle of phi = a sin(w t), by quadrature."""
    from shiproll.models.wave_gz_roll import equivalent_linear_damping

    b1, b2, b3, omega = 3.0e3, 4.0e4, 5.0e4, 0.8
    for a in (0.05, 0.3, 0.6):
        def power(t):
            rate = a * omega * math.cos(omega * t)
            return (b1 * rate + b2 * rate * abs(rate) + b3 * rate**3) * rate

        work = quad(power, 0.0, 2 * math.pi / omega, limit=200, epsabs=0)[0]
        assert math.pi * a**2 * omega * equivalent_linear_damping(b1, b2, b3, omega, a) == pytest.approx(work, rel=1e-10)


@pytest.mark.parametrize("keels, tolerance", [((0.0, 0.0), 1e-6), ((5.0, 0.2), None)])
def test_fitted_damping_dissipates_what_ikeda_says(ship, keels, tolerance):
    """Energy: over one cycle of phi = a sin(w t) the fitted B1 phi' + B2 phi'|phi'| + B3 phi'^3
    dissipates pi a^2 w B44_Ikeda(a) (the equivalent linear damping's definition), by quadrature: exactly
    for the bare hull (friction, wave and eddy terms are of that form), within the recorded fit error
    with bilge keels (their term has exp(phi_a) factors)."""
    from shiproll.models.ikeda import ikeda_damping
    from shiproll.studies.damping import hull_particulars
    from shiproll.studies.sgisc_level2 import ikeda_roll_damping

    omega = 0.86
    (b1, b2, b3), error, _ = ikeda_roll_damping(ship, omega, *keels)
    assert error < 0.06
    hull = hull_particulars(ship.loading)
    for amplitude_deg in (5.0, 15.0, 25.0):
        a = math.radians(amplitude_deg)
        b44 = float(ikeda_damping(hull["length"], hull["breadth"], hull["draft"], hull["block_coefficient"],
                                  hull["midship_coefficient"], hull["og"], a, omega, *keels, hull["density"]).b44)

        def power(t):
            rate = a * omega * math.cos(omega * t)
            return (b1 * rate + b2 * rate * abs(rate) + b3 * rate**3) * rate

        work = quad(power, 0.0, 2 * math.pi / omega, limit=200, epsabs=0)[0]
        assert work == pytest.approx(math.pi * a**2 * omega * b44, rel=tolerance or error + 1e-9)


@pytest.mark.parametrize("kwargs, words", [
    ({"service_speed": 0.0}, "service_speed"),
    ({"bilge_keel_length": 5.0}, "both the length and the breadth"),
    ({"bilge_keel_length": 50.0, "bilge_keel_breadth": 0.2}, "bilge_keel_length"),
    ({"damping_ratio": 1.5}, "damping_ratio"),
])
def test_bad_input_is_a_one_line_error(ship, kwargs, words):
    args = {"service_speed": SERVICE_SPEED, **kwargs}
    with pytest.raises(ShiprollInputError, match=words) as info:
        parametric_roll_level2(ship, args.pop("service_speed"), **args)
    assert "\n" not in str(info.value)


# --- undetermined cases: recorded, shown, never counted silently -------------------------------------

@pytest.mark.parametrize("c1, c2, verdict", [
    ((0.0, 0.0084), (0.0, 0.0), "not vulnerable"),        # C1 passes even with the open case failing
    ((0.05, 0.07), (0.2, 0.2), "undetermined"),            # C2 fails; the open C1 cases decide
    ((0.07, 0.08), (0.02, 0.03), "undetermined"),          # C1 fails; the open C2 cases decide
    ((0.07, 0.08), (0.03, 0.04), "vulnerable"),            # both fail whatever the open cases are
    ((0.07, 0.08), (0.0, 0.025), "not vulnerable"),        # C2 <= R_PR2 at its upper bound: passes
    ((0.06, 0.06), (0.5, 0.5), "not vulnerable"),          # determined, C1 = R_PR1 passes
])
def test_verdict_from_the_bounds_of_c1_and_c2(c1, c2, verdict):
    """Not vulnerable when C1 <= R_PR1 or C2 <= R_PR2 (R_PR1 0.06, R_PR2 0.025): a bound that settles a
    check settles it; otherwise the undetermined cases decide and the verdict says so."""
    from shiproll.studies.sgisc_level2 import _verdict

    determined = c1[0] == c1[1] and c2[0] == c2[1]
    found, note = _verdict(c1, c2, CONSTANTS, determined)
    assert found == verdict
    if determined:
        assert note == "every case determined"
    else:
        assert note.startswith("the undetermined cases decide" if verdict == "undetermined" else
                               "the undetermined cases cannot change")
    # an undetermined case of weight 0 leaves the bounds equal, and is still said to be undetermined
    if determined:
        assert _verdict(c1, c2, CONSTANTS, False)[1].startswith("the undetermined cases cannot change")


def _without_balance(tables, case: int):
    """The tables with wave case ``case`` (1-based) lacking a balance at one crest position."""
    case_gm = tables.case_gm.copy()
    case_gm[case - 1, 2] = np.nan
    return replace(tables, case_gm=case_gm,
                   case_problems=(f"wave case {case}: no balance in heave and pitch with the crest at 67.17 m",))


def test_an_undetermined_wave_case_is_reported_and_cannot_move_c1(ship, tables):
    """Wave case 11 without a balance: C1 over the determined cases stays what it was, its upper bound
    adds W_11, the verdict stands and says the open case cannot change it; JSON-able fields say which."""
    base = level2_verdict(ship, tables, SERVICE_SPEED)
    ds = level2_verdict(ship, _without_balance(tables, 11), SERVICE_SPEED)
    assert float(ds["c1"]) == float(base["c1"]) == 0.0
    assert float(ds["c1_upper"]) == pytest.approx(float(base["c1"]) + CONSTANTS.case_weights[10], abs=1e-15)
    assert math.isnan(float(ds["case_c1"][10])) and not bool(ds["case_determined"][10])
    assert int(ds["vulnerable"]) == 0 and str(ds["verdict"].values) == "not vulnerable"
    assert "wave case 11" in ds.attrs["undetermined"] and "0.008367" in ds.attrs["undetermined"]
    assert "cannot change" in ds.attrs["verdict_note"]
    assert base.attrs["undetermined"] == "none" and base.attrs["verdict_note"] == "every case determined"


def test_undetermined_wave_cases_that_could_change_the_verdict(ship, tables):
    """At KG 2.96 m C2 fails (one speed case in resonance) and C1 passes: with wave case 6 (W 0.249)
    undetermined C1 could fail too, so the verdict is undetermined (flag -1), and so is that KG in the
    sweep; with only case 16 (W 7e-6) open it could not, and the loading is not vulnerable."""
    kg = 2.96
    open6 = level2_verdict(ship, _without_balance(tables, 6), SERVICE_SPEED, kg=kg)
    assert float(open6["c2"]) > CONSTANTS.r_pr2 and float(open6["c1"]) <= CONSTANTS.r_pr1 < float(open6["c1_upper"])
    assert str(open6["verdict"].values) == "undetermined" and int(open6["vulnerable"]) == -1
    assert "decide" in open6.attrs["verdict_note"]
    open16 = level2_verdict(ship, _without_balance(tables, 16), SERVICE_SPEED, kg=kg)
    assert str(open16["verdict"].values) == "not vulnerable" and "cannot change" in open16.attrs["verdict_note"]
    sweep = level2_against_kg(ship, [2.72, kg], SERVICE_SPEED, tables=_without_balance(tables, 6))
    np.testing.assert_array_equal(sweep["vulnerable"].values, [0.0, -1.0])
    assert sweep.attrs["undetermined_kgs"] == "2.96 m" and math.isnan(sweep.attrs["critical_kg"])
    assert sweep.attrs["critical_kg_note"] == "no KG of the sweep shown vulnerable; the undetermined KG 2.96 m may be"


def test_a_critical_kg_after_an_undetermined_kg_is_an_upper_bound():
    """The first vulnerable KG is the critical one; an undetermined KG before it may be vulnerable too,
    so the note says the critical KG is at most that; one after it changes nothing."""
    from shiproll.studies.sgisc_level2 import _critical_kg_note

    kgs = np.array([2.6, 2.7, 2.8, 2.9])
    for flags, note in (([0, -1, 1, 1], "at most this: the undetermined KG 2.7 m before it may be vulnerable"),
                        ([0, 1, -1, 1], "every KG before it determined"),
                        ([0, 0, 0, -1], "no KG of the sweep shown vulnerable; the undetermined KG 2.9 m may be"),
                        ([0, 0, 0, 0], "no KG of the sweep vulnerable, none undetermined")):
        flags = np.array(flags, float)
        assert _critical_kg_note(kgs, flags, np.flatnonzero(flags == 1.0)) == note


def test_a_roll_that_reaches_a_gz_table_cut_short_is_undetermined(ship, tables):
    """GZ tables that end at 20 deg (no balance beyond, as a failed balance would leave them): a roll
    that reaches 20 deg cannot be judged against the 25 deg limit. Exactly the rolls that grew past
    20 deg on the complete tables are undetermined (those that stayed below are unchanged), C2 counts
    none of them, its upper bound all of them."""
    kg = 2.96
    end = math.radians(20.0)
    fine = np.arange(tables.gz.shape[2]) * tables.heel_step
    gz = tables.gz.copy()
    gz[:, :, fine > end + 1e-12] = np.nan
    cut = replace(tables, gz=gz, table_end=np.full(tables.heights.size, end))
    full = level2_verdict(ship, tables, SERVICE_SPEED, kg=kg)
    ds = level2_verdict(ship, cut, SERVICE_SPEED, kg=kg)
    grown = full["largest_roll"].values
    determined = ds["roll_determined"].values
    assert not determined[grown > 20.5].any() and determined[grown < 19.5].all()
    assert (grown > 20.5).any()  # the check has something to show at this KG
    np.testing.assert_array_equal(ds["largest_roll"].values[grown < 19.5], grown[grown < 19.5])
    assert float(ds["c2"]) == 0.0 and float(ds["c2_upper"]) >= float(full["c2"]) > CONSTANTS.r_pr2
    assert "sea state" in ds.attrs["undetermined"] and "20 deg" in ds.attrs["undetermined"]
    assert str(ds["verdict"].values) == "not vulnerable"  # C1 passes at this KG: the open rolls cannot change it


# --- a user's wave scatter table -------------------------------------------------------------------------

def _scatter_csv(path, heights, periods, counts):
    rows = ["Hs \\ Tz," + ",".join(f"{t:.17g}" for t in periods)]
    rows += [f"{h:.17g}," + ",".join(f"{c:g}" for c in row) for h, row in zip(heights, counts)]
    path.write_text("# a scatter table for the test\n" + "\n".join(rows) + "\n")
    return path


def test_a_scatter_tables_cells_weight_c2_by_their_counts(ship, tables, tmp_path):
    """MSC.1/Circ.1627: C2x = sum_j W_j C_j with W_j the sea state's share of the scatter table. A table made of
    three of the data file's sea states (counts 1, 2 and 5, zeros elsewhere in its grid) must give each speed
    case's C2x as those three states' outcomes in the run on the data file's sea states, weighted 1/8, 2/8, 5/8;
    their effective waves and largest rolls are the same states'."""
    from shiproll.descriptions.sgisc import load_wave_scatter, with_wave_scatter

    base = level2_verdict(ship, tables, SERVICE_SPEED, kg=2.96)
    exceeds = base["exceeds"].values
    case = int(np.argmax(np.nansum(exceeds, axis=0)))  # the speed case in resonance
    hit, miss = np.flatnonzero(exceeds[:, case] == 1), np.flatnonzero(exceeds[:, case] == 0)
    chosen = [int(hit[0]), int(miss[0]), int(hit[-1]) if hit[-1] != hit[0] else int(miss[-1])]
    h, t = CONSTANTS.sea_state_heights[chosen], CONSTANTS.sea_state_periods[chosen]
    heights, periods = np.unique(h), np.unique(t)
    counts = np.zeros((heights.size, periods.size))
    for (hj, tj), c in zip(zip(h, t), (1.0, 2.0, 5.0)):
        counts[np.searchsorted(heights, hj), np.searchsorted(periods, tj)] = c
    scatter = load_wave_scatter(_scatter_csv(tmp_path / "scatter.csv", heights, periods, counts))
    constants = with_wave_scatter(CONSTANTS, scatter)
    assert constants.sea_state_weights.sum() == pytest.approx(1.0) and constants.sea_state_weights.size == 3
    ds = level2_verdict(ship, level2_tables(ship, constants), SERVICE_SPEED, kg=2.96, constants=constants)
    order = [chosen[[(hj, tj) for hj, tj in zip(h, t)].index((hs, tz))]
             for hs, tz in zip(constants.sea_state_heights, constants.sea_state_periods)]
    np.testing.assert_array_equal(ds["largest_roll"].values, base["largest_roll"].values[order])
    weights = counts[np.nonzero(counts)] / counts.sum()
    np.testing.assert_allclose(ds["c2_case"].values, weights @ exceeds[order], rtol=1e-12, atol=0)
    assert 0 < float(ds["c2_case"][case]) < 1  # the weighting matters here
    assert "the user's wave scatter table" in ds.attrs["constants_checked_against_the_circular"]


@pytest.mark.parametrize("text, words", [
    ("Hs,5.5,6.5\n1.5,1,2\n", None),
    ("Hs,6.5,5.5\n1.5,1,2\n", ("row 1", "increasing")),
    ("Hs,5.5,6.5\n1.5,1\n", ("row 2", "2 counts", "2 cells")),
    ("Hs,5.5,6.5\n1.5,1,-2\n", ("row 2 column 3",)),
    ("Hs,5.5,6.5\n1.5,1,x\n", ("row 2 column 3",)),
    ("Hs,5.5,6.5\n2.5,1,2\n1.5,1,2\n", ("column 1", "increasing")),
    ("Hs,5.5,6.5\n1.5,0,0\n", ("count > 0",)),
    ("Hs,5.5,6.5\n", ("at least one row",)),
])
def test_scatter_table_file_is_checked_cell_by_cell(tmp_path, text, words):
    from shiproll.descriptions.sgisc import load_wave_scatter

    path = tmp_path / "scatter.csv"
    path.write_text(text)
    if words is None:
        scatter = load_wave_scatter(path)
        np.testing.assert_array_equal(scatter.counts, [[1.0, 2.0]])
        return
    with pytest.raises(ShiprollInputError) as error:
        load_wave_scatter(path)
    message = str(error.value)
    assert str(path) in message and "\n" not in message and all(w in message for w in words), message
