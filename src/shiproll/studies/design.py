"""Tank design search (``shiproll design``): the U-tank tuning, fluid mass and damping, within given
bounds and a deadweight limit, that leave the smallest unstable area of the limits-of-stability
maps (Neves et al. 2007 Figs. 7-11) over the operating speeds, or the most negative largest Floquet
growth rate of those maps (the widest stability margin).

Conventions, stated once:

- a design is (tuning w_t / w4, fluid-mass ratio, damping ratio eta_t) in the conventions of
  ``shiproll.studies.coupled_design`` (physical tuning, Ribeiro e Silva et al. (2011) eq. 3; fluid
  mass / displacement; Ribeiro e Silva et al. (2011) eq. 4); each design is one sweep task per speed
  (``shiproll.studies.sweep.sweep_unstable_areas``), so it runs in this process or on Dask alike;
- the objective of a design is the mean (or the largest) over the speeds of its maps' unstable
  area [m] (unstable or capsized cells times the cell area in (w_e / w4, A_w); a failed cell, no
  result, counts in neither, its share recorded in ``failed_fraction``), or, with
  ``largest_growth_rate``, the largest over the speeds and the cells of its Floquet maps of the
  growth rate w_e ln|mu| / 2 pi [1/s] (``shiproll.studies.coupled.floquet_map``): positive when a
  cell is unstable; negative when every cell is stable, a disturbed roll then dying out at least
  that fast everywhere on the maps. A stability margin: it ranks the designs that leave no unstable
  area, where the area ties them all at 0, and ranks any of them above any design that leaves one;
  or, with the sweep method ``irregular`` (``mean_exceedance_probability``,
  ``largest_exceedance_probability``), the mean or the largest over the speeds of the probability that
  the roll exceeds the threshold within the exposure, weighted over the sea states, sum_i w_i P_i
  (docs/theory.md eq. 14.26), every design meeting the same realizations (the sweep's one seed);
- a design whose maps give no finite objective (every cell of a map failed) is recorded, not
  ranked and not on the trade-off front;
- a design over the deadweight limit is recorded and not mapped; one whose tank cannot be built
  in the ship (``feasible`` 0 at a speed) is recorded and skipped;
- the search: the coarse grid (``points`` per parameter from lo to hi), then ``refine`` rounds,
  each a grid of the best feasible design and its neighbours at half the previous spacing
  (best - h/2, best, best + h/2 per parameter, dropped outside the bounds); designs already
  evaluated are not mapped again. The best is the smallest objective, ties broken by the smaller
  fluid mass, then by the order the designs were evaluated in: the result is the same whatever
  the number of workers;
- the no-tank reference: the same maps with the tank removed (sweep key ``tank.present`` 0) at
  each speed;
- the trade-off front: for each fluid-mass ratio evaluated, the smallest objective of any feasible
  design with at most that fluid mass (non-increasing in the fluid mass); beside it the smallest
  objective at exactly that fluid mass.

A grid search: it finds the best design of the points it evaluates, not a global optimum (the
unstable area is a step function of the design on a finite map grid).
"""

import itertools
import json
import math
from contextlib import nullcontext

import numpy as np
import xarray as xr

from shiproll.descriptions.design import CONTROLLER_PREFIX, CONTROLLER_UNITS, OBJECTIVE_UNITS, DesignConfig, tidy
from shiproll.descriptions.sweep import FROUDE_KEY, IRREGULAR, TANK_PRESENT_KEY
from shiproll.errors import warn
from shiproll.studies.coupled_design import ship_room
from shiproll.studies.provenance import coordinate, provenance
from shiproll.studies.sweep import (CONNECT_TIMEOUT, SweepTask, check_breaking, grid_of, sweep_unstable_areas, task_executor,
                                    task_model)

EVALUATED, DOES_NOT_FIT, OVER_DEADWEIGHT, OVER_POWER = 0, 1, 2, 3
STATUS_MEANINGS = "evaluated tank_does_not_fit over_deadweight_limit over_pump_power_limit"
TANK_DIMENSIONS = {"length": "tank length (fore and aft)", "duct_width": "duct width (its centreline length)",
                   "duct_height": "duct height", "reservoir_width": "reservoir width",
                   "reservoir_height": "reservoir height", "fluid_height": "fluid height at rest in the reservoirs",
                   "duct_height_above_roll_axis": "duct centreline height above G"}


