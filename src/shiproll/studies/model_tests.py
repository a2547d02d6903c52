"""Analysis of tank and roll model tests (Ribeiro e Silva et al. 2011, OMAE2011-50323): free decay,
forced oscillation, and the comparison of the linear tank theory with the CEHIPAR measurements
(Tables A.1-A.3; the roll-axis height calibrated on them)."""

import csv
import math
from dataclasses import replace
from importlib.resources import files

import numpy as np
import xarray as xr
from scipy.optimize import least_squares, minimize_scalar

from shiproll.descriptions import GRAVITY
from shiproll.descriptions.tank import UTank
from shiproll.errors import ShiprollInputError, warn
from shiproll.models.tank import prescribed_roll_response, tank_coefficients
from shiproll.solvers.decay import decay_response, mean_damped_frequency
from shiproll.solvers.signals import (
    check_record,
    dominant_frequency,
    extrema,
    harmonic_fit,
    refine_frequency,
    whole_periods,
)
from shiproll.studies.provenance import coordinate, provenance


# ----------------------------------------------------------------------------------- decay tests
def _var(value, units: str, long_name: str, dims=(), **attrs):
    return (dims, np.asarray(value, float), {"units": units, "long_name": long_name, **attrs})


def _warn_if_degrees(angle, column: str, source: str) -> None:
    """Angles beyond pi rad are no roll or tank test: most likely degrees read as radians."""
    largest = float(np.max(np.abs(angle))) if angle.size else 0.0
    if largest > math.pi:
        warn(f"{source}: column {column!r} reaches {largest:.4g} rad ({math.degrees(largest):.4g} deg): if the record is "
             "in degrees, read it as degrees (--angle-unit deg)")


