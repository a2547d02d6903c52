"""CLI: the coupled heave-roll-pitch-tank model of Neves et al. (2007): time series, limits-of-stability
maps, and the parameter studies of its Figs. 7-11."""

import math
from pathlib import Path

import click

from shiproll.descriptions.presets import COUPLED, TANK
from shiproll.errors import ShiprollInputError
from shiproll.interfaces.cli._common import (
    FLOAT,
    INPUT_FILE,
    PresetOption,
    _emit,
    _note,
    _progress_factory,
    cli,
    json_option,
    out_option,
    outputs_ready,
    output_check,
    preset_option_for,
)

NONE = "none"

config_argument = click.argument("config", metavar="[CONFIG]", required=False, type=INPUT_FILE)
model_preset_option = preset_option_for(COUPLED, what="instead of CONFIG (the default ship with its U-tank)")


class TankOption(PresetOption):
    """``--tank PRESET|none``: a bundled tank preset, or ``none`` to remove the model's tank."""

    def _check(self, ctx, param, value):
        if value == NONE:
            return value
        return super()._check(ctx, param, value)


def _tank_option():
    from shiproll.descriptions.presets import expected_presets

    return click.option(
        "--tank", cls=TankOption, kinds=(TANK,), metavar="PRESET|none",
        help=f"'none' removes the model's tank; {expected_presets((TANK,))} replaces it: placed where the ship's tank "
             "is, its cross-section scaled to fit the hull, sized for 3 % fluid mass unless --tank-mass-ratio says "
             "otherwise (see 'shiproll presets list').")


class LawChoice(click.Choice):
    """``--controller NAME``: a law of ``descriptions.controller.LAWS``; "none" said to be ``--tank none``."""

    def convert(self, value, param, ctx):
        if value == NONE:
            self.fail(f"'none' is not a law (no tank: --tank none); expected one of {', '.join(self.choices)}", param, ctx)
        return super().convert(value, param, ctx)


def _controller_options(f):
    from shiproll.descriptions.controller import LAWS

    f = click.option("--pump-max-power", type=FLOAT, metavar="W",
                     help="The pump's largest power |dp Q| [W], driving or braking; default the file's [controller].")(f)
    f = click.option("--pump-max-flow", type=FLOAT, metavar="M3S",
                     help="The pump's largest flow [m^3/s] (its curve: no pressure added beyond it); default the "
                          "file's [controller].")(f)
    f = click.option("--pump-max-pressure", type=FLOAT, metavar="PA",
                     help="The pump's largest pressure rise across the duct [Pa]; default the file's [controller].")(f)
    return click.option(
        "--controller", type=LawChoice(list(LAWS)), metavar="NAME",
        help="An active tank: a pump in the duct driven by this law (passive: the pump off; roll-rate: the fluid "
             "driven against the roll rate; lyapunov: the energy-based law for parametric roll after Holden et al. "
             "2009; tuning: the tank kept tuned to the measured roll frequency; docs/theory.md section 15), its gains, "
             "pump limits, sampling and delay from the model file's [controller] (the defaults without one); default "
             "the file's [controller] law.")(f)


def _design_options(f):
    f = _controller_options(f)
    f = click.option("--tank-damping", type=FLOAT, metavar="ETA",
                     help="Tank damping ratio eta_t [-] (Neves et al. 2007 study 0.2 and 0.3).")(f)
    f = click.option("--tank-mass-ratio", type=FLOAT, metavar="M",
                     help="Tank fluid mass / displacement [-], e.g. 0.03; reached by the tank length.")(f)
    f = click.option("--tank-tuning", type=FLOAT, metavar="R",
                     help="Tank tuning w_t/w4 [-], physical (Lloyd) formula, w4 with the fluid frozen; reached by the "
                          "duct height.")(f)
    return _tank_option()(f)


def _plot_option(what):
    def check(value):
        from shiproll.interfaces.output import check_out_path

        return check_out_path(value, "--plot", (".png",))

    return click.option("--plot", type=click.Path(path_type=Path), callback=output_check(check), metavar="FILE.png",
                        help=f"Also draw {what} (PNG); its folder must exist.")


