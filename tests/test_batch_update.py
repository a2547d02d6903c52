"""The discrete update of the batched integrator (shiproll.solvers.batch, ``update``): after every
step, before its records and samples; the compiled path against the reference path's piecewise
solve_ivp; a run without an update keeps the bits it had before the update existed.

The models below exist for these tests only: a decay with a step counter and a zero-order hold of
the decaying state (every outcome known in closed form), and a damped, wave-forced oscillator under
proportional feedback sampled every few steps and held in between (a sampled controller).
"""

import math
from pathlib import Path

import numpy as np
import pytest
from batch_bits_case import outcomes
from numba import njit

from shiproll.errors import ShiprollInputError
from shiproll.solvers.batch import CAPSIZED, COMPLETED, integrate_batch, integrate_reference

BEFORE_UPDATE = Path(__file__).parent / "data" / "batch_bits_before_update.npz"


# --- a decay, a step counter and a zero-order hold: exact ----------------------------------------

@njit(cache=True)
def decay_rhs(t, y, dydt, p):
    """Row 0: y' = -y; rows 1 (the counter), 2 (the hold) and 3 (the update's time) change only at
    the updates."""
    for j in range(t.shape[0]):
        dydt[0, j] = -y[0, j]
        dydt[1, j] = 0.0
        dydt[2, j] = 0.0
        dydt[3, j] = 0.0


@njit(cache=True)
def count_and_hold(t, y, scratch, p):
    """Row 1 counts the steps; row 2 holds row 0 as sampled every p[0] steps; row 3 is t."""
    for j in range(t.shape[0]):
        y[1, j] += 1.0
        if y[1, j] % p[0, j] == 0.0:
            y[2, j] = y[0, j]
        y[3, j] = t[j]


def rk4_decay(dt, steps):
    """RK4's y_k / y_0 on y' = -y: R(-dt)^k, R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24 (Hairer, Nørsett &
    Wanner (1993) section IV.2)."""
    z = -dt
    return (1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24) ** np.arange(steps + 1)


def test_a_counter_and_a_hold_updated_after_every_step_are_what_their_update_says():
    interval = np.array([3.0, 1.0, 5.0])
    omega = np.array([1.0, 2.0, 1.5])
    y0 = np.vstack([np.ones(3), np.zeros(3), np.ones(3), np.zeros(3)])
    spp, periods, record = 24, 4, 1
    total = spp * periods
    res = integrate_batch(decay_rhs, y0, interval[None, :], omega, angle_index=0, capsize_angle=np.inf,
                          steps_per_period=spp, periods=periods, record_periods=record, store_every=1, chunk=2,
                          update=count_and_hold)
    np.testing.assert_array_equal(res.status, COMPLETED)
    steps = np.arange(total + 1)
    # the records and samples see the state after the update: the counter is the step number
    np.testing.assert_array_equal(res.samples[:, 1, :], np.repeat(steps[:, None], 3, axis=1))
    np.testing.assert_array_equal(res.samples[:, 3, :], res.sample_times)  # the update runs at t = k dt
    np.testing.assert_array_equal(res.maxima[1], total)
    np.testing.assert_array_equal(res.minima[1], total - spp * record + 1)
    np.testing.assert_array_equal(res.previous_maxima[1], total - spp * record)
    np.testing.assert_array_equal(res.mean[1], np.mean(np.arange(total - spp * record + 1, total + 1)))
    for i in range(3):
        n = int(interval[i])
        decay, hold = res.samples[:, 0, i], res.samples[:, 2, i]
        dt = 2 * np.pi / omega[i] / spp
        np.testing.assert_allclose(decay, rk4_decay(dt, total), rtol=1e-12)
        np.testing.assert_allclose(decay, np.exp(-steps * dt), rtol=2 * total * dt**5 / 120)  # R(-dt) e^dt = 1 + dt^5/120 + ...
        sampled = steps - steps % n  # the last sample step at or before each step
        np.testing.assert_array_equal(hold[n:], decay[sampled[n:]])
        np.testing.assert_array_equal(hold[:n], 1.0)  # y0 held until the first sample
    np.testing.assert_array_equal(res.final[2], res.samples[-1, 2])


