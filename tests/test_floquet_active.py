"""Closed-loop Floquet maps with an active U-tank (shiproll.studies.coupled.floquet_map, docs/theory.md
section 15.7): the passive law keeps the passive map's bits, the closed loop's multipliers against the growth of
a long simulation of the nonlinear kernel, and the controller's own multipliers."""

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest
from numba import njit

import shiproll
from shiproll.descriptions.controller import Controller
from shiproll.descriptions.coupled import RunSettings, load_model_file
from shiproll.models import coupled as kernel
from shiproll.studies import coupled as study

# weak laws (docs/theory.md section 15.7): the level loop of eq. 15.3 at a fifth of its default level gain, and
# the Lyapunov law of eqs. 15.5-15.6 with a tenth of its default roll damping; the default pump (lag 0.1 s, one
# sample of 0.1 s delay)
WEAK_ROLL_RATE = Controller("roll-rate", gains={"gain": 0.5, "level_gain": 1.0e4, "level_rate_gain": 0.0})
WEAK_LYAPUNOV = Controller("lyapunov", gains={"damping_gain": 1.0e5})


@pytest.fixture(scope="module")
def default_model():
    return study.resolve_model(load_model_file(Path(shiproll.__file__).parent / "data" / "trawler_model.toml"))


def _with_controller(model, controller):
    return dataclasses.replace(model, tank=dataclasses.replace(model.tank, controller=controller))


def _steps(ds):
    return json.loads(ds.attrs["solver_settings"])["monodromy_steps_per_period"]


def test_a_passive_law_gives_the_passive_floquet_map_bit_for_bit(default_model):
    """A [controller] with law "passive" is the tank with the pump off: its Floquet map is the tank's without a
    controller, every value and attribute (but the time it was made), on cells both sides of the onset."""
    ratios, amplitudes = np.array([2.2, 2.35, 2.5]), np.array([0.8, 1.0])
    plain = study.floquet_map(default_model, ratios, amplitudes, 0.3, math.pi)
    passive = study.floquet_map(_with_controller(default_model, Controller("passive", lag=0.3, delay_samples=2)),
                                ratios, amplitudes, 0.3, math.pi)
    assert (plain["state"] == study.UNSTABLE).any() and (plain["state"] == study.STABLE).any()
    assert set(passive.data_vars) == set(plain.data_vars)
    for name in plain.data_vars:
        np.testing.assert_array_equal(passive[name].values, plain[name].values)
    assert {k: v for k, v in passive.attrs.items() if k != "created_utc"} == {
        k: v for k, v in plain.attrs.items() if k != "created_utc"}


def test_a_pump_without_gains_leaves_the_roll_and_tank_block_of_the_monodromy_bit_for_bit(default_model):
    """With every gain of a law zero the closed loop's monodromy has the passive tank's roll-tank block bit for bit
    (the same steps: the pump's force an exact zero in those columns), its largest multiplier is the passive
    map's, and the pump's columns are the only other ones (the applied command and the queue: multipliers 0)."""
    zero = _with_controller(default_model, Controller("roll-rate", lag=0.0, delay_samples=1,
                                                      gains={"gain": 0.0, "level_gain": 0.0, "level_rate_gain": 0.0}))
    ratios, amplitudes = np.array([2.2, 2.35]), np.array([1.0])
    active = study.floquet_map(zero, ratios, amplitudes, 0.3, math.pi)
    steps = _steps(active)
    passive = study.floquet_map(default_model, ratios, amplitudes, 0.3, math.pi, monodromy_steps=steps,
                                settle_steps=steps)
    np.testing.assert_allclose(active["largest_multiplier"].values, passive["largest_multiplier"].values, rtol=1e-13)
    p = study.parameter_columns(zero, *np.meshgrid(ratios, amplitudes), 0.3, math.pi)
    orbit = study.upright_response(zero, p, settle_steps=steps, tolerance=study.SETTLE_TOLERANCE).final
    closed, attrs = study.closed_loop_monodromy(zero, p, orbit, steps)
    assert closed.shape == (2, 6, 6) and attrs["closed_loop_size"] == 6
    np.testing.assert_array_equal(closed[:, :4, :4], study._roll_tank_monodromy(default_model, p, orbit, steps))
    np.testing.assert_array_equal(closed[:, 4:, :], 0.0)  # a zero law commands nothing at the period's last sample


