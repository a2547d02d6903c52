"""Sweeps with irregular seas (``[map] method = "irregular"``, issue 18 item 4): a task's stored probabilities
are those of ``irregular_study`` on the task's model, seas and seed, bit for bit; the scatter weighting
sum_i w_i P_i (docs/theory.md eq. 14.26) by hand; the sea states of a scatter table; resume computes nothing
already done; the store's layout; the one-line errors of the [irregular] table; the same bits on Dask."""

import math
import pickle

import numpy as np
import pytest
import xarray as xr

from shiproll.descriptions.sweep import load_sweep_config
from shiproll.errors import ShiprollInputError
from shiproll.solvers.exceedance import scatter_weighted
from shiproll.studies import sweep as sw
from shiproll.studies.irregular import irregular_study

from cli_helpers import one_line_error, run
from irregular_helpers import SEAS, TINY, splitting_threshold, table, write
from test_sweep import ROLL_MODEL

# the tiny runs draw fewer components than a 40 s record resolves (the study says so): that is the point here
pytestmark = pytest.mark.filterwarnings("ignore:components:UserWarning")


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    return tmp_path_factory.mktemp("irregular_sweep")


@pytest.fixture(scope="module")
def threshold(folder):
    return splitting_threshold(load_sweep_config(write(folder, "probe.toml", table())))


@pytest.fixture(scope="module")
def config(folder, threshold):
    return load_sweep_config(write(folder, "sweep.toml", table(threshold)))


@pytest.fixture(scope="module")
def reference(config, folder):
    return sw.run_sweep(config, folder / "reference.zarr").load()


def test_a_task_holds_the_probabilities_of_irregular_study_bit_for_bit(config, reference):
    settings = sw.irregular_settings(config)
    assert settings.thresholds == (config.irregular.threshold,) and settings.seed == 0
    record_shares = []
    for task in sw.sweep_tasks(config):
        model_file, model, _, _ = sw.task_model(config, task)
        ds = irregular_study({"design": model}, list(config.irregular.seas), [model_file.encounter.froude_number],
                             math.pi, settings, run=model_file.run).isel(tank=0, froude_number=0, threshold=0,
                                                                         missing_dims="ignore")
        stored = reference.isel({"tank.present": task.position[0]})
        for name in ("exceedance_probability", "ci_low", "ci_high", "record_probability", "capsize_probability",
                     "trials", "failed"):
            assert stored[name].values.tobytes() == ds[name].values.astype(stored[name].dtype).tobytes(), name
        record_shares += ds["record_probability"].values.tolist()
        # the weighting by hand: counts 1 and 3
        p, low, high = (ds[name].values for name in ("exceedance_probability", "ci_low", "ci_high"))
        assert float(stored["weighted_exceedance_probability"]) == pytest.approx(0.25 * p[0] + 0.75 * p[1], abs=1e-15)
        assert float(stored["weighted_exceedance_low"]) == pytest.approx(0.25 * low[0] + 0.75 * low[1], abs=1e-15)
        assert float(stored["weighted_exceedance_high"]) == pytest.approx(0.25 * high[0] + 0.75 * high[1], abs=1e-15)
        assert int(stored["feasible"]) == 1 and int(stored["task_done"]) == 1
    assert any(0.0 < p < 1.0 for p in record_shares)  # the threshold splits the records: the comparison has teeth


def test_the_store_is_laid_out_on_the_swept_keys_and_the_sea_states(config, reference):
    assert reference["exceedance_probability"].dims == ("tank.present", "sea")
    assert reference["weighted_exceedance_probability"].dims == ("tank.present",)
    np.testing.assert_array_equal(reference["significant_height"].values, [3.0, 2.5])
    np.testing.assert_array_equal(reference["peak_period"].values, [7.0, 6.5])
    np.testing.assert_array_equal(reference["sea_weight"].values, [0.25, 0.75])
    assert reference.attrs["method"] == "irregular"
    assert reference.attrs["threshold_deg"] == pytest.approx(math.degrees(config.irregular.threshold), rel=1e-14)
    assert "unstable_area" not in reference and "roll_amplitude" not in reference  # no map in an irregular store
    # the trials and failures of each sea state add up to the realizations
    np.testing.assert_array_equal(reference["trials"].values + reference["failed"].values, 2)


