"""The ``shiproll`` command line: parse, call one study, write. No physics here.

User errors print one line on stderr and exit with code 2; ``--json`` puts a machine-readable
summary, and nothing else, on stdout; progress bars go to stderr.
"""

import math
import sys
from pathlib import Path

import click

from shiproll import __version__
from shiproll.descriptions.files import load_study
from shiproll.descriptions.presets import preset_path
from shiproll.errors import ShiprollInputError
from shiproll.interfaces.jsonout import to_json

FLOAT = click.FLOAT


def check_out_path(path):
    from shiproll.interfaces.output import check_out_path as check

    return check(path)


def write_result(ds, path, figure_name=None):
    """Write by suffix; ``figure_name`` names the drawing in ``shiproll.interfaces.figures``."""
    from shiproll.interfaces import figures
    from shiproll.interfaces.output import write_result as write

    return write(ds, path, getattr(figures, figure_name) if figure_name else None)


def _emit(summary: dict, as_json: bool, text_lines=None):
    if as_json:
        click.echo(to_json(summary))
    else:
        for line in text_lines if text_lines is not None else (f"{k}: {v}" for k, v in summary.items()):
            click.echo(line)


def _study_file(file, preset):
    if (file is None) == (preset is None):
        raise ShiprollInputError(
            f"give exactly one of FILE or --preset, received {'both' if file else 'neither'}"
        )
    return load_study(file if file is not None else preset_path(preset))


def _positive(value, flag):
    if value is None:
        return None
    if not math.isfinite(value) or value <= 0:
        raise ShiprollInputError(f"{flag}: expected a number > 0, received {value!r}")
    return value


def _nonnegative(value, flag):
    if not math.isfinite(value) or value < 0:
        raise ShiprollInputError(f"{flag}: expected a number >= 0, received {value!r}")
    return value


def _finite(value, flag):
    if not math.isfinite(value):
        raise ShiprollInputError(f"{flag}: expected a finite number, received {value!r}")
    return value


file_argument = click.argument("file", required=False, type=click.Path(path_type=Path))
preset_option = click.option("--preset", help="Use a bundled input file instead of FILE (e.g. 'trawler').")
json_option = click.option("--json", "as_json", is_flag=True, help="Print a JSON summary (and nothing else) on stdout.")


def out_option(kinds=".nc, .csv or .png"):
    return click.option("--out", type=click.Path(path_type=Path), help=f"Write the result to this file ({kinds}).")


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="shiproll")
def cli():
    """shiproll: roll stability of ships in waves.

    Mathieu/Floquet stability charts and thresholds of parametric roll, nonlinear roll and the
    stability of its steady response, linear stability of the equations of motion; U-tube
    anti-roll tanks and the analysis of their decay and forced-oscillation tests; hull
    hydrostatics, GZ and GM on waves, restoring coefficients. SI units and radians inside;
    degrees and knots only where a flag or key says so.
    """


@cli.command()
@click.option("--out", "out_dir", type=click.Path(path_type=Path), default=Path("shiproll-demo"), show_default=True,
              help="Folder for the figures and data.")
@click.option("--quick", is_flag=True, help="Coarser grids (for a fast look).")
def demo(out_dir, quick):
    """Run the main studies on the bundled trawler-like ship and write figures and data."""
    from shiproll.interfaces.demo import run_demo

    written = run_demo(out_dir, quick=quick, progress=_progress_factory())
    click.echo(f"shiproll demo wrote {len(written)} files into {out_dir}/:")
    for path, what in written:
        click.echo(f"  {path.name:34s} {what}")


@cli.command()
@click.option("--wave-frequency", type=FLOAT, help="Absolute wave frequency omega [rad/s].")
@click.option("--wave-period", type=FLOAT, help="Wave period [s].")
@click.option("--speed", type=FLOAT, default=0.0, show_default=True, help="Ship speed U [m/s].")
@click.option("--speed-kn", type=FLOAT, help="Ship speed [kn] (instead of --speed).")
@click.option("--heading-deg", type=FLOAT, default=180.0, show_default=True,
              help="Wave heading chi [deg]: 180 head seas, 90 beam seas, 0 following seas.")
@json_option
def encounter(wave_frequency, wave_period, speed, speed_kn, heading_deg, as_json):
    """Encounter frequency omega_e = omega - omega^2 U cos(chi) / g (seed 002 section 2.1)."""
    from shiproll.descriptions.files import KNOT
    from shiproll.descriptions.waves import RegularWave

    if (wave_frequency is None) == (wave_period is None):
        raise ShiprollInputError("give exactly one of --wave-frequency, --wave-period")
    omega = _positive(wave_frequency, "--wave-frequency") if wave_period is None else 2 * math.pi / _positive(wave_period, "--wave-period")
    u = _nonnegative(speed_kn * KNOT, "--speed-kn") if speed_kn is not None else _nonnegative(speed, "--speed")
    wave = RegularWave(frequency=omega, heading=math.radians(_finite(heading_deg, "--heading-deg")), speed=u)
    _emit({"wave_frequency": omega, "speed": u, "heading_deg": heading_deg, "encounter_frequency": wave.encounter_frequency,
           "wave_length": wave.length}, as_json)


