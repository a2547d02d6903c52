"""Compiled kernel: the free-decay equation x'' + p1 x' + p2 x'|x'| + p3 x'^3 + w^2 x = 0 by
classical RK4 on a uniform output grid (``substeps`` steps between outputs). Plain arrays only."""

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def _acc(x, v, w2, p1, p2, p3):
    return -p1 * v - p2 * v * abs(v) - p3 * v * v * v - w2 * x


@njit(cache=True)
def decay_response(t0, dt, n, x0, v0, w, p1, p2, p3, substeps):
    """x at t0 + k dt, k = 0 .. n-1, from x(t0) = x0, x'(t0) = v0."""
    out = np.empty(n)
    h = dt / substeps
    w2 = w * w
    x, v = x0, v0
    out[0] = x
    for k in range(1, n):
        for _ in range(substeps):
            a1 = _acc(x, v, w2, p1, p2, p3)
            x2, v2 = x + 0.5 * h * v, v + 0.5 * h * a1
            a2 = _acc(x2, v2, w2, p1, p2, p3)
            x3, v3 = x + 0.5 * h * v2, v + 0.5 * h * a2
            a3 = _acc(x3, v3, w2, p1, p2, p3)
            x4, v4 = x + h * v3, v + h * a3
            a4 = _acc(x4, v4, w2, p1, p2, p3)
            x += h * (v + 2.0 * v2 + 2.0 * v3 + v4) / 6.0
            v += h * (a1 + 2.0 * a2 + 2.0 * a3 + a4) / 6.0
        out[k] = x
    return out
