"""Design sweeps (``shiproll.studies.sweep``): the product and its labels, a task against the plain map
of the same design built by hand, GM through KG, infeasible designs, the store's completion markers
and resume, determinism across worker counts and worker loss on a real LocalCluster, bad input."""

import math
import os
import re
import signal
import socket
import threading
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from shiproll import __version__
from shiproll.descriptions.coupled import load_model_file
from shiproll.descriptions.presets import COUPLED, preset_path
from shiproll.descriptions.sweep import load_sweep_config
from shiproll.errors import ShiprollInputError
from shiproll.models.hydrostatics import hydrostatics
from shiproll.studies import sweep as sw
from shiproll.studies.coupled import resolve_model, stability_map
from shiproll.studies.coupled_design import with_tank_design
from shiproll.studies.hydrodynamics import precomputed_trawler

SMALL_RUN = """
[grid]
frequency_ratio = "{ratios}"
wave_amplitude = "{amplitudes}"
[simulation]
periods = {periods}
steps_per_period = 32
record_periods = 5
"""


def write_config(folder: Path, sweep: str, name: str = "sweep.toml", periods: int = 40, head: str = 'preset = "trawler"',
                 ratios: str = "1.8:2.6:4", amplitudes: str = "0.2:1.0:3"):
    path = folder / name
    path.write_text(f"{head}\n[sweep]\n{sweep}\n{SMALL_RUN.format(periods=periods, ratios=ratios, amplitudes=amplitudes)}")
    return path


TUNING_GM = '"tank.tuning" = [0.9, 1.1]\n"ship.gm" = [0.33, 0.37]'


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    return tmp_path_factory.mktemp("sweep")


@pytest.fixture(scope="module")
def config(folder):
    return load_sweep_config(write_config(folder, TUNING_GM))


@pytest.fixture(scope="module")
def reference(config, folder):
    """An uninterrupted in-process sweep of ``config``, loaded."""
    return sw.run_sweep(config, folder / "reference.zarr").load()


def identical(a: xr.Dataset, b: xr.Dataset):
    """Every variable and coordinate of the two stores equal bit for bit (NaNs included)."""
    assert set(a.variables) == set(b.variables)
    for name in a.variables:
        assert a[name].dtype == b[name].dtype, name
        if a[name].dtype.kind in "OTU":  # strings (infeasible_reason): their bytes are pointers, compare the text
            assert a[name].values.tolist() == b[name].values.tolist(), name
        else:
            assert a[name].values.tobytes() == b[name].values.tobytes(), name


def free_address() -> str:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return f"tcp://127.0.0.1:{s.getsockname()[1]}"


# ------------------------------------------------------------------------------------------ tasks

def test_tasks_are_the_cartesian_product_in_order(folder):
    config = load_sweep_config(write_config(folder, '"waves.froude_number" = [0.2, 0.3]\n"tank.damping" = [0.1, 0.2, 0.3]',
                                            "product.toml"))
    tasks = sw.sweep_tasks(config)
    assert [t.index for t in tasks] == list(range(6))
    assert [t.position for t in tasks] == [(i, j) for i in range(2) for j in range(3)]  # last key fastest
    assert tasks[4].values == (("waves.froude_number", 0.3), ("tank.damping", 0.2))
    assert tasks[4].label == "waves.froude_number = 0.3, tank.damping = 0.2"


def test_store_is_labelled_by_the_swept_values(reference, config):
    assert reference["roll_amplitude"].dims == ("tank.tuning", "ship.gm", "wave_amplitude", "frequency_ratio")
    assert reference["unstable_area"].dims == ("tank.tuning", "ship.gm")
    np.testing.assert_array_equal(reference["tank.tuning"], [0.9, 1.1])
    np.testing.assert_array_equal(reference["ship.gm"], [0.33, 0.37])
    np.testing.assert_array_equal(reference["frequency_ratio"], np.linspace(1.8, 2.6, 4))
    np.testing.assert_array_equal(reference["task_index"], [[0, 1], [2, 3]])
    assert (reference["task_done"] == 1).all() and (reference["feasible"] == 1).all()
    assert reference.attrs["sweep_config_digest"] == config.digest and reference.attrs["shiproll_store"] == sw.STORE_KIND
    assert reference.attrs["sweep_config"] == config.text and "KG = KM - GM" in reference.attrs["gm_convention"]
    # the tank's tuning is against each task's own w4 (it moves with GM)
    np.testing.assert_allclose(reference["tank_tuning_ratio"], [[0.9, 0.9], [1.1, 1.1]], rtol=1e-6)
    assert reference["natural_frequency"].values[0, 0] < reference["natural_frequency"].values[0, 1]


