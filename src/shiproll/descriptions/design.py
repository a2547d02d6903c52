"""Tank design search configs (``shiproll design``): the bounds of the U-tank's parameters, the
deadweight limit, the operating speeds, the risk measure and the search resolution.

A design config is a TOML file like a sweep config (``shiproll.descriptions.sweep``) without its
[sweep] table and with a [design] table (unknown keys and sections are errors):

preset = "trawler"            the bundled coupled model with a tank, or
model = "ship_model.toml"     a model file with a tank (kind heave-roll-pitch-tank or roll-tank)
[grid]                        the maps' frequency_ratio, wave_amplitude as "LO:HI:N"
[map]                         method = "floquet" (the default here: the onset of parametric roll,
                              fast) | "time-domain" | "irregular" (the probability of large roll over
                              the sea states of an [irregular] table, ``shiproll.descriptions.irregular_sweep``)
[irregular]                   with method "irregular": the sea states, their weights and the realizations
[simulation]                  run settings replacing the model's
[design]
tuning = [0.8, 1.2]           w_t / w4, the physical (Lloyd) tuning [-], reached by the duct height
mass_ratio = [0.01, 0.04]     fluid mass / ship displacement [-], reached by the tank length
damping = [0.1, 0.4]          the tank's damping ratio eta_t [-]
max_mass_ratio = 0.03         the deadweight limit as fluid mass / displacement [-] (default: the
                              upper bound of mass_ratio); designs above it are recorded, not mapped
froude_numbers = [0.2, 0.3]   the operating speeds (default: the model's [waves] Froude number)
objective = "mean_unstable_area"   or "max_unstable_area": the unstable area over the speeds [m];
                              or "largest_growth_rate" (Floquet maps only): the largest Floquet
                              growth rate over the maps' cells and the speeds [1/s], a stability
                              margin that still ranks designs whose maps are all stable; or, with
                              method "irregular" (and only then; its default the first),
                              "mean_exceedance_probability" or "largest_exceedance_probability":
                              the mean or the largest over the speeds of the scatter-weighted
                              probability sum_i w_i P_i that the roll exceeds the threshold within
                              the exposure [-] (docs/theory.md eq. 14.26)
points = 5                    grid points per parameter of the coarse grid (>= 2)
refine = 1                    refinement rounds around the best design (>= 0)
"controller.damping_gain" = [0.0, 2.0e6]   an active tank's gain (of the law in use) or pump limit
                              (max_pressure, max_flow, max_power) searched within [lo, hi] beside the tank's
                              parameters, any number of them (or as a table: controller = {damping_gain = [...]})
max_pump_power = 2000.0       [W] the power limit: a design whose maps' largest pump power (of their whole
                              runs, the start too, over their stable and unstable cells, at any speed) exceeds it is infeasible (recorded with its
                              numbers, not ranked); an active tank only
[controller]                  the active tank's law, pump and gains every design starts from (its keys replace
                              those of the model file's [controller]; ``shiproll.descriptions.controller``)

A bound [lo, hi] with lo = hi fixes that parameter. An active tank's Floquet maps are the closed loop's (docs/theory.md
section 15.7); its pump's power, and so ``max_pump_power``, needs the time domain ([map] method = "time-domain"). The
deadweight limit is a fluid-mass ratio
(not tonnes) because the designs are stated in fluid-mass ratio; ``shiproll design`` prints the
fluid mass in tonnes beside it.
"""

import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from shiproll.descriptions.controller import GAINS
from shiproll.descriptions.coupled import TANK_KINDS
from shiproll.descriptions.files import read_toml
from shiproll.descriptions.sweep import FROUDE_KEY, IRREGULAR, SweepConfig, sweep_config_from
from shiproll.errors import ShiprollInputError

TOP_KEYS = {"preset", "model", "grid", "map", "simulation", "design", "irregular", "controller"}
DESIGN_KEYS = {"tuning", "mass_ratio", "damping", "max_mass_ratio", "froude_numbers", "objective", "points", "refine",
               "max_pump_power"}
