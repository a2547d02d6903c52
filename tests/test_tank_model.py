"""Lloyd's U-tank model (Ribeiro e Silva et al. 2011) and Neves et al.'s formulation: exact cases, physics, published data."""

import math
from dataclasses import replace

import numpy as np
import pytest

from shiproll.descriptions import GRAVITY, RollShip
from shiproll.descriptions.presets import TANK_PRESETS, tank_preset
from shiproll.descriptions.tank import UTank, tank_from_neves2007
from shiproll.errors import ShiprollInputError
from shiproll.models.tank import (
    ShipTankModel,
    coupled_response,
    free_surface_gm_loss,
    prescribed_roll_response,
    tank_coefficients,
)
from shiproll.studies.tank import retuned_tank, roll_rao, roll_time_domain, tank_info, tank_response, tuning_study


@pytest.fixture
def ship_tank():
    ship = RollShip.from_particulars(displacement=170e3, gm=0.37, roll_radius_of_gyration=2.0,
                                     added_inertia_fraction=0.2266, roll_damping_ratio=0.05)
    tank = retuned_tank(replace(tank_preset("neves2007-2"), duct_height_above_roll_axis=2.0),
                        ship.natural_frequency, 0.03 * ship.displacement)
    return ship, tank


def test_omae2011_natural_frequency_is_about_1_3_rad_s():
    # Ribeiro e Silva et al. 2011: "theoretical undamped natural frequency of 1.3 [rad/s]", eq. 3
    tank = tank_preset("omae2011")
    c = tank_coefficients(tank)
    w, wr, hd, hr = 1.41, 0.19, 0.026, 0.539
    assert c.natural_frequency == pytest.approx(math.sqrt(2 * GRAVITY * hd / (w * wr + 2 * hr * hd)), rel=1e-12)
    assert c.natural_frequency == pytest.approx(1.31, abs=0.01)
    assert c.q_t == pytest.approx(1000 * wr * 0.227 * w**2 / 2)
    assert c.b_tt == pytest.approx(2 * 0.168 * math.sqrt(c.a_tt * c.c_tt))


@pytest.mark.parametrize("row,omega_t,ratio", [(1, 0.773, 0.9), (2, 0.859, 1.0), (3, 0.944, 1.1), (4, 1.030, 1.2), (5, 1.116, 1.3)])
def test_neves2007_Table2_natural_frequencies(row, omega_t, ratio):
    tank = tank_preset(f"neves2007-{row}")
    c = tank_coefficients(tank, "neves2007")  # the paper's formula, asked for by name to reproduce its table
    assert c.natural_frequency == pytest.approx(omega_t, abs=0.001)
    assert c.natural_frequency / 0.859 == pytest.approx(ratio, abs=0.002)  # w4 = 0.859 rad/s (Neves et al. 2007 Table 2)
    lloyd = tank_coefficients(tank, "lloyd").natural_frequency
    assert 0.85 < lloyd / c.natural_frequency < 0.92  # Lloyd's formula: about 10 % lower


def test_neves2007_builder_matches_preset():
    a = tank_from_neves2007(3.0, 1.5, 1.5, 0.304, 1.0, damping_ratio=0.2, name="x")
    assert tank_coefficients(a, "neves2007").natural_frequency == pytest.approx(
        tank_coefficients(tank_preset("neves2007-2"), "neves2007").natural_frequency)


def test_static_limit_free_surface_level_and_gm_loss(ship_tank):
    ship, tank = ship_tank
    c = tank_coefficients(tank)
    tau, moment = prescribed_roll_response(c, 0.0)
    assert tau == pytest.approx(-1.0)  # the free surface stays level: tau = -phi
    assert moment == pytest.approx(c.q_t * GRAVITY)  # heeling moment Q_t g phi
    # net static stiffness c44 - Q_t g: roll under a static moment M is M / (c44 - Q_t g)
    phi, _ = coupled_response(ship, c, 0.0, 1.0)
    assert phi.real == pytest.approx(1.0 / (ship.roll_stiffness - c.q_t * GRAVITY), rel=1e-12)
    assert free_surface_gm_loss(tank, ship) == pytest.approx(c.q_t / ship.displacement)


