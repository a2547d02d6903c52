"""Figures: every drawing writes a PNG without warnings and without overlapping text, says what it
shows (the wave of a GZ curve, failed heels, the roll-axis height of a tank moment, the design point
of a tuning map), and the exact ship-axes transition curves of the Ince-Strutt chart agree with
Floquet theory (Conceição & Neves eqs. 8a-8b with zeta = 0; DLMF 28.2)."""

import json
import math
import re
import warnings
from dataclasses import replace

import matplotlib
import matplotlib.pyplot as plt
import numpy as np
import pytest
import xarray as xr
from matplotlib.text import Text
from scipy.special import mathieu_a, mathieu_b

from shiproll.descriptions import RegularWave, RollShip
from shiproll.descriptions.hull import box_barge
from shiproll.descriptions.presets import tank_preset
from shiproll.interfaces import figures
from shiproll.models.mathieu import ship_form_coefficients
from shiproll.models.roll import NonlinearRollModel, RollExcitation, beam_sea_excitation
from shiproll.solvers.decay import decay_response
from shiproll.solvers.hill import monodromy
from shiproll.descriptions.waves import WaveProfile
from shiproll.studies.hull import gm_along_wave, gz_curve
from shiproll.studies.mathieu import (
    ChartAxes,
    characteristic_value,
    ship_form_margin,
    ship_transition_curves,
    stability_chart,
    threshold_curve,
    transition_values,
)
from shiproll.studies.model_tests import analyse_decay, omae2011_tables, validate_tank
from shiproll.studies.roll import response_curve, simulate_roll
from shiproll.studies.tank import roll_rao, tank_response, tuning_study
from shiproll.studies.provenance import coordinate

matplotlib.use("Agg")


# ------------------------------------------------------------------------------- small Datasets
@pytest.fixture(scope="module")
def ship():
    return RollShip.from_particulars(displacement=170e3, gm=0.37, roll_radius_of_gyration=2.0,
                                     added_inertia_fraction=0.2266, roll_damping_ratio=0.05, c3=-0.9, name="t")


@pytest.fixture(scope="module")
def ship_chart():
    return stability_chart(ChartAxes("ship", np.linspace(0.3, 3.0, 48), np.linspace(0.0, 1.5, 32)), 0.05)


@pytest.fixture(scope="module")
def canonical_chart():
    return stability_chart(ChartAxes("canonical", np.linspace(-1.0, 20.0, 40), np.linspace(0.0, 12.0, 30)), 0.05)


@pytest.fixture(scope="module")
def box():
    return box_barge(20.0, 6.0, 4.0)


@pytest.fixture(scope="module")
def gz_calm(box):
    return gz_curve(box, 2.0, np.arange(0.0, 61.0, 10.0), draft=2.0)


@pytest.fixture(scope="module")
def gz_wave(box):
    return gz_curve(box, 2.0, np.arange(0.0, 61.0, 10.0), draft=2.0, wave=WaveProfile(20.0, 1.0, 10.0))


@pytest.fixture(scope="module")
def gz_failed(gz_wave):
    ds = gz_wave.copy(deep=True)
    ds["gz"].values[ds["heel"].values == 50.0] = np.nan
    ds.attrs["problems"] = "50 deg: no trim equilibrium"
    return ds


@pytest.fixture(scope="module")
def parametric_roll(ship):
    excitation = RollExcitation(delta_gm=0.12, gm_frequency=2 * ship.natural_frequency, mean_gm_shift=0.02)
    return simulate_roll(NonlinearRollModel(ship, excitation), 60.0, math.radians(2.0), samples=1201)


@pytest.fixture(scope="module")
def beam_roll(ship):
    wave = RegularWave(frequency=0.8, amplitude=1.0, heading=math.pi / 2)
    return simulate_roll(NonlinearRollModel(ship, beam_sea_excitation(ship, wave)), 60.0, samples=1201)


@pytest.fixture(scope="module")
def response(ship):
    wave = RegularWave(frequency=0.6, amplitude=0.5, heading=math.pi / 2)

    def model(frequency):
        return NonlinearRollModel(ship, beam_sea_excitation(ship, replace(wave, frequency=frequency)))

    return response_curve(model, np.array([0.6, 0.85]), transient_periods=8, wave=wave)


@pytest.fixture(scope="module")
def cehipar():
    return tank_preset("omae2011")


@pytest.fixture(scope="module")
def validation(cehipar):
    return validate_tank(cehipar, omae2011_tables())


@pytest.fixture(scope="module")
def tank_ship(ship):
    from shiproll.descriptions.presets import tank_preset
    from shiproll.studies.tank import retuned_tank

    # a ship-scale tank (the model-scale CEHIPAR tank would be tens of metres long at 3 % of 170 t)
    return ship, retuned_tank(tank_preset("neves2007-2"), ship.natural_frequency, 0.03 * ship.displacement)


@pytest.fixture(scope="module")
def decay():
    t = np.linspace(0.0, 40.0, 4001)
    angle = decay_response(0.0, t[1] - t[0], t.size, 0.2, 0.0, 1.3, 0.05, 0.4)
    return t, angle, analyse_decay(t, angle, ode_fit=False)


def restoring_dataset():
    """The shape of :func:`shiproll.studies.coefficients.model_against_exact`, with made-up forces."""
    out = {}
    for axis, span, force, scale in (("z", 0.3, "Z", 1.1e6), ("phi", 0.5, "K", 1.0e6), ("theta", 0.03, "M", 3e7)):
        x = np.linspace(-span, span, 21)
        out[f"{force}_exact_along_{axis}"] = (f"{axis}_axis", -scale * (x + 0.3 * x**3), {"units": "N m"})
        out[f"{force}_cubic_along_{axis}"] = (f"{axis}_axis", -scale * (x + 0.28 * x**3), {"units": "N m"})
        out[f"{axis}_axis"] = coordinate(x, f"{axis}_axis", axis, "m" if axis == "z" else "rad")
    coords = {k: v for k, v in out.items() if k.endswith("_axis")}
    return xr.Dataset({k: v for k, v in out.items() if not k.endswith("_axis")}, coords=coords)


