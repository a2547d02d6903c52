"""Mathieu/Floquet studies: Ince-Strutt charts, critical GM variation, unstable frequency bands.

All of them rest on one number per point, the Floquet discriminant of the damped equation
y'' + c y' + (p + r cos s) y = 0 over one parametric period: with trace T and determinant
D = exp(-2 pi c) of the monodromy, the multipliers solve mu^2 - T mu + D = 0, so

    unstable  <=>  |T| > 1 + D        (the largest |mu| exceeds 1).

``instability_margin`` = |T| - (1 + D) is smooth across the transition curves, also for zero
damping, where |mu| = 1 on the whole stable region and cannot be root-found.
"""

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import xarray as xr
from scipy.optimize import brentq, minimize_scalar
from scipy.linalg import eigh_tridiagonal

from shiproll.descriptions._checks import damping_ratio, integer, number
from shiproll.errors import ShiprollInputError
from shiproll.models.mathieu import canonical_coefficients, mathieu_parameters, ship_form_coefficients
from shiproll.solvers.hill import DEFAULT_SETTINGS, HillSettings, monodromy, multipliers_2x2
from shiproll.studies.provenance import coordinate, provenance

Progress = Callable[[int, int], None]

H_MAX_DEFAULT = 4.0
MAX_CHART_RESOLUTION = 2000  # per axis: 4 million monodromies, 25 times the default chart's


def instability_margin(matrices: np.ndarray) -> np.ndarray:
    """|T| - (1 + D) of 2x2 monodromy matrices: > 0 unstable, < 0 asymptotically stable."""
    trace = matrices[..., 0, 0] + matrices[..., 1, 1]
    det = matrices[..., 0, 0] * matrices[..., 1, 1] - matrices[..., 0, 1] * matrices[..., 1, 0]
    return np.abs(trace) - (1.0 + det)


def ship_form_margin(frequency_ratio, gm_ratio, damping_ratio, settings: HillSettings = DEFAULT_SETTINGS):
    """Instability margin of phi'' + 2 zeta w4 phi' + w4^2 (1 + h cos w_e t) phi = 0 at R = w_e / w4."""
    return instability_margin(monodromy(*ship_form_coefficients(frequency_ratio, gm_ratio, damping_ratio), settings))


def _check_damping(zeta, source):
    return damping_ratio(zeta, "damping ratio", source)


def critical_gm_ratio(
    frequency_ratio: float,
    damping_ratio: float,
    h_max: float = H_MAX_DEFAULT,
    scan_points: int = 801,
    settings: HillSettings = DEFAULT_SETTINGS,
) -> float | None:
    """Smallest h = dGM/GM that makes roll unstable at w_e/w4 = ``frequency_ratio``.

    Scans h on [0, h_max] for the first unstable point — and inside every local maximum of a
    negative margin before it, where an unstable interval thinner than the scan step hides — then
    refines the edge by Brent's method on the instability margin (relative accuracy ~1e-12 in h).
    Returns None if roll stays stable up to ``h_max``. At exact tongue tips with zero damping
    (R = 2/m) the answer is 0.

    Notes
    -----
    Near w_e = 2 w4 and for small damping the result tends to 4 zeta (docs/theory.md section 4).
    """
    src = "critical_gm_ratio"
    ratio = number(frequency_ratio, "frequency ratio", src, gt=0)
    zeta = _check_damping(damping_ratio, src)
    h_max = number(h_max, "h_max", src, gt=0)
    hs = np.linspace(0.0, h_max, integer(scan_points, "scan_points", src, ge=3))
    margin = ship_form_margin(ratio, hs, zeta, settings)
    if margin[0] > 0:
        return 0.0

    def f(h):
        return float(ship_form_margin(ratio, h, zeta, settings))

    def edge(a, b):
        return float(brentq(f, a, b, xtol=1e-15, rtol=4 * np.finfo(float).eps, maxiter=200))

    unstable = np.flatnonzero(margin > 0)
    first = unstable[0] if unstable.size else hs.size
    # an unstable interval thinner than the scan step (just off a tongue tip, little damping) shows
    # as a local maximum of a negative margin: look inside each one before the first unstable sample
    inner = np.arange(1, min(first, hs.size - 1))
    peaks = inner[(margin[inner] >= margin[inner - 1]) & (margin[inner] >= margin[inner + 1])]
    if peaks.size:
        where, height = _batched_maximum(lambda h: ship_form_margin(ratio, h, zeta, settings), hs[peaks - 1], hs[peaks + 1])
        hidden = np.flatnonzero(height > 0)
        if hidden.size:
            k = hidden[0]
            return edge(hs[peaks[k] - 1], float(where[k]))
    if first == hs.size:
        return None
    return edge(hs[first - 1], hs[first])


