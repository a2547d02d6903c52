"""Tank design search (``shiproll design``, issue 10 item 5): the config and its one-line errors; the
search against a brute-force evaluation of the same grid (every map computed again task by task,
the best chosen by hand, the refinement grid built by hand); the deadweight limit and the bounds;
the trade-off front; the no-tank reference against the plain map without tank; the same numbers
in this process and on a two-worker LocalCluster; the CLI's JSON, files and errors; the report's
design section."""

import itertools
import json
import math
import re

import numpy as np
import pytest
import xarray as xr

from shiproll.descriptions.coupled import load_model_file
from shiproll.descriptions.design import load_design_config
from shiproll.descriptions.presets import COUPLED, preset_path
from shiproll.descriptions.sweep import load_sweep_config
from shiproll.errors import ShiprollInputError, ShiprollWarning
from shiproll.interfaces import figures
from shiproll.studies import design as dz
from shiproll.studies import sweep as sw
from shiproll.studies.coupled import resolve_model, stability_map
from shiproll.studies.coupled_design import without_tank
from shiproll.studies.hydrodynamics import precomputed_trawler

from cli_helpers import one_line_error, run

GRID = """[grid]
frequency_ratio = "1.8:2.8:6"
wave_amplitude = "0.2:1.0:4"
"""
DESIGN = """[design]
tuning = [0.6, 1.4]
mass_ratio = [0.005, 0.03]
damping = [0.05, 0.2]
max_mass_ratio = 0.02
froude_numbers = [0.2, 0.3]
points = 2
refine = 1
"""
TWO_DESIGNS = "[design]\ntuning = [0.6, 1.0]\nmass_ratio = [0.03, 0.03]\ndamping = [0.2, 0.2]\npoints = 2\nrefine = 0\n"
RATIOS, AMPLITUDES = np.linspace(1.8, 2.8, 6), np.linspace(0.2, 1.0, 4)


# The default ship with less roll damping (zeta 0.03 for 0.05; the hull's own Ikeda estimate is lower still): with
# the Froude-Krylov pressure decaying with depth it has parametric roll on GRID at both speeds (at 0.05, at Fn 0.3 only)
LIGHT_MODEL = "light_trawler_model.toml"
# the same on the zero-speed radiation, where 3 % tanks clear the maps at both speeds (with the forward-speed
# terms of Salvesen, Tuck & Faltinsen they leave 0.05-0.16 of the Fn 0.3 map unstable)
ZERO_SPEED_MODEL = "light_trawler_model_zero_speed.toml"
# the default model as bundled (the hull's Ikeda damping at each speed)
DEFAULT_MODEL = "default_trawler_model.toml"


def write(folder, name, design=DESIGN, head=f'model = "{LIGHT_MODEL}"', grid=GRID):
    path = folder / name
    path.write_text(f"{head}\n{grid}{design}")
    return path


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    folder = tmp_path_factory.mktemp("design")
    text = preset_path("trawler", COUPLED).read_text()
    hull = preset_path("trawler", COUPLED).parent / "trawler_hull.toml"
    # a flat, light damping given explicitly: these tests need parametric roll for the tank to suppress
    light = text.replace('\nroll_damping = "ikeda"\n', "\nroll_damping_ratio = 0.03\n")
    assert light != text
    (folder / LIGHT_MODEL).write_text(light.replace('hull = "trawler_hull.toml"', f'hull = "{hull}"'))
    zero_speed = (folder / LIGHT_MODEL).read_text().replace("[model]\n", '[model]\nradiation = "zero-speed"\n', 1)
    assert "zero-speed" in zero_speed
    (folder / ZERO_SPEED_MODEL).write_text(zero_speed)
    (folder / DEFAULT_MODEL).write_text(text.replace('hull = "trawler_hull.toml"', f'hull = "{hull}"'))
    return folder


@pytest.fixture(scope="module")
def config(folder):
    return load_design_config(write(folder, "design.toml"))


@pytest.fixture(scope="module")
def result(config):
    return dz.design_search(config)


# ------------------------------------------------------------------------------------------ config

def test_config_defaults_and_grid(folder, config):
    assert config.sweep.method == "floquet"  # the default of a design search
    assert config.froude_numbers == (0.2, 0.3) and config.max_mass_ratio == 0.02 and config.objective == "mean_unstable_area"
    assert config.coarse_values("tuning") == (0.6, 1.4) and config.spacing("mass_ratio") == pytest.approx(0.025)
    plain = load_design_config(write(folder, "plain.toml", "[design]\ntuning = [0.8, 1.2]\nmass_ratio = [0.02, 0.04]\n"
                                                           "damping = [0.2, 0.2]\n"))
    assert (plain.points, plain.refine, plain.max_mass_ratio) == (5, 1, 0.04)  # the limit defaults to the upper bound
    assert plain.froude_numbers == (0.3,)  # the model's [waves]
    assert plain.coarse_values("damping") == (0.2,)  # lo = hi fixes it
    np.testing.assert_allclose(plain.coarse_values("tuning"), [0.8, 0.9, 1.0, 1.1, 1.2], rtol=0, atol=1e-12)
    assert dict(plain.sweep.parameters)["tank.tuning"] == plain.coarse_values("tuning")
    # a fixed parameter stays fixed in the refinement; the others move by half the coarse spacing
    refined = dz.refined_designs(plain, (1.0, 0.03, 0.2), 1)
    assert sorted({d[2] for d in refined}) == [0.2] and len(refined) == 9
    assert sorted({d[0] for d in refined}) == [0.95, 1.0, 1.05] and sorted({d[1] for d in refined}) == [0.0275, 0.03, 0.0325]


