"""Batched time-domain integration: many points of a map at once, outcomes recorded, no time series.

A stability map over (encounter frequency, wave amplitude) runs thousands of simulations of the
same model, one per grid point. :func:`integrate_batch` runs them together with the classical
fixed-step Runge-Kutta method of order 4 (Hairer, Nørsett & Wanner (1993) Table II.1.2, left),
compiled with numba; :func:`integrate_reference` is the plain path (scipy ``solve_ivp``, DOP853
at the tolerances of ``solvers.settings.REFERENCE``, point by point) that it is tested against.
Both return the same :class:`BatchResult`.

Layout (structure of arrays): the state of every point is a column, ``y`` is
``(n_state, n_points)``, the model's parameters ``p`` are ``(n_params, n_points)``. The model's
right-hand side is a numba ``@njit`` function ``rhs(t, y, dydt, p)`` over one chunk of ``m``
points: ``t`` (m,) [s], ``y`` and ``dydt`` (n_state, m), ``p`` (n_params, m), all C-contiguous
float64; it fills ``dydt``. Written as loops over the points innermost, LLVM vectorises it
across points. It is compiled for that one signature and called through a function pointer, so
the integrator is compiled once for every model.

Discrete updates: a model whose state also changes at the steps (a controller sampled every n steps
with its output held in between, a delay line, monitor rows such as a pump's delivered pressure or
power, whose window maxima the records then give) passes ``update(t, y, scratch, p)``, an ``@njit``
function of the right-hand side's signature: after every step, at t = k dt, it changes ``y`` of the
chunk in place (``scratch`` is a free (n_state, m) buffer). The records, samples and early-stop
checks see the updated state. The reference path takes the same update as a plain function.

Time: each point has its own angular frequency ``omega`` [rad/s] (its encounter frequency),
period ``T = 2 pi / omega`` and step ``dt = T / steps_per_period``; every point takes the same
``steps_per_period * periods`` steps from t = 0. The records are taken on the step grid: the
states after the steps of the last ``record_periods`` periods, and of the ``record_periods``
before them, so that a study can tell a roll still growing from a steady one.

Outcomes: a point whose ``|y[angle_index]|`` reaches its ``capsize_angle`` stops there
(``CAPSIZED``, frozen, the others go on); a point whose state turns NaN or infinite stops as
``FAILED``; with an :class:`EarlyStop`, a point that has settled (some rows died out, others
repeat their period) stops as ``SETTLED``; the others end ``COMPLETED``. A stopped point is no
longer integrated (its columns leave the compiled chunk), so the steps a batch takes are the
steps its points ran (``BatchResult.steps``). A window's records (maxima, minima, mean) are NaN
unless the point ran through all of that window (a settled point's are those of its last periods).
"""

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numba.core.dispatcher import Dispatcher
from scipy.integrate import solve_ivp

from shiproll.errors import ShiprollInputError
from shiproll.solvers import timedomain
from shiproll.solvers._batch_kernel import (
    CAPSIZED,
    COMPLETED,
    FAILED,
    RHS_SIGNATURE,
    SETTLED,
    integrate_chunks,
    no_update,
)
from shiproll.solvers.settings import FIXED_STEP, MAX_PERIODS, MAX_SAMPLES, REFERENCE, IntegrationSettings
from shiproll.threads import on_threads, thread_count

__all__ = ["CAPSIZED", "COMPLETED", "FAILED", "RHS_SIGNATURE", "SETTLED", "STATUS_NAMES", "BatchResult", "EarlyStop",
           "integrate_batch", "integrate_reference"]

# the words of a single run's TimeHistory.status, indexed by the status codes, and the batch's own
#: points per chunk unless the right-hand side asks for another number (its ``chunk`` attribute): the
#: loops over the points vectorise, and a chunk's state, rates and parameters stay in the core's cache
DEFAULT_CHUNK = 64
STATUS_NAMES = (timedomain.COMPLETED, timedomain.CAPSIZED, timedomain.FAILED, "settled")


