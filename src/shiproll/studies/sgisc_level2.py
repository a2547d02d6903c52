"""IMO second-generation intact stability criteria (MSC.1/Circ.1627, 2020): the Level 2 vulnerability
check for parametric rolling of a ship whose [ship] names its hull.

A loading is not vulnerable at Level 2 when C1 <= R_PR1 or C2 <= R_PR2 (constants and sources in
``shiproll/data/sgisc_parametric_roll.toml``, read by ``shiproll.descriptions.sgisc``).

- C1 = sum W_i C_i over the wave cases (lambda_i, H_i): C_i = 0 when GM(H_i) > 0 and either
  dGM(H_i) / GM(H_i) < R_PR or V_PRi > V_S, else 1. GM(H_i) is the mean and dGM(H_i) half the range
  of GM with the crest at positions every 0.1 lambda_i, sinkage and trim balanced at each
  (``shiproll.studies.hull.gm_along_wave``); R_PR the Level 1 standard value; V_PRi =
  |2 lambda_i / T_phi sqrt(GM(H_i) / GM) - sqrt(g lambda_i / 2 pi)| the speed at which the encounter
  period is half the roll period on that wave, T_phi the natural roll period of the ship (its inertia
  and calm GM).
- C2 = [sum_K C2h(K V_S) + C2h(0) + sum_K C2f(K V_S)] / 7, each C2x = sum W_j C_j over the sea states:
  C_j = 1 when the largest roll angle of the 1-DOF roll (``shiproll.models.wave_gz_roll``) in the
  effective wave of sea state j (length L, height h_eff of ``shiproll.models.effective_wave``) at
  that speed and heading exceeds the roll limit (25 deg), or the ship capsizes; else 0. The GZ of
  the roll is balanced in sinkage and trim on the wave at crest positions every 0.1 L. Roll damping:
  the simplified Ikeda estimate (``shiproll.models.ikeda``) at the natural roll frequency, fitted as
  linear + quadratic + cubic damping over roll amplitudes of 2 - 30 deg, unless a damping ratio is
  given.

Against KG (:func:`level2_against_kg`) the wave tables are computed once, at the loading's KG, and
shifted: GM(KG) = GM(KG_0) - (KG - KG_0) and GZ(KG) = GZ(KG_0) - (KG - KG_0) sin(phi) (exact where the
sinkage and trim balance at a given heel does not depend on KG; the test checks the shift against a
direct computation). docs/theory.md section 13.3.
"""

import math
import warnings
from dataclasses import dataclass, replace

import numpy as np
import xarray as xr
from scipy.interpolate import CubicSpline

from shiproll.descriptions.constants import GRAVITY
from shiproll.descriptions.files import HullShip
from shiproll.descriptions.sgisc import (ParametricRollLevel1Constants, ParametricRollLevel2Constants,
                                         load_parametric_roll_constants, load_parametric_roll_level2_constants)
from shiproll.descriptions.waves import WaveProfile
from shiproll.errors import ShiprollInputError, warn
from shiproll.models.effective_wave import effective_wave_height
from shiproll.models.hydrostatics import hydrostatics
from shiproll.models.wave_gz_roll import crest_harmonics
from shiproll.solvers.wave_gz_roll import largest_roll_batch
from shiproll.studies.damping import nonlinear_roll_damping
from shiproll.studies.hull import gm_along_wave, gz_curve
from shiproll.studies.provenance import coordinate, provenance
from shiproll.studies.sgisc import midship_coefficient, verdict_variables
from shiproll.studies.ship import roll_ship

TABLE_HEELS_DEG = np.arange(0.0, 80.0 + 1e-9, 2.5)  # GZ on the wave is computed here ...
FINE_HEEL_STEP_DEG = 0.25  # ... and splined onto this grid for the roll
STEPS_PER_PERIOD = 60  # RK4 steps per the shorter of the roll and encounter periods


@dataclass(frozen=True)
class Level2Tables:
    """What the check computes on the waves at one loading (KG_0), reusable for other KGs."""

    kg: float
    gm: float  # calm GM at kg
    case_gm: np.ndarray  # (cases, crests) GM on each wave case; NaN where no balance was found
    case_problems: tuple
    heights: np.ndarray  # (sea states,) h_eff
    gz: np.ndarray  # (sea states, crests, fine heels) GZ on the effective wave at kg; NaN past a table's end
    heel_step: float  # [rad] of the fine grid
    table_problems: tuple
    table_end: np.ndarray  # (sea states,) [rad] last heel of each GZ table (TABLE_HEELS_DEG[-1]: complete)