def test_bundled_example_loads():
    example = load_design_config(preset_path("trawler", COUPLED).parent / "trawler_design.toml")
    assert (example.points, example.refine, example.max_mass_ratio, example.froude_numbers) == (3, 1, 0.03, (0.2, 0.3))
    assert example.sweep.method == "floquet" and example.sweep.source == "preset trawler"
    assert example.objective == "largest_growth_rate"  # every tank in its bounds clears the maps: the area would tie
    assert len(dz.coarse_designs(example)) == 27


@pytest.mark.parametrize("design, words", [
    ("", ["[design]", "expected a table", "received none"]),
    ("[design]\ntuning = [0.8, 1.2]\nmass_ratio = [0.02, 0.04]\n", ["damping", "expected a bound", "received none"]),
    (DESIGN + "speed = 3\n", ["unknown key 'speed'"]),
    (DESIGN.replace("[0.6, 1.4]", "[1.4, 0.6]"), ["tuning", "lo <= hi", "[1.4, 0.6]"]),
    (DESIGN.replace("[0.6, 1.4]", "0.6"), ["tuning", "expected [lo, hi]", "0.6"]),
    (DESIGN.replace("[0.6, 1.4]", "[0.0, 1.4]"), ["tuning", "> 0", "0.0"]),
    (DESIGN.replace("[0.005, 0.03]", "[1, 3]"), ["mass_ratio", "a fraction, not a percentage", "received 1"]),
    (DESIGN.replace("[0.05, 0.2]", "[0.05, 1.2]"), ["damping", "from 0 to 1", "1.2"]),
    (DESIGN.replace("max_mass_ratio = 0.02", "max_mass_ratio = 0.001"), ["max_mass_ratio", "lower bound", "0.001"]),
    (DESIGN.replace("max_mass_ratio = 0.02", "max_mass_ratio = 2"), ["max_mass_ratio", "between 0 and 1", "2"]),
    (DESIGN.replace("[0.2, 0.3]", "[]"), ["froude_numbers", "non-empty list", "[]"]),
    (DESIGN.replace("[0.2, 0.3]", "[0.2, 0.2]"), ["froude_numbers", "distinct", "[0.2, 0.2]"]),
    (DESIGN.replace("[0.2, 0.3]", "[0.2, 1.3]"), ["froude_numbers", "0 <= Fn < 1", "1.3"]),
    (DESIGN + 'objective = "area"\n', ["objective", "mean_unstable_area", "'area'"]),
    (DESIGN.replace("points = 2", "points = 1"), ["points", "whole number >= 2", "received 1"]),
    (DESIGN.replace("points = 2", "points = 2.5"), ["points", "whole number >= 2", "2.5"]),
    (DESIGN.replace("refine = 1", "refine = -1"), ["refine", "whole number >= 0", "-1"]),
])
def test_bad_design_tables(folder, design, words):
    with pytest.raises(ShiprollInputError) as info:
        load_design_config(write(folder, "bad.toml", design))
    message = str(info.value)
    assert "\n" not in message and all(w in message for w in words), message


def test_bad_config_sources(folder):
    with pytest.raises(ShiprollInputError, match=r"unknown key or section 'sweep'"):
        load_design_config(write(folder, "with_sweep.toml", DESIGN + '[sweep]\n"tank.tuning" = [1.0]\n'))
    with pytest.raises(ShiprollInputError, match=r"\[map\]: method: expected one of"):
        load_design_config(write(folder, "method.toml", DESIGN + '[map]\nmethod = "fast"\n'))
    text = preset_path("trawler", COUPLED).read_text()
    head, tail = text.split("[tank]")
    bare = head.replace("heave-roll-pitch-tank", "heave-roll-pitch") + "[waves]" + tail.split("[waves]")[1]
    hull = preset_path("trawler", COUPLED).parent / "trawler_hull.toml"
    (folder / "bare.toml").write_text(bare.replace('hull = "trawler_hull.toml"', f'hull = "{hull}"'))
    with pytest.raises(ShiprollInputError, match=r"has no tank to design.*received 'heave-roll-pitch'"):
        load_design_config(write(folder, "no_tank.toml", head='model = "bare.toml"'))


# ------------------------------------------------------------------------------------------ search

def brute_objective(config, design, measure="unstable_area", over=np.mean):
    """The objective of one design, each speed's map evaluated by itself (``evaluate_task``), its
    ``measure`` averaged over the speeds; None if the design is over the deadweight limit or does not fit."""
    if design[1] > config.max_mass_ratio:
        return None
    areas = []
    for fn in config.froude_numbers:
        values = (("tank.tuning", design[0]), ("tank.mass_ratio", design[1]), ("tank.damping", design[2]),
                  ("waves.froude_number", fn))
        task = sw.evaluate_task(config.sweep, sw.SweepTask(0, (), values))
        if int(task["feasible"]) != 1:
            return None
        areas.append(float(task[measure]))
    return float(over(areas))