common_run_options = (
    click.option("--froude-number", type=FLOAT, help="Froude number U / sqrt(g L) [-]; default the file's [waves]."),
    click.option("--heading-deg", type=FLOAT, metavar="D",
                 help="180 head seas, 0 following seas [deg]; default the file's [waves]. The model takes the wave "
                      "level across each section (longitudinal waves): no other heading."),
    click.option("--integrator", type=click.Choice(["fast", "scipy"]), default="fast", show_default=True,
                 help="fast: the compiled batched RK4; scipy: solve_ivp point by point (the reference; slow)."),
    click.option("--restoring", type=click.Choice(["exact", "neves-rodriguez", "polynomial"]),
                 help="The hull's restoring: exact (the wetted hull's hydrostatic and Froude-Krylov forces, turned "
                      "about G, with Smith's decay; the default) or neves-rodriguez (the third-order form of Neves et "
                      "al. 2007 fitted to it, for reproducing the paper; 'polynomial' is its deprecated name); "
                      "default the file's [model]."),
    click.option("--radiation", type=click.Choice(["salvesen-tuck-faltinsen", "zero-speed"]),
                 help="Heave-pitch radiation and diffraction at forward speed: the zero-speed table with the speed "
                      "terms of Salvesen, Tuck & Faltinsen (1970), or the zero-speed coefficients as they are; "
                      "default the file's [model] (salvesen-tuck-faltinsen)."),
)


def _with(options):
    def apply(f):
        for option in reversed(options):
            f = option(f)
        return f

    return apply


def _model(config, preset, tank, tuning, mass, damping, froude_number=None, restoring=None, heading_deg=None,
           radiation=None, controller=None, pump=None):
    """The model file (or preset) with the flags applied: (ModelFile, ShipRoom). ``controller`` (a law name)
    and ``pump`` ({"--pump-max-power": W, ...}) as :func:`_with_controller` takes them."""
    model, room = _designed_model(config, preset, tank, tuning, mass, damping, froude_number, restoring, heading_deg,
                                  radiation)
    return _with_controller(model, controller, pump or {}), room


def _designed_model(config, preset, tank, tuning, mass, damping, froude_number, restoring, heading_deg, radiation):
    """:func:`_model` before its controller."""
    from dataclasses import replace

    from shiproll.descriptions.coupled import load_model_file
    from shiproll.descriptions.presets import preset_path, tank_preset
    from shiproll.studies.coupled_design import ship_room, with_tank_design, without_tank

    if (config is None) == (preset is None):
        raise ShiprollInputError(f"give exactly one of CONFIG or --preset, received {'both' if config else 'neither'}")
    model = load_model_file(config if config is not None else preset_path(preset, COUPLED))
    if froude_number is not None:
        if not (math.isfinite(froude_number) and 0 <= froude_number < 1):
            raise ShiprollInputError(f"--froude-number: expected 0 <= Fn < 1, received {froude_number!r}")
        model = replace(model, encounter=replace(model.encounter, froude_number=froude_number))
    if heading_deg is not None:
        from shiproll.descriptions.coupled import FOLLOWING_SEAS_DEG, HEAD_SEAS_DEG

        if heading_deg not in (HEAD_SEAS_DEG, FOLLOWING_SEAS_DEG):
            raise ShiprollInputError(f"--heading-deg: expected 180 (head seas) or 0 (following seas): the coupled model "
                                     f"takes the wave level across each section, longitudinal waves only; received "
                                     f"{heading_deg!r}")
        model = replace(model, encounter=replace(model.encounter, heading=math.radians(heading_deg)))
    if restoring is not None:
        from shiproll.descriptions.coupled import restoring_name

        model = replace(model, restoring=restoring_name(restoring, "--restoring"))
    if radiation is not None:
        model = replace(model, radiation=radiation)
    room = ship_room(model)
    if tank == NONE:
        if any(v is not None for v in (tuning, mass, damping)):
            raise ShiprollInputError("--tank none: --tank-tuning, --tank-mass-ratio and --tank-damping need a tank")
        return without_tank(model), room
    flags = {"tuning_ratio": tuning, "mass_ratio": mass, "damping_ratio": damping}
    try:
        model = with_tank_design(model, tank_preset(tank) if tank else None, room=room, **flags)
    except ShiprollInputError as exc:  # name the flags, not the file's keys
        message = str(exc)
        for key, flag in (("tuning_ratio", "--tank-tuning"), ("mass_ratio", "--tank-mass-ratio"),
                          ("damping_ratio", "--tank-damping")):
            message = message.replace(f": {key}:", f": {flag}:")
        raise ShiprollInputError(message) from None
    return model, room