def _gz_on_wave_table(offsets, kg, displacement, length, height, crests) -> tuple[np.ndarray, float, str]:
    """(crests, fine heels) GZ on the wave (length, height) at each crest position, NaN from the first heel
    where any crest position has no balance; the table's last heel [rad] (0 if it has fewer than three);
    and the problem text. A table cut short is a recorded outcome: the rolls that reach its end are
    undetermined where the end lies below the roll limit (:func:`level2_verdict`)."""
    rows = []
    for c in crests:
        ds = gz_curve(offsets, kg, TABLE_HEELS_DEG, displacement=displacement, wave=WaveProfile(length, height, c))
        rows.append(ds["gz"].values)
    gz = np.array(rows)
    ok = np.all(np.isfinite(gz), axis=0)
    last = int(np.argmin(ok)) if not ok.all() else ok.size
    fine = np.arange(0.0, math.radians(TABLE_HEELS_DEG[-1]) + 1e-12, math.radians(FINE_HEEL_STEP_DEG))
    table = np.full((len(crests), fine.size), np.nan)
    if last < 3:
        where = "at any heel" if last == 0 else f"beyond {TABLE_HEELS_DEG[last - 1]:g} deg"
        return table, 0.0, f"no balance on the {height:.3g} m wave {where}: no GZ table for the roll"
    heels = np.radians(TABLE_HEELS_DEG[:last])
    problem = "none" if last == ok.size else f"GZ on the {height:.3g} m wave ends at {math.degrees(heels[-1]):g} deg (no balance beyond)"
    # odd in heel: spline through the mirrored points so that the curve is smooth through upright
    both = np.concatenate([-heels[:0:-1], heels])
    values = np.concatenate([-gz[:, last - 1:0:-1], gz[:, :last]], axis=1)
    inside = fine <= heels[-1] + 1e-12
    table[:, inside] = CubicSpline(both, values, axis=1)(fine[inside])
    return table, float(heels[-1]), problem


def level2_tables(ship: HullShip, constants: ParametricRollLevel2Constants | None = None, progress=None) -> Level2Tables:
    """GM on C1's wave cases and GZ on C2's effective waves for the ship's loading (the slow part)."""
    constants = constants or load_parametric_roll_level2_constants()
    lo = ship.loading
    statics = hydrostatics(lo.offsets, lo.kg, lo.draft, lo.displacement, lo.density)
    displacement = statics["displacement"]
    positions = int(round(1.0 / constants.crest_spacing))
    n_cases, n_seas = constants.case_weights.size, constants.sea_state_weights.size
    total = n_cases + n_seas
    case_gm, case_problems = np.empty((n_cases, positions)), []
    for i, (lam, h) in enumerate(zip(constants.case_wave_lengths, constants.case_wave_heights)):
        wave = gm_along_wave(lo.offsets, lo.kg, float(lam), float(h), positions, displacement=displacement,
                             density=lo.density)
        case_gm[i] = wave["gm"].values
        if wave.attrs["problems"] != "none":
            case_problems.append(f"wave case {i + 1}: {wave.attrs['problems']}")
        if progress is not None:
            progress(i + 1, total)
    length = lo.offsets.length
    heights = np.array([effective_wave_height(hs, tz, length, constants.effective_wave_factor)
                        for hs, tz in zip(constants.sea_state_heights, constants.sea_state_periods)])
    crests = lo.offsets.stations[0] + np.arange(positions) * length / positions
    tables, ends, problems = [], [], []
    for j, h in enumerate(heights):
        table, end, problem = _gz_on_wave_table(lo.offsets, lo.kg, displacement, length, float(h), crests)
        tables.append(table)
        ends.append(end)
        if problem != "none":
            problems.append(f"sea state {j + 1}: {problem}")
        if progress is not None:
            progress(n_cases + j + 1, total)
    return Level2Tables(kg=lo.kg, gm=statics["gm"], case_gm=case_gm, case_problems=tuple(case_problems),
                        heights=heights, gz=np.array(tables), heel_step=math.radians(FINE_HEEL_STEP_DEG),
                        table_problems=tuple(problems), table_end=np.array(ends))