def test_the_reference_path_applies_the_same_update():
    interval = np.array([3.0, 4.0])
    omega = np.array([1.0, 2.0])
    y0 = np.vstack([np.ones(2), np.zeros(2), np.ones(2)])

    def count_and_hold_python(t, y, p):
        y = y.copy()
        y[1] += 1.0
        if y[1] % p[0] == 0.0:
            y[2] = y[0]
        return y

    res = integrate_reference(lambda t, y, p: np.array([-y[0], 0.0, 0.0]), y0, interval[None, :], omega,
                              angle_index=0, capsize_angle=np.inf, steps_per_period=8, periods=3, record_periods=1,
                              store_every=1, update_python=count_and_hold_python)
    steps = np.arange(25)
    np.testing.assert_array_equal(res.samples[:, 1, :], np.repeat(steps[:, None], 2, axis=1))
    np.testing.assert_array_equal(res.maxima[1], 24)
    for i in range(2):
        dt = 2 * np.pi / omega[i] / 8
        np.testing.assert_allclose(res.samples[:, 0, i], np.exp(-steps * dt), rtol=1e-8, atol=1e-12)
        sampled = steps - steps % int(interval[i])
        np.testing.assert_array_equal(res.samples[int(interval[i]):, 2, i],
                                      res.samples[sampled[int(interval[i]):], 0, i])


# --- a sampled proportional controller: compiled against the reference ----------------------------

@njit(cache=True)
def controlled_rhs(t, y, dydt, p):
    """x'' + 2 zeta w0 x' + w0^2 x = f sin(omega t) + u, u (row 2) held; row 3 counts the steps.
    p rows (zeta, w0, f, omega, gain, interval)."""
    for j in range(t.shape[0]):
        zeta, w0, f, omega = p[0, j], p[1, j], p[2, j], p[3, j]
        dydt[0, j] = y[1, j]
        dydt[1, j] = -2.0 * zeta * w0 * y[1, j] - w0 * w0 * y[0, j] + f * math.sin(omega * t[j]) + y[2, j]
        dydt[2, j] = 0.0
        dydt[3, j] = 0.0


@njit(cache=True)
def sample_and_hold_feedback(t, y, scratch, p):
    """Every p[5] steps u = -gain x, held until the next sample."""
    for j in range(t.shape[0]):
        y[3, j] += 1.0
        if y[3, j] % p[5, j] == 0.0:
            y[2, j] = -p[4, j] * y[0, j]


def controlled_python(t, y, p):
    zeta, w0, f, omega = p[:4]
    return np.array([y[1], -2 * zeta * w0 * y[1] - w0**2 * y[0] + f * math.sin(omega * t) + y[2], 0.0, 0.0])


def sample_and_hold_feedback_python(t, y, p):
    y = y.copy()
    y[3] += 1.0
    if y[3] % p[5] == 0.0:
        y[2] = -p[4] * y[0]
    return y


