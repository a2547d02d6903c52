"""An active U-tank: a pump in the duct, its limits, and the sampled controllers that drive it
(docs/theory.md section 15), as compiled pieces of the coupled model's right-hand sides.

The pump (Neves et al. 2007 put it "at the centre of the duct", their eq. 5 carrying its power) raises the
pressure by Delta_p from the starboard to the port side of the duct. By virtual work (the duct's fluid,
of section h_d x_t, moves (w_r / h_d) dZ when the port level rises dZ) it is the force Delta_p A_r along
the U on Z, A_r = w_r x_t, the same as an air-pressure difference of the opposite sign; its volume flow is
Q = A_r Z' and its power P = Delta_p Q, exactly the rate of work of that force (eq. 15.1). Limits, each at
every evaluation of the right-hand side (eq. 15.2):

- |Delta_p| <= max_pressure;
- a pump curve for the flow: driving along the flow (Delta_p Q > 0) it can add at most
  max_pressure (1 - |Q| / max_flow), none beyond max_flow; braking the flow it may use all of max_pressure;
- |Delta_p Q| <= max_power, driving or braking.

The pressure the pump makes follows its command with a first-order lag (``lag`` > 0: a state row) or at
once. The controller is sampled: every k integration steps, k dt the nearest to ``sample_interval`` that
the study's step allows (``sampling_steps``: in maps a divisor of the steps per period, so that the sampling
repeats with the encounter period), it reads what a ship measures, the roll angle and rate (a gyro) and the tank level and its rate
(level gauges: tau = atan(Z / b)), computes its command, and the command is applied ``delay_samples``
samples later, held between samples (zero-order hold). This is a discrete update of state rows after
every step (``controller_update``, the integrator's ``update``); the right-hand side reads them.

The laws (docs/theory.md sections 15.4-15.6), F = b A_r Delta_p the pump's generalised force on tau at small tau:

- ``roll-rate``: Delta_p = K_l (g phi' - tau) - K_d tau' (eq. 15.3): the fluid level driven towards g phi'
  by a proportional-derivative level loop, the fluid's weight on the rising side against the roll velocity;
- ``lyapunov`` (in the manner of Holden et al. 2009, re-derived for Lloyd's tank, eqs. 15.4-15.6): the
  tank's moment -c_t4 tau taken as the virtual control of the roll's energy
  V = (1/2) I phi'^2 + (1/2) C phi^2, asked to be -k phi' - delta |phi| tanh(phi' / eps) (so that
  dV/dt <= -(B + k) phi'^2 + 0.28 delta eps |phi| for every roll-stiffness variation |dC| <= delta), i.e.
  the desired level tau_d = (k phi' + delta |phi| tanh(phi' / eps)) / c_t4; the pump cancels the tank's own
  restoring, damping and roll drive and makes the level track tau_d as a second-order system:
  F = c_tt tau + c_t4 phi + b_tt tau' - a_tt (w_c^2 (tau - tau_d) + 2 zeta_c w_c tau');
- ``tuning`` (eq. 15.7): F = -(a_tt (r w_m)^2 - c_tt) tau, a stiffness added to the fluid's so that the tank's
  natural frequency is r times the roll frequency w_m measured from the roll's zero crossings (each
  new half-period's estimate weighted by ``smoothing``), the tank's stiffness kept at or above a quarter of
  its own.

Rows. The controller's parameters are a block of the tank's parameter vector (rows ``row + C_*``, ``row``
the block's first row in the kernel's parameters); its states are rows ``s0 + X_*`` of the state, ``s0``
the kernel's (8 in the regular kernel, after the mechanical rows). Every column of a controlled kernel
carries the rows; a column whose C_LAW is 0 leaves them alone and gets no pump force.
"""

import math

import numpy as np
from numba import njit

from shiproll.descriptions.controller import LAWS, MAX_DELAY_SAMPLES, Controller
from shiproll.errors import ShiprollInputError

# the law codes of C_LAW (0: the pump off, the passive tank)
LAW_CODES = {law: code for code, law in enumerate(LAWS)}
PASSIVE, ROLL_RATE, LYAPUNOV, TUNING = (LAW_CODES[law] for law in LAWS)

