"""An active U-tank (shiproll.models.active_tank, docs/theory.md section 15): the pump's limits, the laws
against their derivations, the pump's work against the fluid's energy, the passive tank bit for bit."""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import shiproll
from shiproll.descriptions.controller import Controller, controller_from_mapping
from shiproll.descriptions.coupled import RunSettings
from shiproll.errors import ShiprollInputError
from shiproll.models import active_tank as at
from shiproll.models import coupled as k
from shiproll.models.coupled_tank import P_CONTROLLER, linear_limit, tank_parameters
from test_coupled_model import LX, LZ, TANK, _conservative_columns, _energy

LIMITS = {"max_pressure": 8.0e3, "max_flow": 0.6, "max_power": 2.0e3}


# ----- the pump's limits (eq. 15.2) ------------------------------------------------------------------

@settings(max_examples=300, deadline=None)
@given(asked=st.floats(-5e4, 5e4), flow=st.floats(-1.2, 1.2))
def test_the_pump_never_exceeds_its_pressure_its_curve_or_its_power(asked, flow):
    pmax, qmax, wmax = LIMITS["max_pressure"], LIMITS["max_flow"], LIMITS["max_power"]
    u = at.pump_pressure(asked, flow, pmax, qmax, wmax)
    assert abs(u) <= pmax
    assert abs(u * flow) <= wmax * (1 + 1e-12)
    if u * flow > 0:
        assert abs(u) <= pmax * max(0.0, 1 - abs(flow) / qmax) + 1e-9
    assert u * asked >= 0 and abs(u) <= abs(asked)  # it cuts, never reverses or amplifies
    inside = (abs(asked) <= pmax and abs(asked * flow) <= wmax
              and (asked * flow <= 0 or abs(asked) <= pmax * (1 - abs(flow) / qmax)))
    if inside:
        assert u == asked


def test_the_pump_brakes_a_flow_beyond_its_largest_but_cannot_drive_it():
    assert at.pump_pressure(5e3, 0.7, 8e3, 0.6, 1e9) == 0.0
    assert at.pump_pressure(-5e3, 0.7, 8e3, 0.6, 1e9) == -5e3


# ----- the laws against their derivations ------------------------------------------------------------

def _block(law, **gains):
    controller = Controller(law, lag=0.0, delay_samples=0, gains=gains, **LIMITS)
    coefficients = linear_limit(TANK, LX, LZ)
    return controller, coefficients, tank_parameters(TANK, LX, LZ, controller=controller)


LYAPUNOV_GAINS = {"damping_gain": 4.0e5, "parametric_bound": 2.0e5, "boundary_layer": 0.03, "tracking_frequency": 2.2,
                  "tracking_damping": 0.8}


@settings(max_examples=300, deadline=None)
@given(phi=st.floats(-0.5, 0.5), rate=st.floats(-0.6, 0.6), variation=st.floats(-1.0, 1.0))
def test_the_lyapunov_laws_desired_level_takes_energy_from_the_roll_eq_15_5a(phi, rate, variation):
    """With the tank at its desired level tau_d, dV/dt of the roll's energy is at most -(B + k) phi'^2
    plus the boundary layer's 0.28 delta eps |phi|, for every stiffness variation |dC| <= delta."""
    _, c, p = _block("lyapunov", **LYAPUNOV_GAINS)
    column = np.ascontiguousarray(p[:, None])
    desired = at.desired_level(column, P_CONTROLLER, 0, phi, rate)
    b_roll, delta, k_gain, eps = 3.0e4, LYAPUNOV_GAINS["parametric_bound"], LYAPUNOV_GAINS["damping_gain"], 0.03
    d_c = variation * delta
    v_rate = -b_roll * rate**2 - d_c * phi * rate + rate * (-c["c_t4"] * desired)
    assert v_rate <= -(b_roll + k_gain) * rate**2 + 0.279 * delta * eps * abs(phi) + 1e-9


