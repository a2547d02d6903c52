"""Undetermined cases of the IMO parametric-roll checks (MSC.1/Circ.1627; docs/theory.md 13.4), as
properties on constructed inputs: C1, C2, their bounds and the verdict of Level 2, and the Level 1
alternative route's verdict, against an independent bookkeeping that enumerates every outcome the
undetermined cases could have.

The defining property: the verdict is "not vulnerable" exactly when every assignment of the
undetermined cases gives C1 <= R_PR1 or C2 <= R_PR2, "vulnerable" exactly when every assignment
gives C1 > R_PR1 and C2 > R_PR2, and "undetermined" otherwise. The roll simulation is replaced by
given outcomes (largest roll, left the GZ table): these tests check the rules that turn outcomes into
the verdict, the simulation has its own tests (test_sgisc_level2.py)."""

import itertools
import math
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from shiproll.descriptions.constants import GRAVITY
from shiproll.descriptions.files import load_study
from shiproll.descriptions.presets import preset_path
from shiproll.descriptions.sgisc import load_parametric_roll_level2_constants
from shiproll.models.hydrostatics import hydrostatics
from shiproll.studies import sgisc as level1
from shiproll.studies import sgisc_level2 as level2
from shiproll.studies.sgisc import VERDICT_FLAGS, verdict_variables

pytestmark = pytest.mark.filterwarnings("ignore:roll damping")

CONSTANTS = load_parametric_roll_level2_constants()
N_CASES, N_SEAS, N_SPEEDS, N_CRESTS = CONSTANTS.case_weights.size, CONSTANTS.sea_state_weights.size, 7, 10
SERVICE_SPEED = 0.30 * math.sqrt(GRAVITY * 20.979)
COMPLETE = math.radians(80.0)
FINE_HEELS = int(round(80.0 / 0.25)) + 1
MAX_ENUMERATED = 12  # undetermined cases enumerated one assignment at a time (2^12 at most)


@pytest.fixture(scope="module")
def ship():
    return load_study(preset_path("trawler")).ship


@pytest.fixture(scope="module")
def calm(ship):
    lo = ship.loading
    return hydrostatics(lo.offsets, lo.kg, lo.draft, lo.displacement, lo.density)


def _weights(draw, n):
    """Weights summing to 1, each 0 or at least 1/(1000 n): distinct sums of them differ by far more
    than the rounding (1e-14) within which a sum on a limit counts as on it."""
    raw = np.array(draw(st.lists(st.integers(0, 1000), min_size=n, max_size=n)), float)
    return raw / raw.sum() if raw.sum() > 0 else np.full(n, 1.0 / n)


@st.composite
def level2_inputs(draw):
    """Weights, limits, GM on the wave cases (NaN: no balance), GZ-table ends and roll outcomes. A limit
    is either drawn or set (in the test) on the lower or the upper bound of its check, where <= and <
    part ways."""
    case_weights, sea_weights = _weights(draw, N_CASES), _weights(draw, N_SEAS)
    r_pr1, r_pr2 = draw(st.floats(0.0, 0.4)), draw(st.floats(0.0, 0.4))
    ties = draw(st.sampled_from(["drawn", "lower", "upper"])), draw(st.sampled_from(["drawn", "lower", "upper"]))
    # GM rows: a mean and a half range that put dGM/GM on either side of R_PR (0.17), some NaN
    means = np.array(draw(st.lists(st.floats(-0.05, 0.8), min_size=N_CASES, max_size=N_CASES)))
    spreads = np.array(draw(st.lists(st.floats(0.0, 0.5), min_size=N_CASES, max_size=N_CASES)))
    phase = np.cos(2 * math.pi * np.arange(N_CRESTS) / N_CRESTS)
    case_gm = means[:, None] + spreads[:, None] * means[:, None] * phase[None, :]
    p_open = draw(st.sampled_from([0.0, 0.05, 0.2]))
    open_cases = np.array(draw(st.lists(st.floats(0, 1), min_size=N_CASES, max_size=N_CASES))) < p_open
    case_gm[open_cases, draw(st.integers(0, N_CRESTS - 1))] = np.nan
    # GZ tables: complete (80 deg) or cut short at a table heel, some at the 25 deg limit or below it
    limit = CONSTANTS.roll_limit
    ends = np.array(draw(st.lists(st.sampled_from([COMPLETE, COMPLETE, math.radians(20.0), limit, math.radians(27.5),
                                                   math.radians(60.0), 0.0]), min_size=N_SEAS, max_size=N_SEAS)))
    largest = np.array(draw(st.lists(st.sampled_from([math.radians(3.0), math.radians(10.0), math.radians(24.9), limit,
                                                      math.radians(25.1), math.radians(40.0)]),
                                     min_size=N_SEAS * N_SPEEDS, max_size=N_SEAS * N_SPEEDS)))
    p_left = draw(st.sampled_from([0.0, 0.03, 0.1]))
    left = np.array(draw(st.lists(st.floats(0, 1), min_size=N_SEAS * N_SPEEDS, max_size=N_SEAS * N_SPEEDS))) < p_left
    # the bundled roll limit, or one past the complete table's 80 deg (a constants file may set up to 90)
    roll_limit = draw(st.sampled_from([limit, limit, math.radians(85.0)]))
    return dict(case_weights=case_weights, sea_weights=sea_weights, r_pr1=r_pr1, r_pr2=r_pr2, ties=ties,
                case_gm=case_gm, ends=ends, largest=largest, left=left, roll_limit=roll_limit)