def test_scatter_weighting_by_hand_with_stand_in_probabilities():
    weights = (0.25, 0.75)  # counts 1 : 3
    p, low, high = scatter_weighted([0.2, 0.6], [0.1, 0.5], [0.4, 0.8], [10, 10], weights)
    assert p == pytest.approx(0.25 * 0.2 + 0.75 * 0.6, abs=1e-15)
    assert low == pytest.approx(0.25 * 0.1 + 0.75 * 0.5, abs=1e-15)
    assert high == pytest.approx(0.25 * 0.4 + 0.75 * 0.8, abs=1e-15)
    # a sea state with weight and no trial (every realization failed): P unknown, the bound spans its 0 to 1
    p, low, high = scatter_weighted([0.2, 0.0], [0.1, 0.0], [0.4, 1.0], [10, 0], weights)
    assert math.isnan(p) and low == pytest.approx(0.025) and high == pytest.approx(0.1 + 0.75)
    # ... and with no weight it adds nothing
    p, _, _ = scatter_weighted([0.2, 0.9, 0.6], [0.1, 0.0, 0.5], [0.4, 1.0, 0.8], [10, 0, 10], (0.25, 0.0, 0.75))
    assert p == pytest.approx(0.5, abs=1e-15)
    with pytest.raises(ShiprollInputError, match="weights"):
        scatter_weighted([0.2, 0.6], [0.1, 0.5], [0.4, 0.8], [10, 10], (0.5, 0.6))


def test_weights_are_the_counts_over_their_total(folder):
    spec = load_sweep_config(write(folder, "counts.toml", table(seas="[[3.0, 7.0, 1], [2.5, 6.5, 3]]"))).irregular
    assert spec.weights == (0.25, 0.75)
    spec = load_sweep_config(write(folder, "equal.toml", table(seas="[[3.0, 7.0], [2.5, 6.5], [2.0, 6.0]]"))).irregular
    assert spec.weights == pytest.approx((1 / 3, 1 / 3, 1 / 3), rel=1e-15)


def test_a_scatter_table_gives_its_cells_with_counts(folder):
    (folder / "scatter.csv").write_text("# H_s [m] by T_z [s]\nHs/Tz,5.5,6.5\n1.5,0,1\n2.5,3,0\n")
    config = load_sweep_config(write(folder, "scatter.toml", f'spectrum = "ittc"\nscatter = "scatter.csv"\n{TINY}'))
    spec = config.irregular
    assert [(s.spectrum, s.significant_height, s.zero_crossing_period) for s in spec.seas] == [("ittc", 1.5, 6.5),
                                                                                                ("ittc", 2.5, 5.5)]
    assert spec.weights == (0.25, 0.75)
    # Pierson-Moskowitz by T_z is the same spectrum (docs/theory.md eqs. 14.1-14.2)
    pm = load_sweep_config(write(folder, "scatter_pm.toml", f'spectrum = "pm"\nscatter = "scatter.csv"\n{TINY}'))
    assert pm.digest == config.digest


def test_resume_computes_nothing_already_done(config, reference, folder, monkeypatch):
    store = folder / "resumed.zarr"
    sw.run_sweep(config, store)
    task = sw.sweep_tasks(config)[1]
    xr.Dataset({"task_done": (config.keys, np.zeros(1, np.int8))}).to_zarr(
        store, region={"tank.present": slice(1, 2)}, mode="r+", consolidated=False)
    timings = []
    resumed = sw.run_sweep(config, store, resume=True, timings=timings).load()
    assert [i for i, _ in timings] == [task.index]
    for name in reference.variables:
        if reference[name].dtype.kind not in "OTU":
            assert resumed[name].values.tobytes() == reference[name].values.tobytes(), name

    def no_more(*args, **kwargs):
        raise AssertionError("a task already done was computed again")

    monkeypatch.setattr(sw, "evaluate_task", no_more)
    timings = []
    sw.run_sweep(config, store, resume=True, timings=timings)
    assert timings == []


