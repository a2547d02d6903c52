"""CLI: decay and forced-oscillation test analysis, and validation against the CEHIPAR data."""

import math
from pathlib import Path

import click

from shiproll.errors import ShiprollInputError, warn
from shiproll.descriptions.presets import SHIP_TANK, TANK
from shiproll.interfaces.cli._common import (
    FLOAT,
    INPUT_FILE,
    _write_out,
    _emit,
    _positive,
    json_option,
    out_option,
    outputs_ready,
    preset_option_for,
    cli,
)
from shiproll.interfaces.cli.tank import _tank_input
from shiproll.interfaces.summary import dataset_summary, units_of


angle_unit_option = click.option(
    "--angle-unit", type=click.Choice(["deg", "rad"]),
    help="Unit of the angle column of the CSV. Default: the unit in its header ('roll_angle [rad]', as shiproll "
         "writes them), else deg; a value that contradicts the header is an error.")
time_column_option = click.option("--time-column", default="time", show_default=True,
                                  help="Header of the time column [s] (with or without its unit in brackets).")

_ANGLE_SCALES = {"rad": 1.0, "deg": math.pi / 180.0}
_MOMENT_UNITS = ("N m", "N*m", "N.m", "Nm", "N·m")


def _read_record(path, columns: dict, angle: str, angle_unit):
    """The record's columns ({flag: header}) and the angle column's unit.

    Units come from the headers where they carry one: the time column must be [s], a moment
    [N m]; the angle column [rad] or [deg], and an explicit --angle-unit must agree with it.
    Returns (arrays by flag, angle unit, scale to radians).
    """
    from shiproll.descriptions.files import read_columns

    names = list(columns.values())
    if len(set(names)) < len(names):
        given = ", ".join(f"{flag} {name}" for flag, name in columns.items())
        raise ShiprollInputError(f"{path}: expected a different column for each of {', '.join(columns)}, received {given}")
    cols = read_columns(path, tuple(names), {name: flag for flag, name in columns.items()})
    out = {flag: cols[name] for flag, name in columns.items()}
    for flag, name in columns.items():
        unit, header = cols.units[name], cols.headers[name]
        if unit is None:
            continue
        if flag == "--time-column" and unit != "s":
            raise ShiprollInputError(f"{path}: column {header!r} ({flag}): expected a time in [s], received [{unit}]")
        if flag == "--moment-column" and unit not in _MOMENT_UNITS:
            raise ShiprollInputError(f"{path}: column {header!r} ({flag}): expected a moment in [N m], received [{unit}]")
    header_unit, header = cols.units[columns[angle]], cols.headers[columns[angle]]
    if header_unit is not None and header_unit not in _ANGLE_SCALES:
        raise ShiprollInputError(f"{path}: column {header!r} ({angle}): expected an angle in [rad] or [deg], "
                                 f"received [{header_unit}]")
    if header_unit is not None and angle_unit is not None and angle_unit != header_unit:
        raise ShiprollInputError(f"--angle-unit: {angle_unit} contradicts the header {header!r} of {path} "
                                 f"([{header_unit}]); give --angle-unit {header_unit} or leave it out")
    unit = header_unit or angle_unit or "deg"
    if header_unit is None and angle_unit is None:
        _warn_if_radians(out[angle], header, angle, path)
    return out, unit, _ANGLE_SCALES[unit]


RADIAN_LIKE_DEGREES = 1.0  # a record that never reaches 1 deg is more likely in radians (57 deg)


def _warn_if_radians(angle, header, flag, path):
    """A record read in degrees by default (no unit in its header, no --angle-unit) whose angles all
    stay under 1: a test of less than a degree, or a record in radians (up to 57 deg)?"""
    import numpy as np

    largest = float(np.max(np.abs(angle))) if angle.size else 0.0
    if 0 < largest < RADIAN_LIKE_DEGREES:
        warn(f"{path}: column {header!r} ({flag}) is read in degrees (no unit in its header, no --angle-unit) and stays "
             f"within {largest:.3g} deg; if the record is in radians ({math.degrees(largest):.3g} deg), give --angle-unit "
             f"rad or write the unit in the header ('{header} [rad]')")


_DECAY_ESTIMATES = ("damped_frequency", "natural_frequency", "p1", "p2", "p3", "equivalent_damping_ratio")
_ODE_KEYS = ("natural_frequency", "p1", "p2", "p3")


