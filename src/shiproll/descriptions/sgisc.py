"""The regulatory constants of the IMO second-generation parametric-roll Level 1 and Level 2 checks
(MSC.1/Circ.1627, 2020), read from ``shiproll/data/sgisc_parametric_roll.toml`` where each has its
source; plain numbers, checked when read."""

import math
from dataclasses import dataclass
from importlib.resources import files
from pathlib import Path

import numpy as np

from shiproll.descriptions._checks import number
from shiproll.descriptions._input_files import read_toml
from shiproll.errors import ShiprollInputError

SCALARS = ("wave_steepness", "wave_length_ratio", "draft_change_fraction", "full_load_draft_fraction",
           "simplified_route_reserve_ratio", "crest_spacing")
LEVEL2_TABLES = ("level2_limits", "level2_wave_cases", "level2_crest_spacing", "level2_sea_states",
                 "level2_effective_wave", "level2_speed_factors", "level2_roll_limit", "level2_roll_simulation")
R_PR_KEYS = ("sharp_bilge", "base", "full_slope", "ramp_slope", "ramp_intercept", "cm_upper", "cm_lower", "area_ratio_max")


def default_constants_path() -> Path:
    return Path(str(files("shiproll") / "data" / "sgisc_parametric_roll.toml"))


@dataclass(frozen=True)
class ParametricRollLevel1Constants:
    """Level 1 constants (MSC.1/Circ.1627, parametric rolling; values and sources in the data file).

    Attributes
    ----------
    wave_steepness : float
        S_W: the Level 1 wave is H = S_W L high.
    wave_length_ratio : float
        lambda / L of the Level 1 wave.
    draft_change_fraction : float
        f in delta d_H = min(D - d, f L S_W), delta d_L = min(d - f_full d_full, f L S_W).
    full_load_draft_fraction : float
        f_full in delta d_L.
    simplified_route_reserve_ratio : float
        The simplified route applies where (V_D - V) / (A_W (D - d)) >= this.
    crest_spacing : float
        Crest positions of the alternative route, as a fraction of L.
    r_pr : dict
        The R_PR formula's constants (keys of :data:`R_PR_KEYS`).
    sources : dict
        Constant name -> its source text; ``checked`` name -> whether it was checked against the
        circular's text.
    """

    wave_steepness: float
    wave_length_ratio: float
    draft_change_fraction: float
    full_load_draft_fraction: float
    simplified_route_reserve_ratio: float
    crest_spacing: float
    r_pr: dict
    sources: dict
    checked: dict
    document: str
    secondary: str
    path: str

    def standard_r_pr(self, midship_coefficient: float, bilge_keel_area: float, length: float, breadth: float,
                      sharp_bilge: bool = False) -> float:
        """R_PR of MSC.1/Circ.1627 (Level 1, parametric rolling) from C_m and the bilge-keel area A_k [m^2]:
        1.87 for a sharp bilge, else 0.17 + c(C_m) min(100 A_k / (L B), 4) with c = 0.425 for C_m >= 0.96,
        10.625 C_m - 9.775 for 0.94 < C_m < 0.96, 0 for C_m <= 0.94 (the numbers are those of the data file)."""
        k = self.r_pr
        if sharp_bilge:
            return k["sharp_bilge"]
        x = min(100.0 * bilge_keel_area / (length * breadth), k["area_ratio_max"])
        if midship_coefficient >= k["cm_upper"]:
            slope = k["full_slope"]
        elif midship_coefficient > k["cm_lower"]:
            slope = k["ramp_slope"] * midship_coefficient + k["ramp_intercept"]
        else:
            slope = 0.0
        return k["base"] + slope * x


def _entry(table, key: str, source: str):
    if not isinstance(table, dict):
        raise ShiprollInputError(f"{source}: [{key}]: expected a table with value, checked and source, received {table!r}")
    for field in ("checked", "source"):
        if field not in table:
            raise ShiprollInputError(f"{source}: [{key}]: missing key {field!r}")
    if not isinstance(table["checked"], bool):
        raise ShiprollInputError(f"{source}: [{key}] checked: expected true or false, received {table['checked']!r}")
    if not isinstance(table["source"], str) or not table["source"].strip():
        raise ShiprollInputError(f"{source}: [{key}] source: expected the text naming the source, received {table['source']!r}")
    return table


