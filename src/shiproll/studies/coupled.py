"""Time series and limits-of-stability maps of the coupled model of Neves et al. (2007)
(docs/theory.md section 11): a model file (``shiproll.descriptions.coupled``) made into parameter
columns for the compiled right-hand side (``shiproll.models.coupled``), run for all grid points at
once by the batched RK4 integrator (``shiproll.solvers.batch``) or point by point by scipy.

Frequencies: the map's frequency axis is w_e / w4 with w4 the calm-water roll natural frequency of
the ship with its tank fluid frozen (the tank tuning reference). For each w_e the wave frequency w
and length lambda come from the encounter relation at the Froude number (head seas
w_e = w + w^2 U / g; following seas w_e = w - w^2 U / g, its lower root: the longer of the two waves
that overtake the ship). Heave and pitch added mass and radiation damping are read at w_e, the roll added inertia is
the ship's (at w4, where parametric roll responds), diffraction at w. At forward speed the heave-pitch
coefficients take the Salvesen-Tuck-Faltinsen speed terms and the pitch diffraction moment their
U / (i w_e) term (``shiproll.models.forward_speed``), unless the model's radiation is "zero-speed".
"""

import json
import math
from dataclasses import dataclass, replace
from functools import partial

import numpy as np
import xarray as xr

from shiproll.descriptions.constants import GRAVITY
from shiproll.descriptions.coupled import (HULL_KINDS, IKEDA, RADIATION_DEFAULT, TANK_KINDS, HullModelShip,
                                           MathieuRoll, ModelFile, RunSettings, TankPlacement)
from shiproll.descriptions.hydrodynamics import RadiationTable
from shiproll.descriptions.ship import RollShip
from shiproll.descriptions.waves import BREAKING_STEEPNESS, wave_frequencies_met_at
from shiproll.errors import ShiprollInputError, warn
from shiproll.models import active_tank
from shiproll.models import coupled as kernel
from shiproll.models.active_tank import initial_controller_states
from shiproll.models.coupled_tank import tank_parameters
from shiproll.models.forward_speed import diffraction_at_speed, salvesen_tuck_faltinsen
from shiproll.models.hydrostatics import hydrostatics
from shiproll.models.restoring import HydrostaticRestoring, fit_restoring_polynomials, floating_hull
from shiproll.solvers import batch
from shiproll.solvers.settings import FIXED_STEP
from shiproll.studies.provenance import coordinate, provenance

STABLE, UNSTABLE, CAPSIZED, FAILED = 0, 1, 2, 3
STATE_NAMES = ("stable", "unstable", "capsized", "failed")
UNIT_DISPLACEMENT = 1000.0  # [kg] the scale of a roll-mathieu model given without displacement (it scales out)


# The fit box of the coupled model's restoring, one for every map of a model (a point's result must
# not depend on the grid it sits in): heave [m], roll, pitch [rad], the largest wave amplitude [m].
# A larger box holds more of the largest motions but fits the rest worse (default hull, K RMS error
# 11 % of its largest value calm and 15 % at A = 0.6 m in this box, 15 % and 19 % for |z| <= 1 m,
# |theta| <= 0.2 rad, where the deck edge at the ends goes under); the calm stiffnesses are the exact
# ones at equilibrium in any box. A map records where its motions leave the box (docs/theory.md 11.4).
FIT_BOX = (0.8, 0.6, 0.15, 1.0)
# exact states per fit: half the default of a single fit, as accurate on this box (errors within 1 %
# of themselves) and half the cost of a map's coefficients
FIT_SAMPLES = 512


@dataclass(frozen=True)
class CoupledModel:
    """A model ready to run: the ship's roll description, its hull restoring and hydrodynamic table
    (hull kinds), the tank and the capsize angle, all plain descriptions."""

    kind: str
    roll: RollShip
    natural_frequency: float
    capsize_angle: float
    tank: TankPlacement | None = None
    restoring: HydrostaticRestoring | None = None
    restoring_mode: str = "exact"
    radiation: RadiationTable | None = None
    pitch_inertia: float = 0.0
    cubic_roll_damping: float = 0.0
    length: float | None = None
    gm_variation_per_amplitude: float | None = None
    fit_box: tuple = FIT_BOX
    name: str = "ship"
    radiation_mode: str = RADIATION_DEFAULT  # heave-pitch speed terms (shiproll.models.forward_speed) or "zero-speed"
    # "ikeda": roll damping from the hull at each run's speed (:func:`roll_damping_at`) with the
    # hull's particulars for it (``shiproll.studies.damping.hull_particulars``); "given": the file's
    roll_damping_source: str = "given"
    ikeda_hull: dict | None = None

    @property
    def hull(self) -> bool:
        return self.kind in HULL_KINDS


# the amplitude at which a map's attrs state the equivalent linear damping ratio of B1, B2, B3
DAMPING_RATIO_AMPLITUDE_DEG = 10.0


def roll_damping_at(model: CoupledModel, froude_number: float) -> dict:
    """The roll damping moment B1 phi' + B2 phi'|phi'| + B3 phi'^3 of a model at Froude number
    ``froude_number``: the file's (``given``), or the hull's simplified Ikeda estimate with Ikeda's
    forward-speed terms at U = Fn sqrt(g L) and the roll natural frequency w4, fitted over roll
    amplitudes 2-30 deg (``shiproll.studies.damping.nonlinear_roll_damping``; docs/theory.md 11.8).

    Returns
    -------
    dict
        source (text), b1 [N m s/rad], b2 [N m s^2/rad^2], b3 [N m s^3/rad^3], lift [N m s/rad] (the
        hull lift in b1; 0 when given), fit_error, outside (the Ikeda ranges the hull leaves),
        damping_ratio_linear (b1 of critical) and damping_ratio_at (the equivalent linear damping of
        b1, b2, b3 of critical at :data:`DAMPING_RATIO_AMPLITUDE_DEG`).
    """
    from shiproll.models.wave_gz_roll import equivalent_linear_damping

    roll, w4 = model.roll, model.natural_frequency
    if model.roll_damping_source == IKEDA:
        from shiproll.studies.damping import nonlinear_roll_damping

        speed = froude_number * math.sqrt(GRAVITY * model.length)
        fit = nonlinear_roll_damping(None, w4, speed, hull=model.ikeda_hull)
        b1, b2, b3 = fit["b1"], fit["b2"], fit["b3"]
        out = {"source": f"simplified Ikeda estimate of the hull at Fn {froude_number:.4g} (U = {speed:.4g} m/s) and "
                         f"w4 = {w4:.4g} rad/s, with Ikeda's lift and speed terms, fitted as B1 + B2 phi'|phi'| + "
                         "B3 phi'^3 over 2-30 deg", "lift": fit["lift"], "fit_error": fit["fit_error"],
               "outside": list(fit["outside"])}
    else:
        b1, b2, b3 = roll.roll_damping, roll.quadratic_roll_damping, model.cubic_roll_damping
        out = {"source": "given in the model file", "lift": 0.0, "fit_error": 0.0, "outside": []}
    critical = 2.0 * math.sqrt(roll.total_inertia * roll.roll_stiffness) if roll.roll_stiffness > 0 else math.nan
    at = equivalent_linear_damping(b1, b2, b3, w4, math.radians(DAMPING_RATIO_AMPLITUDE_DEG))
    return {**out, "b1": b1, "b2": b2, "b3": b3, "damping_ratio_linear": b1 / critical,
            "damping_ratio_at": at / critical}


def roll_with_damping(model: CoupledModel, froude_number: float) -> RollShip:
    """The model's roll description with its linear and quadratic damping at ``froude_number``
    (:func:`roll_damping_at`), for the studies that take a ``RollShip`` (Mathieu threshold, tank RAO)."""
    d = roll_damping_at(model, froude_number)
    return replace(model.roll, roll_damping=max(d["b1"], 0.0), quadratic_roll_damping=max(d["b2"], 0.0))


def roll_damping_attrs(model: CoupledModel, froude_number: float) -> dict:
    """The roll damping of a run as result attrs: its source, B1, B2, B3, the lift part and the
    equivalent damping ratios (:func:`roll_damping_at`)."""
    d = roll_damping_at(model, froude_number)
    return {"roll_damping_source": d["source"], "roll_damping_linear": d["b1"], "roll_damping_quadratic": d["b2"],
            "roll_damping_cubic": d["b3"], "roll_damping_lift": d["lift"], "roll_damping_fit_error": d["fit_error"],
            "roll_damping_outside_ranges": ", ".join(d["outside"]) or "none",
            "roll_damping_ratio_linear": d["damping_ratio_linear"],
            f"roll_damping_ratio_at_{DAMPING_RATIO_AMPLITUDE_DEG:g}_deg": d["damping_ratio_at"]}


def resolve_model(model: ModelFile, table: xr.Dataset | None = None, *, progress=None, notify=None) -> CoupledModel:
    """The runnable model of a model file: hydrostatics, GZ and restoring from the hull, the
    hydrodynamic table (``table`` if given, else the file's, else :func:`_hull_table`), the capsize
    angle (the run's, else the hull's angle of vanishing stability). ``progress`` and ``notify``
    report a Capytaine run for the table (``shiproll.studies.hydrodynamics.capytaine_coefficients``)."""
    from shiproll.studies.hydrodynamics import radiation_table
    from shiproll.studies.hull import vanishing_angle
    from shiproll.studies.ship import roll_ship

    tank = model.tank if model.kind in TANK_KINDS else None
    if isinstance(model.ship, MathieuRoll):
        spec = model.ship
        scaled = spec if spec.displacement is not None else replace(spec, displacement=UNIT_DISPLACEMENT)
        roll = scaled.roll_ship()
        capsize = model.run.capsize_angle if model.run.capsize_angle is not None else spec.capsize_angle
        return CoupledModel(model.kind, roll, spec.natural_frequency, math.inf if capsize is None else capsize, tank,
                            gm_variation_per_amplitude=spec.gm_variation_per_amplitude, name=spec.name)
    ship: HullModelShip = model.ship
    loading = ship.ship.loading
    roll = roll_ship(ship.ship)
    statics = hydrostatics(loading.offsets, loading.kg, loading.draft, loading.displacement, loading.density, loading.trim)
    if table is None:
        table = hydrodynamic_table(model, statics, progress=progress, notify=notify)
    vanishing = vanishing_angle(np.degrees(roll.gz_table.heel), roll.gz_table.gz)  # [deg], NaN if GZ never vanishes
    capsize = math.radians(vanishing) if math.isfinite(vanishing) else math.radians(90.0)
    if model.run.capsize_angle is not None:
        capsize = model.run.capsize_angle
    if tank is not None:
        from shiproll.descriptions.tank import check_tank_fits, check_tank_mass

        # G above the upright centre of buoyancy; the tank's own longitudinal_position (L_x) places it from G
        check_tank_fits(tank.tank, loading.offsets, loading.kg, float(statics["lcb"]), f"{model.path} [tank]")
        check_tank_mass(tank.tank, roll.displacement, f"{model.path} [tank]")
    ikeda_hull = None
    if ship.roll_damping == IKEDA:
        from shiproll.studies.damping import hull_particulars

        ikeda_hull = hull_particulars(loading)
    return CoupledModel(
        model.kind, roll, roll.natural_frequency, capsize, tank,
        HydrostaticRestoring(floating_hull(loading.offsets, loading.kg, loading.draft, loading.displacement, loading.density)),
        model.restoring, radiation_table(table), statics["displacement"] * ship.pitch_radius_of_gyration**2,
        ship.cubic_roll_damping, loading.offsets.length, name=ship.ship.name, radiation_mode=model.radiation,
        roll_damping_source=ship.roll_damping, ikeda_hull=ikeda_hull)


