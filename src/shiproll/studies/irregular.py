"""Parametric roll in irregular seas: many random-phase realizations of a sea state run through the
coupled heave-roll-pitch-tank model with Cummins radiation (``shiproll.models.irregular_coupled``), as
columns of the batched integrator, and the probability of large roll from their outcomes
(docs/theory.md sections 14.6 and 14.8).

Each realization is one record: the wave ramped in over ``ramp`` seconds, then ``duration`` seconds
recorded. Its outcomes: the largest |roll| of the record, capsize (the roll reaching the capsize
angle: every threshold exceeded), numerical failure (no trial: left out of the probabilities and
counted apart), and the means and standard deviations of heave, roll, pitch, the tank angle and the
elevation at G (the realized H_s = 4 sigma of the elevation met at G) over the record.

The probability that the roll exceeds a threshold within the exposure T: the share p of records that
exceed it, with its binomial confidence interval (``shiproll.solvers.exceedance``), and over the
exposure P_T = 1 - (1 - p)^(T / duration) when the records are shorter than the exposure: the
exposure taken as T / duration independent records. Stated with every result: it holds where
episodes of large roll in separate stretches of the same sea are independent (their wave groups are,
beyond the correlation time of the sea, a few tens of seconds) and it counts the roll's start-up from
the initial heel once per record.

A model whose tank has a controller (an active tank, docs/theory.md sections 14.8 and 15) runs with its
controller's rows and update, and the study reports its pump's largest pressure, flow and power, the energy it
draws per hour and the share of steps its limits cut, over each record.

Roll starts from the run's initial heel: in long-crested head or following seas a symmetric hull
meets no roll moment, and the roll grows only parametrically from that disturbance.
"""

import json
import math
import time
from dataclasses import dataclass, field, replace

import numpy as np
import xarray as xr

from shiproll.descriptions.constants import GRAVITY
from shiproll.descriptions.seas import SeaState
from shiproll.descriptions.waves import encounter_frequency
from shiproll.errors import ShiprollInputError, warn
from shiproll.models import active_tank
from shiproll.models import coupled as kernel
from shiproll.models import irregular_coupled as irregular
from shiproll.models.forward_speed import diffraction_at_speed
from shiproll.models.irregular_waves import components_for_duration, realizations
from shiproll.models.radiation import fit_radiation_table
from shiproll.solvers import batch
from shiproll.solvers.exceedance import binomial_interval, over_exposure
from shiproll.studies.coupled import (DEFAULT_RUN, PUMP_VARIABLES, CoupledModel, _capsize_angles, controller_attrs,
                                      forward_speed, in_blocks, initial_states, is_active, pump_records, ship_columns)
from shiproll.studies.provenance import coordinate, provenance

HEAVE_PITCH = ((3, 3), (3, 5), (5, 3), (5, 5))
DEFAULT_THRESHOLDS_DEG = (25.0, 30.0, 40.0)
DEFAULT_EXPOSURE = 3 * 3600.0  # [s]
# The band of a realization for the motions: 99 % of m0, the 0.5 % above carried by waves far shorter than
# the hull, which it filters (their forces cancel along it), but which would set the time step and the
# component count (14.5a) alone; the realized H_s is then 0.995 of the sea's (hs_realized shows it)
MOTION_LOST_ENERGY = 1e-2
# w_e / w4 at the spectral peak of the seas "around the parametric band" (parametric_band_seas): the middle of
# the default ship's unstable band on its regular maps (2.1 to 2.45 at Fn 0.3, docs/theory.md 11.6)
BAND_RATIO = 2.3
# the H_s [m] of a report's seas around the parametric band: on the default ship (T_p 4.6 s at Fn 0.2, 4.9 s at
# Fn 0.3 there) within the breaking steepness H_s / lambda_p <= 1/15 (H_s up to 2.2 and 2.5 m)
BAND_HEIGHTS = (1.0, 1.5, 2.0)
BAND_FROUDE_NUMBERS = (0.2, 0.3)
PROGRESS_BLOCK = 64  # realizations per call of the integrator between progress reports (4 chunks per thread)


