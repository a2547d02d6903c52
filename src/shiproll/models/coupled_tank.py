"""Nonlinear U-tank coupled to heave, roll and pitch (Neves et al. 2007, eqs. 5, 7, 8-1 ... 8-4), by Lagrange.

Coordinates and signs (stated once; docs/theory.md, coupled tank). q = (z, phi, theta, tau):
heave z [m] of G, earth vertical, up; roll phi [rad], port side up; pitch theta [rad], bow down;
tau [rad] the tank fluid angle. Ship axes of Neves et al.: x forward, y to port, z up, origin at G;
a ship-axes vector r is r_earth = R_y(theta) R_x(phi) r, so the earth vertical in ship axes is
g_b = (-sin theta, sin phi cos theta, cos phi cos theta) (Neves et al. 2007, eq. 3-1), as in
``shiproll.models.restoring``. The tank centre is ``lx`` forward of G and its duct centreline ``lz``
above G; the reservoir centrelines are at y = +-b, b = w/2. The fluid rises by Z in the port reservoir
and falls by Z in the starboard one, measured along the reservoir walls, and

    Z = b tan(tau)        (Neves et al. 2007, section 2: tau = atan(Z / B_w), B_w = b),

so tau > 0 lifts the port level, tau is positive in the sense of phi (Lloyd's sign, as in
``shiproll.models.tank``), and the fluid surface is level in earth axes exactly at tau = -phi.

Model. The flow is one-dimensional along the U of Lloyd's tank (Neves et al.'s assumptions:
rectangular sections, unidirectional incompressible flow, duct full): each reservoir column, from the
duct centreline to its level, moves at Z' along its walls, the duct flow (length w) at (w_r/h_d) Z'.
The fluid is counted FROZEN in the ship's mass, inertia and GM, so the tank's Lagrangian is that of
the fluid minus that of the frozen fluid (tau = 0, moving with the ship). With A = rho w_r x_t,
P = 2 b Z sin(phi) + Z^2 cos(phi), a = 2 h_r + w w_r / h_d, h_- = h_r - lz, h_+ = h_r + lz, it is
exact in phi and theta (no terms dropped within the model):

    T / A = z' d/dt(cos(theta) P) - lx theta' dP/dt + h_+ (Z^2 phi'^2 + cos(phi) P theta'^2)
            + 2 b h_- phi' Z' + a Z'^2 / 2
    V / A = g cos(theta) P

(cos(theta) P is the rise of the fluid's centre of mass per unit A: the heave and the pitch at lx
enter as the effective gravity g + z'' - lx theta''). The equations are mass(q) q'' = force(q, q')
with mass = d2T/dq'dq' and force = dT/dq - (d2T/dq'dq) q' - dV/dq + Q, the generalised force Q
acting on the tank row only (internal forces between fluid and ship):

    Q_tau = (dZ/dtau) F_Z,  F_Z = -(b_tt / b^2) Z' - K_f sgn(Z') |Z'|^(2-m) - (rho K A_r / 2) Z' |Z'|
                                - Delta_p A_r + E Z' / (Z'^2 + v_p^2),

with A_r = w_r x_t: the equivalent linear damping (b_tt = 2 xi_t sqrt(a_tt c_tt), Ribeiro e Silva et
al. 2011 eq. 4; Neves et al.'s B_tautau), the wall shear tau_w = f rho V^2 / 8 with the friction
factor f = c Re^-m, Re = V D / nu, D = w_r in the reservoirs and h_d in the duct (Neves et al. 2007,
eq. 3-8), the local head loss K on the reservoir speed, the air-space pressure difference Delta_p =
p_port - p_starboard and the pump power E, regularised below the speed v_p (E / Z' is singular at
rest). The linearisation is Lloyd's model of ``shiproll.models.tank`` (see :func:`linear_limit`).
"""

import math

import numpy as np
from numba import njit

from shiproll.descriptions import GRAVITY
from shiproll.descriptions._checks import number
from shiproll.descriptions.tank import UTank
from shiproll.errors import ShiprollInputError, warn
from shiproll.models.active_tank import N_CONTROL_PARAMETERS, controller_parameters
from shiproll.models.tank import tank_coefficients

