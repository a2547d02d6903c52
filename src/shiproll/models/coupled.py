"""The coupled heave-roll-pitch-tank model of Neves et al. (2007) as compiled right-hand sides over
structure-of-arrays batches, with a plain Python reference (docs/theory.md section 11).

Coordinates q = (z, phi, theta, tau): heave up, roll port side up, pitch bow down, all about G, and
the tank fluid angle tau (Lloyd's sign: statically tau = -phi). State y = (q, q') (8 rows). The
equations of motion (Neves et al. 2007 eqs. 8-1 ... 8-4 with the ship's own rows of their eq. 1):

    (M0 + M_t(q)) q'' = F_r(z, phi, theta; A_w, chi) + F_d(chi) - D(q') + F_t(q, q')

- M0: the ship's rigid-body mass and inertias (the tank fluid frozen inside them) plus the added
  masses a33, a35, a53, a55 at the encounter frequency and a44 at the roll natural frequency;
- F_r: the restoring forces Z, K, M, either the exact hydrostatic restoring of the hull (turned
  about G, ``shiproll.models.restoring``; here from its section table, :func:`tabulated_restoring_rhs`),
  or the third-order Neves-Rodríguez polynomial in (z, phi, theta, A_w) with Fourier coefficients in
  the wave phase chi (``TERMS``); it holds the Froude-Krylov excitation, its pressure decaying with
  depth by Smith's correction per section;
- F_d: the diffraction force and moment in heave and pitch, A_w (c cos chi + s sin chi), the
  table's diffraction alone (the Froude-Krylov part is F_r's: nothing counted twice);
- D: radiation damping b33, b35, b53, b55 at w_e; roll damping b44 phi' + b44q phi'|phi'| + b44c phi'^3;
- M_t, F_t: the tank's inertia and forces (``shiproll.models.coupled_tank``); zero without a tank,
  whose row then reads tau'' = 0 with tau = 0.

chi is the wave phase at G (chi = 0: a crest at G; eta = A cos(k (x - x_G) - chi) along the hull, as in
``shiproll.models.restoring``): chi = -w_e t + chi_0 in head seas, where the crests run aft, and
chi = w_e t + chi_0 in following seas (``wave_phase``). Every point of a batch carries its own parameters in a column of
``p`` (rows named by the ``P_*`` constants); the restoring's term table ``TERMS`` is shared.
"""

import math

import numpy as np
from numba import njit

from shiproll.models._restoring_kernel import tabulated_restoring, upright_restoring
from shiproll.models.active_tank import (C_MAX_PRESSURE, DYNAMIC_ROWS, N_CONTROLLER_STATES, controller_rates,
                                        controller_update)
from shiproll.models.coupled_tank import N_PARAMETERS as N_TANK_PARAMETERS
from shiproll.models.coupled_tank import P_CONTROLLER as TANK_CONTROLLER
from shiproll.models.coupled_tank import friction_rate, tank_terms

N_STATE = 8
# an active tank's kernels carry the controller's rows after the mechanical ones
# (``shiproll.models.active_tank``: rows N_STATE + X_*)
N_CONTROLLED_STATE = N_STATE + N_CONTROLLER_STATES
# LLVM's fast-math flags that fuse multiply-adds and allow reciprocals. Not "reassoc": with it the code
# LLVM makes depends on where the kernel is compiled (compiled fresh and loaded from numba's cache, the
# same kernel gives other last bits), and a sweep must give the same bits on every worker and after a
# resume (tests/test_cli_sweep.py); leaving it out costs 2-3 % (bench_coupled.py). Fusion stays the same
# wherever the code comes from because every helper of a function with these flags is inline="always"
# (no expression spans a call that LLVM may or may not inline): keep it so (docs/architecture.md).
# Not "nnan"/"ninf": a blow-up must stay a NaN or an infinity for the integrator to record it as a failure.
FAST = {"contract", "arcp", "nsz"}


def _canonical_terms():
    """(i, j, k, l, h, wave index): z^i phi^j theta^k A_w^l times cos(h chi) (h > 0), sin(-h chi)
    (h < 0) or 1 (h = 0), total order i + j + k + l <= 3, harmonics h of the parity of l up to l
    (Neves et al. 2007, the third-order restoring of their refs. 7 and 8)."""
    harmonics = {0: (0,), 1: (1, -1), 2: (0, 2, -2), 3: (1, -1, 3, -3)}
    waves = [(l, h) for l in range(4) for h in harmonics[l]]
    terms = []
    for order in range(4):
        for i in range(order + 1):
            for j in range(order + 1 - i):
                for k in range(order + 1 - i - j):
                    l = order - i - j - k
                    for h in harmonics[l]:
                        terms.append((i, j, k, l, h, waves.index((l, h))))
    return np.array(terms, dtype=np.int64), np.array(waves, dtype=np.int64)


TERMS, WAVE_FACTORS = _canonical_terms()
N_TERMS = TERMS.shape[0]
EVEN_TERMS = np.flatnonzero(TERMS[:, 1] % 2 == 0)  # Z and M: even in phi (port-starboard symmetry)
ODD_TERMS = np.flatnonzero(TERMS[:, 1] % 2 == 1)  # K: odd in phi

# rows of the parameter array p (one column per point)
P_OMEGA, P_PHASE, P_AMPLITUDE = 0, 1, 2
P_M33, P_M35, P_M53, P_M55, P_M44 = 3, 4, 5, 6, 7
P_B33, P_B35, P_B53, P_B55, P_B44, P_B44Q, P_B44C = 8, 9, 10, 11, 12, 13, 14
P_D3C, P_D3S, P_D5C, P_D5S = 15, 16, 17, 18
P_HAS_TANK = 19
P_LOCKED = 20  # 1: heave and pitch held at zero (the roll kinds)
P_WAVENUMBER = 21  # k = 2 pi / lambda [1/m] (the exact restoring)
P_DIRECTION = 22  # sign(cos heading): -1 head seas (chi = -w_e t + chi_0), +1 following
P_RESTORING = 23  # then 3 * N_TERMS coefficients: force f (Z, K, M), term t at P_RESTORING + f * N_TERMS + t
P_TANK = P_RESTORING + 3 * N_TERMS
P_CONTROLLER = P_TANK + TANK_CONTROLLER  # the active tank's block (``shiproll.models.active_tank``: P_CONTROLLER + C_*)
N_PARAMETERS = P_TANK + N_TANK_PARAMETERS
# The exact restoring's columns have two more rows per station of the hull from here: the point's wave
# along the hull, kappa_s cos(k (x_s - x_G)) for every station s, then kappa_s sin(k (x_s - x_G)), with
# Smith's factor kappa_s (``shiproll.models.restoring.froude_krylov_decay``): the elevation at station s
# is then A (row_cos cos chi + row_sin sin chi), by angle addition, without a cosine per station
P_WAVE_FACTORS = N_PARAMETERS


