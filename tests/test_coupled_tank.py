"""Nonlinear U-tank coupled to heave, roll and pitch (Neves et al. 2007 eqs. 5, 7, 8; Lagrange after
Holden, Perez & Fossen 2011): compiled kernel against the quadrature reference, Lloyd's linear limit
(Ribeiro e Silva et al. 2011 eqs. 2-4), statics, energy, effective gravity, symmetry, bad input."""

import math
import warnings
from dataclasses import replace

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from shiproll.descriptions import GRAVITY
from shiproll.descriptions.presets import tank_preset
from shiproll.descriptions.tank import UTank
from shiproll.errors import ShiprollInputError, ShiprollWarning
from shiproll.models.coupled_tank import (
    P_TAU_MAX,
    add_tank_terms,
    linear_limit,
    tank_energy_reference,
    tank_parameters,
    tank_terms_reference,
)
from shiproll.models.tank import tank_coefficients

EXTRAS = dict(head_loss=0.7, friction_factor=(0.316, 0.25), pump_power=800.0, pressure_difference=150.0,
              pump_reference_speed=0.05)


def _tanks():
    """Three tanks with every dimension different, the duct above or below G."""
    return [
        replace(tank_preset("neves2007-2"), formulation="lloyd", length=2.0, damping_ratio=0.3,
                duct_height_above_roll_axis=-1.2),
        replace(tank_preset("omae2011"), duct_height_above_roll_axis=0.35),
        UTank(duct_width=7.0, reservoir_width=0.9, duct_height=0.5, fluid_height=1.1, length=3.5, fluid_density=1025.0,
              damping_ratio=0.15, duct_height_above_roll_axis=0.8, reservoir_height=2.5),
    ]


def _kernel(p, q, v):
    mass, force = np.zeros((4, 4)), np.zeros(4)
    add_tank_terms(p, np.asarray(q, float), np.asarray(v, float), mass, force)
    return mass, force


def _scale(tank):
    """Q_t g [N m]: the size of the tank's moments."""
    return tank_coefficients(tank, "lloyd").c_tt


def _rotation(phi, theta):
    c, s, ct, st = math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta)
    return np.array([[ct, 0, st], [0, 1, 0], [-st, 0, ct]]) @ np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


# ----- cross-method: compiled kernel against the quadrature reference -----

@pytest.mark.parametrize("index", range(3))
@pytest.mark.parametrize("friction", [0.02, (0.316, 0.25), (64.0, 1.0)])
def test_kernel_matches_reference_with_every_parameter_nonzero(index, friction):
    tank = _tanks()[index]
    lx, lz = 3.7 - index, tank.duct_height_above_roll_axis
    extras = dict(EXTRAS, friction_factor=friction)
    p = tank_parameters(tank, lx, lz, **extras)
    rng = np.random.default_rng(10 + index)
    for _ in range(4):
        q = rng.uniform(-1, 1, 4) * [0.5, 0.5, 0.12, 0.6 * p[P_TAU_MAX]]
        v = rng.uniform(-1, 1, 4) * [0.8, 0.4, 0.15, 0.5]
        mass, force = _kernel(p, q, v)
        mass_ref, force_ref = tank_terms_reference(tank, lx, lz, q, v, **extras)
        scale = np.max(np.abs(mass_ref))
        # every entry takes part but the heave mass: the fluid's mass is the frozen fluid's
        assert np.count_nonzero(np.abs(mass_ref) > 1e-9 * scale) == 15 and np.all(force_ref != 0)
        np.testing.assert_allclose(mass, mass_ref, rtol=1e-6, atol=1e-9 * scale)
        np.testing.assert_allclose(force, force_ref, rtol=1e-6, atol=1e-9 * np.max(np.abs(force_ref)))


# ----- exact: linear limit is Lloyd's -----

@pytest.mark.parametrize("tank", _tanks())
def test_linear_limit_is_lloyd(tank):
    lin = linear_limit(tank, 2.5, tank.duct_height_above_roll_axis)
    lloyd = tank_coefficients(tank, "lloyd").as_dict()
    for key in ("a_tt", "c_tt", "a_t4", "c_t4", "b_tt"):
        assert lin[key] == pytest.approx(lloyd[key], rel=1e-13)


