"""One preset namespace: the registry, `presets list`, `presets export`, and `--preset` by kind."""

import json
import tomllib
from dataclasses import asdict

import numpy as np
import pytest

from shiproll.descriptions.files import HullShip, hull_loading_file, load_study
from shiproll.descriptions.hull import read_offsets
from shiproll.descriptions.presets import (
    KINDS,
    PRESET_REGISTRY,
    SHIP_TANK,
    TANK,
    TANK_PRESETS,
    hull_preset,
    preset_names,
    preset_path,
    tank_preset,
)
from shiproll.interfaces.cli import main
from shiproll.interfaces.cli._common import PresetOption, cli
from shiproll.studies.ship import resolve_study


def run(capsys, *args):
    code = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


def preset_options():
    """(command words, option) for every --preset-like option of the command tree."""
    found = []

    def walk(command, path):
        for name, sub in getattr(command, "commands", {}).items():
            walk(sub, [*path, name])
        for param in getattr(command, "params", []):
            if isinstance(param, PresetOption):
                found.append((tuple(path), param))

    walk(cli, [])
    return found


def test_registry_names_kinds_and_one_line_descriptions():
    assert set(KINDS) == {"study", "ship+tank", "hull", "tank", "linear system"}
    for name, preset in PRESET_REGISTRY.items():
        assert preset.name == name and preset.kind in KINDS
        assert preset.description and "\n" not in preset.description and "seed" not in preset.description.lower()
    with (preset_path("trawler").parent / "tanks.toml").open("rb") as fh:
        assert TANK_PRESETS == tuple(tomllib.load(fh)) == preset_names(TANK)
    assert PRESET_REGISTRY["omae2011"].description == tank_preset("omae2011").source  # the file's own provenance


def test_presets_list_json_and_text(capsys):
    code, out, _ = run(capsys, "presets", "list", "--json")
    entries = {e["name"]: e for e in json.loads(out)["presets"]}
    assert code == 0 and set(entries) == set(PRESET_REGISTRY)
    assert entries["trawler-tank"]["kind"] == SHIP_TANK and "tank rao" in entries["trawler-tank"]["commands"]
    assert "tank info" in entries["omae2011"]["commands"] and "tank rao" not in entries["omae2011"]["commands"]
    assert entries["trawler"]["exports"] == ["trawler.toml", "trawler_hull.toml", "trawler_hull.csv"]
    code, out, _ = run(capsys, "presets", "list")
    assert code == 0 and all(name in out for name in PRESET_REGISTRY)
    code, out, _ = run(capsys, "presets", "list", "--kind", "tank", "--json")
    assert [e["name"] for e in json.loads(out)["presets"]] == list(TANK_PRESETS)


def test_export_study_writes_its_hull_and_loads_from_there(capsys, tmp_path):
    code, out, _ = run(capsys, "presets", "export", "trawler", tmp_path / "mine", "--json")
    assert code == 0 and {p.name for p in (tmp_path / "mine").iterdir()} == {"trawler.toml", "trawler_hull.toml",
                                                                              "trawler_hull.csv"}
    raw = load_study(tmp_path / "mine" / "trawler.toml")
    assert isinstance(raw.ship, HullShip) and raw.ship.hull_file.parent == tmp_path / "mine"
    mine, bundled = resolve_study(raw), resolve_study(load_study(preset_path("trawler")))
    assert mine.ship.gm == pytest.approx(bundled.ship.gm, rel=1e-12)
    assert mine.parametric.delta_gm == pytest.approx(bundled.parametric.delta_gm, rel=1e-12)
    # the exported copy is a FILE for the commands of its kind
    code, out, _ = run(capsys, "mathieu", "params", tmp_path / "mine" / "trawler.toml", "--json")
    assert code == 0 and json.loads(out)["delta_gm"] == pytest.approx(bundled.parametric.delta_gm, rel=1e-12)