def _roll_tank_column(controller):
    """A roll-tank point (heave and pitch held) in calm water: a linear roll, the tank with its law."""
    column = np.zeros(k.N_PARAMETERS)
    column[k.P_OMEGA], column[k.P_DIRECTION] = 1.6, -1.0
    column[k.P_M33] = column[k.P_M55] = 1.0
    column[k.P_LOCKED] = 1.0
    column[k.P_M44], column[k.P_B44] = 9.0e5, 3.0e4
    phi_term = [t for t in k.ODD_TERMS if tuple(k.TERMS[t, :5]) == (0, 1, 0, 0, 0)][0]
    column[k.restoring_row(1, phi_term)] = -6.0e5
    column[k.P_HAS_TANK] = 1.0
    column[k.P_TANK:] = tank_parameters(TANK, LX, LZ, controller=controller)
    return np.ascontiguousarray(column[:, None])


def _accelerations_with_pump(column, y8, pressure):
    """(phi'', tau'') of the controlled kernel with the pump delivering ``pressure`` [Pa] now."""
    y = np.zeros((k.N_CONTROLLED_STATE, 1))
    y[:8, 0] = y8
    y[k.N_STATE + at.X_APPLIED, 0] = y[k.N_STATE + at.X_ACTUATOR, 0] = pressure
    rate = np.empty_like(y)
    k.controlled_coupled_rhs(np.zeros(1), np.ascontiguousarray(y), rate, column)
    return rate[5, 0], rate[7, 0]


@pytest.mark.parametrize("seed", range(4))
def test_the_lyapunov_pump_makes_the_level_track_its_desired_level_eq_15_6(seed):
    """With the law's pressure in the kernel (small motions: the linear model of eq. 15.4), the tank row
    reads tau'' + 2 zeta w_c tau' + w_c^2 (tau - tau_d) = -(a_t4 / a_tt) phi''."""
    controller, c, _ = _block("lyapunov", **LYAPUNOV_GAINS)
    controller = Controller("lyapunov", lag=0.0, delay_samples=0, gains=LYAPUNOV_GAINS, max_pressure=1e9,
                            max_flow=1e9, max_power=1e15)
    column = _roll_tank_column(controller)
    rng = np.random.default_rng(seed)
    phi, tau, rate, tau_rate = rng.uniform(-1, 1, 4) * np.array([1e-4, 1e-4, 1e-4, 1e-4])
    y8 = np.array([0, phi, 0, tau, 0, rate, 0, tau_rate])
    u = at.command(column, k.P_CONTROLLER, 0, at.LYAPUNOV, phi, rate, tau, tau_rate, 0.0)
    phi_acc, tau_acc = _accelerations_with_pump(column, y8, u)
    w_c, zeta = LYAPUNOV_GAINS["tracking_frequency"], LYAPUNOV_GAINS["tracking_damping"]
    desired = at.desired_level(column, k.P_CONTROLLER, 0, phi, rate)
    residual = tau_acc + 2 * zeta * w_c * tau_rate + w_c**2 * (tau - desired) + c["a_t4"] / c["a_tt"] * phi_acc
    scale = w_c**2 * abs(desired) + abs(tau_acc) + w_c**2 * abs(tau)
    assert abs(residual) < 1e-5 * scale


def test_the_pump_force_on_tau_is_b_a_r_dp_and_turns_the_fluid_to_port():
    """1 kPa from the pump, ship and fluid at rest: tau'' = b A_r dp / a_tt(1 - a_t4^2 / (M a_tt)) upright."""
    controller, c, _ = _block("roll-rate", gain=1.0)
    column = _roll_tank_column(controller)
    phi_acc, tau_acc = _accelerations_with_pump(column, np.zeros(8), 1.0e3)
    force = TANK.centre_distance / 2 * TANK.reservoir_width * TANK.length * 1.0e3
    mass = np.array([[9.0e5, c["a_t4"]], [c["a_t4"], c["a_tt"]]])
    expected = np.linalg.solve(mass, [0.0, force])
    assert tau_acc == pytest.approx(expected[1], rel=1e-12) and tau_acc > 0
    assert phi_acc == pytest.approx(expected[0], rel=1e-12)


