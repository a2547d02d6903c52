"""Tank design on a coupled model file (shiproll.studies.coupled_design): tuning by the duct height
(physical formula, Ribeiro e Silva et al. (2011) eq. 3, checked from the dimensions), fluid mass by
the length (checked from the volume), a preset scaled to the largest cross-section that fits the
hull, the tank removed, and bad input."""

import math

import pytest

from shiproll.descriptions.constants import GRAVITY
from shiproll.descriptions.coupled import load_model_file
from shiproll.descriptions.presets import COUPLED, preset_path, tank_preset
from shiproll.descriptions.tank import tank_clearances
from shiproll.errors import ShiprollInputError
from shiproll.studies import coupled_design as design

ROLL_TANK = """
[model]
kind = "roll-tank"
[ship]
natural_frequency = 0.86
damping_ratio = 0.05
gm = 0.37
gm_variation_per_amplitude = 0.3
displacement = 170000.0
[tank]
duct_width = 3.6
reservoir_width = 1.0
duct_height = 0.2
fluid_height = 0.9
length = 1.9
"""


def lloyd_frequency(tank):
    """w_t from the dimensions: w_t^2 = 2 g h_d / (w w_r + 2 h_r h_d), w the reservoir centre distance."""
    w = tank.duct_width + tank.reservoir_width
    return math.sqrt(2 * GRAVITY * tank.duct_height / (w * tank.reservoir_width + 2 * tank.fluid_height * tank.duct_height))


def fluid_mass(tank):
    """Full duct under both reservoirs plus the two columns above it, times the density."""
    duct = (tank.duct_width + 2 * tank.reservoir_width) * tank.duct_height * tank.length
    columns = 2 * tank.reservoir_width * tank.length * (tank.fluid_height - tank.duct_height / 2)
    return tank.fluid_density * (duct + columns)


@pytest.fixture(scope="module")
def trawler():
    model = load_model_file(preset_path("trawler", COUPLED))
    return model, design.ship_room(model)


def test_ship_room_of_the_default_ship(trawler):
    model, room = trawler
    # trawler_hull.toml: 170 t, GM 0.370 m; w4 = sqrt(Delta g GM / (I + A44)) = 0.86 rad/s (trawler.toml)
    assert room.displacement == pytest.approx(170e3, rel=1e-6)
    assert room.natural_frequency == pytest.approx(0.860, abs=0.002)
    assert room.kg == model.ship.ship.loading.kg and room.offsets is model.ship.ship.loading.offsets


def test_the_default_tank_is_tuned_to_w4_at_3_percent(trawler):
    numbers = design.tank_design(*trawler)
    assert numbers["tank_tuning_ratio"] == pytest.approx(1.0, abs=1e-3)
    assert numbers["tank_mass_ratio"] == pytest.approx(0.03, abs=1e-4)
    assert numbers["tank_natural_frequency"] == pytest.approx(lloyd_frequency(trawler[0].tank.tank), rel=1e-12)


@pytest.mark.parametrize("tuning,mass,damping", [(0.9, 0.01, 0.3), (1.3, 0.05, 0.2), (1.1, None, None),
                                                 (1.2, 0.02, 0.0)])  # an undamped tank is a design too
def test_tuning_mass_and_damping_reach_what_was_asked(trawler, tuning, mass, damping):
    model, room = trawler
    changed = design.with_tank_design(model, tuning_ratio=tuning, mass_ratio=mass, damping_ratio=damping, room=room)
    tank, old = changed.tank.tank, model.tank.tank
    assert lloyd_frequency(tank) == pytest.approx(tuning * room.natural_frequency, rel=1e-10)
    assert fluid_mass(tank) == pytest.approx((mass or fluid_mass(old) / room.displacement) * room.displacement, rel=1e-10)
    assert tank.damping_ratio == (damping if damping is not None else old.damping_ratio)
    # the tuning moves the duct height only, the mass the length only: widths and place kept
    assert (tank.duct_width, tank.reservoir_width, tank.fluid_height) == (old.duct_width, old.reservoir_width,
                                                                         old.fluid_height)
    assert (changed.tank.lx, changed.tank.lz) == (model.tank.lx, model.tank.lz)
    assert tank.formulation == "lloyd" and changed.kind == model.kind
    # the design numbers say what was built
    numbers = design.tank_design(changed, room)
    assert numbers["tank_tuning_ratio"] == pytest.approx(tuning, rel=1e-10)
    assert numbers["tank_mass_ratio"] == pytest.approx(fluid_mass(tank) / room.displacement, rel=1e-12)


def test_a_higher_tuning_needs_a_taller_duct(trawler):
    # d(w_t^2)/d(h_d) > 0 in Lloyd's formula: a faster tank has the taller duct
    model, room = trawler
    heights = [design.with_tank_design(model, tuning_ratio=r, room=room).tank.tank.duct_height for r in (0.9, 1.0, 1.3)]
    assert heights == sorted(heights) and heights[0] < heights[-1]


