"""Largest roll angle of the 1-DOF roll on a wave (``shiproll.models.wave_gz_roll``), batched over
cases: fixed-step RK4 in a compiled kernel, and the plain scipy reference (DOP853) it is tested
against.
"""

import math

import numpy as np
from numba import njit
from scipy.integrate import solve_ivp

from shiproll.models.wave_gz_roll import gz_on_wave, roll_rhs
from shiproll.threads import on_threads


def largest_roll_batch(tables, heel_step, table_of, xi_rate, inertia, b1, b2, b3, weight, phi0, dt, steps):
    """Largest |phi| [rad] over each case's record and whether it capsized (left the GZ table).

    tables : (n_tables, rows, n_heel) crest harmonics on the heel grid of step ``heel_step`` [rad];
    table_of : (n,) which table each case uses; xi_rate : (n,) d xi / dt [rad/s]; inertia, b1, b2,
    b3, weight : the roll equation's coefficients (scalars); phi0 : initial heel [rad] (zero rate);
    dt : (n,) step [s]; steps : (n,) number of steps. The cases run on threads (``shiproll.threads``).
    """
    n = np.asarray(table_of).size
    largest = np.zeros(n)
    capsized = np.zeros(n, dtype=np.bool_)
    on_threads(lambda a, b: _largest_roll_cases(tables, heel_step, table_of[a:b], xi_rate[a:b], inertia, b1, b2, b3,
                                                weight, phi0, dt[a:b], steps[a:b], largest[a:b], capsized[a:b]), n, 1)
    return largest, capsized


@njit(cache=True, nogil=True)
def _largest_roll_cases(tables, heel_step, table_of, xi_rate, inertia, b1, b2, b3, weight, phi0, dt, steps, largest,
                        capsized):
    """:func:`largest_roll_batch`'s cases, into ``largest`` and ``capsized``."""
    for c in range(table_of.size):
        table = tables[table_of[c]]
        h = dt[c]
        w = xi_rate[c]
        phi, rate, t = phi0, 0.0, 0.0
        peak = abs(phi0)
        for _ in range(steps[c]):
            k1p, k1r = roll_rhs(table, heel_step, w, inertia, b1, b2, b3, weight, t, phi, rate)
            k2p, k2r = roll_rhs(table, heel_step, w, inertia, b1, b2, b3, weight, t + 0.5 * h,
                                phi + 0.5 * h * k1p, rate + 0.5 * h * k1r)
            k3p, k3r = roll_rhs(table, heel_step, w, inertia, b1, b2, b3, weight, t + 0.5 * h,
                                phi + 0.5 * h * k2p, rate + 0.5 * h * k2r)
            k4p, k4r = roll_rhs(table, heel_step, w, inertia, b1, b2, b3, weight, t + h, phi + h * k3p, rate + h * k3r)
            phi += h / 6.0 * (k1p + 2.0 * k2p + 2.0 * k3p + k4p)
            rate += h / 6.0 * (k1r + 2.0 * k2r + 2.0 * k3r + k4r)
            t += h
            if not math.isfinite(phi) or not math.isfinite(rate):
                capsized[c] = True
                break
            if abs(phi) > peak:
                peak = abs(phi)
        largest[c] = math.inf if capsized[c] else peak


def largest_roll_reference(table, heel_step, xi_rate, inertia, b1, b2, b3, weight, phi0, duration,
                           rtol=1e-10, atol=1e-12):
    """The same for one case by scipy's DOP853, the largest |phi| from a dense output sampled at
    1000 points per encounter period; inf if the roll leaves the table. The roll equation is written
    out here again (only GZ's interpolation is shared), so that the two paths check each other."""
    heel_max = heel_step * (table.shape[1] - 1)

    def rhs(t, y):
        phi, rate = y
        moment = b1 * rate + b2 * rate * abs(rate) + b3 * rate**3 + weight * gz_on_wave(table, heel_step, phi, xi_rate * t)
        return [rate, -moment / inertia]

    def leaves(t, y):
        return heel_max - abs(y[0])

    leaves.terminal = True
    sol = solve_ivp(rhs, (0.0, duration), [phi0, 0.0], method="DOP853", rtol=rtol, atol=atol, dense_output=True,
                    events=leaves)
    if sol.t_events[0].size:
        return math.inf
    period = 2 * math.pi / abs(xi_rate) if xi_rate else duration
    t = np.linspace(0.0, sol.t[-1], max(2, int(1000 * sol.t[-1] / period)))
    return float(np.max(np.abs(sol.sol(t)[0])))
