"""Irregular seas (docs/theory.md section 14): spectra against their closed forms and DNV's relations,
realizations against their target spectrum within the sampling error, the project's regular wave as a
one-component sea, the encounter transformation's energy."""

import math

import numpy as np
import pytest
from scipy import integrate, signal, stats

from shiproll.descriptions.constants import GRAVITY
from shiproll.descriptions.seas import SeaState
from shiproll.descriptions.waves import RegularWave, WaveProfile
from shiproll.errors import ShiprollInputError, ShiprollWarning
from shiproll.models import coupled
from shiproll.models import irregular_waves as iw

JONSWAP = SeaState("jonswap", significant_height=4.0, peak_period=9.0)  # T_p / sqrt(H_s) = 4.5, within DNV's 3.6 to 5
PM_FAMILY = [SeaState("pierson-moskowitz", significant_height=3.0, peak_period=9.0),
             SeaState("ittc", significant_height=2.5, zero_crossing_period=6.5),
             SeaState("ittc", significant_height=5.0, mean_period=9.0)]


# ---- spectra ---------------------------------------------------------------------------------------

@pytest.mark.parametrize("sea", PM_FAMILY, ids=lambda s: s.spectrum + ("-Tz" if s.zero_crossing_period else ""))
def test_pm_and_ittc_moments_by_quadrature_equal_the_closed_forms(sea):
    # m0 = H_s^2 / 16 exactly; m_n = (A/4) B^((n-4)/4) Gamma(1 - n/4) (eq. 14.3), so the given period is recovered
    m0, m1, m2 = (iw.spectral_moment(sea, n) for n in range(3))
    assert m0 == pytest.approx(sea.significant_height**2 / 16, rel=1e-6)
    for n, m in enumerate((m0, m1, m2)):
        assert m == pytest.approx(iw.pierson_moskowitz_moment(sea, n), rel=1e-8)
    if sea.zero_crossing_period:
        assert 2 * math.pi * math.sqrt(m0 / m2) == pytest.approx(sea.zero_crossing_period, rel=1e-6)
    if sea.mean_period:
        assert 2 * math.pi * m0 / m1 == pytest.approx(sea.mean_period, rel=1e-6)


def test_pm_periods_relate_in_closed_form():
    # omega_p^4 = 4 B / 5: T_p / T_z = (5 pi / 4)^(1/4) = 1.408, T_p / T_1 = Gamma(3/4) (5/4)^(1/4) = 1.296
    tz = SeaState("ittc", significant_height=2.0, zero_crossing_period=7.0)
    t1 = SeaState("ittc", significant_height=2.0, mean_period=7.0)
    assert 2 * math.pi / iw.peak_frequency(tz) == pytest.approx(7.0 * (5 * math.pi / 4) ** 0.25, rel=1e-12)
    assert 2 * math.pi / iw.peak_frequency(t1) == pytest.approx(7.0 * math.gamma(0.75) * 1.25**0.25, rel=1e-12)
    # the peak is where S is largest (a fine grid, and the derivative's sign change)
    for sea in PM_FAMILY + [JONSWAP]:
        wp = iw.peak_frequency(sea)
        grid = wp * np.linspace(0.9, 1.1, 200001)
        assert grid[np.argmax(iw.spectral_density(sea, grid))] == pytest.approx(wp, abs=2e-6 * wp)


@pytest.mark.parametrize("gamma", [1.0, 2.0, 3.3, 5.0, 7.0])
def test_jonswap_moments_against_dnv(gamma):
    sea = SeaState("jonswap", significant_height=4.0, peak_period=9.0, peak_enhancement=gamma)
    m0, m1, m2 = (iw.spectral_moment(sea, n) for n in range(3))
    # DNV's A_gamma = 1 - 0.287 ln gamma keeps m0 within a few % of H_s^2 / 16 over the measured gammas (2 %)
    assert m0 == pytest.approx(1.0, rel=0.02)
    # DNV-RP-C205 3.5.5: T_z / T_p and T_1 / T_p as cubics in gamma (a fit, good to about 0.2 %)
    tz = 0.6673 + 0.05037 * gamma - 0.006230 * gamma**2 + 0.0003341 * gamma**3
    t1 = 0.7303 + 0.04936 * gamma - 0.006556 * gamma**2 + 0.0003610 * gamma**3
    assert 2 * math.pi * math.sqrt(m0 / m2) / 9.0 == pytest.approx(tz, rel=3e-3)
    assert 2 * math.pi * m0 / m1 / 9.0 == pytest.approx(t1, rel=3e-3)


