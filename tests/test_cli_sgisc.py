"""`shiproll sgisc parametric-roll`: the Level 1 and Level 2 summaries from presets and files, --out, bad input."""

import json

import numpy as np
import pytest
import xarray as xr

from shiproll.descriptions.files import hull_loading_file
from shiproll.descriptions.presets import preset_path
from shiproll.studies.sgisc import parametric_roll_level1

from cli_helpers import one_line_error, run

KEYS = ("delta_gm1", "gm", "ratio", "r_pr", "method", "verdict", "vulnerable", "length", "draft", "depth", "d_h", "d_l")


def test_the_default_ship_from_its_hull_preset_and_its_study_file(capsys, tmp_path):
    loading = hull_loading_file(preset_path("trawler-hull"))
    expected = parametric_roll_level1(loading.offsets, loading.kg, displacement=loading.displacement, density=loading.density)
    code, out, err = run(capsys, "sgisc", "parametric-roll", "--preset", "trawler-hull", "--level", "1", "--json",
                         "--density", str(loading.density), "--out", tmp_path / "l1.nc")
    assert code == 0, err
    summary = json.loads(out)
    assert all(k in summary for k in KEYS)
    assert summary["method"] == "simplified" and summary["vulnerable"] in (0, 1)  # the simplified route is always determined
    assert summary["delta_gm1"] == pytest.approx(float(expected["delta_gm1"]), rel=1e-12)
    assert summary["ratio"] == pytest.approx(summary["delta_gm1"] / summary["gm"], rel=1e-12)
    assert summary["vulnerable"] == (summary["ratio"] > summary["r_pr"])
    assert summary["verdict"] == ("vulnerable" if summary["vulnerable"] else "not vulnerable")
    assert "MSC.1/Circ.1627" in summary["criteria"] and "0.0167" in summary["source_wave_steepness"]
    with xr.open_dataset(tmp_path / "l1.nc", engine="h5netcdf") as ds:
        assert float(ds["delta_gm1"]) == pytest.approx(summary["delta_gm1"]) and ds["d_h"].attrs["units"] == "m"
        assert "shiproll_version" in ds.attrs
    # a study file whose [ship] names the hull, given as FILE, checks the same loading
    code, out2, err = run(capsys, "sgisc", "parametric-roll", preset_path("trawler"), "--json", "--density",
                          str(loading.density))
    assert code == 0, err
    assert json.loads(out2)["delta_gm1"] == pytest.approx(summary["delta_gm1"], rel=1e-12)


def test_flags_for_an_analytic_hull_and_the_bilge_keels(capsys):
    code, out, err = run(capsys, "sgisc", "parametric-roll", "--preset", "box", "--draft", "1.5", "--kg", "2",
                         "--bilge-keel-area", "2.4", "--json")
    assert code == 0, err
    s = json.loads(out)
    assert s["delta_gm1"] == pytest.approx(0.0, abs=1e-12) and s["method"] == "simplified" and not s["vulnerable"]
    assert s["r_pr"] == pytest.approx(0.17 + 0.425 * 100 * 2.4 / (20 * 6))  # the box has C_m = 1
    code, out, err = run(capsys, "sgisc", "parametric-roll", "--preset", "box", "--draft", "1.5", "--kg", "2",
                         "--sharp-bilge", "--route", "alternative", "--json")
    assert code == 0, err
    s = json.loads(out)
    assert s["r_pr"] == 1.87 and s["method"] == "alternative"


@pytest.mark.parametrize("args,words", [
    (["--preset", "trawler", "--level", "2"], ("--service-speed-kn",)),
    (["--preset", "trawler-hull", "--level", "2", "--service-speed-kn", "8"], ("trawler-hull", "roll inertia")),
    (["--preset", "trawler", "--level", "2", "--service-speed-kn", "-8"], ("--service-speed-kn", "-8")),
    (["--preset", "trawler", "--level", "2", "--service-speed-kn", "8", "--roll-damping-ratio", "1.2"],
     ("--roll-damping-ratio", "1.2")),
    (["--preset", "trawler", "--level", "2", "--service-speed-kn", "8", "--bilge-keel-length", "-1"],
     ("--bilge-keel-length", "-1")),
    (["--preset", "trawler", "--service-speed-kn", "8"], ("--service-speed-kn", "--level 2")),
    (["--preset", "trawler-hull", "--scatter", "README.md"], ("--scatter", "--level 2")),
    # Level 1's inputs at Level 2, where they would be ignored
    *[(["--preset", "trawler", "--level", "2", "--service-speed-kn", "8", flag, value], (flag, "a Level 1 input", value))
      for flag, value in (("--bilge-keel-area", "2.5"), ("--midship-coefficient", "0.9"), ("--full-load-draft", "2.2"),
                          ("--route", "alternative"), ("--density", "1000"))],
    (["--preset", "trawler-hull", "--level", "3"], ("--level", "3")),
    (["--preset", "box", "--draft", "3.5", "--kg", "2"], ("draft", "depth 3", "3.5")),
    (["--preset", "box", "--draft", "1.5"], ("--kg",)),
    (["--preset", "box", "--draft", "1.5", "--kg", "2", "--midship-coefficient", "1.5"], ("midship_coefficient", "1.5")),
    (["--preset", "box", "--draft", "1.5", "--kg", "2", "--bilge-keel-area", "-2"], ("bilge_keel_area", "-2")),
    (["--preset", "box", "--draft", "1.5", "--kg", "2", "--full-load-draft", "4"], ("full_load_draft", "4")),
    (["--preset", "box", "--draft", "1.5", "--kg", "2", "--out", "x.csv"], ("--out", ".nc", "x.csv")),
    (["--preset", "nosuch"], ("--preset", "nosuch")),
    ([], ("FILE or --preset",)),
])
def test_bad_input_is_a_one_line_error_with_exit_code_2(capsys, args, words):
    one_line_error(*run(capsys, "sgisc", "parametric-roll", *args), *words)