@pytest.mark.parametrize("tank", _tanks())
def test_kernel_linearises_to_the_linear_limit(tank):
    # mass and stiffness at rest, upright; damping from the tank row's derivative in tau'
    lx, lz = 2.5, tank.duct_height_above_roll_axis
    lin = linear_limit(tank, lx, lz)
    p = tank_parameters(tank, lx, lz)
    mass, force = _kernel(p, np.zeros(4), np.zeros(4))
    assert np.all(force == 0)
    expected = np.zeros((4, 4))
    expected[1, 3] = expected[3, 1] = lin["a_t4"]
    expected[3, 3] = lin["a_tt"]
    np.testing.assert_allclose(mass, expected, atol=1e-12 * lin["a_tt"])
    h = 1e-6
    stiffness = np.empty((4, 4))
    for j in range(4):
        e = np.zeros(4)
        e[j] = h
        stiffness[:, j] = -(_kernel(p, e, np.zeros(4))[1] - _kernel(p, -e, np.zeros(4))[1]) / (2 * h)
    expected = np.zeros((4, 4))
    expected[1, 3] = lin["c_t4"]  # symmetric coupling c_4t = c_t4
    expected[3, 1] = lin["c_t4"]
    expected[3, 3] = lin["c_tt"]
    np.testing.assert_allclose(stiffness, expected, atol=1e-6 * lin["c_tt"])
    e = np.array([0, 0, 0, h])
    b_tt = -(_kernel(p, np.zeros(4), e)[1][3] - _kernel(p, np.zeros(4), -e)[1][3]) / (2 * h)
    assert b_tt == pytest.approx(lin["b_tt"], rel=1e-6)


# ----- statics -----

@pytest.mark.parametrize("phi,theta", [(0.3, 0.0), (-0.45, 0.08), (0.7, -0.15)])
def test_level_fluid_in_a_heeled_ship_is_an_equilibrium(phi, theta):
    tank = _tanks()[0]
    lx, lz = 4.0, tank.duct_height_above_roll_axis
    p = tank_parameters(tank, lx, lz)
    b = tank.centre_distance / 2
    tau = -phi  # Z = b tan(tau): exactly level
    rot = _rotation(phi, theta)
    z = b * math.tan(tau)
    port = rot @ [lx, b, lz + tank.fluid_height + z]
    starboard = rot @ [lx, -b, lz + tank.fluid_height - z]
    assert port[2] == pytest.approx(starboard[2], abs=1e-12)  # both levels at one earth height
    force = _kernel(p, [0.1, phi, theta, tau], np.zeros(4))[1]
    assert abs(force[3]) < 1e-12 * _scale(tank)
    # off level, the tank row pushes the fluid back toward level (restoring, first order)
    for d in (-1e-3, 1e-3):
        assert -d * _kernel(p, [0.1, phi, theta, tau + d], np.zeros(4))[1][3] > 0


@pytest.mark.parametrize("phi,theta,tau", [(0.3, 0.0, -0.3), (-0.2, 0.1, 0.15), (0.5, -0.12, 0.2)])
def test_static_forces_are_the_weight_of_the_shifted_fluid(phi, theta, tau):
    # at rest the tank's generalised forces are those of the weight of the fluid moved from one
    # reservoir to the other (a slab of volume w_r x_t Z each side, signed), in earth axes: no net
    # vertical force, the moment about the ship's x axis (phi rotates about it in R_y(theta) R_x(phi))
    # and about the earth's y axis (theta), bow down positive
    tank = _tanks()[2]
    lx, lz = -2.0, tank.duct_height_above_roll_axis
    p = tank_parameters(tank, lx, lz)
    b, hr = tank.centre_distance / 2, tank.fluid_height
    z = b * math.tan(tau)
    volume = tank.reservoir_width * tank.length * z
    rot = _rotation(phi, theta)
    weight = np.array([0.0, 0.0, -tank.fluid_density * GRAVITY])
    moment = (np.cross(rot @ [lx, b, lz + hr + z / 2], weight * volume)
              + np.cross(rot @ [lx, -b, lz + hr - z / 2], -weight * volume))
    force = _kernel(p, [0.0, phi, theta, tau], np.zeros(4))[1]
    assert force[0] == pytest.approx(0.0, abs=1e-12 * _scale(tank))
    assert force[1] == pytest.approx(moment @ (rot @ [1, 0, 0]), rel=1e-12)
    assert force[2] == pytest.approx(moment @ [0, 1, 0], rel=1e-12)
    assert abs(force[1]) > 1e-2 * _scale(tank)
    # upright in pitch both slabs lie at one x; pitched, their heights put them at different x
    assert (abs(force[2]) > 1e-4 * _scale(tank)) == (theta != 0)