def test_jonswap_at_gamma_one_is_pierson_moskowitz_and_its_peak_is_gamma_times_higher():
    pm = SeaState("pierson-moskowitz", significant_height=4.0, peak_period=9.0)
    one = SeaState("jonswap", significant_height=4.0, peak_period=9.0, peak_enhancement=1.0)
    w = np.linspace(0.01, 5.0, 1001)
    np.testing.assert_allclose(iw.spectral_density(one, w), iw.spectral_density(pm, w), rtol=1e-14)
    wp = 2 * math.pi / 9.0
    ratio = iw.spectral_density(JONSWAP, wp) / iw.spectral_density(pm, wp)
    assert ratio == pytest.approx(3.3 * (1 - 0.287 * math.log(3.3)), rel=1e-12)
    # far from the peak gamma^r -> 1: only A_gamma remains
    assert iw.spectral_density(JONSWAP, 4 * wp) / iw.spectral_density(pm, 4 * wp) == pytest.approx(
        1 - 0.287 * math.log(3.3), rel=1e-9)


def test_table_spectrum_is_linear_between_rows():
    # a triangle: m0 is its area, m1 its area times the centroid's frequency, both exact for a linear S
    sea = SeaState("table", table=[(0.4, 0.0), (0.7, 2.0), (1.3, 0.0)])
    assert iw.spectral_moment(sea, 0) == pytest.approx(0.5 * 0.9 * 2.0, rel=1e-12)
    assert iw.spectral_moment(sea, 1) == pytest.approx(0.9 * (0.4 + 0.7 + 1.3) / 3, rel=1e-12)
    assert iw.cumulative_energy(sea)[1][-1] == pytest.approx(0.9, rel=1e-12)
    assert iw.spectral_density(sea, [0.3, 0.55, 1.0, 1.4]) == pytest.approx([0.0, 1.0, 1.0, 0.0])
    assert iw.peak_frequency(sea) == 0.7


def test_band_leaves_the_stated_energy_outside():
    # Pierson-Moskowitz has E(omega) = m0 exp(-B omega^-4) in closed form: the cut-offs are its quantiles
    sea = PM_FAMILY[0]
    b = 1.25 * (2 * math.pi / 9.0) ** 4  # omega_p^4 = 4 B / 5
    lo, hi = iw.energy_band(sea, 2e-3)
    assert lo == pytest.approx((b / -math.log(1e-3)) ** 0.25, rel=1e-4)
    assert hi == pytest.approx((b / -math.log(1 - 1e-3)) ** 0.25, rel=1e-4)


# ---- realizations ----------------------------------------------------------------------------------

def test_same_seed_same_bits_other_seed_other_numbers():
    first = iw.realize(JONSWAP, 200, 7, random_amplitudes=True)
    again = iw.realize(JONSWAP, 200, 7, random_amplitudes=True)
    other = iw.realize(JONSWAP, 200, 8, random_amplitudes=True)
    t = np.arange(0.0, 600.0, 0.5)
    for name in ("frequency", "amplitude", "phase"):
        assert np.array_equal(getattr(first, name), getattr(again, name))
        assert not np.any(getattr(first, name) == getattr(other, name))
    assert np.array_equal(iw.elevation(first, 0.0, t), iw.elevation(again, 0.0, t))
    assert not np.allclose(iw.elevation(first, 0.0, t), iw.elevation(other, 0.0, t))


