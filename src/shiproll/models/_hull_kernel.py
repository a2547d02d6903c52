"""Compiled kernel: immersed area and centroid of every section polygon below an inclined water
line y sin(phi) + z cos(phi) = level_i (Sutherland-Hodgman clip of one half-plane + shoelace).
Plain arrays only; ``shiproll.models.hydrostatics`` keeps the pure-Python reference."""

import numpy as np
from numba import njit


@njit(cache=True)
def clipped_sections(py, pz, starts, counts, levels, s, c):
    """Area, centroid y and z of each section below its level.

    py, pz : concatenated polygon vertices; section i is py[starts[i] : starts[i] + counts[i]].
    """
    n_sec = starts.shape[0]
    area = np.zeros(n_sec)
    cy = np.zeros(n_sec)
    cz = np.zeros(n_sec)
    buf_y = np.empty(2 * py.shape[0] + 4)
    buf_z = np.empty(2 * py.shape[0] + 4)
    for k in range(n_sec):
        start, count, level = starts[k], counts[k], levels[k]
        m = 0
        for i in range(count):
            j = start + i
            jn = start + (i + 1) % count
            yp, zp, yq, zq = py[j], pz[j], py[jn], pz[jn]
            sp = yp * s + zp * c - level
            sq = yq * s + zq * c - level
            if sp <= 0.0:
                buf_y[m] = yp
                buf_z[m] = zp
                m += 1
            if (sp < 0.0 < sq) or (sq < 0.0 < sp):
                f = sp / (sp - sq)
                buf_y[m] = yp + (yq - yp) * f
                buf_z[m] = zp + (zq - zp) * f
                m += 1
        if m < 3:
            continue
        a2 = 0.0
        sy = 0.0
        sz = 0.0
        for i in range(m):
            i1 = (i + 1) % m
            cross = buf_y[i] * buf_z[i1] - buf_y[i1] * buf_z[i]
            a2 += cross
            sy += (buf_y[i] + buf_y[i1]) * cross
            sz += (buf_z[i] + buf_z[i1]) * cross
        if abs(a2) < 1e-300:
            continue
        area[k] = abs(0.5 * a2)
        cy[k] = sy / (3.0 * a2)
        cz[k] = sz / (3.0 * a2)
    return area, cy, cz
