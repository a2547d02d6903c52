"""What the command-line fuzz (tests/test_cli_fuzz.py) found, each as a plain test: the input that
gave a traceback, a hang or an exit code other than 0 or 2, and the one-line error it gives now."""

import json
import re

from shiproll.descriptions.presets import preset_path

from cli_helpers import SHIP, one_line_error, run


def error_after_warnings(code, out, err, *words):
    """Exit code 2, nothing on stdout, the error the last line of stderr (after any warnings), naming ``words``."""
    lines = err.splitlines()
    assert code == 2 and out == "" and "Traceback" not in err, err
    assert all(line.startswith("shiproll: warning:") for line in lines[:-1]), err
    assert lines[-1].startswith("shiproll: error") and all(w in lines[-1] for w in words), err


def test_a_hull_section_that_is_not_a_table(capsys, tmp_path):
    """`hull = nan` where the [hull] table belongs: a TypeError in the key check before."""
    hull = tmp_path / "hull.toml"
    hull.write_text("hull = nan\n")
    one_line_error(*run(capsys, "hull", "gz", hull), "hull.toml [hull]", "expected a table", "received nan")
    hull.write_text('hull = "trawler"\n')
    one_line_error(*run(capsys, "hull", "info", hull), "[hull]", "expected a table", "received 'trawler'")


def test_a_billion_girth_points_is_an_error_not_a_hang(capsys, tmp_path):
    """`hull mesh --girth-points 99999999999999999999` split gaps one at a time, for ever."""
    out = tmp_path / "hull.stl"
    for count in ("99999999999999999999", "2001", "0"):
        one_line_error(*run(capsys, "hull", "mesh", "--preset", "trawler-hull", "--out", out, "--girth-points", count),
                       "--girth-points", "expected 1 to 2000", f"received {count}")
    assert not out.exists()


IKEDA = ["damping", "ikeda", "--length", "21", "--breadth", "6.2", "--block-coefficient", "0.6", "--midship-coefficient",
         "0.95", "--og", "-0.5", "--roll-amplitude-deg", "10", "--frequency", "0.86"]


def test_the_ikeda_fit_far_outside_its_ranges_is_an_error_not_an_overflow(capsys, tmp_path):
    """A water density of 1025^2 kg/m^3 (hull damping) or a draft of 1e-30 m (damping ikeda): B/d in
    the thousands, where math.exp of the eddy fit raised OverflowError."""
    one_line_error(*run(capsys, *IKEDA, "--draft", "1e-30"), "simplified Ikeda", "B/d = 6.2e+30", "B/d 2.5 to 4.5")
    study = (preset_path("trawler").read_text()).replace('hull = "trawler_hull.toml"', 'hull = "hull.toml"')
    (tmp_path / "study.toml").write_text(study)
    (tmp_path / "hull.toml").write_text('[hull]\npreset = "trawler"\ndisplacement = 170000.0\nkg = 2.7178\n'
                                        'density = 1050625.0\n')
    code, out, err = run(capsys, "hull", "damping", tmp_path / "study.toml", "--amplitudes-deg", "5:10:2")
    error_after_warnings(code, out, err, "the simplified Ikeda", "B/d = ", "far outside its fitted ranges")
    assert "overflow encountered" not in err  # no numpy warning on the way
    # at the ship's own draft nothing changes: a finite estimate
    assert run(capsys, *IKEDA, "--draft", "2.15")[0] == 0


def test_a_mathieu_equation_too_stiff_for_the_kernel_is_an_error_not_a_hang(capsys, tmp_path):
    """`mathieu intervals --damping-ratio 1000000000` (and h or w_e/w4 far beyond a ship's, from a
    flag or a file) asked the Hill kernel for some 1e10 segments per period: hours, at 100 % CPU."""
    for args in (["intervals", "--h", "0.3", "--damping-ratio", "1000000000"], ["intervals", "--h", "0.3", "--min", "1e-30"],
                 ["threshold", "--frequency-ratio", "2", "--h-max", "1e30"]):
        error_after_warnings(*run(capsys, "mathieu", *args), "Mathieu equation", "segments per period", "at most 10000")
    study = tmp_path / "s.toml"
    study.write_text(SHIP.replace("roll_damping_ratio = 0.05", "roll_damping_ratio = 1e30"))
    error_after_warnings(*run(capsys, "mathieu", "params", study), "Mathieu equation", "segments per period")
    # a heavily overdamped ship still computes: no band
    code, out, _ = run(capsys, "mathieu", "intervals", "--h", "0.3", "--damping-ratio", "5", "--json")
    assert code == 0 and json.loads(out)["intervals"] == []


def test_a_billion_points_on_an_axis_is_an_error_not_a_memory_error(capsys, tmp_path):
    """`tank response --frequencies 0.1:3.2:1000000000` and `map --frequency-ratio 2.0:2.4:1000000000`
    asked numpy for 7.45 GiB (MemoryError) or ran for ever; so did a sweep config's [grid]."""
    one_line_error(*run(capsys, "tank", "response", "--preset", "omae2011", "--frequencies", "0.1:3.2:1000000000"),
                   "--frequencies", "COUNT <= 10000", "1000000000")
    one_line_error(*run(capsys, "map", "--preset", "trawler", "--frequency-ratio", "2.0:2.4:1000000000"),
                   "--frequency-ratio", "N <= 10000", "1000000000")
    config = tmp_path / "sweep.toml"
    config.write_text('preset = "trawler"\n[sweep]\n"tank.tuning" = [1.0]\n[grid]\nwave_amplitude = "0.1:1.0:10001"\n')
    one_line_error(*run(capsys, "sweep", config, "--out", tmp_path / "s.zarr"), "wave_amplitude", "N <= 10000", "10001")
    for angles in ("0:80:1e-9", "0:80000000000:1"):  # hull gz --angles START:STOP:STEP: 8e10 heels, 596 GiB
        one_line_error(*run(capsys, "hull", "gz", "--preset", "trawler-hull", "--angles", angles), "--angles",
                       "at most 10000 heel angles", "8e+10 angles")
    assert run(capsys, "tank", "response", "--preset", "omae2011", "--frequencies", "0.1:3.2:10000", "--json")[0] == 0