# parameter rows of the controller's block
C_LAW = 0
C_AREA = 1  # A_r = w_r x_t [m^2]
C_LEVER = 2  # b [m]: dZ/dtau at tau = 0
C_MAX_PRESSURE, C_MAX_FLOW, C_MAX_POWER = 3, 4, 5  # [Pa], [m^3/s], [W]
C_LAG = 6  # [s]
C_SAMPLE_INTERVAL = 7  # [s]
C_DELAY = 8  # whole samples
C_SAMPLE_STEPS = 9  # integration steps per sample (``sampling_steps``: set by the study for its step)
C_GAINS = 10  # the law's gains in command units (``controller_parameters``), N_GAINS rows
N_GAINS = 8
N_CONTROL_PARAMETERS = C_GAINS + N_GAINS

# state rows after s0
X_ACTUATOR = 0  # the pump's pressure behind its lag [Pa]
X_APPLIED = 1  # the command applied now [Pa]
X_QUEUE = 2  # MAX_DELAY_SAMPLES rows: the commands computed, not yet applied (newest first)
X_PHI_PREVIOUS = X_QUEUE + MAX_DELAY_SAMPLES  # roll at the last sample (tuning law's zero crossings)
X_CROSSING_TIME = X_PHI_PREVIOUS + 1  # time of the last zero crossing counted [s] (-1: none yet)
X_FREQUENCY = X_CROSSING_TIME + 1  # the measured roll frequency [rad/s]
X_SWING = X_FREQUENCY + 1  # largest |phi| since the last crossing
X_PRESSURE = X_SWING + 1  # monitors, set after every step: the pressure the pump delivers [Pa]
X_FLOW = X_PRESSURE + 1  # Q = A_r Z' [m^3/s]
X_POWER = X_FLOW + 1  # P = Delta_p Q [W]
X_SATURATED = X_POWER + 1  # steps at which a limit cut the pump's pressure
X_STEPS = X_SATURATED + 1  # steps taken
X_ENERGY = X_STEPS + 1  # energy drawn, int max(P, 0) dt [J] (no credit for braking)
X_WORK = X_ENERGY + 1  # work done on the fluid, int P dt [J]
X_PEAK_PRESSURE = X_WORK + 1  # the largest |Delta_p|, |Q|, |P| since the start (the transient too)
X_PEAK_FLOW = X_PEAK_PRESSURE + 1
X_PEAK_POWER = X_PEAK_FLOW + 1
N_CONTROLLER_STATES = X_PEAK_POWER + 1
# the rows a step moves continuously (the others are set by the update, their rates zero)
CONTINUOUS_ROWS = (X_ACTUATOR, X_ENERGY, X_WORK)
# the dynamic rows of the closed loop's variational equation (docs/theory.md 15.7)
DYNAMIC_ROWS = (X_ACTUATOR, X_APPLIED) + tuple(X_QUEUE + k for k in range(MAX_DELAY_SAMPLES))

# the tuning law keeps the tank's stiffness at least this share of its own
TUNING_STIFFNESS_FLOOR = 0.25


