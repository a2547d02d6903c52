"""Radiation in the time domain: Cummins' equation, the retardation kernel, the infinite-frequency
added mass, and a small state-space system fitted to the kernel's frequency response
(docs/theory.md section 14.7).

Cummins (1962) writes the radiation force of a floating body as

    (M + A_inf) x'' + int_0^t K(t - tau) x'(tau) dtau + ... = F(t),

with the retardation kernel K(t) = (2/pi) int_0^inf B(w) cos(w t) dw and A_inf the added mass at
infinite frequency; Ogilvie (1964) relates them to the frequency-domain coefficients,
A(w) = A_inf - (1/w) int_0^inf K(t) sin(w t) dt, and K's frequency response is

    K(jw) = int_0^inf K(t) exp(-j w t) dt = B(w) + j w (A(w) - A_inf).

For a compiled integrator the convolution is replaced by xi' = Ar xi + Br x', mu = Cr xi, whose
transfer function P(s)/Q(s) is fitted to K(jw) by linearised least squares with Sanathanan-Koerner
iterations (Perez & Fossen 2008, 2009): P(0) = 0 (K(j0) = 0), relative degree >= 1 (K(t) finite at
t = 0), Q stable.

Conventions (stated once). Frequencies w [rad/s] as in ``shiproll.descriptions.hydrodynamics``; one
entry (i, j) of the tables at a time, the force in dof i due to the velocity of dof j; entries named
by the naval dof numbers 3 heave, 4 roll, 5 pitch. Units are the entry's: B [kg/s, kg m/s,
kg m^2/s], A [kg, kg m, kg m^2], K(t) [B's units per second].

References: Cummins, W. E. (1962), The impulse response function and ship motions, Schiffstechnik 9,
101-109. Ogilvie, T. F. (1964), Recent progress toward the understanding and prediction of ship
motions, 5th Symposium on Naval Hydrodynamics, Bergen, 3-128. Sanathanan, C. K., Koerner, J. (1963),
Transfer function synthesis as a ratio of two complex polynomials, IEEE Trans. Automatic Control 8(1),
56-58. Perez, T., Fossen, T. I. (2008), Time- vs. frequency-domain identification of parametric
radiation force models for marine structures at zero speed, Modeling, Identification and Control
29(1), 1-19. Perez, T., Fossen, T. I. (2009), A Matlab toolbox for parametric identification of
radiation-force models of ships and offshore structures, Modeling, Identification and Control 30(1),
1-15. Moore, B. C. (1981), Principal component analysis in linear systems: controllability,
observability, and model reduction, IEEE Trans. Automatic Control 26(1), 17-32 (the balanced
realisation).
"""

from dataclasses import dataclass

import numpy as np
from scipy import integrate, linalg

from shiproll.descriptions.hydrodynamics import RadiationTable
from shiproll.errors import ShiprollInputError, warn

ENTRIES = ((3, 3), (4, 4), (5, 5), (3, 5), (5, 3))  # the entries the coupled model needs
TAIL_POINTS = 4  # the last tabulated frequencies the high-frequency tail B ~ c / w^n is fitted to
MIN_ORDER = 2
MAX_ORDER = 8
R2_CRITERION = 0.99  # the lowest order whose fit reaches this R^2 on B and on A - A_inf is taken
PASSIVITY_GRID = np.concatenate([np.linspace(0.0, 1.0, 401)[1:], np.geomspace(1.0, 300.0, 400)[1:]])
# frequencies [multiples of the table's last] where a diagonal fit's B(w) must be >= 0
SK_ITERATIONS = 40  # Sanathanan-Koerner iterations per order
A_INF_ITERATIONS = 20  # alternations of the pole fit and the A_inf, P refit


def _frequencies(frequency, name="frequency") -> np.ndarray:
    w = np.asarray(frequency, dtype=float)
    if w.ndim != 1 or w.size < 3 or not np.all(np.isfinite(w)) or np.any(w <= 0) or np.any(np.diff(w) <= 0):
        raise ShiprollInputError(f"{name}: expected at least 3 increasing frequencies > 0 rad/s, "
                                 f"received {np.asarray(frequency).tolist()}")
    return w