@cli.command()
@file_argument
@preset_option
@json_option
@out_option(".nc or .csv")
def linear(file, preset, as_json, out):
    """Linear stability of A q'' + B q' + C q = 0 from a [linear] section (seed 002 eqs. 3-6).

    Eigenvalues of the first-order form and the Routh-Hurwitz criterion, which must agree, and
    for the sway-roll-yaw set the criteria printed in the seed (eqs. 4, 5, 6).
    """
    from shiproll.studies.linear_stability import linear_stability

    study = _study_file(file, preset)
    out = check_out_path(out) if out else None
    ds = linear_stability(study.require("linear"))
    if out:
        write_result(ds, out)
    keys = ("stable_eigenvalues", "stable_routh_hurwitz", "neutral_dofs", "directional_eq4", "stable_directional_eq4",
            "roll_K_phi_eq5", "stable_roll_eq5", "combined_eq6", "stable_combined_eq6")
    summary = {k: ds.attrs[k] for k in keys if k in ds.attrs}
    summary["eigenvalues"] = [[float(r), float(i)] for r, i in zip(ds.eigenvalue_real.values, ds.eigenvalue_imag.values)]
    summary["damping_ratios"] = ds.damping_ratio.values.tolist()
    _emit(summary, as_json)


@cli.group()
def mathieu():
    """Parametric roll: Mathieu charts, thresholds and unstable bands (seed 002 section 4)."""


@mathieu.command("params")
@file_argument
@preset_option
@json_option
def mathieu_params(file, preset, as_json):
    """Mathieu parameters (sigma^2, eps, omega_4) of a ship in waves, eqs. 7-8c, and the verdict.

    Reads [ship], [waves] (for the encounter frequency) and [parametric] (dGM).
    """
    from shiproll.studies.mathieu import ship_mathieu_point

    study = _study_file(file, preset)
    ship, waves, parametric = study.require("ship"), study.require("waves"), study.require("parametric")
    _emit(ship_mathieu_point(ship, parametric.delta_gm, abs(waves.wave.encounter_frequency)), as_json)


@mathieu.command("chart")
@click.option("--damping-ratio", type=FLOAT, default=0.0, show_default=True, help="Roll damping ratio zeta.")
@click.option("--axes", type=click.Choice(["canonical", "ship"]), default="canonical", show_default=True,
              help="canonical: (sigma^2, eps) as seed 002 Fig. 3; ship: (omega_e/omega_4, dGM/GM).")
@click.option("--resolution", type=int, default=400, show_default=True, help="Grid points per axis.")
@json_option
@out_option()
def mathieu_chart(damping_ratio, axes, resolution, as_json, out):
    """Ince-Strutt stability chart by Floquet theory (seed 002 Fig. 3)."""
    from shiproll.studies.mathieu import ChartAxes, stability_chart

    out = check_out_path(out) if out else None
    _nonnegative(damping_ratio, "--damping-ratio")
    grid = ChartAxes.default(axes, resolution)
    with _progress_factory()("Floquet chart") as progress:
        ds = stability_chart(grid, damping_ratio, progress=progress)
    if out:
        write_result(ds, out, "mathieu_chart")
    unstable = float(ds["unstable"].mean(skipna=True))
    _emit({"axes": axes, "damping_ratio": damping_ratio, "shape": list(ds["unstable"].shape),
           "unstable_fraction": unstable, "out": str(out) if out else None}, as_json)


@mathieu.command("threshold")
@click.option("--frequency-ratio", type=FLOAT, required=True, help="omega_e / omega_4.")
@click.option("--damping-ratio", type=FLOAT, default=0.0, show_default=True, help="Roll damping ratio zeta.")
@click.option("--h-max", type=FLOAT, default=4.0, show_default=True, help="Largest dGM/GM searched.")
@json_option
def mathieu_threshold(frequency_ratio, damping_ratio, h_max, as_json):
    """Smallest h = dGM/GM that makes roll unstable at a frequency ratio (null if none up to --h-max).

    For phi'' + 2 zeta w4 phi' + w4^2 (1 + h cos w_e t) phi = 0.
    """
    from shiproll.studies.mathieu import critical_gm_ratio

    _positive(frequency_ratio, "--frequency-ratio")
    _nonnegative(damping_ratio, "--damping-ratio")
    _positive(h_max, "--h-max")
    h_c = critical_gm_ratio(frequency_ratio, damping_ratio, h_max)
    _emit({"h_critical": h_c, "frequency_ratio": frequency_ratio, "damping_ratio": damping_ratio}, as_json)


@mathieu.command("intervals")
@click.option("--h", "gm_ratio", type=FLOAT, required=True, help="GM variation ratio h = dGM/GM.")
@click.option("--damping-ratio", type=FLOAT, default=0.0, show_default=True, help="Roll damping ratio zeta.")
@click.option("--min", "ratio_min", type=FLOAT, default=0.3, show_default=True, help="Smallest omega_e/omega_4.")
@click.option("--max", "ratio_max", type=FLOAT, default=3.0, show_default=True, help="Largest omega_e/omega_4.")
@json_option
def mathieu_intervals(gm_ratio, damping_ratio, ratio_min, ratio_max, as_json):
    """Bands of omega_e/omega_4 where roll is unstable, sorted."""
    from shiproll.studies.mathieu import unstable_intervals

    _nonnegative(gm_ratio, "--h")
    _nonnegative(damping_ratio, "--damping-ratio")
    _positive(ratio_min, "--min")
    _positive(ratio_max, "--max")
    if ratio_max <= ratio_min:
        raise ShiprollInputError(f"--max: expected a value > --min ({ratio_min}), received {ratio_max}")
    bands = unstable_intervals(gm_ratio, damping_ratio, ratio_min, ratio_max)
    _emit({"intervals": [list(b) for b in bands], "h": gm_ratio, "damping_ratio": damping_ratio}, as_json)


@cli.group(short_help="Nonlinear roll: time histories, steady response, Floquet stability.")
def roll():
    """Nonlinear roll (seed 002 eq. 11): time histories, steady response, Floquet stability."""


