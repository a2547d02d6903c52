"""CLI: the tank design search over the sweep machinery (``shiproll design``)."""

import click

from shiproll.interfaces.cli._common import (INPUT_FILE, _emit, _note, _progress_factory, cli, json_option, out_option,
                                             outputs_ready)
from shiproll.interfaces.cli.coupled import _plot_option


def _shown(value, unit: str = "") -> str:
    """A summary number as text: "none" where there is none (no map was run for it)."""
    return "none" if value is None else f"{value:.4g}{unit}"


def design_lines(summary: dict) -> list[str]:
    """The search's result as a few lines of text."""
    irregular = summary["method"] == "irregular"
    lines = [f"{summary['maps_computed']} {'irregular-sea tasks' if irregular else 'maps'}, "
             f"{summary['designs_evaluated']} designs evaluated "
             f"({summary['objective'].replace('_', ' ')}, {summary['method']})"]
    best, unit = summary["best"], summary["units"]["objective"]
    unit = "" if unit == "1" else unit  # a probability
    if best is None:
        lines.append("no feasible design within the bounds and the deadweight limit")
    else:
        gains = "".join(f", {key} = {_shown(value)}" for key, value in best.get("controller", {}).items())
        lines.append(f"best: w_t/w4 = {best['tuning_ratio']:.4g}, mass ratio {best['mass_ratio']:.4g} "
                     f"({best['fluid_mass_t']:.4g} t), eta_t = {best['damping_ratio']:.4g}{gains}: "
                     f"{_shown(best['objective'])} {unit} against {_shown(summary['no_tank_objective'])} {unit} without tank")
    if summary["controller"] != "passive":
        limit = summary["max_pump_power"]
        over = sum(d["status"] == "over_pump_power_limit" for d in summary["designs"])
        lines.append(f"active tank ({summary['controller']} law): power limit "
                     f"{'none' if limit is None else _shown(limit / 1000, ' kW')}, {over} design(s) over it (not ranked)")
    for row in summary["per_speed"]:
        reduction = "" if row["reduction"] is None else f" ({row['reduction']:.3g} % less)"
        failed = [f"{100 * share:.3g} % {where}" for share, where in ((row["failed_fraction_best"], "with the tank"),
                                                                    (row["failed_fraction_without_tank"], "without"))
                  if share]
        what_failed = "failed realizations (no trial)" if irregular else "failed (no result, in neither area)"
        failed = f"; {what_failed}: {', '.join(failed)}" if failed else ""
        if irregular:
            bounds = {tank: f"{_shown(row[f'exceedance_probability_{tank}'])} (bounds "
                            f"{_shown(row[f'exceedance_probability_low_{tank}'])} to "
                            f"{_shown(row[f'exceedance_probability_high_{tank}'])})" for tank in ("best", "without_tank")}
            lines.append(f"  Fn {row['froude_number']:g}: exceedance probability {bounds['best']} with the tank, "
                         f"{bounds['without_tank']} without{reduction}; capsize {_shown(row['capsize_probability_best'])} "
                         f"with, {_shown(row['capsize_probability_without_tank'])} without{failed}")
            continue
        growth = ""
        if row["largest_growth_rate_without_tank"] is not None:  # Floquet maps
            growth = (f"; largest growth rate {_shown(row['largest_growth_rate_best'], ' 1/s')} with the tank, "
                      f"{_shown(row['largest_growth_rate_without_tank'], ' 1/s')} without")
        pump = ""
        if "largest_pump_power_best" in row:  # an active tank
            power = row["largest_pump_power_best"]
            pump = (f"; pump {_shown(None if power is None else power / 1000, ' kW')} at most, "
                    f"{_shown(row['mean_pump_energy_per_hour_best'], ' kW h')} per hour on the mean")
        lines.append(f"  Fn {row['froude_number']:g}: unstable area {_shown(row['unstable_area_best'], ' m')} with the tank, "
                     f"{_shown(row['unstable_area_without_tank'], ' m')} without{reduction}{growth}{pump}{failed}")
    lines.append(f"trade-off (fluid mass [t]: least objective with at most that mass [{unit}]):")
    lines += [f"  {_shown(None if row['fluid_mass'] is None else row['fluid_mass'] / 1000)}: {_shown(row['front_objective'])}"
              for row in summary["trade_off"]]
    return lines