def test_gm_is_reached_by_kg(reference):
    """The calm GM of each task's loading, recomputed from the hull at its stored KG, is the asked one."""
    loading = load_model_file(preset_path("trawler", COUPLED)).ship.ship.loading
    for j, gm in enumerate((0.33, 0.37)):
        kg = float(reference["kg"].values[0, j])
        statics = hydrostatics(loading.offsets, kg, loading.draft, loading.displacement, loading.density, loading.trim)
        assert abs(statics["gm"] - gm) < 1e-9 and abs(reference["gm"].values[0, j] - gm) < 1e-9
    # lower GM, higher G: by the GM change exactly (KM does not move with KG)
    assert math.isclose(reference["kg"].values[0, 0] - reference["kg"].values[0, 1], 0.04, abs_tol=1e-9)


def test_task_equals_the_plain_map_of_the_same_design(reference, folder, config):
    """Task (tuning 1.1, GM 0.33) against the map of a model file edited by hand to that design: KG
    in the hull file, the tank's duct height above G moved by the KG change, the tank retuned."""
    base = load_model_file(preset_path("trawler", COUPLED))
    loading = base.ship.ship.loading
    statics = hydrostatics(loading.offsets, loading.kg, loading.draft, loading.displacement, loading.density, loading.trim)
    kg = float(loading.kg + (statics["gm"] - 0.33))
    lz = float(base.tank.lz - (kg - loading.kg))
    model_text = preset_path("trawler", COUPLED).read_text()
    hull_text = (preset_path("trawler", COUPLED).parent / "trawler_hull.toml").read_text()
    hand = folder / "hand"
    hand.mkdir()
    (hand / "trawler_hull.toml").write_text(hull_text.replace("kg = 2.7178", f"kg = {kg!r}"))
    (hand / "model.toml").write_text(model_text.replace("duct_height_above_roll_axis = -0.5178",
                                                        f"duct_height_above_roll_axis = {lz!r}"))
    model = load_model_file(hand / "model.toml")
    assert model.ship.ship.loading.kg == kg
    designed = with_tank_design(model, tuning_ratio=1.1)
    runnable = resolve_model(designed, table=precomputed_trawler())
    ratios, amplitudes = np.linspace(1.8, 2.6, 4), np.linspace(0.2, 1.0, 3)
    plain = stability_map(runnable, ratios, amplitudes, 0.3, math.pi, run=config.base_model().run)
    task = reference.isel({"tank.tuning": 1, "ship.gm": 0})
    for name in ("roll_amplitude", "heave_amplitude", "pitch_amplitude", "tank_amplitude", "state", "event_time"):
        np.testing.assert_array_equal(task[name].values, plain[name].values, err_msg=name)
    assert task["unstable_area"].item() == plain.attrs["unstable_area"]
    assert np.isfinite(plain["roll_amplitude"].values).all() and (plain["roll_amplitude"].values > 0).all()


def test_evaluate_task_holds_the_map_variables(config, reference):
    ds = sw.evaluate_task(config, sw.sweep_tasks(config)[3])
    plain_names = {"roll_amplitude", "heave_amplitude", "pitch_amplitude", "tank_amplitude", "previous_roll_amplitude",
                   "state", "event_time", "tank_beyond_model"}
    assert plain_names <= set(ds.data_vars)
    assert "outside_fit_box" not in ds  # the exact restoring (the default) has no fit box and {"feasible", "unstable_area"} <= set(ds.data_vars)
    for name in ds.data_vars:  # the store's template has every one, same dtype
        assert reference[name].dtype == ds[name].dtype, name


def test_point_blocks_and_threads_change_nothing(config, reference, monkeypatch):
    """A map cut into blocks of 5 points, its kernels on one numba thread: the same bits as the store's."""
    import functools

    import numba

    from shiproll.studies import coupled

    monkeypatch.setattr(coupled, "in_blocks", functools.partial(coupled.in_blocks, block=5))
    threads = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        ds = sw.evaluate_task(config, sw.sweep_tasks(config)[1])
    finally:
        numba.set_num_threads(threads)
    task = reference.isel({"tank.tuning": 0, "ship.gm": 1})
    for name in ds.data_vars:
        assert ds[name].values.tobytes() == task[name].values.tobytes(), name