def _batched_maximum(f, lo, hi, tolerance: float = 1e-13):
    """Golden-section search for the maximum of a vectorised ``f`` in each bracket [lo, hi], all
    brackets at once (one vectorised call per step). Returns (where, value) arrays."""
    lo, hi = np.array(lo, dtype=float), np.array(hi, dtype=float)
    ratio = (math.sqrt(5.0) - 1.0) / 2.0
    a, b = hi - ratio * (hi - lo), lo + ratio * (hi - lo)
    fa, fb = f(a), f(b)
    steps = int(math.ceil(math.log(tolerance / max(float(np.max(hi - lo)), tolerance)) / math.log(ratio))) + 1
    for _ in range(steps):
        left = fa >= fb  # the maximum lies in [lo, b]
        hi = np.where(left, b, hi)
        lo = np.where(left, lo, a)
        a_new = np.where(left, hi - ratio * (hi - lo), b)
        b_new = np.where(left, a, lo + ratio * (hi - lo))
        fresh = np.where(left, a_new, b_new)
        value = f(fresh)
        fa, fb = np.where(left, value, fb), np.where(left, fa, value)
        a, b = a_new, b_new
    where = np.where(fa >= fb, a, b)
    return where, np.maximum(fa, fb)


def unstable_intervals(
    gm_ratio: float,
    damping_ratio: float,
    ratio_min: float = 0.3,
    ratio_max: float = 3.0,
    scan_points: int = 4001,
    settings: HillSettings = DEFAULT_SETTINGS,
) -> list[tuple[float, float]]:
    """Bands of w_e/w4 in [ratio_min, ratio_max] where roll is unstable, sorted.

    The range is sampled uniformly in w4/w_e (the tongues sit near w4/w_e = m/2, evenly spaced
    there). Sign changes of the instability margin bracket the band edges; every local maximum
    of a negative margin is searched as well, so that a band thinner than the sampling (a
    high-order tongue at small h) is found. Edges are refined by Brent's method.
    """
    src = "unstable_intervals"
    h = number(gm_ratio, "h", src, ge=0)
    zeta = _check_damping(damping_ratio, src)
    lo = number(ratio_min, "min", src, gt=0)
    hi = number(ratio_max, "max", src, gt=lo)
    inv = np.linspace(1.0 / hi, 1.0 / lo, integer(scan_points, "scan_points", src, ge=16))
    bands = _unstable_bands(lambda u: ship_form_margin(1.0 / np.asarray(u), h, zeta, settings), inv)
    return sorted((float(1.0 / b), float(1.0 / a)) for a, b in bands)


def unstable_bands(gm_ratio: float, damping_ratio: float, ratio_min: float = 0.3, ratio_max: float = 3.0,
                   settings: HillSettings = DEFAULT_SETTINGS) -> xr.Dataset:
    """:func:`unstable_intervals` as a labelled Dataset (what ``mathieu intervals`` reports): the lower
    and upper w_e/w4 of each band on a ``band`` dimension, sorted."""
    bands = unstable_intervals(gm_ratio, damping_ratio, ratio_min, ratio_max, settings=settings)
    edges = np.array(bands, dtype=float).reshape(-1, 2)
    return xr.Dataset(
        {"lower": ("band", edges[:, 0], {"long_name": "lower edge of the unstable band, w_e/w4", "units": "1"}),
         "upper": ("band", edges[:, 1], {"long_name": "upper edge of the unstable band, w_e/w4", "units": "1"})},
        coords={"band": coordinate(np.arange(len(bands)), "band", "unstable band, by frequency ratio", "1")},
        attrs=provenance("mathieu_intervals", {"gm_ratio": gm_ratio, "damping_ratio": damping_ratio,
                                               "ratio_min": ratio_min, "ratio_max": ratio_max}, settings),
    )


