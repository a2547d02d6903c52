"""Writing study results: NetCDF, CSV (tabular data) and PNG, chosen by the file suffix."""

from pathlib import Path

import xarray as xr

from shiproll.errors import ShiprollInputError

SUFFIXES = (".nc", ".csv", ".png")


def check_out_path(path, flag: str = "--out") -> Path:
    path = Path(path)
    if path.suffix.lower() not in SUFFIXES:
        raise ShiprollInputError(f"{flag}: expected a file ending in {', '.join(SUFFIXES)}, received {str(path)!r}")
    if path.parent and not path.parent.exists():
        raise ShiprollInputError(f"{flag}: folder {str(path.parent)!r} does not exist")
    return path


def write_netcdf(ds: xr.Dataset, path) -> Path:
    path = Path(path)
    clean = ds.copy()
    for name, var in clean.variables.items():
        if var.dtype == object:
            clean[name] = var.astype(str)
    clean.to_netcdf(path, engine="h5netcdf")
    return path


def write_csv(ds: xr.Dataset, path) -> Path:
    """Long-format CSV: one row per point of the dataset's dimensions, units in the header."""
    path = Path(path)
    frame_vars = [v for v in ds.data_vars if set(ds[v].dims) == set(ds.dims) or len(ds.dims) == 1]
    main = ds[frame_vars] if frame_vars else ds
    flat = main.to_dataframe().reset_index()
    headers = []
    for col in flat.columns:
        units = ds[col].attrs.get("units") if col in ds.variables else None
        headers.append(f"{col} [{units}]" if units else col)
    flat.columns = headers
    flat.to_csv(path, index=False)
    return path


def write_result(ds: xr.Dataset, path, figure=None) -> Path:
    """Write ``ds`` to ``path`` by suffix; ``figure(ds, path)`` draws the PNG."""
    path = check_out_path(path)
    suffix = path.suffix.lower()
    if suffix == ".nc":
        return write_netcdf(ds, path)
    if suffix == ".csv":
        return write_csv(ds, path)
    if figure is None:
        raise ShiprollInputError(f"--out: this command writes no figure; use .nc or .csv, received {str(path)!r}")
    figure(ds, path)
    return path