def test_components_lie_jittered_in_equal_bins_and_carry_the_band_energy():
    waves = iw.realize(JONSWAP, 300, 1)
    lo, hi = waves.band
    edges = np.linspace(lo, hi, 301)
    assert np.all((waves.frequency >= edges[:-1]) & (waves.frequency < edges[1:]))
    offsets = (waves.frequency - edges[:-1]) / waves.bin_width  # uniform on [0, 1): not the bin centres
    assert stats.kstest(offsets, "uniform").pvalue > 1e-4
    m0 = iw.spectral_moment(JONSWAP, 0)
    assert waves.variance == pytest.approx((1 - iw.DEFAULT_LOST_ENERGY) * m0, rel=1e-6)


def _autocorrelation(record, lag):
    a, b = record[:-lag] - record.mean(), record[lag:] - record.mean()
    return float(np.mean(a * b) / np.mean(record**2 - record.mean() ** 2))


def test_jittered_record_does_not_repeat_after_two_pi_over_the_bin_width():
    waves = iw.realize(JONSWAP, 400, 3)
    period = 2 * math.pi / waves.bin_width  # where equal bins at fixed frequencies repeat
    dt = period / 4000
    t = np.arange(0.0, 3 * period, dt)
    lag = 4000
    # the same amplitudes at multiples of the bin width repeat exactly: the check sees a repetition
    fixed = iw.WaveComponents(waves.bin_width * np.round(waves.frequency / waves.bin_width), waves.amplitude,
                              waves.phase, waves.band, waves.bin_width)
    assert _autocorrelation(iw.elevation(fixed, 0.0, t), lag) > 0.999
    # jittered, the lag's autocorrelation is sum E_n cos(omega_n T) / m0, zero mean, sd 1 / sqrt(2 N_eff)
    energies = waves.amplitude**2 / 2
    effective = energies.sum() ** 2 / np.sum(energies**2)
    assert abs(_autocorrelation(iw.elevation(waves, 0.0, t), lag)) < 5 / math.sqrt(2 * effective)


def test_a_record_longer_than_its_components_resolve_warns():
    with pytest.warns(ShiprollWarning, match="comb of lines"):
        iw.realize(JONSWAP, 50, 0, duration=3600.0)
    n = iw.components_for_duration(JONSWAP, 3600.0)
    lo, hi = iw.energy_band(JONSWAP)
    assert (hi - lo) / n <= 2 * math.pi / 3600.0 < (hi - lo) / (n - 1)


@pytest.mark.parametrize("random_amplitudes", [True, False])
def test_realized_spectrum_equals_the_target_within_chi_square_bounds(random_amplitudes):
    # the Hann periodogram of one record of a Gaussian process is S chi^2_2 / 2 at each frequency; averaged
    # over M independent seeds, S chi^2_2M / 2M (Bendat & Piersol); bounds at 1e-3 for all tested frequencies
    duration, dt, seeds = 1024.0, 0.5, 48
    t = np.arange(0.0, duration, dt)
    n = 2 * iw.components_for_duration(JONSWAP, duration)
    average = 0.0
    for seed in range(seeds):
        waves = iw.realize(JONSWAP, n, seed, random_amplitudes=random_amplitudes)
        f, density = signal.periodogram(iw.elevation(waves, 0.0, t), fs=1 / dt, window="hann", detrend=False)
        average = average + density / (2 * math.pi) / seeds  # m^2/Hz -> m^2 s/rad
    w = 2 * math.pi * f
    target = iw.spectral_density(JONSWAP, w)
    tested = target > 0.05 * target.max()
    level = 1e-3 / tested.sum()
    low, high = stats.chi2.ppf([level / 2, 1 - level / 2], 2 * seeds) / (2 * seeds)
    ratio = average[tested] / target[tested]
    assert tested.sum() > 50
    assert np.all((ratio > low) & (ratio < high)), (ratio.min(), ratio.max(), low, high)
    # their mean is tighter: the Hann window's DFT (-1/4, 1/2, -1/4) correlates neighbouring ordinates by
    # (2/3)^2 and (1/6)^2 (Percival & Walden 1993, section 6.6), so var(mean) = (1 + 2 (4/9) + 2 / 36) var / n
    spread = math.sqrt(1 / seeds) * math.sqrt((1 + 8 / 9 + 1 / 18) / tested.sum())
    assert abs(ratio.mean() - 1) < 4 * spread, (ratio.mean(), spread)