def _unstable_bands(margin_of, grid: np.ndarray) -> list[tuple[float, float]]:
    """Intervals of ``grid``'s range where the vectorised ``margin_of`` is positive.

    Sign changes between samples bracket the edges; every local maximum of a negative margin is
    searched as well, so that a band thinner than the sampling (a high-order tongue at small
    excitation) is found. Edges are refined by Brent's method to near machine precision.
    """
    margin = margin_of(grid)

    def f(u):
        return float(margin_of(u))

    def edge(a, b):
        fa, fb = f(a), f(b)
        if not fa * fb <= 0:  # the scan saw a sign change that the same margins, recomputed, do not have
            raise ShiprollInputError(
                f"the Mathieu instability margin lost its sign to rounding (margins {fa:.3g} and {fb:.3g}, up to "
                f"{np.nanmax(np.abs(margin)):.3g} on the scan: multipliers too large to tell stable from unstable); "
                "the GM variation h is far beyond a ship's, give a smaller one")
        return brentq(f, a, b, xtol=1e-15, rtol=4 * np.finfo(float).eps, maxiter=200)

    bands = []
    start = grid[0] if margin[0] > 0 else None
    for i in range(1, grid.size):
        if margin[i - 1] <= 0 < margin[i]:
            start = edge(grid[i - 1], grid[i])
        elif margin[i - 1] > 0 >= margin[i]:
            bands.append((start, edge(grid[i - 1], grid[i])))
            start = None
    if start is not None:
        bands.append((start, grid[-1]))
    for i in range(1, grid.size - 1):
        if margin[i] <= 0 and margin[i] >= margin[i - 1] and margin[i] >= margin[i + 1]:
            res = minimize_scalar(lambda u: -f(u), bounds=(grid[i - 1], grid[i + 1]), method="bounded",
                                  options={"xatol": 1e-14})
            if -res.fun > 0:
                peak = float(res.x)
                bands.append((edge(grid[i - 1], peak), edge(peak, grid[i + 1])))
    return sorted((float(a), float(b)) for a, b in bands)


def transition_values(epsilon: float, max_order: int = 4, points_per_order: int = 2000,
                      settings: HillSettings = DEFAULT_SETTINGS) -> np.ndarray:
    """Undamped transition curves at one epsilon, by Floquet theory (independent of DLMF routines).

    Returns an array of shape (max_order + 1, 2): row 0 is (NaN, a_0), the upper edge of the
    region of instability below the first stable band; row m >= 1 holds the lower and upper
    sigma^2 of the m-th tongue, i.e. sorted (a_m(eps/2), b_m(eps/2)) in DLMF terms
    (w'' + (a - 2q cos 2z) w = 0 with a = sigma^2, q = -eps/2; the sets for +q and -q coincide).
    """
    eps = number(epsilon, "epsilon", "transition_values", ge=0)
    order = integer(max_order, "max_order", "transition_values", ge=0)
    lower = -eps - 1.0  # sigma^2 + eps cos 2 tau < 0 everywhere: surely unstable
    upper = (order + 1.0) ** 2 + eps + 1.0
    grid = np.linspace(lower, upper, points_per_order * (order + 2))
    bands = _unstable_bands(lambda s2: instability_margin(monodromy(*canonical_coefficients(s2, eps), settings)), grid)
    out = np.full((order + 1, 2), np.nan)
    out[0, 1] = bands[0][1]
    for m in range(1, order + 1):
        if m < len(bands):
            out[m] = bands[m]
        elif eps == 0.0:
            out[m] = (m * m, m * m)  # tongues close to points at eps = 0
    if eps == 0.0:
        out[0, 1] = 0.0
    return out


def _recurrence(order: int, q: float, kind: str):
    """Symmetric tridiagonal matrix whose eigenvalue number ``index`` is a_m(q) or b_m(q): the
    recurrence for the Fourier coefficients of ce_m, se_m (DLMF 28.4.5-28.4.8), truncated; its
    derivative in q (diagonal, off-diagonal) for the Hellmann-Feynman slope."""
    n = order // 2 + 16 + int(2.0 * math.sqrt(abs(q)))
    k = np.arange(n, dtype=float)
    off, d_off, d_diag = np.full(n - 1, q), np.ones(n - 1), np.zeros(n)
    if kind == "a" and order % 2 == 0:  # ce_2n: cos 2kz, A_0 scaled by sqrt(2) to make it symmetric
        diag = (2.0 * k) ** 2
        off[0], d_off[0] = math.sqrt(2.0) * q, math.sqrt(2.0)
        index = order // 2
    elif order % 2 == 1:  # ce_2n+1 (a) and se_2n+1 (b): cos, sin (2k+1)z
        sign = 1.0 if kind == "a" else -1.0
        diag = (2.0 * k + 1.0) ** 2
        diag[0] += sign * q
        d_diag[0] = sign
        index = order // 2
    else:  # se_2n+2: sin (2k+2)z
        diag = (2.0 * k + 2.0) ** 2
        index = order // 2 - 1
    return diag, off, index, d_diag, d_off