def test_a_sampled_controller_agrees_with_the_piecewise_reference():
    # gains: damping-like, none, and a destabilising one whose point capsizes mid-run
    w0 = np.array([0.6, 0.5, 0.7])
    p = np.vstack([[0.05, 0.05, 0.03], w0, [0.03, 0.02, 0.02], 1.1 * w0, [0.3, 0.0, -0.6], [4.0, 4.0, 4.0]])
    y0 = np.vstack([[0.1, -0.05, 0.05], [0.0, 0.02, 0.0], np.zeros(3), np.zeros(3)])
    settings = dict(angle_index=0, capsize_angle=0.6, steps_per_period=200, periods=6, record_periods=2,
                    store_every=50)
    fast = integrate_batch(controlled_rhs, y0, p, p[3], update=sample_and_hold_feedback, **settings)
    reference = integrate_reference(controlled_python, y0, p, p[3], update_python=sample_and_hold_feedback_python,
                                    **settings)
    np.testing.assert_array_equal(fast.status, [COMPLETED, COMPLETED, CAPSIZED])
    np.testing.assert_array_equal(reference.status, fast.status)
    np.testing.assert_array_equal(reference.steps, fast.steps)
    done = fast.status == COMPLETED
    np.testing.assert_allclose(fast.final[:, done], reference.final[:, done], rtol=1e-6, atol=1e-9)
    # the capsize: on the step's Hermite interpolant and at solve_ivp's event, in the same step
    np.testing.assert_allclose(fast.event_time[2], reference.event_time[2], rtol=1e-6)
    np.testing.assert_array_equal(fast.final[3], reference.final[3])  # the steps counted, before it
    for name in ("maxima", "minima", "previous_maxima", "previous_minima", "mean"):
        np.testing.assert_allclose(getattr(fast, name)[:, done], getattr(reference, name)[:, done], rtol=1e-6,
                                   atol=1e-9, err_msg=name)
    # near a zero crossing, 1e-6 of the motion's size (0.1)
    np.testing.assert_allclose(fast.samples, reference.samples, rtol=1e-6, atol=1e-7)
    # the feedback does act: the controlled point's roll is smaller than the free one's would be
    free = integrate_batch(controlled_rhs, y0[:, :1], p[:, :1] * [[1], [1], [1], [1], [0], [1]], p[3, :1],
                           update=sample_and_hold_feedback, **settings)
    assert fast.maxima[0, 0] < 0.9 * free.maxima[0, 0]


# --- no update: the bits of before ---------------------------------------------------------------

def test_without_an_update_a_run_keeps_the_bits_it_had_before_the_update_existed():
    # tests/data/batch_bits_before_update.npz: tests/batch_bits_case.py run by the integrator as it
    # was before it took an update (capsized, failed, settled and completed points; samples)
    before = np.load(BEFORE_UPDATE)
    now = outcomes()
    assert sorted(now) == sorted(before.files)
    for key in before.files:
        np.testing.assert_array_equal(now[key], before[key], err_msg=key)


def test_an_update_that_changes_nothing_changes_no_bit():
    from batch_bits_case import run

    @njit
    def nothing(t, y, scratch, p):
        for s in range(scratch.shape[0]):
            for j in range(t.shape[0]):
                scratch[s, j] = np.nan  # scratch is the update's: the steps do not read it after

    plain, touched = run("samples"), run("samples", update=nothing)
    for name in ("status", "event_time", "maxima", "minima", "previous_maxima", "previous_minima", "mean", "final",
                 "steps", "samples"):
        np.testing.assert_array_equal(getattr(touched, name), getattr(plain, name), err_msg=name)


# --- bad input ------------------------------------------------------------------------------------

@pytest.mark.parametrize("update", [lambda t, y, scratch, p: None, "count", 3])
def test_an_update_that_is_not_compiled_is_refused_by_name(update):
    with pytest.raises(ShiprollInputError, match=r"^update: expected a numba @njit function"):
        integrate_batch(decay_rhs, np.ones((4, 1)), np.ones((1, 1)), np.ones(1), angle_index=0,
                        capsize_angle=np.inf, steps_per_period=8, periods=2, record_periods=1, update=update)


def test_an_update_python_that_is_not_callable_is_refused_by_name():
    with pytest.raises(ShiprollInputError, match=r"^update_python: expected a function"):
        integrate_reference(lambda t, y, p: -y, np.ones((1, 1)), np.ones((1, 1)), np.ones(1), angle_index=0,
                            capsize_angle=np.inf, steps_per_period=8, periods=2, record_periods=1, update_python=3)