def test_free_surface_gm_loss():
    # at the level fluid of a small heel the tank heels the ship by Q_t g phi (the free-surface loss)
    tank = _tanks()[0]
    p = tank_parameters(tank, 0.0, tank.duct_height_above_roll_axis)
    phi = 1e-5
    assert _kernel(p, [0, phi, 0, -phi], np.zeros(4))[1][1] == pytest.approx(_scale(tank) * phi, rel=1e-8)


# ----- the model's validity -----

@pytest.mark.parametrize("tank,level_change", [
    # w = 7.9 m (b = 3.95 m), h_r = 1.1 m, h_d = 0.5 m, top 2.5 m: the low level reaches the duct top
    # h_d / 2 after falling h_r - h_d / 2 = 0.85 m, before the high one reaches the top (2.5 - 1.1 = 1.4 m)
    (_tanks()[2], 0.85),
    # the same with the top at 1.6 m: the high reservoir is full after 1.6 - 1.1 = 0.5 m, the duct still covered
    (replace(_tanks()[2], reservoir_height=1.6), 0.5),
    # the default ship's tank (data/trawler_tank.toml: w = 4.6 m, h_r = 0.9 m, h_d = 0.18631 m, top 1.8 m):
    # duct at 0.9 - 0.093155 = 0.806845 m, overflow at 0.9 m
    (UTank(duct_width=3.6, reservoir_width=1.0, duct_height=0.18631, fluid_height=0.9, reservoir_height=1.8,
           length=1.8726, fluid_density=1025.0, damping_ratio=0.2, duct_height_above_roll_axis=-0.5178), 0.806845),
])
def test_fluid_angle_limit_is_where_the_duct_uncovers_or_a_reservoir_overflows(tank, level_change):
    # Z = b tan(tau) along the reservoir walls: the limit of |tau| is atan(Z_max / b), Z_max the
    # smaller of the two level changes read from the tank's dimensions above
    b = tank.centre_distance / 2
    p = tank_parameters(tank, 0.0, tank.duct_height_above_roll_axis)
    assert p[P_TAU_MAX] == pytest.approx(math.atan(level_change / b), rel=1e-12)


# ----- energy -----

def test_energy_of_a_free_oscillation_is_constant():
    tank = replace(_tanks()[0], damping_ratio=0.0)
    lx, lz = 5.0, tank.duct_height_above_roll_axis
    p = tank_parameters(tank, lx, lz)
    mass_ship = np.diag([4.0e5, 4.0e5 * 2.2**2, 4.0e5 * 9.0**2, 0.0])
    stiffness = np.diag([3.0e6, 4.0e5 * GRAVITY * 0.6, 4.0e5 * GRAVITY * 40.0, 0.0])

    def rhs(t, y):
        q, v = y[:4], y[4:]
        mass, force = mass_ship.copy(), -stiffness @ q
        add_tank_terms(p, q, v, mass, force)
        return np.concatenate([v, np.linalg.solve(mass, force)])

    def energy(y):
        q, v = y[:4], y[4:]
        t_tank, v_tank = tank_energy_reference(tank, lx, lz, q, v)
        return 0.5 * v @ mass_ship @ v + 0.5 * q @ stiffness @ q + t_tank + v_tank

    y0 = np.array([0.3, 0.15, 0.04, 0.1, -0.2, 0.08, 0.02, -0.1])
    sol = solve_ivp(rhs, (0, 60), y0, method="DOP853", rtol=1e-11, atol=1e-12, dense_output=True)
    assert sol.success
    energies = np.array([energy(sol.sol(t)) for t in np.linspace(0, 60, 61)])
    tank_share = np.ptp([sum(tank_energy_reference(tank, lx, lz, sol.sol(t)[:4], sol.sol(t)[4:]))
                         for t in np.linspace(0, 60, 61)])
    assert tank_share > 0.05 * energies[0]  # the tank takes part in the exchange
    assert np.ptp(energies) < 1e-8 * energies[0]
    assert np.max(np.abs(sol.y[3])) < p[P_TAU_MAX]  # duct full throughout


@pytest.mark.parametrize("extras,sign", [(dict(head_loss=2.0), -1), (dict(friction_factor=(0.316, 0.25)), -1),
                                         (dict(friction_factor=(64.0, 1.0)), -1), (dict(pump_power=200.0), 1)])