def characteristic_value(order: int, q: float, kind: str = "a", slope: bool = False):
    """DLMF characteristic value a_m(q) (``kind`` 'a') or b_m(q) ('b', m >= 1) of Mathieu's equation.

    w'' + (a - 2 q cos 2z) w = 0 (DLMF 28.2.1) has a solution of period pi or 2 pi exactly when a is
    a_m(q) (even, ce_m) or b_m(q) (odd, se_m): these are the undamped transition curves of the
    Ince-Strutt chart, with a = sigma^2 and q = -epsilon/2 of Conceição & Neves eq. 8 (the sets for q
    and -q coincide, docs/theory.md section 3).

    Parameters
    ----------
    order : int
        m >= 0 (m >= 1 for b).
    q : float
        Any real q.
    kind : {'a', 'b'}
    slope : bool
        Also return da/dq (Hellmann-Feynman: v^T (dA/dq) v with v the normalised eigenvector).

    Returns
    -------
    float, or (float, float) with ``slope``

    Notes
    -----
    The eigenvalue of the recurrence for the Fourier coefficients (DLMF 28.4.5-28.4.8) truncated at
    m/2 + 16 + 2 sqrt|q| terms, well past where the coefficients have decayed to rounding (raising
    the truncation by 40 terms changes nothing beyond 1e-12 up to q = 300, m = 14). Unlike
    ``scipy.special.mathieu_a``/``mathieu_b``, which lose all accuracy for m >= 5 beyond q ~ 20
    (a_5(20.9) comes back as 15.0 instead of 37.4), it holds at the large q that the ship-axes chart
    reaches (q = 2 (w4/w_e)^2 h, up to ~35 for w_e/w4 = 0.3, h = 1.5).
    """
    m = integer(order, "order", "characteristic_value", ge=0)
    if kind not in ("a", "b") or (kind == "b" and m == 0):
        raise ShiprollInputError(f"characteristic_value: expected kind 'a' (m >= 0) or 'b' (m >= 1), "
                                 f"received kind {kind!r} with order {m}")
    diag, off, index, d_diag, d_off = _recurrence(m, float(q), kind)
    if not slope:
        return float(eigh_tridiagonal(diag, off, eigvals_only=True, select="i", select_range=(index, index))[0])
    w, v = eigh_tridiagonal(diag, off, select="i", select_range=(index, index))
    v = v[:, 0]
    return float(w[0]), float(d_diag @ v**2 + 2.0 * np.sum(d_off * v[:-1] * v[1:]))


def _ship_curve_q(order: int, kind: str, h: float, q_start: float, guess: float) -> float:
    """q > q_start on the curve sigma^2 = c_m(q) of the ship form at h: the root of
    F(q) = 2 q - h c_m(q) (then sigma^2 = 2 q / h), by Newton's method safeguarded by a bracket.

    F(q_start) < 0 (q_start = 0, or the root at a smaller h), F' > 0 at the root and F > 0 beyond
    it (h = 2q / c_m(q) increases with q while c_m > 0, and c_m -> -2q at large q)."""

    def f(q):
        c, dc = characteristic_value(order, q, kind, slope=True)
        return 2.0 * q - h * c, 2.0 - h * dc

    lo, hi = q_start, math.inf
    q = guess if guess > q_start else q_start + max(0.5 * h * order**2, 1e-3)
    for _ in range(200):
        value, derivative = f(q)
        if value == 0.0:
            return q
        if value < 0.0:
            lo = q
        else:
            hi = q
        new = q - value / derivative if derivative > 0 else math.nan
        if lo < new < hi:
            if abs(new - q) <= 1e-9 * max(1.0, q):  # Newton converges quadratically: q is now exact to rounding
                return new
        else:  # outside the bracket: bisect it, or step on while it is open
            new = 0.5 * (lo + hi) if math.isfinite(hi) else 2.0 * q - lo
            if hi - lo <= 4e-16 * max(1.0, hi):
                return new
        q = new
    return q


def ship_transition_curves(gm_ratios, orders) -> tuple[np.ndarray, np.ndarray]:
    """The undamped transition curves of phi'' + w4^2 (1 + h cos w_e t) phi = 0 in ship axes: the
    w_e/w4 at which sigma^2 = a_m(q) and sigma^2 = b_m(q), for each order m and each h.

    With tau = w_e t / 2 the ship form is Conceição & Neves eq. 8 with zeta = 0 (eqs. 8a-8b):
    sigma^2 = 4 (w4/w_e)^2, epsilon = sigma^2 h, so DLMF a = sigma^2 and |q| = epsilon / 2 =
    sigma^2 h / 2. On the curve of order m, q solves 2 q = h c_m(q) (c = a or b; unique, since
    h = 2q / c_m(q) increases with q wherever c_m > 0) and w_e/w4 = 2 / sqrt(c_m(q)); at h = 0 both
    curves start at w_e/w4 = 2/m. Between the a_m and b_m curves of the same m (m >= 1) the upright
    ship is unstable without damping (tongue m).

    Parameters
    ----------
    gm_ratios : array_like, shape (n,)
        h = dGM/GM [-] (|h| is used: the sign of h is a half-period shift of the forcing).
    orders : array_like of int, shape (k,)
        m >= 0; order 0 has no curve in ship axes (a_0(q) <= 0, b_0 does not exist): NaN.

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        w_e/w4 on the a_m and on the b_m curves, each of shape (k, n).
    """
    hs = np.abs(np.asarray(gm_ratios, dtype=float))
    orders = [integer(m, "order", "ship_transition_curves", ge=0) for m in np.atleast_1d(orders)]
    out = {kind: np.full((len(orders), hs.size), np.nan) for kind in ("a", "b")}
    sequence = np.argsort(hs, kind="stable")
    for i, m in enumerate(orders):
        if m == 0:
            continue
        for kind in ("a", "b"):
            q, previous, last = 0.0, 0.0, None
            for j in sequence:
                h = hs[j]
                if not math.isfinite(h):
                    continue
                if h == 0.0:
                    out[kind][i, j] = 2.0 / m
                elif h == previous:
                    out[kind][i, j] = out[kind][i, last]
                else:  # q(h) increases with h: the previous root brackets this one from below
                    guess = q * h / previous if previous > 0 else 0.5 * h * m * m
                    q = _ship_curve_q(m, kind, h, q, guess)
                    out[kind][i, j] = 2.0 / math.sqrt(2.0 * q / h)
                previous, last = h, j
    return out["a"], out["b"]


