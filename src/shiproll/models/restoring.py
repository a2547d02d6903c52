"""Exact restoring in regular head and following waves, by integration over the wetted hull.

State and signs (stated once): heave z [m] of G up from the calm-water equilibrium, roll phi [rad]
(port side up) and pitch theta [rad] (bow down), both about G: a point at (x, y, z) from G in ship
axes (x forward, y to port, z up) is at R_y(theta) R_x(phi) (x, y, z) in earth axes, rolled about the
ship's x axis, then pitched about the earth's transverse axis, so that its height above G is
-x sin(theta) + (y sin(phi) + z cos(phi)) cos(theta) (docs/theory.md eq. 10.3a). Wave phase chi
[rad], the incident elevation at the hull being eta(x) = A cos(k (x - x_G) - chi) (chi = 0: crest at
G; as the wave passes chi = w_e t in following seas, -w_e t in head seas, where the crests run aft).
Forces and moments act on the ship in the sense of the coordinate they are named after:

    Z = rho g V - W                      (upward)
    K = rho g V (B - G) . (0, cos phi, -sin phi)      (= -W GZ upright-volume; restoring: K ~ -W GM phi)
    M = -rho g V (B - G) . t_long        (bow down; buoyancy forward of G lifts the bow: M < 0)

with t_long the earth-horizontal direction along the ship: K is the moment about the earth's
longitudinal axis through G, M about its transverse axis. V and B are the volume and centre of the
hull below the effective surface kappa(x) eta(x), the pressure hydrostatic below it: Smith's
correction for the decay of the wave pressure with depth (:func:`froude_krylov_decay`, docs/theory.md
eq. 10.3b), which makes each calm section's linear vertical Froude-Krylov force exact;
``pressure_decay=False`` gives the long-wave form (kappa = 1). The small fore-aft shift of stations
by pitch in the wave profile is neglected.

``fit_restoring_polynomial`` fits the third-order Neves-Rodriguez form (Neves et al. (2007), the
restoring vector C(s, zeta) of their eq. 1; ``shiproll.descriptions.restoring``) to this exact restoring.
"""

import functools
import math
from dataclasses import dataclass

import numpy as np

from shiproll.descriptions.constants import GRAVITY, SEA_WATER_DENSITY
from shiproll.descriptions.hull import HullOffsets
from shiproll.descriptions.restoring import DEFAULT_FIT_RANGES, RestoringPolynomial, canonical_terms, symmetry_mask
from shiproll.errors import ShiprollInputError
from shiproll.models.hydrostatics import (HullGeometry, clip_below, hydrostatics, longitudinal_direction,
                                         section_polygon, transverse_direction, trapezoid_weights)
from shiproll.threads import on_threads

#: states per block of the compiled restoring over many states, a block per thread at a time
ROW_BLOCK = 256


@dataclass(frozen=True)
class FloatingHull:
    """A hull at its calm-water equilibrium: level (draft at G) and centre of gravity."""

    offsets: HullOffsets
    draft: float
    centre_of_gravity: np.ndarray  # (x_G, 0, KG) [m]
    volume: float
    density: float = SEA_WATER_DENSITY

    @property
    def weight(self) -> float:
        return self.density * GRAVITY * self.volume


def floating_hull(offsets, kg: float, draft=None, displacement=None, density: float = SEA_WATER_DENSITY):
    """The calm-water equilibrium of a loading (G above the upright centre of buoyancy)."""
    h = hydrostatics(offsets, kg, draft, displacement, density)
    return FloatingHull(offsets, h["draft"], np.array([h["lcb"], 0.0, kg]), h["volume"], density)


def keel_water_level(draft: float, kg: float, z: float, phi: float, theta: float) -> float:
    """Height [m] of the calm water surface above the keel point (x_G, 0, 0) below G, along the earth
    vertical, for heave ``z`` of G and roll ``phi``, pitch ``theta`` about G (the module's signs).

    Notes
    -----
    With the earth vertical n = (-sin theta, sin phi cos theta, cos phi cos theta) in ship axes, G at
    KG - T + z above the calm surface and the keel point at -KG along the ship's z from G, the keel
    point is at z - T + KG (1 - cos phi cos theta): the surface is T - z - KG (1 - cos phi cos theta)
    above it (docs/theory.md eq. 10.3a). A section at station x is then clipped by
    y sin phi + z cos phi = level / cos theta + (x - x_G) tan theta (``HullGeometry.immersion``).
    """
    return draft - z - kg * (1.0 - math.cos(phi) * math.cos(theta))