def test_phase_is_minus_90_deg_at_the_tank_natural_frequency():
    c = tank_coefficients(tank_preset("omae2011"))
    _, moment = prescribed_roll_response(c, c.natural_frequency)
    assert math.degrees(np.angle(moment)) == pytest.approx(-90.0, abs=1e-9)


def test_eq10_eq11_closed_forms():
    c = tank_coefficients(tank_preset("omae2011"))
    w = np.linspace(0.1, 3.0, 50)
    omega = w / c.natural_frequency
    _, moment = prescribed_roll_response(c, w)
    eq10 = c.q_t * GRAVITY * (1 - c.a_t4 / c.a_tt * omega**2) ** 2 / np.sqrt((1 - omega**2) ** 2 + 4 * c.damping_ratio**2 * omega**2)
    assert np.allclose(np.abs(moment), eq10, rtol=1e-12)
    alpha = np.angle(moment)
    assert np.allclose(np.tan(alpha), -2 * c.damping_ratio * omega / (1 - omega**2), rtol=1e-9)
    assert np.all(alpha <= 0) and np.all(alpha > -np.pi)


def test_tank_only_dissipates_energy_under_prescribed_roll():
    c = tank_coefficients(tank_preset("omae2011"))
    w = np.linspace(0.05, 5, 200)
    _, moment = prescribed_roll_response(c, w)
    # work by the tank on the ship per cycle: pi phi0^2 Im(F/phi) <= 0, and equals -pi w b |tau|^2
    ds = tank_response(tank_preset("omae2011"), w)
    assert np.all(moment.imag <= 0)
    assert np.allclose(-np.pi * moment.imag, ds["energy_absorbed"].values, rtol=1e-10)


def test_frequency_and_time_domain_agree_at_small_amplitude(ship_tank):
    ship, tank = ship_tank
    w = 0.9 * ship.natural_frequency
    td = roll_time_domain(ship, tank, w, 0.005, duration=120 * 2 * math.pi / w)
    fd = roll_rao(ship, tank, np.array([w]))
    assert td.attrs["roll_amplitude"] == pytest.approx(float(fd.roll_rao_with_tank[0]) * 0.005, rel=1e-5)
    assert td.attrs["tank_amplitude"] == pytest.approx(float(fd.tank_rao[0]) * 0.005, rel=1e-5)


def test_quadratic_tank_damping_only_matters_at_large_amplitude(ship_tank):
    ship, tank = ship_tank
    w = ship.natural_frequency
    duration = 100 * 2 * math.pi / w
    b2 = 5e5
    small = [roll_time_domain(ship, tank, w, 1e-5, duration, q).attrs["roll_amplitude"] for q in (0.0, b2)]
    large = [roll_time_domain(ship, tank, w, 0.05, duration, q).attrs["roll_amplitude"] for q in (0.0, b2)]
    assert small[1] == pytest.approx(small[0], rel=1e-3)
    assert abs(large[1] / large[0] - 1) > 0.02


def test_time_domain_energy_balance_without_forcing(ship_tank):
    ship, tank = ship_tank
    c = tank_coefficients(tank)
    model = ShipTankModel(ship, c, 0.0, 1.0)
    from scipy.integrate import solve_ivp

    sol = solve_ivp(model.rhs, (0, 60), [0.1, 0.0, 0.0, 0.0], rtol=1e-10, atol=1e-12, dense_output=True)
    t = np.linspace(0, 60, 600)
    phi, tau, p, q = sol.sol(t)
    m = model.mass_matrix()
    kinetic = 0.5 * (m[0, 0] * p**2 + 2 * m[0, 1] * p * q + m[1, 1] * q**2)
    potential = 0.5 * (ship.roll_stiffness * phi**2 + 2 * c.c_t4 * phi * tau + c.c_tt * tau**2)
    energy = kinetic + potential
    assert np.all(np.diff(energy) <= 1e-9 * energy[0])  # only dissipated