def hydrodynamic_table(model: ModelFile, statics: dict | None = None, *, progress=None, notify=None) -> xr.Dataset:
    """The hydrodynamic table of a hull kind's model file: the file's ``hydrodynamics``, else
    :func:`_hull_table` of its loading (``statics``: its hydrostatics if already computed;
    ``progress``, ``notify``: as ``capytaine_coefficients`` takes them, for a Capytaine run)."""
    ship: HullModelShip = model.ship
    if ship.hydrodynamics is not None:
        return _read_table(ship.hydrodynamics, model.path)
    loading = ship.ship.loading
    if statics is None:
        statics = hydrostatics(loading.offsets, loading.kg, loading.draft, loading.displacement, loading.density, loading.trim)
    return _hull_table(loading, statics, progress, notify)


def _hull_table(loading, statics, progress=None, notify=None) -> xr.Dataset:
    """The hydrodynamic table of a hull loading: the bundled one for the default ship's loading (the
    same offsets, whatever the hull's name or file, KG and draft), else computed with Capytaine on
    the hull (extra ``bem``; cached on disk) at the bundled table's frequencies, headings and panel size."""
    from shiproll.descriptions.hull import same_offsets
    from shiproll.descriptions.presets import hull_preset
    from shiproll.studies import hydrodynamics as hd

    bundled = hd.precomputed_trawler()
    inputs = json.loads(bundled.attrs["inputs"])
    same = (abs(loading.kg - inputs["kg"]) < 1e-6 and abs(statics["draft"] - inputs["draft"]) < 1e-6
            and loading.density == inputs["density"] and same_offsets(loading.offsets, hull_preset("trawler")))
    if same:
        return bundled
    return hd.capytaine_coefficients(loading.offsets, loading.kg, hd.TRAWLER_FREQUENCIES, loading.draft,
                                     loading.displacement, loading.density, hd.TRAWLER_PANEL_SIZE, None,
                                     hd.TRAWLER_WAVE_FREQUENCIES, hd.TRAWLER_HEADINGS, progress=progress, notify=notify)


def _read_table(path, source) -> xr.Dataset:
    """A hydrodynamic table (NetCDF, as ``shiproll hull hydrodynamics --out`` writes it)."""
    try:
        with xr.open_dataset(path, engine="h5netcdf") as ds:
            return ds.load()
    except (OSError, ValueError) as exc:
        raise ShiprollInputError(f"{source} [ship] hydrodynamics: cannot read {path}: {exc}") from None


def wave_for_encounter(encounter_frequency, froude_number: float, heading: float, length: float | None):
    """Wave frequency w [rad/s] and length [m] met at ``encounter_frequency`` [rad/s] (arrays).

    Head seas: w_e = w + w^2 U / g. Following seas: w_e = w - w^2 U / g has two roots below g / U
    (both overtake the ship); the lower one, w < g / (2 U), the longer wave, is taken (a choice,
    stated in docs/theory.md section 11.1); none exists when 4 U w_e / g > 1 (an error naming it).
    """
    we = np.asarray(encounter_frequency, float)
    speed = froude_number * math.sqrt(GRAVITY * length) if length else 0.0
    # the coupled model's seas are head or following (heading pi or 0 along the ship)
    along = math.pi if math.cos(heading) < 0 else 0.0
    if speed > 0 and along == 0.0 and np.any(we > GRAVITY / (4.0 * speed)):
        raise ShiprollInputError(
            f"frequency_ratio: in following seas at Fn {froude_number:g} no wave meets the ship faster than "
            f"{GRAVITY / (4 * speed):.4g} rad/s (the waves must overtake it); received w_e up to {we.max():.4g} rad/s")
    omega = wave_frequencies_met_at(we, speed, along)[0][..., 0]  # the lowest root: the longest wave
    return omega, 2.0 * math.pi * GRAVITY / omega**2


# Above TABLE_NODES distinct wave lengths the restoring is fitted at that many Chebyshev nodes over
# the map's range and each coefficient interpolated (barycentric, in the wave length), so that a
# map's coefficients cost TABLE_NODES fits whatever its size. On the default ship over
# w_e / w4 = 1.3 ... 3.6 at Fn 0.3 the interpolated forces differ from direct fits by under 0.1 % (Z),
# 2.5 % (K) and 0.2 % (M) of their largest values in the fit box (the bounds of
# tests/test_coupled_study.py; the fit's own error against the exact restoring is larger, §10.3).
TABLE_NODES = 24


# the kernel's term of each (powers of z, phi, theta, A_w; harmonic)
_TERM_INDEX = {(tuple(row[:4]), row[4]): n for n, row in enumerate(kernel.TERMS.tolist())}


def _kernel_order(poly) -> np.ndarray:
    """A RestoringPolynomial's coefficients (3 * N_TERMS,) in the kernel's term order."""
    index = _TERM_INDEX
    column = np.zeros(3 * kernel.N_TERMS)
    for row, (powers, h) in enumerate(zip(poly.exponents.tolist(), poly.harmonic.tolist())):
        n = index[(tuple(powers), h)]
        column[[n, kernel.N_TERMS + n, 2 * kernel.N_TERMS + n]] = poly.coefficients[:, row]
    return column


def chebyshev_points(lo: float, hi: float, n: int) -> tuple[np.ndarray, np.ndarray]:
    """The Chebyshev points of the first kind on [lo, hi], x_j = (lo + hi) / 2 + (hi - lo) / 2
    cos((2 j + 1) pi / (2 n)), j = 0 ... n - 1, and their barycentric weights in closed form,
    w_j = (-1)^j sin((2 j + 1) pi / (2 n)) (Berrut & Trefethen 2004, eq. 5.3; any common factor
    cancels in :func:`chebyshev_interpolation`)."""
    angles = np.pi * (np.arange(n) + 0.5) / n
    signs = np.where(np.arange(n) % 2 == 0, 1.0, -1.0)
    return 0.5 * (lo + hi) + 0.5 * (hi - lo) * np.cos(angles), signs * np.sin(angles)


def chebyshev_interpolation(lo: float, hi: float, values, at) -> np.ndarray:
    """The polynomial through ``values`` (n, r) at the :func:`chebyshev_points` of [lo, hi],
    evaluated at ``at`` (m,): (m, r).

    Notes
    -----
    The barycentric formula of the second kind, p(x) = sum_j w_j y_j / (x - x_j) / sum_j w_j / (x - x_j)
    (Berrut & Trefethen 2004, eq. 4.2), with the closed-form weights of the points (their eq. 5.3),
    summed node by node in a fixed order, without BLAS: the same bits in every process. (scipy's
    ``BarycentricInterpolator`` computes the weights as products over the nodes in a random order, a
    new one per call, so its last bits change from call to call and from process to process: a
    sweep's maps would not repeat bit for bit.)

    References
    ----------
    Berrut, J.-P., Trefethen, L. N. (2004). Barycentric Lagrange interpolation. SIAM Review 46(3),
    501-517. doi:10.1137/S0036144502417715
    """
    values, at = np.asarray(values, float), np.asarray(at, float)
    nodes, weights = chebyshev_points(lo, hi, values.shape[0])
    numerator = np.zeros((at.size, values.shape[1]))
    denominator = np.zeros(at.size)
    on_node = np.full(at.size, -1)
    for j in range(values.shape[0]):
        offset = at - nodes[j]
        on_node[offset == 0.0] = j
        term = weights[j] / np.where(offset == 0.0, 1.0, offset)
        numerator += term[:, None] * values[j]
        denominator += term
    out = numerator / denominator[:, None]
    hit = on_node >= 0
    out[hit] = values[on_node[hit]]  # at a node the formula is 0 / 0: the node's value
    return out


def restoring_table(model: CoupledModel, wave_lengths, nodes: int = TABLE_NODES) -> np.ndarray:
    """Restoring coefficients (3 * N_TERMS, n) in the kernel's order at each wave length [m]: fitted
    at each distinct length, or above ``nodes`` of them at Chebyshev nodes and interpolated
    (:func:`chebyshev_interpolation`)."""
    lengths = np.asarray(wave_lengths, float)
    distinct, inverse = np.unique(np.round(lengths, 9), return_inverse=True)
    ranges = model.fit_box
    kwargs = dict(heave_range=ranges[0], roll_range=ranges[1], pitch_range=ranges[2], max_amplitude=ranges[3],
                  samples=FIT_SAMPLES)
    if distinct.size <= nodes:
        fitted = np.array([_kernel_order(poly) for poly in fit_restoring_polynomials(model.restoring, distinct, **kwargs)])
        return fitted[inverse].T
    lo, hi = distinct[0], distinct[-1]
    at, _ = chebyshev_points(lo, hi, nodes)
    fitted = np.array([_kernel_order(poly) for poly in fit_restoring_polynomials(model.restoring, at, **kwargs)])
    each, back = np.unique(lengths, return_inverse=True)  # a grid's points share its wave lengths: each once
    return chebyshev_interpolation(lo, hi, fitted, each)[back].T


def _polynomial_columns(model: CoupledModel, wave_lengths) -> np.ndarray:
    """Restoring coefficients (3 * N_TERMS, n) in the kernel's term order."""
    if model.hull:
        return restoring_table(model, wave_lengths)
    out = np.zeros((3 * kernel.N_TERMS, len(wave_lengths)))
    index = _TERM_INDEX
    w, gm = model.roll.weight, model.roll.gm
    for powers, h, value in (((0, 1, 0, 0), 0, -w * gm), ((0, 1, 0, 1), 1, -w * model.gm_variation_per_amplitude),
                             ((0, 3, 0, 0), 0, -w * gm * model.roll.c3)):
        out[kernel.N_TERMS + index[(powers, h)], :] = value
    return out


