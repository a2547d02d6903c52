"""The user's own ship (issue 16, item 5): the bundled hull exported as offsets that reload to the
same ship; the form generator's parameters as a [hull] table, checked, with the similarity laws of a
scaled hull; a user's ship titled by its own name; a Capytaine run said on stderr with its progress
and where its result is cached."""

import json
import os
import subprocess
import sys
import tomllib

import matplotlib.pyplot as plt
import numpy as np
import pytest
import xarray as xr

from shiproll.descriptions.coupled import RunSettings, load_model_file
from shiproll.descriptions.files import hull_loading_file, load_study
from shiproll.descriptions.hull import TRAWLER_FORM, same_offsets, trawler_like_hull
from shiproll.descriptions.presets import COUPLED, preset_files, preset_path
from shiproll.interfaces import figures
from shiproll.interfaces.report import render_report
from shiproll.models.hydrostatics import hydrostatics
from shiproll.studies.coupled import hydrodynamic_table, resolve_model, simulate, stability_map
from shiproll.studies.coupled_design import resolved_with, without_tank
from shiproll.studies.hydrodynamics import precomputed_trawler
from shiproll.studies.report import report_study
from shiproll.studies.ship import resolve_study

from cli_helpers import one_line_error, run

HYDROSTATICS = ("volume", "displacement", "draft", "kb", "bm", "gm", "bm_l", "lcb", "lcf", "waterplane_area", "i_t", "i_l")


def statics(loading):
    return hydrostatics(loading.offsets, loading.kg, loading.draft, loading.displacement, loading.density, loading.trim)


def hull_tables(folder):
    """Every [hull] table of the TOML files in ``folder``, by file name."""
    found = {}
    for path in folder.glob("*.toml"):
        with path.open("rb") as fh:
            data = tomllib.load(fh)
        if "hull" in data:
            found[path.name] = data["hull"]
    return found


# ----------------------------------------------------------------------- the bundled hull exported
def test_exported_hull_is_offsets_that_reload_to_the_bundled_hydrostatics(capsys, tmp_path):
    code, out, _ = run(capsys, "presets", "export", "trawler-hull", tmp_path, "--json")
    assert code == 0 and sorted(p.name for p in tmp_path.iterdir()) == ["trawler_hull.csv", "trawler_hull.toml"]
    table = hull_tables(tmp_path)["trawler_hull.toml"]
    assert "preset" not in table and table["offsets"] == "trawler_hull.csv"
    mine, bundled = hull_loading_file(tmp_path / "trawler_hull.toml"), hull_loading_file(preset_path("trawler-hull"))
    assert same_offsets(mine.offsets, bundled.offsets, tolerance=0.0)  # written so that they read back bit for bit
    ours, theirs = statics(mine), statics(bundled)
    for key in HYDROSTATICS:
        assert ours[key] == pytest.approx(theirs[key], rel=1e-12, abs=1e-12), key
    # the commands read the exported file as they read the preset
    code, out, _ = run(capsys, "hull", "info", tmp_path / "trawler_hull.toml", "--json")
    assert code == 0 and json.loads(out)["gm"] == pytest.approx(theirs["gm"], rel=1e-12)


@pytest.mark.parametrize("args,first", [(["trawler"], "trawler.toml"),
                                        (["trawler", "--kind", "coupled model"], "trawler_model.toml")])
def test_exported_ship_points_every_hull_at_the_exported_offsets(capsys, tmp_path, args, first):
    code, out, _ = run(capsys, "presets", "export", *args, tmp_path, "--json")
    assert code == 0 and json.loads(out)["files"][0] == str(tmp_path / first)
    with (tmp_path / first).open("rb") as fh:
        assert (tmp_path / tomllib.load(fh)["ship"]["hull"]).is_file()
    tables = hull_tables(tmp_path)
    assert tables and all("preset" not in t and (tmp_path / t["offsets"]).is_file() for t in tables.values())
    if first == "trawler.toml":
        mine, bundled = resolve_study(load_study(tmp_path / first)), resolve_study(load_study(preset_path("trawler")))
        assert mine.ship.gm == pytest.approx(bundled.ship.gm, rel=1e-12)
        assert mine.ship.natural_frequency == pytest.approx(bundled.ship.natural_frequency, rel=1e-12)
        assert np.allclose(mine.ship.gz_table.gz, bundled.ship.gz_table.gz, rtol=0, atol=1e-12)
        assert mine.parametric.delta_gm == pytest.approx(bundled.parametric.delta_gm, rel=1e-12)
    else:
        # the same offsets under another file's name: the bundled hydrodynamic table, no Capytaine run
        model = load_model_file(tmp_path / first)
        assert model.ship.ship.loading.offsets.name == "trawler_hull"
        assert hydrodynamic_table(model).identical(precomputed_trawler())