# an active tank's numbers a design may search: the pump's limits and every law's gains (the law in use takes its own)
PUMP_LIMITS = ("max_pressure", "max_flow", "max_power")
CONTROLLER_PREFIX = "controller."
# their units, for the design's variables
CONTROLLER_UNITS = {"max_pressure": "Pa", "max_flow": "m3 s-1", "max_power": "W", "gain": "s", "level_gain": "Pa/rad",
                    "level_rate_gain": "Pa s/rad", "damping_gain": "N m s/rad", "parametric_bound": "N m/rad",
                    "boundary_layer": "rad/s", "tracking_frequency": "rad/s", "tracking_damping": "1",
                    "tuning_ratio": "1", "smoothing": "1", "dead_band_deg": "deg"}
OBJECTIVES = ("mean_unstable_area", "max_unstable_area", "largest_growth_rate", "mean_exceedance_probability",
              "largest_exceedance_probability")
IRREGULAR_OBJECTIVES = OBJECTIVES[3:]  # the objectives of sweep method "irregular", and its only ones
OBJECTIVE_UNITS = {"mean_unstable_area": "m", "max_unstable_area": "m", "largest_growth_rate": "1/s",
                   "mean_exceedance_probability": "1", "largest_exceedance_probability": "1"}
# the bounded parameters: key -> (sweep key, lower, lower inclusive, upper, upper inclusive, in words)
PARAMETERS = {"tuning": ("tank.tuning", 0.0, False, math.inf, False, "> 0"),
              "mass_ratio": ("tank.mass_ratio", 0.0, False, 1.0, False, "between 0 and 1 (a fraction, not a percentage)"),
              "damping": ("tank.damping", 0.0, True, 1.0, False, "from 0 to 1")}
SIGNIFICANT = 12  # digits a design value is kept to, so that a refined point equals the coarse one it repeats


def tidy(value: float) -> float:
    """``value`` to :data:`SIGNIFICANT` digits (grid points built by different sums compare equal)."""
    return float(f"{value:.{SIGNIFICANT}g}")


@dataclass(frozen=True)
class DesignConfig:
    """A validated design search config.

    Attributes
    ----------
    sweep : SweepConfig
        The model, map grid, method and run settings, as a sweep of the coarse grid (its
        parameters: ``tank.tuning``, ``tank.mass_ratio``, ``tank.damping``, ``waves.froude_number``).
    bounds : tuple of (str, (float, float))
        ``tuning``, ``mass_ratio``, ``damping`` and their (lo, hi) [-].
    max_mass_ratio : float
        The deadweight limit, fluid mass / displacement [-].
    froude_numbers : tuple of float
        The operating speeds [-].
    objective : str
        ``mean_unstable_area`` or ``max_unstable_area`` over the speeds [m], or
        ``largest_growth_rate`` [1/s] (Floquet maps), or ``mean_exceedance_probability`` or
        ``largest_exceedance_probability`` [-] (method ``irregular``).
    points : int
        Coarse grid points per parameter.
    refine : int
        Refinement rounds.
    """

    sweep: SweepConfig
    bounds: tuple
    max_mass_ratio: float
    froude_numbers: tuple
    objective: str = OBJECTIVES[0]
    points: int = 5
    refine: int = 1
    controller_bounds: tuple = ()
    max_pump_power: float | None = None

    @property
    def path(self) -> Path:
        return self.sweep.path

    @property
    def names(self) -> tuple[str, ...]:
        """A design's parameters in the order of its values: tuning, mass_ratio, damping, then the controller's
        searched keys (``controller.KEY``)."""
        return (*PARAMETERS, *(key for key, _ in self.controller_bounds))

    @staticmethod
    def sweep_key(name: str) -> str:
        """The sweep key that sets a design parameter (``tuning`` -> ``tank.tuning``; a controller key is its own)."""
        return name if name.startswith(CONTROLLER_PREFIX) else PARAMETERS[name][0]

    def bound(self, name: str) -> tuple[float, float]:
        return dict((*self.bounds, *self.controller_bounds))[name]

    def coarse_values(self, name: str) -> tuple[float, ...]:
        """The coarse grid of one parameter: ``points`` values from lo to hi (one if lo = hi)."""
        lo, hi = self.bound(name)
        if lo == hi:
            return (lo,)
        return tuple(tidy(v) for v in np.linspace(lo, hi, self.points))

    def spacing(self, name: str) -> float:
        """The coarse grid's spacing of one parameter (0 if it is fixed)."""
        lo, hi = self.bound(name)
        return (hi - lo) / (self.points - 1)


