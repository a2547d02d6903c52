"""IMO second-generation intact stability criteria (MSC.1/Circ.1627, 2020): the Level 1 vulnerability
check for parametric rolling of a hull loading.

A loading is not vulnerable at Level 1 when dGM1 / GM <= R_PR, with GM the calm-water metacentric
height of the loading and dGM1 the amplitude of the GM variation on a wave as long as the ship
(lambda = L) and S_W L high. dGM1 comes from one of two routes, chosen by the criteria's rule on the
hull's reserve volume above the waterline:

- simplified: dGM1 = (I_H - I_L) / (2 V), the transverse second moments of the waterplanes at the
  drafts d_H = d + min(D - d, L S_W / 2) and d_L = d - min(d - 0.25 d_full, L S_W / 2), where
  (V_D - V) / (A_W (D - d)) >= 1 (the sides above the waterline do not close in);
- alternative: dGM1 = (GM_max - GM_min) / 2 over the crest positions every 0.1 L of the wave,
  sinkage and trim balanced at each (``shiproll.studies.hull.gm_along_wave``).

R_PR follows from the midship coefficient and the bilge-keel area. The constants and their
sources are in ``shiproll/data/sgisc_parametric_roll.toml`` (``shiproll.descriptions.sgisc``);
they are recorded in the result's attrs. Frame and signs: those of ``shiproll.models.hydrostatics``
(x forward from the aft perpendicular, z up from the baseline); heights and drafts above the
baseline [m].
"""

import math

import numpy as np
import xarray as xr

from shiproll.descriptions.constants import SEA_WATER_DENSITY
from shiproll.descriptions.hull import HullOffsets
from shiproll.descriptions.sgisc import ParametricRollLevel1Constants, load_parametric_roll_constants
from shiproll.errors import ShiprollInputError
from shiproll.models.hydrostatics import HullGeometry, hydrostatics
from shiproll.studies.hull import gm_along_wave
from shiproll.studies.provenance import provenance

ROUTES = ("auto", "simplified", "alternative")
VERDICT_FLAGS = {"not vulnerable": 0, "vulnerable": 1, "undetermined": -1}  # the int8 ``vulnerable`` flag of a check


def verdict_variables(verdict: str, level: int) -> dict:
    """``verdict`` (text) and ``vulnerable`` (int8 flag, CF flag_values / flag_meanings: 1 vulnerable,
    0 not, -1 undetermined: the cases that could not be computed decide it) of a check's Dataset."""
    return {
        "verdict": ((), verdict, {"long_name": f"Level {level} verdict: vulnerable, not vulnerable, or undetermined "
                                               "(the cases that could not be computed decide it)"}),
        "vulnerable": ((), np.int8(VERDICT_FLAGS[verdict]),
                       {"long_name": f"vulnerable at Level {level}: 1 yes, 0 no, -1 undetermined",
                        "flag_values": np.array(list(VERDICT_FLAGS.values()), dtype=np.int8),
                        "flag_meanings": " ".join(k.replace(" ", "_") for k in VERDICT_FLAGS)}),
    }

VARIABLES = {  # name: (units, long name)
    "delta_gm1": ("m", "Level 1 amplitude of the GM variation dGM1"),
    "gm": ("m", "calm-water GM of the loading"),
    "ratio": ("1", "dGM1 / GM"),
    "r_pr": ("1", "standard R_PR (limit of dGM1 / GM)"),
    "length": ("m", "ship length L (the stations' span)"),
    "breadth": ("m", "moulded breadth B (widest waterline at the draft)"),
    "draft": ("m", "draft d of the loading"),
    "depth": ("m", "moulded depth D (lowest deck edge)"),
    "full_load_draft": ("m", "draft at full load d_full"),
    "d_h": ("m", "higher draft d_H"),
    "d_l": ("m", "lower draft d_L"),
    "i_h": ("m^4", "transverse second moment of the waterplane at d_H"),
    "i_l": ("m^4", "transverse second moment of the waterplane at d_L"),
    "volume": ("m^3", "volume of displacement V at the draft"),
    "reserve_ratio": ("1", "(V_D - V) / (A_W (D - d)), the simplified route's condition"),
    "gm_max": ("m", "largest GM on the wave (alternative route; NaN on the simplified one)"),
    "gm_min": ("m", "smallest GM on the wave (alternative route; NaN on the simplified one)"),
    "midship_coefficient": ("1", "midship coefficient C_m at the draft"),
    "bilge_keel_area": ("m^2", "total overall area of the bilge keels A_k"),
    "wave_length": ("m", "Level 1 wave length lambda"),
    "wave_height": ("m", "Level 1 wave height S_W L"),
}


