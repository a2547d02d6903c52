"""Compiled kernel: monodromy matrices of the damped Hill equation, batched over many points.

The equation, in a parametric phase ``s`` of period ``2 pi``, is

    y'' + c y' + (p + r cos s) y = 0,

which covers both the canonical Mathieu form of Conceição & Neves eq. 8 and the ship form
phi'' + 2 zeta w4 phi' + w4^2 (1 + h cos we t) phi = 0 (see ``shiproll.models.mathieu``).

Integration is by Gragg's modified midpoint rule with Richardson (Bulirsch-Stoer) extrapolation
in h^2 on fixed segments: for a smooth linear system this reaches near machine precision with a
few hundred right-hand-side evaluations per period, and it needs no step-size control, so all
points of a grid run the same short loop. Plain arrays only: no xarray, no Python objects.
"""

import math

import numpy as np
from numba import njit

TWO_PI = 2.0 * math.pi


@njit(cache=True, inline="always")
def _rhs(s, c, p, r, z, out):
    # z holds two fundamental solutions side by side: (y1, v1, y2, v2)
    k = p + r * math.cos(s)
    out[0] = z[1]
    out[1] = -c * z[1] - k * z[0]
    out[2] = z[3]
    out[3] = -c * z[3] - k * z[2]


@njit(cache=True)
def _midpoint(s0, big_h, n, c, p, r, y, out, z0, z1, f):
    """Gragg's modified midpoint rule over [s0, s0 + big_h] with n substeps."""
    h = big_h / n
    for i in range(4):
        z0[i] = y[i]
    _rhs(s0, c, p, r, z0, f)
    for i in range(4):
        z1[i] = z0[i] + h * f[i]
    for m in range(1, n):
        _rhs(s0 + m * h, c, p, r, z1, f)
        for i in range(4):
            tmp = z0[i] + 2.0 * h * f[i]
            z0[i] = z1[i]
            z1[i] = tmp
    _rhs(s0 + big_h, c, p, r, z1, f)
    for i in range(4):
        out[i] = 0.5 * (z1[i] + z0[i] + h * f[i])


@njit(cache=True)
def _segments_needed(c, p, r, phase_per_segment):
    # local oscillation rate bound in s-units: sqrt(|p| + |r|) plus the damping rate
    rate = math.sqrt(abs(p) + abs(r)) + abs(c)
    n = int(math.ceil(TWO_PI * rate / phase_per_segment))
    return max(n, 4)


@njit(cache=True)
def _monodromy_one(c, p, r, levels, phase_per_segment, out):
    n_seg = _segments_needed(c, p, r, phase_per_segment)
    big_h = TWO_PI / n_seg
    y = np.empty(4)
    y[0] = 1.0
    y[1] = 0.0
    y[2] = 0.0
    y[3] = 1.0
    table = np.empty((levels, 4))
    z0 = np.empty(4)
    z1 = np.empty(4)
    f = np.empty(4)
    res = np.empty(4)
    for seg in range(n_seg):
        s0 = seg * big_h
        for j in range(levels):
            n_j = 2 * (j + 1)
            _midpoint(s0, big_h, n_j, c, p, r, y, res, z0, z1, f)
            for i in range(4):
                table[j, i] = res[i]
            # Neville extrapolation towards h -> 0 in powers of h^2
            for k in range(j - 1, -1, -1):
                ratio = (n_j / (2.0 * (k + 1))) ** 2
                for i in range(4):
                    table[k, i] = table[k + 1, i] + (table[k + 1, i] - table[k, i]) / (ratio - 1.0)
        for i in range(4):
            y[i] = table[0, i]
    out[0, 0] = y[0]
    out[1, 0] = y[1]
    out[0, 1] = y[2]
    out[1, 1] = y[3]


@njit(cache=True, nogil=True)
def hill_monodromy(c, p, r, levels, phase_per_segment, out):
    """Monodromy matrices over one period 2 pi for each (c[i], p[i], r[i]), into ``out``.

    Parameters
    ----------
    c, p, r : 1-D float arrays of equal length
        Damping, mean stiffness and stiffness modulation in s-units.
    levels : int
        Extrapolation levels (substep sequence 2, 4, ..., 2*levels); order about 2*levels.
    phase_per_segment : float
        Oscillation phase [rad] allowed per extrapolation segment (smaller is more accurate).
    out : (n, 2, 2) array
        Column j of out[i] becomes the state (y, y') after one period from the j-th unit state.
        Threads run the kernel on blocks of points (``shiproll.threads``).
    """
    for i in range(c.shape[0]):
        _monodromy_one(c[i], p[i], r[i], levels, phase_per_segment, out[i])