def brute_best(config, designs):
    """The best of ``designs`` by hand: smallest objective, then smaller mass, then the order given."""
    scored = [(brute_objective(config, d), d[1], i, d) for i, d in enumerate(designs)]
    return min((s for s in scored if s[0] is not None), key=lambda s: s[:3])


def test_search_equals_a_brute_force_of_the_same_grid(config, result):
    coarse = list(itertools.product((0.6, 1.4), (0.005, 0.03), (0.05, 0.2)))
    objective, _, _, best = brute_best(config, coarse)
    # the refinement round by hand: the coarse best and its neighbours at half the coarse spacing
    steps = (0.4, 0.0125, 0.075)
    axes = [[round(c + k * h, 12) for k in (-1, 0, 1) if lo - 1e-12 <= c + k * h <= hi + 1e-12]
            for c, h, (lo, hi) in zip(best, steps, ((0.6, 1.4), (0.005, 0.03), (0.05, 0.2)))]
    refined = [d for d in itertools.product(*axes) if d not in coarse]
    evaluated = list(zip(result["tuning_ratio"].values, result["mass_ratio"].values, result["damping_ratio"].values))
    np.testing.assert_allclose(evaluated, coarse + refined, rtol=0, atol=1e-12)
    assert result["refinement_round"].values.tolist() == [0] * len(coarse) + [1] * len(refined)
    everything = coarse + refined
    for i, d in enumerate(everything):
        expected = brute_objective(config, d)
        got = result["objective"].values[i]
        assert (math.isnan(got) if expected is None else got == expected), (d, got, expected)
    best_objective, _, best_index, best_design = brute_best(config, everything)
    assert int(result["best_design"]) == best_index
    assert float(result["best_objective"]) == best_objective
    np.testing.assert_allclose([float(result[f"best_{k}"]) for k in ("tuning_ratio", "mass_ratio", "damping_ratio")],
                               best_design, rtol=0, atol=1e-12)
    # maps: 2 without tank, and 2 per design mapped (within the deadweight limit)
    mapped = int((result["status"] == dz.EVALUATED).sum())
    assert int(result["maps_computed"]) == 2 + 2 * mapped and int(result["designs_evaluated"]) == mapped
    assert float(result["best_objective"]) <= float(result["no_tank_objective"])


def test_best_respects_the_deadweight_limit_and_the_bounds(config, result):
    over = result["mass_ratio"].values > config.max_mass_ratio
    assert over.any() and (result["status"].values[over] == dz.OVER_DEADWEIGHT).all()
    assert np.isnan(result["objective"].values[over]).all()
    assert float(result["best_mass_ratio"]) <= config.max_mass_ratio
    for name, var in (("tuning", "tuning_ratio"), ("mass_ratio", "mass_ratio"), ("damping", "damping_ratio")):
        lo, hi = config.bound(name)
        assert (result[var].values >= lo).all() and (result[var].values <= hi).all()
    # the best tank as built: its fluid mass is the asked share of the displacement, its tuning the asked one
    assert float(result["best_fluid_mass"]) == pytest.approx(float(result["best_mass_ratio"]) * float(result["displacement"]),
                                                             rel=1e-4)
    assert float(result["best_tank_length"]) > 0 and float(result["best_tank_duct_height"]) > 0


def test_trade_off_front(result):
    feasible = result["status"].values == dz.EVALUATED
    masses = np.unique(result["mass_ratio"].values[feasible])
    np.testing.assert_array_equal(result["front_mass_ratio"], masses)
    front = result["front_objective"].values
    assert (np.diff(front) <= 0).all()  # more fluid allowed never gives a worse best
    for j, m in enumerate(masses):
        allowed = feasible & (result["mass_ratio"].values <= m)
        assert front[j] == np.min(result["objective"].values[allowed])
        at = feasible & (result["mass_ratio"].values == m)
        assert result["smallest_objective_at_mass"].values[j] == np.min(result["objective"].values[at])
    assert front[-1] == float(result["best_objective"])


def test_trade_off_front_of_a_known_set():
    """Mass 0.01: 0.3 and 0.5; 0.02: 0.4 (worse than the lighter best); 0.03: 0.1; 0.04 infeasible."""
    masses, at_mass, front = dz.trade_off_front([0.02, 0.01, 0.03, 0.01, 0.04], [0.4, 0.5, 0.1, 0.3, 0.0],
                                                [True, True, True, True, False])
    np.testing.assert_array_equal(masses, [0.01, 0.02, 0.03])
    np.testing.assert_array_equal(at_mass, [0.3, 0.4, 0.1])
    np.testing.assert_array_equal(front, [0.3, 0.3, 0.1])