PUMP_FLAGS = {"--pump-max-pressure": "max_pressure", "--pump-max-flow": "max_flow", "--pump-max-power": "max_power"}


def _pump_flags(max_pressure, max_flow, max_power) -> dict:
    """{flag: value} of the pump flags given."""
    given = zip(PUMP_FLAGS, (max_pressure, max_flow, max_power))
    return {flag: value for flag, value in given if value is not None}


def _with_controller(model, law, pump: dict):
    """The model with ``--controller LAW`` (the file's [controller] pump and gains, or the defaults, under that
    law; None: the file's own law) and the pump flags (``pump``: {flag: value}) over the file's limits."""
    from dataclasses import replace

    from shiproll.descriptions.controller import Controller

    for flag, value in pump.items():
        _number(value, flag, gt=0)
    if model.tank is None:
        if law not in (None, "passive"):
            raise ShiprollInputError(f"--controller: expected a model with a tank for the pump (the {model.kind} model "
                                     f"has none: --tank none, or a model without [tank]), received --controller {law}")
        if pump:
            raise ShiprollInputError(f"{next(iter(pump))}: expected a model with a tank and an active --controller, "
                                     f"received the {model.kind} model without a tank")
        return model
    controller = model.tank.controller or Controller(source="--controller (the default pump and gains)")
    if law is not None:
        controller = controller.with_law(law)
    if pump and not controller.active:
        raise ShiprollInputError(f"{next(iter(pump))}: expected an active controller for the pump (--controller "
                                 f"roll-rate, lyapunov or tuning, or a [controller] law in the model file), received "
                                 f"law {controller.law!r}")
    if pump:
        controller = controller.with_values(source=controller.source, **{PUMP_FLAGS[f]: v for f, v in pump.items()})
    return replace(model, tank=replace(model.tank, controller=controller))


def _number(value, flag, *, gt=None, ge=None, nonzero=False):
    if value is None:
        return None
    if not math.isfinite(value) or (gt is not None and value <= gt) or (ge is not None and value < ge) or (
            nonzero and value == 0):
        expected = f"> {gt:g}" if gt is not None else f">= {ge:g}" if ge is not None else "a nonzero number"
        raise ShiprollInputError(f"{flag}: expected {expected}, received {value!r}")
    return value


def _run_settings(model, initial_heel_deg, duration, capsize_angle_deg, initial_heave=None, start=None):
    """The model's [simulation] with the flags applied (the capsize angle also for a roll-only ship)."""
    from dataclasses import replace

    from shiproll.descriptions.coupled import HULL_KINDS, MathieuRoll

    changes = {}
    if _number(initial_heel_deg, "--initial-heel-deg") is not None:
        if abs(initial_heel_deg) >= 90:
            raise ShiprollInputError(f"--initial-heel-deg: expected |heel| < 90 deg, received {initial_heel_deg!r}")
        changes["initial_heel"] = math.radians(initial_heel_deg)
    if initial_heave is not None and start == "balanced":
        raise ShiprollInputError(f"--initial-heave: --start balanced sets the heave itself; give one of them, received "
                                 f"both (--initial-heave {initial_heave!r})")
    for flag, value in (("--initial-heave", initial_heave), ("--start", start)):
        if value is not None and model.kind not in HULL_KINDS:
            raise ShiprollInputError(f"{flag}: the {model.kind} model has no heave or pitch (held at zero); it needs "
                                     f"a hull kind ({', '.join(HULL_KINDS)})")
    if _number(initial_heave, "--initial-heave") is not None:
        changes.update(initial_heave=initial_heave, start="rest")
    if start is not None:
        changes["start"] = start
    if _number(duration, "--duration", gt=0) is not None:
        changes["duration"] = duration
    if _number(capsize_angle_deg, "--capsize-angle-deg", gt=0) is not None:
        if capsize_angle_deg > 180:
            raise ShiprollInputError(f"--capsize-angle-deg: expected 0 < angle <= 180 deg, received {capsize_angle_deg!r}")
        changes["capsize_angle"] = math.radians(capsize_angle_deg)
    model = replace(model, run=replace(model.run, **changes))
    if "capsize_angle" in changes and isinstance(model.ship, MathieuRoll):
        model = replace(model, ship=replace(model.ship, capsize_angle=changes["capsize_angle"]))
    return model


