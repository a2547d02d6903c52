"""The comparison an active-tank designer wants (docs/theory.md section 15.8): one ship with no tank, its
passive tank and the same tank with a pump driven by each law, at equal fluid mass (the same tank: the pump
adds no fluid), on the same limits-of-stability grid, with what each law costs in pump power and energy,
and where the active tank beats the passive one and where it does not.
"""

import json
import math
from dataclasses import replace

import numpy as np
import xarray as xr

from shiproll.descriptions.controller import LAWS, Controller
from shiproll.errors import ShiprollInputError
from shiproll.studies.coupled import (CAPSIZED, PUMP_VARIABLES, STABLE, UNSTABLE, CoupledModel, is_active,
                                      stability_map)
from shiproll.studies.provenance import coordinate, provenance
from shiproll.studies.pump import CELLS, has_pump, pump_over_cells

ACTIVE_LAWS = tuple(law for law in LAWS if law != "passive")
MAP_VARIABLES = ("state", "roll_amplitude", "tank_amplitude")


def tank_variants(with_tank: CoupledModel, bare: CoupledModel, laws=ACTIVE_LAWS) -> dict:
    """{"none": the bare ship, "passive": its tank, law: the same tank with a pump driven by the law} -- the
    laws with the pump and gains of the tank's own controller (its model file's [controller]) where it has
    one, else the defaults (``shiproll.descriptions.controller``). Equal fluid mass: one tank for all."""
    if with_tank.tank is None:
        raise ShiprollInputError("tank: the comparison of active tanks needs a model with a tank, received none")
    own = with_tank.tank.controller or Controller()
    passive = replace(with_tank, tank=replace(with_tank.tank, controller=None))
    variants = {"none": bare, "passive": passive}
    for law in laws:
        variants[law] = replace(with_tank, tank=replace(with_tank.tank, controller=own.with_law(law, "controller")))
    return variants


def irregular_variants(variants: dict) -> dict:
    """The variants of :func:`tank_variants` under the tank labels of ``shiproll.studies.irregular.band_study``
    (``without_tank`` the bare ship, ``with_tank`` the passive tank, then the laws), for one irregular-sea study
    in which every variant meets the same realizations."""
    names = {"none": "without_tank", "passive": "with_tank"}
    return {names.get(name, name): model for name, model in variants.items()}


