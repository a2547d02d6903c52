"""The coupled heave-roll-pitch-tank model driven by an irregular sea, with radiation by Cummins'
equation: the compiled right-hand side over batches of realizations (docs/theory.md section 14.8).

The ship's rows are those of ``shiproll.models.coupled`` (exact restoring from the hull's section table,
roll damping, the tank), with three changes:

- the wave along the hull is a sum of N components (``shiproll.models.irregular_waves``): at station s
  eta_s = sum_n a_n kappa_ns cos(k_n (x_s - x_G) - chi_n), chi_n = sigma_n t + chi0_n (sigma_n the
  component's encounter frequency with the sign of the regular model's phase, eq. 14.7), each component
  with its own Smith factor kappa_ns, and its diffraction force and the horizontal pressure's pitch
  moment at its own frequency (eq. 14.24);
- heave and pitch radiation by Cummins (1962): mass M + A_inf and the memory of the zero-speed
  retardation kernels as state-space systems (``shiproll.models.radiation``) carried as extra state rows,
  with Salvesen, Tuck & Faltinsen's speed terms in the time domain (eq. 14.25):

      F3 = -A33inf z'' - A35inf theta'' - mu33[z' + U theta] - mu35[theta'] - U A33inf theta'
      F5 = -A53inf z'' - A55inf theta'' - mu53[z'] - mu55[theta'] + U A33inf z' + U mu33[z + U Theta]
           + U^2 A33inf theta,

  mu_ij[u] = int_0^t K_ij(t - tau) u(tau) d tau, Theta = int_0^t theta dt; roll keeps its added inertia
  and damping at the roll natural frequency, as in regular waves (it responds there);
- the wave is ramped in over the first seconds (a half cosine), and the running integrals of heave,
  roll, pitch, the tank angle and the elevation at G and of their squares after the ramp are extra
  state rows (the realization's means and standard deviations, integrated with the motions).

Rows of the state (one column per realization): 0-7 those of ``shiproll.models.coupled`` (z, phi,
theta, tau and their rates), then the radiation states block by block (:data:`RADIATION_INPUTS`), then
Theta, then the statistics rows (:data:`STATISTICS`), and with an active tank (a controlled state,
``n_state(..., controlled=True)``) the controller's rows of ``shiproll.models.active_tank`` after them
(s0 = ``n_state(n_r)``: the passive layout unchanged; docs/theory.md section 15). Rows of the parameters: those of
``shiproll.models.coupled`` (the wave amplitude row 0: its regular wave and diffraction off), then
``P_SEA`` (the point's sea: its index into the shared component arrays), ``P_SPEED`` U [m/s],
``P_RAMP`` [s], ``P_PITCH_LIMIT`` [rad], then 2 N rows, a_n cos(chi0_n) and a_n sin(chi0_n) of its components.

Shared by every point (arguments of the kernel, one set per study): ``sigma`` (seas, N) [rad/s] and
the coefficient arrays ``coef_cos``, ``coef_sin`` (seas, N, stations + 3): row s < stations the wave
factors kappa_ns cos(k_n (x_s - x_G)), kappa_ns sin(...); then the heave diffraction force, the pitch
diffraction moment and the horizontal pressure's pitch moment per unit amplitude, each as the (c, s)
of a_n (c cos chi_n + s sin chi_n), the regular model's form (``shiproll.studies.coupled``).

Speed: the points of a chunk share their time (one step for the batch) and usually their sea, so the
cos(sigma_n t), sin(sigma_n t) are computed once per chunk and RK stage, and each point turns them by its
own phases (angle addition); the cost per point is then the (stations + 3) x N products of the sum
(docs/theory.md section 14.8, "Cost").
"""

import math

import numpy as np
from numba import njit

from shiproll.models import coupled as base
from shiproll.models.active_tank import N_CONTROLLER_STATES, controller_rates, controller_update
from shiproll.models._restoring_kernel import tabulated_restoring, upright_restoring
from shiproll.models.coupled import FAST

