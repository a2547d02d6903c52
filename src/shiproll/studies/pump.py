"""An active tank's pump over the cells of a limits-of-stability map: the largest pressure, flow and power and
the mean energy per hour and saturated share of ``shiproll.studies.coupled.stability_map``'s pump variables
(``PUMP_VARIABLES``, per cell over its record window; docs/theory.md section 15), for a sweep task's numbers and a
map's summary alike.

Over which cells: the stable and unstable ones with a finite record (a capsized or failed cell stopped before or
within its record window, so its record is not the pump's steady work); a map without such a cell has none of
these numbers (NaN).
"""

import numpy as np

from shiproll.studies.coupled import PUMP_VARIABLES, STABLE, UNSTABLE

# the largest over the cells: over their record windows, and the whole runs' peaks (the start too)
EXTREMES = ("pump_pressure_max", "pump_flow_max", "pump_power_max", "pump_pressure_peak", "pump_power_peak")
MEANS = ("pump_energy_per_hour", "pump_saturated_fraction")  # the mean over the cells
CELLS = "stable and unstable cells (capsized and failed left out)"


def has_pump(ds) -> bool:
    """Whether ``ds`` has an active tank's pump variables."""
    return all(name in ds.data_vars for name in PUMP_VARIABLES)


def steady_cells(ds) -> np.ndarray:
    """The cells (booleans, the shape of the pump variables) the pump's map numbers are taken over (module
    docstring); every cell with a finite record where ``ds`` has no ``state`` on the same dims (realizations)."""
    keep = np.isfinite(ds["pump_power_max"].values)
    if "state" in ds.data_vars and ds["state"].dims == ds["pump_power_max"].dims:
        keep &= np.isin(ds["state"].values, (STABLE, UNSTABLE))
    return keep


def pump_over_cells(ds) -> dict:
    """{pump variable: the largest (EXTREMES) or the mean (MEANS) over :func:`steady_cells`} in the variables'
    units (Pa, m^3/s, W, kW h, 1); NaN where no cell counts."""
    keep = steady_cells(ds)
    out = {}
    for name in (*EXTREMES, *MEANS):
        values = ds[name].values[keep]
        values = values[np.isfinite(values)]
        out[name] = float((np.max if name in EXTREMES else np.mean)(values)) if values.size else float("nan")
    return out


__all__ = ["CELLS", "EXTREMES", "MEANS", "has_pump", "pump_over_cells", "steady_cells"]