@dataclass(frozen=True)
class IrregularSettings:
    """How the realizations run (module docstring): ``duration`` [s] recorded after a ``ramp`` [s];
    ``realizations`` per condition from ``seed``; ``components`` per realization (None: the fewest the
    record resolves, ``components_for_duration`` at the condition's speed); the band's ``lost_energy``;
    ``steps_per_period`` RK4 steps per period of the fastest component met; the roll ``thresholds``
    [rad], the ``exposure`` [s] and the confidence interval's ``confidence`` and ``method``."""

    duration: float = 600.0
    ramp: float = 30.0
    realizations: int = 20
    seed: int = 0
    components: int | None = None
    random_amplitudes: bool = False
    lost_energy: float = MOTION_LOST_ENERGY
    steps_per_period: int = 10
    thresholds: tuple = field(default_factory=lambda: tuple(math.radians(v) for v in DEFAULT_THRESHOLDS_DEG))
    exposure: float = DEFAULT_EXPOSURE
    confidence: float = 0.95
    method: str = "clopper-pearson"

    def __post_init__(self):
        for name in ("duration", "ramp", "exposure"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ShiprollInputError(f"{name}: expected a time > 0 s, received {value!r}")
        for name, low in (("realizations", 1), ("steps_per_period", 4)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
                raise ShiprollInputError(f"{name}: expected an integer >= {low}, received {value!r}")
        if self.components is not None and (isinstance(self.components, bool) or self.components < 1):
            raise ShiprollInputError(f"components: expected an integer >= 1, received {self.components!r}")
        if not self.thresholds or any(not (0 < v < math.pi) for v in self.thresholds):
            raise ShiprollInputError(f"thresholds: expected roll angles between 0 and 180 deg, received "
                                     f"{[math.degrees(v) for v in self.thresholds]}")
        if self.exposure < self.duration:
            raise ShiprollInputError(f"exposure: expected at least the record's duration {self.duration:g} s (a "
                                     f"record does not resolve a shorter exposure), received {self.exposure:g} s")


# --- the model's pieces: radiation by Cummins, the seas' components ----------------------------------

_RADIATION: dict = {}


def radiation_system(model: CoupledModel) -> tuple:
    """The zero-speed heave-pitch radiation of the model's table as the kernel's state-space blocks
    (``irregular_coupled.RADIATION_INPUTS``): (rad_a, rad_b, rad_c, blocks, A33inf), the
    infinite-frequency added masses (2, 2) [kg, kg m, kg m^2] and the fits {entry: RadiationFit}; fitted
    once per table's numbers (``shiproll.models.radiation.fit_radiation_table``)."""
    key = _table_key(model.radiation)
    if key not in _RADIATION:
        if len(_RADIATION) >= 8:  # a few tables a session
            _RADIATION.pop(next(iter(_RADIATION)))
        fits = fit_radiation_table(model.radiation, entries=HEAVE_PITCH)
        orders = [fits[entry].order for entry, _ in irregular.RADIATION_INPUTS]
        n_r = sum(orders)
        rad_a, rad_b, rad_c = np.zeros((n_r, n_r)), np.zeros(n_r), np.zeros(n_r)
        blocks = np.zeros((len(orders), 3), dtype=np.int64)
        first = 0
        for b, ((entry, drive), order) in enumerate(zip(irregular.RADIATION_INPUTS, orders)):
            fit = fits[entry]
            rows = slice(first, first + order)
            rad_a[rows, rows], rad_b[rows], rad_c[rows] = fit.ar, fit.br[:, 0], fit.cr[0]
            blocks[b] = first, order, drive
            first += order
        added_inf = np.array([[fits[(3, 3)].added_mass_infinity, fits[(3, 5)].added_mass_infinity],
                              [fits[(5, 3)].added_mass_infinity, fits[(5, 5)].added_mass_infinity]])
        _RADIATION[key] = ((rad_a, rad_b, rad_c, blocks, added_inf[0, 0]), added_inf, fits)
    return _RADIATION[key]


def _table_key(table) -> bytes:
    """A hydrodynamic table's radiation by its numbers (equal tables of models resolved apart share one fit)."""
    return b"".join(np.ascontiguousarray(getattr(table, name), float).tobytes()
                    for name in ("frequency", "added_mass", "damping"))


def ship_speed(model: CoupledModel, froude_number: float) -> float:
    """The ship's speed U = Fn sqrt(g L) [m/s]: how it meets the waves, whatever its radiation's speed terms
    (``forward_speed``, 0 with the zero-speed coefficients)."""
    return froude_number * math.sqrt(GRAVITY * model.length)


def sea_coefficients(model: CoupledModel, frequency, speed: float, heading: float,
                     stf_speed: float | None = None) -> tuple:
    """sigma (N,) [rad/s] and the coefficient arrays (stations + 3, N) (c, s) of components at wave
    frequencies ``frequency`` [rad/s] met at ``speed`` U [m/s] in head (heading pi) or following (0) seas, STF's
    diffraction speed term at ``stf_speed`` (default ``speed``; 0: the zero-speed diffraction)
    (``irregular_coupled``; docs/theory.md eq. 14.24): per component its wave factors along the hull with
    its own Smith factors, its diffraction heave force and pitch moment at its own frequency (with STF's
    speed term at its encounter frequency) and the horizontal pressure's pitch moment, all per unit
    amplitude, as the regular model's ``parameter_columns`` makes them for a regular wave.

    chi_n = sigma_n t + chi0_n with sigma_n = s omega_e,n, s = sign(cos heading) (eq. 14.7). A component
    that the ship overtakes in following seas (omega_e,n < 0) runs its phase backwards; its diffraction is
    then that of a wave met at |omega_e,n| with the phase running that way (``diffraction_at_speed`` with
    direction -s). Two components met at one encounter frequency stay two components, each with its own
    wave length along the hull. A component outside the table's diffraction frequencies has no
    diffraction force (its Froude-Krylov force, in the restoring, stays). STF's term (U / i w_e) F3 is taken at
    |omega_e,n| no lower than the table's lowest frequency: it grows without bound as omega_e -> 0 (following-sea
    components met at almost their own speed), where strip theory, which needs omega_e well above U / L, has
    nothing to say."""
    w = np.asarray(frequency, float)
    stf_speed = speed if stf_speed is None else stf_speed
    s = -1.0 if math.cos(heading) < 0 else 1.0
    along = math.pi if s < 0 else 0.0
    we = np.asarray(encounter_frequency(w, speed, along), float)
    sigma = s * we
    lengths = 2.0 * math.pi * GRAVITY / w**2
    table = model.restoring.tabulated()
    model.restoring.prepare_waves(lengths)
    stations = model.restoring.geometry.x.size
    coef = np.zeros((2, stations + 3, w.size))
    radiation = model.radiation
    covered = (w >= radiation.wave_frequency[0]) & (w <= radiation.wave_frequency[-1]) \
        if radiation.diffraction is not None else np.zeros(w.size, bool)
    for n, length in enumerate(lengths):
        coef[0, :stations, n], coef[1, :stations, n] = table.wave_factors(length)
        coef[:, stations + 2, n] = model.restoring.horizontal_pitch_moment(length)
        if covered[n]:
            force = radiation.diffraction_at(w[n], along)
            if stf_speed > 0:
                met = max(abs(we[n]), float(radiation.frequency[0]))
                force = diffraction_at_speed(force, stf_speed, met, math.copysign(1.0, sigma[n]))
            # Re(a F e^{i chi}) = a (Re F cos chi - Im F sin chi), as parameter_columns
            coef[:, stations, n] = force[0].real, -force[0].imag
            coef[:, stations + 1, n] = force[2].real, -force[2].imag
    return sigma, coef[0], coef[1], covered


# --- the runs ---------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Condition:
    """One model (with its tank or without) at one speed meeting the realizations ``waves`` (a list of
    ``WaveComponents`` on one set of frequencies, ``irregular_waves.realizations``)."""

    model: CoupledModel
    froude_number: float
    waves: list


def sea_condition(model: CoupledModel, sea: SeaState, froude_number: float, heading: float,
                  settings: IrregularSettings, seed) -> Condition:
    """The condition of ``settings.realizations`` realizations of ``sea`` from ``seed`` (an int or a
    SeedSequence), with ``settings.components`` components or, by default, the fewest that the record
    resolves at the ship's speed (``components_for_duration``)."""
    speed = ship_speed(model, froude_number)
    count = settings.components if settings.components is not None else components_for_duration(
        sea, settings.duration, settings.lost_energy, speed=speed, heading=heading)
    waves = realizations(sea, int(count), settings.realizations, seed, random_amplitudes=settings.random_amplitudes,
                         lost_energy=settings.lost_energy, duration=settings.duration, speed=speed, heading=heading)
    return Condition(model, froude_number, waves)


def _check_conditions(conditions, heading):
    if not conditions:
        raise ShiprollInputError("conditions: expected at least one sea state and speed")
    if abs(abs(math.cos(heading)) - 1.0) > 1e-9:
        raise ShiprollInputError(f"heading: the coupled model in irregular seas takes head (180 deg) or following "
                                 f"(0 deg) seas, received {math.degrees(heading):g} deg")
    hull = conditions[0].model
    for c in conditions:
        if not c.model.hull or c.model.restoring_mode != "exact":
            raise ShiprollInputError(f"model: irregular seas need a hull kind with the exact restoring (its wave along "
                                     f"the hull), received the {c.model.kind} model with the {c.model.restoring_mode} "
                                     "restoring")
        if c.model.restoring.tabulated() is not hull.restoring.tabulated() or not _same_table(c.model.radiation,
                                                                                               hull.radiation):
            raise ShiprollInputError("conditions: expected one hull and one hydrodynamic table for all conditions")
    return hull


def _same_table(a, b) -> bool:
    return a is b or all(np.array_equal(getattr(a, name), getattr(b, name))
                         for name in ("frequency", "added_mass", "damping", "wave_frequency", "diffraction"))


def run_conditions(conditions: list[Condition], heading: float, settings: IrregularSettings, *, run=None,
                   progress=None, parallel: bool = True) -> dict:
    """Every condition's realizations through the irregular kernel at once (all on one time step, the
    fastest component's period over ``settings.steps_per_period``): the batch result (one column per
    realization, condition by condition) and the run's time grid. ``parallel``: blocks of points on threads
    (``shiproll.threads``) or on this thread alone."""
    hull = _check_conditions(conditions, heading)
    run = run if run is not None else DEFAULT_RUN
    s = -1.0 if math.cos(heading) < 0 else 1.0
    n = max(c.waves[0].frequency.size for c in conditions)  # a condition with fewer: components of zero amplitude
    radiation, added_inf, _ = radiation_system(hull)
    stations = hull.restoring.geometry.x.size
    sigma = np.zeros((len(conditions), n))
    coef_cos, coef_sin = np.zeros((2, len(conditions), n, stations + 3))  # the kernel's layout: rows last
    p_parts, y_parts = [], []
    uncovered_share = 0.0
    for k, c in enumerate(conditions):
        count = c.waves[0].frequency.size
        speed = forward_speed(c.model, c.froude_number)  # of the radiation's speed terms (0: zero-speed)
        sig, cc, cs, covered = sea_coefficients(c.model, c.waves[0].frequency, ship_speed(c.model, c.froude_number),
                                                heading, speed)
        sigma[k, :count], coef_cos[k, :count], coef_sin[k, :count] = sig, cc.T, cs.T
        energy = c.waves[0].amplitude**2
        uncovered_share = max(uncovered_share, float(energy[~covered].sum() / max(energy.sum(), 1e-300)))
        p = ship_columns(c.model, c.froude_number, len(c.waves))
        roll = c.model.roll
        p[[kernel.P_M33, kernel.P_M35, kernel.P_M53, kernel.P_M55]] = np.array(
            [roll.displacement + added_inf[0, 0], added_inf[0, 1], added_inf[1, 0],
             c.model.pitch_inertia + added_inf[1, 1]])[:, None]
        # the speed terms of Cummins' form that are damping (eq. 14.25): -U A33inf theta' in heave, +U A33inf z' in pitch
        p[kernel.P_B35], p[kernel.P_B53] = speed * added_inf[0, 0], -speed * added_inf[0, 0]
        p[kernel.P_DIRECTION] = s
        extra = np.zeros((irregular.n_parameters(n) - kernel.N_PARAMETERS, len(c.waves)))
        extra[irregular.P_SEA - kernel.N_PARAMETERS] = k
        extra[irregular.P_SPEED - kernel.N_PARAMETERS] = speed
        extra[irregular.P_PITCH_LIMIT - kernel.N_PARAMETERS] = irregular.PITCH_LIMIT
        first = irregular.P_PHASES - kernel.N_PARAMETERS
        for j, wave in enumerate(c.waves):
            if not np.array_equal(wave.frequency, c.waves[0].frequency):
                raise ShiprollInputError("waves: expected the realizations of a condition on one set of frequencies")
            chi0 = -s * wave.phase  # eq. 14.7
            extra[first:first + count, j] = wave.amplitude * np.cos(chi0)
            extra[first + n:first + n + count, j] = wave.amplitude * np.sin(chi0)
        p_parts.append(np.vstack([p, extra]))
        y_parts.append(initial_states(c.model, p, run)[:kernel.N_STATE])  # an active tank's rows: below, at s0
    if uncovered_share > 0.01:
        warn(f"sea state: {100 * uncovered_share:.3g} % of a realization's energy lies outside the hydrodynamic table's "
             f"diffraction frequencies {hull.radiation.wave_frequency[0]:g} to {hull.radiation.wave_frequency[-1]:g} "
             "rad/s; those components have no diffraction force")
    fastest = float(np.max(np.abs(sigma)))
    period = 2.0 * math.pi / fastest
    ramp_periods = max(1, math.ceil(settings.ramp / period))
    window = max(1, math.ceil(settings.duration / (2.0 * period)))
    p = np.ascontiguousarray(np.hstack(p_parts))
    p[kernel.P_OMEGA] = fastest
    p[irregular.P_RAMP] = ramp_periods * period
    n_r = radiation[1].size
    # an active tank anywhere: every column carries the controller's rows (a passive column's, C_LAW 0, stay idle
    # and its motions keep the passive kernel's bits), one batch on one time step for all
    controlled = any(is_active(c.model) for c in conditions)
    s0 = irregular.n_state(n_r)
    y0 = np.zeros((irregular.n_state(n_r, controlled), p.shape[1]))
    y0[:kernel.N_STATE] = np.hstack(y_parts)
    dt = period / settings.steps_per_period
    sample_intervals = _prepare_controllers(conditions, p, y0, s0, dt) if controlled else np.full(p.shape[1], np.nan)
    rhs = irregular.irregular_rhs(hull.restoring.tabulated(), (sigma, coef_cos, coef_sin), radiation, controlled)
    integrate = _integrator(rhs, parallel)  # compiles the right-hand side here, before the timed integration
    start = time.perf_counter()
    result = in_blocks(integrate, y0, p, progress, capsize_angle=_capsize_angles(hull, p.shape[1]),
                       block=PROGRESS_BLOCK, steps_per_period=settings.steps_per_period, periods=ramp_periods + 2 * window,
                       record_periods=window, angle_index=1)
    return {"result": result, "components": n, "record": 2 * window * period, "ramp": ramp_periods * period,
            "time_step": dt, "fastest": fastest, "n_radiation": n_r, "controller_rows": s0 if controlled else None,
            "steps_per_period": settings.steps_per_period, "omega": p[kernel.P_OMEGA],
            "pumped": p[kernel.P_CONTROLLER + active_tank.C_LAW] != 0.0, "sample_intervals": sample_intervals,
            "integration_seconds": time.perf_counter() - start}


def _prepare_controllers(conditions, p, y0, s0, dt) -> np.ndarray:
    """An active tank's columns: its samples in whole steps ``dt`` [s] of the run, the nearest to its
    sample_interval (``active_tank.set_sampling``; an irregular sea has no period for them to repeat with), a
    warning where that is far from it, and the controller's initial rows s0 + X_* of ``y0`` (in place).
    Returns the sample interval run per column [s] (NaN: no controller)."""
    intervals = active_tank.set_sampling(p, kernel.P_CONTROLLER, dt)
    active_tank.initial_controller_states(p, kernel.P_CONTROLLER, s0, y0)
    warned, first = set(), 0
    for c in conditions:
        columns = slice(first, first + len(c.waves))
        first += len(c.waves)
        if not is_active(c.model):
            continue
        controller, run = c.model.tank.controller, float(intervals[columns].max())
        key = (controller.source, controller.sample_interval, controller.lag)
        if key in warned:
            continue
        warned.add(key)
        if not controller.sample_interval / 1.5 <= run <= 1.5 * controller.sample_interval:
            warn(f"{controller.source}: sample_interval: {controller.sample_interval:g} s asked, {run:.3g} s run (whole "
                 f"steps of the run's time step {dt:.3g} s); give a larger steps_per_period")
        if 0 < controller.lag < active_tank.FAST_LAG * dt:
            warn(f"{controller.source}: lag: {controller.lag:g} s is below half the run's step ({dt:.3g} s): run as no "
                 "lag (the pump follows its command within the step)")
    return intervals


def _integrator(rhs, parallel):
    """The integrator over one block of points for ``in_blocks``, its right-hand side (and a controlled one's
    update, ``rhs.update``) compiled first."""
    rhs.compile(batch.RHS_SIGNATURE)
    update = getattr(rhs, "update", None)
    if update is not None:
        update.compile(batch.RHS_SIGNATURE)

    def run_block(y0, p, omega, **settings):
        return batch.integrate_batch(rhs, y0, p, omega, parallel=parallel, update=update, **settings)
    return run_block


def _outcomes(out: dict) -> dict:
    """Per realization (all conditions in a row): status, the largest |roll| of the record [rad] (the
    capsize angle's excess kept as inf for a capsized one), and the record's standard deviations of
    heave [m], roll, pitch, the tank angle [rad] and the elevation at G [m]."""
    result = out["result"]
    record = out["record"]
    stats = kernel.N_STATE + out["n_radiation"] + 1
    status = result.status
    largest = np.fmax(np.fmax(result.maxima[1], -result.minima[1]),
                      np.fmax(result.previous_maxima[1], -result.previous_minima[1]))
    capsized = status == batch.CAPSIZED
    failed = status == batch.FAILED
    largest = np.where(capsized, np.inf, np.where(failed, np.nan, largest))
    k = len(irregular.STATISTICS)
    mean = result.final[stats:stats + k] / record
    square = result.final[stats + k:stats + 2 * k] / record
    std = np.sqrt(np.maximum(square - mean**2, 0.0))
    std[:, capsized | failed] = np.nan
    return {"status": status, "roll_max": largest, "std": std, "mean": mean, "pump": pump_outcomes(out)}


def pump_outcomes(out: dict) -> dict:
    """Per realization (all conditions in a row) the pump's numbers (``studies.coupled.PUMP_VARIABLES``) over
    the record: both of the kernel's record windows, which are the record after the ramp (``run_conditions``),
    joined: the largest |dp|, |Q|, |P| of the pump's monitors over them, and the energy drawn and the
    saturated steps gained over them per hour and per step (``pump_records`` on the joined windows). NaN for a
    realization without a pump (no tank, a passive tank) or without a whole record (capsized, failed)."""
    result, s0 = out["result"], out["controller_rows"]
    if s0 is None:
        return {name: np.full(result.status.size, np.nan) for name in PUMP_VARIABLES}
    record = replace(result, maxima=np.maximum(result.maxima, result.previous_maxima),
                     minima=np.minimum(result.minima, result.previous_minima))
    numbers = pump_records(record, out["omega"], out["steps_per_period"], s0)
    return {name: np.where(out["pumped"], values, np.nan) for name, values in numbers.items()}


def exceedance(roll_max, status, thresholds, record: float, exposure: float, confidence: float, method: str) -> dict:
    """The probabilities over the realizations' last axis: for each threshold the share of records whose
    roll exceeded it (a capsize exceeds every threshold), its confidence interval, and both over the
    exposure (module docstring); failed realizations are left out (counted apart)."""
    trials = status != batch.FAILED
    n = trials.sum(axis=-1)
    m = max(1.0, exposure / record)  # a record a fraction of a period longer than the exposure covers it
    out = {"trials": n, "failed": (~trials).sum(axis=-1),
           "capsized": (status == batch.CAPSIZED).sum(axis=-1)}
    per_threshold = []
    for threshold in thresholds:
        k = ((roll_max > threshold) & trials).sum(axis=-1)
        low, high = binomial_interval(k, n, confidence, method)
        p = np.where(n > 0, k / np.maximum(n, 1), np.nan)
        # no trial, no probability: NaN (its interval (0, 1), nothing known)
        exposed = np.where(n > 0, over_exposure(np.nan_to_num(p), m), np.nan)
        per_threshold.append((k, p, exposed, over_exposure(np.asarray(low), m), over_exposure(np.asarray(high), m)))
    out["exceeded"], out["record_probability"], out["probability"], out["ci_low"], out["ci_high"] = (
        np.stack([np.asarray(v[i], float) for v in per_threshold], axis=-1) for i in range(5))
    low, high = binomial_interval(out["capsized"], n, confidence, method)
    out["capsize_probability"] = np.where(n > 0, over_exposure(out["capsized"] / np.maximum(n, 1), m), np.nan)
    out["capsize_ci_low"], out["capsize_ci_high"] = over_exposure(np.asarray(low), m), over_exposure(np.asarray(high), m)
    return out


def irregular_study(models: dict, seas: list, froude_numbers, heading: float, settings: IrregularSettings, *,
                    run=None, progress=None) -> xr.Dataset:
    """The probability of large roll for every model (``models``: {name: CoupledModel}, e.g. the ship with
    its tank and without), sea state (``seas``: SeaState) and Froude number, from
    ``settings.realizations`` realizations each (module docstring).

    Every model meets the same realizations of a sea state at a speed (common random numbers: the
    tank's effect is measured on the same waves). Seeds: ``settings.seed`` spawns one child per (sea,
    Froude number), in that order.

    Returns
    -------
    xarray.Dataset
        Dims tank (the models' names), sea, froude_number, realization, threshold. Per realization:
        status (0 completed, 1 capsized, 2 failed), roll_max [deg] (inf: capsized), heave_std [m],
        roll_std, pitch_std, tank_std [deg], hs_realized [m] (4 sigma of the elevation met at G over the
        record). Per condition: exceedance_probability, ci_low, ci_high (over the exposure), the record's
        probability, capsize_probability (with its interval), trials, failed. Coords of sea: spectrum,
        significant_height, peak_period (T_p of JONSWAP and PM, else NaN), zero_crossing_period; of tank:
        controller (its law, "passive" for a tank with the pump off, "none" without a tank).

        Where a model's tank is active (``studies.coupled.is_active``), the pump's numbers over the record
        (``studies.coupled.PUMP_VARIABLES``: pump_pressure_max [Pa], pump_flow_max [m3/s], pump_power_max [W],
        pump_energy_per_hour [kW h], pump_saturated_fraction) per realization, NaN without a pump or a whole
        record (capsized, failed), and their means over the realizations with a record per condition
        (``<name>_mean``); controller_sample_interval [s] per tank (the sample interval run: whole steps of the
        run's step) and the attribute controller_settings (JSON, per tank name: ``controller_attrs``). Models with
        different laws, passive tanks and no tank run in one batch; a passive tank there has the bits of a study
        without any active tank.
    """
    if not models:
        raise ShiprollInputError("models: expected at least one model (the ship with its tank and without)")
    seas = list(seas)
    froude = np.atleast_1d(np.asarray(froude_numbers, float))
    names = list(models)
    children = np.random.SeedSequence(int(settings.seed)).spawn(len(seas) * froude.size)
    conditions = []
    for name in names:
        for i, sea in enumerate(seas):
            for j, fn in enumerate(froude):
                conditions.append(sea_condition(models[name], sea, float(fn), heading, settings,
                                                children[i * froude.size + j]))
    out = run_conditions(conditions, heading, settings, run=run, progress=progress)
    r = settings.realizations
    outcome = _outcomes(out)
    shape = (len(names), len(seas), froude.size, r)

    def grid(values):
        return np.asarray(values).reshape(shape)

    status, roll_max = grid(outcome["status"]), grid(outcome["roll_max"])
    probabilities = exceedance(roll_max, status, settings.thresholds, out["record"], settings.exposure,
                               settings.confidence, settings.method)
    std = outcome["std"]
    dims = ("tank", "sea", "froude_number", "realization")
    cond = dims[:3]
    deg = np.degrees
    data = {
        "status": (dims, status, {"long_name": "outcome of the realization", "flag_values": "0 1 2",
                                  "flag_meanings": "completed capsized failed"}),
        "roll_max": (dims, deg(roll_max), {"long_name": "largest |roll| of the record (inf: capsized)", "units": "deg"}),
        "heave_std": (dims, grid(std[0]), {"long_name": "standard deviation of heave over the record", "units": "m"}),
        "roll_std": (dims, grid(deg(std[1])), {"long_name": "standard deviation of roll", "units": "deg"}),
        "pitch_std": (dims, grid(deg(std[2])), {"long_name": "standard deviation of pitch", "units": "deg"}),
        "tank_std": (dims, grid(deg(std[3])), {"long_name": "standard deviation of the tank fluid angle", "units": "deg"}),
        "hs_realized": (dims, grid(4.0 * std[4]), {"long_name": "realized H_s: 4 sigma of the elevation met at G",
                                                   "units": "m"}),
        "exceedance_probability": (cond + ("threshold",), probabilities["probability"],
                                   {"long_name": "probability that |roll| exceeds the threshold within the exposure"}),
        "ci_low": (cond + ("threshold",), probabilities["ci_low"], {"long_name": "its confidence interval, low"}),
        "ci_high": (cond + ("threshold",), probabilities["ci_high"], {"long_name": "its confidence interval, high"}),
        "record_probability": (cond + ("threshold",), probabilities["record_probability"],
                               {"long_name": "share of the records whose |roll| exceeds the threshold"}),
        "capsize_probability": (cond, probabilities["capsize_probability"],
                                {"long_name": "probability of capsize within the exposure"}),
        "capsize_ci_low": (cond, probabilities["capsize_ci_low"], {"long_name": "its confidence interval, low"}),
        "capsize_ci_high": (cond, probabilities["capsize_ci_high"], {"long_name": "its confidence interval, high"}),
        "trials": (cond, probabilities["trials"], {"long_name": "realizations counted (not failed)"}),
        "failed": (cond, probabilities["failed"], {"long_name": "realizations that failed numerically (left out)"}),
    }
    active = [name for name in names if is_active(models[name])]
    if active:
        for name, (units, text) in PUMP_VARIABLES.items():
            values = grid(outcome["pump"][name])
            data[name] = (dims, values, {"long_name": f"{text} (NaN: no pump, or the record not whole)", "units": units})
            data[f"{name}_mean"] = (cond, _mean_over_realizations(values),
                                    {"long_name": f"mean over the realizations with a whole record: {text}",
                                     "units": units})
        # one time step for the whole run: a controller's columns share their sample interval
        intervals = grid(out["sample_intervals"]).reshape(len(names), -1)[:, 0]
        data["controller_sample_interval"] = (
            ("tank",), intervals,
            {"long_name": "sample interval of the controller run (whole time steps; NaN: no controller)", "units": "s"})
    coords = {
        "tank": ("tank", names),
        "controller": ("tank", [controller_attrs(models[name])["controller"] for name in names]),
        "froude_number": coordinate(froude, "froude_number", "Froude number", "1"),
        "realization": ("realization", np.arange(r)),
        "threshold": coordinate(np.degrees(settings.thresholds), "threshold", "roll threshold", "deg"),
        "spectrum": ("sea", [sea.spectrum for sea in seas]),
        "significant_height": ("sea", [_nan(sea.significant_height) for sea in seas], {"units": "m"}),
        "peak_period": ("sea", [_nan(sea.peak_period) for sea in seas], {"units": "s"}),
        "zero_crossing_period": ("sea", [_nan(sea.zero_crossing_period) for sea in seas], {"units": "s"}),
    }
    hull = conditions[0].model
    fits = radiation_system(hull)[2]
    settings_attrs = {
        "integrator": "batched RK4 (numba), Cummins radiation as state-space systems",
        "time_step": out["time_step"], "fastest_component_met": out["fastest"], "components": out["components"],
        "record": out["record"], "ramp": out["ramp"], "realizations": r, "seed": int(settings.seed),
        "random_amplitudes": settings.random_amplitudes, "lost_energy": settings.lost_energy,
        "exposure": settings.exposure, "confidence": settings.confidence, "interval": settings.method,
        "radiation_orders": {f"{i}{j}": fit.order for (i, j), fit in fits.items()},
        "initial_heel_deg": math.degrees((run or DEFAULT_RUN).initial_heel),
    }
    inputs = {"models": names, "heading_deg": math.degrees(heading),
              "seas": [sea.source if sea.table is not None else sea.spectrum for sea in seas]}
    ds = xr.Dataset(data, coords=coords, attrs=provenance("irregular_seas", inputs, settings_attrs))
    ds.attrs["exposure_rule"] = (f"P over the exposure T = 1 - (1 - p)^(T / t) from the share p of records of t = "
                                 f"{out['record']:.6g} s exceeding (T = {settings.exposure:g} s): the exposure taken as "
                                 "independent records of the same sea")
    if active:
        ds.attrs["controller_settings"] = json.dumps(
            {name: json.loads(controller_attrs(models[name])["controller_settings"]) for name in active})
    return ds


def _mean_over_realizations(values) -> np.ndarray:
    """The mean over the last axis of the finite values (NaN where none)."""
    known = np.isfinite(values)
    count = known.sum(axis=-1)
    return np.where(count > 0, np.where(known, values, 0.0).sum(axis=-1) / np.maximum(count, 1), np.nan)


def parametric_band_seas(model: CoupledModel, froude_numbers, heights, *, ratio: float = BAND_RATIO,
                         heading: float = math.pi, spectrum: str = "jonswap") -> list:
    """Sea states whose spectral peak the ship meets at w_e = ``ratio`` w4 (twice the roll natural frequency
    and a little above: the principal parametric resonance), one T_p per Froude number, each with every
    H_s [m] of ``heights``: the seas "around the parametric band" of a report (JONSWAP by default, gamma
    3.3). The wave frequency met at w_e is the encounter relation's (``wave_for_encounter``)."""
    from shiproll.studies.coupled import wave_for_encounter

    seas = []
    for fn in np.atleast_1d(np.asarray(froude_numbers, float)):
        omega, _ = wave_for_encounter(np.array([ratio * model.natural_frequency]), float(fn), heading, model.length)
        period = 2 * math.pi / float(omega[0])
        for height in np.atleast_1d(np.asarray(heights, float)):
            kind = {"peak_period": period} if spectrum in ("jonswap", "pierson-moskowitz") else {
                "zero_crossing_period": period / 1.408}  # T_p / T_z of the PM family (docs/theory.md 14.1)
            seas.append(SeaState(spectrum, significant_height=float(height), **kind))
    return seas


def band_study(models: dict, settings: IrregularSettings, *, froude_numbers=BAND_FROUDE_NUMBERS,
               heights=BAND_HEIGHTS, run=None, progress=None) -> xr.Dataset:
    """:func:`irregular_study` on the seas around the bare ship's parametric band (:func:`parametric_band_seas`
    of ``models['without_tank']``, else the first model) at ``froude_numbers`` in head seas: every model meets
    every such sea at every speed (a sea chosen for one speed is met at the others too)."""
    reference = models.get("without_tank", next(iter(models.values())))
    seas = parametric_band_seas(reference, froude_numbers, heights)
    return irregular_study(models, seas, froude_numbers, math.pi, settings, run=run, progress=progress)


def _nan(value):
    return math.nan if value is None else float(value)