@pytest.fixture(scope="module")
def ship_numbers(ship, calm):
    """T_phi and R_PR of the ship at its loading (inputs of C1 that the undetermined cases do not touch)."""
    x = dict(case_gm=np.full((N_CASES, N_CRESTS), calm["gm"]), ends=np.full(N_SEAS, COMPLETE))
    ds = level2.level2_verdict(ship, _tables(calm, ship.loading.kg, x), SERVICE_SPEED, damping_ratio=0.05)
    return float(ds["roll_period"]), float(ds["r_pr"])


def _tables(calm, kg, x):
    return level2.Level2Tables(kg=kg, gm=calm["gm"], case_gm=x["case_gm"], case_problems=(),
                               heights=np.ones(N_SEAS), gz=np.zeros((N_SEAS, N_CRESTS, FINE_HEELS)),
                               heel_step=math.radians(0.25), table_problems=(), table_end=x["ends"])


def _c1_outcomes(x, roll_period, gm, r_pr):
    """C_i of each wave case as the criteria state it: 0 when GM(H_i) > 0 and (dGM/GM < R_PR or V_PR > V_S),
    else 1; None where GM is missing at some crest position."""
    out = []
    for row, lam in zip(x["case_gm"], CONSTANTS.case_wave_lengths):
        if not np.all(np.isfinite(row)):
            out.append(None)
            continue
        mean, half_range = sum(row) / row.size, (max(row) - min(row)) / 2
        if mean <= 0:
            out.append(1)
            continue
        v_pr = abs(2 * lam / roll_period * math.sqrt(mean / gm) - math.sqrt(GRAVITY * lam / (2 * math.pi)))
        out.append(0 if (half_range / mean < r_pr or v_pr > SERVICE_SPEED) else 1)
    return out


def _roll_outcomes(x, limit):
    """1 / 0 / None (undetermined) of each (sea state, speed case): a roll that left its table exceeds the
    limit if the table was complete (a capsize) or reached past the limit, else it is unknown."""
    largest, left = x["largest"].reshape(N_SEAS, N_SPEEDS), x["left"].reshape(N_SEAS, N_SPEEDS)
    out = np.empty((N_SEAS, N_SPEEDS), dtype=object)
    for j, k in itertools.product(range(N_SEAS), range(N_SPEEDS)):
        if left[j, k]:
            complete = x["ends"][j] >= COMPLETE - 1e-12
            out[j, k] = 1 if (complete or x["ends"][j] > limit) else None
        else:
            out[j, k] = 1 if largest[j, k] > limit else 0
    return out


def _assignments(c1_cases, rolls):
    """Every (C1, C2) reachable by giving each undetermined case an outcome 0 or 1."""
    open1 = [i for i, c in enumerate(c1_cases) if c is None]
    open2 = [jk for jk in itertools.product(range(N_SEAS), range(N_SPEEDS)) if rolls[jk] is None]
    for bits in itertools.product((0, 1), repeat=len(open1) + len(open2)):
        c = np.array([0 if v is None else v for v in c1_cases], float)
        c[open1] = bits[:len(open1)]
        r = np.where(rolls == None, 0, rolls).astype(float)  # noqa: E711 (elementwise on an object array)
        for (j, k), b in zip(open2, bits[len(open1):]):
            r[j, k] = b
        yield c, r


def _c2(sea_weights, outcomes):
    return float(np.mean([sea_weights @ outcomes[:, k] for k in range(N_SPEEDS)]))


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture,
                                                                  HealthCheck.too_slow])
