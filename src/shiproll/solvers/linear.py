"""Stability of linear time-invariant systems: eigen-analysis and the Routh-Hurwitz criterion."""

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ModalAnalysis:
    """Eigenvalues of x' = S x with what a naval architect reads off them.

    Attributes
    ----------
    eigenvalues : complex (N,)
        Sorted by decreasing real part (least stable first).
    eigenvectors : complex (N, N)
        Columns match ``eigenvalues``.
    natural_frequencies : (N,) [rad/s]
        |lambda| (undamped natural frequency of each mode).
    damped_frequencies : (N,) [rad/s]
        |Im lambda|.
    damping_ratios : (N,)
        -Re lambda / |lambda| (NaN for a zero root).
    """

    eigenvalues: np.ndarray
    eigenvectors: np.ndarray
    natural_frequencies: np.ndarray
    damped_frequencies: np.ndarray
    damping_ratios: np.ndarray

    @property
    def stable(self) -> bool:
        """Asymptotically stable: every real part strictly negative."""
        return bool(np.all(self.eigenvalues.real < 0))


def modal_analysis(system_matrix: np.ndarray) -> ModalAnalysis:
    values, vectors = np.linalg.eig(system_matrix)
    order = np.argsort(-values.real, kind="stable")
    values, vectors = values[order], vectors[:, order]
    magnitude = np.abs(values)
    with np.errstate(invalid="ignore", divide="ignore"):
        ratios = np.where(magnitude > 0, -values.real / magnitude, np.nan)
    return ModalAnalysis(values, vectors, magnitude, np.abs(values.imag), ratios)


def hurwitz_determinants(coefficients) -> np.ndarray:
    """Leading principal minors Delta_1 ... Delta_N of the Hurwitz matrix of a0 s^N + ... + a_N.

    The Hurwitz matrix has H[i, j] = a_{2 j - i} (1-based indices, a_k = 0 outside 0..N).
    """
    a = np.asarray(coefficients, dtype=float)
    if a[0] < 0:
        a = -a
    n = a.size - 1
    h = np.zeros((n, n))
    for i in range(1, n + 1):
        for j in range(1, n + 1):
            k = 2 * j - i
            if 0 <= k <= n:
                h[i - 1, j - 1] = a[k]
    return np.array([np.linalg.det(h[:k, :k]) for k in range(1, n + 1)])


def routh_hurwitz_stable(coefficients) -> bool:
    """All roots in the open left half-plane iff a0 > 0 and every Hurwitz determinant > 0."""
    a = np.asarray(coefficients, dtype=float)
    if a[0] < 0:
        a = -a
    return bool(a[0] > 0 and np.all(hurwitz_determinants(a) > 0))
