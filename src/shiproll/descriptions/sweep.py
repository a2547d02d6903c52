"""Sweep configs: the cartesian product of model-file parameters, each point a full map.

A sweep config is a TOML file (unknown keys and sections are errors):

preset = "trawler"            the bundled coupled model (``shiproll presets list``), or
model = "ship_model.toml"     a model file (``shiproll.descriptions.coupled``), relative to the config
[sweep]                       dotted keys -> non-empty lists of distinct numbers, e.g.
                              "tank.tuning" = [0.9, 1.0, 1.1]; the product runs in the table's order,
                              its last key fastest
[grid]                        frequency_ratio, wave_amplitude as "LO:HI:N" (default: the model's [map])
[map]                         method = "time-domain" | "floquet" | "irregular"
[irregular]                   with method "irregular" (and only then): the sea states, their weights and
                              the realizations (``shiproll.descriptions.irregular_sweep``); each task is
                              then the probability of large roll over the sea states, not a map (no [grid];
                              the model a hull kind with the exact restoring)
[simulation]                  run settings replacing the model's (periods, steps_per_period, ...)

Keys that can be swept:

- ``ship.gm`` [m]: the calm-water GM. With a hull, KG is set to KM - GM (KM of the loading's
  displacement and trim, which KG does not change); for the roll kinds GM is set with the roll
  inertia kept, so that w4 scales as sqrt(GM);
- ``waves.froude_number`` [-]: the speed (replaces a ``speed_kn``);
- ``tank.tuning`` w_t / w4 [-] (by the duct height), ``tank.mass_ratio`` [-] (by the tank length),
  ``tank.damping`` eta_t [-]: the tank designed as ``shiproll.studies.coupled_design.with_tank_design``;
- ``tank.present`` 1 or 0: 0 maps the ship without its tank (``coupled_design.without_tank``; the
  tank design keys of that task are then not applied), e.g. the no-tank reference of a design;
- ``controller.law`` (a list of law names: passive, roll-rate, lyapunov, tuning) and ``controller.KEY`` for any
  number of a [controller] table (``shiproll.descriptions.controller``: ``max_pressure`` [Pa], ``max_flow``
  [m^3/s], ``max_power`` [W], ``lag``, ``sample_interval``, ``delay_samples`` and every law's gains, e.g.
  ``controller.damping_gain``): the active tank's pump and law, on a model with a tank, over the model file's
  [controller] (the defaults without one) as the config's own [controller] table changes it;
- any other key of the model file's [ship], [tank], [waves] or [simulation] that holds a plain
  number there (after the config's [simulation] is applied), e.g. ``ship.roll_damping_ratio``.

A config may also hold a [controller] table: its keys replace those of the model file's [controller] (the
law and pump every task starts from). An active tank's Floquet map is the closed loop's
(``shiproll.studies.coupled.floquet_map``, docs/theory.md section 15.7): the pump's numbers need the time domain.
"""

import copy
import hashlib
import json
import math
from dataclasses import dataclass
from pathlib import Path

from shiproll.descriptions.controller import CONTROLLER_KEYS, LAWS
from shiproll.descriptions.coupled import HULL_KINDS, TANK_KINDS, HullModelShip, MathieuRoll, ModelFile, model_from_mapping, parse_axis
from shiproll.descriptions.files import read_toml
from shiproll.descriptions.irregular_sweep import IrregularSweep, irregular_from
from shiproll.descriptions.ship import RollShip
from shiproll.errors import ShiprollInputError

