"""Bundled input files, with their provenance written inside them."""

from importlib.resources import files
from pathlib import Path

from shiproll.errors import ShiprollInputError

PRESETS = {
    "trawler": "trawler.toml",
    "antisymmetric-example": "antisymmetric_example.toml",
    "trawler-tank": "trawler_tank.toml",
    "trawler-hull": "trawler_hull.toml",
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


HULL_PRESETS = ("box", "wigley", "trawler")


def hull_preset(name: str):
    """Bundled analytic hulls: ``box`` (20 x 6 x 3 m barge), ``wigley`` (L 100 m, B 10 m,
    T 6.25 m, depth 9.375 m: the classic B/L = 0.1, T/L = 0.0625 model) and ``trawler`` (the
    representative trawler-like hull, see ``trawler_like_hull``; its loading is in trawler_hull.toml)."""
    from shiproll.descriptions.hull import box_barge, wigley_hull

    if name == "box":
        return box_barge(20.0, 6.0, 3.0)
    if name == "wigley":
        return wigley_hull(100.0, 10.0, 6.25)
    if name == "trawler":
        from shiproll.descriptions.hull import trawler_like_hull

        return trawler_like_hull()
    raise ShiprollInputError(f"--preset: expected one of {list(HULL_PRESETS)}, received {name!r}")


def preset_path(name: str) -> Path:
    if name not in PRESETS:
        raise ShiprollInputError(f"--preset: expected one of {sorted(PRESETS)}, received {name!r}")
    return Path(str(files("shiproll") / "data" / PRESETS[name]))