@dataclass(frozen=True)
class ChartAxes:
    """Axes of a stability chart: 'canonical' (sigma^2, epsilon of Conceição & Neves eq. 8) or 'ship'
    (w_e/w4, h = dGM/GM)."""

    kind: str
    x: np.ndarray
    y: np.ndarray

    @classmethod
    def default(cls, kind: str, resolution: int = 400):
        n = integer(resolution, "resolution", "chart", ge=8)
        if n > MAX_CHART_RESOLUTION:
            raise ShiprollInputError(f"chart: resolution: expected 8 to {MAX_CHART_RESOLUTION} grid points per axis, "
                                     f"received {n}")
        if kind == "canonical":
            return cls(kind, np.linspace(-1.0, 20.0, n), np.linspace(0.0, 12.0, n))
        if kind == "ship":
            return cls(kind, np.linspace(0.3, 3.0, n), np.linspace(0.0, 1.5, n))
        raise ShiprollInputError(f"chart axes: expected 'canonical' or 'ship', received {kind!r}")


_AXIS_META = {
    "canonical": (
        ("sigma2", "sigma^2, Mathieu frequency parameter (Conceição & Neves eq. 8a)", "1"),
        ("epsilon", "epsilon, Mathieu excitation parameter (Conceição & Neves eq. 8b)", "1"),
    ),
    "ship": (
        ("frequency_ratio", "encounter to roll natural frequency ratio w_e/w4", "1"),
        ("gm_ratio", "GM variation ratio h = dGM/GM", "1"),
    ),
}


