"""The coupled model in irregular seas with Cummins radiation (docs/theory.md section 14.8): one component
against the regular-wave model (``simulate``) and against the frequency-domain solution, heave and pitch of
a small sea against the superposition of the frequency-domain responses and against int |RAO|^2 S, the same
seed the same bits, failed realizations kept out of the probabilities."""

import json
import math

import numpy as np
import pytest

from shiproll.descriptions.coupled import RunSettings, load_model_file
from shiproll.descriptions.presets import COUPLED, preset_path
from shiproll.descriptions.seas import SeaState
from shiproll.errors import ShiprollInputError
from shiproll.models import coupled as kernel
from shiproll.models import irregular_coupled
from shiproll.models.irregular_waves import WaveComponents, encounter_frequencies, realizations, spectral_density
from shiproll.solvers import batch
from shiproll.studies import irregular
from shiproll.studies.coupled import (exact_linear_terms, forward_speed, linear_heave_pitch, parameter_columns,
                                      resolve_model, simulate)
from shiproll.studies.coupled_design import without_tank

UPRIGHT = RunSettings(initial_heel=0.0)  # no roll: heave and pitch alone


@pytest.fixture(scope="module")
def ships():
    file = load_model_file(preset_path("trawler", COUPLED))
    return {"with_tank": resolve_model(file), "without_tank": resolve_model(without_tank(file))}


def one_component_run(model, ratio, amplitude, froude_number, heading, run, periods_ramp=10, periods_record=300):
    """``simulate`` at w_e / w4 = ratio and the irregular kernel's run (``run_conditions``) on a one-component
    'sea' of its regular wave."""
    regular = simulate(model, ratio, amplitude, froude_number, heading, run=run)
    w, we = regular.attrs["wave_frequency"], regular.attrs["encounter_frequency"]
    waves = [WaveComponents(np.array([w]), np.array([amplitude]), np.array([0.4]), (w, w), 0.0)]
    period = 2 * math.pi / we
    settings = irregular.IrregularSettings(duration=periods_record * period, ramp=periods_ramp * period,
                                           realizations=1, steps_per_period=48)
    return regular, irregular.run_conditions([irregular.Condition(model, froude_number, waves)], heading, settings,
                                             run=run)


def one_component(model, ratio, amplitude, froude_number, heading, run, periods_ramp=10, periods_record=300):
    """The irregular kernel on a one-component 'sea': the regular wave of ``simulate`` at w_e / w4 = ratio."""
    regular, out = one_component_run(model, ratio, amplitude, froude_number, heading, run, periods_ramp, periods_record)
    result = out["result"]

    def amplitude_of(row):
        return 0.5 * (result.maxima[row, 0] - result.minima[row, 0])

    return regular, {"heave": amplitude_of(0), "roll": math.degrees(amplitude_of(1)), "pitch": math.degrees(amplitude_of(2))}


# ---- one component: the regular-wave model --------------------------------------------------------

@pytest.mark.parametrize("froude_number, ratio, amplitude", [(0.0, 1.2, 0.2), (0.0, 2.0, 0.3), (0.3, 1.6, 0.3),
                                                              (0.3, 2.6, 0.3)])
def test_one_component_gives_the_heave_and_pitch_of_simulate(ships, froude_number, ratio, amplitude):
    # Cummins' memory (fitted to the table) in place of A(w_e), B(w_e) frozen at the wave's frequency: equal
    # in the steady state up to the fit's error (about 1 %), with STF's speed terms at Fn 0.3
    regular, irr = one_component(ships["without_tank"], ratio, amplitude, froude_number, math.pi, UPRIGHT,
                                 periods_record=40)
    assert irr["heave"] == pytest.approx(regular.attrs["heave_amplitude"], rel=0.02)
    assert irr["pitch"] == pytest.approx(regular.attrs["pitch_amplitude_deg"], rel=0.02)


def test_one_component_gives_the_parametric_roll_of_simulate_and_the_tank_stops_it(ships):
    # Neves et al. Fig. 5's condition on the default ship (docs/theory.md 11.6): the bare ship rolls about 24 deg
    bare, irr = one_component(ships["without_tank"], 2.3, 0.8, 0.3, math.pi, None)
    assert bare.attrs["state"] == "unstable" and bare.attrs["roll_amplitude_deg"] > 15
    assert irr["roll"] == pytest.approx(bare.attrs["roll_amplitude_deg"], rel=0.04)
    tank, irr_tank = one_component(ships["with_tank"], 2.3, 0.8, 0.3, math.pi, None)
    assert tank.attrs["state"] == "stable" and irr_tank["roll"] < 0.5