def _read(path: Path) -> dict:
    """The data file's TOML, with its [source] table checked."""
    data = read_toml(path)
    head = data.get("source")
    if not isinstance(head, dict) or not isinstance(head.get("document"), str):
        raise ShiprollInputError(f"{path}: [source] document: expected the text naming the criteria, received {head!r}")
    return data


def load_parametric_roll_constants(path=None) -> ParametricRollLevel1Constants:
    """The Level 1 constants from ``path`` (default: the bundled data file), each checked."""
    path = Path(path) if path is not None else default_constants_path()
    data = _read(path)
    src = str(path)
    head = data["source"]
    values, sources, checked = {}, {}, {}
    for key in SCALARS:
        table = _entry(data.get(key), key, src)
        if "value" not in table:
            raise ShiprollInputError(f"{src}: [{key}]: missing key 'value'")
        values[key] = number(table["value"], f"[{key}] value", src, gt=0)
        sources[key], checked[key] = table["source"], table["checked"]
    table = _entry(data.get("r_pr"), "r_pr", src)
    r_pr = {}
    for key in R_PR_KEYS:
        if key not in table:
            raise ShiprollInputError(f"{src}: [r_pr]: missing key {key!r}")
        r_pr[key] = number(table[key], f"[r_pr] {key}", src)
    if not 0 < r_pr["cm_lower"] < r_pr["cm_upper"] <= 1:
        raise ShiprollInputError(f"{src}: [r_pr] cm_lower, cm_upper: expected 0 < cm_lower < cm_upper <= 1, received "
                                 f"{r_pr['cm_lower']!r}, {r_pr['cm_upper']!r}")
    sources["r_pr"], checked["r_pr"] = table["source"], table["checked"]
    if not 0 < values["crest_spacing"] <= 0.25:
        raise ShiprollInputError(f"{src}: [crest_spacing] value: expected a fraction of L in (0, 0.25], "
                                 f"received {values['crest_spacing']!r}")
    return ParametricRollLevel1Constants(**values, r_pr=r_pr, sources=sources, checked=checked,
                                         document=head["document"], secondary=str(head.get("secondary", "")), path=src)


@dataclass(frozen=True)
class ParametricRollLevel2Constants:
    """Level 2 constants (MSC.1/Circ.1627, parametric rolling; values and sources in the data file).

    Attributes
    ----------
    r_pr1, r_pr2 : float
        Limits of C1 and C2.
    case_weights, case_wave_lengths, case_wave_heights : numpy.ndarray
        C1's wave cases: W_i [-], lambda_i [m], H_i [m].
    crest_spacing : float
        Crest positions of C1's GM on the wave (fraction of lambda_i) and of C2's GZ (of L).
    sea_state_heights, sea_state_periods, sea_state_weights : numpy.ndarray
        C2's sea states: H_s [m], T_z [s], weight [-].
    effective_wave_factor : float
        h_eff = factor sqrt(m0 of the effective-wave spectrum).
    speed_factors : tuple
        K of the speeds K V_S of C2.
    roll_limit : float
        C2's roll angle limit [rad].
    initial_heel : float
        Initial heel of C2's roll [rad].
    duration_roll_periods : float
        Simulated time of C2's roll [natural roll periods].
    sources, checked : dict
        Constant name -> its source text / whether checked against the circular's text.
    """

    r_pr1: float
    r_pr2: float
    case_weights: np.ndarray
    case_wave_lengths: np.ndarray
    case_wave_heights: np.ndarray
    crest_spacing: float
    sea_state_heights: np.ndarray
    sea_state_periods: np.ndarray
    sea_state_weights: np.ndarray
    effective_wave_factor: float
    speed_factors: tuple
    roll_limit: float
    initial_heel: float
    duration_roll_periods: float
    sources: dict
    checked: dict
    document: str
    secondary: str
    path: str


