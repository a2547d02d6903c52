"""Input files: TOML study files and CSV tables, validated into descriptions.

Every message names the file, the key, what was expected and what was received. Units at this
boundary are those in the key names' documentation (``*_deg`` in degrees, ``speed_kn`` in knots);
everything past it is SI and radians.

Sections of a study file (all optional, unknown sections and keys are errors):

[ship]       hull (a [hull] TOML file: displacement, GM and the GZ curve then come from the hull and its
             loading) | displacement [kg], gm [m] with c3 [-], c5 [-] or gz_table,
             roll_inertia [kg m^2] | roll_radius_of_gyration [m],
             added_roll_inertia [kg m^2] | added_inertia_fraction [-],
             roll_damping [N m s/rad] | roll_damping_ratio [-], quadratic_roll_damping [N m s^2/rad^2],
             c3 [-], c5 [-] | gz_table (CSV path, columns heel_deg, gz [m]), name
[waves]      frequency [rad/s] | period [s] | length [m], amplitude [m], heading_deg (180 = head seas),
             speed [m/s] | speed_kn [kn], effective_slope_factor [-]
[parametric] delta_gm [m], phase_deg, mean_gm_shift [m] (a hand-set GM variation; without this
             section a ship with a hull takes its GM variation from the hull on the [waves] wave)
[linear]     set = "antisymmetric" | "symmetric", mass, damping, stiffness (square matrices, SI)
[simulation] duration [s], initial_heel_deg, initial_rate_deg_s, samples (stored; default 32 per
             shortest period of the motion)
[tank]       kind = "u-tank", formulation = "lloyd" | "neves2007", duct_width, reservoir_width,
             duct_height, fluid_height, length, reservoir_height [m], fluid_density [kg/m^3],
             damping_ratio [-], duct_height_above_roll_axis [m], longitudinal_position [m],
             name, source  (see shiproll.descriptions.tank)

A hull file (the [ship]'s ``hull``, the CLI's ``--hull`` and the hull commands' FILE) has one section:

[hull]       offsets (CSV path: x, z, y [m]) | preset ("box", "wigley", "trawler") | form ("trawler":
             the form generator shiproll.descriptions.hull.trawler_like_hull, with these keys, each
             optional, default the bundled hull's: length [m], breadth [m], depth [m],
             shoulder_height [m], transom_height [m], transom_breadth_ratio [-], flare_height [m],
             flare_width [m], flare_angle_deg, bow_flare_angle_deg, stern_flare_angle_deg, stations [-];
             docs/theory.md section 10.2); draft [m] (amidships, below the depth) | displacement [kg];
             kg [m]; density [kg/m^3]; trim_deg (bow down); name (the hull's name in results)

A [ship]'s ``name`` titles figures and reports; without one they take the file's name.
"""

import csv
import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from shiproll.descriptions._checks import exactly_one, integer, no_unknown_keys, number, ship_speed
from shiproll.descriptions._input_files import read_toml, text_lines
from shiproll.descriptions.constants import GRAVITY, KNOT
from shiproll.descriptions.hull import HullLoading, hull_loading_from_mapping
from shiproll.descriptions.linear import LinearSystem
from shiproll.descriptions.presets import hull_preset
from shiproll.descriptions.ship import GZTable, RollShip
from shiproll.descriptions.tank import TANK_KEYS, UTank
from shiproll.descriptions.waves import RegularWave, check_breaking, check_frequency_slips, heading_radians
from shiproll.errors import ShiprollInputError


SHIP_KEYS = {"hull", "displacement", "gm", "roll_inertia", "roll_radius_of_gyration", "added_roll_inertia",
             "added_inertia_fraction", "roll_damping", "roll_damping_ratio", "quadratic_roll_damping",
             "c3", "c5", "gz_table", "name"}
WAVE_KEYS = {"frequency", "period", "length", "amplitude", "heading_deg", "speed", "speed_kn", "effective_slope_factor"}
PARAMETRIC_KEYS = {"delta_gm", "phase_deg", "mean_gm_shift"}
# with a hull these come from it (shiproll.studies.ship), so giving them as well would make two ships
FROM_HULL = ("displacement", "gm", "c3", "c5", "gz_table")
LINEAR_KEYS = {"set", "mass", "damping", "stiffness"}
SIMULATION_KEYS = {"duration", "initial_heel_deg", "initial_rate_deg_s", "samples"}
SECTIONS = {"ship": SHIP_KEYS, "waves": WAVE_KEYS, "parametric": PARAMETRIC_KEYS, "linear": LINEAR_KEYS,
            "simulation": SIMULATION_KEYS, "tank": TANK_KEYS}


