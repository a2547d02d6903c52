"""CLI: design sweeps of the coupled model, each point a limits-of-stability map, into one Zarr store."""

from pathlib import Path

import click

from shiproll.errors import ShiprollInputError
from shiproll.interfaces.cli._common import (INPUT_FILE, _emit, _note, _progress_factory, cli, json_option, output_check,
                                             outputs_ready)


def _check_store_path(value):
    """--out checked when parsed, before any work: a .zarr path in a folder that exists."""
    if not value.parent.is_dir():
        raise ShiprollInputError(f"--out: the folder {str(value.parent)!r} does not exist (create it first), "
                                 f"received {str(value)!r}")
    if value.suffix.lower() != ".zarr":
        raise ShiprollInputError(f"--out: expected a store ending in .zarr, received {str(value)!r}")
    return value


@cli.command("sweep")
@click.argument("config", type=INPUT_FILE)
@click.option("--out", type=click.Path(path_type=Path), required=True, metavar="STORE.zarr", callback=output_check(_check_store_path),
              help="The Zarr store (a folder) to write; with --resume, the one to complete.")
@click.option("--workers", type=int, metavar="N",
              help="Run on a Dask LocalCluster of N worker processes (extra 'distributed'); default this process.")
@click.option("--scheduler", metavar="ADDR", help="Run on the Dask cluster whose scheduler is at ADDR (tcp://HOST:PORT).")
@click.option("--connect-timeout", type=float, default=10.0, show_default=True, metavar="S",
              help="Seconds to wait for --scheduler to answer (at most 30).")
@click.option("--resume", is_flag=True, help="Complete an interrupted store of the same config: only missing tasks run.")
@json_option
def sweep_command(config, out, workers, scheduler, connect_timeout, resume, as_json):
    """Sweep the cartesian product of the parameters listed in CONFIG's [sweep] table, each point a
    limits-of-stability map over (w_e/w4, A_w) of the coupled model (Neves et al. 2007), into one
    Zarr store labelled by the swept values.

    CONFIG (TOML): preset = "trawler" or model = "FILE.toml"; [sweep] dotted keys with lists, e.g.
    "tank.tuning" = [0.9, 1.0, 1.1], "tank.mass_ratio", "tank.damping", "ship.gm", "waves.froude_number"
    or any number of the model file's [ship], [tank], [waves], [simulation], and for an active tank
    "controller.law" = ["passive", "lyapunov", ...] and "controller.KEY" (max_power, a gain, ...) over the
    model file's [controller] as the config's own [controller] table changes it; [grid] frequency_ratio
    and wave_amplitude as "LO:HI:N"; [map] method = "time-domain" | "floquet" | "irregular"; [simulation]
    run settings. With method "irregular" each point is instead the probability that the roll exceeds
    [irregular] threshold_deg within exposure_h over the sea states of [irregular] seas (or a scatter
    table), per sea state and weighted by their counts (spectrum, realizations, duration, seed, ...;
    docs/theory.md 14.6, 14.8). A tank design that does not fit the ship is recorded as infeasible
    (feasible = 0). Killed, it continues with --resume, computing only the tasks not yet written.
    """
    import numpy as np

    from shiproll.descriptions.sweep import IRREGULAR, load_sweep_config
    from shiproll.studies.sweep import (PUMP_TASK_VARIABLES, REASON, check_breaking, check_executor_arguments,
                                        check_store, run_sweep, shared_hydrodynamics, sweep_tasks)

    spec = load_sweep_config(config)
    check_breaking(spec)
    check_executor_arguments(workers, scheduler, connect_timeout)
    outputs_ready()
    check_store(out, spec, resume)  # a store in the way is an error before any work
    shared_hydrodynamics(spec, progress=_progress_factory(), notify=_note)
    timings = []
    with _progress_factory()("sweep tasks") as progress:
        ds = run_sweep(spec, out, workers=workers, scheduler=scheduler, resume=resume, progress=progress,
                       timings=timings, connect_timeout=connect_timeout)
    tasks = sweep_tasks(spec)
    # the task's measure: a map's unstable area, or irregular seas' weighted exceedance probability
    measure = "weighted_exceedance_probability" if spec.method == IRREGULAR else "unstable_area"
    values = ds[measure].values.ravel()
    feasible = ds["feasible"].values.ravel()
    reasons = ds[REASON].values.ravel()
    infeasible = [t.label for t in tasks if feasible[t.index] == 0]
    why = {t.label: str(reasons[t.index]) for t in tasks if feasible[t.index] == 0}
    best = None
    ranked = (feasible == 1) & np.isfinite(values)  # a map of failed cells only has no unstable area
    if ranked.any():
        i = int(np.nanargmin(np.where(ranked, values, np.nan)))
        best = {"task": i, **dict(tasks[i].values), measure: float(values[i])}
    summary = {"out": str(out), "tasks": len(tasks), "computed_now": len(timings),
               "already_done": len(tasks) - len(timings), "parameters": {k: list(v) for k, v in spec.parameters},
               "method": spec.method, "infeasible": infeasible, "infeasible_reasons": why,
               ("smallest_exceedance_probability" if spec.method == IRREGULAR else "smallest_unstable_area"): best,
               measure: [None if not (f == 1 and np.isfinite(a)) else float(a) for a, f in zip(values, feasible)],
               "config_digest": spec.digest}
    pump = {name: ds[name].values.ravel() for name in PUMP_TASK_VARIABLES if name in ds}
    summary.update({name: [None if not np.isfinite(v) else float(v) for v in column] for name, column in pump.items()})
    what = "irregular-sea tasks" if spec.method == IRREGULAR else "maps"
    lines = [f"{len(tasks)} {what} ({len(timings)} computed now) of {', '.join(spec.keys)} in {out}"]
    if spec.method == IRREGULAR:
        bounds = {name: ds[name].values.ravel() for name in ("weighted_exceedance_low", "weighted_exceedance_high")}
        summary.update({"threshold_deg": ds.attrs["threshold_deg"], "exposure_h": ds.attrs["exposure"] / 3600.0,
                        **{name: [None if not (f == 1 and np.isfinite(v)) else float(v) for v, f in zip(column, feasible)]
                           for name, column in bounds.items()}})
    if best is not None and spec.method == IRREGULAR:
        i = best["task"]
        lines.append(f"smallest probability of roll over {summary['threshold_deg']:g} deg in {summary['exposure_h']:g} h, "
                     f"weighted over the sea states: {best[measure]:.4g} (bounds {summary['weighted_exceedance_low'][i]:.3g} "
                     f"to {summary['weighted_exceedance_high'][i]:.3g}) at {tasks[i].label}")
    elif best is not None:
        lines.append("smallest unstable area {:.4g} m at {}".format(best["unstable_area"], tasks[best["task"]].label))
    if pump:
        power = pump["largest_pump_power"]
        lines += [f"largest pump power {power[t.index] / 1000:.4g} kW, mean energy "
                  f"{pump['mean_pump_energy_per_hour'][t.index]:.4g} kW h per hour at {t.label}"
                  for t in tasks if np.isfinite(power[t.index])]
    lines += [f"infeasible: {label}: {why[label]}" for label in infeasible]
    _emit(summary, as_json, lines)