excitation_option = click.option(
    "--excitation", type=click.Choice(["parametric", "beam", "both", "none"]), default="parametric", show_default=True,
    help="parametric: GM varies at omega_e ([parametric]); beam: wave-slope moment ([waves]); both; none (free decay).",
)


def _model(study, excitation):
    from shiproll.models.roll import NonlinearRollModel, RollExcitation, beam_sea_excitation

    ship = study.require("ship")
    moment = RollExcitation()
    if excitation in ("beam", "both"):
        waves = study.require("waves")
        moment = beam_sea_excitation(ship, waves.wave, waves.effective_slope_factor)
    delta_gm, we, phase = 0.0, 0.0, 0.0
    if excitation in ("parametric", "both"):
        we = abs(study.require("waves").wave.encounter_frequency)
        delta_gm, phase = study.require("parametric").delta_gm, study.parametric.phase
    return NonlinearRollModel(ship, RollExcitation(moment.moment_amplitude, moment.moment_frequency, delta_gm, we, phase))


@roll.command("simulate")
@file_argument
@preset_option
@excitation_option
@click.option("--duration", type=FLOAT, help="[s]; default from [simulation].")
@click.option("--initial-heel-deg", type=FLOAT, help="[deg]; default from [simulation].")
@json_option
@out_option()
def roll_simulate(file, preset, excitation, duration, initial_heel_deg, as_json, out):
    """Roll time history; capsize (GZ vanishing angle reached) is a recorded outcome."""
    from shiproll.studies.roll import simulate_roll

    study = _study_file(file, preset)
    out = check_out_path(out) if out else None
    sim = study.simulation
    duration = _positive(duration, "--duration") or sim.duration
    heel = math.radians(_finite(initial_heel_deg, "--initial-heel-deg")) if initial_heel_deg is not None else sim.initial_heel
    ds = simulate_roll(_model(study, excitation), duration, heel, sim.initial_rate, sim.samples)
    if out:
        write_result(ds, out, "roll_history")
    roll_deg = [math.degrees(x) for x in ds["roll_angle"].values]
    _emit({"status": ds.attrs["status"], "message": ds.attrs["message"], "capsize_time": ds.attrs["capsize_time"],
           "max_abs_roll_deg": max(abs(x) for x in roll_deg), "final_time": float(ds["time"][-1]),
           "out": str(out) if out else None}, as_json)


@roll.command("steady")
@file_argument
@preset_option
@excitation_option
@json_option
def roll_steady(file, preset, excitation, as_json):
    """Steady periodic roll and its Floquet multipliers (variational equation, Appendix 1).

    Also the seed's approximation eq. 14 for a cubic GZ.
    """
    from shiproll.studies.roll import steady_roll

    study = _study_file(file, preset)
    _emit(steady_roll(_model(study, excitation)).summary(), as_json)


angle_unit_option = click.option("--angle-unit", type=click.Choice(["deg", "rad"]), default="deg", show_default=True,
                                 help="Unit of the angle columns of the CSV.")


def _tank_input(file, preset):
    """A tank from a study file's [tank] (with its [ship], if any) or a bundled tank preset."""
    from shiproll.descriptions.presets import tank_preset

    if (file is None) == (preset is None):
        raise ShiprollInputError(f"give exactly one of FILE or --preset, received {'both' if file else 'neither'}")
    if preset is not None:
        return tank_preset(preset), None
    study = load_study(file)
    return study.require("tank"), study.ship


def _frequencies(spec, flag="--frequencies"):
    """'start:stop:count' [rad/s] -> array."""
    import numpy as np

    try:
        start, stop, count = spec.split(":")
        start, stop, count = float(start), float(stop), int(count)
    except ValueError:
        raise ShiprollInputError(f"{flag}: expected START:STOP:COUNT in rad/s, received {spec!r}") from None
    if not (math.isfinite(start) and math.isfinite(stop) and 0 < start < stop and count >= 2):
        raise ShiprollInputError(f"{flag}: expected 0 < START < STOP and COUNT >= 2, received {spec!r}")
    return np.linspace(start, stop, count)


@cli.group()
def tank():
    """U-tube anti-roll tanks (seed 001, Lloyd's linear model; seed 000's formulation)."""


tank_preset_option = click.option("--preset", help="A bundled tank: omae2011, neves2007-1 ... neves2007-5.")


@tank.command("info")
@file_argument
@tank_preset_option
@click.option("--formulation", type=click.Choice(["lloyd", "neves2007"]), help="Override the file's formulation.")
@json_option
def tank_info_command(file, preset, formulation, as_json):
    """Coefficients and design numbers: natural frequency, fluid mass, damping, GM loss.

    FILE is a study file with a [tank] section (and a [ship] section for the mass fraction and the
    free-surface loss of GM). Both formulations' natural frequencies are printed.
    """
    from dataclasses import replace

    from shiproll.studies.tank import tank_info

    utank, ship = _tank_input(file, preset)
    if formulation:
        utank = replace(utank, formulation=formulation)
    _emit(tank_info(utank, ship), as_json)


@tank.command("response")
@file_argument
@tank_preset_option
@click.option("--frequencies", default="0.1:3.2:311", show_default=True, help="START:STOP:COUNT [rad/s].")
@json_option
@out_option()
def tank_response_command(file, preset, frequencies, as_json, out):
    """Tank angle and moment per unit prescribed roll over frequency (seed 001 eqs. 7-12)."""
    import numpy as np

    from shiproll.studies.tank import tank_response

    utank, _ = _tank_input(file, preset)
    out = check_out_path(out) if out else None
    ds = tank_response(utank, _frequencies(frequencies))
    if out:
        write_result(ds, out, "tank_response")
    i = int(np.argmax(ds["moment_ratio"].values))
    _emit({"natural_frequency": ds.attrs["natural_frequency"], "peak_moment_ratio": float(ds["moment_ratio"][i]),
           "peak_frequency": float(ds["frequency"][i]), "out": str(out) if out else None}, as_json)


