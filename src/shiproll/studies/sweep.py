"""Design sweeps: the cartesian product of a sweep config's parameters (``shiproll.descriptions.sweep``),
each task one limits-of-stability map (``shiproll.studies.coupled.stability_map`` or ``floquet_map``)
or, with method ``irregular``, the probability of large roll over a set of sea states
(``shiproll.studies.irregular.irregular_study``), all of them in one Zarr store, run in this process
or on a Dask cluster, resumable.

Conventions, stated once:

- a task is one point of the product, numbered in a fixed order (the config's keys in order, the
  last fastest); its design is applied as: the generic keys on the model file, then ``ship.gm``,
  then the tank design (tuning, mass ratio, damping: ``studies.coupled_design.with_tank_design``,
  relative to the w4 of the task's ship), or with ``tank.present`` 0 the ship without its tank;
- ``ship.gm`` on a hull: KG = KM - GM, KM = KB + BM of the loading (displacement and trim fixed, so
  KM does not depend on KG); the tank stays where it is in the hull, so its duct height above G
  changes by KG0 - KG; the hydrodynamic table of the model's own loading is kept for every GM
  (heave and pitch added mass, damping and wave forces about G change with KG only through the
  surge terms, which the table does not hold);
- a design that cannot be built (the tank does not fit the hull, holds more fluid than the ship
  displaces, cannot reach the tuning) is an infeasible task: ``feasible`` 0, no map, not an error,
  its one-line error kept in ``infeasible_reason``;
- an irregular task: the task's model (one: its design) meets ``realizations`` random-phase
  realizations of each sea state of the config's [irregular] table from the config's one seed
  (``irregular_study`` spawns one child per sea state), so every design meets the same waves of a sea
  state at a speed (common random numbers); per sea state the probability that the roll exceeds the
  threshold within the exposure, its interval, the capsize probability, trials and failed counts;
  per task the scatter-weighted probability sum_i w_i P_i and the same weighting of the limits, a
  bound (``shiproll.solvers.exceedance.scatter_weighted``, docs/theory.md eq. 14.26);
- the store (docs/architecture.md, "Sweep store"): dims = the swept keys (labelled by their values)
  + wave_amplitude + frequency_ratio (an irregular sweep: + sea); every variable chunked one task per
  chunk; ``task_done`` 1 written only after the task's region, so a task without it is computed again
  on ``resume``; float variables NaN and integer ones -1 until computed (and for an infeasible task's
  map).
"""

import itertools
import json
import math
import os
import re
import time
import uuid
from collections import OrderedDict
from contextlib import contextmanager, nullcontext
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import xarray as xr

from shiproll import __version__
from shiproll.descriptions.coupled import HULL_KINDS, TANK_KINDS, ModelFile
from shiproll.descriptions.sweep import (GM_KEY, IRREGULAR, TANK_DESIGN_KEYS, TANK_PRESENT_KEY, SweepConfig,
                                        active_somewhere)
from shiproll.descriptions.tank import check_tank_fits, check_tank_mass
from shiproll.errors import ShiprollInputError, warn
from shiproll.models.hydrostatics import hydrostatics
from shiproll.solvers.exceedance import scatter_weighted
from shiproll.studies.coupled import (PUMP_VARIABLES, STATE_NAMES, UNSTABLE_AREA_DEFINITION, hydrodynamic_table,
                                      resolve_model, stability_map)
from shiproll.studies.coupled_design import resolved_with, ship_room, tank_design, with_tank_design, without_tank
from shiproll.studies.provenance import coordinate, library_versions
from shiproll.studies.pump import pump_over_cells

STORE_KIND = "shiproll sweep"
MAP_DIMS = ("wave_amplitude", "frequency_ratio")
SEA_DIMS = ("sea",)  # an irregular task's variables per sea state
DONE = "task_done"
REASON = "infeasible_reason"  # a string variable on the swept keys
NOT_COMPUTED = -1  # int8 variables before their task is computed, and an infeasible task's map
RETRIES = 3  # Dask retries of a task whose worker died or that raised
CONNECT_TIMEOUT = 10.0  # [s] to reach a Dask scheduler
GM_CONVENTION = ("ship.gm with a hull: KG = KM - GM (KM of the loading's displacement and trim); the tank stays "
                 "in place in the hull (duct height above G shifted by KG0 - KG); the hydrodynamic table of the "
                 "model's loading kept; roll kinds: GM set with the roll inertia kept (w4 scales as sqrt(GM))")