def controller_parameters(controller: Controller | None, coefficients: dict, lever: float, area: float) -> np.ndarray:
    """The controller's block (N_CONTROL_PARAMETERS,) for a tank of Lloyd's linear ``coefficients``
    (``coupled_tank.linear_limit``: a_tt, c_tt, a_t4, c_t4, b_tt per radian), reservoir half distance
    ``lever`` b [m] and reservoir area ``area`` A_r [m^2]; ``None`` or a passive controller: the pump off."""
    block = np.zeros(N_CONTROL_PARAMETERS)
    block[C_AREA], block[C_LEVER] = area, lever
    block[C_MAX_PRESSURE] = block[C_MAX_FLOW] = block[C_MAX_POWER] = 1.0
    block[C_SAMPLE_INTERVAL] = block[C_SAMPLE_STEPS] = 1.0
    if controller is None or not controller.active:
        return block
    if area <= 0 or lever <= 0:
        raise ShiprollInputError(f"{controller.source}: an active controller needs a tank (reservoir area and width "
                                 f"> 0), received A_r = {area:g} m^2, b = {lever:g} m")
    g = controller.law_gains
    block[C_LAW] = LAW_CODES[controller.law]
    block[C_MAX_PRESSURE], block[C_MAX_FLOW] = controller.max_pressure, controller.max_flow
    block[C_MAX_POWER], block[C_LAG] = controller.max_power, controller.lag
    block[C_SAMPLE_INTERVAL], block[C_DELAY] = controller.sample_interval, controller.delay_samples
    force = lever * area  # generalised force on tau per pascal [m^3]
    a_tt, c_tt, c_t4, b_tt = coefficients["a_tt"], coefficients["c_tt"], coefficients["c_t4"], coefficients["b_tt"]
    gains = block[C_GAINS:]
    if controller.law == "roll-rate":
        gains[:3] = g["gain"], g["level_gain"], g["level_rate_gain"]
    elif controller.law == "lyapunov":
        w_c, zeta = g["tracking_frequency"], g["tracking_damping"]
        gains[:8] = (g["damping_gain"] / c_t4, g["parametric_bound"] / c_t4, 1.0 / g["boundary_layer"],
                     c_tt / force, c_t4 / force, b_tt / force, a_tt * w_c**2 / force, 2.0 * a_tt * zeta * w_c / force)
    else:  # tuning
        gains[:6] = (a_tt * g["tuning_ratio"] ** 2 / force, c_tt / force, g["smoothing"],
                     np.radians(g["dead_band_deg"]), TUNING_STIFFNESS_FLOOR * c_tt / force,
                     np.sqrt(c_tt / a_tt) / g["tuning_ratio"])
    return block


@njit(cache=True, inline="always", error_model="numpy")
def pump_pressure(asked, flow, max_pressure, max_flow, max_power):
    """The pressure [Pa] the pump delivers when asked for ``asked`` at the flow ``flow`` (eq. 15.2)."""
    u = min(max(asked, -max_pressure), max_pressure)
    if u * flow > 0.0:  # driving along the flow: the pump curve
        available = max_pressure * max(0.0, 1.0 - abs(flow) / max_flow)
        u = min(max(u, -available), available)
    if abs(u * flow) > max_power:
        u = math.copysign(max_power / abs(flow), u)
    return u


@njit(cache=True, inline="always", error_model="numpy")
def pump_state(p, row, s0, i, y, tan_tau):
    """(delivered pressure [Pa], flow [m^3/s], the pressure asked [Pa]) of point i in the state y, with
    ``tan_tau`` = tan(tau) of its state."""
    flow = p[row + C_AREA, i] * p[row + C_LEVER, i] * (1.0 + tan_tau * tan_tau) * y[7, i]  # A_r Z'
    asked = y[s0 + X_ACTUATOR, i] if p[row + C_LAG, i] > 0.0 else y[s0 + X_APPLIED, i]
    u = pump_pressure(asked, flow, p[row + C_MAX_PRESSURE, i], p[row + C_MAX_FLOW, i], p[row + C_MAX_POWER, i])
    return u, flow, asked


@njit(cache=True, error_model="numpy")
def controller_rates(y, dydt, p, row, s0, w, pump_row, tan_row):
    """The controller's part of y' for every point: the pump's force on Z (A_r Delta_p) into the scratch
    row ``pump_row`` of ``w``, read by the tank's generalised force, and the rates of the controller's rows
    (the lag, the energy drawn and the work; the others held between updates). ``w[tan_row]`` holds tan(tau)
    of every point. A point without a controller (C_LAW 0) gets no force and zero rates."""
    m = y.shape[1]
    for r in range(N_CONTROLLER_STATES):  # rows outer: the stores vectorise
        for i in range(m):
            dydt[s0 + r, i] = 0.0
    for i in range(m):
        if p[row + C_LAW, i] == 0.0:
            w[pump_row, i] = 0.0
            continue
        u, flow, asked = pump_state(p, row, s0, i, y, w[tan_row, i])
        w[pump_row, i] = u * p[row + C_AREA, i]
        lag = p[row + C_LAG, i]
        if lag > 0.0:
            dydt[s0 + X_ACTUATOR, i] = (y[s0 + X_APPLIED, i] - y[s0 + X_ACTUATOR, i]) / lag
        power = u * flow
        dydt[s0 + X_ENERGY, i] = max(power, 0.0)
        dydt[s0 + X_WORK, i] = power


