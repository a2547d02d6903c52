"""Hull form as offsets: stations x [m] from the aft perpendicular, each a section given bottom to
top as (z [m] above the baseline, half-breadth y [m] >= 0), port-starboard symmetric."""

import csv
import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from shiproll.descriptions._checks import _where, exactly_one, integer, no_unknown_keys, number, ship_dimension, under_a_tonne
from shiproll.descriptions._input_files import text_lines
from shiproll.descriptions.constants import GRAVITY, SEA_WATER_DENSITY
from shiproll.errors import ShiprollInputError, warn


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
        ship_dimension(x[-1] - x[0], "long", "offsets", src)

    @property
    def length(self) -> float:
        return float(self.stations[-1] - self.stations[0])

    @property
    def depth(self) -> float:
        """Lowest deck-edge height over the stations [m]."""
        return float(min(z[-1] for z, _ in self.sections))

    @property
    def keel(self) -> float:
        """Height of the hull's lowest point above the baseline [m]."""
        return float(min(z[0] for z, _ in self.sections))

    @property
    def volume_to_deck(self) -> float:
        """Volume inside the offsets up to each section's deck edge [m^3] (trapezoidal rule): at least
        what the hull can displace before its deck goes under (the plausibility of a loading)."""
        areas = [2.0 * float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(z))) for z, y in self.sections]
        return float(np.sum(0.5 * (np.array(areas[1:]) + np.array(areas[:-1])) * np.diff(self.stations)))

    def half_breadth(self, index: int, z: float) -> float:
        """Half-breadth of section ``index`` at height z (0 below or above the section)."""
        zs, ys = self.sections[index]
        if z < zs[0] or z > zs[-1]:
            return 0.0
        return float(np.interp(z, zs, ys))


def same_offsets(a: HullOffsets, b: HullOffsets, tolerance: float = 1e-9) -> bool:
    """Whether two hulls have the same stations and sections, point for point within ``tolerance``
    [m] (their names aside): an exported copy of a hull is the same hull."""
    if a.stations.shape != b.stations.shape or not np.allclose(a.stations, b.stations, rtol=0, atol=tolerance):
        return False
    return all(za.shape == zb.shape and np.allclose(za, zb, rtol=0, atol=tolerance)
               and np.allclose(ya, yb, rtol=0, atol=tolerance) for (za, ya), (zb, yb) in zip(a.sections, b.sections))


def read_offsets(path, name: str | None = None) -> HullOffsets:
    """Offsets CSV in long format with a header ``x,z,y``; one row per point, stations in any
    order, each section bottom to top."""
    path = Path(path)
    reader = csv.DictReader(text_lines(path))
    rows = list(reader)
    header = reader.fieldnames or []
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


# The parameters of the trawler-like form (:func:`trawler_like_hull`): key -> (bundled value, unit,
# what it is). A [hull] table with ``form = "trawler"`` takes each as a key (shiproll.descriptions.files).
TRAWLER_FORM = {
    "length": (21.0, "m", "from the transom (aft perpendicular, x = 0) to the stem"),
    "breadth": (6.2, "m", "of the underwater body amidships (the flare adds to it above the flare height)"),
    "depth": (4.2, "m", "deck edge above the baseline"),
    "shoulder_height": (2.6, "m", "where the rounded underwater sections turn into the vertical side"),
    "transom_height": (1.5, "m", "keel height at the transom (the keel rises from 0.3 L aft to it)"),
    "transom_breadth_ratio": (0.80, "-", "breadth at the transom / breadth amidships"),
    "flare_height": (1.8, "m", "height about which the side turns from vertical to its flare angle"),
    "flare_width": (0.3, "m", "height over which that turn is spread (about 3 of them)"),
    "flare_angle_deg": (2.0, "deg", "flare angle of the side amidships"),
    "bow_flare_angle_deg": (40.0, "deg", "flare angle at the stem, rising from amidships as (xi - 0.45)^2"),
    "stern_flare_angle_deg": (17.0, "deg", "flare angle at the transom, falling linearly to the midship angle at 0.25 L"),
    "stations": (41, "-", "number of stations, evenly spaced"),
}
MAX_FLARE_DEG = 80.0


