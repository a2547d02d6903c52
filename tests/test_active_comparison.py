"""The comparison of active tanks (shiproll.studies.active_comparison, docs/theory.md section 15.8): no tank,
the passive tank and each law at equal fluid mass on one grid, the pump's cost, and where each law beats the
passive tank; its report section."""

import math

import numpy as np
import pytest

from shiproll.descriptions.controller import Controller
from shiproll.descriptions.coupled import RunSettings, load_model_file
from shiproll.descriptions.presets import COUPLED, preset_path
from shiproll.errors import ShiprollInputError
from shiproll.studies.active_comparison import controller_comparison, tank_variants
from shiproll.studies.coupled import CAPSIZED, STABLE, UNSTABLE, resolve_model, stability_map
from shiproll.studies.coupled_design import resolved_with, without_tank

RUN = RunSettings(periods=60, record_periods=15, initial_heel=math.radians(2.0))
RATIOS, AMPLITUDES = np.array([2.2, 2.4]), np.array([0.8, 1.2])  # where the passive tank stops part of the band


@pytest.fixture(scope="module")
def models():
    model_file = load_model_file(preset_path("trawler", COUPLED))
    with_tank = resolve_model(model_file)
    return model_file, with_tank, resolved_with(with_tank, without_tank(model_file))


@pytest.fixture(scope="module")
def comparison(models):
    _, with_tank, bare = models
    return controller_comparison(tank_variants(with_tank, bare), RATIOS, AMPLITUDES, 0.3, math.pi, run=RUN)


def test_every_variant_has_the_same_tank_and_only_the_active_ones_a_pump(models):
    _, with_tank, bare = models
    variants = tank_variants(with_tank, bare)
    assert list(variants) == ["none", "passive", "roll-rate", "lyapunov", "tuning"]
    assert variants["none"].tank is None and variants["passive"].tank.controller is None
    for law in ("roll-rate", "lyapunov", "tuning"):
        assert variants[law].tank.tank == with_tank.tank.tank  # equal fluid mass: one tank
        assert variants[law].tank.controller.law == law
    with pytest.raises(ShiprollInputError, match="tank"):
        tank_variants(bare, bare)


def test_the_comparison_holds_each_variants_own_map(models, comparison):
    """Each slice is the map the variant gives alone: the join adds and drops nothing."""
    _, with_tank, bare = models
    alone = stability_map(tank_variants(with_tank, bare)["lyapunov"], RATIOS, AMPLITUDES, 0.3, math.pi, run=RUN)
    for name in ("state", "roll_amplitude", "pump_power_max", "pump_energy_per_hour"):
        np.testing.assert_array_equal(comparison[name].sel(tank="lyapunov").values, alone[name].values)
    assert float(comparison["unstable_area"].sel(tank="lyapunov")) == alone.attrs["unstable_area"]
    # no pump, no pump numbers
    assert np.isnan(comparison["pump_power_max"].sel(tank="passive").values).all()
    assert np.isnan(float(comparison["peak_pump_power"].sel(tank="none")))


def test_beats_and_loses_are_the_cells_where_the_states_differ_against_the_passive_tank(comparison):
    passive = comparison["state"].sel(tank="passive").values
    bad = np.isin(passive, (UNSTABLE, CAPSIZED))
    for law in ("roll-rate", "lyapunov", "tuning"):
        state = comparison["state"].sel(tank=law).values
        np.testing.assert_array_equal(comparison["beats_passive"].sel(tank=law).values == 1, bad & (state == STABLE))
        np.testing.assert_array_equal(comparison["loses_to_passive"].sel(tank=law).values == 1,
                                      ~bad & np.isin(state, (UNSTABLE, CAPSIZED)))
    assert (comparison["beats_passive"].sel(tank="none") == 0).all()
    beats = int(comparison["beats_passive"].sel(tank="lyapunov").sum())
    loses = int(comparison["loses_to_passive"].sel(tank="lyapunov").sum())
    assert (f"lyapunov: stable in {beats} of the passive tank's {int(bad.sum())} unstable or capsized cells, "
            f"unstable in {loses} cells where the passive tank is stable") in comparison.attrs["verdict"]


def test_on_the_default_ship_the_lyapunov_law_stops_roll_the_passive_tank_leaves(comparison):
    """At A_w 1.2 m, Fn 0.3 the passive tank leaves parametric roll in its band; the Lyapunov law with the
    default pump (20 kPa, 10 kW) stops it, within the pump's limits."""
    assert np.isin(comparison["state"].sel(tank="passive").values, (UNSTABLE, CAPSIZED)).any()
    assert int(comparison["beats_passive"].sel(tank="lyapunov").sum()) >= 1
    pump = Controller()
    assert float(comparison["peak_pump_power"].sel(tank="lyapunov")) <= pump.max_power * (1 + 1e-12)
    assert float(comparison["largest_pump_pressure"].sel(tank="lyapunov")) <= pump.max_pressure


def test_the_report_section_shows_each_variant_and_the_verdict(models, comparison):
    from shiproll.interfaces.report import render_report, report_summary
    from shiproll.studies.report import report_study

    from test_report import Page, page_text

    model_file, with_tank, _ = models
    study = report_study(model_file, resolved=with_tank, ratios=RATIOS, amplitudes=AMPLITUDES)
    page = Page(render_report(study, active=comparison))
    assert page.errors == []
    text = page_text(page.sections["active"])
    assert "not run" not in text and "Where the active tank beats the passive one" in text
    for name in ("none", "passive", "roll-rate", "lyapunov", "tuning"):
        assert name in text
    summary = report_summary(study, active=comparison)
    assert summary["active_unstable_area_lyapunov"] == float(comparison["unstable_area"].sel(tank="lyapunov"))
    assert "were not compared" in page_text(Page(render_report(study)).sections["active"])


def test_the_report_shows_every_law_in_irregular_seas_when_the_study_ran_them(models, comparison):
    """``report --active --irregular``: section 7's study over every variant, and section 8 its table with the
    pump's numbers (a tiny study: the table's rows, not the probabilities, are under test)."""
    import warnings

    from shiproll.interfaces.report import render_report
    from shiproll.studies import irregular
    from shiproll.studies.active_comparison import irregular_variants
    from shiproll.studies.report import report_study

    from test_report import Page, page_text

    model_file, with_tank, bare = models
    variants = irregular_variants(tank_variants(with_tank, bare))
    assert list(variants) == ["without_tank", "with_tank", "roll-rate", "lyapunov", "tuning"]
    settings = irregular.IrregularSettings(duration=40.0, ramp=5.0, realizations=2, components=15, lost_energy=0.05,
                                           steps_per_period=8, exposure=40.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # few components, a short record: the test wants it small
        result = irregular.band_study(variants, settings, froude_numbers=[0.3], heights=[2.0])
    study = report_study(model_file, resolved=with_tank, ratios=RATIOS, amplitudes=AMPLITUDES)
    text = page_text(Page(render_report(study, irregular=result, active=comparison)).sections["active"])
    assert "In irregular seas" in text
    for name in ("without tank", "with tank", "roll-rate", "lyapunov", "tuning"):
        assert name in text
    assert np.isnan(result["pump_energy_per_hour_mean"].sel(tank="with_tank").values).all()
    assert (result["pump_energy_per_hour_mean"].sel(tank="lyapunov").values >= 0).all()
