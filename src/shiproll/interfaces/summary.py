"""Summaries of result Datasets for ``--json`` and the text output.

The rule of the house: every public study returns a labelled ``xarray.Dataset`` (numbers as
variables with ``units`` and ``long_name``, outcomes and notes as attrs, provenance attrs), and
whatever the CLI prints is derived from that Dataset here, never computed a second time.
"""

import json

import numpy as np

PROVENANCE = ("shiproll_version", "library_versions", "study", "inputs", "solver_settings", "created_utc")


def _plain(value):
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    return value


def dataset_summary(ds, variables=None, attrs=None, max_length: int = 64) -> dict:
    """A plain dict from a result Dataset.

    Parameters
    ----------
    ds : xarray.Dataset
    variables : sequence of str or None
        Data variables to include; default every variable with at most ``max_length`` values.
        0-d variables become numbers, others nested lists.
    attrs : sequence of str or None
        Attributes to include; default every attribute except the provenance ones.
    """
    out = {}
    names = list(ds.data_vars) if variables is None else list(variables)
    for name in names:
        var = ds[name]
        if variables is None and var.size > max_length:
            continue
        out[name] = _plain(var.values)
    keys = [k for k in ds.attrs if k not in PROVENANCE] if attrs is None else list(attrs)
    for key in keys:
        value = ds.attrs[key]
        if isinstance(value, str) and value[:1] in "[{":
            try:
                value = json.loads(value)
            except ValueError:
                pass
        out[key] = _plain(value)
    return out


def units_of(ds, variables=None) -> dict:
    """{name: units} of the variables (those with a ``units`` attribute)."""
    names = list(ds.data_vars) if variables is None else list(variables)
    return {n: ds[n].attrs["units"] for n in names if "units" in ds[n].attrs}


# an active tank's numbers (shiproll.studies.coupled.PUMP_VARIABLES): name -> (the summary's name for one run, for
# many cells or realizations, scale to the summary's unit); the pressure in kPa, the power in kW, the energy per hour
# in kW h as the study gives it
PUMP_SUMMARY = {"pump_pressure_max": ("pump_pressure_max_kpa", "pump_pressure_max_kpa", 1e-3),
                "pump_flow_max": ("pump_flow_max", "pump_flow_max", 1.0),
                "pump_power_max": ("pump_power_max_kw", "pump_power_max_kw", 1e-3),
                "pump_energy_per_hour": ("pump_energy_per_hour_kwh", "pump_energy_per_hour_mean_kwh", 1.0),
                "pump_saturated_fraction": ("pump_saturated_fraction", "pump_saturated_fraction_mean", 1.0),
                "pump_pressure_peak": ("pump_pressure_peak_kpa", "pump_pressure_peak_kpa", 1e-3),
                "pump_power_peak": ("pump_power_peak_kw", "pump_power_peak_kw", 1e-3)}


def _finite_or_none(value):
    value = float(value)
    return value if np.isfinite(value) else None


def pump_summary(ds, over: str | None = None) -> dict:
    """The tank's controller (attr ``controller``: a law, "passive", or "none" without a tank) and, where the
    Dataset has an active tank's numbers (``shiproll.studies.coupled.PUMP_VARIABLES``), the pump's largest pressure
    [kPa], flow [m^3/s] and power [kW], its energy per hour [kW h] and saturated share: a run's attributes as they
    are; variables over a map's cells or many realizations the largest pressure, flow and power and the mean
    energy per hour and saturated share (``*_mean``), as ``shiproll.studies.pump.pump_over_cells`` takes them (a
    map's over its stable and unstable cells), with ``pump_over`` saying over what (``over`` names realizations).
    Nothing of the pump where the Dataset has none (a passive tank, no tank)."""
    from shiproll.studies.pump import CELLS, has_pump, pump_over_cells, steady_cells

    out = {}
    if "controller" in ds.attrs:
        out["controller"] = str(ds.attrs["controller"])
    elif "controller" in ds.coords and ds["controller"].ndim == 0:  # one tank of an irregular study
        out["controller"] = str(ds["controller"].values)
    if all(name in ds.attrs for name in PUMP_SUMMARY):
        out.update({one: _finite_or_none(ds.attrs[name] * scale) for name, (one, _, scale) in PUMP_SUMMARY.items()})
        return out
    if not has_pump(ds):
        return out
    numbers = pump_over_cells(ds)
    out.update({many: _finite_or_none(numbers[name] * scale) for name, (_, many, scale) in PUMP_SUMMARY.items()})
    out["pump_over"] = (f"largest pressure, flow and power, mean energy per hour and saturated share over the "
                        f"{int(steady_cells(ds).sum())} {over or CELLS}")
    return out