def _vector(table: dict, key: str, name: str, src: str, *, n: int | None = None, gt: float | None = None,
            ge: float | None = None) -> np.ndarray:
    values = table.get(name)
    if not isinstance(values, list) or not values or (n is not None and len(values) != n):
        expected = f"a list of {n} numbers" if n is not None else "a non-empty list of numbers"
        raise ShiprollInputError(f"{src}: [{key}] {name}: expected {expected}, received {values!r}")
    return np.array([number(v, f"[{key}] {name}", src, gt=gt, ge=ge) for v in values])


def _weights(values: np.ndarray, key: str, src: str) -> np.ndarray:
    if not math.isclose(float(values.sum()), 1.0, abs_tol=1e-6):
        raise ShiprollInputError(f"{src}: [{key}] weights: expected weights summing to 1, received a sum of {values.sum():.8g}")
    return values


def load_parametric_roll_level2_constants(path=None) -> ParametricRollLevel2Constants:
    """The Level 2 constants from ``path`` (default: the bundled data file), each checked."""
    path = Path(path) if path is not None else default_constants_path()
    data = _read(path)
    src = str(path)
    tables = {key: _entry(data.get(key), key, src) for key in LEVEL2_TABLES}
    limits = tables["level2_limits"]
    cases = tables["level2_wave_cases"]
    n = len(cases.get("weights") or [])
    seas = tables["level2_sea_states"]
    m = len(seas.get("weights") or [])
    factors = _vector(tables["level2_speed_factors"], "level2_speed_factors", "values", src, gt=0)
    if np.any(factors > 1):
        raise ShiprollInputError(f"{src}: [level2_speed_factors] values: expected fractions of the service speed "
                                 f"in (0, 1], received {factors.tolist()}")
    simulation = tables["level2_roll_simulation"]
    spacing = number(tables["level2_crest_spacing"].get("value"), "[level2_crest_spacing] value", src, gt=0)
    if spacing > 0.25:
        raise ShiprollInputError(f"{src}: [level2_crest_spacing] value: expected a fraction of the wave length in "
                                 f"(0, 0.25], received {spacing!r}")
    head = data["source"]
    return ParametricRollLevel2Constants(
        r_pr1=number(limits.get("r_pr1"), "[level2_limits] r_pr1", src, gt=0),
        r_pr2=number(limits.get("r_pr2"), "[level2_limits] r_pr2", src, gt=0),
        case_weights=_weights(_vector(cases, "level2_wave_cases", "weights", src, ge=0), "level2_wave_cases", src),
        case_wave_lengths=_vector(cases, "level2_wave_cases", "wave_lengths", src, n=n, gt=0),
        case_wave_heights=_vector(cases, "level2_wave_cases", "wave_heights", src, n=n, gt=0),
        crest_spacing=spacing,
        sea_state_heights=_vector(seas, "level2_sea_states", "significant_heights", src, n=m, gt=0),
        sea_state_periods=_vector(seas, "level2_sea_states", "zero_crossing_periods", src, n=m, gt=0),
        sea_state_weights=_weights(_vector(seas, "level2_sea_states", "weights", src, ge=0), "level2_sea_states", src),
        effective_wave_factor=number(tables["level2_effective_wave"].get("factor"), "[level2_effective_wave] factor", src, gt=0),
        speed_factors=tuple(float(f) for f in factors),
        roll_limit=math.radians(number(tables["level2_roll_limit"].get("value"), "[level2_roll_limit] value", src,
                                       gt=0, le=90)),
        initial_heel=math.radians(number(simulation.get("initial_heel_deg"), "[level2_roll_simulation] initial_heel_deg",
                                         src, gt=0, le=45)),
        duration_roll_periods=number(simulation.get("duration_roll_periods"),
                                     "[level2_roll_simulation] duration_roll_periods", src, gt=0),
        sources={k: t["source"] for k, t in tables.items()}, checked={k: t["checked"] for k, t in tables.items()},
        document=head["document"], secondary=str(head.get("secondary", "")), path=src)


