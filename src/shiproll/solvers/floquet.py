"""Floquet stability of a periodic solution of any model y' = f(t, y) (Conceição & Neves, Appendix 1).

For a periodic solution alpha(t) of period T, the linear variational system
xi' = J(t, alpha(t)) xi (eqs. A-4, A-5) decides stability "to the first approximation": the
solution is asymptotically stable when every eigenvalue (Floquet multiplier) of the monodromy
matrix Phi(T), Phi' = J Phi, Phi(0) = I, lies strictly inside the unit circle.

This is the reference path: scipy's DOP853 on the augmented system (y, Phi). The Jacobian is the
model's own where it has one, else central finite differences. Periodic solutions of forced
(non-autonomous) models are found by shooting: Newton on y(T; y0) - y0 = 0 with M - I as its
Jacobian. Autonomous limit cycles (unknown period) are not handled here.
"""

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from shiproll.solvers.settings import REFERENCE, IntegrationSettings

Rhs = Callable[[float, np.ndarray], np.ndarray]


@dataclass(frozen=True)
class FloquetResult:
    """Floquet multipliers of a periodic linear variational system.

    Attributes
    ----------
    multipliers : complex array, shape (n,)
        Eigenvalues of the monodromy matrix, largest modulus first.
    monodromy : array, shape (n, n)
    period : float
        T [s] (or the model's time unit).
    """

    multipliers: np.ndarray
    monodromy: np.ndarray
    period: float

    @property
    def spectral_radius(self) -> float:
        """max |mu|: > 1 unstable, < 1 asymptotically stable."""
        return float(np.abs(self.multipliers[0]))

    @property
    def exponents(self) -> np.ndarray:
        """Floquet exponents log(mu) / T [1/s] (real part = growth rate)."""
        return np.log(self.multipliers.astype(complex)) / self.period

    @property
    def stable(self) -> bool:
        return self.spectral_radius < 1.0


def floquet_multipliers(monodromy: np.ndarray, period: float) -> FloquetResult:
    """Eigen-analysis of a monodromy matrix."""
    mu = np.linalg.eigvals(monodromy)
    order = np.argsort(-np.abs(mu), kind="stable")
    return FloquetResult(multipliers=mu[order], monodromy=np.asarray(monodromy), period=float(period))


def numerical_jacobian(rhs: Rhs, t: float, y: np.ndarray, relative_step: float = 1e-6) -> np.ndarray:
    """Central-difference Jacobian df/dy at (t, y)."""
    y = np.asarray(y, dtype=float)
    n = y.size
    jac = np.empty((n, n))
    for k in range(n):
        step = relative_step * max(1.0, abs(y[k]))
        up = y.copy()
        down = y.copy()
        up[k] += step
        down[k] -= step
        jac[:, k] = (np.asarray(rhs(t, up)) - np.asarray(rhs(t, down))) / (2 * step)
    return jac


def monodromy_matrix(
    rhs: Rhs,
    period: float,
    y0,
    t0: float = 0.0,
    jac: Callable[[float, np.ndarray], np.ndarray] | None = None,
    settings: IntegrationSettings = REFERENCE,
):
    """Integrate the solution from y0 over one period together with its variational system.

    Returns
    -------
    monodromy : (n, n) array
    y_end : (n,) array, the state after one period (equals y0 for a periodic solution).
    """
    y0 = np.asarray(y0, dtype=float)
    n = y0.size
    jacobian = jac if jac is not None else (lambda t, y: numerical_jacobian(rhs, t, y))

    def augmented(t, z):
        y = z[:n]
        phi = z[n:].reshape(n, n)
        return np.concatenate([np.asarray(rhs(t, y), dtype=float), (jacobian(t, y) @ phi).ravel()])

    z0 = np.concatenate([y0, np.eye(n).ravel()])
    sol = solve_ivp(augmented, (t0, t0 + period), z0, method=settings.method, rtol=settings.rtol, atol=settings.atol)
    if not sol.success:
        raise FloatingPointError(f"variational integration failed at t = {sol.t[-1]:.6g}: {sol.message}")
    z = sol.y[:, -1]
    return z[n:].reshape(n, n), z[:n]