# shiproll.studies.irregular's outcomes of a realization, and the quantiles of the largest roll it reports
COMPLETED, CAPSIZED, FAILED = 0, 1, 2
ROLL_MAX_QUANTILES = (0.5, 0.9, 0.99)


def irregular_summary(ds, tank, sea: int = 0, froude_number: int = 0) -> dict:
    """One condition (a ``tank`` label, the sea state and Froude number at these positions) of the
    Dataset of :func:`shiproll.studies.irregular.irregular_study`, as plain numbers.

    Per threshold [deg] (``thresholds_deg``, in the Dataset's order) the probability that the roll exceeds
    it within the exposure with its confidence interval, and the share of records that did; the capsize
    probability with its interval; the counts (realizations run, trials counted, capsized, failed: a
    failed realization is in no probability); the standard deviations of heave [m], roll, pitch and the
    tank fluid angle [deg] as the root mean square of the completed records' own (equal records: the
    pooled variance within records); the mean realized H_s [m] of the completed records; and the 50, 90
    and 99 % quantiles of the records' largest |roll| [deg] (failed records left out) as the empirical
    distribution gives them (inverted CDF: a sample value; inf, null in JSON, where capsized records
    reach that quantile).
    """
    one = ds.sel(tank=tank).isel(sea=sea, froude_number=froude_number)
    status = one["status"].values
    completed = status == COMPLETED
    maxima = one["roll_max"].values[status != FAILED]

    def rms(name):
        values = one[name].values[completed]
        values = values[np.isfinite(values)]
        return float(np.sqrt(np.mean(values**2))) if values.size else float("nan")

    quantiles = (np.quantile(maxima, ROLL_MAX_QUANTILES, method="inverted_cdf") if maxima.size
                 else np.full(len(ROLL_MAX_QUANTILES), np.nan))
    realized = one["hs_realized"].values[completed]
    realized = realized[np.isfinite(realized)]
    return {
        "thresholds_deg": _plain(np.round(one["threshold"].values, 9)),  # 30, not 29.999999999999996 (via rad)
        **{name: _plain(one[name].values) for name in ("exceedance_probability", "ci_low", "ci_high",
                                                       "record_probability")},
        **{name: _plain(one[name].values) for name in ("capsize_probability", "capsize_ci_low", "capsize_ci_high")},
        "realizations": int(status.size), "trials": _plain(one["trials"].values),
        "capsized": int((status == CAPSIZED).sum()), "failed": _plain(one["failed"].values),
        "hs_realized_mean": float(realized.mean()) if realized.size else float("nan"),
        "heave_std": rms("heave_std"), "roll_std_deg": rms("roll_std"), "pitch_std_deg": rms("pitch_std"),
        "tank_std_deg": rms("tank_std"),
        "roll_max_deg": {f"q{round(100 * q)}": float(v) for q, v in zip(ROLL_MAX_QUANTILES, quantiles)},
    }


def irregular_map_summary(ds, threshold: int = 0) -> dict:
    """The grid of an irregular-seas map (the Dataset of :func:`shiproll.studies.irregular.irregular_study`
    with its sea states unstacked onto (significant_height, period)): its axes, and per tank label the
    probability of exceeding the threshold at position ``threshold`` within the exposure with its interval
    and the capsize probability, as nested lists in the order (significant_height, period, froude_number);
    null where the cell was not run (beyond the breaking limit) or had no trial."""
    period = next(d for d in ds["exceedance_probability"].dims if d not in ("tank", "significant_height",
                                                                             "froude_number", "threshold"))
    order = ("significant_height", period, "froude_number")
    pick = ds.isel(threshold=threshold)
    per_tank = {}
    for tank in ds["tank"].values.tolist():
        one = pick.sel(tank=tank)
        per_tank[tank] = {name: _plain(one[name].transpose(*order).values)
                          for name in ("exceedance_probability", "ci_low", "ci_high", "capsize_probability")}
    return {"dims": list(order), "significant_height": _plain(ds["significant_height"].values),
            period: _plain(ds[period].values), "froude_number": _plain(ds["froude_number"].values),
            "threshold_deg": float(ds["threshold"].values[threshold]), "results": per_tank}