def _column(values, name: str, size: int) -> np.ndarray:
    arr = np.asarray(values, dtype=float)
    if arr.shape != (size,) or not np.all(np.isfinite(arr)):
        raise ShiprollInputError(f"{name}: expected {size} finite values (one per frequency), "
                                 f"received shape {arr.shape}")
    return arr


def _entry(entry) -> tuple[int, int]:
    try:
        i, j = (int(e) for e in entry)
    except (TypeError, ValueError):
        i = j = -1
    if not (3 <= i <= 5 and 3 <= j <= 5) or tuple(entry) != (i, j):
        raise ShiprollInputError(f"entry: expected a pair of dof numbers in 3 (heave), 4 (roll), 5 (pitch), "
                                 f"received {entry!r}")
    return i, j


@dataclass(frozen=True)
class HighFrequencyTail:
    """B(w) = B_last (w_last / w)^exponent beyond the last tabulated frequency w_last (continuous
    there; docs/theory.md eq. 14.17), or nothing (``exponent`` None: B truncated at w_last)."""

    last_frequency: float  # [rad/s]
    last_damping: float  # [B's units]
    exponent: float | None

    def damping(self, w):
        w = np.asarray(w, dtype=float)
        if self.exponent is None:
            return np.zeros_like(w)
        return self.last_damping * (self.last_frequency / w) ** self.exponent


def high_frequency_tail(frequency, damping, tail: str = "power", name: str = "damping") -> HighFrequencyTail:
    """The treatment of B(w) beyond the table: ``"power"`` fits B ~ c / w^n by least squares on
    log B against log w over the last :data:`TAIL_POINTS` frequencies and anchors it at the last one;
    ``"none"`` truncates B there. A power tail that cannot be fitted (a sign change among those
    points) or would not be integrable (n <= 1: K(0) infinite) warns and truncates."""
    w = _frequencies(frequency)
    b = _column(damping, name, w.size)
    if tail not in ("power", "none"):
        raise ShiprollInputError(f"tail: expected 'power' or 'none', received {tail!r}")
    if tail == "none":
        return HighFrequencyTail(float(w[-1]), float(b[-1]), None)
    last_w, last_b = w[-TAIL_POINTS:], b[-TAIL_POINTS:]
    if not (np.all(last_b > 0) or np.all(last_b < 0)):
        warn(f"{name}: the last {TAIL_POINTS} values change sign or vanish, so no power tail B ~ c / w^n fits; "
             f"B truncated at {w[-1]:g} rad/s")
        return HighFrequencyTail(float(w[-1]), float(b[-1]), None)
    exponent = -np.polyfit(np.log(last_w), np.log(np.abs(last_b)), 1)[0]
    if exponent <= 1.0:
        warn(f"{name}: the fitted tail B ~ c / w^{exponent:.3g} decays too slowly for a finite K(0) "
             f"(expected an exponent > 1); B truncated at {w[-1]:g} rad/s")
        return HighFrequencyTail(float(w[-1]), float(b[-1]), None)
    return HighFrequencyTail(float(w[-1]), float(b[-1]), float(exponent))


def _with_origin(w: np.ndarray, b: np.ndarray):
    """The table's nodes with B(0) = 0 added (radiation damping vanishes at zero frequency)."""
    return np.concatenate(([0.0], w)), np.concatenate(([0.0], b))