def floquet_of_solution(rhs: Rhs, period: float, y0, t0: float = 0.0, jac=None, settings: IntegrationSettings = REFERENCE) -> FloquetResult:
    """Floquet multipliers of the periodic solution that passes through y0 at t0 (given, not searched)."""
    monodromy, _ = monodromy_matrix(rhs, period, y0, t0, jac, settings)
    return floquet_multipliers(monodromy, period)


@dataclass(frozen=True)
class PeriodicOrbit:
    """A periodic solution found by shooting, with its Floquet stability.

    ``converged`` is False (and ``message`` says why) when Newton did not reach ``tolerance``;
    the multipliers are then those of the last iterate and must not be trusted.
    """

    initial_state: np.ndarray
    t0: float
    period: float
    floquet: FloquetResult
    converged: bool
    iterations: int
    residual: float
    message: str


def find_periodic_orbit(
    rhs: Rhs,
    period: float,
    y_guess,
    t0: float = 0.0,
    jac=None,
    tolerance: float = 1e-9,
    max_iterations: int = 40,
    settings: IntegrationSettings = REFERENCE,
) -> PeriodicOrbit:
    """Shooting for a T-periodic solution of a T-periodic forced model (damped Newton).

    Parameters
    ----------
    rhs : callable f(t, y)
        Right-hand side, periodic in t with period ``period``.
    y_guess : array
        Starting guess for the state at t0 (e.g. the end of a transient simulation).
    jac : callable J(t, y) or None
        Exact Jacobian; finite differences when None.
    tolerance : float
        On max |y(T) - y0| scaled by max(1, |y0|).
    """
    y = np.asarray(y_guess, dtype=float).copy()
    n = y.size
    try:
        monodromy, y_end = monodromy_matrix(rhs, period, y, t0, jac, settings)
    except FloatingPointError as exc:  # the guess runs away (a capsize, say): a recorded outcome
        nan = np.full((n, n), np.nan)
        return PeriodicOrbit(y, float(t0), float(period), FloquetResult(np.full(n, np.nan + 0j), nan, float(period)),
                             False, 0, math.inf, f"no orbit from this guess: {exc}")
    residual_vec = y_end - y
    residual = float(np.max(np.abs(residual_vec)) / max(1.0, np.max(np.abs(y))))
    iterations = 0
    message = "converged"
    while residual > tolerance:
        if iterations >= max_iterations:
            message = f"shooting did not converge in {max_iterations} iterations (residual {residual:.3g})"
            break
        iterations += 1
        try:
            step = np.linalg.solve(monodromy - np.eye(n), -residual_vec)
        except np.linalg.LinAlgError:
            message = "shooting Jacobian M - I is singular (a multiplier equals 1: fold or symmetry)"
            break
        # backtracking: the first of the steps 1, 1/2, ..., 1/1024 that lowers the residual
        scale, integrable, accepted = 1.0, False, None
        while scale >= 1e-3:
            trial = y + scale * step
            try:
                m_trial, end_trial = monodromy_matrix(rhs, period, trial, t0, jac, settings)
            except FloatingPointError:
                m_trial = None
            if m_trial is not None:
                integrable = True
                r_vec = end_trial - trial
                r = float(np.max(np.abs(r_vec)) / max(1.0, np.max(np.abs(trial))))
                if r < residual:
                    accepted = (trial, m_trial, r_vec, r)
                    break
            scale *= 0.5
        if accepted is None:  # stop here: going on from a step that does not help would only repeat this search
            message = (f"shooting stalled: no step along the Newton direction lowers the residual ({residual:.3g})"
                       if integrable else "shooting left the region where the model can be integrated")
            break
        y, monodromy, residual_vec, residual = accepted
    return PeriodicOrbit(
        initial_state=y,
        t0=float(t0),
        period=float(period),
        floquet=floquet_multipliers(monodromy, period),
        converged=residual <= tolerance,
        iterations=iterations,
        residual=residual,
        message=message if residual > tolerance else "converged",
    )
