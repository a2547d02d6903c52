"""CLI: the demo, the encounter frequency and linear stability (Conceição & Neves eqs. 3-6)."""

import math
from pathlib import Path

import click

from shiproll.descriptions.presets import LINEAR
from shiproll.errors import ShiprollInputError
from shiproll.interfaces.cli._common import (
    FLOAT,
    _write_out,
    _emit,
    _study_file,
    _positive,
    _nonnegative,
    file_argument,
    preset_option_for,
    json_option,
    out_option,
    outputs_ready,
    cli,
    _progress_factory,
)


@cli.command()
@click.option("--out", "out_dir", type=click.Path(path_type=Path), default=Path("shiproll-demo"), show_default=True,
              help="Folder for the figures and data.")
@click.option("--quick", is_flag=True, help="Coarser grids (for a fast look).")
def demo(out_dir, quick):
    """Run the main studies on the bundled trawler-like ship and write figures and data.

    OUT is a folder: shiproll creates it if its parent exists, and writes into it.
    """
    from shiproll.interfaces.demo import run_demo
    from shiproll.interfaces.output import check_out_dir

    check_out_dir(out_dir, "--out")

    written = run_demo(out_dir, quick=quick, progress=_progress_factory())
    click.echo(f"shiproll demo wrote {len(written)} files into {out_dir}/:")
    for path, what in written:
        click.echo(f"  {path.name:34s} {what}")


@cli.command()
@click.option("--wave-frequency", type=FLOAT, help="Absolute wave frequency omega [rad/s].")
@click.option("--wave-period", type=FLOAT, help="Wave period [s].")
@click.option("--wave-length", type=FLOAT, help="Wave length [m] (deep water).")
@click.option("--speed", type=FLOAT, default=0.0, show_default=True, help="Ship speed U [m/s].")
@click.option("--speed-kn", type=FLOAT, help="Ship speed [kn] (instead of --speed).")
@click.option("--heading-deg", type=FLOAT, default=180.0, show_default=True,
              help="Wave heading chi [deg], -360 to 360: 180 head seas, 90 beam seas, 0 following seas.")
@json_option
def encounter(wave_frequency, wave_period, wave_length, speed, speed_kn, heading_deg, as_json):
    """Encounter frequency omega_e = omega - omega^2 U cos(chi) / g (Conceição & Neves section 2.1).

    Give the wave by one of its frequency, period or length. A negative omega_e (following seas,
    the ship overtaking the crests) is printed as computed, with a warning: the crests then pass
    from bow to stern at |omega_e|.
    """
    from shiproll.descriptions._checks import ship_speed
    from shiproll.descriptions.constants import GRAVITY, KNOT
    from shiproll.descriptions.waves import RegularWave, check_frequency_slips, heading_radians
    from shiproll.errors import warn

    given = [flag for flag, value in (("--wave-frequency", wave_frequency), ("--wave-period", wave_period),
                                      ("--wave-length", wave_length)) if value is not None]
    if len(given) != 1:
        raise ShiprollInputError("give exactly one of --wave-frequency, --wave-period, --wave-length; received "
                                 f"{', '.join(given) or 'none'}")
    if wave_frequency is not None:
        omega = _positive(wave_frequency, "--wave-frequency")
    elif wave_period is not None:
        omega = 2 * math.pi / _positive(wave_period, "--wave-period")
    else:
        omega = math.sqrt(2 * math.pi * GRAVITY / _positive(wave_length, "--wave-length"))
    check_frequency_slips(wave_frequency, wave_period, ("--wave-frequency", "--wave-period"),
                          fixes=("give --wave-period {}", "give --wave-frequency {}"))
    if speed_kn is not None:
        u = _nonnegative(speed_kn, "--speed-kn") * KNOT
        ship_speed(u, "--speed-kn", unit="kn")
    else:
        u = _nonnegative(speed, "--speed")
        ship_speed(u, "--speed")
    wave = RegularWave(frequency=omega, heading=heading_radians(heading_deg, "--heading-deg"), speed=u)
    if wave.encounter_note() is not None:
        warn(wave.encounter_note())
    _emit({"wave_frequency": omega, "wave_period": 2 * math.pi / omega, "wave_length": wave.length, "speed": u,
           "heading_deg": heading_deg, "encounter_frequency": wave.encounter_frequency}, as_json)


@cli.command()
@file_argument
@preset_option_for(LINEAR)
@json_option
@out_option((".nc", ".csv"), "the eigen-analysis")
def linear(file, preset, as_json, out):
    """Linear stability of A q'' + B q' + C q = 0 from a [linear] section (Conceição & Neves eqs. 3-6).

    Eigenvalues of the first-order form and the Routh-Hurwitz criterion, which must agree, and
    for the sway-roll-yaw set the criteria printed in the paper (eqs. 4, 5, 6).
    """
    from shiproll.studies.linear_stability import linear_stability

    system = _study_file(file, preset).require("linear")
    outputs_ready()
    ds = linear_stability(system)
    _write_out(ds, out)
    keys = ("stable_eigenvalues", "stable_routh_hurwitz", "neutral_dofs", "directional_eq4", "stable_directional_eq4",
            "roll_K_phi_eq5", "stable_roll_eq5", "combined_eq6", "stable_combined_eq6")
    summary = {k: ds.attrs[k] for k in keys if k in ds.attrs}
    summary["eigenvalues"] = [[float(r), float(i)] for r, i in zip(ds.eigenvalue_real.values, ds.eigenvalue_imag.values)]
    summary["damping_ratios"] = ds.damping_ratio.values.tolist()
    _emit(summary, as_json)