def ikeda_roll_damping(ship: HullShip, omega: float, bilge_keel_length: float = 0.0, bilge_keel_breadth: float = 0.0):
    """(B1, B2, B3) [N m s/rad, N m s^2/rad^2, N m s^3/rad^3] of the simplified Ikeda damping at zero
    speed and ``omega`` (``shiproll.studies.damping.nonlinear_roll_damping``), the fit's largest
    relative error, and the inputs the method's ranges leave."""
    fit = nonlinear_roll_damping(ship.loading, omega, 0.0, bilge_keel_length, bilge_keel_breadth)
    return (fit["b1"], fit["b2"], fit["b3"]), fit["fit_error"], fit["outside"]


def speed_cases(service_speed: float, constants: ParametricRollLevel2Constants) -> list[tuple[str, float]]:
    """C2's (heading, speed [m/s]) cases: head seas at K V_S, zero speed, following seas at K V_S."""
    head = [("head", k * service_speed) for k in constants.speed_factors]
    return [*head, ("zero speed", 0.0), *[("following", v) for _, v in head]]


def _crest_rate(heading: str, speed: float, length: float) -> float:
    """d xi / dt [rad/s] of the wave of length ``length`` (lambda = L) met at ``speed`` (see the model)."""
    celerity = math.sqrt(GRAVITY * length / (2.0 * math.pi))
    velocity = celerity - speed if heading == "following" else -(celerity + speed)
    return 2.0 * math.pi * velocity / length