# the map's variables: name -> (dtype, long name, units); which of them a model has: _map_variables
_TIME_DOMAIN = {
    "roll_amplitude": ("f8", "steady roll amplitude", "rad"),
    "heave_amplitude": ("f8", "steady heave amplitude", "m"),
    "pitch_amplitude": ("f8", "steady pitch amplitude", "rad"),
    "tank_amplitude": ("f8", "steady tank fluid angle amplitude", "rad"),
    "previous_roll_amplitude": ("f8", "roll amplitude over the record window before the last", "rad"),
    "state": ("i1", "outcome: -1 not computed, 0 stable, 1 unstable, 2 capsized, 3 failed", "1"),
    "event_time": ("f8", "time of capsize or failure", "s"),
    "periods_integrated": ("f8", "encounter periods integrated (fewer: stopped early, died out or capsized, or failed)", "1"),
    "outside_fit_box": ("i1", "steady motion outside the restoring's fit box (the polynomial extrapolated)", "1"),
    "tank_beyond_model": ("i1", "tank fluid angle past the U-tube model's validity (duct uncovered or reservoir full)", "1"),
}
_FLOQUET = {
    "largest_multiplier": ("f8", "largest Floquet multiplier modulus of roll (and tank)", "1"),
    "growth_rate": ("f8", "Floquet exponent of the largest multiplier, w_e ln|mu| / 2 pi", "1/s"),
    "state": ("i1", "onset: -1 not computed, 0 stable, 1 unstable, 3 numerical failure", "1"),
    "heave_amplitude": ("f8", "heave amplitude of the upright response", "m"),
    "pitch_amplitude": ("f8", "pitch amplitude of the upright response", "rad"),
}
# an irregular task's variables per sea state (at the config's one threshold)
_IRREGULAR = {
    "exceedance_probability": ("f8", "probability that |roll| exceeds the threshold within the exposure", "1"),
    "ci_low": ("f8", "its confidence interval over the exposure, low", "1"),
    "ci_high": ("f8", "its confidence interval over the exposure, high", "1"),
    "record_probability": ("f8", "share of the records whose |roll| exceeds the threshold", "1"),
    "capsize_probability": ("f8", "probability of capsize within the exposure", "1"),
    "trials": ("i4", "realizations counted (not failed); -1 not computed", "1"),
    "failed": ("i4", "realizations that failed numerically (left out of the probabilities); -1 not computed", "1"),
}
# one number per task
_FEASIBLE = {"feasible": ("i1", "1 the design was built and mapped, 0 infeasible (no map), -1 not computed", "1")}
_IRREGULAR_TASK = {
    "weighted_exceedance_probability": ("f8", "sum_i w_i P_i over the sea states, w_i their weights (NaN where a sea "
                                              "state of weight > 0 has no trial)", "1"),
    "weighted_exceedance_low": ("f8", "sum_i w_i of the sea states' lower confidence limits: a lower bound, not a "
                                      "confidence interval", "1"),
    "weighted_exceedance_high": ("f8", "sum_i w_i of the sea states' upper confidence limits: an upper bound, not a "
                                       "confidence interval", "1"),
    "weighted_capsize_probability": ("f8", "sum_i w_i of the sea states' capsize probabilities", "1"),
    "failed_fraction": ("f8", "share of the task's realizations that failed numerically (no trial)", "1"),
}
# an active tank's numbers per task (``shiproll.studies.pump``: over the map's stable and unstable cells, or an irregular
# task's records of every sea state), NaN where the task's tank is passive or absent; in a store whose sweep has an
# active tank in some task (``_active``)
PUMP_TASK_VARIABLES = {
    "largest_pump_power": ("f8", "largest pump power |dp Q| over the map's stable and unstable cells (NaN: no active "
                                 "tank)", "W"),
    "peak_pump_power": ("f8", "largest pump power |dp Q| of the whole runs (the start from the initial heel too) of "
                              "the map's stable and unstable cells (NaN: no active tank)", "W"),
    "mean_pump_energy_per_hour": ("f8", "mean over the map's stable and unstable cells of the energy the pump draws per "
                                        "hour (NaN: no active tank)", "kW h"),
    "mean_pump_saturated_fraction": ("f8", "mean over the map's stable and unstable cells of the share of steps at "
                                           "which a pump limit cut the pressure (NaN: no active tank)", "1"),
}
# the map variables of the pump (``studies.coupled.PUMP_VARIABLES``) in the store's form
_PUMP_MAP = {name: ("f8", text, units) for name, (units, text) in PUMP_VARIABLES.items()}
TASK_VARIABLES = {
    **_FEASIBLE,
    "unstable_area": ("f8", UNSTABLE_AREA_DEFINITION, "m"),
    "unstable_fraction": ("f8", "share of the map's points unstable", "1"),
    "capsized_fraction": ("f8", "share of the map's points capsized", "1"),
    "failed_fraction": ("f8", "share of the map's points where the integration failed (no result: in neither area)", "1"),
    "integrated_fraction": ("f8", "share of the map's point-periods integrated, early termination (NaN for Floquet maps)",
                            "1"),
    "largest_growth_rate": ("f8", "largest Floquet growth rate of the map's cells (NaN for time-domain maps)", "1/s"),
    "mean_growth_rate": ("f8", "mean over the map of the Floquet growth rate (NaN for time-domain maps)", "1/s"),
    "natural_frequency": ("f8", "calm-water roll natural frequency w4, tank fluid frozen", "rad/s"),
    "gm": ("f8", "calm-water GM", "m"),
    "kg": ("f8", "KG of the loading (NaN without a hull)", "m"),
    "froude_number": ("f8", "Froude number", "1"),
    "tank_tuning_ratio": ("f8", "tank tuning w_t / w4 (physical, Lloyd; NaN without a tank)", "1"),
    "tank_mass_ratio": ("f8", "tank fluid mass / ship displacement", "1"),
    "tank_damping_ratio": ("f8", "tank damping ratio eta_t", "1"),
    "tank_fluid_mass": ("f8", "tank fluid mass", "kg"),
    REASON: ("T", "why the design is infeasible: the one-line error of building or mapping it ('' otherwise)", ""),
    DONE: ("i1", "1 once the task's region is written whole (its completion marker, written last)", "1"),
}


_DESIGN_NUMBERS = ("natural_frequency", "gm", "kg", "froude_number", "tank_tuning_ratio", "tank_mass_ratio",
                   "tank_damping_ratio", "tank_fluid_mass", REASON, DONE)
IRREGULAR_TASK_VARIABLES = {**_FEASIBLE, **_IRREGULAR_TASK, **{k: TASK_VARIABLES[k] for k in _DESIGN_NUMBERS}}


def task_variables(config: SweepConfig) -> dict:
    """The one-number-per-task variables of the config's method: :data:`TASK_VARIABLES` for the maps,
    :data:`IRREGULAR_TASK_VARIABLES` for irregular seas, with :data:`PUMP_TASK_VARIABLES` where a task has an
    active tank."""
    own = IRREGULAR_TASK_VARIABLES if config.method == IRREGULAR else TASK_VARIABLES
    return {**own, **PUMP_TASK_VARIABLES} if _active(config) else own