def retardation_kernel(frequency, damping, time, tail: str = "power") -> np.ndarray:
    """The retardation kernel K(t) = (2/pi) int_0^inf B(w) cos(w t) dw (Cummins 1962; Ogilvie 1964;
    docs/theory.md eq. 14.15) of one entry of a table.

    Parameters
    ----------
    frequency : array (nf,)
        Tabulated frequencies [rad/s], increasing, > 0.
    damping : array (nf,)
        Radiation damping B(w) of the entry [kg/s, kg m/s or kg m^2/s].
    time : array (nt,)
        Times [s], >= 0.
    tail : {"power", "none"}
        Beyond the table: :func:`high_frequency_tail`.

    Returns
    -------
    array (nt,)
        K(t) [B's units per second].

    Notes
    -----
    B is taken piecewise linear between the table's rows, with B(0) = 0 added below the first row; the
    cosine transform of each linear piece is exact (a Filon rule of degree 1), written with
    sin(x t)/t = x sinc(x t / pi) so that it holds down to t = 0. The power tail's transform is
    scipy's QAWF Fourier integral after one integration by parts,
    int_wl^inf c w^-n cos(w t) dw = (c / t) (-wl^-n sin(wl t) + n int_wl^inf w^-(n+1) sin(w t) dw),
    and at t = 0 B_last w_last / (n - 1).
    """
    w = _frequencies(frequency)
    b = _column(damping, "damping", w.size)
    t = np.asarray(time, dtype=float)
    if t.ndim != 1 or not np.all(np.isfinite(t)) or np.any(t < 0):
        raise ShiprollInputError(f"time: expected a 1-D array of finite times >= 0 s, received shape {t.shape}")
    nodes, values = _with_origin(w, b)
    slope = np.diff(values) / np.diff(nodes)
    middle, half = 0.5 * (nodes[1:] + nodes[:-1]), 0.5 * np.diff(nodes)

    def sin_over_t(x):  # sin(x t) / t, x (m,), all t at once
        return x[None, :] * np.sinc(np.outer(t, x) / np.pi)

    # int over [a, b] of (f_a + s (w - a)) cos(w t) = f_b sin(b t)/t - f_a sin(a t)/t - 2 s sin(c t) sin(h t) / t^2
    table = (values[-1] * sin_over_t(nodes[-1:])[:, 0]
             - 2.0 * np.sum(slope * sin_over_t(middle) * sin_over_t(half), axis=1))
    beyond = high_frequency_tail(w, b, tail)
    tail_part = np.zeros_like(t)
    if beyond.exponent is not None:
        c, n, w_last = beyond.last_damping * beyond.last_frequency**beyond.exponent, beyond.exponent, beyond.last_frequency
        for k, tk in enumerate(t):
            if tk == 0.0:
                tail_part[k] = beyond.last_damping * w_last / (n - 1.0)
            else:  # by parts once: the remaining integrand decays as w^-(n+1), which QAWF sums well
                rest = integrate.quad(lambda x: x ** -(n + 1.0), w_last, np.inf, weight="sin", wvar=tk, limlst=200)[0]
                tail_part[k] = c * (-(w_last**-n) * np.sin(w_last * tk) + n * rest) / tk
    return (2.0 / np.pi) * (table + tail_part)


def ogilvie_added_mass_infinity(frequency, added_mass, damping, tail: str = "power") -> float:
    """A_inf by Ogilvie's relation (1964), least squares over the table (docs/theory.md eq. 14.18).

    With K(t) the cosine transform of B, (1/w) int_0^inf K(t) sin(w t) dt = (2/pi) PV int_0^inf
    B(v) / (w^2 - v^2) dv, so that Ogilvie's A(w) = A_inf - (1/w) int_0^inf K(t) sin(w t) dt reads

        A_inf = A(w) + (2/pi) PV int_0^inf B(v) / (w^2 - v^2) dv

    at every tabulated w; the least-squares constant over the table is the mean of the right-hand
    side over the frequencies below the last (where the principal value meets the tail's end).
    B is extended as in :func:`retardation_kernel`; the piecewise-linear part's principal value is
    exact (logarithms), the tail's by ``scipy.integrate.quad``.

    Returns
    -------
    float
        A_inf [A's units].
    """
    w = _frequencies(frequency)
    a = _column(added_mass, "added_mass", w.size)
    b = _column(damping, "damping", w.size)
    nodes, values = _with_origin(w, b)
    beyond = high_frequency_tail(w, b, tail)
    estimates = []
    for wk, ak in zip(w[:-1], a[:-1]):
        estimates.append(ak + (2.0 / np.pi) * (-_principal_value(nodes, values, wk) - _tail_integral(beyond, wk)))
    return float(np.mean(estimates))