def test_no_tank_reference_is_the_plain_map_without_tank(folder, config, result):
    model = load_model_file(folder / LIGHT_MODEL)
    bare = resolve_model(without_tank(model), table=precomputed_trawler())
    for j, fn in enumerate(config.froude_numbers):
        plain = stability_map(bare, RATIOS, AMPLITUDES, fn, math.pi, run=config.sweep.base_model().run, method="floquet")
        assert result["no_tank_unstable_area"].values[j] == plain.attrs["unstable_area"]
    assert (result["no_tank_unstable_area"].values > 0).all()  # the ship without tank has parametric roll here
    expected = 100 * (1 - result["best_unstable_area"].values / result["no_tank_unstable_area"].values)
    np.testing.assert_allclose(result["unstable_area_reduction"].values, expected, rtol=1e-12)


def test_a_tuned_tank_beats_a_detuned_one(folder):
    """The default tank (3 %, eta_t 0.2) at Fn 0.3 on the default model: tuned to w4 it leaves a third of
    the unstable region that a tank tuned to 0.6 w4 leaves (Neves et al. (2007) Fig. 9 in kind: the tuning
    matters; with the light flat damping both leave the same on this coarse grid)."""
    ds = dz.design_search(load_design_config(write(folder, "tuning.toml", TWO_DESIGNS,
                                                   head=f'model = "{DEFAULT_MODEL}"')))
    assert ds["objective"].values[0] > ds["objective"].values[1]
    assert float(ds["best_tuning_ratio"]) == 1.0
    assert float(ds["objective_reduction"]) > 0


def test_reduction_against_no_tank(folder):
    """A detuned tank (0.6 w4) leaves part of the unstable area: the reduction is the share removed."""
    ds = dz.design_search(load_design_config(write(folder, "detuned.toml", TWO_DESIGNS.replace("[0.6, 1.0]", "[0.6, 0.6]"))))
    best, bare = float(ds["best_objective"]), float(ds["no_tank_objective"])
    assert 0 < best < bare
    assert float(ds["objective_reduction"]) == pytest.approx(100 * (1 - best / bare), rel=1e-12)
    assert ds["unstable_area_reduction"].values[0] == pytest.approx(100 * (1 - best / bare), rel=1e-12)  # one speed


def test_growth_rate_objective_ranks_designs_that_leave_no_unstable_area(folder):
    """Two 3 % tanks at Fn 0.2 and 0.3 that both clear the maps (unstable area 0, a tie the lighter or
    first design would win): by the largest Floquet growth rate over the maps and the speeds the tank
    tuned to w4 has the wider margin than the one tuned to 0.9 w4; both are negative (every cell
    stable), and the ship without a tank, whose Fn 0.3 map has an unstable region, has a positive one (on
    the zero-speed radiation, where such a tie exists)."""
    design = (TWO_DESIGNS.replace("[0.6, 1.0]", "[0.9, 1.0]") + 'objective = "largest_growth_rate"\n'
              + "froude_numbers = [0.2, 0.3]\n")
    config = load_design_config(write(folder, "growth.toml", design, head=f'model = "{ZERO_SPEED_MODEL}"'))
    ds = dz.design_search(config)
    assert (ds["unstable_area"].values == 0).all() and ds["no_tank_unstable_area"].values[-1] > 0
    for i, d in enumerate(zip(ds["tuning_ratio"].values, ds["mass_ratio"].values, ds["damping_ratio"].values)):
        assert ds["objective"].values[i] == brute_objective(config, d, "largest_growth_rate", over=np.max)
    bare = [sw.evaluate_task(config.sweep, sw.SweepTask(0, (), (("tank.present", 0), ("waves.froude_number", fn))))
            for fn in (0.2, 0.3)]
    assert float(ds["no_tank_objective"]) == max(float(b["largest_growth_rate"]) for b in bare)
    assert all(float(b["largest_growth_rate"]) == float(b["growth_rate"].max()) for b in bare)
    tuned, detuned = ds["objective"].values[1], ds["objective"].values[0]
    assert tuned < detuned < 0 < float(ds["no_tank_objective"])
    assert int(ds["best_design"]) == 1 and float(ds["best_objective"]) == tuned
    assert float(ds["objective_change"]) == tuned - float(ds["no_tank_objective"])
    assert np.isnan(float(ds["objective_reduction"]))  # a rate has no zero to count a share from
    assert ds["objective"].attrs["units"] == "1/s" and ds["front_objective"].attrs["units"] == "1/s"
    summary = dz.design_summary(ds)
    assert summary["units"]["objective"] == "1/s" and max(r["largest_growth_rate_best"] for r in summary["per_speed"]) == tuned
    fig = figures.design_trade_off_figure(ds)
    assert fig.axes[0].get_ylabel().endswith("[1/s]")
    low, high = fig.axes[0].get_ylim()
    assert low < tuned and high > float(ds["no_tank_objective"])  # every level on the figure
    from shiproll.interfaces.report import _design_section

    section = _design_section(ds, lambda fig, caption, alt: caption)
    assert "widest stability margin, the most negative largest growth rate" in section and "[1/s]" in section