def _active(config: SweepConfig) -> bool:
    """Whether some task of the sweep has an active tank (its maps then have the pump's variables)."""
    return active_somewhere(_base_model(config), config.parameters)


def _fill(name: str, dtype: str):
    """A task variable's value before its task is computed."""
    return {"f8": np.nan, "T": ""}.get(dtype, 0 if name == DONE else NOT_COMPUTED)


def _attrs(text: str, units: str) -> dict:
    return {"long_name": text, "units": units} if units else {"long_name": text}


@dataclass(frozen=True)
class SweepTask:
    """One point of a sweep: its number, its index along each swept key, and its values."""

    index: int
    position: tuple
    values: tuple

    @property
    def label(self) -> str:
        return ", ".join(f"{k} = {v}" if isinstance(v, str) else f"{k} = {v:g}" for k, v in self.values)


def sweep_tasks(config: SweepConfig) -> list[SweepTask]:
    """The tasks of a sweep: the cartesian product of its values, the config's last key fastest."""
    lists = [values for _, values in config.parameters]
    return [SweepTask(n, position, tuple((k, lists[j][p]) for j, (k, p) in enumerate(zip(config.keys, position))))
            for n, position in enumerate(itertools.product(*(range(len(v)) for v in lists)))]


def grid_of(config: SweepConfig) -> tuple[np.ndarray, np.ndarray]:
    """The map grid of every task: w_e / w4 [-] and wave amplitudes [m]."""
    ratios, amplitudes = _base_model(config).grid
    return ratios.values, amplitudes.values


def _task_grid(config: SweepConfig) -> tuple[tuple, dict]:
    """The dims of a task's own variables and their coordinates: the map's (wave_amplitude,
    frequency_ratio), or an irregular task's sea states (``sea``, with H_s, T_p, T_z, count and weight;
    their one spectrum is an attribute of the store)."""
    if config.method == IRREGULAR:
        spec = config.irregular
        seas = spec.seas

        def period(name):
            return [math.nan if getattr(sea, name) is None else float(getattr(sea, name)) for sea in seas]

        return SEA_DIMS, {
            "sea": coordinate(np.arange(len(seas)), "sea", "sea state number", "1"),
            "significant_height": ("sea", np.array([sea.significant_height for sea in seas], dtype=float),
                                   {"long_name": "significant wave height H_s", "units": "m"}),
            "peak_period": ("sea", np.array(period("peak_period")), {"long_name": "peak period T_p (NaN: given by T_z)",
                                                                    "units": "s"}),
            "zero_crossing_period": ("sea", np.array(period("zero_crossing_period")),
                                     {"long_name": "zero-crossing period T_z (NaN: given by T_p)", "units": "s"}),
            "sea_count": ("sea", np.array(spec.counts, dtype=float), {"long_name": "occurrences of the sea state as given",
                                                                      "units": "1"}),
            "sea_weight": ("sea", np.array(spec.weights, dtype=float),
                           {"long_name": "weight w_i = count_i / sum of the counts", "units": "1"})}
    ratios, amplitudes = grid_of(config)
    return MAP_DIMS, {"frequency_ratio": coordinate(ratios, "frequency_ratio", "encounter frequency / roll natural frequency",
                                                    "1"),
                      "wave_amplitude": coordinate(amplitudes, "wave_amplitude", "wave amplitude", "m")}


def _base_model(config: SweepConfig) -> ModelFile:
    key = (config.digest, "model")
    if key not in _SHIPS:
        _SHIPS[key] = config.base_model()
    return _SHIPS[key]


def _map_variables(config: SweepConfig) -> dict:
    base = _base_model(config)
    if config.method == IRREGULAR:
        return dict(_IRREGULAR)
    if config.method == "floquet":
        return dict(_FLOQUET)
    out = dict(_TIME_DOMAIN)
    if not (base.kind in HULL_KINDS and base.restoring == "neves-rodriguez"):
        del out["outside_fit_box"]
    if base.kind not in TANK_KINDS:
        del out["tank_beyond_model"]
    if _active(config):
        out.update(_PUMP_MAP)
    return out


# Per process: the resolved ship of the tasks that share their ship (hydrostatics, restoring and
# hydrodynamic table computed once), a few of them.
_SHIPS: OrderedDict = OrderedDict()
_SHIPS_KEPT = 8


def _with_gm(model: ModelFile, gm: float) -> tuple[ModelFile, float]:
    """A hull model at calm GM ``gm`` (module docstring): (model, KG)."""
    hull = model.ship
    loading = hull.ship.loading
    statics = hydrostatics(loading.offsets, loading.kg, loading.draft, loading.displacement, loading.density, loading.trim)
    kg = float(statics["kb"] + statics["bm"] - gm)
    ship = replace(hull, ship=replace(hull.ship, loading=replace(loading, kg=kg)))
    model = replace(model, ship=ship)
    if model.tank is not None:  # fixed in the hull: G moved up by kg - kg0
        lz = model.tank.lz - (kg - loading.kg)
        model = replace(model, tank=replace(model.tank, lz=lz,
                                            tank=replace(model.tank.tank, duct_height_above_roll_axis=lz)))
    return model, kg