@dataclass(frozen=True)
class WaveInput:
    wave: RegularWave
    effective_slope_factor: float = 1.0


@dataclass(frozen=True)
class Parametric:
    """GM on the wave: GM + mean_shift + delta_gm cos(w_e t + phase) [m, m, m, rad] (Conceição &
    Neves, eq. 7, with GM there the mean GM on the wave).

    ``source`` says where the numbers come from ("given in [parametric]", or the hull on a stated
    wave); for a hull, ``half_range`` (half of max - min of GM along the wave), ``wave_length`` and
    ``wave_amplitude`` [m] are kept for the record.
    """

    delta_gm: float
    phase: float = 0.0
    mean_shift: float = 0.0
    source: str = "given in [parametric]"
    half_range: float | None = None
    wave_length: float | None = None
    wave_amplitude: float | None = None

    def ship_on_wave(self, ship: RollShip) -> RollShip:
        """The ship with the mean GM on the wave (GM + mean shift) as its GM, same dimensional damping."""
        return ship if self.mean_shift == 0 else replace(ship, gm=ship.gm + self.mean_shift)


@dataclass(frozen=True)
class HullShip:
    """A [ship] that names its hull: displacement, GM and the GZ curve come from the hull and its
    loading (computed by ``shiproll.studies.ship.roll_ship``); ``particulars`` holds the rest of the
    section (inertia, added inertia, damping) as given, for ``RollShip.from_particulars``."""

    loading: HullLoading
    hull_file: Path
    particulars: dict
    name: str = "ship"
    replaced: tuple = ()  # keys of the file's [ship] and [parametric] that the hull replaced (--hull)


@dataclass(frozen=True)
class Simulation:
    duration: float = 120.0
    initial_heel: float = math.radians(2.0)
    initial_rate: float = 0.0
    samples: int | None = None  # None: 32 per shortest period of the motion


@dataclass(frozen=True)
class StudyFile:
    """The validated contents of a study file; sections not given are None."""

    path: Path
    ship: RollShip | HullShip | None = None
    waves: WaveInput | None = None
    parametric: Parametric | None = None
    linear: LinearSystem | None = None
    tank: UTank | None = None
    simulation: Simulation = Simulation()

    def require(self, section: str):
        value = getattr(self, section)
        if value is None:
            raise ShiprollInputError(f"{self.path}: missing section [{section}]")
        return value


def read_gz_table(path) -> GZTable:
    """CSV with a header and columns ``heel_deg`` [deg] and ``gz`` [m]."""
    path = Path(path)
    rows = list(csv.DictReader(text_lines(path)))
    if not rows or not {"heel_deg", "gz"} <= set(rows[0]):
        found = sorted(rows[0]) if rows else []
        raise ShiprollInputError(f"{path}: expected columns heel_deg, gz; received {found}")
    try:
        heel = np.array([float(r["heel_deg"]) for r in rows])
        gz = np.array([float(r["gz"]) for r in rows])
    except (TypeError, ValueError) as exc:
        raise ShiprollInputError(f"{path}: expected numbers in heel_deg and gz: {exc}") from None
    return GZTable(np.radians(heel), gz, source=str(path))


def _section(data: dict, name: str, path: Path) -> dict | None:
    value = data.get(name)
    if value is None:
        return None
    if not isinstance(value, dict):
        raise ShiprollInputError(f"{path}: [{name}] must be a table, received {value!r}")
    no_unknown_keys(value, SECTIONS[name], f"{path} [{name}]")
    return value


def hull_loading_file(path, source: str | None = None) -> HullLoading:
    """The hull and loading of a [hull] TOML file."""
    path = Path(path)
    data = read_toml(path)
    if not isinstance(data.get("hull"), dict):
        raise ShiprollInputError(f"{source + ': ' if source else ''}{path}: missing section [hull]")
    return hull_loading_from_mapping(data["hull"], f"{path} [hull]", path.parent, hull_preset)