@njit(cache=True, inline="always", error_model="numpy")
def desired_level(p, row, i, phi, rate):
    """The Lyapunov law's desired tank level tau_d = (k phi' + delta |phi| tanh(phi' / eps)) / c_t4 (eq. 15.5)."""
    g = row + C_GAINS
    return p[g, i] * rate + p[g + 1, i] * abs(phi) * math.tanh(rate * p[g + 2, i])


@njit(cache=True, inline="always", error_model="numpy")
def command(p, row, i, law, phi, rate, tau, tau_rate, frequency):
    """The law's pressure command [Pa] from the measured states (eqs. 15.3-15.7), before the pump's limits."""
    g = row + C_GAINS
    if law == ROLL_RATE:
        return p[g + 1, i] * (p[g, i] * rate - tau) - p[g + 2, i] * tau_rate
    if law == LYAPUNOV:
        desired = desired_level(p, row, i, phi, rate)
        return (p[g + 3, i] * tau + p[g + 4, i] * phi + p[g + 5, i] * tau_rate
                - p[g + 6, i] * (tau - desired) - p[g + 7, i] * tau_rate)
    # tuning: the stiffness that puts the tank's frequency at r times the measured roll frequency
    added = p[g, i] * frequency * frequency - p[g + 1, i]
    return -max(added, p[g + 4, i] - p[g + 1, i]) * tau


@njit(cache=True, error_model="numpy")
def controller_update(t, y, p, row, s0):
    """The discrete update after every step (the integrator's ``update``): samples, the measured roll
    frequency, the delay queue, the held command and the monitors of every point with a controller."""
    for i in range(y.shape[1]):
        law = p[row + C_LAW, i]
        if law == 0.0:
            continue
        y[s0 + X_STEPS, i] += 1.0
        every = p[row + C_SAMPLE_STEPS, i]
        if y[s0 + X_STEPS, i] % every == 0.0:
            phi = y[1, i]
            if law == TUNING:
                _measure_frequency(p, row, i, y, s0, t[i], phi, t[i] / y[s0 + X_STEPS, i] * every)
            u = command(p, row, i, law, phi, y[5, i], y[3, i], y[7, i], y[s0 + X_FREQUENCY, i])
            delay = int(p[row + C_DELAY, i])
            if delay == 0:
                y[s0 + X_APPLIED, i] = u
            else:
                y[s0 + X_APPLIED, i] = y[s0 + X_QUEUE + delay - 1, i]
                for k in range(delay - 1, 0, -1):
                    y[s0 + X_QUEUE + k, i] = y[s0 + X_QUEUE + k - 1, i]
                y[s0 + X_QUEUE, i] = u
        if p[row + C_LAG, i] == 0.0:
            y[s0 + X_ACTUATOR, i] = y[s0 + X_APPLIED, i]
        u, flow, asked = pump_state(p, row, s0, i, y, math.tan(y[3, i]))
        y[s0 + X_PRESSURE, i], y[s0 + X_FLOW, i], y[s0 + X_POWER, i] = u, flow, u * flow
        y[s0 + X_PEAK_PRESSURE, i] = max(y[s0 + X_PEAK_PRESSURE, i], abs(u))
        y[s0 + X_PEAK_FLOW, i] = max(y[s0 + X_PEAK_FLOW, i], abs(flow))
        y[s0 + X_PEAK_POWER, i] = max(y[s0 + X_PEAK_POWER, i], abs(u * flow))
        if abs(asked - u) > 1e-9 * p[row + C_MAX_PRESSURE, i]:
            y[s0 + X_SATURATED, i] += 1.0