def coupled_datasets():
    """The shapes of the coupled model's results (``shiproll.studies.coupled`` and ``neves2007``), with
    made-up numbers: a bare run that capsizes and a run with tank, a time-domain map with every state,
    a Floquet map, a set of maps and the quasi-static GM variation."""
    inputs = {"ship": "t", "tank": "none", "froude_number": 0.3, "frequency_ratio": 2.41, "wave_amplitude": 0.6}
    settings = json.dumps({"initial_heel_deg": 2.0, "periods": 200})
    t = np.linspace(0.0, 300.0, 3001)
    runs = []
    for tank, growth in (("none", 0.012), ("u-tank", -0.02)):
        data = {"heave": 0.6 * np.cos(2 * t), "roll": 0.035 * np.exp(growth * t) * np.cos(t), "pitch": 0.1 * np.sin(2 * t),
                "tank": 0.0 * t if tank == "none" else 0.02 * np.exp(-0.02 * t) * np.cos(t - 1)}
        ds = xr.Dataset({k: ("time", v, {"units": "m" if k == "heave" else "rad"}) for k, v in data.items()},
                        coords={"time": coordinate(t, "time", "time", "s")})
        capsized = growth > 0
        ds.attrs.update(inputs=json.dumps({**inputs, "tank": tank}), solver_settings=settings,
                        state="capsized" if capsized else "stable", roll_amplitude_deg=math.nan if capsized else 1e-6,
                        event_time=280.0 if capsized else math.nan, capsize_angle_deg=74.0)
        runs.append(ds)
    x, y = np.linspace(1.5, 2.9, 8), np.linspace(0.1, 1.0, 6)
    state = np.zeros((6, 8), dtype=np.int8)
    state[3:, 3:6], state[5, 5], state[0, 7] = 1, 2, 3
    roll = np.where(state == 1, 0.3, np.where(state == 0, 0.0, np.nan))
    coords = {"frequency_ratio": coordinate(x, "frequency_ratio", "w_e/w4", "1"),
              "wave_amplitude": coordinate(y, "wave_amplitude", "wave amplitude", "m")}
    dims = ("wave_amplitude", "frequency_ratio")
    attrs = {"inputs": json.dumps(inputs), "solver_settings": settings, "unstable_area": 0.36}
    time_map = xr.Dataset({"roll_amplitude": (dims, roll, {"units": "rad"}), "state": (dims, state)}, coords=coords,
                          attrs=attrs)
    floquet = xr.Dataset({"largest_multiplier": (dims, 0.9 + 0.1 * (state >= 1)), "state": (dims, np.minimum(state, 1))},
                         coords=coords, attrs=attrs)
    cases = np.stack([state, np.roll(state, 1, axis=1), np.zeros_like(state)])
    boundaries = xr.Dataset({"state": (("tuning_ratio",) + dims, cases),
                             "unstable_area": ("tuning_ratio", np.array([0.36, 0.3, 0.0]))},
                            coords={**coords, "tuning_ratio": coordinate(np.array([0.9, 1.0, 1.1]), "tuning_ratio", "w_t/w4", "1")},
                            attrs={"inputs": json.dumps(inputs), "parameter": "tuning_ratio", "tank": "with tank",
                                   "figure": "Neves et al. (2007) Fig. 8 in kind", "fixed": "froude_number = 0.3",
                                   "tuning_convention": "physical (Lloyd)"})
    quasi = xr.Dataset({"gm_ratio": ("frequency_ratio", 0.02 * x), "h_critical": ("frequency_ratio", 0.2 + (x - 2) ** 2),
                        "heave_amplitude": ("frequency_ratio", 0.8 - 0.1 * x),
                        "pitch_amplitude": ("frequency_ratio", 0.15 - 0.02 * x)},
                       coords={"frequency_ratio": coords["frequency_ratio"]},
                       attrs={"inputs": json.dumps(inputs), "damping_ratio": 0.05, "froude_number": 0.3,
                              "wave_amplitude": 0.6, "note": "h stays below the threshold"})
    return runs, time_map, floquet, boundaries, quasi


@pytest.fixture(scope="module")
def irregular_results(tmp_path_factory):
    """The files of a tiny `shiproll irregular` and `irregular-map` run (the datasets the figures draw)."""
    from click.testing import CliRunner

    from shiproll.interfaces.cli import cli

    folder = tmp_path_factory.mktemp("irregular")
    tiny = ["--preset", "trawler", "--realizations", "3", "--duration", "40", "--ramp", "10", "--components", "20"]
    for args in (["irregular", *tiny, "--hs", "1.5", "--tp", "6", "--froude-number", "0.2", "--out",
                  str(folder / "runs.nc")],
                 ["irregular-map", *tiny, "--hs", "1:2:2", "--tp", "4:6:2", "--froude-number", "0.2:0.2:1", "--out",
                  str(folder / "map.nc")]):
        done = CliRunner().invoke(cli, args)
        assert done.exit_code == 0, done.output
    with xr.open_dataset(folder / "runs.nc") as runs, xr.open_dataset(folder / "map.nc") as grid:
        return runs.load(), grid.load()


@pytest.fixture(scope="module")
def comparison():
    """No tank, the passive tank and each pump law on a 3 x 2 grid of short runs (studies.active_comparison)."""
    from shiproll.descriptions.coupled import RunSettings, load_model_file
    from shiproll.descriptions.presets import COUPLED, preset_path
    from shiproll.studies.active_comparison import controller_comparison, tank_variants
    from shiproll.studies.coupled import resolve_model
    from shiproll.studies.coupled_design import resolved_with, without_tank

    model_file = load_model_file(preset_path("trawler", COUPLED))
    with_tank = resolve_model(model_file)
    variants = tank_variants(with_tank, resolved_with(with_tank, without_tank(model_file)))
    return controller_comparison(variants, [2.1, 2.3, 2.5], [0.8, 1.0], 0.3, math.pi,
                                 run=RunSettings(periods=40, record_periods=10))