def level2_verdict(ship: HullShip, tables: Level2Tables, service_speed: float, *, kg: float | None = None,
                   bilge_keel_length: float = 0.0, bilge_keel_breadth: float = 0.0, sharp_bilge: bool = False,
                   damping_ratio: float | None = None, constants: ParametricRollLevel2Constants | None = None,
                   level1_constants: ParametricRollLevel1Constants | None = None) -> xr.Dataset:
    """C1, C2 and the verdict of the ship at ``kg`` (default the loading's) from ``tables``."""
    constants = constants or load_parametric_roll_level2_constants()
    level1_constants = level1_constants or load_parametric_roll_constants()
    lo = ship.loading
    kg = lo.kg if kg is None else float(kg)
    shift = kg - tables.kg
    at_kg = replace(ship, loading=replace(lo, kg=kg))
    rolling = roll_ship(at_kg)
    gm = tables.gm - shift
    if not (rolling.statically_stable and gm > 0):
        raise ShiprollInputError(f"kg: the Level 2 check needs GM > 0 upright; KG = {kg:g} m gives GM = {gm:.4g} m")
    omega_phi = rolling.natural_frequency
    roll_period = 2.0 * math.pi / omega_phi
    length = lo.offsets.length
    offsets = lo.offsets
    draft = hydrostatics(offsets, kg, lo.draft, lo.displacement, lo.density)["draft"]
    breadth = 2 * max(offsets.half_breadth(i, draft) for i in range(offsets.stations.size))
    cm = midship_coefficient(offsets, draft)
    area = 2.0 * bilge_keel_length * bilge_keel_breadth
    r_pr = level1_constants.standard_r_pr(cm, area, length, breadth, sharp_bilge)
    # C1: a wave case without a balance at some crest position is undetermined, never a C_i of 0 or 1
    case_gm = tables.case_gm - shift
    case_determined = np.all(np.isfinite(case_gm), axis=1)
    gm_mean = case_gm.mean(axis=1)
    delta_gm = 0.5 * (case_gm.max(axis=1) - case_gm.min(axis=1))
    lam = constants.case_wave_lengths
    with np.errstate(invalid="ignore"):
        v_pr = np.abs(2.0 * lam / roll_period * np.sqrt(gm_mean / gm) - np.sqrt(GRAVITY * lam / (2.0 * math.pi)))
        ratio = delta_gm / gm_mean
        safe = (gm_mean > 0) & ((ratio < r_pr) | (v_pr > service_speed))
    c1_case = np.where(case_determined, np.where(safe, 0.0, 1.0), np.nan)
    c1_bounds = _bounds(constants.case_weights, c1_case)
    # C2: damping, then every sea state x speed case in one batch
    if damping_ratio is None:
        (b1, b2, b3), fit_error, outside = ikeda_roll_damping(at_kg, omega_phi, bilge_keel_length, bilge_keel_breadth)
        damping_source = "simplified Ikeda (Kawahara et al. 2011) at omega_phi, linear + quadratic + cubic fit"
        if outside:
            warn(f"roll damping: the simplified Ikeda estimate is outside its fitted ranges ({', '.join(outside)}); "
                 "C2 rests on an extrapolated damping (give --roll-damping-ratio to set it)")
    else:
        b1 = 2.0 * damping_ratio * math.sqrt(rolling.total_inertia * rolling.roll_stiffness)
        b2 = b3 = fit_error = 0.0
        outside = ()
        damping_source = f"given: linear damping ratio {damping_ratio:g}"
    cases = speed_cases(service_speed, constants)
    n_seas = tables.heights.size
    fine_heels = np.arange(tables.gz.shape[2]) * tables.heel_step
    gz = tables.gz - shift * np.sin(fine_heels)
    harmonics = np.array([crest_harmonics(g) for g in gz])
    rates = np.array([_crest_rate(h, v, length) for h, v in cases])
    table_of = np.repeat(np.arange(n_seas), len(cases))
    xi_rate = np.tile(rates, n_seas)
    encounter_period = 2.0 * math.pi / np.abs(xi_rate)
    dt = np.minimum(encounter_period, roll_period) / STEPS_PER_PERIOD
    duration = constants.duration_roll_periods * roll_period
    steps = np.ceil(duration / dt).astype(np.int64)
    dt = duration / steps
    largest, capsized = largest_roll_batch(harmonics, tables.heel_step, table_of, xi_rate, rolling.total_inertia, b1, b2,
                                           b3, rolling.weight, constants.initial_heel, dt, steps)
    largest = largest.reshape(n_seas, len(cases))
    capsized = capsized.reshape(n_seas, len(cases))
    # a roll that leaves a GZ table cut short by a failed balance, below the roll limit, is undetermined;
    # one that leaves a complete table capsizes, one that leaves it past the limit exceeds the limit
    cut_short = tables.table_end < math.radians(TABLE_HEELS_DEG[-1]) - 1e-12
    roll_determined = ~(capsized & (cut_short[:, None] & (tables.table_end[:, None] <= constants.roll_limit)))
    exceeds = np.where(roll_determined, ((largest > constants.roll_limit) | capsized).astype(float), np.nan)
    c2_bounds = np.array([_bounds(constants.sea_state_weights, exceeds[:, k]) for k in range(len(cases))])
    c2_case = c2_bounds[:, 0]
    c2, c2_upper = (float(b) for b in c2_bounds.mean(axis=0))
    verdict, note = _verdict(c1_bounds, (c2, c2_upper), constants, bool(case_determined.all() and roll_determined.all()))
    undetermined = _undetermined_text(case_determined, roll_determined, tables, cases, constants)
    values = dict(b1=b1, b2=b2, b3=b3, bilge_keel_breadth=bilge_keel_breadth,
                  bilge_keel_length=bilge_keel_length, c1=c1_bounds[0], c1_upper=c1_bounds[1], c1_case=c1_case,
                  c2=c2, c2_upper=c2_upper, c2_case=c2_case, c2_case_upper=c2_bounds[:, 1], cases=cases,
                  case_determined=case_determined, damping_ratio=damping_ratio, damping_source=damping_source,
                  delta_gm=delta_gm, exceeds=exceeds, fit_error=fit_error, gm=gm, gm_mean=gm_mean, kg=kg,
                  largest=largest, outside=outside, r_pr=r_pr, rates=rates, ratio=ratio, roll_determined=roll_determined,
                  roll_period=roll_period, service_speed=service_speed, shift=shift, tables=tables,
                  undetermined=undetermined, v_pr=v_pr, verdict=verdict, verdict_note=note)
    return _dataset(values, ship, constants)


def _bounds(weights: np.ndarray, outcomes: np.ndarray) -> tuple[float, float]:
    """(lower, upper) of sum W_i C_i with C_i in {0, 1} known and NaN (undetermined) taken as 0, then as 1."""
    known = np.where(np.isfinite(outcomes), outcomes, 0.0)
    return float(weights @ known), float(weights @ np.where(np.isfinite(outcomes), outcomes, 1.0))


