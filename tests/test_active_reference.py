"""An active U-tank by two methods (docs/theory.md section 15): the compiled kernel (RK4, the controller as the
integrator's update, ``shiproll.models.active_tank``) against the plain-Python reference written apart from it
from the theory (``shiproll.models._active_reference``: scipy solve_ivp from step to step, the controller in
Python), on the default ship where the pump works."""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import shiproll
from shiproll.descriptions.controller import Controller
from shiproll.descriptions.coupled import RunSettings, load_model_file
from shiproll.models import active_tank as at
from shiproll.models import coupled as k
from shiproll.models._active_reference import ActiveTankReference, delivered_pressure
from shiproll.models.coupled_tank import P_CONTROLLER, tank_parameters
from shiproll.models.tank import tank_coefficients
from shiproll.studies import coupled as study

# The default ship's condition of the demo (Fn 0.3, head seas, w_e / w4 = 2.3, A_w = 1.0 m), the roll
# started at 8 deg so that the pump works hard from the start. On the Neves-Rodriguez polynomial, as the
# passive cross-method test of tests/test_coupled_study.py: the scipy path with the exact restoring clips
# every section at every call, minutes a run, and the integrators, not the restorings, are compared here.
FROUDE, RATIO, AMPLITUDE, DURATION = 0.3, 2.3, 1.0, 60.0
RUN = RunSettings(record_periods=4, initial_heel=math.radians(8.0))

# One case per law, each saturating or not as said; lag 0.1 s (the default): the compiled path integrates the
# lag by RK4 at dt = 0.066 s, whose error on a held command's jump is (dt / T_p)^5 / 120 = 1e-3 of it
CASES = {
    # the level loop of docs/theory.md 15.4 against a 1.5 kPa pump: the transient drives it to its limit
    "roll-rate": Controller("roll-rate", max_pressure=1500.0, lag=0.1, delay_samples=1,
                            gains={"gain": 0.5, "level_gain": 1.0e5, "level_rate_gain": 3.0e4}),
    # a 6 kPa pump: saturated at most steps (the law asks far more), a parametric roll of about 5 deg left
    "lyapunov": Controller("lyapunov", max_pressure=6000.0, lag=0.1, delay_samples=1,
                           gains={"tracking_frequency": 1.5, "parametric_bound": 5.0e4}),
    "tuning": Controller("tuning", lag=0.1, delay_samples=1, gains={"tuning_ratio": 1.0, "dead_band_deg": 0.2}),
}
SATURATED = {"roll-rate", "lyapunov"}
# Tolerances, of each series' largest value: the roll and the tank as the passive cross-method test's 1 %; the
# pump's series 3 %, because the pressure is the lag's state through the limits' corners (RK4 is of lower order
# across a corner inside a step) and the command jumps at the samples, where the gains amplify the state's
# difference (the Lyapunov law's pressure per tank angle is a_tt w_c^2 / (b A_r), 1.4e5 Pa/rad here)
MECHANICAL_TOLERANCE, PUMP_TOLERANCE = 0.01, 0.03


@pytest.fixture(scope="module")
def polynomial_model():
    model = study.resolve_model(load_model_file(Path(shiproll.__file__).parent / "data" / "trawler_model.toml"))
    return dataclasses.replace(model, restoring_mode="neves-rodriguez")


def _with(model, controller):
    return dataclasses.replace(model, tank=dataclasses.replace(model.tank, controller=controller))


def _close(fast, slow, tolerance, name):
    scale = np.max(np.abs(fast))
    assert scale > 0, name
    assert np.max(np.abs(fast - slow)) <= tolerance * scale, (name, np.max(np.abs(fast - slow)) / scale)