def decay_summary(ds, angle_unit: str) -> dict:
    """The printed summary of :func:`shiproll.studies.model_tests.analyse_decay`'s Dataset.

    Each estimate with ``<name>_standard_error`` (and the short alias ``<name>_se``); the
    amplitude in ``angle_unit``; the ODE fit and the relative differences of the two methods.
    """
    names = [n for est in _DECAY_ESTIMATES for n in (est, f"{est}_standard_error") if n in ds]
    out = dataset_summary(ds, variables=names, attrs=["source", "natural_frequency_method", "baseline_method"])
    for est in _DECAY_ESTIMATES:
        out.setdefault(est, None)
        out[f"{est}_se"] = out.setdefault(f"{est}_standard_error", None)
    scale = 1.0 if angle_unit == "rad" else math.pi / 180.0
    out["amplitude"] = float(ds["amplitude"]) / scale
    out["amplitude_unit"] = angle_unit
    out["extrema"] = int(ds.sizes["extremum"])
    ode = [k for k in _ODE_KEYS if f"ode_{k}" in ds]
    out["ode_fit"] = {}
    if ode:
        out["ode_fit"] = {k: v for k, v in zip(ode, dataset_summary(ds, variables=[f"ode_{k}" for k in ode], attrs=[]).values())}
        out["ode_fit"]["rms_residual"] = float(ds["ode_rms_residual"])
        out["ode_fit"]["converged"] = ds.attrs["ode_fit"] == "converged"
        out["methods_relative_difference"] = {k: float(ds[f"methods_relative_difference_{k}"]) for k in ode}
    out["units"] = units_of(ds, [n for n in _DECAY_ESTIMATES if n in ds])
    return out


@cli.command(short_help="Free-decay analysis of a tank or roll record (Ribeiro e Silva et al. 2011, Fig. 6).")
@click.argument("file", type=INPUT_FILE)
@time_column_option
@click.option("--angle-column",
              help="Header of the angle column (with or without its unit); default 'angle', or the one column named "
                   "*_angle (roll_angle in 'roll simulate --out' files).")
@angle_unit_option
@click.option("--amplitude", type=FLOAT, help="Amplitude for the equivalent damping, in the angle unit (default: the first).")
@click.option("--cubic", is_flag=True, help="Fit a cubic damping term p3 x'^3 as well.")
@click.option("--no-ode-fit", is_flag=True, help="Skip the second method (direct least-squares fit of the ODE).")
@json_option
@out_option(what="the analysis (analyse_decay; .png: the record and the decrement fit, as --plot)")
@click.option("--plot", type=click.Path(path_type=Path), help="Write a PNG of the record and the decrement fit.")
def decay(file, time_column, angle_column, angle_unit, amplitude, cubic, no_ode_fit, as_json, out, plot):
    """Free-decay analysis of a tank or roll record (Ribeiro e Silva et al. 2011, eqs. 13-17, Fig. 6).

    FILE is a CSV with a header and columns 'time' [s] and 'angle' (others chosen by --time-column
    and --angle-column; headers may carry their unit, 'time [s]', 'roll_angle [rad]', as shiproll's
    own CSV files do, and the angle unit is then taken from the header). Fits
    x'' + p1 x' + p2 x'|x'| [+ p3 x'^3] + w_n^2 x = 0 from the decrement per half cycle and prints
    damped_frequency (from the mean period of the record), natural_frequency (undamped, w_n of the
    fitted model with that mean period), p1 [1/s], p2 [1/rad] (p3 [s/rad^2] with --cubic), the
    equivalent linear damping ratio at --amplitude, standard errors, and the direct ODE fit
    beside them (docs/theory.md, section 7).
    """
    from shiproll.interfaces.output import check_out_path, write_result
    from shiproll.studies.model_tests import analyse_decay

    if angle_column is None:
        from shiproll.descriptions.files import column_names

        angles = [n for n in column_names(file) if n.endswith("_angle")]
        angle_column = angles[0] if "angle" not in column_names(file) and len(angles) == 1 else "angle"
    cols, angle_unit, scale = _read_record(file, {"--time-column": time_column, "--angle-column": angle_column},
                                           "--angle-column", angle_unit)
    t, angle = cols["--time-column"], cols["--angle-column"] * scale
    amp = None if amplitude is None else _positive(amplitude, "--amplitude") * scale
    outputs_ready()
    if plot is not None:
        check_out_path(plot, "--plot", (".png",))
    result = analyse_decay(t, angle, str(file), amp, cubic, not no_ode_fit)

    def figure(ds, path):
        from shiproll.interfaces import figures

        figures.decay_analysis(t, angle, ds, angle_unit, path)

    for path, flag in ((plot, "--plot"), (out, "--out")):
        if path is not None:
            write_result(result, path, figure, flag)
    summary = decay_summary(result, angle_unit)
    if as_json:
        _emit(summary, True)
        return
    # the text view: each estimate once (no _se aliases), with its unit; relative differences unitless
    units = {**summary["units"], **{f"{k}_standard_error": u for k, u in summary["units"].items()},
             "amplitude": angle_unit, "methods_relative_difference": {k: "1" for k in _ODE_KEYS},
             "ode_fit": {**{k: summary["units"].get(k, "1") for k in _ODE_KEYS}, "rms_residual": "rad"}}
    text = {k: v for k, v in summary.items() if not k.endswith("_se") and k not in ("units", "amplitude_unit")}
    _emit(text, False, units=units)