@pytest.fixture(scope="module")
def drawings(ship_chart, canonical_chart, gz_calm, gz_wave, gz_failed, parametric_roll, beam_roll, response, cehipar,
             validation, tank_ship, decay, ship, box, irregular_results, comparison):
    """Every figure as (name, build the Figure, write the PNG to a path)."""
    curve = threshold_curve(np.linspace(0.5, 2.6, 12), 0.05)
    tank_ds = tank_response(cehipar, np.linspace(0.1, 3.0, 60))
    rao = roll_rao(*tank_ship, np.linspace(0.3, 2.0, 80))
    tuning = tuning_study(*tank_ship, np.linspace(0.8, 1.2, 3), np.linspace(0.01, 0.05, 3), np.linspace(0.3, 2.0, 80))
    passage = gm_along_wave(box, 2.0, 20.0, 1.0, 4, draft=2.0)
    t, angle, decay_ds = decay
    histories = ([parametric_roll, beam_roll], ["Fig. 5a: $\\omega_e/\\omega_4$ = 2.00", "beam seas"], "two histories")
    crest = ([gz_calm, gz_wave], ["calm water", "crest amidships"], "GZ calm and on a crest")
    fit = restoring_dataset()
    runs, time_map, floquet, boundaries, quasi = coupled_datasets()
    records, sea_grid = irregular_results
    return {
        "controller_comparison": (lambda: figures.controller_comparison_figure(comparison),
                                  lambda p: figures.controller_comparison(comparison, p)),
        "irregular_roll_maxima": (lambda: figures.irregular_roll_maxima_figure(records),
                                  lambda p: figures.irregular_roll_maxima(records, p)),
        "irregular_map": (lambda: figures.irregular_map_figure(sea_grid), lambda p: figures.irregular_map(sea_grid, p)),
        "coupled_time_series": (lambda: figures.coupled_time_series_figure(runs, ["without tank", "with tank"]),
                                lambda p: figures.coupled_time_series(runs, p, ["without tank", "with tank"])),
        "stability_map": (lambda: figures.stability_map_figure(time_map), lambda p: figures.stability_map(time_map, p)),
        "stability_map_floquet": (lambda: figures.stability_map_figure(floquet), lambda p: figures.stability_map(floquet, p)),
        "stability_boundaries": (lambda: figures.stability_boundaries_figure(boundaries),
                                 lambda p: figures.stability_boundaries(boundaries, p)),
        "quasi_static_gm": (lambda: figures.quasi_static_gm_figure(quasi), lambda p: figures.quasi_static_gm(quasi, p)),
        "mathieu_chart_ship": (lambda: figures.mathieu_chart_figure(ship_chart), lambda p: figures.mathieu_chart(ship_chart, p)),
        "mathieu_chart_canonical": (lambda: figures.mathieu_chart_figure(canonical_chart),
                                    lambda p: figures.mathieu_chart(canonical_chart, p)),
        "threshold_curve": (lambda: figures.threshold_curve_figure(curve), lambda p: figures.threshold_curve(curve, p)),
        "roll_history": (lambda: figures.roll_history_figure(parametric_roll), lambda p: figures.roll_history(parametric_roll, p)),
        "roll_history_beam": (lambda: figures.roll_history_figure(beam_roll), lambda p: figures.roll_history(beam_roll, p)),
        "roll_histories": (lambda: figures.roll_histories_figure(*histories), lambda p: figures.roll_histories(*histories[:2], p, histories[2])),
        "response_curve": (lambda: figures.response_curve_figure(response), lambda p: figures.response_curve(response, p)),
        "tank_response": (lambda: figures.tank_response_figure(tank_ds), lambda p: figures.tank_response(tank_ds, p)),
        "tank_validation": (lambda: figures.tank_validation_figure(validation), lambda p: figures.tank_validation(validation, p)),
        "roll_rao": (lambda: figures.roll_rao_figure(rao), lambda p: figures.roll_rao(rao, p)),
        "tank_tuning": (lambda: figures.tank_tuning_figure(tuning), lambda p: figures.tank_tuning(tuning, p)),
        "decay_analysis": (lambda: figures.decay_analysis_figure(t, angle, decay_ds, "deg"),
                           lambda p: figures.decay_analysis(t, angle, decay_ds, "deg", p)),
        "gz_curve_calm": (lambda: figures.gz_curve_figure(gz_calm), lambda p: figures.gz_curve(gz_calm, p)),
        "gz_curve_failed": (lambda: figures.gz_curve_figure(gz_failed), lambda p: figures.gz_curve(gz_failed, p)),
        "gm_along_wave": (lambda: figures.gm_along_wave_figure(passage), lambda p: figures.gm_along_wave(passage, p)),
        "gz_calm_crest_trough": (lambda: figures.gz_calm_crest_trough_figure(*crest),
                                 lambda p: figures.gz_calm_crest_trough(*crest[:2], p, crest[2])),
        "restoring_fit": (lambda: figures.restoring_fit_figure(fit), lambda p: figures.restoring_fit(fit, p)),
        "damping_against_amplitude": (lambda: figures.damping_against_amplitude_figure(damping_dataset()),
                                      lambda p: figures.damping_against_amplitude(damping_dataset(), p)),
        "sgisc_level1_against_kg": (lambda: figures.sgisc_level1_against_kg_figure(level1_sweep(), 2.7178),
                                    lambda p: figures.sgisc_level1_against_kg(level1_sweep(), p, 2.7178)),
        "sgisc_levels_1_2_against_kg": (
            lambda: figures.sgisc_level1_against_kg_figure(level1_sweep(), 2.7178, level2_sweep()),
            lambda p: figures.sgisc_level1_against_kg(level1_sweep(), p, 2.7178, level2=level2_sweep())),
        "design_trade_off": (lambda: figures.design_trade_off_figure(design_result()),
                             lambda p: figures.design_trade_off(design_result(), p)),
    }


def design_result():
    """A design search result with designs on three fluid masses, one over the deadweight limit (its
    layout, not its numbers: the numbers are tests/test_design.py's)."""
    import xarray as xr

    mass = np.array([0.01, 0.01, 0.02, 0.02, 0.04])
    return xr.Dataset(
        {"status": ("design", np.array([0, 0, 0, 0, 2], dtype=np.int8)), "fluid_mass": ("design", mass * 1.7e5),
         "objective": ("design", [0.08, 0.05, 0.06, 0.02, np.nan]),
         "front_fluid_mass": ("front_mass_ratio", [1700.0, 3400.0]), "front_objective": ("front_mass_ratio", [0.05, 0.02]),
         "no_tank_objective": ((), 0.11), "max_mass_ratio": ((), 0.03), "displacement": ((), 1.7e5),
         "best_design": ((), 3), "best_fluid_mass": ((), 3400.0), "best_objective": ((), 0.02),
         "best_tuning_ratio": ((), 1.0), "best_mass_ratio": ((), 0.02), "best_damping_ratio": ((), 0.2)},
        coords={"froude_number": ("froude_number", [0.2, 0.3]), "front_mass_ratio": ("front_mass_ratio", [0.01, 0.02])},
        attrs={"objective": "mean_unstable_area", "method": "floquet"})


