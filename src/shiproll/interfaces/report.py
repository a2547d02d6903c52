"""One self-contained HTML report of a coupled model file (``shiproll report``, ``shiproll demo``).

The page needs nothing but itself: figures are PNG data URIs, the style sheet is inline, there is
no script and no link outside the page (its contents link to its own sections). Every number is
printed with its unit, every figure has a caption saying what it shows. All numbers come from
the Datasets of a :class:`shiproll.studies.report.ReportStudy` (and the design search given);
angles stored in radians are shown in degrees, masses of a tonne or more in tonnes.

Sections (the ``id`` of each in the page): ``ship`` (ship and hull data, where each number comes
from), ``hydrostatics`` (calm-water hydrostatics, GZ and GM on the wave), ``mathieu`` (the Mathieu
chart with the loading's operating point), ``maps`` (limits of stability with and without the
tank), ``tank`` (its response and the roll reduction), ``design`` (the tank design search, or a
line saying it was not run), ``irregular`` (the probability of large roll in irregular seas with and
without the tank, ``shiproll.studies.irregular``, or a line saying it was not run).
"""

import base64
import html
import json
import math
from importlib.resources import files
from pathlib import Path

import numpy as np
import xarray as xr

from shiproll import __version__
from shiproll.errors import ShiprollInputError
from shiproll.interfaces import figures
from shiproll.interfaces.notation import html_symbols
from shiproll.interfaces.summary import PROVENANCE
from shiproll.interfaces.text import format_value
from shiproll.studies.coupled import FIT_BOX

SECTIONS = (
    ("ship", "Ship and hull data"),
    ("hydrostatics", "Hydrostatics and GZ on the wave"),
    ("mathieu", "Mathieu chart of the loading"),
    ("maps", "Limits of stability with and without the tank"),
    ("tank", "The tank's response and the roll reduction"),
    ("design", "Tank design search"),
    ("irregular", "Large roll in irregular seas"),
    ("active", "Active tanks: the pump's laws against the passive tank"),
)
DIMENSIONLESS = "-"
AREA = "w_e / w4 × m"  # an unstable area counts cells in (w_e / w4, A_w [m])
MISSING = "—"  # a table cell without a number (NaN)
TABLE_ROWS = 100  # longest 1-d table of a design-search result shown in full
BUNDLED = Path(str(files("shiproll") / "data"))  # the folder of the bundled presets

STYLE = """
body { font-family: Helvetica, Arial, sans-serif; max-width: 62rem; margin: 2rem auto; padding: 0 1rem;
       color: #222; line-height: 1.45; }
h1 { font-size: 1.6rem; margin-bottom: 0.2rem; }
h2 { font-size: 1.25rem; border-bottom: 1px solid #bbb; margin-top: 2.2rem; }
h3 { font-size: 1.05rem; margin-top: 1.4rem; }
table { border-collapse: collapse; margin: 0.6rem 0; font-size: 0.9rem; }
th, td { border: 1px solid #ccc; padding: 0.2rem 0.5rem; text-align: left; vertical-align: top; }
th { background: #f0f0f0; }
td.value { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
td.unit { white-space: nowrap; }
figure { margin: 1.2rem 0; }
figure img { max-width: 100%; height: auto; border: 1px solid #ddd; }
figcaption { font-size: 0.88rem; color: #333; margin-top: 0.3rem; }
pre.notes { background: #f7f7f7; border: 1px solid #ddd; padding: 0.6rem; font-size: 0.8rem; white-space: pre-wrap; }
p.meta, p.note { font-size: 0.88rem; color: #555; }
p.caution { font-size: 0.92rem; background: #fff4e5; border-left: 4px solid #e08a00; padding: 0.4rem 0.6rem; }
nav ol { columns: 2; }
"""


def _raw(text) -> str:
    """``text`` escaped as it is (file notes as written in the file, attribute values)."""
    return html.escape(str(text), quote=True)


def _e(text) -> str:
    """``text`` escaped, with the symbols spelled in plain text shown as symbols (``w4`` as ω₄)."""
    return html_symbols(_raw(text))


def _p(markup: str) -> str:
    """A paragraph of the page's own HTML (no figure, no file notes) with its symbols shown."""
    return html_symbols(markup)


def _shown_unit(unit: str) -> str:
    """The unit as the page shows it: degrees for radians, '-' for a dimensionless number."""
    return {"rad": "deg", "1": DIMENSIONLESS}.get(unit, unit)


def _display(value, unit: str) -> tuple[str, str]:
    """(value, unit) as shown: radians in degrees, a mass of a tonne or more in tonnes, '-' for
    a dimensionless number, booleans as yes/no without a unit."""
    if isinstance(value, (bool, np.bool_)):
        return ("yes" if value else "no"), ""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return MISSING, ""  # no number: no unit either (never "none %")
    unit = unit or ""
    if unit == "rad" and isinstance(value, (int, float)) and math.isfinite(value):
        return format_value(math.degrees(value)), "deg"
    if unit == "kg" and isinstance(value, float) and abs(value) >= 1000:
        return format_value(value / 1000), "t"
    return format_value(value), _shown_unit(unit)


def _quantity(value, unit: str) -> str:
    """A number and its unit as prose: '0.37 m', '44 deg', '0.0826' (a dimensionless number bare)."""
    text, shown = _display(value, unit)
    return text if shown in ("", DIMENSIONLESS) else f"{text} {shown}"


def _number(ds: xr.Dataset, name: str) -> str:
    """The 0-d variable ``name`` of ``ds`` as prose with its unit."""
    var = ds[name]
    return _quantity(var.values.item(), var.attrs.get("units", ""))