def test_a_design_without_a_finite_objective_is_not_ranked(folder, monkeypatch):
    """A design whose Floquet maps failed in every cell (made to, here) has no growth rate: it is
    recorded, not chosen and not on the trade-off front, and the text output still prints."""
    from shiproll.interfaces.cli.design import design_lines

    real = dz.sweep_unstable_areas

    def failing_first_design(config, tasks, **kwargs):  # the first evaluated: a NaN there would stay a min()'s pick
        ds = real(config, tasks, **kwargs)
        first = np.array([dict(t.values).get("tank.tuning") == 0.8 for t in tasks])
        ds["largest_growth_rate"].values[first] = np.nan
        return ds

    monkeypatch.setattr(dz, "sweep_unstable_areas", failing_first_design)
    design = TWO_DESIGNS.replace("[0.6, 1.0]", "[0.8, 1.0]") + 'objective = "largest_growth_rate"\n'
    ds = dz.design_search(load_design_config(write(folder, "growth_nan.toml", design)))
    assert np.isnan(ds["objective"].values[0]) and np.isfinite(ds["objective"].values[1])
    assert int(ds["best_design"]) == 1 and ds["front_objective"].values.tolist() == [ds["objective"].values[1]]
    assert any(line.startswith("best: w_t/w4 = 1,") for line in design_lines(dz.design_summary(ds)))


def _maps_by_hand(areas, unbuildable=(), failed=None):
    """A stand-in for the sweep's maps: the unstable area of each design (tuning, mass ratio) given by
    hand (the ship without tank: 0.5 m), feasible but for the (tuning, mass ratio, Froude number) in
    ``unbuildable``, the share of failed cells of its maps by hand (``failed``, default none); no map
    computed."""
    failed = failed or {}

    def maps(config, tasks, **kwargs):
        values = [dict(t.values) for t in tasks]
        keys = [(v.get("tank.tuning"), v.get("tank.mass_ratio")) for v in values]
        feasible = [0 if (*k, v["waves.froude_number"]) in unbuildable else 1 for k, v in zip(keys, values)]
        return xr.Dataset({"unstable_area": ("task", np.array([areas.get(k, 0.5) if f else np.nan
                                                               for k, f in zip(keys, feasible)])),
                           "largest_growth_rate": ("task", np.full(len(tasks), np.nan)),
                           "failed_fraction": ("task", np.array([failed.get(k, 0.0) if f else np.nan
                                                                 for k, f in zip(keys, feasible)])),
                           "feasible": ("task", np.array(feasible, dtype=np.int8))})
    return maps


def _by_hand_design(folder, name, masses="[0.02, 0.03]", extra=""):
    design = (f"[design]\ntuning = [0.8, 1.0]\nmass_ratio = {masses}\ndamping = [0.2, 0.2]\npoints = 2\nrefine = 0\n"
              f"froude_numbers = [0.2, 0.3]\n{extra}")
    return load_design_config(write(folder, name, design))


def test_a_tie_goes_to_the_smaller_fluid_mass_then_to_the_first_evaluated(folder, monkeypatch):
    """Designs in the order evaluated (tuning slowest): (0.8, 2 %), (0.8, 3 %), (1.0, 2 %), (1.0, 3 %).
    Unstable areas given here (maps by hand, not computed): 0.3, 0.1, 0.1, 0.2 m. The 3 % tank at 0.8
    and the 2 % one at 1.0 tie at 0.1 m: the lighter wins though evaluated later. Then the areas
    0.3, 0.1, 0.3, 0.1: the two 3 % tanks tie at the same fluid mass, and the first evaluated wins."""
    config = _by_hand_design(folder, "ties.toml")
    for areas, best in (({(0.8, 0.02): 0.3, (0.8, 0.03): 0.1, (1.0, 0.02): 0.1, (1.0, 0.03): 0.2}, 2),
                        ({(0.8, 0.02): 0.3, (0.8, 0.03): 0.1, (1.0, 0.02): 0.3, (1.0, 0.03): 0.1}, 1)):
        monkeypatch.setattr(dz, "sweep_unstable_areas", _maps_by_hand(areas, failed={(0.8, 0.03): 0.25}))
        ds = dz.design_search(config)
        assert ds["objective"].values.tolist() == [areas[d] for d in ((0.8, 0.02), (0.8, 0.03), (1.0, 0.02), (1.0, 0.03))]
        assert int(ds["best_design"]) == best and float(ds["best_objective"]) == 0.1
        # the failed cells of a design's maps are counted apart: in its failed fraction, not its area
        assert ds["failed_fraction"].values.tolist() == [[0.0, 0.0], [0.25, 0.25], [0.0, 0.0], [0.0, 0.0]]
        assert ds["best_failed_fraction"].values.tolist() == [0.25 if best == 1 else 0.0] * 2