def test_infeasible_design_is_recorded_not_raised(folder):
    config = load_sweep_config(write_config(folder, '"tank.tuning" = [1.0, 2.5]', "infeasible.toml"))
    ds = sw.run_sweep(config, folder / "infeasible.zarr").load()
    np.testing.assert_array_equal(ds["feasible"], [1, 0])
    np.testing.assert_array_equal(ds["task_done"], [1, 1])
    assert np.isnan(ds["roll_amplitude"].values[1]).all() and (ds["state"].values[1] == -1).all()
    assert np.isnan(ds["unstable_area"].values[1]) and np.isfinite(ds["unstable_area"].values[0])
    reason = ds["infeasible_reason"].values.tolist()
    assert reason[0] == "" and "duct" in reason[1] and "\n" not in reason[1]
    assert sw.evaluate_task(config, sw.sweep_tasks(config)[1])["infeasible_reason"].item() == reason[1]
    assert ds["froude_number"].values.tolist() == [0.3, 0.3]


def test_a_map_out_of_the_models_reach_is_recorded_not_raised(folder):
    """GM 0.9 m raises w4 so that the grid's w_e leaves the hydrodynamic table: that task is recorded
    (feasible 0, with the reason) and the sweep completes."""
    config = load_sweep_config(write_config(folder, '"ship.gm" = [0.37, 0.9]', "reach.toml"))
    ds = sw.run_sweep(config, folder / "reach.zarr").load()
    np.testing.assert_array_equal(ds["feasible"], [1, 0])
    np.testing.assert_array_equal(ds["task_done"], [1, 1])
    assert "hydrodynamic table" in ds["infeasible_reason"].values[1] and ds["infeasible_reason"].values[0] == ""


def test_time_domain_sweep_with_and_without_the_tank(folder):
    """"tank.present" = [0, 1] in the time domain: the no-tank maps have no tank flag of their own (not
    computed, -1), the tank's maps have theirs, and the tank leaves no more unstable area than no tank."""
    config = load_sweep_config(write_config(folder, '"tank.present" = [0, 1]', "present.toml"))
    ds = sw.run_sweep(config, folder / "present.zarr").load()
    np.testing.assert_array_equal(ds["feasible"], [1, 1])
    assert (ds["tank_beyond_model"].values[0] == -1).all() and (ds["tank_beyond_model"].values[1] >= 0).all()
    assert float(ds["unstable_area"][1]) <= float(ds["unstable_area"][0])


def test_unstable_areas_for_a_design_search(config, reference):
    tasks = [sw.SweepTask(0, (), (("tank.tuning", 1.1), ("ship.gm", 0.33))),
             sw.SweepTask(1, (), (("tank.tuning", 2.5), ("ship.gm", 0.37)))]
    areas = sw.sweep_unstable_areas(config, tasks)
    assert areas["unstable_area"].values[0] == reference["unstable_area"].values[1, 0]
    assert areas["feasible"].values.tolist() == [1, 0] and np.isnan(areas["unstable_area"].values[1])
    assert areas["infeasible_reason"].values[0] == "" and "duct" in areas["infeasible_reason"].values[1]
    np.testing.assert_array_equal(areas["tank.tuning"], [1.1, 2.5])


# ------------------------------------------------------------------------------------------ store

def test_partly_written_region_is_recomputed(config, reference, folder):
    """A region whose marker is missing (data written, marker not) is computed again on resume."""
    store = folder / "partial.zarr"
    sw.run_sweep(config, store)
    task = sw.sweep_tasks(config)[2]
    broken = sw.evaluate_task(config, task)
    broken["roll_amplitude"][:] = 99.0
    sw.write_task(store, config, task, broken)
    xr.Dataset({"task_done": (config.keys, np.zeros((1, 1), np.int8))}).to_zarr(
        store, region={"tank.tuning": slice(1, 2), "ship.gm": slice(0, 1)}, mode="r+", consolidated=False)
    assert sw.done_tasks(store).sum() == 3
    timings = []
    resumed = sw.run_sweep(config, store, resume=True, timings=timings).load()
    assert [i for i, _ in timings] == [2]
    identical(resumed, reference)