def coarse_designs(config: DesignConfig) -> list[tuple]:
    """The coarse grid: every (tuning, mass ratio, damping, the controller's searched keys) of the parameters'
    coarse values, the last fastest."""
    return list(itertools.product(*(config.coarse_values(n) for n in config.names)))


def refined_designs(config: DesignConfig, best: tuple, level: int) -> list[tuple]:
    """Refinement round ``level`` (1, 2, ...): the best design and its neighbours at the coarse
    spacing / 2^level along each parameter, those outside the bounds dropped."""
    axes = []
    for name, centre in zip(config.names, best):
        lo, hi = config.bound(name)
        step = config.spacing(name) / 2 ** level
        axes.append([tidy(v) for v in (centre - step, centre, centre + step) if lo <= tidy(v) <= hi] if step else [centre])
    return list(itertools.product(*axes))


def trade_off_front(mass_ratios, objectives, feasible) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The trade-off of objective against fluid mass over the feasible designs.

    Returns
    -------
    (masses, at_mass, front)
        The distinct fluid-mass ratios, ascending; the smallest objective at each; the smallest
        objective with at most that fluid mass (the Pareto front, non-increasing).
    """
    mass_ratios, objectives = np.asarray(mass_ratios, float), np.asarray(objectives, float)
    feasible = np.asarray(feasible, bool)
    masses = np.unique(mass_ratios[feasible])
    at_mass = np.array([np.min(objectives[feasible & (mass_ratios == m)]) for m in masses])
    return masses, at_mass, np.minimum.accumulate(at_mass) if at_mass.size else at_mass


def _objective(measures: np.ndarray, objective: str) -> float:
    """The objective of one design from its per-speed measure (unstable area or largest growth rate)."""
    return float(np.mean(measures) if objective.startswith("mean_") else np.max(measures))


def _measure_of(objective: str) -> str:
    return {"largest_growth_rate": "growth", "mean_exceedance_probability": "probability",
            "largest_exceedance_probability": "probability"}.get(objective, "area")


# the per-speed measures a design records: name -> (the sweep task's variable, the design's variable, its long
# name, units, the no-tank and best design's long names); the maps' and the irregular seas' (sweep method
# "irregular", docs/theory.md eq. 14.26)
MAP_MEASURES = {
    "area": ("unstable_area", "unstable_area", "unstable area of the design's map", "m", "unstable area without tank",
             "unstable area with the best design"),
    "growth": ("largest_growth_rate", "largest_growth_rate",
               "largest Floquet growth rate of the design's map (NaN for time-domain maps)", "1/s",
               "largest Floquet growth rate without tank", "largest Floquet growth rate with the best design"),
    "failed": ("failed_fraction", "failed_fraction",
               "share of the design's map where the integration failed (no result: in neither area)", "1",
               "share of the map without tank where the integration failed",
               "share of the best design's map where the integration failed"),
}
IRREGULAR_MEASURES = {
    "probability": ("weighted_exceedance_probability", "exceedance_probability",
                    "probability that |roll| exceeds the threshold within the exposure, weighted over the sea states "
                    "(sum_i w_i P_i)", "1", "the same without tank", "the same with the best design"),
    "probability_low": ("weighted_exceedance_low", "exceedance_probability_low",
                        "its lower bound, sum_i w_i of the sea states' lower confidence limits (a bound, not a "
                        "confidence interval)", "1", "the same without tank", "the same with the best design"),
    "probability_high": ("weighted_exceedance_high", "exceedance_probability_high",
                         "its upper bound, sum_i w_i of the sea states' upper confidence limits (a bound, not a "
                         "confidence interval)", "1", "the same without tank", "the same with the best design"),
    "capsize": ("weighted_capsize_probability", "capsize_probability",
                "probability of capsize within the exposure, weighted over the sea states", "1", "the same without tank",
                "the same with the best design"),
    "failed": ("failed_fraction", "failed_fraction", "share of the design's realizations that failed numerically (no "
               "trial)", "1", "the same without tank", "the same with the best design"),
}


# an active tank's per-speed measures (the sweep's PUMP_TASK_VARIABLES), beside the map's
PUMP_MEASURES = {
    "pump_power": ("peak_pump_power", "largest_pump_power",
                   "largest pump power of the design's map, its whole runs (the start from the initial heel too) over its "
                   "stable and unstable cells; NaN: no active tank", "W",
                   "largest pump power without tank (none: NaN)", "largest pump power with the best design"),
    "pump_energy": ("mean_pump_energy_per_hour", "mean_pump_energy_per_hour",
                    "mean over the design's map (its stable and unstable cells) of the pump's energy per hour", "kW h",
                    "the pump's energy per hour without tank (none: NaN)", "the pump's energy per hour with the best "
                                                                           "design"),
}


def is_active(config: DesignConfig) -> bool:
    """Whether the designs carry an active tank (the model's [controller] law, with the config's)."""
    tank = config.sweep.base_model().tank
    return tank is not None and tank.active


def measures_of(config: DesignConfig) -> dict:
    """The per-speed measures of the config's sweep method (:data:`MAP_MEASURES` or :data:`IRREGULAR_MEASURES`), with
    :data:`PUMP_MEASURES` for an active tank's maps."""
    if config.sweep.method == IRREGULAR:
        return IRREGULAR_MEASURES
    return {**MAP_MEASURES, **PUMP_MEASURES} if is_active(config) else MAP_MEASURES


