"""The compiled Hill-equation kernel: exact identities and the cross-method check against DOP853."""

import math

import numpy as np
import pytest
from conftest import reference_monodromy

from shiproll.solvers.hill import HillSettings, largest_multiplier, monodromy, multipliers_2x2

CASES = [(0.0, 0.25, 0.1), (0.1, 1.0, 0.5), (0.05, 11.1, 11.0), (0.3, 44.0, 30.0), (0.0, -1.0, 3.0), (2.0, 0.3, 0.0)]


@pytest.mark.parametrize("c,p,r", CASES)
def test_kernel_matches_dop853(c, p, r):
    ref = reference_monodromy(c, p, r)
    got = monodromy(c, p, r)
    assert np.max(np.abs(got - ref)) / np.max(np.abs(ref)) < 1e-11


@pytest.mark.parametrize("c,p,r", CASES)
def test_det_of_monodromy_is_exp_minus_damping_times_period(c, p, r):
    # Liouville: det M = exp(-c 2 pi), i.e. exp(-2 zeta w4 T) in ship terms
    m = monodromy(c, p, r)
    # det is a difference of products: its rounding scales with the entries squared
    scale = max(1.0, np.abs(m).max() ** 2)
    assert abs(np.linalg.det(m) - math.exp(-2 * math.pi * c)) < 1e-12 * scale


def test_constant_coefficients_exact():
    # y'' + p y = 0: M = [[cos 2 pi w, sin(2 pi w)/w], [-w sin 2 pi w, cos 2 pi w]], w = sqrt(p)
    w = 1.37
    theta = 2 * math.pi * w
    exact = np.array([[math.cos(theta), math.sin(theta) / w], [-w * math.sin(theta), math.cos(theta)]])
    assert np.allclose(monodromy(0.0, w * w, 0.0), exact, atol=1e-12)


def test_damped_multipliers_are_undamped_ones_times_decay():
    # phi = x exp(-c s / 2) turns the damped equation into an undamped one with p - c^2/4
    c, p, r = 0.2, 0.9, 0.4
    damped = multipliers_2x2(monodromy(c, p, r))
    undamped = multipliers_2x2(monodromy(0.0, p - c * c / 4, r))
    assert np.allclose(np.sort_complex(damped), np.sort_complex(undamped * math.exp(-math.pi * c)), atol=1e-12)


def test_batched_broadcast_and_nan():
    out = largest_multiplier(np.array([0.0, np.nan, 0.1]), 1.0, np.array([[0.1], [0.2]]))
    assert out.shape == (2, 3)
    assert np.all(np.isnan(out[:, 1])) and np.all(np.isfinite(out[:, [0, 2]]))


def test_coarser_settings_are_less_accurate_but_consistent():
    ref = reference_monodromy(0.1, 4.0, 2.0)
    fine = np.abs(monodromy(0.1, 4.0, 2.0) - ref).max()
    coarse = np.abs(monodromy(0.1, 4.0, 2.0, HillSettings(levels=4, phase_per_segment=1.0)) - ref).max()
    assert fine < coarse < 1e-4


def test_points_on_threads_are_the_points_alone():
    """A batch runs on threads in blocks; each point's matrix must be the one it has alone, bit for bit."""
    rng = np.random.default_rng(3)
    c, p, r = rng.uniform(0, 0.2, 200), rng.uniform(0.05, 3.0, 200), rng.uniform(-1.0, 1.0, 200)
    batch = monodromy(c, p, r)
    for i in (0, 63, 64, 127, 199):  # block edges
        assert np.array_equal(batch[i], monodromy(c[i], p[i], r[i]))
