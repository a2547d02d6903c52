"""The plain-Python reference of an active U-tank's pump and controller (docs/theory.md section 15), for
the scipy path of the coupled model: written from the theory, apart from the compiled pieces of
``shiproll.models.active_tank``, whose state rows (``X_*``) it shares and whose results the tests compare
with it.

The pump in the duct is a pressure rise dp from the starboard to the port side: by virtual work (the duct's
fluid moves (w_r / h_d) dZ as the port level rises dZ) the force A_r dp along the U on Z, A_r = w_r x_t, and
on the tank angle tau (Z = b tan tau) Q_tau = b sec^2(tau) A_r dp (eq. 15.1a); its flow Q = A_r Z' and power
P = dp Q (eq. 15.1b). What it delivers is what it is asked for cut by its limits (eq. 15.2); what it is
asked for is the command applied, through a first-order lag when it has one. The controller (eq. 15.3,
15.5-15.7) reads the roll angle and rate and the tank level and rate at its samples, every
``C_SAMPLE_STEPS`` integration steps (the study's choice), and its command is applied ``delay_samples``
samples later and held (section 15.3). The laws take the tank's linear coefficients from Lloyd's model
(``shiproll.models.tank.tank_coefficients``, Ribeiro e Silva et al. 2011 eqs. 2-4) and the gains from the
controller's description, not from the compiled parameter block.
"""

import math

import numpy as np

from shiproll.descriptions.controller import Controller
from shiproll.descriptions.tank import UTank
from shiproll.models import active_tank as rows
from shiproll.models.coupled import N_STATE, P_CONTROLLER, P_OMEGA
from shiproll.models.tank import tank_coefficients

# the tuning law keeps the fluid's stiffness at least this share of its own (docs/theory.md eq. 15.7)
STIFFNESS_FLOOR = 0.25


def delivered_pressure(asked: float, flow: float, max_pressure: float, max_flow: float, max_power: float) -> float:
    """The pressure [Pa] the pump delivers when asked for ``asked`` [Pa] at the flow ``flow`` [m^3/s]
    (docs/theory.md eq. 15.2): the asked pressure's sign, its size cut by every bound that holds, |dp| <=
    max_pressure; driving along the flow (dp Q > 0) |dp| <= max_pressure (1 - |Q| / max_flow), nothing from
    max_flow on; |dp Q| <= max_power, driving or braking."""
    bound = max_pressure
    if asked * flow > 0.0:
        bound = min(bound, max_pressure * max(0.0, 1.0 - abs(flow) / max_flow))
    if flow != 0.0:
        bound = min(bound, max_power / abs(flow))
    return math.copysign(min(abs(asked), bound), asked)


