"""The heave-pitch balance on a wave (``shiproll.models.hydrostatics.balance``; docs/theory.md 13.4,
10.1) against references that share none of its code: the sections clipped by shapely, the volume
and centre by the trapezoid rule written out here, the balance by a 2-D Newton iteration with a
finite-difference Jacobian; the long-wave limit on a box barge against its closed form; the
stability of the root against the lever's slope; the level of a given volume on a box.

Equations (theory.md 13.4): at heel phi and trim theta (bow down positive) the section at station x
is wet below y sin(phi) + z cos(phi) = (d + eta(x)) / cos(theta) + (x - x_ref) tan(theta); the balance
is V(d, theta) = V0 and (B - G) . e_long = 0, e_long = (cos theta, sin theta sin phi, sin theta cos phi)."""

import math

import numpy as np
import pytest
import scipy.optimize
from scipy.optimize import brentq

from shiproll.descriptions.files import load_study
from shiproll.descriptions.hull import box_barge
from shiproll.descriptions.presets import preset_path
from shiproll.descriptions.sgisc import load_parametric_roll_level2_constants
from shiproll.descriptions.waves import WaveProfile
from shiproll.models import hydrostatics as hs

shapely = pytest.importorskip("shapely")  # the 'mesh' extra; CI installs it


@pytest.fixture(scope="module")
def loading():
    return load_study(preset_path("trawler")).ship.loading


@pytest.fixture(scope="module")
def statics(loading):
    return hs.hydrostatics(loading.offsets, loading.kg, loading.draft, loading.displacement, loading.density)


class ShapelyHull:
    """Immersed volume and centre of a hull from its offsets: each full section a shapely polygon cut
    by the water's half-plane, the stations summed by the trapezoid rule."""

    def __init__(self, offsets):
        self.x = np.asarray(offsets.stations, float)
        self.length = float(self.x[-1] - self.x[0])
        rings = [[(-b, h) for h, b in zip(z, y)] + [(b, h) for h, b in zip(z[::-1], y[::-1])] for z, y in offsets.sections]
        self.sections = np.array([shapely.Polygon(r) for r in rings], dtype=object)
        dx = np.diff(self.x)
        self.w = np.concatenate([[0.0], dx / 2]) + np.concatenate([dx / 2, [0.0]])

    def immersion(self, surface, heel, trim, x_ref):
        levels = np.broadcast_to(np.asarray(surface, float) / math.cos(trim) + (self.x - x_ref) * math.tan(trim), self.x.shape)
        n, t, big = np.array([math.sin(heel), math.cos(heel)]), np.array([math.cos(heel), -math.sin(heel)]), 1.0e3
        p0 = levels[:, None] * n
        below = shapely.polygons(np.stack([p0 + big * t, p0 - big * t, p0 - big * (t + n), p0 + big * (t - n)], axis=1))
        wet = shapely.intersection(self.sections, below)
        area = shapely.area(wet)
        centroid = np.where(area > 0, shapely.centroid(wet), shapely.Point(0.0, 0.0))
        cy, cz = np.where(area > 0, shapely.get_x(centroid), 0.0), np.where(area > 0, shapely.get_y(centroid), 0.0)
        volume = float(self.w @ area)
        return volume, np.array([self.w @ (area * self.x), self.w @ (area * cy), self.w @ (area * cz)]) / volume


def residuals(hull, volume, heel, lcg, kg, wave, d, trim):
    v, b = hull.immersion(d + wave.elevation(hull.x), heel, trim, lcg)
    along = np.array([math.cos(trim), math.sin(trim) * math.sin(heel), math.sin(trim) * math.cos(heel)])
    return np.array([v / volume - 1.0, (b - np.array([lcg, 0.0, kg])) @ along / hull.length])


def newton_balance(hull, volume, heel, lcg, kg, wave, start):
    """(d, trim) by Newton's method with a central-difference Jacobian, steps limited to 1 m and 5 deg."""
    p = np.array(start, float)
    for _ in range(40):
        f = residuals(hull, volume, heel, lcg, kg, wave, *p)
        if np.max(np.abs(f)) < 1e-13:
            return p
        jac = np.column_stack([(residuals(hull, volume, heel, lcg, kg, wave, *(p + e))
                                - residuals(hull, volume, heel, lcg, kg, wave, *(p - e))) / (2 * e.sum())
                               for e in (np.array([1e-6, 0.0]), np.array([0.0, 1e-6]))])
        step = np.linalg.solve(jac, -f)
        p = p + step * min(1.0, 1.0 / max(abs(step[0]), 1e-300), math.radians(5.0) / max(abs(step[1]), 1e-300))
    raise AssertionError(f"the reference Newton iteration did not converge from {start}: residuals {f}")


