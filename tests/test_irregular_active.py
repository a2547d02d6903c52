"""An active U-tank in irregular seas (issue 19; docs/theory.md sections 14.8 and 15): the pump off gives the
passive tank's bits, a law with zero gains the passive tank's roll and no energy, one component the controlled
regular-wave run (``simulate``), and at the parametric band's peak sea a working roll-rate law lowers the
exceedance against the bare ship within the pump's limits."""

import dataclasses
import json
import math

import numpy as np
import pytest

from shiproll.descriptions.controller import Controller
from shiproll.descriptions.coupled import load_model_file
from shiproll.descriptions.presets import COUPLED, preset_path
from shiproll.descriptions.seas import SeaState
from shiproll.models import active_tank, irregular_coupled
from shiproll.studies import irregular
from shiproll.studies.coupled import PUMP_VARIABLES, resolve_model
from shiproll.studies.coupled_design import without_tank
from test_irregular_coupled import _weakly_damped, one_component, one_component_run

# the roll-rate law's gains of the model file's defaults: g K_l = 1e5 Pa s/rad (docs/theory.md eq. 15.3)
WORKING = {"gain": 2.0, "level_gain": 5.0e4, "level_rate_gain": 3.0e4}
ZERO = {"gain": 0.0, "level_gain": 0.0, "level_rate_gain": 0.0}
# a pump too small for the law: its pressure and power limits cut the command (eq. 15.2)
SMALL_PUMP = {"max_pressure": 100.0, "max_power": 1.0}


def _with_controller(model, controller):
    return dataclasses.replace(model, tank=dataclasses.replace(model.tank, controller=controller))


@pytest.fixture(scope="module")
def ships():
    file = load_model_file(preset_path("trawler", COUPLED))
    return {"with_tank": resolve_model(file), "without_tank": resolve_model(without_tank(file))}


def _band_study(models):
    """The weakly damped ships (tests/test_irregular_coupled.py) at the band's peak sea at Fn 0.3, H_s 3 m: 6
    realizations of 200 s."""
    seas = irregular.parametric_band_seas(models["bare"], [0.3], [3.0])
    settings = irregular.IrregularSettings(duration=200.0, ramp=30.0, realizations=6, components=100, seed=2,
                                           lost_energy=0.02, thresholds=(math.radians(5.0), math.radians(25.0)))
    with pytest.warns(Warning):  # 100 components do not resolve the record; the sea is steep
        return irregular.irregular_study(models, seas, [0.3], math.pi, settings)


@pytest.fixture(scope="module")
def weak(ships):
    return {"bare": _weakly_damped(ships["without_tank"]), "passive": _weakly_damped(ships["with_tank"])}


@pytest.fixture(scope="module")
def passive_study(weak):
    """The bare ship and the passive tank alone: the passive kernel, no controller rows."""
    return _band_study(weak)


@pytest.fixture(scope="module")
def mixed_study(weak):
    """Every kind in one study (one batch on the controlled state): no tank, the passive tank, a law with zero
    gains, the working roll-rate law and the same law on a pump too small for it."""
    tank = weak["passive"]
    return _band_study({**weak, "zero": _with_controller(tank, Controller("roll-rate", gains=ZERO)),
                        "roll-rate": _with_controller(tank, Controller("roll-rate", max_pressure=2.0e4, gains=WORKING)),
                        "small-pump": _with_controller(tank, Controller("roll-rate", gains=WORKING, **SMALL_PUMP))})


def _assert_same_bits(a, b, names):
    for name in names:
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)


def test_the_controlled_state_keeps_the_passive_layout_and_adds_the_controllers_rows():
    assert irregular_coupled.n_state(7, controlled=True) == irregular_coupled.n_state(7) + active_tank.N_CONTROLLER_STATES


def test_a_passive_controller_gives_the_tank_without_one_bit_for_bit(weak, passive_study):
    off = _band_study({"bare": weak["bare"],
                       "passive": _with_controller(weak["passive"], Controller("passive", gains=WORKING))})
    _assert_same_bits(off, passive_study, passive_study.data_vars)
    assert "pump_energy_per_hour" not in off and list(off.controller.values) == ["none", "passive"]


def test_zero_gains_give_the_passive_tanks_roll_bit_for_bit_and_no_pump_energy(passive_study, mixed_study):
    # the passive runs of a study with active tanks (the controlled kernel, their controller rows idle) and a law
    # with every gain zero (the pump on, asked for nothing) both keep the passive kernel's bits
    passive = passive_study.sel(tank="passive")
    assert float(passive.roll_max.max()) > 0.05  # the tank's roll is not trivially zero
    for name in ("bare", "passive"):
        _assert_same_bits(mixed_study.sel(tank=name), passive_study.sel(tank=name), passive_study.data_vars)
    zero = mixed_study.sel(tank="zero")
    per_realization = [n for n, v in passive_study.data_vars.items() if "realization" in v.dims]
    _assert_same_bits(zero, passive, per_realization)
    assert np.all(zero.pump_energy_per_hour.values == 0.0) and np.all(zero.pump_pressure_max.values == 0.0)
    assert np.all(zero.pump_saturated_fraction.values == 0.0)
    # no pump, no pump numbers
    for name in ("bare", "passive"):
        assert np.all(np.isnan(mixed_study[list(PUMP_VARIABLES)].sel(tank=name).to_array().values))
    assert list(mixed_study.controller.values) == ["none", "passive", "roll-rate", "roll-rate", "roll-rate"]
    assert set(json.loads(mixed_study.attrs["controller_settings"])) == {"zero", "roll-rate", "small-pump"}