def ship_columns(model: CoupledModel, froude_number: float, n: int) -> np.ndarray:
    """The kernel's parameters (N_PARAMETERS, n) that no wave sets: the roll inertia and damping at the
    Froude number and the tank's rows (the wave's, heave's and pitch's rows zero)."""
    p = np.zeros((kernel.N_PARAMETERS, n))
    p[kernel.P_M44] = model.roll.total_inertia
    damping = roll_damping_at(model, froude_number)
    p[kernel.P_B44], p[kernel.P_B44Q], p[kernel.P_B44C] = damping["b1"], damping["b2"], damping["b3"]
    if model.tank is not None:
        p[kernel.P_HAS_TANK] = 1.0
        p[kernel.P_TANK:] = tank_parameters(model.tank.tank, model.tank.lx, model.tank.lz, **model.tank.extras)[:, None]
    return p


def parameter_columns(model: CoupledModel, frequency_ratio, amplitude, froude_number: float, heading: float) -> np.ndarray:
    """The kernel's parameters (N_PARAMETERS, n) for points at w_e / w4 = ``frequency_ratio`` and wave
    amplitude ``amplitude`` [m] (arrays of one shape); with the exact restoring (N_PARAMETERS + 2 stations + 2, n),
    each point's wave along the hull in rows ``P_WAVE_FACTORS`` on, then the horizontal wave pressure's
    pitch moment per unit amplitude (``kernel.tabulated_restoring_rhs``)."""
    ratio = np.ravel(np.asarray(frequency_ratio, float))
    amp = np.ravel(np.broadcast_to(np.asarray(amplitude, float), np.shape(frequency_ratio)))
    we = ratio * model.natural_frequency
    omega, wave_length = wave_for_encounter(we, froude_number, heading, model.length)
    # no regular wave is steeper: an impossible point of the grid, not a map outcome (the roll-only kinds
    # take A_w as the scale of their GM variation and model no wave along a hull)
    steep = np.flatnonzero(2.0 * amp > BREAKING_STEEPNESS * wave_length) if model.hull else np.array([], int)
    if steep.size:
        i = steep[np.argmax(2.0 * amp[steep] / wave_length[steep])]
        # named by what a user gives it in: --wave-amplitude of the command, [grid] wave_amplitude or
        # [waves] amplitude of a file
        raise ShiprollInputError(f"wave amplitude (--wave-amplitude, [grid] wave_amplitude or [waves] amplitude): A_w = "
                                 f"{amp[i]:.4g} m on the {wave_length[i]:.4g} m wave met at w_e / w4 = "
                                 f"{ratio[i]:.4g} is a wave steeper than the breaking limit H / lambda = 1/7 (H = "
                                 f"{2 * amp[i]:.4g} m): lower the amplitudes or the frequency ratios")
    p = ship_columns(model, froude_number, ratio.size)
    p[kernel.P_OMEGA], p[kernel.P_AMPLITUDE] = we, amp
    p[kernel.P_WAVENUMBER] = 2 * math.pi / wave_length
    p[kernel.P_DIRECTION] = -1.0 if math.cos(heading) < 0 else 1.0
    roll = model.roll
    if model.hull:
        _check_table_covers(model, we, omega, heading)
        speed = forward_speed(model, froude_number)
        distinct, first, inverse = np.unique(we, return_index=True, return_inverse=True)
        rows = np.zeros((12, distinct.size))  # one table lookup per encounter frequency of the grid
        for u, (w_e, w) in enumerate(zip(distinct, omega[first])):
            added, damping = model.radiation.at(w_e)
            if speed > 0:
                added, damping = salvesen_tuck_faltinsen(added, damping, speed, w_e)
            rows[:4, u] = roll.displacement + added[0, 0], added[0, 2], added[2, 0], model.pitch_inertia + added[2, 2]
            rows[4:8, u] = damping[0, 0], damping[0, 2], damping[2, 0], damping[2, 2]
            if model.radiation.diffraction is not None:
                force = model.radiation.diffraction_at(w, math.pi if math.cos(heading) < 0 else 0.0)
                if speed > 0:
                    force = diffraction_at_speed(force, speed, w_e, p[kernel.P_DIRECTION, 0])
                # Re(A F e^{i chi}) = A (Re F cos chi - Im F sin chi)
                rows[8:, u] = force[0].real, -force[0].imag, force[2].real, -force[2].imag
        p[[kernel.P_M33, kernel.P_M35, kernel.P_M53, kernel.P_M55, kernel.P_B33, kernel.P_B35, kernel.P_B53, kernel.P_B55,
           kernel.P_D3C, kernel.P_D3S, kernel.P_D5C, kernel.P_D5S]] = rows[:, inverse]
    else:
        p[kernel.P_LOCKED] = 1.0
        p[kernel.P_M33] = p[kernel.P_M55] = 1.0
    if model.hull and model.restoring_mode == "exact":
        # each point's wave along the hull (kappa_s cos, kappa_s sin of k (x_s - x_G)) and the horizontal
        # pressure's pitch moment (a, b) of A (a cos chi + b sin chi), after the kernel's parameters
        table = model.restoring.tabulated()
        lengths, back = np.unique(wave_length, return_inverse=True)
        model.restoring.prepare_waves(lengths)
        factors = np.array([np.concatenate([*table.wave_factors(length), model.restoring.horizontal_pitch_moment(length)])
                            for length in lengths])
        return np.ascontiguousarray(np.vstack([p, factors[np.ravel(back)].T]))
    if model.hull and amp.max() > model.fit_box[3]:
        warn(f"wave_amplitude: {amp.max():.3g} m is beyond the Neves-Rodriguez restoring's fit (A_w up to "
             f"{model.fit_box[3]:g} m): the third-order form extrapolates there (restoring = 'exact' does not)")
    p[kernel.P_RESTORING:kernel.P_TANK] = _polynomial_columns(model, wave_length)
    return np.ascontiguousarray(p)


def forward_speed(model: CoupledModel, froude_number: float) -> float:
    """The speed U [m/s] of the radiation and diffraction speed terms: Fn sqrt(g L) with the
    Salvesen-Tuck-Faltinsen terms (``radiation_mode``), 0 for the zero-speed coefficients."""
    if model.radiation_mode == "zero-speed" or not model.length:
        return 0.0
    return froude_number * math.sqrt(GRAVITY * model.length)


_KERNELS: dict = {}


def right_hand_sides(model: CoupledModel):
    """The compiled right-hand side and its variational form for the model's restoring: the
    polynomial's (cached on disk) or the exact restoring's from its section table, compiled once per
    hull in a session."""
    exact = model.hull and model.restoring_mode == "exact"
    table = model.restoring.tabulated() if exact else None
    key = id(table) if exact else "neves-rodriguez"
    if key not in _KERNELS:
        rhs = kernel.tabulated_restoring_rhs(table) if exact else kernel.coupled_rhs
        _KERNELS[key] = (rhs, kernel.variational_form(rhs), table)  # the table kept: its id stays its own
    return _KERNELS[key][:2]


BLOCK_POINTS = 512  # points per call of the integrator between progress reports


def in_blocks(run_block, y0, p, progress=None, *, capsize_angle, block: int = BLOCK_POINTS, early_stop=None,
              **settings) -> batch.BatchResult:
    """``run_block(y0, p, omega, ...)`` over blocks of points, reporting ``progress(done, total)`` after
    each, joined into one result (every point's arithmetic is its own: blocks change nothing);
    ``early_stop(omega)`` the block's ``EarlyStop``, if any."""
    n = y0.shape[1]
    parts = []
    for start in range(0, n, block):
        stop = min(start + block, n)
        cols = slice(start, stop)
        omega = p[kernel.P_OMEGA, cols]
        extra = {} if early_stop is None else {"early_stop": early_stop(omega)}
        parts.append(run_block(np.ascontiguousarray(y0[:, cols]), np.ascontiguousarray(p[:, cols]), omega,
                               capsize_angle=capsize_angle[cols], **settings, **extra))
        if progress is not None:
            progress(stop, n)
    if len(parts) == 1:
        return parts[0]
    joined = {}
    for name in ("status", "event_time", "steps"):
        joined[name] = np.concatenate([getattr(r, name) for r in parts])
    for name in ("maxima", "minima", "previous_maxima", "previous_minima", "mean", "final"):
        joined[name] = np.concatenate([getattr(r, name) for r in parts], axis=1)
    return batch.BatchResult(**joined, sample_times=None, samples=None)


def _span(values) -> str:
    """'0.2' for one value, '0.2 to 0.5' for several (4 significant figures)."""
    lo, hi = float(np.min(values)), float(np.max(values))
    return f"{lo:.4g}" if f"{lo:.4g}" == f"{hi:.4g}" else f"{lo:.4g} to {hi:.4g}"


def _check_table_covers(model: CoupledModel, we, omega, heading: float) -> None:
    """A one-line error naming the frequency ratio when the hydrodynamic table does not cover the
    encounter frequencies (radiation) or the wave frequencies (diffraction) of the points."""
    table, w4 = model.radiation, model.natural_frequency
    lo, hi = table.frequency[0], table.frequency[-1]
    if we.min() < lo or we.max() > hi:
        raise ShiprollInputError(
            f"frequency_ratio: w_e / w4 = {_span(we / w4)} [-] is w_e = {_span(we)} rad/s (w4 = {w4:.4g} rad/s), outside "
            f"the hydrodynamic table's {lo:g} to {hi:g} rad/s; give w_e / w4 within {lo / w4:.3g} to {hi / w4:.3g} [-] "
            "(--frequency-ratio)")
    if table.diffraction is not None:
        lo, hi = table.wave_frequency[0], table.wave_frequency[-1]
        if omega.min() < lo or omega.max() > hi:
            raise ShiprollInputError(
                f"frequency_ratio: the waves met there have w from {omega.min():.4g} to {omega.max():.4g} rad/s, "
                f"outside the table's diffraction frequencies {lo:g} to {hi:g} rad/s (heading "
                f"{math.degrees(heading):g} deg); give a narrower --frequency-ratio")


DEFAULT_RUN = RunSettings()


def initial_states(model: CoupledModel, p: np.ndarray, run=None) -> np.ndarray:
    """The start (N_STATE, n) of every point of ``p``: the roll at the run's initial heel, everything at
    rest; heave and pitch at (``initial_heave``, 0), or with ``start = "balanced"`` at the calm-water
    balance of the model's restoring at that heel (:func:`heeled_balance`, one per point: the
    polynomial is fitted per wave length). An active tank's (N_CONTROLLED_STATE, n) add its controller's
    rows: the pump idle until the first sample (``active_tank.initial_controller_states``)."""
    y0 = _mechanical_start(model, p, run)
    if not is_active(model):
        return y0
    y = np.zeros((kernel.N_CONTROLLED_STATE, p.shape[1]))
    y[:kernel.N_STATE] = y0
    initial_controller_states(p, kernel.P_CONTROLLER, kernel.N_STATE, y)
    return y


def is_active(model: CoupledModel) -> bool:
    """Whether the model's tank has a pump that a controller drives."""
    return model.tank is not None and model.tank.active


