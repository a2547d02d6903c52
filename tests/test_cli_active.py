"""--controller and the pump flags in every coupled command (issue 19 item 3): simulate, map, irregular and
irregular-map run an active tank from the command line, their JSON carries the law and the pump's largest
pressure, flow and power, energy per hour and saturated share, within the limits the flags set and equal to
what the written Dataset holds; bad flags are one-line errors naming them."""

import json

import numpy as np
import pytest
import xarray as xr

from cli_helpers import one_line_error, run

SMALL_MAP = ("--frequency-ratio", "2.2:2.4:2", "--wave-amplitude", "0.7:0.9:2")
# limits below what the laws ask of the default pump (10 kW, 20 kPa) on the default ship at its Fig. 5 condition:
# the flags must reach the model for the runs to stay within them
LIMITS = ("--pump-max-pressure", "15000", "--pump-max-power", "2500")
PRESSURE_LIMIT, POWER_LIMIT = 15.0, 2.5  # [kPa], [kW]
PUMP_KEYS = ("pump_pressure_max_kpa", "pump_flow_max", "pump_power_max_kw")
IRREGULAR_RUN = ("--hs", "1.5", "--tp", "6", "--realizations", "2", "--duration", "60", "--ramp", "20", "--components",
                 "20")

@pytest.mark.parametrize("law", ["roll-rate", "lyapunov", "tuning"])
def test_simulate_runs_each_law_within_the_pump_flags(capsys, tmp_path, law):
    out = tmp_path / "run.nc"
    code, stdout, err = run(capsys, "simulate", "--preset", "trawler", "--controller", law, *LIMITS, "--duration", "60",
                            "--out", out, "--json")
    assert code == 0, err
    s = json.loads(stdout)
    assert s["controller"] == law
    assert 0 <= s["pump_pressure_max_kpa"] <= PRESSURE_LIMIT * (1 + 1e-9)
    assert 0 <= s["pump_power_max_kw"] <= POWER_LIMIT * (1 + 1e-9)
    assert s["pump_energy_per_hour_kwh"] >= 0 and 0 <= s["pump_saturated_fraction"] <= 1
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        # the summary is the Dataset's, in kPa and kW
        assert s["pump_pressure_max_kpa"] == pytest.approx(ds.attrs["pump_pressure_max"] / 1e3, rel=1e-12)
        assert s["pump_power_max_kw"] == pytest.approx(ds.attrs["pump_power_max"] / 1e3, rel=1e-12)
        assert s["pump_flow_max"] == pytest.approx(ds.attrs["pump_flow_max"], rel=1e-12)
        # the limits at every stored sample of the whole run, not only the record window
        assert np.abs(ds["pump_power"].values).max() <= POWER_LIMIT * 1e3 * (1 + 1e-9)
        assert np.abs(ds["pump_pressure"].values).max() <= PRESSURE_LIMIT * 1e3 * (1 + 1e-9)
        assert json.loads(ds.attrs["controller_settings"])["max_power"] == 2500.0


def test_the_lyapunov_pump_works_against_its_limit(capsys):
    """At the default ship's Fig. 5 condition the Lyapunov law asks more than 1 kW while it stops the roll from
    the initial heel (its peak): a 1 kW limit cuts it there, which a run that ignored the flag would not show."""
    code, stdout, err = run(capsys, "simulate", "--preset", "trawler", "--controller", "lyapunov", "--duration", "60",
                            "--json")
    assert code == 0, err
    free = json.loads(stdout)
    code, stdout, err = run(capsys, "simulate", "--preset", "trawler", "--controller", "lyapunov", "--pump-max-power",
                            "1000", "--duration", "60", "--json")
    assert code == 0, err
    limited = json.loads(stdout)
    assert free["pump_power_peak_kw"] > 1.0 >= limited["pump_power_peak_kw"] * (1 - 1e-9)
    assert limited["pump_power_peak_kw"] == pytest.approx(1.0)  # it ran at its limit


def test_simulate_passive_and_without_tank_say_so_and_have_no_pump(capsys):
    for args, law in ((("--controller", "passive"), "passive"), (("--tank", "none"), "none")):
        code, stdout, err = run(capsys, "simulate", "--preset", "trawler", *args, "--duration", "10", "--json")
        assert code == 0, err
        s = json.loads(stdout)
        assert s["controller"] == law and not any(k.startswith("pump_") for k in s)