def restoring_row(force: int, term: int) -> int:
    """Row of p holding the coefficient of ``term`` (index into TERMS) in force 0 Z, 1 K, 2 M."""
    return P_RESTORING + force * N_TERMS + term


# Rows of the scratch array of a chunk (one column per point): the libm results first (computed in
# a loop of their own: they do not vectorise), then the powers of the states, the wave factors and
# the restoring forces, so that the loops over points that use them vectorise.
S_COS_CHI, S_SIN_CHI, S_COS_PHI, S_SIN_PHI, S_COS_THETA, S_SIN_THETA, S_TAN_TAU, S_FRICTION = range(8)
S_POWERS = 8  # 3 x 4 rows: x^0 ... x^3 of z, phi, theta
S_WAVES = S_POWERS + 12  # the WAVE_FACTORS
S_RESTORING = S_WAVES + WAVE_FACTORS.shape[0]  # Z, K, M
S_PUMP_FORCE = S_RESTORING + 3  # an active tank's pump force A_r Delta_p along the U [N] (0: passive)
N_SCRATCH = S_PUMP_FORCE + 1


@njit(cache=True, inline="always")
def wave_phase(p, i, t_i):
    """chi of point i at time t_i: the crests pass G at the encounter frequency, from bow to stern in
    head seas (chi = -w_e t + chi_0 with eta = A cos(k (x - x_G) - chi)) and stern to bow in following seas."""
    return p[P_DIRECTION, i] * p[P_OMEGA, i] * t_i + p[P_PHASE, i]


@njit(cache=True, error_model="numpy", fastmath=FAST)
def _trigonometry(t, y, p, w):
    """cos, sin of the wave phase, of roll and pitch, tan of the tank angle and the wall-shear rate."""
    for i in range(y.shape[1]):
        chi = wave_phase(p, i, t[i])
        w[S_COS_CHI, i] = math.cos(chi)
        w[S_SIN_CHI, i] = math.sin(chi)
        w[S_COS_THETA, i] = math.cos(y[2, i])
        w[S_SIN_THETA, i] = math.sin(y[2, i])
    _roll_and_tank_trigonometry(y, p, w)


@njit(cache=True, error_model="numpy", fastmath=FAST)
def _roll_and_tank_trigonometry(y, p, w):
    """The rows of :func:`_trigonometry` that depend on roll and the tank: cos, sin of roll, tan of the
    tank angle and the wall-shear rate (the variational columns move only these)."""
    for i in range(y.shape[1]):
        w[S_COS_PHI, i] = math.cos(y[1, i])
        w[S_SIN_PHI, i] = math.sin(y[1, i])
        w[S_TAN_TAU, i] = math.tan(y[3, i])
        w[S_FRICTION, i] = friction_rate(p, P_TANK, i, y[3, i], y[7, i]) if p[P_HAS_TANK, i] > 0.0 else 0.0
        w[S_PUMP_FORCE, i] = 0.0


@njit(cache=True, error_model="numpy", fastmath=FAST)
def _polynomial(y, p, w):
    """The polynomial restoring Z, K, M of every point into the scratch rows S_RESTORING."""
    m = y.shape[1]
    for i in range(m):
        for d in range(3):
            x = y[d, i]
            w[S_POWERS + 4 * d, i] = 1.0
            w[S_POWERS + 4 * d + 1, i] = x
            w[S_POWERS + 4 * d + 2, i] = x * x
            w[S_POWERS + 4 * d + 3, i] = x * x * x
        # A_w^l cos(h chi) / sin(-h chi) in the order of WAVE_FACTORS
        c1, s1 = w[S_COS_CHI, i], w[S_SIN_CHI, i]
        c2, s2 = c1 * c1 - s1 * s1, 2.0 * s1 * c1
        c3, s3 = c2 * c1 - s2 * s1, s2 * c1 + c2 * s1
        a = p[P_AMPLITUDE, i]
        a2 = a * a
        a3 = a2 * a
        w[S_WAVES, i] = 1.0
        w[S_WAVES + 1, i], w[S_WAVES + 2, i] = a * c1, a * s1
        w[S_WAVES + 3, i], w[S_WAVES + 4, i], w[S_WAVES + 5, i] = a2, a2 * c2, a2 * s2
        w[S_WAVES + 6, i], w[S_WAVES + 7, i], w[S_WAVES + 8, i], w[S_WAVES + 9, i] = a3 * c1, a3 * s1, a3 * c3, a3 * s3
        w[S_RESTORING, i] = w[S_RESTORING + 1, i] = w[S_RESTORING + 2, i] = 0.0
    for n in range(EVEN_TERMS.shape[0]):
        term = EVEN_TERMS[n]
        ra, rb = S_POWERS + TERMS[term, 0], S_POWERS + 4 + TERMS[term, 1]
        rc, rw = S_POWERS + 8 + TERMS[term, 2], S_WAVES + TERMS[term, 5]
        rz, rm = P_RESTORING + term, P_RESTORING + 2 * N_TERMS + term
        for i in range(m):
            mono = w[ra, i] * w[rb, i] * w[rc, i] * w[rw, i]
            w[S_RESTORING, i] += p[rz, i] * mono
            w[S_RESTORING + 2, i] += p[rm, i] * mono
    for n in range(ODD_TERMS.shape[0]):
        term = ODD_TERMS[n]
        ra, rb = S_POWERS + TERMS[term, 0], S_POWERS + 4 + TERMS[term, 1]
        rc, rw = S_POWERS + 8 + TERMS[term, 2], S_WAVES + TERMS[term, 5]
        rk = P_RESTORING + N_TERMS + term
        for i in range(m):
            w[S_RESTORING + 1, i] += p[rk, i] * w[ra, i] * w[rb, i] * w[rc, i] * w[rw, i]