def midship_coefficient(offsets: HullOffsets, draft: float) -> float:
    """C_m = A_M / (B_M T_M): immersed area of the section amidships (x = L/2 from the first station,
    interpolated between stations) over its waterline breadth times its draft above its keel."""
    geom = HullGeometry(offsets)
    x_mid = offsets.stations[0] + offsets.length / 2
    area, _, _ = geom.section_properties(np.full(geom.x.shape, float(draft)), 0.0)
    breadth = 2 * np.array([offsets.half_breadth(i, draft) for i in range(geom.x.size)])
    keel = np.array([z[0] for z, _ in offsets.sections])
    denominator = np.interp(x_mid, geom.x, breadth) * (draft - np.interp(x_mid, geom.x, keel))
    if not denominator > 0:
        raise ShiprollInputError(f"{offsets.name}: no midship section below the draft {draft:g} m for C_m")
    return float(np.interp(x_mid, geom.x, area) / denominator)


def level1_drafts(draft: float, depth: float, length: float, full_load_draft: float,
                  constants: ParametricRollLevel1Constants) -> tuple[float, float]:
    """(d_H, d_L) = (d + min(D - d, L S_W / 2), d - min(d - 0.25 d_full, L S_W / 2)) (MSC.1/Circ.1627,
    Level 1 parametric rolling; the fractions are those of the data file)."""
    half_height = constants.draft_change_fraction * length * constants.wave_steepness
    return (draft + min(depth - draft, half_height),
            draft - min(draft - constants.full_load_draft_fraction * full_load_draft, half_height))