def test_a_crash_while_a_region_is_written_loses_that_task_only(config, reference, folder, monkeypatch):
    """The writes of the third task fail halfway through its region (half its variables written, as a
    process killed there would leave it): its marker is not there, the two before stand, and resume
    computes the third and the fourth and gives the uninterrupted store."""
    real = xr.Dataset.to_zarr
    region_writes = []

    def crashing(self, *args, **kwargs):
        if "region" in kwargs and sw.DONE not in self.data_vars:
            region_writes.append(1)
            if len(region_writes) == 3:
                real(self[list(self.data_vars)[: len(self.data_vars) // 2]], *args, **kwargs)
                raise OSError("no space left on device (made to fail here)")
        return real(self, *args, **kwargs)

    store = folder / "crashed.zarr"
    monkeypatch.setattr(xr.Dataset, "to_zarr", crashing)
    with pytest.raises(OSError, match="made to fail"):
        sw.run_sweep(config, store)
    monkeypatch.undo()
    np.testing.assert_array_equal(sw.done_tasks(store), [[True, True], [False, False]])
    timings = []
    resumed = sw.run_sweep(config, store, resume=True, timings=timings).load()
    assert sorted(i for i, _ in timings) == [2, 3]
    identical(resumed, reference)


def test_resume_is_refused_on_a_changed_config(config, reference, folder):
    changed = load_sweep_config(write_config(folder, TUNING_GM.replace("0.37", "0.38"), "changed.toml"))
    with pytest.raises(ShiprollInputError, match="another sweep config") as info:
        sw.run_sweep(changed, folder / "reference.zarr", resume=True)
    assert "\n" not in str(info.value)
    # the same config with other comments and layout is the same sweep
    same = folder / "same.toml"
    same.write_text("# a comment\n" + config.text.replace("\n[grid]", "\n\n[grid]"))
    assert load_sweep_config(same).digest == config.digest


def test_the_digest_covers_the_hydrodynamic_tables_bytes(folder):
    """A model naming its own NetCDF table: the same bytes the same sweep, a changed coefficient another."""
    model = folder / "own_table.toml"
    model.write_text(preset_path("trawler", COUPLED).read_text().replace(
        "pitch_radius_of_gyration = 5.25", 'pitch_radius_of_gyration = 5.25\nhydrodynamics = "own_table.nc"'))
    (folder / "trawler_hull.toml").write_text((preset_path("trawler", COUPLED).parent / "trawler_hull.toml").read_text())
    (folder / "trawler_tank.toml").write_text((preset_path("trawler", COUPLED).parent / "trawler_tank.toml").read_text())
    table = precomputed_trawler().load()
    table.to_netcdf(folder / "own_table.nc")
    config = write_config(folder, '"ship.gm" = [0.37]', "own_table_sweep.toml", head='model = "own_table.toml"')
    first = load_sweep_config(config).digest
    table.to_netcdf(folder / "own_table.nc")
    assert load_sweep_config(config).digest == first
    name = next(n for n in table.data_vars if table[n].dtype.kind == "f")
    table[name] = table[name] * 1.01
    table.to_netcdf(folder / "own_table.nc")
    assert load_sweep_config(config).digest != first


def test_the_digest_covers_the_method_the_keys_order_and_the_hull_text(folder):
    """Each would give another store: Floquet maps hold other variables than time-domain ones; the
    swept keys in the other order number the tasks and lay out the store's dimensions otherwise; a
    hull file edited beside its model (the model file's own text unchanged) changes every map."""
    own = folder / "digest"
    own.mkdir()
    data = preset_path("trawler", COUPLED).parent
    for name in ("trawler_model.toml", "trawler_hull.toml", "trawler_tank.toml"):
        (own / name).write_text((data / name).read_text())
    head = 'model = "trawler_model.toml"'
    keys = '"tank.tuning" = [0.9, 1.1]\n"waves.froude_number" = [0.2, 0.3]'
    swapped = '"waves.froude_number" = [0.2, 0.3]\n"tank.tuning" = [0.9, 1.1]'
    first = load_sweep_config(write_config(own, keys, "a.toml", head=head))
    floquet = own / "floquet.toml"
    floquet.write_text(first.text + '[map]\nmethod = "floquet"\n')
    assert load_sweep_config(floquet).method == "floquet"
    assert load_sweep_config(floquet).digest != first.digest
    assert load_sweep_config(write_config(own, swapped, "b.toml", head=head)).digest != first.digest
    hull = own / "trawler_hull.toml"
    text = hull.read_text()
    assert text.count("kg = 2.7178") == 1
    hull.write_text(text.replace("kg = 2.7178", "kg = 2.7"))
    moved = load_sweep_config(write_config(own, keys, "c.toml", head=head))
    assert moved.model_data == first.model_data and moved.digest != first.digest
    hull.write_text(text)
    assert load_sweep_config(write_config(own, keys, "d.toml", head=head)).digest == first.digest


def test_resume_is_refused_by_another_shiproll_version(config, reference, folder, monkeypatch):
    monkeypatch.setattr(sw, "__version__", "99.0")
    with pytest.raises(ShiprollInputError, match=f"written by shiproll {re.escape(__version__)}, this is 99.0") as info:
        sw.run_sweep(config, folder / "reference.zarr", resume=True)
    assert "\n" not in str(info.value)


def test_the_store_records_the_library_versions_and_a_resume_on_others_warns(config, reference, folder, monkeypatch):
    """The bits of the maps depend on numpy, scipy, numba: the store records them, and a resume with
    other versions says that its maps may differ in their last bits from the stored ones."""
    import importlib.metadata
    import json

    from shiproll.errors import ShiprollWarning

    recorded = json.loads(reference.attrs["library_versions"])
    for name in ("numpy", "scipy", "numba", "zarr"):
        assert recorded[name] == importlib.metadata.version(name)
    other = json.dumps({**json.loads(sw.library_versions()), "numpy": "1.0.0"})
    monkeypatch.setattr(sw, "library_versions", lambda: other)
    with pytest.warns(ShiprollWarning, match=r"other library versions \(numpy .* -> 1\.0\.0\)"):
        sw.run_sweep(config, folder / "reference.zarr", resume=True)


def test_existing_or_foreign_store(config, reference, folder):
    with pytest.raises(ShiprollInputError, match="--resume"):
        sw.run_sweep(config, folder / "reference.zarr")
    foreign = folder / "foreign.zarr"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("not a store")
    with pytest.raises(ShiprollInputError, match="not a shiproll sweep store"):
        sw.run_sweep(config, foreign, resume=True)
    other = folder / "other.zarr"
    xr.Dataset({"x": ("t", [1.0])}).to_zarr(other, consolidated=False)
    with pytest.raises(ShiprollInputError, match="not a shiproll sweep store"):
        sw.run_sweep(config, other, resume=True)


# ------------------------------------------------------------------------------------------ bad input

@pytest.mark.parametrize("sweep, words", [
    ('"tank.tunin" = [1.0]', ["'tank.tunin'", "unknown key", "tank.tuning"]),
    ('"tank.tuning" = []', ["'tank.tuning'", "non-empty list"]),
    ('"ship.gm" = [0.3, 0.3]', ["'ship.gm'", "distinct"]),
    ('"ship.gm" = [-0.3]', ["'ship.gm'", "> 0 m", "-0.3"]),
    ('"tank.mass_ratio" = [3]', ["'tank.mass_ratio'", "between 0 and 1"]),
    ('"ship.roll_radius_of_gyration" = [-0.1]', ["'ship.roll_radius_of_gyration'", "-0.1"]),
    ('"ship.gm" = ["0.3"]', ["'ship.gm'", "finite numbers"]),
    ("tank.tuning = [1.0]", ["quote the dotted key", "tank.tuning"]),
    ('"waves.amplitude" = [0.2, 1.0]', ["'waves.amplitude'", "tank.tuning"]),  # the map's grid is [grid]
    ('"simulation.duration" = [100.0, 200.0]', ["'simulation.duration'"]),
    ("", ["[sweep]", "expected a table"]),
])
def test_bad_sweep_tables(folder, sweep, words):
    path = write_config(folder, sweep, "bad.toml")
    with pytest.raises(ShiprollInputError) as info:
        load_sweep_config(path)
    message = str(info.value)
    assert "\n" not in message and str(path) in message and all(w in message for w in words), message


def test_bad_config_sources(folder):
    for head, words in (('preset = "trawler"\nmodel = "x.toml"', ["exactly one of"]),
                        ('model = "missing.toml"', ["missing.toml", "not found"]),
                        ('preset = "trawler"\nworkers = 2', ["'workers'", "unknown key"])):
        with pytest.raises(ShiprollInputError) as info:
            load_sweep_config(write_config(folder, '"ship.gm" = [0.3]', "src.toml", head=head))
        assert all(w in str(info.value) for w in words), str(info.value)


def test_a_model_without_tank_has_no_tank_keys(folder):
    (folder / "bare.toml").write_text(preset_path("trawler", COUPLED).read_text().replace(
        'kind = "heave-roll-pitch-tank"', 'kind = "heave-roll-pitch"').split("[tank]")[0]
        + "[waves]\nfroude_number = 0.3\n")
    (folder / "trawler_hull.toml").write_text((preset_path("trawler", COUPLED).parent / "trawler_hull.toml").read_text())
    with pytest.raises(ShiprollInputError, match="the model has no tank"):
        load_sweep_config(write_config(folder, '"tank.tuning" = [1.0]', "bare_sweep.toml", head='model = "bare.toml"'))


def test_scheduler_addresses_dask_reads_are_accepted():
    """The addresses the check lets through are the ones Dask's own parser reads (checked against it
    where Dask is installed); the others, Dask's Client would fail on."""
    good = ("tcp://10.0.0.1:8786", "tls://scheduler.example.org:8786", "tcp://[::1]:8786", "ws://node-3:1")
    for address in good:
        sw.check_scheduler_address(address)
    bad = ("10.0.0.1:8786", "tcp://10.0.0.1", "tcp://10.0.0.1:0", "udp://10.0.0.1:8786", "TCP://10.0.0.1:8786",
           "tcp://10.0.0.1:8786/", "tcp://10.0.0.1:8786?", "tcp://10.0.0.1:8786#", "tcp://user:pw@10.0.0.1:8786",
           "tcp://[::1:8786", "tcp://10.0.0.1:65536", 8786)
    for address in bad:
        with pytest.raises(ShiprollInputError, match="--scheduler: expected an address PROTOCOL://HOST:PORT"):
            sw.check_scheduler_address(address)
    addressing = pytest.importorskip("distributed.comm.addressing")
    for address in good:
        scheme, location = addressing.parse_address(address)
        host, port = addressing.parse_host_port(location)
        assert scheme in sw.SCHEDULER_PROTOCOLS and host and 0 < port <= 65535


def test_bad_executor_arguments(config, folder):
    for kwargs, words in (({"workers": 0}, "--workers"), ({"workers": 2, "scheduler": "tcp://x:1"}, "both"),
                          ({"scheduler": "localhost"}, "PROTOCOL://HOST:PORT"), ({"connect_timeout": 60}, "<= 30")):
        with pytest.raises(ShiprollInputError, match=words):
            sw.run_sweep(config, folder / "never.zarr", **kwargs)
        assert not (folder / "never.zarr").exists()


# ------------------------------------------------------------------------------------------ Dask



@pytest.fixture(scope="module")
def cluster():
    pytest.importorskip("distributed")
    import logging

    from distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0",
                      silence_logs=logging.ERROR) as local:
        yield local


@pytest.mark.dask
def test_same_bits_whatever_the_worker_count(config, reference, folder, cluster):
    on_cluster = sw.run_sweep(config, folder / "cluster.zarr", scheduler=cluster.scheduler_address).load()
    identical(on_cluster, reference)


@pytest.mark.dask
def test_a_local_cluster_from_workers(config, reference, folder):
    pytest.importorskip("distributed")
    timings = []
    two = sw.run_sweep(config, folder / "workers.zarr", workers=2, timings=timings).load()
    identical(two, reference)
    assert sorted(i for i, _ in timings) == [0, 1, 2, 3]
    import dask

    assert dask.config.get("scheduler", None) is None  # the sweep's client leaves no default scheduler behind


@pytest.mark.dask
def test_worker_loss_is_retried(folder, cluster):
    """A worker process killed (SIGKILL) while it runs a task: the task runs again elsewhere, the
    sweep completes, the results are those of an uninterrupted run."""
    from distributed import Client

    config = load_sweep_config(write_config(folder, TUNING_GM, "long.toml", periods=400))
    expected = sw.run_sweep(config, folder / "long_reference.zarr").load()
    killed = []

    def kill_a_busy_worker():
        with Client(cluster.scheduler_address, timeout=10, set_as_default=False) as client:
            pids = client.run(os.getpid)
            deadline = time.monotonic() + 60
            while time.monotonic() < deadline:
                busy = [w for w, keys in client.processing().items() if keys]
                if busy:
                    time.sleep(0.3)  # inside the task, past its start
                    os.kill(pids[busy[0]], signal.SIGKILL)
                    killed.append(busy[0])
                    return
                time.sleep(0.05)

    killer = threading.Thread(target=kill_a_busy_worker)
    killer.start()
    timings = []
    result = sw.run_sweep(config, folder / "long_cluster.zarr", scheduler=cluster.scheduler_address,
                          timings=timings).load()
    killer.join()
    assert killed, "no worker was busy to kill"
    assert sorted(i for i, _ in timings) == [0, 1, 2, 3]  # each task written once, the lost one after its rerun
    identical(result, expected)


@pytest.mark.dask
def test_a_scheduler_that_does_not_answer(config, folder):
    pytest.importorskip("distributed")
    store = folder / "nobody.zarr"
    start = time.monotonic()
    with pytest.raises(ShiprollInputError, match="no Dask scheduler answered") as info:
        sw.run_sweep(config, store, scheduler=free_address(), connect_timeout=2)
    assert time.monotonic() - start < 30 and "\n" not in str(info.value)
    assert not store.exists() and not list(folder.glob(".nobody.zarr*"))


def test_floquet_sweep(folder):
    config = load_sweep_config(write_config(folder, '"waves.froude_number" = [0.2, 0.3]\n[map]\nmethod = "floquet"',
                                            "floquet.toml"))
    ds = sw.run_sweep(config, folder / "floquet.zarr").load()
    assert {"largest_multiplier", "state", "heave_amplitude", "pitch_amplitude"} <= set(ds.data_vars)
    assert "roll_amplitude" not in ds and ds.attrs["method"] == "floquet"
    np.testing.assert_array_equal(ds["froude_number"], [0.2, 0.3])
    assert np.isfinite(ds["largest_multiplier"].values).all()
    # the growth rate of each cell from its multiplier, and the task's mean of it, by hand
    w_e = ds["frequency_ratio"].values * ds["natural_frequency"].values[:, None, None]
    np.testing.assert_allclose(ds["growth_rate"].values, w_e * np.log(ds["largest_multiplier"].values) / (2 * math.pi),
                               rtol=1e-12)
    np.testing.assert_allclose(ds["mean_growth_rate"].values, ds["growth_rate"].values.mean(axis=(1, 2)), rtol=1e-12)
    np.testing.assert_array_equal(ds["largest_growth_rate"].values, ds["growth_rate"].values.max(axis=(1, 2)))
    assert ds["growth_rate"].attrs["units"] == "1/s"


def test_time_domain_sweep_has_no_growth_rate(reference):
    assert "growth_rate" not in reference and np.isnan(reference["mean_growth_rate"].values).all()
    assert np.isnan(reference["largest_growth_rate"].values).all()


ROLL_MODEL = """[model]
kind = "roll-mathieu"
[ship]
natural_frequency = 0.8
damping_ratio = 0.05
gm = 0.5
gm_variation_per_amplitude = 0.2
displacement = 2.0e5
c3 = -1.0
[waves]
froude_number = 0.2
"""


def test_roll_model_gm_keeps_the_roll_inertia(folder):
    """Roll alone: GM from 0.5 to 2.0 m with the inertia kept, so w4 doubles (w4^2 = Delta g GM / I)."""
    (folder / "roll.toml").write_text(ROLL_MODEL)
    config = load_sweep_config(write_config(folder, '"ship.gm" = [0.5, 2.0]\n"ship.damping_ratio" = [0.05, 0.1]',
                                            "roll_sweep.toml", head='model = "roll.toml"'))
    ds = sw.run_sweep(config, folder / "roll.zarr").load()
    w4 = ds["natural_frequency"].values
    np.testing.assert_allclose(w4[1] / w4[0], [2.0, 2.0], rtol=1e-12)
    np.testing.assert_allclose(ds["gm"].values, [[0.5, 0.5], [2.0, 2.0]], rtol=1e-12)
    assert np.isnan(ds["kg"].values).all() and "tank_beyond_model" not in ds and "outside_fit_box" not in ds
    # more damping, no larger an unstable area (same GM); smaller where there is one
    area = ds["unstable_area"].values
    assert (area[:, 1] <= area[:, 0]).all() and area[0, 0] > 0 and area[0, 1] < area[0, 0]


def test_a_swept_capsize_angle_reaches_each_task(folder):
    """simulation.capsize_angle_deg swept: the tasks share their ship otherwise, and each must capsize
    at its own angle. A steady parametric roll of more than 20 deg (but under 40 deg) at a 40 deg
    capsize angle is a capsize at 20 deg; nothing capsizes at 40 deg that does not at 20 deg."""
    (folder / "roll_capsize.toml").write_text(ROLL_MODEL + "[simulation]\ncapsize_angle_deg = 30.0\n")
    config = load_sweep_config(write_config(folder, '"simulation.capsize_angle_deg" = [20.0, 40.0]', "capsize_sweep.toml",
                                            head='model = "roll_capsize.toml"'))
    ds = sw.run_sweep(config, folder / "capsize.zarr").load()
    state, roll = ds["state"].values, np.degrees(ds["roll_amplitude"].values)
    past_20 = (state[1] == 1) & (roll[1] > 20.0)
    assert past_20.any() and (roll[1][past_20] < 40.0).all()
    assert (state[0][past_20] == 2).all()
    assert not ((state[1] == 2) & (state[0] != 2)).any()


def test_roll_model_gm_applies_after_the_natural_frequency_whatever_the_order(folder):
    """ship.gm and ship.natural_frequency swept together: the same physics in either order of the
    [sweep] keys (GM rescales the natural frequency the other key sets, keeping the inertia)."""
    (folder / "roll.toml").write_text(ROLL_MODEL)
    ordered = []
    for sweep in ('"ship.natural_frequency" = [0.8]\n"ship.gm" = [2.0]', '"ship.gm" = [2.0]\n"ship.natural_frequency" = [0.8]'):
        config = load_sweep_config(write_config(folder, sweep, "order.toml", head='model = "roll.toml"'))
        ordered.append(config.model_with(dict(sw.sweep_tasks(config)[0].values)))
    assert ordered[0] == ordered[1]


# --- an active tank (issue 19 item 3): the controller's law and pump as sweep keys ---------------------------------

# in the bare ship's parametric band, where the Lyapunov law works the pump (at the integrator's own steps: the
# controller samples every 0.1 s)
ACTIVE_SWEEP = """preset = "trawler"
[sweep]
"controller.law" = ["passive", "lyapunov"]
"controller.max_power" = [1500.0, 4000.0]
[grid]
frequency_ratio = "2.2:2.4:2"
wave_amplitude = "0.7:0.9:2"
[simulation]
periods = 60
record_periods = 20
"""


def test_a_sweep_of_laws_and_pump_limits_stores_the_pump(folder):
    path = folder / "active.toml"
    path.write_text(ACTIVE_SWEEP)
    ds = sw.run_sweep(load_sweep_config(path), folder / "active.zarr")
    assert list(ds["controller.law"].values) == ["passive", "lyapunov"]
    for name in ("pump_power_max", "pump_pressure_max", "pump_flow_max", "pump_energy_per_hour",
                 "pump_saturated_fraction"):
        assert ds[name].dims == ("controller.law", "controller.max_power", "wave_amplitude", "frequency_ratio")
    passive, active = ds.sel({"controller.law": "passive"}), ds.sel({"controller.law": "lyapunov"})
    # a passive tank has no pump: NaN in its map and its task numbers
    assert np.isnan(passive["pump_power_max"].values).all() and np.isnan(passive["largest_pump_power"].values).all()
    power = active["largest_pump_power"].values
    assert np.all(power <= np.array([1500.0, 4000.0]) * (1 + 1e-9))
    # the law stops the roll from the initial heel: the pump works hardest at the start (its whole-run peak), where
    # the higher limit lets it work harder: each task has its own limit
    peak = active["pump_power_peak"].max(dim=("wave_amplitude", "frequency_ratio")).values
    assert np.all(peak <= np.array([1500.0, 4000.0]) * (1 + 1e-9)) and peak[1] > 1500.0
    # the task's numbers are its map's stable and unstable cells, recomputed from the store
    for k in range(2):
        cell = active.isel({"controller.max_power": k})
        steady = np.isin(cell["state"].values, (0, 1))
        assert power[k] == pytest.approx(cell["pump_power_max"].values[steady].max(), rel=1e-12)
        assert float(cell["mean_pump_energy_per_hour"]) == pytest.approx(
            cell["pump_energy_per_hour"].values[steady].mean(), rel=1e-12)
    assert np.all(active["feasible"].values == 1)


@pytest.mark.parametrize("sweep, extra, words", [
    ('"controller.law" = ["lyapunov", "pid"]', "", ("controller.law", "pid")),
    ('"controller.law" = [1, 2]', "", ("controller.law", "law names")),
    ('"controller.damping_gain" = [-1.0, 1.0]', "", ("damping_gain", "-1")),
])
def test_controller_sweep_keys_are_checked_on_load(folder, sweep, extra, words):
    path = folder / "bad_active.toml"
    path.write_text(f'preset = "trawler"\n{extra}[sweep]\n{sweep}\n')
    with pytest.raises(ShiprollInputError) as caught:
        load_sweep_config(path)
    assert all(w in str(caught.value) for w in words), caught.value