def level2_sweep():
    """A Level 2 sweep over the same KGs with both checks failing at the last (its layout, not its numbers:
    the numbers are tests/test_sgisc_level2.py's)."""
    import xarray as xr

    kg = np.linspace(2.5, 3.0, 4)
    c1, c2 = [0.0, 0.0, 0.1, 0.7], [0.0, 0.0, 0.0, 0.1]
    return xr.Dataset({"c1": ("kg", c1), "c1_upper": ("kg", c1), "c2": ("kg", c2), "c2_upper": ("kg", c2),
                       "vulnerable": ("kg", [0.0, 0.0, 0.0, 1.0])}, coords={"kg": kg},
                      attrs={"r_pr1": 0.06, "r_pr2": 0.025, "critical_kg": 3.0})


def level1_sweep():
    """The default ship's IMO Level 1 parametric-roll verdict over KG (both routes drawn)."""
    from shiproll.descriptions.files import hull_loading_file
    from shiproll.descriptions.presets import preset_path
    from shiproll.studies.sgisc import level1_against_kg

    loading = hull_loading_file(preset_path("trawler-hull"))
    return level1_against_kg(loading.offsets, np.linspace(2.5, 3.0, 4), displacement=loading.displacement)


def damping_dataset():
    """The simplified Ikeda damping of the default ship, with bilge keels (every component drawn)."""
    from shiproll.descriptions.files import load_study
    from shiproll.descriptions.presets import preset_path
    from shiproll.studies.damping import damping_against_amplitude

    return damping_against_amplitude(load_study(preset_path("trawler")).ship, np.radians(np.linspace(1.0, 30.0, 12)),
                                     bilge_keel_length=5.0, bilge_keel_breadth=0.2)


NAMES = ["mathieu_chart_ship", "mathieu_chart_canonical", "threshold_curve", "roll_history", "roll_history_beam",
         "roll_histories", "response_curve", "tank_response", "tank_validation", "roll_rao", "tank_tuning",
         "decay_analysis", "gz_curve_calm", "gz_curve_failed", "gm_along_wave", "gz_calm_crest_trough", "restoring_fit",
         "coupled_time_series", "stability_map", "stability_map_floquet", "stability_boundaries", "quasi_static_gm",
         "damping_against_amplitude", "sgisc_level1_against_kg", "sgisc_levels_1_2_against_kg", "design_trade_off",
         "irregular_roll_maxima", "irregular_map", "controller_comparison"]


# ------------------------------------------------------------------------------- helpers
def drawn_texts(fig):
    """(text, window extent) of every non-empty text the figure draws: titles, labels, tick labels
    inside the view, legends, notes."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    texts = list(fig.texts) + [t for t in (fig._suptitle, fig._supxlabel, fig._supylabel) if t is not None]
    axes = list(fig.axes)
    for ax in list(axes):
        axes += [c for c in ax.child_axes if c not in axes]
    for ax in axes:
        texts += [ax.title, ax._left_title, ax._right_title, *ax.texts]
        for axis in (ax.xaxis, ax.yaxis):
            if not axis.get_visible():  # e.g. the x axis of a twin
                continue
            texts += [axis.label, axis.offsetText]
            for tick in axis._update_ticks():
                texts += [tick.label1, tick.label2]
        if ax.get_legend() is not None:
            texts += [*ax.get_legend().get_texts(), ax.get_legend().get_title()]
    for legend in fig.legends:
        texts += [*legend.get_texts(), legend.get_title()]
    out, seen = [], set()
    for t in texts:
        if id(t) in seen:
            continue
        seen.add(id(t))
        if isinstance(t, Text) and t.get_visible() and t.get_text().strip() and (t.axes is None or t.axes.get_visible()):
            out.append((t.get_text(), t.get_window_extent(renderer)))
    return out


def overlaps(fig, pad=0.5):
    found = []
    boxes = drawn_texts(fig)
    for i, (a, ba) in enumerate(boxes):
        for b, bb in boxes[i + 1:]:
            if (min(ba.x1, bb.x1) - max(ba.x0, bb.x0) > pad) and (min(ba.y1, bb.y1) - max(ba.y0, bb.y0) > pad):
                found.append((a, b))
    return found


def outside(fig, pad=1.0):
    """Texts that reach past the figure's edge (they would be cut off in the PNG)."""
    box = fig.bbox
    return [text for text, b in drawn_texts(fig)
            if b.x0 < box.x0 - pad or b.y0 < box.y0 - pad or b.x1 > box.x1 + pad or b.y1 > box.y1 + pad]


def all_text(fig):
    return " | ".join(text for text, _ in drawn_texts(fig))


# ------------------------------------------------------------------------------- every figure
@pytest.mark.parametrize("name", NAMES)
def test_figure_writes_a_png_without_warnings(drawings, name, tmp_path):
    path = tmp_path / f"{name}.png"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert drawings[name][1](path) == path
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000


@pytest.mark.parametrize("name", NAMES)
def test_figure_text_does_not_overlap_nor_leave_the_figure(drawings, name):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fig = drawings[name][0]()
        try:
            assert overlaps(fig) == []
            assert outside(fig) == []
        finally:
            plt.close(fig)


def test_every_public_drawing_is_tested():
    public = {n.removesuffix("_figure") for n in dir(figures) if n.endswith("_figure") and not n.startswith("_")}
    for base in public:
        assert any(name == base or name.startswith(base + "_") for name in NAMES), base
        assert callable(getattr(figures, base))  # and its PNG-writing twin exists


# ------------------------------------------------------------------------------- the Ince-Strutt chart
@pytest.mark.parametrize("h,m", [(0.1, 1), (0.1, 2), (0.4, 1), (0.4, 3), (0.8, 2), (0.8, 3)])
def test_ship_axes_curves_agree_with_floquet_transition_values(h, m):
    # sigma^2 = 4 / R^2, eps = sigma^2 h: the curve's point is a transition value of Floquet theory at that eps
    a, b = ship_transition_curves([h], [m])
    for ratio in (a[0, 0], b[0, 0]):
        sigma2 = 4.0 / ratio**2
        tv = transition_values(sigma2 * h, max_order=m)
        assert np.nanmin(np.abs(tv[m] - sigma2)) < 1e-6 * sigma2
    assert a[0, 0] < b[0, 0]  # sigma^2: b_m < a_m for q > 0, so w_e/w4 on a_m is the lower edge