def controller_comparison(variants: dict, ratios, amplitudes, froude_number: float, heading: float, *, run=None,
                          progress=None) -> xr.Dataset:
    """Limits-of-stability maps of every variant (:func:`tank_variants`) on one grid, joined on a ``tank``
    dimension, with the pump's numbers of the active ones (NaN elsewhere) and per variant: the unstable area,
    the largest pump power and pressure over the stable and unstable cells (steady, and the whole runs' peak), the
    mean energy per hour and the mean saturated share; ``beats_passive`` / ``loses_to_passive`` mark the cells where an active law is
    stable and the passive tank is not, and the reverse (attrs ``verdict``: the counts in words)."""
    maps = {}
    names = list(variants)
    for n, (name, model) in enumerate(variants.items()):
        maps[name] = stability_map(model, ratios, amplitudes, froude_number, heading, run=run,
                                   progress=None if progress is None else _shifted(progress, n, len(names)))
    first = maps[names[0]]
    dims = ("tank", "wave_amplitude", "frequency_ratio")
    shape = first["state"].shape
    data = {}
    for var in MAP_VARIABLES + tuple(PUMP_VARIABLES):
        values = np.stack([maps[name][var].values if var in maps[name] else np.full(shape, np.nan) for name in names])
        source = next(maps[name][var] for name in names if var in maps[name])
        data[var] = (dims, values, dict(source.attrs))
    state = data["state"][1]
    passive_bad = np.isin(maps["passive"]["state"].values, (UNSTABLE, CAPSIZED)) if "passive" in maps else None
    active = [is_active(variants[name]) for name in names]
    if passive_bad is not None:
        good = state == STABLE
        beats = good & passive_bad[None] & np.array(active)[:, None, None]
        loses = np.isin(state, (UNSTABLE, CAPSIZED)) & ~passive_bad[None] & np.array(active)[:, None, None]
        data["beats_passive"] = (dims, beats.astype(np.int8),
                                 {"long_name": "active law stable where the passive tank is not", "units": "1"})
        data["loses_to_passive"] = (dims, loses.astype(np.int8),
                                    {"long_name": "active law unstable or capsized where the passive tank is stable",
                                     "units": "1"})
    pump = {name: pump_over_cells(maps[name]) if has_pump(maps[name]) else {} for name in names}

    def over_cells(variable):
        return [pump[name].get(variable, math.nan) for name in names]

    per_tank = {
        "unstable_area": ([maps[name].attrs["unstable_area"] for name in names],
                          "unstable or capsized cells times the cell area", "1"),
        "unstable_fraction": ([maps[name].attrs["unstable_fraction"] + maps[name].attrs["capsized_fraction"]
                               for name in names], "share of unstable or capsized cells", "1"),
        "largest_pump_power": (over_cells("pump_power_max"), f"largest pump power over the record windows of the {CELLS}",
                               "W"),
        "peak_pump_power": (over_cells("pump_power_peak"),
                            f"largest pump power over the whole runs (the start from the initial heel too) of the {CELLS}",
                            "W"),
        "largest_pump_pressure": (over_cells("pump_pressure_max"),
                                  f"largest pump pressure over the record windows of the {CELLS}", "Pa"),
        "mean_pump_energy_per_hour": (over_cells("pump_energy_per_hour"),
                                      f"mean energy the pump draws per hour of the record windows of the {CELLS}",
                                      "kW h"),
        "mean_saturated_fraction": (over_cells("pump_saturated_fraction"),
                                    f"mean share of the steps with the pump at a limit, {CELLS}", "1"),
    }
    for name, (values, text, units) in per_tank.items():
        data[name] = ("tank", np.asarray(values, float), {"long_name": text, "units": units})
    coords = {"tank": ("tank", names, {"long_name": "tank and its pump's law"}),
              "frequency_ratio": coordinate(first["frequency_ratio"].values, "frequency_ratio",
                                            "encounter frequency / roll natural frequency", "1"),
              "wave_amplitude": coordinate(first["wave_amplitude"].values, "wave_amplitude", "wave amplitude", "m")}
    settings = {name: json.loads(maps[name].attrs["controller_settings"]) for name in names
                if "controller_settings" in maps[name].attrs}
    ds = xr.Dataset(data, coords=coords, attrs=provenance(
        "controller_comparison", {"ship": first.attrs.get("ship", ""), "froude_number": froude_number,
                                  "heading_deg": math.degrees(heading)},
        {"maps": first.attrs.get("method", "time-domain"), "controllers": json.dumps(settings),
         "equal_fluid_mass": "one tank for every variant: the pump adds no fluid"}))
    ds.attrs["verdict"] = verdict(ds)
    return ds


def _shifted(progress, index, count):
    """A map's progress(done, total) as a part of the comparison's."""
    def report(done, total):
        progress(index * total + done, count * total)
    return report


def verdict(ds: xr.Dataset) -> str:
    """Where each active law beats the passive tank and where it does not, in words, from the Dataset."""
    if "beats_passive" not in ds:
        return "no passive tank in the comparison"
    parts = []
    passive_bad = int(np.isin(ds["state"].sel(tank="passive").values, (UNSTABLE, CAPSIZED)).sum())
    for name in ds["tank"].values:
        if name in ("none", "passive"):
            continue
        beats = int(ds["beats_passive"].sel(tank=name).sum())
        loses = int(ds["loses_to_passive"].sel(tank=name).sum())
        parts.append(f"{name}: stable in {beats} of the passive tank's {passive_bad} unstable or capsized cells, "
                     f"unstable in {loses} cells where the passive tank is stable; pump power at most "
                     f"{_kw(float(ds['largest_pump_power'].sel(tank=name)))} kW steady and "
                     f"{_kw(float(ds['peak_pump_power'].sel(tank=name)))} kW from the start, "
                     f"{_kwh(float(ds['mean_pump_energy_per_hour'].sel(tank=name)))} kWh per hour on average")
    return "; ".join(parts)


def _kw(watts: float) -> str:
    """[W] as kW for the verdict: below half a watt the pump is idle (0)."""
    return "-" if not np.isfinite(watts) else ("0" if watts < 0.5 else f"{watts / 1e3:.3g}")


def _kwh(energy: float) -> str:
    return "-" if not np.isfinite(energy) else ("0" if energy < 5e-4 else f"{energy:.3g}")