class _Search:
    """The designs evaluated so far, in order, with their numbers."""

    def __init__(self, config: DesignConfig, run, progress):
        self.config, self.run, self.progress = config, run, progress
        self.designs, self.rounds, self.status = [], [], []
        self.measures = {name: [] for name in measures_of(config)}  # name -> per design, per speed
        self.maps = 0
        self.task_numbers = itertools.count()  # unique over the search (Dask keys are made of them)

    def _tasks(self, values_list):
        return [SweepTask(next(self.task_numbers), (), values) for values in values_list]

    def maps_of(self, values_list, label: str) -> tuple[dict, np.ndarray]:
        """({measure: value per task}, feasible per task) of the tasks of the given values."""
        measures = measures_of(self.config)
        if not values_list:
            return {name: np.empty(0) for name in measures}, np.empty(0, dtype=np.int8)
        tasks = self._tasks(values_list)
        with (self.progress(label) if self.progress else nullcontext()) as callback:
            ds = sweep_unstable_areas(self.config.sweep, tasks, executor=self.run, progress=callback)
        feasible = ds["feasible"].values
        self.maps += int((feasible == 1).sum())
        return {name: ds[spec[0]].values for name, spec in measures.items()}, feasible

    def evaluate(self, designs, level: int) -> None:
        known = set(self.designs)
        new = [d for d in dict.fromkeys(designs) if d not in known]
        speeds = self.config.froude_numbers
        mapped = [d for d in new if d[1] <= self.config.max_mass_ratio]
        keys = [self.config.sweep_key(n) for n in self.config.names]
        values = [(*zip(keys, d), (FROUDE_KEY, fn)) for d in mapped for fn in speeds]
        measured, feasible = self.maps_of(values, f"design maps, refinement {level}" if level else
                                          "design maps, coarse grid")
        measured = {name: v.reshape(-1, len(speeds)) for name, v in measured.items()}
        feasible = feasible.reshape(-1, len(speeds))
        row = {d: i for i, d in enumerate(mapped)}
        for d in new:
            self.designs.append(d)
            self.rounds.append(level)
            evaluated = d in row and (feasible[row[d]] == 1).all()
            status = EVALUATED if evaluated else DOES_NOT_FIT if d in row else OVER_DEADWEIGHT
            if evaluated and self._over_power(measured, row[d]):
                status = OVER_POWER
            self.status.append(status)
            for name, v in measured.items():
                self.measures[name].append(v[row[d]] if evaluated else np.full(len(speeds), np.nan))

    def _over_power(self, measured: dict, row: int) -> bool:
        """Whether a mapped design's pump went beyond the power limit at a speed (its maps' largest pump power over the
        whole runs: a law that stops the roll idles in the end, so its steady power says nothing of the pump it needs)."""
        limit = self.config.max_pump_power
        return limit is not None and bool(np.any(measured["pump_power"][row] > limit))

    def objectives(self) -> np.ndarray:
        """Each design's objective; a design over the power limit keeps its own (it is mapped) but is not ranked."""
        measures = self.measures[_measure_of(self.config.objective)]
        return np.array([_objective(m, self.config.objective) if s in (EVALUATED, OVER_POWER) else np.nan
                         for m, s in zip(measures, self.status)])

    def least_power(self) -> float:
        """The smallest largest pump power of the designs over the power limit [W]."""
        return min(float(np.nanmax(self.measures["pump_power"][i])) for i, s in enumerate(self.status) if s == OVER_POWER)

    def _energy(self, i: int) -> float:
        """A design's pump energy per hour, the mean over the speeds (0 without a pump)."""
        energy = self.measures.get("pump_energy")
        value = np.nanmean(energy[i]) if energy is not None and np.isfinite(energy[i]).any() else 0.0
        return float(value)

    def best(self) -> int | None:
        """The best design's number: smallest objective, then fluid mass, then the pump's energy, then evaluation
        order."""
        objectives = self.objectives()
        candidates = [i for i, s in enumerate(self.status) if s == EVALUATED and math.isfinite(objectives[i])]
        if not candidates:
            return None
        return min(candidates, key=lambda i: (objectives[i], self.designs[i][1], self._energy(i), i))