def test_tank_reduces_resonant_roll_and_tuning_study(ship_tank):
    ship, tank = ship_tank
    ds = roll_rao(ship, tank, np.linspace(0.3, 2.0, 500))
    assert ds.attrs["peak_roll_reduction"] > 50
    # peak magnification of the bare ship 1 / (2 zeta sqrt(1 - zeta^2))
    assert float(ds["roll_rao_without_tank"].max()) == pytest.approx(1 / (2 * 0.05 * math.sqrt(1 - 0.05**2)), rel=1e-3)
    tuning = tuning_study(ship, tank, [0.8, 1.0, 1.2], [0.01, 0.03])
    assert np.all(np.isfinite(tuning.peak_roll_reduction))
    # a larger tank does more at resonance
    assert float(tuning.roll_reduction_at_w4.sel(tuning_ratio=1.0, mass_ratio=0.03)) > \
        float(tuning.roll_reduction_at_w4.sel(tuning_ratio=1.0, mass_ratio=0.01))


def test_retuned_tank_hits_its_targets_by_the_physical_formula(ship_tank):
    ship, tank = ship_tank
    for kind in ("lloyd", "neves2007"):  # whatever the tank's own formulation, shiproll sizes it physically
        t = retuned_tank(replace(tank, formulation=kind), 0.95, 4000.0)
        assert t.formulation == "lloyd"
        # Lloyd's eq. 3 written out: w_t^2 = 2 g h_d / (w w_r + 2 h_r h_d)
        w, wr, hr, hd = t.centre_distance, t.reservoir_width, t.fluid_height, t.duct_height
        assert math.sqrt(2 * GRAVITY * hd / (w * wr + 2 * hr * hd)) == pytest.approx(0.95, rel=1e-12)
        assert t.fluid_mass == pytest.approx(4000.0, rel=1e-12)


def test_info_reports_both_formulations_and_ship_numbers(ship_tank):
    ship, tank = ship_tank
    info = tank_info(tank, ship)
    assert float(info["natural_frequency_lloyd"]) != float(info["natural_frequency_neves2007"])
    assert info.attrs["physical_formulation"] == "lloyd" and "physical" in info["natural_frequency_lloyd"].attrs["long_name"]
    assert float(info["fluid_mass_fraction"]) == pytest.approx(0.03)
    assert float(info["gm_fluid"]) == pytest.approx(ship.gm - float(info["free_surface_gm_loss"]))


def test_all_presets_load_with_source():
    for name in TANK_PRESETS:
        tank = tank_preset(name)
        assert tank.source and tank.name == name


@pytest.mark.parametrize("change,match", [
    (dict(duct_height=0.0), "duct_height"),
    (dict(reservoir_width=-0.1), "reservoir_width"),
    (dict(fluid_height=1.2), "fluid above the reservoir top"),
    (dict(duct_height=1.2), "duct is taller than the reservoirs"),
    (dict(fluid_height=0.01), "duct must run full"),
    (dict(formulation="stigter"), "formulation"),
    (dict(damping_ratio=float("nan")), "damping_ratio"),
])
def test_impossible_geometry(change, match):
    base = dict(duct_width=1.22, reservoir_width=0.19, duct_height=0.026, fluid_height=0.539, length=0.227,
                reservoir_height=1.077)
    with pytest.raises(ShiprollInputError, match=match):
        UTank(**{**base, **change})


def test_neves2007_formulation_refuses_a_shape_it_cannot_describe():
    tank = UTank(duct_width=0.5, reservoir_width=0.2, duct_height=0.3, fluid_height=0.6, length=1.0, formulation="neves2007")
    with pytest.raises(ShiprollInputError, match="use formulation = 'lloyd'"):
        tank_coefficients(tank, "neves2007")


