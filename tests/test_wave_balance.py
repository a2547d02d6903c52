"""The heave-pitch balance of a hull on a wave (``shiproll.models.hydrostatics.balance``): it holds on
every wave of the IMO Level 2 table at several KGs and on waves up to the breaking steepness
H / lambda = 1/7 at heels to 80 deg; the Newton-type path against the bracketed one; a result is
judged by its residuals, not by the solver's flag; the long-wave limit against its first-order theory."""

import math

import numpy as np
import pytest
import scipy.optimize

from shiproll.descriptions.files import load_study
from shiproll.descriptions.presets import preset_path
from shiproll.descriptions.sgisc import load_parametric_roll_level2_constants
from shiproll.descriptions.waves import BREAKING_STEEPNESS, WaveProfile
from shiproll.models import hydrostatics as hs
from shiproll.studies.hull import gm_along_wave


@pytest.fixture(scope="module")
def loading():
    return load_study(preset_path("trawler")).ship.loading


@pytest.fixture(scope="module")
def statics(loading):
    return hs.hydrostatics(loading.offsets, loading.kg, loading.draft, loading.displacement, loading.density)


@pytest.fixture(scope="module")
def geom(loading):
    return hs.HullGeometry(loading.offsets)


def residuals(geom, volume, heel, lcg, kg, wave, d, trim):
    """Volume error and longitudinal lever of B about G, written out here from the immersion itself."""
    imm = geom.immersion(d + wave.elevation(geom.x), heel, trim, lcg)
    along = np.array([math.cos(trim), math.sin(trim) * math.sin(heel), math.sin(trim) * math.cos(heel)])
    return imm.volume / volume - 1.0, float((imm.centre - np.array([lcg, 0.0, kg])) @ along) / geom.length


@pytest.mark.parametrize("kg_shift", [-0.3, 0.0, 0.25])
def test_gm_found_on_every_level2_wave_case(loading, statics, kg_shift):
    """Every crest position of all 16 wave cases of C1 has a balance (the failure of wave case 11 on
    scipy 1.17 is gone), and on the waves 10 L and longer GM stays within 1 cm of the calm GM (the hull
    rides a long wave as it floats in calm water)."""
    constants = load_parametric_roll_level2_constants()
    kg = loading.kg + kg_shift
    calm = hs.hydrostatics(loading.offsets, kg, None, statics["displacement"], loading.density)["gm"]
    for lam, height in zip(constants.case_wave_lengths, constants.case_wave_heights):
        ds = gm_along_wave(loading.offsets, kg, float(lam), float(height), 10, displacement=statics["displacement"],
                           density=loading.density)
        assert ds.attrs["problems"] == "none" and np.all(np.isfinite(ds["gm"].values)), (lam, ds.attrs["problems"])
        if lam >= 10 * loading.offsets.length:
            assert np.max(np.abs(ds["gm"].values - calm)) < 0.01


@pytest.mark.parametrize("steepness", [1 / 20, 1 / 10, BREAKING_STEEPNESS])
def test_balance_holds_up_to_the_breaking_steepness(geom, loading, statics, steepness):
    """Waves 0.5 L to 16 L long, H / lambda up to 1/7, five crest positions, heels 0 to 80 deg: the
    balance is found and its residuals (recomputed here) are below the tolerance."""
    volume, lcg, kg = statics["volume"], statics["lcb"], loading.kg
    for ratio in (0.5, 1.0, 2.0, 5.0, 16.0):
        lam = ratio * loading.offsets.length
        for crest in np.linspace(0.0, lam, 5, endpoint=False):
            wave = WaveProfile(lam, steepness * lam, crest)
            for heel_deg in (0.0, 20.0, 45.0, 80.0):
                heel = math.radians(heel_deg)
                d, trim = hs.balance(geom, volume, heel, lcg, kg, True, [statics["draft"], 0.0], wave)
                assert abs(trim) < hs.MAX_WAVE_TRIM
                assert max(abs(r) for r in residuals(geom, volume, heel, lcg, kg, wave, d, trim)) < hs.BALANCE_TOLERANCE