def _frequency_domain(model, frequency, amplitude, phase, froude_number, heading):
    """Complex heave and pitch amplitudes R (in exp(i w_e t)) of components (frequency [rad/s], amplitude,
    chi_0) by the regular model's linear frequency-domain solution, and their encounter frequencies."""
    speed = forward_speed(model, froude_number)
    waves = WaveComponents(np.asarray(frequency, float), np.asarray(amplitude, float), np.zeros(len(frequency)),
                           (0.0, 0.0), 0.0)
    we = encounter_frequencies(waves, speed, heading)
    p = parameter_columns(model, we / model.natural_frequency, np.asarray(amplitude, float), froude_number, heading)
    p[kernel.P_PHASE] = phase
    y = linear_heave_pitch(p, exact_linear_terms(model, p))
    return np.stack([y[0] - 1j * y[4] / we, y[2] - 1j * y[6] / we]), we


@pytest.mark.parametrize("froude_number, heading, ratio", [(0.2, math.pi, 1.2), (0.3, math.pi, 1.3),
                                                            (0.2, 0.0, 0.6)])
def test_one_component_follows_the_frequency_domain_where_frozen_coefficients_grow(ships, froude_number, heading,
                                                                                    ratio):
    # At forward speed and low w_e / w4 the regular model's equations with A(w_e), B(w_e) frozen have a free mode
    # that grows (STF's U / w_e^2 terms; docs/theory.md 14.8): its time series is no steady response there.
    # Cummins' form has no such mode: its steady state is the frequency-domain solution.
    model = ships["without_tank"]
    amplitude = 0.05
    _, irr = one_component(model, ratio, amplitude, froude_number, heading, UPRIGHT, periods_record=40)
    regular = simulate(model, ratio, amplitude, froude_number, heading, run=UPRIGHT)
    response, _ = _frequency_domain(model, [regular.attrs["wave_frequency"]], [amplitude], [0.0], froude_number,
                                    heading)
    assert irr["heave"] == pytest.approx(abs(response[0, 0]), rel=0.03)
    assert irr["pitch"] == pytest.approx(math.degrees(abs(response[1, 0])), rel=0.03)


# ---- a small sea: superposition and int |RAO|^2 S ------------------------------------------------------

SMALL_SEA = SeaState("jonswap", significant_height=0.3, peak_period=8.0)


def _small_sea_run(model, froude_number, count, seed, duration=240.0):
    speed = forward_speed(model, froude_number)
    settings = irregular.IrregularSettings(duration=duration, ramp=30.0, realizations=count, components=40,
                                           lost_energy=0.05, steps_per_period=12, seed=seed)
    with pytest.warns(Warning):  # 40 components do not resolve the record: the test wants them few
        waves = realizations(SMALL_SEA, 40, count, seed, lost_energy=0.05, duration=duration, speed=speed,
                             heading=math.pi)
    out = irregular.run_conditions([irregular.Condition(model, froude_number, waves)], math.pi, settings, run=UPRIGHT)
    return waves, out