TOP_KEYS = {"preset", "model", "sweep", "grid", "map", "simulation", "irregular", "controller"}
GRID_KEYS = {"frequency_ratio", "wave_amplitude"}
MAP_KEYS = {"method"}
METHODS = ("time-domain", "floquet", "irregular")
IRREGULAR = "irregular"  # the method whose tasks are irregular-sea runs, not maps
TANK_DESIGN_KEYS = {"tank.tuning": "tuning_ratio", "tank.mass_ratio": "mass_ratio", "tank.damping": "damping_ratio"}
GM_KEY, FROUDE_KEY, TANK_PRESENT_KEY = "ship.gm", "waves.froude_number", "tank.present"
SPECIAL_KEYS = (GM_KEY, FROUDE_KEY, *TANK_DESIGN_KEYS, TANK_PRESENT_KEY)
CONTROLLER_SECTION = "controller"
LAW_KEY = "controller.law"  # the one key whose values are names, not numbers
# every key of a [controller] table, the law first
CONTROLLER_SWEEP_KEYS = (LAW_KEY, *(f"{CONTROLLER_SECTION}.{k}" for k in sorted(CONTROLLER_KEYS - {"law"})))
GENERIC_SECTIONS = ("ship", "tank", "waves", "simulation")
# the bounds of the special keys: (lower, lower inclusive, upper, upper inclusive, in words)
_BOUNDS = {GM_KEY: (0.0, False, math.inf, False, "> 0 m"),
           FROUDE_KEY: (0.0, True, 1.0, False, "0 <= Fn < 1"),
           "tank.tuning": (0.0, False, math.inf, False, "> 0"),
           "tank.mass_ratio": (0.0, False, 1.0, False, "between 0 and 1 (a fraction, not a percentage)"),
           "tank.damping": (0.0, True, 1.0, False, "from 0 to 1")}
TANK_PRESENT_VALUES = (0, 1)


