"""CLI of the tank work: tank info/response/rao/tuning, decay, forced, validate."""

import json
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from shiproll.interfaces.cli import main


def run(capsys, *args):
    code = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


def write_decay(path, p1=0.08, p2=0.6, unit="deg", header="time,angle"):
    t = np.linspace(0, 60, 30000)
    sol = solve_ivp(lambda _, y: [y[1], -p1 * y[1] - p2 * y[1] * abs(y[1]) - 1.69 * y[0]], (0, 60), [0.2, 0.0],
                    t_eval=t, rtol=1e-11, atol=1e-13)
    angle = np.degrees(sol.y[0]) if unit == "deg" else sol.y[0]
    np.savetxt(path, np.column_stack([t, angle]), delimiter=",", header=header, comments="")
    return path


def test_tank_info_preset_json(capsys):
    code, out, _ = run(capsys, "tank", "info", "--preset", "omae2011", "--json")
    data = json.loads(out)
    assert code == 0
    assert data["natural_frequency"] == pytest.approx(1.3127, abs=1e-4)
    assert data["fluid_mass"] == pytest.approx(54.816, abs=1e-3)
    assert data["damping_ratio"] == 0.168 and {"q_t", "a_tt", "b_tt", "c_tt", "a_t4", "c_t4"} <= set(data)


def test_tank_info_formulation_override(capsys):
    code, out, _ = run(capsys, "tank", "info", "--preset", "neves2007-3", "--formulation", "lloyd", "--json")
    assert code == 0 and json.loads(out)["natural_frequency"] == pytest.approx(0.8369, abs=1e-3)


def test_tank_info_from_study_file_with_ship(capsys):
    from shiproll.descriptions.presets import preset_path

    code, out, _ = run(capsys, "tank", "info", preset_path("trawler-tank"), "--json")
    data = json.loads(out)
    assert code == 0 and data["fluid_mass_fraction"] == pytest.approx(0.03, abs=1e-4)
    assert data["tuning_ratio"] == pytest.approx(1.0, abs=1e-3)


def test_tank_response_outputs(capsys, tmp_path):
    for suffix in ("nc", "csv", "png"):
        path = tmp_path / f"r.{suffix}"
        code, out, _ = run(capsys, "tank", "response", "--preset", "omae2011", "--frequencies", "0.2:3:50", "--out", path, "--json")
        assert code == 0 and path.stat().st_size > 0
    assert json.loads(out)["peak_frequency"] == pytest.approx(1.3, abs=0.1)


def test_tank_rao_and_time_domain(capsys, tmp_path):
    code, out, _ = run(capsys, "tank", "rao", "--preset", "trawler-tank", "--time-domain", "--out", tmp_path / "rao.png", "--json")
    data = json.loads(out)
    assert code == 0 and data["peak_roll_reduction"] > 50
    assert data["time_domain_roll_amplitude"] == pytest.approx(data["frequency_domain_roll_amplitude"], rel=1e-4)


def test_tank_tuning(capsys, tmp_path):
    code, out, _ = run(capsys, "tank", "tuning", "--preset", "trawler-tank", "--tuning", "0.8:1.2:5", "--mass", "0.01:0.03:3",
                       "--out", tmp_path / "t.nc", "--json")
    assert code == 0 and json.loads(out)["best_peak_roll_reduction"] > 50


OLD_DECAY_KEYS = {"natural_frequency", "natural_frequency_se", "p1", "p1_se", "p2", "p2_se", "p3", "p3_se",
                  "equivalent_damping_ratio", "equivalent_damping_ratio_se", "amplitude", "amplitude_unit", "extrema",
                  "ode_fit", "methods_relative_difference", "units"}


def test_decay_cli_degrees_and_radians(capsys, tmp_path):
    code, out, _ = run(capsys, "decay", write_decay(tmp_path / "d.csv"), "--json", "--plot", tmp_path / "d.png")
    deg = json.loads(out)
    assert code == 0 and deg["p1"] == pytest.approx(0.08, rel=0.03) and deg["p2"] == pytest.approx(0.6, rel=0.03)
    assert (tmp_path / "d.png").stat().st_size > 0
    assert OLD_DECAY_KEYS | {"damped_frequency", "damped_frequency_se", "p1_standard_error"} <= set(deg)
    assert deg["p3"] is None and deg["p1_se"] == deg["p1_standard_error"] > 0
    assert deg["natural_frequency"] == pytest.approx(1.3, rel=1e-3)  # undamped: w^2 = 1.69 in write_decay
    assert deg["damped_frequency"] < deg["natural_frequency"] and deg["units"]["damped_frequency"] == "rad/s"
    assert abs(deg["methods_relative_difference"]["p2"]) < 0.05
    assert set(deg["ode_fit"]) >= {"natural_frequency", "p1", "p2", "rms_residual", "converged"}
    assert deg["amplitude_unit"] == "deg" and 5 < deg["amplitude"] < 11.5
    code, out, _ = run(capsys, "decay", write_decay(tmp_path / "r.csv", unit="rad"), "--angle-unit", "rad", "--json", "--no-ode-fit")
    rad = json.loads(out)
    assert rad["p2"] == pytest.approx(deg["p2"], rel=1e-6)  # p2 is per radian whatever the file's unit
    assert rad["amplitude"] == pytest.approx(math.radians(deg["amplitude"]), rel=1e-6) and rad["ode_fit"] == {}
    code, out, _ = run(capsys, "decay", tmp_path / "d.csv", "--cubic", "--json", "--no-ode-fit")
    assert code == 0 and json.loads(out)["p3_se"] > 0