def _ship_of(config: SweepConfig, ship_values: tuple):
    """(resolved ship without its tank, ship room) of the tasks with these ship and simulation values."""
    key = (config.digest, ship_values)
    if key in _SHIPS:
        _SHIPS.move_to_end(key)
        return _SHIPS[key]
    values = dict(ship_values)
    model = config.model_with(values)
    table = None
    if model.kind in HULL_KINDS:
        table = _base_table(config)
        if GM_KEY in values:
            model, _ = _with_gm(model, values[GM_KEY])
    entry = (resolve_model(without_tank(model), table=table), ship_room(model))
    _SHIPS[key] = entry
    while len(_SHIPS) > _SHIPS_KEPT:
        _SHIPS.popitem(last=False)
    return entry


def _base_table(config: SweepConfig, progress=None, notify=None):
    key = (config.digest, "table")
    if key not in _SHIPS:
        _SHIPS[key] = hydrodynamic_table(_base_model(config), progress=progress, notify=notify)
    return _SHIPS[key]


def shared_hydrodynamics(config: SweepConfig, *, progress=None, notify=None):
    """The hydrodynamic table every task of a hull-kind sweep shares (None for the roll kinds), here
    and now: a Capytaine run (a hull without a table) reports itself through ``progress`` and
    ``notify`` (as ``shiproll.studies.hydrodynamics.capytaine_coefficients`` takes them) before the
    tasks start; the tasks of this process then reuse the table, Dask workers on this machine read it
    from the disk cache (workers on other machines compute their own)."""
    if _base_model(config).kind not in HULL_KINDS:
        return None
    return _base_table(config, progress, notify)


def task_model(config: SweepConfig, task: SweepTask):
    """The task's design: (model file, runnable model, ship room, KG or NaN). Raises
    ShiprollInputError when the design cannot be built (the task is then infeasible)."""
    values = dict(task.values)
    ship_values = tuple((k, v) for k, v in task.values if k.startswith(("ship.", "simulation.")))
    resolved, room = _ship_of(config, ship_values)
    model = config.model_with(values)
    kg = math.nan
    if model.kind in HULL_KINDS:
        if GM_KEY in values:
            model, kg = _with_gm(model, values[GM_KEY])
        else:
            kg = model.ship.ship.loading.kg
    design = {arg: values[key] for key, arg in TANK_DESIGN_KEYS.items() if key in values}
    if values.get(TANK_PRESENT_KEY, 1) == 0:
        model = without_tank(model)
    elif design:
        model = with_tank_design(model, room=room, **design)
    if model.tank is not None:
        source = f"{config.path}: task {task.index} ({task.label}) [tank]"
        if room.offsets is not None:
            check_tank_fits(model.tank.tank, room.offsets, room.kg, room.x_g, source)
        if room.displacement is not None:
            check_tank_mass(model.tank.tank, room.displacement, source)
    return model, resolved_with(resolved, model), room, kg


def irregular_settings(config: SweepConfig):
    """The ``IrregularSettings`` of an irregular sweep's tasks: the config's [irregular] numbers, one
    threshold (the task's result), the study's defaults for the settings not given."""
    from shiproll.studies.irregular import IrregularSettings

    spec = config.irregular
    return IrregularSettings(duration=spec.duration, realizations=spec.realizations, seed=spec.seed,
                             thresholds=(spec.threshold,), exposure=spec.exposure, **dict(spec.options))


def check_breaking(config: SweepConfig) -> None:
    """The one-line error of an irregular sweep's sea state steeper than the breaking limit H_s / lambda_p of
    DNV-RP-C205 section 3.5.5.4 (``models.irregular_waves.limiting_steepness``), such a sea not being observed,
    as ``shiproll irregular`` refuses one; nothing for the map methods."""
    if config.method != IRREGULAR:
        return
    from shiproll.models.irregular_waves import steepness_and_limit

    for sea in config.irregular.seas:
        steepness, limit = steepness_and_limit(sea)
        if steepness > limit:
            raise ShiprollInputError(f"{sea.source}: expected a sea state within the breaking limit H_s / lambda_p <= "
                                     f"{limit:.3g} (DNV-RP-C205 section 3.5.5.4), received H_s {sea.significant_height:g} m "
                                     f"with steepness {steepness:.3g}: give a lower H_s or a longer period")


def _irregular_numbers(config: SweepConfig, runnable, model: ModelFile) -> tuple[dict, dict]:
    """An irregular task's per-sea variables and its weighted numbers (module docstring)."""
    from shiproll.studies.irregular import irregular_study

    spec = config.irregular
    ds = irregular_study({"design": runnable}, list(spec.seas), [model.encounter.froude_number], spec.heading,
                         irregular_settings(config), run=model.run)
    at = {"tank": 0, "froude_number": 0}
    per_sea = {name: ds[name].isel(at, missing_dims="ignore") for name in _IRREGULAR}
    per_sea = {name: (v.isel(threshold=0) if "threshold" in v.dims else v).values for name, v in per_sea.items()}
    weighted = scatter_weighted(per_sea["exceedance_probability"], per_sea["ci_low"], per_sea["ci_high"],
                                per_sea["trials"], spec.weights)
    capsize = scatter_weighted(per_sea["capsize_probability"], per_sea["capsize_probability"],
                               per_sea["capsize_probability"], per_sea["trials"], spec.weights)[0]
    total = per_sea["trials"].sum() + per_sea["failed"].sum()
    numbers = {"weighted_exceedance_probability": weighted[0], "weighted_exceedance_low": weighted[1],
               "weighted_exceedance_high": weighted[2], "weighted_capsize_probability": capsize,
               "failed_fraction": float(per_sea["failed"].sum() / total)}
    if _active(config):  # the pump over every record of every sea state
        numbers.update(_pump_numbers(ds.isel(at)))
    return per_sea, numbers


