"""``shiproll demo``: the main studies on the bundled trawler-like ship, as figures and data."""

import math
import multiprocessing
from concurrent.futures import ProcessPoolExecutor
from contextlib import nullcontext
from dataclasses import replace
from pathlib import Path

import numpy as np

from shiproll.descriptions.coupled import load_model_file
from shiproll.descriptions.design import load_design_config
from shiproll.descriptions.files import KNOT, hull_loading_file, load_study
from shiproll.descriptions.presets import COUPLED, preset_path, tank_preset
from shiproll.descriptions.waves import WaveProfile
from shiproll.interfaces import figures
from shiproll.interfaces.demo_beside import beside_parts
from shiproll.interfaces.jsonout import to_json
from shiproll.interfaces.output import write_netcdf
from shiproll.interfaces.report import write_report
from shiproll.interfaces.summary import dataset_summary
from shiproll.models.hydrostatics import hydrostatics
from shiproll.models.roll import NonlinearRollModel, RollExcitation
from shiproll.studies.active_comparison import irregular_variants, tank_variants
from shiproll.studies.coupled import CAPSIZED, UNSTABLE, resolve_model, simulate, stability_map
from shiproll.studies.coupled_design import resolved_with, without_tank
from shiproll.studies.design import design_search, design_summary
from shiproll.studies.hull import gm_along_wave, gz_curve
from shiproll.studies.linear_stability import linear_stability
from shiproll.studies.mathieu import ChartAxes, mathieu_point, stability_chart, threshold_curve
from shiproll.studies.model_tests import omae2011_tables, validate_tank
from shiproll.studies.report import ReportStudy, report_study
from shiproll.studies.roll import simulate_roll
from shiproll.studies.ship import resolve_study
from shiproll.studies.tank import roll_rao, tank_response, tuning_study