def check_trawler_form(params: dict, source: str) -> dict:
    """The trawler-like form's parameters (:data:`TRAWLER_FORM`), each checked and completed by its
    bundled value; one-line errors naming ``source`` and the key."""
    unknown = sorted(set(params) - set(TRAWLER_FORM))
    if unknown:
        raise ShiprollInputError(f"{source}: unknown parameter {unknown[0]!r} of the trawler-like form; expected one of "
                                 f"{sorted(TRAWLER_FORM)}")
    p = {key: params.get(key, default) for key, (default, _, _) in TRAWLER_FORM.items()}
    p["stations"] = integer(p["stations"], "stations", source, ge=5)
    for key in ("length", "breadth", "depth", "flare_width"):
        p[key] = number(p[key], key, source, gt=0)
    for key in ("shoulder_height", "transom_height", "flare_height"):
        p[key] = number(p[key], key, source, ge=0)
    # heights in order from the keel up: the transom's keel, the shoulder, the deck edge
    for low, high in (("transom_height", "shoulder_height"), ("shoulder_height", "depth"), ("flare_height", "depth")):
        if not p[low] < p[high]:
            raise ShiprollInputError(f"{source}: {low}: expected below {high} = {p[high]:g} m, received {p[low]:g} m "
                                     f"(change {low} together with {high})")
    p["transom_breadth_ratio"] = number(p["transom_breadth_ratio"], "transom_breadth_ratio", source, gt=0, le=1)
    for key in ("flare_angle_deg", "bow_flare_angle_deg", "stern_flare_angle_deg"):
        p[key] = number(p[key], key, source, ge=0, lt=MAX_FLARE_DEG)
    return p


def trawler_like_hull(stations: int = 41, points_below: int = 56, points_above: int = 20, *, name: str | None = None,
                      **form) -> HullOffsets:
    """shiproll's representative transom-stern trawler-like hull with bow and stern flare, or with
    ``form`` parameters (:data:`TRAWLER_FORM`) another hull of the same family.

    REPRESENTATIVE ONLY: not the vessel TS of Neves et al. (2007), whose offsets are not public
    (docs/theory.md section 10.2). Fully specified here (lengths in m, xi = x / L; the bundled values
    of the parameters, each a keyword of ``form``, in brackets):

    - ``length`` L (21.0, the aft perpendicular at the transom, x = 0, to the stem), ``breadth`` B
      (6.2), ``depth`` D (4.2);
    - keel: straight (z = 0) forward of xi = 0.3, rising linearly aft to z = ``transom_height`` (1.5)
      at the transom;
    - breadth factor f: r = ``transom_breadth_ratio`` (0.80) at the transom, rising as a sine to 1 at
      xi = 0.35, 1 to xi = 0.55, then cos(pi/2 (xi - 0.55)/0.45)^0.8 to 0 at the stem;
    - underwater body: y0 = (B/2) f [b0 + (1 - b0) (1 - u^p)^(1/p)], u = (T_s - z)/(T_s - z_keel) below
      the shoulder T_s = ``shoulder_height`` (2.6; vertical side above it), with the flat of bottom
      b0 = 0.6 (1 - xi/0.3) aft of xi = 0.3 (the transom's flat bottom) and p = 2.5 aft of xi = 0.6
      falling linearly to 1.3 at the stem (V-shaped bow sections);
    - flare, added to y0 and smooth at every height: tan(beta) w ln(1 + exp((z - z_f)/w)) with
      z_f = ``flare_height`` (1.8), w = ``flare_width`` (0.3; the side's slope turns from vertical to
      beta between about z_f - w and z_f + 2 w), beta = b_m + (b_b - b_m) max(0, (xi - 0.45)/0.55)^2
      + (b_s - b_m) max(0, 1 - xi/0.25) with b_m = ``flare_angle_deg`` (2), b_b =
      ``bow_flare_angle_deg`` (40) and b_s = ``stern_flare_angle_deg`` (17), tapered to zero over the
      last 8 % of the length so that the stem stays sharp: nearly wall-sided amidships, strong bow
      flare, flared stern.

    Every length parameter scaled by one factor k (L, B, D, T_s, the transom and flare heights, w)
    gives the hull scaled by k: the shape is written in xi, u and (z - z_f)/w. The sides are smooth
    (no knuckle) about the loaded draft of the default ship: the shoulder of y0 is 0.45 m above it
    and the flare is a smooth function of z, so the waterplane has derivatives over the heave and
    pitch range of the restoring model (tested over +-0.3 m). In a deep trough the waterline also
    reaches the bilge of the aft sections, whose flat bottom rises to the transom: there the
    waterplane changes quickly, a real feature of a transom stern, not a knuckle of the offsets.
    Sections are sampled every 5 cm or so (``points_below`` up to the shoulder, ``points_above`` from
    there to the deck) at ``stations`` evenly spaced stations (41). The loading of the default ship
    (``data/trawler_hull.toml``) and its numbers are in docs/theory.md section 10.2; a [hull] table
    takes the parameters as keys (``form = "trawler"``, shiproll.descriptions.files).
    """
    p = check_trawler_form({"stations": stations, **form}, "trawler-like form")
    length, breadth, depth, shoulder = p["length"], p["breadth"], p["depth"], p["shoulder_height"]
    flare_z, flare_w, keel_aft, ratio = p["flare_height"], p["flare_width"], p["transom_height"], p["transom_breadth_ratio"]
    mid, bow, stern = p["flare_angle_deg"], p["bow_flare_angle_deg"], p["stern_flare_angle_deg"]
    x = np.linspace(0.0, length, p["stations"])
    x[-1] = length * (1 - 1e-3)  # the stem station keeps a sliver of breadth
    sections = []
    for xs in x:
        xi = xs / length
        z_keel = keel_aft * max(0.0, 1.0 - xi / 0.3)
        if xi < 0.35:
            # 1 - r to 12 digits: the bundled r = 0.80 gives the form's 0.20 exactly (the bundled hull bit for bit)
            f = ratio + round(1.0 - ratio, 12) * np.sin(0.5 * np.pi * xi / 0.35)
        elif xi <= 0.55:
            f = 1.0
        else:
            f = np.cos(0.5 * np.pi * (xi - 0.55) / 0.45) ** 0.8
        b0 = 0.6 * max(0.0, 1.0 - xi / 0.3)
        exponent = 2.5 if xi <= 0.6 else 2.5 - 1.2 * (xi - 0.6) / 0.4
        beta = np.radians(mid + (bow - mid) * max(0.0, (xi - 0.45) / 0.55) ** 2 + (stern - mid) * max(0.0, 1.0 - xi / 0.25))
        taper = min(1.0, (1.0 - xi) / 0.08)
        z = np.concatenate([np.linspace(z_keel, shoulder, points_below), np.linspace(shoulder, depth, points_above + 1)[1:]])
        u = np.clip((shoulder - z) / (shoulder - z_keel), 0.0, 1.0)
        y = 0.5 * breadth * f * (b0 + (1 - b0) * np.clip(1 - u**exponent, 0, 1) ** (1 / exponent))
        y += taper * np.tan(beta) * flare_w * np.logaddexp(0.0, (z - flare_z) / flare_w)
        sections.append((z, y))
    changed = [f"{key} {p[key]:g}{'' if unit == '-' else ' ' + unit}" for key, (default, unit, _) in TRAWLER_FORM.items()
               if p[key] != default]
    if name is None:
        name = ("trawler-like hull (representative, not the TS of Neves et al. 2007)" if not changed
                else "trawler-like form, " + ", ".join(changed))
    return HullOffsets(x, tuple(sections), name=name, source="shiproll.descriptions.hull.trawler_like_hull")