@njit(cache=True)
def restoring_forces(t, y, p, out):
    """The polynomial restoring Z, K, M (rows of ``out``, shape (3, m)) of every point of a chunk."""
    w = np.empty((N_SCRATCH, y.shape[1]))
    _trigonometry(t, y, p, w)
    _polynomial(y, p, w)
    out[:, :] = w[S_RESTORING:S_RESTORING + 3]


@njit(cache=True, inline="always", error_model="numpy", fastmath=FAST)
def _system(p, i, y, w):
    """The mass matrix (entries 00, 01, 02, 03, 11, 12, 13, 22, 23, 33; symmetric but for 02 / 20) and
    the force vector of point i, as numbers: the ship's rows (restoring from the scratch rows,
    diffraction, damping) and, when it has one, the tank's (``coupled_tank.tank_terms``)."""
    v0, v1, v2, v3 = y[4, i], y[5, i], y[6, i], y[7, i]
    c, s, amplitude = w[S_COS_CHI, i], w[S_SIN_CHI, i], p[P_AMPLITUDE, i]
    f0 = (w[S_RESTORING, i] + amplitude * (p[P_D3C, i] * c + p[P_D3S, i] * s)
          - p[P_B33, i] * v0 - p[P_B35, i] * v2)
    f1 = w[S_RESTORING + 1, i] - p[P_B44, i] * v1 - p[P_B44Q, i] * v1 * abs(v1) - p[P_B44C, i] * v1 * v1 * v1
    f2 = (w[S_RESTORING + 2, i] + amplitude * (p[P_D5C, i] * c + p[P_D5S, i] * s)
          - p[P_B53, i] * v0 - p[P_B55, i] * v2)
    f3 = 0.0
    a00, a02, a20, a11, a22 = p[P_M33, i], p[P_M35, i], p[P_M53, i], p[P_M44, i], p[P_M55, i]
    a01 = a03 = a12 = a13 = a23 = a33 = 0.0
    if p[P_HAS_TANK, i] > 0.0:
        t01, t02, t03, t11, t12, t13, t22, t23, t33, g0, g1, g2, g3 = tank_terms(
            p, P_TANK, i, v0, v1, v2, v3, w[S_COS_PHI, i], w[S_SIN_PHI, i], w[S_COS_THETA, i], w[S_SIN_THETA, i],
            w[S_TAN_TAU, i], w[S_FRICTION, i], w[S_PUMP_FORCE, i])
        a01, a02, a20, a03, a11, a12, a13 = t01, a02 + t02, a20 + t02, t03, a11 + t11, t12, t13
        a22, a23, a33 = a22 + t22, t23, t33
        f0, f1, f2, f3 = f0 + g0, f1 + g1, f2 + g2, g3
    else:
        a33 = 1.0  # no tank: tau'' = 0 keeps tau = 0
    if p[P_LOCKED, i] > 0.0:  # heave and pitch held: their rows read z'' = theta'' = 0
        a00, a22 = 1.0, 1.0
        a01 = a02 = a20 = a03 = a12 = a23 = 0.0
        f0 = f2 = 0.0
    return a00, a01, a02, a03, a11, a12, a13, a22, a23, a33, a20, f0, f1, f2, f3


@njit(cache=True, inline="always", error_model="numpy", fastmath=FAST)
def _solve(a00, a01, a02, a03, a11, a12, a13, a22, a23, a33, a20, b0, b1, b2, b3):
    """x of a x = b for the mass matrix of :func:`_system` (symmetric but for a20 against a02; a mass
    matrix needs no pivoting), by elimination on numbers."""
    a10, a30, a21, a31, a32 = a01, a03, a12, a13, a23
    f = a10 / a00
    a11 -= f * a01
    a12 -= f * a02
    a13 -= f * a03
    b1 -= f * b0
    f = a20 / a00
    a21 -= f * a01
    a22 -= f * a02
    a23 -= f * a03
    b2 -= f * b0
    f = a30 / a00
    a31 -= f * a01
    a32 -= f * a02
    a33 -= f * a03
    b3 -= f * b0
    f = a21 / a11
    a22 -= f * a12
    a23 -= f * a13
    b2 -= f * b1
    f = a31 / a11
    a32 -= f * a12
    a33 -= f * a13
    b3 -= f * b1
    f = a32 / a22
    a33 -= f * a23
    b3 -= f * b2
    x3 = b3 / a33
    x2 = (b2 - a23 * x3) / a22
    x1 = (b1 - a12 * x2 - a13 * x3) / a11
    x0 = (b0 - a01 * x1 - a02 * x2 - a03 * x3) / a00
    return x0, x1, x2, x3


@njit(cache=True, error_model="numpy", fastmath=FAST)
def accelerations(y, dydt, p, w):
    """y' of every point of a chunk from its restoring forces in the scratch rows S_RESTORING."""
    for i in range(y.shape[1]):
        a00, a01, a02, a03, a11, a12, a13, a22, a23, a33, a20, f0, f1, f2, f3 = _system(p, i, y, w)
        x0, x1, x2, x3 = _solve(a00, a01, a02, a03, a11, a12, a13, a22, a23, a33, a20, f0, f1, f2, f3)
        dydt[0, i], dydt[1, i], dydt[2, i], dydt[3, i] = y[4, i], y[5, i], y[6, i], y[7, i]
        dydt[4, i], dydt[5, i], dydt[6, i], dydt[7, i] = x0, x1, x2, x3