# ------------------------------------------------------------------ the form generator's parameters
BUNDLED_FORM = """
form = "trawler"
length = 21.0
breadth = 6.2
depth = 4.2
shoulder_height = 2.6
transom_height = 1.5
transom_breadth_ratio = 0.8
flare_height = 1.8
flare_width = 0.3
flare_angle_deg = 2.0
bow_flare_angle_deg = 40.0
stern_flare_angle_deg = 17.0
stations = 41
"""


def hull_file(folder, body, loading="displacement = 170000.0\nkg = 2.7178\n", name="hull.toml"):
    path = folder / name
    path.write_text("[hull]\n" + body.strip() + "\n" + loading)
    return path


def test_form_table_with_the_documented_parameters_is_the_bundled_hull(tmp_path):
    """Every parameter as written in trawler_like_hull's docstring (not read from the code's table):
    the bundled hull point for point, and its hydrostatics."""
    assert set(tomllib.loads(BUNDLED_FORM)) - {"form"} == set(TRAWLER_FORM)  # every parameter is in the table
    loading = hull_loading_file(hull_file(tmp_path, BUNDLED_FORM))
    bundled = hull_loading_file(preset_path("trawler-hull"))
    assert same_offsets(loading.offsets, bundled.offsets, tolerance=0.0)
    assert loading.offsets.name == bundled.offsets.name  # the bundled hull keeps its own (representative) name
    assert statics(loading) == statics(bundled)


def scaled_form(k: float) -> str:
    """The bundled form with every length parameter times k (angles, ratios and counts kept)."""
    lines = ['form = "trawler"'] + [f"{key} = {k * value!r}" for key, (value, unit, _) in TRAWLER_FORM.items() if unit == "m"]
    return "\n".join(lines)


@pytest.mark.parametrize("k", [0.5, 1.3])
def test_a_hull_scaled_by_k_follows_the_similarity_laws(tmp_path, k):
    """Geometric similarity, exactly: at the draft and KG times k, volume k^3, areas k^2, second
    moments k^4, heights and lengths (KB, BM, GM, LCB, BM_L) k."""
    base = hull_loading_file(hull_file(tmp_path, 'form = "trawler"', "draft = 2.152\nkg = 2.7178\n", "base.toml"))
    scaled = hull_loading_file(hull_file(tmp_path, scaled_form(k), f"draft = {2.152 * k!r}\nkg = {2.7178 * k!r}\n"))
    assert scaled.offsets.length == pytest.approx(k * base.offsets.length, rel=1e-14)
    assert "length" in scaled.offsets.name  # not the bundled hull's name
    a, b = statics(base), statics(scaled)
    for key, power in (("volume", 3), ("waterplane_area", 2), ("i_t", 4), ("i_l", 4), ("kb", 1), ("bm", 1), ("gm", 1),
                       ("lcb", 1), ("lcf", 1), ("bm_l", 1)):
        assert b[key] == pytest.approx(k**power * a[key], rel=1e-10), key


def test_ten_percent_longer_and_a_deeper_hull(tmp_path):
    """The README's example: 10 % longer at the same draft stretches the hull along x alone: volume,
    waterplane and I_t times 1.1, KB and BM unchanged, I_L times 1.1^3 (BM_L times 1.21). A deeper
    hull at the same draft has the same underwater body and more freeboard."""
    loading = "draft = 2.152\nkg = 2.7178\n"
    base = hull_loading_file(hull_file(tmp_path, 'form = "trawler"', loading, "base.toml"))
    longer = hull_loading_file(hull_file(tmp_path, 'form = "trawler"\nlength = 23.1', loading, "longer.toml"))
    deeper = hull_loading_file(hull_file(tmp_path, 'form = "trawler"\ndepth = 5.0', loading, "deeper.toml"))
    a, b = statics(base), statics(longer)
    for key, factor in (("volume", 1.1), ("waterplane_area", 1.1), ("i_t", 1.1), ("kb", 1.0), ("bm", 1.0),
                        ("i_l", 1.1**3), ("bm_l", 1.21), ("lcb", 1.1)):
        assert b[key] == pytest.approx(factor * a[key], rel=1e-10), key
    assert deeper.offsets.depth == 5.0 and statics(deeper) == a