def _write(ds, out, plot, figure_name):
    from shiproll.interfaces import figures
    from shiproll.interfaces.output import write_result

    if out is not None:
        write_result(ds, out)
    if plot is not None:
        write_result(ds, plot, getattr(figures, figure_name), flag="--plot")


@cli.command("simulate")
@config_argument
@model_preset_option
@_design_options
@click.option("--frequency-ratio", type=FLOAT, metavar="R", help="w_e/w4 [-]; default the file's [waves].")
@click.option("--wave-amplitude", type=FLOAT, metavar="A", help="Wave amplitude [m]; default the file's [waves].")
@click.option("--initial-heel-deg", type=FLOAT, metavar="D",
              help="Initial roll disturbance [deg] (0: none, heave and pitch alone); default [simulation].")
@click.option("--initial-heave", type=FLOAT, metavar="Z",
              help="Heave of G above its calm height at the start [m], at rest; default 0.")
@click.option("--start", type=click.Choice(["rest", "balanced"]),
              help="rest: heave and pitch at rest (at --initial-heave); balanced: at the heave and pitch at which the "
                   "model's restoring holds the ship at the initial heel in calm water (its heeled balance).")
@click.option("--duration", type=FLOAT, metavar="S", help="Simulated time [s]; default [simulation].")
@click.option("--capsize-angle-deg", type=FLOAT, metavar="D",
              help="|roll| that ends the run as a capsize [deg]; default the angle of vanishing stability.")