def test_one_component_gives_the_controlled_roll_and_pump_of_simulate(ships):
    # Neves et al. Fig. 5's condition at A_w = 1.5 m, where the passive tank leaves 21 deg of roll, and a weak
    # roll-rate law that works against its limits half the time: the irregular kernel's controller (the same
    # sample interval: 2 steps of T_e / 48) against the regular run's; Cummins' memory in place of the frozen
    # coefficients moves the roll by 2 % (tests/test_irregular_coupled.py), the flow and power with it (reached:
    # roll 1.9 %, |dp| 1.6 %, |Q| 4.2 %, |P| 9 %, energy per hour 0.4 %)
    controller = Controller("roll-rate", gains={"gain": 0.5, "level_gain": 5.0e3, "level_rate_gain": 0.0})
    model = _with_controller(ships["with_tank"], controller)
    regular, out = one_component_run(model, 2.3, 1.5, 0.3, math.pi, None)
    assert regular.attrs["state"] == "unstable" and regular.attrs["roll_amplitude_deg"] > 15
    assert regular.attrs["pump_saturated_fraction"] > 0.2
    result = out["result"]
    roll = math.degrees(0.5 * (result.maxima[1, 0] - result.minima[1, 0]))
    assert roll == pytest.approx(regular.attrs["roll_amplitude_deg"], rel=0.04)
    assert out["sample_intervals"][0] == pytest.approx(regular.attrs["controller_sample_interval_min"], rel=1e-12)
    pump = {name: values[0] for name, values in irregular.pump_outcomes(out).items()}
    for name, tolerance in (("pump_pressure_max", 0.04), ("pump_flow_max", 0.06), ("pump_energy_per_hour", 0.04),
                            ("pump_power_max", 0.12)):
        assert pump[name] == pytest.approx(regular.attrs[name], rel=tolerance), name
    assert pump["pump_power_max"] <= pump["pump_pressure_max"] * pump["pump_flow_max"]


def test_one_component_the_lyapunov_law_stops_the_roll_the_passive_tank_leaves_as_simulate_does(ships):
    # the same condition: the passive tank rolls 21 deg in both kernels, the Lyapunov law (the file's default
    # gains) stops it in both; a kernel that sampled the controller but did not apply the pump would roll on
    passive_regular, passive = one_component(ships["with_tank"], 2.3, 1.5, 0.3, math.pi, None)
    assert passive_regular.attrs["state"] == "unstable" and passive["roll"] > 15
    regular, controlled = one_component(_with_controller(ships["with_tank"], Controller("lyapunov")), 2.3, 1.5, 0.3,
                                        math.pi, None)
    assert regular.attrs["state"] == "stable" and controlled["roll"] < 0.5


def test_a_working_roll_rate_law_lowers_the_exceedance_within_the_pumps_limits(mixed_study):
    at = mixed_study.isel(froude_number=0, sea=0)
    exceeded = at.record_probability.sel(threshold=5.0)
    assert float(exceeded.sel(tank="bare")) >= 0.5  # the bare ship rolls past 5 deg in this sea
    assert float(exceeded.sel(tank="roll-rate")) < float(exceeded.sel(tank="bare"))
    assert int(at.failed.sum()) == 0
    # the law takes more of the roll than the passive tank of the same fluid, in every realization
    assert np.all(at.roll_std.sel(tank="roll-rate").values < at.roll_std.sel(tank="passive").values)
    for name, pump in (("roll-rate", {"max_pressure": 2.0e4, "max_power": 1.0e4}), ("small-pump", SMALL_PUMP)):
        numbers = at.sel(tank=name)
        assert np.all(numbers.pump_pressure_max.values <= pump["max_pressure"])
        assert np.all(numbers.pump_power_max.values <= pump["max_power"] * (1 + 1e-9))
        assert np.all(numbers.pump_energy_per_hour.values > 0)
    small = at.sel(tank="small-pump")
    # the small pump's limits cut the command: its largest pressure and power are its limits
    assert np.all(small.pump_saturated_fraction.values > 0)
    assert float(small.pump_pressure_max.max()) == pytest.approx(SMALL_PUMP["max_pressure"], rel=1e-9)
    assert float(small.pump_power_max.max()) == pytest.approx(SMALL_PUMP["max_power"], rel=1e-9)
    # the per-condition numbers are the realizations' means
    np.testing.assert_allclose(at.pump_energy_per_hour_mean.sel(tank="roll-rate"),
                               at.pump_energy_per_hour.sel(tank="roll-rate").mean("realization"), rtol=1e-12)


def test_a_sample_interval_far_below_the_runs_step_warns_and_says_what_was_run(ships):
    # the controller samples in whole steps of the run: one asked far shorter than a step is run at one step
    fast = _with_controller(ships["with_tank"], Controller("roll-rate", sample_interval=0.001, gains=WORKING))
    settings = irregular.IrregularSettings(duration=20.0, ramp=5.0, realizations=1, components=10, lost_energy=0.05,
                                           exposure=20.0)
    seas = [SeaState("jonswap", significant_height=1.0, peak_period=6.0)]
    with pytest.warns(Warning) as caught:
        ds = irregular.irregular_study({"fast": fast}, seas, [0.0], math.pi, settings)
    step = json.loads(ds.attrs["solver_settings"])["time_step"]
    assert any("sample_interval: 0.001 s asked" in str(w.message) for w in caught)
    assert float(ds.controller_sample_interval.sel(tank="fast")) == pytest.approx(step, rel=1e-12)