@dataclass(frozen=True)
class SweepConfig:
    """A validated sweep config.

    Attributes
    ----------
    path : Path
        The config file (names it in errors).
    text : str
        Its text, as read (kept in the store).
    source : str
        ``preset NAME`` or the model file's path as the config gives it.
    model_path : Path
        The model file (its folder anchors the model's relative paths).
    model_data : dict
        The model file's tables with the config's [grid] and [simulation] applied.
    parameters : tuple of (str, tuple)
        The swept keys and their values, in the config's order.
    method : str
        ``time-domain`` or ``floquet``.
    hull_text : str
        The text of the hull file the model names ('' for the roll kinds); part of the digest.
    hydrodynamics_sha256 : str
        SHA-256 of the bytes of the NetCDF hydrodynamic table the model names ('' when it names none:
        the table of its hull, bundled or computed from the hull text); part of the digest.
    irregular : IrregularSweep or None
        The sea states and realizations of method ``irregular`` (None for the map methods); part of
        the digest.
    """

    path: Path
    text: str
    source: str
    model_path: Path
    model_data: dict
    parameters: tuple
    method: str = "time-domain"
    hull_text: str = ""
    hydrodynamics_sha256: str = ""
    irregular: IrregularSweep | None = None

    @property
    def keys(self) -> tuple[str, ...]:
        return tuple(k for k, _ in self.parameters)

    @property
    def digest(self) -> str:
        """SHA-256 of the canonical form of what decides the results: the model's tables (with the
        config's grid and run settings), the hull file's text, the hydrodynamic table's bytes (their
        SHA-256), the swept keys and values in order, the method, and the irregular seas' numbers (a
        scatter table's counts, not its path). Comments and layout of the config do not change it."""
        decisive = {"model": self.model_data, "hull": self.hull_text, "hydrodynamics": self.hydrodynamics_sha256,
                    "parameters": [[k, list(v)] for k, v in self.parameters], "method": self.method}
        if self.irregular is not None:
            decisive["irregular"] = self.irregular.canonical()
        canonical = json.dumps(decisive, sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(canonical.encode()).hexdigest()

    def base_model(self) -> ModelFile:
        """The model file before any swept value is applied."""
        return model_from_mapping(self.model_data, self.model_path)

    def model_with(self, values: dict) -> ModelFile:
        """The model file with the swept values of the generic keys and ``ship.gm`` of the roll
        kinds applied (``values``: key -> value; the tank design keys and a hull's GM are applied by
        ``shiproll.studies.sweep``)."""
        data = copy.deepcopy(self.model_data)
        # ship.gm last: on a roll model it rescales the natural frequency that another key may set
        for key, value in sorted(values.items(), key=lambda item: item[0] == GM_KEY):
            section, name = key.split(".", 1)
            table = data.setdefault(section, {})
            if key == FROUDE_KEY:
                table.pop("speed_kn", None)
                table["froude_number"] = value
            elif key == GM_KEY:
                if _is_roll_kind(data):  # the roll inertia kept: w4^2 = Delta g GM / I scales with GM
                    table["natural_frequency"] = table["natural_frequency"] * math.sqrt(value / table["gm"])
                    table["gm"] = value
            elif key not in TANK_DESIGN_KEYS and key != TANK_PRESENT_KEY:
                table[name] = value
        return model_from_mapping(data, self.model_path)


def _is_roll_kind(data: dict) -> bool:
    return str(data.get("model", {}).get("kind", "")).startswith("roll-")


def _plain_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


# keys of the model file that a map does not read (the map's grid is [grid], its run the settings of
# [simulation] other than these): sweeping them would repeat the same map
NOT_SWEPT = {"waves.frequency_ratio", "waves.amplitude", "simulation.duration"}


def sweepable_keys(model_data: dict) -> list[str]:
    """Every key a sweep of this model can list: the special keys (module docstring) and the plain
    numbers of its [ship], [tank], [waves] and [simulation] tables that the maps read
    (not :data:`NOT_SWEPT`)."""
    keys = [GM_KEY, FROUDE_KEY]
    kind = model_data.get("model", {}).get("kind")
    if kind in TANK_KINDS:
        keys += [*TANK_DESIGN_KEYS, TANK_PRESENT_KEY, *CONTROLLER_SWEEP_KEYS]
    for section in GENERIC_SECTIONS:
        table = model_data.get(section, {})
        if isinstance(table, dict):
            keys += [f"{section}.{k}" for k, v in table.items()
                     if _plain_number(v) and f"{section}.{k}" not in keys and f"{section}.{k}" not in NOT_SWEPT]
    return keys


def _table(data: dict, name: str, keys, path: Path) -> dict:
    value = data.get(name, {})
    if not isinstance(value, dict):
        raise ShiprollInputError(f"{path}: [{name}]: expected a table, received {value!r}")
    unknown = sorted(set(value) - set(keys))
    if unknown:
        raise ShiprollInputError(f"{path} [{name}]: unknown key {unknown[0]!r}; expected one of {sorted(keys)}")
    return value


def _model_source(data: dict, path: Path) -> tuple[str, Path]:
    from shiproll.descriptions.presets import COUPLED, preset_path

    given = [k for k in ("preset", "model") if k in data]
    if len(given) != 1:
        raise ShiprollInputError(f"{path}: expected exactly one of 'preset' or 'model', received "
                                 f"{'both' if given else 'neither'}")
    value = data[given[0]]
    if not isinstance(value, str):
        raise ShiprollInputError(f"{path}: {given[0]}: expected text, received {value!r}")
    if given[0] == "preset":
        return f"preset {value}", preset_path(value, COUPLED)
    model_path = path.parent / value
    if not model_path.is_file():
        raise ShiprollInputError(f"{path}: model: expected a model file, received {value!r} (not found at {model_path})")
    return value, model_path


def _values(key: str, raw, path: Path) -> tuple:
    where = f"{path} [sweep] {key!r}"
    if key == LAW_KEY:
        return _laws(raw, where)
    if not isinstance(raw, list) or not raw:
        raise ShiprollInputError(f"{where}: expected a non-empty list of numbers, received {raw!r}")
    for v in raw:
        if not _plain_number(v) or not math.isfinite(v):
            raise ShiprollInputError(f"{where}: expected finite numbers, received {v!r}")
    if len(set(raw)) != len(raw):
        repeated = next(v for v in raw if raw.count(v) > 1)
        raise ShiprollInputError(f"{where}: expected distinct values (they label the store), received {repeated!r} twice")
    if key == TANK_PRESENT_KEY and any(v not in TANK_PRESENT_VALUES for v in raw):
        raise ShiprollInputError(f"{where}: expected 1 (with the tank) or 0 (without), "
                                 f"received {next(v for v in raw if v not in TANK_PRESENT_VALUES)!r}")
    if key in _BOUNDS:
        lo, lo_in, hi, hi_in, words = _BOUNDS[key]
        for v in raw:
            if not ((v >= lo if lo_in else v > lo) and (v <= hi if hi_in else v < hi)):
                raise ShiprollInputError(f"{where}: expected {words}, received {v!r}")
    return tuple(raw)


def _laws(raw, where: str) -> tuple:
    """The values of ``controller.law``: distinct law names."""
    if not isinstance(raw, list) or not raw or not all(isinstance(v, str) for v in raw):
        raise ShiprollInputError(f"{where}: expected a non-empty list of law names {list(LAWS)}, received {raw!r}")
    for v in raw:
        if v not in LAWS:
            raise ShiprollInputError(f"{where}: expected law names from {list(LAWS)}, received {v!r}")
    if len(set(raw)) != len(raw):
        raise ShiprollInputError(f"{where}: expected distinct laws (they label the store), received {raw!r}")
    return tuple(raw)


def active_somewhere(base: ModelFile, parameters) -> bool:
    """Whether a task of the sweep has an active tank: the base model's controller, or a swept law."""
    laws = dict(parameters).get(LAW_KEY)
    if laws is not None:
        return any(law != "passive" for law in laws)
    return base.tank is not None and base.tank.active


def load_sweep_config(path) -> SweepConfig:
    """Read and validate a sweep config (module docstring): the model it starts from, every swept
    key against the keys the model has, and every swept value on the model by itself."""
    path = Path(path)
    data = read_toml(path)
    unknown = sorted(set(data) - TOP_KEYS)
    if unknown:
        raise ShiprollInputError(f"{path}: unknown key or section {unknown[0]!r}; expected one of {sorted(TOP_KEYS)}")
    return sweep_config_from(data, path)


def sweep_config_from(data: dict, path: Path, default_method: str = "time-domain") -> SweepConfig:
    """A validated :class:`SweepConfig` of the tables ``data`` of a config at ``path`` (a sweep
    config's, or one built by another config such as a design search's)."""
    source, model_path = _model_source(data, path)
    model_data = read_toml(model_path)
    for name in ("map", "simulation"):  # the model's own tables, which take the config's values below
        if not isinstance(model_data.get(name, {}), dict):
            raise ShiprollInputError(f"{model_path}: [{name}] must be a table, received {model_data[name]!r}")
    method = _table(data, "map", MAP_KEYS, path).get("method", default_method)
    if method not in METHODS:
        raise ShiprollInputError(f"{path} [map]: method: expected one of {list(METHODS)}, received {method!r}")
    if method == IRREGULAR and "grid" in data:
        raise ShiprollInputError(f"{path} [grid]: expected none with [map] method = \"irregular\" (its tasks run sea "
                                 f"states, not maps), received {data['grid']!r}")
    if method != IRREGULAR and "irregular" in data:
        raise ShiprollInputError(f"{path} [irregular]: expected only with [map] method = \"irregular\", received it "
                                 f"with method {method!r}")
    grid = _table(data, "grid", GRID_KEYS, path)
    for name, value in grid.items():
        parse_axis(value, name, f"{path} [grid]", **({"gt": 0} if name == "frequency_ratio" else {"ge": 0}))
        model_data.setdefault("map", {})[name] = value
    simulation = data.get("simulation", {})
    if not isinstance(simulation, dict):
        raise ShiprollInputError(f"{path}: [simulation]: expected a table, received {simulation!r}")
    model_data.setdefault("simulation", {}).update(simulation)
    controller = data.get(CONTROLLER_SECTION)
    if controller is not None:
        if not isinstance(controller, dict):
            raise ShiprollInputError(f"{path}: [controller]: expected a table, received {controller!r}")
        model_data.setdefault(CONTROLLER_SECTION, {}).update(controller)
    try:
        base = model_from_mapping(model_data, model_path)
    except ShiprollInputError as exc:
        raise ShiprollInputError(f"{path}: the model with the config's [grid] and [simulation]: {exc}") from None
    irregular = None
    if method == IRREGULAR:
        if base.kind not in HULL_KINDS or base.restoring != "exact":
            raise ShiprollInputError(f"{path} [map] method: \"irregular\" needs a hull kind ({' or '.join(HULL_KINDS)}) "
                                     f"with the exact restoring (the wave along the hull), received the {base.kind} "
                                     f"model of {source} with the {base.restoring} restoring")
        irregular = irregular_from(data.get("irregular"), path, base.encounter.heading)
    sweep = data.get("sweep")
    if not isinstance(sweep, dict) or not sweep:
        raise ShiprollInputError(f"{path}: [sweep]: expected a table of dotted keys with lists of values, "
                                 f"received {sweep!r}")
    allowed = sweepable_keys(model_data)
    parameters = []
    for key, raw in sweep.items():
        if isinstance(raw, dict):  # an unquoted dotted key (tank.tuning = ...) is a nested table in TOML
            raise ShiprollInputError(f"{path} [sweep]: {key!r}: quote the dotted key (\"{key}.{next(iter(raw))}\" = [...]), "
                                     f"received a table")
        if key not in allowed:
            why = " (the model has no tank)" if key in (*TANK_DESIGN_KEYS, TANK_PRESENT_KEY) else ""
            raise ShiprollInputError(f"{path} [sweep]: unknown key {key!r}{why}; expected one of {allowed}")
        values = _values(key, raw, path)
        parameters.append((key, values))
    config = SweepConfig(path, path.read_text(), source, model_path, model_data, tuple(parameters), method,
                         _hull_text(base, model_data, model_path), _hydrodynamics_sha256(base), irregular)
    for key, values in parameters:
        if key in TANK_DESIGN_KEYS or key == TANK_PRESENT_KEY or (key == GM_KEY and not isinstance(base.ship, MathieuRoll)):
            continue  # checked by range above; whether a design fits is a task's outcome
        for value in values:
            try:
                _check_ship(config.model_with({key: value}))
            except ShiprollInputError as exc:
                raise ShiprollInputError(f"{path} [sweep] {key!r} = {value!r}: {exc}") from None
    return config


def _check_ship(model: ModelFile) -> None:
    """A hull ship's particulars (inertia, damping) checked as they will be used (GM and displacement
    come from the hull later; any positive stand-ins check the rest)."""
    if isinstance(model.ship, HullModelShip):
        RollShip.from_particulars(displacement=1.0e6, gm=1.0, source=f"{model.path} [ship]", **model.ship.ship.particulars)


def _hull_text(base: ModelFile, model_data: dict, model_path: Path) -> str:
    hull = model_data.get("ship", {}).get("hull")
    if isinstance(base.ship, MathieuRoll) or not isinstance(hull, str):
        return ""
    hull_path = model_path.parent / hull
    return hull_path.read_text() if hull_path.is_file() else hull


def _hydrodynamics_sha256(base: ModelFile) -> str:
    table = base.ship.hydrodynamics if isinstance(base.ship, HullModelShip) else None
    if table is None or not Path(table).is_file():  # a missing file is reported when the table is read
        return ""
    return hashlib.sha256(Path(table).read_bytes()).hexdigest()


__all__ = ["CONTROLLER_SWEEP_KEYS", "active_somewhere", "FROUDE_KEY", "GM_KEY", "IRREGULAR", "LAW_KEY", "METHODS", "SPECIAL_KEYS", "SweepConfig", "TANK_DESIGN_KEYS", "TANK_PRESENT_KEY",
           "load_sweep_config", "sweep_config_from", "sweepable_keys"]