# extra parameter rows after the coupled model's
P_SEA = base.N_PARAMETERS
P_SPEED = P_SEA + 1
P_RAMP = P_SEA + 2
P_PITCH_LIMIT = P_SEA + 3  # [rad] (PITCH_LIMIT)
P_PHASES = P_SEA + 4  # then N rows a_n cos(chi0_n), N rows a_n sin(chi0_n)

# the radiation blocks in state order: (kernel entry, input), input 0 z' + U theta, 1 z + U Theta,
# 2 theta', 3 z'; the force rows they act on are in the kernel (eq. 14.25)
RADIATION_INPUTS = (((3, 3), 0), ((3, 3), 1), ((3, 5), 2), ((5, 3), 3), ((5, 5), 2))
# the statistics rows after Theta: integrals over the record of these, then of their squares
STATISTICS = ("heave", "roll", "pitch", "tank", "elevation")
N_STATISTICS = 2 * len(STATISTICS)
# A pitch beyond this [rad] (the default of the row P_PITCH_LIMIT) ends a realization as failed: linear radiation and diffraction, no slamming
# or green water, and the section table's waterlines (level / cos(theta)) mean nothing there; it is where
# a realization of a sea far too steep for the hull runs away, not a roll outcome
PITCH_LIMIT = math.radians(45.0)


def n_parameters(components: int) -> int:
    """Parameter rows of a point with ``components`` wave components."""
    return P_PHASES + 2 * components


def n_state(radiation_states: int, controlled: bool = False) -> int:
    """State rows with ``radiation_states`` rows of the radiation blocks; ``controlled``: with an active
    tank's controller rows after the statistics rows (their first row is ``n_state(radiation_states)``)."""
    return base.N_STATE + radiation_states + 1 + N_STATISTICS + (N_CONTROLLER_STATES if controlled else 0)


@njit(cache=True, error_model="numpy", fastmath=FAST)
def _trigonometry(y, p, w):
    """The scratch rows of ``coupled._trigonometry`` but the wave phase's (the regular wave is off)."""
    for i in range(y.shape[1]):
        w[base.S_COS_CHI, i] = 1.0
        w[base.S_SIN_CHI, i] = 0.0
        w[base.S_COS_THETA, i] = math.cos(y[2, i])
        w[base.S_SIN_THETA, i] = math.sin(y[2, i])
    base._roll_and_tank_trigonometry(y, p, w)


@njit(cache=True, inline="always", error_model="numpy", fastmath=FAST)
def ramp(t, duration):
    """The wave's ramp: 0.5 (1 - cos(pi t / duration)) until ``duration`` [s], then 1."""
    if t >= duration:
        return 1.0
    return 0.5 * (1.0 - math.cos(math.pi * t / duration))


@njit(cache=True, error_model="numpy", fastmath=FAST)
def wave_sums(t, p, i, sigma, coef_cos, coef_sin, base_cos, base_sin, turned_cos, turned_sin, out):
    """Point i's sums over its components at t: ``out`` (rows + 1,) the rows (last axis) of the coefficient arrays
    (the elevation at each station, the diffraction heave force and pitch moment, the horizontal pitch
    moment) then the elevation at G, all times the ramp; ``base_cos``, ``base_sin`` the cos, sin of
    sigma_n t of the point's sea (filled by the caller), ``turned_*`` scratch (N,)."""
    sea = int(p[P_SEA, i])
    n = sigma.shape[1]
    level = ramp(t, p[P_RAMP, i])
    at_g = 0.0
    for c in range(n):  # a_n cos(chi_n), a_n sin(chi_n) by angle addition
        pc, ps = p[P_PHASES + c, i], p[P_PHASES + n + c, i]
        turned_cos[c] = base_cos[c] * pc - base_sin[c] * ps
        turned_sin[c] = base_sin[c] * pc + base_cos[c] * ps
        at_g += turned_cos[c]
    rows = coef_cos.shape[2]
    for r in range(rows):
        out[r] = 0.0
    # components outer, rows inner: each component adds its column to every row (an axpy, which vectorises
    # over the rows in a fixed order; a dot product per row would need reassociation to vectorise)
    for c in range(n):
        tc, ts = turned_cos[c], turned_sin[c]
        for r in range(rows):
            out[r] += coef_cos[sea, c, r] * tc + coef_sin[sea, c, r] * ts
    for r in range(rows):
        out[r] *= level
    out[rows] = level * at_g


