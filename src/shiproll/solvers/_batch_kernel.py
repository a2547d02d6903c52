"""Compiled kernel: classical fixed-step RK4 over many points at once, with recorded outcomes.

The right-hand side reaches the kernel as a first-class function (a numba function pointer of
type ``RHS_TYPE``), so the kernel is compiled, and cached on disk, once for every model: a
dispatcher-typed argument would make numba recompile it in every process and grow its cache.
The one indirect call per RK stage per chunk costs nothing beside the chunk's work.

A second function of the same type, ``update(t, y, scratch, p)``, may change the state after every
accepted step (a discrete update: a controller sampled every n steps and its held output, monitor
rows whose window maxima the records then give); ``scratch`` is a buffer of the state's shape it may
use freely. Without one (``has_update`` 0) the kernel never calls it, and a run's arithmetic is that
of RK4 alone. The solver stays physics-free: what an update does is the model's.

Points live in columns (structure of arrays): the chunk's state is ``(n_state, m)`` and every
loop runs over the points innermost, so that LLVM vectorises across points. Plain arrays only.

A point that stops (capsized, failed, or settled: its quiet rows died out and its periodic rows
repeat their period) leaves the chunk: its outcome is written out at once and the columns of the
points still running are packed to the front of the chunk's buffers, in place (no allocation), so
that the right-hand side and the steps run over the running points only. Each point's arithmetic
stays its own whatever its column (the chunk and order tests of tests/test_batch.py), so packing
changes no bit of any point's result.
"""

import math

import numpy as np
from numba import njit, types

COMPLETED = 0
CAPSIZED = 1
FAILED = 2
SETTLED = 3

_VECTOR = types.float64[::1]
_MATRIX = types.float64[:, ::1]
RHS_SIGNATURE = types.void(_VECTOR, _MATRIX, _MATRIX, _MATRIX)  # rhs(t, y, dydt, p)
RHS_TYPE = types.FunctionType(RHS_SIGNATURE)  # also update(t, y, scratch, p), changing y in place

_KERNEL_SIGNATURE = types.void(
    RHS_TYPE,  # rhs
    RHS_TYPE,  # update
    types.int64,  # has_update (0: update is never called)
    _MATRIX,  # y0 (n_state, n_points)
    _MATRIX,  # p (n_params, n_points)
    _VECTOR,  # dt (n_points,) [s]
    _VECTOR,  # capsize_angle (n_points,) [rad]
    types.int64,  # angle_index
    types.int64,  # total steps
    types.int64,  # steps per period
    types.int64,  # steps per recording window
    types.int64,  # store_every (0: nothing stored)
    types.int64,  # chunk (points per chunk)
    types.int64,  # first chunk
    types.int64,  # last chunk (exclusive)
    types.int64[::1],  # quiet rows (none: no point stops settled)
    types.float64,  # quiet level
    types.int64,  # settle periods
    types.int64[::1],  # periodic rows
    _MATRIX,  # periodic tolerance (n_periodic, n_points)
    types.int64[::1],  # status out
    types.int64[::1],  # steps integrated out
    _VECTOR,  # event_time out
    _MATRIX,  # maxima out
    _MATRIX,  # minima out
    _MATRIX,  # previous_maxima out
    _MATRIX,  # previous_minima out
    _MATRIX,  # mean out
    _MATRIX,  # final out
    types.float64[:, :, ::1],  # samples out (n_samples, n_state, n_points)
)


@njit(cache=True, error_model="numpy")
def _crossing(start, end, slope_start, slope_end, dt, level):
    """Fraction of the step at which |angle| reaches ``level``, on the cubic Hermite interpolant
    of the step (Hairer, Nørsett & Wanner (1993) eq. II.6.7), found by bisection:
    u(theta) = (1 - theta) u0 + theta u1
               + theta (theta - 1) ((1 - 2 theta) (u1 - u0) + (theta - 1) dt f0 + theta dt f1),
    with |u0| < level <= |u1|; its error is O(dt^4), as the step's."""
    below, above = 0.0, 1.0
    for _ in range(52):  # to the float resolution of [0, 1]
        theta = 0.5 * (below + above)
        u = ((1.0 - theta) * start + theta * end
             + theta * (theta - 1.0) * ((1.0 - 2.0 * theta) * (end - start)
                                        + (theta - 1.0) * dt * slope_start + theta * dt * slope_end))
        if abs(u) >= level:
            above = theta
        else:
            below = theta
    return above