@_with(common_run_options)
@out_option((".nc", ".csv"), "the time series")
@_plot_option("heave, roll, pitch and the tank against time")
@json_option
def simulate_command(config, preset, tank, tank_tuning, tank_mass_ratio, tank_damping, controller, pump_max_pressure,
                     pump_max_flow, pump_max_power, frequency_ratio, wave_amplitude, initial_heel_deg, initial_heave, start,
                     duration, capsize_angle_deg, froude_number, heading_deg, integrator, restoring, radiation, out, plot,
                     as_json):
    """Time series of heave, roll, pitch and the tank fluid of the coupled model (Neves et al. 2007
    eqs. 5, 8-1 ... 8-4) in regular head or following seas, from a small heel.

    CONFIG is a model file (kinds roll-mathieu, roll-tank, heave-roll-pitch, heave-roll-pitch-tank);
    '--preset trawler' is the default ship with its U-tank at the demo's Fig. 5 condition in kind
    (w_e/w4 = 2.3, A_w = 0.8 m, Fn 0.30: inside the bare ship's unstable band). A capsize is an
    event: |roll| reaching the angle of vanishing stability (or --capsize-angle-deg) ends the run. The state is stable (the roll dies
    out, or stays under 1 deg without growing), unstable (a steady or growing parametric roll: over
    1 deg and not halving from one record window to the next, or growing by more than 10 %),
    capsized or failed; the amplitudes are the steady ones over the last recorded encounter periods.
    """
    from shiproll.interfaces.summary import dataset_summary, pump_summary
    from shiproll.studies.coupled import simulate
    from shiproll.studies.coupled_design import tank_design

    model, room = _model(config, preset, tank, tank_tuning, tank_mass_ratio, tank_damping, froude_number, restoring,
                         heading_deg, radiation, controller, _pump_flags(pump_max_pressure, pump_max_flow, pump_max_power))
    model = _run_settings(model, initial_heel_deg, duration, capsize_angle_deg, initial_heave, start)
    ratio = _number(frequency_ratio, "--frequency-ratio", gt=0) or model.encounter.frequency_ratio
    amplitude = _number(wave_amplitude, "--wave-amplitude", ge=0)
    amplitude = model.encounter.amplitude if amplitude is None else amplitude
    outputs_ready()
    ds = simulate(_resolved(model), ratio, amplitude, model.encounter.froude_number, model.encounter.heading,
                  run=model.run, integrator=integrator)
    ds.attrs.update(tank_design(model, room))
    _write(ds, out, plot, "coupled_time_series")
    keys = ("state", "roll_amplitude_deg", "heave_amplitude", "pitch_amplitude_deg", "tank_amplitude_deg", "event_time",
            "initial_heave", "initial_pitch_deg", "capsize_angle_deg", "natural_frequency", "encounter_frequency",
            "wave_frequency", "wave_length",
            *(k for k in ("outside_fit_box", "tank_beyond_model") if k in ds.attrs))
    summary = {"model": model.kind, "frequency_ratio": ratio, "wave_amplitude": amplitude,
               "froude_number": model.encounter.froude_number, "heading_deg": math.degrees(model.encounter.heading),
               **dataset_summary(ds, [], keys), **pump_summary(ds),
               **tank_design(model, room), "out": str(out) if out else None, "plot": str(plot) if plot else None}
    _emit(summary, as_json)


def _resolved(model):
    """The runnable model, a Capytaine run for its hydrodynamic table said on stderr with its progress."""
    from shiproll.studies.coupled import resolve_model

    return resolve_model(model, progress=_progress_factory(), notify=_note)


def _axis(value, flag, default, **bounds):
    from shiproll.descriptions.coupled import parse_axis

    return default if value is None else parse_axis(value, flag, "command line", **bounds)


@cli.command("map")
@config_argument
@model_preset_option
@_design_options
@click.option("--frequency-ratio", metavar="LO:HI:N", help="w_e/w4 axis [-]; default the file's [map].")
@click.option("--wave-amplitude", metavar="LO:HI:N", help="Wave amplitude axis [m]; default the file's [map].")
@click.option("--method", type=click.Choice(["time-domain", "floquet"]), default="time-domain", show_default=True,
              help="time-domain: run every point from the initial heel and classify the steady roll; floquet: the "
                   "onset of parametric roll from the upright heave-pitch response (no amplitudes).")