def test_walls_and_head_loss_dissipate_the_pump_feeds(extras, sign):
    tank = replace(_tanks()[0], damping_ratio=0.0)
    p = tank_parameters(tank, 0.0, tank.duct_height_above_roll_axis, **extras)

    def rhs(t, y):
        q, v = np.array([0, 0, 0, y[0]]), np.array([0, 0, 0, y[1]])
        mass, force = _kernel(p, q, v)
        return [y[1], force[3] / mass[3, 3]]

    def energy(y):
        return sum(tank_energy_reference(tank, 0.0, tank.duct_height_above_roll_axis, [0, 0, 0, y[0]], [0, 0, 0, y[1]]))

    sol = solve_ivp(rhs, (0, 30), [0.2, 0.0], method="DOP853", rtol=1e-10, atol=1e-12, t_eval=np.linspace(0, 30, 31))
    change = np.diff([energy(y) for y in sol.y.T])
    assert np.all(sign * change > 0)


def test_air_pressure_difference_holds_the_levels_apart():
    # hydrostatics of the U at rest, upright: p_port - p_starboard = rho g (Z_starboard - Z_port) = -2 rho g Z
    tank = _tanks()[1]
    dp = 40.0
    p = tank_parameters(tank, 0.0, 0.0, pressure_difference=dp)
    z = -dp / (2 * tank.fluid_density * GRAVITY)
    tau = math.atan(z / (tank.centre_distance / 2))
    assert abs(_kernel(p, [0, 0, 0, tau], np.zeros(4))[1][3]) < 1e-12 * _scale(tank)
    assert _kernel(p, [0, 0, 0, 0.0], np.zeros(4))[1][3] < 0  # at rest level the port air pushes the fluid down


def test_dissipated_power_is_pressure_loss_times_flow_plus_wall_shear_times_speed():
    # power of the tank row's extra force, Q_tau tau', against the loss laws of the one-dimensional U:
    # K rho V_r^2 / 2 times the flow rate A_r V_r, and f rho V^2 / 8 on the walls wetted in the
    # reservoirs (2 h_r) and the duct (w) at their speeds (Neves et al. 2007, eq. 3-8)
    tank = _tanks()[2]
    k, c, m, nu = 1.3, 0.316, 0.25, 1.0e-6
    q, v = np.array([0.1, 0.2, 0.05, 0.1]), np.array([0.1, -0.2, 0.05, 0.3])
    rates = {}
    for name, extras in (("none", {}), ("head", dict(head_loss=k)), ("wall", dict(friction_factor=(c, m)))):
        rates[name] = _kernel(tank_parameters(tank, 1.0, -0.5, **extras), q, v)[1][3] * v[3]
    rho, wr, hd, hr, xt, w = (tank.fluid_density, tank.reservoir_width, tank.duct_height, tank.fluid_height,
                              tank.length, tank.centre_distance)
    speed = w / 2 / math.cos(q[3]) ** 2 * v[3]
    duct = speed * wr / hd
    assert rates["head"] - rates["none"] == pytest.approx(-k * rho * speed**2 / 2 * wr * xt * abs(speed), rel=1e-12)
    shear = [c * (abs(u) * d / nu) ** -m * rho * u**2 / 8 for u, d in ((speed, wr), (duct, hd))]
    power = shear[0] * 2 * (wr + xt) * 2 * hr * abs(speed) + shear[1] * 2 * (hd + xt) * w * abs(duct)
    assert rates["wall"] - rates["none"] == pytest.approx(-power, rel=1e-12)


# ----- zero fluid -----

def test_no_tank_and_a_weightless_fluid_add_nothing():
    rng = np.random.default_rng(3)
    q, v = rng.normal(size=4) * 0.2, rng.normal(size=4) * 0.2
    mass0, force0 = rng.normal(size=(4, 4)), rng.normal(size=4)
    mass, force = mass0.copy(), force0.copy()
    add_tank_terms(tank_parameters(None, 2.0, -1.0, **EXTRAS), q, v, mass, force)
    assert np.array_equal(mass, mass0) and np.array_equal(force, force0)
    tank = _tanks()[0]
    light = replace(tank, fluid_density=1e-9)
    ratio = [np.max(np.abs(_kernel(tank_parameters(t, 2.0, -1.0), q, v)[i])) for t in (light, tank) for i in (0, 1)]
    assert ratio[0] == pytest.approx(1e-12 * ratio[2]) and ratio[1] == pytest.approx(1e-12 * ratio[3])


# ----- effective gravity -----