def test_export_every_preset_loads(capsys, tmp_path):
    for name, preset in PRESET_REGISTRY.items():
        folder = tmp_path / name
        code, out, err = run(capsys, "presets", "export", name, folder, "--json")
        assert code == 0, err
        first = folder / json.loads(out)["files"][0].rsplit("/", 1)[-1]
        if preset.kind == TANK:
            assert asdict(load_study(first).tank) == asdict(tank_preset(name))
        elif preset.kind == "hull" and not preset.file:
            bundled, copy = hull_preset(name), read_offsets(first)
            assert np.allclose(copy.stations, bundled.stations)
            assert all(np.allclose(a[1], b[1]) for a, b in zip(copy.sections, bundled.sections))
        elif preset.kind == "hull":
            assert hull_loading_file(first).kg == hull_loading_file(preset_path(name)).kg
        elif preset.kind == "linear system":
            assert np.array_equal(load_study(first).linear.stiffness, load_study(preset_path(name)).linear.stiffness)
        else:
            assert resolve_study(load_study(first)).ship.gm > 0


def test_export_refuses_to_overwrite(capsys, tmp_path):
    assert run(capsys, "presets", "export", "trawler", tmp_path)[0] == 0
    # the ship + tank study names the same hull: an identical file is kept, the new one written
    code, out, _ = run(capsys, "presets", "export", "trawler-tank", tmp_path, "--json")
    assert code == 0 and json.loads(out)["already_there"] == [str(tmp_path / n) for n in ("trawler_hull.toml",
                                                                                          "trawler_hull.csv")]
    hull = tmp_path / "trawler_hull.toml"
    hull.write_text(hull.read_text() + "# my edit\n")
    (tmp_path / "trawler.toml").unlink()
    code, out, err = run(capsys, "presets", "export", "trawler", tmp_path)
    assert code == 2 and out == "" and err.count("\n") == 1 and "trawler_hull.toml" in err and "overwrite" in err
    assert not (tmp_path / "trawler.toml").exists() and hull.read_text().endswith("# my edit\n")  # nothing written


@pytest.mark.parametrize("args,message", [
    (["presets", "export", "nope", "x"], "antisymmetric-example"),
    (["presets", "export", "trawler", "/no/such/folder/x"], "does not exist"),
])
def test_export_bad_input(capsys, tmp_path, args, message):
    code, out, err = run(capsys, *args)
    assert code == 2 and out == "" and err.count("\n") == 1 and message in err


def test_every_preset_option_takes_exactly_its_kinds(capsys):
    options = preset_options()
    commands = {" ".join(path) for path, _ in options}
    assert commands >= {"mathieu params", "roll simulate", "roll steady", "linear", "tank info", "tank response",
                        "tank rao", "tank tuning", "forced", "hull info", "hull gz", "hull gm-wave", "hull mesh",
                        "hull hydrodynamics", "hull coefficients"}
    for path, option in options:
        valid = preset_names(*option.kinds)
        assert valid and all(name in option.help for name in valid), (path, option.help)
        for name in PRESET_REGISTRY:
            if name in valid:
                continue
            code, out, err = run(capsys, *path, option.opts[0], name)
            assert code == 2 and out == "" and err.count("\n") == 1, (path, name, err)
            assert option.opts[0] in err and all(v in err for v in valid) and repr(name) in err
    kinds = {" ".join(path): set(option.kinds) for path, option in options}
    assert kinds["tank info"] == kinds["tank response"] == kinds["forced"] == {TANK, SHIP_TANK}
    assert kinds["tank rao"] == kinds["tank tuning"] == {SHIP_TANK}


def test_tank_info_takes_a_ship_and_tank_preset(capsys):
    code, out, _ = run(capsys, "tank", "info", "--preset", "trawler-tank", "--json")
    with_ship = json.loads(out)
    code_file, out_file, _ = run(capsys, "tank", "info", preset_path("trawler-tank"), "--json")
    assert code == code_file == 0 and with_ship == json.loads(out_file)
    assert with_ship["fluid_mass_fraction"] == pytest.approx(0.03, rel=0.01) and "side_clearance" in with_ship


def test_hull_commands_take_the_trawler_hull_with_its_loading(capsys):
    code, out, _ = run(capsys, "hull", "info", "--preset", "trawler-hull", "--json")
    assert code == 0 and json.loads(out)["gm"] == pytest.approx(0.370, abs=5e-4)
    # the default ship's study presets name its hull: the hull commands take them, with the loading
    for name in ("trawler", "trawler-tank"):
        code, again, _ = run(capsys, "hull", "info", "--preset", name, "--json")
        assert code == 0 and json.loads(again) == json.loads(out)
    code, out, err = run(capsys, "hull", "info", "--preset", "omae2011", "--json")
    assert code == 2 and "trawler-hull" in err and "(a tank preset)" in err