# Indices of the parameter vector of :func:`tank_parameters` (all SI).
P_A = 0  # rho w_r x_t: fluid mass per metre of reservoir level [kg/m]; 0 = no tank
P_B = 1  # b = w / 2, half the distance between reservoir centrelines [m]
P_INERTIA_LENGTH = 2  # a = 2 h_r + w w_r / h_d, the U's kinetic length per unit reservoir area [m]
P_LOWER_ARM = 3  # h_- = h_r - lz [m]
P_UPPER_ARM = 4  # h_+ = h_r + lz [m]
P_LX = 5  # lx, tank centre forward of G [m]
P_GRAVITY = 6  # g [m/s^2]
P_LINEAR_DAMPING = 7  # b_tt / b^2 [kg/s], on Z'
P_FRICTION = 8  # K_f, wall shear of both reservoirs and the duct [N (s/m)^(2-m)]
P_FRICTION_POWER = 9  # 2 - m [-]
P_HEAD_LOSS = 10  # rho K A_r / 2 [kg/m]
P_PRESSURE_FORCE = 11  # Delta_p A_r [N]
P_PUMP_POWER = 12  # E [W]
P_PUMP_SPEED = 13  # v_p [m/s]
P_TAU_MAX = 14  # largest |tau| [rad] with the duct full and the fluid below the reservoir top
P_CONTROLLER = 15  # the active tank's pump and controller (``shiproll.models.active_tank``: rows P_CONTROLLER + C_*)
N_PARAMETERS = P_CONTROLLER + N_CONTROL_PARAMETERS

WATER_KINEMATIC_VISCOSITY = 1.0e-6  # [m^2/s], fresh water near 20 C


def _friction_law(friction_factor) -> tuple[float, float]:
    """(c, m) of f = c Re^-m from a number (constant f) or a pair (c, m), 0 <= m <= 1."""
    if isinstance(friction_factor, (tuple, list)):
        if len(friction_factor) != 2:
            raise ShiprollInputError(f"friction_factor: expected a number or a pair (c, m) for f = c Re^-m, "
                                     f"received {friction_factor!r}")
        c = number(friction_factor[0], "friction_factor[0] (c of f = c Re^-m)", ge=0)
        m = number(friction_factor[1], "friction_factor[1] (m of f = c Re^-m)", ge=0, le=1)
        return c, m
    return number(friction_factor, "friction_factor", ge=0), 0.0