@njit(cache=True, error_model="numpy")
def _pack_rows(buffer, rows, width, kept, keep):
    """The (rows, width) row-major array in ``buffer`` made the (rows, kept) array of its columns
    ``keep[:kept]`` (increasing), in place: each element moves to a lower or the same position,
    read after every earlier write, so no element is overwritten before it is read."""
    for r in range(rows):
        for c in range(kept):
            buffer[r * kept + c] = buffer[r * width + keep[c]]


@njit(cache=True, error_model="numpy")
def _pack_columns(a, kept, keep):
    """Columns ``keep[:kept]`` (increasing) of ``a`` moved to its first ``kept`` columns, in place."""
    for r in range(a.shape[0]):
        for c in range(kept):
            a[r, c] = a[r, keep[c]]


@njit(cache=True, error_model="numpy")
def _pack(a, kept, keep):
    """Entries ``keep[:kept]`` (increasing) of ``a`` moved to its first ``kept``, in place."""
    for c in range(kept):
        a[c] = a[keep[c]]


@njit(cache=True, error_model="numpy")
def _store(samples, k, y, alive, point):
    """Sample ``k`` of the running points (a point that stopped keeps the NaN its samples start as)."""
    for s in range(y.shape[0]):
        for j in range(y.shape[1]):
            if alive[j]:
                samples[k, s, point[j]] = y[s, j]


@njit(cache=True, error_model="numpy")
def _stopped(g, code, event, steps, state, c, previous_done, prev_hi, prev_lo,
             status, steps_out, event_time, maxima, minima, previous_maxima, previous_minima, mean, final):
    """Outcome of point ``g`` (column ``c``) that capsized or failed: no record of the last window;
    the previous window's only if it ran through all of it."""
    status[g], steps_out[g], event_time[g] = code, steps, event
    for s in range(state.shape[0]):
        final[s, g] = state[s, c]
        maxima[s, g] = minima[s, g] = mean[s, g] = np.nan
        previous_maxima[s, g] = prev_hi[s, c] if previous_done else np.nan
        previous_minima[s, g] = prev_lo[s, c] if previous_done else np.nan


