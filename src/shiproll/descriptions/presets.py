"""Bundled input files, with their provenance written inside them."""

from importlib.resources import files
from pathlib import Path

from shiproll.errors import ShiprollInputError

PRESETS = {
    "trawler": "trawler.toml",
    "antisymmetric-example": "antisymmetric_example.toml",
    "trawler-tank": "trawler_tank.toml",
}


TANK_PRESETS = ("omae2011", "neves2007-1", "neves2007-2", "neves2007-3", "neves2007-4", "neves2007-5")


def tank_preset(name: str):
    """A bundled U-tank (``data/tanks.toml``, provenance in its ``source``)."""
    import tomllib

    from shiproll.descriptions.tank import UTank

    if name not in TANK_PRESETS:
        raise ShiprollInputError(f"--preset: expected one of {list(TANK_PRESETS)}, received {name!r}")
    with (files("shiproll") / "data" / "tanks.toml").open("rb") as fh:
        table = tomllib.load(fh)[name]
    return UTank.from_mapping({**table, "name": name}, f"preset {name}")


def preset_path(name: str) -> Path:
    if name not in PRESETS:
        raise ShiprollInputError(f"--preset: expected one of {sorted(PRESETS)}, received {name!r}")
    return Path(str(files("shiproll") / "data" / PRESETS[name]))