def test_ship_axes_curves_are_floquet_transition_curves_everywhere():
    # at every curve point, also where q is large (h up to 1.5, w_e/w4 down to 0.3), the undamped
    # monodromy has |trace| = 2: the curve is a transition curve (independent of DLMF and of scipy)
    hs = np.linspace(0.05, 1.5, 12)
    a, b = ship_transition_curves(hs, range(1, 8))
    for ratios in (a, b):
        ok = np.isfinite(ratios)
        h = np.broadcast_to(hs, ratios.shape)[ok]
        m = monodromy(*ship_form_coefficients(ratios[ok], h, 0.0))
        assert np.max(np.abs(np.abs(m[..., 0, 0] + m[..., 1, 1]) - 2.0)) < 1e-8


def test_ship_axes_curves_start_at_2_over_m_and_order_0_is_absent():
    a, b = ship_transition_curves([0.0, 0.5], [0, 1, 2, 5])
    assert np.isnan(a[0]).all() and np.isnan(b[0]).all()
    assert a[1:, 0] == pytest.approx([2.0, 1.0, 0.4]) and b[1:, 0] == pytest.approx([2.0, 1.0, 0.4])


def test_characteristic_values_match_scipy_at_moderate_q_and_hold_beyond():
    for m in range(6):
        for q in (0.0, 0.7, 4.0, 9.0):
            assert characteristic_value(m, q, "a") == pytest.approx(mathieu_a(m, q), abs=1e-10)
            if m:
                assert characteristic_value(m, q, "b") == pytest.approx(mathieu_b(m, q), abs=1e-10)
    # where scipy fails (a_5 at q = 20.9): the value is a transition value of the Floquet route
    value = characteristic_value(5, 20.9, "a")
    m_ = monodromy(0.0, value / 4.0, -2 * 20.9 / 4.0)  # y'' + (a - 2q cos 2z) y = 0 in s = 2z
    assert abs(abs(m_[0, 0] + m_[1, 1]) - 2.0) < 1e-8 and value > 30.0
    assert characteristic_value(2, 3.0, "b", slope=True)[1] == pytest.approx(
        (characteristic_value(2, 3.0 + 1e-6, "b") - characteristic_value(2, 3.0 - 1e-6, "b")) / 2e-6, rel=1e-6)


def test_ship_curves_bound_the_grid_undamped_unstable_points():
    axes = ChartAxes("ship", np.linspace(0.3, 3.0, 91), np.linspace(0.0, 1.5, 31))
    ds = stability_chart(axes, 0.0)
    a, b = ds["dlmf_a"].values, ds["dlmf_b"].values  # (order, h)
    x = axes.x[None, :]
    inside = np.zeros((axes.y.size, axes.x.size), bool)
    near = np.zeros_like(inside)
    for m in range(1, a.shape[0]):
        lo, hi = np.minimum(a[m], b[m])[:, None], np.maximum(a[m], b[m])[:, None]
        inside |= (x > lo) & (x < hi)
        near |= (np.abs(x - lo) < 1e-4) | (np.abs(x - hi) < 1e-4)
    verdict = ds["unstable_undamped"].values.astype(bool)
    assert (verdict == inside)[~near].all()
    assert verdict.sum() > 100  # the check has teeth


def test_ship_chart_note_and_legend(ship_chart):
    fig = figures.mathieu_chart_figure(ship_chart)
    text = all_text(fig)
    assert "grey" not in text.lower() and "no ship with GM > 0" not in text
    assert "h = 1" in text and "GM < 0" in text
    ax = fig.axes[0]
    legend = fig.legends[0].get_window_extent(fig.canvas.get_renderer())
    assert not legend.overlaps(ax.get_window_extent(fig.canvas.get_renderer()))  # nothing covers the tongues
    assert "seed" not in text.lower()
    plt.close(fig)


def test_canonical_chart_says_grey_only_with_damping(canonical_chart):
    fig = figures.mathieu_chart_figure(canonical_chart)
    assert "no ship with GM > 0" in all_text(fig) and "Fig. 3" in all_text(fig)
    plt.close(fig)
    undamped = stability_chart(ChartAxes("canonical", np.linspace(-1.0, 10.0, 20), np.linspace(0.0, 6.0, 12)), 0.0)
    fig = figures.mathieu_chart_figure(undamped)
    assert "no ship with GM > 0" not in all_text(fig)
    plt.close(fig)


def test_chart_draws_the_exact_curves_not_a_contour(ship_chart):
    fig = figures.mathieu_chart_figure(ship_chart)
    ax = fig.axes[0]
    orders = ship_chart.sizes["order"]
    assert len(ax.lines) >= 2 * orders  # a_m and b_m for each order, plus h = 1
    first = ship_chart["dlmf_a"].sel(order=1).values
    assert any(np.array_equal(line.get_xdata(), first) for line in ax.lines)
    plt.close(fig)


# ------------------------------------------------------------------------------- what the figures say
def test_threshold_curve_marks_h_equal_1():
    fig = figures.threshold_curve_figure(threshold_curve(np.linspace(1.8, 2.2, 5), 0.05))
    assert "GM < 0 for part of each cycle" in all_text(fig)
    plt.close(fig)


def test_gz_on_a_wave_does_not_say_calm_water(gz_wave, gz_calm):
    fig = figures.gz_curve_figure(gz_wave)
    title = fig.axes[0].get_title()
    assert "calm water" not in title and "wave 20 m long" in title and "1 m high" in title and "crest 10 m" in title
    plt.close(fig)
    fig = figures.gz_curve_figure(gz_calm)
    assert "calm water" in fig.axes[0].get_title()
    plt.close(fig)


def test_gz_with_a_failed_heel_says_so(gz_failed, gz_wave):
    fig = figures.gz_curve_figure(gz_failed)
    text = all_text(fig)
    assert "no balance found" in text and "50 deg" in text and "No balance was found at 1 heel" in text
    plt.close(fig)
    fig = figures.gz_curve_figure(gz_wave)
    assert "no balance" not in all_text(fig).lower()
    plt.close(fig)


def test_roll_history_shows_its_excitation_and_no_message_suptitle(parametric_roll, beam_roll):
    fig = figures.roll_history_figure(parametric_roll)
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert "GM(t) [m]" in labels and fig._suptitle.get_text() != parametric_roll.attrs["message"]
    # the GM drawn is the recorded one: GM + dGM_0 + dGM cos(w_e t)
    e = json.loads(parametric_roll.attrs["inputs"])["excitation"]
    gm_line = next(ax for ax in fig.axes if ax.get_ylabel() == "GM(t) [m]").lines[0]
    assert np.nanmax(gm_line.get_ydata()) == pytest.approx(0.37 + e["mean_gm_shift"] + e["delta_gm"], rel=1e-3)
    plt.close(fig)
    fig = figures.roll_history_figure(beam_roll)
    assert "M(t) [kN m]" in [ax.get_ylabel() for ax in fig.axes]
    plt.close(fig)


