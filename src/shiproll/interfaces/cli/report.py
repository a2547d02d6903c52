"""CLI: one self-contained HTML report of a coupled model file."""

import click

from shiproll.errors import ShiprollInputError
from shiproll.interfaces.cli._common import (INPUT_FILE, _emit, _note, _progress_factory, cli, json_option, out_option,
                                             outputs_ready)
from shiproll.interfaces.cli.coupled import _axis, _model, _resolved, config_argument, model_preset_option


# the units of report_summary's numbers, by the start of their names
SUMMARY_UNITS = {"gm": "m", "displacement": "kg", "mathieu_frequency_ratio": "1", "mathieu_gm_ratio": "1",
                 "unstable_area_": "m", "peak_roll_reduction": "%", "roll_reduction_at_w4": "%",
                 "design_best_objective": "m", "design_no_tank_objective": "m"}


@cli.command("report")
@config_argument
@model_preset_option
@click.option("--frequency-ratio", metavar="LO:HI:N", help="w_e/w4 axis of the maps [-]; default the file's [map].")
@click.option("--wave-amplitude", metavar="LO:HI:N", help="Wave amplitude axis of the maps [m]; default the file's [map].")
@click.option("--method", type=click.Choice(["floquet", "time-domain"]), default="floquet", show_default=True,
              help="How the maps are computed, as in 'shiproll map': floquet (the onset of parametric roll, fast) or "
                   "time-domain (every point run from the initial heel).")
@click.option("--design", "design_config", type=INPUT_FILE, metavar="DESIGN.toml",
              help="Also run the tank design search of this config (as 'shiproll design' takes; it names its own "
                   "model, normally the same ship) and put its result and trade-off figure in the report's design section.")
@out_option((".html",), "the report")
@json_option
def report_command(config, preset, frequency_ratio, wave_amplitude, method, design_config, out, as_json):
    """One self-contained HTML report (figures embedded, no network needed to open it) of a coupled
    model file with a hull: the ship and hull data and where they come from, the calm-water
    hydrostatics and GZ on the wave of the file's operating point (crest and trough amidships), the
    Mathieu chart of the loading with its operating point, limits-of-stability maps with and without
    the tank, the tank's response and the roll reduction, and a section for the tank design search
    (run with --design DESIGN.toml, a config as for 'shiproll design').

    CONFIG is a model file as for 'shiproll map' (kind heave-roll-pitch or heave-roll-pitch-tank);
    '--preset trawler' is the default ship with its U-tank. Every number carries its unit, every
    figure a caption.
    """
    from shiproll.interfaces.report import report_summary, write_report
    from shiproll.studies.report import report_study

    model, _ = _model(config, preset, None, None, None, None)
    design_spec = None
    if design_config is not None:  # checked before any work
        from shiproll.descriptions.design import load_design_config

        design_spec = load_design_config(design_config)
    ratios = _axis(frequency_ratio, "--frequency-ratio", model.grid[0], gt=0)
    amplitudes = _axis(wave_amplitude, "--wave-amplitude", model.grid[1], ge=0)
    if out is None:  # after the inputs: every other argument is checked first
        raise ShiprollInputError("--out: expected the file for the report (.html), received none")
    outputs_ready()
    study = report_study(model, resolved=_resolved(model), ratios=ratios.values, amplitudes=amplitudes.values,
                         method=method, progress=_progress_factory())
    design = None
    if design_spec is not None:
        from shiproll.studies.design import design_search
        from shiproll.studies.sweep import shared_hydrodynamics

        shared_hydrodynamics(design_spec.sweep, progress=_progress_factory(), notify=_note)
        design = design_search(design_spec, progress=_progress_factory())
    write_report(study, out, design)
    summary = report_summary(study, design)
    units = {name: unit for name in summary for prefix, unit in SUMMARY_UNITS.items() if name.startswith(prefix)}
    _emit({**summary, "method": method, "out": str(out)}, as_json, units=units)