def tank_parameters(tank: UTank | None, lx: float, lz: float, *, head_loss: float = 0.0, friction_factor=0.0,
                    pump_power: float = 0.0, pressure_difference: float = 0.0, gravity: float = GRAVITY,
                    pump_reference_speed: float = 0.01,
                    kinematic_viscosity: float = WATER_KINEMATIC_VISCOSITY, controller=None) -> np.ndarray:
    """Plain float64 vector of the tank for :func:`add_tank_terms` (indices ``P_*`` of this module).

    Parameters
    ----------
    tank : UTank or None
        The tank; ``None`` gives a vector for which the kernel adds nothing. Its inertia is always the
        physical one (Lloyd's, from the fluid's kinetic energy), whatever ``tank.formulation`` says.
    lx, lz : float
        Tank centre forward of G and duct centreline above G [m] (``lz`` is the tank's
        ``duct_height_above_roll_axis`` when the roll axis passes through G).
    head_loss : float
        Local head loss coefficient K [-] on the reservoir speed: pressure loss K rho Z'^2 / 2.
    friction_factor : float or (float, float)
        Darcy friction factor of the walls: a constant f, or (c, m) for f = c Re^-m, 0 <= m <= 1
        (e.g. (64, 1) laminar, (0.316, 0.25) Blasius), Re = V D / nu with D = w_r in the reservoirs
        and h_d in the duct (Neves et al. 2007, eq. 3-8). 0 (default): off.
    pump_power : float
        Power E [W] a pump delivers to the flow (Neves et al. 2007, eq. 5), as the force
        E Z' / (Z'^2 + v_p^2) along the U: E at speeds well above v_p, none at rest.
    pressure_difference : float
        Air-space pressure p_port - p_starboard [Pa].
    gravity : float
        [m/s^2].
    pump_reference_speed : float
        v_p [m/s] of the pump law; its largest force is E / (2 v_p).
    kinematic_viscosity : float
        nu [m^2/s] of the fluid, for the Reynolds number of a Reynolds-dependent friction factor.
    controller : shiproll.descriptions.controller.Controller or None
        The pump in the duct and its law (``shiproll.models.active_tank``), in rows ``P_CONTROLLER`` on;
        None or a passive one: the pump off.

    Returns
    -------
    numpy.ndarray, shape (N_PARAMETERS,)
    """
    p = np.zeros(N_PARAMETERS)
    p[P_PUMP_SPEED] = 1.0  # keeps the kernel's pump term finite for an empty tank
    p[P_TAU_MAX] = math.pi / 2
    lx = number(lx, "lx (tank centre forward of G)")
    lz = number(lz, "lz (duct centreline above G)")
    k = number(head_loss, "head_loss", ge=0)
    c_f, m_f = _friction_law(friction_factor)
    e = number(pump_power, "pump_power")
    dp = number(pressure_difference, "pressure_difference")
    g = number(gravity, "gravity", gt=0)
    v_p = number(pump_reference_speed, "pump_reference_speed", gt=0)
    nu = number(kinematic_viscosity, "kinematic_viscosity", gt=0)
    if tank is None:
        p[P_CONTROLLER:] = controller_parameters(controller, {}, 0.0, 0.0)
        return p
    if not isinstance(tank, UTank):
        raise ShiprollInputError(f"tank: expected a UTank or None, received {type(tank).__name__}")
    if tank.formulation != "lloyd":
        warn(f"{tank.name}: formulation {tank.formulation!r} (Neves et al. 2007 Table 2) is not used by the coupled "
             "tank model, which takes the physical inertia of the fluid (Lloyd's)")
    rho, wr, hd, hr, xt = tank.fluid_density, tank.reservoir_width, tank.duct_height, tank.fluid_height, tank.length
    b = tank.centre_distance / 2.0
    area = wr * xt
    p[P_A] = rho * area
    p[P_B] = b
    p[P_INERTIA_LENGTH] = 2.0 * hr + 2.0 * b * wr / hd
    p[P_LOWER_ARM] = hr - lz
    p[P_UPPER_ARM] = hr + lz
    p[P_LX] = lx
    p[P_GRAVITY] = g
    a_tt = p[P_A] * p[P_INERTIA_LENGTH] * b * b
    c_tt = 2.0 * p[P_A] * b * b * g
    p[P_LINEAR_DAMPING] = 2.0 * tank.damping_ratio * math.sqrt(a_tt * c_tt) / (b * b)
    # wall shear f rho V^2 / 8 on the wetted perimeter: reservoirs (2 h_r wetted in all) and duct
    # (length w at the speed (w_r / h_d) Z'), as a force on Z by virtual work
    reservoirs = (wr / nu) ** -m_f * 2.0 * (wr + xt) * 2.0 * hr
    duct = (hd / nu) ** -m_f * (wr / hd) ** (3.0 - m_f) * 2.0 * (hd + xt) * 2.0 * b
    p[P_FRICTION] = rho * c_f / 8.0 * (reservoirs + duct)
    p[P_FRICTION_POWER] = 2.0 - m_f
    p[P_HEAD_LOSS] = 0.5 * rho * k * area
    p[P_PRESSURE_FORCE] = dp * area
    p[P_PUMP_POWER] = e
    p[P_PUMP_SPEED] = v_p
    z_max = min(hr - hd / 2.0, tank.reservoir_height - hr)
    p[P_TAU_MAX] = math.atan(z_max / b)
    p[P_CONTROLLER:] = controller_parameters(controller, _linear_coefficients(p), b, area)
    return p