def kernels(model: CoupledModel):
    """(rhs, update) of the model's time-domain runs: the passive right-hand side and no update, or an
    active tank's right-hand side (the controller's rows after the mechanical ones) and its discrete
    update after every step (the controller's samples and the pump's monitors)."""
    rhs = right_hand_sides(model)[0]
    if not is_active(model):
        return rhs, None
    return getattr(rhs, "controlled", kernel.controlled_coupled_rhs), kernel.controlled_update


# the pump's numbers of a run over its record window (``pump_records``): name -> (units, long name)
PUMP_VARIABLES = {
    "pump_pressure_max": ("Pa", "largest pump pressure |dp| over the record window"),
    "pump_flow_max": ("m3 s-1", "largest flow |Q| through the pump over the record window"),
    "pump_power_max": ("W", "largest pump power |dp Q| over the record window"),
    "pump_energy_per_hour": ("kW h", "energy the pump draws per hour of the record window (no credit for braking)"),
    "pump_saturated_fraction": ("1", "share of the record window's steps at which a pump limit cut the pressure"),
    "pump_power_peak": ("W", "largest pump power |dp Q| of the whole run, its start from the initial heel too"),
    "pump_pressure_peak": ("Pa", "largest pump pressure |dp| of the whole run, its start from the initial heel too"),
}


def pump_records(result: batch.BatchResult, omega, steps_per_period: int, s0: int = kernel.N_STATE) -> dict:
    """The pump's numbers (PUMP_VARIABLES, arrays (n,)) from the records of an active tank's run, its
    controller's rows from ``s0`` (the regular kernel's N_STATE): the monitors' extremes over the record
    window, and the energy and saturated steps gained over it (their rows only grow) per hour and per step."""

    def largest(row):
        return np.maximum(np.abs(result.maxima[s0 + row]), np.abs(result.minima[s0 + row]))

    def gained(row):
        return result.maxima[s0 + row] - result.minima[s0 + row]

    steps = gained(active_tank.X_STEPS)
    seconds = steps * 2 * math.pi / (np.asarray(omega, float) * steps_per_period)
    with np.errstate(invalid="ignore", divide="ignore"):
        per_hour = np.where(steps > 0, gained(active_tank.X_ENERGY) / seconds * 3600.0 / 3.6e6, np.nan)
        saturated = np.where(steps > 0, gained(active_tank.X_SATURATED) / steps, np.nan)
    return {"pump_pressure_max": largest(active_tank.X_PRESSURE), "pump_flow_max": largest(active_tank.X_FLOW),
            "pump_power_max": largest(active_tank.X_POWER), "pump_energy_per_hour": per_hour,
            "pump_saturated_fraction": saturated, "pump_power_peak": result.final[s0 + active_tank.X_PEAK_POWER],
            "pump_pressure_peak": result.final[s0 + active_tank.X_PEAK_PRESSURE]}


def controller_attrs(model: CoupledModel) -> dict:
    """A result's attributes of the tank's controller: its law and settings (JSON), or law "none"."""
    if not is_active(model):
        return {"controller": "passive" if model.tank is not None else "none"}
    return {"controller": model.tank.controller.law, "controller_settings": json.dumps(model.tank.controller.as_dict())}


def prepare_sampling(model: CoupledModel, p: np.ndarray, steps_per_period: int) -> dict:
    """Set an active tank's samples in whole steps of each point's step 2 pi / (w_e steps_per_period), a
    divisor of the steps per period (``active_tank.set_sampling``); returns the attributes that say what
    sample interval was run, with a warning where it is far from the controller's."""
    if not is_active(model):
        return {}
    controller = model.tank.controller
    asked = controller.sample_interval
    shortest = 2 * math.pi / float(np.max(p[kernel.P_OMEGA]))
    if asked > shortest:
        raise ShiprollInputError(f"{controller.source}: sample_interval: expected at most the shortest encounter period "
                                 f"of the run, {shortest:.3g} s (a controller sampling less than once a period), "
                                 f"received {asked:g} s")
    dt = 2 * math.pi / (p[kernel.P_OMEGA] * steps_per_period)
    if 0 < controller.lag < active_tank.FAST_LAG * float(dt.max()):
        warn(f"{controller.source}: lag: {controller.lag:g} s is below half the run's step ({float(dt.max()):.3g} s at "
             "the longest period): run as no lag where it is (the pump follows its command within the step)")
    run = active_tank.set_sampling(p, kernel.P_CONTROLLER, dt, steps_per_period)
    if run.max() > 1.5 * asked or run.min() < asked / 1.5:
        warn(f"{model.tank.controller.source}: sample_interval: {asked:g} s asked, {run.min():.3g} to {run.max():.3g} s "
             f"run (whole steps of T_e / {steps_per_period} that repeat with the encounter period): set "
             "steps_per_period so that T_e / steps_per_period is a fraction of it")
    return {"controller_sample_interval_min": float(run.min()), "controller_sample_interval_max": float(run.max())}


def _mechanical_start(model: CoupledModel, p: np.ndarray, run=None) -> np.ndarray:
    """The mechanical rows of :func:`initial_states`."""
    run = run if run is not None else DEFAULT_RUN
    y0 = np.zeros((kernel.N_STATE, p.shape[1]))
    y0[1] = run.initial_heel
    if run.initial_heave == 0 and run.start == "rest":
        return y0
    key = "start" if run.start == "balanced" else "initial_heave"
    if not model.hull:
        raise ShiprollInputError(f"{key}: the {model.kind} model has no heave or pitch (heave and pitch are held at "
                                 "zero); a start in heave needs a hull kind")
    if run.start == "rest":
        if model.restoring_mode == "neves-rodriguez" and abs(run.initial_heave) > model.fit_box[0]:
            warn(f"initial_heave: {run.initial_heave:g} m is beyond the Neves-Rodriguez restoring's fit (|z| up to "
                 f"{model.fit_box[0]:g} m): the third-order form extrapolates there (restoring = 'exact' does not)")
        y0[0] = run.initial_heave
        return y0
    # one balance per restoring: the polynomial's coefficients, or the exact restoring's (calm: the same for all)
    same = p[kernel.P_RESTORING:kernel.P_TANK] if model.restoring_mode != "exact" else np.zeros((1, p.shape[1]))
    _, first, back = np.unique(same, axis=1, return_index=True, return_inverse=True)
    balanced = np.array([heeled_balance(model, p[:, i], run.initial_heel) for i in first]).T
    y0[[0, 2]] = balanced[:, np.ravel(back)]
    return y0


def _start_settings(run) -> dict:
    """How heave and pitch started, for a result's settings."""
    run = run if run is not None else DEFAULT_RUN
    return {"start": run.start, "initial_heave": run.initial_heave}


def heeled_balance(model: CoupledModel, column: np.ndarray, heel: float) -> tuple[float, float]:
    """Heave z [m] and pitch theta [rad, bow down] at which the model's restoring (the point's own:
    ``column`` its parameters) holds the ship heeled to ``heel`` [rad] in calm water: Z = M = 0, the
    roll moment left (the start of a roll decay from the heeled balance; the hull's own balance is
    ``shiproll hull gz``'s sinkage of G and trim). A one-line error where the restoring has none."""
    from scipy.optimize import root

    forces = _kernel_restoring(model, column)
    weight, length = model.roll.weight, model.length or 1.0

    def residual(x):
        z_force, _, m_moment = forces(x[0], heel, x[1], 0.0, 0.0)
        return [z_force / weight, m_moment / (weight * length)]

    solution = root(residual, [0.0, 0.0], method="hybr", options={"xtol": 1e-13})
    if not (np.all(np.isfinite(solution.x)) and np.max(np.abs(residual(solution.x))) < 1e-10):
        raise ShiprollInputError(f"start: the {model.restoring_mode} restoring has no balance in heave and pitch at "
                                 f"{math.degrees(heel):g} deg heel in calm water ({solution.message.strip()})")
    return float(solution.x[0]), float(solution.x[1])


def _settings(model: ModelFile | None, run=None):
    run = run if run is not None else (model.run if model is not None else None)
    get = (lambda key: getattr(run, key) if run is not None and getattr(run, key) is not None else getattr(FIXED_STEP, key))
    return get("steps_per_period"), get("periods"), get("record_periods")


# A map point's state (docs/theory.md section 11.4), from the roll amplitude A (half the range of
# phi) over the last record window and B over the one before; the windows are record_periods
# encounter periods long (50 by default, solvers.settings.FIXED_STEP), so that a modulated steady roll
# (its envelope beating over tens of periods) has its largest swing in both: on the default ship with
# the exact restoring at w_e / w4 = 2.1, A_w = 1 m the roll beats between 10 and 35 deg with a period of
# about 40 encounter periods; windows of 20 periods see their amplitudes change by 0.956 to 1.059,
# windows of 50 by 0.983 to 1.012.
# - unstable: the roll settled on (or grew to) more than UNSTABLE_ROLL and is not dying out
#   (A >= DYING_RATIO B), or it is still growing (A > GROWING_RATIO B) at any size above ROLL_FLOOR;
# - stable: the roll dies out (A halves over a window, or is gone below ROLL_FLOOR) or stays a small
#   roll under UNSTABLE_ROLL that does not grow.
# Neves et al. (2007) state no threshold; their unstable areas hold "unstable roll motions [with] small
# amplitudes", so the threshold is well under the 2 deg initial heel: 1 deg.
UNSTABLE_ROLL = math.radians(1.0)  # [rad]
DYING_RATIO, GROWING_RATIO = 0.5, 1.1  # [-]
ROLL_FLOOR = 1e-6  # [rad]
# A model without a capsize angle (a linear roll) stops here instead, counted unstable, not capsized
ROLL_BOUND = 1.0e3  # [rad]
# Early termination of a time-domain map: a point whose roll and tank fluid have stayed below
# ROLL_FLOOR at every step of DIED_OUT_PERIODS encounter periods running (at least 2.5 roll periods
# anywhere on the hydrodynamic table's w_e / w4 <= 3.9), with heave and pitch settled on their periodic
# response (at the end of each of those periods z, theta within SETTLED_TOLERANCE [m, rad] and their
# rates within SETTLED_TOLERANCE w_e of their values one period before), stops: stable. Its records
# are its last period's (heave and pitch repeat their period by then).
DIED_OUT_PERIODS = 10
SETTLED_TOLERANCE = 1e-6
UNSTABLE_AREA_DEFINITION = ("unstable or capsized cells times the cell area in (w_e / w4, A_w [m]); failed cells "
                            "(no result) are counted apart (failed_fraction), in neither")


def _capsize_angles(model: CoupledModel, n: int) -> np.ndarray:
    return np.full(n, model.capsize_angle if math.isfinite(model.capsize_angle) else ROLL_BOUND)