@_with(common_run_options)
@out_option((".nc", ".csv"), "the map")
@_plot_option("the map")
@json_option
def map_command(config, preset, tank, tank_tuning, tank_mass_ratio, tank_damping, controller, pump_max_pressure,
                pump_max_flow, pump_max_power, frequency_ratio, wave_amplitude, method, froude_number, heading_deg,
                integrator, restoring, radiation, out, plot, as_json):
    """Limits of stability over (w_e/w4, A_w) (Neves et al. 2007 Figs. 7-11): for each point the
    steady roll amplitude [rad] and the state, 0 stable, 1 unstable, 2 capsized, 3 numerical
    failure (a failure at one point leaves the others as they are). Time domain: unstable is a roll
    over 1 deg that does not halve from one record window (50 encounter periods) to the next, or
    one that grows by more than 10 %; stable, one that dies out or stays under 1 deg; a point whose
    roll has died out (under 1e-6 rad for 10 periods, heave and pitch settled) or that capsized
    stops early (integrated_fraction: the share of point-periods run).

    CONFIG is a model file; '--preset trawler' is the default ship with its U-tank. The NetCDF
    file has the coordinates frequency_ratio (w_e/w4) and wave_amplitude [m]; the unstable area is
    the unstable or capsized cells times the cell area (a failed cell, no result, counted apart in
    failed_fraction).
    """
    from shiproll.interfaces.summary import dataset_summary, pump_summary
    from shiproll.studies.coupled import stability_map
    from shiproll.studies.coupled_design import tank_design

    model, room = _model(config, preset, tank, tank_tuning, tank_mass_ratio, tank_damping, froude_number, restoring,
                         heading_deg, radiation, controller, _pump_flags(pump_max_pressure, pump_max_flow, pump_max_power))
    ratios = _axis(frequency_ratio, "--frequency-ratio", model.grid[0], gt=0)
    amplitudes = _axis(wave_amplitude, "--wave-amplitude", model.grid[1], ge=0)
    outputs_ready()
    resolved = _resolved(model)
    with _progress_factory()("stability map") as progress:
        ds = stability_map(resolved, ratios.values, amplitudes.values, model.encounter.froude_number,
                           model.encounter.heading, run=model.run, method=method, integrator=integrator,
                           progress=progress)
    ds.attrs.update(tank_design(model, room))
    _write(ds, out, plot, "stability_map")
    keys = ("unstable_fraction", "capsized_fraction", "failed_fraction", "n_points", "unstable_area",
            *(k for k in ("integrated_fraction", "outside_fit_box_fraction", "tank_beyond_model_fraction")
              if k in ds.attrs))
    summary = {"model": model.kind, "method": method, "froude_number": model.encounter.froude_number,
               "heading_deg": math.degrees(model.encounter.heading), **dataset_summary(ds, [], keys),
               **pump_summary(ds), **tank_design(model, room), "out": str(out) if out else None,
               "plot": str(plot) if plot else None}
    _emit(summary, as_json)


@cli.group()
def study():
    """Parameter studies of published papers, reproduced in kind on a model file."""


QUICK_GRID = ("1.8:2.6:5", "0.2:1.0:3")
FULL_GRID = ("1.5:3.0:31", "0.05:1.0:20")


@study.command("neves2007", short_help="Neves et al. (2007) Figs. 7-11: limits of stability with and without a U-tank.")
@config_argument
@model_preset_option
@_tank_option()
@click.option("--frequency-ratio", metavar="LO:HI:N", help=f"w_e/w4 axis of every map [default {FULL_GRID[0]}, "
                                                           f"--quick {QUICK_GRID[0]}].")
@click.option("--wave-amplitude", metavar="LO:HI:N", help=f"Wave amplitude axis [m] [default {FULL_GRID[1]}, "
                                                          f"--quick {QUICK_GRID[1]}].")
@click.option("--quick", is_flag=True, help="Small grids (a fast look, the demo and the tests).")
@click.option("--method", type=click.Choice(["time-domain", "floquet"]), default="time-domain", show_default=True,
              help="As in 'shiproll map'.")
@click.option("--integrator", type=click.Choice(["fast", "scipy"]), default="fast", show_default=True,
              help="As in 'shiproll map'.")
@click.option("--out", "out_dir", type=click.Path(path_type=Path), required=True, metavar="DIR",
              callback=output_check(lambda value: _check_dir(value)), help="Folder for the maps, figures and tables "
                                                                             "(created if its parent exists).")