def _exponential_moments(polygon: np.ndarray, wave_number) -> tuple:
    """The integrals of exp(k z) dA and z exp(k z) dA over a polygon (N, 2) of points (y, z), by Green's
    theorem: of y exp(k z) dz and y z exp(k z) dz around its boundary, exact edge by edge (y and z
    linear along an edge). ``wave_number`` a number (two floats back) or an array of them (two arrays)."""
    k = np.asarray(wave_number, float)
    if len(polygon) < 3:
        return (0.0, 0.0) if k.ndim == 0 else (np.zeros(k.shape), np.zeros(k.shape))
    y0, z0 = polygon[:, 0], polygon[:, 1]
    y1, z1 = np.roll(y0, -1), np.roll(z0, -1)
    dy, dz = y1 - y0, z1 - z0
    kk = k[..., None]  # wave numbers along the first axes, edges along the last
    a = kk * dz
    small = np.abs(a) < 1e-3
    safe = np.where(small, 1.0, a)
    grown = np.exp(safe)
    # E_n = integral_0^1 t^n exp(a t) dt, n = 0, 1, 2 (their series where a is small)
    e0 = np.where(small, 1.0 + a / 2 + a * a / 6 + a**3 / 24, np.expm1(safe) / safe)
    e1 = np.where(small, 0.5 + a / 3 + a * a / 8 + a**3 / 30, (grown * (safe - 1.0) + 1.0) / safe**2)
    e2 = np.where(small, 1 / 3 + a / 4 + a * a / 10 + a**3 / 36, (grown * (safe * safe - 2.0 * safe + 2.0) - 2.0) / safe**3)
    edge = dz * np.exp(kk * z0)
    area = np.sum(edge * (y0 * e0 + dy * e1), axis=-1)
    # y z = y0 z0 + (y0 dz + dy z0) t + dy dz t^2 along the edge
    moment = np.sum(edge * (y0 * z0 * e0 + (y0 * dz + dy * z0) * e1 + dy * dz * e2), axis=-1)
    orientation = 1.0 if np.sum(y0 * z1 - y1 * z0) > 0 else -1.0  # Green's theorem wants it counterclockwise
    if k.ndim == 0:
        return float(orientation * area), float(orientation * moment)
    return orientation * area, orientation * moment


def calm_wet_sections(offsets: HullOffsets, draft: float) -> list:
    """(station, polygon (N, 2) of points (y, z')) of every calm immersed section that has an area, z'
    the height above the calm waterline: the sections whose moments Smith's factors and the pitch
    levers integrate, the same at every wave length."""
    sections = []
    for i, (z, y) in enumerate(offsets.sections):
        wet = clip_below(section_polygon(z, y), np.array([0.0, 1.0]), draft)
        if len(wet) >= 3:
            sections.append((i, wet - np.array([0.0, draft])))
    return sections


def _calm_section_moments(offsets: HullOffsets, draft: float, wave_numbers: np.ndarray, sections=None):
    """The integrals of exp(k z') dA and of z' exp(k z') dA over every calm immersed section, arrays
    (wave numbers, stations) (:func:`_exponential_moments`; zero where a section is dry); ``sections``
    those of :func:`calm_wet_sections`, computed here if not given."""
    area = np.zeros((wave_numbers.size, len(offsets.sections)))
    moment = np.zeros_like(area)
    for i, wet in calm_wet_sections(offsets, draft) if sections is None else sections:
        area[:, i], moment[:, i] = _exponential_moments(wet, wave_numbers)
    return area, moment


def froude_krylov_decay(offsets: HullOffsets, draft: float, wave_number, sections=None) -> np.ndarray:
    """Smith's correction per station: the factor kappa(x) of the effective wave elevation kappa eta.

    Parameters
    ----------
    offsets : HullOffsets
        The hull.
    draft : float
        Calm-water draft [m] (upright, even keel).
    wave_number : float or array
        k = 2 pi / lambda [1/m] (deep water).
    sections : list, optional
        The calm wet sections (:func:`calm_wet_sections`), when the caller keeps them.

    Returns
    -------
    numpy.ndarray, shape (stations,) (or (wave numbers, stations) for an array of them)
        kappa(x) = 1 - (k / B(x)) integral over S(x) of exp(k z') dA, in [0, 1].

    Notes
    -----
    S(x) is the calm immersed section, z' the height above the calm waterline (<= 0) and B(x) the
    calm waterline breadth. The linear incident pressure rho g A exp(k z') cos(k x - chi) on a body,
    by Gauss's theorem over the section's volume closed by the waterline, gives a vertical force per
    unit length rho g eta(x) [B(x) - k integral_S exp(k z') dA] = rho g B(x) kappa(x) eta(x): the force of
    hydrostatic pressure below the effective surface kappa eta (docs/theory.md eq. 10.3b): the Smith
    effect, one factor per section, derived so that each section's linear vertical force is exact.
    kappa of a rectangle B x T is exp(-k T), of a triangle of depth T (1 - exp(-k T)) / (k T); kappa -> 1
    as k -> 0. A section without waterline breadth (B = 0: dry, kappa = 1; wholly under water, as a
    bulb: kappa = 0) has no waterline for the wave to move, and kappa is clipped at 0 where a section
    wider below its waterline than at it would need a negative one (its linear force not represented).

    References
    ----------
    Smith, W. E. (1883). Hogging and sagging strains in a seaway as influenced by wave structure.
    Transactions of the Institution of Naval Architects 24 (the pressure at depth in a wave is that
    of a lower, effective wave).
    """
    k = np.asarray(wave_number, float)
    numbers = np.atleast_1d(k)
    moment, _ = _calm_section_moments(offsets, draft, numbers, sections)
    breadth = np.array([2.0 * offsets.half_breadth(i, draft) for i in range(len(offsets.sections))])
    wide = breadth > 0
    kappa = np.where(moment > 0, 0.0, 1.0)  # no waterline breadth: dry (1) or wholly under water (0)
    kappa[:, wide] = np.maximum(0.0, 1.0 - numbers[:, None] * moment[:, wide] / breadth[wide])
    kappa[numbers == 0.0] = 1.0
    return kappa[0] if k.ndim == 0 else kappa