# hull forms with parameters ([hull] form = ...): name -> (generator, the check of its parameters)
FORM_GENERATORS = {"trawler": (trawler_like_hull, check_trawler_form)}
HULL_KEYS = {"offsets", "preset", "form", "draft", "displacement", "kg", "trim_deg", "density", "name"}
FORM_KEYS = set(TRAWLER_FORM)


@dataclass(frozen=True)
class HullLoading:
    """A hull with its loading: exactly one of draft [m] (amidships) / displacement [kg]; KG [m];
    water density [kg/m^3]; static trim [rad, bow down]."""

    offsets: HullOffsets
    kg: float
    draft: float | None = None
    displacement: float | None = None
    density: float = SEA_WATER_DENSITY
    trim: float = 0.0


def _form_offsets(m: dict, source: str, name: str | None) -> HullOffsets:
    """The offsets of ``form = "..."`` with the form's parameters given in the table."""
    form = m["form"]
    if form not in FORM_GENERATORS:
        raise ShiprollInputError(f"{source}: form: expected one of {', '.join(map(repr, FORM_GENERATORS))}, received "
                                 f"{form!r} (the box and wigley hulls are presets: preset = \"box\")")
    generator, check = FORM_GENERATORS[form]
    offsets = generator(name=name, **check({k: m[k] for k in FORM_KEYS if k in m}, source))
    return replace(offsets, source=f"{source} form {form!r}")  # later messages (cannot float, ...) name the file


LIGHT_LOADING = 0.01  # a displacement under this fraction of the hull's volume to its deck is no ship's loading


