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
    stability of its steady response, linear stability of the equations of motion. SI units and
    radians inside; degrees and knots only where a flag or key says so.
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


@cli.group()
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