@njit(cache=True, error_model="numpy")
def coupled_rhs(t, y, dydt, p):
    """y' for every point of a chunk: y and dydt (8, m), p (N_PARAMETERS, m), t (m,) [s]."""
    w = np.empty((N_SCRATCH, y.shape[1]))
    _trigonometry(t, y, p, w)
    _polynomial(y, p, w)
    accelerations(y, dydt, p, w)


@njit(cache=True, error_model="numpy")
def controlled_coupled_rhs(t, y, dydt, p):
    """:func:`coupled_rhs` with an active tank: y and dydt (N_CONTROLLED_STATE, m), the pump's force from
    the controller's rows (``active_tank.controller_rates``)."""
    w = np.empty((N_SCRATCH, y.shape[1]))
    _trigonometry(t, y, p, w)
    controller_rates(y, dydt, p, P_CONTROLLER, N_STATE, w, S_PUMP_FORCE, S_TAN_TAU)
    _polynomial(y, p, w)
    accelerations(y, dydt, p, w)


@njit(cache=True, error_model="numpy")
def controlled_update(t, y, scratch, p):
    """The integrator's discrete update of a controlled kernel (``active_tank.controller_update``): the
    controller's samples, its delay queue and the pump's monitors, after every step."""
    controller_update(t, y, p, P_CONTROLLER, N_STATE)


@njit(cache=True)
def assembled_system(t, y, p):
    """Mass matrices (m, 4, 4) and force vectors (m, 4) of every point, as the kernel assembles them
    (for inspection and tests: the kernel itself solves them on numbers)."""
    m = y.shape[1]
    w = np.empty((N_SCRATCH, m))
    _trigonometry(t, y, p, w)
    _polynomial(y, p, w)
    mass, force = np.zeros((m, 4, 4)), np.zeros((m, 4))
    for i in range(m):
        a00, a01, a02, a03, a11, a12, a13, a22, a23, a33, a20, f0, f1, f2, f3 = _system(p, i, y, w)
        mass[i, 0, 0], mass[i, 0, 1], mass[i, 0, 2], mass[i, 0, 3] = a00, a01, a02, a03
        mass[i, 1, 0], mass[i, 1, 1], mass[i, 1, 2], mass[i, 1, 3] = a01, a11, a12, a13
        mass[i, 2, 0], mass[i, 2, 1], mass[i, 2, 2], mass[i, 2, 3] = a20, a12, a22, a23
        mass[i, 3, 0], mass[i, 3, 1], mass[i, 3, 2], mass[i, 3, 3] = a03, a13, a23, a33
        force[i, 0], force[i, 1], force[i, 2], force[i, 3] = f0, f1, f2, f3
    return mass, force


#: points per chunk for the tabulated restoring (``shiproll.solvers.batch.integrate_batch``): each point
#: reads 192 bytes per station, so that 16 points' records (about 130 kB for 41 stations) stay in a core's
#: L2 cache from one right-hand side to the next; 64 points' did not (0.89 against 0.76 us per evaluation)
TABULATED_CHUNK = 16


@njit(cache=True, error_model="numpy", fastmath=FAST)  # the flags of the inlined lookups are their caller's
def tabulated_restoring_into(y, p, w, stiffness, table, level_low, inverse_level_step, level_step, heel_step, x,
                             weights, draft, centre, weight, density, upright, upright_low, upright_inverse,
                             upright_step):
    """The exact restoring Z, K, M of every point from the hull's section table, with the horizontal wave
    pressure's pitch moment, into the scratch rows S_RESTORING (the libm rows filled); with ``stiffness``
    (m,) (an array; None: not wanted) its roll stiffness dK/dphi there too, of the upright table where the
    point is upright (its exact derivative at 0+), else by the one-sided difference over
    VARIATIONAL_STEP. An upright point reads the upright table (a third of the entries). The table and
    the hull are ``TabulatedRestoring.kernel_arguments()`` and the upright table's first four
    ``upright_arguments()``."""
    stations = x.shape[0]
    horizontal = P_WAVE_FACTORS + 2 * stations
    offsets = np.empty(stations, dtype=np.uint64)  # the lookups' scratch, reused point by point
    fractions = np.empty(stations)
    for i in range(y.shape[1]):
        wave_cos = p[P_WAVE_FACTORS:P_WAVE_FACTORS + stations, i]
        wave_sin = p[P_WAVE_FACTORS + stations:P_WAVE_FACTORS + 2 * stations, i]
        amplitude, cos_chi, sin_chi = p[P_AMPLITUDE, i], w[S_COS_CHI, i], w[S_SIN_CHI, i]
        if y[1, i] == 0.0:
            w[S_RESTORING, i], w[S_RESTORING + 1, i], w[S_RESTORING + 2, i], turning = upright_restoring(
                upright, upright_low, upright_inverse, upright_step, heel_step, x, weights, draft, centre, weight,
                density, wave_cos, wave_sin, amplitude, y[0, i], y[2, i], cos_chi, sin_chi, w[S_COS_THETA, i],
                w[S_SIN_THETA, i], offsets, fractions)
            if stiffness is not None:
                stiffness[i] = turning
        else:
            w[S_RESTORING, i], w[S_RESTORING + 1, i], w[S_RESTORING + 2, i] = tabulated_restoring(
                table, level_low, inverse_level_step, level_step, heel_step, x, weights, draft, centre, weight,
                density, wave_cos, wave_sin, amplitude, y[0, i], y[1, i], y[2, i], cos_chi, sin_chi,
                w[S_COS_PHI, i], w[S_SIN_PHI, i], w[S_COS_THETA, i], w[S_SIN_THETA, i], offsets, fractions)
            if stiffness is not None:
                rolled = y[1, i] + VARIATIONAL_STEP
                stiffness[i] = (tabulated_restoring(
                    table, level_low, inverse_level_step, level_step, heel_step, x, weights, draft, centre, weight,
                    density, wave_cos, wave_sin, amplitude, y[0, i], rolled, y[2, i], cos_chi, sin_chi,
                    math.cos(rolled), math.sin(rolled), w[S_COS_THETA, i], w[S_SIN_THETA, i], offsets,
                    fractions)[1] - w[S_RESTORING + 1, i]) / VARIATIONAL_STEP
        w[S_RESTORING + 2, i] += amplitude * (p[horizontal, i] * cos_chi + p[horizontal + 1, i] * sin_chi)