def design_search(config: DesignConfig, *, workers: int | None = None, scheduler: str | None = None,
                  progress=None, connect_timeout: float = CONNECT_TIMEOUT) -> xr.Dataset:
    """Search the tank design that minimises the objective (unstable area or largest growth rate) over
    the operating speeds (module docstring).

    Parameters
    ----------
    config : DesignConfig
    workers, scheduler, connect_timeout
        Where the maps run, as for ``shiproll.studies.sweep.run_sweep`` (default this process);
        one cluster for the whole search.
    progress : callable or None
        ``progress(label)`` returning a context manager that gives a ``(done, total)`` callback, one
        per batch of maps (no tank, the coarse grid, each refinement round).

    Returns
    -------
    xarray.Dataset
        On ``design`` (every design evaluated, in order): ``tuning_ratio``, ``mass_ratio``,
        ``damping_ratio``, ``fluid_mass`` [kg], ``status`` (0 evaluated, 1 the tank does not fit,
        2 over the deadweight limit), ``refinement_round`` (0 the coarse grid), ``objective`` (in
        the objective's units, m or 1/s), and ``unstable_area`` [m] and ``largest_growth_rate`` [1/s,
        NaN for time-domain maps] on (design, froude_number). On ``froude_number``: the unstable
        area and largest growth rate without tank and with the best design, and the area's reduction
        [%]. On ``front_mass_ratio``: the trade-off front ``front_objective`` (smallest objective
        with at most that fluid mass), ``smallest_objective_at_mass``, ``front_fluid_mass`` [kg].
        Scalars: the best design (``best_*``, its tank's dimensions ``best_tank_*`` [m]),
        ``no_tank_objective``, ``objective_change`` (best minus no tank), ``objective_reduction``
        [%, the area objectives], ``maps_computed``, ``displacement`` [kg], ``max_mass_ratio``.
        All NaN for the best when no design is feasible (with a warning).
    """
    sweep = config.sweep
    check_breaking(sweep)
    room = ship_room(sweep.base_model())
    speeds = config.froude_numbers
    with task_executor(sweep, workers, scheduler, connect_timeout) as run:
        search = _Search(config, run, progress)
        no_tank = search.maps_of([((TANK_PRESENT_KEY, 0), (FROUDE_KEY, fn)) for fn in speeds], "design maps, no tank")[0]
        search.evaluate(coarse_designs(config), 0)
        for level in range(1, config.refine + 1):
            best = search.best()
            if best is None:
                break
            search.evaluate(refined_designs(config, search.designs[best], level), level)
    best = search.best()
    if best is None and OVER_POWER in search.status:
        warn(f"{config.path} [design]: max_pump_power: no design within the bounds stays within the power limit "
             f"{config.max_pump_power:g} W (the least needed {search.least_power():.4g} W); raise it or search lower "
             "gains")
    elif best is None:
        warn(f"{config.path} [design]: no design within the bounds fits the ship under the deadweight limit; "
             "widen the bounds or move the tank")
    return _dataset(config, search, best, no_tank, room)


def _controller_variable(key: str) -> str:
    """The design's variable of a searched controller key: ``controller.damping_gain`` -> ``controller_damping_gain``."""
    return key.replace(".", "_")