def _principal_value(nodes, values, w) -> float:
    """PV int over the nodes of f(v) / (v^2 - w^2) dv, f linear between nodes, w > 0 on or off a node:
    1/(v^2 - w^2) = (1/(v - w) - 1/(v + w)) / (2w), each linear piece integrated in closed form."""
    slope = np.diff(values) / np.diff(nodes)
    line_at_w = values[:-1] + slope * (w - nodes[:-1])  # each piece's line extended to w
    line_at_minus_w = values[:-1] + slope * (-w - nodes[:-1])
    distance = np.abs(nodes - w)
    log_minus = np.log(np.where(distance > 0, distance, 1.0))
    log_plus = np.log(nodes + w)
    # int (l(v)) / (v - w) = s (b - a) + l(w) (ln|b - w| - ln|a - w|): summed by node, a node at w has
    # the coefficient l_left(w) - l_right(w) = 0 (B continuous), its infinite logarithm dropped
    coefficient = np.zeros(nodes.size)
    coefficient[1:] += line_at_w
    coefficient[:-1] -= line_at_w
    minus = np.sum(slope * np.diff(nodes)) + np.sum(coefficient * log_minus)
    plus = np.sum(slope * np.diff(nodes)) + np.sum(line_at_minus_w * np.diff(log_plus))
    return (minus - plus) / (2.0 * w)


def _tail_integral(beyond: HighFrequencyTail, w: float) -> float:
    """int over (w_last, inf) of B_tail(v) / (v^2 - w^2) dv for w < w_last."""
    if beyond.exponent is None:
        return 0.0
    return integrate.quad(lambda v: beyond.damping(v) / (v * v - w * w), beyond.last_frequency, np.inf, limit=200)[0]


@dataclass(frozen=True)
class RadiationFit:
    """A state-space model of one entry's radiation memory: xi' = Ar xi + Br x', mu = Cr xi, the
    convolution int_0^t K(t - tau) x'(tau) dtau of Cummins' equation (docs/theory.md section 14.7).

    Attributes
    ----------
    entry : (int, int)
        (i, j) in the naval numbers 3 heave, 4 roll, 5 pitch.
    order : int
        The number of states (the degree of Q).
    ar, br, cr : arrays (n, n), (n, 1), (1, n)
        A balanced realisation (equal, diagonal Gramians).
    numerator, denominator : arrays
        P(s) and Q(s), highest power first (numpy's ``polyval`` order), Q monic; P(0) = 0.
    added_mass_infinity : float
        A_inf [A's units] of the fit.
    r2_damping, r2_added_mass : float
        R^2 of the fit's B(w) and A(w) - A_inf against the table over its frequencies.
    max_error_damping, max_error_added_mass : float
        Largest |fit - table| over the table, relative to the largest |table value| of B and of A - A_inf.
    passive : bool
        Whether B(w) = Re K(jw) >= 0 on ``PASSIVITY_GRID`` (0 to 300 times the table's last frequency;
        required of diagonal entries: radiated energy is never negative; off-diagonal ones always True).
    meets_criterion : bool
        Whether both R^2 reach the criterion (``R2_CRITERION``) and the fit is passive; False: the best
        fit up to the largest order, with a warning.
    """

    entry: tuple[int, int]
    order: int
    ar: np.ndarray
    br: np.ndarray
    cr: np.ndarray
    numerator: np.ndarray
    denominator: np.ndarray
    added_mass_infinity: float
    r2_damping: float
    r2_added_mass: float
    max_error_damping: float
    max_error_added_mass: float
    passive: bool
    meets_criterion: bool

    @property
    def poles(self) -> np.ndarray:
        """Eigenvalues of Ar [rad/s]."""
        return np.linalg.eigvals(self.ar)

    def frequency_response(self, frequency) -> np.ndarray:
        """K(jw) = Cr (jw I - Ar)^-1 Br = B(w) + j w (A(w) - A_inf) of the fit at ``frequency`` [rad/s]."""
        w = np.atleast_1d(np.asarray(frequency, dtype=float))
        eye = np.eye(self.order)
        return np.array([(self.cr @ np.linalg.solve(1j * wk * eye - self.ar, self.br))[0, 0] for wk in w])

    def damping(self, frequency) -> np.ndarray:
        """B(w) = Re K(jw) of the fit [B's units]."""
        return self.frequency_response(frequency).real

    def added_mass(self, frequency) -> np.ndarray:
        """A(w) = A_inf + Im K(jw) / w of the fit [A's units]."""
        w = np.asarray(frequency, dtype=float)
        return self.added_mass_infinity + self.frequency_response(w).imag / w

    def impulse_response(self, time) -> np.ndarray:
        """K(t) = Cr exp(Ar t) Br of the fit at ``time`` [s] (>= 0)."""
        t = np.atleast_1d(np.asarray(time, dtype=float))
        if t.ndim != 1 or not np.all(np.isfinite(t)) or np.any(t < 0):
            raise ShiprollInputError(f"time: expected finite times >= 0 s, received shape {t.shape}")
        return (self.cr @ linalg.expm(self.ar[None, :, :] * t[:, None, None]) @ self.br)[:, 0, 0]