@njit(cache=True, inline="always", error_model="numpy")
def tank_terms(p, row, i, v0, v1, v2, v3, c, s, ct, st, t, friction_rate, pump_force):
    """The tank's mass entries (upper triangle: 01, 02, 03, 11, 12, 13, 22, 23, 33) and forces (0-3) of
    mass(q) q'' = force(q, q', t), as numbers: the parameters of :func:`tank_parameters` in
    ``p[row + P_*, i]``, the rates v0-v3 of (z, phi, theta, tau), c, s = cos, sin phi; ct, st = cos, sin
    theta; t = tan tau; ``friction_rate`` = |Z'|^(1 - m) of the wall-shear law (0 without friction);
    ``pump_force`` = A_r Delta_p [N], the force of an active tank's pump along the U on Z
    (``shiproll.models.active_tank``; 0 for a passive tank, which the compiler then drops).
    Written on numbers so that a caller's loop over points vectorises (no arrays, no libm calls).

    Lagrange's equations of the module docstring's T and V (the fluid's minus the frozen fluid's;
    Neves et al. 2007 eqs. 5 and 7, reduced as eqs. 8-1 ... 8-4): mass_ij = d2T/dv_i dv_j;
    force_i = (1/2) v^T (dM/dq_i) v - (dM/dt v)_i - dV/dq_i + Q_i. Nothing depends on z; at
    tau = tau' = 0 the force rows get nothing.
    """
    A = p[row + P_A, i]
    b, a = p[row + P_B, i], p[row + P_INERTIA_LENGTH, i]
    hm, hp = p[row + P_LOWER_ARM, i], p[row + P_UPPER_ARM, i]
    lx, g = p[row + P_LX, i], p[row + P_GRAVITY, i]
    sig = 1.0 + t * t
    Z = b * t
    Zt = b * sig  # dZ/dtau
    Ztt = 2.0 * Zt * t  # d2Z/dtau2
    dZ = Zt * v3
    # P = 2 b Z sin(phi) + Z^2 cos(phi) and its derivatives (subscripts: p = phi, t = tau)
    P = 2.0 * b * Z * s + Z * Z * c
    Pp = 2.0 * b * Z * c - Z * Z * s
    PZ = 2.0 * b * s + 2.0 * Z * c
    Pt = PZ * Zt
    Ppt = (2.0 * b * c - 2.0 * Z * s) * Zt
    Ptt = 2.0 * c * Zt * Zt + PZ * Ztt
    # mass / A (symmetric, M00 = 0)
    m01, m02, m03 = ct * Pp, -st * P, ct * Pt
    m11, m12, m13 = 2.0 * hp * Z * Z, -lx * Pp, 2.0 * b * hm * Zt
    m22, m23, m33 = 2.0 * hp * c * P, -lx * Pt, a * Zt * Zt
    # dM/dphi, dM/dtheta, dM/dtau (/ A), same entries
    f01, f02, f03 = -ct * P, -st * Pp, ct * Ppt
    f12, f22, f23 = lx * P, 2.0 * hp * (c * Pp - s * P), -lx * Ppt
    h01, h02, h03 = -st * Pp, -ct * P, -st * Pt
    k01, k02, k03 = ct * Ppt, -st * Pt, ct * Ptt
    k11, k12, k13 = 4.0 * hp * Z * Zt, -lx * Ppt, 2.0 * b * hm * Ztt
    k22, k23, k33 = 2.0 * hp * c * Pt, -lx * Ptt, 2.0 * a * Zt * Ztt
    # dM/dt = dM/dphi phi' + dM/dtheta theta' + dM/dtau tau'
    d01 = f01 * v1 + h01 * v2 + k01 * v3
    d02 = f02 * v1 + h02 * v2 + k02 * v3
    d03 = f03 * v1 + h03 * v2 + k03 * v3
    d11 = k11 * v3
    d12 = f12 * v1 + k12 * v3
    d13 = k13 * v3
    d22 = f22 * v1 + k22 * v3
    d23 = f23 * v1 + k23 * v3
    d33 = k33 * v3
    # (1/2) v^T (dM/dq_i) v
    t_phi = v0 * (f01 * v1 + f02 * v2 + f03 * v3) + f12 * v1 * v2 + 0.5 * f22 * v2 * v2 + f23 * v2 * v3
    t_theta = v0 * (h01 * v1 + h02 * v2 + h03 * v3)
    t_tau = (v0 * (k01 * v1 + k02 * v2 + k03 * v3) + 0.5 * k11 * v1 * v1 + k12 * v1 * v2 + k13 * v1 * v3
             + 0.5 * k22 * v2 * v2 + k23 * v2 * v3 + 0.5 * k33 * v3 * v3)
    # generalised force along the U (on Z), then on tau: damping, air pressure, head loss, wall shear, pump
    speed = p[row + P_PUMP_SPEED, i]
    f_z = (-p[row + P_LINEAR_DAMPING, i] * dZ - p[row + P_PRESSURE_FORCE, i] - p[row + P_HEAD_LOSS, i] * dZ * abs(dZ)
           - p[row + P_FRICTION, i] * dZ * friction_rate + p[row + P_PUMP_POWER, i] * dZ / (dZ * dZ + speed * speed)
           + pump_force)
    return (A * m01, A * m02, A * m03, A * m11, A * m12, A * m13, A * m22, A * m23, A * m33,
            -A * (d01 * v1 + d02 * v2 + d03 * v3),
            A * (t_phi - (d01 * v0 + d11 * v1 + d12 * v2 + d13 * v3) - g * ct * Pp),
            A * (t_theta - (d02 * v0 + d12 * v1 + d22 * v2 + d23 * v3) + g * st * P),
            A * (t_tau - (d03 * v0 + d13 * v1 + d23 * v2 + d33 * v3) - g * ct * Pt) + Zt * f_z)