def run_demo(out_dir, quick: bool = False, progress=None) -> list[tuple[Path, str]]:
    """Write the demo's files into ``out_dir``; returns (path, description) pairs.

    Every number of the default ship comes from its hull or is a stated assumption
    (``data/trawler.toml``); the parametric-roll histories use the GM variation the hull itself has
    on the stated wave. The beam-sea response and the IMO checks (Python and scipy, one core) run
    beside the rest in a second process (the rest, mostly compiled, has the other core).
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as side:
        beside = side.submit(beside_parts, str(out), quick)
        return _demo_here(out, quick, progress, beside)


def _demo_here(out: Path, quick: bool, progress, beside) -> list[tuple[Path, str]]:
    """The demo's parts in this process; ``beside`` the future of the parts run beside (``demo_beside``)."""
    written = []

    def keep(path, what):
        written.append((Path(path), what))

    def stage(label):
        return progress(label) if progress else nullcontext()

    study = resolve_study(load_study(preset_path("trawler")))
    ship, waves, parametric = study.ship, study.waves, study.parametric
    wave = waves.wave
    on_wave = parametric.ship_on_wave(ship)
    zeta, w4 = on_wave.damping_ratio, on_wave.natural_frequency
    h = parametric.delta_gm / on_wave.gm

    # Conceição & Neves Fig. 3, with the trawler's damping
    resolution = 120 if quick else 300
    with stage("Fig. 3 chart") as cb:
        chart = stability_chart(ChartAxes.default("canonical", resolution), zeta, progress=cb)
    keep(figures.mathieu_chart(chart, out / "fig3_mathieu_chart.png"), f"Conceição & Neves Fig. 3, damping ratio {zeta:.3f}")
    keep(write_netcdf(chart, out / "fig3_mathieu_chart.nc"), "the chart as NetCDF")
    ship_chart = stability_chart(ChartAxes.default("ship", resolution // 2), zeta)
    keep(figures.mathieu_chart(ship_chart, out / "chart_ship_axes.png"), "the same chart in ship terms (w_e/w4, dGM/GM)")

    ratios = np.linspace(0.4, 3.0, 60 if quick else 140)
    with stage("threshold curve"):
        curve = threshold_curve(ratios, zeta, locate_jumps=True)
    keep(figures.threshold_curve(curve, out / "threshold_curve.png"), "critical dGM/GM against w_e/w4")
    keep(write_netcdf(curve, out / "threshold_curve.nc"), "the threshold curve as NetCDF")

    # Conceição & Neves Fig. 5a/5b on the hull's own GM variation: the stated wave met in head seas
    # (w_e ~ 2 w4 on the wave) and the same wave met from astern at the speed giving w_e = 1.5 w4
    k = wave.wavenumber
    astern_speed = (wave.frequency - 1.5 * w4) / k
    cases = (("5a", wave.encounter_frequency, f"head seas at {wave.speed / KNOT:.1f} kn"),
             ("5b", wave.frequency - k * astern_speed, f"from astern at {astern_speed / KNOT:.1f} kn"))
    histories, labels = [], []
    for label, we, how in cases:
        model = NonlinearRollModel(ship, RollExcitation(delta_gm=parametric.delta_gm, gm_frequency=we,
                                                        mean_gm_shift=parametric.mean_shift))
        ds = simulate_roll(model, study.simulation.duration, study.simulation.initial_heel,
                           gm_variation_source=parametric.source)
        histories.append(ds)
        labels.append(f"Fig. 5{label[1]}: {how}, $\\omega_e/\\omega_4$ = {we / w4:.2f}, $h = \\delta GM/GM$ = {h:.2f}")
        keep(write_netcdf(ds, out / f"fig{label}_roll.nc"), f"Fig. {label} time history (w_e/w4 = {we / w4:.2f})")
    keep(figures.roll_histories(
        histories, labels, out / "fig5_roll_histories.png",
        f"{ship.name}: roll from {math.degrees(study.simulation.initial_heel):g} deg heel (Conceição & Neves, Fig. 5), "
        f"GM variation from the hull on a wave {wave.length:.0f} m long, {wave.amplitude:g} m amplitude; "
        f"the close-ups show GM(t) behind the roll"),
        "Conceição & Neves Fig. 5a (growing) and 5b (decaying), on the hull's own GM variation")

    w4_calm = ship.natural_frequency

    # U-tank part (Ribeiro e Silva et al. 2011): the CEHIPAR tank against its measurements, and the default tank
    cehipar = tank_preset("omae2011")
    validation = validate_tank(cehipar, omae2011_tables())
    keep(figures.tank_validation(validation, out / "omae2011_fig7.png"),
         "Ribeiro e Silva et al. Fig. 7: CEHIPAR tank, theory vs measured, roll axis calibrated to the 5 deg measurements")
    keep(write_netcdf(validation, out / "omae2011_validation.nc"), "the validation table as NetCDF")
    keep(figures.tank_response(tank_response(cehipar, np.linspace(0.1, 3.2, 311)), out / "omae2011_tank_response.png"),
         "CEHIPAR tank moment under prescribed roll (eqs. 10-11), roll axis at the duct centreline as the preset gives it")
    ship_tank = resolve_study(load_study(preset_path("trawler-tank")))
    rao = roll_rao(ship_tank.ship, ship_tank.tank, np.linspace(0.3 * w4_calm, 2.5 * w4_calm, 600))
    keep(figures.roll_rao(rao, out / "tank_roll_rao.png"), "trawler roll RAO in beam seas with and without its 3 % U-tank")
    with stage("tank tuning grid") as cb:
        tuning = tuning_study(ship_tank.ship, ship_tank.tank, np.linspace(0.7, 1.5, 9 if quick else 33),
                              np.linspace(0.005, 0.05, 6 if quick else 19), progress=cb)
    keep(figures.tank_tuning(tuning, out / "tank_tuning.png"), "roll reduction against tuning and fluid mass, the design point marked")
    keep(write_netcdf(tuning, out / "tank_tuning.nc"), "the tuning study as NetCDF")

    # hull part: the default ship's hull, GZ calm/crest/trough on the stated wave, GM along that wave
    loading = hull_loading_file(preset_path("trawler-hull"))
    hull_statics = hydrostatics(loading.offsets, loading.kg, displacement=loading.displacement)
    length = loading.offsets.length
    heels = np.arange(0.0, 81.0, 2.0 if quick else 1.0)
    height = 2 * wave.amplitude
    curves = [gz_curve(loading.offsets, loading.kg, heels, displacement=loading.displacement)]
    for crest in (length / 2, 0.0):  # crest amidships, then trough amidships
        curves.append(gz_curve(loading.offsets, loading.kg, heels, displacement=loading.displacement,
                               wave=WaveProfile(wave.length, height, crest)))
    keep(figures.gz_calm_crest_trough(curves, ["calm water", "crest amidships", "trough amidships"],
                                      out / "hull_gz_calm_crest_trough.png",
                                      f"Trawler-like hull (representative): GZ on the stated wave, {wave.length:.0f} m long, "
                                      f"{height:g} m high"),
         "GZ in calm water, on the crest and in the trough")
    with stage("GM along the wave") as cb:
        passage = gm_along_wave(loading.offsets, loading.kg, wave.length, height, 12 if quick else 24,
                                displacement=loading.displacement, progress=cb)
    keep(figures.gm_along_wave(passage, out / "hull_gm_along_wave.png"), "GM along a wave passage")
    keep(write_netcdf(passage, out / "hull_gm_along_wave.nc"), "GM along the wave as NetCDF")

    coupled, report, models = _coupled_part(out, keep, stage, quick)
    design = _design_part(out, keep, progress)
    variants = tank_variants(models["with_tank"], models["without_tank"])  # no tank, passive, each pump law
    with stage("irregular seas (a small run, every tank and law)") as cb:
        irregular, irregular_summary = _irregular_part(out, keep, irregular_variants(variants), cb)
    with stage("active tanks: each law against the passive tank") as cb:
        active, active_summary = _active_part(out, keep, variants, cb)
    keep(write_report(report, out / "report.html", design, irregular=irregular, active=active),
         "the report of the coupled model file: ship and hull data, GZ on the wave, Mathieu chart, maps with and without "
         "the tank, the tank's response, a small tank design search, a small irregular-sea run, the active tanks' "
         "comparison (one self-contained HTML file)")

    with stage("beam-sea response and IMO checks (in the second process)") as cb:
        cb(0, 1)
        side_written, side_summary = beside.result()
        cb(1, 1)
    written += side_written

    summary = {
        "ship": ship.name,
        "natural_frequency_calm": w4_calm,
        "natural_frequency_on_wave": w4,
        "damping_ratio_on_wave": zeta,
        "mathieu_point": dataset_summary(mathieu_point(ship, parametric, wave.met_frequency(), wave)),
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
    summary["hull"]["gm_on_stated_wave"] = {k: passage.attrs[k] for k in ("gm_mean", "mean_gm_shift", "delta_gm", "delta_gm_half_range")}
    summary["hull"]["angle_of_vanishing_stability"] = curves[0].attrs["angle_of_vanishing_stability"]
    summary["coupled_model"] = coupled
    summary["irregular_seas"] = irregular_summary
    summary["active_tanks"] = active_summary
    found = design_summary(design)
    summary["design_search"] = {k: found[k] for k in ("objective", "best", "no_tank_objective", "objective_change",
                                                      "objective_reduction", "per_speed", "maps_computed")}
    summary["design_search"]["objective_units"] = found["units"]["objective"]
    summary.update(side_summary)
    path = out / "summary.json"
    path.write_text(to_json(summary) + "\n")
    keep(path, "numbers behind the figures (JSON)")
    return written


DEMO_DESIGN = """# The demo's tank design search (`shiproll demo` writes and runs it): a very small one, 2 x 2 tank
# designs (tuning, fluid mass) and one refinement round on coarse Floquet maps at Fn 0.3, to show the
# search and its section of the report; src/shiproll/data/trawler_design.toml is a fuller example.
# Most of these tanks clear the onset map (unstable area 0, a tie), so the designs are ranked by the
# largest Floquet growth rate over the map's cells, a stability margin (negative: every cell stable,
# a disturbed roll dying out at least that fast; the more negative, the wider the margin).
# Run it again with `shiproll design design_search.toml --json`.
preset = "trawler"

[grid]
frequency_ratio = "1.8:2.8:6"
wave_amplitude = "0.1:1.0:4"

[design]
tuning = [0.6, 1.0]
mass_ratio = [0.02, 0.03]
damping = [0.2, 0.2]
froude_numbers = [0.3]
objective = "largest_growth_rate"
points = 2
refine = 1
"""


def _design_part(out: Path, keep, progress):
    """A very small tank design search (:data:`DEMO_DESIGN`, written beside the other files): its
    result for the report, its trade-off figure and its Dataset."""
    path = out / "design_search.toml"
    path.write_text(DEMO_DESIGN)
    keep(path, "the config of the small tank design search (shiproll design)")
    design = design_search(load_design_config(path), progress=progress)
    keep(figures.design_trade_off(design, out / "design_trade_off.png"),
         "the tank design search: largest Floquet growth rate against fluid mass, the no-tank level, the best design")
    keep(write_netcdf(design, out / "design_search.nc"), "every design of the search, the best, the trade-off (NetCDF)")
    return design


# The demo's irregular-sea run: the default ship with and without its tank at Fn 0.3 in head seas, one sea
# state whose peak it meets at w_e = 2.3 w4 (the middle of the bare ship's unstable band on its regular maps),
# H_s 2 m (within the breaking steepness there, 2.5 m), a few short records with fewer components than a
# record resolves: it shows the run, its file and figure, not the probabilities. The full run is
# `shiproll irregular-map --preset trawler` (README, "Irregular seas").
DEMO_IRREGULAR = {"froude_number": 0.3, "significant_height": 2.0, "realizations": 4, "duration": 200.0,
                  "ramp": 20.0, "components": 150}


def _irregular_part(out: Path, keep, models: dict, progress) -> tuple:
    """The small irregular-sea run above: its Dataset (for the report) and summary."""
    import warnings

    from shiproll.studies.irregular import IrregularSettings, band_study

    d = DEMO_IRREGULAR
    settings = IrregularSettings(duration=d["duration"], ramp=d["ramp"], realizations=d["realizations"],
                                 components=d["components"])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a demo: fewer components than the record resolves, said above
        ds = band_study(models, settings, froude_numbers=[d["froude_number"]], heights=[d["significant_height"]],
                        progress=progress)
    keep(figures.irregular_roll_maxima(ds, out / "irregular_roll_maxima.png"),
         f"irregular head seas, JONSWAP H_s {d['significant_height']:g} m, T_p {float(ds['peak_period'][0]):.3g} s, "
         f"Fn {d['froude_number']:g}: the largest roll of {d['realizations']} short records with and without the tank")
    keep(write_netcdf(ds, out / "irregular_runs.nc"), "the irregular-sea runs as NetCDF")
    first = ds["exceedance_probability"].isel(sea=0, froude_number=0, threshold=0)
    summary = {"condition": {**d, "peak_period": float(ds["peak_period"][0])},
               "threshold_deg": float(ds["threshold"][0]),
               **{f"exceedance_probability_{t}": float(first.sel(tank=t)) for t in ds["tank"].values},
               **{f"roll_max_deg_{t}": float(ds["roll_max"].sel(tank=t).max()) for t in ds["tank"].values}}
    return ds, summary


# The demo's comparison of active tanks: the default ship at Fn 0.3 in head seas on a small grid reaching past
# the wave height where its passive tank stops parametric roll (A_w 1.2 m); the report's --active runs the
# maps' grid
DEMO_ACTIVE = {"froude_number": 0.3, "frequency_ratio": (1.8, 2.8, 6), "wave_amplitude": (0.2, 1.2, 5)}


def _active_part(out: Path, keep, variants: dict, progress) -> tuple:
    """The comparison above (``variants`` of ``studies.active_comparison.tank_variants``): its Dataset (for the
    report) and summary."""
    from shiproll.studies.active_comparison import controller_comparison

    d = DEMO_ACTIVE
    ds = controller_comparison(variants, np.linspace(*d["frequency_ratio"]), np.linspace(*d["wave_amplitude"]),
                               d["froude_number"], math.pi, progress=progress)
    keep(figures.controller_comparison(ds, out / "active_tanks.png"),
         f"no tank, the passive tank and each pump law on one grid at Fn {d['froude_number']:g}, with the pump's energy")
    keep(write_netcdf(ds, out / "active_tanks.nc"), "the active tanks' comparison as NetCDF")
    summary = {str(name): {"unstable_area": float(ds["unstable_area"].sel(tank=name)),
                           "peak_pump_power": float(ds["peak_pump_power"].sel(tank=name)),
                           "mean_pump_energy_per_hour": float(ds["mean_pump_energy_per_hour"].sel(tank=name))}
               for name in ds["tank"].values}
    summary["verdict"] = ds.attrs["verdict"]
    return ds, summary


def _coupled_part(out: Path, keep, stage, quick: bool) -> tuple[dict, ReportStudy, dict]:
    """The coupled heave-roll-pitch-tank model (Neves et al. 2007) of the default ship with and
    without its U-tank: time series at the model file's condition (Neves et al. Fig. 5 in kind:
    w_e/w4 = 2.3, A_w = 0.8 m, Fn 0.30, inside the bare ship's unstable band), small
    limits-of-stability maps, and time series where the bare ship rolls most on the map (Fig. 6 in
    kind); with the summary, the parts of its report (the maps reused) and the two resolved models."""
    model = load_model_file(preset_path("trawler", COUPLED))
    with_tank = resolve_model(model)
    bare = resolved_with(with_tank, without_tank(model))
    encounter, run = model.encounter, model.run
    fn, heading = encounter.froude_number, encounter.heading

    def pair(ratio, amplitude):
        return [simulate(m, ratio, amplitude, fn, heading, run=run) for m in (bare, with_tank)]

    labels = ["without tank", "with its 3 % U-tank (tuned to $\\omega_4$, eta_t 0.2)"]
    fig5 = pair(encounter.frequency_ratio, encounter.amplitude)
    keep(figures.coupled_time_series(fig5, out / "coupled_fig5_time_series.png", labels),
         f"Neves et al. Fig. 5 in kind: heave, roll, pitch, tank at w_e/w4 = {encounter.frequency_ratio:g}, "
         f"A_w = {encounter.amplitude:g} m, Fn {fn:g}, with and without tank")
    for ds, name in zip(fig5, ("without_tank", "with_tank")):
        keep(write_netcdf(ds, out / f"coupled_fig5_{name}.nc"), f"the Fig. 5 time series {name.replace('_', ' ')} (NetCDF)")
    ratios = np.linspace(1.8, 2.8, 6 if quick else 11)
    amplitudes = np.linspace(0.1, 1.0, 4 if quick else 10)
    maps = {}
    for name, m in (("without_tank", bare), ("with_tank", with_tank)):
        with stage(f"coupled map {name.replace('_', ' ')}") as cb:
            maps[name] = stability_map(m, ratios, amplitudes, fn, heading, run=run, progress=cb)
    shared = figures.map_value_range(maps.values())  # one colour scale: the same colour, the same roll
    for name, ds in maps.items():
        keep(figures.stability_map(ds, out / f"coupled_map_{name}.png", shared),
             f"limits of stability {name.replace('_', ' ')} (Neves et al. Figs. 7-8 in kind), {ratios.size} x {amplitudes.size}")
        keep(write_netcdf(ds, out / f"coupled_map_{name}.nc"), "the map as NetCDF")
    summary = {"fig5_" + name: {k: ds.attrs[k] for k in ("state", "roll_amplitude_deg", "heave_amplitude", "pitch_amplitude_deg")}
               for ds, name in zip(fig5, ("without_tank", "with_tank"))}
    summary.update({f"map_{name}": {k: ds.attrs[k] for k in ("unstable_fraction", "capsized_fraction", "unstable_area")}
                    for name, ds in maps.items()})
    roll = np.nan_to_num(maps["without_tank"]["roll_amplitude"].values, nan=0.0)
    state = maps["without_tank"]["state"].values
    if ((state == UNSTABLE) | (state == CAPSIZED)).any():  # the bare ship's strongest roll (or a capsize) on the map
        score = np.where(state == CAPSIZED, np.inf, np.where(state == UNSTABLE, roll, -1.0))
        i, j = np.unravel_index(int(np.argmax(score)), score.shape)
        worst = pair(float(ratios[j]), float(amplitudes[i]))
        keep(figures.coupled_time_series(worst, out / "coupled_fig6_time_series.png", labels),
             f"Neves et al. Fig. 6 in kind: where the bare ship rolls most on the map (w_e/w4 = {ratios[j]:.3g}, "
             f"A_w = {amplitudes[i]:.3g} m), with and without tank")
        # the paper's third-order restoring against the hull's exact one (the maps'), where the bare ship rolls most
        paper = simulate(replace(bare, restoring_mode="neves-rodriguez"), float(ratios[j]), float(amplitudes[i]), fn,
                         heading, run=run)
        keep(figures.coupled_time_series(
            [worst[0], paper], out / "coupled_restoring_comparison.png",
            ["exact hydrostatic restoring of the hull (the default)", "third-order (Neves-Rodriguez) restoring of the paper"],
            subject="no tank, where it rolls most on the map: the hull's exact restoring against the paper's "
                    "third-order polynomial"),
             "the bare ship there with the exact restoring and with the paper's third-order polynomial")
        summary["restoring_comparison"] = {"roll_amplitude_deg_exact": worst[0].attrs["roll_amplitude_deg"],
                                           "roll_amplitude_deg_neves_rodriguez": paper.attrs["roll_amplitude_deg"],
                                           "state_exact": worst[0].attrs["state"], "state_neves_rodriguez": paper.attrs["state"]}
        summary["fig6_condition"] = {"frequency_ratio": float(ratios[j]), "wave_amplitude": float(amplitudes[i]),
                                     **{f"state_{name}": ds.attrs["state"] for ds, name in zip(worst, ("without_tank", "with_tank"))},
                                     **{f"roll_amplitude_deg_{name}": ds.attrs["roll_amplitude_deg"]
                                        for ds, name in zip(worst, ("without_tank", "with_tank"))}}
    report = report_study(model, resolved=with_tank, maps=maps)  # both maps given: none computed again
    return summary, report, {"with_tank": with_tank, "without_tank": bare}