def stability_chart(
    axes: ChartAxes,
    damping_ratio: float = 0.0,
    settings: HillSettings = DEFAULT_SETTINGS,
    progress: Progress | None = None,
    dlmf_orders: int | None = None,
) -> xr.Dataset:
    """Ince-Strutt chart (Conceição & Neves Fig. 3) by Floquet theory on every grid point.

    Returns a Dataset on (y, x) with the largest Floquet multiplier and the stability verdict
    of the damped equation and of the undamped one, and the exact undamped transition curves
    ``dlmf_a``, ``dlmf_b`` on (order, y): the x of the curve sigma^2 = a_m(q), resp. b_m(q), at
    each y (:func:`characteristic_value`): in canonical axes sigma^2 = a_m(eps/2) itself, in ship
    axes the w_e/w4 of :func:`ship_transition_curves`. Thin tongues fall between grid points; the
    curves do not. ``dlmf_orders`` is the highest order m (default: every tongue that starts in the
    chart's x range, plus one); 0 leaves the curves out. In canonical axes with damping the damped
    verdict exists only for sigma^2 > 0 (a ship with GM > 0): NaN elsewhere.
    """
    zeta = _check_damping(damping_ratio, "chart")
    (xname, xlong, xunits), (yname, ylong, yunits) = _AXIS_META[axes.kind]
    xx, yy = np.meshgrid(axes.x, axes.y)

    def coefficients(z):
        if axes.kind == "canonical":
            return canonical_coefficients(xx, yy, z)
        return ship_form_coefficients(xx, yy, z)

    def compute(z, done_offset):
        c, p, r = coefficients(z)
        rows = []
        for j in range(xx.shape[0]):
            rows.append(monodromy(c[j], p[j], r[j], settings))
            if progress is not None:
                progress(done_offset + j + 1, total)
        return np.stack(rows)

    total = xx.shape[0] * (2 if zeta > 0 else 1)
    m_undamped = compute(0.0, 0)
    m_damped = compute(zeta, xx.shape[0]) if zeta > 0 else m_undamped

    def verdict(m):
        margin = instability_margin(m)
        return np.where(np.isfinite(margin), (margin > 0).astype(float), np.nan)

    dims = (yname, xname)
    ds = xr.Dataset(
        {
            "largest_multiplier": (dims, np.abs(multipliers_2x2(m_damped)[..., 0]),
                                   {"long_name": f"largest Floquet multiplier |mu|, damping ratio {zeta}", "units": "1"}),
            "unstable": (dims, verdict(m_damped), {"long_name": f"1 where roll is unstable, damping ratio {zeta}", "units": "1"}),
            "largest_multiplier_undamped": (dims, np.abs(multipliers_2x2(m_undamped)[..., 0]),
                                            {"long_name": "largest Floquet multiplier |mu|, no damping", "units": "1"}),
            "unstable_undamped": (dims, verdict(m_undamped), {"long_name": "1 where unstable without damping", "units": "1"}),
            "trace_undamped": (dims, m_undamped[..., 0, 0] + m_undamped[..., 1, 1],
                               {"long_name": "trace of the undamped monodromy (|trace| = 2 on transition curves)", "units": "1"}),
        },
        coords={xname: coordinate(axes.x, xname, xlong, xunits), yname: coordinate(axes.y, yname, ylong, yunits)},
        attrs=provenance("mathieu_chart", {"axes": axes.kind, "damping_ratio": zeta}, settings),
    )
    if dlmf_orders is None:
        x_finite = axes.x[np.isfinite(axes.x)]
        if axes.kind == "canonical":
            top = float(x_finite.max()) if x_finite.size else 0.0
            dlmf_orders = int(math.floor(math.sqrt(max(top, 0.0)))) + 1
        else:
            low = float(x_finite[x_finite > 0].min()) if (x_finite > 0).any() else 1.0
            dlmf_orders = min(int(math.ceil(2.0 / low)) + 1, 60)
    orders_max = integer(dlmf_orders, "dlmf_orders", "chart", ge=0)
    if orders_max > 0:
        orders = np.arange(0, orders_max + 1)
        ds = ds.assign_coords(order=coordinate(orders, "order", "order m of the characteristic value", "1"))
        if axes.kind == "canonical":
            q = axes.y / 2.0
            a = np.array([[characteristic_value(m, qq, "a") for qq in q] for m in orders])
            b = np.array([[characteristic_value(m, qq, "b") if m > 0 else np.nan for qq in q] for m in orders])
            meta = ("DLMF a_m(eps/2): sigma^2 on the undamped transition curve of even solutions",
                    "DLMF b_m(eps/2): sigma^2 on the undamped transition curve of odd solutions")
        else:
            a, b = ship_transition_curves(axes.y, orders)
            meta = ("w_e/w4 on the undamped transition curve sigma^2 = a_m(q), sigma^2 = 4 (w4/w_e)^2, q = sigma^2 h / 2",
                    "w_e/w4 on the undamped transition curve sigma^2 = b_m(q), sigma^2 = 4 (w4/w_e)^2, q = sigma^2 h / 2")
        ds["dlmf_a"] = (("order", yname), a, {"long_name": meta[0], "units": "1"})
        ds["dlmf_b"] = (("order", yname), b, {"long_name": meta[1], "units": "1"})
    return ds


def threshold_curve(frequency_ratios, damping_ratio: float, h_max: float = H_MAX_DEFAULT,
                    settings: HillSettings = DEFAULT_SETTINGS, locate_jumps: bool = False) -> xr.Dataset:
    """Critical h = dGM/GM against w_e/w4 (NaN where stable up to ``h_max``).

    Parameters
    ----------
    frequency_ratios : array_like
        w_e / w4 [-], sorted.
    damping_ratio : float
        zeta [-].
    h_max : float
        Largest h searched [-].
    locate_jumps : bool
        Also locate where the threshold jumps (the next tongue's tip appears below it, see Notes)
        and refine the curve around its corners: adds ``curve_frequency_ratio`` and
        ``curve_h_critical`` (the given ratios and the refined ones, sorted, on ``curve_point``)
        and ``jump_frequency_ratio``, ``h_critical_before_jump``, ``h_critical_after_jump`` (on ``jump``).

    Notes
    -----
    The threshold is the lowest boundary over all tongues. Where a tongue leans over the next one,
    the lower tongue's boundary turns back at its tip (a vertical tangent in (w_e/w4, h)): past the
    tip the threshold drops at once from the upper tongue's boundary to the tip. A curve through the
    grid's points draws that drop as a slope and cuts the top of it; the jumps are located by
    bisection in w_e/w4 to 1e-5 of the ratio range (docs/theory.md section 4).
    """
    ratios = np.asarray(frequency_ratios, dtype=float)
    values = [critical_gm_ratio(r, damping_ratio, h_max, settings=settings) for r in ratios]
    h_c = np.array([np.nan if v is None else v for v in values])
    name = "frequency_ratio"
    ds = xr.Dataset(
        {"h_critical": (name, h_c, {"long_name": "smallest dGM/GM that makes roll unstable", "units": "1"})},
        coords={name: coordinate(ratios, name, _AXIS_META["ship"][0][1], "1")},
        attrs=provenance("mathieu_threshold_curve", {"damping_ratio": damping_ratio, "h_max": h_max,
                                                     "locate_jumps": locate_jumps}, settings),
    )
    if not locate_jumps:
        return ds

    def h_at(r):
        value = critical_gm_ratio(r, damping_ratio, h_max, settings=settings)
        return math.nan if value is None else value

    curve, jumps = threshold_jumps(ratios, h_c, h_at)
    ratio_unit = {"units": "1"}
    ds["curve_frequency_ratio"] = ("curve_point", curve[:, 0], {"long_name": "w_e / w4 of the refined curve", **ratio_unit})
    ds["curve_h_critical"] = ("curve_point", curve[:, 1], {"long_name": "smallest dGM/GM, refined curve", **ratio_unit})
    ds["jump_frequency_ratio"] = ("jump", jumps[:, 0], {"long_name": "w_e / w4 where the threshold jumps", **ratio_unit})
    ds["h_critical_before_jump"] = ("jump", jumps[:, 1], {"long_name": "threshold just below that w_e / w4", **ratio_unit})
    ds["h_critical_after_jump"] = ("jump", jumps[:, 2], {"long_name": "threshold just above that w_e / w4", **ratio_unit})
    return ds


