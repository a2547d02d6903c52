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