def test_a_design_at_the_deadweight_limit_is_mapped_one_over_it_is_not(folder, monkeypatch):
    """The limit is the largest fluid mass allowed: a 3 % tank under max_mass_ratio = 0.03 is mapped
    (and, with the smallest area, is the best); under 0.025 it is over the limit, recorded, not mapped."""
    areas = {(0.8, 0.02): 0.3, (0.8, 0.03): 0.1, (1.0, 0.02): 0.2, (1.0, 0.03): 0.4}
    monkeypatch.setattr(dz, "sweep_unstable_areas", _maps_by_hand(areas))
    at_limit = dz.design_search(_by_hand_design(folder, "at_limit.toml", extra="max_mass_ratio = 0.03\n"))
    assert at_limit["status"].values.tolist() == [dz.EVALUATED] * 4 and int(at_limit["best_design"]) == 1
    over = dz.design_search(_by_hand_design(folder, "over_limit.toml", extra="max_mass_ratio = 0.025\n"))
    assert over["status"].values.tolist() == [dz.EVALUATED, dz.OVER_DEADWEIGHT] * 2
    assert int(over["best_design"]) == 2 and int(over["maps_computed"]) == 2 + 2 * 2


def test_a_design_that_cannot_be_built_at_one_speed_is_not_evaluated(folder, monkeypatch):
    """The 3 % tank at 0.8 has the smallest area at Fn 0.2 but cannot be mapped at Fn 0.3: its objective
    (over every speed) does not exist; it is recorded as not fitting and the next best is chosen."""
    areas = {(0.8, 0.02): 0.3, (0.8, 0.03): 0.1, (1.0, 0.02): 0.2, (1.0, 0.03): 0.4}
    monkeypatch.setattr(dz, "sweep_unstable_areas", _maps_by_hand(areas, unbuildable={(0.8, 0.03, 0.3)}))
    ds = dz.design_search(_by_hand_design(folder, "one_speed.toml"))
    assert ds["status"].values.tolist() == [dz.EVALUATED, dz.DOES_NOT_FIT, dz.EVALUATED, dz.EVALUATED]
    assert np.isnan(ds["objective"].values[1]) and np.isnan(ds["unstable_area"].values[1]).all()
    assert int(ds["best_design"]) == 2 and int(ds["designs_evaluated"]) == 3


def test_growth_rate_objective_needs_floquet_maps(folder):
    path = write(folder, "growth_td.toml", DESIGN + 'objective = "largest_growth_rate"\n',
                 grid=GRID + '[map]\nmethod = "time-domain"\n')
    with pytest.raises(ShiprollInputError, match="'largest_growth_rate' needs the Floquet maps.*received method 'time-domain'"):
        load_design_config(path)


def test_no_feasible_design_is_a_warning_not_an_error(folder):
    design = "[design]\ntuning = [2.5, 2.5]\nmass_ratio = [0.03, 0.03]\ndamping = [0.2, 0.2]\npoints = 2\nrefine = 2\n"
    with pytest.warns(ShiprollWarning, match="no design within the bounds fits the ship"):
        ds = dz.design_search(load_design_config(write(folder, "unbuildable.toml", design)))
    assert ds["status"].values.tolist() == [dz.DOES_NOT_FIT] and "best_design" not in ds
    assert np.isnan(ds["best_unstable_area"]).all() and ds.sizes["front_mass_ratio"] == 0
    assert int(ds["maps_computed"]) == 1  # the no-tank map only
    assert dz.design_summary(ds)["best"] is None


def test_refined_designs_are_clipped_to_the_bounds(config):
    assert dz.refined_designs(config, (0.6, 0.005, 0.2), 1) == [(0.6, 0.005, 0.125), (0.6, 0.005, 0.2),
                                                                 (0.6, 0.0175, 0.125), (0.6, 0.0175, 0.2),
                                                                 (1.0, 0.005, 0.125), (1.0, 0.005, 0.2),
                                                                 (1.0, 0.0175, 0.125), (1.0, 0.0175, 0.2)]
    assert (1.0, 0.0175, 0.125) in dz.refined_designs(config, (1.0, 0.0175, 0.125), 2)  # the centre kept
    assert (1.2, 0.0175, 0.125) in dz.refined_designs(config, (1.0, 0.0175, 0.125), 2)  # a quarter of 0.8 away


# ------------------------------------------------------------------------------------------ sweep key

def test_tank_present_key_in_a_sweep(folder):
    path = folder / "present.toml"
    path.write_text(f'preset = "trawler"\n[sweep]\n"tank.present" = [0, 1]\n{GRID}[map]\nmethod = "floquet"\n')
    areas = sw.sweep_unstable_areas(load_sweep_config(path))
    model = load_model_file(preset_path("trawler", COUPLED))
    table = precomputed_trawler()
    for i, runnable in enumerate((resolve_model(without_tank(model), table=table), resolve_model(model, table=table))):
        plain = stability_map(runnable, RATIOS, AMPLITUDES, 0.3, math.pi, run=model.run, method="floquet")
        assert areas["unstable_area"].values[i] == plain.attrs["unstable_area"]
    assert np.isnan(areas["tank_tuning_ratio"].values[0]) and np.isfinite(areas["tank_tuning_ratio"].values[1])
    path.write_text(f'preset = "trawler"\n[sweep]\n"tank.present" = [0, 2]\n{GRID}')
    with pytest.raises(ShiprollInputError, match=r"'tank.present': expected 1 \(with the tank\) or 0 \(without\), received 2"):
        load_sweep_config(path)


# ------------------------------------------------------------------------------------------ Dask