def evaluate_task(config: SweepConfig, task: SweepTask) -> xr.Dataset:
    """One task's map on (wave_amplitude, frequency_ratio): the variables of ``stability_map`` (or
    ``floquet_map``) and the task's numbers (:data:`TASK_VARIABLES`, without ``task_done``); or an irregular
    task's variables per sea state and its numbers (:data:`IRREGULAR_TASK_VARIABLES`); or for an
    infeasible design ``feasible`` 0, the map NaN / -1 and ``infeasible_reason`` its one-line error."""
    variables = _map_variables(config)
    numbers_of = task_variables(config)
    dims, _ = _task_grid(config)
    try:
        model, runnable, room, kg = task_model(config, task)
        # a design the model cannot map (its w_e leaving the hydrodynamic table, say, when GM raises w4)
        # is recorded like one that cannot be built, with its reason, not a crash halfway through the sweep
        if config.method == IRREGULAR:
            own, measures = _irregular_numbers(config, runnable, model)
            attrs, coords = {}, None
        else:
            ratios, amplitudes = grid_of(config)
            ds = stability_map(runnable, ratios, amplitudes, model.encounter.froude_number, model.encounter.heading,
                               run=model.run, method=config.method)
            own, attrs, coords = {name: ds[name].values for name in variables if name in ds}, ds.attrs, ds.coords
            measures = {**{k: ds.attrs[k] for k in ("unstable_area", "unstable_fraction", "capsized_fraction",
                                                     "failed_fraction")},
                        **{k: ds.attrs.get(k, math.nan) for k in ("largest_growth_rate", "mean_growth_rate",
                                                                  "integrated_fraction")}}
            if _active(config):
                measures.update(_pump_numbers(ds))
    except ShiprollInputError as exc:
        ds = _filled(config, variables)
        ds["feasible"] = ((), np.int8(0))
        froude = dict(task.values).get("waves.froude_number", _base_model(config).encounter.froude_number)
        ds["froude_number"] = ((), float(froude))
        ds[REASON] = ((), np.asarray(" ".join(str(exc).splitlines()), dtype="T"))
        return _with_task_numbers(ds, numbers_of)
    design = tank_design(model, room)
    numbers = {"feasible": np.int8(1), REASON: "", "natural_frequency": runnable.natural_frequency, "gm": runnable.roll.gm,
               "kg": kg, "froude_number": model.encounter.froude_number, **measures,
               **{k: design.get(k, math.nan) for k in ("tank_tuning_ratio", "tank_mass_ratio", "tank_damping_ratio",
                                                       "tank_fluid_mass")}}
    # the store's variables are the base model's: a task without the tank ("tank.present" 0) has no tank
    # flag of its own, filled as not computed
    filled = _filled(config, variables)
    out = xr.Dataset({name: (dims, (own[name] if name in own else filled[name].values).astype(dtype),
                             {"long_name": text, "units": units})
                      for name, (dtype, text, units) in variables.items()},
                     coords=filled.coords if coords is None else coords, attrs=attrs)
    for name, value in numbers.items():
        out[name] = ((), np.asarray(value, dtype=numbers_of[name][0]))
    return out


def _pump_numbers(ds: xr.Dataset) -> dict:
    """A map's :data:`PUMP_TASK_VARIABLES`: its pump over its stable and unstable cells (NaN without an active
    tank: the map has no pump)."""
    if not all(name in ds.data_vars for name in PUMP_VARIABLES):
        return {name: math.nan for name in PUMP_TASK_VARIABLES}
    over = pump_over_cells(ds)
    return {"largest_pump_power": over["pump_power_max"], "peak_pump_power": over["pump_power_peak"],
            "mean_pump_energy_per_hour": over["pump_energy_per_hour"],
            "mean_pump_saturated_fraction": over["pump_saturated_fraction"]}


def _filled(config: SweepConfig, variables: dict, lead: tuple = ()) -> xr.Dataset:
    own, coords = _task_grid(config)
    sizes = xr.Dataset(coords=coords).sizes
    shape = (*(len(v) for _, v in lead), *(sizes[d] for d in own))
    dims = (*(k for k, _ in lead), *own)
    return xr.Dataset({name: (dims, np.full(shape, np.nan if dtype == "f8" else NOT_COMPUTED, dtype=dtype),
                              {"long_name": text, "units": units})
                       for name, (dtype, text, units) in variables.items()},
                      coords=coords)


def _with_task_numbers(ds: xr.Dataset, variables: dict) -> xr.Dataset:
    for name, (dtype, _, _) in variables.items():
        if name not in ds and name != DONE:
            ds[name] = ((), np.asarray(_fill(name, dtype), dtype=dtype))
    return ds


# ---------------------------------------------------------------------------------------------------
# where the tasks run


def _timed(config: SweepConfig, task: SweepTask, numba_threads: int | None = None):
    """A task as a Dask worker runs it: (task number, map, seconds of its own compute)."""
    if numba_threads:
        import numba

        numba.set_num_threads(min(numba_threads, numba.config.NUMBA_NUM_THREADS))
    start = time.perf_counter()
    ds = evaluate_task(config, task)
    return task.index, ds, time.perf_counter() - start


def _in_process(config, tasks):
    for task in tasks:
        yield _timed(config, task)


SCHEDULER_PROTOCOLS = ("tcp", "tls", "ws", "wss", "ucx")
# PROTOCOL://HOST:PORT as Dask parses it: a host name or IPv4 address, or an IPv6 one in brackets;
# nothing after the port (Dask reads "8786/" or "8786?" as the port and fails)
_SCHEDULER_ADDRESS = re.compile(rf"({'|'.join(SCHEDULER_PROTOCOLS)})://([A-Za-z0-9._-]+|\[[0-9A-Fa-f:.]+\]):([0-9]{{1,5}})")


