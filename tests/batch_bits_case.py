"""The batch whose outcomes tests/data/batch_bits_before_update.npz stores, as computed by the batched
integrator before it took a discrete update (tests/test_batch_update.py checks that a run without one
still gives those bits).

The right-hand side is polynomial (no libm call, whose last bit may differ between platforms): a
softening roll, phi'' + 2 zeta w0 phi' + w0^2 (1 + h s) (phi + c3 phi^3) = f c, under a wave
s = cos(omega t), c = sin(omega t) carried as the harmonic oscillator s' = -omega c, c' = omega s
(Conceição & Neves eq. 7 and 11 with C5 = 0, the wave made a state).
"""

import numpy as np
from numba import njit

from shiproll.solvers.batch import EarlyStop, integrate_batch


@njit(cache=True)
def wave_roll_rhs(t, y, dydt, p):
    """Rows (phi, phi', s, c); p rows (zeta, w0, h, c3, f, omega)."""
    for j in range(t.shape[0]):
        zeta, w0, h, c3, f, omega = p[0, j], p[1, j], p[2, j], p[3, j], p[4, j], p[5, j]
        phi = y[0, j]
        dydt[0, j] = y[1, j]
        dydt[1, j] = (-2.0 * zeta * w0 * y[1, j] - w0 * w0 * (1.0 + h * y[2, j]) * (phi + c3 * phi * phi * phi)
                      + f * y[3, j])
        dydt[2, j] = -omega * y[3, j]
        dydt[3, j] = omega * y[2, j]


def wave_roll_batch(n=60, draw=19):
    """Points that capsize, complete, settle (no forcing, small h) and one that overflows."""
    rng = np.random.default_rng(draw)
    w0 = rng.uniform(0.4, 0.8, n)
    omega = w0 * rng.uniform(0.5, 2.2, n)
    forcing = np.where(np.arange(n) % 3 == 0, 0.0, rng.uniform(0.02, 0.25, n) * w0**2)
    h = np.where(forcing == 0.0, rng.uniform(0.0, 0.05, n), rng.uniform(0.1, 0.6, n))
    c3 = rng.uniform(-1.5, -0.5, n)
    y0 = np.vstack([rng.uniform(-0.1, 0.1, n), rng.uniform(-0.05, 0.05, n), np.ones(n), np.zeros(n)])
    c3[7], y0[0, 7] = 1e200, 0.5  # its restoring overflows in the first step: FAILED
    return y0, np.vstack([rng.uniform(0.02, 0.08, n), w0, h, c3, forcing, omega]), omega


RUNS = {
    "samples": dict(store_every=20),
    "early": dict(early_stop=EarlyStop(quiet_rows=(0, 1), quiet_level=2e-3, periods=2, periodic_rows=(2, 3),
                                       tolerance=1e-2)),
}
FIELDS = ("status", "event_time", "maxima", "minima", "previous_maxima", "previous_minima", "mean", "final",
          "steps", "samples")


def run(name, **extra):
    y0, p, omega = wave_roll_batch()
    return integrate_batch(wave_roll_rhs, y0, p, omega, angle_index=0, capsize_angle=1.3, steps_per_period=32,
                           periods=40, record_periods=5, chunk=16, **RUNS[name], **extra)


def outcomes():
    """Every run's fields, keyed 'run.field' (None fields left out)."""
    stored = {}
    for name in RUNS:
        result = run(name)
        for field in FIELDS:
            if getattr(result, field) is not None:
                stored[f"{name}.{field}"] = getattr(result, field)
    return stored