def test_the_digest_covers_the_seas_the_threshold_and_the_seed(folder, config, threshold):
    other = {"seas": table(threshold, seas="[[3.0, 7.0], [2.5, 6.5, 2]]"), "threshold": table(threshold + 0.01),
             "seed": table(threshold, more="seed = 1\n"), "realizations": table(threshold).replace("realizations = 2",
                                                                                                  "realizations = 3")}
    digests = {name: load_sweep_config(write(folder, f"digest_{name}.toml", text)).digest for name, text in other.items()}
    assert config.digest not in digests.values() and len(set(digests.values())) == len(digests)
    with pytest.raises(ShiprollInputError, match="another sweep config"):
        sw.check_store(folder / "reference.zarr", load_sweep_config(folder / "digest_seed.toml"), resume=True)


def test_tasks_pickle_and_give_the_same_bits(config, reference):
    """What a Dask worker receives (the config with its sea states, the task) survives pickling and runs to
    the same numbers."""
    task = sw.sweep_tasks(config)[0]
    again, copy = pickle.loads(pickle.dumps((config, task)))
    assert again.digest == config.digest
    ds = sw.evaluate_task(again, copy)
    stored = reference.isel({"tank.present": 0})
    assert ds["exceedance_probability"].values.tobytes() == stored["exceedance_probability"].values.tobytes()


@pytest.mark.dask
def test_the_same_bits_on_a_local_cluster(config, reference, folder):
    pytest.importorskip("distributed")
    on_cluster = sw.run_sweep(config, folder / "cluster.zarr", workers=1).load()
    for name in reference.variables:
        if reference[name].dtype.kind not in "OTU":
            assert on_cluster[name].values.tobytes() == reference[name].values.tobytes(), name


@pytest.mark.parametrize("irregular, words", [
    (table(more="wind = 3\n"), ["[irregular]", "unknown key 'wind'"]),
    (table().replace('"jonswap"', '"bretschneider"'), ["spectrum", "jonswap, ittc, pm", "'bretschneider'"]),
    (table().replace(f"seas = {SEAS}", "seas = []"), ["seas", "non-empty list"]),
    (table().replace(f"seas = {SEAS}", "seas = [[3.0]]"), ["seas[0]", "[H_s [m], T_p [s]]"]),
    (table().replace(f"seas = {SEAS}", "seas = [[-3.0, 7.0]]"), ["seas[0]", "H_s", "-3.0"]),
    (table().replace(f"seas = {SEAS}", "seas = [[3.0, 7.0, 0]]"), ["seas[0]", "count", "> 0"]),
    (table().replace(f"seas = {SEAS}", "seas = [[3.0, 7.0], [3.0, 7.0]]"), ["seas[1]", "distinct"]),
    (table().replace(f"seas = {SEAS}\n", ""), ["exactly one of seas", "neither"]),
    (table(more='scatter = "s.csv"\n'), ["exactly one of seas", "both"]),
    (table().replace("realizations = 2\n", ""), ["realizations", "received none"]),
    (table().replace("realizations = 2", "realizations = 0"), ["realizations", ">= 1", "0"]),
    (table().replace("duration = 40.0", "duration = -1.0"), ["duration", "> 0"]),
    (table().replace("components = 20", "components = 2.5"), ["components", "integer"]),
    (table().replace("lost_energy = 0.05", "lost_energy = 1.5"), ["lost_energy", "< 1"]),
    (table(threshold_deg=200.0), ["threshold_deg", "< 180"]),
    (table(more="exposure_h = 0.001\n").replace(f"exposure_h = {40.0 / 3600.0!r}\n", ""),
     ["exposure_h", "at least the record"]),
    (table(more="heading_deg = 90\n"), ["heading_deg", "180 (head seas) or 0", "90"]),
    (table(more="seed = -1\n"), ["seed", ">= 0"]),
    (table(more="gamma = 0.5\n"), ["gamma", ">= 1"]),
    (table(more="random_amplitudes = 1\n"), ["random_amplitudes", "true or false"]),
    (table().replace('"jonswap"', '"ittc"') + "gamma = 3.3\n", ["gamma", "only with spectrum"]),
    (table().replace(f"seas = {SEAS}", 'scatter = "missing.csv"').replace('"jonswap"', '"ittc"'),
     ["scatter", "not found"]),
    (table().replace(f"seas = {SEAS}", 'scatter = "missing.csv"'), ["scatter", "ittc", "jonswap"]),
])
def test_bad_irregular_tables_are_one_line_errors(folder, capsys, irregular, words):
    path = write(folder, "bad.toml", irregular)
    code, out, err = run(capsys, "sweep", path, "--out", folder / "bad.zarr")
    one_line_error(code, out, err, str(path), *words)
    assert not (folder / "bad.zarr").exists()