@pytest.mark.parametrize("controller, ratio, amplitude, unstable", [
    (WEAK_LYAPUNOV, 2.25, 0.8, True),  # the bare ship unstable, the passive tank stable, the weak law unstable
    (WEAK_ROLL_RATE, 2.35, 1.0, False),  # the bare ship and the passive tank unstable, the weak level loop stable
])
def test_closed_loop_growth_rate_is_the_growth_of_a_long_simulation(default_model, controller, ratio, amplitude,
                                                                   unstable):
    """sigma = w_e ln|mu| / 2 pi of the closed loop against the exponential rate of the roll envelope of the
    nonlinear kernel's run (simulate, the same steps per period and so the same samples of the controller) from a
    heel of 1e-4 deg (linear: the roll stays under 0.1 deg where it is fitted, the pump far inside its limits):
    after a long settling of the upright orbit to 1e-6 relative; with the map's own settling (to 1 % of the wave:
    its multipliers move by up to 0.004, docs/theory.md 11.5) within 1e-3 1/s. The passive tank's rate differs
    from the closed loop's by more than 0.02 1/s at both points: a controller left out of the variational equation
    fails the check."""
    model = _with_controller(default_model, controller)
    grid = (np.array([ratio]), np.array([amplitude]))
    quick = study.floquet_map(model, *grid, 0.3, math.pi)
    settled = study.floquet_map(model, *grid, 0.3, math.pi, settle_periods=40, settle_tolerance=None)
    steps = _steps(settled)
    assert steps == _steps(quick) and steps % study.MONODROMY_STEPS == 0
    we = float(ratio * model.natural_frequency)
    period = 2 * math.pi / we
    assert period / steps <= controller.sample_interval < period / (steps - study.MONODROMY_STEPS)
    run = study.simulate(model, ratio, amplitude, 0.3, math.pi, duration=130 * period,
                         run=RunSettings(steps_per_period=steps, record_periods=10, initial_heel=math.radians(1e-4)))
    assert run.attrs["pump_saturated_fraction"] == 0.0
    time, roll = run["time"].values, run["roll"].values
    window = np.floor(time / (2 * period) + 1e-9).astype(int)  # two encounter periods: the roll's own at w_e / 2
    starts = np.unique(window)[30:-1]  # from the 60th period, the heave-pitch transient and the other modes gone
    peaks = np.array([np.abs(roll[window == k]).max() for k in starts])
    assert peaks.max() < math.radians(0.1)
    fitted = np.polyfit((starts + 0.5) * 2 * period, np.log(peaks), 1)[0]
    growth = float(settled["growth_rate"].values[0, 0])
    assert (growth > 0.01) if unstable else (growth < -0.04)
    assert growth == pytest.approx(fitted, rel=1e-4)
    assert float(quick["growth_rate"].values[0, 0]) == pytest.approx(fitted, abs=1e-3)
    bare = study.floquet_map(default_model, *grid, 0.3, math.pi, settle_periods=40, settle_tolerance=None)
    assert abs(float(bare["growth_rate"].values[0, 0]) - growth) > 0.02


def test_a_lagged_delayed_pump_has_its_multipliers_and_a_huge_lag_leaves_the_passive_tanks(default_model):
    """With a lag and a delay of three samples the closed loop's monodromy is (4 + 1 + 1 + 3)-square. With a lag of
    1e6 s the pump's pressure never builds up: the roll-tank multipliers are the passive tank's (the same steps),
    the lag's own is 1 - O(T_e / lag) (the pressure's decay exp(-t / lag), shifted at the same order by the loop)
    and the applied command's and the queue's vanish (they are refilled from the measured states at every sample)."""
    ratios, amplitudes = np.array([2.25, 2.5]), np.array([0.8])
    lags = {"lag": 0.2, "delay_samples": 3}
    model = _with_controller(default_model, Controller("roll-rate", **lags))
    ds = study.floquet_map(model, ratios, amplitudes, 0.3, math.pi)
    assert ds.attrs["closed_loop_size"] == 9
    assert ds.attrs["closed_loop_components"].split() == [
        "roll", "tank", "roll_rate", "tank_rate", "pump_lagged_pressure", "pump_applied_command",
        "pump_queued_command_1", "pump_queued_command_2", "pump_queued_command_3"]
    steps = _steps(ds)
    p = study.parameter_columns(model, *np.meshgrid(ratios, amplitudes), 0.3, math.pi)
    orbit = study.upright_response(model, p, settle_steps=steps, tolerance=study.SETTLE_TOLERANCE).final
    monodromy, _ = study.closed_loop_monodromy(model, p, orbit, steps)
    assert monodromy.shape == (2, 9, 9)
    np.testing.assert_allclose(np.abs(np.linalg.eigvals(monodromy)).max(axis=1), ds["largest_multiplier"].values[0],
                               rtol=1e-12)

    sluggish = _with_controller(default_model, Controller("roll-rate", lag=1.0e6, delay_samples=3))
    p = study.parameter_columns(sluggish, *np.meshgrid(ratios, amplitudes), 0.3, math.pi)
    monodromy, _ = study.closed_loop_monodromy(sluggish, p, orbit, steps)
    passive = np.linalg.eigvals(study._roll_tank_monodromy(default_model, p, orbit, steps))
    lag_decay = 2 * math.pi / (p[kernel.P_OMEGA] * 1.0e6)  # T_e / lag
    for i in range(2):
        multipliers = np.linalg.eigvals(monodromy[i])
        by_size = multipliers[np.argsort(-np.abs(multipliers))]
        assert by_size[0].imag == 0.0 and 1 - 10 * lag_decay[i] < by_size[0].real < 1.0
        np.testing.assert_allclose(np.sort_complex(by_size[1:5]), np.sort_complex(passive[i]), atol=1e-4)
        assert np.abs(by_size[5:]).max() < 1e-3
        assert np.abs(passive[i]).max() < 0.99  # stable points: the lag's multiplier stands apart from the tank's