def _reflect(q: np.ndarray) -> np.ndarray:
    """Q (monic, highest power first) with its roots in the closed right half-plane mirrored to the
    left (Perez & Fossen 2009: a stable Q with the same |Q(jw)|); a root on the axis moved just off it."""
    roots = np.roots(q).astype(complex)
    unstable = roots.real >= 0
    roots[unstable] = -np.maximum(roots[unstable].real, 1e-6 * np.abs(roots[unstable])) + 1j * roots[unstable].imag
    return np.real(np.poly(roots))


def _complex_lstsq(lhs, rhs) -> np.ndarray:
    """Real x minimising |lhs x - rhs| for complex lhs and rhs (real and imaginary parts stacked)."""
    return np.linalg.lstsq(np.vstack([lhs.real, lhs.imag]), np.concatenate([rhs.real, rhs.imag]), rcond=None)[0]


def _numerator(s, target, q, order):
    """Least-squares P (p_{n-1} .. p_1, P(0) = 0) of P(s)/Q(s) = target for fixed Q: P(s) = target Q(s)
    weighted by 1 / |Q(s)|."""
    powers = s[:, None] ** np.arange(order - 1, 0, -1)[None, :]
    scale = 1.0 / np.abs(np.polyval(q, s))
    lhs = powers * scale[:, None]
    rhs = target * np.polyval(q, s) * scale
    coef = _complex_lstsq(lhs, rhs)
    return np.concatenate([coef, [0.0]])


def _sanathanan_koerner(s, target, order):
    """Monic stable Q and P with P(0) = 0, deg P <= n - 1, minimising sum |P/Q - target|^2 by
    Sanathanan-Koerner iterations: each solves the linear least squares of P(s) - target Q(s), weighted
    by 1 / |Q_previous(s)| (Sanathanan & Koerner 1963; Perez & Fossen 2009), Q's unstable
    roots mirrored after each step."""
    q = np.poly(-np.ones(order))  # start: all poles at -1 (frequencies scaled to order 1)
    num_powers = s[:, None] ** np.arange(order - 1, 0, -1)[None, :]
    den_powers = s[:, None] ** np.arange(order - 1, -1, -1)[None, :]
    for _ in range(SK_ITERATIONS):
        weight = 1.0 / np.abs(np.polyval(q, s))
        lhs = np.hstack([num_powers, -target[:, None] * den_powers]) * weight[:, None]
        rhs = target * s**order * weight
        coef = _complex_lstsq(lhs, rhs)
        q_new = _reflect(np.concatenate([[1.0], coef[order - 1:]]))
        if np.allclose(q_new, q, rtol=1e-12, atol=1e-14):
            q = q_new
            break
        q = q_new
    return _numerator(s, target, q, order), q


def _r2(fit, data) -> float:
    spread = np.sum((data - np.mean(data)) ** 2)
    return float(1.0 - np.sum((fit - data) ** 2) / spread) if spread > 0 else float(np.allclose(fit, data))


def _balanced(num, den):
    """A balanced realisation (Moore 1981) of num/den (strictly proper, den monic and stable)."""
    order = den.size - 1
    ar = np.zeros((order, order))
    ar[:-1, 1:] = np.eye(order - 1)
    ar[-1, :] = -den[:0:-1]
    br = np.zeros((order, 1))
    br[-1, 0] = 1.0
    cr = np.zeros((1, order))
    cr[0, : num.size] = num[::-1]  # companion form: C holds p_0 .. p_{n-1}
    controllability = linalg.solve_continuous_lyapunov(ar, -br @ br.T)
    observability = linalg.solve_continuous_lyapunov(ar.T, -cr.T @ cr)
    lc = linalg.cholesky(0.5 * (controllability + controllability.T), lower=True)
    lo = linalg.cholesky(0.5 * (observability + observability.T), lower=True)
    u, hankel, vt = linalg.svd(lo.T @ lc)
    root = np.diag(hankel ** -0.5)
    t = lc @ vt.T @ root
    t_inv = root @ u.T @ lo.T
    return t_inv @ ar @ t, t_inv @ br, cr @ t