@cli.command("design")
@click.argument("config", type=INPUT_FILE)
@click.option("--workers", type=int, metavar="N",
              help="Run the maps on a Dask LocalCluster of N worker processes (extra 'distributed'); default this process.")
@click.option("--scheduler", metavar="ADDR", help="Run the maps on the Dask cluster whose scheduler is at ADDR (tcp://HOST:PORT).")
@click.option("--connect-timeout", type=float, default=10.0, show_default=True, metavar="S",
              help="Seconds to wait for --scheduler to answer (at most 30).")
@out_option((".nc",), "every design evaluated, the best, the no-tank reference and the trade-off front")
@_plot_option("the trade-off: the objective against the tank's fluid mass, the no-tank level and the best design")
@json_option
def design_command(config, workers, scheduler, connect_timeout, out, plot, as_json):
    """Search the U-tank design (tuning w_t/w4, fluid-mass ratio, damping eta_t within bounds and a
    deadweight limit) that leaves the smallest unstable area of the limits-of-stability maps of the
    coupled model (Neves et al. 2007) over the operating speeds, or the most negative largest Floquet
    growth rate (the widest stability margin), or with [map] method = "irregular" the smallest
    probability of roll beyond a threshold within an exposure, weighted over the sea states of its
    [irregular] table: a coarse grid, then refinement rounds at half the spacing around the best design. Prints the best design, its unstable area (and on Floquet maps
    its largest growth rate) against no tank and the trade-off of objective against fluid mass.

    CONFIG (TOML): preset = "trawler" or model = "FILE.toml" (a model with a tank); [grid], [map]
    method (default floquet), [simulation] as for 'shiproll sweep'; [design] tuning = [lo, hi],
    mass_ratio = [lo, hi], damping = [lo, hi], max_mass_ratio (the deadweight limit as fluid mass /
    displacement), froude_numbers = [...], objective = "mean_unstable_area" | "max_unstable_area" |
    "largest_growth_rate" (Floquet maps: the largest Floquet exponent w_e ln|mu| / 2 pi over the maps'
    cells and the speeds, a stability margin that ranks designs whose maps are all stable) |
    "mean_exceedance_probability" | "largest_exceedance_probability" (method "irregular": the weighted
    probability over the speeds, every design meeting the same realizations), points (per parameter,
    coarse grid), refine (rounds). An active tank ([controller] law, time-domain maps): "controller.KEY" =
    [lo, hi] searches a gain of its law (or a pump limit) beside the tank, and max_pump_power [W] makes a design
    whose maps' largest pump power exceeds it infeasible (recorded, not ranked). A grid search, not a global
    optimiser.
    """
    from shiproll.descriptions.design import load_design_config
    from shiproll.interfaces import figures
    from shiproll.interfaces.output import write_result
    from shiproll.studies.design import design_search, design_summary
    from shiproll.studies.sweep import check_breaking, check_executor_arguments, shared_hydrodynamics

    spec = load_design_config(config)
    check_breaking(spec.sweep)
    check_executor_arguments(workers, scheduler, connect_timeout)
    outputs_ready()
    shared_hydrodynamics(spec.sweep, progress=_progress_factory(), notify=_note)
    ds = design_search(spec, workers=workers, scheduler=scheduler, progress=_progress_factory(),
                       connect_timeout=connect_timeout)
    if out is not None:
        write_result(ds, out)
    if plot is not None:
        write_result(ds, plot, figures.design_trade_off, flag="--plot")
    summary = {**design_summary(ds), "out": str(out) if out else None, "plot": str(plot) if plot else None}
    _emit(summary, as_json, design_lines(summary))
