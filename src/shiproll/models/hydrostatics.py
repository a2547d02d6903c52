"""Hydrostatics of a hull from its offsets: immersed volume and centres at any heel, trim and
waterline, calm-water particulars, and the righting arm GZ with sinkage (and trim) balanced.

Frame and signs (stated once): ship axes x forward from the aft perpendicular, y to port, z up
from the baseline. Heel phi > 0 lifts the port side. A point's height in the earth frame is
zeta = z cos(phi) cos(theta) + y sin(phi) - (x - x_ref) sin(theta) ... to first order in trim; the
exact rotation used is phi about x, then theta (bow down positive) about the heeled y axis. The
water surface is zeta = d. GZ = (horizontal position of G) - (that of B) in the heeled frame, so
that GZ ~ GM phi for small phi (tested against the box barge's wall-sided formula).
"""

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq, root

from shiproll.descriptions.constants import SEA_WATER_DENSITY
from shiproll.descriptions.hull import HullOffsets
from shiproll.errors import ShiprollInputError


def section_polygon(z: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Closed polygon (N, 2) of a full section in (y, z), starboard up one side, port down the other."""
    starboard = np.column_stack([-y, z])
    port = np.column_stack([y[::-1], z[::-1]])
    pts = np.vstack([[0.0, z[0]], starboard, port])  # from the keel point on the centreline
    return pts


def clip_below(poly: np.ndarray, normal: np.ndarray, level: float) -> np.ndarray:
    """Part of a polygon where normal . p <= level (Sutherland-Hodgman for one half-plane)."""
    s = poly @ normal - level
    out = []
    n = len(poly)
    for i in range(n):
        p, q = poly[i], poly[(i + 1) % n]
        sp, sq = s[i], s[(i + 1) % n]
        if sp <= 0:
            out.append(p)
        if (sp < 0 < sq) or (sq < 0 < sp):
            out.append(p + (q - p) * (sp / (sp - sq)))
    return np.array(out) if out else np.zeros((0, 2))


def polygon_area_centroid(poly: np.ndarray):
    """Area and centroid (y, z) of a simple polygon (shoelace)."""
    if len(poly) < 3:
        return 0.0, 0.0, 0.0
    y, z = poly[:, 0], poly[:, 1]
    y1, z1 = np.roll(y, -1), np.roll(z, -1)
    cross = y * z1 - y1 * z
    area = 0.5 * cross.sum()
    if abs(area) < 1e-300:
        return 0.0, 0.0, 0.0
    cy = ((y + y1) * cross).sum() / (6 * area)
    cz = ((z + z1) * cross).sum() / (6 * area)
    return abs(area), cy, cz


@dataclass(frozen=True)
class Immersion:
    """Immersed volume [m^3] and centre of buoyancy (x, y, z) [m] in ship axes."""

    volume: float
    centre: np.ndarray


def trapezoid_weights(x: np.ndarray) -> np.ndarray:
    """The trapezoid rule's weight of each station (half of each neighbouring interval), the rule of
    :meth:`HullGeometry.immersion` and of the compiled ``exact_restoring``."""
    x = np.asarray(x, float)
    w = np.zeros_like(x)
    w[1:] += 0.5 * np.diff(x)
    w[:-1] += 0.5 * np.diff(x)
    return w


class HullGeometry:
    """Section polygons of a hull, ready for clipping by inclined water planes.

    ``compiled=True`` clips all sections in the numba kernel (``shiproll.models._hull_kernel``);
    ``False`` uses the pure-Python reference below (the tests compare the two).
    """

    def __init__(self, offsets: HullOffsets, compiled: bool = True):
        self.offsets = offsets
        self.x = offsets.stations
        self.polygons = [section_polygon(z, y) for z, y in offsets.sections]
        self.compiled = compiled
        counts = np.array([len(p) for p in self.polygons], dtype=np.int64)
        self._starts = np.concatenate([[0], np.cumsum(counts)[:-1]]).astype(np.int64)
        self._counts = counts
        flat = np.vstack(self.polygons)
        self._py = np.ascontiguousarray(flat[:, 0])
        self._pz = np.ascontiguousarray(flat[:, 1])
        self.name = offsets.source or offsets.name
        self.depth = offsets.depth
        self.bottom = float(min(z[0] for z, _ in offsets.sections))
        self.length = offsets.length
        # the trapezoid rule over the stations as weights, so that a volume and its three moments are one
        # product (immersion() is the inner loop of every balance)
        self._trapezoid = trapezoid_weights(self.x)

    def section_properties(self, levels, heel):
        """Immersed area, centroid y and z of every section below its level (in the heeled section plane)."""
        if self.compiled:
            from shiproll.models._hull_kernel import clipped_sections

            return clipped_sections(self._py, self._pz, self._starts, self._counts, np.ascontiguousarray(levels, float),
                                    np.sin(heel), np.cos(heel))
        normal = np.array([np.sin(heel), np.cos(heel)])
        out = np.array([polygon_area_centroid(clip_below(poly, normal, d)) for poly, d in zip(self.polygons, levels)])
        return out[:, 0], out[:, 1], out[:, 2]

    def immersion(self, level, heel: float = 0.0, trim: float = 0.0, x_ref: float = 0.0) -> Immersion:
        """Volume and centre below the water surface.

        ``level`` is the water-surface height d above the baseline at x = x_ref (upright, untrimmed
        it is the draft); a scalar, or an array of one value per station (a wave surface).
        In the section plane at station x the surface is y sin(phi) + z cos(phi) = d(x) / cos(theta)
        + (x - x_ref) tan(theta) (trim theta bow down positive, small-angle consistent).
        """
        level = np.asarray(level, dtype=float)
        area, cy, cz = self.section_properties(level / np.cos(trim) + (self.x - x_ref) * np.tan(trim), heel)
        volume, *moments = np.array([area, area * self.x, area * cy, area * cz]) @ self._trapezoid
        if volume <= 0:
            return Immersion(0.0, np.zeros(3))
        return Immersion(float(volume), np.array(moments) / volume)

    def waterplane(self, draft: float, trim: float = 0.0, x_ref: float = 0.0):
        """Waterplane at ``draft`` (at x_ref; with ``trim`` [rad] bow down the local level is
        draft + (x - x_ref) tan(trim)), projected on the ship's baseline plane: area [m^2], centre
        of flotation x_F [m], second moments I_T about the centreline and I_L about x_F [m^4], by
        the trapezoid rule over the stations."""
        levels = draft + (self.x - x_ref) * np.tan(trim)
        half = np.array([self.offsets.half_breadth(i, levels[i]) for i in range(self.x.size)])
        # the trapezoid rule over stations, the same rule as the immersed volumes and centres of
        # immersion(): then GM = KB + I_T / V - KG is exactly the slope of GZ at zero heel on any
        # hull, however coarse (each section's heeling moment is (2/3) y^3 phi to first order)
        x = self.x
        area = 2 * np.trapezoid(half, x)
        x_f = 2 * np.trapezoid(half * x, x) / area if area > 0 else np.nan
        i_t = (2.0 / 3.0) * np.trapezoid(half**3, x)
        i_l = 2 * np.trapezoid(half * (x - x_f) ** 2, x)
        return area, x_f, i_t, i_l


def transverse_direction(heel: float) -> np.ndarray:
    """Earth-horizontal unit vector across the ship, in ship axes (x, y, z)."""
    return np.array([0.0, np.cos(heel), -np.sin(heel)])


def longitudinal_direction(heel: float, trim: float) -> np.ndarray:
    """Earth-horizontal unit vector along the ship, in ship axes (perpendicular to the surface normal)."""
    return np.array([np.cos(trim), np.sin(trim) * np.sin(heel), np.sin(trim) * np.cos(heel)])


def geometry(hull):
    """A hull geometry (``HullGeometry`` or ``MeshGeometry``) from offsets or a geometry."""
    return hull if hasattr(hull, "immersion") else HullGeometry(hull)


def _draft_for_volume(geom, volume: float, source: str, trim: float = 0.0, x_ref: float = 0.0) -> float:
    top, bottom = geom.depth, geom.bottom
    full = geom.immersion(top).volume
    if not 0 < volume < full:
        raise ShiprollInputError(
            f"{source}: the hull cannot float at {volume:.6g} m^3: it displaces {full:.6g} m^3 at its deck edge ({top:g} m)")
    if trim:  # the level at x_ref of a trimmed hull can lie outside bottom..top: the growing bracket finds it
        return level_for_volume(geom, volume, 0.0, trim, x_ref, None, 0.5 * (bottom + top))
    return brentq(lambda d: geom.immersion(d).volume - volume, bottom, top, xtol=1e-12)


def hydrostatics(offsets: HullOffsets, kg: float, draft: float | None = None, displacement: float | None = None,
                 density: float = SEA_WATER_DENSITY, trim: float = 0.0) -> dict:
    """Calm-water particulars at a draft [m] or a mass displacement [kg] (give one), upright, at a
    given ``trim`` [rad, bow down] if any; the draft is then the one amidships (x = L/2 of the
    stations) and LCG is taken at LCB (the loading floats at that trim).

    Returns volume [m^3], displacement [kg], draft, kb, bm, gm, bm_l, gm_l [m], lcb and lcf [m from
    the aft perpendicular], waterplane_area [m^2], waterplane inertias i_t, i_l [m^4], trim [rad].
    """
    geom = geometry(offsets)
    source = geom.name
    if (draft is None) == (displacement is None):
        raise ShiprollInputError(f"{source}: give exactly one of draft, displacement")
    if not (math.isfinite(trim) and abs(trim) < math.radians(20)):
        raise ShiprollInputError(f"trim: expected |trim| < 20 deg, received {math.degrees(trim)!r} deg")
    x_mid = geom.x[0] + geom.length / 2 if geom.x is not None else 0.0
    if draft is None:
        if not displacement > 0:
            raise ShiprollInputError(f"displacement: expected a value > 0 kg, received {displacement!r}")
        draft = _draft_for_volume(geom, displacement / density, source, trim, x_mid)
    elif not geom.bottom < draft < geom.depth:
        raise ShiprollInputError(f"draft: expected {geom.bottom:g} < draft < depth {geom.depth:g} m, received {draft!r}")
    imm = geom.immersion(draft, 0.0, trim, x_mid) if trim else geom.immersion(draft)
    if imm.volume <= 0:
        raise ShiprollInputError(f"{source}: nothing is immersed at draft {draft:g} m")
    area, x_f, i_t, i_l = geom.waterplane(draft, trim, x_mid) if trim else geom.waterplane(draft)
    kb = float(imm.centre[2])
    bm, bm_l = i_t / imm.volume, i_l / imm.volume
    loll = None
    if kb + bm - kg <= 0:  # upright is not stable: is there a heeled (loll) equilibrium at all?
        loll = _angle_of_loll(geom, imm.volume, float(imm.centre[0]), kg, float(draft))
        if loll is None:
            raise ShiprollInputError(
                f"kg: KG = {kg:g} m gives no stable equilibrium: GM = {kb + bm - kg:.4g} m and GZ <= 0 at every heel up to 90 deg")
    return {
        "volume": imm.volume, "displacement": imm.volume * density, "draft": float(draft),
        "kb": kb, "bm": bm, "gm": kb + bm - kg, "bm_l": bm_l, "gm_l": kb + bm_l - kg,
        "lcb": float(imm.centre[0]), "lcf": float(x_f), "waterplane_area": float(area), "i_t": float(i_t),
        "i_l": float(i_l), "kg": kg, "density": density, "angle_of_loll": loll, "trim": trim,
    }


def _angle_of_loll(geom, volume, lcg, kg, draft):
    """First heel [deg] up to 90 where GZ turns positive (the ship lolls there); None if it never does."""
    previous, prev_h = None, 0.0
    for h in np.arange(1.0, 90.5, 1.0):
        phi = math.radians(h)
        d, trim = balance(geom, volume, phi, lcg, kg, False, [draft, 0.0])
        imm = geom.immersion(d, phi, trim, lcg)
        gz = float((np.array([lcg, 0.0, kg]) - imm.centre) @ transverse_direction(phi))
        if gz > 0:
            if previous is None:
                return h
            return float(prev_h + (h - prev_h) * (-previous) / (gz - previous))
        previous, prev_h = gz, h
    return None


def smith_factors(offsets: HullOffsets, draft: float, wave_length: float) -> tuple:
    """exp(-k d_i) per station, d_i = draft - (height of the section's centroid at the calm draft)."""
    geom = HullGeometry(offsets)
    _, _, cz = geom.section_properties(np.full(geom.x.shape, float(draft)), 0.0)
    depth = np.clip(draft - cz, 0.0, None)
    return tuple(np.exp(-2 * math.pi / wave_length * depth))


def water_levels(geom, d, wave):
    return d if wave is None else d + wave.elevation(geom.x)


# The trim bound of a balance on a wave: the steepest wave's slope, atan(pi / 7) = 24 deg, turned further by
# 1 / (1 - (KG - KB) / BM_L) (a few % on a ship) stays well inside it; the other roots of the lever, near
# +-87 deg, are the ship standing on its end
MAX_WAVE_TRIM = math.radians(45.0)
BALANCE_TOLERANCE = 1e-10  # |V / V_0 - 1| and |longitudinal lever| / L at which a sinkage-trim balance holds
TRIM_SCAN_STEP = math.radians(1.0)  # the bracketed search's step in trim from its start to a sign change



def level_for_volume(geom, volume, heel, trim, x_ref, wave, start):
    """The water level d [m] at which the hull, heeled and trimmed, floats ``volume``: a bracketed root.

    The immersed volume never decreases as the level rises (0 with the hull out of the water, the
    hull's whole volume with it under), so a bracket grown from ``start`` by doubling steps always
    holds the root when the hull can float at all; brentq then converges whatever the library version.
    """
    def excess(d):
        return geom.immersion(water_levels(geom, d, wave), heel, trim, x_ref).volume - volume

    step = max(geom.depth - geom.bottom, 1e-3 * geom.length)
    lo, hi = start - step, start + step
    f_lo, f_hi = excess(lo), excess(hi)
    if not (math.isfinite(f_lo) and math.isfinite(f_hi)):  # a NaN level or wave: no bracket will ever hold
        raise FloatingPointError(f"the immersed volume is not a number near level {start:.6g} m (a wave or level "
                                 "that is not finite)")
    for _ in range(60):
        if f_lo <= 0.0 <= f_hi:
            break
        step *= 2.0
        if f_lo > 0.0:
            lo, f_lo = lo - step, excess(lo - step)
        else:
            previous, hi = f_hi, hi + step
            f_hi = excess(hi)
            if f_hi == previous and -volume < f_hi < 0.0:  # the whole hull under water still displaces too little
                break
    if not f_lo <= 0.0 <= f_hi:
        raise FloatingPointError(f"the hull cannot float {volume:.6g} m^3 at heel {math.degrees(heel):.1f} deg and "
                                 f"trim {math.degrees(trim):.1f} deg (its whole volume is less)")
    if f_lo == 0.0:
        return lo
    return brentq(excess, lo, hi, xtol=1e-12)


def _balance_residuals(geom, volume, heel, lcg, kg, wave, d, trim):
    """(V / V_0 - 1, longitudinal lever of B about G / L) of a balance candidate (both 0 at a balance)."""
    imm = geom.immersion(water_levels(geom, d, wave), heel, trim, lcg)
    lever = (imm.centre - np.array([lcg, 0.0, kg])) @ longitudinal_direction(heel, trim)
    return imm.volume / volume - 1.0, lever / geom.length


def _holds(geom, volume, heel, lcg, kg, wave, d, trim) -> bool:
    """A candidate (d, trim) is a balance: finite, within the trim bound, residuals below the tolerance."""
    if not (math.isfinite(d) and math.isfinite(trim) and abs(trim) < MAX_WAVE_TRIM):
        return False
    return all(abs(r) < BALANCE_TOLERANCE for r in _balance_residuals(geom, volume, heel, lcg, kg, wave, d, trim))


def _surface_following_guess(geom, lcg, guess, wave):
    """(level, trim) of a hull riding the wave's surface at LCG: on a wave much longer than the ship the
    hull follows the local height and slope (bow down positive: a surface rising forward trims the bow up)."""
    eta, h = wave.elevation(np.array([lcg]))[0], 1e-3 * geom.length
    slope = (wave.elevation(np.array([lcg + h])) - wave.elevation(np.array([lcg - h])))[0] / (2 * h)
    return guess[0] - eta, -math.atan(slope)


def balance_bracketed(geom, volume, heel, lcg, kg, wave=None, start_trim: float = 0.0, start_level: float | None = None):
    """Sinkage and trim balance by nested bracketed roots: for each trim the level that floats ``volume``
    (:func:`level_for_volume`), and the trim at which B lies under G along the ship.

    The longitudinal lever of B about G rises through zero with trim at a stable balance (trim bow
    down moves B forward); the search steps out from ``start_trim`` both ways by
    :data:`TRIM_SCAN_STEP` to the nearest such sign change within +-:data:`MAX_WAVE_TRIM` and closes it
    with brentq. Slower than the Newton-type solve of :func:`balance`, which falls back on it; it
    converges wherever a balance within the trim bound exists. Returns (d, trim).
    """
    level = [geom.depth if start_level is None else start_level]

    def lever(trim):
        d = level_for_volume(geom, volume, heel, trim, lcg, wave, level[0])
        level[0] = d  # the next trim's bracket starts from the last level found (near it: the scan steps 1 deg)
        return _balance_residuals(geom, volume, heel, lcg, kg, wave, d, trim)[1]

    t0 = min(max(start_trim, -MAX_WAVE_TRIM + TRIM_SCAN_STEP), MAX_WAVE_TRIM - TRIM_SCAN_STEP)
    f0 = lever(t0)
    if f0 == 0.0:
        return level[0], t0
    bracket = None
    n_steps = int(2 * MAX_WAVE_TRIM / TRIM_SCAN_STEP)
    up, down = (t0, f0), (t0, f0)
    for k in range(1, n_steps + 1):
        t = t0 + k * TRIM_SCAN_STEP
        if t < MAX_WAVE_TRIM:  # towards bow down: look for the lever turning positive
            f = lever(t)
            if up[1] <= 0.0 <= f:
                bracket = (up[0], t)
                break
            up = (t, f)
        t = t0 - k * TRIM_SCAN_STEP
        if t > -MAX_WAVE_TRIM:  # towards bow up: look for the lever turning negative
            f = lever(t)
            if f <= 0.0 <= down[1]:
                bracket = (t, down[0])
                break
            down = (t, f)
        if t0 + k * TRIM_SCAN_STEP >= MAX_WAVE_TRIM and t0 - k * TRIM_SCAN_STEP <= -MAX_WAVE_TRIM:
            break
    if bracket is None:
        raise FloatingPointError(f"no trim equilibrium within {math.degrees(MAX_WAVE_TRIM):g} deg of trim at heel "
                                 f"{math.degrees(heel):.1f} deg")
    trim = brentq(lever, *bracket, xtol=1e-13)
    d = level_for_volume(geom, volume, heel, trim, lcg, wave, level[0])
    return d, trim


def balance(geom, volume, heel, lcg, kg, free_trim, guess, wave=None):
    """Equilibrium in sinkage (and trim): the water level d (and trim) that float ``volume`` at ``heel``
    (with LCB under LCG if free_trim), as (d, trim).

    Sinkage alone is a bracketed root. With trim, a Newton-type solve (scipy's hybr) is tried from
    ``guess`` and, on a wave, from the hull riding the surface at LCG; a result counts when its
    residuals are below :data:`BALANCE_TOLERANCE` (not by the solver's own convergence flag, whose
    verdict on a root already found depends on rounding and on the library's version). Where no
    try holds, :func:`balance_bracketed` finds it. FloatingPointError where no balance exists.
    """
    if not free_trim:
        return level_for_volume(geom, volume, heel, 0.0, lcg, wave, guess[0]), 0.0
    g = np.array([lcg, 0.0, kg])

    def equations(p):
        d, trim = p
        imm = geom.immersion(water_levels(geom, d, wave), heel, trim, lcg)
        lever = (imm.centre - g) @ longitudinal_direction(heel, trim)
        return [imm.volume / volume - 1.0, lever / geom.length]

    starts = [list(guess)]
    riding = None if wave is None else _surface_following_guess(geom, lcg, guess, wave)
    if riding is not None:
        starts += [list(riding), [guess[0], riding[1]]]
    for start in starts:
        sol = root(equations, start, method="hybr", options={"xtol": 1e-12})
        d, trim = float(sol.x[0]), float(sol.x[1])
        if _holds(geom, volume, heel, lcg, kg, wave, d, trim):
            return d, trim
    start_level, start_trim = (guess[0], guess[1]) if riding is None else riding
    return balance_bracketed(geom, volume, heel, lcg, kg, wave, start_trim, start_level)