def froude_krylov_pitch_levers(offsets: HullOffsets, draft: float, kg: float, wave_number, sections=None) -> np.ndarray:
    """The horizontal wave pressure's pitch moment per station: nu(x) = k integral over S(x) of
    (z - z_G) exp(k z') dA [m^2], S(x) the calm immersed section, z' the height above the calm waterline
    and z - z_G = z' - (KG - T) the height above G; shape (stations,), or (wave numbers, stations) for an
    array of ``wave_number`` [1/m] (``sections`` as in :func:`froude_krylov_decay`).

    Notes
    -----
    The linear incident pressure p = rho g A exp(k z') cos(k (x - x_G) - chi) pushes the hull along x
    where its surface slopes fore and aft (bow, stern, transom): by Gauss's theorem over the immersed
    volume (the waterplane lid has n_x = 0) the force per unit volume is -dp/dx, and its moment about
    G's transverse axis (bow down positive) is the integral of (z - z_G)(-dp/dx) dV =
    rho g A sum over stations of nu(x) sin(k (x - x_G) - chi) dx (docs/theory.md eq. 10.3c). The strip
    restoring's vertical pressure (Smith's kappa, eq. 10.3b) does not contain it: without it the pitch
    moment is 5-8 % off Capytaine's Froude-Krylov moment on the default hull (tests/test_capytaine_rao.py).
    Linear in A on the calm hull, as kappa is; nu -> 0 as k -> 0.
    """
    k = np.asarray(wave_number, float)
    numbers = np.atleast_1d(k)
    area, moment = _calm_section_moments(offsets, draft, numbers, sections)
    levers = numbers[:, None] * (moment - (kg - draft) * area)
    return levers[0] if k.ndim == 0 else levers