@pytest.mark.parametrize("random_amplitudes", [True, False])
def test_realized_significant_height_is_four_root_m0_within_the_sampling_error(random_amplitudes):
    # a Gaussian record of duration T estimates m0 with variance (2 pi / T) int S^2 d omega (eq. 14.10);
    # the discrete components' cross terms add at most as much again: sd * sqrt(2)
    duration, dt, seeds = 1800.0, 0.5, 24
    t = np.arange(0.0, duration, dt)
    m0 = (1 - iw.DEFAULT_LOST_ENERGY) * iw.spectral_moment(JONSWAP, 0)
    square = integrate.quad(lambda w: iw.spectral_density(JONSWAP, w) ** 2, 0.0, 20.0, points=[iw.peak_frequency(JONSWAP)], limit=200)[0]
    sd = math.sqrt(2) * math.sqrt(2 * math.pi / duration * square)
    n = iw.components_for_duration(JONSWAP, duration)
    variances = np.array([np.var(iw.elevation(iw.realize(JONSWAP, n, seed, random_amplitudes=random_amplitudes), 0.0, t))
                          for seed in range(seeds)])
    assert np.all(np.abs(variances - m0) < 4 * sd)
    assert abs(variances.mean() - m0) < 4 * sd / math.sqrt(seeds)
    hs = 4 * np.sqrt(variances)
    assert hs.mean() == pytest.approx(4.0, rel=0.02)


# ---- the elevation and the project's regular wave -------------------------------------------------

@pytest.mark.parametrize("heading_deg", [180.0, 0.0])
def test_one_component_is_the_coupled_models_regular_wave(heading_deg):
    sea = SeaState("table", table=[(0.60, 1.0), (0.62, 1.0)])
    heading, speed = math.radians(heading_deg), 3.0
    wave = iw.realize(sea, 1, 11)
    k, amplitude = wave.wavenumber[0], wave.amplitude[0]
    we = float(iw.encounter_frequencies(wave, speed, heading)[0])
    # the one component carries the band's variance, (1 - lost) m0 = a^2 / 2, and meets the ship as a RegularWave
    assert amplitude == pytest.approx(math.sqrt(2 * (1 - iw.DEFAULT_LOST_ENERGY) * 0.02), rel=1e-9)
    assert we == pytest.approx(RegularWave(wave.frequency[0], amplitude, heading, speed).encounter_frequency, rel=1e-14)
    chi0 = float(iw.phase_at_reference(wave, 0.0, speed, heading)[0])
    p = np.zeros((coupled.N_PARAMETERS, 1))
    p[coupled.P_OMEGA, 0], p[coupled.P_PHASE, 0], p[coupled.P_DIRECTION, 0] = we, chi0, math.copysign(1, math.cos(heading))
    x = np.linspace(-12.0, 10.0, 45)  # from G
    for t in (0.0, 1.7, 9.3, 40.0):
        chi = coupled.wave_phase(p, 0, t)
        assert float(iw.phase_at_reference(wave, t, speed, heading)[0]) == pytest.approx(chi, abs=1e-9)
        # eta = A cos(k (x - x_G) - chi): the profile of descriptions.waves with its crest at chi / k from G
        profile = WaveProfile(length=2 * math.pi / k, height=2 * amplitude, crest_x=chi / k)
        np.testing.assert_allclose(iw.elevation(wave, x, t, speed, heading), profile.elevation(x), atol=1e-9)


