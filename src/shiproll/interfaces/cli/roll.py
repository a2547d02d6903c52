"""CLI: nonlinear roll, time histories and the Floquet stability of the steady response."""

import math

import click

from shiproll.interfaces.cli._common import (
    FLOAT,
    _write_out,
    _emit,
    _emit_dataset,
    _study_file,
    _positive,
    _finite,
    file_argument,
    hull_option,
    preset_option,
    json_option,
    out_option,
    outputs_ready,
    cli,
)


@cli.group(short_help="Nonlinear roll: time histories, steady response, Floquet stability.")
def roll():
    """Nonlinear roll (Conceição & Neves eq. 11): time histories, steady response, Floquet stability."""


excitation_option = click.option(
    "--excitation", type=click.Choice(["parametric", "beam", "both", "none"]), default="parametric", show_default=True,
    help="parametric: GM varies at omega_e ([parametric]); beam: wave-slope moment ([waves]); both; none (free decay).",
)


def _model(study, excitation):
    from shiproll.errors import warn
    from shiproll.models.roll import NonlinearRollModel, RollExcitation, beam_sea_excitation

    ship = study.require("ship")
    moment = RollExcitation()
    if excitation in ("beam", "both"):
        waves = study.require("waves")
        moment = beam_sea_excitation(ship, waves.wave, waves.effective_slope_factor)
    delta_gm, we, phase, shift = 0.0, 0.0, 0.0, 0.0
    if excitation in ("parametric", "both"):
        we = study.require("waves").wave.met_frequency(f"{study.path} [waves]")
        p = study.require("parametric")
        delta_gm, phase, shift = p.delta_gm, p.phase, p.mean_shift
        if p.source.startswith("none"):
            warn(f"{study.path}: parametric excitation with no GM variation: {p.source}")
    return NonlinearRollModel(ship, RollExcitation(moment.moment_amplitude, moment.moment_frequency, delta_gm, we, phase,
                                                   shift))


@roll.command("simulate")
@file_argument
@preset_option
@hull_option
@excitation_option
@click.option("--duration", type=FLOAT, help="[s]; default from [simulation].")
@click.option("--initial-heel-deg", type=FLOAT, help="[deg]; default from [simulation].")
@click.option("--samples", type=int, help="Stored samples (default from [simulation], else 32 per shortest period).")
@click.option("--dt", type=FLOAT, help="Stored sample spacing [s] (instead of --samples).")
@json_option
@out_option()
def roll_simulate(file, preset, hull, excitation, duration, initial_heel_deg, samples, dt, as_json, out):
    """Roll time history; capsize (GZ vanishing angle reached) is a recorded outcome."""
    from shiproll.studies.roll import simulate_roll

    study = _study_file(file, preset, hull)
    sim = study.simulation
    duration = _positive(duration, "--duration") or sim.duration
    heel = math.radians(_finite(initial_heel_deg, "--initial-heel-deg")) if initial_heel_deg is not None else sim.initial_heel
    stored = samples if samples is not None else (None if dt is not None else sim.samples)
    source = study.parametric.source if excitation in ("parametric", "both") and study.parametric else ""
    model = _model(study, excitation)
    outputs_ready()
    ds = simulate_roll(model, duration, heel, sim.initial_rate, stored, dt=dt, gm_variation_source=source)
    _write_out(ds, out, "roll_history")
    roll_deg = [math.degrees(x) for x in ds["roll_angle"].values]
    _emit({"status": ds.attrs["status"], "message": ds.attrs["message"], "capsize_time": ds.attrs["capsize_time"],
           "max_abs_roll_deg": max(abs(x) for x in roll_deg), "final_time": float(ds["time"][-1]),
           "out": str(out) if out else None}, as_json)


@roll.command("steady")
@file_argument
@preset_option
@hull_option
@excitation_option
@json_option
@out_option((".nc", ".csv"), "the steady response and its multipliers (steady_response)")
def roll_steady(file, preset, hull, excitation, as_json, out):
    """Steady periodic roll and its Floquet multipliers (variational equation, Conceição & Neves
    Appendix 1); also their approximation eq. 14 for a cubic GZ.
    """
    from shiproll.studies.roll import steady_response

    model = _model(_study_file(file, preset, hull), excitation)
    outputs_ready()
    ds = steady_response(model)
    _write_out(ds, out)
    _emit_dataset(ds, as_json)