@json_option
def study_neves2007(config, preset, tank, frequency_ratio, wave_amplitude, quick, method, integrator, out_dir, as_json):
    """Neves et al. (2007) Figs. 7-11 in kind: limits of stability over (w_e/w4, A_w) of the ship
    without tank at Fn 0.20 and 0.30 (Fig. 7), and with its tank at Fn 0.30 for tunings w_t/w4 =
    0.9 ... 1.3 at 3 % fluid mass (Figs. 8 and 9, tank damping 0.2 and 0.3) and fluid-mass ratios
    1 ... 5 % at tuning 1.0 (Figs. 10 and 11).

    Tunings are physical (Lloyd's formula, w4 with the fluid frozen): the paper's Table 2 formula
    would call the same tanks better tuned. Writes into DIR, per figure, its maps (figN_maps.nc)
    and the stability boundaries of the set on one axes (figN_boundaries.png); the unstable area
    of every map (unstable_areas.csv, and as a table on stdout), beside the same map's on the paper's
    model (the third-order Neves-Rodriguez restoring without the pressure's decay with depth, zero-speed
    radiation, a flat roll damping ratio 0.05); and the quasi-static explanation
    at Fn 0.30 (quasi_static_gm.nc/.png): the hull's dGM/GM on the wave met at each w_e against the
    damped Mathieu threshold, beside the dynamic dGM/GM along the coupled model's upright heave-pitch
    response and its heave and pitch amplitudes.
    """
    from shiproll.interfaces import figures
    from shiproll.interfaces.output import make_out_dir, write_csv, write_netcdf
    from shiproll.studies.neves2007 import PAPER_MODEL, TUNING_CONVENTION, neves2007_parameter_studies

    model, _ = _model(config, preset, tank, None, None, None)
    grid = QUICK_GRID if quick else FULL_GRID
    ratios = _axis(frequency_ratio or grid[0], "--frequency-ratio", None, gt=0)
    amplitudes = _axis(wave_amplitude or grid[1], "--wave-amplitude", None, ge=0)
    outputs_ready()
    folder = make_out_dir(out_dir, "--out")
    resolved = _resolved(model)
    with _progress_factory()("Neves et al. (2007) Figs. 7-11 maps") as progress:
        results = neves2007_parameter_studies(model, ratios.values, amplitudes.values, method=method,
                                              integrator=integrator, resolved=resolved, progress=progress)
    files = []
    for name, ds in results.items():
        if name.startswith("fig"):
            files += [write_netcdf(ds, folder / f"{name}_maps.nc"),
                      figures.stability_boundaries(ds, folder / f"{name}_boundaries.png")]
    table = results["unstable_areas"]
    files += [write_csv(table, folder / "unstable_areas.csv"), write_netcdf(table, folder / "unstable_areas.nc")]
    quasi = results["quasi_static"]
    files += [write_netcdf(quasi, folder / "quasi_static_gm.nc"), figures.quasi_static_gm(quasi, folder / "quasi_static_gm.png")]
    rows = [{k: (table[k].values[i].item()) for k in ("figure", "parameter", "value", "unstable_area",
                                                       "unstable_area_paper_model", "unstable_fraction",
                                                       "capsized_fraction")} for i in range(table.sizes["map"])]
    summary = {"out": str(folder), "files": [str(f) for f in files], "tuning_convention": TUNING_CONVENTION,
               "frequency_ratio": [ratios.lo, ratios.hi, ratios.n], "wave_amplitude": [amplitudes.lo, amplitudes.hi, amplitudes.n],
               "unstable_areas": rows,
               "quasi_static": {k: quasi.attrs[k] for k in ("largest_gm_ratio", "largest_threshold_margin",
                                                            "largest_threshold_margin_at", "note")}}
    lines = [f"Neves et al. (2007) Figs. 7-11 in kind, {len(rows)} maps of {ratios.n} x {amplitudes.n} points "
             f"(w_e/w4 {ratios.lo:g}..{ratios.hi:g}, A_w {amplitudes.lo:g}..{amplitudes.hi:g} m) in {folder}/",
             f"tuning convention: {TUNING_CONVENTION}",
             f"paper's model (last column): {PAPER_MODEL}",
             f"{'figure':27s} {'parameter':14s} {'value':>6s} {'unstable area [m]':>18s} {'unstable':>9s} {'capsized':>9s} "
             f"{'paper model [m]':>16s}"]
    lines += [f"{r['figure']:27s} {r['parameter']:14s} {r['value']:6.3g} {r['unstable_area']:18.4g} "
              f"{r['unstable_fraction']:9.1%} {r['capsized_fraction']:9.1%} {r['unstable_area_paper_model']:16.4g}"
              for r in rows]
    lines.append(f"quasi-static: {quasi.attrs['note']}")
    _emit(summary, as_json, lines)


def _check_dir(value):
    from shiproll.interfaces.output import check_out_dir

    return check_out_dir(value, "--out")
