"""Design operations on the U-tank of a coupled model file (Neves et al. 2007 Figs. 8-11 vary them):
remove the tank, place a tank preset in the ship, change its tuning, fluid-mass ratio and damping.

Conventions, stated once:

- tuning ratio w_t / w4: w_t the tank's natural frequency by the physical formula, Lloyd's
  w_t^2 = 2 g h_d / (w w_r + 2 h_r h_d) (Ribeiro e Silva et al. (2011) eq. 3; the formula behind
  Neves et al. (2007) Table 2 gives other numbers and is not used to size a tank, docs/theory.md
  section 6); w4 the ship's calm-water roll natural frequency with the tank fluid frozen, the
  reference of the maps' frequency axis (``shiproll.studies.coupled``);
- fluid-mass ratio: fluid mass at rest / ship displacement;
- a tuning is reached by the duct height, a fluid mass by the tank length
  (``shiproll.studies.tank.retuned_tank``); the damping is the tank's damping ratio eta_t
  (Ribeiro e Silva et al. (2011) eq. 4);
- a tank preset placed in a ship with a hull sits where the ship's own tank sat (its L_x, L_z), or
  where the preset says, and its cross-section (every width and height, about the duct centreline)
  is scaled by one factor to the largest that fits the hull with :data:`SIDE_MARGIN` of half-breadth
  to spare and its top under the deck edge, at the length that holds the fluid mass
  (``shiproll.descriptions.tank.tank_clearances``). A tank that shiproll sizes is sized physically
  (``formulation = "lloyd"``).
"""

import math
from dataclasses import dataclass, replace

import numpy as np

from shiproll.descriptions.coupled import TANK_KINDS, HullModelShip, MathieuRoll, ModelFile, TankPlacement
from shiproll.descriptions.ship import RollShip
from shiproll.descriptions.tank import UTank, check_tank_fits, check_tank_mass, tank_clearances
from shiproll.errors import ShiprollInputError
from shiproll.models.hydrostatics import hydrostatics
from shiproll.models.tank import PHYSICAL, tank_coefficients
from shiproll.studies.tank import retuned_tank

DEFAULT_MASS_RATIO = 0.03  # the fluid-mass ratio of Neves et al. (2007) Figs. 5-9
SIDE_MARGIN = 0.1  # [m] half-breadth left between a placed tank and the hull (room for the side structure)
SCALES = np.geomspace(0.05, 20.0, 61)  # cross-section scales tried before the fit is refined
BISECTIONS = 40

_WITH_TANK = {"heave-roll-pitch": "heave-roll-pitch-tank", "roll-mathieu": "roll-tank"}
_WITHOUT_TANK = {v: k for k, v in _WITH_TANK.items()}


@dataclass(frozen=True)
class ShipRoom:
    """What sizing a tank needs of the ship: displacement [kg], the roll natural frequency w4 [rad/s]
    (tank fluid frozen) and, for a ship with a hull, its offsets, KG [m] and the longitudinal
    position of G [m from the aft perpendicular] (None for the roll kinds: no hull to fit in)."""

    displacement: float | None
    natural_frequency: float
    offsets: object = None
    kg: float | None = None
    x_g: float | None = None


def ship_room(model: ModelFile) -> ShipRoom:
    """The :class:`ShipRoom` of a model file's ship: for a hull kind from its hydrostatics (G above
    the centre of buoyancy at rest, w4 = sqrt(Delta g GM / (I_x + A_44)), Conceição & Neves eq. 8c,
    as ``shiproll.studies.ship.roll_ship`` gives it), for a roll kind from its [ship] numbers."""
    if isinstance(model.ship, MathieuRoll):
        return ShipRoom(model.ship.displacement, model.ship.natural_frequency)
    ship: HullModelShip = model.ship
    loading = ship.ship.loading
    statics = hydrostatics(loading.offsets, loading.kg, loading.draft, loading.displacement, loading.density, loading.trim)
    roll = RollShip.from_particulars(displacement=statics["displacement"], gm=statics["gm"], name=ship.ship.name,
                                     displacement_checked=True, **ship.ship.particulars)
    return ShipRoom(float(statics["displacement"]), roll.natural_frequency, loading.offsets, loading.kg,
                    float(statics["lcb"]))


def tank_natural_frequency(tank: UTank) -> float:
    """w_t [rad/s] by the physical formula (Ribeiro e Silva et al. (2011) eq. 3), whatever the tank declares."""
    return tank_coefficients(tank, PHYSICAL).natural_frequency