def test_responses_are_physical_whatever_the_tanks_formulation(ship_tank):
    """A tank that declares the paper's formulation is still computed physically, and it says so."""
    from shiproll.errors import ShiprollWarning

    ship, tank = ship_tank
    paper = replace(tank, formulation="neves2007")
    with pytest.warns(ShiprollWarning, match="physical"):
        declared = roll_rao(ship, paper, np.linspace(0.5, 1.3, 40))
    physical = roll_rao(ship, replace(tank, formulation="lloyd"), np.linspace(0.5, 1.3, 40))
    assert np.array_equal(declared.roll_rao_with_tank.values, physical.roll_rao_with_tank.values)


def test_uniform_tube_is_the_textbook_u_tube():
    """h_d = w_r: a tube of one cross-section whose fluid column is w + 2 h_r long oscillates at
    w_t^2 = 2 g / (w + 2 h_r) (Lloyd, physical); the Neves et al. Table 2 formula gives 2 g / (w - 2 h_r),
    and nothing at all once h_r >= w/2."""
    tube = UTank(duct_width=2.0, reservoir_width=0.3, duct_height=0.3, fluid_height=0.8, length=1.0)
    w, hr = tube.centre_distance, tube.fluid_height
    assert tank_coefficients(tube, "lloyd").natural_frequency == pytest.approx(math.sqrt(2 * GRAVITY / (w + 2 * hr)), rel=1e-12)
    assert tank_coefficients(tube, "neves2007").natural_frequency == pytest.approx(math.sqrt(2 * GRAVITY / (w - 2 * hr)), rel=1e-12)
    tall = replace(tube, fluid_height=1.2, reservoir_height=2.4)  # h_r = 1.2 > w / 2 = 1.15
    assert tank_coefficients(tall, "lloyd").natural_frequency == pytest.approx(math.sqrt(2 * GRAVITY / (w + 2 * 1.2)))
    with pytest.raises(ShiprollInputError, match="neves2007"):
        tank_coefficients(tall, "neves2007")


def test_beam_sea_static_limit_is_one_with_and_without_tank(ship_tank):
    """A very long beam wave tilts the apparent vertical by its slope: ship and fluid follow it, so
    roll / slope -> 1 and the fluid stays level with the apparent vertical (tau -> 0)."""
    ship, tank = ship_tank
    ds = roll_rao(ship, tank, np.array([1e-6, 0.3 * ship.natural_frequency]))
    assert float(ds.roll_rao_without_tank[0]) == pytest.approx(1.0, abs=1e-6)
    assert float(ds.roll_rao_with_tank[0]) == pytest.approx(1.0, abs=1e-6)
    assert float(ds.tank_rao[0]) == pytest.approx(0.0, abs=1e-6)
    # without the fluid's wave drive the static limit would be c44 / (c44 - Q_t g): the old error
    c = tank_coefficients(tank)
    phi, _ = coupled_response(ship, c, np.array([1e-6]), ship.roll_stiffness)
    assert abs(phi[0]) == pytest.approx(ship.roll_stiffness / (ship.roll_stiffness - c.c_tt), rel=1e-6)


def test_sign_and_phase_of_tau_in_the_coupled_response(ship_tank):
    """Under a roll moment: statically tau = -phi (the free surface stays level); far above the tank
    frequency tau/phi -> -a_t4/a_tt (the fluid lags behind by its inertia); at w_t the fluid lags roll
    by 90 deg when the tank is driven through the roll coupling."""
    ship, tank = ship_tank
    c = tank_coefficients(tank)
    phi, tau = coupled_response(ship, c, np.array([1e-5, 1.0e3, c.natural_frequency]), 1.0e5)
    ratio = tau / phi
    assert ratio[0].real == pytest.approx(-1.0, abs=1e-6) and abs(ratio[0].imag) < 1e-4
    assert ratio[1].real == pytest.approx(-c.a_t4 / c.a_tt, rel=1e-4) and abs(ratio[1].imag) < 1e-4
    coupling = c.c_t4 - c.natural_frequency**2 * c.a_t4
    assert coupling > 0
    assert np.degrees(np.angle(ratio[2])) == pytest.approx(90.0, abs=1e-9)