def analyse_decay(t, angle, source: str = "record", amplitude: float | None = None, cubic: bool = False,
                  ode_fit: bool = True) -> xr.Dataset:
    """Free-decay analysis (Ribeiro e Silva et al. 2011, eqs. 13-17; the same for ship roll decay).

    The model is x'' + p1 x' + p2 x'|x'| [+ p3 x'^3] + w_n^2 x = 0.

    Parameters
    ----------
    t : array, shape (n,)
        Time [s], strictly increasing.
    angle : array, shape (n,)
        Angle [rad]; offset, slow drift (up to quadratic in time) and noise allowed.
    source : str
        Name of the record for the messages (the file name).
    amplitude : float or None
        Amplitude [rad] at which the equivalent linear damping is stated; default the first mean
        amplitude tau_m of the record.
    cubic : bool
        Add a cubic damping term p3 x'^3 (decrement a3 tau_m^3).
    ode_fit : bool
        Also fit the ODE itself to the record (second method, ``ode_*`` variables).

    Returns
    -------
    xarray.Dataset
        0-d variables, each with ``units`` and ``long_name``: ``damped_frequency``,
        ``natural_frequency`` [rad/s], ``p1`` [1/s], ``p2`` [1/rad], ``p3`` [s/rad^2] (with
        ``cubic``), the regression coefficients ``a1``, ``a2`` [, ``a3``], ``amplitude`` [rad],
        ``equivalent_damping_ratio`` [1], each estimate with its ``*_standard_error``; the
        extrema on the ``extremum`` dimension (``extremum_value``, ``baseline``, coordinate
        ``extremum_time`` [s]); ``mean_amplitude`` and ``decrement`` on ``half_cycle``; with
        ``ode_fit`` the ``ode_*`` estimates and ``methods_relative_difference_*``. The methods
        and the fit's outcome are in the attrs, with the provenance.

    Notes
    -----
    Extrema and baseline: :func:`shiproll.solvers.signals.extrema` (the baseline from weighted
    means of successive extrema in which the decay cancels, no envelope shape assumed). The amplitudes tau_j are half the
    peak-to-peak differences of successive extrema (so a residual offset cancels); from them
    tau_m = (tau_j + tau_j+1)/2, d = tau_j - tau_j+1 (eq. 14) and the least squares through the
    origin d = a1 tau_m + a2 tau_m^2 [+ a3 tau_m^3] (eq. 15), with the covariance of
    :func:`_decrement_covariance` (successive decrements share extrema).

    Frequencies: the damped frequency w_d = pi / (mean interval between extrema) is what the
    record shows. The undamped natural frequency w_n is found from the fitted model itself: the
    model with the fitted p's, released from the record's first extremum, is integrated over the
    same number of half cycles and w_n is scaled until the model's mean damped frequency equals
    w_d (a few fixed-point steps). For linear damping this is w_n = w_d / sqrt(1 - zeta^2)
    exactly; for nonlinear damping it is closer than sqrt(1 - zeta_eq^2) evaluated at the
    record's amplitudes (which overestimates the frequency shift).

    Coefficients (eq. 16, with the cubic term from the same energy balance): p1 = 2 w_n a1 / pi,
    p2 = 3 a2 / 4, p3 = 8 a3 / (3 pi w_n). The first-order (Krylov-Bogoliubov) solution behind
    eqs. 15-16 oscillates at the undamped w_n, and the paper's eq. 16 is written with it; on
    exact extrema of a linear decay at zeta = 0.168 it gives p1 0.9 % low, where w_d in its place
    would give 2.3 % low (what remains is the finite-difference form of eqs. 14-15, first order
    in the damping; the ODE fit has no such bias).

    Equivalent linear damping at amplitude A (eq. 17):
    p_eq = p1 + 8/(3 pi) p2 w_n A [+ 3/4 p3 w_n^2 A^2], zeta_eq = p_eq / (2 w_n)
    = (a1 + a2 A + a3 A^2) / pi, with its standard error from the covariance of the a's.
    Standard errors of p1 and p3 add that of w_n, which is that of w_d (from the timing errors of
    the first and last extrema) and that of the small correction w_n / w_d - 1 through zeta_eq.

    Second method (``ode_fit``): the ODE integrated by RK4 (:func:`shiproll.solvers.decay.decay_response`)
    is fitted by least squares to the baseline-free record together with its own residual
    offset and drift (quadratic in time), so that it does not inherit an error of the first
    method's baseline.

    References
    ----------
    Ribeiro e Silva, S., Vasquez, G., Guedes Soares, C., Maron, A. (2011), The stabilizing effect
    of U-tanks as passive anti-rolling devices, OMAE2011-50323.
    """
    if amplitude is not None:
        if isinstance(amplitude, bool) or not isinstance(amplitude, (int, float, np.integer, np.floating)) \
                or not math.isfinite(amplitude) or amplitude <= 0:
            raise ShiprollInputError(f"{source}: amplitude: expected a value > 0 rad, received {amplitude!r}")
        amplitude = float(amplitude)
        if amplitude > 1.0:
            warn(f"{source}: amplitude = {amplitude:g} rad ({math.degrees(amplitude):.0f} deg) looks like "
                 "degrees; the amplitude is in radians")
    rec = check_record(t, {"angle": angle}, source)
    _warn_if_degrees(rec["angle"], "angle", source)
    t, x = rec["time"], rec["angle"]
    guess = dominant_frequency(t, x)
    if not np.isfinite(guess) or guess <= 0:
        raise ShiprollInputError(f"{source}: no oscillation found in the record")
    dt = float(np.median(np.diff(t)))
    if 2 * math.pi / guess < 8 * dt:
        raise ShiprollInputError(f"{source}: no oscillation resolved by the sampling (dominant period "
                                 f"{2 * math.pi / guess:.3g} s for a time step of {dt:.3g} s)")
    if (t[-1] - t[0]) * guess / (2 * math.pi) < 2:
        raise ShiprollInputError(
            f"{source}: the record ({t[-1] - t[0]:.3g} s) is shorter than two periods ({4 * math.pi / guess:.3g} s)")
    times, values, baseline, noise = extrema(t, x, 2 * math.pi / guess)
    if values.size >= 3:  # second pass with the period the extrema give
        times, values, baseline, noise = extrema(t, x, 2 * float(np.mean(np.diff(times))))
    if values.size < 4:
        raise ShiprollInputError(f"{source}: found {values.size} extrema above the noise; at least four are needed "
                                 "(three amplitudes)")
    half_periods = np.diff(times)
    wd = math.pi / float(np.mean(half_periods))
    wd_se = wd * _mean_interval_standard_error(times, values) / float(np.mean(half_periods))
    peaks = amplitudes_from_extrema(values)
    tau_m = 0.5 * (peaks[:-1] + peaks[1:])
    dec = peaks[:-1] - peaks[1:]
    if not peaks[-1] < peaks[0]:
        raise ShiprollInputError(f"{source}: the oscillation does not decay (amplitude {peaks[0]:.3g} at the start, "
                                 f"{peaks[-1]:.3g} at the end): not a free-decay record")
    design = np.column_stack([tau_m, tau_m**2] + ([tau_m**3] if cubic else []))
    if design.shape[0] < design.shape[1]:
        raise ShiprollInputError(f"{source}: {values.size} extrema are too few to fit {design.shape[1]} damping terms")
    coef, *_ = np.linalg.lstsq(design, dec, rcond=None)
    cov = _decrement_covariance(design, dec - design @ coef)
    a_se = np.sqrt(np.diag(cov))
    a3 = float(coef[2]) if cubic else 0.0

    def coefficients(wn):
        return 2 * wn * coef[0] / math.pi, 0.75 * coef[1], 8 * a3 / (3 * math.pi * wn)

    # equivalent linear damping (eq. 17) in the a's: zeta_eq = (a1 + a2 A + a3 A^2) / pi
    amp = float(tau_m[0]) if amplitude is None else float(amplitude)
    grad = np.array([1.0, amp, amp**2][: design.shape[1]]) / math.pi
    zeta, zeta_se = float(grad @ coef), float(math.sqrt(grad @ cov @ grad))
    # undamped natural frequency from the fitted model (see Notes)
    wn, method = wd, "model"
    for _ in range(6):
        model_wd = mean_damped_frequency(wn, *coefficients(wn), abs(float(values[0])), half_periods.size)
        if not np.isfinite(model_wd):
            wn, method = wd / math.sqrt(max(1.0 - zeta**2, 1e-12)), "zeta"
            break
        new = wd * wn / model_wd
        converged = abs(new - wn) < 1e-12 * wn
        wn = new
        if converged:
            break
    ratio = wd / wn
    # w_n's error: that of w_d, and that of the small correction 1 - w_d/w_n ~ zeta^2/2 through zeta
    rel_zeta = zeta_se / abs(zeta) if zeta else 0.0
    wn_se = math.hypot(wd_se / ratio, wn * (1.0 - ratio) * 2.0 * rel_zeta)
    p1, p2, p3 = coefficients(wn)
    p1_se = math.hypot(2 * wn * a_se[0] / math.pi, p1 * wn_se / wn)
    p2_se = 0.75 * a_se[1]
    p3_se = math.hypot(8 * a_se[2] / (3 * math.pi * wn), p3 * wn_se / wn) if cubic else 0.0

    n_ext = values.size
    data = {
        "damped_frequency": _var(wd, "rad/s", "damped frequency: pi / mean interval between extrema"),
        "damped_frequency_standard_error": _var(wd_se, "rad/s", "standard error of damped_frequency"),
        "natural_frequency": _var(wn, "rad/s", "undamped natural frequency of the fitted decay model"),
        "natural_frequency_standard_error": _var(wn_se, "rad/s", "standard error of natural_frequency"),
        "damped_to_natural_frequency": _var(ratio, "1", "damped_frequency / natural_frequency"),
        "a1": _var(coef[0], "1", "decrement per half cycle over tau_m, linear coefficient (eq. 15)"),
        "a1_standard_error": _var(a_se[0], "1", "standard error of a1"),
        "a2": _var(coef[1], "1/rad", "decrement per half cycle, coefficient of tau_m^2 (eq. 15)"),
        "a2_standard_error": _var(a_se[1], "1/rad", "standard error of a2"),
        "p1": _var(p1, "1/s", "linear damping p1 = 2 w_n a1 / pi (eq. 16)"),
        "p1_standard_error": _var(p1_se, "1/s", "standard error of p1"),
        "p2": _var(p2, "1/rad", "quadratic damping p2 = 3 a2 / 4 (eq. 16)"),
        "p2_standard_error": _var(p2_se, "1/rad", "standard error of p2"),
        "amplitude": _var(amp, "rad", "amplitude at which the equivalent damping is stated"),
        "equivalent_damping_ratio": _var(zeta, "1", "equivalent linear damping ratio at amplitude (eq. 17)"),
        "equivalent_damping_ratio_standard_error": _var(zeta_se, "1", "standard error of equivalent_damping_ratio"),
        "extremum_value": _var(values, "rad", "extremum of the record, baseline removed", ("extremum",)),
        "baseline": _var(np.interp(times, t, baseline), "rad", "offset + drift removed, at the extremum", ("extremum",)),
        "mean_amplitude": _var(tau_m, "rad", "mean amplitude tau_m (eq. 14)", ("half_cycle",)),
        "decrement": _var(dec, "rad", "decrement per half cycle (eq. 14)", ("half_cycle",)),
        "noise_level": _var(noise, "rad", "white-noise level of the record, from its second differences"),
    }
    if cubic:
        data.update({
            "a3": _var(a3, "1/rad^2", "decrement per half cycle, coefficient of tau_m^3"),
            "a3_standard_error": _var(a_se[2], "1/rad^2", "standard error of a3"),
            "p3": _var(p3, "s/rad^2", "cubic damping p3 = 8 a3 / (3 pi w_n)"),
            "p3_standard_error": _var(p3_se, "s/rad^2", "standard error of p3"),
        })
    attrs = {
        "source": source,
        "damping_model": "x'' + p1 x' + p2 x'|x'|" + (" + p3 x'^3" if cubic else "") + " + w_n^2 x = 0",
        "method": "decrement per half cycle against mean amplitude (Ribeiro e Silva et al. 2011, eqs. 14-17)",
        "natural_frequency_method": (
            "w_n at which the fitted model, released from the first extremum, has the record's mean damped frequency"
            if method == "model" else "w_d / sqrt(1 - zeta_eq^2) (the fitted model does not oscillate)"),
        "baseline_method": ("polynomial (degree <= 2) through means of seven successive extrema weighted so "
                            "that the decay cancels (exactly for a geometric decay)"),
    }
    if ode_fit:
        fit = _decay_ode_fit(t, x - baseline, times, values, wn, p1, p2, cubic)
        data.update({
            "ode_natural_frequency": _var(fit["natural_frequency"], "rad/s", "ODE fit: undamped natural frequency"),
            "ode_p1": _var(fit["p1"], "1/s", "ODE fit: linear damping"),
            "ode_p2": _var(fit["p2"], "1/rad", "ODE fit: quadratic damping"),
            "ode_residual_offset": _var(fit["offset"], "rad", "ODE fit: residual offset at the first extremum"),
            "ode_rms_residual": _var(fit["rms_residual"], "rad", "ODE fit: RMS residual"),
        })
        names = ["natural_frequency", "p1", "p2"]
        if cubic:
            data["ode_p3"] = _var(fit["p3"], "s/rad^2", "ODE fit: cubic damping")
            names.append("p3")
        for k in names:
            ref = float(data[k][1])
            data[f"methods_relative_difference_{k}"] = _var(
                (fit[k] - ref) / ref if ref else np.nan, "1", f"(ODE fit - decrement method) / decrement method, {k}")
        attrs["ode_fit"] = "converged" if fit["converged"] else f"not converged: {fit['message']}"
    else:
        attrs["ode_fit"] = "not run"
    half_time = times[1:-1]
    ds = xr.Dataset(
        data,
        coords={"extremum_time": ("extremum", times, {"units": "s", "long_name": "time of the extremum"}),
                "half_cycle_time": ("half_cycle", half_time, {"units": "s",
                                                              "long_name": "time of the middle extremum of the half-cycle pair"})},
        attrs={**provenance("analyse_decay", {"source": source, "samples": int(t.size), "extrema": int(n_ext)},
                            {"cubic": cubic, "amplitude": amplitude, "ode_fit": ode_fit}), **attrs},
    )
    return ds