class HydrostaticRestoring:
    """Z, K, M of a floating hull for any (z, phi, theta, chi), given wave length and amplitude, with
    Smith's correction of the wave pressure's decay with depth (``pressure_decay``; False: none, the
    long-wave form)."""

    def __init__(self, hull: FloatingHull, pressure_decay: bool = True):
        self.hull = hull
        self.geometry = HullGeometry(hull.offsets)
        self.pressure_decay = bool(pressure_decay)
        self._decay: dict = {}  # wave length -> Smith's factors per station
        self._horizontal: dict = {}  # wave length -> (a, b) of the horizontal pressure's pitch moment
        self._calm_sections = None
        self._tabulated = None

    def prepare_waves(self, wave_lengths) -> None:
        """Smith's factors and the horizontal pressure's pitch moment of every wave length [m] of
        ``wave_lengths`` not yet known, in one pass over the calm sections (a map's wave lengths)."""
        lengths = [float(v) for v in np.ravel(wave_lengths) if v and float(v) not in self._decay]
        if not lengths:
            return
        h, x = self.hull, self.geometry.x
        if not self.pressure_decay:
            for length in lengths:
                self._decay[length] = _frozen(np.ones(x.size))
                self._horizontal[length] = _frozen(np.zeros(2))
            return
        if self._calm_sections is None:
            self._calm_sections = calm_wet_sections(h.offsets, h.draft)
        k = 2 * math.pi / np.array(lengths)
        kappa = froude_krylov_decay(h.offsets, h.draft, k, self._calm_sections)
        levers = froude_krylov_pitch_levers(h.offsets, h.draft, float(h.centre_of_gravity[2]), k, self._calm_sections)
        weighted = h.density * GRAVITY * trapezoid_weights(x) * levers
        phase = k[:, None] * (x - h.centre_of_gravity[0])
        # sin(k x' - chi) = sin(k x') cos(chi) - cos(k x') sin(chi)
        moments = np.stack([np.sum(weighted * np.sin(phase), axis=1), -np.sum(weighted * np.cos(phase), axis=1)], axis=1)
        for length, factors, moment in zip(lengths, kappa, moments):
            self._decay[length] = _frozen(factors)
            self._horizontal[length] = _frozen(moment)

    def decay_factors(self, wave_length: float) -> np.ndarray:
        """Smith's kappa(x) per station on a wave of ``wave_length`` [m] (:func:`froude_krylov_decay`;
        ones without ``pressure_decay``), computed once per wave length (:meth:`prepare_waves`)."""
        self.prepare_waves([wave_length])
        return self._decay[float(wave_length)]

    def horizontal_pitch_moment(self, wave_length: float | None) -> np.ndarray:
        """(a, b) [N m per m of wave amplitude] of the horizontal wave pressure's pitch moment
        A (a cos chi + b sin chi) on a wave of ``wave_length`` [m] (:func:`froude_krylov_pitch_levers`,
        the stations summed by the trapezoid rule; zero in calm water and without ``pressure_decay``: the
        long-wave form takes the pressure as vertical, as the paper's strip restoring does)."""
        if not wave_length:
            return np.zeros(2)
        self.prepare_waves([wave_length])
        return self._horizontal[float(wave_length)]

    def forces(self, z, phi, theta, chi=0.0, wave_length=None, amplitude=0.0):
        """(Z [N], K [N m], M [N m]) at one state."""
        h, geom = self.hull, self.geometry
        x_g = h.centre_of_gravity[0]
        level = keel_water_level(h.draft, h.centre_of_gravity[2], z, phi, theta)
        if amplitude:
            k = 2 * math.pi / wave_length
            level = level + self.decay_factors(wave_length) * amplitude * np.cos(k * (geom.x - x_g) - chi)
        imm = geom.immersion(level, phi, theta, x_g)
        rho_g = h.density * GRAVITY
        lever = imm.centre - h.centre_of_gravity
        horizontal = self.horizontal_pitch_moment(wave_length if amplitude else None)
        return (rho_g * imm.volume - h.weight,
                rho_g * imm.volume * float(lever @ transverse_direction(phi)),
                -rho_g * imm.volume * float(lever @ longitudinal_direction(phi, theta))
                + amplitude * (horizontal[0] * math.cos(chi) + horizontal[1] * math.sin(chi)))

    def forces_many(self, states, wave_length=None, amplitude=0.0):
        """Rows (z, phi, theta, chi) -> array (n, 3) of (Z, K, M)."""
        return np.array([self.forces(*s[:3], s[3] if len(s) > 3 else 0.0, wave_length, amplitude) for s in states])

    def tabulated(self) -> "TabulatedRestoring":
        """This restoring from its section table at the default grid (:class:`TabulatedRestoring`), built
        once per hull and loading (the tables of equal hulls are shared: a model resolved again does
        not build its table again)."""
        if self._tabulated is None:
            h, g = self.hull, self.geometry
            key = (g._py.tobytes(), g._pz.tobytes(), g._counts.tobytes(), g.x.tobytes(), float(h.draft),
                   h.centre_of_gravity.tobytes(), float(h.volume), float(h.density), self.pressure_decay)
            if key not in _TABLES:
                if len(_TABLES) >= 4:  # a few hulls a session; each table is tens of MB
                    _TABLES.pop(next(iter(_TABLES)))
                _TABLES[key] = TabulatedRestoring(self)
            self._tabulated = _TABLES[key]
        return self._tabulated

    def kernel_arguments(self) -> tuple:
        """The hull as the plain arrays and numbers of ``shiproll.models._restoring_kernel``:
        (py, pz, starts, counts, x, draft, centre_of_gravity, weight, density)."""
        h, g = self.hull, self.geometry
        return (g._py, g._pz, g._starts, g._counts, np.ascontiguousarray(g.x, dtype=float), float(h.draft),
                np.ascontiguousarray(h.centre_of_gravity, dtype=float), float(h.weight), float(h.density))

    def forces_batch(self, states, wave_length=None) -> np.ndarray:
        """Rows (z, phi, theta, A, chi) -> (n, 3) of (Z, K, M) by the compiled kernel, blocks of rows on threads."""
        from shiproll.models._restoring_kernel import exact_restoring_batch

        states = batch_states(states, wave_length)
        k = 2 * math.pi / wave_length if wave_length else 0.0
        decay = self.decay_factors(wave_length) if wave_length else np.ones(self.geometry.x.size)
        out = np.empty((states.shape[0], 3))
        hull, decay = self.kernel_arguments(), np.ascontiguousarray(decay)
        on_threads(lambda a, b: exact_restoring_batch(*hull, k, decay, states[a:b], out[a:b]), len(states), ROW_BLOCK)
        return add_horizontal_pitch_moment(out, states, self.horizontal_pitch_moment(wave_length))


_TABLES: dict = {}


def _frozen(array: np.ndarray) -> np.ndarray:
    array.setflags(write=False)
    return array


def batch_states(states, wave_length) -> np.ndarray:
    """``states`` as the batch kernels take them, (n, 5) contiguous rows (z, phi, theta, A, chi); a
    one-line error for another shape, or for a wave amplitude without a ``wave_length``."""
    states = np.ascontiguousarray(np.atleast_2d(np.asarray(states, dtype=float)))
    if states.shape[1] != 5:
        raise ShiprollInputError(f"states: expected rows (z, phi, theta, A, chi), received shape {states.shape}")
    if wave_length is None and np.any(states[:, 3] != 0):
        raise ShiprollInputError("wave_length: needed for states with a wave amplitude")
    return states


