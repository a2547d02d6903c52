"""CLI: one self-contained HTML report of a coupled model file."""

import click

from shiproll.errors import ShiprollInputError
from shiproll.interfaces.cli._common import (INPUT_FILE, _emit, _note, _progress_factory, cli, json_option, out_option,
                                             outputs_ready)
from shiproll.interfaces.cli.coupled import _axis, _model, _resolved, config_argument, model_preset_option


# the units of report_summary's numbers, by the start of their names
SUMMARY_UNITS = {"gm": "m", "displacement": "kg", "mathieu_frequency_ratio": "1", "mathieu_gm_ratio": "1",
                 "unstable_area_": "m", "peak_roll_reduction": "%", "roll_reduction_at_w4": "%",
                 "design_best_objective": "m", "design_no_tank_objective": "m",
                 "irregular_largest_exceedance_probability_": "1", "irregular_threshold_deg": "deg",
                 "active_unstable_area_": "m", "active_pump_energy_per_hour_": "kW h"}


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
@click.option("--irregular", is_flag=True,
              help="Also run irregular head seas around the bare ship's parametric band (JONSWAP, the peak met at "
                   "w_e/w4 = 2.3, H_s 1, 1.5 and 2 m, Fn 0.2 and 0.3) with and without the tank, and put the "
                   "probability of large roll within 3 h in the report (minutes; 'shiproll irregular-map' for more).")
@click.option("--irregular-realizations", type=int, default=20, show_default=True, metavar="N",
              help="Realizations per condition of --irregular (records of 600 s).")
@click.option("--active", is_flag=True,
              help="Also compare, on the maps' grid (time domain, the file's Froude number), no tank, the passive tank and "
                   "the same tank with a pump driven by each law (roll-rate, lyapunov, tuning; the pump and gains of the "
                   "file's [controller], else the defaults), with the pump's power and energy (minutes).")
@out_option((".html",), "the report")
@json_option
def report_command(config, preset, frequency_ratio, wave_amplitude, method, design_config, irregular,
                   irregular_realizations, active, out, as_json):
    """One self-contained HTML report (figures embedded, no network needed to open it) of a coupled
    model file with a hull: the ship and hull data and where they come from, the calm-water
    hydrostatics and GZ on the wave of the file's operating point (crest and trough amidships), the
    Mathieu chart of the loading with its operating point, limits-of-stability maps with and without
    the tank, the tank's response and the roll reduction, a section for the tank design search
    (run with --design DESIGN.toml, a config as for 'shiproll design'), one for irregular seas
    (run with --irregular: the probability of large roll within 3 h, with and without the tank) and one
    for active tanks (run with --active: each law's maps and pump cost against the passive tank's).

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
        if design_spec.sweep.method == "irregular":  # the report's design section reads limits-of-stability maps
            raise ShiprollInputError(f"--design: expected a design config of maps ([map] method \"floquet\" or "
                                     f"\"time-domain\"), received {str(design_config)!r} with method \"irregular\" "
                                     "(run it with 'shiproll design')")
    irregular_settings = None
    if irregular:
        from shiproll.studies.irregular import IrregularSettings

        if model.kind not in ("heave-roll-pitch", "heave-roll-pitch-tank"):
            raise ShiprollInputError(f"--irregular: expected a model with a hull (heave-roll-pitch or heave-roll-pitch-tank), "
                                     f"received kind {model.kind!r}")
        if isinstance(irregular_realizations, bool) or irregular_realizations < 1:
            raise ShiprollInputError(f"--irregular-realizations: expected an integer >= 1, received {irregular_realizations!r}")
        irregular_settings = IrregularSettings(realizations=irregular_realizations)
    if active and model.tank is None:
        raise ShiprollInputError(f"--active: expected a model with a tank (heave-roll-pitch-tank), received kind "
                                 f"{model.kind!r}")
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
    irregular_result = None
    if irregular_settings is not None:
        from shiproll.studies.coupled import resolve_model
        from shiproll.studies.coupled_design import resolved_with, without_tank
        from shiproll.studies.irregular import band_study

        with_tank = _resolved(model)
        models = {"with_tank": with_tank, "without_tank": resolved_with(with_tank, without_tank(model))} \
            if model.tank is not None else {"without_tank": resolve_model(model)}
        if active:  # every law meets the same seas, for section 8's exceedance table
            from shiproll.studies.active_comparison import irregular_variants, tank_variants

            models = irregular_variants(tank_variants(models["with_tank"], models["without_tank"]))
        with _progress_factory()("irregular seas") as callback:
            irregular_result = band_study(models, irregular_settings, progress=callback)
    active_result = None
    if active:
        from shiproll.studies.active_comparison import controller_comparison, tank_variants
        from shiproll.studies.coupled_design import resolved_with, without_tank

        with_tank = _resolved(model)
        variants = tank_variants(with_tank, resolved_with(with_tank, without_tank(model)))
        with _progress_factory()("active tanks") as callback:
            active_result = controller_comparison(variants, ratios.values, amplitudes.values,
                                                  model.encounter.froude_number, model.encounter.heading,
                                                  run=model.run, progress=callback)
    write_report(study, out, design, irregular=irregular_result, active=active_result)
    summary = report_summary(study, design, irregular_result, active_result)
    units = {name: unit for name in summary for prefix, unit in SUMMARY_UNITS.items() if name.startswith(prefix)}
    _emit({**summary, "method": method, "out": str(out)}, as_json, units=units)