def test_default_tank_fits_in_the_default_ship_and_is_tuned_physically():
    from shiproll.descriptions.files import load_study
    from shiproll.descriptions.presets import preset_path
    from shiproll.studies.ship import resolve_study

    study = resolve_study(load_study(preset_path("trawler-tank")))  # raises if the tank does not fit
    info = tank_info(study.tank, study.ship)
    assert study.tank.formulation == "lloyd"
    assert float(info["tuning_ratio_physical"]) == pytest.approx(1.0, abs=2e-3)
    assert float(info["fluid_mass_fraction"]) == pytest.approx(0.03, abs=1e-4)
    assert float(info["tuning_ratio"]) == float(info["tuning_ratio_physical"])
    # the same tank by the paper's formula would be called 1.07 omega_4
    assert float(info["natural_frequency_neves2007"]) / study.ship.natural_frequency == pytest.approx(1.076, abs=0.005)


@pytest.mark.parametrize("edit,match", [
    (("duct_width = 3.6", "duct_width = 4.8"), "does not fit in the hull"),
    (("duct_height_above_roll_axis = -0.5178", "duct_height_above_roll_axis = 0.0"), "above the deck edge"),
    (("length = 1.8726", "length = 30.0"), "beyond the hull's ends"),
])
def test_a_tank_that_does_not_fit_its_ship_is_an_error(tmp_path, edit, match):
    from shiproll.descriptions.files import load_study
    from shiproll.descriptions.presets import preset_path
    from shiproll.studies.ship import resolve_study

    text = preset_path("trawler-tank").read_text().replace(*edit).replace(
        'hull = "trawler_hull.toml"', f'hull = "{preset_path("trawler-hull")}"')
    path = tmp_path / "tank.toml"
    path.write_text(text)
    with pytest.raises(ShiprollInputError, match=match):
        resolve_study(load_study(path))


def test_duct_uncovering_heel_against_the_clipped_tank_section():
    """Independent geometry: the tank's cross-section (shapely), the fluid area kept by solving for the
    level of an inclined free surface; below the reported heel the duct is full, above it air enters."""
    shapely = pytest.importorskip("shapely")
    from scipy.optimize import brentq
    from shapely.geometry import Polygon, box

    tank = UTank(duct_width=3.6, reservoir_width=1.0, duct_height=0.2, fluid_height=0.9, length=1.0, reservoir_height=1.8)
    half = tank.duct_width / 2 + tank.reservoir_width
    hd = tank.duct_height
    inside = box(-half, -hd / 2, half, hd / 2).union(box(-half, 0, -tank.duct_width / 2, tank.reservoir_height)).union(
        box(tank.duct_width / 2, 0, half, tank.reservoir_height))
    area = inside.intersection(box(-half, -hd / 2, half, tank.fluid_height)).area
    duct = box(-half, -hd / 2, half, hd / 2)

    def fluid(heel):  # level surface z = c - y tan(heel) in tank axes, c keeping the fluid area
        def below(c):
            return Polygon([(-2 * half, -10), (2 * half, -10), (2 * half, c - 2 * half * math.tan(heel)),
                            (-2 * half, c + 2 * half * math.tan(heel))])
        c = brentq(lambda c: inside.intersection(below(c)).area - area, -5, 5, xtol=1e-12)
        return inside.intersection(below(c))

    phi_u = tank.duct_uncovering_heel
    assert duct.difference(fluid(phi_u - 0.002)).area < 1e-9  # duct still full
    assert duct.difference(fluid(phi_u + 0.002)).area > 1e-6  # air in the duct
    # the high reservoir fills to its top: the fluid's highest point reaches the tank top
    phi_f = tank.reservoir_filling_heel
    assert fluid(phi_f - 0.002).bounds[3] < tank.reservoir_height - 1e-4
    assert fluid(phi_f).bounds[3] == pytest.approx(tank.reservoir_height, abs=1e-6)
    assert shapely.__version__