def long_wave_start(statics, wave):
    """Start of the reference: the calm draft less the local elevation, the trim of the local slope."""
    x, h = statics["lcb"], 1e-3
    slope = (wave.elevation(x + h) - wave.elevation(x - h)) / (2 * h)
    return statics["draft"] - wave.elevation(x), -math.asin(slope)


@pytest.mark.parametrize("case", range(16))
def test_balance_on_each_level2_wave_case_against_an_independent_solve(loading, statics, case):
    """Wave case i of C1 at three crest positions, heel 0.25 deg (the GM heels): level and trim equal a
    2-D Newton solve on shapely sections to 1e-10 m and 1e-10 rad."""
    constants = load_parametric_roll_level2_constants()
    lam, height = float(constants.case_wave_lengths[case]), float(constants.case_wave_heights[case])
    geom, ref = hs.HullGeometry(loading.offsets), ShapelyHull(loading.offsets)
    volume, lcg, kg, heel = statics["volume"], statics["lcb"], loading.kg, math.radians(0.25)
    for crest in (0.0, 0.3 * lam, 0.7 * lam):
        wave = WaveProfile(lam, height, crest)
        found = hs.balance(geom, volume, heel, lcg, kg, True, [statics["draft"], 0.0], wave)
        expected = newton_balance(ref, volume, heel, lcg, kg, wave, long_wave_start(statics, wave))
        np.testing.assert_allclose(found, expected, rtol=0, atol=1e-10)


def _lever(geom, volume, heel, lcg, kg, wave, trim):
    """Longitudinal lever of B about G [m] with the level that floats ``volume`` at ``trim`` (brentq)."""
    eta = wave.elevation(geom.x)
    d = brentq(lambda d: geom.immersion(d + eta, heel, trim, lcg).volume - volume, -200.0, 200.0, xtol=1e-13)
    b = geom.immersion(d + eta, heel, trim, lcg).centre
    along = np.array([math.cos(trim), math.sin(trim) * math.sin(heel), math.sin(trim) * math.cos(heel)])
    return float((b - np.array([lcg, 0.0, kg])) @ along)


@pytest.mark.parametrize("wave", [WaveProfile(335.843, 8.841, 67.1686), WaveProfile(22.574, 0.7, 5.0),
                                  WaveProfile(10.4895, 10.4895 / 7, 3.0)], ids=["case 11", "case 1", "0.5 L, 1/7"])
def test_the_one_balance_within_45_deg_is_the_stable_one(loading, statics, wave):
    """The lever against trim from -89 to 89 deg: one crossing within +-45 deg, rising (a trim bow down
    past it moves B forward of G: restoring), and the balance is it; the crossings near +-87 deg (the
    ship on its end) fall: unstable, and outside the trim bound."""
    geom = hs.HullGeometry(loading.offsets)
    volume, lcg, kg, heel = statics["volume"], statics["lcb"], loading.kg, math.radians(0.25)
    trims = np.radians(np.arange(-89.0, 89.01, 1.0))
    lever = np.array([_lever(geom, volume, heel, lcg, kg, wave, t) for t in trims])
    cross = np.flatnonzero(np.sign(lever[:-1]) != np.sign(lever[1:]))
    inside = [i for i in cross if abs(trims[i]) < math.radians(45.0)]
    assert len(inside) == 1 and lever[inside[0] + 1] > lever[inside[0]]
    assert all(lever[i + 1] < lever[i] and abs(trims[i]) > math.radians(80.0) for i in cross if i not in inside)
    root = brentq(lambda t: _lever(geom, volume, heel, lcg, kg, wave, t), trims[inside[0]], trims[inside[0] + 1],
                  xtol=1e-14)
    _, trim = hs.balance(geom, volume, heel, lcg, kg, True, [statics["draft"], 0.0], wave)
    d_b, trim_b = hs.balance_bracketed(geom, volume, heel, lcg, kg, wave, 0.0, statics["draft"])
    assert trim == pytest.approx(root, abs=1e-10) and trim_b == pytest.approx(root, abs=1e-10)


@pytest.mark.parametrize("kg, ratio", [(1.0, 1.0), (2.0, 1.0 / (1.0 - 1.0 / (400.0 / 24.0))),
                                       (3.0, 1.0 / (1.0 - 2.0 / (400.0 / 24.0)))])