def _verdict(c1: tuple[float, float], c2: tuple[float, float], constants: ParametricRollLevel2Constants,
             every_case_determined: bool) -> tuple[str, str]:
    """The Level 2 verdict from C1 and C2 known within (lower, upper), and a line on whether the
    undetermined cases could change it. Not vulnerable when C1 <= R_PR1 or C2 <= R_PR2. (Which cases
    are undetermined is passed, not read from the bounds: a case of weight 0 leaves them equal.)"""
    def state(bounds, limit):
        lo, hi = bounds
        return "passes" if hi <= limit else "fails" if lo > limit else "open"

    s1, s2 = state(c1, constants.r_pr1), state(c2, constants.r_pr2)
    if "passes" in (s1, s2):
        verdict = "not vulnerable"
    elif s1 == s2 == "fails":
        verdict = "vulnerable"
    else:
        verdict = "undetermined"
    if every_case_determined:
        return verdict, "every case determined"
    parts = [f"C1 = {c1[0]:.4g} to {c1[1]:.4g} against R_PR1 = {constants.r_pr1:g}",
             f"C2 = {c2[0]:.4g} to {c2[1]:.4g} against R_PR2 = {constants.r_pr2:g}"]
    if verdict == "undetermined":
        return verdict, "the undetermined cases decide the verdict: " + "; ".join(parts)
    return verdict, "the undetermined cases cannot change the verdict: " + "; ".join(parts)


def _undetermined_text(case_determined, roll_determined, tables: Level2Tables, cases, constants) -> str:
    """Which cases are undetermined and why (one line; "none" if every case is determined)."""
    parts = []
    problems = {p.split(":")[0]: p for p in tables.case_problems}
    for i in np.flatnonzero(~case_determined):
        why = problems.get(f"wave case {i + 1}", f"wave case {i + 1}: no GM on the wave")
        parts.append(f"C1 {why} (weight {constants.case_weights[i]:.6g})")
    for j, k in zip(*np.nonzero(~roll_determined)):
        heading, speed = cases[k]
        parts.append(f"C2 sea state {j + 1} ({heading}{f' {speed / 0.5144444:.3g} kn' if speed else ''}): the roll reached "
                     f"the end of its GZ table at {math.degrees(tables.table_end[j]):g} deg, below the "
                     f"{math.degrees(constants.roll_limit):g} deg limit, where no balance on the wave was found beyond")
    return "; ".join(parts) or "none"