@njit(cache=True, error_model="numpy")
def _run_chunk(rhs, update, has_update, y0, p, dt_all, capsize_all, angle_index, total, period, window, store_every,
               quiet_rows, quiet_level, settle_periods, periodic_rows, tolerance_all, start, stop, status, steps_out,
               event_time, maxima, minima, previous_maxima, previous_minima, mean, final, samples):
    """Points start .. stop - 1 through every step (or until they stop); their outcomes written into
    the out arrays. With ``has_update``, ``update(t, y, k1, p)`` after every step (t = step dt)
    changes the running points' state before that step's records, samples and early-stop checks."""
    m = stop - start
    n_state, n_par, n_periodic = y0.shape[0], p.shape[0], periodic_rows.shape[0]
    early = quiet_rows.shape[0] > 0
    # the running points' columns 0 .. mc - 1; point[c] is the point in column c
    point = np.arange(start, stop)
    state_buffer, trial_buffer = np.empty(n_state * m), np.empty(n_state * m)
    par_buffer = np.empty(n_par * m)
    k1_buffer, k2_buffer = np.empty(n_state * m), np.empty(n_state * m)
    k3_buffer, k4_buffer = np.empty(n_state * m), np.empty(n_state * m)
    y = state_buffer.reshape((n_state, m))
    par = par_buffer.reshape((n_par, m))
    for s in range(n_state):
        for j in range(m):
            y[s, j] = y0[s, start + j]
    for r in range(n_par):
        for j in range(m):
            par[r, j] = p[r, start + j]
    trial = trial_buffer.reshape((n_state, m))
    k1, k2 = k1_buffer.reshape((n_state, m)), k2_buffer.reshape((n_state, m))
    k3, k4 = k3_buffer.reshape((n_state, m)), k4_buffer.reshape((n_state, m))
    dt = dt_all[start:stop].copy()
    half = 0.5 * dt
    sixth = dt / 6.0
    cap = capsize_all[start:stop].copy()
    tolerance = np.empty((n_periodic, m))
    for i in range(n_periodic):
        for j in range(m):
            tolerance[i, j] = tolerance_all[i, start + j]
    clock = np.empty(m)
    t = clock[:m]
    poison = np.empty(m)  # 0 while a trial state is finite, NaN once it is not
    hi = np.full((n_state, m), -np.inf)
    lo = np.full((n_state, m), np.inf)
    prev_hi = np.full((n_state, m), -np.inf)
    prev_lo = np.full((n_state, m), np.inf)
    total_sum = np.zeros((n_state, m))
    # early stop: extremes and sums of the period running, of the last whole one and of the one before
    period_hi = np.full((n_state, m), -np.inf)
    period_lo = np.full((n_state, m), np.inf)
    period_sum = np.zeros((n_state, m))
    last_hi = np.full((n_state, m), -np.inf)
    last_lo = np.full((n_state, m), np.inf)
    last_sum = np.zeros((n_state, m))
    before_hi = np.full((n_state, m), -np.inf)
    before_lo = np.full((n_state, m), np.inf)
    boundary = np.empty((n_periodic, m))  # the periodic rows at the last period's end
    for i in range(n_periodic):
        for j in range(m):
            boundary[i, j] = y[periodic_rows[i], j]
    settled_for = np.zeros(m, dtype=np.int64)  # whole periods running with the point settled
    alive = np.ones(m, dtype=np.bool_)
    keep = np.empty(m, dtype=np.int64)
    if store_every > 0:
        for k in range(samples.shape[0]):
            for s in range(n_state):
                for j in range(start, stop):
                    samples[k, s, j] = np.nan  # a stopped point's history ends where it stopped
    previous_from = total - 2 * window  # records use the states after steps previous_from+1 ..
    last_from = total - window
    mc = m
    stopping = 0
    for j in range(m):
        finite = True
        for s in range(n_state):
            finite = finite and math.isfinite(y[s, j])
        if not finite or abs(y[angle_index, j]) >= cap[j]:
            _stopped(point[j], FAILED if not finite else CAPSIZED, 0.0, 0, y, j, False, prev_hi, prev_lo,
                     status, steps_out, event_time, maxima, minima, previous_maxima, previous_minima, mean, final)
            alive[j] = False
            stopping += 1
    if store_every > 0:
        _store(samples, 0, y, alive, point)
    for step in range(1, total + 1):
        if stopping > 0:
            # pack the running points to the front and narrow every array the steps use
            kept = 0
            for j in range(mc):
                if alive[j]:
                    keep[kept] = j
                    kept += 1
            _pack_rows(state_buffer, n_state, mc, kept, keep)
            _pack_rows(par_buffer, n_par, mc, kept, keep)
            for a in (hi, lo, prev_hi, prev_lo, total_sum, period_hi, period_lo, period_sum, last_hi, last_lo,
                      last_sum, before_hi, before_lo, boundary, tolerance):
                _pack_columns(a, kept, keep)
            for v in (dt, half, sixth, cap):
                _pack(v, kept, keep)
            _pack(point, kept, keep)
            _pack(settled_for, kept, keep)
            mc = kept
            for j in range(mc):
                alive[j] = True
            y = state_buffer[:n_state * mc].reshape((n_state, mc))
            trial = trial_buffer[:n_state * mc].reshape((n_state, mc))
            par = par_buffer[:n_par * mc].reshape((n_par, mc))
            k1, k2 = k1_buffer[:n_state * mc].reshape((n_state, mc)), k2_buffer[:n_state * mc].reshape((n_state, mc))
            k3, k4 = k3_buffer[:n_state * mc].reshape((n_state, mc)), k4_buffer[:n_state * mc].reshape((n_state, mc))
            t = clock[:mc]
            stopping = 0
        if mc == 0:
            break
        # classical RK4 (Hairer, Nørsett & Wanner (1993) Table II.1.2, left)
        for j in range(mc):
            t[j] = (step - 1) * dt[j]
        rhs(t, y, k1, par)
        for s in range(n_state):
            for j in range(mc):
                trial[s, j] = y[s, j] + half[j] * k1[s, j]
        for j in range(mc):
            t[j] += half[j]
        rhs(t, trial, k2, par)
        for s in range(n_state):
            for j in range(mc):
                trial[s, j] = y[s, j] + half[j] * k2[s, j]
        rhs(t, trial, k3, par)
        for s in range(n_state):
            for j in range(mc):
                trial[s, j] = y[s, j] + dt[j] * k3[s, j]
        for j in range(mc):
            t[j] = step * dt[j]
        rhs(t, trial, k4, par)
        for j in range(mc):
            poison[j] = 0.0
        for s in range(n_state):
            for j in range(mc):
                trial[s, j] = y[s, j] + sixth[j] * (k1[s, j] + 2.0 * (k2[s, j] + k3[s, j]) + k4[s, j])
                poison[j] += 0.0 * trial[s, j]  # inf * 0 and NaN * 0 are NaN
        # branch-free count of the points that stop at this step, so the common step vectorises
        n_stopping = 0
        for j in range(mc):
            n_stopping += (poison[j] != 0.0) | (abs(trial[angle_index, j]) >= cap[j])
        if n_stopping > 0:
            rhs(t, trial, k2, par)  # slope at the end of the step, for the crossing time
            for j in range(mc):
                if poison[j] != 0.0:
                    # the last finite state stays as the final one
                    _stopped(point[j], FAILED, t[j], step, y, j, step > last_from, prev_hi, prev_lo, status,
                             steps_out, event_time, maxima, minima, previous_maxima, previous_minima, mean, final)
                elif abs(trial[angle_index, j]) >= cap[j]:
                    fraction = _crossing(y[angle_index, j], trial[angle_index, j], k1[angle_index, j],
                                         k2[angle_index, j], dt[j], cap[j])
                    _stopped(point[j], CAPSIZED, (step - 1 + fraction) * dt[j], step, trial, j, step > last_from,
                             prev_hi, prev_lo, status, steps_out, event_time, maxima, minima, previous_maxima,
                             previous_minima, mean, final)
                else:
                    continue
                alive[j] = False
                stopping += 1
        # the trial becomes the state (no copy); a point that stopped here is packed away before the
        # next step: its records and samples from here on are not written
        y, trial = trial, y
        state_buffer, trial_buffer = trial_buffer, state_buffer
        if has_update != 0:
            for j in range(mc):
                t[j] = step * dt[j]
            # k1 is free until the next step's first stage: the update's scratch; a point it makes
            # non-finite fails at the next step
            update(t, y, k1, par)
        if previous_from < step <= last_from:
            for s in range(n_state):
                for j in range(mc):
                    prev_hi[s, j] = max(prev_hi[s, j], y[s, j])
                    prev_lo[s, j] = min(prev_lo[s, j], y[s, j])
        elif step > last_from:
            for s in range(n_state):
                for j in range(mc):
                    hi[s, j] = max(hi[s, j], y[s, j])
                    lo[s, j] = min(lo[s, j], y[s, j])
                    total_sum[s, j] += y[s, j]
        if store_every > 0 and step % store_every == 0:
            _store(samples, step // store_every, y, alive, point)
        if early:
            for s in range(n_state):
                for j in range(mc):
                    period_hi[s, j] = max(period_hi[s, j], y[s, j])
                    period_lo[s, j] = min(period_lo[s, j], y[s, j])
                    period_sum[s, j] += y[s, j]
            if step % period == 0:
                stopping += _period_end(y, step, period, quiet_rows, quiet_level, settle_periods, periodic_rows,
                                        tolerance, boundary, settled_for, alive, point, dt, period_hi, period_lo,
                                        period_sum, last_hi, last_lo, last_sum, before_hi, before_lo, status,
                                        steps_out, event_time, maxima, minima, previous_maxima, previous_minima,
                                        mean, final)
    for j in range(mc):
        if not alive[j]:  # stopped on the last step, not packed away yet
            continue
        g = point[j]
        status[g], steps_out[g], event_time[g] = COMPLETED, total, np.nan
        previous_done = total > last_from
        for s in range(n_state):
            final[s, g] = y[s, j]
            maxima[s, g] = hi[s, j]
            minima[s, g] = lo[s, j]
            mean[s, g] = total_sum[s, j] / window
            previous_maxima[s, g] = prev_hi[s, j] if previous_done else np.nan
            previous_minima[s, g] = prev_lo[s, j] if previous_done else np.nan


@njit(cache=True, error_model="numpy")
def _period_end(y, step, period, quiet_rows, quiet_level, settle_periods, periodic_rows, tolerance, boundary,
                settled_for, alive, point, dt, period_hi, period_lo, period_sum, last_hi, last_lo, last_sum,
                before_hi, before_lo, status, steps_out, event_time, maxima, minima, previous_maxima, previous_minima,
                mean, final):
    """At the end of a whole period: count the periods each running point has been settled (every
    quiet row below ``quiet_level`` in magnitude at every step of the period, every periodic row
    within its tolerance of its value one period before), stop those settled ``settle_periods``
    periods running (``SETTLED``, records of their last two periods: the periodic rows repeat by
    then), and start the next period's records. Returns how many stopped."""
    n_state = y.shape[0]
    stopped = 0
    for j in range(y.shape[1]):
        if not alive[j]:
            continue
        quiet = True
        for q in quiet_rows:
            quiet = quiet and max(period_hi[q, j], -period_lo[q, j]) < quiet_level
        repeats = True
        for i in range(periodic_rows.shape[0]):
            r = periodic_rows[i]
            repeats = repeats and abs(y[r, j] - boundary[i, j]) <= tolerance[i, j]
            boundary[i, j] = y[r, j]
        settled_for[j] = settled_for[j] + 1 if quiet and repeats else 0
        for s in range(n_state):
            before_hi[s, j], before_lo[s, j] = last_hi[s, j], last_lo[s, j]
            last_hi[s, j], last_lo[s, j], last_sum[s, j] = period_hi[s, j], period_lo[s, j], period_sum[s, j]
            period_hi[s, j], period_lo[s, j], period_sum[s, j] = -np.inf, np.inf, 0.0
        if settled_for[j] >= settle_periods:
            g = point[j]
            status[g], steps_out[g], event_time[g] = SETTLED, step, step * dt[j]
            for s in range(n_state):
                final[s, g] = y[s, j]
                maxima[s, g], minima[s, g], mean[s, g] = last_hi[s, j], last_lo[s, j], last_sum[s, j] / period
                previous_maxima[s, g], previous_minima[s, g] = before_hi[s, j], before_lo[s, j]
            alive[j] = False
            stopped += 1
    return stopped


@njit(_KERNEL_SIGNATURE, cache=True, nogil=True, error_model="numpy")
def integrate_chunks(rhs, update, has_update, y0, p, dt, capsize_angle, angle_index, total, period, window,
                     store_every, chunk, first, last, quiet_rows, quiet_level, settle_periods, periodic_rows,
                     tolerance, status, steps, event_time, maxima, minima, previous_maxima, previous_minima, mean,
                     final, samples):
    """RK4 over the points of chunks ``first .. last - 1`` (of ``chunk`` points each); writes their
    outcomes into the out arrays. It releases the GIL, so that threads run disjoint chunk ranges in
    parallel (``solvers.batch``): one serial kernel to compile, not a parallel one beside it.
    ``update`` (called only where ``has_update`` != 0) changes the state after every step."""
    n = y0.shape[1]
    for c in range(first, last):
        _run_chunk(rhs, update, has_update, y0, p, dt, capsize_angle, angle_index, total, period, window,
                   store_every, quiet_rows, quiet_level, settle_periods, periodic_rows, tolerance, c * chunk,
                   min(n, (c + 1) * chunk), status, steps, event_time, maxima, minima, previous_maxima,
                   previous_minima, mean, final, samples)


@njit(RHS_SIGNATURE, cache=True, error_model="numpy")
def no_update(t, y, scratch, p):
    """The update of a run without one (``has_update`` 0: never called)."""