def threshold_jumps(ratios, h, h_at, resolution: float = 1e-5, bend: float = 0.1):
    """Refine a threshold curve sampled at sorted ``ratios`` (values ``h``, NaN where none) around
    its sampled extrema, where corners and jumps sit, and locate its jumps.

    Each interval next to a sampled local extremum is halved while its midpoint lies off the chord
    by more than ``bend`` of the interval's change (and more than 1e-4 of the curve's range); an
    interval that still changes by as much as its parent did when it is ``resolution`` of the ratio
    range wide holds a jump (a smooth or square-root branch halves or at least shrinks its change).

    Parameters
    ----------
    ratios, h : numpy.ndarray
        The samples.
    h_at : callable
        ``h_at(ratio)``, the threshold at one ratio (NaN where none).

    Returns
    -------
    curve : numpy.ndarray, shape (n, 2)
        (ratio, h) of the samples and of every refined point, sorted by ratio.
    jumps : numpy.ndarray, shape (k, 3)
        (ratio, h just below it, h just above it) of each jump.
    """
    finite = np.isfinite(h)
    width = resolution * (float(ratios[-1] - ratios[0]) if ratios.size > 1 else 1.0)
    tolerance = 1e-4 * (float(np.ptp(h[finite])) if finite.sum() > 1 else 1.0)
    points, jumps = [], []

    def refine(r0, h0, r1, h1, parent):
        change = abs(h1 - h0)
        if r1 - r0 <= width:
            if change > 0.9 * parent and change > tolerance:
                jumps.append((0.5 * (r0 + r1), h0, h1))
            return
        rm = 0.5 * (r0 + r1)
        hm = h_at(rm)
        points.append((rm, hm))
        if not math.isfinite(hm) or abs(hm - 0.5 * (h0 + h1)) <= max(bend * change, tolerance):
            return
        refine(r0, h0, rm, hm, change)
        refine(rm, hm, r1, h1, change)

    inner = np.arange(1, ratios.size - 1)
    extrema = inner[finite[inner - 1] & finite[inner] & finite[inner + 1]
                    & ((h[inner] - h[inner - 1]) * (h[inner + 1] - h[inner]) <= 0)]
    intervals = sorted({k for e in extrema for k in (e - 1, e)})
    for k in intervals:
        refine(ratios[k], h[k], ratios[k + 1], h[k + 1], math.inf)
    curve = np.array(sorted([*zip(ratios.tolist(), h.tolist()), *points]), dtype=float).reshape(-1, 2)
    return curve, np.array(sorted(jumps), dtype=float).reshape(-1, 3)


__all__ = [
    "ChartAxes", "characteristic_value", "critical_gm_ratio", "instability_margin", "mathieu_point", "ship_form_margin",
    "ship_transition_curves", "stability_chart", "threshold_curve", "threshold_jumps", "transition_values", "unstable_bands",
    "unstable_intervals",
]