@njit(cache=True, inline="always", error_model="numpy")
def _measure_frequency(p, row, i, y, s0, t, phi, interval):
    """The tuning law's roll frequency: at a zero crossing of roll (interpolated between samples) after a
    swing beyond the dead band, the half period since the last crossing gives pi / half, weighted in by
    ``smoothing``."""
    g = row + C_GAINS
    previous = y[s0 + X_PHI_PREVIOUS, i]
    if previous * phi < 0.0 or (phi == 0.0 and previous != 0.0):
        crossing = t - interval * abs(phi) / (abs(phi) + abs(previous))
        if y[s0 + X_SWING, i] >= p[g + 3, i]:
            last = y[s0 + X_CROSSING_TIME, i]
            if last >= 0.0 and crossing > last:
                estimate = math.pi / (crossing - last)
                y[s0 + X_FREQUENCY, i] += p[g + 2, i] * (estimate - y[s0 + X_FREQUENCY, i])
            y[s0 + X_CROSSING_TIME, i] = crossing
        else:  # a swing within the dead band: the next half period is timed from the next crossing
            y[s0 + X_CROSSING_TIME, i] = -1.0
        y[s0 + X_SWING, i] = abs(phi)  # the sample after the crossing starts the next swing
    else:
        y[s0 + X_SWING, i] = max(y[s0 + X_SWING, i], abs(phi))
    y[s0 + X_PHI_PREVIOUS, i] = phi


def sampling_steps(interval: float, dt, steps_per_period: int | None = None) -> np.ndarray:
    """Integration steps per controller sample, k >= 1, for steps ``dt`` [s] (an array: one per point): the
    whole number nearest interval / dt, or with ``steps_per_period`` the divisor of it nearest (in ratio), so
    that the sampling repeats with the encounter period (maps, Floquet). The sample interval run is k dt."""
    dt = np.atleast_1d(np.asarray(dt, float))
    wanted = np.maximum(interval / dt, 1.0)
    if steps_per_period is None:
        return np.maximum(np.rint(wanted), 1.0)
    divisors = np.array([d for d in range(1, steps_per_period + 1) if steps_per_period % d == 0], float)
    return divisors[np.argmin(np.abs(np.log(divisors[None, :] / wanted[:, None])), axis=1)]


# a lag shorter than this share of the step is run as none: RK4 integrates the lag's row stably only for
# dt < 2.78 T_p, and a pump that fast follows its command within the step anyway
FAST_LAG = 0.5


def set_sampling(p: np.ndarray, row: int, dt, steps_per_period: int | None = None) -> np.ndarray:
    """Fill the controller rows C_SAMPLE_STEPS of the parameters ``p`` for the steps ``dt`` (``sampling_steps``),
    and run a lag shorter than FAST_LAG dt as none (C_LAG 0); returns the sample intervals run [s] (NaN where no
    controller)."""
    intervals = np.full(p.shape[1], np.nan)
    dt = np.broadcast_to(np.asarray(dt, float), (p.shape[1],))
    fast = (p[row + C_LAW] != 0.0) & (p[row + C_LAG] > 0.0) & (p[row + C_LAG] < FAST_LAG * dt)
    p[row + C_LAG, fast] = 0.0
    for law in np.unique(p[row + C_LAW]):
        if law == 0.0:
            continue
        at = np.flatnonzero(p[row + C_LAW] == law)
        for interval in np.unique(p[row + C_SAMPLE_INTERVAL, at]):
            points = at[p[row + C_SAMPLE_INTERVAL, at] == interval]
            steps = sampling_steps(interval, dt[points], steps_per_period)
            p[row + C_SAMPLE_STEPS, points] = steps
            intervals[points] = steps * dt[points]
    return intervals


def initial_controller_states(p: np.ndarray, row: int, s0: int, y0: np.ndarray) -> None:
    """Fill the controller rows of the initial states ``y0`` (in place): the pump idle until the first sample
    (at step C_SAMPLE_STEPS), the tuning law's frequency at the tank's own (no added stiffness at the start)."""
    for i in range(y0.shape[1]):
        if p[row + C_LAW, i] == 0.0:
            continue
        y0[s0:s0 + N_CONTROLLER_STATES, i] = 0.0
        y0[s0 + X_PHI_PREVIOUS, i] = y0[1, i]
        y0[s0 + X_CROSSING_TIME, i] = -1.0
        y0[s0 + X_FREQUENCY, i] = p[row + C_GAINS + 5, i] if p[row + C_LAW, i] == TUNING else 0.0
