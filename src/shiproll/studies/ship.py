"""One ship from its hull: the roll particulars, GZ curve and GM variation on a wave that the roll
and Mathieu studies use, computed from the hull and its loading (docs/theory.md section 10.2).

A study file's [ship] may name a [hull] file (``hull = "..."``), or the CLI may be given
``--hull FILE``; then displacement, GM and the GZ curve come from the hull, and the GM variation
on the [waves] wave too unless [parametric] sets one by hand. :func:`resolve_study` turns such a
file into plain descriptions (``RollShip``, ``Parametric``) that the models take.
"""

import math
from dataclasses import replace

import numpy as np

from shiproll.descriptions.files import HullShip, Parametric, StudyFile
from shiproll.descriptions.hull import LIGHT_LOADING, HullLoading, light_loading
from shiproll.descriptions.ship import GZTable, RollShip
from shiproll.descriptions.tank import check_tank_fits, check_tank_mass
from shiproll.descriptions.waves import RegularWave
from shiproll.errors import ShiprollInputError, warn
from shiproll.models.hydrostatics import hydrostatics
from shiproll.studies.hull import gm_along_wave, gz_curve

GZ_TABLE_HEELS = np.arange(0.0, 90.5, 1.0)  # [deg]: the GZ table a hull gives the roll model
WAVE_POSITIONS = 24  # crest positions over one wave length for the GM variation
# Within this angle of head or following seas the wave is taken along the ship with its apparent
# length lambda / |cos chi|; nearer beam seas the hull's GM variation along the wave is not modelled.
OBLIQUE_LIMIT_DEG = 60.0


def roll_ship(spec: HullShip) -> RollShip:
    """The ``RollShip`` of a [ship] that names its hull: displacement and GM from the hydrostatics
    of the loading, the GZ curve (0 to 90 deg at 1 deg, sinkage balanced) as its table, the inertia
    and damping from the rest of the section."""
    loading = spec.loading
    statics = hydrostatics(loading.offsets, loading.kg, loading.draft, loading.displacement, loading.density, loading.trim)
    if not statics["gm"] > 0:  # a loading that lolls: the roll models linearise about upright
        light = light_loading(loading.offsets, statics["displacement"], loading.density)
        hint = ("; the loading is light: check the [hull] displacement (in kg)" if light else "; lower kg")
        raise ShiprollInputError(
            f"{spec.hull_file} [hull]: kg: the roll studies need GM > 0 upright; KG = {loading.kg:g} m gives GM = "
            f"{statics['gm']:.4g} m (KM = {statics['kb'] + statics['bm']:.4g} m at the draft {statics['draft']:.4g} m)"
            + (f", the ship lolls at {statics['angle_of_loll']:.3g} deg" if statics["angle_of_loll"] else "") + hint)
    curve = gz_curve(loading.offsets, loading.kg, GZ_TABLE_HEELS, loading.draft, loading.displacement, loading.density,
                     trim=loading.trim)
    heel, gz = curve["heel"].values, curve["gz"].values
    ok = np.isfinite(gz)
    heel, gz = heel[ok], gz[ok]
    table = GZTable(np.radians(heel), gz, source=f"{spec.hull_file} (GZ of the hull, sinkage balanced)")
    return RollShip.from_particulars(displacement=statics["displacement"], gm=statics["gm"], gz_table=table,
                                     name=spec.name, source=f"{spec.hull_file}", displacement_checked=True,
                                     **spec.particulars)


def gm_variation(loading: HullLoading, wave: RegularWave, positions: int = WAVE_POSITIONS,
                 source: str = "[waves]") -> Parametric:
    """The GM variation of the hull on ``wave`` (quasi-static, heave and pitch balanced at each crest
    position): the first harmonic about the mean and the mean shift (``hull gm-wave``)."""
    cos_heading = abs(math.cos(wave.heading))
    heading_deg = math.degrees(wave.heading)
    if wave.amplitude == 0:
        return Parametric(0.0, source="the hull in calm water (wave amplitude 0)", wave_length=wave.length,
                          wave_amplitude=0.0, half_range=0.0)
    if cos_heading < math.cos(math.radians(OBLIQUE_LIMIT_DEG)):
        return Parametric(0.0, source=f"none: heading {heading_deg:g} deg is more than {OBLIQUE_LIMIT_DEG:g} deg from "
                                      "head or following seas (no GM variation along the ship is modelled)",
                          wave_length=wave.length, wave_amplitude=wave.amplitude)
    length = wave.length / cos_heading
    passage = gm_along_wave(loading.offsets, loading.kg, length, 2 * wave.amplitude, positions, loading.draft,
                            loading.displacement, loading.density)
    if passage.attrs["problems"] != "none":
        mass = hydrostatics(loading.offsets, loading.kg, loading.draft, loading.displacement, loading.density)["displacement"]
        fix = (f"the loading is light ({mass:.4g} kg, under {100 * LIGHT_LOADING:g} % of what the hull displaces to its "
               "deck): check the [hull] displacement (in kg)" if light_loading(loading.offsets, mass, loading.density)
               else "give a smaller amplitude")
        raise ShiprollInputError(f"{source}: a wave {length:.4g} m long and {2 * wave.amplitude:.4g} m high: "
                                 f"{passage.attrs['problems']}; {fix}")
    along = "" if cos_heading > 0.9999 else f" (apparent length {length:.4g} m at heading {heading_deg:g} deg)"
    return Parametric(
        delta_gm=passage.attrs["delta_gm"], phase=0.0, mean_shift=passage.attrs["mean_gm_shift"],
        source=f"the hull on the wave (lambda = {wave.length:.4g} m, A = {wave.amplitude:.4g} m){along}: first harmonic "
               "of GM along the wave about its mean, quasi-static, heave and pitch balanced",
        half_range=passage.attrs["delta_gm_half_range"], wave_length=wave.length, wave_amplitude=wave.amplitude)


def resolve_study(study: StudyFile) -> StudyFile:
    """A study file with its ship made plain: a [ship] that names a hull becomes a ``RollShip`` from
    that hull, and without a hand-set [parametric] the GM variation comes from the hull on the
    [waves] wave. A [tank] in a ship with a hull must fit in it
    (:func:`shiproll.descriptions.tank.check_tank_fits`). Other files come back unchanged."""
    ship = study.ship
    if not isinstance(ship, HullShip):
        if study.tank is not None and ship is not None:
            check_tank_mass(study.tank, ship.displacement, f"{study.path} [tank]")
        return study
    loading = ship.loading
    if ship.replaced:
        warn(f"{study.path}: the hull {ship.hull_file.name} replaces {', '.join(ship.replaced)} of this file "
             "(displacement, GM, GZ and the GM variation come from the hull)")
    parametric = study.parametric
    if parametric is None and study.waves is not None:
        parametric = gm_variation(loading, study.waves.wave, source=f"{study.path} [waves]")
    if study.tank is not None:
        x_g = hydrostatics(loading.offsets, loading.kg, loading.draft, loading.displacement, loading.density)["lcb"]
        check_tank_fits(study.tank, loading.offsets, loading.kg, float(x_g), f"{study.path} [tank]")
    rolled = roll_ship(ship)
    if study.tank is not None:
        check_tank_mass(study.tank, rolled.displacement, f"{study.path} [tank]")
    return replace(study, ship=rolled, parametric=parametric)