def test_response_curve_states_the_sea_and_lists_unstable_only_when_there(response):
    assert response.attrs["wave_amplitude"] == 0.5
    assert response.attrs["damping_ratio"] == pytest.approx(0.05)
    fig = figures.response_curve_figure(response)
    text = all_text(fig)
    assert "A_w" in text and "0.05" in text and "omega_4" in text
    assert ("unstable" in text) == bool((response["spectral_radius"].values >= 1).any())
    plt.close(fig)
    marked = response.copy(deep=True)
    marked["spectral_radius"].values[0, 0] = 1.5
    fig = figures.response_curve_figure(marked)
    assert "unstable orbit" in all_text(fig)
    plt.close(fig)


def test_tank_figures_state_the_quantity_and_roll_axis(cehipar, validation):
    fig = figures.tank_response_figure(tank_response(cehipar, np.linspace(0.1, 3.0, 40)))
    text = all_text(fig)
    assert "roll axis at the duct centreline" in text and "eq" in text and "N m/rad" in text
    plt.close(fig)
    fig = figures.tank_validation_figure(validation)
    height = -validation.attrs["fitted_duct_height_above_roll_axis"]
    text = all_text(fig)
    assert f"{height:.3f} m above the duct centreline" in text and "calibrated" in text and "Fig. 7" in text
    plt.close(fig)


def test_tuning_map_marks_the_design_point(tank_ship):
    ship, tank = tank_ship
    ds = tuning_study(ship, tank, np.linspace(0.9, 1.1, 3), np.linspace(0.02, 0.04, 3), np.linspace(0.3, 2.0, 60))
    assert ds.attrs["design_mass_ratio"] == pytest.approx(0.03)
    assert ds.attrs["design_tuning_ratio"] == pytest.approx(1.0)
    fig = figures.tank_tuning_figure(ds)
    star = [line for line in fig.axes[0].lines if line.get_marker() == "*"]
    assert len(star) == 1 and star[0].get_xdata()[0] == pytest.approx(3.0) and star[0].get_ydata()[0] == pytest.approx(1.0)
    plt.close(fig)


def test_moments_are_shown_in_kN_m_when_N_m_would_give_long_tick_labels():
    assert figures.moment_unit([900.0]) == (1.0, "N m")
    assert figures.moment_unit([2.5e5], "/rad") == (1e3, "kN m/rad")
    assert figures.moment_unit([3e8]) == (1e6, "MN m")


def test_roll_history_title_says_where_dgm_comes_from(capsys, tmp_path):
    """A hand-set GM variation says so in the figure's title; one from a hull says that."""
    from shiproll.interfaces.cli import main

    own = tmp_path / "own.toml"
    own.write_text("[ship]\ndisplacement = 170000.0\ngm = 0.37\nroll_radius_of_gyration = 2.12\nroll_damping_ratio = 0.05\n"
                   "[waves]\nlength = 21.0\namplitude = 1.0\n[parametric]\ndelta_gm = 0.1\n")
    for args, words in (([own], "set by hand"), (["--preset", "trawler"], "from the hull")):
        path = tmp_path / "roll.nc"
        assert main(["roll", "simulate", *map(str, args), "--duration", "30", "--out", str(path)]) == 0
        with xr.open_dataset(path, engine="h5netcdf") as ds:
            fig = figures.roll_history_figure(ds.load())
        assert words in all_text(fig)
        plt.close(fig)
    capsys.readouterr()


# ------------------------------------------------------------------------------- the coupled model
def test_coupled_figures_say_what_they_show():
    runs, time_map, floquet, boundaries, quasi = coupled_datasets()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        figs = [figures.coupled_time_series_figure(runs, ["without tank", "with tank"]), figures.stability_map_figure(time_map),
                figures.stability_map_figure(floquet), figures.stability_boundaries_figure(boundaries),
                figures.quasi_static_gm_figure(quasi)]
    series, tmap, fmap, bounds, qs = (all_text(f) for f in figs)
    for f in figs:
        plt.close(f)
    assert "capsized at t = 280 s" in series and "with tank: stable, the roll decays" in series
    assert "Figs. 5-6 in kind" in series and "tank fluid angle [deg]" in series
    assert "t: heave, roll and pitch" in series and "representative" not in series  # the ship's own name, nothing added
    assert "capsized: 1 of 48 points" in tmap and "numerical failure: 1 of 48 points" in tmap
    area = "unstable area 0.36 ($\\omega_e/\\omega_4$ × m)"  # an area in (w_e/w4, A_w [m])
    assert "steady roll amplitude [deg]" in tmap and area in tmap and "no tank" in tmap
    assert "largest Floquet multiplier" in fmap and "Floquet onset" in fmap
    assert area in bounds and "no unstable cell on this grid" in bounds and "physical (Lloyd)" in bounds
    assert "Fig. 8 in kind" in bounds
    assert "damped Mathieu threshold" in qs and "h stays below the threshold" in qs


# ------------------------------------------------------------------------------- as a reviewer reads them (issue 16)
RAW_SYMBOL = re.compile(r"(?<![\\\w])(omega_4|omega_e|omega_t|w4|w_e|w_t|eta_t)(?!\w)")


def test_maps_to_compare_share_one_colour_scale():
    _, time_map, *_ = coupled_datasets()
    calm = time_map.copy(deep=True)
    calm["roll_amplitude"].values[:] = np.where(np.isfinite(calm["roll_amplitude"].values), 7e-4, np.nan)  # 0.04 deg
    shared = figures.map_value_range([time_map, calm])
    norms = []
    for ds in (time_map, calm):
        fig = figures.stability_map_figure(ds, shared)
        mesh = next(c for c in fig.axes[0].collections if hasattr(c, "norm") and c.get_array() is not None)
        norms.append((mesh.norm.vmin, mesh.norm.vmax))
        plt.close(fig)
    assert norms[0] == norms[1] == (0.0, pytest.approx(math.degrees(0.3)))  # 0 to the largest roll of both