def died_out(omega) -> batch.EarlyStop:
    """The early stop of a time-domain map (the rule above) for points of encounter frequencies ``omega`` [rad/s]."""
    omega = np.asarray(omega, float)
    tolerance = np.vstack([np.full(omega.size, SETTLED_TOLERANCE), np.full(omega.size, SETTLED_TOLERANCE),
                           SETTLED_TOLERANCE * omega, SETTLED_TOLERANCE * omega])
    return batch.EarlyStop(quiet_rows=(1, 3), quiet_level=ROLL_FLOOR, periods=DIED_OUT_PERIODS,
                           periodic_rows=(0, 2, 4, 6), tolerance=tolerance)


def classify(result, capsizes: bool = True) -> np.ndarray:
    """Map state per point from its record windows (the rule above): capsized (the capsize angle
    reached; unstable for a model without one, a linear roll that outgrows every bound), failed (a
    non-finite state, no result), stable (stopped early: its roll died out), else unstable or stable
    by the roll amplitude of the last record window against UNSTABLE_ROLL and against the window
    before."""
    roll = 0.5 * (result.maxima[1] - result.minima[1])
    before = 0.5 * (result.previous_maxima[1] - result.previous_minima[1])
    held = (roll > UNSTABLE_ROLL) & (roll >= DYING_RATIO * before)
    growing = roll > GROWING_RATIO * before
    state = np.where((roll > ROLL_FLOOR) & (held | growing), UNSTABLE, STABLE)
    state = np.where(result.status == batch.SETTLED, STABLE, state)
    state = np.where(result.status == batch.CAPSIZED, CAPSIZED if capsizes else UNSTABLE, state)
    no_result = (result.status == batch.FAILED) | ((result.status == batch.COMPLETED) & ~np.isfinite(roll))
    return np.where(no_result, FAILED, state).astype(np.int8)


def stability_map(model: CoupledModel, ratios, amplitudes, froude_number: float, heading: float, *, run=None,
                  method: str = "time-domain", integrator: str = "fast", progress=None, early_termination: bool = True,
                  **floquet) -> xr.Dataset:
    """Limits of stability over (w_e / w4, A_w): every point starts from the initial heel and runs
    ``periods`` encounter periods; steady amplitudes over the last ``record_periods``; the state by
    :func:`classify`.

    ``early_termination`` (the compiled integrator): a point whose roll has died out and whose heave
    and pitch have settled (:func:`died_out`), or that capsized, stops integrating; it changes no
    state. ``periods_integrated`` and the attribute ``integrated_fraction`` (point-periods integrated
    over those of every point run to the end) say how much was run.

    ``method="floquet"`` gives the onset of parametric roll from the linear variational stability
    of the upright periodic heave-pitch response instead (``floquet_map``); ``integrator="scipy"``
    runs the reference path point by point (slow: for checks and small maps; no early termination).
    """
    ratios, amplitudes = np.asarray(ratios, float), np.asarray(amplitudes, float)
    if method == "floquet":
        return floquet_map(model, ratios, amplitudes, froude_number, heading, run=run, progress=progress, **floquet)
    grid_ratio, grid_amp = np.meshgrid(ratios, amplitudes)
    p = parameter_columns(model, grid_ratio, grid_amp, froude_number, heading)
    steps, periods, record = _settings(None, run)
    heel = (run or DEFAULT_RUN).initial_heel
    if heel == 0:
        raise ShiprollInputError("initial_heel_deg: a map needs a nonzero roll disturbance (upright stays upright), "
                                 "received 0")
    sampling = prepare_sampling(model, p, steps)
    y0 = initial_states(model, p, run)
    capsize = _capsize_angles(model, p.shape[1])
    early = early_termination and integrator != "scipy"
    if integrator == "scipy":
        run_block = partial(batch.integrate_reference, _reference_rhs(model),
                            update_python=_reference_update(model, steps))
    else:
        rhs, update = kernels(model)
        run_block = partial(batch.integrate_batch, rhs, update=update)
    result = in_blocks(run_block, y0, p, progress, steps_per_period=steps, periods=periods, record_periods=record,
                       angle_index=1, capsize_angle=capsize, early_stop=died_out if early else None)
    state = classify(result, math.isfinite(model.capsize_angle))
    shape = grid_ratio.shape
    stopped_by_event = np.isin(result.status, (batch.CAPSIZED, batch.FAILED))

    def amplitude_of(row, previous=False):
        hi, lo = (result.previous_maxima, result.previous_minima) if previous else (result.maxima, result.minima)
        values = 0.5 * (hi[row] - lo[row])
        return np.where(state <= UNSTABLE, values, np.nan).reshape(shape)

    ds = xr.Dataset(
        {"roll_amplitude": (("wave_amplitude", "frequency_ratio"), amplitude_of(1),
                            {"long_name": "steady roll amplitude", "units": "rad"}),
         "heave_amplitude": (("wave_amplitude", "frequency_ratio"), amplitude_of(0),
                             {"long_name": "steady heave amplitude", "units": "m"}),
         "pitch_amplitude": (("wave_amplitude", "frequency_ratio"), amplitude_of(2),
                             {"long_name": "steady pitch amplitude", "units": "rad"}),
         "tank_amplitude": (("wave_amplitude", "frequency_ratio"), amplitude_of(3),
                            {"long_name": "steady tank fluid angle amplitude", "units": "rad"}),
         "previous_roll_amplitude": (("wave_amplitude", "frequency_ratio"), amplitude_of(1, True),
                                     {"long_name": "roll amplitude over the record window before the last", "units": "rad"}),
         "state": (("wave_amplitude", "frequency_ratio"), state.reshape(shape),
                   {"long_name": "outcome", "flag_values": np.arange(4, dtype=np.int8),
                    "flag_meanings": " ".join(STATE_NAMES)}),
         "event_time": (("wave_amplitude", "frequency_ratio"),
                        np.where(stopped_by_event, result.event_time, np.nan).reshape(shape),
                        {"long_name": "time of capsize or failure", "units": "s"}),
         "periods_integrated": (("wave_amplitude", "frequency_ratio"), (result.steps / steps).reshape(shape),
                                {"long_name": "encounter periods integrated (fewer: stopped early, died out or "
                                              "capsized, or failed)", "units": "1"}),
         **{name: (("wave_amplitude", "frequency_ratio"), flag.reshape(shape).astype(np.int8), {"long_name": text, "units": "1"})
            for name, (flag, text) in validity_flags(model, np.maximum(np.abs(result.maxima), np.abs(result.minima))).items()},
         **({name: (("wave_amplitude", "frequency_ratio"), values.reshape(shape),
                    {"long_name": PUMP_VARIABLES[name][1], "units": PUMP_VARIABLES[name][0]})
             for name, values in pump_records(result, p[kernel.P_OMEGA], steps).items()} if is_active(model) else {})},
        coords={"frequency_ratio": coordinate(ratios, "frequency_ratio", "encounter frequency / roll natural frequency", "1"),
                "wave_amplitude": coordinate(amplitudes, "wave_amplitude", "wave amplitude", "m")},
        attrs=provenance("stability_map", _inputs(model, froude_number, heading),
                         {"method": "time-domain", "integrator": "batched RK4 (numba)" if integrator == "fast" else
                          "scipy solve_ivp per point", "steps_per_period": steps, "periods": periods,
                          "record_periods": record, "initial_heel_deg": math.degrees(heel),
                          **_start_settings(run), "early_termination": int(early),
                          "unstable_roll_deg": math.degrees(UNSTABLE_ROLL)}),
    )
    ds.attrs["integrated_fraction"] = float(result.steps.sum() / (result.steps.size * steps * periods))
    ds.attrs.update(roll_damping_attrs(model, froude_number))
    ds.attrs.update({**controller_attrs(model), **sampling})
    return _summarise(ds)


def _inputs(model: CoupledModel, froude_number, heading) -> dict:
    return {"model": model.kind, "ship": model.name, "restoring": model.restoring_mode if model.hull else "mathieu",
            "radiation": model.radiation_mode if model.hull else "none",
            "roll_damping": model.roll_damping_source,
            "froude_number": froude_number, "heading_deg": math.degrees(heading),
            "natural_frequency": model.natural_frequency, "capsize_angle_deg": math.degrees(model.capsize_angle),
            "tank": model.tank.tank.name if model.tank is not None else "none"}


def validity_flags(model: CoupledModel, extremes: np.ndarray) -> dict:
    """Where a run left what its model describes, from the largest |state| (8, n) of its steady
    window: ``outside_fit_box`` (the polynomial restoring extrapolated: |z|, |phi| or |theta| beyond
    the fit box) and ``tank_beyond_model`` (|tau| past the tank's validity: the duct uncovers or a
    reservoir overflows, the U-tube model no longer holds). Each flag with its long name."""
    flags = {}
    with np.errstate(invalid="ignore"):
        if model.hull and model.restoring_mode == "neves-rodriguez":
            box = model.fit_box
            flags["outside_fit_box"] = ((extremes[0] > box[0]) | (extremes[1] > box[1]) | (extremes[2] > box[2]),
                                        "steady motion outside the restoring's fit box (the polynomial extrapolated)")
        if model.tank is not None:
            from shiproll.models.coupled_tank import P_TAU_MAX

            tau_max = tank_parameters(model.tank.tank, model.tank.lx, model.tank.lz)[P_TAU_MAX]
            flags["tank_beyond_model"] = (extremes[3] > tau_max, "tank fluid angle past the U-tube model's validity "
                                                                 "(duct uncovered or reservoir full)")
    return flags


def _summarise(ds: xr.Dataset) -> xr.Dataset:
    for name in ("outside_fit_box", "tank_beyond_model"):
        if name in ds:
            ds.attrs[f"{name}_fraction"] = float(ds[name].values.mean())
    state = ds["state"].values
    n = state.size
    ratios, amps = ds["frequency_ratio"].values, ds["wave_amplitude"].values
    d_ratio = (ratios[-1] - ratios[0]) / (ratios.size - 1) if ratios.size > 1 else 1.0
    d_amp = (amps[-1] - amps[0]) / (amps.size - 1) if amps.size > 1 else 1.0
    # unstable and capsized cells; a failed cell (no result) is neither stable nor unstable: counted
    # apart, and a map with no result at all has no unstable area
    area = np.sum((state == UNSTABLE) | (state == CAPSIZED)) * d_ratio * d_amp if np.any(state != FAILED) else math.nan
    ds.attrs.update({"n_points": int(n), "unstable_fraction": float(np.mean(state == UNSTABLE)),
                     "capsized_fraction": float(np.mean(state == CAPSIZED)), "failed_fraction": float(np.mean(state == FAILED)),
                     "unstable_area": float(area), "unstable_area_definition": UNSTABLE_AREA_DEFINITION})
    return ds