@njit(cache=True, inline="always", error_model="numpy")
def friction_rate(p, row, i, tau, tau_rate):
    """|Z'|^(1 - m) of the wall-shear law at (tau, tau'), 0 without friction (the libm call of
    :func:`tank_terms`, kept apart so that the caller's loop of numbers vectorises)."""
    if p[row + P_FRICTION, i] == 0.0:
        return 0.0
    t = math.tan(tau)
    return abs(p[row + P_B, i] * (1.0 + t * t) * tau_rate) ** (p[row + P_FRICTION_POWER, i] - 1.0)


@njit(cache=True)
def add_tank_terms(p, q, v, mass, force):
    """Add the tank's terms (:func:`tank_terms`) to ``mass`` (4 x 4) and ``force`` (4) of
    mass(q) q'' = force(q, q', t).

    Parameters
    ----------
    p : float64 array from :func:`tank_parameters`.
    q, v : float64 arrays (4,)
        (z [m], phi [rad], theta [rad], tau [rad]) and their rates.
    mass, force : float64 arrays (4, 4) and (4,), updated in place. No allocation.
    """
    if p[P_A] == 0.0:
        return
    column = p.reshape(p.shape[0], 1)
    terms = tank_terms(column, 0, 0, v[0], v[1], v[2], v[3], math.cos(q[1]), math.sin(q[1]), math.cos(q[2]),
                       math.sin(q[2]), math.tan(q[3]), friction_rate(column, 0, 0, q[3], v[3]), 0.0)
    upper = ((0, 1), (0, 2), (0, 3), (1, 1), (1, 2), (1, 3), (2, 2), (2, 3), (3, 3))
    for n in range(9):
        r, c = upper[n]
        mass[r, c] += terms[n]
        if r != c:
            mass[c, r] += terms[n]
    for n in range(4):
        force[n] += terms[9 + n]


def linear_limit(tank: UTank, lx: float, lz: float) -> dict:
    """Linearised roll-tank coefficients of the coupled model: Lloyd's (Ribeiro e Silva et al. 2011, eqs. 2-4).

    At q = q' = 0 the tank's mass, stiffness and damping reduce to
    a_tt = A a b^2 = Q_t (h_r + w w_r / (2 h_d)), c_tt = c_t4 = 2 A b^2 g = Q_t g,
    a_t4 = 2 A b^2 (h_r - lz) = Q_t (h_r - z_d), b_tt = 2 xi_t sqrt(a_tt c_tt), with Q_t = rho w_r x_t w^2 / 2;
    heave and pitch do not couple to tau linearly (port-starboard symmetry), so ``lx`` does not enter.
    Returns a dict of these five [SI per radian].
    """
    return _linear_coefficients(tank_parameters(tank, lx, lz))


