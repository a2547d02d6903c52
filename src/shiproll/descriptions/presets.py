"""Bundled input files, with their provenance written inside them."""

from importlib.resources import files
from pathlib import Path

from shiproll.errors import ShiprollInputError

PRESETS = {
    "trawler": "trawler.toml",
    "antisymmetric-example": "antisymmetric_example.toml",
}


def preset_path(name: str) -> Path:
    if name not in PRESETS:
        raise ShiprollInputError(f"--preset: expected one of {sorted(PRESETS)}, received {name!r}")
    return Path(str(files("shiproll") / "data" / PRESETS[name]))
