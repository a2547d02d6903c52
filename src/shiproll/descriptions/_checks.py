"""Argument checks shared by the descriptions: one-line messages naming source, key, expectation."""

import math
from collections.abc import Mapping

import numpy as np

from shiproll.descriptions.constants import KNOT
from shiproll.errors import ShiprollInputError, warn


def _where(name: str, source: str | None) -> str:
    return f"{source}: {name}" if source else name


def number(value, name: str, source: str | None = None, *, gt=None, ge=None, lt=None, le=None) -> float:
    """Return ``value`` as a finite float, or raise naming ``source`` and ``name``.

    ``gt``/``ge``/``lt``/``le`` are optional strict and non-strict bounds.
    """
    where = _where(name, source)
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ShiprollInputError(f"{where}: expected a number, received {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise ShiprollInputError(f"{where}: expected a finite number, received {value!r}")
    if gt is not None and not value > gt:
        raise ShiprollInputError(f"{where}: expected a value > {gt}, received {value!r}")
    if ge is not None and not value >= ge:
        raise ShiprollInputError(f"{where}: expected a value >= {ge}, received {value!r}")
    if lt is not None and not value < lt:
        raise ShiprollInputError(f"{where}: expected a value < {lt}, received {value!r}")
    if le is not None and not value <= le:
        raise ShiprollInputError(f"{where}: expected a value <= {le}, received {value!r}")
    return value


def damping_ratio(value, name: str, source: str | None = None) -> float:
    """A damping ratio (>= 0); above 1 (overdamped) it warns, as 5 is more likely meant as 5 %."""
    zeta = number(value, name, source, ge=0)
    if zeta > 1.0:
        warn(f"{_where(name, source)}: {zeta:g} is overdamped (> 1); if {zeta:g} % is meant, give {zeta / 100:g}")
    return zeta


def under_a_tonne(mass: float, name: str, source: str | None = None) -> None:
    """Warn when a mass displacement [kg] is under a tonne: a model-scale ship, or tonnes given as kg."""
    if mass < 1000.0:
        warn(f"{_where(name, source)}: {mass:g} kg is less than a tonne: a model-scale ship, or tonnes given where kg "
             f"are meant ({mass * 1000:g} kg)?")


MAX_SHIP_SPEED_KN = 60.0  # faster than any displacement ship or fast ferry sails


def ship_speed(speed: float, name: str, source: str | None = None, unit: str = "m/s") -> None:
    """Warn when a ship speed [m/s] is over :data:`MAX_SHIP_SPEED_KN` (``name`` was given in ``unit``,
    m/s or kn): no ship sails that fast, so the value or its unit is likely a slip."""
    knots = speed / KNOT
    if knots > MAX_SHIP_SPEED_KN:
        given = f"{knots:g} kn" if unit == "kn" else f"{speed:g} m/s ({knots:.4g} kn)"
        warn(f"{_where(name, source)}: {given} is faster than ships sail (over {MAX_SHIP_SPEED_KN:g} kn): check the value "
             f"and its unit ({'knots' if unit == 'kn' else 'm/s'})")


# larger than any ship's (the longest ships are about 460 m long, 70 m broad, 30 m deep in the water)
SHIP_DIMENSION_LIMITS = {"long": 500.0, "broad": 100.0, "deep": 50.0}  # [m]


def ship_dimension(value: float, what: str, name: str, source: str | None = None) -> None:
    """Warn when a ship's length, breadth or draft [m] (``what``: "long", "broad", "deep") is beyond
    :data:`SHIP_DIMENSION_LIMITS`: millimetres or centimetres given where metres are meant?"""
    if value > SHIP_DIMENSION_LIMITS[what]:
        warn(f"{_where(name, source)}: a ship {value:g} m {what} (over {SHIP_DIMENSION_LIMITS[what]:g} m): millimetres or "
             "centimetres given where metres are meant?")


def integer(value, name: str, source: str | None = None, *, ge=None) -> int:
    where = _where(name, source)
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ShiprollInputError(f"{where}: expected an integer, received {value!r}")
    if ge is not None and value < ge:
        raise ShiprollInputError(f"{where}: expected an integer >= {ge}, received {value!r}")
    return int(value)


def matrix(value, name: str, source: str | None = None) -> np.ndarray:
    """A square matrix of finite numbers given as nested lists or an array."""
    where = _where(name, source)
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ShiprollInputError(f"{where}: expected a square matrix of numbers, received {value!r}") from None
    if arr.ndim != 2 or arr.shape[0] != arr.shape[1] or arr.shape[0] == 0:
        raise ShiprollInputError(f"{where}: expected a square matrix, received shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ShiprollInputError(f"{where}: expected finite numbers, received {value!r}")
    return arr


def no_unknown_keys(mapping: Mapping, allowed, source: str | None) -> None:
    unknown = sorted(set(mapping) - set(allowed))
    if unknown:
        raise ShiprollInputError(
            f"{source or 'input'}: unknown key {unknown[0]!r}; expected one of {sorted(allowed)}"
        )


def exactly_one(mapping: Mapping, names, source: str | None, *, required: bool = True):
    """Return the one key of ``names`` present in ``mapping`` (None if optional and absent)."""
    given = [n for n in names if n in mapping and mapping[n] is not None]
    if len(given) > 1 or (required and not given):
        raise ShiprollInputError(
            f"{source or 'input'}: give exactly one of {', '.join(names)}; received "
            f"{', '.join(given) if given else 'none'}"
        )
    return given[0] if given else None