def test_long_wave_trim_of_a_box_against_its_closed_form(kg, ratio):
    """Box 20 x 6 m floating at T = 2 m on a wave 300 L long, LCG where the slope s is steepest: the
    hull waterline tilts by theta - theta_s against the keel (sin theta_s = -s, bow down positive),
    which moves B forward by (theta - theta_s) BM_L; B is under G along the horizontal when
    (theta - theta_s) BM_L = (KG - KB) theta, so theta = theta_s / (1 - (KG - KB) / BM_L) with KB = T/2
    and BM_L = L^2 / (12 T) = 16.67 m. At KG = KB the box lies along the surface. Both signs of the
    slope; to 1e-4 (the terms left out are of order slope^2 and (L / lambda)^2; 201 stations, so that
    the trapezoid rule's I_L is within 5e-5 of L^3 B / 12)."""
    box = box_barge(20.0, 6.0, 5.0, stations=201)
    geom = hs.HullGeometry(box)
    volume, lcg, lam, slope = 20.0 * 6.0 * 2.0, 10.0, 300.0 * 20.0, 0.03
    for sign in (1.0, -1.0):  # crest a quarter wave aft of G: the surface falls forward (bow down); ahead: rises
        wave = WaveProfile(lam, 2 * slope * lam / (2 * math.pi), lcg - sign * 0.25 * lam)
        _, trim = hs.balance(geom, volume, 0.0, lcg, kg, True, [2.0, 0.0], wave)
        assert trim == pytest.approx(ratio * math.asin(sign * slope), rel=1e-4)


def test_a_root_that_is_not_a_balance_is_refused(monkeypatch, loading, statics):
    """A Newton-type solve that stops near the balance (1e-5 m off in level: volume residual 7e-6; or
    at the right volume 0.5 deg off in trim) and calls it converged: the result must not be taken,
    whatever the solver's flag; the balance given is the independent one."""
    geom, ref = hs.HullGeometry(loading.offsets), ShapelyHull(loading.offsets)
    volume, lcg, kg, heel = statics["volume"], statics["lcb"], loading.kg, math.radians(0.25)
    wave = WaveProfile(103.655, 3.464, 31.0)
    expected = newton_balance(ref, volume, heel, lcg, kg, wave, long_wave_start(statics, wave))
    near = expected + np.array([1e-5, 0.0])
    assert 1e-7 < abs(residuals(ref, volume, heel, lcg, kg, wave, *near)[0]) < 1e-4

    def stops_near(fun, x0, **kwargs):
        return scipy.optimize.OptimizeResult(x=near.copy(), success=True, message="converged")

    monkeypatch.setattr(hs, "root", stops_near)
    found = hs.balance(geom, volume, heel, lcg, kg, True, [statics["draft"], 0.0], wave)
    np.testing.assert_allclose(found, expected, rtol=0, atol=1e-10)
    # one residual held and not the other: the volume floated exactly at a trim 0.5 deg off the balance
    trim = expected[1] + math.radians(0.5)
    level = brentq(lambda d: residuals(ref, volume, heel, lcg, kg, wave, d, trim)[0], expected[0] - 1.0,
                   expected[0] + 1.0, xtol=1e-14)
    near = np.array([level, trim])
    volume_error, lever_error = residuals(ref, volume, heel, lcg, kg, wave, *near)
    assert abs(volume_error) < 1e-10 < abs(lever_error)
    found = hs.balance(geom, volume, heel, lcg, kg, True, [statics["draft"], 0.0], wave)
    np.testing.assert_allclose(found, expected, rtol=0, atol=1e-10)


@pytest.mark.parametrize("start", [-40.0, 1.0, 2.0 + 5.0, 60.0])
def test_level_for_a_volume_of_a_box_from_any_start(start):
    """A box 20 x 6 x 5 m floats 240 m^3 at exactly 2 m, upright and untrimmed, whatever the bracket
    starts from: below the keel, at the draft, exactly one step (the depth) above it (the lower end of
    the first bracket then lies on the root), far above the deck."""
    geom = hs.HullGeometry(box_barge(20.0, 6.0, 5.0, stations=11))
    volume = geom.immersion(2.0).volume  # 240 m^3 up to rounding: the root is then 2 m exactly
    assert volume == pytest.approx(240.0, rel=1e-14)
    level = hs.level_for_volume(geom, volume, 0.0, 0.0, 10.0, None, start)
    assert level == pytest.approx(2.0, abs=1e-11)