def without_tank(model: ModelFile) -> ModelFile:
    """The same model with its tank removed: ``heave-roll-pitch-tank`` becomes ``heave-roll-pitch``,
    ``roll-tank`` becomes ``roll-mathieu``; a model without a tank comes back unchanged."""
    if model.kind not in TANK_KINDS:
        return model
    return replace(model, kind=_WITHOUT_TANK[model.kind], tank=None)


def _scaled(tank: UTank, scale: float) -> UTank:
    """The tank with every width and height of its cross-section multiplied by ``scale``."""
    return replace(tank, duct_width=tank.duct_width * scale, reservoir_width=tank.reservoir_width * scale,
                   duct_height=tank.duct_height * scale, fluid_height=tank.fluid_height * scale,
                   reservoir_height=tank.reservoir_height * scale)


def _sized(tank: UTank, room: ShipRoom, tuning_ratio, mass_ratio, source: str) -> UTank:
    """The tank at ``tuning_ratio`` (None: its own duct height) holding ``mass_ratio`` of the displacement
    (None: its own length), sized physically."""
    mass = tank.fluid_mass if mass_ratio is None else mass_ratio * _displacement(room, source)
    if tuning_ratio is None:
        return replace(tank, length=tank.length * mass / tank.fluid_mass, formulation=PHYSICAL)
    return retuned_tank(tank, tuning_ratio * room.natural_frequency, mass)


def _displacement(room: ShipRoom, source: str) -> float:
    if room.displacement is None:
        raise ShiprollInputError(f"{source}: displacement: needed to size a tank by its fluid-mass ratio")
    return room.displacement


def _fits(tank: UTank, room: ShipRoom) -> bool:
    clear = tank_clearances(tank, room.offsets, room.kg, room.x_g)
    return clear["side"] >= SIDE_MARGIN and clear["deck"] >= 0.0


def fitted_tank(tank: UTank, room: ShipRoom, *, tuning_ratio=None, mass_ratio=DEFAULT_MASS_RATIO,
                source: str = "--tank") -> tuple[UTank, float]:
    """``tank`` (already at its place in the ship) with its cross-section scaled to the largest that
    fits the hull (module docstring), at ``tuning_ratio`` and ``mass_ratio``; returns the tank and
    the scale applied. A ship without a hull (roll kinds) keeps the cross-section (scale 1)."""
    def candidate(scale):
        try:
            return _sized(_scaled(tank, scale), room, tuning_ratio, mass_ratio, source)
        except ShiprollInputError:
            return None

    if room.offsets is None:
        return _sized(tank, room, tuning_ratio, mass_ratio, source), 1.0
    ok = [s for s in SCALES if (c := candidate(s)) is not None and _fits(c, room)]
    if not ok:
        raise ShiprollInputError(
            f"{source}: no scale of the tank {tank.name!r} fits the hull with its duct {tank.duct_height_above_roll_axis:g} m "
            f"above G at fluid-mass ratio {mass_ratio if mass_ratio is not None else 'as given'}: move it "
            "(duct_height_above_roll_axis, longitudinal_position) or ask for less fluid")
    lo = max(ok)
    higher = SCALES[SCALES > lo]
    if higher.size:
        hi = float(higher[0])
        for _ in range(BISECTIONS):
            mid = 0.5 * (lo + hi)
            c = candidate(mid)
            lo, hi = (mid, hi) if c is not None and _fits(c, room) else (lo, mid)
    return candidate(lo), float(lo)