def _ship_and_tank(file, preset):
    study = _study_file(file, preset)
    return study.require("ship"), study.require("tank"), study


@tank.command("rao")
@file_argument
@click.option("--preset", help="A bundled ship + tank study (e.g. 'trawler-tank').")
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
    out = check_out_path(out) if out else None
    w4 = ship.natural_frequency
    w = _frequencies(frequencies) if frequencies else np.linspace(0.3 * w4, 2.5 * w4, 600)
    ds = roll_rao(ship, utank, w)
    if out:
        write_result(ds, out, "roll_rao")
    summary = {"peak_roll_reduction": ds.attrs["peak_roll_reduction"], "tuning_ratio": ds.attrs["tuning_ratio"],
               "fluid_mass_fraction": ds.attrs["fluid_mass_fraction"],
               "peak_roll_rao_without_tank": float(ds["roll_rao_without_tank"].max()),
               "peak_roll_rao_with_tank": float(ds["roll_rao_with_tank"].max()), "out": str(out) if out else None}
    if time_domain:
        waves = study.require("waves").wave
        slope = waves.slope_amplitude
        td = roll_time_domain(ship, utank, w4, slope, duration=80 * 2 * math.pi / w4)
        fd = roll_rao(ship, utank, np.array([w4]))
        summary.update(time_domain_roll_amplitude=td.attrs["roll_amplitude"],
                       frequency_domain_roll_amplitude=float(fd["roll_rao_with_tank"][0]) * slope,
                       time_domain_status=td.attrs["status"])
    _emit(summary, as_json)


@tank.command("tuning")
@file_argument
@click.option("--preset", help="A bundled ship + tank study (e.g. 'trawler-tank').")
@click.option("--tuning", default="0.7:1.5:17", show_default=True, help="w_t/w4 as START:STOP:COUNT.")
@click.option("--mass", default="0.005:0.05:10", show_default=True, help="fluid mass / displacement as START:STOP:COUNT.")
@json_option
@out_option()
def tank_tuning_command(file, preset, tuning, mass, as_json, out):
    """Roll reduction against tank tuning and fluid-mass ratio (the tank is resized at each point)."""
    from shiproll.studies.tank import tuning_study

    ship, utank, _ = _ship_and_tank(file, preset)
    out = check_out_path(out) if out else None
    ds = tuning_study(ship, utank, _frequencies(tuning, "--tuning"), _frequencies(mass, "--mass"))
    if out:
        write_result(ds, out, "tank_tuning")
    best = ds["peak_roll_reduction"].fillna(-1e9).argmax(...)
    _emit({"best_peak_roll_reduction": float(ds["peak_roll_reduction"].max()),
           "best_tuning_ratio": float(ds["tuning_ratio"][best["tuning_ratio"]]),
           "best_mass_ratio": float(ds["mass_ratio"][best["mass_ratio"]]), "out": str(out) if out else None}, as_json)


@cli.command(short_help="Free-decay analysis of a tank or roll record (seed 001, Fig. 6).")
@click.argument("file", type=click.Path(path_type=Path))
@angle_unit_option
@click.option("--amplitude", type=FLOAT, help="Amplitude for the equivalent damping, in --angle-unit (default: the first).")
@click.option("--cubic", is_flag=True, help="Fit a cubic damping term as well.")
@click.option("--no-ode-fit", is_flag=True, help="Skip the second method (direct least-squares fit of the ODE).")
@json_option
@click.option("--plot", type=click.Path(path_type=Path), help="Write a PNG of the record and the decrement fit.")
def decay(file, angle_unit, amplitude, cubic, no_ode_fit, as_json, plot):
    """Free-decay analysis of a tank or roll record (seed 001 eqs. 13-17, Fig. 6).

    FILE is a CSV with a header and columns 'time' [s] and 'angle'. Prints the natural
    frequency, p1 [1/s], p2 [1/rad] of x'' + p1 x' + p2 x'|x'| + w^2 x = 0, the equivalent linear
    damping ratio and standard errors, and the direct ODE fit beside them.
    """
    from shiproll.descriptions.files import read_columns
    from shiproll.studies.model_tests import analyse_decay

    if plot is not None and Path(plot).suffix.lower() != ".png":
        raise ShiprollInputError(f"--plot: expected a .png file, received {str(plot)!r}")
    cols = read_columns(file, ("time", "angle"))
    scale = 1.0 if angle_unit == "rad" else math.pi / 180
    amp = None if amplitude is None else _positive(amplitude, "--amplitude") * scale
    result = analyse_decay(cols["time"], cols["angle"] * scale, str(file), amp, cubic, not no_ode_fit)
    if plot:
        from shiproll.interfaces import figures

        figures.decay_analysis(cols["time"], cols["angle"] * scale, result, angle_unit, plot)
    _emit(result.summary(angle_unit), as_json)


@cli.command(short_help="Forced-oscillation analysis: first harmonics, tables, fluid moment.")
@click.argument("files", nargs=-1, required=True, type=click.Path(path_type=Path))
@angle_unit_option
@click.option("--empty", "empty_files", multiple=True, type=click.Path(path_type=Path),
              help="Empty-tank records (repeatable), matched to FILES by frequency and amplitude.")