def _var(dims, values, long_name: str, units: str, **attrs):
    return (dims, values, {"long_name": long_name, "units": units, **attrs})


def _dataset(config: DesignConfig, search: _Search, best: int | None, no_tank: dict, room) -> xr.Dataset:
    names = config.names
    designs = np.array(search.designs, dtype=float).reshape(-1, len(names))
    displacement = math.nan if room.displacement is None else float(room.displacement)
    objectives = search.objectives()
    status = np.array(search.status, dtype=np.int8)
    measures = measures_of(config)
    measured = {name: np.array(values).reshape(len(designs), -1) for name, values in search.measures.items()}
    no_tank_objective = _objective(no_tank[_measure_of(config.objective)], config.objective)
    irregular = config.sweep.method == IRREGULAR
    units = OBJECTIVE_UNITS[config.objective]
    what = config.objective.replace("_", " ")

    def reduction(with_tank, without):
        return np.where(without > 0, 100.0 * (1.0 - with_tank / np.where(without > 0, without, 1.0)), np.nan)

    dims = ("design",)
    data = {
        "tuning_ratio": _var(dims, designs[:, 0], "tank tuning w_t / w4 (physical, Lloyd)", "1"),
        "mass_ratio": _var(dims, designs[:, 1], "tank fluid mass / ship displacement", "1"),
        "damping_ratio": _var(dims, designs[:, 2], "tank damping ratio eta_t", "1"),
        "fluid_mass": _var(dims, designs[:, 1] * displacement, "tank fluid mass", "kg"),
        "status": _var(dims, status, "0 evaluated, 1 the tank does not fit the ship, 2 over the deadweight limit, "
                                     "3 over the pump power limit (mapped, not ranked)", "1",
                       flag_values=np.array([EVALUATED, DOES_NOT_FIT, OVER_DEADWEIGHT, OVER_POWER], dtype=np.int8),
                       flag_meanings=STATUS_MEANINGS),
        "refinement_round": _var(dims, np.array(search.rounds, dtype=np.int64), "0 the coarse grid, n the n-th refinement", "1"),
        "objective": _var(dims, objectives, f"{what} over the speeds", units),
        **{_controller_variable(key): _var(dims, designs[:, k], f"{key} (a design parameter)",
                                           CONTROLLER_UNITS[key[len(CONTROLLER_PREFIX):]])
           for k, key in enumerate(names) if key.startswith(CONTROLLER_PREFIX)},
    }
    for name, (_, variable, text, unit, without, _) in measures.items():
        data[variable] = _var(("design", "froude_number"), measured[name], text, unit)
        data[f"no_tank_{variable}"] = _var(("froude_number",), no_tank[name], without, unit)
    computed = ("irregular-sea tasks computed (each every sea state at one speed; the no-tank ones included)" if irregular
                else "limits-of-stability maps computed (the no-tank ones included)")
    scalars = {"no_tank_objective": (no_tank_objective, f"{what} without tank", units),
               "maps_computed": (search.maps, computed, "1"),
               "designs_evaluated": (int((status == EVALUATED).sum()), "designs mapped at every speed", "1"),
               "displacement": (displacement, "ship displacement", "kg"),
               "max_mass_ratio": (config.max_mass_ratio, "deadweight limit: largest fluid mass / displacement", "1"),
               "max_pump_power": (math.nan if config.max_pump_power is None else config.max_pump_power,
                                  "power limit: largest pump power of a design's maps (NaN: none)", "W")}
    if best is not None:
        model, _, _, _ = task_model(config.sweep, SweepTask(-1, (), tuple(zip((config.sweep_key(n) for n in names),
                                                                               search.designs[best]))))
        tank = model.tank.tank
        scalars.update({
            "best_design": (best, "number of the best design", "1"),
            "best_tuning_ratio": (designs[best, 0], "best design: tank tuning w_t / w4 (physical, Lloyd)", "1"),
            "best_mass_ratio": (designs[best, 1], "best design: fluid mass / displacement", "1"),
            "best_damping_ratio": (designs[best, 2], "best design: tank damping ratio eta_t", "1"),
            "best_fluid_mass": (tank.fluid_mass, "best design: tank fluid mass", "kg"),
            "best_objective": (objectives[best], f"best design: {what}", units),
            "objective_change": (objectives[best] - no_tank_objective, "best design's objective minus no tank's", units),
            # a growth rate has no zero to count a share from: its change only
            "objective_reduction": (float(reduction(objectives[best], no_tank_objective)) if units != "1/s" else math.nan,
                                    "objective removed by the best design, against no tank (the area and probability "
                                    "objectives)", "%"),
            **{f"best_tank_{k}": (float(getattr(tank, k)), f"best design: {text}", "m") for k, text in TANK_DIMENSIONS.items()},
            **{f"best_{_controller_variable(key)}": (designs[best, k], f"best design: {key}",
                                                     CONTROLLER_UNITS[key[len(CONTROLLER_PREFIX):]])
               for k, key in enumerate(names) if key.startswith(CONTROLLER_PREFIX)},
        })
    for name, (_, variable, _, unit, _, with_best) in measures.items():
        values = measured[name][best] if best is not None else np.full(len(config.froude_numbers), np.nan)
        data[f"best_{variable}"] = _var(("froude_number",), values, with_best, unit)
    headline = "probability" if irregular else "area"
    variable = measures[headline][1]
    data[f"{variable}_reduction"] = _var(("froude_number",), reduction(data[f"best_{variable}"][1], no_tank[headline]),
                                         f"{'exceedance probability' if irregular else 'unstable area'} removed by the "
                                         "best design, against no tank", "%")
    for name, (value, text, unit) in scalars.items():
        data[name] = _var((), value, text, unit)

    masses, at_mass, front = trade_off_front(designs[:, 1], objectives, (status == EVALUATED) & np.isfinite(objectives))
    front_dims = ("front_mass_ratio",)
    data["front_objective"] = _var(front_dims, front, "trade-off front: smallest objective with at most this fluid mass",
                                   units)
    data["smallest_objective_at_mass"] = _var(front_dims, at_mass, "smallest objective at this fluid mass", units)
    data["front_fluid_mass"] = _var(front_dims, masses * displacement, "tank fluid mass", "kg")

    coords = {"design": coordinate(np.arange(len(designs)), "design", "design number (the order evaluated)", "1"),
              "froude_number": coordinate(np.asarray(config.froude_numbers), "froude_number", "Froude number", "1"),
              "front_mass_ratio": coordinate(masses, "front_mass_ratio", "tank fluid mass / ship displacement", "1")}
    sweep = config.sweep
    inputs = {"config": str(config.path), "model": sweep.source,
              "bounds": {k: list(v) for k, v in (*config.bounds, *config.controller_bounds)},
              "max_pump_power": "none" if config.max_pump_power is None else config.max_pump_power,
              "max_mass_ratio": config.max_mass_ratio, "froude_numbers": list(config.froude_numbers),
              "objective": config.objective, "points": config.points, "refine": config.refine}
    if irregular:
        inputs["irregular"] = sweep.irregular.canonical()
    else:
        ratios, amplitudes = grid_of(sweep)
        inputs["grid"] = {"frequency_ratio": [float(ratios.min()), float(ratios.max()), int(ratios.size)],
                          "wave_amplitude": [float(amplitudes.min()), float(amplitudes.max()), int(amplitudes.size)]}
    ds = xr.Dataset(data, coords=coords,
                    attrs={**provenance("design_search", inputs, {"method": sweep.method, "model_digest": sweep.digest}),
                           "objective": config.objective, "method": sweep.method,
                           "controller": config.sweep.base_model().tank.controller.law if is_active(config) else "passive",
                           "controller_parameters": json.dumps([k for k, _ in config.controller_bounds]),
                           "search": "grid search: the coarse grid, then refinement rounds at half the spacing around "
                                     "the best feasible design; not a global optimiser"})
    return ds