def _dataset(v: dict, ship: HullShip, constants: ParametricRollLevel2Constants) -> xr.Dataset:
    """The verdict's labelled Dataset from :func:`level2_verdict`'s numbers ``v`` (by their names there)."""
    def scalar(value, units, long_name):
        return ((), value, {"units": units, "long_name": long_name})

    case, sea, speed = ("wave_case",), ("sea_state",), ("speed_case",)
    data = {
        "c1": scalar(v["c1"], "1", "C1: weighted share of wave cases failing the GM conditions (undetermined cases "
                                   "counted as passing)"),
        "c1_upper": scalar(v["c1_upper"], "1", "C1 with the undetermined wave cases counted as failing"),
        "c2": scalar(v["c2"], "1", "C2: weighted share of sea states whose roll exceeds the limit, mean of the 7 cases "
                                   "(undetermined rolls counted as within the limit)"),
        "c2_upper": scalar(v["c2_upper"], "1", "C2 with the undetermined rolls counted as exceeding the limit"),
        "r_pr1": scalar(constants.r_pr1, "1", "limit R_PR1 of C1"),
        "r_pr2": scalar(constants.r_pr2, "1", "limit R_PR2 of C2"),
        **verdict_variables(v["verdict"], 2),
        "kg": scalar(v["kg"], "m", "height of G above the baseline"),
        "gm": scalar(v["gm"], "m", "calm-water GM"),
        "r_pr": scalar(v["r_pr"], "1", "standard R_PR (C1's limit of dGM / GM)"),
        "roll_period": scalar(v["roll_period"], "s", "natural roll period T_phi (inertia and calm GM)"),
        "service_speed": scalar(v["service_speed"], "m/s", "service speed V_S"),
        "roll_damping_linear": scalar(v["b1"], "N m s/rad", "roll damping B1"),
        "roll_damping_quadratic": scalar(v["b2"], "N m s^2/rad^2", "roll damping B2 (of phi' |phi'|)"),
        "roll_damping_cubic": scalar(v["b3"], "N m s^3/rad^3", "roll damping B3 (of phi'^3)"),
        "case_weight": (case, constants.case_weights, {"units": "1", "long_name": "weight W_i of the wave case"}),
        "case_wave_length": (case, constants.case_wave_lengths, {"units": "m", "long_name": "wave length lambda_i"}),
        "case_wave_height": (case, constants.case_wave_heights, {"units": "m", "long_name": "wave height H_i"}),
        "case_gm": (case, v["gm_mean"], {"units": "m", "long_name": "GM(H_i): mean GM on the wave"}),
        "case_delta_gm": (case, v["delta_gm"], {"units": "m", "long_name": "dGM(H_i): half the range of GM on the wave"}),
        "case_ratio": (case, v["ratio"], {"units": "1", "long_name": "dGM(H_i) / GM(H_i)"}),
        "case_v_pr": (case, v["v_pr"], {"units": "m/s", "long_name": "V_PRi: speed of parametric resonance"}),
        "case_c1": (case, v["c1_case"], {"units": "1", "long_name": "C_i of C1 (1: fails both conditions; NaN: "
                                                                    "undetermined, no balance on the wave)"}),
        "case_determined": (case, v["case_determined"], {"long_name": "GM found at every crest position of the wave case"}),
        "sea_weight": (sea, constants.sea_state_weights, {"units": "1", "long_name": "weight of the sea state"}),
        "significant_height": (sea, constants.sea_state_heights, {"units": "m", "long_name": "H_s of the sea state"}),
        "zero_crossing_period": (sea, constants.sea_state_periods, {"units": "s", "long_name": "T_z of the sea state"}),
        "effective_wave_height": (sea, v["tables"].heights, {"units": "m", "long_name": "h_eff: effective wave (lambda = L)"}),
        "speed": (speed, np.array([s for _, s in v["cases"]]), {"units": "m/s", "long_name": "ship speed of the case"}),
        "encounter_frequency": (speed, np.abs(v["rates"]), {"units": "rad/s", "long_name": "encounter frequency on lambda = L"}),
        "c2_case": (speed, v["c2_case"], {"units": "1", "long_name": "C2h / C2f of the speed case (undetermined "
                                                                     "rolls counted as within the limit)"}),
        "c2_case_upper": (speed, v["c2_case_upper"], {"units": "1", "long_name": "C2h / C2f with the undetermined rolls "
                                                                                 "counted as exceeding the limit"}),
        "largest_roll": (sea + speed, np.degrees(v["largest"]), {"units": "deg", "long_name": "largest roll angle (inf: capsize)"}),
        "exceeds": (sea + speed, v["exceeds"], {"units": "1", "long_name": "roll beyond the limit or capsize (1) or "
                                                                           "not (0); NaN: undetermined"}),
        "roll_determined": (sea + speed, v["roll_determined"], {"long_name": "the roll's outcome is known (it did not "
                                                                              "reach the end of a GZ table cut short)"}),
    }
    coords = {"wave_case": np.arange(1, constants.case_weights.size + 1),
              "sea_state": np.arange(1, constants.sea_state_weights.size + 1),
              "speed_case": [f"{h} {s / 0.5144444:.3g} kn" if s else h for h, s in v["cases"]]}
    problems = list(v["tables"].case_problems) + list(v["tables"].table_problems)
    return xr.Dataset(data, coords=coords, attrs={
        **provenance("sgisc_parametric_roll_level2", {"ship": ship.name, "hull": str(ship.hull_file), "kg": v["kg"],
                                                      "service_speed": v["service_speed"],
                                                      "bilge_keel_length": v["bilge_keel_length"],
                                                      "bilge_keel_breadth": v["bilge_keel_breadth"],
                                                      "damping_ratio": v["damping_ratio"]},
                     {"constants_file": constants.path, "steps_per_period": STEPS_PER_PERIOD,
                      "fine_heel_step_deg": FINE_HEEL_STEP_DEG}),
        "criteria": f"{constants.document}, Level 2",
        "constants_checked_against_the_circular": _provenance_of_constants(constants),
        **{f"source_{k}": s for k, s in constants.sources.items()},
        "roll_damping": v["damping_source"],
        "roll_damping_fit_error": v["fit_error"],
        "ikeda_outside_ranges": ", ".join(v["outside"]) or "none",
        "kg_shift_from_tables": v["shift"],
        "problems": "; ".join(problems) or "none",
        "undetermined": v["undetermined"],
        "verdict_note": v["verdict_note"],
    })