@njit(cache=True, error_model="numpy", fastmath=FAST)
def irregular_coupled_rhs(t, y, dydt, p, sigma, coef_cos, coef_sin, rad_a, rad_b, rad_c, blocks, added_inf_33,
                          table, level_low, inverse_level_step, level_step, heel_step, x, weights, draft, centre,
                          weight, density, upright, upright_low, upright_inverse, upright_step):
    """y' of every realization of a chunk (module docstring): t (m,), y and dydt (n_state, m), p
    (n_parameters, m). Radiation: ``rad_a`` (n_r, n_r) block diagonal, ``rad_b``, ``rad_c`` (n_r,), the
    blocks' (first row, order, input) in ``blocks`` (len(RADIATION_INPUTS), 3), ``added_inf_33`` A33inf [kg];
    the hull's table as ``shiproll.models.coupled.tabulated_coupled_rhs``. A state with the controller's
    rows after the statistics rows (``n_state(n_r, controlled=True)``) has an active tank: the pump's force
    and the controller's rates from ``active_tank.controller_rates``; without them, the passive tank."""
    m = y.shape[1]
    stations = x.shape[0]
    n = sigma.shape[1]
    w = np.empty((base.N_SCRATCH, m))
    _trigonometry(y, p, w)
    controller_rows = base.N_STATE + rad_b.shape[0] + 1 + N_STATISTICS  # n_state(n_r): the passive state's rows
    if y.shape[0] >= controller_rows + N_CONTROLLER_STATES:
        controller_rates(y, dydt, p, base.P_CONTROLLER, controller_rows, w, base.S_PUMP_FORCE, base.S_TAN_TAU)
    base_cos, base_sin = np.empty(n), np.empty(n)
    turned_cos, turned_sin = np.empty(n), np.empty(n)
    sums = np.empty(coef_cos.shape[2] + 1)
    zeros = np.zeros(stations)
    offsets = np.empty(stations, dtype=np.uint64)
    fractions = np.empty(stations)
    n_r = rad_b.shape[0]
    theta_row = base.N_STATE + n_r
    stats = theta_row + 1
    memory = np.empty(blocks.shape[0])
    last_time, last_sea = math.nan, -1
    for i in range(m):
        sea = int(p[P_SEA, i])
        if t[i] != last_time or sea != last_sea:  # the sea's phasors at this time, shared down the chunk
            for c in range(n):
                angle = sigma[sea, c] * t[i]
                base_cos[c] = math.cos(angle)
                base_sin[c] = math.sin(angle)
            last_time, last_sea = t[i], sea
        wave_sums(t[i], p, i, sigma, coef_cos, coef_sin, base_cos, base_sin, turned_cos, turned_sin, sums)
        z, phi, theta = y[0, i], y[1, i], y[2, i]
        if abs(theta) > p[P_PITCH_LIMIT, i]:  # outside the model: a failed realization, not an outcome
            for r in range(dydt.shape[0]):
                dydt[r, i] = math.nan
            w[base.S_RESTORING, i] = w[base.S_RESTORING + 1, i] = w[base.S_RESTORING + 2, i] = math.nan
            continue
        # the exact restoring on the summed elevation: the regular lookup with its wave factors the elevation
        # itself and a unit wave at chi = 0 (A (wave_cos cos chi + wave_sin sin chi) = eta_s)
        if phi == 0.0:
            heave_force, roll_moment, pitch_moment, _ = upright_restoring(
                upright, upright_low, upright_inverse, upright_step, heel_step, x, weights, draft, centre, weight,
                density, sums, zeros, 1.0, z, theta, 1.0, 0.0, w[base.S_COS_THETA, i], w[base.S_SIN_THETA, i],
                offsets, fractions)
        else:
            heave_force, roll_moment, pitch_moment = tabulated_restoring(
                table, level_low, inverse_level_step, level_step, heel_step, x, weights, draft, centre, weight,
                density, sums, zeros, 1.0, z, phi, theta, 1.0, 0.0, w[base.S_COS_PHI, i], w[base.S_SIN_PHI, i],
                w[base.S_COS_THETA, i], w[base.S_SIN_THETA, i], offsets, fractions)
        heave_force += sums[stations]
        pitch_moment += sums[stations + 1] + sums[stations + 2]
        # Cummins' memory and the speed terms that are not damping (eq. 14.25); the U A33inf rates are
        # the damping rows P_B35, P_B53
        u = p[P_SPEED, i]
        inputs = (y[4, i] + u * theta, z + u * y[theta_row, i], y[6, i], y[4, i])
        for b in range(blocks.shape[0]):
            first, order = blocks[b, 0], blocks[b, 1]
            acc = 0.0
            for r in range(first, first + order):
                acc += rad_c[r] * y[base.N_STATE + r, i]
            memory[b] = acc
        heave_force -= memory[0] + memory[2]
        pitch_moment += u * memory[1] - memory[3] - memory[4] + u * u * added_inf_33 * theta
        w[base.S_RESTORING, i], w[base.S_RESTORING + 1, i], w[base.S_RESTORING + 2, i] = (
            heave_force, roll_moment, pitch_moment)
        for b in range(blocks.shape[0]):
            first, order = blocks[b, 0], blocks[b, 1]
            drive = inputs[blocks[b, 2]]
            for r in range(first, first + order):
                acc = rad_b[r] * drive
                for c in range(first, first + order):
                    acc += rad_a[r, c] * y[base.N_STATE + c, i]
                dydt[base.N_STATE + r, i] = acc
        dydt[theta_row, i] = theta
        recording = 1.0 if t[i] >= p[P_RAMP, i] else 0.0
        for k in range(4):
            dydt[stats + k, i] = recording * y[k, i]
            dydt[stats + len(STATISTICS) + k, i] = recording * y[k, i] * y[k, i]
        at_g = sums[coef_cos.shape[2]]
        dydt[stats + 4, i] = recording * at_g
        dydt[stats + len(STATISTICS) + 4, i] = recording * at_g * at_g
    base.accelerations(y, dydt, p, w)


