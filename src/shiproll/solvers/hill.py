"""Floquet multipliers of the damped Hill equation y'' + c y' + (p + r cos s) y = 0 (period 2 pi).

Thin array wrappers over the compiled kernel in ``_hill_kernel``; ``shiproll.solvers.floquet``
holds the general (any model, scipy) reference path that the tests compare these against.
"""

from dataclasses import dataclass

import numpy as np

from shiproll.errors import ShiprollInputError
from shiproll.solvers._hill_kernel import hill_monodromy
from shiproll.threads import on_threads

BLOCK = 64  # points per block on a thread: a handful of points (root finding) stay on this thread


@dataclass(frozen=True)
class HillSettings:
    """Accuracy of the kernel: extrapolation levels and phase [rad] per segment.

    The default reaches about 1e-13 relative error in the monodromy matrix against DOP853 at
    rtol 1e-13 over the tested range (tests/test_hill_kernel.py).
    """

    levels: int = 6
    phase_per_segment: float = 0.5


DEFAULT_SETTINGS = HillSettings()


MAX_SEGMENTS = 10_000  # per period: a ship's equation needs about 50; a damping ratio of 1e9 would need 1e10


def monodromy(c, p, r, settings: HillSettings = DEFAULT_SETTINGS) -> np.ndarray:
    """Monodromy matrices, shape ``broadcast(c, p, r).shape + (2, 2)``; NaN where any input is NaN.

    The kernel's segments per period grow with sqrt(|p| + |r|) + |c|; coefficients that would need
    more than :data:`MAX_SEGMENTS` (a damping ratio, GM variation or frequency ratio far beyond any
    ship's, which would run for hours) are a :class:`ShiprollInputError`.
    """
    c, p, r = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (c, p, r)))
    shape = c.shape
    flat = [np.ascontiguousarray(x.ravel()) for x in (c, p, r)]
    valid = np.isfinite(flat[0]) & np.isfinite(flat[1]) & np.isfinite(flat[2])
    # the kernel's _segments_needed, before it runs
    segments = 2 * np.pi * (np.sqrt(np.abs(flat[1]) + np.abs(flat[2])) + np.abs(flat[0])) / settings.phase_per_segment
    if np.any(segments[valid] > MAX_SEGMENTS):
        i = np.flatnonzero(valid & (segments > MAX_SEGMENTS))[0]
        raise ShiprollInputError(
            f"the Mathieu equation y'' + c y' + (p + r cos s) y = 0 at c = {flat[0][i]:.4g}, p = {flat[1][i]:.4g}, "
            f"r = {flat[2][i]:.4g} needs {segments[i]:.3g} integration segments per period (at most {MAX_SEGMENTS}): "
            "a damping ratio, GM variation or frequency ratio far beyond any ship's")
    out = np.full((flat[0].size, 2, 2), np.nan)
    if valid.any():
        c, p, r = (np.ascontiguousarray(x[valid]) for x in flat)
        found = np.empty((c.size, 2, 2))
        on_threads(lambda a, b: hill_monodromy(c[a:b], p[a:b], r[a:b], settings.levels, settings.phase_per_segment,
                                               found[a:b]), c.size, BLOCK)
        out[valid] = found
    return out.reshape(shape + (2, 2))


def multipliers_2x2(matrices: np.ndarray) -> np.ndarray:
    """Both eigenvalues of each 2x2 matrix (complex), largest modulus first."""
    trace = matrices[..., 0, 0] + matrices[..., 1, 1]
    det = matrices[..., 0, 0] * matrices[..., 1, 1] - matrices[..., 0, 1] * matrices[..., 1, 0]
    root = np.sqrt((trace**2 - 4.0 * det).astype(complex))
    mu1 = 0.5 * (trace + root)
    mu2 = 0.5 * (trace - root)
    swap = np.abs(mu2) > np.abs(mu1)
    return np.stack([np.where(swap, mu2, mu1), np.where(swap, mu1, mu2)], axis=-1)


def largest_multiplier(c, p, r, settings: HillSettings = DEFAULT_SETTINGS) -> np.ndarray:
    """Largest Floquet multiplier modulus |mu|max over one period: > 1 means unstable."""
    return np.abs(multipliers_2x2(monodromy(c, p, r, settings))[..., 0])