@pytest.mark.dask
def test_same_result_on_a_two_worker_local_cluster(config, result):
    pytest.importorskip("distributed")
    on_cluster = dz.design_search(config, workers=2)
    assert set(on_cluster.variables) == set(result.variables)
    for name in result.variables:
        a, b = result[name].values, on_cluster[name].values
        assert a.dtype == b.dtype and a.tobytes() == b.tobytes(), name


# ------------------------------------------------------------------------------------------ CLI, figure, report

def test_cli_json_out_and_plot(capsys, folder):
    path = write(folder, "cli.toml", TWO_DESIGNS.replace("[0.03, 0.03]", "[0.02, 0.03]"), head=f'model = "{DEFAULT_MODEL}"')
    result = dz.design_search(load_design_config(path))
    out, plot = folder / "design.nc", folder / "trade.png"
    code, text, err = run(capsys, "design", path, "--out", out, "--plot", plot, "--json")
    assert code == 0, err
    summary = json.loads(text)
    assert {"best", "no_tank_objective", "objective_reduction", "per_speed", "trade_off", "designs",
            "maps_computed", "objective", "method", "out", "plot"} <= set(summary)
    assert {"tuning_ratio", "mass_ratio", "damping_ratio", "fluid_mass", "fluid_mass_t", "objective", "tank"} <= set(summary["best"])
    assert summary["best"]["objective"] == float(result["best_objective"])
    assert summary["best"]["fluid_mass_t"] == pytest.approx(float(result["best_fluid_mass"]) / 1000)
    assert [r["froude_number"] for r in summary["per_speed"]] == [0.3]
    assert [r["mass_ratio"] for r in summary["trade_off"]] == [0.02, 0.03]
    assert [d["status"] for d in summary["designs"]] == ["evaluated"] * 4
    assert len(summary["designs"]) == result.sizes["design"] and summary["maps_computed"] == int(result["maps_computed"])
    assert "design maps, coarse grid" in err  # the progress, on stderr
    with xr.open_dataset(out) as stored:
        np.testing.assert_array_equal(stored["objective"], result["objective"])
        assert stored.attrs["study"] == "design_search"
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    code, text, err = run(capsys, "design", write(folder, "cli_text.toml", TWO_DESIGNS, head=f'model = "{DEFAULT_MODEL}"'))
    assert code == 0 and "best: w_t/w4 = 1, mass ratio 0.03" in text and "trade-off" in text
    assert "largest growth rate" in text and "1/s with the tank" in text  # Floquet maps: the margin beside the area


def test_cli_errors(capsys, folder):
    one_line_error(*run(capsys, "design", write(folder, "cli_bad.toml", DESIGN.replace("points = 2", "points = 0"))),
                   "points", "received 0")
    one_line_error(*run(capsys, "design", folder / "design.toml", "--out", folder / "d.csv"), "--out", ".nc")
    one_line_error(*run(capsys, "design", folder / "design.toml", "--workers", "1", "--scheduler", "tcp://x:1"),
                   "--workers and --scheduler")


def test_trade_off_figure(result):
    fig = figures.design_trade_off_figure(result)
    ax = fig.axes[0]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any(t.startswith("no tank") for t in labels) and any(t.startswith("best (ringed):") for t in labels)
    assert ax.get_ylim()[1] > float(result["no_tank_objective"])  # the no-tank level is on the figure
    figures.png_bytes(fig)


def test_report_renders_the_design_section(capsys, folder):
    from test_report import Page

    out = folder / "report.html"
    code, text, err = run(capsys, "report", "--preset", "trawler", "--frequency-ratio", "2.0:2.6:3",
                          "--wave-amplitude", "0.3:0.9:2", "--design", write(folder, "report_design.toml", TWO_DESIGNS),
                          "--out", out, "--json")
    assert code == 0, err
    page = Page(out.read_text(encoding="utf-8"))
    assert page.errors == [] and len(page.figures) == 8  # the report's seven and the trade-off
    section = page.sections["design"]
    assert "not run" not in section and "Best design: ωt/ω4 =" in section and "maps computed" in section
    assert any("Tank design search" in (f["caption"] or "") for f in page.figures)
    header = next(r for r in page.rows if r and r[0] == "design")
    assert "fluid mass [t]" in header and "fluid mass [% of displacement]" in header  # one unit per column
    masses = [float(r[header.index("fluid mass [t]")]) for r in page.rows if len(r) == len(header) and r[0] in ("0", "1")]
    assert masses == pytest.approx([5.1, 5.1], rel=1e-3)  # 3 % of 170 t
    # headers in words, each with its unit unless it holds words; no missing value shown as "none"
    words = {"design", "found in", "outcome", "Froude number", "quantity", "value", "unit"}
    headers = [cell for r in page.rows if r and (r[0] in ("design", "Froude number") or "[" in r[0]) for cell in r]
    assert headers and all(h in words or re.search(r"\[[^\]]+\]$", h) for h in headers), headers
    assert not any("_" in h for h in headers) and "none" not in section and "Not tabulated" not in section
    outcomes = [r[header.index("outcome")] for r in page.rows if len(r) == len(header) and r[0].isdigit()]
    assert set(outcomes) <= {"evaluated", "the tank does not fit the ship", "over the deadweight limit"}
    # the search's maps are not section 4's (its grid 1.8-2.8 x 0.2-1 m, the report's 2-2.6 x 0.3-0.9 m): said
    note = " ".join(section.split())
    assert "1.8–2.8 (6 points) × Aw 0.2–1 m (4 points)" in note and "2–2.6 (3 points) × 0.3–0.9 m (2 points)" in note
    summary = json.loads(text)
    assert summary["design_search"] == "given" and "design_best_objective" in summary
    one_line_error(*run(capsys, "report", "--preset", "trawler", "--design", folder / "missing.toml", "--out",
                        folder / "r2.html"), "missing.toml")
    assert not (folder / "r2.html").exists()