def test_the_tuning_law_is_the_stiffness_that_puts_the_tank_at_r_times_the_roll_frequency_eq_15_7():
    ratio = 1.15
    controller, c, _ = _block("tuning", tuning_ratio=ratio)
    column = _roll_tank_column(controller)
    for frequency in (0.7, 0.9):
        u = at.command(column, k.P_CONTROLLER, 0, at.TUNING, 0.0, 0.0, 0.01, 0.0, frequency)
        added = -u * TANK.centre_distance / 2 * TANK.reservoir_width * TANK.length / 0.01
        assert math.sqrt((c["c_tt"] + added) / c["a_tt"]) == pytest.approx(ratio * frequency, rel=1e-12)
    u = at.command(column, k.P_CONTROLLER, 0, at.TUNING, 0.0, 0.0, 0.01, 0.0, 0.05)  # floored
    added = -u * TANK.centre_distance / 2 * TANK.reservoir_width * TANK.length / 0.01
    assert added == pytest.approx(-0.75 * c["c_tt"], rel=1e-12)


def test_roll_rate_law_drives_the_level_towards_g_times_the_roll_rate_eq_15_3():
    _, _, p = _block("roll-rate", gain=0.8, level_gain=3.0e4)
    column = np.ascontiguousarray(p[:, None])
    # port side rising at 0.2 rad/s, the level 0.1 rad below port: the pump drives fluid to port
    u = at.command(column, P_CONTROLLER, 0, at.ROLL_RATE, 0.1, 0.2, -0.1, 0.0, 0.0)
    assert u == pytest.approx(3.0e4 * (0.8 * 0.2 + 0.1)) and u > 0
    assert at.command(column, P_CONTROLLER, 0, at.ROLL_RATE, 0.1, 0.2, 0.16, 0.0, 0.0) == pytest.approx(0.0, abs=1e-9)
    _, _, p = _block("roll-rate", gain=0.8, level_gain=3.0e4, level_rate_gain=2.0e4)
    column = np.ascontiguousarray(p[:, None])
    assert at.command(column, P_CONTROLLER, 0, at.ROLL_RATE, 0.1, 0.2, 0.16, 0.3, 0.0) == pytest.approx(-6.0e3)


# ----- the description --------------------------------------------------------------------------------

def test_a_controller_table_names_the_bad_key_and_value():
    with pytest.raises(ShiprollInputError, match=r"m.toml \[controller\]: law: expected one of"):
        controller_from_mapping({"law": "pid"}, "m.toml [controller]")
    with pytest.raises(ShiprollInputError, match="max_pressure"):
        controller_from_mapping({"law": "roll-rate", "max_pressure": -1.0}, "m.toml [controller]")
    with pytest.raises(ShiprollInputError, match="delay_samples"):
        controller_from_mapping({"law": "roll-rate", "delay_samples": 9}, "m.toml [controller]")
    with pytest.raises(ShiprollInputError, match="wobble"):
        controller_from_mapping({"law": "roll-rate", "wobble": 1.0}, "m.toml [controller]")


def test_a_file_may_hold_every_laws_gains_and_the_law_in_use_takes_its_own():
    c = controller_from_mapping({"law": "roll-rate", "gain": 5.0e3, "damping_gain": 1.0e5}, "m.toml [controller]")
    assert c.law_gains == {"gain": 5.0e3, "level_gain": 5.0e4, "level_rate_gain": 3.0e4}
    assert c.with_law("lyapunov").law_gains["damping_gain"] == 1.0e5


# ----- the closed loop in the compiled kernel ---------------------------------------------------------

def _controlled_columns(controller, steps_per_period):
    """The conservative coupled point of tests/test_coupled_model.py (no damping, no wave, a lively tank)
    with the pump and its controller, sampled on the run's steps."""
    from shiproll.descriptions.tank import UTank

    p = _conservative_columns(tank=True, damping=0.0)
    lively = UTank(**{**TANK.__dict__, "damping_ratio": 0.0})
    p[k.P_TANK:, 0] = tank_parameters(lively, LX, LZ, controller=controller)
    dt = 2 * math.pi / (p[k.P_OMEGA] * steps_per_period)
    at.set_sampling(p, k.P_CONTROLLER, dt, steps_per_period)
    return np.ascontiguousarray(p)