@pytest.mark.parametrize("law", list(CASES))
def test_the_compiled_run_is_the_plain_python_reference_for_each_law(polynomial_model, law):
    """simulate by the compiled RK4 with its update against simulate(integrator="scipy") with the reference's
    right-hand side and update: the roll, the tank and the pump's series at the same step times (the samples
    fall on the same steps in both), the run's state and its pump records."""
    controller = CASES[law]
    model = _with(polynomial_model, controller)
    fast = study.simulate(model, RATIO, AMPLITUDE, FROUDE, math.pi, run=RUN, duration=DURATION)
    slow = study.simulate(model, RATIO, AMPLITUDE, FROUDE, math.pi, run=RUN, duration=DURATION, integrator="scipy")
    np.testing.assert_array_equal(fast["time"].values, slow["time"].values)
    for name in ("roll", "tank"):
        _close(fast[name].values, slow[name].values, MECHANICAL_TOLERANCE, name)
    for name in ("pump_pressure", "pump_flow", "pump_power", "pump_energy"):
        _close(fast[name].values, slow[name].values, PUMP_TOLERANCE, name)
    assert fast.attrs["state"] == slow.attrs["state"]
    assert fast.attrs["pump_energy"] == pytest.approx(slow.attrs["pump_energy"], rel=0.01)
    assert fast.attrs["pump_saturated_fraction"] == pytest.approx(slow.attrs["pump_saturated_fraction"], abs=0.02)
    pressure = fast["pump_pressure"].values
    # the pump did work against a real motion: a tenth of its limit at least, and its energy grew
    assert np.max(np.abs(pressure)) > 0.1 * controller.max_pressure and fast.attrs["pump_energy"] > 0
    assert np.all(np.abs(slow["pump_pressure"].values) <= controller.max_pressure)
    if law in SATURATED:  # the limit reached (and never passed) in both
        assert np.max(np.abs(pressure)) == pytest.approx(controller.max_pressure, rel=1e-12)
        assert np.max(np.abs(slow["pump_pressure"].values)) == pytest.approx(controller.max_pressure, rel=1e-12)


def test_a_map_by_the_scipy_path_runs_the_controller_too(polynomial_model):
    """stability_map(integrator="scipy") passes the reference's update: with a controller its pump records are
    the compiled map's (a passive scipy map would have no pump, and one without the update a pump held at 0)."""
    model = _with(polynomial_model, CASES["roll-rate"])
    run = RunSettings(periods=12, record_periods=4, initial_heel=math.radians(8.0))
    fast = study.stability_map(model, [2.3], [AMPLITUDE], FROUDE, math.pi, run=run, early_termination=False)
    slow = study.stability_map(model, [2.3], [AMPLITUDE], FROUDE, math.pi, run=run, integrator="scipy")
    np.testing.assert_array_equal(fast["state"].values, slow["state"].values)
    for name in ("pump_pressure_max", "pump_flow_max", "pump_power_max", "pump_energy_per_hour"):
        assert fast[name].values[0, 0] > 0, name
        np.testing.assert_allclose(slow[name].values, fast[name].values, rtol=PUMP_TOLERANCE, err_msg=name)
    np.testing.assert_allclose(slow["roll_amplitude"].values, fast["roll_amplitude"].values, rtol=MECHANICAL_TOLERANCE)


# ----- the pieces, one by one against the kernel's -------------------------------------------------------

@settings(max_examples=400, deadline=None)
@given(asked=st.floats(-3e4, 3e4), flow=st.floats(-1.5, 1.5), limits=st.tuples(st.floats(1e2, 2e4), st.floats(0.05, 1.2),
                                                                                st.floats(10.0, 2e4)))
def test_the_pumps_limits_are_the_kernels_eq_15_2(asked, flow, limits):
    """The reference's limits (written as bounds on |dp|) and the kernel's (cut one after the other) agree."""
    assert delivered_pressure(asked, flow, *limits) == pytest.approx(at.pump_pressure(asked, flow, *limits),
                                                                    rel=1e-12, abs=1e-9)


@pytest.fixture(scope="module")
def default_tank(polynomial_model):
    return polynomial_model.tank


GAINS = {"roll-rate": {"gain": 0.7, "level_gain": 4.0e4, "level_rate_gain": 1.5e4},
         "lyapunov": {"damping_gain": 6.0e5, "parametric_bound": 1.5e5, "boundary_layer": 0.04,
                      "tracking_frequency": 1.8, "tracking_damping": 0.7},
         "tuning": {"tuning_ratio": 1.2, "smoothing": 0.4, "dead_band_deg": 0.3}}


@pytest.mark.parametrize("law", list(GAINS))
def test_the_laws_commands_are_the_kernels_on_random_states(default_tank, law):
    """The reference's laws, from the controller's gains and Lloyd's coefficients of the tank (eqs. 15.3,
    15.5-15.7), against the kernel's from its parameter block, on random measured states."""
    controller = Controller(law, gains=GAINS[law])
    tank = default_tank.tank
    reference = ActiveTankReference(tank, controller)
    column = np.ascontiguousarray(tank_parameters(tank, default_tank.lx, default_tank.lz, controller=controller)[:, None])
    rng = np.random.default_rng(19)
    for phi, rate, tau, tau_rate, frequency in rng.uniform([-0.4, -0.3, -0.3, -0.4, 0.2], [0.4, 0.3, 0.3, 0.4, 1.6],
                                                           (200, 5)):
        code = at.LAW_CODES[law]
        kernel_u = at.command(column, P_CONTROLLER, 0, code, phi, rate, tau, tau_rate, frequency)
        assert reference.command(phi, rate, tau, tau_rate, frequency) == pytest.approx(kernel_u, rel=1e-10, abs=1e-6)