def _linear_coefficients(p) -> dict:
    """:func:`linear_limit`'s coefficients from a tank's parameter vector."""
    q_t = 2.0 * p[P_A] * p[P_B] ** 2
    coefficients = {"a_tt": p[P_A] * p[P_INERTIA_LENGTH] * p[P_B] ** 2, "c_tt": q_t * p[P_GRAVITY],
                    "a_t4": q_t * p[P_LOWER_ARM], "c_t4": q_t * p[P_GRAVITY], "b_tt": p[P_LINEAR_DAMPING] * p[P_B] ** 2}
    return {key: float(value) for key, value in coefficients.items()}


# ----- plain Python reference: energies by quadrature over the fluid, Lagrange by finite differences -----

_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(3)


def _rotation(phi, theta):
    """R = R_y(theta) R_x(phi) and its partial derivatives (ship axes -> earth axes)."""
    c, s, ct, st = math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta)
    rx = np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    drx = np.array([[0, 0, 0], [0, -s, -c], [0, c, -s]])
    ry = np.array([[ct, 0, st], [0, 1, 0], [-st, 0, ct]])
    dry = np.array([[-st, 0, ct], [0, 0, 0], [-ct, 0, -st]])
    return ry @ rx, ry @ drx, dry @ rx


def _blocks(tank, lx, lz, level):
    """Fluid of the one-dimensional U with the port level raised by ``level`` [m]: boxes
    (x range, y range, z range in ship axes, relative velocity per unit Z')."""
    hx, hr, hd, b, wr = tank.length / 2, tank.fluid_height, tank.duct_height, tank.centre_distance / 2, tank.reservoir_width
    xs = (lx - hx, lx + hx)
    return [
        (xs, (b - wr / 2, b + wr / 2), (lz, lz + hr + level), np.array([0.0, 0.0, 1.0])),
        (xs, (-b - wr / 2, -b + wr / 2), (lz, lz + hr - level), np.array([0.0, 0.0, -1.0])),
        (xs, (-b, b), (lz - hd / 2, lz + hd / 2), np.array([0.0, wr / hd, 0.0])),
    ]


def _points(box):
    """Gauss points (n, 3) and weights (volumes) of a box: exact for the quadratic integrands here."""
    nodes, weights = [], []
    for rng in box:
        mid, half = (rng[0] + rng[1]) / 2, (rng[1] - rng[0]) / 2
        nodes.append(mid + half * _GAUSS_X)
        weights.append(half * _GAUSS_W)
    grid = np.stack(np.meshgrid(*nodes, indexing="ij"), -1).reshape(-1, 3)
    w = np.einsum("i,j,k->ijk", *weights).ravel()
    return grid, w


def _fluid_energies(tank, lx, lz, q, v, gravity, frozen):
    """Kinetic and potential energy [J] of the fluid (or of the frozen fluid) in earth axes."""
    z, phi, theta, tau = q
    rot, d_phi, d_theta = _rotation(phi, theta)
    b = tank.centre_distance / 2
    level = 0.0 if frozen else b * math.tan(tau)
    rate = 0.0 if frozen else b * v[3] / math.cos(tau) ** 2
    rho = tank.fluid_density
    kinetic = potential = 0.0
    for *box, unit in _blocks(tank, lx, lz, level):
        r, w = _points(box)
        earth_rate = (d_phi * v[1] + d_theta * v[2]) @ r.T + (rot @ (unit * rate))[:, None]
        earth_rate[2] += v[0]
        kinetic += 0.5 * rho * float(np.sum(w * np.sum(earth_rate**2, axis=0)))
        potential += rho * gravity * float(np.sum(w * (z + (rot @ r.T)[2])))
    return kinetic, potential


def tank_energy_reference(tank, lx, lz, q, v, gravity=GRAVITY):
    """(T, V) [J] of the tank: the fluid's minus the frozen fluid's, by quadrature over the fluid."""
    t1, v1 = _fluid_energies(tank, lx, lz, q, v, gravity, frozen=False)
    t0, v0 = _fluid_energies(tank, lx, lz, q, v, gravity, frozen=True)
    return t1 - t0, v1 - v0