@dataclass(frozen=True)
class WaveScatter:
    """A wave scatter table: the occurrences of sea states by significant wave height and zero-crossing
    period (the form of IACS Recommendation No. 34's North Atlantic table, which shiproll does not bundle:
    its numbers are not at hand from a source).

    Attributes
    ----------
    significant_heights : numpy.ndarray
        (nh,) H_s of the rows (bin centres) [m], increasing.
    zero_crossing_periods : numpy.ndarray
        (nt,) T_z of the columns (bin centres) [s], increasing.
    counts : numpy.ndarray
        (nh, nt) occurrences (or probabilities), >= 0, not all zero.
    source : str
        Where the table was read from.
    """

    significant_heights: np.ndarray
    zero_crossing_periods: np.ndarray
    counts: np.ndarray
    source: str


def _cell(text: str, name: str, src: str, **bounds) -> float:
    """A CSV cell as a checked number (``number``'s bounds); its text in the error when it is not one."""
    try:
        value = float(text)
    except ValueError:
        raise ShiprollInputError(f"{src}: {name}: expected a number, received {text!r}") from None
    return number(value, name, src, **bounds)


def load_wave_scatter(path) -> WaveScatter:
    """A wave scatter table from a CSV file: a first row of a label and the T_z of the columns [s], then
    one row per H_s [m] with its counts; lines starting with ``#`` are comments. Every cell is checked
    (one-line errors naming the file, row and column)."""
    import csv

    src = str(path)
    try:
        with open(path, newline="", encoding="utf-8") as handle:
            rows = [(n, [cell.strip() for cell in row]) for n, row in enumerate(csv.reader(handle), start=1)
                    if row and not row[0].lstrip().startswith("#") and any(cell.strip() for cell in row)]
    except (OSError, UnicodeDecodeError) as exc:
        raise ShiprollInputError(f"{src}: cannot read the wave scatter table: {exc}") from None
    if len(rows) < 2:
        raise ShiprollInputError(f"{src}: expected a header row of T_z [s] and at least one row of H_s [m] and counts, "
                                 f"received {len(rows)} row(s)")
    header_line, header = rows[0]
    periods = np.array([_cell(v, f"row {header_line} column {c + 2} (T_z [s])", src, gt=0)
                        for c, v in enumerate(header[1:])])
    if periods.size == 0 or np.any(np.diff(periods) <= 0):
        raise ShiprollInputError(f"{src}: row {header_line}: expected increasing zero-crossing periods T_z [s] after "
                                 f"the first cell, received {header[1:]}")
    heights, counts = [], []
    for line, row in rows[1:]:
        if len(row) != periods.size + 1:
            raise ShiprollInputError(f"{src}: row {line}: expected H_s and {periods.size} counts, received "
                                     f"{len(row)} cells")
        heights.append(_cell(row[0], f"row {line} column 1 (H_s [m])", src, gt=0))
        counts.append([_cell(v, f"row {line} column {c + 2} (count)", src, ge=0) for c, v in enumerate(row[1:])])
    heights, counts = np.array(heights), np.array(counts)
    if np.any(np.diff(heights) <= 0):
        raise ShiprollInputError(f"{src}: column 1: expected increasing significant wave heights H_s [m], received "
                                 f"{heights.tolist()}")
    if not counts.sum() > 0:
        raise ShiprollInputError(f"{src}: expected at least one count > 0, received none")
    return WaveScatter(heights, periods, counts, src)


def with_wave_scatter(constants: ParametricRollLevel2Constants, scatter: WaveScatter) -> ParametricRollLevel2Constants:
    """The Level 2 constants with C2's sea states taken from ``scatter``: every cell with a count, weighted by
    its share of the table's total (MSC.1/Circ.1627's C2 weights W_j = occurrences / total), in place of the
    data file's sea states."""
    from dataclasses import replace

    rows, columns = np.nonzero(scatter.counts > 0)
    weights = scatter.counts[rows, columns] / scatter.counts.sum()
    key = "level2_sea_states"
    return replace(constants, sea_state_heights=scatter.significant_heights[rows],
                   sea_state_periods=scatter.zero_crossing_periods[columns], sea_state_weights=weights,
                   sources={**constants.sources, key: f"the user's wave scatter table {scatter.source}"},
                   checked={**constants.checked, key: False})