@pytest.mark.parametrize("heave_acceleration", [-0.3 * GRAVITY, 0.25 * GRAVITY])
def test_heave_acceleration_scales_the_tank_frequency_by_effective_gravity(heave_acceleration):
    # the ship heaves at a constant acceleration, upright: the tank oscillates at w_t sqrt((g + z'')/g)
    tank = replace(_tanks()[0], damping_ratio=0.0)
    p = tank_parameters(tank, 3.0, tank.duct_height_above_roll_axis)
    w_t = tank_coefficients(tank, "lloyd").natural_frequency
    acc = np.array([heave_acceleration, 0.0, 0.0, 0.0])

    def rhs(t, y):
        q = np.array([0.5 * heave_acceleration * t**2, 0, 0, y[0]])
        v = np.array([heave_acceleration * t, 0, 0, y[1]])
        mass, force = _kernel(p, q, v)
        return [y[1], (force[3] - mass[3] @ acc) / mass[3, 3]]

    def up(t, y):
        return y[1]
    up.direction = -1
    sol = solve_ivp(rhs, (0, 40), [1e-4, 0.0], method="DOP853", rtol=1e-11, atol=1e-16, events=up)
    period = np.mean(np.diff(sol.t_events[0]))
    expected = 2 * math.pi / (w_t * math.sqrt((GRAVITY + heave_acceleration) / GRAVITY))
    assert period == pytest.approx(expected, rel=1e-6)


def test_pitch_acceleration_at_the_tank_changes_its_effective_gravity():
    # bow-down pitch acceleration theta'' lowers a tank lx forward: g_eff = g - lx theta''
    tank = _tanks()[1]
    lx, acc = 2.0, 0.8
    p = tank_parameters(tank, lx, tank.duct_height_above_roll_axis)
    lin = linear_limit(tank, lx, tank.duct_height_above_roll_axis)

    def tank_acceleration(tau):
        mass, force = _kernel(p, [0, 0, 0, tau], np.zeros(4))
        return (force[3] - mass[3, 2] * acc) / mass[3, 3]

    h = 1e-6
    w2 = -(tank_acceleration(h) - tank_acceleration(-h)) / (2 * h)
    assert w2 == pytest.approx(lin["c_tt"] / lin["a_tt"] * (GRAVITY - lx * acc) / GRAVITY, rel=1e-7)


# ----- symmetry -----

def test_mirror_symmetry():
    # (phi, tau) -> (-phi, -tau) mirrors port and starboard: roll and tank rows flip, heave and pitch
    # keep; the air-space pressure difference swaps sides with them
    tank = _tanks()[2]
    mirror = np.diag([1.0, -1.0, 1.0, -1.0])
    p = tank_parameters(tank, 1.5, -0.7, **EXTRAS)
    p_mirror = tank_parameters(tank, 1.5, -0.7, **dict(EXTRAS, pressure_difference=-EXTRAS["pressure_difference"]))
    rng = np.random.default_rng(5)
    for _ in range(5):
        q, v = rng.uniform(-0.4, 0.4, 4), rng.uniform(-0.4, 0.4, 4)
        mass, force = _kernel(p, q, v)
        mass_m, force_m = _kernel(p_mirror, mirror @ q, mirror @ v)
        np.testing.assert_allclose(mass_m, mirror @ mass @ mirror, rtol=1e-12, atol=1e-12 * np.max(np.abs(mass)))
        np.testing.assert_allclose(force_m, mirror @ force, rtol=1e-12, atol=1e-12 * np.max(np.abs(force)))


# ----- bad input -----

@pytest.mark.parametrize("kwargs,key", [
    (dict(lx="aft"), "lx"), (dict(lz=math.nan), "lz"), (dict(head_loss=-1.0), "head_loss"),
    (dict(friction_factor=-0.02), "friction_factor"), (dict(friction_factor=(0.3, 1.5)), "friction_factor[1]"),
    (dict(friction_factor=(0.3,)), "friction_factor"), (dict(pump_power=math.inf), "pump_power"),
    (dict(pressure_difference="1 bar"), "pressure_difference"), (dict(gravity=0.0), "gravity"),
    (dict(pump_reference_speed=0.0), "pump_reference_speed"), (dict(kinematic_viscosity=-1e-6), "kinematic_viscosity"),
])
def test_bad_input_names_the_key(kwargs, key):
    args = dict(lx=1.0, lz=0.0)
    args.update(kwargs)
    with pytest.raises(ShiprollInputError, match=r"^" + key.replace("[", r"\[").replace("]", r"\]")) as err:
        tank_parameters(_tanks()[0], args.pop("lx"), args.pop("lz"), **args)
    assert "\n" not in str(err.value)


def test_not_a_tank_is_refused_and_the_papers_formulation_warns():
    with pytest.raises(ShiprollInputError, match="tank: expected a UTank"):
        tank_parameters("u-tank", 0.0, 0.0)
    with pytest.warns(ShiprollWarning, match="physical inertia"):
        tank_parameters(tank_preset("neves2007-2"), 0.0, 0.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        tank_parameters(_tanks()[0], 0.0, 0.0)