def test_the_tuning_law_starts_with_the_tank_as_it_is(default_tank):
    """omega_m starts at omega_t / r (eq. 15.7's start): no stiffness added, so no pressure, at any level."""
    controller = Controller("tuning", gains={"tuning_ratio": 1.3})
    reference = ActiveTankReference(default_tank.tank, controller)
    coefficients = tank_coefficients(default_tank.tank, "lloyd")
    assert reference.initial_frequency() == pytest.approx(coefficients.natural_frequency / 1.3, rel=1e-14)
    assert reference.command(0.1, 0.05, 0.2, 0.1, reference.initial_frequency()) == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize("law", list(GAINS))
def test_the_update_is_the_kernels_step_after_step(default_tank, law):
    """The reference's update (sampling every C_SAMPLE_STEPS steps, the delay queue, the lag's actuator, the
    monitors) and the kernel's, applied to the same sequence of random mechanical states (a roll and a tank
    level moving smoothly, with noise): the same controller rows after every step."""
    controller = Controller(law, lag=0.0 if law == "roll-rate" else 0.1, delay_samples=3, sample_interval=0.2,
                            max_pressure=5.0e3, max_flow=0.4, max_power=900.0, gains=GAINS[law])
    model_column = np.zeros(k.N_PARAMETERS)
    model_column[k.P_OMEGA] = 1.9
    model_column[k.P_TANK:] = tank_parameters(default_tank.tank, default_tank.lx, default_tank.lz, controller=controller)
    p = np.ascontiguousarray(model_column[:, None])
    steps = 48
    dt = 2 * math.pi / (1.9 * steps)
    at.set_sampling(p, k.P_CONTROLLER, dt, steps)
    assert p[k.P_CONTROLLER + at.C_SAMPLE_STEPS, 0] == 3
    update = ActiveTankReference(default_tank.tank, controller).update_python(steps)
    rng = np.random.default_rng(7)
    y_kernel = np.zeros((k.N_CONTROLLED_STATE, 1))
    at.initial_controller_states(p, k.P_CONTROLLER, k.N_STATE, y_kernel)
    y_reference = y_kernel[:, 0].copy()
    # every controller row but the tuning law's swing since the last crossing, whose bookkeeping is each path's
    # own (the sample after a crossing starts the next swing in the reference, the one after it in the kernel)
    compared = [k.N_STATE + row for row in range(at.N_CONTROLLER_STATES) if row != at.X_SWING]
    for step in range(1, 600):
        t = step * dt
        mechanical = np.array([0.0, 0.3 * math.sin(0.95 * t), 0.0, -0.2 * math.sin(0.95 * t - 0.8), 0.0,
                               0.285 * math.cos(0.95 * t), 0.0, -0.19 * math.cos(0.95 * t - 0.8)])
        mechanical += rng.normal(0.0, 1e-3, 8)  # too little to cross zero between samples
        y_kernel[:8, 0] = y_reference[:8] = mechanical
        y_kernel[k.N_STATE + at.X_ACTUATOR, 0] += 37.0 * step  # the lag's state, moved by the step (the same in both)
        y_reference[k.N_STATE + at.X_ACTUATOR] = y_kernel[k.N_STATE + at.X_ACTUATOR, 0]
        k.controlled_update(np.array([t]), y_kernel, np.empty_like(y_kernel), p)
        y_reference = update(t, y_reference, p[:, 0])
        np.testing.assert_allclose(y_reference[compared], y_kernel[compared, 0], rtol=1e-10, atol=1e-9,
                                   err_msg=f"step {step}")
    assert y_reference[k.N_STATE + at.X_SATURATED] > 0  # the limits cut at some steps
    assert y_reference[k.N_STATE + at.X_APPLIED] != 0.0
    if law == "tuning":  # the roll's frequency, 0.95 rad/s: twelve half periods weighted in, within 1 %
        assert y_reference[k.N_STATE + at.X_FREQUENCY] == pytest.approx(0.95, rel=0.01)