@pytest.mark.parametrize("text, words", [
    ('preset = "trawler"\n[map]\nmethod = "irregular"\n[sweep]\n"tank.present" = [0, 1]\n', ["[irregular]", "none"]),
    ('preset = "trawler"\n[sweep]\n"tank.present" = [0, 1]\n[irregular]\n' + table(), ["[irregular]", "method"]),
    ('preset = "trawler"\n[map]\nmethod = "irregular"\n[grid]\nfrequency_ratio = "1.8:2.6:3"\n[sweep]\n'
     '"tank.present" = [0, 1]\n[irregular]\n' + table(), ["[grid]", "irregular"]),
    ('model = "roll.toml"\n[map]\nmethod = "irregular"\n[sweep]\n"ship.gm" = [0.5]\n[irregular]\n' + table(),
     ["method", "hull kind", "exact restoring", "roll-mathieu"]),
])
def test_irregular_needs_its_table_its_method_and_a_hull_with_the_exact_restoring(folder, capsys, text, words):
    (folder / "roll.toml").write_text(ROLL_MODEL)
    path = folder / "bad_method.toml"
    path.write_text(text)
    code, out, err = run(capsys, "sweep", path, "--out", folder / "bad.zarr")
    one_line_error(code, out, err, str(path), *words)


def test_the_command_prints_the_weighted_probability(config, folder, capsys):
    import json

    code, out, err = run(capsys, "sweep", config.path, "--out", folder / "cli.zarr", "--json")
    assert code == 0, err
    summary = json.loads(out)
    stored = sw.open_sweep(folder / "cli.zarr")
    assert summary["weighted_exceedance_probability"] == stored["weighted_exceedance_probability"].values.tolist()
    assert summary["threshold_deg"] == pytest.approx(math.degrees(config.irregular.threshold))
    best = summary["smallest_exceedance_probability"]
    assert best["weighted_exceedance_probability"] == min(summary["weighted_exceedance_probability"])


def test_a_sea_beyond_the_breaking_limit_is_refused(folder, capsys):
    # H_s 3 m at T_p 4.5 s: H_s / lambda_p = 2 pi H_s / (g T_p^2) = 0.0949, beyond DNV-RP-C205's 1/15 at T_p <= 8 s
    path = write(folder, "breaking.toml", table(seas="[[3.0, 7.0], [3.0, 4.5]]").replace('"jonswap"', '"pm"'))
    code, out, err = run(capsys, "sweep", path, "--out", folder / "breaking.zarr")
    one_line_error(code, out, err, str(path), "seas[1]", "breaking limit", "0.0667", "0.0949")
    with pytest.raises(ShiprollInputError, match="breaking limit"):
        sw.run_sweep(load_sweep_config(path), folder / "breaking.zarr")
    assert not (folder / "breaking.zarr").exists()


def test_an_irregular_sweep_of_laws_stores_the_pumps_numbers_over_the_records(folder):
    """`"controller.law"` in an irregular sweep: an active task's pump numbers are those of its irregular study's
    records (every sea state), a passive task's NaN."""
    from shiproll.studies.pump import pump_over_cells

    config = load_sweep_config(write(folder, "laws.toml", table(), sweep='"controller.law" = ["passive", "lyapunov"]'))
    store = sw.run_sweep(config, folder / "laws.zarr").load()
    passive, active = (store.sel({"controller.law": law}) for law in ("passive", "lyapunov"))
    assert np.isnan(float(passive["largest_pump_power"])) and np.isnan(float(passive["mean_pump_energy_per_hour"]))
    task = next(t for t in sw.sweep_tasks(config) if dict(t.values)["controller.law"] == "lyapunov")
    model_file, model, _, _ = sw.task_model(config, task)
    ds = irregular_study({"design": model}, list(config.irregular.seas), [model_file.encounter.froude_number],
                         math.pi, sw.irregular_settings(config), run=model_file.run).isel(tank=0, froude_number=0)
    over = pump_over_cells(ds)
    assert float(active["largest_pump_power"]) == over["pump_power_max"] > 0
    assert float(active["mean_pump_energy_per_hour"]) == over["pump_energy_per_hour"]
    assert float(active["mean_pump_saturated_fraction"]) == over["pump_saturated_fraction"]