@pytest.mark.parametrize(("heading_deg", "frequency"), [(180.0, 0.8), (0.0, 0.8), (0.0, 2.5), (135.0, 1.1)])
def test_the_elevation_is_a_wave_of_the_earth_seen_from_the_moving_ship(heading_deg, frequency):
    # in earth axes (X = x + U t) a component is a cos(k X cos(beta) - omega t + eps): a wave travelling at
    # omega / k along beta; at 2.5 rad/s in following seas at 5 m/s the ship overtakes it (omega_e < 0)
    heading, speed = math.radians(heading_deg), 5.0
    wave = iw.WaveComponents(np.array([frequency]), np.array([0.7]), np.array([0.4]), (0.5, 3.0), 0.1)
    k = frequency**2 / GRAVITY
    t = np.linspace(0.0, 30.0, 301)[:, None]
    x_earth = np.linspace(-20.0, 20.0, 41)[None, :]
    expected = 0.7 * np.cos(k * x_earth * math.cos(heading) - frequency * t + 0.4)
    np.testing.assert_allclose(iw.elevation(wave, x_earth - speed * t, t, speed, heading), expected, atol=1e-10)


def test_phase_at_reference_is_for_head_and_following_seas_only():
    wave = iw.realize(JONSWAP, 4, 0)
    with pytest.raises(ShiprollInputError, match="received 90 deg"):
        iw.phase_at_reference(wave, 0.0, 2.0, math.pi / 2)


def test_bad_realization_arguments_are_one_line_errors():
    for components in (0, 2.5, True):
        with pytest.raises(ShiprollInputError, match="components: expected an integer >= 1"):
            iw.realize(JONSWAP, components, 0)
    for lost in (0.0, 1.0, -0.1):
        with pytest.raises(ShiprollInputError, match="lost_energy: expected a share"):
            iw.realize(JONSWAP, 10, 0, lost_energy=lost)


# ---- the encounter transformation ------------------------------------------------------------------

def test_every_root_meets_the_ship_at_the_encounter_frequency():
    speed, heading = 5.0, 0.0
    c = speed / GRAVITY
    we = np.linspace(0.01, 1.5, 150)
    roots, slope = iw.wave_frequencies_met_at(we, speed, heading)
    below = we < 1 / (4 * c)
    assert np.all(np.isfinite(roots[below]).sum(axis=1) == 3) and np.all(np.isfinite(roots[~below]).sum(axis=1) == 1)
    signed = np.array([1.0, 1.0, -1.0])
    met = roots - c * roots**2
    np.testing.assert_allclose(np.where(np.isnan(roots), 0, met), np.where(np.isnan(roots), 0, signed * we[:, None]),
                               atol=1e-12)
    np.testing.assert_allclose(slope[:, 2], np.abs(1 - 2 * c * roots[:, 2]))
    head, _ = iw.wave_frequencies_met_at(we, speed, math.pi)
    np.testing.assert_allclose(head[:, 0] + c * head[:, 0] ** 2, we, rtol=1e-12)
    assert np.all(np.isnan(head[:, 1:]))


@pytest.mark.parametrize(("heading_deg", "speed"), [(180.0, 6.0), (0.0, 5.0), (30.0, 4.0), (90.0, 6.0)])
def test_encounter_spectrum_keeps_the_energy(heading_deg, speed):
    sea = SeaState("jonswap", significant_height=3.0, peak_period=8.0)
    heading = math.radians(heading_deg)
    c = speed * math.cos(heading) / GRAVITY

    def density(we):
        return float(iw.encounter_spectrum(sea, we, speed, heading))

    # in following seas S_e is singular (|w_e - 1/(4c)|^-1/2) at w_e = 1/(4c): integrate on either side
    cuts = sorted(set(np.r_[np.linspace(0.0, 4.0, 81), np.inf]) | ({1 / (4 * c)} if c > 1e-12 else set()))
    total = sum(integrate.quad(density, lo, hi, limit=400, epsabs=0, epsrel=1e-10)[0] for lo, hi in zip(cuts, cuts[1:]))
    assert total == pytest.approx(iw.spectral_moment(sea, 0), rel=1e-6)


