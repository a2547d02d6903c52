"""What the command-line fuzz (tests/test_cli_fuzz.py) found, each as a plain test: the input that
gave a traceback, a hang or an exit code other than 0 or 2, and the one-line error it gives now."""

from shiproll.descriptions.presets import preset_path

from cli_helpers import one_line_error, run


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