def test_a_chart_of_a_billion_points_per_axis_is_an_error_not_a_memory_error(capsys):
    """`mathieu chart --resolution 1000000000`: 7.45 GiB for one axis, MemoryError."""
    one_line_error(*run(capsys, "mathieu", "chart", "--resolution", "1000000000"), "resolution", "8 to 2000",
                   "received 1000000000")
    one_line_error(*run(capsys, "mathieu", "chart", "--resolution", "2001"), "resolution", "8 to 2000")


def test_a_model_whose_map_or_simulation_is_not_a_table_in_a_sweep_or_design(capsys, tmp_path):
    """`map = []` (or `simulation = 1.0`) in the model file of a sweep or design config: a TypeError
    (an AttributeError) where the config's [grid] and [simulation] went into the model's tables."""
    model = preset_path("trawler", "coupled model").read_text()
    (tmp_path / "trawler_hull.toml").write_text(preset_path("trawler-hull").read_text())
    config = tmp_path / "sweep.toml"
    config.write_text('model = "model.toml"\n[sweep]\n"tank.tuning" = [1.0]\n[grid]\nwave_amplitude = "0.1:1.0:2"\n')
    design = tmp_path / "design.toml"
    design.write_text('model = "model.toml"\n[design]\ntuning = [0.9, 1.1]\nmass_ratio = [0.02, 0.03]\ndamping = [0.2, 0.2]\n')
    for name, value in (("map", "[]"), ("simulation", "1.0")):  # at the top of the file, its table renamed
        (tmp_path / "model.toml").write_text(f"{name} = {value}\n" + model.replace(f"[{name}]\n", f"[old_{name}]\n"))
        section = f"[{name}]"
        one_line_error(*run(capsys, "sweep", config, "--out", tmp_path / "s.zarr"), "model.toml", section, "must be a table")
        one_line_error(*run(capsys, "design", design), "model.toml", section, "must be a table")


def test_band_edges_whose_margin_lost_its_sign_are_an_error_not_a_brentq_valueerror(capsys):
    """`mathieu intervals --h 180`: margins of 1e50 and more change sign between scan samples by
    rounding alone, and Brent's method, given the same points again, raised ValueError."""
    one_line_error(*run(capsys, "mathieu", "intervals", "--h", "180", "--damping-ratio", "0.05"),
                   "instability margin lost its sign to rounding", "GM variation h")
    code, out, _ = run(capsys, "mathieu", "intervals", "--h", "0.3", "--damping-ratio", "0.05", "--json")
    assert code == 0 and len(json.loads(out)["intervals"]) >= 1  # the first tongue near w_e = 2 w4 still found


def test_a_linear_set_that_is_not_a_name(capsys, tmp_path):
    """`set = {value = 1.0}` in a linear-model file: the membership test of a table raised TypeError."""
    linear = tmp_path / "linear.toml"
    text = (preset_path("trawler").parent / "antisymmetric_example.toml").read_text()
    linear.write_text(text.replace('set = "antisymmetric"', "set = {value = 1.0}"))
    assert "set = {value = 1.0}" in linear.read_text()
    one_line_error(*run(capsys, "linear", linear, "--out", tmp_path / "linear.csv"), "linear.toml", "set",
                   "expected 'antisymmetric' or 'symmetric'", "received {'value': 1.0}")


def test_a_design_search_with_no_feasible_design_prints_its_summary(capsys, tmp_path):
    """A hull loaded to KG 0.37 m (GM about 2.7 m): no tank within the bounds can be tuned to its roll
    under the deadweight limit, so no map runs; the text summary formatted the missing unstable area
    without tank (None) and raised TypeError. Now: exit 0, "none" in the text, null in the JSON."""
    hull = preset_path("trawler-hull").read_text()
    (tmp_path / "trawler_hull.toml").write_text(re.sub(r"^kg = .*$", "kg = 0.37", hull, count=1, flags=re.M))
    (tmp_path / "model.toml").write_text(preset_path("trawler", "coupled model").read_text())
    design = tmp_path / "design.toml"
    design.write_text('model = "model.toml"\n[grid]\nfrequency_ratio = "2.0:2.4:2"\nwave_amplitude = "0.2:0.6:2"\n'
                      '[design]\ntuning = [0.9, 1.1]\nmass_ratio = [0.02, 0.03]\ndamping = [0.2, 0.2]\n'
                      "froude_numbers = [0.3]\npoints = 2\nrefine = 0\n")
    code, out, err = run(capsys, "design", design)
    assert code == 0 and "Traceback" not in err, err
    assert "no feasible design" in out and "unstable area none with the tank, none without" in out, out
    code, out, err = run(capsys, "design", design, "--json")
    summary = json.loads(out)
    assert code == 0 and summary["best"] is None and summary["per_speed"][0]["unstable_area_without_tank"] is None