def fit_radiation(frequency, added_mass, damping, entry=(3, 3), max_order: int = MAX_ORDER,
                  min_order: int = MIN_ORDER, added_mass_infinity: float | None = None,
                  tail: str = "power", criterion: float = R2_CRITERION) -> RadiationFit:
    """Fit a state-space model to one entry's K(jw) = B(w) + j w (A(w) - A_inf) (Perez & Fossen 2008,
    2009; docs/theory.md eqs. 14.16, 14.19, 14.20).

    Parameters
    ----------
    frequency : array (nf,)
        Tabulated frequencies [rad/s], increasing, > 0.
    added_mass, damping : arrays (nf,)
        A(w) [kg, kg m or kg m^2] and B(w) [kg/s, kg m/s or kg m^2/s] of the entry.
    entry : (int, int)
        Which entry, in the naval numbers 3 heave, 4 roll, 5 pitch (a diagonal one must have B >= 0).
    max_order, min_order : int
        Orders tried, lowest first; >= 2 (a kernel that rises from K(j0) = 0 and falls again).
    added_mass_infinity : float or None
        A_inf if known; None: estimated jointly with the fit, started from Ogilvie's relation
        (:func:`ogilvie_added_mass_infinity`, with ``tail``).
    criterion : float
        The R^2 on B and on A - A_inf that the lowest accepted order reaches.

    Returns
    -------
    RadiationFit
        The lowest order that meets the criterion (and for a diagonal entry is passive), or the best
        (passive first, then the largest least R^2) up to ``max_order`` with ``meets_criterion`` False
        and a warning.

    Notes
    -----
    K(s) = P(s)/Q(s), Q monic of degree n, P(s) = p_{n-1} s^{n-1} + ... + p_1 s (P(0) = 0, relative
    degree >= 1), fitted by Sanathanan-Koerner iterations on frequencies scaled by the table's last.
    A_inf unknown: with Q fixed, A(w) - j B(w)/w = A_inf + P(jw) / (jw Q(jw)) is linear in A_inf and P,
    so the fit alternates the pole fit at the current A_inf with that linear refit (the complex added
    mass of Perez & Fossen 2009), starting from Ogilvie's estimate.
    """
    w = _frequencies(frequency)
    a = _column(added_mass, "added_mass", w.size)
    b = _column(damping, "damping", w.size)
    i, j = _entry(entry)
    if i == j and np.any(b < 0):
        raise ShiprollInputError(f"damping: expected values >= 0 on the diagonal entry ({i}, {j}) (radiated energy), "
                                 f"received {b.min():g} at {w[np.argmin(b)]:g} rad/s")
    for name, value in (("min_order", min_order), ("max_order", max_order)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < MIN_ORDER:
            raise ShiprollInputError(f"{name}: expected an integer >= {MIN_ORDER}, received {value!r}")
    if max_order < min_order:
        raise ShiprollInputError(f"max_order: expected >= min_order {min_order}, received {max_order}")
    if max_order > w.size - 1:
        raise ShiprollInputError(f"max_order: expected at most {w.size - 1} for {w.size} frequencies, "
                                 f"received {max_order}")
    known = added_mass_infinity is not None
    a_inf0 = float(added_mass_infinity) if known else ogilvie_added_mass_infinity(w, a, b, tail)

    w_scale = w[-1]
    k_scale = max(np.max(np.abs(b)), np.max(np.abs(w * (a - a_inf0))))
    s = 1j * w / w_scale
    best = None
    for order in range(min_order, max_order + 1):
        a_inf = a_inf0
        for _ in range(1 if known else A_INF_ITERATIONS):
            num, den = _sanathanan_koerner(s, (b + 1j * w * (a - a_inf)) / k_scale, order)
            if known:
                break
            num, a_inf_new = _refit_with_added_mass(s, w, a, b, den, order, k_scale)
            converged = abs(a_inf_new - a_inf) <= 1e-12 * max(abs(a_inf), 1.0)
            a_inf = a_inf_new
            if converged:
                break
        # back to physical units (s = w_scale s', K = k_scale K'): numerator and denominator times w_scale^n
        num_phys = num * k_scale * w_scale ** np.arange(1, order + 1)
        den_phys = den * w_scale ** np.arange(order + 1)
        fit = _assemble((i, j), order, num_phys, den_phys, a_inf, w, a, b, criterion)
        if fit.meets_criterion:
            return fit
        if best is None or _rank(fit) > _rank(best):
            best = fit
    warn(f"radiation fit of entry ({i}, {j}): no order up to {max_order} reaches R^2 >= {criterion:g} on B and "
         f"A - A_inf with B >= 0; the best (order {best.order}) has R^2 {best.r2_damping:.4f} (B), "
         f"{best.r2_added_mass:.4f} (A), {'passive' if best.passive else 'B < 0 at some frequency'}")
    return best


def _refit_with_added_mass(s, w, a, b, den, order, k_scale):
    """With Q fixed: least squares of A_inf and P in (A - j B/w) jw' = A_inf jw' + P/Q (s' = jw'),
    i.e. K' = P/Q in the scaled units; returns P (highest power first, P(0) = 0) and A_inf."""
    q = np.polyval(den, s)
    powers = s[:, None] ** np.arange(order - 1, 0, -1)[None, :] / q[:, None]
    target = (b + 1j * w * a) / k_scale
    column = 1j * w / k_scale  # the A_inf term moved to the left: P/Q + j w A_inf / k_scale = target
    lhs = np.hstack([powers, column[:, None]])
    coef = _complex_lstsq(lhs, target)
    return np.concatenate([coef[:-1], [0.0]]), float(coef[-1])


def _rank(fit: RadiationFit):
    return (fit.passive, min(fit.r2_damping, fit.r2_added_mass))


def _assemble(entry, order, num, den, a_inf, w, a, b, criterion) -> RadiationFit:
    ar, br, cr = _balanced(num, den)
    for arr in (ar, br, cr, num, den):
        arr.setflags(write=False)
    response = np.polyval(num, 1j * w) / np.polyval(den, 1j * w)
    fit_b, fit_a = response.real, response.imag / w
    r2_b, r2_a = _r2(fit_b, b), _r2(fit_a, a - a_inf)
    check = 1j * PASSIVITY_GRID * w[-1]
    passive = entry[0] != entry[1] or bool(np.all((np.polyval(num, check) / np.polyval(den, check)).real >= 0))
    return RadiationFit(entry=entry, order=order, ar=ar, br=br, cr=cr, numerator=num, denominator=den,
                        added_mass_infinity=a_inf, r2_damping=r2_b, r2_added_mass=r2_a,
                        max_error_damping=float(np.max(np.abs(fit_b - b)) / np.max(np.abs(b))),
                        max_error_added_mass=float(np.max(np.abs(fit_a - (a - a_inf))) / np.max(np.abs(a - a_inf))),
                        passive=passive, meets_criterion=bool(r2_b >= criterion and r2_a >= criterion and passive))


def fit_radiation_table(table: RadiationTable, entries=ENTRIES, max_order: int = MAX_ORDER,
                        tail: str = "power", criterion: float = R2_CRITERION) -> dict:
    """:func:`fit_radiation` for each of ``entries`` of a :class:`RadiationTable` (default: heave
    (3, 3), roll (4, 4), pitch (5, 5) and the heave-pitch couplings (3, 5), (5, 3)); a dict
    {entry: RadiationFit}."""
    if not isinstance(table, RadiationTable):
        raise ShiprollInputError(f"table: expected a RadiationTable, received {type(table).__name__}")
    fits = {}
    for entry in entries:
        i, j = _entry(entry)
        fits[(i, j)] = fit_radiation(table.frequency, table.added_mass[:, i - 3, j - 3], table.damping[:, i - 3, j - 3],
                                     (i, j), max_order=max_order, tail=tail, criterion=criterion)
    return fits