@njit(cache=True, error_model="numpy")
def tabulated_coupled_rhs(t, y, dydt, p, table, level_low, inverse_level_step, level_step, heel_step, x, weights,
                          draft, centre, weight, density, upright, upright_low, upright_inverse, upright_step):
    """:func:`coupled_rhs` with the exact restoring of :func:`tabulated_restoring_into` in place of the
    polynomial, the table and the hull as arguments."""
    w = np.empty((N_SCRATCH, y.shape[1]))
    _trigonometry(t, y, p, w)
    tabulated_restoring_into(y, p, w, None, table, level_low, inverse_level_step, level_step, heel_step, x, weights,
                             draft, centre, weight, density, upright, upright_low, upright_inverse, upright_step)
    accelerations(y, dydt, p, w)


@njit(cache=True, error_model="numpy")
def tabulated_controlled_rhs(t, y, dydt, p, table, level_low, inverse_level_step, level_step, heel_step, x, weights,
                             draft, centre, weight, density, upright, upright_low, upright_inverse, upright_step):
    """:func:`tabulated_coupled_rhs` with an active tank (:func:`controlled_coupled_rhs`)."""
    w = np.empty((N_SCRATCH, y.shape[1]))
    _trigonometry(t, y, p, w)
    controller_rates(y, dydt, p, P_CONTROLLER, N_STATE, w, S_PUMP_FORCE, S_TAN_TAU)
    tabulated_restoring_into(y, p, w, None, table, level_low, inverse_level_step, level_step, heel_step, x, weights,
                             draft, centre, weight, density, upright, upright_low, upright_inverse, upright_step)
    accelerations(y, dydt, p, w)


def tabulated_restoring_rhs(tabulated):
    """A right-hand side like :func:`coupled_rhs` with the hull's exact restoring from its section table
    (``tabulated`` a ``shiproll.models.restoring.TabulatedRestoring``; docs/theory.md section 10.3) in
    place of the polynomial. Its parameter columns carry each point's wave along the hull in rows
    ``P_WAVE_FACTORS`` onwards (two per station), then the two factors (a, b) of the horizontal wave
    pressure's pitch moment A (a cos chi + b sin chi) (docs/theory.md eq. 10.3c).

    The integrator takes a right-hand side rhs(t, y, dydt, p) alone, so the table reaches it in a
    closure: a one-line function, compiled anew for each hull in a session, around
    :func:`tabulated_coupled_rhs`, which numba caches on disk with the rest (the closure's body alone
    is compiled: a fraction of a second, where compiling the restoring into it took seconds). Its
    attributes: ``upright_variational`` (the same for :func:`tabulated_upright_variational`, taken by
    :func:`variational_form`), ``controlled`` (the same for :func:`tabulated_controlled_rhs`, an active
    tank), ``restoring_and_stiffness(y, p, w, stiffness)`` (the restoring alone) and ``chunk``
    (``TABULATED_CHUNK``)."""
    (table, level_low, inverse_level_step, level_step, heel_step, x, weights, draft, centre, weight,
     density) = tabulated.kernel_arguments()
    upright, upright_low, upright_inverse, upright_step = tabulated.upright_arguments()[:4]

    @njit(error_model="numpy")
    def rhs(t, y, dydt, p):
        tabulated_coupled_rhs(t, y, dydt, p, table, level_low, inverse_level_step, level_step, heel_step, x, weights,
                              draft, centre, weight, density, upright, upright_low, upright_inverse, upright_step)

    @njit(error_model="numpy")
    def controlled(t, y, dydt, p):
        tabulated_controlled_rhs(t, y, dydt, p, table, level_low, inverse_level_step, level_step, heel_step, x,
                                 weights, draft, centre, weight, density, upright, upright_low, upright_inverse,
                                 upright_step)

    @njit(error_model="numpy")
    def upright_variational(t, y, dydt, p):
        tabulated_upright_variational(t, y, dydt, p, table, level_low, inverse_level_step, level_step, heel_step, x,
                                      weights, draft, centre, weight, density, upright, upright_low, upright_inverse,
                                      upright_step)

    @njit(error_model="numpy")
    def restoring_and_stiffness(y, p, w, stiffness):
        tabulated_restoring_into(y, p, w, stiffness, table, level_low, inverse_level_step, level_step, heel_step, x,
                                 weights, draft, centre, weight, density, upright, upright_low, upright_inverse,
                                 upright_step)

    upright_variational.chunk = rhs.chunk = controlled.chunk = TABULATED_CHUNK
    rhs.upright_variational = upright_variational
    rhs.controlled = controlled
    rhs.restoring_and_stiffness = restoring_and_stiffness
    return rhs


# --- plain Python reference (the tests compare the compiled kernel with it term by term) ---------

def restoring_reference(z, phi, theta, amplitude, chi, coefficients):
    """Z, K, M of the polynomial, term by term from ``TERMS`` (coefficients (3, N_TERMS))."""
    i, j, k, l, h = TERMS[:, :5].T
    wave = amplitude**l * np.where(h > 0, np.cos(h * chi), np.where(h < 0, np.sin(-h * chi), 1.0))
    return coefficients @ (float(z) ** i * float(phi) ** j * float(theta) ** k * wave)


