"""CLI: U-tube anti-roll tanks (Ribeiro e Silva et al. 2011 after Lloyd; Neves et al. 2007 formulation)."""

import math

import click

from shiproll.descriptions.files import load_study
from shiproll.descriptions.presets import SHIP_TANK, TANK, check_preset, preset_path
from shiproll.errors import ShiprollInputError
from shiproll.interfaces.cli._common import (
    _write_out,
    _emit,
    _progress_factory,
    _emit_dataset,
    _study_file,
    _frequencies,
    file_argument,
    json_option,
    out_option,
    outputs_ready,
    preset_option_for,
    cli,
)


def _tank_input(file, preset, flag="--preset", file_name="FILE"):
    """A tank from a study file's [tank] (with its [ship], if any; a ship with a hull is made plain
    and the tank checked to fit in it), a bundled tank preset, or the tank of a bundled ship + tank
    study (then with its ship, as from its file). Returns (tank, ship, study)."""
    from shiproll.descriptions.presets import tank_preset
    from shiproll.studies.ship import resolve_study

    if (file is None) == (preset is None):
        raise ShiprollInputError(f"give exactly one of {file_name} or {flag}, received {'both' if file else 'neither'}")
    if preset is not None:
        if check_preset(preset, (TANK, SHIP_TANK), flag).kind == TANK:
            return tank_preset(preset), None, None
        file = preset_path(preset)
    raw = load_study(file)
    study = resolve_study(raw)
    return study.require("tank"), study.ship, raw


@cli.group()
def tank():
    """U-tube anti-roll tanks (Ribeiro e Silva et al. 2011: Lloyd's linear model; Neves et al. 2007's formulation)."""


tank_preset_option = preset_option_for(TANK, SHIP_TANK, what="instead of FILE (a ship + tank study brings its ship)")
ship_tank_preset_option = preset_option_for(SHIP_TANK)


@tank.command("info")
@file_argument
@tank_preset_option
@click.option("--formulation", type=click.Choice(["lloyd", "neves2007"]), help="Override the file's formulation.")
@json_option
@out_option((".nc", ".csv"), "the design numbers (tank_info)")
def tank_info_command(file, preset, formulation, as_json, out):
    """Design numbers: dimensions, fluid mass, coefficients, natural frequency, damping, the heel at
    which the duct uncovers; with a ship, the GM loss and the tuning; with a ship that names its
    hull, the room left around the tank in the hull.

    FILE is a study file with a [tank] section (and a [ship] section for the mass fraction and the
    free-surface loss of GM). The natural frequency is printed by both formulations: 'lloyd'
    (Ribeiro e Silva et al. eq. 3, from the fluid's kinetic energy: the physical one) and
    'neves2007' (the formula behind Neves et al. 2007 Table 2, kept to reproduce that table).
    """
    from dataclasses import replace

    from shiproll.descriptions.files import HullShip
    from shiproll.studies.tank import tank_info

    utank, ship, raw = _tank_input(file, preset)
    if formulation:
        utank = replace(utank, formulation=formulation)
    loading = raw.ship.loading if raw is not None and isinstance(raw.ship, HullShip) else None
    outputs_ready()
    ds = tank_info(utank, ship, loading)
    _write_out(ds, out)
    _emit_dataset(ds, as_json)


@tank.command("response")
@file_argument
@tank_preset_option
@click.option("--frequencies", default="0.1:3.2:311", show_default=True, help="START:STOP:COUNT [rad/s].")
@json_option
@out_option()
def tank_response_command(file, preset, frequencies, as_json, out):
    """Tank angle and moment per unit prescribed roll over frequency (Ribeiro e Silva et al. 2011, eqs. 7-12)."""
    import numpy as np

    from shiproll.studies.tank import tank_response

    utank, _, _ = _tank_input(file, preset)
    w = _frequencies(frequencies)
    outputs_ready()
    ds = tank_response(utank, w)
    _write_out(ds, out, "tank_response")
    i = int(np.argmax(ds["moment_ratio"].values))
    _emit({"natural_frequency": ds.attrs["natural_frequency"], "peak_moment_ratio": float(ds["moment_ratio"][i]),
           "peak_frequency": float(ds["frequency"][i]), "out": str(out) if out else None}, as_json)


def _ship_and_tank(file, preset):
    study = _study_file(file, preset)
    return study.require("ship"), study.require("tank"), study


@tank.command("rao")
@file_argument
@ship_tank_preset_option
@click.option("--frequencies", default=None, help="START:STOP:COUNT [rad/s]; default 0.3 to 2.5 omega_4.")
@click.option("--time-domain", "time_domain", is_flag=True,
              help="Also run the time-domain model at omega_4 and the [waves] slope, and compare.")
@json_option
@out_option()
def tank_rao_command(file, preset, frequencies, time_domain, as_json, out):
    """Roll and tank RAOs in regular beam seas with and without the tank; roll reduction."""
    import numpy as np

    from shiproll.studies.tank import roll_rao, roll_time_domain

    ship, utank, study = _ship_and_tank(file, preset)
    w4 = ship.natural_frequency
    w = _frequencies(frequencies) if frequencies else np.linspace(0.3 * w4, 2.5 * w4, 600)
    waves = study.require("waves").wave if time_domain else None
    outputs_ready()
    ds = roll_rao(ship, utank, w)
    _write_out(ds, out, "roll_rao")
    summary = {"peak_roll_reduction": ds.attrs["peak_roll_reduction"], "tuning_ratio": ds.attrs["tuning_ratio"],
               "fluid_mass_fraction": ds.attrs["fluid_mass_fraction"],
               "peak_roll_rao_without_tank": float(ds["roll_rao_without_tank"].max()),
               "peak_roll_rao_with_tank": float(ds["roll_rao_with_tank"].max()), "out": str(out) if out else None}
    if time_domain:
        slope = waves.slope_amplitude
        td = roll_time_domain(ship, utank, w4, slope, duration=80 * 2 * math.pi / w4)
        fd = roll_rao(ship, utank, np.array([w4]))
        summary.update(time_domain_roll_amplitude=td.attrs["roll_amplitude"],
                       frequency_domain_roll_amplitude=float(fd["roll_rao_with_tank"][0]) * slope,
                       time_domain_status=td.attrs["status"])
    _emit(summary, as_json)


@tank.command("tuning")
@file_argument
@ship_tank_preset_option
@click.option("--tuning", default="0.7:1.5:33", show_default=True, help="w_t/w4 (physical formula) as START:STOP:COUNT.")
@click.option("--mass", default="0.005:0.05:19", show_default=True, help="fluid mass / displacement as START:STOP:COUNT.")
@json_option
@out_option()
def tank_tuning_command(file, preset, tuning, mass, as_json, out):
    """Roll reduction against tank tuning and fluid-mass ratio (the tank is resized at each point)."""
    from shiproll.studies.tank import tuning_study

    ship, utank, _ = _ship_and_tank(file, preset)
    tunings, masses = _frequencies(tuning, "--tuning"), _frequencies(mass, "--mass")
    with _progress_factory()("tuning grid") as progress:
        ds = tuning_study(ship, utank, tunings, masses, progress=progress)
    _write_out(ds, out, "tank_tuning")
    best = ds["peak_roll_reduction"].fillna(-1e9).argmax(...)
    _emit({"best_peak_roll_reduction": float(ds["peak_roll_reduction"].max()),
           "best_tuning_ratio": float(ds["tuning_ratio"][best["tuning_ratio"]]),
           "best_mass_ratio": float(ds["mass_ratio"][best["mass_ratio"]]), "out": str(out) if out else None}, as_json)