def _decrement_covariance(design: np.ndarray, residual: np.ndarray) -> np.ndarray:
    """Covariance of the least-squares coefficients of eq. 15 when the decrements share extrema.

    d_j = tau_j - tau_j+1 = (|x_j| - |x_j+2|) / 2 in the extrema x_j (baseline removed), so an
    error e of one extremum enters d_j and d_j+2 with opposite signs: for independent errors of
    variance sigma^2 the decrements have covariance (sigma^2 / 4) T, T = 2 on the diagonal and -1
    two places off it. The ordinary least-squares estimate a = (X^T X)^-1 X^T d (the paper's) then
    has covariance s^2 (X^T X)^-1 X^T T X (X^T X)^-1, with s^2 = rss / tr((I - H) T) the unbiased
    estimate of sigma^2 / 4 from the residuals (H the hat matrix). The textbook rss / (m - k)
    (X^T X)^-1, which assumes independent decrements, overstates the errors (by ~1.5-1.9 on the
    records of the tests).
    """
    m = design.shape[0]
    t_mat = 2.0 * np.eye(m) - np.eye(m, k=2) - np.eye(m, k=-2)
    xtx_inv = np.linalg.pinv(design.T @ design)
    hat = design @ xtx_inv @ design.T
    trace = float(np.trace(t_mat) - np.trace(hat @ t_mat))
    scale = float(residual @ residual) / trace if trace > 1e-12 else 0.0
    return scale * xtx_inv @ design.T @ t_mat @ design @ xtx_inv