@given(x=level2_inputs())
def test_level2_bounds_and_verdict_against_every_assignment(monkeypatch, ship, calm, ship_numbers, x):
    roll_period, r_pr = ship_numbers
    c1_cases = _c1_outcomes(x, roll_period, calm["gm"], r_pr)
    rolls = _roll_outcomes(x, x["roll_limit"])
    n_open = sum(c is None for c in c1_cases) + int(np.sum(rolls == None))  # noqa: E711
    if n_open > MAX_ENUMERATED:  # too many to enumerate: the bounds are the all-0 and the all-1 assignments
        c1_lo, c1_hi = (float(x["case_weights"] @ np.array([fill if c is None else c for c in c1_cases], float))
                        for fill in (0, 1))
        c2_lo, c2_hi = (_c2(x["sea_weights"], np.where(rolls == None, fill, rolls).astype(float))  # noqa: E711
                        for fill in (0, 1))
        reachable = [(c1_lo, c2_lo), (c1_lo, c2_hi), (c1_hi, c2_lo), (c1_hi, c2_hi)]
    else:
        reachable = [(float(x["case_weights"] @ c), _c2(x["sea_weights"], r)) for c, r in _assignments(c1_cases, rolls)]
    c1s, c2s = [a for a, _ in reachable], [b for _, b in reachable]
    # the roll is given: (largest roll [rad], left the GZ table) per sea state x speed case, sea state major
    monkeypatch.setattr(level2, "largest_roll_batch", lambda *a, **k: (x["largest"].copy(), x["left"].copy()))

    def verdict(r_pr1, r_pr2):
        constants = replace(CONSTANTS, case_weights=x["case_weights"], sea_state_weights=x["sea_weights"],
                            r_pr1=r_pr1, r_pr2=r_pr2, roll_limit=x["roll_limit"])
        return level2.level2_verdict(ship, _tables(calm, ship.loading.kg, x), SERVICE_SPEED, damping_ratio=0.05,
                                     constants=constants)

    ds = verdict(x["r_pr1"], x["r_pr2"])
    assert (float(ds["roll_period"]), float(ds["r_pr"])) == (roll_period, r_pr)
    # what the Dataset says is undetermined is what the rules leave open
    np.testing.assert_array_equal(ds["case_determined"].values, [c is not None for c in c1_cases])
    np.testing.assert_array_equal(ds["roll_determined"].values, rolls != None)  # noqa: E711
    np.testing.assert_array_equal(ds["case_c1"].values, np.array([np.nan if c is None else c for c in c1_cases], float))
    assert float(ds["c1"]) == pytest.approx(min(c1s), abs=1e-14)
    assert float(ds["c1_upper"]) == pytest.approx(max(c1s), abs=1e-14)
    assert float(ds["c2"]) == pytest.approx(min(c2s), abs=1e-14)
    assert float(ds["c2_upper"]) == pytest.approx(max(c2s), abs=1e-14)
    # a limit on a bound, where <= and < part ways: the bound as the code summed it (the enumeration's
    # sums differ from it in the last bits), and the enumeration's values within rounding of it taken as it
    limits = [{"drawn": drawn, "lower": float(ds[low]), "upper": float(ds[high])}[tie]
              for drawn, low, high, tie in zip((x["r_pr1"], x["r_pr2"]), ("c1", "c2"), ("c1_upper", "c2_upper"), x["ties"])]
    if x["ties"] != ("drawn", "drawn"):
        ds = verdict(*limits)
    def on(value, limit, tie):  # an enumerated value within rounding of a limit set on the code's bound is that bound
        return limit if tie != "drawn" and abs(value - limit) <= 1e-14 else value

    safe = [on(c1, limits[0], x["ties"][0]) <= limits[0] or on(c2, limits[1], x["ties"][1]) <= limits[1]
            for c1, c2 in reachable]
    expected = "not vulnerable" if all(safe) else "vulnerable" if not any(safe) else "undetermined"
    event(f"{expected}, {'some' if n_open else 'no'} undetermined cases, limits {x['ties']}")
    assert str(ds["verdict"].values) == expected
    assert int(ds["vulnerable"]) == {"not vulnerable": 0, "vulnerable": 1, "undetermined": -1}[expected]
    if n_open == 0:
        assert ds.attrs["undetermined"] == "none" and ds.attrs["verdict_note"] == "every case determined"
    else:
        assert ds.attrs["undetermined"].count("C1 wave case") == sum(c is None for c in c1_cases)
        assert ds.attrs["undetermined"].count("C2 sea state") == int(np.sum(rolls == None))  # noqa: E711


@pytest.fixture(scope="module")
def trawler_hull():
    from shiproll.descriptions.files import hull_loading_file

    return hull_loading_file(preset_path("trawler-hull"))


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(gm=st.lists(st.floats(0.2, 0.6), min_size=10, max_size=10), missing=st.sets(st.integers(0, 9), max_size=10),
       spread=st.floats(0.0, 1.0))