def ship_from_mapping(m: dict, source: str, base_dir: Path = Path("."), replaced: tuple = (),
                      default_name: str = "ship") -> RollShip | HullShip:
    """A [ship] table; its ``name`` (else ``default_name``, the file's name) titles figures and reports."""
    if "hull" in m:
        if not isinstance(m["hull"], str):
            raise ShiprollInputError(f"{source}: hull: expected the path of a [hull] TOML file, received {m['hull']!r}")
        for key in FROM_HULL:
            if key in m:
                raise ShiprollInputError(f"{source}: {key}: comes from the hull {m['hull']!r}; remove it (or remove hull)")
        path = base_dir / m["hull"]
        rest = {k: v for k, v in m.items() if k not in ("hull", "name")}
        name = m.get("name", default_name)
        if not isinstance(name, str):
            raise ShiprollInputError(f"{source}: name: expected text, received {name!r}")
        return HullShip(hull_loading_file(path, f"{source}: hull"), path, rest, name, replaced)
    table = None
    if "gz_table" in m:
        if "c3" in m or "c5" in m:
            raise ShiprollInputError(f"{source}: give either c3/c5 or gz_table, received both")
        if not isinstance(m["gz_table"], str):
            raise ShiprollInputError(f"{source}: gz_table: expected a CSV path, received {m['gz_table']!r}")
        table = read_gz_table(base_dir / m["gz_table"])
    for key in ("displacement", "gm"):
        if key not in m:
            raise ShiprollInputError(f"{source}: missing key {key!r}")
    kwargs = {k: v for k, v in m.items() if k not in ("gz_table",)}
    name = kwargs.pop("name", default_name)
    if not isinstance(name, str):
        raise ShiprollInputError(f"{source}: name: expected text, received {name!r}")
    return RollShip.from_particulars(**kwargs, gz_table=table, name=name, source=source)


def waves_from_mapping(m: dict, source: str) -> WaveInput:
    which = exactly_one(m, ("frequency", "period", "length"), source)
    if which == "frequency":
        omega = number(m["frequency"], "frequency", source, gt=0)
    elif which == "period":
        omega = 2 * math.pi / number(m["period"], "period", source, gt=0)
    else:
        omega = math.sqrt(GRAVITY * 2 * math.pi / number(m["length"], "length", source, gt=0))
    check_frequency_slips(omega if which == "frequency" else None, m["period"] if which == "period" else None,
                          ("frequency", "period"), source)
    speed_key = exactly_one(m, ("speed", "speed_kn"), source, required=False)
    speed = 0.0 if speed_key is None else number(m[speed_key], speed_key, source, ge=0) * (KNOT if speed_key == "speed_kn" else 1.0)
    ship_speed(speed, speed_key, source, "kn" if speed_key == "speed_kn" else "m/s")
    heading = heading_radians(m.get("heading_deg", 180.0), "heading_deg", source)
    wave = RegularWave(frequency=omega, amplitude=number(m.get("amplitude", 0.0), "amplitude", source, ge=0),
                       heading=heading, speed=speed)
    check_breaking(2 * wave.amplitude, wave.length, "amplitude", source, given="amplitude")
    return WaveInput(wave, number(m.get("effective_slope_factor", 1.0), "effective_slope_factor", source, ge=0))


def load_study(path, hull_file=None) -> StudyFile:
    """Read and validate a study file (see the module docstring for its sections and keys).

    ``hull_file`` (the CLI's ``--hull``): a [hull] TOML file that replaces the [ship]'s own
    displacement, GM and GZ (and its hull, if it names one) and the [parametric] GM variation, so
    that all of them come from that hull.
    """
    path = Path(path)
    data = read_toml(path)
    unknown = sorted(set(data) - set(SECTIONS))
    if unknown:
        raise ShiprollInputError(f"{path}: unknown section [{unknown[0]}]; expected one of {sorted(SECTIONS)}")
    out = {"path": path}
    replaced = ()
    if hull_file is not None:
        if not isinstance(data.get("ship"), dict):
            raise ShiprollInputError(f"--hull: {path} has no [ship] section for the roll inertia and damping")
        ship = dict(data["ship"])
        replaced = tuple(f"[ship] {k}" for k in ("hull", *FROM_HULL) if k in ship)
        if isinstance(data.get("parametric"), dict):
            replaced += ("[parametric]",)
        data = {k: v for k, v in data.items() if k != "parametric"}
        data["ship"] = {k: v for k, v in ship.items() if k not in FROM_HULL} | {"hull": str(Path(hull_file).resolve())}
    if (m := _section(data, "ship", path)) is not None:
        out["ship"] = ship_from_mapping(m, f"{path} [ship]", path.parent, replaced, default_name=path.stem)
    if (m := _section(data, "waves", path)) is not None:
        out["waves"] = waves_from_mapping(m, f"{path} [waves]")
    if (m := _section(data, "parametric", path)) is not None:
        src = f"{path} [parametric]"
        if "delta_gm" not in m:
            raise ShiprollInputError(f"{src}: missing key 'delta_gm'")
        out["parametric"] = Parametric(number(m["delta_gm"], "delta_gm", src, ge=0),
                                       math.radians(number(m.get("phase_deg", 0.0), "phase_deg", src)),
                                       number(m.get("mean_gm_shift", 0.0), "mean_gm_shift", src),
                                       source=f"given in {path.name} [parametric]")
    if (m := _section(data, "linear", path)) is not None:
        out["linear"] = LinearSystem.from_mapping(m, f"{path} [linear]")
    if (m := _section(data, "tank", path)) is not None:
        out["tank"] = UTank.from_mapping(m, f"{path} [tank]")
    if (m := _section(data, "simulation", path)) is not None:
        src = f"{path} [simulation]"
        out["simulation"] = Simulation(
            duration=number(m.get("duration", 120.0), "duration", src, gt=0),
            initial_heel=math.radians(number(m.get("initial_heel_deg", 2.0), "initial_heel_deg", src)),
            initial_rate=math.radians(number(m.get("initial_rate_deg_s", 0.0), "initial_rate_deg_s", src)),
            samples=integer(m["samples"], "samples", src, ge=10) if "samples" in m else None,
        )
    return StudyFile(**out)