def test_beam_sea_drive_of_the_fluid_at_every_frequency(ship_tank):
    """The tank row's wave forcing from first principles: in a long beam wave the ship moves with the
    water particles, whose lateral acceleration is y'' = -g alpha (deep water, slope alpha). The inertial
    body force -rho y'' on the duct fluid does work -rho y'' (w_r x_t) w dZ per reservoir level change dZ,
    and tau = 2 Z / w, so the generalised force on tau is rho w_r x_t (w^2 / 2) g alpha, the same at every
    frequency. Solving ship + tank with that forcing must give roll_rao's roll and tank RAOs."""
    ship, tank = ship_tank
    c = tank_coefficients(tank)
    w = tank.centre_distance
    drive = tank.fluid_density * tank.reservoir_width * tank.length * w**2 / 2 * GRAVITY  # per unit slope [N m]
    freqs = np.array([0.3, 0.6, 0.8, 0.86, 0.95, 1.2, 2.0])
    ds = roll_rao(ship, tank, freqs)
    for k, om in enumerate(freqs):
        ship_row = [ship.roll_stiffness - om**2 * ship.total_inertia + 1j * om * ship.roll_damping, c.c_t4 - om**2 * c.a_t4]
        tank_row = [c.c_t4 - om**2 * c.a_t4, c.c_tt - om**2 * c.a_tt + 1j * om * c.b_tt]
        phi, tau = np.linalg.solve(np.array([ship_row, tank_row]), np.array([ship.roll_stiffness, drive]))
        assert float(ds.roll_rao_with_tank[k]) == pytest.approx(abs(phi), rel=1e-10)
        assert float(ds.tank_rao[k]) == pytest.approx(abs(tau), rel=1e-10)


def test_a_tank_that_fits_at_its_top_but_not_at_its_bottom_is_refused(tmp_path):
    """The fit is checked at every height of the tank: lowered into the bilge (the hull narrows below
    about 1.5 m amidships) the default tank's reservoir tops still fit, its duct does not."""
    from shiproll.descriptions.files import hull_loading_file, load_study
    from shiproll.descriptions.presets import preset_path
    from shiproll.descriptions.tank import tank_clearances
    from shiproll.models.hydrostatics import hydrostatics
    from shiproll.studies.ship import resolve_study

    loading = hull_loading_file(preset_path("trawler-hull"))
    x_g = hydrostatics(loading.offsets, loading.kg, displacement=loading.displacement)["lcb"]
    tank = resolve_study(load_study(preset_path("trawler-tank"))).tank
    # independent: the hull's half-breadth on a fine (x, z) grid over the tank, linear between stations
    room = tank_clearances(tank, loading.offsets, loading.kg, x_g)
    xs = np.linspace(room["x_aft"], room["x_fore"], 61)
    zs = np.linspace(room["bottom_z"], room["top_z"], 301)
    stations = loading.offsets.stations
    breadth = np.array([[np.interp(x, stations, [np.interp(z, zz, yy, right=0.0) for zz, yy in loading.offsets.sections])
                         for z in zs] for x in xs])
    half_width = (tank.duct_width + 2 * tank.reservoir_width) / 2
    assert room["side"] == pytest.approx(breadth.min() - half_width, abs=2e-3)
    low = replace(tank, duct_height_above_roll_axis=0.8 + tank.duct_height / 2 - loading.kg)  # duct bottom at 0.8 m
    low_room = tank_clearances(low, loading.offsets, loading.kg, x_g)
    assert low_room["side"] < 0 and low_room["top_z"] < loading.offsets.depth
    at_top = min(np.interp(low_room["top_z"], zz, yy) for zz, yy in loading.offsets.sections[17:21])
    assert at_top > half_width  # its reservoir tops would fit: only the lower part is refused
    text = preset_path("trawler-tank").read_text().replace('hull = "trawler_hull.toml"', f'hull = "{preset_path("trawler-hull")}"')
    text = text.replace("duct_height_above_roll_axis = -0.5178", f"duct_height_above_roll_axis = {low.duct_height_above_roll_axis!r}")
    path = tmp_path / "low.toml"
    path.write_text(text)
    with pytest.raises(ShiprollInputError, match="does not fit in the hull"):
        resolve_study(load_study(path))