def _exact_restoring(model: CoupledModel):
    """The exact restoring in the reference path's form, (z, phi, theta, chi, amplitude, wave length) ->
    (Z, K, M), or None when the model's is the polynomial of its parameters."""
    if not (model.hull and model.restoring_mode == "exact"):
        return None

    def exact(z, phi, theta, chi, amplitude, wave_length):
        return model.restoring.forces(z, phi, theta, chi, wave_length, amplitude)

    return exact


def _kernel_restoring(model: CoupledModel, column: np.ndarray):
    """(Z, K, M) of one point (its parameters ``column``) at (z, phi, theta, chi, amplitude), the
    restoring of the compiled right-hand side: the exact restoring from its section table on the
    point's wave length, or the polynomial term by term."""
    wave_length = 2 * math.pi / column[kernel.P_WAVENUMBER] if column[kernel.P_WAVENUMBER] > 0 else math.inf
    if model.hull and model.restoring_mode == "exact":
        table = model.restoring.tabulated()
        return lambda z, phi, theta, chi, amplitude: table.forces(z, phi, theta, chi, wave_length, amplitude)
    coefficients = column[kernel.P_RESTORING:kernel.P_TANK].reshape(3, kernel.N_TERMS)
    return lambda z, phi, theta, chi, amplitude: kernel.restoring_reference(z, phi, theta, amplitude, chi, coefficients)


def _reference_rhs(model: CoupledModel):
    """The plain Python right-hand side of one point (``kernel.coupled_rhs_reference``) for the scipy
    path; the tank's terms from its closed form (the tests check that against the tank's independent
    energy path). An active tank's state carries its controller's rows after the mechanical ones: the
    pump's force on the tank row and those rows' rates from the plain-Python reference of the pump
    (``models._active_reference``, docs/theory.md section 15); its discrete update is
    :func:`_reference_update`'s."""
    from shiproll.models.coupled_tank import add_tank_terms

    def tank(q, v, column):
        mass, force = np.zeros((4, 4)), np.zeros(4)
        add_tank_terms(np.ascontiguousarray(column[kernel.P_TANK:kernel.N_PARAMETERS]), q, v, mass, force)
        return mass, force

    restoring = _exact_restoring(model)
    if not is_active(model):
        def rhs(t, y, column):
            terms = None if model.tank is None else (lambda q, v: tank(q, v, column))
            return kernel.coupled_rhs_reference(t, y, column, terms, restoring)

        return rhs
    pump = _pump_reference(model)

    def controlled(t, y, column):
        def terms(q, v):
            mass, force = tank(q, v, column)
            force[3] += pump.tank_force(y)
            return mass, force

        mechanical = kernel.coupled_rhs_reference(t, y[:kernel.N_STATE], column, terms, restoring)
        return np.concatenate([mechanical, pump.rates(y)])

    return controlled


def _pump_reference(model: CoupledModel):
    """The plain-Python pump and controller of an active tank's model (``models._active_reference``)."""
    from shiproll.models._active_reference import ActiveTankReference

    return ActiveTankReference(model.tank.tank, model.tank.controller)


def _reference_update(model: CoupledModel, steps_per_period: int):
    """The scipy path's discrete update of an active tank's run at ``steps_per_period`` (its controller's
    samples, delay queue and the pump's monitors, in plain Python); None for a passive model."""
    return _pump_reference(model).update_python(steps_per_period) if is_active(model) else None


# The upright heave-pitch response is run SETTLE_PERIODS encounter periods from its linear steady
# state at SETTLE_STEPS steps per period (its transient decays with the heave and pitch damping),
# and the variational equation one period at MONODROMY_STEPS: the multipliers then agree with
# 12 periods at 48 steps within 0.03 on the default ship, no state changed but where |mu| is within
# 0.03 of 1 (tests/test_coupled_study.py). Eight periods, not six: with the exact restoring and the
# forward-speed radiation the heave-pitch resonance lies in the tongue, where the linear start is
# furthest from the orbit (six periods left 0.041 at one strongly unstable cell, eight 0.009).
SETTLE_PERIODS, SETTLE_STEPS, MONODROMY_STEPS = 8, 12, 16
# A point's settling stops early once its heave and pitch repeat their period (two periods running) to
# SETTLE_TOLERANCE of the wave amplitude (of its slope k A_w for pitch; the rates times w_e): on the
# default ship it then runs 5.4 of the 8 periods on average, and its multipliers move by at most 0.004
# (a grid of 27 x 10 cells with and without the tank), a fifth of the settings' own 0.02 against the
# long fine settling.
SETTLE_TOLERANCE = 0.01


