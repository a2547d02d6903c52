"""Likely slips say so: an error where the physics rules a value out, a one-line warning on stderr
where it is only implausible (and the command goes on), never a traceback."""

import math

import numpy as np
import pytest

from shiproll.descriptions.presets import preset_path
from shiproll.interfaces.cli import main

from cli_helpers import SHIP


def run(capsys, *args):
    code = main([str(a) for a in args])
    out, err = capsys.readouterr()
    assert "Traceback" not in err
    return code, out, err


def study(tmp_path, text, name="s.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.mark.parametrize("edit,words", [
    (("roll_damping_ratio = 0.05", "roll_damping_ratio = 5"), ["roll_damping_ratio: 5 is overdamped", "0.05"]),
    (("displacement = 170000.0", "displacement = 170.0"), ["displacement: 170 kg", "170000 kg"]),
    (("length = 21.0\namplitude = 1.0", "frequency = 8.0\namplitude = 0.05"), ["frequency: 8 rad/s", "period = 8"]),
    (("length = 21.0\namplitude = 1.0", "period = 0.6\namplitude = 0.02"), ["period: 0.6 s", "frequency = 0.6"]),
])
def test_implausible_study_values_warn_and_go_on(capsys, tmp_path, edit, words):
    code, out, err = run(capsys, "mathieu", "params", study(tmp_path, SHIP.replace(*edit)), "--json")
    assert code == 0 and out.strip().startswith("{")
    line = [l for l in err.splitlines() if l.startswith("shiproll: warning:")]
    assert line and all(w in line[0] for w in words), err


def test_overtaking_waves_are_said_and_riding_with_them_is_an_error(capsys, tmp_path):
    # following seas, a 21 m wave (phase speed 5.73 m/s) overtaken at 16 kn (8.2 m/s)
    text = SHIP.replace("speed_kn = 0.5", "speed_kn = 16.0\nheading_deg = 0.0")
    code, out, err = run(capsys, "mathieu", "params", study(tmp_path, text), "--json")
    assert code == 0 and "overtakes the waves" in err and "|omega_e|" in err
    speed = math.sqrt(9.80665 * 21 / (2 * math.pi))  # the wave's phase speed [m/s]
    text = SHIP.replace("speed_kn = 0.5", f"speed = {speed!r}\nheading_deg = 0.0")
    code, _, err = run(capsys, "mathieu", "params", study(tmp_path, text), "--json")
    assert code == 2 and "moves with the waves" in err


def test_beam_excitation_in_head_seas_says_it_is_a_free_decay(capsys):
    code, _, err = run(capsys, "roll", "simulate", "--preset", "trawler", "--excitation", "beam", "--duration", "30", "--json")
    assert code == 0 and "|sin chi|" in err and "free decay" in err


def test_aliased_record_warns_and_the_default_sampling_follows_the_roll(capsys, tmp_path):
    code, _, err = run(capsys, "roll", "simulate", "--preset", "trawler", "--duration", "600", "--samples", "101",
                       "--out", tmp_path / "r.nc", "--json")
    assert code == 0 and "aliases the roll" in err
    import xarray as xr

    code, _, err = run(capsys, "roll", "simulate", "--preset", "trawler", "--duration", "600", "--out", tmp_path / "d.nc")
    assert code == 0 and "aliases" not in err
    with xr.open_dataset(tmp_path / "d.nc", engine="h5netcdf") as ds:
        step = float(ds["time"][1] - ds["time"][0])
    assert 2 * math.pi / 1.79 / step >= 32 - 1e-9  # 32 samples per encounter period, the shortest here
    code, _, err = run(capsys, "roll", "simulate", "--preset", "trawler", "--duration", "60", "--dt", "0.05",
                       "--out", tmp_path / "e.nc")
    with xr.open_dataset(tmp_path / "e.nc", engine="h5netcdf") as ds:
        assert float(ds["time"][1] - ds["time"][0]) == pytest.approx(0.05)


@pytest.mark.parametrize("args,words", [
    (["roll", "simulate", "--preset", "trawler", "--duration", "1e9"], ["duration", "at most 30000"]),
    (["hull", "gm-wave", "--preset", "trawler", "--wave-length", "21", "--wave-height", "2", "--positions", "100000"],
     ["--positions", "4 to 720"]),
    (["roll", "simulate", "--preset", "trawler", "--samples", "10", "--dt", "0.1"], ["at most one of samples (--samples) and dt (--dt)"]),
])
def test_requests_beyond_the_limits_are_clear_errors(capsys, args, words):
    code, _, err = run(capsys, *args)
    assert code == 2 and all(w in err for w in words) and len(err.strip().splitlines()) == 1


def test_tank_in_centimetres_and_a_heavy_tank_warn(capsys, tmp_path):
    text = preset_path("trawler-tank").read_text().replace('hull = "trawler_hull.toml"', f'hull = "{preset_path("trawler-hull")}"')
    heavy = text.replace("length = 1.8726", "length = 7.0")  # 11 % of the displacement, still in the hull
    code, _, err = run(capsys, "tank", "info", study(tmp_path, heavy), "--json")
    assert code == 0 and "% of the displacement" in err
    cm = "[tank]\nduct_width = 360.0\nreservoir_width = 100.0\nduct_height = 18.6\nfluid_height = 90.0\nlength = 187.0\n"
    code, _, err = run(capsys, "tank", "info", study(tmp_path, cm, "cm.toml"), "--json")
    assert code == 0 and "centimetres" in err


def test_records_in_degrees_read_as_radians_warn(capsys, tmp_path):
    t = np.linspace(0, 60, 6000)
    angle = 20 * np.exp(-0.05 * t) * np.cos(1.3 * t)  # degrees
    path = tmp_path / "d.csv"
    np.savetxt(path, np.column_stack([t, angle]), delimiter=",", header="time,angle", comments="")
    code, _, err = run(capsys, "decay", path, "--angle-unit", "rad", "--json")
    assert code == 0 and "reaches 20 rad" in err and "--angle-unit deg" in err


def test_offsets_in_millimetres_warn(capsys, tmp_path):
    rows = ["x,z,y"] + [f"{x},{z},{3000.0}" for x in (0.0, 10000.0, 20000.0) for z in (0.0, 3000.0)]
    path = tmp_path / "mm.csv"
    path.write_text("\n".join(rows) + "\n")
    code, _, err = run(capsys, "hull", "info", path, "--draft", "1500", "--kg", "2000", "--json")
    assert code == 0 and "millimetres" in err