def coupled_rhs_reference(t, y, column, tank_terms=None, restoring=None):
    """y' of one point in plain Python: ``column`` its parameters (N_PARAMETERS,), ``tank_terms(q, v)``
    the tank's (mass 4x4, force 4) from an independent path (``coupled_tank.tank_terms_reference``),
    ``restoring(z, phi, theta, chi, amplitude, wave_length)`` the restoring (Z, K, M) if not the polynomial's."""
    p = column
    q, v = np.asarray(y[:4], float), np.asarray(y[4:], float)
    chi = p[P_DIRECTION] * p[P_OMEGA] * t + p[P_PHASE]
    amplitude = p[P_AMPLITUDE]
    coefficients = p[P_RESTORING:P_TANK].reshape(3, N_TERMS)
    if restoring is None:
        z_force, k_moment, m_moment = restoring_reference(q[0], q[1], q[2], amplitude, chi, coefficients)
    else:
        z_force, k_moment, m_moment = restoring(q[0], q[1], q[2], chi, amplitude, 2 * math.pi / p[P_WAVENUMBER])
    excitation = amplitude * np.array([p[P_D3C] * math.cos(chi) + p[P_D3S] * math.sin(chi),
                                       p[P_D5C] * math.cos(chi) + p[P_D5S] * math.sin(chi)])
    heave_pitch_mass = np.array([[p[P_M33], p[P_M35]], [p[P_M53], p[P_M55]]])
    heave_pitch_damping = np.array([[p[P_B33], p[P_B35]], [p[P_B53], p[P_B55]]])
    mass = np.zeros((4, 4))
    mass[np.ix_([0, 2], [0, 2])] = heave_pitch_mass
    mass[1, 1] = p[P_M44]
    force = np.zeros(4)
    force[[0, 2]] = np.array([z_force, m_moment]) + excitation - heave_pitch_damping @ v[[0, 2]]
    rate = v[1]
    force[1] = k_moment - p[P_B44] * rate - p[P_B44Q] * rate * abs(rate) - p[P_B44C] * rate**3
    if p[P_HAS_TANK] > 0:
        tank_mass, tank_force = tank_terms(q, v)
        mass += tank_mass
        force += tank_force
    else:
        mass[3, 3] = 1.0
    if p[P_LOCKED] > 0:
        for d in (0, 2):
            mass[d, :] = mass[:, d] = 0.0
            mass[d, d], force[d] = 1.0, 0.0
    return np.concatenate([v, np.linalg.solve(mass, force)])


# --- the variational equation of roll and tank about the upright heave-pitch response ------------

VARIATIONAL_STEP = 1e-7  # perturbation of the finite-difference directional derivatives [rad, rad/s]
N_VARIATIONAL = N_STATE + 16  # the state and four perturbation columns (phi, tau, phi', tau')


def variational_form(rhs):
    """The right-hand side of the state (rows 0-7) with four columns of the roll-tank variational
    equation along it (rows 8 + 4 c ... 11 + 4 c: d phi, d tau, d phi', d tau'), for the compiled
    ``rhs`` (:func:`coupled_rhs` or one of :func:`tabulated_restoring_rhs`). A right-hand side of the
    exact restoring brings its own (``rhs.upright_variational``: :func:`tabulated_upright_variational`,
    which evaluates the restoring once per call instead of five times, cached on disk); for any other
    the generic :func:`variational_of` is compiled in each session (numba caches no function that takes
    another as a value)."""
    own = getattr(rhs, "upright_variational", None)
    if own is not None:
        return own

    @njit
    def variational(t, y, dydt, p):
        variational_of(rhs, t, y, dydt, p)

    return variational


@njit(cache=True, error_model="numpy")
def tabulated_upright_variational(t, y, dydt, p, table, level_low, inverse_level_step, level_step, heel_step, x,
                                  weights, draft, centre, weight, density, upright, upright_low, upright_inverse,
                                  upright_step):
    """:func:`variational_of` for :func:`tabulated_coupled_rhs`, with the restoring evaluated once, at the
    state, giving its roll stiffness dK/dphi too (:func:`tabulated_restoring_into`). On the upright orbit
    (phi = tau = 0) neither the tank angle nor the rates enter the restoring, Z and M are even in phi
    (a hull symmetric about its centre plane, G on it: their roll derivative is zero) and K is odd, so a
    column's restoring is the state's with K + (dK/dphi) d phi; the rest of the right-hand side (tank,
    damping, mass) is evaluated per column as there. The exact restoring gives dK/dphi upright as the
    derivative of its table at 0+ (``upright_restoring``), which the generic form's one-sided difference
    over VARIATIONAL_STEP approaches to O(step). For the upright orbit only: off it Z and M are held at
    the state's, so their roll derivatives (which the tank's couplings carry into the roll and tank rows
    when heeled) are lost; :func:`variational_of` is the form for any other orbit."""
    m = y.shape[1]
    base = np.ascontiguousarray(y[:N_STATE])
    w = np.empty((N_SCRATCH, m))
    _trigonometry(t, base, p, w)
    roll_stiffness = np.empty(m)
    tabulated_restoring_into(base, p, w, roll_stiffness, table, level_low, inverse_level_step, level_step, heel_step,
                             x, weights, draft, centre, weight, density, upright, upright_low, upright_inverse,
                             upright_step)
    rate = np.empty((N_STATE, m))
    accelerations(base, rate, p, w)
    _copy_rates(rate, dydt)
    shifted = np.empty((N_STATE, m))
    rolled = _column_scratch(w)  # a column moves roll, the tank and their rates only: the wave and pitch rows stay
    shifted_rate = np.empty((N_STATE, m))
    for c in range(4):
        row = N_STATE + 4 * c
        _shift_along(base, y, row, shifted)
        _roll_and_tank_trigonometry(shifted, p, rolled)
        _column_roll_moment(y, row, w, roll_stiffness, rolled)
        accelerations(shifted, shifted_rate, p, rolled)
        _column_rates(y, row, rate, shifted_rate, dydt)


@njit(inline="always")
def _copy_rates(rate, dydt):
    """The state's rates into the first rows of ``dydt`` (the columns' rows follow)."""
    for d in range(rate.shape[0]):
        for i in range(rate.shape[1]):
            dydt[d, i] = rate[d, i]


@njit(inline="always")
def _column_scratch(w):
    """The scratch of a variational column on the upright orbit: the state's wave, pitch and heave-pitch
    restoring rows (a column moves roll and the tank only); the others each column fills."""
    rolled = np.empty((N_SCRATCH, w.shape[1]))
    for i in range(w.shape[1]):
        for s in (S_COS_CHI, S_SIN_CHI, S_COS_THETA, S_SIN_THETA, S_RESTORING, S_RESTORING + 2):
            rolled[s, i] = w[s, i]
    return rolled