def with_tank_design(model: ModelFile, tank: UTank | None = None, *, tuning_ratio: float | None = None,
                     mass_ratio: float | None = None, damping_ratio: float | None = None,
                     room: ShipRoom | None = None) -> ModelFile:
    """The model file with its tank designed as asked.

    Parameters
    ----------
    model : ModelFile
    tank : UTank or None
        A tank (a preset) to place in the ship instead of its own: at the place of the ship's tank
        if it has one (L_x, L_z and the fluid-equation extras kept), else at the preset's own;
        scaled to fit the hull and holding ``mass_ratio`` (default 3 %) of the displacement. The
        model becomes its kind with a tank. None: the model's own tank is changed, its shape kept.
    tuning_ratio : float or None
        w_t / w4 by the physical formula [-], reached by the duct height; None keeps the duct height.
    mass_ratio : float or None
        Fluid mass / displacement [-], reached by the tank length; None keeps the length (a placed
        preset: 3 %).
    damping_ratio : float or None
        The tank's damping ratio eta_t [-]; None keeps it.
    room : ShipRoom or None
        The ship's :func:`ship_room` if already computed.

    Returns
    -------
    ModelFile
        With the tank checked to fit in the hull and to hold less fluid than the ship displaces.
    """
    source = f"{model.path} [tank]"
    for name, value, ok, expected in (
            ("tuning_ratio", tuning_ratio, lambda v: v > 0, "> 0"),
            ("mass_ratio", mass_ratio, lambda v: 0 < v < 1, "between 0 and 1 (a fraction, not a percentage)"),
            ("damping_ratio", damping_ratio, lambda v: 0 <= v < 1, "from 0 to 1")):
        if value is not None and not (math.isfinite(value) and ok(value)):
            raise ShiprollInputError(f"{source}: {name}: expected {expected}, received {value!r}")
    if tank is None and tuning_ratio is None and mass_ratio is None and damping_ratio is None:
        return model
    if tank is None and model.tank is None:
        raise ShiprollInputError(f"{source}: the {model.kind} model has no tank to change; give a tank (--tank PRESET)")
    room = room or ship_room(model)
    if tank is None:
        placement = model.tank
        designed = placement.tank
        if tuning_ratio is not None or mass_ratio is not None:
            designed = _sized(designed, room, tuning_ratio, mass_ratio, source)
    else:
        placement = model.tank or TankPlacement.of(tank)
        placed = replace(tank, longitudinal_position=placement.lx, duct_height_above_roll_axis=placement.lz)
        designed, _ = fitted_tank(placed, room, tuning_ratio=tuning_ratio,
                                  mass_ratio=DEFAULT_MASS_RATIO if mass_ratio is None else mass_ratio, source=source)
    if damping_ratio is not None:
        designed = replace(designed, damping_ratio=damping_ratio)
    if tank is None and designed is not model.tank.tank:
        # the model's own tank redesigned says what it now is, not what it was (a preset keeps its name)
        share = designed.fluid_mass / room.displacement if room.displacement else None
        described = (f"{share * 100:.3g} % U-tank, " if share else "U-tank, ") + \
            f"w_t/w4 = {tank_natural_frequency(designed) / room.natural_frequency:.3g}, eta_t = {designed.damping_ratio:.3g}"
        designed = replace(designed, name=f"{described} (from {designed.name})")
    if room.offsets is not None:
        check_tank_fits(designed, room.offsets, room.kg, room.x_g, source)
    if room.displacement is not None:
        check_tank_mass(designed, room.displacement, source)
    kind = model.kind if model.kind in TANK_KINDS else _WITH_TANK[model.kind]
    return replace(model, kind=kind, tank=TankPlacement.of(designed, **placement.extras))


def resolved_with(resolved, model: ModelFile):
    """``resolved`` (``shiproll.studies.coupled.resolve_model`` of a model of the same ship) with
    the kind and tank of ``model``: the hull's hydrostatics, restoring and tables are not computed
    again for every tank design."""
    return replace(resolved, kind=model.kind, tank=model.tank if model.kind in TANK_KINDS else None)


def tank_design(model: ModelFile, room: ShipRoom | None = None) -> dict:
    """The tank's design numbers in the conventions of the module docstring: its name, physical
    natural frequency [rad/s], tuning ratio w_t / w4, fluid mass [kg], fluid-mass ratio and damping
    ratio; ``{"tank": "none"}`` without a tank."""
    if model.tank is None or model.kind not in TANK_KINDS:
        return {"tank": "none"}
    room = room or ship_room(model)
    tank = model.tank.tank
    wt = tank_natural_frequency(tank)
    return {"tank": tank.name, "tank_natural_frequency": wt, "tank_tuning_ratio": wt / room.natural_frequency,
            "tank_fluid_mass": tank.fluid_mass,
            "tank_mass_ratio": tank.fluid_mass / room.displacement if room.displacement else math.nan,
            "tank_damping_ratio": tank.damping_ratio,
            "tank_tuning_convention": "physical (Lloyd): w_t from Ribeiro e Silva et al. (2011) eq. 3, "
                                      "w4 with the tank fluid frozen"}


__all__ = ["DEFAULT_MASS_RATIO", "SIDE_MARGIN", "ShipRoom", "fitted_tank", "resolved_with", "ship_room", "tank_design",
           "tank_natural_frequency", "with_tank_design", "without_tank"]
