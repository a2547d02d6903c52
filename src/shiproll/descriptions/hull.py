"""Hull form as offsets: stations x [m] from the aft perpendicular, each a section given bottom to
top as (z [m] above the baseline, half-breadth y [m] >= 0), port-starboard symmetric."""

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from shiproll.errors import ShiprollInputError


@dataclass(frozen=True)
class HullOffsets:
    """Offsets of a symmetric hull.

    Attributes
    ----------
    stations : (n,) array
        Station positions x [m], strictly increasing (at least three).
    sections : tuple of (z, y) array pairs
        For each station, heights z [m] strictly increasing (bottom to top) and half-breadths
        y [m] >= 0. The section is closed by the centreline below its lowest point and is open
        above its highest point (the deck edge).
    name, source : str
    """

    stations: np.ndarray
    sections: tuple
    name: str = "hull"
    source: str = ""

    def __post_init__(self):
        src = self.source or self.name
        x = np.asarray(self.stations, dtype=float)
        if x.ndim != 1 or x.size < 3:
            raise ShiprollInputError(f"{src}: expected at least three stations, received {x.size}")
        if np.any(np.diff(x) <= 0):
            raise ShiprollInputError(f"{src}: station positions must be distinct")
        if len(self.sections) != x.size:
            raise ShiprollInputError(f"{src}: {x.size} stations but {len(self.sections)} sections")
        clean = []
        for xs, (z, y) in zip(x, self.sections):
            z, y = np.asarray(z, float), np.asarray(y, float)
            if z.size < 2 or z.shape != y.shape:
                raise ShiprollInputError(f"{src}: station x = {xs:g}: expected at least two (z, y) points, received {z.size}")
            if not (np.all(np.isfinite(z)) and np.all(np.isfinite(y))):
                raise ShiprollInputError(f"{src}: station x = {xs:g}: NaN or inf in the offsets")
            if np.any(y < 0):
                raise ShiprollInputError(f"{src}: station x = {xs:g}: negative half-breadth {y.min():g} m")
            if np.any(np.diff(z) <= 0):
                raise ShiprollInputError(
                    f"{src}: station x = {xs:g}: heights must increase from bottom to top (a crossing or doubled point)")
            clean.append((z, y))
        object.__setattr__(self, "stations", x)
        object.__setattr__(self, "sections", tuple(clean))

    @property
    def length(self) -> float:
        return float(self.stations[-1] - self.stations[0])

    @property
    def depth(self) -> float:
        """Lowest deck-edge height over the stations [m]."""
        return float(min(z[-1] for z, _ in self.sections))

    def half_breadth(self, index: int, z: float) -> float:
        """Half-breadth of section ``index`` at height z (0 below or above the section)."""
        zs, ys = self.sections[index]
        if z < zs[0] or z > zs[-1]:
            return 0.0
        return float(np.interp(z, zs, ys))


def read_offsets(path, name: str | None = None) -> HullOffsets:
    """Offsets CSV in long format with a header ``x,z,y``; one row per point, stations in any
    order, each section bottom to top."""
    path = Path(path)
    try:
        with path.open(newline="") as fh:
            reader = csv.DictReader(line for line in fh if line.strip() and not line.startswith("#"))
            rows = list(reader)
            header = reader.fieldnames or []
    except FileNotFoundError:
        raise ShiprollInputError(f"{path}: file not found") from None
    if not {"x", "z", "y"} <= {h.strip() for h in header}:
        raise ShiprollInputError(f"{path}: expected columns x, z, y; received {', '.join(header) or 'none'}")
    sections: dict[float, list] = {}
    for r, row in enumerate(rows, start=2):
        try:
            x, z, y = float(row["x"]), float(row["z"]), float(row["y"])
        except (TypeError, ValueError):
            raise ShiprollInputError(f"{path}: row {r}: expected numbers in x, z, y, received {dict(row)}") from None
        sections.setdefault(x, []).append((z, y))
    xs = sorted(sections)
    return HullOffsets(np.array(xs), tuple((np.array([p[0] for p in sections[x]]), np.array([p[1] for p in sections[x]]))
                                           for x in xs), name=name or path.stem, source=str(path))


def box_barge(length: float, breadth: float, depth: float, stations: int = 11) -> HullOffsets:
    """A rectangular barge (analytic checks: KB, BM, wall-sided GZ)."""
    x = np.linspace(0.0, length, stations)
    section = (np.array([0.0, depth]), np.array([breadth / 2, breadth / 2]))
    return HullOffsets(x, tuple(section for _ in x), name=f"box barge {length:g} x {breadth:g} x {depth:g} m",
                       source="analytic box")


def wigley_hull(length: float, breadth: float, draft: float, depth: float | None = None, stations: int = 41,
                points: int = 41) -> HullOffsets:
    """The Wigley hull y = (B/2) (1 - (2 xi / L)^2) (1 - (zeta / T)^2) below the design waterline
    (xi from midship, zeta depth below the waterline), wall-sided above it up to ``depth``.
    Volume at draft T: 4 L B T / 9; KB = 5 T / 8."""
    depth = 1.5 * draft if depth is None else depth
    x = np.linspace(0.0, length, stations)
    sections = []
    for xs in x:
        xi = xs - length / 2
        f = 1.0 - (2 * xi / length) ** 2
        z = np.concatenate([np.linspace(0.0, draft, points), [depth]])
        y = 0.5 * breadth * f * (1.0 - ((draft - z) / draft) ** 2)
        y[-1] = y[-2]
        sections.append((z, y))
    return HullOffsets(x, tuple(sections), name=f"Wigley {length:g} x {breadth:g} x {draft:g} m", source="analytic Wigley")