def test_a_map_without_an_unstable_cell_says_so():
    _, time_map, *_ = coupled_datasets()
    stable = time_map.copy(deep=True)
    stable["state"].values[:] = 0
    for ds, said in ((stable, True), (time_map, False)):
        fig = figures.stability_map_figure(ds)
        assert ("no unstable cell" in all_text(fig)) == said
        plt.close(fig)


def shoelace(loop):
    x, y = loop[:, 0], loop[:, 1]
    return 0.5 * float(np.sum(x[:-1] * y[1:] - x[1:] * y[:-1]))


def test_the_boundary_runs_along_cell_edges_and_closes_at_the_grid_edge():
    _, time_map, *_ = coupled_datasets()
    x, y = time_map["frequency_ratio"].values, time_map["wave_amplitude"].values
    state = time_map["state"].values
    # the cells around the points: half a spacing each side (uniform grids), independent of the figure's code
    dx, dy = x[1] - x[0], y[1] - y[0]
    xe, ye = np.r_[x - dx / 2, x[-1] + dx / 2], np.r_[y - dy / 2, y[-1] + dy / 2]
    fig = figures.stability_map_figure(time_map)
    loops = [np.c_[line.get_xdata(), line.get_ydata()] for line in fig.axes[0].lines if line.get_gid() == "stability boundary"]
    plt.close(fig)
    assert loops
    for loop in loops:
        assert np.allclose(loop[0], loop[-1])  # closed
        assert all(np.isclose(xe, vx).any() for vx in loop[:, 0]) and all(np.isclose(ye, vy).any() for vy in loop[:, 1])
        assert np.all((np.diff(loop[:, 0]) == 0) | (np.diff(loop[:, 1]) == 0))  # along edges: no diagonal
    # the loops enclose exactly the unstable and capsized cells (those of the unstable area; the failed
    # cell, no result, stays outside): their areas add up
    assert (state == 3).any()
    assert sum(shoelace(loop) for loop in loops) == pytest.approx(np.isin(state, (1, 2)).sum() * dx * dy)
    # the unstable block reaches the top row: its outline runs along the grid's top edge
    assert any(np.isclose(loop[:, 1], ye[-1]).sum() >= 2 for loop in loops)


def test_cell_outlines_of_a_hole_and_of_cells_touching_at_a_corner():
    x, y = np.arange(4.0), np.arange(3.0)
    ring = np.ones((3, 4), bool)
    ring[1, 1] = False  # a stable cell inside: its own loop, clockwise (negative area)
    areas = sorted(shoelace(loop) for loop in figures.cell_outlines(x, y, ring))
    assert areas == pytest.approx([-1.0, 12.0])
    corner = np.zeros((3, 4), bool)
    corner[0, 0] = corner[1, 1] = True
    assert sum(shoelace(loop) for loop in figures.cell_outlines(x, y, corner)) == pytest.approx(2.0)


def test_titles_and_legends_show_symbols_not_their_spelling():
    runs, time_map, floquet, boundaries, _ = coupled_datasets()
    named = time_map.copy()
    named.attrs["inputs"] = json.dumps({**json.loads(time_map.attrs["inputs"]), "tank": "3 % U-tank tuned to omega_4"})
    figs = [figures.stability_map_figure(named), figures.stability_boundaries_figure(boundaries),
            figures.coupled_time_series_figure(runs, ["without tank", "with its tank (tuned to w4, eta_t 0.2)"]),
            figures.design_trade_off_figure(design_result())]
    texts = [all_text(fig) for fig in figs]
    for fig in figs:
        plt.close(fig)
    assert r"$\omega_{4}$" in texts[0] and r"$\eta_t$" in texts[2]
    for text in texts:
        assert not RAW_SYMBOL.search(text), RAW_SYMBOL.search(text)


def test_time_series_has_one_legend_for_both_runs_and_draws_the_record_as_its_envelope():
    runs, *_ = coupled_datasets()
    fig = figures.coupled_time_series_figure(runs, ["without tank", "with tank"])
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    assert len(legend) == 2 and legend[0].startswith("without tank:") and legend[1].startswith("with tank:")
    heave = fig.axes[0]  # the whole record of heave: both runs, each as an envelope of far fewer points
    assert {line.get_color() for line in heave.lines} == {"k", "tab:blue"}
    samples = runs[0].sizes["time"]
    assert all(line.get_xdata().size < samples / 10 for line in heave.lines)
    # the envelope of heave 0.6 cos 2t is +-0.6 over the whole record
    assert max(np.max(line.get_ydata()) for line in heave.lines) == pytest.approx(0.6, abs=1e-3)
    plt.close(fig)
    bare = [runs[0], runs[0].copy()]
    fig = figures.coupled_time_series_figure(bare, ["third-order restoring", "exact restoring"])
    assert "tank fluid angle [deg]" not in all_text(fig) and len(fig.axes) == 6  # no empty tank panel
    plt.close(fig)


def test_response_curve_names_the_ship_and_shows_the_sweep_down(response):
    fig = figures.response_curve_figure(response)
    ax = fig.axes[0]
    name = json.loads(response.attrs["inputs"])["model_at_first_frequency"]["ship"]["name"]
    assert ax.get_title().startswith(f"{name}:")
    down = [line for line in ax.lines if line.get_marker() == "s"]
    up = [line for line in ax.lines if line.get_marker() == "o"]
    # drawn after the sweep up, in another colour, filled: visible over it where the two coincide
    assert down and up and ax.lines.index(down[0]) > ax.lines.index(up[0])
    assert down[0].get_color() != up[0].get_color() and down[0].get_markerfacecolor() != "none"
    assert "agree at every frequency" in all_text(fig)
    plt.close(fig)


def test_validation_figure_states_the_peak_gap_and_fades_unreliable_phases(validation):
    # the fluid moment's share of the measured total, from the tables directly
    tables = omae2011_tables()
    share = validation["measured_fluid_rao"].values / tables["total_rao"].values
    assert validation["measured_fluid_share"].values == pytest.approx(share)
    fig = figures.tank_validation_figure(validation)
    text = all_text(fig)
    for amp, ratio in zip(validation["amplitude"].values, validation["peak_ratio"].values):
        assert f"{100 * (1 / ratio - 1):.0f} % ({amp:g} deg)" in text
    assert "decay" in text and "do not test the theory" in text
    faded = [line for line in fig.axes[1].lines if line.get_alpha() is not None and line.get_alpha() < 1]
    frequencies = np.concatenate([line.get_xdata() for line in faded])
    assert set(frequencies) == set(validation["frequency"].values[(share < 0.05).any(axis=0)])
    assert set(frequencies) and min(frequencies) > 2.5  # the high-frequency points only
    plt.close(fig)