def light_loading(hull, displacement: float, density: float = SEA_WATER_DENSITY) -> bool:
    """Whether a displacement [kg] is under :data:`LIGHT_LOADING` of what the ``hull`` displaces to its deck."""
    return displacement < LIGHT_LOADING * hull.volume_to_deck * density


def check_loading(hull, kg=None, displacement=None, density: float = SEA_WATER_DENSITY, source: str | None = None,
                  kg_name: str = "kg", displacement_name: str = "displacement") -> None:
    """Check a loading against its ``hull`` (``HullOffsets``, or a mesh with ``keel`` and
    ``volume_to_deck``) before anything is computed on it.

    KG [m] at or below the keel is an error (G cannot lie below the hull's lowest point), and so is a
    displacement [kg] more than the hull displaces immersed to its deck (it would sink; a weight in N
    given as the mass?). A displacement under a tonne, or under 1 % of what the hull displaces to its
    deck (a hull barely touching the water: tonnes given where kg are meant?), warns: the GM and the
    waves computed on it would be those of a floating shell.
    """
    if kg is not None and kg <= hull.keel:
        raise ShiprollInputError(f"{_where(kg_name, source)}: KG = {kg:g} m puts G at or below the keel ({hull.keel:g} m above "
                                 f"the baseline); KG is the height of G above the baseline [m], expected KG > {hull.keel:g}")
    if displacement is None:
        return
    deck = hull.volume_to_deck * density
    if displacement > deck:
        raise ShiprollInputError(f"{_where(displacement_name, source)}: {displacement:g} kg sinks the hull, which displaces "
                                 f"{deck:.4g} kg immersed to its deck; a weight in N given where the mass in kg is meant "
                                 f"({displacement / GRAVITY:.4g} kg)?")
    if light_loading(hull, displacement, density):
        slip = (f"tonnes given where kg are meant ({displacement * 1000:g} kg)?" if 1000 * displacement <= deck else
                "expected the ship's mass displacement in kg")
        warn(f"{_where(displacement_name, source)}: {displacement:g} kg is {100 * displacement / deck:.2g} % of the {deck:.4g} kg "
             f"the hull displaces to its deck (it barely touches the water): {slip}")
    else:
        under_a_tonne(displacement, displacement_name, source)


def hull_loading_from_mapping(m: dict, source: str, base_dir: Path, preset_loader) -> HullLoading:
    """A [hull] table: ``offsets`` (CSV path), ``preset`` or ``form`` (a form generator with its
    parameters as keys, :data:`TRAWLER_FORM`); ``draft`` or ``displacement``; ``kg``; optionally
    ``density``, ``trim_deg`` and ``name`` (the hull's name in results and figures)."""
    if not isinstance(m, dict):
        raise ShiprollInputError(f"{source}: expected a table of keys (offsets or preset, and the loading), received {m!r}")
    no_unknown_keys(m, HULL_KEYS | FORM_KEYS, source)
    which = exactly_one(m, ("offsets", "preset", "form"), source)
    if not isinstance(m[which], str):
        raise ShiprollInputError(f"{source}: {which}: expected text, received {m[which]!r}")
    if which != "form" and (params := sorted(FORM_KEYS & set(m))):
        raise ShiprollInputError(f"{source}: {params[0]}: a parameter of a hull form; give form = \"trawler\" instead of "
                                 f"{which}, or remove {params[0]}")
    name = m.get("name")
    if name is not None and not isinstance(name, str):
        raise ShiprollInputError(f"{source}: name: expected text, received {name!r}")
    if which == "offsets":
        offsets = read_offsets(base_dir / m["offsets"], name)
    elif which == "form":
        offsets = _form_offsets(m, source, name)
    else:
        offsets = preset_loader(m["preset"])
        if name is not None:
            offsets = replace(offsets, name=name)
    load = exactly_one(m, ("draft", "displacement"), source)
    if "kg" not in m:
        raise ShiprollInputError(f"{source}: missing key 'kg'")
    draft = number(m["draft"], "draft", source, gt=0) if load == "draft" else None
    if draft is not None and draft >= offsets.depth:
        raise ShiprollInputError(f"{source}: draft: expected less than the depth {offsets.depth:g} m of the hull "
                                 f"(its lowest deck edge), received {draft:g}")
    loading = HullLoading(offsets, number(m["kg"], "kg", source),
                          draft=draft,
                          displacement=number(m["displacement"], "displacement", source, gt=0) if load == "displacement" else None,
                          density=number(m.get("density", SEA_WATER_DENSITY), "density", source, gt=0),
                          trim=math.radians(number(m.get("trim_deg", 0.0), "trim_deg", source, gt=-20, lt=20)))
    check_loading(offsets, loading.kg, loading.displacement, loading.density, source)
    return loading