def mathieu_point(ship, parametric, encounter_frequency: float, wave=None,
                  settings: HillSettings = DEFAULT_SETTINGS) -> xr.Dataset:
    """Conceição & Neves eqs. 7-8c for one ship and sea, with the Floquet verdict at that point.

    Parameters
    ----------
    ship : RollShip
        The ship in calm water.
    parametric : Parametric
        The GM variation: ``delta_gm`` [m] about the mean GM on the wave, GM + ``mean_shift``, and
        where the numbers come from (``source``). Eq. 7's GM is that mean GM: omega_4, zeta and
        h = dGM / GM_mean are those of the ship on the wave.
    encounter_frequency : float
        omega_e [rad/s] (> 0).
    wave : RegularWave or None
        The wave, for the record (length, amplitude).

    Returns a Dataset of 0-d variables (sigma2, epsilon, DLMF a and q, omega_4 on the wave and in
    calm water, zeta, h, omega_e/omega_4, the largest multiplier, ``unstable`` (1/0), the critical h
    at this frequency ratio, the GMs and dGMs and the wave) with ``delta_gm_source`` in attrs. A ship
    whose mean GM on the wave is <= 0 is statically unstable (eq. 5): no Mathieu parameters (NaN) and
    ``unstable`` = 1.
    """
    on_wave = parametric.ship_on_wave(ship)
    values = {
        "gm_calm": (ship.gm, "m", "GM in calm water"),
        "gm": (on_wave.gm, "m", "mean GM on the wave (the GM of eq. 7)"),
        "mean_gm_shift": (parametric.mean_shift, "m", "mean GM on the wave - calm-water GM"),
        "delta_gm": (parametric.delta_gm, "m", "GM variation amplitude dGM about the mean (eq. 7)"),
        "delta_gm_half_range": (math.nan if parametric.half_range is None else parametric.half_range, "m",
                                "half the range (max - min) / 2 of GM along the wave"),
        "wave_length": (math.nan if wave is None else wave.length, "m", "wave length"),
        "wave_amplitude": (math.nan if wave is None else wave.amplitude, "m", "wave amplitude"),
        "encounter_frequency": (encounter_frequency, "rad/s", "encounter frequency omega_e"),
        "natural_frequency_calm": (ship.natural_frequency, "rad/s", "roll natural frequency in calm water"),
    }
    attrs = {"delta_gm_source": parametric.source}
    nan = math.nan
    if on_wave.statically_stable:
        p = mathieu_parameters(on_wave, parametric.delta_gm, encounter_frequency)
        m = monodromy(*ship_form_coefficients(p.frequency_ratio, p.gm_ratio, p.damping_ratio), settings)
        h_c = critical_gm_ratio(p.frequency_ratio, p.damping_ratio, settings=settings)
        numbers = (p.sigma2, p.epsilon, p.dlmf[0], p.dlmf[1], p.natural_frequency, p.damping_ratio, p.gm_ratio,
                   p.frequency_ratio, float(np.abs(multipliers_2x2(m)[0])), float(instability_margin(m) > 0),
                   nan if h_c is None else h_c)
    else:
        numbers = (nan,) * 9 + (True, nan)
        attrs["message"] = f"mean GM on the wave {on_wave.gm:.4g} m <= 0: statically unstable in roll (eq. 5)"
    names = (("sigma2", "1", "sigma^2 (eq. 8a as derived in docs/theory.md section 3)"), ("epsilon", "1", "epsilon (eq. 8b)"),
             ("dlmf_a", "1", "DLMF 28.2.1 a = sigma^2"), ("dlmf_q", "1", "DLMF 28.2.1 q = -epsilon / 2"),
             ("natural_frequency", "rad/s", "roll natural frequency omega_4 with the mean GM on the wave (eq. 8c)"),
             ("damping_ratio", "1", "roll damping ratio zeta on the wave"), ("gm_ratio", "1", "h = dGM / GM (mean GM on the wave)"),
             ("frequency_ratio", "1", "omega_e / omega_4 (omega_4 on the wave)"),
             ("largest_multiplier", "1", "largest Floquet multiplier |mu| over one encounter period"),
             ("unstable", "1", "1 if the upright ship is unstable (parametric roll grows), else 0"),
             ("h_critical", "1", "smallest h that makes roll unstable at this frequency ratio (NaN if none up to 4)"))
    for (name, units, long_name), value in zip(names, numbers):
        values[name] = (value, units, long_name)
    values["statically_stable"] = (on_wave.statically_stable, "", "")
    flags = {"unstable": "upright roll is unstable: parametric roll grows",
             "statically_stable": "GM on the wave > 0 (eq. 5)"}
    data = {k: ((), bool(v) if k in flags else float(v), {"long_name": flags.get(k, n)} if k in flags else
                {"units": u, "long_name": n}) for k, (v, u, n) in values.items()}
    return xr.Dataset(data,
                      attrs={**provenance("mathieu_point", {"ship": ship, "parametric": parametric,
                                                            "encounter_frequency": encounter_frequency}, settings),
                             **attrs})