def test_map_reports_the_pump_over_its_stable_and_unstable_cells(capsys, tmp_path):
    out = tmp_path / "map.nc"
    code, stdout, err = run(capsys, "map", "--preset", "trawler", "--controller", "lyapunov", *LIMITS, *SMALL_MAP,
                            "--out", out, "--json")
    assert code == 0, err
    s = json.loads(stdout)
    assert s["controller"] == "lyapunov" and s["n_points"] == 4
    assert 0 < s["pump_power_max_kw"] <= POWER_LIMIT * (1 + 1e-9)
    assert 0 < s["pump_pressure_max_kpa"] <= PRESSURE_LIMIT * (1 + 1e-9)
    assert "stable and unstable" in s["pump_over"]
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        steady = np.isin(ds["state"].values, (0, 1))
        assert steady.any()
        # the largest and the mean over the cells, recomputed from the file
        assert s["pump_power_max_kw"] == pytest.approx(ds["pump_power_max"].values[steady].max() / 1e3, rel=1e-12)
        assert s["pump_energy_per_hour_mean_kwh"] == pytest.approx(ds["pump_energy_per_hour"].values[steady].mean(),
                                                                   rel=1e-12)
        assert s["pump_saturated_fraction_mean"] == pytest.approx(
            ds["pump_saturated_fraction"].values[steady].mean(), rel=1e-12)
    # the text output says the same, with units
    code, stdout, err = run(capsys, "map", "--preset", "trawler", "--controller", "lyapunov", *LIMITS, *SMALL_MAP)
    assert code == 0, err
    assert "kW" in next(line for line in stdout.splitlines() if line.startswith("pump_power_max_kw"))


@pytest.mark.parametrize("command, args, words", [
    ("simulate", ("--controller", "none"), ("--controller", "--tank none")),
    ("simulate", ("--controller", "pid"), ("--controller", "lyapunov")),
    ("simulate", ("--controller", "lyapunov", "--pump-max-power", "-1"), ("--pump-max-power", "> 0", "-1")),
    ("map", ("--controller", "lyapunov", "--pump-max-pressure", "nan"), ("--pump-max-pressure",)),
    ("map", ("--controller", "lyapunov", "--pump-max-flow", "0"), ("--pump-max-flow", "> 0")),
    ("simulate", ("--tank", "none", "--controller", "lyapunov"), ("--controller", "tank")),
    ("map", ("--tank", "none", "--controller", "roll-rate"), ("--controller", "tank")),
    ("simulate", ("--pump-max-power", "3000"), ("--pump-max-power", "active controller", "passive")),
    ("irregular", ("--tank", "none", "--controller", "lyapunov", *IRREGULAR_RUN), ("--controller", "tank")),
    ("irregular", ("--controller", "lyapunov", "--pump-max-power", "-5", *IRREGULAR_RUN), ("--pump-max-power",)),
])
def test_bad_controller_flags_are_one_line_errors(capsys, command, args, words):
    one_line_error(*run(capsys, command, "--preset", "trawler", *args, "--json"), *words)


def test_irregular_reports_the_pump(capsys):
    code, stdout, err = run(capsys, "irregular", "--preset", "trawler", "--controller", "lyapunov", *LIMITS,
                            *IRREGULAR_RUN, "--no-compare-bare", "--json")
    assert code == 0, err
    s = json.loads(stdout)
    assert s["controller"] == "lyapunov"
    assert 0 < s["pump_power_max_kw"] <= POWER_LIMIT * (1 + 1e-9)
    assert 0 < s["pump_pressure_max_kpa"] <= PRESSURE_LIMIT * (1 + 1e-9)


def test_irregular_map_reports_the_pump_per_tank(capsys):
    code, stdout, err = run(capsys, "irregular-map", "--preset", "trawler", "--controller", "lyapunov", *LIMITS,
                            "--hs", "1:1.5:2", "--tp", "6:6:1", "--froude-number", "0.2:0.2:1", *IRREGULAR_RUN[4:],
                            "--json")
    assert code == 0, err
    s = json.loads(stdout)
    assert s["controller"] == "lyapunov"
    with_tank = s["pump"]["with tank"]
    assert 0 < with_tank["pump_power_max_kw"] <= POWER_LIMIT * (1 + 1e-9)


def test_a_floquet_map_of_an_active_tank_is_the_closed_loops(capsys, tmp_path):
    out = tmp_path / "closed.nc"
    code, stdout, err = run(capsys, "map", "--preset", "trawler", "--controller", "lyapunov", "--method", "floquet",
                            "--frequency-ratio", "2.2:2.4:2", "--wave-amplitude", "0.8:0.8:1", "--out", str(out), "--json")
    assert code == 0, err
    assert json.loads(stdout)["controller"] == "lyapunov"
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        assert "unsaturated law" in ds.attrs["closed_loop"] and ds.attrs["closed_loop_size"] > 4