def test_a_toml_file_without_a_hull(capsys, tmp_path):
    path = tmp_path / "s.toml"
    path.write_text("[ship]\ndisplacement = 1000.0\ngm = 1.0\nroll_radius_of_gyration = 2.0\nroll_damping_ratio = 0.05\n")
    one_line_error(*run(capsys, "sgisc", "parametric-roll", path), str(path), "names its hull")


def test_the_verdict_against_kg_writes_its_figure(tmp_path, capsys):
    from shiproll.interfaces.cli import main

    png = tmp_path / "kg.png"
    code = main(["sgisc", "parametric-roll", "--preset", "trawler-hull", "--against-kg", "2.5:2.8:4", "--plot", str(png),
                 "--json"])
    out = json.loads(capsys.readouterr().out)
    assert code == 0 and png.stat().st_size > 1000
    assert 2.5 < out["critical_kg_simplified"] < 2.8
    assert out["undetermined_kgs_simplified"] == out["undetermined_kgs_alternative"] == "none"
    code = main(["sgisc", "parametric-roll", "--preset", "trawler-hull", "--plot", str(png)])
    err = capsys.readouterr().err
    assert code == 2 and "--against-kg" in err and err.count("\n") == 1


def test_level2_json_and_netcdf(capsys, tmp_path):
    """Level 2 of the default ship: the promised keys, the per-case tables in the NetCDF, the
    constants' provenance; a heavier linear damping given by the user."""
    from shiproll.interfaces.cli import main

    nc = tmp_path / "l2.nc"
    code = main(["sgisc", "parametric-roll", "--preset", "trawler", "--level", "2", "--service-speed-kn", "8.4",
                 "--roll-damping-ratio", "0.1", "--json", "--out", str(nc)])
    out = json.loads(capsys.readouterr().out)
    assert code == 0
    for key in ("c1", "c1_upper", "c2", "c2_upper", "r_pr1", "r_pr2", "verdict", "vulnerable", "undetermined"):
        assert key in out
    assert out["r_pr1"] == 0.06 and out["r_pr2"] == 0.025 and len(out["case_c1"]) == 16
    ds = xr.open_dataset(nc)
    assert ds["largest_roll"].dims == ("sea_state", "speed_case") and ds["case_gm"].attrs["units"] == "m"
    assert "linear damping ratio 0.1" in ds.attrs["roll_damping"]
    assert ds.attrs["constants_checked_against_the_circular"].startswith("no")


def test_level2_with_a_scatter_table_weighs_its_cells(capsys, tmp_path):
    """--scatter: C2's sea states are the table's cells with counts, weighted by their share; a bad cell is a
    one-line error naming the file, row and column."""
    from shiproll.interfaces.cli import main

    table = tmp_path / "scatter.csv"
    table.write_text("Hs \\ Tz,6.5,8.5\n1.5,3,0\n2.5,0,1\n")
    nc = tmp_path / "l2.nc"
    code = main(["sgisc", "parametric-roll", "--preset", "trawler", "--level", "2", "--service-speed-kn", "8.4",
                 "--scatter", str(table), "--json", "--out", str(nc)])
    out = json.loads(capsys.readouterr().out)
    assert code == 0 and 0 <= out["c2"] <= 1
    ds = xr.open_dataset(nc)
    np.testing.assert_allclose(ds["sea_weight"].values, [0.75, 0.25])
    np.testing.assert_allclose(ds["significant_height"].values, [1.5, 2.5])
    np.testing.assert_allclose(ds["zero_crossing_period"].values, [6.5, 8.5])
    assert str(table) in ds.attrs["constants_checked_against_the_circular"]
    table.write_text("Hs \\ Tz,6.5,8.5\n1.5,3,-1\n")
    one_line_error(*run(capsys, "sgisc", "parametric-roll", "--preset", "trawler", "--level", "2", "--service-speed-kn",
                        "8.4", "--scatter", str(table)), str(table), "row 2 column 3")