def test_tuning_best_on_the_grid_edge_is_a_bound_and_the_legend_leaves_the_data(tank_ship):
    ds = tuning_study(*tank_ship, np.linspace(0.9, 1.2, 3), np.linspace(0.01, 0.03, 3), np.linspace(0.3, 2.0, 60))
    i, j = np.unravel_index(np.nanargmax(ds["peak_roll_reduction"].values), ds["peak_roll_reduction"].shape)
    on_edge = j in (0, 2) or i in (0, 2)
    fig = figures.tank_tuning_figure(ds)
    assert fig.axes[0].get_legend() is None and fig.legends  # below the axes, not over the map
    assert ("a bound" in all_text(fig)) == on_edge and on_edge  # more fluid reduces more: the largest mass wins
    plt.close(fig)


def test_trade_off_says_how_many_designs_it_shows():
    ds = design_result()
    fig = figures.design_trade_off_figure(ds)
    ax = fig.axes[0]
    points = next(line for line in ax.lines if line.get_marker() == "o")
    label = points.get_label()
    shown = int(re.search(r"(\d+) shown", label).group(1))
    assert shown == points.get_xdata().size == 4 and "1 not shown" in label and "deadweight" in label
    star = next(line for line in ax.lines if line.get_marker() == "*")
    assert star.get_markerfacecolor() == "none" and star.get_zorder() < points.get_zorder()  # the best's point shows
    plt.close(fig)


def test_sgisc_figure_keeps_its_curves_inside_and_names_the_critical_kgs():
    sweep = level1_sweep()
    steep = sweep.copy(deep=True)
    steep["ratio"].values[..., -1] = 1.7  # a curve that the old y-limit of 1 cut off
    fig = figures.sgisc_level1_against_kg_figure(steep, 2.7178)
    ax = fig.axes[0]
    top = ax.get_ylim()[1]
    assert all(np.nanmax(line.get_ydata()) <= top for line in ax.lines if len(line.get_ydata()) > 2)
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    for route in ("simplified", "alternative"):
        critical = sweep.attrs[f"critical_kg_{route}"]
        if math.isfinite(critical):
            assert f"{route} route: vulnerable above KG = {critical:.3f} m" in labels
    plt.close(fig)


def test_sgisc_figure_shows_undetermined_kgs_and_their_bounds():
    """A KG whose C1 is known only within 0.1 to 0.4 (undetermined cases) is drawn as a band and marked
    undetermined; a sweep without undetermined cases has no band."""
    from matplotlib.collections import PolyCollection

    plain = level2_sweep()
    fig = figures.sgisc_level1_against_kg_figure(level1_sweep(), 2.7178, plain)
    assert not any(isinstance(c, PolyCollection) for c in fig.axes[1].collections)
    plt.close(fig)
    open_ = plain.copy(deep=True)
    open_["c1_upper"].values[2] = 0.4
    open_["vulnerable"].values[2] = -1.0
    fig = figures.sgisc_level1_against_kg_figure(level1_sweep(), 2.7178, open_)
    ax = fig.axes[1]
    bands = [c for c in ax.collections if isinstance(c, PolyCollection)]
    band = bands[0].get_paths()[0].vertices if len(bands) == 1 else None
    at = band[np.isclose(band[:, 0], float(open_["kg"][2]))]  # the band's edge at the undetermined KG
    assert at[:, 1].min() == pytest.approx(0.1) and at[:, 1].max() == pytest.approx(0.4)
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any(label.startswith("undetermined at Level 2") for label in labels)
    marker = next(line for line in ax.lines if line.get_label().startswith("undetermined"))
    assert list(marker.get_xdata()) == [float(open_["kg"][2])]
    plt.close(fig)


def test_roll_histories_say_only_what_is_news(parametric_roll):
    fig = figures.roll_histories_figure([parametric_roll], ["Fig. 5a"], "t")
    assert parametric_roll.attrs["status"] == "completed"
    assert fig.axes[0].get_title() == "Fig. 5a"
    plt.close(fig)


def test_gz_calm_crest_trough_states_the_loading(gz_calm, gz_wave):
    fig = figures.gz_calm_crest_trough_figure([gz_calm, gz_wave], ["calm water", "crest"], "GZ")
    title = fig.axes[0].get_title()
    mass = 1025.0 * 20.0 * 6.0 * 2.0 / 1000  # the box barge at 2 m draft in sea water [t]
    assert f"displacement {mass:.4g} t" in title and "draft 2.000 m" in title and "KG 2.000 m" in title
    plt.close(fig)


def test_decay_figure_names_the_recorded_angle_not_the_tanks_tau(decay):
    t, angle, ds = decay
    fig = figures.decay_analysis_figure(t, angle, ds, "deg")
    labels = [fig.axes[1].get_xlabel(), fig.axes[1].get_ylabel()]
    assert not any("tau" in label for label in labels) and "x_m" in labels[0]
    plt.close(fig)


def test_threshold_jump_is_located_and_drawn_as_a_jump():
    zeta = 0.0482
    ds = threshold_curve(np.linspace(1.0, 1.6, 13), zeta, locate_jumps=True)
    assert ds.sizes["jump"] == 1
    at, before, after = (float(ds[k][0]) for k in ("jump_frequency_ratio", "h_critical_before_jump", "h_critical_after_jump"))
    assert 1.25 < at < 1.27 and before - after > 1.0
    # independently, on the margin along h: just below the jump no unstable h below the upper value,
    # just above it an unstable h just above the lower one (the tip of tongue 1)
    hs = np.linspace(0.0, before - 0.01, 2001)
    assert (ship_form_margin(at - 1e-4, hs, zeta) < 0).all()
    assert ship_form_margin(at + 1e-4, after + 0.01, zeta) > 0
    fig = figures.threshold_curve_figure(ds)
    curve = [line for line in fig.axes[0].lines if line.get_color() == "k" and line.get_linestyle() == "-"]
    assert len(curve) == 2  # broken at the jump, each piece ending on its side of it
    assert curve[0].get_xdata()[-1] == pytest.approx(at) and curve[0].get_ydata()[-1] == pytest.approx(before)
    assert curve[1].get_xdata()[0] == pytest.approx(at) and curve[1].get_ydata()[0] == pytest.approx(after)
    assert fig.axes[0].get_ylim()[1] > before  # the jump's top on the axes
    plt.close(fig)