def design_summary(ds: xr.Dataset) -> dict:
    """The search's headline numbers from its Dataset (for ``--json`` and the report): the best
    design, its unstable area (irregular seas: its weighted exceedance probability, with its bounds,
    and capsize probability) per speed against no tank, the trade-off front, every design, and
    the number of maps computed. Masses in kg, areas in m, reductions in %."""
    def number(name):
        value = ds[name].values.item() if name in ds else math.nan
        return None if isinstance(value, float) and not math.isfinite(value) else value

    speeds = ds["froude_number"].values.tolist()
    searched = json.loads(ds.attrs.get("controller_parameters", "[]"))
    best = None
    if "best_design" in ds:
        best = {"design": number("best_design"), "tuning_ratio": number("best_tuning_ratio"),
                "mass_ratio": number("best_mass_ratio"), "damping_ratio": number("best_damping_ratio"),
                "fluid_mass": number("best_fluid_mass"), "fluid_mass_t": number("best_fluid_mass") / 1000.0,
                "objective": number("best_objective"),
                "tank": {k: number(f"best_tank_{k}") for k in TANK_DIMENSIONS},
                **({"controller": {key: number(f"best_{_controller_variable(key)}") for key in searched}}
                   if searched else {})}

    def listed(values):
        return [None if not math.isfinite(v) else float(v) for v in np.asarray(values, dtype=float)]

    irregular = ds.attrs["method"] == IRREGULAR
    measures = IRREGULAR_MEASURES if irregular else MAP_MEASURES
    if f"best_{PUMP_MEASURES['pump_power'][1]}" in ds:  # an active tank's search
        measures = {**measures, **PUMP_MEASURES}
    headline = measures["probability" if irregular else "area"][1]
    per_speed = [{"froude_number": fn, "reduction": r} for fn, r in zip(speeds, listed(ds[f"{headline}_reduction"]))]
    for _, variable, *_ in measures.values():
        for row, without, with_best in zip(per_speed, listed(ds[f"no_tank_{variable}"]), listed(ds[f"best_{variable}"])):
            row[f"{variable}_without_tank"], row[f"{variable}_best"] = without, with_best
    front = [{"mass_ratio": m, "fluid_mass": f, "front_objective": o, "smallest_objective_at_mass": s}
             for m, f, o, s in zip(ds["front_mass_ratio"].values.tolist(), listed(ds["front_fluid_mass"]),
                                   listed(ds["front_objective"]), listed(ds["smallest_objective_at_mass"]))]
    status = STATUS_MEANINGS.split()
    per_design = (("exceedance_probability", "capsize_probability") if irregular else
                  ("unstable_area", "largest_growth_rate", *(spec[1] for name, spec in PUMP_MEASURES.items()
                                                            if name in measures)))
    designs = [{"design": int(i), "tuning_ratio": float(t), "mass_ratio": float(m), "damping_ratio": float(d),
                "fluid_mass": float(f), "status": status[int(s)], "refinement_round": int(r), "objective": o,
                **{key: float(ds[_controller_variable(key)].values[k]) for key in searched},
                **{name: listed(ds[name].values[k]) for name in per_design}}
               for k, (i, t, m, d, f, s, r, o) in enumerate(zip(ds["design"].values, ds["tuning_ratio"].values,
                                                                ds["mass_ratio"].values, ds["damping_ratio"].values,
                                                                ds["fluid_mass"].values, ds["status"].values,
                                                                ds["refinement_round"].values, listed(ds["objective"])))]
    units = OBJECTIVE_UNITS[ds.attrs["objective"]]
    return {"objective": ds.attrs["objective"], "method": ds.attrs["method"], "best": best,
            "no_tank_objective": number("no_tank_objective"), "objective_change": number("objective_change"),
            "objective_reduction": number("objective_reduction"),
            "per_speed": per_speed, "trade_off": front, "designs": designs, "maps_computed": number("maps_computed"),
            "designs_evaluated": number("designs_evaluated"), "max_mass_ratio": number("max_mass_ratio"),
            "controller": ds.attrs.get("controller", "passive"), "max_pump_power": number("max_pump_power"),
            "units": {"fluid_mass": "kg", "fluid_mass_t": "t", "objective": units, "best_objective": units,
                      "no_tank_objective": units, "objective_change": units, "front_objective": units,
                      **{variable: unit for _, variable, _, unit, *_ in measures.values()},
                      "objective_reduction": "%", "reduction": "%", "tank": "m"}}


__all__ = ["DOES_NOT_FIT", "EVALUATED", "IRREGULAR_MEASURES", "MAP_MEASURES", "OVER_DEADWEIGHT", "OVER_POWER",
           "PUMP_MEASURES", "coarse_designs", "is_active",
           "design_search", "design_summary", "measures_of", "refined_designs", "trade_off_front"]