def test_components_binned_by_met_frequency_carry_the_encounter_spectrum():
    # following seas at 5 m/s: the energy of the components met in each |omega_e| bin against int S_e over it
    sea = SeaState("jonswap", significant_height=3.0, peak_period=8.0)
    speed, heading = 5.0, 0.0
    waves = iw.realize(sea, 20000, 5)
    met = np.abs(iw.encounter_frequencies(waves, speed, heading))
    edges = np.linspace(0.0, 1.6, 33)
    binned = np.histogram(met, edges, weights=waves.amplitude**2 / 2)[0]
    singular = 1 / (4 * speed / GRAVITY)
    expected = []
    for lo, hi in zip(edges, edges[1:]):
        points = [singular] if lo < singular < hi else None
        expected.append(integrate.quad(lambda w: float(iw.encounter_spectrum(sea, w, speed, heading)), lo, hi,
                                       points=points, limit=200)[0])
    expected = np.array(expected)
    big = expected > 0.01 * expected.sum()
    np.testing.assert_allclose(binned[big], expected[big], rtol=0.03)


def test_the_record_at_a_ship_in_following_seas_has_the_folded_encounter_spectrum():
    # the elevation at the ship from the signed omega_e,n, without any fold, against S_e of eq. 14.9: the Hann
    # periodogram averaged over M seeds within its chi^2_2M / 2M bounds (as the wave spectrum above), away
    # from the singular 1 / (4c) where S_e is not smooth on the periodogram's resolution
    sea = SeaState("jonswap", significant_height=3.0, peak_period=8.0)
    speed, heading = 5.0, 0.0
    duration, dt, seeds = 512.0, 0.25, 24
    t = np.arange(0.0, duration, dt)
    n = 4 * iw.components_for_duration(sea, duration)  # |d omega_e / d omega| is up to 4 where energy is
    average = 0.0
    for seed in range(seeds):
        waves = iw.realize(sea, n, seed, random_amplitudes=True)
        f, density = signal.periodogram(iw.elevation(waves, 0.0, t, speed, heading), fs=1 / dt, window="hann",
                                        detrend=False)
        average = average + density / (2 * math.pi) / seeds
    we = 2 * math.pi * f
    target = iw.encounter_spectrum(sea, we, speed, heading)
    away = np.abs(we - GRAVITY / (4 * speed)) > 0.1
    tested = away & (target > 1e-3 * target[away].max())
    level = 1e-3 / tested.sum()
    low, high = stats.chi2.ppf([level / 2, 1 - level / 2], 2 * seeds) / (2 * seeds)
    ratio = average[tested] / target[tested]
    assert tested.sum() > 30 and np.any(tested & (we > GRAVITY / (4 * speed)))  # the overtaken branch alone, too
    assert np.all((ratio > low) & (ratio < high)), (ratio.min(), ratio.max(), low, high)


@pytest.mark.parametrize("speed, heading", [(4.0, math.pi), (8.0, math.pi), (3.0, 0.0), (0.0, math.pi)])
def test_components_for_a_record_at_the_moving_ship_resolve_it_in_encounter_frequency(speed, heading):
    """Equal bins in wave frequency, met at speed U, lie |d omega_e / d omega| times wider apart: the count
    must make every pair of neighbouring bin edges, mapped through the encounter relation itself, at most
    2 pi / T apart, and 1 % fewer must not (the rule takes the slope at the band's end, a little more than
    the last bin's mean slope)."""
    from shiproll.descriptions.waves import encounter_frequency

    duration = 1800.0
    n = iw.components_for_duration(JONSWAP, duration, speed=speed, heading=heading)
    lo, hi = iw.energy_band(JONSWAP)

    def widest(count):
        return np.abs(np.diff(encounter_frequency(np.linspace(lo, hi, count + 1), speed, heading))).max()

    assert widest(n) <= 2 * math.pi / duration * (1 + 1e-9) < widest(int(0.99 * n))
    if speed > 0 and heading == math.pi:
        assert n > 2 * iw.components_for_duration(JONSWAP, duration)  # head seas: 2-3 times the count at rest
    with pytest.warns(ShiprollWarning, match="as the ship meets them"):
        iw.realize(JONSWAP, n - 1, 0, duration=duration, speed=speed, heading=heading)