def _number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _bound(name: str, raw, where: str) -> tuple[float, float]:
    _, lo, lo_in, hi, hi_in, words = PARAMETERS[name]
    if not (isinstance(raw, list) and len(raw) == 2 and all(_number(v) for v in raw)):
        raise ShiprollInputError(f"{where} {name}: expected [lo, hi], two finite numbers, received {raw!r}")
    for v in raw:
        if not ((v >= lo if lo_in else v > lo) and (v <= hi if hi_in else v < hi)):
            raise ShiprollInputError(f"{where} {name}: expected values {words}, received {v!r}")
    if raw[0] > raw[1]:
        raise ShiprollInputError(f"{where} {name}: expected lo <= hi, received {raw!r}")
    return float(raw[0]), float(raw[1])


def _whole(name: str, raw, least: int, where: str) -> int:
    if isinstance(raw, bool) or not isinstance(raw, int) or raw < least:
        raise ShiprollInputError(f"{where} {name}: expected a whole number >= {least}, received {raw!r}")
    return raw


def _speeds(raw, where: str) -> tuple[float, ...]:
    if not (isinstance(raw, list) and raw and all(_number(v) for v in raw)):
        raise ShiprollInputError(f"{where} froude_numbers: expected a non-empty list of numbers, received {raw!r}")
    if len(set(raw)) != len(raw):
        raise ShiprollInputError(f"{where} froude_numbers: expected distinct values, received {raw!r}")
    for v in raw:
        if not 0 <= v < 1:
            raise ShiprollInputError(f"{where} froude_numbers: expected 0 <= Fn < 1, received {v!r}")
    return tuple(float(v) for v in raw)


def _controller_bound_tables(table: dict, where: str) -> dict:
    """{"controller.KEY": raw bound} of a [design] table: quoted dotted keys, or the table that unquoted dotted keys
    (``controller.gain = [...]``) or ``controller = {...}`` make."""
    out = {key: table.pop(key) for key in [k for k in table if k.startswith(CONTROLLER_PREFIX)]}
    nested = table.pop("controller", None)
    if nested is not None:
        if not isinstance(nested, dict):
            raise ShiprollInputError(f"{where} controller: expected a table of bounds [lo, hi] of the controller's "
                                     f"gains or pump limits, received {nested!r}")
        out.update({f"{CONTROLLER_PREFIX}{k}": v for k, v in nested.items()})
    return out


def _controller_bounds(raw: dict, controller, where: str) -> tuple:
    """The searched controller keys and their (lo, hi), checked against the model's controller: its law's own gains
    or the pump's limits, each bound a value the controller takes."""
    if not raw:
        return ()
    if controller is None or not controller.active:
        law = "passive" if controller is None else controller.law
        raise ShiprollInputError(f"{where} {next(iter(raw))}: expected an active controller to search ([controller] "
                                 f"law = \"roll-rate\", \"lyapunov\" or \"tuning\"), received law {law!r}")
    searchable = (*PUMP_LIMITS, *GAINS[controller.law])
    out = []
    for key, value in raw.items():
        name = key[len(CONTROLLER_PREFIX):]
        if name not in searchable:
            raise ShiprollInputError(f"{where} {key}: expected a gain of the {controller.law} law or a pump limit, one "
                                     f"of {[CONTROLLER_PREFIX + k for k in searchable]}")
        if not (isinstance(value, list) and len(value) == 2 and all(_number(v) for v in value)):
            raise ShiprollInputError(f"{where} {key}: expected [lo, hi], two finite numbers, received {value!r}")
        if value[0] > value[1]:
            raise ShiprollInputError(f"{where} {key}: expected lo <= hi, received {value!r}")
        for v in value:  # the controller's own checks, named by the design key
            controller.with_values(source=f"{where} {key}", **{name: v})
        out.append((key, (float(value[0]), float(value[1]))))
    return tuple(out)


def _max_pump_power(raw, controller, where: str, method: str) -> float | None:
    if raw is None:
        return None
    if method != "time-domain":  # a Floquet or irregular map has no steady pump power to hold to the limit
        raise ShiprollInputError(f"{where} max_pump_power: expected the time-domain maps ([map] method = "
                                 f"\"time-domain\"), whose pump power it limits, received method {method!r}")
    if not (_number(raw) and raw > 0):
        raise ShiprollInputError(f"{where} max_pump_power: expected a power > 0 W, received {raw!r}")
    if controller is None or not controller.active:
        raise ShiprollInputError(f"{where} max_pump_power: expected an active controller for the pump ([controller] "
                                 f"law = \"roll-rate\", \"lyapunov\" or \"tuning\"), received law "
                                 f"{'passive' if controller is None else controller.law!r}")
    return float(raw)