def floquet_map(model: CoupledModel, ratios, amplitudes, froude_number: float, heading: float, *, run=None,
                progress=None, settle_periods: int = SETTLE_PERIODS, settle_steps: int = SETTLE_STEPS,
                monodromy_steps: int = MONODROMY_STEPS, settle_tolerance: float | None = SETTLE_TOLERANCE) -> xr.Dataset:
    """Onset of parametric roll over (w_e / w4, A_w) from Floquet theory (Conceição & Neves §4.2,
    Appendix 1, applied to the coupled model): the upright response (phi = tau = 0, heave and pitch
    forced by the wave) is run for ``settle_periods`` encounter periods from its linear steady
    state (a point stops earlier where its orbit repeats to ``settle_tolerance``, see
    :func:`upright_response`; None: every point the whole ``settle_periods``), then the monodromy matrix
    of the roll-tank variational equation along one more period gives the multipliers; the largest
    modulus above 1 is unstable. Amplitudes and capsizes need
    the time-domain map.

    With an active tank the variational equation is the closed loop's (:func:`closed_loop_monodromy`,
    docs/theory.md section 15.7): its columns span roll, the tank and the controller's dynamic rows, the
    monodromy is (4 + n_c) x (4 + n_c), and the settling and the monodromy run at least
    :func:`closed_loop_steps` steps per period, so that the controller's samples are whole steps that repeat
    with the encounter period.

    ``growth_rate`` [1/s] is the Floquet exponent of the largest multiplier, sigma = ln|mu| / T_e =
    w_e ln|mu| / 2 pi (|mu| = exp(sigma T_e)): the rate at which the slowest-decaying free roll (and
    tank) motion grows (> 0) or dies out (< 0) on the wave; on calm water (A_w = 0) without a tank
    it is the roll's decay rate -b44 / 2 (I44 + a44). Over the cells with a finite rate, attrs
    ``largest_growth_rate`` is the largest (negative: every cell stable, a disturbed roll dying out
    at least that fast everywhere on the map, a stability margin) and ``mean_growth_rate`` the mean."""
    grid_ratio, grid_amp = np.meshgrid(ratios, amplitudes)
    p = parameter_columns(model, grid_ratio, grid_amp, froude_number, heading)
    n = p.shape[1]
    active = is_active(model)
    if active:
        monodromy_steps = settle_steps = closed_loop_steps(model, p, max(monodromy_steps, settle_steps))
    settled = upright_response(model, p, settle_periods, settle_steps, tolerance=settle_tolerance)
    if progress is not None:
        progress(n // 2, n)
    if active:
        monodromy, closed_loop = closed_loop_monodromy(model, p, settled.final, monodromy_steps)
    else:
        monodromy, closed_loop = _roll_tank_monodromy(model, p, settled.final, monodromy_steps), {}
    finite = np.all(np.isfinite(monodromy), axis=(1, 2))
    largest = np.full(n, np.nan)
    largest[finite] = np.abs(np.linalg.eigvals(monodromy[finite])).max(axis=1)
    if progress is not None:
        progress(n, n)
    state = np.where(np.isfinite(largest), np.where(largest > 1.0, UNSTABLE, STABLE), FAILED).astype(np.int8)
    with np.errstate(divide="ignore"):  # a multiplier of 0 (no motion survives the period) is a rate of -inf
        growth = p[kernel.P_OMEGA] * np.log(largest) / (2.0 * math.pi)
    shape = grid_ratio.shape
    ds = xr.Dataset(
        {"largest_multiplier": (("wave_amplitude", "frequency_ratio"), largest.reshape(shape),
                                {"long_name": "largest Floquet multiplier modulus of roll (and tank)", "units": "1"}),
         "growth_rate": (("wave_amplitude", "frequency_ratio"), growth.reshape(shape),
                         {"long_name": "Floquet exponent of the largest multiplier, w_e ln|mu| / 2 pi", "units": "1/s"}),
         "state": (("wave_amplitude", "frequency_ratio"), state.reshape(shape),
                   {"long_name": "onset: 0 stable, 1 unstable (3 numerical failure)",
                    "flag_values": np.arange(4, dtype=np.int8), "flag_meanings": " ".join(STATE_NAMES)}),
         "heave_amplitude": (("wave_amplitude", "frequency_ratio"),
                             (0.5 * (settled.maxima[0] - settled.minima[0])).reshape(shape),
                             {"long_name": "heave amplitude of the upright response", "units": "m"}),
         "pitch_amplitude": (("wave_amplitude", "frequency_ratio"),
                             (0.5 * (settled.maxima[2] - settled.minima[2])).reshape(shape),
                             {"long_name": "pitch amplitude of the upright response", "units": "rad"})},
        coords={"frequency_ratio": coordinate(np.asarray(ratios, float), "frequency_ratio",
                                              "encounter frequency / roll natural frequency", "1"),
                "wave_amplitude": coordinate(np.asarray(amplitudes, float), "wave_amplitude", "wave amplitude", "m")},
        attrs=provenance("stability_map", _inputs(model, froude_number, heading),
                         {"method": "floquet", "settle_periods": settle_periods, "settle_steps_per_period": settle_steps,
                          "settle_tolerance": "none" if settle_tolerance is None else settle_tolerance,
                          "monodromy_steps_per_period": monodromy_steps,
                          "variational": "one-sided differences of the compiled right-hand side"}),
    )
    finite = np.isfinite(growth)
    ds.attrs["settle_periods_run"] = float(np.mean(settled.steps)) / settle_steps  # the mean over the points
    ds.attrs["largest_growth_rate"] = float(np.max(growth[finite])) if finite.any() else math.nan
    ds.attrs["mean_growth_rate"] = float(np.mean(growth[finite])) if finite.any() else math.nan
    ds.attrs.update(roll_damping_attrs(model, froude_number))
    if active:
        ds.attrs.update({**controller_attrs(model), **closed_loop})
    return _summarise(ds)


def _roll_tank_monodromy(model: CoupledModel, p: np.ndarray, orbit: np.ndarray, steps: int) -> np.ndarray:
    """The monodromy matrices (n, 4, 4) of the roll-tank variational equation about the upright ``orbit``
    (N_STATE, n) over one encounter period at ``steps`` per period, point x component x column, in
    (phi, tau, phi', tau'); (n, 2, 2) in (phi, phi') without a tank."""
    n = p.shape[1]
    y0 = np.zeros((kernel.N_VARIATIONAL, n))
    variational = right_hand_sides(model)[1]
    y0[:kernel.N_STATE] = orbit
    for c in range(4):
        y0[kernel.N_STATE + 4 * c + c] = 1.0
    period = batch.integrate_batch(variational, y0, p, p[kernel.P_OMEGA], steps_per_period=steps, periods=1,
                                   record_periods=0, angle_index=1, capsize_angle=np.full(n, np.inf))
    columns = period.final[kernel.N_STATE:].reshape(4, 4, n)  # [column, component, point]
    monodromy = np.transpose(columns, (2, 1, 0))  # point x component x column
    if model.tank is None:  # roll alone (phi, phi')
        monodromy = monodromy[:, [0, 2]][:, :, [0, 2]]
    return monodromy


# What a closed-loop Floquet map linearises (its attrs ``closed_loop``; docs/theory.md section 15.7)
CLOSED_LOOP_LINEARISATION = "linearised about the upright orbit, where the pump idles: the unsaturated law"
TUNING_LINEARISATION = ("; the tuning law has measured no roll there: its linearisation is the tank at its own "
                        "frequency (no stiffness added)")
# the names of a column's components (models.coupled.CONTROLLED_COMPONENTS), the controller's after roll and tank
CLOSED_LOOP_COMPONENTS = (("roll", "tank", "roll_rate", "tank_rate", "pump_lagged_pressure", "pump_applied_command")
                          + tuple(f"pump_queued_command_{k + 1}" for k in range(active_tank.MAX_DELAY_SAMPLES)))


def closed_loop_components(model: CoupledModel) -> list[int]:
    """The components of the closed loop's variational columns that the model's controller uses (indices into
    CLOSED_LOOP_COMPONENTS): roll, the tank and their rates, the lagged pressure only with a lag, the applied
    command, and the delay queue's first ``delay_samples`` rows. The others are not read (the lag's row is the
    applied command without a lag; the queue's further rows are left alone), so the monodromy on the used ones
    is the closed loop's."""
    controller = model.tank.controller
    dynamic = list(active_tank.DYNAMIC_ROWS)
    used = [0, 1, 2, 3] + ([4 + dynamic.index(active_tank.X_ACTUATOR)] if controller.lag > 0 else [])
    used.append(4 + dynamic.index(active_tank.X_APPLIED))
    used += [4 + dynamic.index(active_tank.X_QUEUE + k) for k in range(controller.delay_samples)]
    return used


MAX_CLOSED_LOOP_STEPS = 4096  # steps per period of a closed-loop Floquet map: a finer sampling is refused


def closed_loop_steps(model: CoupledModel, p: np.ndarray, minimum: int = MONODROMY_STEPS) -> int:
    """Steps per encounter period of an active tank's Floquet map: the smallest multiple of MONODROMY_STEPS, at
    least ``minimum``, whose step is at most the controller's sample_interval at the longest encounter period
    of the points ``p`` (the coarse monodromy step of a passive map would sample far slower than asked)."""
    longest = 2 * math.pi / float(np.min(p[kernel.P_OMEGA]))
    interval = model.tank.controller.sample_interval
    multiples = math.ceil(longest / (MONODROMY_STEPS * interval) - 1e-9)
    steps = MONODROMY_STEPS * max(multiples, 1)
    if steps > MAX_CLOSED_LOOP_STEPS:
        raise ShiprollInputError(f"{model.tank.controller.source}: sample_interval: expected at least "
                                 f"{longest / MAX_CLOSED_LOOP_STEPS:.3g} s for a closed-loop Floquet map (at most "
                                 f"{MAX_CLOSED_LOOP_STEPS} steps per encounter period of {longest:.3g} s), received "
                                 f"{interval:g} s")
    while steps < minimum:
        steps += MONODROMY_STEPS
    return steps


_CLOSED_LOOP: dict = {}


def closed_loop_kernels(model: CoupledModel):
    """(variational right-hand side, update) of an active tank's closed loop about the upright orbit: the exact
    restoring's own form (``kernel.tabulated_controlled_variational_rhs``, compiled once per hull in a session)
    or the generic one of the controlled polynomial kernel, and ``kernel.controlled_variational_update``."""
    rhs = right_hand_sides(model)[0]
    if id(rhs) not in _CLOSED_LOOP:
        exact = getattr(rhs, "controlled", None) is not None
        variational = (kernel.tabulated_controlled_variational_rhs(model.restoring.tabulated()) if exact
                       else kernel.controlled_variational_form(kernel.controlled_coupled_rhs))
        _CLOSED_LOOP[id(rhs)] = (variational, rhs)  # rhs kept: its id stays its own
    return _CLOSED_LOOP[id(rhs)][0], kernel.controlled_variational_update


def closed_loop_monodromy(model: CoupledModel, p: np.ndarray, orbit: np.ndarray, steps: int,
                          kernels=None) -> tuple[np.ndarray, dict]:
    """The monodromy matrices (n, 4 + n_c, 4 + n_c) of an active tank's closed loop about the upright ``orbit``
    (N_STATE, n) over one encounter period at ``steps`` per period (point x component x column, the components
    :func:`closed_loop_components`, pressures in units of the pump's largest pressure: the multipliers are the
    same in any units), and the attributes that say how it was run. The controller starts idle and samples
    every k steps, k a divisor of ``steps`` (:func:`prepare_sampling`): the sampling repeats with the period.
    ``kernels``: (variational, update) in place of :func:`closed_loop_kernels`'."""
    n = p.shape[1]
    sampling = prepare_sampling(model, p, steps)
    used = closed_loop_components(model)
    y0 = np.zeros((kernel.controlled_variational_width(len(used)), n))
    y0[:kernel.N_STATE] = orbit
    initial_controller_states(p, kernel.P_CONTROLLER, kernel.N_STATE, y0)
    for c, component in enumerate(used):
        y0[kernel.N_CONTROLLED_STATE + kernel.CONTROLLED_COMPONENTS * c + component] = 1.0
    variational, update = kernels if kernels is not None else closed_loop_kernels(model)
    period = batch.integrate_batch(variational, y0, p, p[kernel.P_OMEGA], steps_per_period=steps, periods=1,
                                   record_periods=0, angle_index=1, capsize_angle=np.full(n, np.inf), update=update)
    columns = period.final[kernel.N_CONTROLLED_STATE:].reshape(len(used), kernel.CONTROLLED_COMPONENTS, n)
    monodromy = np.transpose(columns[:, used], (2, 1, 0))  # point x component x column
    linearisation = CLOSED_LOOP_LINEARISATION + (TUNING_LINEARISATION if model.tank.controller.law == "tuning" else "")
    return monodromy, {"closed_loop": linearisation, "closed_loop_size": len(used),
                       "closed_loop_components": " ".join(CLOSED_LOOP_COMPONENTS[c] for c in used),
                       "closed_loop_steps": f"settling and monodromy at the smallest multiple of {MONODROMY_STEPS} "
                                            "steps per period whose step is at most the controller's sample_interval "
                                            "at the grid's longest encounter period",
                       **sampling}


def upright_response(model: CoupledModel, p: np.ndarray, settle_periods: int = SETTLE_PERIODS,
                     settle_steps: int = SETTLE_STEPS, store_every: int = 0,
                     tolerance: float | None = None) -> batch.BatchResult:
    """The upright periodic response (phi = tau = 0: heave and pitch forced by the wave) of every point,
    run ``settle_periods`` encounter periods from its linear steady state (:func:`linear_heave_pitch`,
    with the exact restoring's linear terms from :func:`exact_linear_terms`). Its ``final`` state is the
    orbit at a whole period. With a ``tolerance`` (a fraction, as SETTLE_TOLERANCE) a point stops as soon
    as its heave and pitch repeat their period to that fraction of the wave amplitude (of the wave slope
    k A_w for pitch; the rates times w_e), two periods running."""
    rhs, _ = right_hand_sides(model)
    exact = model.hull and model.restoring_mode == "exact"
    y0 = linear_heave_pitch(p, exact_linear_terms(model, p) if exact else None)
    stop = None
    if tolerance is not None:
        heave = tolerance * np.maximum(p[kernel.P_AMPLITUDE], 0.01)  # [m]; calm water: a centimetre's
        pitch = heave * p[kernel.P_WAVENUMBER]
        we = p[kernel.P_OMEGA]
        # the roll rows stay zero upright: quiet whatever the level
        stop = batch.EarlyStop(quiet_rows=(1,), quiet_level=1.0, periods=2, periodic_rows=(0, 2, 4, 6),
                               tolerance=np.vstack([heave, pitch, heave * we, pitch * we]))
    return batch.integrate_batch(rhs, y0, p, p[kernel.P_OMEGA], steps_per_period=settle_steps, periods=settle_periods,
                                 record_periods=1, angle_index=1, capsize_angle=np.full(p.shape[1], np.inf),
                                 store_every=store_every, early_stop=stop)


def dynamic_gm_variation(model: CoupledModel, ratios, amplitude: float, froude_number: float, heading: float,
                         samples: int = 48) -> dict:
    """GM along the upright periodic heave-pitch response of the coupled model (the dynamic
    counterpart of the quasi-static GM on the wave): GM(t) = -(dK/dphi at phi = 0) / (Delta g) of the
    restoring along one encounter period of the settled orbit; its mean, and the amplitude of its
    first harmonic at w_e about the mean (the dGM of Conceição & Neves eq. 7). Arrays over ``ratios``."""
    ratios = np.asarray(ratios, float)
    p = parameter_columns(model, ratios, np.full(ratios.size, amplitude), froude_number, heading)
    settled = upright_response(model, p)
    orbit = batch.integrate_batch(right_hand_sides(model)[0], settled.final, p, p[kernel.P_OMEGA],
                                  steps_per_period=samples, periods=1, record_periods=0, angle_index=1,
                                  capsize_angle=np.full(ratios.size, np.inf), store_every=1)
    small = 1e-6  # [rad] K is odd in phi: K / phi at this roll is dK/dphi to 1e-12
    gm = np.empty((samples, ratios.size))
    forces = np.empty((3, ratios.size))
    for n in range(samples):
        y = np.ascontiguousarray(orbit.samples[n])
        y[1] = small
        if model.hull and model.restoring_mode == "exact":
            table = model.restoring.tabulated()
            forces[1] = [table.forces(y[0, i], small, y[2, i], kernel.wave_phase(p, i, orbit.sample_times[n, i]),
                                      2 * math.pi / p[kernel.P_WAVENUMBER, i], amplitude)[1]
                         for i in range(ratios.size)]
        else:
            kernel.restoring_forces(np.ascontiguousarray(orbit.sample_times[n]), y, p, forces)
        gm[n] = -forces[1] / small / model.roll.weight
    first = 2.0 * np.mean(gm * np.exp(-2j * np.pi * np.arange(samples) / samples)[:, None], axis=0)
    return {"gm_mean": gm.mean(axis=0), "delta_gm": np.abs(first), "gm_along_orbit": gm}


# Steps of the central differences that linearise the exact restoring about the calm equilibrium:
# heave [m], pitch [rad] and wave amplitude [m] (its terms in the table are cubic in the waterline
# height between nodes 0.1 m apart, so the difference is the derivative to about 1e-6 of itself)
LINEAR_STEPS = (1e-3, 1e-4, 1e-3)


def exact_linear_terms(model: CoupledModel, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The linear heave-pitch terms of the exact restoring (from its section table, the kernel's) at
    every point of ``p``: the calm stiffness (n, 2, 2), -(dZ/dz, dZ/dtheta; dM/dz, dM/dtheta) at the
    equilibrium (C33, C35, C53, C55), and the first-harmonic Froude-Krylov heave force and pitch moment
    per unit wave amplitude (n, 2), complex a - i b of a cos chi + b sin chi (with Smith's decay), by
    central differences, once per wave length."""
    table = model.restoring.tabulated()
    dz, dtheta, da = LINEAR_STEPS
    calm = table.forces_batch([[dz, 0, 0, 0, 0], [-dz, 0, 0, 0, 0], [0, 0, dtheta, 0, 0], [0, 0, -dtheta, 0, 0]])
    by_z, by_theta = (calm[0] - calm[1]) / (2 * dz), (calm[2] - calm[3]) / (2 * dtheta)
    stiffness = -np.array([[by_z[0], by_theta[0]], [by_z[2], by_theta[2]]])
    # each wave once: the wave rows of its first point's column, four states on it
    _, first, back = np.unique(p[kernel.P_WAVENUMBER], return_index=True, return_inverse=True)
    pushes = np.array([[0, 0, 0, da, 0], [0, 0, 0, -da, 0], [0, 0, 0, da, math.pi / 2], [0, 0, 0, -da, math.pi / 2]])
    wave = table.forces_on_waves(np.tile(pushes, (first.size, 1)),
                                 np.repeat(p[kernel.P_WAVE_FACTORS:, first].T, 4, axis=0)).reshape(first.size, 4, 3)
    cos_part, sin_part = (wave[:, 0] - wave[:, 1]) / (2 * da), (wave[:, 2] - wave[:, 3]) / (2 * da)
    unit = cos_part[:, [0, 2]] - 1j * sin_part[:, [0, 2]]
    return np.broadcast_to(stiffness, (p.shape[1], 2, 2)), unit[np.ravel(back)]


def linear_heave_pitch(p: np.ndarray, terms: tuple | None = None) -> np.ndarray:
    """The linear steady heave and pitch of every point (upright), as initial states (8, n): the
    restoring's terms linear in z, theta and A_w with the diffraction, radiation and mass at w_e,
    solved in the frequency domain (all points at once); a start close to the periodic response
    shortens the transient. ``terms``: the restoring's linear terms as :func:`exact_linear_terms`
    gives them; None: the polynomial's, from its coefficients in ``p``."""
    def coefficient(force, powers, h=0):
        return p[kernel.restoring_row(force, _TERM_INDEX[(powers, h)])]

    def pair(a, b, c, d):  # (n, 2, 2) from four rows
        return np.stack([np.stack([a, b], axis=-1), np.stack([c, d], axis=-1)], axis=-2)

    we, amp = p[kernel.P_OMEGA], p[kernel.P_AMPLITUDE]
    if terms is None:
        stiffness = -pair(coefficient(0, (1, 0, 0, 0)), coefficient(0, (0, 0, 1, 0)),
                          coefficient(2, (1, 0, 0, 0)), coefficient(2, (0, 0, 1, 0)))
        # F(t) = Re(F e^{i chi}): a cos chi + b sin chi -> F = a - i b
        froude_krylov = np.stack([coefficient(0, (0, 0, 0, 1), 1) - 1j * coefficient(0, (0, 0, 0, 1), -1),
                                  coefficient(2, (0, 0, 0, 1), 1) - 1j * coefficient(2, (0, 0, 0, 1), -1)], axis=-1)
    else:
        stiffness, froude_krylov = terms
    mass = pair(p[kernel.P_M33], p[kernel.P_M35], p[kernel.P_M53], p[kernel.P_M55])
    damping = pair(p[kernel.P_B33], p[kernel.P_B35], p[kernel.P_B53], p[kernel.P_B55])
    diffraction = np.stack([p[kernel.P_D3C] - 1j * p[kernel.P_D3S], p[kernel.P_D5C] - 1j * p[kernel.P_D5S]], axis=-1)
    force = (froude_krylov + diffraction) * amp[:, None]
    # Re(F e^{i chi}) with chi = s w_e t + chi_0 is Re(G e^{i w_e t}), G = F e^{i chi_0} (s = 1) or its conjugate
    forcing = force * np.exp(1j * p[kernel.P_PHASE])[:, None]
    forcing = np.where(p[kernel.P_DIRECTION][:, None] < 0, forcing.conj(), forcing)
    w = we[:, None, None]
    locked = p[kernel.P_LOCKED] > 0
    impedance = np.where(locked[:, None, None], np.eye(2), stiffness - w**2 * mass + 1j * w * damping)
    response = np.linalg.solve(impedance, np.where(locked[:, None], 0.0, forcing)[..., None])[..., 0]
    y = np.zeros((kernel.N_STATE, p.shape[1]))
    y[[0, 2]] = response.real.T
    y[[4, 6]] = (1j * we[:, None] * response).real.T
    return y


SAMPLES_PER_ENCOUNTER_PERIOD = 16  # stored samples of a time series: 32 per roll period at w_e = 2 w4


def simulate(model: CoupledModel, frequency_ratio: float, amplitude: float, froude_number: float, heading: float, *,
             run=None, duration: float | None = None, integrator: str = "fast") -> xr.Dataset:
    """Time series of heave, roll, pitch and the tank fluid at one (w_e / w4, A_w) from the initial
    heel, and the steady amplitudes over the last ``record_periods`` encounter periods (attrs
    ``state``, ``roll_amplitude_deg``, ``heave_amplitude``, ``pitch_amplitude_deg``)."""
    p = parameter_columns(model, np.array([frequency_ratio]), np.array([amplitude]), froude_number, heading)
    steps, periods, record = _settings(None, run)
    heel = (run or DEFAULT_RUN).initial_heel
    we = float(p[kernel.P_OMEGA, 0])
    duration = duration if duration is not None else (run.duration if run is not None and run.duration else None)
    if duration is not None:
        periods = max(int(math.ceil(duration * we / (2 * math.pi))), 2 * record)
    store = max(steps // SAMPLES_PER_ENCOUNTER_PERIOD, 1)
    capsize = _capsize_angles(model, 1)
    sampling = prepare_sampling(model, p, steps)
    y0 = initial_states(model, p, run)
    if integrator == "scipy":
        result = batch.integrate_reference(_reference_rhs(model), y0, p, p[kernel.P_OMEGA], steps_per_period=steps,
                                           periods=periods, record_periods=record, angle_index=1, capsize_angle=capsize,
                                           store_every=store, update_python=_reference_update(model, steps))
    else:
        rhs, update = kernels(model)
        result = batch.integrate_batch(rhs, y0, p, p[kernel.P_OMEGA], steps_per_period=steps, periods=periods,
                                       record_periods=record, angle_index=1, capsize_angle=capsize, store_every=store,
                                       update=update)
    state = int(classify(result, math.isfinite(model.capsize_angle))[0])
    time = result.sample_times[:, 0]
    samples = result.samples[:, :, 0]
    omega, wave_length = wave_for_encounter(np.array([we]), froude_number, heading, model.length)

    def amplitude_of(row):
        return float(0.5 * (result.maxima[row, 0] - result.minima[row, 0])) if state <= UNSTABLE else math.nan

    series = {"heave": ("m", "heave, up"), "roll": ("rad", "roll, port side up"), "pitch": ("rad", "pitch, bow down"),
              "tank": ("rad", "tank fluid angle")}
    data = {name: ("time", samples[:, row], {"long_name": text, "units": units})
            for row, (name, (units, text)) in enumerate(series.items())}
    data["wave_elevation"] = ("time", amplitude * np.cos(p[kernel.P_DIRECTION, 0] * we * time + p[kernel.P_PHASE, 0]),
                              {"long_name": "wave elevation at G", "units": "m"})
    if is_active(model):
        for name, (row, units, text) in PUMP_SERIES.items():
            data[name] = ("time", samples[:, kernel.N_STATE + row], {"long_name": text, "units": units})
    ds = xr.Dataset(data, coords={"time": coordinate(time, "time", "time", "s")},
                    attrs=provenance("coupled_simulation", {**_inputs(model, froude_number, heading),
                                                            "frequency_ratio": frequency_ratio, "wave_amplitude": amplitude},
                                     {"integrator": "batched RK4 (numba)" if integrator == "fast" else "scipy solve_ivp",
                                      "steps_per_period": steps, "periods": periods, "record_periods": record,
                                      "initial_heel_deg": math.degrees(heel), **_start_settings(run)}))
    ds.attrs.update({
        "state": STATE_NAMES[state], "roll_amplitude_deg": math.degrees(amplitude_of(1)), "heave_amplitude": amplitude_of(0),
        "pitch_amplitude_deg": math.degrees(amplitude_of(2)), "tank_amplitude_deg": math.degrees(amplitude_of(3)),
        "initial_heave": float(y0[0, 0]), "initial_pitch_deg": math.degrees(y0[2, 0]),
        "encounter_frequency": we, "wave_frequency": float(omega[0]), "wave_length": float(wave_length[0]),
        "event_time": float(result.event_time[0]), "capsize_angle_deg": math.degrees(model.capsize_angle),
        "natural_frequency": model.natural_frequency, **roll_damping_attrs(model, froude_number),
        **{name: int(flag[0]) for name, (flag, _) in validity_flags(model, np.nanmax(np.abs(samples), axis=0)[:, None]).items()},
        **controller_attrs(model), **sampling,
    })
    if is_active(model):
        ds.attrs.update({name: float(values[0]) for name, values in pump_records(result, [we], steps).items()})
        ds.attrs["pump_energy"] = float(result.final[kernel.N_STATE + active_tank.X_ENERGY, 0])
    return ds


# an active tank's time series of a single run: name -> (controller row, units, long name)
PUMP_SERIES = {
    "pump_pressure": (active_tank.X_PRESSURE, "Pa", "pump pressure, starboard to port across the duct"),
    "pump_flow": (active_tank.X_FLOW, "m3 s-1", "flow through the pump, to port"),
    "pump_power": (active_tank.X_POWER, "W", "pump power on the fluid (negative: braking)"),
    "pump_energy": (active_tank.X_ENERGY, "J", "energy the pump has drawn (no credit for braking)"),
}