def test_the_exact_restorings_closed_loop_form_gives_the_generic_forms_multipliers(default_model):
    """The exact restoring's closed-loop variational form (the restoring once per stage, its roll stiffness from
    the upright table: kernel.tabulated_controlled_variational) against the generic one (the whole controlled
    right-hand side per column: kernel.controlled_variational_of), to 1e-7 on the multipliers, with each law."""
    rhs = study.right_hand_sides(default_model)[0].controlled

    @njit
    def generic(t, y, dydt, p):
        kernel.controlled_variational_of(rhs, t, y, dydt, p)

    ratios, amplitudes = np.array([2.2, 2.4]), np.array([0.8, 1.0])
    for controller in (WEAK_ROLL_RATE, WEAK_LYAPUNOV, Controller("tuning")):
        model = _with_controller(default_model, controller)
        p = study.parameter_columns(model, *np.meshgrid(ratios, amplitudes), 0.3, math.pi)
        steps = study.closed_loop_steps(model, p)
        orbit = study.upright_response(model, p, settle_steps=steps).final
        fast, _ = study.closed_loop_monodromy(model, p, orbit, steps)
        reference, _ = study.closed_loop_monodromy(model, p, orbit, steps,
                                                   kernels=(generic, kernel.controlled_variational_update))
        np.testing.assert_allclose(np.abs(np.linalg.eigvals(fast)).max(axis=1),
                                   np.abs(np.linalg.eigvals(reference)).max(axis=1), rtol=0, atol=1e-7)


def test_the_tuning_law_linearises_to_the_tank_at_its_own_frequency(default_model):
    """Upright the tuning law has measured no roll: its frequency is the tank's own, it adds no stiffness, and its
    closed loop has the passive tank's multipliers (the same steps); the map says so."""
    ratios, amplitudes = np.array([2.2, 2.4]), np.array([1.0])
    tuning = study.floquet_map(_with_controller(default_model, Controller("tuning")), ratios, amplitudes, 0.3, math.pi)
    steps = _steps(tuning)
    passive = study.floquet_map(default_model, ratios, amplitudes, 0.3, math.pi, monodromy_steps=steps,
                                settle_steps=steps)
    np.testing.assert_allclose(tuning["largest_multiplier"].values, passive["largest_multiplier"].values, rtol=1e-9)
    assert "tank at its own frequency" in tuning.attrs["closed_loop"]
    assert tuning.attrs["closed_loop"].startswith(study.CLOSED_LOOP_LINEARISATION)


def test_the_closed_loops_steps_put_a_step_within_the_sample_interval_at_the_longest_period(default_model):
    """The smallest multiple of 16 steps per period whose step is at most the sample interval at the grid's
    longest encounter period, and the samples whole divisors of it (they repeat with the period)."""
    model = _with_controller(default_model, Controller("roll-rate", sample_interval=0.05))
    ratios = np.array([1.6, 2.4])
    p = study.parameter_columns(model, ratios, np.full(2, 0.5), 0.3, math.pi)
    steps = study.closed_loop_steps(model, p)
    longest = 2 * math.pi / (1.6 * model.natural_frequency)
    assert steps % 16 == 0 and longest / steps <= 0.05 < longest / (steps - 16)
    assert study.closed_loop_steps(model, p, minimum=steps + 1) == steps + 16
    ds = study.floquet_map(model, ratios, np.array([0.5]), 0.3, math.pi)
    settings = json.loads(ds.attrs["solver_settings"])
    assert settings["monodromy_steps_per_period"] == settings["settle_steps_per_period"] == steps
    assert ds.attrs["controller"] == "roll-rate"
    assert 0.05 / 1.5 <= ds.attrs["controller_sample_interval_min"] <= ds.attrs["controller_sample_interval_max"] <= 0.075


def test_a_closed_loop_map_refuses_a_sampling_finer_than_it_can_run():
    from shiproll.descriptions.presets import COUPLED, preset_path
    from shiproll.errors import ShiprollInputError
    from shiproll.studies.coupled import floquet_map, resolve_model

    model = resolve_model(load_model_file(preset_path("trawler", COUPLED)))
    fine = dataclasses.replace(model, tank=dataclasses.replace(
        model.tank, controller=Controller("lyapunov", sample_interval=1e-6, source="m.toml [controller]")))
    with pytest.raises(ShiprollInputError, match=r"m.toml \[controller\]: sample_interval: expected at least"):
        floquet_map(fine, [2.3], [0.8], 0.3, math.pi)