@dataclass(frozen=True)
class EarlyStop:
    """When a point of :func:`integrate_batch` has settled and stops (``SETTLED``): the rows
    ``quiet_rows`` of its state stay below ``quiet_level`` in magnitude at every step of ``periods``
    whole periods running, and at the end of each of those periods the rows ``periodic_rows`` are
    within ``tolerance`` of their values one period before (its state repeats its period there).

    ``tolerance`` is in the rows' units: a number, one per periodic row, or (n_periodic, n_points)
    (one per row and point: a velocity's tolerance scaled by the point's frequency, say).
    """

    quiet_rows: tuple
    quiet_level: float
    periods: int
    periodic_rows: tuple = ()
    tolerance: object = 0.0


@dataclass(frozen=True)
class BatchResult:
    """Outcome of every point of a batch (plain arrays, points last).

    Attributes
    ----------
    status : (n_points,) int64
        ``COMPLETED`` (0), ``CAPSIZED`` (1), ``FAILED`` (2) or ``SETTLED`` (3, stopped early by an
        :class:`EarlyStop`); ``STATUS_NAMES[status]`` in words.
    event_time : (n_points,) [s]
        Time of the capsize (|angle| reaching the capsize angle), of the failure (first
        non-finite state) or of the early stop; NaN for completed points.
    maxima, minima : (n_state, n_points)
        Largest and smallest value of each state over the last ``record_periods`` periods (NaN
        unless completed; for a settled point, over its last whole period).
    previous_maxima, previous_minima : (n_state, n_points)
        The same over the ``record_periods`` periods before those (NaN unless the point ran
        through them; for a settled point, over the period before its last).
    mean : (n_state, n_points)
        Mean of each state over the last ``record_periods`` periods (NaN unless completed; for a
        settled point, over its last whole period).
    final : (n_state, n_points)
        State where the point stopped: the end of the run; for a capsize, the first step state at
        or beyond the capsize angle (the reference path: the state at the event); for a failure,
        the last finite state.
    sample_times : (n_samples, n_points) [s] or None
        Times of the stored samples (``store_every`` > 0 only), from t = 0.
    samples : (n_samples, n_state, n_points) or None
        Stored states; NaN from where a point stopped on.
    steps : (n_points,) int64 or None
        Steps each point was integrated: all of them, or as far as the step at which it stopped
        (the reference path: the step that holds its event).
    """

    status: np.ndarray
    event_time: np.ndarray
    maxima: np.ndarray
    minima: np.ndarray
    previous_maxima: np.ndarray
    previous_minima: np.ndarray
    mean: np.ndarray
    final: np.ndarray
    sample_times: np.ndarray | None = None
    samples: np.ndarray | None = None
    steps: np.ndarray | None = None


@dataclass(frozen=True)
class _Batch:
    """Checked inputs shared by both paths."""

    y0: np.ndarray
    p: np.ndarray
    dt: np.ndarray
    capsize_angle: np.ndarray
    angle_index: int
    steps_per_period: int
    total_steps: int
    window_steps: int
    store_every: int
    n_samples: int


def _is_int(value) -> bool:
    return isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))