def test_level1_alternative_route_verdict_against_every_completion(monkeypatch, trawler_hull, gm, missing, spread):
    """dGM1 / GM over the crest positions with a balance against R_PR: vulnerable exactly when every
    value the missing positions could take keeps it above R_PR, not vulnerable exactly when none is
    missing and it is at or below, undetermined otherwise."""
    import xarray as xr

    calm_gm = hydrostatics(trawler_hull.offsets, trawler_hull.kg, None, trawler_hull.displacement,
                           trawler_hull.density)["gm"]
    values = calm_gm + spread * (np.array(gm) - 0.4)  # ratios from 0 to about 0.5 around R_PR = 0.17
    values[list(missing)] = np.nan

    def patched(offsets, kg, wave_length, wave_height, positions, **kwargs):
        crests = np.linspace(0.0, wave_length, positions, endpoint=False)
        problems = "none" if not missing else "no balance in heave and pitch (test)"
        return xr.Dataset({"gm": ("crest_x", values.copy())}, coords={"crest_x": crests}, attrs={"problems": problems})

    monkeypatch.setattr(level1, "gm_along_wave", patched)
    ds = level1.parametric_roll_level1(trawler_hull.offsets, trawler_hull.kg, displacement=trawler_hull.displacement,
                                       density=trawler_hull.density, route="alternative")
    r_pr, found = float(ds["r_pr"]), values[np.isfinite(values)]
    # the narrowest completion fills the gaps inside the found range (or all alike); the widest far outside
    # it, on both sides
    narrowest = np.where(np.isfinite(values), values, found.mean() if found.size else 0.3)
    widest = np.where(np.isfinite(values), values, np.where(np.arange(values.size) % 2, 1.0e3, -1.0e3))
    ratio = lambda v: (v.max() - v.min()) / 2 / calm_gm  # noqa: E731
    always_above, always_within = ratio(narrowest) > r_pr, ratio(widest) <= r_pr
    expected = "vulnerable" if always_above else "not vulnerable" if always_within else "undetermined"
    event(expected)
    assert str(ds["verdict"].values) == expected
    assert int(ds["vulnerable"]) == VERDICT_FLAGS[expected]


def test_level1_at_exactly_r_pr_is_not_vulnerable(monkeypatch, trawler_hull):
    """MSC.1/Circ.1627 Level 1: not vulnerable when dGM1 / GM <= R_PR. GM on the wave about 17 % either
    side of the calm GM, and R_PR set (in the constants) to the ratio that gives to the last bit: not
    vulnerable; the crest GM one step up, so that the ratio is one bit more: vulnerable."""
    import xarray as xr

    from shiproll.descriptions.sgisc import load_parametric_roll_constants

    lo = trawler_hull
    gm = hydrostatics(lo.offsets, lo.kg, None, lo.displacement, lo.density)["gm"]
    ratio = lambda top: 0.5 * (top - low) / gm  # noqa: E731 (dGM1 / GM as the code forms it)
    low, high = 0.83 * gm, 1.17 * gm
    above = np.nextafter(high, np.inf)
    while ratio(above) == ratio(high):
        above = np.nextafter(above, np.inf)
    base = load_parametric_roll_constants()
    constants = replace(base, r_pr={**base.r_pr, "base": ratio(high)})
    kwargs = dict(displacement=lo.displacement, density=lo.density, route="alternative", constants=constants)
    for top, verdict in ((high, "not vulnerable"), (above, "vulnerable")):
        values = np.where(np.arange(10) % 2, top, low)

        def patched(offsets, kg, wave_length, wave_height, positions, _values=values, **kw):
            crests = np.linspace(0.0, wave_length, positions, endpoint=False)
            return xr.Dataset({"gm": ("crest_x", _values.copy())}, coords={"crest_x": crests}, attrs={"problems": "none"})

        monkeypatch.setattr(level1, "gm_along_wave", patched)
        ds = level1.parametric_roll_level1(lo.offsets, lo.kg, **kwargs)
        assert float(ds["r_pr"]) == ratio(high)  # no bilge keels: R_PR is the base constant itself
        assert (float(ds["ratio"]) == float(ds["r_pr"])) == (verdict == "not vulnerable")
        assert str(ds["verdict"].values) == verdict


@pytest.mark.parametrize("verdict, flag", [("not vulnerable", 0), ("vulnerable", 1), ("undetermined", -1)])
def test_verdict_flags_are_the_cf_flags_they_name(verdict, flag):
    """The int8 flag of each verdict, and flag_meanings in the order of flag_values (CF conventions)."""
    variables = verdict_variables(verdict, 2)
    dims, value, attrs = variables["vulnerable"]
    assert value == flag and value.dtype == np.int8 and variables["verdict"][1] == verdict
    meanings = dict(zip(attrs["flag_values"].tolist(), attrs["flag_meanings"].split()))
    assert meanings == {0: "not_vulnerable", 1: "vulnerable", -1: "undetermined"}