def test_forced_cli_single_and_table(capsys, tmp_path):
    paths = []
    for w in (0.8, 1.36):
        t = np.linspace(0, 60, 20000)
        motion = 10 * np.sin(w * t)
        moment = 300 * math.radians(10) * np.sin(w * t - math.radians(40 * w))
        path = tmp_path / f"f{w}.csv"
        np.savetxt(path, np.column_stack([t, motion, moment]), delimiter=",", header="time,motion,moment", comments="")
        paths.append(path)
    code, out, _ = run(capsys, "forced", paths[1], "--json")
    data = json.loads(out)
    assert code == 0 and data["amplitude_ratio"] == pytest.approx(300, rel=1e-4)
    assert data["phase_deg"] == pytest.approx(-40 * 1.36, abs=0.01)
    assert data["file"] == str(paths[1]) and isinstance(data["periods"], int) and "motion_rms_residual" in data
    code, out, _ = run(capsys, "forced", *paths, "--json", "--out", tmp_path / "table.csv")
    rows = json.loads(out)["records"]
    assert code == 0 and [round(r["frequency"], 2) for r in rows] == [0.8, 1.36]
    assert (tmp_path / "table.csv").read_text().splitlines()[0].startswith("record")


def test_validate_omae2011(capsys, tmp_path):
    code, out, _ = run(capsys, "validate", "omae2011", "--json", "--out", tmp_path)
    data = json.loads(out)
    assert code == 0 and data["identical_tables"] == "A.2 and A.3"
    assert set(data["by_amplitude"]) == {"5", "10", "15"}
    assert {p.name for p in tmp_path.iterdir()} >= {"omae2011_fig7.png", "omae2011_validation.csv", "omae2011_validation.nc"}
    assert data["comparison"].startswith("calibration at 5 deg")
    assert [data["by_amplitude"][a]["role"] for a in ("5", "10", "15")] == ["calibration", "prediction", "prediction"]
    assert data["fitted_duct_height_above_roll_axis"] == data["calibrated_duct_height_above_roll_axis"] < 0
    assert data["low_frequency_duct_height_above_roll_axis"] < 0 and "0.25, 0.5, 0.75" in data["low_frequency_points"]
    assert "fitted_damping_ratio" not in data["by_amplitude"]["5"]
    code, out, _ = run(capsys, "validate", "omae2011")
    assert code == 0 and "identical tables: A.2 and A.3" in out and "calibrated" in out and "calibration" in out
    code, out, _ = run(capsys, "validate", "omae2011", "--free-damping", "--json")
    free = json.loads(out)
    assert code == 0 and free["decay_test_damping_ratio"] == 0.168
    for a in ("5", "10", "15"):
        row = free["by_amplitude"][a]
        assert row["fitted_damping_ratio"] > 0.168 and row["free_damping_rms_rao_error"] < row["rms_rao_error"]
    code, out, _ = run(capsys, "validate", "omae2011", "--free-damping")
    assert code == 0 and "free damping" in out


@pytest.mark.parametrize("content,flag", [
    ("t,angle\n0,1\n1,2\n", "missing column 'time'"),
    ("time,angle\n0,1\n1,abc\n", "row 3, column 'angle'"),
    ("time,angle\n0,1\n0,2\n" + "".join(f"{i},{i}\n" for i in range(1, 20)), "time must increase"),
    ("time,angle\n" + "".join(f"{i * 0.1},{'nan' if i == 5 else math.sin(i * 0.1)}\n" for i in range(200)), "NaN"),
    ("time,angle\n" + "".join(f"{i * 0.01},{10 * math.sin(i * 0.01)}\n" for i in range(500)), "shorter than two periods"),
])
def test_decay_bad_files(capsys, tmp_path, content, flag):
    path = tmp_path / "bad.csv"
    path.write_text(content)
    code, out, err = run(capsys, "decay", path, "--json")
    assert code == 2 and out == "" and err.count("\n") == 1 and flag in err and str(path) in err


@pytest.mark.parametrize("args,flag", [
    (["tank", "info", "--preset", "nope"], "--preset"),
    (["tank", "info"], "FILE or --preset"),
    (["tank", "response", "--preset", "omae2011", "--frequencies", "3:1:5"], "--frequencies"),
    (["forced", "/no/file.csv"], "file not found"),
    (["decay", "x.csv", "--plot", "x.jpg"], "--plot"),
])
def test_tank_cli_bad_input(capsys, tmp_path, monkeypatch, args, flag):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "x.csv").write_text("time,angle\n")  # a record, not read: the --plot error comes first
    code, out, err = run(capsys, *args)
    assert code == 2 and out == "" and err.count("\n") == 1 and flag in err


def test_bad_tank_section_in_study_file(capsys, tmp_path):
    path = tmp_path / "t.toml"
    path.write_text("[tank]\nduct_width = 1.22\nreservoir_width = 0.19\nduct_height = 0.026\nfluid_height = 1.5\n"
                    "length = 0.227\nreservoir_height = 1.077\n")
    code, _, err = run(capsys, "tank", "info", path)
    assert code == 2 and "fluid above the reservoir top" in err and str(path) in err
    path.write_text("[tank]\nduct_width = 1.22\ncolour = 1\n")
    code, _, err = run(capsys, "tank", "info", path)
    assert code == 2 and "unknown key 'colour'" in err