def _mean_interval_standard_error(times: np.ndarray, values: np.ndarray) -> float:
    """Standard error [s] of the mean interval between extrema, (t_last - t_first) / N.

    Only the first and last times count; their errors are taken as c / |x_j| (the timing error of
    a peak-fitted parabola is inversely proportional to its amplitude), with c estimated from the
    weighted residuals of a low-order polynomial of the extremum times in their index (which
    absorbs the smooth change of the period with amplitude).
    """
    n = times.size
    degree = int(min(3, n - 2))
    if n - degree - 1 < 1:
        return 0.0
    index = np.arange(n, dtype=float)
    weight = np.abs(values)
    basis = (index / max(n - 1, 1))[:, None] ** np.arange(degree + 1)[None, :]
    coef, *_ = np.linalg.lstsq(basis * weight[:, None], times * weight, rcond=None)
    c2 = float(np.sum((weight * (times - basis @ coef)) ** 2)) / (n - degree - 1)
    return math.sqrt(c2 / weight[0] ** 2 + c2 / weight[-1] ** 2) / (n - 1)


def _decay_ode_fit(t, x, times, values, w, p1, p2, cubic, samples_per_period=40):
    """Second method: least-squares fit of the decay ODE itself to the (baseline-free) record.

    The model is integrated by RK4 (:func:`shiproll.solvers.decay.decay_response`) on a uniform
    grid (40 points a period, 8 RK4 steps between points: errors ~1e-9 of the amplitude), over
    the span of the extrema used by the decrement method (200 periods at most). A residual
    offset and drift c0 + c1 s + c2 s^2 (s the time scaled to [0, 1]) are fitted with it.
    """
    period = 2 * math.pi / w
    start, stop = times[0], min(times[-1], times[0] + 200 * period)  # the first 200 periods at most
    n = int(min(max((stop - start) / period * samples_per_period, 50), 8000))
    tt = np.linspace(start, stop, n)
    xx = np.interp(tt, t, x)
    dt = tt[1] - tt[0]
    s = np.linspace(0.0, 1.0, n)
    k = 6 if cubic else 5

    def residual(params):
        wn, q1, q2, x0, v0 = params[:5]
        q3 = params[5] if cubic else 0.0
        c0, c1, c2 = params[k:]
        return decay_response(start, dt, n, x0, v0, wn, q1, q2, q3, 8) + c0 + s * (c1 + s * c2) - xx

    p0 = [w, max(p1, 0.0), max(p2, 0.0), values[0], 0.0] + ([0.0] if cubic else []) + [0.0, 0.0, 0.0]
    res = least_squares(residual, p0, x_scale="jac", max_nfev=400)
    out = {"natural_frequency": float(res.x[0]), "p1": float(res.x[1]), "p2": float(res.x[2]),
           "offset": float(res.x[k]), "rms_residual": float(np.sqrt(np.mean(res.fun**2))),
           "converged": bool(res.success), "message": str(res.message)}
    if cubic:
        out["p3"] = float(res.x[5])
    return out


def amplitudes_from_extrema(values: np.ndarray) -> np.ndarray:
    """Half the peak-to-peak differences of successive (alternating) extrema."""
    return np.abs(np.diff(values)) / 2.0


