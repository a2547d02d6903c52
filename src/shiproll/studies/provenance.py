"""Provenance attributes carried by every Dataset that a study returns."""

import dataclasses
import datetime
import functools
import importlib.metadata
import json
import platform
import sys

import numpy as np
import xarray as xr

from shiproll import __version__


def _plain(value):
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: _plain(getattr(value, f.name)) for f in dataclasses.fields(value) if f.repr}
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    return value


# every result's bits depend on these; h5netcdf and zarr write the files (listed whether or not this
# process has imported them yet: provenance is taken before the file is written)
CORE_LIBRARIES = ("numpy", "scipy", "numba", "xarray", "h5netcdf", "zarr")
# recorded where this process has imported them (xarray itself imports dask when it writes a file, so a
# dask listed is one present, not necessarily one that computed the result)
OPTIONAL_LIBRARIES = ("capytaine", "dask", "distributed", "trimesh")


@functools.lru_cache(maxsize=None)
def _version(name: str) -> str:
    try:
        return importlib.metadata.version(name)
    except importlib.metadata.PackageNotFoundError:
        return "not installed"


def library_versions() -> str:
    """JSON text of the versions behind a result: Python, the core numerical and file libraries, and
    those of the optional ones that this process has imported: a result's last bits depend on them."""
    versions = {"python": platform.python_version()}
    for name in CORE_LIBRARIES + tuple(n for n in OPTIONAL_LIBRARIES if n in sys.modules):
        versions[name] = _version(name)
    return json.dumps(versions, sort_keys=True)


def provenance(study: str, inputs, settings) -> dict[str, str]:
    """attrs for a result Dataset: version, study name, inputs and solver settings as JSON text, and the
    versions of the libraries behind it (:func:`library_versions`)."""
    return {
        "shiproll_version": __version__,
        "library_versions": library_versions(),
        "study": study,
        "inputs": json.dumps(_plain(inputs), sort_keys=True),
        "solver_settings": json.dumps(_plain(settings), sort_keys=True),
        "created_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
    }


def coordinate(values, name: str, long_name: str, units: str) -> xr.DataArray:
    """A 1-D coordinate with ``long_name`` and ``units`` attributes."""
    return xr.DataArray(np.asarray(values), dims=name, name=name, attrs={"long_name": long_name, "units": units})