def _run(controller, steps=400, periods=20, y0=None, store_every=1):
    from shiproll.solvers.batch import integrate_batch

    p = _controlled_columns(controller, steps)
    y = np.zeros((k.N_CONTROLLED_STATE, 1))
    y[:8, 0] = [0.15, 0.35, 0.03, 0.1, 0.0, 0.0, 0.0, 0.0] if y0 is None else y0
    at.initial_controller_states(p, k.P_CONTROLLER, k.N_STATE, y)
    run = integrate_batch(k.controlled_coupled_rhs, y, p, p[k.P_OMEGA], angle_index=1, capsize_angle=np.inf,
                          steps_per_period=steps, periods=periods, record_periods=1, store_every=store_every,
                          update=k.controlled_update)
    return run, p


@pytest.mark.parametrize("law", ["roll-rate", "lyapunov", "tuning"])
def test_the_pumps_work_is_the_change_of_the_ship_and_fluids_energy_eq_15_1(law):
    """No damping, no wave: the energy of ship and fluid (quadrature over the fluid, tests/test_coupled_model.py)
    changes by exactly the pump's work int dp Q dt, integrated by the kernel as a state row."""
    gains = {"roll-rate": {"gain": 0.6, "level_gain": 6.0e4}, "lyapunov": LYAPUNOV_GAINS,
             "tuning": {"tuning_ratio": 1.3, "dead_band_deg": 0.1}}[law]
    controller = Controller(law, max_pressure=6.0e3, max_flow=0.8, max_power=3.0e3, lag=0.15, sample_interval=0.05,
                            delay_samples=1, gains=gains)
    run, p = _run(controller, periods=10, store_every=40)
    energies = np.array([_energy(run.samples[n, :8, 0], p, True) for n in range(run.samples.shape[0])])
    work = run.samples[:, k.N_STATE + at.X_WORK, 0]
    assert np.max(np.abs(work)) > 0.05 * energies[0]  # the pump did work
    np.testing.assert_allclose(energies - energies[0], work, atol=2e-5 * energies[0])
    drawn = run.samples[:, k.N_STATE + at.X_ENERGY, 0]
    assert np.all(np.diff(drawn) >= 0) and np.all(drawn >= work - 1e-9 * energies[0])


def test_the_pumps_limits_hold_at_every_step():
    controller = Controller("lyapunov", max_pressure=3.0e3, max_flow=0.25, max_power=400.0, lag=0.0,
                            sample_interval=0.05, delay_samples=0, gains=LYAPUNOV_GAINS)
    run, _ = _run(controller, periods=6)
    s = run.samples[:, k.N_STATE:, 0]
    dp, flow, power = s[:, at.X_PRESSURE], s[:, at.X_FLOW], s[:, at.X_POWER]
    assert np.max(np.abs(dp)) == pytest.approx(3.0e3)  # the law asks more than the pump has
    assert np.all(np.abs(dp) <= 3.0e3) and np.all(np.abs(power) <= 400.0 * (1 + 1e-12))
    driving = dp * flow > 0
    assert np.all(np.abs(dp[driving]) <= 3.0e3 * np.maximum(0, 1 - np.abs(flow[driving]) / 0.25) + 1e-9)
    np.testing.assert_allclose(power, dp * flow, rtol=1e-14)
    assert s[-1, at.X_SATURATED] > 0