def _table(rows, header=("quantity", "value", "unit")) -> str:
    """An HTML table of (quantity, value, unit) rows (already text)."""
    head = "".join(f"<th>{_e(h)}</th>" for h in header)
    body = "".join(f"<tr><td>{_e(name)}</td><td class=\"value\">{_e(value)}</td><td class=\"unit\">{_e(unit)}</td></tr>"
                   for name, value, unit in rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def _variables_table(ds: xr.Dataset, names=None) -> str:
    """The 0-d variables of ``ds`` (or ``names``) with their long names, values and units."""
    rows = []
    for name in names if names is not None else ds.data_vars:
        var = ds[name]
        if var.ndim:
            continue
        value, unit = _display(var.values.item(), var.attrs.get("units", ""))
        rows.append((var.attrs.get("long_name", name), value, unit))
    return _table(rows)


class _Figures:
    """Numbered figures as data-URI images with captions."""

    def __init__(self):
        self.count = 0

    def __call__(self, fig, caption: str, alt: str) -> str:
        self.count += 1
        uri = "data:image/png;base64," + base64.b64encode(figures.png_bytes(fig)).decode("ascii")
        return (f"<figure id=\"figure-{self.count}\"><img src=\"{uri}\" alt=\"{_raw(alt)}\">"
                f"<figcaption>Figure {self.count}. {_e(caption)}</figcaption></figure>")


def _section(key: str, number: int, body: str) -> str:
    title = dict(SECTIONS)[key]
    return f"<section id=\"{key}\"><h2>{number}. {_e(title)}</h2>{body}</section>"


def _file_text(path) -> str:
    """A model or hull file as the page names it: its name, and whether it is bundled with shiproll
    (never the install path)."""
    path = Path(path)
    bundled = path.parent.resolve() == BUNDLED.resolve()
    return f"<code>{_raw(path.name)}</code>" + (" (bundled with shiproll)" if bundled else "")


def _sea(ship: xr.Dataset) -> str:
    return "head seas" if math.cos(float(ship["heading"])) < 0 else "following seas"


def _ship_section(study) -> str:
    ship = study.ship
    groups = (
        ("Principal dimensions and loading", ("length", "breadth", "depth", "draft", "displacement", "kg", "gm")),
        ("Inertia and damping", ("roll_inertia", "roll_radius_of_gyration", "added_roll_inertia", "roll_damping",
                                 "roll_damping_ratio", "quadratic_roll_damping", "cubic_roll_damping", "natural_frequency", "natural_period",
                                 "pitch_inertia", "pitch_radius_of_gyration", "capsize_angle")),
        ("Operating point (the model file's [waves])", ("froude_number", "speed", "heading", "frequency_ratio",
                                                         "encounter_frequency", "wave_frequency", "wave_length",
                                                         "wave_amplitude")),
    )
    parts = [f"<p>{_e(ship.attrs['name'])}: model kind <code>{_raw(ship.attrs['kind'])}</code>, "
             f"{_e(ship.attrs['restoring'])} restoring; model file {_file_text(ship.attrs['model_file'])}, "
             f"hull {_file_text(ship.attrs['hull_file'])}.</p>"]
    for title, names in groups:
        parts.append(f"<h3>{_e(title)}</h3>" + _variables_table(ship, names))
    parts.append("<h3>Where the numbers come from, and what is an assumption</h3>"
                 "<p class=\"note\">The model file's and the hull file's own notes, as written in them:</p>")
    for key, label in (("model_file_notes", "model file"), ("hull_file_notes", "hull file")):
        notes = ship.attrs.get(key) or "(no notes in the file)"
        parts.append(f"<p class=\"note\">{_e(label)}:</p><pre class=\"notes\">{_raw(notes)}</pre>")
    return "".join(parts)


def _hydrostatics_section(study, figure) -> str:
    statics, ship, passage = study.hydrostatics, study.ship, study.gm_wave
    calm, crest, trough = study.gz
    names = ("volume", "kb", "bm", "bm_l", "gm_l", "lcb", "lcf", "waterplane_area", "i_t", "i_l")
    parts = ["<h3>Calm-water hydrostatics</h3><p>The loading's draft, displacement, KG and GM are in section 1; "
             "GM = KB + BM - KG.</p>", _variables_table(statics, names)]
    rows = []
    for label, ds in (("calm water", calm), ("crest amidships", crest), ("trough amidships", trough)):
        for key, text, unit in (("gm", "GM", "m"), ("max_gz", "largest GZ", "m"), ("heel_at_max_gz", "heel of the largest GZ", "deg"),
                                ("angle_of_vanishing_stability", "angle of vanishing stability", "deg")):
            value, shown = _display(float(ds.attrs[key]), unit)
            rows.append((f"{text}, {label}", value, shown))
    wave = f"{_number(ship, 'wave_length')} long and {_quantity(2 * float(ship['wave_amplitude']), 'm')} high"
    parts += [f"<h3>GZ on the wave</h3><p>The wave of the operating point, {wave}, {_sea(ship)}; the ship balanced "
              "in heave and pitch on it at each heel (quasi-static, hydrostatic pressure on the wetted hull).</p>",
              _table(rows)]
    labels = ["calm water", "crest amidships", "trough amidships"]
    parts.append(figure(
        figures.gz_calm_crest_trough_figure(study.gz, labels, f"GZ of the loading in calm water and on a wave {wave}"),
        f"Righting arm GZ [m] against heel [deg] in calm water (GM {_quantity(float(calm.attrs['gm']), 'm')}), with the "
        f"crest of the operating point's wave amidships (GM {_quantity(float(crest.attrs['gm']), 'm')}) and with its "
        f"trough amidships (GM {_quantity(float(trough.attrs['gm']), 'm')}); the wave is {wave}.",
        "GZ curves in calm water, crest and trough amidships"))
    rows = [(f"GM, {text}", *_display(float(passage.attrs[key]), "m"))
            for key, text in (("gm_calm", "calm water"), ("gm_mean", "mean on the wave"), ("gm_min", "least"),
                              ("gm_max", "largest"), ("delta_gm", "first harmonic dGM about the mean"),
                              ("delta_gm_half_range", "half the range"))]
    parts += ["<h3>GM along the wave</h3>", _table(rows), figure(
        figures.gm_along_wave_figure(passage),
        f"GM [m] as the crest of the wave ({wave}) passes the ship, crest position [m] from the aft perpendicular: "
        f"{passage.sizes['crest_x']} positions, heave and pitch balanced at each; mean {_quantity(passage.attrs['gm_mean'], 'm')}, "
        f"first harmonic dGM {_quantity(passage.attrs['delta_gm'], 'm')}, the GM variation the Mathieu chart takes.",
        "GM along the wave passage")]
    return "".join(parts)


def _mathieu_section(study, figure) -> str:
    point, chart = study.mathieu_point, study.chart
    names = ("gm_calm", "gm", "delta_gm", "gm_ratio", "natural_frequency", "damping_ratio", "encounter_frequency",
             "frequency_ratio", "sigma2", "epsilon", "largest_multiplier", "h_critical", "unstable")
    verdict = "unstable: parametric roll grows" if bool(point["unstable"]) else "stable: the upright ship stays upright"
    zeta = float(json.loads(chart.attrs["inputs"])["damping_ratio"])
    parts = [_p(f"<p>The roll of the loading on the operating point's wave as a damped Mathieu equation (Conceição &amp; "
                f"Neves eq. 7), GM varying with the wave as the hull gives it: h = dGM / GM = {_number(point, 'gm_ratio')} "
                f"at w_e / w4 = {_number(point, 'frequency_ratio')} (w4 with the mean GM on the wave); Floquet verdict: "
                f"{_e(verdict)}.</p>"), _variables_table(point, names),
             _p(f"<p class=\"note\">dGM: {_e(point.attrs.get('delta_gm_source', ''))}. The chart takes this quasi-static "
                "GM variation of the upright hull; the maps of section 4 take the coupled heave-pitch response on the "
                "wave, and the two can differ.</p>"),
             figure(figures.mathieu_chart_figure(chart, point),
                    f"Ince-Strutt chart in ship terms, w_e / w4 against h = dGM / GM (both dimensionless), at the "
                    f"loading's damping ratio on the wave {_quantity(zeta, '1')}: shaded where roll is unstable (Floquet "
                    f"verdict on a {chart.sizes['frequency_ratio']} x {chart.sizes['gm_ratio']} grid), the undamped "
                    f"transition curves in black, the operating point (w_e / w4 = {_number(point, 'frequency_ratio')}, "
                    f"h = {_number(point, 'gm_ratio')}) marked.",
                    "Mathieu stability chart with the operating point")]
    return "".join(parts)


def _grid_text(ds: xr.Dataset) -> str:
    r, a = ds["frequency_ratio"].values, ds["wave_amplitude"].values
    return (f"w_e / w4 from {r.min():.3g} to {r.max():.3g} ({r.size} points) and A_w from "
            f"{a.min():.3g} m to {a.max():.3g} m ({a.size} points)")


def _method_text(ds: xr.Dataset) -> str:
    settings = json.loads(ds.attrs.get("solver_settings", "{}"))
    if settings.get("method") == "floquet":
        return "Floquet onset of parametric roll (largest multiplier of the roll-tank variational equation along the " \
               "upright heave-pitch response above 1)"
    return (f"time domain from {_quantity(settings.get('initial_heel_deg', math.nan), 'deg')} heel, "
            f"{settings.get('periods', '?')} encounter periods, the steady roll over the last {settings.get('record_periods', '?')}")


def _area_rows(ds: xr.Dataset, label: str) -> list:
    return [(f"unstable area, {label}", _display(ds.attrs["unstable_area"], "m")[0], AREA)]


def _fit_box_caution(maps: dict) -> str:
    """A warning when map points left the restoring's fit box: the polynomial is extrapolated there."""
    outside = {name: ds for name, ds in maps.items() if ds.attrs.get("outside_fit_box_fraction", 0.0) > 0}
    if not outside:
        return ""
    shares = " and ".join(f"{_quantity(100 * ds.attrs['outside_fit_box_fraction'], '%')} of the points "
                          f"{name.replace('_', ' ')}" for name, ds in outside.items())
    where = []
    for name, ds in outside.items():
        if "outside_fit_box" not in ds:
            continue
        flags = ds["outside_fit_box"].values == 1
        amplitudes = ds["wave_amplitude"].values
        unstable = ds["state"].values >= 1
        text = f"{name.replace('_', ' ')}: from A_w = {_quantity(float(amplitudes[flags.any(axis=1)].min()), 'm')} up"
        if unstable.any():
            text += f", {int((flags & unstable).sum())} of the {int(unstable.sum())} unstable cells among them"
        where.append(text)
    heave, roll, pitch, wave = FIT_BOX
    return _p(f"<p class=\"caution\"><strong>Caution: these maps use the paper's third-order (Neves-Rodriguez) "
              f"restoring polynomial, and it is extrapolated on part of the map.</strong> In {_e(shares)} the steady "
              f"heave, roll or pitch leaves the box over which the third-order restoring was fitted (heave ±{heave:g} m, "
              f"roll ±{math.degrees(roll):.0f} deg, pitch ±{math.degrees(pitch):.1f} deg, A_w up to {wave:g} m)"
              + (f" ({_e('; '.join(where))})" if where else "")
              + ". There the polynomial is used outside its fit, and the map is indicative rather than quantitative. "
                "The hull's exact restoring (<code>restoring = \"exact\"</code>, the default) is the check; on the "
                "default ship the polynomial misses much of its unstable band (docs/theory.md section 10.3).</p>")


def _maps_section(study, figure) -> str:
    maps, ship = study.maps, study.ship
    rows = []
    for name, ds in maps.items():
        label = name.replace("_", " ")
        rows += [*_area_rows(ds, label),
                 (f"points unstable, {label}", *_display(100 * ds.attrs["unstable_fraction"], "%")),
                 (f"points capsized, {label}", *_display(100 * ds.attrs["capsized_fraction"], "%"))]
        if ds.attrs.get("failed_fraction", 0.0) > 0:
            rows.append((f"points failed (no result, in neither area), {label}",
                         *_display(100 * ds.attrs["failed_fraction"], "%")))
        for key, text in (("outside_fit_box_fraction", "points outside the restoring's fit box (see the caution below)"),
                          ("tank_beyond_model_fraction", "points past the U-tube model's validity")):
            if key in ds.attrs:
                rows.append((f"{text}, {label}", *_display(100 * ds.attrs[key], "%")))
    if len(maps) == 2:
        bare, tank = (maps[k].attrs["unstable_area"] for k in ("without_tank", "with_tank"))
        reduction = 100.0 * (1.0 - tank / bare) if bare > 0 else math.nan
        rows.append(("unstable area removed by the tank", *_display(reduction, "%")))
    first = next(iter(maps.values()))
    r, a = first["frequency_ratio"].values, first["wave_amplitude"].values
    cell = (r[1] - r[0] if r.size > 1 else math.nan) * (a[1] - a[0] if a.size > 1 else math.nan)
    parts = [_p(f"<p>Limits of stability over {_e(_grid_text(first))}, at Fn {_number(ship, 'froude_number')} in "
                f"{_sea(ship)}; {_e(_method_text(first))}. The unstable area is the number of unstable or capsized cells "
                f"(a failed point, no result, counted apart) times the cell area in (w_e / w4, A_w), here {format_value(float(cell))} (w_e / w4 × m) a cell: a "
                "dimensionless frequency ratio times a wave amplitude in metres.</p>"), _table(rows), _fit_box_caution(maps)]
    if "with_tank" not in maps:
        parts.append("<p>The model has no tank: the map without it only.</p>")
    shared = figures.map_value_range(maps.values())  # one colour scale for the maps compared
    for name, ds in maps.items():
        label = name.replace("_", " ")
        shown = "largest Floquet multiplier modulus" if "largest_multiplier" in ds else "steady roll amplitude [deg]"
        parts.append(figure(
            figures.stability_map_figure(ds, shared),
            f"Limits of stability {label}: {shown} in colour (one scale for the maps of this section) over w_e / w4 and "
            f"the wave amplitude A_w [m], the unstable cells outlined in black; unstable area "
            f"{format_value(float(ds.attrs['unstable_area']))} (w_e / w4 × m), "
            f"{int(round(ds.attrs['unstable_fraction'] * ds.attrs['n_points']))} of {ds.attrs['n_points']} points unstable.",
            f"Limits-of-stability map {label}"))
    return "".join(parts)


def _gm_loss_text(info: xr.Dataset, ship: xr.Dataset) -> str:
    """What the tank's free-surface GM loss means for the loading."""
    if "free_surface_gm_loss" not in info:
        return ""
    loss, gm = float(info["free_surface_gm_loss"]), float(ship["gm"])
    share = 100.0 * loss / gm if gm > 0 else math.nan
    return (f"<p class=\"caution\"><strong>The tank's free surfaces take {_quantity(loss, 'm')} off GM</strong>, "
            f"{_quantity(share, '%')} of the loading's GM of {_quantity(gm, 'm')}: with the fluid free the ship's static "
            f"GM is {_quantity(gm - loss, 'm')}. That is the price of the roll reduction below. "
            "Sections 2 and 3 (GZ, GM on the wave, the Mathieu chart) are of the loading with the tank's fluid counted "
            "as solid weight; the maps with the tank, the roll RAO and the tank's response take the loss through the "
            "tank's coupling, which is how the tank acts in motion (docs/theory.md section 6). The intact stability "
            "criteria that apply to the ship are written for the GM corrected for free surfaces, and should be "
            "checked with this loss.</p>")


def _tank_section(study, figure) -> str:
    if study.tank is None:
        return "<p>The model has no tank: no tank response and no roll reduction.</p>"
    info, rao, response, design = study.tank, study.rao, study.tank_response, study.tank_design
    names = ("duct_width", "reservoir_width", "duct_height", "fluid_height", "reservoir_height", "length",
             "duct_height_above_roll_axis", "fluid_mass", "fluid_mass_fraction", "natural_frequency_lloyd",
             "tuning_ratio_physical", "damping_ratio", "free_surface_gm_loss", "duct_uncovering_heel",
             "side_clearance", "deck_clearance")
    maps = study.maps
    rows = [("peak roll RAO in beam seas, reduction by the tank", *_display(rao.attrs["peak_roll_reduction"], "%")),
            ("roll RAO at w4, reduction by the tank", *_display(rao.attrs["roll_reduction_at_w4"], "%"))]
    if "with_tank" in maps and "without_tank" in maps:
        rows += _area_rows(maps["without_tank"], "the map without tank") + _area_rows(maps["with_tank"], "the map with tank")
    tuning = "tuning convention: " + design.get("tank_tuning_convention", "")
    parts = [f"<p>{_e(info.attrs['name'])} ({_e(info.attrs.get('source', ''))}). {_e(tuning)}.</p>",
             "<h3>The tank</h3>", _variables_table(info, [n for n in names if n in info]), _gm_loss_text(info, study.ship),
             "<h3>Roll reduction</h3>", _table(rows),
             figure(figures.roll_rao_figure(rao),
                    f"Roll amplitude per unit wave slope (dimensionless) in regular beam seas against the wave frequency "
                    f"[rad/s], with the tank fluid frozen (no tank effect) and with the tank (Ribeiro e Silva et al. 2011 "
                    f"eq. 1, linear), and the tank fluid angle: the peak is reduced by "
                    f"{_quantity(rao.attrs['peak_roll_reduction'], '%')}, the roll at w4 by "
                    f"{_quantity(rao.attrs['roll_reduction_at_w4'], '%')}.",
                    "Roll RAO with and without the tank"),
             figure(figures.tank_response_figure(response),
                    "The tank's moment on the ship per unit prescribed roll [N m/rad] and its phase against roll [deg] "
                    f"over the roll frequency [rad/s] (Ribeiro e Silva et al. 2011 eqs. 10-11); tank natural frequency "
                    f"{_quantity(response.attrs['natural_frequency'], 'rad/s')}.",
                    "Tank moment per unit roll and its phase")]
    return "".join(parts)


def _design_rows(mapping: dict, units: dict, prefix: str = "") -> list:
    rows = []
    for key, value in mapping.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            inner = units.get(key)
            rows += _design_rows(value, inner if isinstance(inner, dict) else units, f"{name}: ")
        elif isinstance(value, (list, tuple)) and value and all(isinstance(v, dict) for v in value):
            for i, item in enumerate(value):
                rows += _design_rows(item, units, f"{name} [{i}]: ")
        else:
            unit = units.get(key, "")
            number = isinstance(value, (int, float, np.number)) and not isinstance(value, (bool, np.bool_))
            text, shown = _display(value.item() if isinstance(value, np.generic) else value, unit)
            rows.append((name, text, shown or ("unit not stated" if number else "")))
    return rows


def _column(values, unit: str) -> tuple[list[str], str]:
    """A table column's cells and its unit as shown, one unit for the whole column: masses in
    tonnes when any reaches a tonne, radians in degrees, '-' for a dimensionless number."""
    values = np.asarray(values)
    if unit == "kg" and values.dtype.kind == "f" and np.nanmax(np.abs(values), initial=0.0) >= 1000:
        return [_cell(v, 1e-3) for v in values.tolist()], "t"
    if unit == "rad" and values.dtype.kind == "f":
        return [_cell(v, 180.0 / math.pi) for v in values.tolist()], "deg"
    if values.dtype.kind == "f":
        return [_cell(v) for v in values.tolist()], _shown_unit(unit)
    return [format_value(v) for v in values.tolist()], _shown_unit(unit)


def _design_dataset(ds: xr.Dataset) -> str:
    parts = []
    scalars = [n for n in ds.data_vars if ds[n].ndim == 0]
    if scalars:
        parts.append(_variables_table(ds, scalars))
    for dim in ds.dims:
        names = [n for n in ds.data_vars if ds[n].dims == (dim,)]
        if not names:
            continue
        columns = [dim, *names] if dim in ds.coords else names
        shown_columns = [_column(ds[c].values, ds[c].attrs.get("units", "")) for c in columns]
        header = [f"{ds[c].attrs.get('long_name', c)} [{unit or 'unit not stated'}]"
                  for c, (_, unit) in zip(columns, shown_columns)]
        size = ds.sizes[dim]
        shown = min(size, TABLE_ROWS)
        body = ""
        for i in range(shown):
            cells = "".join(f"<td class=\"value\">{_e(texts[i])}</td>" for texts, _ in shown_columns)
            body += f"<tr>{cells}</tr>"
        more = f"<p class=\"note\">The first {shown} of {size} rows.</p>" if shown < size else ""
        parts.append("<table><thead><tr>" + "".join(f"<th>{_e(h)}</th>" for h in header) + f"</tr></thead><tbody>{body}"
                     "</tbody></table>" + more)
    wider = [n for n in ds.data_vars if ds[n].ndim > 1]
    if wider:
        names = "; ".join(ds[n].attrs.get("long_name", n.replace("_", " ")) for n in wider)
        parts.append(f"<p class=\"note\">Not shown as tables, having more than one dimension: {_e(names)}.</p>")
    notes = [(k, v) for k, v in ds.attrs.items() if k not in PROVENANCE and isinstance(v, (str, int, float))]
    if notes:
        parts.append(_table([(k.replace("_", " "), *_display(v, "")) for k, v in notes], ("note", "value", "unit")))
    return "".join(parts)


def _grid_of_design(ds: xr.Dataset) -> tuple | None:
    """((lo, hi, n) of w_e / w4, (lo, hi, n) of A_w) of a design search's maps, if it records them."""
    grid = json.loads(ds.attrs.get("inputs", "{}")).get("grid")
    return (tuple(grid["frequency_ratio"]), tuple(grid["wave_amplitude"])) if grid else None


def _axis_text(lo, hi, n, unit="") -> str:
    return f"{format_value(lo)}–{format_value(hi)}{unit} ({n} points)"


def _cell_area(axis_r, axis_a) -> float:
    (r0, r1, nr), (a0, a1, na) = axis_r, axis_a
    return ((r1 - r0) / (nr - 1) if nr > 1 else math.nan) * ((a1 - a0) / (na - 1) if na > 1 else math.nan)


def _design_against_maps(ds: xr.Dataset, maps: dict) -> str:
    """Why the search's unstable areas differ from section 4's: their grids and methods."""
    grid = _grid_of_design(ds)
    if grid is None or "without_tank" not in maps:
        return ""
    bare = maps["without_tank"]
    r, a = bare["frequency_ratio"].values, bare["wave_amplitude"].values
    own = ((float(r.min()), float(r.max()), int(r.size)), (float(a.min()), float(a.max()), int(a.size)))
    names = {"floquet": "Floquet onset", "time-domain": "time-domain"}
    method = json.loads(bare.attrs.get("solver_settings", "{}")).get("method", "time-domain")
    theirs = ds.attrs.get("method", "")
    if own == grid and method == theirs:
        return _p("<p class=\"note\">The search's maps have the grid and the method of section 4's: their unstable "
                  "areas compare directly.</p>")
    grids = (f"section 4's grid, w_e / w4 {_axis_text(*own[0])} × A_w {_axis_text(*own[1], ' m')}" if own == grid else
             f"its own grid, w_e / w4 {_axis_text(*grid[0])} × A_w {_axis_text(*grid[1], ' m')} (section 4: "
             f"{_axis_text(*own[0])} × {_axis_text(*own[1], ' m')})")
    methods = (f"by section 4's {names.get(method, method)} method" if method == theirs else
               f"by the {names.get(theirs, theirs)} method (section 4: {names.get(method, method)})")
    why = []
    if own != grid:
        why.append(f"on the grid (a cell is {format_value(_cell_area(*grid))} (w_e / w4 × m) in the search, "
                   f"{format_value(_cell_area(*own))} in section 4)")
    if method != theirs:
        why.append("on the method (the Floquet onset of the upright ship is not the roll from a heel in the time domain)")
    return _p(f"<p class=\"note\">The search maps every design on {grids}, {methods}. An unstable area counts cells, "
              f"so it depends {' and '.join(why)}: without tank{_design_area_text(ds)} against "
              f"{format_value(float(bare.attrs['unstable_area']))} in section 4 (at Fn "
              f"{format_value(json.loads(bare.attrs.get('inputs', '{}')).get('froude_number'))}). The search ranks designs against each other on its own maps; compare its areas with each other, not "
              "with section 4's.</p>")


def _design_area_text(ds: xr.Dataset) -> str:
    areas = ds["no_tank_unstable_area"].values
    return ", ".join(f" {format_value(float(v))} at Fn {format_value(float(fn))}"
                     for fn, v in zip(ds["froude_number"].values, areas)) + " here"


def _html_table(header, rows) -> str:
    """A table of already-text cells under ``header`` (names with their units)."""
    head = "".join(f"<th>{_e(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td class=\"value\">{_e(c)}</td>" for c in row) + "</tr>" for row in rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def _cell(value, scale: float = 1.0) -> str:
    value = float(value)
    return format_value(value * scale) if math.isfinite(value) else MISSING


_OUTCOMES = {0: "evaluated", 1: "the tank does not fit the ship", 2: "over the deadweight limit"}


def _design_search_tables(ds: xr.Dataset) -> str:
    """The search's result as a naval architect reads it: the best design, each speed, every design,
    the trade-off front; headers in words with units."""
    units = ds["objective"].attrs.get("units", "m")
    shown = AREA if units == "m" else units
    what = ds.attrs.get("objective", "objective").replace("_", " ")
    parts = []
    if "best_design" in ds:
        rows = [("tank tuning w_t / w4 (physical, Lloyd)", _cell(ds["best_tuning_ratio"]), DIMENSIONLESS),
                ("tank fluid mass", _cell(ds["best_fluid_mass"], 1e-3), "t"),
                ("tank fluid mass, share of the displacement", _cell(ds["best_mass_ratio"], 100), "%"),
                ("tank damping ratio eta_t", _cell(ds["best_damping_ratio"]), DIMENSIONLESS),
                (f"{what} over the speeds, best design", _cell(ds["best_objective"]), shown),
                (f"{what} over the speeds, without tank", _cell(ds["no_tank_objective"]), shown),
                ("best design minus without tank", _cell(ds["objective_change"]), shown)]
        if units == "m" and math.isfinite(float(ds["objective_reduction"])):
            rows.append(("share removed by the best design", _cell(ds["objective_reduction"]), "%"))
        from shiproll.studies.design import TANK_DIMENSIONS

        rows += [(f"best tank: {text}", _cell(ds[f"best_tank_{key}"]), "m") for key, text in TANK_DIMENSIONS.items()
                 if f"best_tank_{key}" in ds]
        parts += ["<h3>The best design</h3>", _table(rows)]
    floquet = np.isfinite(ds["no_tank_largest_growth_rate"].values).any()
    header = ["Froude number", f"unstable area without tank [{AREA}]", f"unstable area, best design [{AREA}]",
              "unstable area removed [%]"]
    if floquet:
        header += ["largest growth rate without tank [1/s]", "largest growth rate, best design [1/s]"]
    rows = []
    for k, fn in enumerate(ds["froude_number"].values):
        row = [format_value(float(fn)), _cell(ds["no_tank_unstable_area"][k]), _cell(ds["best_unstable_area"][k]),
               _cell(ds["unstable_area_reduction"][k])]
        if floquet:
            row += [_cell(ds["no_tank_largest_growth_rate"][k]), _cell(ds["best_largest_growth_rate"][k])]
        rows.append(row)
    parts += ["<h3>Each operating speed</h3>", _html_table(header, rows)]
    speeds = ds["froude_number"].values
    header = ["design", "found in", "tuning w_t / w4 [-]", "fluid mass [t]", "fluid mass [% of displacement]",
              "damping ratio eta_t [-]", "outcome", f"{what} over the speeds [{shown}]"]
    header += [f"unstable area at Fn {format_value(float(fn))} [{AREA}]" for fn in speeds]
    if floquet:
        header += [f"largest growth rate at Fn {format_value(float(fn))} [1/s]" for fn in speeds]
    rows = []
    shown_rows = min(ds.sizes["design"], TABLE_ROWS)
    for i in range(shown_rows):
        level = int(ds["refinement_round"][i])
        row = [str(int(ds["design"][i])), "the coarse grid" if level == 0 else f"refinement round {level}",
               _cell(ds["tuning_ratio"][i]), _cell(ds["fluid_mass"][i], 1e-3), _cell(ds["mass_ratio"][i], 100),
               _cell(ds["damping_ratio"][i]), _OUTCOMES.get(int(ds["status"][i]), str(int(ds["status"][i]))),
               _cell(ds["objective"][i])]
        row += [_cell(v) for v in ds["unstable_area"].values[i]]
        if floquet:
            row += [_cell(v) for v in ds["largest_growth_rate"].values[i]]
        rows.append(row)
    more = (f"<p class=\"note\">The first {shown_rows} of {ds.sizes['design']} designs.</p>"
            if shown_rows < ds.sizes["design"] else "")
    parts += ["<h3>Every design evaluated</h3>", _html_table(header, rows) + more]
    header = ["fluid mass [% of displacement]", "fluid mass [t]", f"smallest {what} at this fluid mass [{shown}]",
              f"trade-off front: smallest {what} with at most this fluid mass [{shown}]"]
    rows = [[_cell(m, 100), _cell(f, 1e-3), _cell(at), _cell(front)]
            for m, f, at, front in zip(ds["front_mass_ratio"].values, ds["front_fluid_mass"].values,
                                       ds["smallest_objective_at_mass"].values, ds["front_objective"].values)]
    parts += ["<h3>Trade-off against fluid mass</h3>", _html_table(header, rows)]
    return "".join(parts)


def _design_search_intro(ds: xr.Dataset, figure, maps: dict) -> str:
    """The headline of a ``shiproll.studies.design.design_search`` result and its trade-off figure."""
    what = ds.attrs.get("objective", "objective").replace("_", " ")
    speeds = ", ".join(f"{v:g}" for v in ds["froude_number"].values)
    units = ds["objective"].attrs.get("units", "m")
    aim = (f"leaves the smallest {_e(what)} of the limits-of-stability maps" if units == "m"
           else f"gives the limits-of-stability maps the widest stability margin, the most negative {_e(what)} over "
                f"their cells (negative: every cell stable, a disturbed roll dying out at least that fast),")
    text = (f"<p>The U-tank design (tuning w_t / w4, fluid-mass ratio, damping ratio eta_t) that {aim} over the "
            f"speeds Fn {_e(speeds)} ({_e(ds.attrs.get('method', ''))} "
            f"maps), within the bounds and the deadweight limit (fluid mass at most "
            f"{_quantity(float(ds['max_mass_ratio']) * float(ds['displacement']), 'kg')}): "
            f"{_e(ds.attrs.get('search', ''))}. {int(ds['maps_computed'])} maps computed, "
            f"{int(ds['designs_evaluated']) if 'designs_evaluated' in ds else ds.sizes['design']} designs mapped at "
            "every speed.</p>")
    shown = AREA if units == "m" else units
    if "best_design" in ds:
        text += (f"<p>Best design: w_t / w4 = {_number(ds, 'best_tuning_ratio')}, fluid mass "
                 f"{_number(ds, 'best_fluid_mass')} ({_quantity(100 * float(ds['best_mass_ratio']), '%')} of the "
                 f"displacement), eta_t = {_number(ds, 'best_damping_ratio')}: {_e(what)} "
                 f"{format_value(float(ds['best_objective']))} {_e(shown)} against "
                 f"{format_value(float(ds['no_tank_objective']))} {_e(shown)} without a tank.</p>")
    else:
        text += "<p>No design within the bounds fits the ship under the deadweight limit.</p>"
    return _p(text) + _design_against_maps(ds, maps) + figure(
        figures.design_trade_off_figure(ds),
        f"Tank design search: the {what} over the speeds Fn {speeds} [{shown}] of every design evaluated against its "
        "fluid mass [t] (grey points), the trade-off front (the smallest value reached with at most that fluid mass, "
        "line), the level without a tank (dashed), the deadweight limit (dotted) and the best design (ringed by a star).",
        f"Trade-off of the tank design search: {what} against fluid mass")


def _design_section(design, figure, maps: dict | None = None) -> str:
    if design is None:
        return ("<p>The tank design search was not run for this report: no result of it was given (the search for "
                "the tank that leaves the smallest unstable area or the widest stability margin, rendered here "
                "when it is: <code>shiproll report ... --design DESIGN.toml</code>).</p>")
    if isinstance(design, xr.Dataset):
        if design.attrs.get("study") == "design_search":
            return _design_search_intro(design, figure, maps or {}) + _design_search_tables(design)
        return _design_dataset(design)
    if isinstance(design, dict):
        units = design.get("units", {})
        rows = _design_rows({k: v for k, v in design.items() if k != "units"}, units if isinstance(units, dict) else {})
        return _table(rows)
    raise ShiprollInputError(f"design: expected an xarray Dataset, a dict or None, received {type(design).__name__}")


def _percent(value) -> str:
    return MISSING if not np.isfinite(value) else f"{100 * value:.3g} %"


def _irregular_section(ds, figure) -> str:
    if ds is None:
        return ("<p>Irregular seas were not run for this report (the probability of large roll within an exposure, "
                "with and without the tank, from many random-phase simulations: <code>shiproll report ... "
                "--irregular</code>, or <code>shiproll irregular-map</code>).</p>")
    settings = json.loads(ds.attrs["solver_settings"])
    inputs = json.loads(ds.attrs["inputs"])
    thresholds = [float(v) for v in ds["threshold"].values]
    exposure_h = settings["exposure"] / 3600.0
    intro = _p(
        f"{settings['realizations']} realizations per condition, each {settings['record']:.0f} s recorded after "
        f"a {settings['ramp']:.0f} s ramp, {settings['components']} wave components, long-crested seas of heading "
        f"{inputs['heading_deg']:.0f} deg; the coupled model with Cummins radiation (docs/theory.md section 14.8), "
        f"the roll started from {settings['initial_heel_deg']:g} deg of heel. The ship with and without its tank "
        f"meets the same waves. Probabilities over an exposure of {exposure_h:g} h with their "
        f"{100 * settings['confidence']:g} % {settings['interval']} intervals: {ds.attrs['exposure_rule']}. A failed "
        "realization (the state not finite, or the pitch beyond 45 deg: a sea too steep for the model) is no trial.")
    header = (["Fn", "H_s [m]", "T_p [s]", "tank"] + [f"P(|roll| > {t:g} deg)" for t in thresholds]
              + ["capsize", "roll std [deg]", "failed"])
    rows = []
    for fn in ds["froude_number"].values:
        for i in range(ds.sizes["sea"]):
            for tank in ds["tank"].values:
                d = ds.sel(tank=tank, froude_number=fn).isel(sea=i)
                cells = [f"{float(fn):g}", f"{float(d['significant_height']):g}", f"{float(d['peak_period']):.3g}",
                         str(tank).replace("_", " ")]
                for k in range(len(thresholds)):
                    p = float(d["exceedance_probability"][k])
                    cells.append(f"{_percent(p)} [{_percent(float(d['ci_low'][k]))}, {_percent(float(d['ci_high'][k]))}]")
                cells += [_percent(float(d["capsize_probability"])), f"{float(d['roll_std'].mean()):.3g}",
                          f"{int(d['failed'])} of {settings['realizations']}"]
                rows.append(cells)
    # the largest roll of each speed's steepest sea, with and without the tank
    steepest = int(np.nanargmax(ds["significant_height"].values))
    shown = "".join(figure(figures.irregular_roll_maxima_figure(ds, sea=steepest, froude_number=j),
                           f"The largest roll of the records at Fn {float(fn):g}, H_s "
                           f"{float(ds['significant_height'][steepest]):g} m, T_p {float(ds['peak_period'][steepest]):.3g} s: "
                           "the probability that it exceeds x within the exposure (left, the thresholds' intervals "
                           "marked) and the standard deviations of the motions (right), with and without the tank.",
                           "largest roll in irregular seas")
                    for j, fn in enumerate(ds["froude_number"].values))
    return intro + _html_table(header, rows) + shown


def _active_irregular_table(irregular) -> str:
    """Section 8's irregular seas: each tank and law of section 7's study with the pump's numbers, where that
    study ran the laws (``shiproll report --active --irregular``)."""
    from shiproll.studies.pump import has_pump

    if irregular is None or not has_pump(irregular):
        return ""
    threshold = float(irregular["threshold"][0])
    header = ["Fn", "H_s [m]", "tank", f"P(|roll| > {threshold:g} deg)", "roll std [deg]", "pump power [kW]",
              "energy per hour [kWh]", "steps at a limit"]
    rows = []
    for fn in irregular["froude_number"].values:
        for i in range(irregular.sizes["sea"]):
            for tank in irregular["tank"].values:
                d = irregular.sel(tank=tank, froude_number=fn).isel(sea=i)
                rows.append([f"{float(fn):g}", f"{float(d['significant_height']):g}", str(tank).replace("_", " "),
                             _percent(float(d["exceedance_probability"][0])), f"{float(d['roll_std'].mean()):.3g}",
                             _cell(float(d["pump_power_max"].max()), 1e-3), _cell(float(d["pump_energy_per_hour_mean"])),
                             _percent(float(d["pump_saturated_fraction_mean"]))])
    return (_p("<h3>In irregular seas</h3><p>Section 7's seas, every tank and law meeting the same realizations: the "
               "probability of exceeding the first threshold within the exposure, the roll's standard deviation, the "
               "pump's largest power over the records and its mean energy per hour.</p>") + _html_table(header, rows))


def _active_section(ds, figure, irregular=None) -> str:
    if ds is None:
        return ("<p>Active tanks were not compared for this report (no tank, the passive tank and the same tank with "
                "a pump driven by each law on one grid: <code>shiproll report ... --active</code>).</p>")
    settings = json.loads(ds.attrs["solver_settings"])
    controllers = json.loads(settings["controllers"])
    first = next(iter(controllers.values()), {})
    intro = _p(
        f"The same tank for every variant (equal fluid mass: the pump adds no fluid) with a pump in its duct "
        f"(docs/theory.md section 15): at most {first.get('max_pressure', math.nan) / 1e3:g} kPa, "
        f"{first.get('max_flow', math.nan):g} m³/s and {first.get('max_power', math.nan) / 1e3:g} kW, a lag of "
        f"{first.get('lag', math.nan):g} s, the controller sampled every {first.get('sample_interval', math.nan):g} s "
        f"(whole steps of the map's) and its command applied {first.get('delay_samples', 0)} sample(s) later; it "
        "measures the roll angle and rate and the tank level and its rate, never the wave. The laws: roll-rate "
        "feedback (the level driven towards g φ̇, eq. 15.3), a Lyapunov law for parametric roll (eqs. 15.5-15.6) and a "
        "tuning law (the tank kept at the measured roll frequency, eq. 15.7). Time-domain maps as in section 4. "
        "The pump's cost: its largest power over the record windows (steady) and over the whole runs (from the "
        "initial heel), the energy drawn per hour of the record window (no credit for braking), the share of steps "
        "at a limit.")
    header = ["tank", "unstable area", "unstable cells", "steady power [kW]", "peak power [kW]",
              "steady pressure [kPa]", "energy per hour [kWh]", "steps at a limit"]
    rows = []
    for name in ds["tank"].values:
        d = ds.sel(tank=name)
        rows.append([str(name), format_value(float(d["unstable_area"])), _percent(float(d["unstable_fraction"])),
                     _cell(float(d["largest_pump_power"]), 1e-3), _cell(float(d["peak_pump_power"]), 1e-3),
                     _cell(float(d["largest_pump_pressure"]), 1e-3), _cell(float(d["mean_pump_energy_per_hour"])),
                     _percent(float(d["mean_saturated_fraction"]))])
    shown = figure(figures.controller_comparison_figure(ds),
                   "Left: the unstable and capsized cells of each variant; right: the unstable area each leaves and "
                   "the energy its pump draws per hour (the peak power marked).", "active tank comparison")
    return (intro + _html_table(header, rows) + _p(f"<p>Where the active tank beats the passive one and where it "
                                                    f"does not: {_e(ds.attrs['verdict'])}.</p>") + shown
            + _active_irregular_table(irregular))


def render_report(study, design=None, title: str | None = None, irregular=None, active=None) -> str:
    """The report as one self-contained HTML page.

    Parameters
    ----------
    study : shiproll.studies.report.ReportStudy
        The report's Datasets (:func:`shiproll.studies.report.report_study`).
    design : xarray.Dataset, dict or None
        A tank design search result, rendered in section 6 when given: the result of
        ``shiproll.studies.design.design_search`` with its headline and trade-off figure; any Dataset's 0-d variables,
        its 1-d variables as tables (with their coordinate) and its scalar attrs; a dict's values
        (nested dicts and lists of dicts flattened) with the units of its optional ``"units"``
        mapping {name: unit} (a nested dict takes ``units[name]`` when that is a dict). None: the
        section says the search was not run.
    title : str or None
        The page title (default: the ship's name).
    irregular : xarray.Dataset or None
        The result of ``shiproll.studies.irregular.irregular_study`` for section 7; None: the section says
        it was not run.
    active : xarray.Dataset or None
        The result of ``shiproll.studies.active_comparison.controller_comparison`` for section 8; None: the
        section says it was not run.

    Returns
    -------
    str
        The HTML text.
    """
    figure = _Figures()
    ship = study.ship
    title = title or f"shiproll report: {ship.attrs['name']}"
    bodies = {"ship": _ship_section(study), "hydrostatics": _hydrostatics_section(study, figure),
              "mathieu": _mathieu_section(study, figure), "maps": _maps_section(study, figure),
              "tank": _tank_section(study, figure), "design": _design_section(design, figure, study.maps),
              "irregular": _irregular_section(irregular, figure), "active": _active_section(active, figure, irregular)}
    # a section with nothing to show says so in the contents already
    empty = {"design": "not run" if design is None else "", "tank": "no tank" if study.tank is None else "",
             "irregular": "not run" if irregular is None else "", "active": "not run" if active is None else ""}
    contents = "".join(f"<li><a href=\"#{key}\">{_e(text)}</a>" + (f" ({empty[key]})" if empty.get(key) else "") + "</li>"
                       for key, text in SECTIONS)
    sections = "".join(_section(key, i, bodies[key]) for i, (key, _) in enumerate(SECTIONS, 1))
    versions = ", ".join(f"{k} {v}" for k, v in json.loads(ship.attrs.get("library_versions", "{}")).items())
    meta = (f"shiproll {_raw(__version__)} ({_e(versions)}), written {_raw(ship.attrs.get('created_utc', ''))} UTC "
            f"from the model file {_file_text(ship.attrs['model_file'])}. SI units; angles in degrees; an unstable area "
            f"in {_e(AREA)} (cells in w_e / w4 and A_w).")
    meta = _p(meta)
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>{_e(title)}</title><style>{STYLE}</style></head><body>"
            f"<header><h1>{_e(title)}</h1><p class=\"meta\">{meta}</p></header>"
            f"<nav><h2>Contents</h2><ol>{contents}</ol></nav>{sections}</body></html>\n")