@njit(inline="always")
def _column_roll_moment(y, row, w, roll_stiffness, rolled):
    """A column's roll moment: the state's K + (dK/dphi) times the column's roll, moved VARIATIONAL_STEP."""
    for i in range(w.shape[1]):
        rolled[S_RESTORING + 1, i] = w[S_RESTORING + 1, i] + roll_stiffness[i] * VARIATIONAL_STEP * y[row, i]


@njit(inline="always")
def _shift_along(base, y, row, shifted):
    """The state moved VARIATIONAL_STEP along the perturbation column in rows ``row`` ... ``row + 3``."""
    for d in range(N_STATE):
        for i in range(base.shape[1]):
            shifted[d, i] = base[d, i]
    for i in range(base.shape[1]):
        shifted[1, i] += VARIATIONAL_STEP * y[row, i]
        shifted[3, i] += VARIATIONAL_STEP * y[row + 1, i]
        shifted[5, i] += VARIATIONAL_STEP * y[row + 2, i]
        shifted[7, i] += VARIATIONAL_STEP * y[row + 3, i]


@njit(inline="always")
def _column_rates(y, row, rate, shifted_rate, dydt):
    """The column's rates: its velocity rows, and the one-sided difference of the roll and tank accelerations."""
    for i in range(y.shape[1]):
        dydt[row, i] = y[row + 2, i]
        dydt[row + 1, i] = y[row + 3, i]
        dydt[row + 2, i] = (shifted_rate[5, i] - rate[5, i]) / VARIATIONAL_STEP
        dydt[row + 3, i] = (shifted_rate[7, i] - rate[7, i]) / VARIATIONAL_STEP


@njit
def variational_of(rhs, t, y, dydt, p):
    """The state and the roll-tank variational columns of ``rhs``. On the upright orbit
    (phi = tau = 0) the roll and tank rows are odd in (phi, tau, phi', tau'), so a one-sided
    difference of the compiled right-hand side is their linearisation to O(step^2) (to O(step) with
    a quadratic damping): the variational equation of exactly the model that the time-domain maps run."""
    m = y.shape[1]
    base = np.ascontiguousarray(y[:N_STATE])
    rate = np.empty((N_STATE, m))
    rhs(t, base, rate, p)
    shifted = np.empty((N_STATE, m))
    shifted_rate = np.empty((N_STATE, m))
    _copy_rates(rate, dydt)
    for c in range(4):
        row = N_STATE + 4 * c
        _shift_along(base, y, row, shifted)
        rhs(t, shifted, shifted_rate, p)
        _column_rates(y, row, rate, shifted_rate, dydt)


# --- the closed loop's variational equation: an active tank about the upright orbit (docs/theory.md 15.7) ---

# A column of the closed loop's variational equation: d phi, d tau, d phi', d tau', then the controller's
# dynamic rows (``active_tank.DYNAMIC_ROWS``: the lagged pressure, the applied command, the delay queue) in
# units of the pump's largest pressure (so that the monodromy's entries are of one order: a similarity
# transform, the multipliers unchanged)
CONTROLLED_COMPONENTS = 4 + len(DYNAMIC_ROWS)


def controlled_variational_width(columns: int) -> int:
    """Rows of the closed loop's variational state with ``columns`` perturbation columns: the controlled
    state (N_CONTROLLED_STATE rows), then CONTROLLED_COMPONENTS rows per column."""
    return N_CONTROLLED_STATE + CONTROLLED_COMPONENTS * columns


@njit(inline="always")
def _controlled_shift_along(base, y, row, p, shifted):
    """The controlled state moved VARIATIONAL_STEP along the column in rows ``row`` ... (roll, tank, their
    rates, and the controller's dynamic rows, these scaled by the pump's largest pressure)."""
    for d in range(N_CONTROLLED_STATE):
        for i in range(base.shape[1]):
            shifted[d, i] = base[d, i]
    for i in range(base.shape[1]):
        shifted[1, i] += VARIATIONAL_STEP * y[row, i]
        shifted[3, i] += VARIATIONAL_STEP * y[row + 1, i]
        shifted[5, i] += VARIATIONAL_STEP * y[row + 2, i]
        shifted[7, i] += VARIATIONAL_STEP * y[row + 3, i]
    for j in range(len(DYNAMIC_ROWS)):
        r = N_STATE + DYNAMIC_ROWS[j]
        for i in range(base.shape[1]):
            shifted[r, i] += VARIATIONAL_STEP * p[P_CONTROLLER + C_MAX_PRESSURE, i] * y[row + 4 + j, i]


@njit(inline="always")
def _controlled_column_rates(y, row, p, rate, shifted_rate, dydt):
    """:func:`_column_rates` with the one-sided differences of the controller's dynamic rows' rates."""
    _column_rates(y, row, rate, shifted_rate, dydt)
    for j in range(len(DYNAMIC_ROWS)):
        r = N_STATE + DYNAMIC_ROWS[j]
        for i in range(y.shape[1]):
            scale = VARIATIONAL_STEP * p[P_CONTROLLER + C_MAX_PRESSURE, i]
            dydt[row + 4 + j, i] = (shifted_rate[r, i] - rate[r, i]) / scale