def _provenance_of_constants(constants: ParametricRollLevel2Constants) -> str:
    """One line: which constants were checked against the circular, which come from the secondary
    sources, and which are shiproll's own stand-ins or choices (their source says so)."""
    if all(constants.checked.values()):
        return "yes"
    unchecked = [k for k, c in constants.checked.items() if not c]
    own = [k for k in unchecked if constants.sources[k].startswith("shiproll's")]
    users = [k for k in unchecked if constants.sources[k].startswith("the user's")]
    quoted = [k for k in unchecked if k not in own and k not in users]
    parts = [f"{', '.join(quoted)} taken from {constants.secondary}"] if quoted else []
    if own:
        parts.append(f"{', '.join(own)} shiproll's own (not the circular's; see their sources)")
    parts += [f"{k} from {constants.sources[k]}" for k in users]
    return "no: " + "; ".join(parts)


def parametric_roll_level2(ship: HullShip, service_speed: float, *, bilge_keel_length: float = 0.0,
                           bilge_keel_breadth: float = 0.0, sharp_bilge: bool = False, damping_ratio: float | None = None,
                           constants: ParametricRollLevel2Constants | None = None,
                           level1_constants: ParametricRollLevel1Constants | None = None, progress=None) -> xr.Dataset:
    """The Level 2 parametric-roll check (MSC.1/Circ.1627) of a ship whose [ship] names its hull.

    Parameters
    ----------
    ship : HullShip
        The ship: hull, loading (KG, displacement or draft) and roll inertia.
    service_speed : float
        V_S [m/s] (> 0).
    bilge_keel_length, bilge_keel_breadth : float
        l_BK, b_BK [m] of each of the two keels (both 0 for none): R_PR and the Ikeda damping.
    sharp_bilge : bool
        R_PR takes its fixed value.
    damping_ratio : float or None
        A linear roll damping ratio to use instead of the Ikeda estimate.
    constants, level1_constants : or None
        Default: the bundled data file.
    progress : callable or None
        ``progress(done, total)`` over the waves.

    Returns
    -------
    xarray.Dataset
        0-d c1, c2, r_pr1, r_pr2, vulnerable and the ship's numbers; per ``wave_case`` C1's table;
        per ``sea_state`` x ``speed_case`` C2's largest roll angles; attrs: constants and sources.
    """
    _check_inputs(ship, service_speed, bilge_keel_length, bilge_keel_breadth, damping_ratio)
    constants = constants or load_parametric_roll_level2_constants()
    tables = level2_tables(ship, constants, progress)
    return level2_verdict(ship, tables, service_speed, bilge_keel_length=bilge_keel_length,
                          bilge_keel_breadth=bilge_keel_breadth, sharp_bilge=sharp_bilge, damping_ratio=damping_ratio,
                          constants=constants, level1_constants=level1_constants)