def write_report(study, path, design=None, title: str | None = None, irregular=None, active=None) -> Path:
    """Write :func:`render_report` to ``path`` (UTF-8); returns the path."""
    path = Path(path)
    try:
        path.write_text(render_report(study, design, title, irregular, active), encoding="utf-8")
    except OSError as exc:
        raise ShiprollInputError(f"--out: cannot write {str(path)!r}: {exc.strerror or exc}") from None
    return path


def report_summary(study, design=None, irregular=None, active=None) -> dict:
    """The report's headline numbers (for ``--json``), from the same Datasets."""
    summary = {"ship": study.ship.attrs["name"], "gm": float(study.ship["gm"]),
               "displacement": float(study.ship["displacement"]),
               "mathieu_frequency_ratio": float(study.mathieu_point["frequency_ratio"]),
               "mathieu_gm_ratio": float(study.mathieu_point["gm_ratio"]),
               "mathieu_unstable": bool(study.mathieu_point["unstable"])}
    for name, ds in study.maps.items():
        summary[f"unstable_area_{name}"] = ds.attrs["unstable_area"]
    if study.rao is not None:
        summary["peak_roll_reduction"] = study.rao.attrs["peak_roll_reduction"]
        summary["roll_reduction_at_w4"] = study.rao.attrs["roll_reduction_at_w4"]
    summary["design_search"] = "not run" if design is None else "given"
    if isinstance(design, xr.Dataset) and design.attrs.get("study") == "design_search" and "best_design" in design:
        summary["design_objective"] = f"{design.attrs['objective']} [{design['objective'].attrs['units']}]"
        summary["design_best_objective"] = float(design["best_objective"])
        summary["design_no_tank_objective"] = float(design["no_tank_objective"])
    if irregular is not None:
        first = irregular["exceedance_probability"].isel(threshold=0)
        for tank in irregular["tank"].values:
            summary[f"irregular_largest_exceedance_probability_{tank}"] = float(first.sel(tank=tank).max())
        summary["irregular_threshold_deg"] = float(irregular["threshold"][0])
    if active is not None:
        for name in active["tank"].values:
            summary[f"active_unstable_area_{name}"] = float(active["unstable_area"].sel(tank=name))
            summary[f"active_pump_energy_per_hour_{name}"] = float(active["mean_pump_energy_per_hour"].sel(tank=name))
        summary["active_verdict"] = active.attrs["verdict"]
    return summary


__all__ = ["SECTIONS", "render_report", "report_summary", "write_report"]