def load_design_config(path) -> DesignConfig:
    """Read and validate a design search config (module docstring)."""
    path = Path(path)
    data = read_toml(path)
    unknown = sorted(set(data) - TOP_KEYS)
    if unknown:
        raise ShiprollInputError(f"{path}: unknown key or section {unknown[0]!r}; expected one of {sorted(TOP_KEYS)}")
    table = data.pop("design", None)
    where = f"{path} [design]"
    if not isinstance(table, dict):
        raise ShiprollInputError(f"{where}: expected a table with the bounds tuning, mass_ratio, damping, received "
                                 f"{'none' if table is None else repr(table)}")
    controller_raw = _controller_bound_tables(table, where)
    unknown = sorted(set(table) - DESIGN_KEYS)
    if unknown:
        raise ShiprollInputError(f"{where}: unknown key {unknown[0]!r}; expected one of {sorted(DESIGN_KEYS)}")
    missing = [k for k in PARAMETERS if k not in table]
    if missing:
        raise ShiprollInputError(f"{where}: {missing[0]}: expected a bound [lo, hi], received none")
    bounds = tuple((name, _bound(name, table[name], where)) for name in PARAMETERS)
    mass_lo, mass_hi = dict(bounds)["mass_ratio"]
    limit = table.get("max_mass_ratio", mass_hi)
    if not (_number(limit) and 0 < limit < 1):
        raise ShiprollInputError(f"{where} max_mass_ratio: expected a fluid-mass ratio between 0 and 1, received {limit!r}")
    if limit < mass_lo:
        raise ShiprollInputError(f"{where} max_mass_ratio: expected at least the lower bound of mass_ratio "
                                 f"({mass_lo:g}), or no design is allowed; received {limit!r}")
    objective = table.get("objective")
    if objective is not None and objective not in OBJECTIVES:
        raise ShiprollInputError(f"{where} objective: expected one of {list(OBJECTIVES)}, received {objective!r}")
    points = _whole("points", table.get("points", 5), 2, where)
    refine = _whole("refine", table.get("refine", 1), 0, where)
    speeds = _speeds(table["froude_numbers"], where) if "froude_numbers" in table else None

    model = sweep_config_from({**data, "sweep": {FROUDE_KEY: [0.0]}}, path, default_method="floquet")
    base = model.base_model()
    if base.kind not in TANK_KINDS:
        raise ShiprollInputError(f"{path}: the model ({model.source}) has no tank to design: expected a model of kind "
                                 f"{' or '.join(sorted(TANK_KINDS))}, received {base.kind!r}")
    if objective is None:
        objective = IRREGULAR_OBJECTIVES[0] if model.method == IRREGULAR else OBJECTIVES[0]
    if objective == "largest_growth_rate" and model.method != "floquet":
        raise ShiprollInputError(f"{where} objective: 'largest_growth_rate' needs the Floquet maps ([map] method = "
                                 f"\"floquet\"), received method {model.method!r}")
    if (objective in IRREGULAR_OBJECTIVES) != (model.method == IRREGULAR):
        expected = (f"one of {list(IRREGULAR_OBJECTIVES)} with [map] method = \"irregular\"" if model.method == IRREGULAR
                    else f"[map] method = \"irregular\" (with an [irregular] table) for {objective!r}")
        raise ShiprollInputError(f"{where} objective: expected {expected}, received objective {objective!r} with method "
                                 f"{model.method!r}")
    speeds = speeds or (float(base.encounter.froude_number),)
    controller = base.tank.controller
    config = DesignConfig(model, bounds, float(limit), speeds, objective, points, refine,
                          _controller_bounds(controller_raw, controller, where),
                          _max_pump_power(table.get("max_pump_power"), controller, where, model.method))
    coarse = tuple((config.sweep_key(name), config.coarse_values(name)) for name in config.names)
    return replace(config, sweep=replace(model, parameters=(*coarse, (FROUDE_KEY, speeds))))


__all__ = ["CONTROLLER_PREFIX", "CONTROLLER_UNITS", "DesignConfig", "IRREGULAR_OBJECTIVES", "OBJECTIVES", "OBJECTIVE_UNITS", "PARAMETERS", "load_design_config", "tidy"]