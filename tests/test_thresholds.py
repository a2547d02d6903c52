"""Critical GM variation and unstable bands in ship terms, against independent computations."""

import numpy as np
import pytest
from conftest import reference_ship_margin
from scipy.integrate import solve_ivp
from scipy.optimize import brentq
from scipy.special import mathieu_a, mathieu_b

from shiproll.errors import ShiprollInputError
from shiproll.studies.mathieu import critical_gm_ratio, ship_form_margin, unstable_intervals


@pytest.mark.parametrize("zeta", [0.02, 0.005, 0.001])
def test_threshold_tends_to_four_zeta_at_twice_natural_frequency(zeta):
    h_c = critical_gm_ratio(2.0, zeta)
    assert h_c == pytest.approx(4 * zeta, rel=3 * zeta)  # h_c = 4 zeta (1 + O(zeta))


@pytest.mark.parametrize("ratio,zeta", [(2.0, 0.05), (1.7, 0.1), (1.0, 0.03), (0.66, 0.02), (2.3, 0.2)])
def test_threshold_against_independent_dop853_floquet(ratio, zeta):
    h_c = critical_gm_ratio(ratio, zeta)
    # independent: Brent on the DOP853 monodromy margin, bracketed around the answer
    ref = brentq(lambda h: reference_ship_margin(ratio, h, zeta), 0.9 * h_c, 1.1 * h_c, xtol=1e-14)
    assert h_c == pytest.approx(ref, rel=1e-6)
    assert reference_ship_margin(ratio, 0.99 * h_c, zeta) < 0 < reference_ship_margin(ratio, 1.01 * h_c, zeta)


def test_threshold_none_when_stable_up_to_h_max():
    assert critical_gm_ratio(2.0, 0.9) is None
    beyond = critical_gm_ratio(2.0, 0.9, h_max=20.0)  # heavy damping: unstable only past h = 4
    assert beyond > 4.0
    assert reference_ship_margin(2.0, 0.99 * beyond, 0.9) < 0 < reference_ship_margin(2.0, 1.01 * beyond, 0.9)
    assert critical_gm_ratio(2.0, 0.0) == 0.0  # exact tip of the first tongue


@pytest.mark.parametrize("h", [0.1, 0.3, 0.8])
def test_undamped_band_edges_are_dlmf_characteristic_values(h):
    bands = unstable_intervals(h, 0.0, 0.3, 3.0)
    assert len(bands) >= 5
    for band in bands:
        for ratio in band:
            if ratio in (0.3, 3.0):
                continue
            a, q = 4 / ratio**2, 2 * h / ratio**2
            if q > 12:  # scipy's characteristic values are reliable at moderate q only
                continue
            values = [mathieu_a(m, q) for m in range(0, 12)] + [mathieu_b(m, q) for m in range(1, 12)]
            assert min(abs(a - v) for v in values) < 1e-9 * a


@pytest.mark.parametrize("h,zeta", [(0.3, 0.05), (0.6, 0.1), (1.2, 0.05)])
def test_damped_band_edges_against_independent_floquet(h, zeta):
    bands = unstable_intervals(h, zeta)
    assert bands == sorted(bands)
    for lo, hi in bands:
        for edge in (lo, hi):
            if edge in (0.3, 3.0):
                continue
            ref = brentq(lambda r: reference_ship_margin(r, h, zeta), edge * (1 - 1e-4), edge * (1 + 1e-4), xtol=1e-14)
            assert edge == pytest.approx(ref, rel=1e-6)
        mid = 0.5 * (lo + hi)
        assert reference_ship_margin(mid, h, zeta) > 0


def test_first_band_brackets_twice_the_natural_frequency():
    (band,) = [b for b in unstable_intervals(0.3, 0.05) if b[0] < 2.0 < b[1]]
    # first-order theory: edges at R = 2 / sqrt(1 +- sqrt(h^2/4 - 4 zeta^2))... just check width sense
    assert 1.8 < band[0] < 2.0 < band[1] < 2.2


def test_thin_high_order_band_is_found():
    # the 6th tongue at h = 0.3 is ~1.6e-5 wide in R: far thinner than the scan step
    bands = unstable_intervals(0.3, 0.0, 0.3, 3.0, scan_points=400)
    assert any(b[0] < 0.33136 < b[1] and b[1] - b[0] < 1e-4 for b in bands)


@pytest.mark.slow
@pytest.mark.parametrize("ratio,h,zeta,unstable", [(2.0, 0.4, 0.05, True), (1.5, 0.4, 0.05, False),
                                                   (1.0, 0.5, 0.02, True), (2.6, 0.4, 0.05, False)])
def test_floquet_verdict_matches_long_time_domain_run(ratio, h, zeta, unstable):
    w4 = 1.0
    we = ratio * w4

    def f(t, y):
        return [y[1], -2 * zeta * w4 * y[1] - w4**2 * (1 + h * np.cos(we * t)) * y[0]]

    periods = 80
    period = 2 * np.pi / we
    sol = solve_ivp(f, (0, periods * period), [1e-3, 0.0], rtol=1e-10, atol=1e-14, dense_output=True)
    t = np.linspace((periods - 5) * period, periods * period, 400)
    late = np.max(np.abs(sol.sol(t)[0]))
    assert (late > 1e-3) == unstable
    # growth rate agrees with log(|mu|max) / T
    from shiproll.models.mathieu import ship_form_coefficients
    from shiproll.solvers.hill import largest_multiplier

    mu = float(largest_multiplier(*ship_form_coefficients(ratio, h, zeta)))
    early = np.max(np.abs(sol.sol(np.linspace((periods - 25) * period, (periods - 20) * period, 400))[0]))
    measured = np.log(late / early) / (20 * period)
    assert measured == pytest.approx(np.log(mu) / period, abs=0.01)


@pytest.mark.parametrize("call,match", [
    (lambda: critical_gm_ratio(0.0, 0.05), "frequency ratio"),
    (lambda: critical_gm_ratio(-1.0, 0.05), "frequency ratio"),
    (lambda: critical_gm_ratio(float("nan"), 0.05), "frequency ratio"),
    (lambda: critical_gm_ratio(2.0, -0.1), "damping ratio"),
    (lambda: unstable_intervals(0.3, 0.05, 2.0, 1.0), "max"),
    (lambda: unstable_intervals("0.3", 0.05), "h"),
])
def test_bad_input(call, match):
    with pytest.raises(ShiprollInputError, match=match):
        call()


def test_margin_vectorises():
    out = ship_form_margin(np.array([1.0, 2.0]), np.array([[0.1], [0.5]]), 0.05)
    assert out.shape == (2, 2)