@click.option("--tank-preset", help="Tank for the frozen-fluid part (with --empty).")
@click.option("--tank", "tank_file", type=click.Path(path_type=Path), help="Study file with the [tank] (with --empty).")
@json_option
@out_option(".nc or .csv")
def forced(files, angle_unit, empty_files, tank_preset, tank_file, as_json, out):
    """Forced-oscillation analysis: first harmonics on whole periods (seed 001 Tables A.1-A.3).

    Each FILE is a CSV with columns 'time' [s], 'motion' (imposed angle) and 'moment' [N m].
    Prints frequency [rad/s], amplitude_ratio [N m/rad] and phase_deg (moment A sin(w t + alpha)
    against motion phi0 sin(w t); a lag is negative). Several FILES make a table. With --empty and
    a tank, the fluid moment = total - empty - frozen fluid (rigid-body fluid: m g z_G + I w^2).
    """
    from shiproll.descriptions.files import read_columns
    from shiproll.studies.model_tests import analyse_forced, forced_table

    scale = 1.0 if angle_unit == "rad" else math.pi / 180
    out = check_out_path(out) if out else None

    def analyse(path):
        cols = read_columns(path, ("time", "motion", "moment"))
        return {"file": str(path), **analyse_forced(cols["time"], cols["motion"] * scale, cols["moment"], str(path))}

    records = [analyse(p) for p in files]
    empties = [analyse(p) for p in empty_files]
    utank = None
    if empties:
        if (tank_preset is None) == (tank_file is None):
            raise ShiprollInputError("--empty needs exactly one of --tank-preset, --tank for the frozen-fluid part")
        utank = _tank_input(tank_file, tank_preset)[0]
    ds = forced_table(records, empties, utank)
    if out:
        write_result(ds, out)
    if len(records) == 1 and not empties:
        _emit(records[0], as_json)
    else:
        _emit({"records": [{k: ds[k].values[i].item() for k in ds.data_vars} for i in range(ds.sizes["record"])]}, as_json)


@cli.command()
@click.argument("case", type=click.Choice(["omae2011"]))
@json_option
@click.option("--out", "out_dir", type=click.Path(path_type=Path), help="Folder for the table (CSV, NetCDF) and the figure.")
def validate(case, as_json, out_dir):
    """Theory against published measurements: the CEHIPAR U-tank of seed 001 (Fig. 7, Tables A.1-A.3)."""
    from shiproll.descriptions.presets import tank_preset
    from shiproll.studies.model_tests import omae2011_tables, validate_tank

    ds = validate_tank(tank_preset("omae2011"), omae2011_tables())
    if out_dir is not None:
        from shiproll.interfaces import figures
        from shiproll.interfaces.output import write_csv, write_netcdf

        out_dir = Path(out_dir)
        out_dir.mkdir(parents=True, exist_ok=True)
        write_netcdf(ds, out_dir / "omae2011_validation.nc")
        write_csv(ds[["measured_fluid_rao", "measured_fluid_phase", "theory_fluid_rao", "theory_fluid_phase",
                      "rao_error", "phase_error"]], out_dir / "omae2011_validation.csv")
        figures.tank_validation(ds, out_dir / "omae2011_fig7.png")
    summary = {
        "measurements": ds.attrs["measurements"], "identical_tables": ds.attrs["identical_tables"],
        "fitted_duct_height_above_roll_axis": ds.attrs["fitted_duct_height_above_roll_axis"],
        "by_amplitude": {f"{a:g}": {"rms_rao_error": float(ds["rms_rao_error"].sel(amplitude=a)),
                                    "max_rao_error": float(ds["max_rao_error"].sel(amplitude=a)),
                                    "rms_phase_error_deg": float(ds["rms_phase_error"].sel(amplitude=a)),
                                    "peak_ratio_measured_to_theory": float(ds["peak_ratio"].sel(amplitude=a))}
                         for a in ds["amplitude"].values},
    }
    if as_json:
        _emit(summary, True)
        return
    click.echo(f"{ds.attrs['measurements']}; identical tables: {ds.attrs['identical_tables']}")
    click.echo(f"roll axis fitted at {-ds.attrs['fitted_duct_height_above_roll_axis']:.3f} m above the duct (not given in seed 001)")
    click.echo(f"{'amp':>4} {'freq':>5} {'meas RAO':>9} {'theory':>9} {'err/peak':>8} {'meas ph':>8} {'theory':>8}")
    for a in ds["amplitude"].values:
        sub = ds.sel(amplitude=a)
        for j, w in enumerate(ds["frequency"].values):
            click.echo(f"{a:4g} {w:5.2f} {sub.measured_fluid_rao.values[j]:9.1f} {sub.theory_fluid_rao.values[j]:9.1f} "
                       f"{sub.rao_error.values[j]:8.3f} {sub.measured_fluid_phase.values[j]:8.1f} {sub.theory_fluid_phase.values[j]:8.1f}")
        click.echo(f"     RMS error/peak {float(sub.rms_rao_error):.3f}, RMS phase error {float(sub.rms_phase_error):.1f} deg, "
                   f"measured/theory peak {float(sub.peak_ratio):.2f}")


@cli.group()
def hull():
    """Hull form to restoring: hydrostatics, GZ and GM in calm water and on waves, restoring coefficients."""


def _hull_input(file, preset):
    """Offsets from a CSV or a [hull] TOML file (whose loading then fills the missing flags), or a preset."""
    from shiproll.descriptions.hull import hull_loading_from_mapping, read_offsets
    from shiproll.descriptions.presets import hull_preset

    if (file is None) == (preset is None):
        raise ShiprollInputError(f"give exactly one of FILE or --preset, received {'both' if file else 'neither'}")
    if preset:
        return hull_preset(preset), None
    if Path(file).suffix.lower() in (".stl", ".obj", ".ply", ".off"):
        from shiproll.models.mesh_hydrostatics import MeshGeometry

        return MeshGeometry.from_file(file), None
    if Path(file).suffix.lower() == ".toml":
        from shiproll.descriptions.files import read_toml

        data = read_toml(file)
        if "hull" not in data:
            raise ShiprollInputError(f"{file}: missing section [hull]")
        loading = hull_loading_from_mapping(data["hull"], f"{file} [hull]", Path(file).parent, hull_preset)
        return loading.offsets, loading
    return read_offsets(file), None