@cli.command(short_help="Forced-oscillation analysis: first harmonics, tables, fluid moment.")
@click.argument("files", nargs=-1, required=True, type=INPUT_FILE)
@time_column_option
@click.option("--motion-column", default="motion", show_default=True,
              help="Header of the imposed-angle column (with or without its unit).")
@click.option("--moment-column", default="moment", show_default=True,
              help="Header of the moment column [N m] (with or without its unit).")
@angle_unit_option
@click.option("--empty", "empty_files", multiple=True, type=INPUT_FILE,
              help="Empty-tank records (repeatable), matched to FILES by frequency and amplitude.")
@preset_option_for(TANK, SHIP_TANK, flag="--tank-preset", what="for the frozen-fluid part (with --empty)")
@click.option("--tank", "tank_file", type=INPUT_FILE, help="Study file with the [tank] (with --empty).")
@json_option
@out_option((".nc", ".csv"), "the table (forced_table)")
def forced(files, time_column, motion_column, moment_column, angle_unit, empty_files, tank_preset, tank_file, as_json, out):
    """Forced-oscillation analysis: first harmonics on whole periods (Ribeiro e Silva et al. 2011, Tables A.1-A.3).

    Each FILE is a CSV with columns 'time' [s], 'motion' (imposed angle) and 'moment' [N m] (others
    chosen by --time-column, --motion-column, --moment-column; headers may carry their unit, and the
    angle unit is then taken from the header).
    Prints frequency [rad/s], amplitude_ratio [N m/rad] and phase_deg (moment A sin(w t + alpha)
    against motion phi0 sin(w t); a lag is negative). Several FILES make a table. With --empty and
    a tank, the fluid moment = total - empty - frozen fluid (rigid-body fluid: m g z_G + I w^2).
    """
    from shiproll.studies.model_tests import analyse_forced, forced_table

    columns = {"--time-column": time_column, "--motion-column": motion_column, "--moment-column": moment_column}

    def analyse(path):
        cols, _, scale = _read_record(path, columns, "--motion-column", angle_unit)
        return analyse_forced(cols["--time-column"], cols["--motion-column"] * scale, cols["--moment-column"], str(path))

    records = [analyse(p) for p in files]
    empties = [analyse(p) for p in empty_files]
    utank = None
    if empties:
        if (tank_preset is None) == (tank_file is None):
            raise ShiprollInputError("--empty needs exactly one of --tank-preset, --tank for the frozen-fluid part")
        utank = _tank_input(tank_file, tank_preset, "--tank-preset", "--tank")[0]
    outputs_ready()
    ds = forced_table(records, empties, utank)
    _write_out(ds, out)
    if len(records) == 1 and not empties:
        summary = dataset_summary(records[0], attrs=[])
        _emit({"file": records[0].attrs["source"], **summary}, as_json)
    else:
        _emit({"records": [{k: ds[k].values[i].item() for k in ds.data_vars} for i in range(ds.sizes["record"])]}, as_json)


@cli.command(short_help="Linear tank theory against the CEHIPAR measurements (calibration + comparison).")
@click.argument("case", type=click.Choice(["omae2011"]))
@click.option("--free-damping", is_flag=True,
              help="Also fit the tank damping ratio (beside the decay-test 0.168) to the measured fluid moment.")
@json_option
@click.option("--out", "out_dir", type=click.Path(path_type=Path), metavar="DIR",
              help="Folder for the table (CSV, NetCDF) and the figure (created if its parent exists).")
