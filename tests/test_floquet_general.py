"""The general Floquet tool (Conceição & Neves Appendix 1) against exact results and the fast kernel."""

import math

import numpy as np
import pytest

from shiproll.models.roll import NonlinearRollModel, RollExcitation
from shiproll.solvers.floquet import find_periodic_orbit, floquet_of_solution, numerical_jacobian
from shiproll.solvers.hill import multipliers_2x2, monodromy
from shiproll.studies.roll import eq14_radius, steady_roll


def test_upright_equilibrium_of_mathieu_matches_kernel():
    # the trivial periodic solution y = 0 of the ship-form Mathieu equation
    w4, zeta, h, we = 0.86, 0.05, 0.3, 1.72

    def rhs(t, y):
        return np.array([y[1], -2 * zeta * w4 * y[1] - w4**2 * (1 + h * math.cos(we * t)) * y[0]])

    def jac(t, y):
        return np.array([[0.0, 1.0], [-(w4**2) * (1 + h * math.cos(we * t)), -2 * zeta * w4]])

    period = 2 * math.pi / we
    exact_jac = floquet_of_solution(rhs, period, [0.0, 0.0], jac=jac)
    numeric_jac = floquet_of_solution(rhs, period, [0.0, 0.0])
    r = we / w4
    fast = multipliers_2x2(monodromy(2 * zeta / r, 1 / r**2, h / r**2))
    assert np.allclose(np.sort_complex(exact_jac.multipliers), np.sort_complex(fast), atol=1e-8)
    assert np.allclose(exact_jac.multipliers, numeric_jac.multipliers, atol=1e-6)
    assert exact_jac.spectral_radius > 1 and not exact_jac.stable


def test_forced_linear_oscillator_orbit_is_the_exact_steady_state(trawler):
    ship = type(trawler)(displacement=trawler.displacement, gm=trawler.gm, roll_inertia=trawler.roll_inertia,
                         added_roll_inertia=trawler.added_roll_inertia, roll_damping=trawler.roll_damping)
    w = 0.7
    m0 = 0.05 * ship.roll_stiffness
    model = NonlinearRollModel(ship, RollExcitation(moment_amplitude=m0, moment_frequency=w))
    result = steady_roll(model, transient_periods=10)
    exact = m0 / math.hypot(ship.roll_stiffness - ship.total_inertia * w**2, ship.roll_damping * w)
    assert result.status == "periodic"
    assert result.harmonic_amplitude == pytest.approx(exact, rel=1e-8)
    # Liouville on the variational equation: det M = exp(-b T / I)
    det = np.prod(result.orbit.floquet.multipliers).real
    assert det == pytest.approx(math.exp(-ship.roll_damping * result.orbit.period / ship.total_inertia), rel=1e-8)


def test_shooting_from_a_poor_guess_converges(trawler):
    model = NonlinearRollModel(trawler, RollExcitation(moment_amplitude=0.02 * trawler.roll_stiffness,
                                                       moment_frequency=0.8))
    orbit = find_periodic_orbit(model.rhs, model.period, [0.3, -0.1], jac=model.jacobian)
    assert orbit.converged and orbit.residual < 1e-9
    again = find_periodic_orbit(model.rhs, model.period, orbit.initial_state, jac=model.jacobian)
    assert np.allclose(again.initial_state, orbit.initial_state, atol=1e-9)


def test_numerical_jacobian_matches_exact(trawler):
    model = NonlinearRollModel(trawler, RollExcitation(delta_gm=0.05, gm_frequency=1.7))
    y = np.array([0.4, -0.2])
    assert np.allclose(numerical_jacobian(model.rhs, 1.3, y), model.jacobian(1.3, y), rtol=1e-6, atol=1e-9)


@pytest.mark.parametrize("fraction", [0.01, 0.03])
def test_eq14_and_exact_radii_are_the_damping_alone_off_the_backbone(trawler, fraction):
    # Below resonance (w = 0.87 w4) the multipliers are a complex pair, so by Liouville both the
    # exact and the eq. 14 radius are exp(-b T / (2 I)) whatever A and B are: a closed form, but
    # no test of B (that is tests/test_eq14.py, near the backbone where the multipliers are real).
    w = 0.75
    model = NonlinearRollModel(trawler, RollExcitation(moment_amplitude=fraction * trawler.roll_stiffness,
                                                       moment_frequency=w))
    result = steady_roll(model)
    assert result.status == "periodic"
    assert abs(result.orbit.floquet.multipliers[0].imag) > 1e-3
    damping_alone = math.exp(-trawler.roll_damping * (2 * math.pi / w) / (2 * trawler.total_inertia))
    assert result.spectral_radius == pytest.approx(damping_alone, rel=1e-8)
    assert result.eq14_spectral_radius == pytest.approx(damping_alone, rel=1e-9)
    assert eq14_radius(model, 0.0, w) == pytest.approx(damping_alone, rel=1e-9)


@pytest.mark.slow
def test_three_coexisting_responses_stable_saddle_stable(trawler):
    # strong beam-sea forcing below resonance of a softening ship (c3 < 0): the lower and the
    # resonant upper responses coexist with a saddle between them, the boundary of their basins
    w = 0.65
    model = NonlinearRollModel(trawler, RollExcitation(moment_amplitude=0.07 * trawler.roll_stiffness,
                                                       moment_frequency=w))
    found = {}
    for a in np.linspace(0.02, 0.9, 12):
        for b in (-0.3, 0.0, 0.3):
            o = find_periodic_orbit(model.rhs, model.period, [a, b], jac=model.jacobian, max_iterations=15)
            if o.converged:
                found[round(float(np.hypot(*o.initial_state)), 4)] = o
    orbits = [found[k] for k in sorted(found)]
    assert len(orbits) == 3
    lower, middle, upper = orbits
    assert lower.floquet.stable and upper.floquet.stable and not middle.floquet.stable
    lead = middle.floquet.multipliers[0]
    assert abs(lead.imag) < 1e-9 and lead.real > 1  # a saddle: real multiplier outside the unit circle
    # Liouville holds on every branch: the product of multipliers is exp(-b T / I)
    for o in orbits:
        det = np.prod(o.floquet.multipliers).real
        assert det == pytest.approx(math.exp(-trawler.roll_damping * o.period / trawler.total_inertia), rel=1e-7)


def test_shooting_without_a_root_stops_when_it_stalls(monkeypatch):
    """y' = 1 + (y - 1)^2 has no periodic solution: y(T) - y0 > 0 for every y0, least near y0 = 1.
    Shooting must say so once its line search cannot lower the residual, not spend its 40 iterations
    (each up to 11 integrations) stepping where the residual does not fall."""
    import shiproll.solvers.floquet as floquet

    calls = []
    integrate = floquet.monodromy_matrix
    monkeypatch.setattr(floquet, "monodromy_matrix", lambda *a, **k: calls.append(1) or integrate(*a, **k))
    orbit = find_periodic_orbit(lambda t, y: np.array([1.0 + (y[0] - 1.0) ** 2]), 0.5, [1.3],
                                jac=lambda t, y: np.array([[2.0 * (y[0] - 1.0)]]))
    assert not orbit.converged
    assert "stalled" in orbit.message
    assert orbit.residual >= 0.5 - 1e-9  # y(T) - y0 >= T: no step can take it below
    assert len(calls) < 40