def parametric_roll_level1(offsets: HullOffsets, kg: float, draft: float | None = None, displacement: float | None = None,
                           density: float = SEA_WATER_DENSITY, bilge_keel_area: float = 0.0, sharp_bilge: bool = False,
                           midship_coefficient_value: float | None = None, full_load_draft: float | None = None,
                           route: str = "auto", constants: ParametricRollLevel1Constants | None = None,
                           progress=None) -> xr.Dataset:
    """The Level 1 parametric-roll check (MSC.1/Circ.1627) of a hull at a loading.

    Parameters
    ----------
    offsets : HullOffsets
        The hull (offsets; its stations' span is L, its lowest deck edge D).
    kg : float
        Height of G above the baseline [m].
    draft, displacement : float
        Give one: draft [m] or mass displacement [kg] of the loading (upright, even keel).
    density : float
        Water density [kg/m^3].
    bilge_keel_area : float
        Total overall area A_k of the bilge keels [m^2] (both sides), 0 for none.
    sharp_bilge : bool
        The ship has a sharp bilge (R_PR takes its fixed value).
    midship_coefficient_value : float or None
        C_m in (0, 1]; default: from the offsets at the draft (:func:`midship_coefficient`).
    full_load_draft : float or None
        d_full [m], 0 < d_full <= D; default: the loading's draft (recorded in attrs ``notes``).
    route : {"auto", "simplified", "alternative"}
        "auto" takes the criteria's rule; "alternative" may be asked for always; "simplified" only
        where the rule allows it.
    constants : ParametricRollLevel1Constants or None
        Default: the bundled data file.
    progress : callable or None
        ``progress(done, total)`` over the crest positions of the alternative route.

    Returns
    -------
    xarray.Dataset
        0-d variables of :data:`VARIABLES` and ``method`` ("simplified" or "alternative") and
        ``vulnerable`` (dGM1 / GM > R_PR); attrs: the constants with their sources, the notes and
        the problems of the wave balance (if any), provenance.
    """
    constants = constants or load_parametric_roll_constants()
    if route not in ROUTES:
        raise ShiprollInputError(f"route: expected one of {', '.join(ROUTES)}, received {route!r}")
    if not isinstance(offsets, HullOffsets):
        raise ShiprollInputError(f"{getattr(offsets, 'name', 'hull')}: the Level 1 check needs offsets (CSV, [hull] "
                                 "TOML or preset), not a mesh")
    if not (math.isfinite(bilge_keel_area) and bilge_keel_area >= 0):
        raise ShiprollInputError(f"bilge_keel_area: expected a number >= 0 m^2, received {bilge_keel_area!r}")
    base = hydrostatics(offsets, kg, draft, displacement, density)
    d, volume, gm = base["draft"], base["volume"], base["gm"]
    if not gm > 0:
        raise ShiprollInputError(f"kg: the Level 1 check needs GM > 0 upright; KG = {kg:g} m gives GM = {gm:.4g} m")
    geom = HullGeometry(offsets)
    length, depth = offsets.length, offsets.depth
    breadth = 2 * max(offsets.half_breadth(i, d) for i in range(geom.x.size))
    notes = []
    if full_load_draft is None:
        full_load_draft = d
        notes.append("the full-load draft d_full was not given: taken as the loading's draft")
    elif not (math.isfinite(full_load_draft) and 0 < full_load_draft <= depth):
        raise ShiprollInputError(f"full_load_draft: expected 0 < d_full <= depth {depth:g} m, received {full_load_draft!r}")
    if not d > constants.full_load_draft_fraction * full_load_draft:
        raise ShiprollInputError(f"full_load_draft: expected d_full < d / {constants.full_load_draft_fraction:g} = "
                                 f"{d / constants.full_load_draft_fraction:.4g} m (the draft is {d:.4g} m), "
                                 f"received {full_load_draft!r}")
    if midship_coefficient_value is None:
        cm = midship_coefficient(offsets, d)
    elif math.isfinite(midship_coefficient_value) and 0 < midship_coefficient_value <= 1:
        cm = float(midship_coefficient_value)
    else:
        raise ShiprollInputError(f"midship_coefficient: expected 0 < C_m <= 1, received {midship_coefficient_value!r}")
    if not bilge_keel_area < length * breadth:
        raise ShiprollInputError(f"bilge_keel_area: expected less than L B = {length * breadth:.4g} m^2, received "
                                 f"{bilge_keel_area!r}")
    d_h, d_l = level1_drafts(d, depth, length, full_load_draft, constants)
    i_h, i_l = geom.waterplane(d_h)[2], geom.waterplane(d_l)[2]
    reserve = (geom.immersion(depth).volume - volume) / (base["waterplane_area"] * (depth - d))
    # a wall-sided hull meets the condition with equality: rounding must not turn it away
    simplified_allowed = reserve >= constants.simplified_route_reserve_ratio * (1.0 - 1e-9)
    if route == "simplified" and not simplified_allowed:
        raise ShiprollInputError(f"route: the simplified route needs (V_D - V) / (A_W (D - d)) >= "
                                 f"{constants.simplified_route_reserve_ratio:g}; this loading has {reserve:.4g}: use "
                                 "'alternative' or 'auto'")
    method = "simplified" if route == "simplified" or (route == "auto" and simplified_allowed) else "alternative"
    wave_length = constants.wave_length_ratio * length
    wave_height = constants.wave_steepness * length
    gm_max = gm_min = math.nan
    problems = "none"
    complete = True
    if method == "simplified":
        delta_gm1 = (i_h - i_l) / (2.0 * volume)
    else:
        positions = int(round(constants.wave_length_ratio / constants.crest_spacing))
        wave = gm_along_wave(offsets, kg, wave_length, wave_height, positions, draft=d, density=density,
                             progress=progress)
        found = np.isfinite(wave["gm"].values)
        complete, problems = bool(found.all()), wave.attrs["problems"]
        if found.any():  # over the crest positions with a balance: the half range can only grow with the others
            gm_max, gm_min = (float(f(wave["gm"].values[found])) for f in (np.max, np.min))
        delta_gm1 = 0.5 * (gm_max - gm_min)
    r_pr = constants.standard_r_pr(cm, bilge_keel_area, length, breadth, sharp_bilge)
    ratio = delta_gm1 / gm
    # where crest positions have no balance, dGM1 over the others is a lower bound: above R_PR it shows
    # the loading vulnerable; below it, the missing positions decide (undetermined, problems says why)
    verdict = "vulnerable" if ratio > r_pr else "not vulnerable" if complete else "undetermined"
    values = {"delta_gm1": delta_gm1, "gm": gm, "ratio": ratio, "r_pr": r_pr, "length": length, "breadth": breadth,
              "draft": d, "depth": depth, "full_load_draft": full_load_draft, "d_h": d_h, "d_l": d_l, "i_h": i_h,
              "i_l": i_l, "volume": volume, "reserve_ratio": reserve, "gm_max": gm_max, "gm_min": gm_min,
              "midship_coefficient": cm, "bilge_keel_area": bilge_keel_area, "wave_length": wave_length,
              "wave_height": wave_height}
    data = {k: ((), float(v), {"units": VARIABLES[k][0], "long_name": VARIABLES[k][1]}) for k, v in values.items()}
    data["method"] = ((), method, {"long_name": "route of dGM1: simplified (waterplane inertias) or alternative "
                                                "(GM on the wave)"})
    data.update(verdict_variables(verdict, 1))
    sources = {f"source_{k}": v for k, v in constants.sources.items()}
    return xr.Dataset(data, attrs={
        **provenance("sgisc_parametric_roll_level1",
                     {"hull": offsets.name, "kg": kg, "draft": draft, "displacement": displacement, "density": density,
                      "bilge_keel_area": bilge_keel_area, "sharp_bilge": sharp_bilge,
                      "midship_coefficient": midship_coefficient_value, "full_load_draft": full_load_draft,
                      "route": route},
                     {"constants_file": constants.path, "crest_positions": round(1 / constants.crest_spacing)}),
        "criteria": f"{constants.document}, Level 1",
        "constants_checked_against_the_circular": "yes" if all(constants.checked.values()) else
        "no: " + ", ".join(k for k, v in constants.checked.items() if not v) + " taken from " + constants.secondary,
        **sources,
        "sharp_bilge": int(sharp_bilge),
        "notes": "; ".join(notes) or "none",
        "problems": problems,
    })


