"""``shiproll demo``: the main studies on the bundled trawler-like ship, as figures and data."""

import math
from pathlib import Path

import numpy as np

from shiproll.descriptions.files import load_study
from shiproll.descriptions.presets import preset_path
from shiproll.interfaces import figures
from shiproll.interfaces.jsonout import to_json
from shiproll.interfaces.output import write_netcdf
from shiproll.models.roll import NonlinearRollModel, RollExcitation, beam_sea_excitation
from shiproll.studies.linear_stability import linear_stability
from shiproll.studies.mathieu import ChartAxes, ship_mathieu_point, stability_chart, threshold_curve
from shiproll.studies.roll import response_curve, simulate_roll


def run_demo(out_dir, quick: bool = False, progress=None) -> list[tuple[Path, str]]:
    """Write the demo's files into ``out_dir``; returns (path, description) pairs."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = []

    def keep(path, what):
        written.append((Path(path), what))

    study = load_study(preset_path("trawler"))
    ship, waves, parametric = study.ship, study.waves, study.parametric
    zeta = ship.damping_ratio
    w4 = ship.natural_frequency

    # seed 002 Fig. 3, with the trawler's damping
    resolution = 120 if quick else 400
    bar = progress("Fig. 3 chart") if progress else None
    with bar if bar else _nullcontext() as cb:
        chart = stability_chart(ChartAxes.default("canonical", resolution), zeta, progress=cb)
    keep(figures.mathieu_chart(chart, out / "fig3_mathieu_chart.png"), f"seed 002 Fig. 3, damping ratio {zeta:.3f}")
    keep(write_netcdf(chart, out / "fig3_mathieu_chart.nc"), "the chart as NetCDF")
    ship_chart = stability_chart(ChartAxes.default("ship", resolution // 2), zeta)
    keep(figures.mathieu_chart(ship_chart, out / "chart_ship_axes.png"), "the same chart in ship terms (w_e/w4, dGM/GM)")

    ratios = np.linspace(0.4, 3.0, 60 if quick else 200)
    curve = threshold_curve(ratios, zeta)
    keep(figures.threshold_curve(curve, out / "threshold_curve.png"), "critical dGM/GM against w_e/w4")
    keep(write_netcdf(curve, out / "threshold_curve.nc"), "the threshold curve as NetCDF")

    # seed 002 Fig. 5a/5b: same GM variation, tuned (w_e = 2 w4) and detuned (w_e = 1.5 w4)
    histories = []
    for label, ratio in (("5a", 2.0), ("5b", 1.5)):
        model = NonlinearRollModel(ship, RollExcitation(delta_gm=parametric.delta_gm, gm_frequency=ratio * w4))
        ds = simulate_roll(model, study.simulation.duration, study.simulation.initial_heel)
        histories.append(ds)
        keep(write_netcdf(ds, out / f"fig{label}_roll.nc"), f"Fig. {label} time history (w_e/w4 = {ratio})")
    keep(figures.roll_histories(
        histories, [f"Fig. 5a: w_e/w4 = 2.0, dGM/GM = {parametric.delta_gm / ship.gm:.2f}",
                    f"Fig. 5b: w_e/w4 = 1.5, dGM/GM = {parametric.delta_gm / ship.gm:.2f}"],
        out / "fig5_roll_histories.png", f"{ship.name}: parametric roll from 2 deg heel"),
        "seed 002 Fig. 5a (growing) and 5b (decaying)")

    # steady roll in beam seas, with Floquet stability of each response
    wave = waves.wave

    def beam_model(frequency):
        from dataclasses import replace

        return NonlinearRollModel(ship, beam_sea_excitation(ship, replace(wave, frequency=frequency, heading=math.pi / 2,
                                                                           amplitude=1.0)))

    freqs = np.linspace(0.55 * w4, 1.25 * w4, 10 if quick else 24)
    response = response_curve(beam_model, freqs, transient_periods=25 if quick else 40)
    keep(figures.response_curve(response, out / "beam_sea_response.png"), "steady roll in beam seas (A_w = 1.0 m), swept up and down")
    keep(write_netcdf(response, out / "beam_sea_response.nc"), "the response curve as NetCDF")

    # U-tank part (seed 001): the CEHIPAR tank against its measurements, and a tuning study
    from shiproll.descriptions.presets import tank_preset
    from shiproll.studies.model_tests import omae2011_tables, validate_tank
    from shiproll.studies.tank import roll_rao, tank_response, tuning_study

    cehipar = tank_preset("omae2011")
    validation = validate_tank(cehipar, omae2011_tables())
    keep(figures.tank_validation(validation, out / "omae2011_fig7.png"), "seed 001 Fig. 7: CEHIPAR tank, theory vs measured")
    keep(write_netcdf(validation, out / "omae2011_validation.nc"), "the validation table as NetCDF")
    keep(figures.tank_response(tank_response(cehipar, np.linspace(0.1, 3.2, 311)), out / "omae2011_tank_response.png"),
         "CEHIPAR tank moment under prescribed roll (eqs. 10-11)")
    ship_tank = load_study(preset_path("trawler-tank"))
    rao = roll_rao(ship_tank.ship, ship_tank.tank, np.linspace(0.3 * w4, 2.5 * w4, 600))
    keep(figures.roll_rao(rao, out / "tank_roll_rao.png"), "trawler roll RAO with and without a 3 % U-tank")
    tuning = tuning_study(ship_tank.ship, ship_tank.tank, np.linspace(0.7, 1.5, 9 if quick else 17),
                          np.linspace(0.005, 0.05, 6 if quick else 10))
    keep(figures.tank_tuning(tuning, out / "tank_tuning.png"), "roll reduction against tuning and fluid mass")
    keep(write_netcdf(tuning, out / "tank_tuning.nc"), "the tuning study as NetCDF")

    # hull part (issue 4, so far): the trawler-like hull's hydrostatics, GZ calm/crest/trough, GM along a wave
    from shiproll.descriptions.hull import hull_loading_from_mapping
    from shiproll.descriptions.presets import hull_preset
    from shiproll.studies.hull import WaveProfile, gm_along_wave, gz_curve, hydrostatics

    hull_file = preset_path("trawler-hull")
    from shiproll.descriptions.files import read_toml

    loading = hull_loading_from_mapping(read_toml(hull_file)["hull"], f"{hull_file} [hull]", hull_file.parent, hull_preset)
    hull_statics = hydrostatics(loading.offsets, loading.kg, displacement=loading.displacement)
    length = loading.offsets.length
    heels = np.arange(0.0, 81.0, 2.0 if quick else 1.0)
    curves = [gz_curve(loading.offsets, loading.kg, heels, displacement=loading.displacement)]
    for crest in (length / 2, 0.0):  # crest amidships, then trough amidships
        curves.append(gz_curve(loading.offsets, loading.kg, heels, displacement=loading.displacement,
                               wave=WaveProfile(length, 1.2, crest)))
    keep(figures.gz_calm_crest_trough(curves, ["calm water", "crest amidships", "trough amidships"],
                                      out / "hull_gz_calm_crest_trough.png",
                                      "Trawler-like hull (representative): GZ on a wave as long as the ship, 1.2 m high"),
         "GZ in calm water, on the crest and in the trough")
    passage = gm_along_wave(loading.offsets, loading.kg, length, 1.2, 12 if quick else 24, displacement=loading.displacement)
    keep(figures.gm_along_wave(passage, out / "hull_gm_along_wave.png"), "GM along a wave passage")
    keep(write_netcdf(passage, out / "hull_gm_along_wave.nc"), "GM along the wave as NetCDF")

    summary = {
        "ship": ship.name,
        "natural_frequency": w4,
        "damping_ratio": zeta,
        "mathieu_point": ship_mathieu_point(ship, parametric.delta_gm, abs(wave.encounter_frequency)),
        "fig5a_status": histories[0].attrs["status"],
        "fig5a_max_roll_deg": float(np.degrees(np.abs(histories[0]["roll_angle"]).max())),
        "fig5b_max_roll_deg_last_third": float(np.degrees(np.abs(histories[1]["roll_angle"][-len(histories[1]["time"]) // 3:]).max())),
    }
    lin = linear_stability(load_study(preset_path("antisymmetric-example")).linear)
    summary["linear_antisymmetric_example"] = {k: lin.attrs[k] for k in lin.attrs if k.startswith("stable") or k.endswith(("eq4", "eq5", "eq6"))}
    summary["omae2011_validation"] = {
        "fitted_duct_height_above_roll_axis": validation.attrs["fitted_duct_height_above_roll_axis"],
        "rms_rao_error": dict(zip([f"{a:g} deg" for a in validation["amplitude"].values],
                                  validation["rms_rao_error"].values.tolist())),
        "identical_tables": validation.attrs["identical_tables"]}
    summary["tank_peak_roll_reduction"] = rao.attrs["peak_roll_reduction"]
    summary["hull"] = {k: hull_statics[k] for k in ("volume", "draft", "kb", "bm", "gm", "waterplane_area")}
    summary["hull"]["delta_gm_wave_1_2m"] = passage.attrs["delta_gm"]
    summary["hull"]["angle_of_vanishing_stability"] = curves[0].attrs["angle_of_vanishing_stability"]
    path = out / "summary.json"
    path.write_text(to_json(summary) + "\n")
    keep(path, "numbers behind the figures (JSON)")
    return written


class _nullcontext:
    def __enter__(self):
        return None

    def __exit__(self, *exc):
        return False