MAX_GIRTH_POINTS = 2000  # per half-section: 2 mm apart on a 4 m girth, finer than any offsets; 330k triangles


def mesh_from_offsets(offsets: HullOffsets, girth_points: int | None = None):
    """A closed triangulated surface of the hull (vertices (n, 3), faces (m, 3)), pure numpy.

    Each half-section (keel on the centreline, up the side to the deck edge) keeps all its offset
    points and is filled up to ``girth_points`` by halving its longest gaps, then mirrored; neighbouring sections are joined
    by ruled strips; the end sections are closed by horizontal strips and the deck by strips
    between the deck edges. Faces are oriented outwards. ``girth_points`` defaults to 48, or to the
    largest section's point count (plus its centreline point) if that is more; at most
    :data:`MAX_GIRTH_POINTS` (the gaps are split one at a time: a billion would never end).
    """
    if girth_points is None:
        girth_points = max(48, max(z.size for z, _ in offsets.sections) + 1)
    if girth_points > MAX_GIRTH_POINTS:
        raise ShiprollInputError(f"girth_points: expected at most {MAX_GIRTH_POINTS} points per half-section, "
                                 f"received {girth_points}")
    rings = []
    for x, (z, y) in zip(offsets.stations, offsets.sections):
        path = np.column_stack([np.concatenate([[0.0], y]), np.concatenate([[z[0]], z])])
        seg = np.hypot(*np.diff(path, axis=0).T)
        keep = np.concatenate([[True], seg > 1e-12])  # drop repeated points (a keel already on the centreline)
        path = path[keep]
        s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(path, axis=0).T))])
        if s.size > girth_points:
            raise ShiprollInputError(f"{offsets.name}: a section has {s.size} points; use girth_points >= {s.size}")
        t = list(s)
        while len(t) < girth_points:  # keep every offset point (chines, corners); split the longest gaps
            k = int(np.argmax(np.diff(t)))
            t.insert(k + 1, 0.5 * (t[k] + t[k + 1]))
        t = np.array(t)
        yy, zz = np.interp(t, s, path[:, 0]), np.interp(t, s, path[:, 1])
        rings.append((x, yy, zz))
    g = girth_points
    verts = []
    for x, yy, zz in rings:  # port then starboard points of each station
        verts += [(x, yy[j], zz[j]) for j in range(g)]
        verts += [(x, -yy[j], zz[j]) for j in range(g)]
    verts = np.array(verts)
    per = 2 * g
    faces = []

    def port(i, j):
        return i * per + j

    def stbd(i, j):  # a point on the centreline is one vertex for both sides
        return port(i, j) if rings[i][1][j] == 0.0 else i * per + g + j

    n = len(rings)
    for i in range(n - 1):
        for j in range(g - 1):
            a, b, c, d = port(i, j), port(i, j + 1), port(i + 1, j + 1), port(i + 1, j)
            faces += [(a, d, c), (a, c, b)]  # port side, normal to +y
            a, b, c, d = stbd(i, j), stbd(i, j + 1), stbd(i + 1, j + 1), stbd(i + 1, j)
            faces += [(a, b, c), (a, c, d)]  # starboard side, normal to -y
        a, b, c, d = port(i, g - 1), stbd(i, g - 1), stbd(i + 1, g - 1), port(i + 1, g - 1)
        faces += [(a, d, c), (a, c, b)]  # deck, normal up
        # the keel line: port(i, 0) and stbd(i, 0) coincide on the centreline
    for i, sign in ((0, -1), (n - 1, 1)):  # end caps, normal -x aft, +x forward
        for j in range(g - 1):
            a, b, c, d = port(i, j), port(i, j + 1), stbd(i, j + 1), stbd(i, j)
            faces += [(a, b, c), (a, c, d)] if sign < 0 else [(a, c, b), (a, d, c)]
    faces = [f for f in faces if len(set(f)) == 3]  # drop collapsed triangles
    # where both sides meet on the centreline plane (a pointed end) the port and starboard strips
    # produce the same triangle twice, oppositely oriented: a zero-volume fin; drop both copies
    count: dict = {}
    for f in faces:
        count[frozenset(f)] = count.get(frozenset(f), 0) + 1
    faces = np.array([f for f in faces if count[frozenset(f)] == 1], dtype=np.int64)
    return verts, faces