@pytest.mark.parametrize("body,loading,words", [
    ('form = "trawler"\nlength = -21.0', None, ("length", "> 0", "-21")),
    ('form = "trawler"\nbreadth = "wide"', None, ("breadth", "expected a number", "wide")),
    ('form = "trawler"', "draft = 4.5\nkg = 2.7\n", ("draft", "depth 4.2", "4.5")),
    ('form = "trawler"\ndepth = 2.0', None, ("shoulder_height", "below depth = 2", "2.6")),
    ('form = "trawler"\ntransom_height = 3.0', None, ("transom_height", "below shoulder_height", "3")),
    ('form = "trawler"\nflare_angle_deg = 90.0', None, ("flare_angle_deg", "< 80", "90")),
    ('form = "trawler"\ntransom_breadth_ratio = 1.5', None, ("transom_breadth_ratio", "<= 1", "1.5")),
    ('form = "trawler"\nstations = 2', None, ("stations", ">= 5", "2")),
    ('form = "trawler"\nlenght = 23.1', None, ("lenght", "unknown key")),
    ('form = "wigley"', None, ("form", "'trawler'", "wigley")),
    ('preset = "trawler"\nlength = 23.1', None, ("length", 'form = "trawler"')),
    ('form = "trawler"\npreset = "trawler"', None, ("exactly one of offsets, preset, form",)),
])
def test_bad_form_parameters_are_one_line_errors_naming_the_key(capsys, tmp_path, body, loading, words):
    path = hull_file(tmp_path, body, *(() if loading is None else (loading,)))
    one_line_error(*run(capsys, "hull", "info", path, "--json"), str(path), *words)


# --------------------------------------------------------------------------- the ship's own name
def figure_titles(fig) -> str:
    return " | ".join([fig._suptitle.get_text() if fig._suptitle else ""] + [ax.get_title() for ax in fig.axes])


@pytest.fixture(scope="module")
def own_model(tmp_path_factory):
    """The bundled coupled model exported and renamed "MV Test" (its tank removed, to keep it short):
    a user's ship."""
    folder = tmp_path_factory.mktemp("own")
    for name, text in preset_files("trawler", COUPLED):
        if name == "trawler_model.toml":
            assert 'name = "trawler-like ship (representative' in text
            text = text.replace('name = "trawler-like ship (representative, not the TS of Neves et al. 2007)"',
                                'name = "MV Test"')
        (folder / name).write_text(text)
    model = without_tank(load_model_file(folder / "trawler_model.toml"))
    return model, resolved_with(resolve_model(load_model_file(folder / "trawler_model.toml")), model)


def test_user_ship_figures_carry_its_name(own_model):
    model, resolved = own_model
    enc = model.encounter
    series = simulate(resolved, 2.41, 0.6, enc.froude_number, enc.heading, run=RunSettings(duration=20.0))
    onset = stability_map(resolved, [2.0, 2.4], [0.3, 0.6], enc.froude_number, enc.heading, method="floquet")
    for fig in (figures.coupled_time_series_figure(series), figures.stability_map_figure(onset)):
        titles = figure_titles(fig)
        plt.close(fig)
        assert "MV Test" in titles and "representative" not in titles, titles


def test_user_ship_report_header_carries_its_name(own_model):
    model, resolved = own_model
    page = render_report(report_study(model, resolved=resolved, ratios=[2.0, 2.4], amplitudes=[0.3, 0.6]))
    assert "<h1>shiproll report: MV Test</h1>" in page and "<title>shiproll report: MV Test</title>" in page


def test_study_file_name_or_else_its_file_name_titles_the_roll_figure(capsys, tmp_path):
    assert run(capsys, "presets", "export", "trawler", tmp_path)[0] == 0
    text = (tmp_path / "trawler.toml").read_text()
    named = tmp_path / "named.toml"
    named.write_text(text.replace('name = "trawler-like ship (representative, not the TS of Neves et al. 2007)"',
                                  'name = "MV Test"'))
    unnamed = tmp_path / "my_trawler.toml"
    unnamed.write_text("\n".join(line for line in text.splitlines() if not line.startswith("name =")))
    for path, expected in ((named, "MV Test"), (unnamed, "my_trawler")):
        out = tmp_path / f"{path.stem}.nc"
        assert run(capsys, "roll", "simulate", path, "--duration", "20", "--out", out)[0] == 0
        with xr.open_dataset(out, engine="h5netcdf") as ds:
            fig = figures.roll_history_figure(ds.load())
        titles = figure_titles(fig)
        plt.close(fig)
        assert titles.startswith(f"{expected}: roll from") and "representative" not in titles, titles