def add_horizontal_pitch_moment(out: np.ndarray, states: np.ndarray, moment: np.ndarray) -> np.ndarray:
    """``out`` (n, 3) of (Z, K, M) with the horizontal wave pressure's pitch moment
    A (a cos chi + b sin chi) added to M, ``states`` rows (z, phi, theta, A, chi), ``moment`` (a, b)."""
    out[:, 2] += states[:, 3] * (moment[0] * np.cos(states[:, 4]) + moment[1] * np.sin(states[:, 4]))
    return out


#: Roll [rad] of the states that give the linearisation about upright (K / phi and Z, M at phi -> 0
#: to a relative 1e-6: the next terms are phi^2 smaller).
UPRIGHT_ROLL = 1e-3
#: Calm states near the equilibrium added to the first step of the fit (heave and pitch scaled by
#: NEAR_SCALE, rows weighted NEAR_WEIGHT): the calm linear stiffnesses then are the exact ones at
#: equilibrium to about 0.1 % whatever the box (the upright roll stiffness sets the tongues).
NEAR_EQUILIBRIUM, NEAR_SCALE, NEAR_WEIGHT = 64, 0.02, 10.0


def fit_states(heave_range: float, roll_range: float, pitch_range: float, max_amplitude: float,
               samples: int = 1024) -> tuple[np.ndarray, np.ndarray]:
    """The two sets of states of the fit, each (samples // 2, 5) rows (z, phi, theta, A, chi):
    near upright (phi = ``UPRIGHT_ROLL``) and through the box, from a scrambled Sobol sequence
    (fixed scrambling) filling |z| <= heave_range, 0 <= phi <= roll_range, |theta| <= pitch_range,
    0 <= A <= max_amplitude and 0 <= chi < 2 pi.

    Only phi >= 0: the exact restoring and the form are both even (Z, M) or odd (K) in phi, so the
    mirrored states would add nothing to the least squares.
    """
    from scipy.stats import qmc

    sobol = qmc.Sobol(5, scramble=True, seed=20070101)
    unit = sobol.random_base2(max(1, math.ceil(math.log2(samples))))[: 2 * (samples // 2)]
    low = np.array([-heave_range, 0.0, -pitch_range, 0.0, 0.0])
    high = np.array([heave_range, roll_range, pitch_range, max_amplitude, 2 * math.pi])
    states = low + unit * (high - low)
    upright, box = states[0::2].copy(), states[1::2]
    upright[:, 1] = UPRIGHT_ROLL
    return upright, box


def _basis(exponents, harmonic, states, scales):
    """Design matrix of the terms at the states, each variable divided by its scale (conditioning)."""
    scaled = states[:, :4] / scales
    chi = states[:, 4]
    cols = np.prod(scaled[:, None, :] ** exponents[None, :, :], axis=2)
    wave = np.where(harmonic > 0, np.cos(np.abs(harmonic) * chi[:, None]),
                    np.where(harmonic < 0, np.sin(np.abs(harmonic) * chi[:, None]), 1.0))
    return cols * wave


class _Design:
    """The four-step least squares of the three forces over the state sets (reused across wave
    lengths and hulls). The calm-water terms (no power of A) come from calm states only, so that they
    are the hull's own, the same at every wave length; the wave terms from the wave states, on what
    the calm terms leave. Within each, first the terms of order 0 and 1 in phi at the upright states
    (the linearisation about upright, which sets the onset of parametric roll), then the terms of
    order 2 and 3 in phi through the box, on what those leave."""

    def __init__(self, ranges, samples):
        upright, box = fit_states(*ranges, samples=samples)
        calm_upright, calm_box = upright.copy(), box.copy()
        calm_upright[:, 3:] = 0.0
        calm_box[:, 3:] = 0.0
        # the calm linear stiffnesses are the hull's own at equilibrium (as the Taylor coefficients of
        # the Neves-Rodriguez form are), not a mean over the box: states near the equilibrium, weighted
        near = calm_upright[:NEAR_EQUILIBRIUM].copy()
        near[:, [0, 2]] *= NEAR_SCALE
        calm_upright = np.vstack([calm_upright, near])
        self.weights = [np.concatenate([np.ones(len(calm_upright) - len(near)), np.full(len(near), NEAR_WEIGHT)]),
                        None, None, None]
        self.sets = (calm_upright, upright, calm_box, box)
        self.states = np.vstack(self.sets)
        self.exponents, self.harmonic = canonical_terms()
        scales = np.array([r if r > 0 else 1.0 for r in ranges])
        self.unscale = 1.0 / np.prod(scales[None, :] ** self.exponents, axis=1)
        allowed = symmetry_mask(self.exponents)
        allowed[:, np.all(self.exponents == 0, axis=1)] = False  # no constant: the calm equilibrium is force-free
        self.bases = [_basis(self.exponents, self.harmonic, states, scales) for states in self.sets]
        weighted = [basis if w is None else basis * w[:, None] for basis, w in zip(self.bases, self.weights)]
        low_roll, calm = self.exponents[:, 1] <= 1, self.exponents[:, 3] == 0
        in_step = (low_roll & calm, low_roll & ~calm, ~low_roll & calm, ~low_roll & ~calm)
        self.columns = [[np.flatnonzero(allowed[f] & step) for step in in_step] for f in range(3)]
        self.solvers = [[np.linalg.pinv(basis[:, cols]) for basis, cols in zip(weighted, columns)]
                        for columns in self.columns]
        self.bounds = np.cumsum([0] + [states.shape[0] for states in self.sets])

    def solve(self, forces):
        """Coefficients (3, n) from the exact forces at ``self.states`` (the sets in order)."""
        scaled = np.zeros((3, self.exponents.shape[0]))
        for f in range(3):
            for step, (cols, solver) in enumerate(zip(self.columns[f], self.solvers[f])):
                rows = slice(self.bounds[step], self.bounds[step + 1])
                # what the earlier steps' terms already give at these states
                known = self.bases[step] @ scaled[f]
                residual = forces[rows, f] - known
                if self.weights[step] is not None:
                    residual = residual * self.weights[step]
                scaled[f, cols] = solver @ residual
        return scaled * self.unscale


@functools.lru_cache(maxsize=8)
def _design(ranges: tuple, samples: int) -> _Design:
    """The design of a box, built once: it does not depend on the hull or the wave length."""
    return _Design(ranges, samples)


def _fit_ranges(heave_range, roll_range, pitch_range, max_amplitude):
    ranges = []
    for name, value in (("heave_range", heave_range), ("roll_range", roll_range), ("pitch_range", pitch_range),
                        ("max_amplitude", max_amplitude)):
        if not (isinstance(value, (int, float, np.floating, np.integer)) and math.isfinite(value) and value >= 0):
            raise ShiprollInputError(f"{name}: expected a finite number >= 0, received {value!r}")
        ranges.append(float(value))
    if not all(ranges[:2]):
        raise ShiprollInputError(f"heave_range, roll_range: expected both > 0, received {ranges[0]!r}, {ranges[1]!r}")
    return tuple(ranges)


def fit_restoring_polynomials(restoring: HydrostaticRestoring, wave_lengths, *,
                              heave_range: float = DEFAULT_FIT_RANGES[0], roll_range: float = DEFAULT_FIT_RANGES[1],
                              pitch_range: float = DEFAULT_FIT_RANGES[2], max_amplitude: float = DEFAULT_FIT_RANGES[3],
                              samples: int = 1024) -> list[RestoringPolynomial]:
    """:func:`fit_restoring_polynomial` at each of ``wave_lengths`` [m] (one set of states, one design)."""
    ranges = _fit_ranges(heave_range, roll_range, pitch_range, max_amplitude)
    if not (isinstance(samples, (int, np.integer)) and samples >= 128):
        raise ShiprollInputError(f"samples: expected an integer >= 128, received {samples!r}")
    design = _design(ranges, int(samples))
    name = restoring.hull.offsets.name
    out = []
    # the calm states (sets 0 and 2) do not see the wave: their exact forces once for every wave length
    calm = [slice(design.bounds[0], design.bounds[1]), slice(design.bounds[2], design.bounds[3])]
    forces = np.empty((design.states.shape[0], 3))
    for rows in calm:
        forces[rows] = restoring.forces_batch(design.states[rows], None)
    wave = [slice(design.bounds[1], design.bounds[2]), slice(design.bounds[3], design.bounds[4])]
    for wave_length in np.atleast_1d(np.asarray(wave_lengths, dtype=float)):
        if not (math.isfinite(wave_length) and wave_length > 0):
            raise ShiprollInputError(f"wave_length: expected a finite length > 0 m, received {wave_length!r}")
        for rows in wave:
            forces[rows] = restoring.forces_batch(design.states[rows], float(wave_length))
        out.append(RestoringPolynomial(design.exponents, design.harmonic, design.solve(forces), float(wave_length), ranges,
                                       f"least-squares fit to the exact restoring of {name} ({samples} states)"))
    return out


def fit_restoring_polynomial(restoring: HydrostaticRestoring, wave_length: float, *,
                             heave_range: float = DEFAULT_FIT_RANGES[0], roll_range: float = DEFAULT_FIT_RANGES[1],
                             pitch_range: float = DEFAULT_FIT_RANGES[2], max_amplitude: float = DEFAULT_FIT_RANGES[3],
                             samples: int = 1024) -> RestoringPolynomial:
    """The third-order restoring of the hull at one wave length, fitted to its exact restoring.

    Parameters
    ----------
    restoring : HydrostaticRestoring
        The exact restoring of the floating hull (the reference).
    wave_length : float
        Wave length [m].
    heave_range, roll_range, pitch_range : float
        Half-ranges of the fit: |z| [m], |phi| [rad], |theta| [rad].
    max_amplitude : float
        Largest wave amplitude [m] of the fit (0 to it).
    samples : int
        Number of states (z, phi, theta, A, chi) of the least squares (:func:`fit_states`).

    Returns
    -------
    RestoringPolynomial
        The 56-term table of ``canonical_terms`` (the constant zero).

    Notes
    -----
    The form is that of Neves et al. (2007) (the restoring C(s, zeta) of their eq. 1, the third-order model of Neves &
    Rodríguez, refs. 7-8): Z, K, M polynomials in (z, phi, theta, A) of total order <= 3 with
    port-starboard symmetry, each coefficient a Fourier series in chi with the harmonics of its
    power of A (``shiproll.descriptions.restoring``). Its coefficients are the linear least-squares
    fit, over states AND amplitudes AND phases spread through the box, to the exact restoring of the
    wetted hull (``HydrostaticRestoring.forces``, here by the compiled batch kernel): one fit covers
    every amplitude up to ``max_amplitude``, so that the first-harmonic terms are the linear
    Froude-Krylov forces and the A^2, A^3 terms their amplitude dependence. A fit over the box
    rather than a Taylor expansion at the equilibrium: the form is used over the whole box (roll to
    the steady amplitudes of a map), where a Taylor series of the same order is worse. The calm
    constant is held at zero (the loading floats at equilibrium). Cost: one exact restoring per
    state (about 20 microseconds on the default 41-station hull), a few tens of ms per wave length
    on one core (benchmarks/bench_restoring.py).
    """
    return fit_restoring_polynomials(restoring, [wave_length], heave_range=heave_range, roll_range=roll_range,
                                     pitch_range=pitch_range, max_amplitude=max_amplitude, samples=samples)[0]


#: The section table of :class:`TabulatedRestoring`: heel nodes every TABLE_HEEL_STEP [rad] over
#: [0, pi] and TABLE_LEVELS waterline heights per station over the section's reach at any heel
#: (docs/theory.md section 10.3 gives the errors of this grid against the direct clipping).
TABLE_HEEL_STEP = math.radians(0.75)
TABLE_LEVELS = 80


class TabulatedRestoring:
    """The exact restoring of :class:`HydrostaticRestoring` from a table of its sections, for
    compiled speed (``shiproll.models._restoring_kernel.tabulated_restoring``).

    In head and following seas the water surface is level across each section, so each section's
    immersed area and first moments (A y, A z in section axes) are functions of two numbers, its
    waterline height h (y sin phi + z cos phi <= h, h = level / cos theta + (x - x_G) tan theta) and
    the heel phi. They are tabulated once per hull by the same clipping as the direct evaluation,
    with their exact derivatives in h (the waterline chord c and its moments c y_c, c z_c), at heel
    nodes every ``heel_step`` over [0, pi] (A, A z even in phi, A y odd: half the heels) and, for each
    interval between two heel nodes and each station, ``levels`` waterline heights from the section's
    lowest to its highest point at either heel of the interval (dry below, wholly immersed above, both
    exact). A state's values are blended linearly between the two heel nodes around phi and
    interpolated by the cubic Hermite polynomial in h. The stations, trapezoid rule, Smith factors and
    force and moment assembly are those of the direct evaluation (docs/theory.md section 10.3).

    ``table`` (heel intervals, stations, levels, 12): per level the six values at the interval's first
    heel node (A, A y, A z, then their level derivatives) and the same six at its second node less
    those; ``level_low``, ``level_step`` (heel intervals, stations) [m].
    """

    def __init__(self, restoring: HydrostaticRestoring, heel_step: float = TABLE_HEEL_STEP,
                 levels: int = TABLE_LEVELS):
        from shiproll.models._restoring_kernel import N_TABLE_VALUES, build_section_table

        if not (math.isfinite(heel_step) and 0 < heel_step <= math.pi / 4):
            raise ShiprollInputError(f"heel_step: expected 0 < heel_step <= pi / 4 rad, received {heel_step!r}")
        if not (isinstance(levels, (int, np.integer)) and levels >= 8):
            raise ShiprollInputError(f"levels: expected an integer >= 8, received {levels!r}")
        self.restoring = restoring
        geometry = restoring.geometry
        n_heel = int(math.ceil(math.pi / heel_step - 1e-9)) + 1
        self.heel_step = math.pi / (n_heel - 1)
        heels = self.heel_step * np.arange(n_heel)
        low, high = np.empty((n_heel, geometry.x.size)), np.empty((n_heel, geometry.x.size))
        for k, (s, n) in enumerate(zip(geometry._starts, geometry._counts)):
            # every vertex's height across the heeled section: the waterlines that cut it lie between
            height = np.outer(np.sin(heels), geometry._py[s:s + n]) + np.outer(np.cos(heels), geometry._pz[s:s + n])
            low[:, k], high[:, k] = height.min(axis=1), height.max(axis=1)
        # each heel interval's levels reach over the section at both of its heel nodes
        self.level_low = np.ascontiguousarray(np.minimum(low[:-1], low[1:]))
        self.level_step = np.ascontiguousarray((np.maximum(high[:-1], high[1:]) - self.level_low) / (levels - 1))
        self.table = np.empty((n_heel - 1, geometry.x.size, int(levels), N_TABLE_VALUES))
        build_section_table(geometry._py, geometry._pz, geometry._starts, geometry._counts, self.level_low,
                            self.level_step, self.heel_step, self.table)
        self.table.setflags(write=False)
        # upright (the Floquet map's orbit) a third of the entries: A, A z and their level derivatives at
        # heel 0, and d(A y)/dphi with its level derivative (the first interval's A y difference over the
        # heel step: the table's blend is linear in the heel), on the first interval's levels
        first = self.table[0]
        self.upright = np.ascontiguousarray(np.stack(
            [first[..., 0], first[..., 2], first[..., 3], first[..., 5], first[..., 7] / self.heel_step,
             first[..., 10] / self.heel_step], axis=-1))
        self.upright.setflags(write=False)
        self.weights = trapezoid_weights(geometry.x)

    def kernel_arguments(self) -> tuple:
        """The table and the hull as the kernel takes them: (table, level_low, inverse_level_step,
        level_step, heel_step, x, weights, draft, centre_of_gravity, weight, density)."""
        h = self.restoring.hull
        return (self.table, self.level_low, 1.0 / self.level_step, self.level_step, self.heel_step,
                np.ascontiguousarray(self.restoring.geometry.x, dtype=float), self.weights, float(h.draft),
                np.ascontiguousarray(h.centre_of_gravity, dtype=float), float(h.weight), float(h.density))

    def upright_arguments(self) -> tuple:
        """The upright table and the hull as ``upright_restoring`` takes them: (upright, level_low,
        inverse_level_step, level_step of the first heel interval, heel_step, x, weights, draft,
        centre_of_gravity, weight, density)."""
        (_, low, inverse, step, *rest) = self.kernel_arguments()
        return (self.upright, low[0], inverse[0], step[0], *rest)

    def wave_factors(self, wave_length: float | None) -> tuple[np.ndarray, np.ndarray]:
        """kappa_s cos(k (x_s - x_G)), kappa_s sin(k (x_s - x_G)) per station on a wave of ``wave_length``
        [m] (zeros for calm water): the incident elevation A cos(k (x - x_G) - chi) with Smith's
        factor kappa_s (:func:`froude_krylov_decay`), by angle addition."""
        x = self.restoring.geometry.x
        if not wave_length:
            return np.zeros(x.size), np.zeros(x.size)
        k = 2 * math.pi / wave_length
        kappa = self.restoring.decay_factors(wave_length)
        phase = k * (x - self.restoring.hull.centre_of_gravity[0])
        return np.ascontiguousarray(kappa * np.cos(phase)), np.ascontiguousarray(kappa * np.sin(phase))

    def forces_batch(self, states, wave_length=None) -> np.ndarray:
        """Rows (z, phi, theta, A, chi) -> (n, 3) of (Z, K, M), as ``HydrostaticRestoring.forces_batch``."""
        from shiproll.models._restoring_kernel import tabulated_restoring_batch

        states = batch_states(states, wave_length)
        out = np.empty((states.shape[0], 3))
        cos_rows, sin_rows = (np.broadcast_to(factor, (states.shape[0], factor.size))
                              for factor in self.wave_factors(wave_length))
        table = self.kernel_arguments()
        on_threads(lambda a, b: tabulated_restoring_batch(*table, cos_rows[a:b], sin_rows[a:b], states[a:b], out[a:b]),
                   len(states), ROW_BLOCK)
        return add_horizontal_pitch_moment(out, states, self.restoring.horizontal_pitch_moment(wave_length))

    def forces_on_waves(self, states, wave_rows) -> np.ndarray:
        """Rows (z, phi, theta, A, chi) -> (n, 3) of (Z, K, M), each state on its own wave: ``wave_rows``
        (n, 2 stations + 2), the rows the coupled model's parameter columns carry after its parameters
        (``wave_factors`` of the state's wave length, then its ``horizontal_pitch_moment``)."""
        from shiproll.models._restoring_kernel import tabulated_restoring_batch

        states = batch_states(states, 1.0)
        stations = self.weights.size
        rows = np.ascontiguousarray(wave_rows, dtype=float)
        if rows.shape != (states.shape[0], 2 * stations + 2):
            raise ShiprollInputError(f"wave_rows: expected shape {(states.shape[0], 2 * stations + 2)}, received "
                                     f"{rows.shape}")
        out = np.empty((states.shape[0], 3))
        table = self.kernel_arguments()
        on_threads(lambda a, b: tabulated_restoring_batch(*table, rows[a:b, :stations],
                                                          rows[a:b, stations:2 * stations], states[a:b], out[a:b]),
                   len(states), ROW_BLOCK)
        out[:, 2] += states[:, 3] * (rows[:, -2] * np.cos(states[:, 4]) + rows[:, -1] * np.sin(states[:, 4]))
        return out

    def forces(self, z, phi, theta, chi=0.0, wave_length=None, amplitude=0.0):
        """(Z [N], K [N m], M [N m]) at one state, as ``HydrostaticRestoring.forces``."""
        row = self.forces_batch([[z, phi, theta, amplitude, chi]], wave_length if amplitude else None)[0]
        return float(row[0]), float(row[1]), float(row[2])
