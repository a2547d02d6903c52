"""The parts of ``shiproll demo`` that run in a second process beside the rest (``interfaces.demo``):
Python and scipy on one core, while the rest, mostly compiled, has the other. This module imports
none of the compiled time-domain integrator, so that the second process does not compile it too.
"""

import math
import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np

from shiproll.descriptions.constants import GRAVITY
from shiproll.descriptions.coupled import load_model_file
from shiproll.descriptions.files import hull_loading_file, load_study
from shiproll.descriptions.presets import COUPLED, preset_path
from shiproll.errors import ShiprollWarning
from shiproll.interfaces import figures
from shiproll.interfaces.output import write_netcdf
from shiproll.models.roll import NonlinearRollModel, beam_sea_excitation
from shiproll.studies.roll import response_curve
from shiproll.studies.sgisc import level1_against_kg, parametric_roll_level1
from shiproll.studies.sgisc_level2 import level2_against_kg, level2_tables, level2_verdict
from shiproll.studies.ship import resolve_study


def beside_parts(out_dir: str, quick: bool) -> tuple[list[tuple[Path, str]], dict]:
    """The demo's parts that run in a second process beside the rest: the steady roll in beam seas with
    the Floquet stability of each response (the 1-DOF roll model of Conceição & Neves), and the IMO
    second-generation parametric-roll checks, Levels 1 and 2 and over KG. Returns the files written and
    the summary's entries."""
    out = Path(out_dir)
    written = []

    def keep(path, what):
        written.append((Path(path), what))

    study = resolve_study(load_study(preset_path("trawler")))
    ship, wave = study.ship, study.waves.wave
    loading = hull_loading_file(preset_path("trawler-hull"))

    # steady roll in beam seas, with Floquet stability of each response
    def beam_model(frequency):
        return NonlinearRollModel(ship, beam_sea_excitation(ship, replace(wave, frequency=frequency, heading=math.pi / 2,
                                                                           speed=0.0, amplitude=1.0)))

    w4_calm = ship.natural_frequency
    freqs = np.linspace(0.55 * w4_calm, 1.25 * w4_calm, 10 if quick else 24)
    response = response_curve(beam_model, freqs, transient_periods=25 if quick else 40,
                              wave=replace(wave, frequency=freqs[0], heading=math.pi / 2, speed=0.0, amplitude=1.0))
    keep(figures.response_curve(response, out / "beam_sea_response.png"), "steady roll in beam seas (A_w = 1.0 m), swept up and down")
    keep(write_netcdf(response, out / "beam_sea_response.nc"), "the response curve as NetCDF")

    # the IMO second-generation parametric-roll checks of the hull's loading, Levels 1 and 2, and over KG; the
    # service speed is the coupled model's Fn 0.30
    level1 = parametric_roll_level1(loading.offsets, loading.kg, displacement=loading.displacement)
    kgs = np.linspace(2.5, 3.05, 6 if quick else 12)
    sweep = level1_against_kg(loading.offsets, kgs, displacement=loading.displacement)
    ship_spec = load_study(preset_path("trawler")).ship
    froude_number = load_model_file(preset_path("trawler", COUPLED)).encounter.froude_number
    service_speed = froude_number * math.sqrt(GRAVITY * loading.offsets.length)
    tables = level2_tables(ship_spec)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ShiprollWarning)  # the Ikeda range warning: stated in the summary
        level2 = level2_verdict(ship_spec, tables, service_speed)
        sweep2 = level2_against_kg(ship_spec, kgs, service_speed, tables=tables)
    keep(figures.sgisc_level1_against_kg(sweep, out / "sgisc_parametric_roll_against_kg.png", loading.kg, level2=sweep2),
         "IMO parametric-roll Level 1 and Level 2 verdicts against KG (constants from secondary sources)")

    level1_summary = {
        **{k: (level1[k].item() if level1[k].ndim == 0 else None) for k in ("delta_gm1", "gm", "ratio", "r_pr", "method",
                                                                            "verdict", "vulnerable")},
        "critical_kg_simplified": sweep.attrs["critical_kg_simplified"],
        "critical_kg_alternative": sweep.attrs["critical_kg_alternative"],
        "constants": level1.attrs["constants_checked_against_the_circular"]}
    level2_summary = {
        **{k: level2[k].item() for k in ("c1", "c1_upper", "c2", "c2_upper", "r_pr1", "r_pr2", "verdict", "vulnerable",
                                         "service_speed", "roll_period")},
        "undetermined": level2.attrs["undetermined"],
        "critical_kg": sweep2.attrs["critical_kg"],
        "critical_kg_note": sweep2.attrs["critical_kg_note"],
        "roll_damping": level2.attrs["roll_damping"] + f" (outside the method's ranges: {level2.attrs['ikeda_outside_ranges']})",
        "sea_states": "the 16 wave cases of C1 as sea states (the circular's scatter table not at hand)",
        "constants": level2.attrs["constants_checked_against_the_circular"]}
    summary = {"sgisc_parametric_roll_level1": level1_summary, "sgisc_parametric_roll_level2": level2_summary}
    return written, summary