# ------------------------------------------------------------------------ a Capytaine run said so
SMALL = ['--frequencies', '0.8:1.0:2', '--panel-size', '1.5']


def test_capytaine_run_says_so_with_progress_and_cache_and_keeps_stdout_json(tmp_path):
    """A real `shiproll` process: the first run says on stderr what Capytaine computes, for which hull,
    how many frequencies and where it caches it, its progress per frequency and that it cached it;
    the second reads the cache and says so in one line; stdout is the JSON summary alone both times."""
    path = hull_file(tmp_path, 'form = "trawler"\nlength = 23.1\nname = "MV Test hull"', "displacement = 187000.0\nkg = 2.7\n")
    cache = tmp_path / "cache"
    command = [sys.executable, "-m", "shiproll.interfaces.cli", "hull", "hydrodynamics", str(path), *SMALL,
               "--cache", str(cache), "--json"]
    first = subprocess.run(command, capture_output=True, text=True, env=os.environ.copy())
    assert first.returncode == 0, first.stderr
    cached = list(cache.glob("bem-*.nc"))
    assert len(cached) == 1
    lines = first.stderr.splitlines()
    start = [line for line in lines if "computing added mass and radiation damping with Capytaine for MV Test hull" in line]
    assert len(start) == 1 and "2 frequencies" in start[0] and "draft" in start[0] and str(cached[0]) in start[0]
    assert any("(1 of 2)" in line for line in lines) and any("(2 of 2)" in line for line in lines)
    assert any(f"cached in {cached[0]}" in line for line in lines[lines.index(start[0]) + 1:])
    summary = json.loads(first.stdout)
    second = subprocess.run(command, capture_output=True, text=True, env=os.environ.copy())
    assert second.returncode == 0 and json.loads(second.stdout) == summary
    assert second.stderr.count("\n") == 1 and f"read from the cache {cached[0]}" in second.stderr, second.stderr


def test_a_model_without_a_table_reports_its_capytaine_run(tmp_path, monkeypatch):
    """The chain a coupled command uses (its model's hydrodynamic table) passes the reports through;
    here with two frequencies and large panels instead of the bundled table's 32 at 0.7 m."""
    from shiproll.studies import hydrodynamics as hd

    monkeypatch.setattr(hd, "TRAWLER_FREQUENCIES", np.array([0.8, 1.0]))
    monkeypatch.setattr(hd, "TRAWLER_WAVE_FREQUENCIES", np.array([1.0]))
    monkeypatch.setattr(hd, "TRAWLER_PANEL_SIZE", 1.5)
    monkeypatch.setenv("SHIPROLL_CACHE", str(tmp_path / "cache"))
    hull_file(tmp_path, 'form = "trawler"\nlength = 23.1', "displacement = 187000.0\nkg = 2.7\n")
    model_path = tmp_path / "model.toml"
    model_path.write_text('[model]\nkind = "heave-roll-pitch"\n[ship]\nhull = "hull.toml"\nroll_radius_of_gyration = 2.12\n'
                          'roll_damping_ratio = 0.05\npitch_radius_of_gyration = 5.8\n')
    notes, steps = [], []

    class Progress:
        def __init__(self, label):
            self.label = label

        def __enter__(self):
            return lambda done, total: steps.append((self.label, done, total))

        def __exit__(self, *exc):
            return False

    table = hydrodynamic_table(load_model_file(model_path), progress=Progress, notify=notes.append)
    assert table["frequency"].values.tolist() == [0.8, 1.0] and table.sizes["wave_frequency"] == 1
    assert len(notes) == 2 and "with Capytaine for trawler-like form, length 23.1 m" in notes[0]
    assert "2 frequencies" in notes[0] and "cached in" in notes[1]
    assert [s[1:] for s in steps] == [(1, 2), (2, 2)]
    notes.clear()
    hydrodynamic_table(load_model_file(model_path), progress=Progress, notify=notes.append)
    assert len(notes) == 1 and "read from the cache" in notes[0] and len(steps) == 2  # nothing solved again