@njit
def controlled_variational_of(rhs, t, y, dydt, p):
    """:func:`variational_of` for a controlled right-hand side (:func:`controlled_coupled_rhs` or a
    tabulated restoring's ``controlled``): the controlled state (N_CONTROLLED_STATE rows) and as many
    columns of CONTROLLED_COMPONENTS rows as ``y`` holds (:func:`controlled_variational_width`), each moved
    along roll, the tank, their rates and the controller's dynamic rows. Between the controller's samples
    its rows move only by the pump's lag; the samples are :func:`controlled_variational_update`'s."""
    m = y.shape[1]
    columns = (y.shape[0] - N_CONTROLLED_STATE) // CONTROLLED_COMPONENTS
    base = np.ascontiguousarray(y[:N_CONTROLLED_STATE])
    rate = np.empty((N_CONTROLLED_STATE, m))
    rhs(t, base, rate, p)
    shifted = np.empty((N_CONTROLLED_STATE, m))
    shifted_rate = np.empty((N_CONTROLLED_STATE, m))
    _copy_rates(rate, dydt)
    for c in range(columns):
        row = N_CONTROLLED_STATE + CONTROLLED_COMPONENTS * c
        _controlled_shift_along(base, y, row, p, shifted)
        rhs(t, shifted, shifted_rate, p)
        _controlled_column_rates(y, row, p, rate, shifted_rate, dydt)


def controlled_variational_form(rhs):
    """The closed loop's variational right-hand side for the controlled ``rhs`` by
    :func:`controlled_variational_of` (compiled in each session: numba caches no function that takes
    another as a value); the exact restoring's own is :func:`tabulated_controlled_variational_rhs`."""

    @njit
    def variational(t, y, dydt, p):
        controlled_variational_of(rhs, t, y, dydt, p)

    return variational


@njit(cache=True, error_model="numpy")
def tabulated_controlled_variational(t, y, dydt, p, table, level_low, inverse_level_step, level_step, heel_step, x,
                                     weights, draft, centre, weight, density, upright, upright_low, upright_inverse,
                                     upright_step):
    """:func:`controlled_variational_of` for :func:`tabulated_controlled_rhs`, the restoring evaluated once, at
    the state, as :func:`tabulated_upright_variational` does (upright orbit only, for the same reasons): a
    column's restoring is the state's with K + (dK/dphi) d phi; the pump's force and the controller's rates
    (``active_tank.controller_rates``), the tank, damping and mass per column."""
    m = y.shape[1]
    columns = (y.shape[0] - N_CONTROLLED_STATE) // CONTROLLED_COMPONENTS
    base = np.ascontiguousarray(y[:N_CONTROLLED_STATE])
    w = np.empty((N_SCRATCH, m))
    rate = np.empty((N_CONTROLLED_STATE, m))
    _trigonometry(t, base, p, w)
    controller_rates(base, rate, p, P_CONTROLLER, N_STATE, w, S_PUMP_FORCE, S_TAN_TAU)
    roll_stiffness = np.empty(m)
    tabulated_restoring_into(base, p, w, roll_stiffness, table, level_low, inverse_level_step, level_step, heel_step,
                             x, weights, draft, centre, weight, density, upright, upright_low, upright_inverse,
                             upright_step)
    accelerations(base, rate, p, w)
    _copy_rates(rate, dydt)
    shifted = np.empty((N_CONTROLLED_STATE, m))
    rolled = _column_scratch(w)  # a column moves roll, the tank, their rates and the pump: the wave and pitch rows stay
    shifted_rate = np.empty((N_CONTROLLED_STATE, m))
    for c in range(columns):
        row = N_CONTROLLED_STATE + CONTROLLED_COMPONENTS * c
        _controlled_shift_along(base, y, row, p, shifted)
        _roll_and_tank_trigonometry(shifted, p, rolled)
        controller_rates(shifted, shifted_rate, p, P_CONTROLLER, N_STATE, rolled, S_PUMP_FORCE, S_TAN_TAU)
        _column_roll_moment(y, row, w, roll_stiffness, rolled)
        accelerations(shifted, shifted_rate, p, rolled)
        _controlled_column_rates(y, row, p, rate, shifted_rate, dydt)


def tabulated_controlled_variational_rhs(tabulated):
    """The closed loop's variational right-hand side of the exact restoring (:func:`tabulated_controlled_variational`
    with the hull's table, ``tabulated`` a ``TabulatedRestoring``), as :func:`tabulated_restoring_rhs` makes its
    closures: the closure's body alone is compiled in a session."""
    (table, level_low, inverse_level_step, level_step, heel_step, x, weights, draft, centre, weight,
     density) = tabulated.kernel_arguments()
    upright, upright_low, upright_inverse, upright_step = tabulated.upright_arguments()[:4]

    @njit(error_model="numpy")
    def variational(t, y, dydt, p):
        tabulated_controlled_variational(t, y, dydt, p, table, level_low, inverse_level_step, level_step, heel_step,
                                         x, weights, draft, centre, weight, density, upright, upright_low,
                                         upright_inverse, upright_step)

    variational.chunk = TABULATED_CHUNK
    return variational


@njit(cache=True, error_model="numpy")
def controlled_variational_update(t, y, scratch, p):
    """The integrator's update of the closed loop's variational equation: the controller's discrete update
    (``active_tank.controller_update``) applied to the state and to the state moved along each column (same
    t, same step counter: the samples fall together), each column's dynamic rows the one-sided difference of
    the two. About the upright orbit the command is zero and the pump idles, so the moved states' commands
    stay far inside the pump's limits: the update of the columns is the unsaturated law's, linear in the
    measured states and the queue."""
    m = y.shape[1]
    columns = (y.shape[0] - N_CONTROLLED_STATE) // CONTROLLED_COMPONENTS
    before = y[:N_CONTROLLED_STATE].copy()
    after = before.copy()
    controller_update(t, after, p, P_CONTROLLER, N_STATE)
    shifted = np.empty((N_CONTROLLED_STATE, m))
    for c in range(columns):
        row = N_CONTROLLED_STATE + CONTROLLED_COMPONENTS * c
        _controlled_shift_along(before, y, row, p, shifted)
        controller_update(t, shifted, p, P_CONTROLLER, N_STATE)
        for j in range(len(DYNAMIC_ROWS)):
            r = N_STATE + DYNAMIC_ROWS[j]
            for i in range(m):
                scale = VARIATIONAL_STEP * p[P_CONTROLLER + C_MAX_PRESSURE, i]
                y[row + 4 + j, i] = (shifted[r, i] - after[r, i]) / scale
    for d in range(N_CONTROLLED_STATE):
        for i in range(m):
            y[d, i] = after[d, i]