@pytest.mark.parametrize("name", ["neves2007-3", "omae2011"])
def test_a_preset_is_scaled_to_the_largest_section_that_fits(trawler, name):
    model, room = trawler
    preset = tank_preset(name)
    placed = design.with_tank_design(model, preset, room=room)
    tank = placed.tank.tank
    assert placed.kind == "heave-roll-pitch-tank" and tank.name == name
    assert fluid_mass(tank) == pytest.approx(0.03 * room.displacement, rel=1e-10)
    assert (placed.tank.lx, placed.tank.lz) == (model.tank.lx, model.tank.lz)  # where the ship's tank was
    scale = tank.duct_width / preset.duct_width
    for attr in ("reservoir_width", "duct_height", "fluid_height", "reservoir_height"):  # one factor for the section
        assert getattr(tank, attr) == pytest.approx(scale * getattr(preset, attr), rel=1e-9)
    clear = tank_clearances(tank, room.offsets, room.kg, room.x_g)
    assert clear["side"] >= design.SIDE_MARGIN - 1e-9 and clear["deck"] >= -1e-9
    # 1 % more section no longer fits (at the length that holds the same fluid)
    grown = design._sized(design._scaled(tank, 1.01), room, None, 0.03, "test")
    assert not design._fits(grown, room)


def test_a_preset_with_a_tuning_and_a_mass(trawler):
    model, room = trawler
    placed = design.with_tank_design(model, tank_preset("neves2007-1"), tuning_ratio=1.2, mass_ratio=0.02, room=room)
    tank = placed.tank.tank
    assert lloyd_frequency(tank) == pytest.approx(1.2 * room.natural_frequency, rel=1e-10)
    assert fluid_mass(tank) == pytest.approx(0.02 * room.displacement, rel=1e-10)


def test_without_tank_and_back(trawler, tmp_path):
    model, room = trawler
    bare = design.without_tank(model)
    assert bare.kind == "heave-roll-pitch" and bare.tank is None and design.tank_design(bare, room) == {"tank": "none"}
    assert design.without_tank(bare) is bare
    back = design.with_tank_design(bare, tank_preset("neves2007-2"), room=room)
    assert back.kind == "heave-roll-pitch-tank" and back.tank.lz == 0.0  # no ship's tank: the preset's own place
    path = tmp_path / "roll.toml"
    path.write_text(ROLL_TANK)
    roll = load_model_file(path)
    assert design.without_tank(roll).kind == "roll-mathieu"
    # a ship without a hull keeps the preset's section (nothing to fit in), the length sets the mass
    placed = design.with_tank_design(design.without_tank(roll), tank_preset("neves2007-2"), mass_ratio=0.02)
    assert placed.kind == "roll-tank" and placed.tank.tank.duct_width == tank_preset("neves2007-2").duct_width
    assert fluid_mass(placed.tank.tank) == pytest.approx(0.02 * 170e3, rel=1e-10)


@pytest.mark.parametrize("changes,words", [
    ({"mass_ratio": 3.0}, ["mass_ratio", "fraction", "3.0"]),
    ({"tuning_ratio": 0.0}, ["tuning_ratio", "> 0"]),
    ({"tuning_ratio": math.nan}, ["tuning_ratio"]),
    ({"damping_ratio": 1.5}, ["damping_ratio", "1.5"]),
    ({"tuning_ratio": 5.0}, ["no duct height"]),  # w_t^2 >= g / h_r: the reservoir columns alone are slower
])
def test_bad_designs_are_one_line_errors(trawler, changes, words):
    model, room = trawler
    with pytest.raises(ShiprollInputError) as err:
        design.with_tank_design(model, room=room, **changes)
    assert "\n" not in str(err.value) and all(w in str(err.value) for w in words)


def test_changing_a_tank_that_is_not_there(trawler):
    model, room = trawler
    with pytest.raises(ShiprollInputError, match="no tank to change"):
        design.with_tank_design(design.without_tank(model), tuning_ratio=1.0, room=room)


def test_a_flat_tank_is_scaled_until_the_sides_leave_the_margin(trawler):
    # low and wide: the hull's sides, not the deck, stop the scaling, SIDE_MARGIN from the plating
    from shiproll.descriptions.tank import UTank

    model, room = trawler
    flat = UTank(duct_width=3.0, reservoir_width=1.0, duct_height=0.05, fluid_height=0.15, length=1.0,
                 reservoir_height=0.3, name="flat")
    placed = design.with_tank_design(model, flat, room=room).tank.tank
    clear = tank_clearances(placed, room.offsets, room.kg, room.x_g)
    assert clear["side"] == pytest.approx(design.SIDE_MARGIN, abs=1e-6) and clear["deck"] > 0.1
    assert placed.duct_width > flat.duct_width  # scaled up to the beam