class ActiveTankReference:
    """The pump and controller of one tank in plain Python, state rows ``N_STATE + X_*`` of a point's state.

    Parameters
    ----------
    tank : UTank
        The tank (its reservoir area A_r = w_r x_t, half distance b and Lloyd's coefficients).
    controller : Controller
        The pump's limits, lag, sampling, delay and the law with its gains (an active one).
    """

    def __init__(self, tank: UTank, controller: Controller):
        self.controller = controller
        self.area = tank.reservoir_width * tank.length  # A_r [m^2]
        self.lever = tank.centre_distance / 2.0  # b [m]
        c = tank_coefficients(tank, "lloyd")
        self.a_tt, self.b_tt, self.c_tt, self.c_t4 = c.a_tt, c.b_tt, c.c_tt, c.c_t4
        self.tank_frequency = c.natural_frequency

    # ----- the pump (eqs. 15.1, 15.2) -----------------------------------------------------------------

    def flow(self, y) -> float:
        """Q = A_r Z' [m^3/s], Z' = b sec^2(tau) tau'."""
        return self.area * self.lever * y[7] / math.cos(y[3]) ** 2

    def asked(self, y) -> float:
        """The pressure asked of the pump now [Pa]: behind its lag, or the applied command at once."""
        return y[N_STATE + rows.X_ACTUATOR] if self.controller.lag > 0.0 else y[N_STATE + rows.X_APPLIED]

    def pump(self, y) -> tuple[float, float, float]:
        """(delivered pressure [Pa], flow [m^3/s], asked pressure [Pa]) at the state ``y``."""
        c, asked, flow = self.controller, self.asked(y), self.flow(y)
        return delivered_pressure(asked, flow, c.max_pressure, c.max_flow, c.max_power), flow, asked

    def tank_force(self, y) -> float:
        """The pump's generalised force on tau [N m]: (dZ/dtau) A_r dp = b sec^2(tau) A_r dp (eq. 15.1a)."""
        return self.lever / math.cos(y[3]) ** 2 * self.area * self.pump(y)[0]

    def rates(self, y) -> np.ndarray:
        """The controller rows' rates: the lag dp_a' = (u - dp_a) / T_p, the energy drawn max(P, 0) and the
        work P = dp Q; the sampled rows and the monitors are constant between updates."""
        out = np.zeros(rows.N_CONTROLLER_STATES)
        pressure, flow, _ = self.pump(y)
        if self.controller.lag > 0.0:
            out[rows.X_ACTUATOR] = (y[N_STATE + rows.X_APPLIED] - y[N_STATE + rows.X_ACTUATOR]) / self.controller.lag
        power = pressure * flow
        out[rows.X_ENERGY], out[rows.X_WORK] = max(power, 0.0), power
        return out

    # ----- the laws (eqs. 15.3, 15.5-15.7) --------------------------------------------------------------

    def desired_level(self, phi: float, rate: float) -> float:
        """The Lyapunov law's tau_d = (k phi' + delta |phi| tanh(phi' / eps)) / c_t4 (eq. 15.5)."""
        g = self.controller.law_gains
        rolling = g["parametric_bound"] * abs(phi) * math.tanh(rate / g["boundary_layer"])
        return (g["damping_gain"] * rate + rolling) / self.c_t4

    def command(self, phi: float, rate: float, tau: float, tau_rate: float, frequency: float) -> float:
        """The law's pressure command [Pa] from what the ship measures (and the measured roll frequency)."""
        law, g = self.controller.law, self.controller.law_gains
        if law == "roll-rate":  # eq. 15.3
            return g["level_gain"] * (g["gain"] * rate - tau) - g["level_rate_gain"] * tau_rate
        force_per_pascal = self.lever * self.area  # b A_r: the generalised force on tau per pascal at small tau
        if law == "lyapunov":  # eq. 15.6
            w_c, zeta = g["tracking_frequency"], g["tracking_damping"]
            force = (self.c_tt * tau + self.c_t4 * phi + self.b_tt * tau_rate
                     - self.a_tt * (w_c**2 * (tau - self.desired_level(phi, rate)) + 2.0 * zeta * w_c * tau_rate))
            return force / force_per_pascal
        if law == "tuning":  # eq. 15.7
            wanted = self.a_tt * (g["tuning_ratio"] * frequency) ** 2 - self.c_tt
            added = max(wanted, (STIFFNESS_FLOOR - 1.0) * self.c_tt)
            return -added * tau / force_per_pascal
        raise ValueError(f"no law {law!r}")  # an active Controller has one of the three

    def initial_frequency(self) -> float:
        """The tuning law's first roll frequency: the tank's own over r, so that it adds no stiffness."""
        return self.tank_frequency / self.controller.law_gains["tuning_ratio"]

    def _measure(self, x, phi: float, t: float, t_previous: float) -> None:
        """The tuning law's roll frequency at a sample (in the controller rows ``x``, in place): at a zero
        crossing of roll, interpolated between the samples, that ends a swing beyond the dead band, pi over
        the time since the last such crossing, weighted in by ``smoothing``; a crossing after a smaller swing
        is no end of a measured half period."""
        g = self.controller.law_gains
        previous = x[rows.X_PHI_PREVIOUS]
        if previous * phi < 0.0 or (phi == 0.0 and previous != 0.0):
            crossing = t_previous + (t - t_previous) * abs(previous) / (abs(previous) + abs(phi))
            if x[rows.X_SWING] >= math.radians(g["dead_band_deg"]):
                if x[rows.X_CROSSING_TIME] >= 0.0:
                    estimate = math.pi / (crossing - x[rows.X_CROSSING_TIME])
                    x[rows.X_FREQUENCY] += g["smoothing"] * (estimate - x[rows.X_FREQUENCY])
                x[rows.X_CROSSING_TIME] = crossing
            else:
                x[rows.X_CROSSING_TIME] = -1.0
            x[rows.X_SWING] = abs(phi)
        else:
            x[rows.X_SWING] = max(x[rows.X_SWING], abs(phi))
        x[rows.X_PHI_PREVIOUS] = phi

    # ----- the discrete update after every step (section 15.3) ------------------------------------------

    def update(self, t: float, y, dt: float, sample_steps: int) -> np.ndarray:
        """The state after the update at step time t = k dt [s]: a sample every ``sample_steps`` steps (the
        law on the measured states, the command queued and the one ``delay_samples`` samples old applied and
        held), then the monitors of what the pump delivers at the updated state."""
        y = np.array(y, dtype=float)
        x = y[N_STATE:]  # a view: the controller rows
        step = int(round(t / dt))
        x[rows.X_STEPS] = step
        if step % sample_steps == 0:
            phi, rate, tau, tau_rate = y[1], y[5], y[3], y[7]
            if self.controller.law == "tuning":
                self._measure(x, phi, t, t - sample_steps * dt)
            u = self.command(phi, rate, tau, tau_rate, x[rows.X_FREQUENCY])
            delay = self.controller.delay_samples
            queue = [u] + list(x[rows.X_QUEUE:rows.X_QUEUE + delay])  # newest first: u_n, u_n-1, ..., u_n-d
            x[rows.X_APPLIED] = queue[delay]
            x[rows.X_QUEUE:rows.X_QUEUE + delay] = queue[:delay]
        if self.controller.lag == 0.0:
            x[rows.X_ACTUATOR] = x[rows.X_APPLIED]
        pressure, flow, asked = self.pump(y)
        x[rows.X_PRESSURE], x[rows.X_FLOW], x[rows.X_POWER] = pressure, flow, pressure * flow
        x[rows.X_PEAK_PRESSURE] = max(x[rows.X_PEAK_PRESSURE], abs(pressure))
        x[rows.X_PEAK_FLOW] = max(x[rows.X_PEAK_FLOW], abs(flow))
        x[rows.X_PEAK_POWER] = max(x[rows.X_PEAK_POWER], abs(pressure * flow))
        if abs(pressure) < abs(asked):
            x[rows.X_SATURATED] += 1.0
        return y

    def update_python(self, steps_per_period: int):
        """The update as ``solvers.batch.integrate_reference`` takes it, ``update(t_k, y, p_column)``, for a
        run at ``steps_per_period`` steps per encounter period (dt = 2 pi / (w_e steps_per_period)), sampled
        every ``C_SAMPLE_STEPS`` steps of the point's column."""

        def update(t, y, column):
            dt = 2.0 * math.pi / (column[P_OMEGA] * steps_per_period)
            return self.update(t, y, dt, int(column[P_CONTROLLER + rows.C_SAMPLE_STEPS]))

        return update