class Columns(dict):
    """The columns :func:`read_columns` read: name -> float array, with ``units`` (name -> the unit
    written in the header's brackets, ``"time [s]"`` -> ``"s"``, or None) and ``headers`` (name ->
    the header as written)."""

    def __init__(self, arrays, units, headers):
        super().__init__(arrays)
        self.units = units
        self.headers = headers


def _split_header(cell: str) -> tuple[str, str | None]:
    """'roll_angle [rad]' -> ('roll_angle', 'rad'); 'angle' -> ('angle', None)."""
    cell = cell.strip()
    if cell.endswith("]") and "[" in cell:
        name, unit = cell[:-1].rsplit("[", 1)
        return name.strip(), unit.strip() or None
    return cell, None


def column_names(path) -> list[str]:
    """The column names of a CSV record's header, without their units ([] if it cannot be read)."""
    try:
        header = next(csv.reader(text_lines(path)), None)
    except ShiprollInputError:  # reported when the record is read
        return []
    return [_split_header(h.strip())[0] for h in header or []]


def read_columns(path, required: tuple[str, ...], flags: dict | None = None) -> Columns:
    """A CSV record with a header: the ``required`` columns as float arrays.

    A header cell names its column, optionally with its unit in brackets, as shiproll's own CSV
    files write them (``time [s]``, ``roll_angle [rad]``); a required name matches either the
    name or the whole cell. The units found are returned in ``Columns.units``. ``flags`` maps a
    required name to the option that chooses it (``--angle-column``), for the messages. Missing,
    doubled or misnamed columns and unreadable numbers are one-line errors naming the file.
    ("nan" is read as NaN and rejected later by the record checks, with its row.)
    """
    path = Path(path)
    flags = flags or {}
    reader = csv.reader(text_lines(path))
    header = next(reader, None)
    rows = list(reader)
    if header is None:
        raise ShiprollInputError(f"{path}: empty file; expected a header with columns {', '.join(required)}")
    cells = [h.strip() for h in header]
    split = [_split_header(h) for h in cells]
    index, units = {}, {}
    for c in required:
        matches = [i for i, (cell, (name, _)) in enumerate(zip(cells, split)) if c in (cell, name)]
        hint = f" (choose the column with {flags[c]})" if c in flags else ""
        if not matches:
            raise ShiprollInputError(f"{path}: missing column {c!r}{hint}; expected columns {', '.join(required)}, "
                                     f"received {', '.join(cells)}")
        if len(matches) > 1:
            raise ShiprollInputError(f"{path}: column {c!r} is ambiguous{hint}: it matches "
                                     f"{', '.join(cells[i] for i in matches)}; give the whole header")
        index[c], units[c] = matches[0], split[matches[0]][1]
    out = {c: np.empty(len(rows)) for c in required}
    for r, row in enumerate(rows, start=2):
        for c, i in index.items():
            try:
                out[c][r - 2] = float(row[i])
            except (IndexError, ValueError):
                value = row[i] if i < len(row) else ""
                raise ShiprollInputError(f"{path}: row {r}, column {c!r}: expected a number, received {value!r}") from None
    return Columns(out, units, {c: cells[i] for c, i in index.items()})