def _check(y0, p, omega, steps_per_period, periods, record_periods, angle_index, capsize_angle,
           store_every) -> _Batch:
    y0 = np.asarray(y0, dtype=float)
    if y0.ndim != 2 or y0.shape[0] < 1 or y0.shape[1] < 1:
        raise ShiprollInputError(f"y0: expected a 2-D array (n_state, n_points), received shape {y0.shape}")
    n_state, n_points = y0.shape
    p = np.asarray(p, dtype=float)
    if p.ndim != 2 or p.shape[1] != n_points:
        raise ShiprollInputError(f"p: expected a 2-D array (n_params, {n_points}) (one column per point), "
                                 f"received shape {p.shape}")
    omega = np.asarray(omega, dtype=float)
    if omega.shape != (n_points,):
        raise ShiprollInputError(f"omega: expected shape ({n_points},) (one frequency per point), "
                                 f"received shape {omega.shape}")
    if not np.all(np.isfinite(omega) & (omega > 0)):
        bad = int(np.flatnonzero(~(np.isfinite(omega) & (omega > 0)))[0])
        raise ShiprollInputError(f"omega: expected finite angular frequencies > 0 rad/s, "
                                 f"received {omega[bad]!r} at point {bad}")
    capsize = np.asarray(capsize_angle, dtype=float)
    if capsize.ndim == 0:
        capsize = np.full(n_points, float(capsize))
    if capsize.shape != (n_points,):
        raise ShiprollInputError(f"capsize_angle: expected a number or shape ({n_points},) [rad], "
                                 f"received shape {capsize.shape}")
    if not np.all(capsize > 0):  # NaN fails too; inf means never
        bad = int(np.flatnonzero(~(capsize > 0))[0])
        raise ShiprollInputError(f"capsize_angle: expected angles > 0 rad (inf for none), "
                                 f"received {capsize[bad]!r} at point {bad}")
    if not _is_int(angle_index) or not 0 <= angle_index < n_state:
        raise ShiprollInputError(f"angle_index: expected an integer in [0, {n_state - 1}] (a row of y0), "
                                 f"received {angle_index!r}")
    if not _is_int(steps_per_period) or steps_per_period < 4:
        raise ShiprollInputError(f"steps_per_period: expected an integer >= 4, received {steps_per_period!r}")
    if not _is_int(record_periods) or record_periods < 0:
        raise ShiprollInputError(f"record_periods: expected an integer >= 0 (0: no records, e.g. a monodromy over "
                                 f"one period), received {record_periods!r}")
    if not _is_int(periods) or not max(2 * record_periods, 1) <= periods <= MAX_PERIODS:
        raise ShiprollInputError(f"periods: expected an integer from 2 * record_periods = {2 * record_periods} "
                                 f"to {MAX_PERIODS}, received {periods!r}")
    if not _is_int(store_every) or store_every < 0:
        raise ShiprollInputError(f"store_every: expected an integer >= 0 (0: store nothing), received {store_every!r}")
    total = int(steps_per_period) * int(periods)
    n_samples = total // store_every + 1 if store_every else 0
    if n_samples * n_points > MAX_SAMPLES:
        fewest = math.ceil(total / (MAX_SAMPLES // n_points - 1)) if MAX_SAMPLES // n_points > 1 else None
        hint = f"store_every >= {fewest}" if fewest else "fewer points"
        raise ShiprollInputError(f"store_every: {store_every} would store {n_samples} samples for each of "
                                 f"{n_points} points, more than MAX_SAMPLES = {MAX_SAMPLES} in all; use {hint}")
    return _Batch(
        y0=np.ascontiguousarray(y0), p=np.ascontiguousarray(p),
        dt=np.ascontiguousarray(2.0 * np.pi / omega / steps_per_period), capsize_angle=capsize,
        angle_index=int(angle_index), steps_per_period=int(steps_per_period), total_steps=total,
        window_steps=int(steps_per_period) * int(record_periods),
        store_every=int(store_every), n_samples=n_samples,
    )


def _early_stop_arrays(early_stop: EarlyStop | None, n_state: int, n_points: int):
    """The kernel's (quiet rows, quiet level, periods, periodic rows, tolerance (n_periodic, n_points));
    no quiet rows: no early stop."""
    none = np.empty(0, dtype=np.int64)
    if early_stop is None:
        return none, 0.0, 2, none, np.empty((0, n_points))
    if not isinstance(early_stop, EarlyStop):
        raise ShiprollInputError(f"early_stop: expected an EarlyStop or None, received {early_stop!r}")
    rows = {}
    for name in ("quiet_rows", "periodic_rows"):
        values = tuple(getattr(early_stop, name))
        if not all(_is_int(r) and 0 <= r < n_state for r in values) or len(set(values)) != len(values):
            raise ShiprollInputError(f"early_stop.{name}: expected distinct rows of y0 in [0, {n_state - 1}], "
                                     f"received {values!r}")
        rows[name] = np.array(values, dtype=np.int64)
    if rows["quiet_rows"].size == 0:
        raise ShiprollInputError("early_stop.quiet_rows: expected at least one row (the motion that dies out), received ()")
    level = early_stop.quiet_level
    if not (isinstance(level, (int, float, np.floating)) and math.isfinite(level) and level > 0):
        raise ShiprollInputError(f"early_stop.quiet_level: expected a finite level > 0, received {level!r}")
    if not _is_int(early_stop.periods) or early_stop.periods < 2:
        raise ShiprollInputError(f"early_stop.periods: expected an integer >= 2 (the records of a settled point are its "
                                 f"last two periods), received {early_stop.periods!r}")
    n_periodic = rows["periodic_rows"].size
    tolerance = np.asarray(early_stop.tolerance, dtype=float)
    if tolerance.ndim < 2:
        tolerance = np.broadcast_to(tolerance.reshape(-1, 1) if tolerance.ndim == 1 else tolerance, (n_periodic, n_points))
    if tolerance.shape != (n_periodic, n_points) or not np.all(tolerance >= 0):
        raise ShiprollInputError(f"early_stop.tolerance: expected tolerances >= 0, a number, one per periodic row or "
                                 f"({n_periodic}, {n_points}), received shape {tolerance.shape}")
    return (rows["quiet_rows"], float(level), int(early_stop.periods), rows["periodic_rows"],
            np.array(tolerance, dtype=float, order="C"))  # a copy: a broadcast view is read-only


def _sample_times(batch: _Batch) -> np.ndarray:
    return (batch.store_every * np.arange(batch.n_samples))[:, None] * batch.dt[None, :]


def integrate_batch(
    rhs,
    y0,
    p,
    omega,
    *,
    angle_index: int,
    capsize_angle,
    steps_per_period: int = FIXED_STEP.steps_per_period,
    periods: int = FIXED_STEP.periods,
    record_periods: int = FIXED_STEP.record_periods,
    chunk: int | None = None,
    store_every: int = 0,
    parallel: bool = True,
    early_stop: EarlyStop | None = None,
    update=None,
) -> BatchResult:
    """Integrate y' = rhs(t, y; p) for every point by fixed-step RK4 and record the outcomes.

    Parameters
    ----------
    rhs : numba ``@njit`` function
        ``rhs(t, y, dydt, p)`` over one chunk of m points: t (m,) [s], y and dydt (n_state, m),
        p (n_params, m); fills dydt. Compiled for C-contiguous float64 arrays.
    y0 : (n_state, n_points) array
        Initial states at t = 0.
    p : (n_params, n_points) array
        The model's parameters, one column per point (n_params may be 0).
    omega : (n_points,) array [rad/s]
        Angular frequency of each point; its period 2 pi / omega sets the step.
    angle_index : int
        Row of the state checked against the capsize angle (the roll angle).
    capsize_angle : float or (n_points,) array [rad]
        |y[angle_index]| at which a point capsizes; ``np.inf`` for never.
    steps_per_period, periods, record_periods : int
        RK4 steps per period (>= 4), periods run (>= 2 * record_periods) and periods in each
        recording window; defaults from ``solvers.settings.FIXED_STEP``.
    chunk : int, optional
        Points integrated together (their loops vectorise); chunks run in parallel. By default the
        right-hand side's own ``chunk`` attribute where it has one, else DEFAULT_CHUNK.
    store_every : int
        > 0: also store the states of every point every that many steps (for time series),
        at most ``solvers.settings.MAX_SAMPLES`` state vectors in all; 0: store nothing, and
        memory does not grow with the simulated time.
    parallel : bool
        Chunks on as many threads as numba's (``NUMBA_NUM_THREADS``; ``shiproll.threads``);
        False: on this thread.
    early_stop : EarlyStop or None
        Stop a point once it has settled (``SETTLED``); None: every point runs to the end unless
        it capsizes or fails.
    update : numba ``@njit`` function or None
        ``update(t, y, scratch, p)`` (the signature of ``rhs``) called after every step k with
        t = k dt (m,) [s]: changes y (n_state, m) in place, a discrete update such as a sampled
        controller and its held output, or monitor rows; ``scratch`` (n_state, m) is free to use.
        The step's records, samples and early-stop checks see the updated state; a state it makes
        non-finite fails at the next step. None: no update (RK4 alone, the same bits as without).

    Returns
    -------
    BatchResult

    Notes
    -----
    Classical RK4 (Hairer, Nørsett & Wanner (1993) Table II.1.2, left), step dt = 2 pi /
    (omega steps_per_period): global error O(dt^4). A capsize time is where |angle| reaches the
    capsize angle on the cubic Hermite interpolant of its step (the same reference, eq. II.6.7;
    error O(dt^4)). Results do not depend on ``chunk``, ``parallel`` or the order of the points:
    each point's arithmetic is its own. An early stop changes nothing of the points it does not
    stop.

    References
    ----------
    Hairer, E., Nørsett, S. P., Wanner, G. (1993). Solving Ordinary Differential Equations I,
    2nd ed., Springer, sections II.1 and II.6.
    """
    if not isinstance(rhs, Dispatcher):
        raise ShiprollInputError(f"rhs: expected a numba @njit function rhs(t, y, dydt, p), received {rhs!r}")
    if update is not None and not isinstance(update, Dispatcher):
        raise ShiprollInputError(f"update: expected a numba @njit function update(t, y, scratch, p) or None, "
                                 f"received {update!r}")
    has_update = int(update is not None)
    update = no_update if update is None else update
    if chunk is None:
        chunk = getattr(rhs, "chunk", DEFAULT_CHUNK)
    if not _is_int(chunk) or chunk < 1:
        raise ShiprollInputError(f"chunk: expected an integer >= 1 (points per chunk), received {chunk!r}")
    batch = _check(y0, p, omega, steps_per_period, periods, record_periods, angle_index, capsize_angle,
                   store_every)
    n_state, n_points = batch.y0.shape
    stop = _early_stop_arrays(early_stop, n_state, n_points)
    status = np.empty(n_points, dtype=np.int64)
    steps = np.empty(n_points, dtype=np.int64)
    event_time = np.empty(n_points)
    records = [np.empty((n_state, n_points)) for _ in range(6)]
    samples = np.empty((batch.n_samples, n_state, n_points) if batch.store_every else (0, n_state, n_points))
    n_chunks = -(-n_points // chunk)

    def run(first, last):
        integrate_chunks(rhs, update, has_update, batch.y0, batch.p, batch.dt, batch.capsize_angle, batch.angle_index,
                         batch.total_steps, batch.steps_per_period, batch.window_steps, batch.store_every, int(chunk),
                         first, last, *stop, status, steps, event_time, *records, samples)

    on_threads(run, n_chunks, 1, thread_count(parallel))  # the chunks on threads, each taking the next free one
    maxima, minima, previous_maxima, previous_minima, mean, final = records
    stored = batch.store_every > 0
    return BatchResult(
        status=status, event_time=event_time, maxima=maxima, minima=minima, previous_maxima=previous_maxima,
        previous_minima=previous_minima, mean=mean, final=final,
        sample_times=_sample_times(batch) if stored else None, samples=samples if stored else None, steps=steps,
    )


def integrate_reference(
    rhs_python: Callable[[float, np.ndarray, np.ndarray], np.ndarray],
    y0,
    p,
    omega,
    *,
    angle_index: int,
    capsize_angle,
    steps_per_period: int = FIXED_STEP.steps_per_period,
    periods: int = FIXED_STEP.periods,
    record_periods: int = FIXED_STEP.record_periods,
    store_every: int = 0,
    settings: IntegrationSettings = REFERENCE,
    update_python: Callable[[float, np.ndarray, np.ndarray], np.ndarray] | None = None,
) -> BatchResult:
    """:func:`integrate_batch` by scipy ``solve_ivp``, one point at a time: the reference path.

    ``rhs_python(t, y, p_column) -> dydt`` for one point (t [s], y (n_state,), p_column
    (n_params,)). The states are taken from the solver's dense output at the same step times as
    the compiled path's, and classified the same way; the capsize is a terminal event of
    ``solve_ivp``; a point whose slope at the start is not finite fails at t = 0 (the compiled
    path: after its first step), and a later failure is where the solver stopped. Every point runs
    to its end or its event (no early stop). Other parameters as in :func:`integrate_batch`.

    ``update_python(t_k, y, p_column) -> y_new`` (a new array) is the discrete update of
    :func:`integrate_batch`'s ``update``: the point is then integrated from step time to step time
    (t_k = k dt, one ``solve_ivp`` per step, slow: for short runs), the update applied at each, and
    the records and samples taken from the updated states; a capsize inside a step is its event. A
    state the update makes non-finite fails, and one it moves to the capsize angle capsizes, at t_k
    (the compiled path: at the next step).
    """
    if not callable(rhs_python):
        raise ShiprollInputError(f"rhs_python: expected a function rhs(t, y, p_column), received {rhs_python!r}")
    if update_python is not None and not callable(update_python):
        raise ShiprollInputError(f"update_python: expected a function update(t, y, p_column) -> new y or None, "
                                 f"received {update_python!r}")
    batch = _check(y0, p, omega, steps_per_period, periods, record_periods, angle_index, capsize_angle,
                   store_every)
    n_state, n_points = batch.y0.shape
    status = np.full(n_points, COMPLETED, dtype=np.int64)
    integrated = np.full(n_points, batch.total_steps, dtype=np.int64)
    event_time = np.full(n_points, np.nan)
    records = [np.full((n_state, n_points), np.nan) for _ in range(6)]
    maxima, minima, previous_maxima, previous_minima, mean, final = records
    sample_times = _sample_times(batch) if batch.store_every else np.empty((0, n_points))
    samples = np.full((batch.n_samples, n_state, n_points), np.nan)
    total, window, index = batch.total_steps, batch.window_steps, batch.angle_index
    for i in range(n_points):
        dt, cap, start = batch.dt[i], batch.capsize_angle[i], batch.y0[:, i]
        if update_python is None:
            code, event, final[:, i], solution = _reference_run(rhs_python, start, batch.p[:, i], total * dt, index,
                                                                cap, settings)
        else:
            code, event, final[:, i], solution = _reference_run_updated(rhs_python, update_python, start,
                                                                        batch.p[:, i], dt, total, index, cap, settings)
        status[i], event_time[i] = code, event
        reached = total * dt if code == COMPLETED else event
        integrated[i] = min(total, math.ceil(reached / dt - 1e-9))
        steps = np.arange(total - 2 * window + 1, total + 1)
        if solution is not None and reached > (total - window) * dt:
            states = solution(steps * dt)
            previous = states[:, :window]
            previous_maxima[:, i], previous_minima[:, i] = previous.max(axis=1), previous.min(axis=1)
            if code == COMPLETED:
                last = states[:, window:]
                maxima[:, i], minima[:, i], mean[:, i] = last.max(axis=1), last.min(axis=1), last.mean(axis=1)
        if solution is not None and batch.store_every:
            # as the compiled path: a sample is kept only before the point stopped
            kept = sample_times[:, i] < reached if code != COMPLETED else np.ones(batch.n_samples, bool)
            if kept.any():
                samples[kept, :, i] = solution(sample_times[kept, i]).T
    stored = batch.store_every > 0
    return BatchResult(
        status=status, event_time=event_time, maxima=maxima, minima=minima, previous_maxima=previous_maxima,
        previous_minima=previous_minima, mean=mean, final=final,
        sample_times=sample_times if stored else None, samples=samples if stored else None, steps=integrated,
    )


def _start_outcome(rhs_python, t, y, p_column, angle_index, capsize_angle):
    """(status, t, y) of a point that cannot start an integration at (t, y), or None."""
    if not np.all(np.isfinite(y)):
        return FAILED, t, y
    if abs(y[angle_index]) >= capsize_angle:
        return CAPSIZED, t, y
    with np.errstate(over="ignore", invalid="ignore"):
        start_slope = np.asarray(rhs_python(t, y, p_column), dtype=float)
    if not np.all(np.isfinite(start_slope)):
        # solve_ivp's first step size would be NaN, and it would never return
        return FAILED, t, y
    return None


def _capsize_events(angle_index, capsize_angle):
    """solve_ivp's terminal event at |y[angle_index]| = capsize_angle, rising; None for no capsize angle."""
    if not np.isfinite(capsize_angle):
        return None

    def capsize(t, y):
        return abs(y[angle_index]) - capsize_angle

    capsize.terminal = True
    capsize.direction = 1
    return [capsize]


def _solve(rhs_python, p_column, span, y0, events, settings, dense_output):
    """solve_ivp of one point over ``span``, and where it stopped: (status, event time, final state)
    with status None where it ran through ``span``."""

    def f(t, y):
        return rhs_python(t, y, p_column)

    with np.errstate(over="ignore", invalid="ignore"):
        sol = solve_ivp(f, span, y0, method=settings.method, rtol=settings.rtol, atol=settings.atol,
                        events=events, dense_output=dense_output)
    finite = np.all(np.isfinite(sol.y), axis=0)
    if not finite.all():
        first_bad = int(np.argmin(finite))
        return sol, (FAILED, float(sol.t[first_bad]), sol.y[:, first_bad - 1])
    if sol.status == 1:
        return sol, (CAPSIZED, float(sol.t_events[0][0]), sol.y[:, -1])
    if sol.status == 0:
        return sol, None
    return sol, (FAILED, float(sol.t[-1]), sol.y[:, -1])


def _reference_run(rhs_python, y0, p_column, t_end, angle_index, capsize_angle, settings):
    """One point by solve_ivp: (status, event time, final state, dense solution or None)."""
    start = _start_outcome(rhs_python, 0.0, y0, p_column, angle_index, capsize_angle)
    if start is not None:
        return *start, None
    sol, stopped = _solve(rhs_python, p_column, (0.0, t_end), y0, _capsize_events(angle_index, capsize_angle),
                          settings, dense_output=True)
    if stopped is not None:
        return *stopped, sol.sol
    return COMPLETED, math.nan, sol.y[:, -1], sol.sol


def _reference_run_updated(rhs_python, update_python, y0, p_column, dt, total, angle_index, capsize_angle, settings):
    """One point by solve_ivp from step time to step time, ``update_python`` applied at each:
    (status, event time, final state, its updated states at step times or None)."""
    start = _start_outcome(rhs_python, 0.0, y0, p_column, angle_index, capsize_angle)
    if start is not None:
        return *start, None
    events = _capsize_events(angle_index, capsize_angle)
    states = np.full((total + 1, y0.size), np.nan)  # after each step; NaN from where the point stopped
    states[0] = y0

    def at_steps(times):
        """The updated states (n_state, len(times)) at ``times`` on the step grid (k dt)."""
        return states[np.rint(np.asarray(times) / dt).astype(np.int64)].T

    y = y0
    for k in range(1, total + 1):
        sol, stopped = _solve(rhs_python, p_column, ((k - 1) * dt, k * dt), y, events, settings, dense_output=False)
        if stopped is not None:
            return *stopped, at_steps
        y = np.asarray(update_python(k * dt, sol.y[:, -1], p_column), dtype=float)
        states[k] = y
        start = _start_outcome(rhs_python, k * dt, y, p_column, angle_index, capsize_angle)
        if start is not None:
            return *start, at_steps
    return COMPLETED, math.nan, y, at_steps