def level1_against_kg(offsets: HullOffsets, kgs, draft: float | None = None, displacement: float | None = None,
                      density: float = SEA_WATER_DENSITY, bilge_keel_area: float = 0.0, sharp_bilge: bool = False,
                      midship_coefficient_value: float | None = None, full_load_draft: float | None = None,
                      constants: ParametricRollLevel1Constants | None = None) -> xr.Dataset:
    """The Level 1 verdict of one loading's hull and displacement as KG [m] varies, on both routes of
    dGM1 (the simplified one where the reserve-volume rule allows it), and the KG at which the
    loading becomes vulnerable on each (``critical_kg_<route>`` in attrs, linear between the KGs;
    NaN if it does not change on the range). A KG with GM <= 0 is left NaN (no Level 1 check there)."""
    kgs = np.asarray(kgs, float)
    if kgs.ndim != 1 or kgs.size < 2 or np.any(np.diff(kgs) <= 0):
        raise ShiprollInputError(f"kgs: expected at least 2 increasing heights of G [m], received {kgs.tolist()}")
    constants = constants or load_parametric_roll_constants()
    routes = ("simplified", "alternative")
    fields = ("ratio", "r_pr", "delta_gm1", "gm")
    values = {f: np.full((len(routes), kgs.size), np.nan) for f in fields}
    flags = np.full((len(routes), kgs.size), np.nan)
    usable = {}
    for r, route in enumerate(routes):
        for i, kg in enumerate(kgs):
            try:
                ds = parametric_roll_level1(offsets, float(kg), draft, displacement, density, bilge_keel_area, sharp_bilge,
                                            midship_coefficient_value, full_load_draft, route, constants)
            except ShiprollInputError as exc:
                if "route" in str(exc).split(":")[0]:  # the simplified route ruled out for this hull
                    usable[route] = str(exc)
                    break
                continue  # GM <= 0 at this KG
            for f in fields:
                values[f][r, i] = float(ds[f])
            flags[r, i] = float(ds["vulnerable"])
    vulnerable = flags
    attrs = {}
    for r, route in enumerate(routes):
        attrs[f"undetermined_kgs_{route}"] = ", ".join(f"{k:g} m" for k in kgs[flags[r] == -1.0]) or "none"
        excess = np.where(flags[r] == -1.0, np.nan, values["ratio"][r] - values["r_pr"][r])  # undetermined: no crossing
        cross = np.flatnonzero((excess[:-1] <= 0) & (excess[1:] > 0))
        attrs[f"critical_kg_{route}"] = (float(kgs[cross[0]] + (kgs[cross[0] + 1] - kgs[cross[0]]) * -excess[cross[0]]
                                               / (excess[cross[0] + 1] - excess[cross[0]])) if cross.size else math.nan)
        attrs[f"route_{route}"] = usable.get(route, "applies")
    dims = ("route", "kg")
    data = {f: (dims, values[f], {"units": VARIABLES[f][0], "long_name": VARIABLES[f][1]}) for f in fields}
    data["vulnerable"] = (dims, vulnerable, {"long_name": "vulnerable at Level 1 (1) or not (0); -1 undetermined; NaN "
                                                          "where GM <= 0", "units": "1"})
    from shiproll.studies.provenance import coordinate

    return xr.Dataset(data, coords={"route": list(routes), "kg": coordinate(kgs, "kg", "height of G above the baseline", "m")},
                      attrs={**provenance("sgisc_parametric_roll_level1_against_kg",
                                          {"hull": offsets.name, "draft": draft, "displacement": displacement,
                                           "bilge_keel_area": bilge_keel_area, "sharp_bilge": sharp_bilge},
                                          {"constants_file": constants.path}),
                             "criteria": f"{constants.document}, Level 1", **attrs})