def check_scheduler_address(address) -> None:
    """Raise the one-line ``--scheduler`` error unless ``address`` reads PROTOCOL://HOST:PORT.

    Checked here rather than left to Dask: a Client that fails on a malformed address leaves its
    event-loop thread behind, and the next Client in the same process can hang on it."""
    expected = "--scheduler: expected an address PROTOCOL://HOST:PORT, e.g. tcp://10.0.0.1:8786, with PROTOCOL one of "
    expected += ", ".join(SCHEDULER_PROTOCOLS)
    match = _SCHEDULER_ADDRESS.fullmatch(address) if isinstance(address, str) else None
    if match is None or not 0 < int(match.group(3)) <= 65535:
        raise ShiprollInputError(f"{expected}; received {address!r}")


@contextmanager
def _dask(config, workers, scheduler, connect_timeout, numba_threads, retries):
    """An executor on a Dask cluster: a LocalCluster of ``workers`` processes, or the scheduler at
    ``scheduler``; yields run(tasks) -> iterator of (index, map, seconds) as tasks complete."""
    try:
        from distributed import Client, LocalCluster, as_completed
    except ImportError:
        flag = "--workers" if workers else "--scheduler"
        raise ShiprollInputError(f"{flag}: needs Dask (pip install 'shiproll[distributed]'), not installed") from None
    cluster = None
    if scheduler is None:
        import logging

        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=":0",
                               silence_logs=logging.ERROR)
        threads = numba_threads or max(1, (os.cpu_count() or 1) // workers)
        address = cluster.scheduler_address
    else:
        threads, address = numba_threads, scheduler
    try:
        try:
            client = Client(address, timeout=connect_timeout, set_as_default=False)
        except ValueError as exc:  # what Dask still rejects after check_scheduler_address
            raise ShiprollInputError(f"--scheduler: expected an address PROTOCOL://HOST:PORT, e.g. tcp://10.0.0.1:8786, "
                                     f"received {scheduler!r} ({exc})") from None
        except (OSError, TimeoutError) as exc:
            raise ShiprollInputError(f"--scheduler: no Dask scheduler answered at {scheduler!r} within "
                                     f"{connect_timeout:g} s ({type(exc).__name__}); start one with 'dask scheduler'"
                                     ) from None

        def run(tasks):
            # unique per run: two runs on one scheduler (two design searches of one model) number their tasks
            # alike, and Dask would hand the second the first one's result under the same key
            prefix = f"shiproll-sweep-{config.digest[:16]}-{uuid.uuid4().hex[:12]}"
            futures = [client.submit(_timed, config, task, threads, key=f"{prefix}-{task.index}", retries=retries,
                                     pure=False) for task in tasks]
            for future in as_completed(futures, loop=client.loop):
                yield future.result()
                future.release()

        try:
            yield run
        finally:
            client.close()
    finally:
        if cluster is not None:
            cluster.close()


def check_executor_arguments(workers: int | None, scheduler: str | None, connect_timeout: float) -> None:
    """The one-line errors of --workers, --scheduler and --connect-timeout (before any work)."""
    if workers is not None and scheduler is not None:
        raise ShiprollInputError(f"--workers and --scheduler: give one, received both ({workers}, {scheduler!r})")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise ShiprollInputError(f"--workers: expected a whole number >= 1, received {workers!r}")
    if scheduler is not None:
        check_scheduler_address(scheduler)
    if not 0 < connect_timeout <= 30:
        raise ShiprollInputError(f"--connect-timeout: expected 0 < seconds <= 30, received {connect_timeout!r}")


@contextmanager
def task_executor(config: SweepConfig, workers: int | None = None, scheduler: str | None = None,
                  connect_timeout: float = CONNECT_TIMEOUT, numba_threads: int | None = None, retries: int = RETRIES):
    """Where the tasks of ``config`` run (arguments as :func:`run_sweep`'s): yields ``run(tasks)``, an
    iterator of (task number, map, seconds) as tasks complete, in this process or on one Dask
    cluster kept for every ``run`` inside the ``with`` (a design search asks for several batches)."""
    check_executor_arguments(workers, scheduler, connect_timeout)
    if workers is None and scheduler is None:
        yield lambda tasks: _in_process(config, tasks)
        return
    with _dask(config, workers, scheduler, connect_timeout, numba_threads, retries) as run:
        yield run


# ---------------------------------------------------------------------------------------------------
# the store


def _template(config: SweepConfig, tasks) -> xr.Dataset:
    """The store before any task: every variable at its fill value, coordinates and attrs in place."""
    lead = config.parameters
    ds = _filled(config, _map_variables(config), lead)
    task_dims = tuple(k for k, _ in lead)
    shape = tuple(len(v) for _, v in lead)
    for name, (dtype, text, units) in task_variables(config).items():
        ds[name] = (task_dims, np.full(shape, _fill(name, dtype), dtype=dtype), _attrs(text, units))
    for key, values in lead:
        # law names as variable-length strings, which Zarr v3 specifies (fixed-length unicode it does not)
        labels = np.asarray(values, dtype="T" if isinstance(values[0], str) else None)
        ds = ds.assign_coords({key: (key, labels, {"long_name": f"swept {key}"})})
    ds["task_index"] = (task_dims, np.arange(len(tasks), dtype=np.int64).reshape(shape),
                        {"long_name": "task number (the order the product runs in)"})
    if "state" in ds:
        ds["state"].attrs.update({"flag_values": np.arange(-1, 4, dtype=np.int8),
                                  "flag_meanings": "not_computed " + " ".join(STATE_NAMES)})
    ds.attrs = {"shiproll_store": STORE_KIND, "shiproll_version": __version__, "library_versions": library_versions(),
                "sweep_config_digest": config.digest,
                "sweep_config": config.text, "sweep_config_path": str(config.path), "sweep_model": config.source,
                "sweep_model_tables": json.dumps(config.model_data, sort_keys=True),
                "sweep_parameters": json.dumps(list(config.keys)), "method": config.method, "tasks": len(tasks),
                "gm_convention": GM_CONVENTION}
    if config.method == IRREGULAR:
        ds.attrs.update(_irregular_attrs(config))
    else:
        ds.attrs["unstable_area_definition"] = UNSTABLE_AREA_DEFINITION
    return ds


def _irregular_attrs(config: SweepConfig) -> dict:
    """What an irregular sweep's numbers are: threshold, exposure, heading, the run settings, the rules."""
    spec = config.irregular
    settings = irregular_settings(config)
    return {"spectrum": spec.spectrum, "threshold_deg": math.degrees(spec.threshold), "exposure": spec.exposure,
            "heading_deg": math.degrees(spec.heading), "sea_source": spec.source,
            "irregular_settings": json.dumps({"duration": settings.duration, "ramp": settings.ramp,
                                              "realizations": settings.realizations, "seed": settings.seed,
                                              "components": settings.components, "lost_energy": settings.lost_energy,
                                              "steps_per_period": settings.steps_per_period,
                                              "random_amplitudes": settings.random_amplitudes,
                                              "confidence": settings.confidence, "interval": settings.method}),
            "exposure_rule": "P over the exposure T = 1 - (1 - p)^(T / t) from the share p of records of t seconds "
                             "exceeding: the exposure taken as independent records of the same sea (docs/theory.md "
                             "eq. 14.13)",
            "weighting": "weighted = sum_i w_i P_i, w_i = count_i / total (docs/theory.md eq. 14.26); its low and high "
                         "the same sums of the sea states' limits: a bound that holds wherever every sea state's "
                         "interval holds, not a confidence interval",
            "common_seed": "every task meets the same realizations of a sea state at a speed (one seed, one child per "
                           "sea state)"}


def _encoding(ds: xr.Dataset, task_dims: tuple) -> dict:
    out = {}
    for name, var in ds.data_vars.items():
        out[name] = {"chunks": tuple(1 if d in task_dims else ds.sizes[d] for d in var.dims)}
    return out


def _store_attrs(store: Path) -> dict | None:
    """The attrs of a shiproll sweep store at ``store``, None if it is something else."""
    try:
        with xr.open_zarr(store, chunks=None, consolidated=False) as ds:
            attrs = dict(ds.attrs)
    except Exception:  # noqa: BLE001  (whatever zarr makes of a folder that is not a store: not ours)
        return None
    return attrs if attrs.get("shiproll_store") == STORE_KIND else None


def check_store(store, config: SweepConfig, resume: bool) -> bool:
    """Whether ``store`` exists as this config's sweep store (resume); a one-line error if it is not a
    shiproll store, is one without ``resume``, or is another config's."""
    store = Path(store)
    if not store.exists():
        if not store.parent.is_dir():
            raise ShiprollInputError(f"--out: the folder {store.parent} does not exist")
        return False
    attrs = _store_attrs(store)
    if attrs is None:
        raise ShiprollInputError(f"--out: {store} exists and is not a shiproll sweep store; give a new path")
    if not resume:
        raise ShiprollInputError(f"--out: {store} already holds a sweep; add --resume to continue it, or give another path")
    if attrs.get("shiproll_version") != __version__:
        raise ShiprollInputError(
            f"--resume: {store} was written by shiproll {attrs.get('shiproll_version', '?')}, this is {__version__}; "
            f"its maps and this version's would mix in one store: give another --out")
    if attrs.get("sweep_config_digest") != config.digest:
        raise ShiprollInputError(
            f"--resume: {store} was written by another sweep config (digest {attrs.get('sweep_config_digest', '?')[:12]}, "
            f"this config {config.digest[:12]}); resume with the config it was started with, or give another --out")
    _warn_on_other_libraries(store, attrs.get("library_versions"))
    return True


def _warn_on_other_libraries(store: Path, recorded: str | None) -> None:
    """A resume on other numpy, scipy, numba ... versions than the store's first run gives correct maps
    that may differ in their last bits from the others: said on stderr, the store records the first run's."""
    if not recorded:
        return
    then, now = json.loads(recorded), json.loads(library_versions())
    changed = [f"{k} {then[k]} -> {now[k]}" for k in sorted(set(then) & set(now)) if then[k] != now[k]]
    if changed:
        warn(f"--resume: {store} was started with other library versions ({', '.join(changed)}); the maps computed "
             "now may differ from the stored ones in their last bits (the store is no longer one run's bits)")


def _create(store: Path, config: SweepConfig, tasks) -> None:
    """Write the empty store whole in a side folder, then rename it into place (atomic: a crash
    leaves either no store or a complete empty one)."""
    template = _template(config, tasks)
    partial = store.with_name(f".{store.name}.{uuid.uuid4().hex[:8]}.partial")
    template.to_zarr(partial, mode="w-", encoding=_encoding(template, config.keys), consolidated=False)
    os.rename(partial, store)


def done_tasks(store) -> np.ndarray:
    """``task_done`` of a store as booleans over the swept dims."""
    with xr.open_zarr(store, chunks=None, consolidated=False) as ds:
        return ds[DONE].values == 1


def write_task(store, config: SweepConfig, task: SweepTask, result: xr.Dataset) -> None:
    """The task's region, then its completion marker (a chunk of its own, written atomically)."""
    lead = (1,) * len(task.position)
    region = {key: slice(p, p + 1) for key, p in zip(config.keys, task.position)}
    dims = config.keys
    data = {name: ((*dims, *result[name].dims), result[name].values.reshape(lead + result[name].shape))
            for name in result.data_vars}
    xr.Dataset(data).to_zarr(store, region=region, mode="r+", consolidated=False)
    xr.Dataset({DONE: (dims, np.ones(lead, dtype=np.int8))}).to_zarr(store, region=region, mode="r+", consolidated=False)


def open_sweep(store) -> xr.Dataset:
    """A sweep store as an xarray Dataset (read lazily)."""
    return xr.open_zarr(store, chunks=None, consolidated=False)


def run_sweep(config: SweepConfig, store, *, workers: int | None = None, scheduler: str | None = None,
              resume: bool = False, progress=None, timings: list | None = None,
              connect_timeout: float = CONNECT_TIMEOUT, numba_threads: int | None = None,
              retries: int = RETRIES) -> xr.Dataset:
    """Run a sweep into one Zarr store.

    Parameters
    ----------
    config : SweepConfig
    store : path
        The Zarr store (a folder) to create, or with ``resume`` the one to complete.
    workers : int or None
        Start a Dask LocalCluster of this many worker processes (one task at a time each, the
        numba kernels on cores / workers threads); None with no ``scheduler``: this process, tasks
        one after another, each map on every core.
    scheduler : str or None
        The address of a running Dask scheduler (tcp://HOST:PORT); a one-line error, nothing
        written, if none answers within ``connect_timeout`` [s] (at most 30).
    resume : bool
        Complete an existing store of this config: only the tasks without their completion marker
        run. Without it an existing store is an error.
    progress : callable or None
        ``progress(done, total)`` over tasks.
    timings : list or None
        If given, ``(task number, seconds of the task's own compute)`` appended per task run.
    numba_threads : int or None
        Threads of the numba kernels in each Dask worker (default cores / workers on a LocalCluster,
        the worker's own on a scheduler).
    retries : int
        Dask retries of a task whose worker died or that raised.

    Returns
    -------
    xarray.Dataset
        The store, opened: the map variables on (swept keys..., wave_amplitude, frequency_ratio),
        the task numbers (``unstable_area``, ``feasible``, ...) on the swept keys.
    """
    store = Path(store)
    check_breaking(config)
    tasks = sweep_tasks(config)
    exists = check_store(store, config, resume)
    by_index = {t.index: t for t in tasks}
    with task_executor(config, workers, scheduler, connect_timeout, numba_threads, retries) as run:
        if not exists:
            _create(store, config, tasks)
        done = done_tasks(store)
        todo = [t for t in tasks if not done[t.position]]
        finished = len(tasks) - len(todo)
        if progress is not None:
            progress(finished, len(tasks))
        for index, result, seconds in run(todo):
            write_task(store, config, by_index[index], result)
            finished += 1
            if timings is not None:
                timings.append((index, seconds))
            if progress is not None:
                progress(finished, len(tasks))
    return open_sweep(store)


def sweep_unstable_areas(config: SweepConfig, tasks=None, *, workers: int | None = None, scheduler: str | None = None,
                         progress=None, connect_timeout: float = CONNECT_TIMEOUT, executor=None) -> xr.Dataset:
    """The unstable area of each task (all of the config's, or ``tasks``), without a store: for a
    design search that asks for designs of its own (``SweepTask(index, position, values)``).
    ``executor``: a ``run`` yielded by :func:`task_executor` to run on (then ``workers`` and
    ``scheduler`` are not used), so that several calls share one cluster.

    Returns
    -------
    xarray.Dataset
        On ``task`` (its numbers): ``unstable_area`` [m], ``feasible``, ``infeasible_reason``,
        ``unstable_fraction``, ``capsized_fraction``, ``largest_growth_rate`` and ``mean_growth_rate``
        [1/s, Floquet maps] and
        the tank's design numbers, the swept values as coordinates; for an irregular sweep
        (:data:`IRREGULAR_TASK_VARIABLES`) ``weighted_exceedance_probability`` with its bounds,
        ``weighted_capsize_probability`` and ``failed_fraction`` in place of the map's numbers.
    """
    tasks = sweep_tasks(config) if tasks is None else list(tasks)
    results = {}
    with (nullcontext(executor) if executor is not None
          else task_executor(config, workers, scheduler, connect_timeout, None, RETRIES)) as run:
        for index, result, _ in run(tasks):
            results[index] = result
            if progress is not None:
                progress(len(results), len(tasks))
    variables = task_variables(config)
    names = [n for n in variables if n != DONE]
    index = [t.index for t in tasks]
    data = {name: ("task", np.array([results[i][name].values for i in index], dtype=variables[name][0]),
                   _attrs(*variables[name][1:])) for name in names}
    coords = {"task": coordinate(np.asarray(index), "task", "task number", "1")}
    for key in {k for t in tasks for k, _ in t.values}:
        values = [dict(t.values).get(key, np.nan) for t in tasks]
        # a law's name labels its tasks ('' where a task has none); numbers are floats (NaN where none)
        named = any(isinstance(v, str) for v in values)
        coords[key] = ("task", np.array([v if isinstance(v, str) else "" for v in values]) if named
                       else np.array(values, dtype=float))
    return xr.Dataset(data, coords=coords, attrs={"sweep_config_digest": config.digest, "method": config.method,
                                                  "gm_convention": GM_CONVENTION})


__all__ = ["GM_CONVENTION", "IRREGULAR_TASK_VARIABLES", "PUMP_TASK_VARIABLES", "STORE_KIND", "SweepTask", "TASK_VARIABLES", "check_breaking",
           "check_store",
           "done_tasks", "evaluate_task", "grid_of", "irregular_settings", "open_sweep", "run_sweep",
           "shared_hydrodynamics", "sweep_tasks", "sweep_unstable_areas", "task_executor", "task_model",
           "task_variables", "write_task"]
