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
