"""CLI: parametric roll, Mathieu charts, thresholds and unstable bands (Conceição & Neves section 4)."""

import click

from shiproll.errors import ShiprollInputError
from shiproll.interfaces.cli._common import (
    FLOAT,
    _write_out,
    _emit,
    _emit_dataset,
    _study_file,
    _positive,
    _nonnegative,
    file_argument,
    hull_option,
    preset_option,
    json_option,
    out_option,
    outputs_ready,
    cli,
    _progress_factory,
)


@cli.group()
def mathieu():
    """Parametric roll: Mathieu charts, thresholds and unstable bands (Conceição & Neves section 4)."""


@mathieu.command("params")
@file_argument
@preset_option
@hull_option
@json_option
@out_option((".nc", ".csv"), "the Mathieu parameters and the verdict (mathieu_point)")
def mathieu_params(file, preset, hull, as_json, out):
    """Mathieu parameters (sigma^2, eps, omega_4) of a ship in waves and the Floquet verdict
    (Conceição & Neves, eqs. 7-8c).

    Reads [ship], [waves] (the encounter frequency and the wave) and the GM variation: from the
    ship's hull on that wave (first harmonic of GM along the wave about its mean, with the mean GM
    on the wave as eq. 7's GM) when the [ship] names a hull or --hull is given, else from
    [parametric]. Prints where dGM comes from (delta_gm_source).
    """
    from shiproll.studies.mathieu import mathieu_point

    study = _study_file(file, preset, hull)
    ship, waves = study.require("ship"), study.require("waves")
    parametric = study.require("parametric")
    met = waves.wave.met_frequency(f"{study.path} [waves]")
    outputs_ready()
    ds = mathieu_point(ship, parametric, met, waves.wave)
    _write_out(ds, out)
    _emit_dataset(ds, as_json)


@mathieu.command("chart")
@click.option("--damping-ratio", type=FLOAT, default=0.0, show_default=True, help="Roll damping ratio zeta.")
@click.option("--axes", type=click.Choice(["canonical", "ship"]), default="canonical", show_default=True,
              help="canonical: (sigma^2, eps) as Conceição & Neves Fig. 3; ship: (omega_e/omega_4, dGM/GM).")
@click.option("--resolution", type=int, default=400, show_default=True, help="Grid points per axis.")
@json_option
@out_option()
def mathieu_chart(damping_ratio, axes, resolution, as_json, out):
    """Ince-Strutt stability chart by Floquet theory (Conceição & Neves Fig. 3)."""
    from shiproll.studies.mathieu import ChartAxes, stability_chart

    _nonnegative(damping_ratio, "--damping-ratio")
    grid = ChartAxes.default(axes, resolution)
    outputs_ready()
    with _progress_factory()("Floquet chart") as progress:
        ds = stability_chart(grid, damping_ratio, progress=progress)
    _write_out(ds, out, "mathieu_chart")
    unstable = float(ds["unstable"].mean(skipna=True))
    _emit({"axes": axes, "damping_ratio": damping_ratio, "shape": list(ds["unstable"].shape),
           "unstable_fraction": unstable, "out": str(out) if out else None}, as_json)


@mathieu.command("threshold")
@click.option("--frequency-ratio", type=FLOAT, required=True, help="omega_e / omega_4.")
@click.option("--damping-ratio", type=FLOAT, default=0.0, show_default=True, help="Roll damping ratio zeta.")
@click.option("--h-max", type=FLOAT, default=4.0, show_default=True, help="Largest dGM/GM searched.")
@json_option
@out_option((".nc", ".csv"), "the threshold (threshold_curve at one frequency ratio)")
def mathieu_threshold(frequency_ratio, damping_ratio, h_max, as_json, out):
    """Smallest h = dGM/GM that makes roll unstable at a frequency ratio (null if none up to --h-max).

    For phi'' + 2 zeta w4 phi' + w4^2 (1 + h cos w_e t) phi = 0.
    """
    from shiproll.studies.mathieu import threshold_curve

    _positive(frequency_ratio, "--frequency-ratio")
    _nonnegative(damping_ratio, "--damping-ratio")
    _positive(h_max, "--h-max")
    outputs_ready()
    ds = threshold_curve([frequency_ratio], damping_ratio, h_max)
    _write_out(ds, out)
    _emit({"h_critical": float(ds["h_critical"][0]), "frequency_ratio": frequency_ratio, "damping_ratio": damping_ratio},
          as_json)


@mathieu.command("intervals")
@click.option("--h", "gm_ratio", type=FLOAT, required=True, help="GM variation ratio h = dGM/GM.")
@click.option("--damping-ratio", type=FLOAT, default=0.0, show_default=True, help="Roll damping ratio zeta.")
@click.option("--min", "ratio_min", type=FLOAT, default=0.3, show_default=True, help="Smallest omega_e/omega_4.")
@click.option("--max", "ratio_max", type=FLOAT, default=3.0, show_default=True, help="Largest omega_e/omega_4.")
@json_option
@out_option((".nc", ".csv"), "the bands (unstable_bands: lower and upper edge per band)")
def mathieu_intervals(gm_ratio, damping_ratio, ratio_min, ratio_max, as_json, out):
    """Bands of omega_e/omega_4 where roll is unstable, sorted."""
    from shiproll.studies.mathieu import unstable_bands

    _nonnegative(gm_ratio, "--h")
    _nonnegative(damping_ratio, "--damping-ratio")
    _positive(ratio_min, "--min")
    _positive(ratio_max, "--max")
    if ratio_max <= ratio_min:
        raise ShiprollInputError(f"--max: expected a value > --min ({ratio_min}), received {ratio_max}")
    outputs_ready()
    ds = unstable_bands(gm_ratio, damping_ratio, ratio_min, ratio_max)
    _write_out(ds, out)
    _emit({"intervals": [[float(a), float(b)] for a, b in zip(ds["lower"].values, ds["upper"].values)],
           "h": gm_ratio, "damping_ratio": damping_ratio}, as_json)