def _loaded_hull(file, preset, draft, displacement, kg, trim_deg=None):
    """Offsets and loading: flags first, then the file's [hull] loading. Returns the trim [rad] too
    when ``trim_deg`` is passed (``False`` to leave it out)."""
    offsets, loading = _hull_input(file, preset)
    if trim_deg is False and loading is not None and loading.trim:
        raise ShiprollInputError(f"{file}: trim_deg: this command works at an even keel, received "
                                 f"{math.degrees(loading.trim):g} deg")
    if trim_deg is not False:
        trim = math.radians(_finite(trim_deg, "--trim-deg")) if trim_deg is not None else (loading.trim if loading else 0.0)
    if loading is not None and draft is None and displacement is None:
        draft, displacement = loading.draft, loading.displacement
    if kg is None:
        if loading is None:
            raise ShiprollInputError("--kg: the height of G above the baseline [m] is needed")
        kg = loading.kg
    if trim_deg is not False:
        return offsets, draft, displacement, _finite(kg, "--kg"), trim
    return offsets, draft, displacement, _finite(kg, "--kg")


hull_options = [
    click.argument("file", required=False, type=click.Path(path_type=Path)),
    click.option("--preset", help="A bundled hull: box, wigley, trawler (its loading: the trawler-hull file)."),
    click.option("--draft", type=FLOAT, help="Draft [m] (or give --displacement)."),
    click.option("--displacement", type=FLOAT, help="Mass displacement [kg] (or give --draft)."),
    click.option("--kg", type=FLOAT, help="Height of G above the baseline [m] (default: the [hull] file's)."),
    click.option("--density", type=FLOAT, default=1025.0, show_default=True, help="Water density [kg/m^3]."),
    click.option("--trim-deg", type=FLOAT, help="Static trim [deg, bow down] (default: the [hull] file's, else 0)."),
]


def _with_hull_options(fn):
    for option in reversed(hull_options):
        fn = option(fn)
    return fn


@hull.command("info")
@_with_hull_options
@json_option
def hull_info(file, preset, draft, displacement, kg, density, trim_deg, as_json):
    """Calm-water hydrostatics: volume, KB, BM, GM, waterplane area and centres.

    FILE is an offsets CSV with a header x,z,y (station from the aft perpendicular, height above
    the baseline, half-breadth; each section bottom to top), a [hull] TOML file, or a closed
    triangulated mesh (.stl, .obj, .ply; needs the 'mesh' extra) in the same axes.
    """
    from shiproll.studies.hull import hydrostatics

    offsets, draft, displacement, kg, trim = _loaded_hull(file, preset, draft, displacement, kg, trim_deg)
    _positive(density, "--density")
    _emit(hydrostatics(offsets, kg, draft, displacement, density, trim), as_json)


@hull.command("gz")
@_with_hull_options
@click.option("--angles", default="0:80:1", show_default=True, help="Heel angles START:STOP:STEP [deg].")
@click.option("--free-trim", is_flag=True, help="Balance trim as well as sinkage at each heel.")
@click.option("--wave-length", type=FLOAT, help="On a regular wave of this length [m] (heave and pitch balanced).")
@click.option("--wave-height", type=FLOAT, help="Crest-to-trough wave height [m] (with --wave-length).")
@click.option("--crest-x", type=FLOAT, help="Crest position from the aft perpendicular [m]; default amidships.")
@json_option
@out_option()
def hull_gz(file, preset, draft, displacement, kg, density, trim_deg, angles, free_trim, wave_length, wave_height, crest_x,
            as_json, out):
    """GZ curve to large heel, sinkage (and trim) balanced at each angle; in calm water or on a wave."""
    import numpy as np

    from shiproll.studies.hull import gz_curve

    try:
        start, stop, step = (float(v) for v in angles.split(":"))
    except ValueError:
        raise ShiprollInputError(f"--angles: expected START:STOP:STEP in degrees, received {angles!r}") from None
    if not (step > 0 and stop >= start and math.isfinite(start + stop + step)):
        raise ShiprollInputError(f"--angles: expected STEP > 0 and STOP >= START, received {angles!r}")
    offsets, draft, displacement, kg, trim = _loaded_hull(file, preset, draft, displacement, kg, trim_deg)
    out = check_out_path(out) if out else None
    wave = _wave_profile(offsets, wave_length, wave_height, crest_x)
    ds = gz_curve(offsets, kg, np.arange(start, stop + 0.5 * step, step), draft, displacement,
                  _positive(density, "--density"), free_trim, wave, trim)
    if out:
        write_result(ds, out, "gz_curve")
    _emit({"heel_deg": ds["heel"].values.tolist(), "gz": ds["gz"].values.tolist(), "gm": ds.attrs["gm"],
           "angle_of_vanishing_stability": ds.attrs["angle_of_vanishing_stability"], "max_gz": ds.attrs["max_gz"],
           "heel_at_max_gz": ds.attrs["heel_at_max_gz"], "problems": ds.attrs["problems"],
           "out": str(out) if out else None}, as_json)


def _no_trim(trim_deg, command):
    if trim_deg not in (None, 0.0):
        raise ShiprollInputError(f"--trim-deg: 'hull {command}' works at the loading's even keel (heave and pitch "
                                 f"are its own variables); received {trim_deg}")