def validate(case, free_damping, as_json, out_dir):
    """Linear U-tank theory against the CEHIPAR measurements (Ribeiro e Silva et al. 2011, Fig. 7,
    Tables A.1-A.3).

    The height of the rig's roll axis is not given in the paper: it is calibrated (fitted) to the
    5 deg measurements, so the 5 deg comparison is partly a calibration and the 10 and 15 deg ones
    are predictions. The height is also estimated from the points below the tank resonance alone
    (w < 0.6 w_t). With --free-damping the tank damping ratio is fitted as well: with the height at
    5 deg, alone at 10 and 15 deg (docs/theory.md, section 9).
    """
    from shiproll.descriptions.presets import tank_preset
    from shiproll.interfaces.output import check_out_dir
    from shiproll.studies.model_tests import omae2011_tables, validate_tank

    if out_dir is not None:
        check_out_dir(out_dir, "--out")
    ds = validate_tank(tank_preset("omae2011"), omae2011_tables(), free_damping=free_damping)
    if out_dir is not None:
        from shiproll.interfaces import figures
        from shiproll.interfaces.output import make_out_dir, write_csv, write_netcdf

        out_dir = make_out_dir(out_dir, "--out")
        write_netcdf(ds, out_dir / "omae2011_validation.nc")
        table = ["measured_fluid_rao", "measured_fluid_phase", "theory_fluid_rao", "theory_fluid_phase", "rao_error", "phase_error"]
        if free_damping:
            table += ["free_damping_theory_fluid_rao", "free_damping_theory_fluid_phase", "free_damping_rao_error"]
        write_csv(ds[table], out_dir / "omae2011_validation.csv")
        figures.tank_validation(ds, out_dir / "omae2011_fig7.png")
    heights = ["calibrated_duct_height_above_roll_axis", "low_frequency_duct_height_above_roll_axis", "decay_test_damping_ratio"]
    if free_damping:
        heights.append("free_damping_duct_height_above_roll_axis")
    summary = dataset_summary(ds, variables=heights, attrs=["measurements", "identical_tables", "comparison",
                                                            "low_frequency_points", "fitted_duct_height_above_roll_axis"]
                              + (["free_damping"] if free_damping else []))
    per_amplitude = {"rms_rao_error": "rms_rao_error", "max_rao_error": "max_rao_error",
                     "rms_phase_error_deg": "rms_phase_error", "peak_ratio_measured_to_theory": "peak_ratio"}
    if free_damping:
        per_amplitude |= {"fitted_damping_ratio": "fitted_damping_ratio", "free_damping_rms_rao_error": "free_damping_rms_rao_error"}
    summary["by_amplitude"] = {
        f"{a:g}": {"role": str(ds["role"].values[i]),
                   **{key: float(ds[name].values[i]) for key, name in per_amplitude.items()}}
        for i, a in enumerate(ds["amplitude"].values)}
    if as_json:
        _emit(summary, True)
        return
    click.echo(f"{ds.attrs['measurements']}; identical tables: {ds.attrs['identical_tables']}")
    click.echo(f"comparison: {ds.attrs['comparison']}")
    click.echo(f"roll axis calibrated at {-float(ds.calibrated_duct_height_above_roll_axis):.3f} m above the duct "
               f"(5 deg fit); from the low-frequency points alone ({ds.attrs['low_frequency_points']}): "
               f"{-float(ds.low_frequency_duct_height_above_roll_axis):.3f} m")
    if free_damping:
        click.echo(f"free damping: {ds.attrs['free_damping']}; roll axis {-float(ds.free_damping_duct_height_above_roll_axis):.3f} m "
                   f"above the duct; damping ratio (decay test {float(ds.decay_test_damping_ratio):g}): "
                   + ", ".join(f"{a:g} deg {x:.3f}" for a, x in zip(ds["amplitude"].values, ds["fitted_damping_ratio"].values)))
    click.echo(f"{'amp':>4} {'freq':>5} {'meas RAO':>9} {'theory':>9} {'err/peak':>8} {'meas ph':>8} {'theory':>8}")
    for i, a in enumerate(ds["amplitude"].values):
        sub = ds.sel(amplitude=a)
        for j, w in enumerate(ds["frequency"].values):
            click.echo(f"{a:4g} {w:5.2f} {sub.measured_fluid_rao.values[j]:9.1f} {sub.theory_fluid_rao.values[j]:9.1f} "
                       f"{sub.rao_error.values[j]:8.3f} {sub.measured_fluid_phase.values[j]:8.1f} {sub.theory_fluid_phase.values[j]:8.1f}")
        line = (f"     {ds['role'].values[i]}: RMS error/peak {float(sub.rms_rao_error):.3f}, RMS phase error "
                f"{float(sub.rms_phase_error):.1f} deg, measured/theory peak {float(sub.peak_ratio):.2f}")
        if free_damping:
            line += f"; free damping {float(sub.fitted_damping_ratio):.3f}: RMS error/peak {float(sub.free_damping_rms_rao_error):.3f}"
        click.echo(line)