def test_small_sea_heave_and_pitch_are_the_superposed_frequency_domain_responses(ships):
    # Each component's response from the frequency-domain solution, summed, sampled over the record: its
    # standard deviation is the time-domain run's (the same realization, linear in a 0.3 m sea)
    model, fn = ships["without_tank"], 0.2
    waves, out = _small_sea_run(model, fn, 1, seed=3)
    wave = waves[0]
    chi0 = wave.phase  # head seas: chi_0 = -s eps = eps (eq. 14.7)
    response, we = _frequency_domain(model, wave.frequency, wave.amplitude, chi0, fn, math.pi)
    t = np.arange(out["ramp"], out["ramp"] + out["record"], 0.02)
    series = (response[:, None, :] * np.exp(1j * np.outer(t, we))[None]).real.sum(axis=-1)
    stats = kernel.N_STATE + out["n_radiation"] + 1
    final = out["result"].final[:, 0]
    k = len(irregular_coupled.STATISTICS)
    for row, name in ((0, "heave"), (2, "pitch")):
        mean, square = final[stats + row] / out["record"], final[stats + k + row] / out["record"]
        # (reached: heave 0.2 %, pitch 0.004 %)
        assert math.sqrt(square - mean**2) == pytest.approx(series[row // 2].std(), rel=0.01), name


def test_small_sea_heave_and_pitch_std_equal_the_rao_integral(ships):
    # over realizations the mean variance is sum a_n^2 / 2 |RAO(w_e,n)|^2, which is int |RAO|^2 S dw over the band
    model, fn = ships["without_tank"], 0.2
    waves, out = _small_sea_run(model, fn, 12, seed=5)
    wave = waves[0]
    small = 1e-3  # [m] the unit-amplitude RAO from a wave no steeper than the breaking limit
    unit, _ = _frequency_domain(model, wave.frequency, np.full(wave.frequency.size, small),
                                np.zeros(wave.frequency.size), fn, math.pi)
    unit = unit / small
    bins = wave.amplitude**2 / 2
    w = np.linspace(*wave.band, 400)
    grid_rao, _ = _frequency_domain(model, w, np.full(w.size, small), np.zeros(w.size), fn, math.pi)
    grid_rao = grid_rao / small
    integral = np.trapezoid(np.abs(grid_rao) ** 2 * spectral_density(SMALL_SEA, w), w, axis=-1)
    assert np.sum(bins * np.abs(unit) ** 2, axis=-1) == pytest.approx(integral, rel=0.03)  # 40 bins
    stats = kernel.N_STATE + out["n_radiation"] + 1
    final, k = out["result"].final, len(irregular_coupled.STATISTICS)
    for row in (0, 2):
        variance = final[stats + k + row] / out["record"] - (final[stats + row] / out["record"]) ** 2
        # 12 records of 240 s: the mean variance's sampling error is about 1.5 % (its scatter over the records)
        assert variance.mean() == pytest.approx(integral[row // 2], rel=0.08)


# ---- reproducibility, outcomes ---------------------------------------------------------------------

def _tiny_study(ships, seed, **extra):
    settings = irregular.IrregularSettings(duration=60.0, ramp=10.0, realizations=3, components=20, lost_energy=0.05,
                                           steps_per_period=8, seed=seed, exposure=600.0)
    seas = [SeaState("jonswap", significant_height=1.5, peak_period=5.5)]
    with pytest.warns(Warning):
        return irregular.irregular_study(ships, seas, [0.3], math.pi, settings, **extra)


def test_the_same_seed_gives_the_same_bits_another_seed_other_numbers(ships):
    a, b, c = _tiny_study(ships, 7), _tiny_study(ships, 7), _tiny_study(ships, 8)
    for name in ("roll_max", "heave_std", "pitch_std", "hs_realized"):
        np.testing.assert_array_equal(a[name].values, b[name].values)
        assert not np.array_equal(a[name].values, c[name].values)
    # the ship with and without its tank meet the same waves
    np.testing.assert_array_equal(a["hs_realized"].sel(tank="with_tank"), a["hs_realized"].sel(tank="without_tank"))


def test_probabilities_lie_in_their_intervals_and_follow_the_exposure_rule(ships):
    ds = _tiny_study(ships, 7)
    p, low, high = ds.exceedance_probability.values, ds.ci_low.values, ds.ci_high.values
    assert np.all((low <= p + 1e-12) & (p <= high + 1e-12)) and np.all((0 <= low) & (high <= 1))
    record = ds.record_probability.values
    m = max(1.0, 600.0 / json.loads(ds.attrs["solver_settings"])["record"])
    np.testing.assert_allclose(p, 1 - (1 - record) ** m, rtol=1e-12)


def test_a_realization_that_runs_away_in_pitch_is_failed_not_capsized(ships, monkeypatch):
    # a pitch beyond PITCH_LIMIT ends a realization as failed: left out of n, counted in 'failed'
    monkeypatch.setattr(irregular_coupled, "PITCH_LIMIT", 1e-4)  # every realization pitches beyond it
    settings = irregular.IrregularSettings(duration=20.0, ramp=5.0, realizations=2, components=10, lost_energy=0.05,
                                           steps_per_period=8, exposure=20.0)
    seas = [SeaState("jonswap", significant_height=1.0, peak_period=6.0)]
    ds = irregular.irregular_study({"without_tank": ships["without_tank"]}, seas, [0.0], math.pi, settings)
    assert np.all(ds.status.values == batch.FAILED) and int(ds.failed.sum()) == 2 and int(ds.trials.sum()) == 0
    assert np.all(np.isnan(ds.roll_max.values))
    # no trial, no probability (NaN), its interval everything
    assert np.all(np.isnan(ds.capsize_probability.values)) and np.all(np.isnan(ds.exceedance_probability.values))
    assert float(ds.ci_low.max()) == 0.0 and float(ds.ci_high.min()) == 1.0


@pytest.mark.parametrize("heading", [math.pi / 2, math.radians(150)])
def test_only_head_and_following_seas(ships, heading):
    settings = irregular.IrregularSettings(duration=20.0, ramp=5.0, realizations=1, components=5)
    with pytest.raises(ShiprollInputError, match="heading"):
        irregular.run_conditions([irregular.Condition(ships["without_tank"], 0.0, [])], heading, settings)


def _weakly_damped(model, share=0.3, froude_number=0.3):
    """The model with its linear roll damping at ``share`` of the hull's Ikeda estimate at the Froude number
    (a ship prone to parametric roll in irregular seas: the default ship, damped as Ikeda estimates, is not)."""
    from dataclasses import replace

    from shiproll.studies.coupled import roll_damping_at

    d = roll_damping_at(model, froude_number)
    return replace(model, roll_damping_source="given", cubic_roll_damping=d["b3"],
                   roll=replace(model.roll, roll_damping=share * d["b1"], quadratic_roll_damping=d["b2"]))


def test_exceedance_grows_with_hs_at_a_parametric_condition_and_the_tank_lowers_it(ships):
    # Fn 0.3, head seas, T_p where the bare ship's regular maps are unstable (w_e / w4 about 2.3 at the peak), its
    # roll damping weakened; the same realizations (seeds) at each H_s and with and without the tank. The regular
    # model says: the bare ship rolls there (24 deg at A_w = 0.8 m), the ship with its tank does not.
    models = {name: _weakly_damped(model) for name, model in ships.items()}
    seas = [SeaState("jonswap", significant_height=h, peak_period=4.95) for h in (1.2, 3.0)]
    settings = irregular.IrregularSettings(duration=400.0, ramp=30.0, realizations=6, components=100, seed=2,
                                           lost_energy=0.02, thresholds=(math.radians(5.0), math.radians(25.0)))
    with pytest.warns(Warning):
        ds = irregular.irregular_study(models, seas, [0.3], math.pi, settings)
    exceeded = (ds.roll_max > 5.0).sum("realization").isel(froude_number=0)
    bare, tank = exceeded.sel(tank="without_tank").values, exceeded.sel(tank="with_tank").values
    assert bare[1] > bare[0] and bare[1] >= 2
    assert tank[1] < bare[1] and tank[0] <= bare[0]
    assert int(ds.failed.sum()) == 0


def test_the_default_step_is_converged(ships):
    # steps_per_period 10 of the fastest component met against 20, on large parametric roll (the weakly damped bare
    # ship, H_s 3 m at the band's peak): the same realizations give the same roll maxima and standard deviations
    bare = _weakly_damped(ships["without_tank"])
    seas = [SeaState("jonswap", significant_height=3.0, peak_period=4.95)]
    runs = []
    for steps in (irregular.IrregularSettings().steps_per_period, 2 * irregular.IrregularSettings().steps_per_period):
        settings = irregular.IrregularSettings(duration=300.0, realizations=2, components=100, seed=2,
                                               steps_per_period=steps)
        with pytest.warns(Warning):
            runs.append(irregular.irregular_study({"bare": bare}, seas, [0.3], math.pi, settings))
    coarse, fine = runs
    assert float(fine.roll_max.max()) > 15.0  # large roll, where errors would show
    for name, tolerance in (("roll_max", 0.005), ("roll_std", 0.005), ("heave_std", 0.002), ("pitch_std", 0.002)):
        np.testing.assert_allclose(coarse[name].values, fine[name].values, rtol=tolerance, err_msg=name)


def test_the_realized_hs_is_four_sigma_of_the_elevation_met_at_g(ships):
    # the record's elevation at G integrated as states against eq. 14.6 at x = 0, sampled over the same record
    from shiproll.models.irregular_waves import elevation

    model, fn = ships["without_tank"], 0.2
    waves, out = _small_sea_run(model, fn, 2, seed=11)
    speed = forward_speed(model, fn)
    t = np.arange(out["ramp"], out["ramp"] + out["record"], 0.01)
    stats = kernel.N_STATE + out["n_radiation"] + 1
    final, k = out["result"].final, len(irregular_coupled.STATISTICS)
    for j, wave in enumerate(waves):
        eta = elevation(wave, 0.0, t, speed, math.pi)
        mean, square = final[stats + 4, j] / out["record"], final[stats + k + 4, j] / out["record"]
        assert mean == pytest.approx(eta.mean(), abs=1e-3 * eta.std())
        assert 4 * math.sqrt(square - mean**2) == pytest.approx(4 * eta.std(), rel=1e-4)


def test_the_band_seas_peak_is_met_at_the_band_ratio(ships):
    # parametric_band_seas: T_p per Froude number such that the spectral peak is met at w_e = BAND_RATIO w4
    from shiproll.descriptions.waves import encounter_frequency
    from shiproll.models.irregular_waves import peak_frequency

    bare = ships["without_tank"]
    seas = irregular.parametric_band_seas(bare, [0.2, 0.3], [1.0, 2.0])
    assert [s.significant_height for s in seas] == [1.0, 2.0, 1.0, 2.0]
    for k, fn in enumerate((0.2, 0.2, 0.3, 0.3)):
        met = encounter_frequency(peak_frequency(seas[k]), irregular.ship_speed(bare, fn), math.pi)
        assert met == pytest.approx(irregular.BAND_RATIO * bare.natural_frequency, rel=1e-9)
    assert seas[0].peak_period < seas[2].peak_period  # faster: a longer wave is met at the same w_e