def test_the_command_applied_is_the_law_on_the_state_delay_samples_before():
    delay, interval, steps = 2, 0.05, 400
    controller = Controller("roll-rate", max_pressure=1e9, max_flow=1e9, max_power=1e15, lag=0.0,
                            sample_interval=interval, delay_samples=delay,
                            gains={"gain": 0.6, "level_gain": 6.0e4, "level_rate_gain": 2.0e4})
    run, p = _run(controller, steps=steps, periods=2)
    every = int(p[k.P_CONTROLLER + at.C_SAMPLE_STEPS, 0])
    assert every > 1
    s = run.samples[:, :, 0]
    law = 6.0e4 * (0.6 * s[:, 5] - s[:, 3]) - 2.0e4 * s[:, 7]  # the law on each step's state
    applied = s[:, k.N_STATE + at.X_APPLIED]
    for n in range((delay + 1) * every, s.shape[0], 7):
        sampled = (n // every) * every  # the last sample at or before step n
        np.testing.assert_allclose(applied[n], law[sampled - delay * every], rtol=1e-12)


def test_the_controller_sees_no_wave_and_no_heave_or_pitch():
    """Two points alike in what a ship measures (roll and its rate, the tank level and its rate) and in the
    controller's rows, different in everything else (the wave, heave, pitch and their rates, the ship's
    masses): the update leaves them the same controller rows."""
    controller = Controller("lyapunov", lag=0.1, delay_samples=1, gains=LYAPUNOV_GAINS)
    p = np.repeat(_controlled_columns(controller, 48), 2, axis=1)
    p[k.P_AMPLITUDE] = [0.0, 0.9]
    p[k.P_PHASE] = [0.0, 1.3]
    p[k.P_OMEGA] = [1.8, 1.1]
    p[k.P_M33:k.P_B44C + 1, 1] *= 1.7
    y = np.zeros((k.N_CONTROLLED_STATE, 2))
    y[:8, 0] = [0.1, 0.2, 0.03, -0.05, 0.4, 0.1, 0.02, 0.3]
    y[:8, 1] = [-0.3, 0.2, -0.08, -0.05, -0.2, 0.1, 0.09, 0.3]
    at.initial_controller_states(p, k.P_CONTROLLER, k.N_STATE, y)
    y[k.N_STATE + at.X_QUEUE] = 1234.0
    for step in range(1, 30):
        k.controlled_update(np.full(2, 0.01 * step), y, np.empty_like(y), p)
    controller_rows = slice(k.N_STATE, k.N_CONTROLLED_STATE)
    np.testing.assert_array_equal(y[controller_rows, 0], y[controller_rows, 1])
    assert y[k.N_STATE + at.X_APPLIED, 0] != 0.0


@pytest.fixture(scope="module")
def default_model():
    from shiproll.descriptions.coupled import load_model_file
    from shiproll.studies.coupled import resolve_model

    return resolve_model(load_model_file(Path(shiproll.__file__).parent / "data" / "trawler_model.toml"))


def _with_controller(model, controller):
    return dataclasses.replace(model, tank=dataclasses.replace(model.tank, controller=controller))


def test_zero_gains_give_the_passive_tank_bit_for_bit(default_model):
    """The default ship in its parametric band (Fn 0.3): a map and a run with every gain of a law zero equal
    the passive tank's bit for bit, and the pump draws nothing."""
    from shiproll.studies.coupled import simulate, stability_map

    zero = _with_controller(default_model, Controller("roll-rate", gains={"gain": 0.0, "level_gain": 0.0,
                                                                          "level_rate_gain": 0.0}))
    run = RunSettings(periods=40, record_periods=10, initial_heel=math.radians(5.0))
    ratios, amplitudes = [2.2, 2.4], [0.6, 1.2]
    passive = stability_map(default_model, ratios, amplitudes, 0.3, math.pi, run=run)
    active = stability_map(zero, ratios, amplitudes, 0.3, math.pi, run=run)
    assert (passive["state"] == 1).any()  # the tank does not stop all of it here: the runs are not trivial
    for name in passive.data_vars:
        np.testing.assert_array_equal(active[name].values, passive[name].values)
    assert np.nanmax(active["pump_energy_per_hour"].values) == 0.0
    one, other = simulate(default_model, 2.3, 1.2, 0.3, math.pi, duration=150.0), simulate(zero, 2.3, 1.2, 0.3, math.pi,
                                                                                          duration=150.0)
    for name in ("roll", "tank", "heave", "pitch"):
        np.testing.assert_array_equal(one[name].values, other[name].values)
    assert other.attrs["pump_energy"] == 0.0


def _rates(controller, y8, applied, actuator):
    """The controlled kernel's rates at one state with the applied command and the lagged pressure given."""
    column = _roll_tank_column(controller)
    y = np.zeros((k.N_CONTROLLED_STATE, 1))
    y[:8, 0] = y8
    y[k.N_STATE + at.X_APPLIED, 0], y[k.N_STATE + at.X_ACTUATOR, 0] = applied, actuator
    rate = np.empty_like(y)
    k.controlled_coupled_rhs(np.zeros(1), np.ascontiguousarray(y), rate, column)
    return rate[k.N_STATE:, 0]


def test_the_pumps_pressure_lags_its_command_by_its_time_constant():
    """d(dp)/dt = (u - dp) / T_p (section 15.2), and without a lag no rate at all (dp is the command)."""
    lagged = Controller("roll-rate", lag=0.15, max_pressure=1e9, max_flow=1e9, max_power=1e15)
    rates = _rates(lagged, np.zeros(8), 1000.0, 200.0)
    assert rates[at.X_ACTUATOR] == pytest.approx(800.0 / 0.15, rel=1e-14)
    assert _rates(Controller("roll-rate", lag=0.0), np.zeros(8), 1000.0, 200.0)[at.X_ACTUATOR] == 0.0


def test_the_energy_drawn_counts_driving_not_braking_and_the_work_both():
    pump = Controller("roll-rate", lag=0.0, max_pressure=1e9, max_flow=1e9, max_power=1e15)
    flow_to_port = np.array([0, 0, 0, 0.02, 0, 0, 0, 0.05])  # tau' > 0: the fluid flows to port
    b, area = TANK.centre_distance / 2, TANK.reservoir_width * TANK.length
    flow = area * b * (1 + math.tan(0.02) ** 2) * 0.05
    driving = _rates(pump, flow_to_port, 3000.0, 0.0)
    assert driving[at.X_WORK] == pytest.approx(3000.0 * flow, rel=1e-14)
    assert driving[at.X_ENERGY] == driving[at.X_WORK] > 0
    braking = _rates(pump, flow_to_port, -3000.0, 0.0)
    assert braking[at.X_WORK] == pytest.approx(-3000.0 * flow, rel=1e-14)
    assert braking[at.X_ENERGY] == 0.0


def test_the_tuning_law_starts_passive_at_the_tanks_own_frequency_over_r():
    """Before it has measured a roll, the tuning law's frequency is w_t / r: it adds no stiffness (a tank at
    its own frequency), whatever r."""
    ratio = 1.3
    controller, c, _ = _block("tuning", tuning_ratio=ratio)
    column = _roll_tank_column(controller)
    y = np.zeros((k.N_CONTROLLED_STATE, 1))
    at.initial_controller_states(column, k.P_CONTROLLER, k.N_STATE, y)
    frequency = y[k.N_STATE + at.X_FREQUENCY, 0]
    assert frequency == pytest.approx(math.sqrt(c["c_tt"] / c["a_tt"]) / ratio, rel=1e-14)
    assert at.command(column, k.P_CONTROLLER, 0, at.TUNING, 0.0, 0.0, 0.05, 0.0, frequency) == pytest.approx(0.0, abs=1e-9)


def test_a_lag_far_below_the_step_is_run_as_none_and_says_so(default_model):
    """RK4 cannot integrate a 5 ms lag at a map's 0.07-0.1 s step (it diverges): it runs as the pump following its
    command at once, with a warning, and gives the lag-free run's numbers."""
    from shiproll.studies.coupled import simulate

    fast = _with_controller(default_model, Controller("roll-rate", lag=0.005))
    none = _with_controller(default_model, Controller("roll-rate", lag=0.0))
    with pytest.warns(UserWarning, match="lag: 0.005 s is below half the run's step"):
        run = simulate(fast, 2.3, 1.0, 0.3, math.pi, duration=60.0)
    assert run.attrs["state"] != "failed"
    np.testing.assert_array_equal(run["roll"].values, simulate(none, 2.3, 1.0, 0.3, math.pi, duration=60.0)["roll"].values)


def test_a_sample_interval_beyond_the_encounter_period_is_refused(default_model):
    from shiproll.studies.coupled import simulate

    slow = _with_controller(default_model, Controller("roll-rate", sample_interval=30.0, source="m.toml [controller]"))
    with pytest.raises(ShiprollInputError, match=r"m.toml \[controller\]: sample_interval: expected at most"):
        simulate(slow, 2.3, 1.0, 0.3, math.pi, duration=60.0)