# ---------------------------------------------------------------------------- forced oscillation
def analyse_forced(t, motion, moment, source: str = "record") -> xr.Dataset:
    """First harmonics of a forced-oscillation record by least squares on whole periods.

    Parameters
    ----------
    t : array, shape (n,)
        Time [s], strictly increasing.
    motion : array, shape (n,)
        Imposed angle [rad].
    moment : array, shape (n,)
        Measured moment [N m].
    source : str
        Name of the record (the file name), kept in the attrs and used in messages.

    Returns
    -------
    xarray.Dataset
        0-d variables with ``units`` and ``long_name``: ``frequency`` [rad/s],
        ``motion_amplitude`` [rad], ``moment_amplitude`` [N m], ``amplitude_ratio`` [N m/rad],
        ``phase_deg`` [deg], ``periods`` [1], ``motion_rms_residual`` [rad],
        ``moment_rms_residual`` [N m]; attrs ``source`` and the provenance.

    Notes
    -----
    The moment is A sin(w t + alpha) against the motion phi0 sin(w t); ``phase_deg`` is alpha in
    (-180, 180] (a lag negative, as in Ribeiro e Silva et al. 2011, Tables A.1-A.3).
    """
    rec = check_record(t, {"motion": motion, "moment": moment}, source)
    _warn_if_degrees(rec["motion"], "motion", source)
    t, phi, m = rec["time"], rec["motion"], rec["moment"]
    guess = dominant_frequency(t, phi)
    if not np.isfinite(guess) or guess <= 0:
        raise ShiprollInputError(f"{source}: no oscillation found in the motion")
    mask, count = whole_periods(t, guess, source)
    step = max(1, int(mask.sum()) // 50000)  # the frequency is refined on a decimated copy
    w = refine_frequency(t[mask][::step], phi[mask][::step], guess)
    mask, count = whole_periods(t, w, source)
    a_phi, ph_phi, _, r_phi = harmonic_fit(t[mask], phi[mask], w)
    a_m, ph_m, _, r_m = harmonic_fit(t[mask], m[mask], w)
    if a_phi <= 0:
        raise ShiprollInputError(f"{source}: the motion has no oscillation at {w:.4g} rad/s")
    phase = math.degrees(ph_m - ph_phi)
    phase = (phase + 180.0) % 360.0 - 180.0
    if phase == -180.0:
        phase = 180.0
    data = {
        "frequency": _var(w, "rad/s", "frequency of the imposed motion"),
        "motion_amplitude": _var(a_phi, "rad", "first-harmonic amplitude of the motion"),
        "moment_amplitude": _var(a_m, "N m", "first-harmonic amplitude of the moment"),
        "amplitude_ratio": _var(a_m / a_phi, "N m/rad", "moment amplitude per unit motion amplitude"),
        "phase_deg": _var(phase, "deg", "phase of the moment against the motion (a lag negative)"),
        "periods": ((), np.int64(count), {"units": "1", "long_name": "whole periods fitted"}),
        "motion_rms_residual": _var(r_phi, "rad", "RMS residual of the motion's first-harmonic fit"),
        "moment_rms_residual": _var(r_m, "N m", "RMS residual of the moment's first-harmonic fit"),
    }
    return xr.Dataset(data, attrs={**provenance("analyse_forced", {"source": source, "samples": int(t.size)},
                                                {"method": "first harmonic, least squares on whole periods"}),
                                   "source": source})


def _record_value(record, name):
    return float(record[name])


def _record_label(record, index):
    if isinstance(record, xr.Dataset):
        return str(record.attrs.get("source", index))
    return str(record.get("file", index))


def frozen_fluid_moment(tank: UTank, frequency):
    """Moment per unit roll [N m/rad] of the tank fluid frozen as a rigid body: m g z_G + I w^2.

    In phase with roll: its weight at height z_G above the roll axis heels the tank further, and
    its inertia I about the axis resists the acceleration -w^2 phi (moment on the platform).
    """
    mass, z_g, inertia = tank.frozen_fluid_properties()
    return mass * GRAVITY * z_g + inertia * np.asarray(frequency, float) ** 2


def fluid_moment(total, empty, frozen):
    """Moment of the moving fluid: total - empty tank - frozen fluid (complex per unit roll)."""
    return np.asarray(total) - np.asarray(empty) - np.asarray(frozen)


def _polar(rao, phase_deg):
    return np.asarray(rao, float) * np.exp(1j * np.radians(np.asarray(phase_deg, float)))


# ---------------------------------------------------------------------------------- validation
def omae2011_tables() -> xr.Dataset:
    """Ribeiro e Silva et al. (2011) Tables A.1-A.3 as a Dataset on (amplitude, frequency), with their source.

    RAOs [N m/rad] and phases [deg] of the empty tank and of the tank with fluid, as printed
    (A.1's 250.88 deg is -109.12 deg wrapped); ``identical_tables`` flags tables that print the
    same numbers (A.2 and A.3 in the published copy).
    """
    path = files("shiproll") / "data" / "omae2011_tables.csv"
    with path.open() as fh:
        rows = list(csv.DictReader(line for line in fh if not line.startswith("#")))
    amps = sorted({float(r["amplitude_deg"]) for r in rows})
    freqs = sorted({float(r["frequency"]) for r in rows})
    names = ("empty_rao", "empty_phase_deg", "total_rao", "total_phase_deg")
    data = {k: np.full((len(amps), len(freqs)), np.nan) for k in names}
    tables = {}
    for r in rows:
        i, j = amps.index(float(r["amplitude_deg"])), freqs.index(float(r["frequency"]))
        tables[float(r["amplitude_deg"])] = r["table"]
        for k in names:
            data[k][i, j] = float(r[k])
    units = {"empty_rao": "N m/rad", "total_rao": "N m/rad", "empty_phase_deg": "deg", "total_phase_deg": "deg"}
    long_names = {"empty_rao": "empty tank: moment per roll", "empty_phase_deg": "empty tank: phase against roll",
                  "total_rao": "tank with fluid: moment per roll", "total_phase_deg": "tank with fluid: phase against roll"}
    ds = xr.Dataset({k: (("amplitude", "frequency"), v, {"units": units[k], "long_name": long_names[k]})
                     for k, v in data.items()},
                    coords={"amplitude": coordinate(amps, "amplitude", "roll amplitude", "deg"),
                            "frequency": coordinate(freqs, "frequency", "roll frequency (model scale)", "rad/s")},
                    attrs={"source": "Ribeiro e Silva et al. (2011), OMAE2011-50323, Appendix A, Tables A.1-A.3",
                           "tables": ", ".join(f"{tables[a]} = {a:g} deg" for a in amps)})
    identical = [f"{tables[a]} and {tables[b]}" for k, a in enumerate(amps) for b in amps[k + 1:]
                 if all(np.array_equal(np.round(ds[v].sel(amplitude=a).values, 2), np.round(ds[v].sel(amplitude=b).values, 2))
                        for v in names)]
    ds.attrs["identical_tables"] = "; ".join(identical) if identical else "none"
    return ds


def validate_tank(tank: UTank, tables: xr.Dataset, fit_amplitude: float = 5.0, free_damping: bool = False,
                  low_frequency_ratio: float = 0.6) -> xr.Dataset:
    """Linear theory against the measured fluid moment (Ribeiro e Silva et al. 2011, Fig. 7).

    Parameters
    ----------
    tank : UTank
        The tank (its ``damping_ratio`` is the decay-test value, 0.168 for the CEHIPAR tank).
    tables : xarray.Dataset
        The measurements, as :func:`omae2011_tables` gives them.
    fit_amplitude : float
        Roll amplitude [deg] whose measurements calibrate the roll-axis height.
    free_damping : bool
        Also fit the tank's damping ratio (see Notes); adds the ``free_damping_*`` variables and
        ``fitted_damping_ratio`` beside ``decay_test_damping_ratio``.
    low_frequency_ratio : float
        The low-frequency estimate of the roll-axis height uses the points w < this * w_t.

    Returns
    -------
    xarray.Dataset
        On (amplitude, frequency): measured and theoretical fluid moment and phase, errors, the
        measured fluid moment's share of the measured total (``measured_fluid_share``); per
        amplitude: RMS errors and the ``role`` of its comparison; 0-d: the calibrated and the
        low-frequency roll-axis heights; attrs ``comparison`` (what is calibration and what is
        prediction), the measurements' source, the provenance.

    Notes
    -----
    The measured fluid moment is total - empty - frozen fluid. The frozen part (and the theory's
    a_t4) needs the height of the rig's roll axis, which the paper does not give: it is fitted by
    least squares on the complex fluid moment at ``fit_amplitude`` (``calibrated_duct_height_
    above_roll_axis``, also the attr ``fitted_duct_height_above_roll_axis``). The comparison at
    that amplitude is therefore partly a calibration; at the other amplitudes it is a
    prediction with that height. As a check the height is also estimated from the points below
    the tank resonance alone (w < ``low_frequency_ratio`` w_t at ``fit_amplitude``), where the
    measured moment is mostly the static (frozen-fluid and free-surface) part.

    With ``free_damping`` the roll-axis height and the damping ratio xi_t are fitted together
    at ``fit_amplitude``, and xi_t alone (same height: it is the rig's) at each other amplitude.
    RMS errors of the free-damping theory are relative to the same peak as the fixed ones (the
    peak of the theory at the decay-test damping ratio), so that the two can be compared.
    """
    freq = tables["frequency"].values
    amps = tables["amplitude"].values
    xi_decay = float(tank.damping_ratio)
    w_t = tank_coefficients(tank).natural_frequency
    low = freq < low_frequency_ratio * w_t
    if low.sum() < 1:
        raise ShiprollInputError(f"low_frequency_ratio: no tabulated frequency below {low_frequency_ratio} w_t = "
                                 f"{low_frequency_ratio * w_t:.3g} rad/s, received {low_frequency_ratio!r}")

    def residual(z_d, amp, xi=xi_decay, frequencies=freq, keep=slice(None)):
        shifted = replace(tank, duct_height_above_roll_axis=z_d, damping_ratio=xi)
        sub = tables.sel(amplitude=amp)
        measured = fluid_moment(_polar(sub.total_rao, sub.total_phase_deg), _polar(sub.empty_rao, sub.empty_phase_deg),
                                frozen_fluid_moment(shifted, frequencies))[keep]
        _, theory = prescribed_roll_response(tank_coefficients(shifted), frequencies[keep])
        return measured, theory

    def cost(z_d, keep=slice(None)):
        measured, theory = residual(z_d, fit_amplitude, keep=keep)
        return float(np.sum(np.abs(measured - theory) ** 2))

    z_d = float(minimize_scalar(cost, bounds=(-2.0, 2.0), method="bounded", options={"xatol": 1e-6}).x)
    z_low = float(minimize_scalar(lambda z: cost(z, low), bounds=(-2.0, 2.0), method="bounded",
                                  options={"xatol": 1e-6}).x)

    def table(z, xis):
        out = {k: np.full((amps.size, freq.size), np.nan) for k in ("measured_rao", "measured_phase", "theory_rao", "theory_phase")}
        for i, a in enumerate(amps):
            measured, theory = residual(z, a, xis[i])
            out["measured_rao"][i], out["measured_phase"][i] = np.abs(measured), np.degrees(np.angle(measured))
            out["theory_rao"][i], out["theory_phase"][i] = np.abs(theory), np.degrees(np.angle(theory))
        return out

    out = table(z_d, [xi_decay] * amps.size)
    dims = ("amplitude", "frequency")
    phase_error = (out["measured_phase"] - out["theory_phase"] + 180.0) % 360.0 - 180.0
    peak = np.nanmax(out["theory_rao"])
    # errors relative to the peak moment; phases only where the moment is not negligible
    rel = (out["measured_rao"] - out["theory_rao"]) / peak
    phase_error = np.where(out["theory_rao"] > 0.1 * peak, phase_error, np.nan)
    roles = ["calibration" if math.isclose(a, fit_amplitude) else "prediction" for a in amps]
    comparison = (f"calibration at {fit_amplitude:g} deg (the roll-axis height, not given in the paper, is fitted to "
                  f"these measurements), prediction at "
                  + ", ".join(f"{a:g}" for a, r in zip(amps, roles) if r == "prediction") + " deg with that height")
    ds = xr.Dataset(
        {"measured_fluid_rao": (dims, out["measured_rao"], {"long_name": "measured fluid moment per roll (total - empty - frozen)", "units": "N m/rad"}),
         "measured_fluid_phase": (dims, out["measured_phase"], {"long_name": "phase of the measured fluid moment", "units": "deg"}),
         "theory_fluid_rao": (dims, out["theory_rao"], {"long_name": "linear theory (Ribeiro e Silva et al. 2011, eq. 10)", "units": "N m/rad"}),
         "theory_fluid_phase": (dims, out["theory_phase"], {"long_name": "linear theory (Ribeiro e Silva et al. 2011, eq. 11)", "units": "deg"}),
         "rao_error": (dims, rel, {"long_name": "(measured - theory) / peak theory moment", "units": "1"}),
         "phase_error": (dims, phase_error, {"long_name": "measured - theory phase where the moment exceeds 10 % of its peak", "units": "deg"}),
         "calibrated_duct_height_above_roll_axis": _var(z_d, "m", f"duct height above the roll axis, fitted to the {fit_amplitude:g} deg measurements"),
         "low_frequency_duct_height_above_roll_axis": _var(
             z_low, "m", f"duct height above the roll axis from the {fit_amplitude:g} deg points below {low_frequency_ratio:g} w_t alone"),
         "decay_test_damping_ratio": _var(xi_decay, "1", "tank damping ratio from the free-decay test")},
        coords={"amplitude": tables["amplitude"], "frequency": tables["frequency"],
                "role": ("amplitude", roles, {"long_name": "calibration (roll-axis height fitted here) or prediction"}),
                "low_frequency_point": ("frequency", low, {"long_name": f"w < {low_frequency_ratio:g} w_t "
                                                                       f"({low_frequency_ratio * w_t:.3g} rad/s)"})},
        attrs={**provenance("validate_tank", {"tank": tank},
                            {"fit_amplitude_deg": fit_amplitude, "free_damping": free_damping,
                             "low_frequency_ratio": low_frequency_ratio}),
               "measurements": tables.attrs["source"], "identical_tables": tables.attrs["identical_tables"],
               "comparison": comparison,
               "low_frequency_points": f"w < {low_frequency_ratio:g} w_t = {low_frequency_ratio * w_t:.3g} rad/s: "
                                       + ", ".join(f"{w:g}" for w in freq[low]) + " rad/s",
               "fitted_duct_height_above_roll_axis": z_d},
    )
    fine = np.linspace(0.05, 1.1 * float(freq.max()), 400)
    _, curve = prescribed_roll_response(tank_coefficients(replace(tank, duct_height_above_roll_axis=z_d)), fine)
    ds = ds.assign_coords(frequency_fine=coordinate(fine, "frequency_fine", "roll frequency (model scale)", "rad/s"))
    ds["theory_curve_rao"] = ("frequency_fine", np.abs(curve), {"long_name": "linear theory fluid moment", "units": "N m/rad"})
    ds["theory_curve_phase"] = ("frequency_fine", np.degrees(np.angle(curve)), {"long_name": "linear theory phase", "units": "deg"})
    ds["rms_rao_error"] = ("amplitude", np.sqrt(np.mean(rel**2, axis=1)),
                           {"long_name": "RMS of (measured - theory) / peak theory moment", "units": "1"})
    ds["max_rao_error"] = ("amplitude", np.max(np.abs(rel), axis=1), {"long_name": "largest |rao_error|", "units": "1"})
    ds["rms_phase_error"] = ("amplitude", np.sqrt(np.nanmean(phase_error**2, axis=1)), {"long_name": "RMS phase error", "units": "deg"})
    ds["peak_ratio"] = ("amplitude", np.nanmax(out["measured_rao"], axis=1) / peak,
                        {"long_name": "measured / theory peak fluid moment", "units": "1"})
    # the fluid moment is a difference of measured moments: where it is a small part of the total,
    # a small error of the total or of the frozen fluid moves it, its phase above all
    ds["measured_fluid_share"] = (dims, out["measured_rao"] / tables["total_rao"].values,
                                  {"long_name": "measured fluid moment / measured total moment", "units": "1"})
    if free_damping:
        ds = _free_damping_fit(ds, tank, residual, fit_amplitude, z_d, peak, table, fine)
    return ds


def _free_damping_fit(ds, tank, residual, fit_amplitude, z_start, peak, table, fine):
    """Roll-axis height and damping ratio at ``fit_amplitude``, then the damping ratio alone at
    each other amplitude; the variables ``free_damping_*`` and ``fitted_damping_ratio``."""
    amps = ds["amplitude"].values

    def stacked(*args, **kw):
        measured, theory = residual(*args, **kw)
        diff = measured - theory
        return np.r_[diff.real, diff.imag]

    joint = least_squares(lambda p: stacked(p[0], fit_amplitude, p[1]), [z_start, tank.damping_ratio],
                          bounds=([-2.0, 1e-4], [2.0, 2.0]), x_scale="jac")
    z_free = float(joint.x[0])
    xis = []
    for a in amps:
        if math.isclose(a, fit_amplitude):
            xis.append(float(joint.x[1]))
        else:
            one = least_squares(lambda p, a=a: stacked(z_free, a, p[0]), [joint.x[1]], bounds=([1e-4], [2.0]), x_scale="jac")
            xis.append(float(one.x[0]))
    out = table(z_free, xis)
    rel = (out["measured_rao"] - out["theory_rao"]) / peak
    dims = ("amplitude", "frequency")
    ds["fitted_damping_ratio"] = ("amplitude", np.array(xis), {
        "long_name": f"tank damping ratio fitted to the measured fluid moment (with the roll-axis height at {fit_amplitude:g} deg)",
        "units": "1"})
    ds["free_damping_duct_height_above_roll_axis"] = _var(
        z_free, "m", f"duct height above the roll axis, fitted with the damping ratio at {fit_amplitude:g} deg")
    ds["free_damping_measured_fluid_rao"] = (dims, out["measured_rao"], {
        "long_name": "measured fluid moment per roll with the free-damping roll-axis height", "units": "N m/rad"})
    ds["free_damping_theory_fluid_rao"] = (dims, out["theory_rao"], {"long_name": "linear theory at the fitted damping ratio", "units": "N m/rad"})
    ds["free_damping_theory_fluid_phase"] = (dims, out["theory_phase"], {"long_name": "linear theory phase at the fitted damping ratio", "units": "deg"})
    ds["free_damping_rao_error"] = (dims, rel, {"long_name": "(measured - free-damping theory) / peak theory moment at the decay-test damping", "units": "1"})
    ds["free_damping_rms_rao_error"] = ("amplitude", np.sqrt(np.mean(rel**2, axis=1)),
                                        {"long_name": "RMS of free_damping_rao_error", "units": "1"})
    curves = np.array([np.abs(prescribed_roll_response(tank_coefficients(replace(
        tank, duct_height_above_roll_axis=z_free, damping_ratio=xi)), fine)[1]) for xi in xis])
    ds["free_damping_theory_curve_rao"] = (("amplitude", "frequency_fine"), curves,
                                           {"long_name": "linear theory fluid moment at the fitted damping ratio", "units": "N m/rad"})
    ds.attrs["free_damping"] = (f"roll-axis height and damping ratio fitted together at {fit_amplitude:g} deg, "
                                "the damping ratio alone at the other amplitudes")
    return ds


def forced_table(records: list[dict], empties: list[dict] | None = None, tank: UTank | None = None) -> xr.Dataset:
    """A table like Ribeiro e Silva et al. 2011, Appendix A, from analysed records.

    Parameters
    ----------
    records, empties : list of xarray.Dataset (or mappings with the same keys)
        Results of :func:`analyse_forced` with fluid, and of the empty tank; a record is labelled
        by its ``source`` attribute (``file`` key for a mapping).
    tank : UTank or None
        Needed with ``empties``, for the frozen-fluid part.

    Notes
    -----
    With empty-tank records and the tank, each record is matched to the empty record of nearest
    frequency (within 2 %) and amplitude (within 10 %), and the fluid moment
    total - empty - frozen (:func:`frozen_fluid_moment`) is added.
    """
    labels = [_record_label(r, i) for i, r in enumerate(records)]
    order = sorted(range(len(records)), key=lambda i: (_record_value(records[i], "frequency"),
                                                      _record_value(records[i], "motion_amplitude")))
    recs = [{k: _record_value(records[i], k) for k in ("frequency", "motion_amplitude", "amplitude_ratio", "phase_deg")}
            | {"file": labels[i]} for i in order]
    empties = [{k: _record_value(e, k) for k in ("frequency", "motion_amplitude", "amplitude_ratio", "phase_deg")}
               for e in (empties or [])]
    data = {
        "frequency": [r["frequency"] for r in recs],
        "amplitude_deg": [math.degrees(r["motion_amplitude"]) for r in recs],
        "amplitude_ratio": [r["amplitude_ratio"] for r in recs],
        "phase_deg": [r["phase_deg"] for r in recs],
    }
    units = {"frequency": "rad/s", "amplitude_deg": "deg", "amplitude_ratio": "N m/rad", "phase_deg": "deg",
             "fluid_ratio": "N m/rad", "fluid_phase_deg": "deg"}
    if empties:
        if tank is None:
            raise ShiprollInputError("separating the fluid moment needs the tank (for the frozen-fluid part)")
        fluid = []
        for r in recs:
            match = [e for e in empties if abs(e["frequency"] / r["frequency"] - 1) < 0.02
                     and abs(e["motion_amplitude"] / r["motion_amplitude"] - 1) < 0.1]
            if not match:
                raise ShiprollInputError(
                    f"{r['file']}: no empty-tank record within 2 % of {r['frequency']:.4g} rad/s and 10 % of its amplitude")
            e = min(match, key=lambda e: abs(e["frequency"] - r["frequency"]))
            fluid.append(fluid_moment(_polar(r["amplitude_ratio"], r["phase_deg"]), _polar(e["amplitude_ratio"], e["phase_deg"]),
                                      frozen_fluid_moment(tank, r["frequency"])))
        fluid = np.array(fluid)
        data["fluid_ratio"] = np.abs(fluid)
        data["fluid_phase_deg"] = np.degrees(np.angle(fluid))
    long_names = {"frequency": "frequency of the imposed motion", "amplitude_deg": "motion amplitude",
                  "amplitude_ratio": "moment amplitude per unit motion amplitude",
                  "phase_deg": "phase of the moment against the motion (a lag negative)",
                  "fluid_ratio": "fluid moment per unit roll (total - empty - frozen)",
                  "fluid_phase_deg": "phase of the fluid moment against the motion"}
    ds = xr.Dataset({k: ("record", np.asarray(v, float), {"units": units[k], "long_name": long_names[k]})
                     for k, v in data.items()},
                    coords={"record": coordinate([r["file"] for r in recs], "record", "record", "1")},
                    attrs=provenance("forced_oscillation_table", {"records": len(recs), "empty_records": len(empties or [])},
                                     {"method": "first harmonic, least squares on whole periods"}))
    return ds