def test_bracketed_balance_agrees_with_the_newton_path(geom, loading, statics):
    """Cross-method: the nested bracketed roots and the Newton-type solve find the same balance."""
    volume, lcg, kg = statics["volume"], statics["lcb"], loading.kg
    for ratio, steepness, crest_fraction, heel_deg in [(0.5, 1 / 7, 0.3, 30.0), (1.0, 1 / 10, 0.0, 0.0),
                                                       (1.0, 1 / 10, 0.5, 60.0), (3.0, 1 / 20, 0.7, 10.0),
                                                       (16.0, 1 / 38, 0.2, 0.25)]:
        lam = ratio * loading.offsets.length
        wave = WaveProfile(lam, steepness * lam, crest_fraction * lam)
        heel = math.radians(heel_deg)
        newton = hs.balance(geom, volume, heel, lcg, kg, True, [statics["draft"], 0.0], wave)
        bracketed = hs.balance_bracketed(geom, volume, heel, lcg, kg, wave, 0.0, statics["draft"])
        assert newton == pytest.approx(bracketed, abs=1e-9)


def test_long_wave_limit_trims_past_the_slope_by_the_lever_of_g(geom, loading, statics):
    """On a wave 30 L long, with LCG where the slope is steepest (no curvature), the hull lies along
    the surface (sin theta_s = slope: the section levels uniform) and turns further by the angle that
    brings B under G along the horizontal: theta = theta_s / (1 - (KG - KB) / BM_L) to first order."""
    lam = 30.0 * loading.offsets.length
    height = lam / 20.0
    lcg = statics["lcb"]
    k = 2 * math.pi / lam
    crest = lcg - 0.25 * lam  # k (lcg - crest) = pi / 2: the surface falls forward at its steepest
    wave = WaveProfile(lam, height, crest)
    _, trim = hs.balance(geom, statics["volume"], 0.0, lcg, loading.kg, True, [statics["draft"], 0.0], wave)
    theta_s = math.asin(0.5 * height * k)  # bow down on a surface falling forward
    expected = theta_s / (1.0 - (loading.kg - statics["kb"]) / statics["bm_l"])
    assert trim == pytest.approx(expected, rel=5e-3)
    assert trim > 1.05 * theta_s  # the lever of G above B shows: not the slope alone


def _wave_case_11(loading):
    return WaveProfile(335.843, 8.841, 67.1686)  # the case and crest position that failed on scipy 1.17


def test_a_root_the_solver_flags_as_stalled_is_accepted_by_its_residuals(monkeypatch, geom, loading, statics):
    """hybr reports "not making good progress" on a root it has found when xtol is below the rounding
    of the immersion: the balance is judged by its residuals instead."""
    def flagged(*args, **kwargs):
        sol = scipy.optimize.root(*args, **kwargs)
        sol.success = False
        return sol

    monkeypatch.setattr(hs, "root", flagged)
    monkeypatch.setattr(hs, "balance_bracketed", None)  # the fallback must not be needed
    wave = _wave_case_11(loading)
    d, trim = hs.balance(geom, statics["volume"], math.radians(0.25), statics["lcb"], loading.kg, True,
                         [statics["draft"], 0.0], wave)
    assert max(abs(r) for r in residuals(geom, statics["volume"], math.radians(0.25), statics["lcb"], loading.kg, wave,
                                         d, trim)) < hs.BALANCE_TOLERANCE


def test_a_solver_that_wanders_off_falls_back_on_the_bracketed_search(monkeypatch, geom, loading, statics):
    """A Newton-type solve that ends on the ship standing on its end (trim -88 deg, as hybr did from the
    calm draft on wave case 11) is rejected, and the bracketed search finds the balance."""
    heel = math.radians(0.25)
    wave = _wave_case_11(loading)
    expected = hs.balance(geom, statics["volume"], heel, statics["lcb"], loading.kg, True, [statics["draft"], 0.0], wave)

    def wanders(fun, x0, **kwargs):
        return scipy.optimize.OptimizeResult(x=np.array([-3.705, -1.531]), success=True, message="converged")

    monkeypatch.setattr(hs, "root", wanders)
    found = hs.balance(geom, statics["volume"], heel, statics["lcb"], loading.kg, True, [statics["draft"], 0.0], wave)
    assert found == pytest.approx(expected, abs=1e-9)


def test_no_level_floats_more_than_the_whole_hull(geom, statics):
    full = geom.immersion(geom.depth + 10.0).volume
    with pytest.raises(FloatingPointError, match="cannot float"):
        hs.level_for_volume(geom, 1.01 * full, 0.0, 0.0, statics["lcb"], None, statics["draft"])
    level = hs.level_for_volume(geom, 0.5 * full, math.radians(30.0), 0.1, statics["lcb"], None, -50.0)
    assert geom.immersion(level, math.radians(30.0), 0.1, statics["lcb"]).volume == pytest.approx(0.5 * full, rel=1e-10)