def _wave_profile(offsets, wave_length, wave_height, crest_x):
    from shiproll.studies.hull import WaveProfile

    if wave_length is None and wave_height is None:
        return None
    if wave_length is None or wave_height is None:
        raise ShiprollInputError("give both --wave-length and --wave-height, or neither")
    if not hasattr(offsets, "stations"):
        raise ShiprollInputError("waves need the offsets path (the mesh path is calm water only)")
    crest = offsets.stations[0] + offsets.length / 2 if crest_x is None else _finite(crest_x, "--crest-x")
    return WaveProfile(_positive(wave_length, "--wave-length"), _nonnegative(wave_height, "--wave-height"), crest)


@hull.command("gm-wave")
@_with_hull_options
@click.option("--wave-length", type=FLOAT, required=True, help="Wave length [m].")
@click.option("--wave-height", type=FLOAT, required=True, help="Crest-to-trough height [m].")
@click.option("--positions", type=int, default=24, show_default=True, help="Crest positions over one wave length.")
@click.option("--smith", is_flag=True, help="Apply the simplified Smith correction (pressure decay with depth).")
@json_option
@out_option()
def hull_gm_wave(file, preset, draft, displacement, kg, density, trim_deg, wave_length, wave_height, positions, smith, as_json, out):
    """GM along a wave passage (heave and pitch balanced at each crest position): dGM for the Mathieu studies."""
    from shiproll.studies.hull import gm_along_wave

    offsets, draft, displacement, kg = _loaded_hull(file, preset, draft, displacement, kg, False)
    _no_trim(trim_deg, "gm-wave")
    out = check_out_path(out) if out else None
    if positions < 2:
        raise ShiprollInputError(f"--positions: expected at least 2, received {positions}")
    ds = gm_along_wave(offsets, kg, _positive(wave_length, "--wave-length"),
                       _nonnegative(wave_height, "--wave-height"), positions, draft, displacement, _positive(density, "--density"),
                       smith)
    if out:
        write_result(ds, out, "gm_along_wave")
    _emit({k: ds.attrs[k] for k in ("gm_calm", "gm_mean", "gm_max", "gm_min", "delta_gm")} |
          {"crest_x": ds["crest_x"].values.tolist(), "gm": ds["gm"].values.tolist(), "out": str(out) if out else None}, as_json)


@hull.command("mesh")
@click.argument("file", required=False, type=click.Path(path_type=Path))
@click.option("--preset", help="A bundled hull: box, wigley, trawler.")
@click.option("--girth-points", type=int, default=48, show_default=True, help="Points per half-section.")
@click.option("--out", type=click.Path(path_type=Path), required=True, help="The mesh file to write (.stl).")
def hull_mesh(file, preset, girth_points, out):
    """Write the closed triangulated surface of an offsets hull (STL), e.g. for the mesh path or BEM."""
    from shiproll.descriptions.hull import mesh_from_offsets
    from shiproll.models.mesh_hydrostatics import MeshGeometry

    if Path(out).suffix.lower() != ".stl":
        raise ShiprollInputError(f"--out: expected a .stl file, received {str(out)!r}")
    offsets, _ = _hull_input(file, preset)
    if not hasattr(offsets, "sections"):
        raise ShiprollInputError("hull mesh needs offsets (CSV, [hull] TOML or preset), not a mesh")
    geom = MeshGeometry(*mesh_from_offsets(offsets, girth_points), name=offsets.name)
    geom.mesh.export(out)
    click.echo(f"wrote {out}: {len(geom.mesh.faces)} triangles, volume {geom.mesh.volume:.4g} m^3")