def level2_against_kg(ship: HullShip, kgs, service_speed: float, *, bilge_keel_length: float = 0.0,
                      bilge_keel_breadth: float = 0.0, sharp_bilge: bool = False, damping_ratio: float | None = None,
                      constants: ParametricRollLevel2Constants | None = None, tables: Level2Tables | None = None,
                      progress=None) -> xr.Dataset:
    """C1, C2 and the Level 2 verdict over KG [m] (the wave tables once, at the loading's KG, shifted;
    ``tables`` if already computed), and the lowest KG at which the loading is vulnerable
    (``critical_kg`` in attrs, the first KG of the sweep that is; NaN if none). A KG with GM <= 0 is
    left NaN."""
    _check_inputs(ship, service_speed, bilge_keel_length, bilge_keel_breadth, damping_ratio)
    kgs = np.asarray(kgs, dtype=float)
    if kgs.ndim != 1 or kgs.size < 2 or np.any(np.diff(kgs) <= 0):
        raise ShiprollInputError(f"kgs: expected at least 2 increasing heights of G [m], received {kgs.tolist()}")
    constants = constants or load_parametric_roll_level2_constants()
    tables = tables or level2_tables(ship, constants, progress)
    c1, c1_upper, c2, c2_upper, vulnerable = (np.full(kgs.size, np.nan) for _ in range(5))
    with warnings.catch_warnings(record=True) as caught:  # the same warning at every KG: said once below
        warnings.simplefilter("always")
        for i, kg in enumerate(kgs):
            try:
                ds = level2_verdict(ship, tables, service_speed, kg=float(kg), bilge_keel_length=bilge_keel_length,
                                    bilge_keel_breadth=bilge_keel_breadth, sharp_bilge=sharp_bilge,
                                    damping_ratio=damping_ratio, constants=constants)
            except ShiprollInputError:
                continue  # GM <= 0 at this KG
            c1[i], c1_upper[i], c2[i], c2_upper[i] = (float(ds[k]) for k in ("c1", "c1_upper", "c2", "c2_upper"))
            vulnerable[i] = float(ds["vulnerable"])
    for message in dict.fromkeys(str(w.message) for w in caught):
        warn(message)
    hits = np.flatnonzero(vulnerable == 1.0)
    open_kgs = kgs[vulnerable == -1.0]
    kg_coord = coordinate(kgs, "kg", "height of G above the baseline", "m")
    return xr.Dataset(
        {"c1": ("kg", c1, {"units": "1", "long_name": "C1 (undetermined wave cases counted as passing)"}),
         "c1_upper": ("kg", c1_upper, {"units": "1", "long_name": "C1 with the undetermined wave cases counted as failing"}),
         "c2": ("kg", c2, {"units": "1", "long_name": "C2 (undetermined rolls counted as within the limit)"}),
         "c2_upper": ("kg", c2_upper, {"units": "1", "long_name": "C2 with the undetermined rolls counted as exceeding"}),
         "vulnerable": ("kg", vulnerable, {"units": "1", "long_name": "vulnerable at Level 2 (1) or not (0); -1 "
                                                                      "undetermined; NaN where GM <= 0"})},
        coords={"kg": kg_coord},
        attrs={**provenance("sgisc_parametric_roll_level2_against_kg",
                            {"ship": ship.name, "service_speed": service_speed, "damping_ratio": damping_ratio},
                            {"constants_file": constants.path}),
               "criteria": f"{constants.document}, Level 2", "r_pr1": constants.r_pr1, "r_pr2": constants.r_pr2,
               "critical_kg": float(kgs[hits[0]]) if hits.size else math.nan,
               "critical_kg_note": _critical_kg_note(kgs, vulnerable, hits),
               "undetermined_kgs": ", ".join(f"{k:g} m" for k in open_kgs) or "none",
               "tables_kg": tables.kg})


def _critical_kg_note(kgs, vulnerable, hits) -> str:
    """Whether the critical KG (the first vulnerable one of the sweep) is certain: an undetermined KG
    before it may be vulnerable already, so that the critical KG is then only an upper bound."""
    before = kgs[: hits[0] if hits.size else kgs.size][vulnerable[: hits[0] if hits.size else kgs.size] == -1.0]
    if not before.size:
        return "every KG before it determined" if hits.size else "no KG of the sweep vulnerable, none undetermined"
    kgs_text = ", ".join(f"{k:g} m" for k in before)
    if hits.size:
        return f"at most this: the undetermined KG {kgs_text} before it may be vulnerable"
    return f"no KG of the sweep shown vulnerable; the undetermined KG {kgs_text} may be"


def _check_inputs(ship, service_speed, bilge_keel_length, bilge_keel_breadth, damping_ratio) -> None:
    if not isinstance(ship, HullShip):
        raise ShiprollInputError("the Level 2 check needs a ship whose [ship] names its hull (a study file or preset)")
    if not (math.isfinite(service_speed) and service_speed > 0):
        raise ShiprollInputError(f"service_speed: expected a speed > 0 m/s, received {service_speed!r}")
    for name, value in (("bilge_keel_length", bilge_keel_length), ("bilge_keel_breadth", bilge_keel_breadth)):
        if not (math.isfinite(value) and value >= 0):
            raise ShiprollInputError(f"{name}: expected a length >= 0 m, received {value!r}")
    if (bilge_keel_length > 0) != (bilge_keel_breadth > 0):
        raise ShiprollInputError("bilge keels: give both the length and the breadth of each keel, or neither")
    if bilge_keel_length > ship.loading.offsets.length:
        raise ShiprollInputError(f"bilge_keel_length: expected at most the ship's length {ship.loading.offsets.length:g} m, "
                                 f"received {bilge_keel_length!r}")
    if damping_ratio is not None and not (math.isfinite(damping_ratio) and 0 < damping_ratio < 1):
        raise ShiprollInputError(f"damping_ratio: expected 0 < zeta < 1, received {damping_ratio!r}")