def _reference_wall_force(tank, level, rate, head_loss, friction_factor, pump_power, pressure_difference,
                          pump_reference_speed, kinematic_viscosity, damping):
    """Force [N] along the U on Z from its physical laws, summed part by part."""
    c_f, m_f = _friction_law(friction_factor)
    rho, wr, hd, hr, xt = tank.fluid_density, tank.reservoir_width, tank.duct_height, tank.fluid_height, tank.length
    speed, direction = abs(rate), math.copysign(1.0, rate)
    force = -damping * rate - pressure_difference * wr * xt - head_loss * rho * rate * speed / 2 * wr * xt
    if c_f and speed:
        duct_speed = speed * wr / hd
        shear_r = c_f * (speed * wr / kinematic_viscosity) ** -m_f * rho * speed**2 / 8
        shear_d = c_f * (duct_speed * hd / kinematic_viscosity) ** -m_f * rho * duct_speed**2 / 8
        wetted = (hr + level) + (hr - level)  # the two columns, from the duct centreline
        force -= direction * (shear_r * 2 * (wr + xt) * wetted + shear_d * 2 * (hd + xt) * tank.centre_distance * wr / hd)
    force += pump_power * rate / (rate**2 + pump_reference_speed**2)
    return force


def tank_terms_reference(tank, lx, lz, q, v, *, head_loss=0.0, friction_factor=0.0, pump_power=0.0,
                         pressure_difference=0.0, gravity=GRAVITY, pump_reference_speed=0.01,
                         kinematic_viscosity=WATER_KINEMATIC_VISCOSITY, step=1e-3):
    """Independent plain-Python (mass 4 x 4, force 4) of the tank, the reference for :func:`add_tank_terms`.

    T(q, q') and V(q) are integrated over the fluid of the one-dimensional U (Gauss quadrature of
    the earth-axes velocity from the rotation matrix), minus the frozen fluid; Lagrange's equations
    by finite differences: mass = d2T/dq'dq' (exact: T is quadratic in q'), force = dT/dq -
    (d2T/dq'dq) q' - dV/dq + Q_nc (fourth-order central differences of step ``step``), with Q_nc
    from the wall shear, head loss, pressure, pump and Lloyd's damping along the U.
    """
    q, v = np.asarray(q, dtype=float), np.asarray(v, dtype=float)

    def kinetic(qq, vv):
        return tank_energy_reference(tank, lx, lz, qq, vv, gravity)[0]

    def potential(qq):
        return tank_energy_reference(tank, lx, lz, qq, np.zeros(4), gravity)[1]

    def mass_at(qq):
        eye = np.eye(4)
        diag = [kinetic(qq, eye[i]) for i in range(4)]
        m = np.empty((4, 4))
        for i in range(4):
            for j in range(4):
                m[i, j] = 2 * diag[i] if i == j else kinetic(qq, eye[i] + eye[j]) - diag[i] - diag[j]
        return m

    def derivative(fun, direction):
        h = step
        return (8 * (fun(q + h * direction) - fun(q - h * direction))
                - (fun(q + 2 * h * direction) - fun(q - 2 * h * direction))) / (12 * h)

    mass = mass_at(q)
    eye = np.eye(4)
    d_t = np.array([derivative(lambda qq: kinetic(qq, v), eye[i]) for i in range(4)])
    d_v = np.array([derivative(potential, eye[i]) for i in range(4)])
    rate_of_momentum = derivative(lambda qq: mass_at(qq) @ v, v) if np.any(v) else np.zeros(4)
    b = tank.centre_distance / 2
    dz_dtau = b / math.cos(q[3]) ** 2
    damping = tank_coefficients(tank, "lloyd").b_tt / b**2
    wall = _reference_wall_force(tank, b * math.tan(q[3]), dz_dtau * v[3], head_loss, friction_factor, pump_power, pressure_difference,
                                 pump_reference_speed, kinematic_viscosity, damping)
    force = d_t - rate_of_momentum - d_v
    force[3] += dz_dtau * wall
    return mass, force