@hull.command("hydrodynamics")
@_with_hull_options
@click.option("--frequencies", default="0.3:2.5:23", show_default=True, help="START:STOP:COUNT [rad/s].")
@click.option("--panel-size", type=FLOAT, default=0.7, show_default=True, help="Largest panel length [m].")
@click.option("--cache", "cache_dir", type=click.Path(path_type=Path), help="Cache folder (default $SHIPROLL_CACHE or ~/.cache/shiproll).")
@click.option("--precomputed", is_flag=True, help="Show the bundled trawler-like ship's values (no BEM run).")
@click.option("--table", "table_file", type=click.Path(path_type=Path), help="A TOML file with a user's [hydrodynamics] table.")
@click.option("--at", "at_frequency", type=FLOAT, help="Print the coefficients interpolated at this frequency [rad/s].")
@json_option
@click.option("--out", type=click.Path(path_type=Path), help="Write the table (.nc or .csv).")
def hull_hydrodynamics(file, preset, draft, displacement, kg, density, trim_deg, frequencies, panel_size, cache_dir, precomputed,
                       table_file, at_frequency, as_json, out):
    """Added mass and radiation damping in heave, roll and pitch: a user's table (--table), the
    bundled trawler values (--precomputed), or computed by Capytaine's BEM (extra 'bem')."""
    from shiproll.studies.hydrodynamics import (
        capytaine_coefficients,
        coefficients_at,
        precomputed_trawler,
        user_coefficients,
    )

    out = check_out_path(out) if out else None
    if precomputed and table_file:
        raise ShiprollInputError("give at most one of --precomputed, --table")
    if table_file is not None:
        from shiproll.descriptions.files import read_toml

        data = read_toml(table_file)
        if "hydrodynamics" not in data:
            raise ShiprollInputError(f"{table_file}: missing section [hydrodynamics]")
        ds = user_coefficients(data["hydrodynamics"], f"{table_file} [hydrodynamics]")
    elif precomputed:
        ds = precomputed_trawler()
    else:
        offsets, draft, displacement, kg = _loaded_hull(file, preset, draft, displacement, kg, False)
        _no_trim(trim_deg, "hydrodynamics")
        if not hasattr(offsets, "sections"):
            raise ShiprollInputError("hydrodynamics needs offsets (CSV, [hull] TOML or preset)")
        ds = capytaine_coefficients(offsets, kg, _frequencies(frequencies), draft, displacement,
                                    _positive(density, "--density"), _positive(panel_size, "--panel-size"), cache_dir)
    if out:
        write_result(ds, out)
    summary = {"source": ds.attrs.get("source"), "frequencies": ds["frequency"].values.tolist(), "out": str(out) if out else None}
    w = _positive(at_frequency, "--at") if at_frequency is not None else float(ds["frequency"].values[len(ds["frequency"]) // 2])
    summary["at_frequency"] = w
    summary["coefficients"] = coefficients_at(ds, w)
    _emit(summary, as_json)


@hull.command("coefficients")
@_with_hull_options
@click.option("--wave-length", type=FLOAT, help="Wave length [m] for the wave-passage terms.")
@click.option("--wave-amplitude", type=FLOAT, default=0.0, show_default=True, help="Wave amplitude A_w [m].")
@click.option("--heave-range", type=FLOAT, default=0.3, show_default=True, help="|z| range of the fit [m].")
@click.option("--roll-range-deg", type=FLOAT, default=30.0, show_default=True, help="|phi| range of the fit [deg].")
@click.option("--pitch-range-deg", type=FLOAT, default=2.0, show_default=True, help="|theta| range of the fit [deg].")
@json_option
@click.option("--out", type=click.Path(path_type=Path), help="Write the coefficients as TOML (.toml) or NetCDF (.nc).")
@click.option("--plot", type=click.Path(path_type=Path), help="PNG of the exact restoring against the cubic model.")
def hull_coefficients(file, preset, draft, displacement, kg, density, trim_deg, wave_length, wave_amplitude, heave_range,
                      roll_range_deg, pitch_range_deg, as_json, out, plot):
    """Third-order heave/roll/pitch restoring coefficients and wave-passage terms, fitted to the exact
    hydrostatic restoring of the hull (PHYSICS.md section 7), with the fit error and its growth with roll range."""
    from shiproll.models.restoring import HydrostaticRestoring
    from shiproll.studies.coefficients import (
        coefficients_toml,
        fit_restoring,
        floating_hull,
        froude_krylov_excitation,
        model_against_exact,
        validity_table,
    )

    if out is not None and Path(out).suffix.lower() not in (".toml", ".nc"):
        raise ShiprollInputError(f"--out: expected a .toml or .nc file, received {str(out)!r}")
    if plot is not None and Path(plot).suffix.lower() != ".png":
        raise ShiprollInputError(f"--plot: expected a .png file, received {str(plot)!r}")
    offsets, draft, displacement, kg = _loaded_hull(file, preset, draft, displacement, kg, False)
    _no_trim(trim_deg, "coefficients")
    if (wave_amplitude > 0) != (wave_length is not None):
        raise ShiprollInputError("give --wave-length with a --wave-amplitude > 0, or neither")
    restoring = HydrostaticRestoring(floating_hull(offsets, kg, draft, displacement, _positive(density, "--density")))
    ranges = (_positive(heave_range, "--heave-range"), math.radians(_positive(roll_range_deg, "--roll-range-deg")),
              math.radians(_positive(pitch_range_deg, "--pitch-range-deg")))
    ds = fit_restoring(restoring, *ranges, wave_length=wave_length, amplitude=_nonnegative(wave_amplitude, "--wave-amplitude"))
    table = validity_table(restoring, ranges[0], ranges[2])
    if plot is not None:
        from shiproll.interfaces import figures

        figures.restoring_fit(model_against_exact(restoring, ds, *ranges), plot)
    if out is not None:
        if Path(out).suffix.lower() == ".toml":
            Path(out).write_text(coefficients_toml(ds))
        else:
            from shiproll.interfaces.output import write_netcdf

            write_netcdf(ds, out)
    summary = {k: float(v) for k, v in ds.data_vars.items()}
    summary["validity_by_roll_range_deg"] = {f"{r:g}": {f: float(table[f"max_error_{f}"].sel(roll_range=r)) for f in ("Z", "K", "M")}
                                             for r in table["roll_range"].values}
    if wave_length is not None:
        summary["froude_krylov_per_unit_amplitude"] = froude_krylov_excitation(restoring, wave_length)
    summary["out"] = str(out) if out else None
    _emit(summary, as_json)


def _progress_factory():
    """A context-manager factory giving a progress(done, total) callback drawn on stderr."""

    class _Bar:
        def __init__(self, label="working"):
            self.label, self.bar, self.done = label, None, 0

        def __enter__(self):
            return self

        def __call__(self, done, total):
            if self.bar is None:
                self.bar = click.progressbar(length=total, label=self.label, file=sys.stderr)
                self.bar.__enter__()
            self.bar.update(done - self.done)
            self.done = done

        def __exit__(self, *exc):
            if self.bar is not None:
                self.bar.__exit__(*exc)
            self.bar, self.done = None, 0

    return _Bar


def main(argv=None):
    """Entry point: one-line errors with exit code 2, no tracebacks for user mistakes."""
    try:
        cli.main(args=argv, prog_name="shiproll", standalone_mode=False)
    except click.exceptions.Exit as exc:
        return exc.exit_code
    except click.exceptions.Abort:
        click.echo("shiproll: aborted", err=True)
        return 1
    except click.ClickException as exc:
        context = f" ({exc.ctx.command_path})" if getattr(exc, "ctx", None) else ""
        click.echo(f"shiproll: error{context}: {exc.format_message()}", err=True)
        return 2
    except ShiprollInputError as exc:
        click.echo(f"shiproll: error: {exc}", err=True)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