def irregular_rhs(tabulated, seas, radiation, controlled: bool = False):
    """A right-hand side rhs(t, y, dydt, p) for the batched integrator: :func:`irregular_coupled_rhs` with
    the hull's section table (``tabulated``, a ``shiproll.models.restoring.TabulatedRestoring``), the seas'
    shared arrays ``seas`` = (sigma, coef_cos, coef_sin) and the radiation system ``radiation`` = (rad_a,
    rad_b, rad_c, blocks, added_inf_33) in a one-line closure (compiled per study; the kernel itself is
    cached on disk). Its ``chunk`` is the tabulated restoring's. ``controlled`` (an active tank, on the
    state ``n_state(n_r, controlled=True)``): ``rhs.update`` is the integrator's discrete update after every
    step, ``active_tank.controller_update`` on the controller's rows (the samples, the delay queue, the
    pump's monitors)."""
    (table, level_low, inverse_level_step, level_step, heel_step, x, weights, draft, centre, weight,
     density) = tabulated.kernel_arguments()
    upright, upright_low, upright_inverse, upright_step = tabulated.upright_arguments()[:4]
    sigma, coef_cos, coef_sin = (np.ascontiguousarray(a, dtype=float) for a in seas)
    rad_a, rad_b, rad_c = (np.ascontiguousarray(a, dtype=float) for a in radiation[:3])
    blocks = np.ascontiguousarray(radiation[3], dtype=np.int64)
    added_inf_33 = float(radiation[4])

    @njit(error_model="numpy")
    def rhs(t, y, dydt, p):
        irregular_coupled_rhs(t, y, dydt, p, sigma, coef_cos, coef_sin, rad_a, rad_b, rad_c, blocks, added_inf_33,
                              table, level_low, inverse_level_step, level_step, heel_step, x, weights, draft, centre,
                              weight, density, upright, upright_low, upright_inverse, upright_step)

    rhs.chunk = base.TABULATED_CHUNK
    if controlled:
        s0 = n_state(rad_b.shape[0])

        @njit(error_model="numpy")
        def update(t, y, scratch, p):
            controller_update(t, y, p, base.P_CONTROLLER, s0)

        rhs.update = update
    return rhs