# --- an active tank's gain under a power limit (issue 19 item 3) ----------------------------------------------------

ACTIVE_EXAMPLE = preset_path("trawler", COUPLED).parent / "trawler_design_active.toml"


@pytest.fixture(scope="module")
def active_searches():
    """The bundled example (a Lyapunov gain under a 3.8 kW limit) and the same search without the limit."""
    config = load_design_config(ACTIVE_EXAMPLE)
    assert config.max_pump_power == 3800.0 and config.names[-1] == "controller.damping_gain"
    from dataclasses import replace

    return config, dz.design_search(config), dz.design_search(replace(config, max_pump_power=None))


def test_a_design_under_the_power_limit_stays_within_it(active_searches):
    config, limited, _ = active_searches
    power = limited["largest_pump_power"].values  # (design, froude_number)
    status = limited["status"].values
    evaluated = status == dz.EVALUATED
    assert evaluated.any() and np.all(power[evaluated] <= config.max_pump_power)
    # the designs over it are recorded with their power, and are not the best
    over = status == dz.OVER_POWER
    assert over.any() and np.all(np.nanmax(power[over], axis=1) > config.max_pump_power)
    best = int(limited["best_design"])
    assert status[best] == dz.EVALUATED and float(limited["best_largest_pump_power"].max()) <= config.max_pump_power
    assert float(limited["best_controller_damping_gain"]) == limited["controller_damping_gain"].values[best]
    # the best is the smallest objective among those within the limit
    assert float(limited["best_objective"]) == np.nanmin(limited["objective"].values[evaluated])


def test_without_the_limit_designs_beyond_it_are_ranked(active_searches):
    """The constraint binds: the same designs without the limit are all ranked, some beyond the power limit."""
    config, limited, free = active_searches
    np.testing.assert_array_equal(free["largest_pump_power"].values, limited["largest_pump_power"].values)
    assert np.all(free["status"].values == dz.EVALUATED)
    assert np.any(np.nanmax(free["largest_pump_power"].values, axis=1) > config.max_pump_power)


def test_the_active_design_summary_and_command(capsys, active_searches):
    _, limited, _ = active_searches
    summary = dz.design_summary(limited)
    assert summary["controller"] == "lyapunov" and summary["max_pump_power"] == 3800.0
    assert summary["best"]["controller"]["controller.damping_gain"] == float(limited["best_controller_damping_gain"])
    assert {d["status"] for d in summary["designs"]} >= {"evaluated", "over_pump_power_limit"}
    code, stdout, err = run(capsys, "design", ACTIVE_EXAMPLE)
    assert code == 0, err
    assert "power limit 3.8 kW" in stdout and "controller.damping_gain" in stdout


@pytest.mark.parametrize("extra, design, words", [
    ("", '"controller.damping_gain" = [0.0, 1.0e6]\n', ("controller.damping_gain", "active controller", "passive")),
    ("", "max_pump_power = 2000.0\n", ("max_pump_power", "active controller")),
    ('[controller]\nlaw = "roll-rate"\n', '"controller.damping_gain" = [0.0, 1.0e6]\n',
     ("controller.damping_gain", "roll-rate")),
    ('[controller]\nlaw = "lyapunov"\n', '"controller.damping_gain" = [-1.0, 1.0e6]\n', ("damping_gain", "-1")),
    ('[controller]\nlaw = "lyapunov"\n', "max_pump_power = -3.0\n", ("max_pump_power", "> 0")),
])
def test_bad_active_design_configs_are_one_line_errors(capsys, tmp_path, extra, design, words):
    path = tmp_path / "active.toml"
    path.write_text(f'preset = "trawler"\n{extra}{GRID}{TWO_DESIGNS}{design}'.replace(
        "[grid]", '[map]\nmethod = "time-domain"\n[grid]' if design else "[grid]"))
    one_line_error(*run(capsys, "design", path, "--json"), *words)


def test_a_power_limit_needs_the_time_domain_maps(capsys, tmp_path):
    """An active tank's Floquet maps are the closed loop's, but they have no pump power to hold to a limit."""
    path = tmp_path / "active.toml"
    path.write_text(f'preset = "trawler"\n[controller]\nlaw = "lyapunov"\n{GRID}{TWO_DESIGNS}max_pump_power = 2000.0\n')
    one_line_error(*run(capsys, "design", path, "--json"), "max_pump_power", "time-domain", "floquet")
