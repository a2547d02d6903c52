"""Figures of the studies, drawn from their result Datasets (matplotlib, no display needed).

Each drawing has two functions: ``<name>_figure(...)`` builds and returns the matplotlib Figure
(for tests and for users who want to adjust it), and ``<name>(..., path)`` builds it, writes the
PNG and returns the path (what the CLI and the demo call). Nothing here computes physics: every
number comes from a Dataset (its variables, its attrs or its recorded ``inputs``); SI units in the
data, converted here for display only (degrees, kN m).
"""

import io
import json
import math
import textwrap

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

from shiproll.interfaces.notation import mathtext  # noqa: E402

UNSTABLE = "#f4a582"  # shading of unstable regions
NO_SHIP = "0.85"  # canonical axes with damping: sigma^2 <= 0 (no ship with GM > 0)
WRAP = 110  # characters per line of a title or caption


def _save(fig, path):
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def png_bytes(fig, dpi: int = 100) -> bytes:
    """The figure as PNG bytes, then closed (for embedding, e.g. in the HTML report)."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi)
    plt.close(fig)
    return buffer.getvalue()


def _new(figsize, nrows=1, ncols=1, **kw):
    return plt.subplots(nrows, ncols, figsize=figsize, layout="constrained", **kw)


def _inputs(ds) -> dict:
    try:
        return json.loads(ds.attrs.get("inputs", "{}"))
    except (TypeError, ValueError):
        return {}


def _seas(inputs: dict) -> str:
    """'head seas' or 'following seas' from a coupled result's heading (180 deg head seas when none is given)."""
    return "following seas" if math.cos(math.radians(inputs.get("heading_deg", 180.0))) > 0 else "head seas"


def _wrap(text: str, width: int = WRAP) -> str:
    """Lines of at most ``width`` characters, never breaking inside $...$ (mathtext)."""
    pieces = str(text).split("$")
    protected = "$".join(p.replace(" ", "\u00a0") if i % 2 else p for i, p in enumerate(pieces))
    lines = (textwrap.fill(line, width, break_on_hyphens=False) for line in protected.split("\n"))
    return "\n".join(lines).replace("\u00a0", " ")


def _caption(fig, text: str, width: int = 130):
    """A note under the axes (outside them, so that it hides nothing)."""
    if text:
        fig.supxlabel(_wrap(text, width), fontsize=7.5, color="0.25", ha="center")


def _legend_below(fig, handles, labels=None, note: str = "", width: int = 130, **kw):
    """A figure legend under the axes, with ``note`` (wrapped) as its heading: a caption and a legend
    both under the axes would be drawn over each other."""
    entries = {"handles": handles} if labels is None else {"handles": handles, "labels": labels}
    legend = fig.legend(**entries, loc="outside lower center", frameon=False, title=_wrap(note, width) if note else None,
                        title_fontsize=7.5, **{"fontsize": 7.5, **kw})
    legend.get_title().set_color("0.25")
    return legend


def moment_unit(values, per: str = "") -> tuple[float, str]:
    """Scale and label for moments [N m] on an axis: N m below 10^4, kN m below 10^7, else MN m.

    Parameters
    ----------
    values : array_like
        Moments in N m (or N m/rad).
    per : str
        Appended to the unit, e.g. '/rad'.

    Returns
    -------
    (float, str)
        Divide the values by the scale to display them in the unit.
    """
    finite = np.abs(np.asarray(values, dtype=float))
    top = float(np.nanmax(finite)) if np.isfinite(finite).any() else 0.0
    for scale, unit in ((1.0, "N m"), (1e3, "kN m"), (1e6, "MN m")):
        if top < 1e4 * scale:
            return scale, unit + per
    return 1e6, "MN m" + per


# --- Mathieu charts and thresholds ------------------------------------------------------------

_CHART_LABELS = {
    "sigma2": r"$\sigma^2 = 4(\omega_4/\omega_e)^2(1-\zeta^2)$, Mathieu frequency parameter (Conceição & Neves eq. 8a)",
    "epsilon": r"$\varepsilon = 4(\omega_4/\omega_e)^2\,h$, Mathieu excitation parameter (Conceição & Neves eq. 8b)",
    "frequency_ratio": r"encounter to roll natural frequency ratio $\omega_e/\omega_4$",
    "gm_ratio": r"GM variation ratio $h = \delta GM/GM$",
}


_CHART_SYMBOLS = {"sigma2": r"$\sigma^2$", "epsilon": r"$\varepsilon$", "frequency_ratio": r"$\omega_e/\omega_4$",
                  "gm_ratio": "$h$"}


def mathieu_chart_figure(ds, point=None):
    """Ince-Strutt chart (Conceição & Neves, Fig. 3) from a :func:`shiproll.studies.mathieu.stability_chart`
    Dataset, in canonical (sigma^2, epsilon) or ship (w_e/w4, h) axes; with ``point`` (a
    :func:`shiproll.studies.mathieu.mathieu_point` Dataset) the ship's operating point marked.

    Shaded: unstable with the chart's damping (the Floquet verdict at each grid point; without
    damping, the region between the exact curves, which thin tongues cannot slip through). Black: the
    undamped transition curves, exact (the Dataset's ``dlmf_a``, ``dlmf_b``: sigma^2 = a_m(q) solid,
    b_m(q) dashed); tongue m is marked on the top axis where it starts (sigma^2 = m^2, w_e/w4 = 2/m).
    Grey (canonical axes with damping only): sigma^2 <= 0, no ship with GM > 0. In ship axes the
    dotted line h = 1 bounds the region where GM is negative for part of each cycle.

    Parameters
    ----------
    ds : xarray.Dataset
        The result of :func:`shiproll.studies.mathieu.stability_chart`.
    point : xarray.Dataset or None
        The result of :func:`shiproll.studies.mathieu.mathieu_point`: drawn at its (w_e/w4, h) in
        ship axes, its (sigma^2, epsilon) in canonical axes, with its Floquet verdict in the legend.

    Returns
    -------
    matplotlib.figure.Figure
    """
    yname, xname = ds["unstable"].dims
    x, y = ds[xname].values, ds[yname].values
    ship = xname == "frequency_ratio"
    zeta = float(_inputs(ds).get("damping_ratio", math.nan))
    fig, ax = _new((8.5, 7.0))
    verdict = ds["unstable"].values
    handles = []
    exact = zeta == 0 and "dlmf_a" in ds
    if exact:  # no damping: the unstable region is bounded by the exact curves, shaded between them
        for m in ds["order"].values:
            lo, hi = ds["dlmf_a"].sel(order=m).values, ds["dlmf_b"].sel(order=m).values
            if m == 0:  # canonical axes: sigma^2 < a_0(q) is unstable
                lo, hi = np.full_like(hi, min(x[0], x[-1])), ds["dlmf_a"].sel(order=0).values
            ok = np.isfinite(lo) & np.isfinite(hi)
            ax.fill_betweenx(y[ok], lo[ok], hi[ok], color=UNSTABLE, lw=0)
        handles.append(Patch(color=UNSTABLE, label="unstable without damping (between the exact curves)"))
    else:
        if np.nan_to_num(verdict).any():
            ax.contourf(x, y, np.nan_to_num(verdict), levels=[0.5, 1.5], colors=[UNSTABLE])
        handles.append(Patch(color=UNSTABLE, label=f"unstable with damping ratio {zeta:.3g} (Floquet verdict on the "
                                                   f"{x.size} x {y.size} grid)"))
    if np.isnan(verdict).any():
        ax.contourf(x, y, np.isnan(verdict).astype(float), levels=[0.5, 1.5], colors=[NO_SHIP])
        handles.append(Patch(color=NO_SHIP, label=r"$\sigma^2 \leq 0$: no ship with GM > 0 (damped verdict undefined)"))
    if "dlmf_a" in ds:
        for m in ds["order"].values:
            for name, style in (("dlmf_a", "-"), ("dlmf_b", "--")):
                ax.plot(ds[name].sel(order=m).values, y, style, color="k", lw=1.0)
        handles += [Line2D([], [], color="k", lw=1.0, label=r"undamped transition curve $\sigma^2 = a_m(q)$ (DLMF 28.2)"),
                    Line2D([], [], color="k", lw=1.0, ls="--", label=r"undamped transition curve $\sigma^2 = b_m(q)$")]
    else:  # no exact curves in the Dataset: the grid's own estimate, said so
        ax.contour(x, y, np.abs(ds["trace_undamped"].values), levels=[2.0], colors="k", linewidths=1.0)
        handles.append(Line2D([], [], color="k", lw=1.0, label="undamped transition curves, contoured from the grid "
                                                             "(|trace| = 2; thin tongues are missed)"))
    if point is not None and np.isfinite(float(point[xname])) and np.isfinite(float(point[yname])):
        verdict = "unstable" if bool(point["unstable"]) else "stable"
        px, py = float(point[xname]), float(point[yname])
        handles.append(ax.plot(px, py, "o", color="tab:blue", mec="k", ms=8, ls="none",
                               label=f"operating point ({_CHART_SYMBOLS[xname]} = {px:.3g}, {_CHART_SYMBOLS[yname]} = "
                                     f"{py:.3g}): {verdict}")[0])
    ax.set_xlim(x[0], x[-1])
    ax.set_ylim(y[0], y[-1])
    if ship and y[-1] > 1.0:
        ax.axhline(1.0, color="0.35", ls=":", lw=1.2)
        handles.append(Line2D([], [], color="0.35", ls=":", lw=1.2,
                              label=r"$h = 1$: above it GM < 0 for part of each cycle"))
    # tongue m starts at sigma^2 = m^2, i.e. w_e/w4 = 2/m: marked on a top axis, clear of the data
    orders = np.arange(1, 60)
    starts = 2.0 / orders if ship else orders**2.0
    inside = (starts >= min(x[0], x[-1])) & (starts <= max(x[0], x[-1]))
    top = ax.secondary_xaxis("top")
    top.set_xticks(starts[inside], [str(m) for m in orders[inside]], fontsize=7)
    top.set_xlabel(r"tongue $m$, where it starts at $h = 0$: $\omega_e/\omega_4 = 2/m$" if ship
                   else r"tongue $m$, where it starts at $\varepsilon = 0$: $\sigma^2 = m^2$", fontsize=8)
    ax.set_xlabel(_CHART_LABELS.get(xname, ds[xname].attrs.get("long_name", xname)))
    ax.set_ylabel(_CHART_LABELS.get(yname, ds[yname].attrs.get("long_name", yname)))
    if ship:
        title = (r"Parametric roll, $\ddot\phi + 2\zeta\omega_4\dot\phi + \omega_4^2(1 + h\cos\omega_e t)\,\phi = 0$"
                 f", damping ratio $\\zeta$ = {zeta:.3g}\n"
                 r"undamped curves: $\sigma^2 = 4(\omega_4/\omega_e)^2$, $q = \sigma^2 h/2$ (Conceição & Neves eqs. 8a-8b"
                 r" with $\zeta = 0$)")
    else:
        title = ("Ince-Strutt chart (Conceição & Neves, Fig. 3): "
                 r"$x'' + (\sigma^2 + \varepsilon\cos 2\tau)\,x = 0$" + f", damping ratio {zeta:.3g}\n"
                 r"DLMF 28.2: $a = \sigma^2$, $q = -\varepsilon/2$ (the curves for $q$ and $-q$ coincide)")
    ax.set_title(title, fontsize=9)
    fig.legend(handles=handles, loc="outside lower center", ncols=2, fontsize=7.5, frameon=False)
    return fig


def mathieu_chart(ds, path, point=None):
    """Write :func:`mathieu_chart_figure` of ``ds`` (and ``point``) to ``path`` (PNG); returns the path."""
    return _save(mathieu_chart_figure(ds, point), path)


def threshold_curve_figure(ds):
    """Smallest h = dGM/GM that makes roll unstable against w_e/w4, from
    :func:`shiproll.studies.mathieu.threshold_curve`; h = 1 marked (GM < 0 for part of each cycle above it).

    Parameters
    ----------
    ds : xarray.Dataset
        The result of :func:`shiproll.studies.mathieu.threshold_curve`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    inputs = _inputs(ds)
    zeta, h_max = inputs.get("damping_ratio", math.nan), inputs.get("h_max", math.nan)
    r, hc = ds["frequency_ratio"].values, ds["h_critical"].values
    if "curve_h_critical" in ds:  # refined around its corners, broken at its jumps
        r_curve, h_curve = ds["curve_frequency_ratio"].values, ds["curve_h_critical"].values
        jumps = np.c_[ds["jump_frequency_ratio"].values, ds["h_critical_before_jump"].values,
                      ds["h_critical_after_jump"].values]
    else:
        r_curve, h_curve, jumps = r, hc, np.empty((0, 3))
    fig, ax = _new((7.5, 5.0))
    drawn = np.r_[h_curve, jumps[:, 1:].ravel()]
    top = max(np.nanmax(drawn) * 1.05 if np.isfinite(drawn).any() else 1.5, 1.3)
    ax.axhspan(1.0, top, color="0.93", lw=0, label=r"$h > 1$: GM < 0 for part of each cycle")
    ax.axhline(1.0, color="0.3", ls=":", lw=1.2)
    pieces = np.split(np.arange(r_curve.size), np.searchsorted(r_curve, jumps[:, 0]))
    for k, piece in enumerate(pieces):
        x, y = r_curve[piece], h_curve[piece]
        if k > 0:  # start at the jump, on the value just after it
            x, y = np.r_[jumps[k - 1, 0], x], np.r_[jumps[k - 1, 2], y]
        if k < len(jumps):  # end at the jump, on the value just before it
            x, y = np.r_[x, jumps[k, 0]], np.r_[y, jumps[k, 1]]
        ax.plot(x, y, "k-", lw=1.3, label=r"critical $h_c$ (Floquet): the upright ship is unstable just above it"
                if k == 0 else None)
    if len(jumps):
        ax.vlines(jumps[:, 0], jumps[:, 2], jumps[:, 1], colors="0.4", linestyles=":", lw=1.0,
                  label="jump: past a tongue's tip the threshold drops to the tip (located by bisection)")
    ax.set_ylim(0.0, top)
    ax.set_xlim(r[0], r[-1])
    ax.set_xlabel(_CHART_LABELS["frequency_ratio"])
    ax.set_ylabel(r"critical GM variation ratio $h_c = \delta GM/GM$")
    ax.set_title(r"Smallest GM variation that makes roll unstable, $\ddot\phi + 2\zeta\omega_4\dot\phi + "
                 r"\omega_4^2(1 + h\cos\omega_e t)\,\phi = 0$" + f", $\\zeta$ = {zeta:.3g}", fontsize=9)

    ax.grid(alpha=0.3)
    notes = []
    if len(jumps):
        notes.append(f"The threshold is the lowest boundary over the tongues; it jumps at $\\omega_e/\\omega_4$ = "
                     + ", ".join(f"{j:.3f}" for j in jumps[:, 0])
                     + " where the next tongue's tip (its boundary turning back, a vertical tangent) appears below it.")
    if np.isnan(hc).any():
        notes.append(f"Gaps: stable up to h = {h_max:g} at those frequency ratios.")
    _legend_below(fig, *ax.get_legend_handles_labels(), note=" ".join(notes), fontsize=8)  # off the curve
    return fig


def threshold_curve(ds, path):
    """Write :func:`threshold_curve_figure` of ``ds`` to ``path`` (PNG); returns the path."""
    return _save(threshold_curve_figure(ds), path)


# --- Nonlinear roll ---------------------------------------------------------------------------

def _excitation(ds):
    """The recorded excitation of a roll history as (kind, values at the record's times, period,
    text), kind 'GM' (GM(t) [m]) or 'M' (wave moment [N m]); empty when unforced."""
    inputs = _inputs(ds)
    e, ship = inputs.get("excitation", {}), inputs.get("ship", {})
    t = ds["time"].values
    out = []
    if e.get("delta_gm"):
        gm_mean = ship.get("gm", math.nan) + e.get("mean_gm_shift", 0.0)
        we, phase = e["gm_frequency"], e.get("gm_phase", 0.0)
        text = (f"GM(t) = {gm_mean:.3f} m + {e['delta_gm']:.3f} m cos($\\omega_e$t"
                + (f" + {phase:.2f}" if phase else "") + f"), $\\omega_e$ = {we:.3f} rad/s")
        out.append(("GM", gm_mean + e["delta_gm"] * np.cos(we * t + phase), 2 * math.pi / we, text))
    if e.get("moment_amplitude"):
        w, m0 = e["moment_frequency"], e["moment_amplitude"]
        scale, unit = moment_unit(m0)
        text = f"wave moment M(t) = {m0 / scale:.3g} {unit} cos($\\omega$t), $\\omega$ = {w:.3f} rad/s"
        out.append(("M", m0 * np.cos(w * t), 2 * math.pi / w, text))
    return out


def _excitation_text(ds) -> str:
    parts = [text for *_, text in _excitation(ds)]
    return "; ".join(parts) if parts else "no excitation (free roll)"


def _draw_phase(ax, ds, window):
    """The last ``window`` seconds of the roll with the excitation behind it (own axis), so that
    their phase can be read."""
    t = ds["time"].values
    keep = t >= t[-1] - window
    roll = np.degrees(ds["roll_angle"].values[keep])
    top = float(np.nanmax(np.abs(roll))) if roll.size else 0.0
    power = int(math.floor(math.log10(top))) if 0 < top < 0.01 else 0  # a decayed roll: say its scale in the label
    ax.plot(t[keep], roll / 10.0**power, "k-", lw=1.1)
    ax.set_ylabel("roll [deg]" if power == 0 else f"roll [$10^{{{power}}}$ deg]", fontsize=8)
    ax.tick_params(labelsize=7)
    ax.grid(alpha=0.3)
    colours = {"GM": "tab:blue", "M": "tab:green"}
    for k, (kind, values, _, _) in enumerate(_excitation(ds)):
        other = ax.twinx()
        if k:
            other.spines["right"].set_position(("axes", 1.25))
        if kind == "M":
            scale, unit = moment_unit(values)
            values, label = values / scale, f"M(t) [{unit}]"
        else:
            label = "GM(t) [m]"
        other.plot(t[keep], values[keep], "-", color=colours[kind], lw=0.9, alpha=0.8)
        other.set_ylabel(label, color=colours[kind], fontsize=8)
        other.tick_params(axis="y", labelcolor=colours[kind], labelsize=7)
        ax.set_zorder(other.get_zorder() + 1)  # the roll in front, the excitation behind it
        ax.patch.set_visible(False)


def roll_histories_figure(datasets, labels, title):
    """Roll time histories (Conceição & Neves, Fig. 5a/5b), each with a close-up of its last cycles
    and the excitation behind the roll there, so that their phase shows.

    Parameters
    ----------
    datasets : sequence of xarray.Dataset
        Results of :func:`shiproll.studies.roll.simulate_roll`; the excitation is read from their
        recorded ``inputs`` (GM(t) = GM + dGM_0 + dGM cos(w_e t + phase), or the wave moment).
    labels : sequence of str
        One title per history (its status is added).
    title : str
        Title of the whole figure (wrapped).
    """
    n = len(datasets)
    fig = plt.figure(figsize=(11, 3.0 * n + 1.0), layout="constrained")
    grid = fig.add_gridspec(n, 2, width_ratios=[2.4, 1])
    first = None
    captions = []
    for k, (ds, label) in enumerate(zip(datasets, labels)):
        ax = fig.add_subplot(grid[k, 0], sharex=first)
        first = first or ax
        t = ds["time"].values
        ax.plot(t, np.degrees(ds["roll_angle"].values), "k-", lw=1)
        status = ds.attrs.get("status", "")
        message = ds.attrs.get("message", "")
        # a run that reached its end is the normal case, not news: only another outcome is said
        outcome = "" if status == "completed" else (
            message if message.startswith(status) else f"{status} ({message})" if message else status)
        if status == "capsized" and np.isfinite(ds.attrs.get("capsize_time", math.nan)):
            ax.axvline(ds.attrs["capsize_time"], color="tab:red", lw=1.0, ls="--")
            angle = math.degrees(ds.attrs.get("capsize_angle", math.nan))
            for sign in (1, -1):
                ax.axhline(sign * angle, color="tab:red", lw=0.6, ls=":")
            outcome = (f"capsized at t = {ds.attrs['capsize_time']:.1f} s: |roll| reached the angle of vanishing "
                       f"stability, {angle:.1f} deg (dotted)")
        heading = f"{label}: {outcome}" if outcome else label
        ax.set_title(_wrap(heading, 120), fontsize=9)
        ax.set_ylabel("roll [deg]")
        ax.grid(alpha=0.3)
        forcing = _excitation(ds)
        # six GM cycles (three roll cycles at w_e = 2 w4), four wave periods, or the last 15 % of a free roll
        window = 6 * forcing[0][2] if forcing and forcing[0][0] == "GM" else (
            4 * forcing[0][2] if forcing else 0.15 * (t[-1] - t[0]))
        window = min(window, t[-1] - t[0])
        ax.axvspan(t[-1] - window, t[-1], color="0.9", lw=0)
        zoom = fig.add_subplot(grid[k, 1])
        _draw_phase(zoom, ds, window)
        zoom.set_title("close-up of the last cycles (shaded):\nroll in front, excitation behind", fontsize=8)
        if k == n - 1:
            ax.set_xlabel("time [s]")
            zoom.set_xlabel("time [s]", fontsize=8)
        captions.append((label.split(":")[0] + ": " if n > 1 else "") + _excitation_text(ds))
    fig.suptitle(_wrap(title, 120), fontsize=10)
    _caption(fig, "; ".join(captions), 170)
    return fig


def roll_histories(datasets, labels, path, title):
    """Write :func:`roll_histories_figure` to ``path`` (PNG); returns the path."""
    return _save(roll_histories_figure(datasets, labels, title), path)


def roll_history_figure(ds):
    """One roll time history (:func:`shiproll.studies.roll.simulate_roll`) with its excitation.

    Parameters
    ----------
    ds : xarray.Dataset
        The result of :func:`shiproll.studies.roll.simulate_roll`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    inputs = _inputs(ds)
    name = inputs.get("ship", {}).get("name", "ship")
    heel = math.degrees(inputs.get("initial_heel", 0.0))
    kinds = [kind for kind, *_ in _excitation(ds)]
    what = " and ".join({"GM": "GM varying in waves (parametric roll)", "M": "a wave moment (beam seas)"}[k] for k in kinds)
    title = f"{name}: roll from {heel:.3g} deg heel, " + (what or "no excitation (free roll)")
    source = ds.attrs.get("delta_gm_source", "")
    if source.startswith("given"):
        title += f"; $\\delta GM$ set by hand ({source}), not from a hull"
    elif source:
        title += "; $\\delta GM$ from the hull on the wave"
    return roll_histories_figure([ds], ["roll"], title)


def roll_history(ds, path):
    """Write :func:`roll_history_figure` of ``ds`` to ``path`` (PNG); returns the path."""
    return _save(roll_history_figure(ds), path)


def response_curve_figure(ds):
    """Steady roll amplitude in regular beam waves, swept up and down, each orbit with its Floquet
    verdict (:func:`shiproll.studies.roll.response_curve`); unstable orbits and frequencies without a
    steady roll marked only where they occur. The sweep down is drawn over the sweep up in its own
    colour and marker, so that both show where they differ; where they agree everywhere the figure
    says so (one steady roll, no jump).

    Parameters
    ----------
    ds : xarray.Dataset
        The result of :func:`shiproll.studies.roll.response_curve`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, ax = _new((7.5, 5.0))
    handles = []
    unstable_seen = failed = False
    failures = []
    for sweep, marker, colour, size in (("up", "o", "k", 7), ("down", "s", "tab:orange", 3.5)):
        sub = ds.sel(sweep=sweep)
        amp = np.degrees(sub["amplitude"].values)
        radius = sub["spectral_radius"].values
        f = sub["frequency"].values
        found = np.isfinite(amp)
        stable = found & (radius < 1.0)
        unstable = found & ~(radius < 1.0)
        ax.plot(f[found], amp[found], "-" if sweep == "up" else "--", color=colour, lw=0.9)
        ax.plot(f[stable], amp[stable], marker, ms=size, mfc="none" if sweep == "up" else colour, mec=colour, ls="none")
        handles.append(Line2D([], [], color=colour, marker=marker, ms=size, mfc="none" if sweep == "up" else colour,
                              ls="-" if sweep == "up" else "--", lw=0.9, label=f"sweep {sweep}, stable orbit"))
        if unstable.any():
            ax.plot(f[unstable], amp[unstable], marker, ms=5, color="tab:red", ls="none")
            unstable_seen = True
        if "status" in sub:
            for fi, st in zip(f[~found], sub["status"].values[~found]):
                failures.append(f"{fi:.3f} rad/s ({sweep}): {st}")
            failed |= bool((~found).any())
    if unstable_seen:
        handles.append(Line2D([], [], color="tab:red", marker="o", ls="none", label=r"unstable orbit (Floquet $|\mu| > 1$)"))
    attrs = ds.attrs
    w4 = attrs.get("natural_frequency", math.nan)
    if np.isfinite(w4):
        ax.axvline(w4, color="0.5", ls=":", lw=1.0)
        handles.append(Line2D([], [], color="0.5", ls=":", label=r"roll natural frequency $\omega_4$ of the model's ship"))
    ax.set_xlabel(r"wave (forcing) frequency $\omega$ [rad/s]")
    ax.set_ylabel(r"steady roll amplitude max $|\phi|$ [deg]")
    what = []
    if np.isfinite(attrs.get("wave_amplitude", math.nan)):
        what.append(f"wave amplitude $A_w$ = {attrs['wave_amplitude']:.3g} m")
    if np.isfinite(attrs.get("damping_ratio", math.nan)):
        what.append(rf"linear damping ratio $\zeta$ = {attrs['damping_ratio']:.3g}")
    if attrs.get("quadratic_roll_damping", 0.0):
        what.append(f"quadratic damping {attrs['quadratic_roll_damping']:.3g} N m s$^2$")
    if np.isfinite(w4):
        what.append(rf"$\omega_4$ = {w4:.3f} rad/s")
    name = _inputs(ds).get("model_at_first_frequency", {}).get("ship", {}).get("name", "")
    ax.set_title(_wrap(mathtext((f"{name}: " if name else "") + "steady roll in regular beam waves, Floquet stability of "
                                "each orbit"), 95) + ("\n" + ", ".join(what) if what else ""), fontsize=9)
    ax.legend(handles=handles, fontsize=7.5, loc="upper left")
    ax.grid(alpha=0.3)
    notes = []
    both = np.degrees(ds["amplitude"].sel(sweep=["up", "down"]).values)
    if np.isfinite(both).all():
        gap = float(np.max(np.abs(both[0] - both[1])))
        if gap < max(0.01, 1e-3 * float(np.max(both))):
            notes.append(f"The sweeps up and down agree at every frequency (within {gap:.2g} deg): one steady roll, "
                         "no jump between two branches on this range.")
    if failed:
        notes.append("No steady roll at " + "; ".join(failures) + ".")
    _caption(fig, " ".join(notes))
    return fig


def response_curve(ds, path):
    """Write :func:`response_curve_figure` of ``ds`` to ``path`` (PNG); returns the path."""
    return _save(response_curve_figure(ds), path)


# --- U-tanks ----------------------------------------------------------------------------------

def _roll_axis_text(z_d: float, how: str) -> str:
    if not math.isfinite(z_d):
        return "roll-axis height not recorded"
    if z_d == 0:
        return f"roll axis at the duct centreline ($z_d$ = 0, {how})"
    where = "above" if z_d < 0 else "below"  # (no line break between a number and its unit)
    return f"roll axis {abs(z_d):.3f}\u00a0m {where} the duct centreline ($z_d$\u00a0=\u00a0{z_d:.3f}\u00a0m, {how})"


def tank_response_figure(ds):
    """Tank moment on the ship per unit prescribed roll (Ribeiro e Silva et al. 2011, eq. 10) and its
    phase (eq. 11), from :func:`shiproll.studies.tank.tank_response`; the roll-axis height used (the
    tank's ``duct_height_above_roll_axis``, through a_t4 = Q_t (h_r - z_d)) is stated.

    Parameters
    ----------
    ds : xarray.Dataset
        The result of :func:`shiproll.studies.tank.tank_response`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    tank = _inputs(ds).get("tank", {})
    z_d = float(tank.get("duct_height_above_roll_axis", math.nan))
    fig, (a1, a2) = _new((7.5, 6.5), 2, 1, sharex=True)
    w = ds["frequency"].values
    moment = ds["moment_ratio"].values
    scale, unit = moment_unit(moment, "/rad")
    a1.plot(w, moment / scale, "k-")
    wt = ds.attrs.get("natural_frequency", math.nan)
    a1.axvline(wt, color="0.5", ls=":", label=rf"tank natural frequency $\omega_t$ = {wt:.3f} rad/s")
    k = int(np.nanargmax(moment))
    a1.plot(w[k], moment[k] / scale, "kv", ms=5, label=f"peak {moment[k] / scale:.4g} {unit} at {w[k]:.3g} rad/s")
    a1.set_ylabel(rf"$|F_{{t4}}/\phi_0|$ [{unit}]")
    a1.legend(fontsize=8)
    a2.plot(w, ds["moment_phase"], "k-")
    a2.axvline(wt, color="0.5", ls=":")
    a2.set_ylabel(r"phase $\alpha$ against roll [deg]")
    a2.set_xlabel(r"roll frequency $\omega$ [rad/s]")
    for ax in (a1, a2):
        ax.grid(alpha=0.3)
    name = tank.get("name", "")
    a1.set_title("Tank moment on the ship per unit prescribed roll (Ribeiro e Silva et al. 2011, eqs. 10-11)\n"
                 + _wrap(mathtext(f"tank '{name}': " if name else "") + _roll_axis_text(z_d, "the tank as given"), 95),
                 fontsize=9)
    _caption(fig, r"The moment depends on the roll-axis height through $a_{\tau 4} = Q_t\,(h_r - z_d)$ (docs/theory.md "
                  "section 6): a comparison with measurements on a rig may use a roll-axis height calibrated to them instead.")
    return fig


def tank_response(ds, path):
    """Write :func:`tank_response_figure` of ``ds`` to ``path`` (PNG); returns the path."""
    return _save(tank_response_figure(ds), path)


SMALL_SHARE = 0.05  # a measured fluid moment below this share of the measured total: its phase is noise


def tank_validation_figure(ds):
    """Ribeiro e Silva et al. 2011, Fig. 7: fluid moment and phase, theory against the CEHIPAR
    measurements (:func:`shiproll.studies.model_tests.validate_tank`); the calibration amplitude and the
    roll-axis height calibrated to it stated, and the free-damping fits where present.

    Parameters
    ----------
    ds : xarray.Dataset
        The result of :func:`shiproll.studies.model_tests.validate_tank`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, (a1, a2) = _new((8.5, 8.0), 2, 1, sharex=True)
    xi = float(ds["decay_test_damping_ratio"]) if "decay_test_damping_ratio" in ds else float("nan")
    curve = ds["theory_curve_rao"].values
    scale, unit = moment_unit(np.r_[curve, ds["measured_fluid_rao"].values.ravel()], "/rad")
    z = float(ds.attrs["fitted_duct_height_above_roll_axis"])
    k = int(np.nanargmax(curve))
    wf = ds["frequency_fine"].values
    a1.plot(wf, curve / scale, "k-",
            label=rf"linear theory (Lloyd), $\xi_t$ = {xi:g} (decay test); peak {curve[k] / scale:.4g} {unit}")
    a2.plot(wf, ds["theory_curve_phase"], "k-")
    roles = ds["role"].values if "role" in ds.coords else [""] * ds.sizes["amplitude"]
    small = (ds["measured_fluid_share"].values < SMALL_SHARE if "measured_fluid_share" in ds
             else np.zeros((ds.sizes["amplitude"], ds.sizes["frequency"]), bool))
    w = ds["frequency"].values
    for i, (amp, marker) in enumerate(zip(ds["amplitude"].values, "osd^")):
        sub = ds.sel(amplitude=amp)
        line = a1.plot(w, sub["measured_fluid_rao"] / scale, marker, mfc="none",
                       label=f"measured {amp:g} deg" + (f" ({roles[i]})" if roles[i] else ""))[0]
        phase = sub["measured_fluid_phase"].values
        a2.plot(w[~small[i]], phase[~small[i]], marker, mfc="none", color=line.get_color())
        a2.plot(w[small[i]], phase[small[i]], marker, mfc="none", color=line.get_color(), alpha=0.35)
        if "free_damping_theory_curve_rao" in ds:
            a1.plot(wf, sub["free_damping_theory_curve_rao"] / scale, "--", lw=0.9, color=line.get_color(),
                    label=rf"theory, $\xi_t$ fitted {float(sub['fitted_damping_ratio']):.3f} ({amp:g} deg)")
    a1.set_ylabel(rf"fluid moment per unit roll $|F_{{t4}}/\phi_0|$ [{unit}]")
    a2.set_ylabel("phase against roll [deg]")
    a2.set_xlabel(r"roll frequency $\omega$, model scale [rad/s]")
    a1.legend(fontsize=7, loc="upper right")
    for ax in (a1, a2):
        ax.grid(alpha=0.3)
    notes = ["Fluid moment = total - empty tank - frozen fluid, per unit roll; theory: Ribeiro e Silva et al. eq. 10 "
             "(the tank moment on the ship).",
             "Theory and the measured fluid moment both use the " + _roll_axis_text(z, "calibrated to the measurements")
             + "; the paper gives no roll-axis height."]
    if "low_frequency_duct_height_above_roll_axis" in ds:
        notes.append(f"From the low-frequency points alone: roll axis {-float(ds['low_frequency_duct_height_above_roll_axis']):.3f} m "
                     "above the duct.")
    if "free_damping_duct_height_above_roll_axis" in ds:
        notes.append(rf"Dashed: $\xi_t$ fitted, with its own roll axis "
                     f"{-float(ds['free_damping_duct_height_above_roll_axis']):.3f} m above the duct (points shown with the "
                     "calibrated one).")
    if "peak_ratio" in ds:
        above = ", ".join(f"{100 * (1 / r - 1):.0f} % ({a:g} deg)" for a, r in zip(ds["amplitude"].values, ds["peak_ratio"].values))
        notes.append(f"The theory's peak is above the measured one by {above}: Lloyd's linear model with the decay "
                     r"test's $\xi_t$ damps the resonance too little; the duct's losses grow with the flow speed, so the "
                     "measured tank is more damped near resonance and at larger roll (docs/theory.md section 9).")
    if small.any():
        where = ds["frequency"].values[small.any(axis=0)]
        notes.append(f"Faded: the fluid moment below {100 * SMALL_SHARE:g} % of the measured total (from {where.min():g} "
                     "rad/s) is the small difference of large measured moments (total - empty - frozen fluid): a 1 % "
                     "error of the total is a fifth of it or more and can turn its phase by 10 deg or more, so these "
                     "phases do not test the theory.")
    if ds.attrs.get("identical_tables", "none") != "none":
        notes.append(f"Tables {ds.attrs['identical_tables']} print identical numbers.")
    title = "CEHIPAR U-tank against its measurements (Ribeiro e Silva et al. 2011, Fig. 7)"
    if "comparison" in ds.attrs:
        title += "\n" + _wrap(ds.attrs["comparison"], 100)
    a1.set_title(title, fontsize=9)
    _caption(fig, " ".join(notes))
    return fig


def tank_validation(ds, path):
    """Write :func:`tank_validation_figure` of ``ds`` to ``path`` (PNG); returns the path."""
    return _save(tank_validation_figure(ds), path)


def roll_rao_figure(ds):
    """Roll RAO in beam seas with and without the U-tank (:func:`shiproll.studies.tank.roll_rao`).

    Parameters
    ----------
    ds : xarray.Dataset
        The result of :func:`shiproll.studies.tank.roll_rao`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, ax = _new((7.5, 5.0))
    w = ds["frequency"].values
    ax.plot(w, ds["roll_rao_without_tank"], "k--", label="fluid frozen (no tank effect)")
    ax.plot(w, ds["roll_rao_with_tank"], "k-", label="with the U-tank")
    ax.plot(w, ds["tank_rao"], "-", color="tab:blue", lw=0.8, label=r"tank fluid angle $\tau$")
    ax.set_xlabel(r"wave frequency, beam seas $\omega$ [rad/s]")
    ax.set_ylabel("amplitude per unit wave slope [-]")
    ax.set_title(f"Roll RAO in beam seas: peak reduced by {ds.attrs['peak_roll_reduction']:.0f} % "
                 f"(tuning $\\omega_t/\\omega_4$ = {ds.attrs['tuning_ratio']:.2f}, "
                 f"fluid {100 * ds.attrs['fluid_mass_fraction']:.1f} % of displacement)", fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return fig


def roll_rao(ds, path):
    """Write :func:`roll_rao_figure` of ``ds`` to ``path`` (PNG); returns the path."""
    return _save(roll_rao_figure(ds), path)


def tank_tuning_figure(ds):
    """Peak roll-RAO reduction against tank tuning and fluid mass (:func:`shiproll.studies.tank.tuning_study`),
    with the tank's own design point (attrs ``design_tuning_ratio``, ``design_mass_ratio``) and the
    best point of the grid.

    Parameters
    ----------
    ds : xarray.Dataset
        The result of :func:`shiproll.studies.tank.tuning_study`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, ax = _new((7.8, 5.4))
    x, y = ds["mass_ratio"].values * 100, ds["tuning_ratio"].values
    values = ds["peak_roll_reduction"].values
    finite = values[np.isfinite(values)]
    levels = np.arange(np.floor(finite.min() / 5) * 5, np.ceil(finite.max() / 5) * 5 + 5, 5) if finite.size else 12
    cs = ax.contourf(x, y, values, levels=levels, cmap="viridis")
    ax.contour(x, y, values, levels=levels[::2] if np.ndim(levels) else 6, colors="k", linewidths=0.3, alpha=0.5)
    fig.colorbar(cs, ax=ax, label="reduction of the peak roll RAO [%]")
    if finite.size:
        i, j = np.unravel_index(np.nanargmax(values), values.shape)
        edges = [text for at, last, text in ((j, x.size - 1, "fluid mass"), (i, y.size - 1, "tuning"))
                 if at in (0, last) and last > 0]
        bound = (f"; on the grid's edge in {' and '.join(edges)}: a bound, the reduction may grow beyond it"
                 if edges else "")
        ax.plot(x[j], y[i], "D", ms=6, mfc="w", mec="k", mew=1.0, clip_on=False,
                label=f"best on this grid: {values[i, j]:.0f} % (tuning {y[i]:.2f}, {x[j]:.1f} %){bound}")
    if "design_tuning_ratio" in ds.attrs:
        td, md = ds.attrs["design_tuning_ratio"], 100 * ds.attrs["design_mass_ratio"]
        ax.plot(md, td, "*", ms=14, mfc="w", mec="k", mew=1.0,
                label=f"the tank as designed: tuning {td:.2f}, fluid {md:.1f} %")
    if np.isnan(values).any():
        ax.contourf(x, y, np.isnan(values).astype(float), levels=[0.5, 1.5], colors="none", hatches=["//"])
        ax.plot([], [], " ", label="hatched: no tank of this shape")
    ax.set_xlabel("tank fluid mass [% of displacement]")
    ax.set_ylabel(r"tank tuning $\omega_t/\omega_4$ (physical formula; $\omega_4$ fluid frozen)")
    ax.set_title("U-tank tuning study: linear ship + tank in regular beam seas,\nthe tank resized at each point "
                 "(duct height for the tuning, length for the mass)", fontsize=9)
    _legend_below(fig, *ax.get_legend_handles_labels())  # off the data
    return fig


def tank_tuning(ds, path):
    """Write :func:`tank_tuning_figure` of ``ds`` to ``path`` (PNG); returns the path."""
    return _save(tank_tuning_figure(ds), path)


def decay_analysis_figure(t, angle, ds, unit):
    """A decay record with its extrema, and the decrement fit (Ribeiro e Silva et al. 2011, Fig. 6).

    Parameters
    ----------
    t : numpy.ndarray
        Time [s] of the record.
    angle : numpy.ndarray
        The record [rad].
    ds : xarray.Dataset
        :func:`shiproll.studies.model_tests.analyse_decay` of the record.
    unit : {'deg', 'rad'}
        Angle unit of the axes.
    """
    scale = 1.0 if unit == "rad" else 180.0 / np.pi
    fig, (a1, a2) = _new((10.5, 4.2), 1, 2)
    a1.plot(t, angle * scale, "-", color="0.5", lw=0.6, label="record")
    a1.set_xlabel("time [s]")
    a1.set_ylabel(f"angle [{unit}]")
    a1.set_title("record, extrema (baseline added back) and baseline", fontsize=9)
    times = ds["extremum_time"].values
    a1.plot(times, (ds["extremum_value"].values + ds["baseline"].values) * scale, "r.", ms=4, label="extrema")
    a1.plot(times, ds["baseline"].values * scale, "b-", lw=0.8, label="baseline")
    a1.legend(fontsize=7)
    mean_amplitude = ds["mean_amplitude"].values
    a2.plot(mean_amplitude * scale, ds["decrement"].values * scale, "ko", mfc="none", label="half cycles")
    grid = np.linspace(0, mean_amplitude.max() * 1.05, 100)
    fit = float(ds["a1"]) * grid + float(ds["a2"]) * grid**2
    if "a3" in ds:
        fit = fit + float(ds["a3"]) * grid**3
    a2.plot(grid * scale, fit * scale, "k-", label="fit (eq. 15)")
    a2.legend(fontsize=7)
    # x: the recorded angle, a roll or a tank's fluid angle alike (eq. 13 is written for the tank's tau)
    a2.set_xlabel(rf"mean amplitude $x_m$ of the recorded angle $x$ [{unit}]")
    a2.set_ylabel(rf"decrement per half cycle $\delta x$ [{unit}]")
    title = f"p1 = {float(ds['p1']):.4g} 1/s, p2 = {float(ds['p2']):.4g} 1/rad"
    if "p3" in ds:
        title += f", p3 = {float(ds['p3']):.4g} s/rad$^2$"
    title += (f"\n$\\zeta_{{eq}}$ = {float(ds['equivalent_damping_ratio']):.3f} at {float(ds['amplitude']) * scale:.3g} {unit}; "
              f"$\\omega_d$ = {float(ds['damped_frequency']):.4g}, $\\omega_n$ = {float(ds['natural_frequency']):.4g} rad/s")
    a2.set_title(title, fontsize=9)
    for ax in (a1, a2):
        ax.grid(alpha=0.3)
    return fig


def decay_analysis(t, angle, ds, unit, path):
    """Write :func:`decay_analysis_figure` to ``path`` (PNG); returns the path."""
    return _save(decay_analysis_figure(t, angle, ds, unit), path)


# --- Hull -------------------------------------------------------------------------------------

def _wave_text(wave: dict | None) -> str:
    if not wave:
        return "in calm water"
    text = (f"on a wave {wave['length']:.4g} m long, {wave['height']:.3g} m high, crest {wave['crest_x']:.4g} m "
            "from the aft perpendicular")
    if wave.get("smith"):
        text += ", simplified Smith correction"
    return text


def gz_curve_figure(ds):
    """GZ against heel (:func:`shiproll.studies.hull.gz_curve`), in calm water or on the wave its
    ``inputs`` record; heels at which no balance was found (NaN, listed in attrs ``problems``) are
    marked and said.

    Parameters
    ----------
    ds : xarray.Dataset
        The result of :func:`shiproll.studies.hull.gz_curve`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    inputs = _inputs(ds)
    fig, ax = _new((7.5, 5.0))
    heel, gz = ds["heel"].values, ds["gz"].values
    failed = ~np.isfinite(gz)
    ax.plot(heel, gz, "k.-" if failed.any() else "k-", lw=1.3, ms=3, label="GZ")
    ax.axhline(0, color="0.6", lw=0.8)
    gm = ds.attrs["gm"]
    where = " on the wave" if inputs.get("wave") else ""
    ax.plot([0, math.degrees(1.0)], [0, gm], ":", color="0.5", label=f"GM{where} = {gm:.3f} m, drawn at 1 rad")
    if np.isfinite(ds.attrs.get("max_gz", math.nan)):
        ax.plot(ds.attrs["heel_at_max_gz"], ds.attrs["max_gz"], "k^", ms=5,
                label=f"max GZ {ds.attrs['max_gz']:.3f} m at {ds.attrs['heel_at_max_gz']:.0f} deg")
    avs = ds.attrs.get("angle_of_vanishing_stability", math.nan)
    if np.isfinite(avs):
        ax.plot(avs, 0.0, "ko", mfc="w", ms=5, label=f"vanishing stability {avs:.1f} deg")
    if failed.any():  # a heel without a balance: a dashed red line across the axes, and said in the legend
        for h in heel[failed]:
            ax.axvline(h, color="tab:red", ls="--", lw=0.9)
        ax.plot([], [], "--", color="tab:red", lw=0.9,
                label="no balance found (no GZ): " + ", ".join(f"{h:g}" for h in heel[failed][:8])
                      + (" ..." if failed.sum() > 8 else "") + " deg")
    ax.set_xlabel("heel [deg]")
    ax.set_ylabel("righting arm GZ [m]")
    balance = "sinkage and trim balanced at each heel" if inputs.get("free_trim") else "sinkage balanced at each heel, trim fixed"
    if not np.isfinite(avs):
        balance += "; no vanishing angle in the range"
    ax.set_title(_wrap(f"GZ {_wave_text(inputs.get('wave'))}", 95) + "\n" + balance, fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    problems = ds.attrs.get("problems", "none")
    if failed.any() or problems not in ("", "none"):
        count = int(failed.sum())
        _caption(fig, f"No balance was found at {count} heel{'s' if count != 1 else ''}, left out of the curve; "
                      f"the reasons: {problems}")
    return fig


def gz_curve(ds, path):
    """Write :func:`gz_curve_figure` of ``ds`` to ``path`` (PNG); returns the path."""
    return _save(gz_curve_figure(ds), path)


def gm_along_wave_figure(ds):
    """GM as a wave crest passes the ship (:func:`shiproll.studies.hull.gm_along_wave`).

    Parameters
    ----------
    ds : xarray.Dataset
        The result of :func:`shiproll.studies.hull.gm_along_wave`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    inputs = _inputs(ds)
    fig, ax = _new((7.5, 4.6))
    ax.plot(ds["crest_x"], ds["gm"], "k.-", label="GM, balanced in heave and pitch")
    ax.axhline(ds.attrs["gm_calm"], color="0.5", ls=":", label=f"calm water {ds.attrs['gm_calm']:.3f} m")
    ax.axhline(ds.attrs["gm_mean"], color="0.3", ls="--", lw=0.8, label=f"mean on the wave {ds.attrs['gm_mean']:.3f} m")
    ax.set_xlabel("wave crest position from the aft perpendicular [m]")
    ax.set_ylabel("GM [m]")
    wave = ""
    if "wave_length" in inputs:
        wave = f" {inputs['wave_length']:.4g} m long, {inputs['wave_height']:.3g} m high" + (
            " (simplified Smith correction)" if inputs.get("smith") else "")
    ax.set_title(f"GM along the passage of a wave{wave}\nfirst harmonic $\\delta GM$ = {ds.attrs['delta_gm']:.3f} m about the mean "
                 f"(half the range {ds.attrs['delta_gm_half_range']:.3f} m)", fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return fig


def gm_along_wave(ds, path):
    """Write :func:`gm_along_wave_figure` of ``ds`` to ``path`` (PNG); returns the path."""
    return _save(gm_along_wave_figure(ds), path)


def _loading_text(ds) -> str:
    """The loading a GZ curve (:func:`shiproll.studies.hull.gz_curve`) is of: displacement, draft, KG."""
    inputs = _inputs(ds)
    parts = []
    if np.isfinite(ds.attrs.get("displacement", math.nan)):
        parts.append(f"displacement {ds.attrs['displacement'] / 1000:.4g} t")
    if "draft" in inputs:
        parts.append(f"calm-water draft {inputs['draft']:.3f} m")
    if "kg" in inputs:
        parts.append(f"KG {inputs['kg']:.3f} m")
    return "loading: " + ", ".join(parts) if parts else ""


def gz_calm_crest_trough_figure(curves, labels, title):
    """GZ curves of one loading in calm water, on a crest and in a trough, one per Dataset; the
    loading (displacement, draft, KG) under the title."""
    fig, ax = _new((7.5, 5.0))
    for ds, label, style in zip(curves, labels, ("k-", "b--", "r-.", "g:")):
        ax.plot(ds["heel"], ds["gz"], style, label=f"{label} (GM {ds.attrs['gm']:.3f} m)")
    ax.axhline(0, color="0.6", lw=0.8)
    ax.set_xlabel("heel [deg]")
    ax.set_ylabel("righting arm GZ [m]")
    loading = _loading_text(curves[0])
    ax.set_title(_wrap(title, 95) + (f"\n{loading}" if loading else ""), fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return fig


def gz_calm_crest_trough(curves, labels, path, title):
    """Write :func:`gz_calm_crest_trough_figure` to ``path`` (PNG); returns the path."""
    return _save(gz_calm_crest_trough_figure(curves, labels, title), path)


def restoring_fit_figure(ds):
    """Exact hydrostatic restoring against the third-order polynomial along each axis in calm water,
    and, when the Dataset has them, the roll moment along roll in the wave with the crest and the
    trough at G (:func:`shiproll.studies.coefficients.model_against_exact`), with the largest misfit
    of each.

    Parameters
    ----------
    ds : xarray.Dataset
        The result of :func:`shiproll.studies.coefficients.model_against_exact`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    wave = "K_exact_crest" in ds
    fig, axes = _new((16.5 if wave else 12.5, 4.2), 1, 4 if wave else 3)

    def force_scale(values, force):
        f_scale, f_unit = (1e6, "MN") if np.nanmax(np.abs(values)) >= 1e7 else (1e3, "kN")
        return f_scale, f_unit + ("" if force == "Z" else " m")

    def misfit(exact, cubic):
        top = np.nanmax(np.abs(exact))
        return np.nanmax(np.abs(cubic - exact)) / top if top > 0 else math.nan

    for ax, (axis, force, scale, unit, name) in zip(axes, (
            ("z", "Z", 1.0, "m", "heave force Z along heave z"),
            ("phi", "K", 180 / np.pi, "deg", r"roll moment K along roll $\phi$"),
            ("theta", "M", 180 / np.pi, "deg", r"pitch moment M along pitch $\theta$"))):
        x = ds[f"{axis}_axis"].values * scale
        exact, cubic = ds[f"{force}_exact_along_{axis}"].values, ds[f"{force}_cubic_along_{axis}"].values
        f_scale, f_unit = force_scale(exact, force)
        ax.plot(x, exact / f_scale, "k-", label="exact (wetted hull)")
        ax.plot(x, cubic / f_scale, "r--", label="third-order polynomial")
        ax.set_title(f"calm water: {name}\nlargest misfit {100 * misfit(exact, cubic):.1f} % of max |{force}|", fontsize=9)
        symbol = {"z": "z", "phi": r"$\phi$", "theta": r"$\theta$"}[axis]
        ax.set_xlabel(f"{symbol} [{unit}]")
        ax.set_ylabel(f"{force} [{f_unit}]")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    title = "Restoring of the hull: exact against the third-order polynomial (Neves et al. 2007, the Neves-Rodríguez form)"
    if wave:
        ax = axes[3]
        x = ds["phi_axis"].values * 180 / np.pi
        f_scale, f_unit = force_scale(np.concatenate([ds.K_exact_crest.values, ds.K_exact_trough.values]), "K")
        errors = []
        for label, colour, where in (("crest", "tab:blue", r"crest at G ($\chi$ = 0)"),
                                     ("trough", "tab:orange", r"trough at G ($\chi$ = $\pi$)")):
            exact, cubic = ds[f"K_exact_{label}"].values, ds[f"K_cubic_{label}"].values
            ax.plot(x, exact / f_scale, "-", color=colour, label=f"exact, {where}")
            ax.plot(x, cubic / f_scale, "--", color=colour, label=f"polynomial, {where}")
            errors.append(f"{label} {100 * misfit(exact, cubic):.1f} %")
        ax.set_title(f"in the wave, A = {ds.attrs.get('wave_amplitude', math.nan):g} m, "
                     f"length {ds.attrs.get('wave_length', math.nan):g} m: K along $\\phi$\n"
                     f"largest misfit {', '.join(errors)} of max |K|", fontsize=9)
        ax.set_xlabel(r"$\phi$ [deg]")
        ax.set_ylabel(f"K [{f_unit}]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(title, fontsize=10)
    return fig


def restoring_fit(ds, path):
    """Write :func:`restoring_fit_figure` of ``ds`` to ``path`` (PNG); returns the path."""
    return _save(restoring_fit_figure(ds), path)


# --- the coupled model of Neves et al. (2007) ----------------------------------------------------

_STATE_COLOURS = {2: ("tab:red", "xx", "capsized"), 3: ("0.45", "..", "numerical failure")}
# the unstable area counts cells in (w_e/w4, A_w [m]): its unit is that of the product
AREA_UNIT = r"$\omega_e/\omega_4$ × m"
_RUN_COLOURS = ("k", "tab:blue", "tab:orange", "tab:green")
_RUN_STYLES = ("-", "--", "-.", ":")


def _ship_label(name: str) -> str:
    """The ship's name as its file gives it (the bundled ship's says that it is representative; a
    user's ship is called by its own name, nothing added)."""
    return str(name).strip() or "ship"


def _area_text(area, unbroken: bool = False) -> str:
    """'unstable area 0.07 (w_e/w4 x m)'; ``unbroken``: kept on one line by :func:`_wrap`. A map with
    no result at all (every cell failed) has none."""
    text = (f"unstable area {float(area):.3g} ({AREA_UNIT})" if math.isfinite(float(area))
            else "no unstable area: every cell failed")
    return text.replace(" ", "\u00a0") if unbroken else text


def _encounter_period(ds) -> float:
    """The run's encounter period [s]: from its attrs, else from w_e/w4 and w4 of its inputs, else
    a hundredth of the record (only to size the envelope's windows)."""
    inputs = _inputs(ds)
    we = ds.attrs.get("encounter_frequency", inputs.get("frequency_ratio", math.nan) * inputs.get("natural_frequency", math.nan))
    t = ds["time"].values
    return 2 * math.pi / we if np.isfinite(we) and we > 0 else (t[-1] - t[0]) / 100.0


def _envelope(t, values, window):
    """(window centres, lowest, highest) of ``values`` over successive windows of ``window`` s, the
    last one lengthened to the end of the record (a short last window would miss the extremes)."""
    count = max(int((t[-1] - t[0]) // window), 1)
    edges = t[0] + window * np.arange(count + 1.0)
    edges[-1] = t[-1]
    which = np.clip(np.searchsorted(edges, t, side="right") - 1, 0, count - 1)
    low = np.array([values[which == k].min() for k in range(count)])
    high = np.array([values[which == k].max() for k in range(count)])
    return 0.5 * (edges[:-1] + edges[1:]), low, high


def _run_text(ds, label) -> str:
    outcome = ds.attrs.get("state", "")
    amplitude = ds.attrs.get("roll_amplitude_deg", math.nan)
    steady = (", the roll decays" if outcome == "stable" else
              f", steady roll amplitude {amplitude:.3g} deg" if np.isfinite(amplitude) else "")
    text = f"{mathtext(label)}: {outcome}{steady}"
    event = ds.attrs.get("event_time", math.nan)
    if outcome == "capsized" and np.isfinite(event):
        text += f", capsized at t = {event:.0f} s (|roll| reached {ds.attrs.get('capsize_angle_deg', math.nan):.0f} deg)"
    return text


def coupled_time_series_figure(datasets, labels=None, title=None, subject="heave, roll and pitch in regular waves"):
    """Heave, roll, pitch and tank fluid angle of the coupled model against time (Neves et al.
    (2007) Figs. 5-6 in kind), several runs overlaid (e.g. with and without tank): on the left the
    whole record as its envelope (lowest and highest value over each two encounter periods, so that
    a long record of fast oscillations does not fill the axes), on the right the last six encounter
    periods as they are; one legend for all panels, one entry per run with its outcome.

    Parameters
    ----------
    datasets : xarray.Dataset or sequence of xarray.Dataset
        Results of :func:`shiproll.studies.coupled.simulate`; the tank panel is drawn only when a
        run has a tank.
    labels : sequence of str or None
        One legend entry per run; default its tank.
    title : str or None
        Default: the ship, ``subject``, the wave and the paper's figure.
    subject : str
        What the runs compare, in the default title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    runs = [datasets] if hasattr(datasets, "data_vars") else list(datasets)
    first = _inputs(runs[0])
    with_tank = [_inputs(ds).get("tank", "none") != "none" for ds in runs]
    if labels is None:
        labels = ["no tank" if not tank else f"with tank {_inputs(ds)['tank']}" for ds, tank in zip(runs, with_tank)]
    panels = [("heave", 1.0, "heave, up [m]"), ("roll", 180 / np.pi, "roll, port up [deg]"),
              ("pitch", 180 / np.pi, "pitch, bow down [deg]")]
    if any(with_tank):
        panels.append(("tank", 180 / np.pi, "tank fluid angle [deg]"))
    fig = plt.figure(figsize=(11.5, 2.1 * len(panels) + 1.6), layout="constrained")
    grid = fig.add_gridspec(len(panels), 2, width_ratios=[2.3, 1])
    whole = [fig.add_subplot(grid[0, 0])]
    whole += [fig.add_subplot(grid[k, 0], sharex=whole[0]) for k in range(1, len(panels))]
    close = [fig.add_subplot(grid[0, 1])]
    close += [fig.add_subplot(grid[k, 1], sharex=close[0]) for k in range(1, len(panels))]
    period = _encounter_period(runs[0])
    end = max(float(ds["time"].values[-1]) for ds in runs)
    handles = []
    for k, (ds, label, tank) in enumerate(zip(runs, labels, with_tank)):
        colour, style = _RUN_COLOURS[k % len(_RUN_COLOURS)], _RUN_STYLES[k % len(_RUN_STYLES)]
        t = ds["time"].values
        recent = t >= end - 6 * period
        for ax, zoom, (name, scale, _) in zip(whole, close, panels):
            if name == "tank" and not tank:
                continue
            values = ds[name].values * scale
            centres, low, high = _envelope(t, values, 2 * _encounter_period(ds))
            ax.fill_between(centres, low, high, color=colour, alpha=0.12, lw=0)
            ax.plot(centres, low, style, color=colour, lw=0.9)
            ax.plot(centres, high, style, color=colour, lw=0.9)
            zoom.plot(t[recent], values[recent], style, color=colour, lw=1.0)
        handles.append(Line2D([], [], color=colour, ls=style, lw=1.2, label=_run_text(ds, label)))
    for ax, zoom, (_, _, ylabel) in zip(whole, close, panels):
        ax.set_ylabel(ylabel, fontsize=8)
        for a in (ax, zoom):
            a.grid(alpha=0.3)
            a.tick_params(labelsize=7.5)
        ax.axvspan(end - 6 * period, end, color="0.9", lw=0, zorder=0)
    for a in whole[:-1] + close[:-1]:
        a.tick_params(labelbottom=False)
    whole[0].set_title("the whole record: envelope over each two encounter periods (shaded: the close-up)", fontsize=8.5)
    close[0].set_title("close-up: the last six encounter periods", fontsize=8.5)
    whole[-1].set_xlabel("time [s]")
    close[-1].set_xlabel("time [s]", fontsize=8)
    _legend_below(fig, handles, fontsize=8)
    if title is None:
        ship = _ship_label(first.get("ship", "ship"))
        title = (f"{ship}: {subject}, Fn {first.get('froude_number', math.nan):.2f} {_seas(first)}, "
                 f"$\\omega_e/\\omega_4$ = {first.get('frequency_ratio', math.nan):.3g}, "
                 f"$A_w$ = {first.get('wave_amplitude', math.nan):.3g} m, from "
                 f"{_settings_of(runs[0]).get('initial_heel_deg', math.nan):.3g} deg heel "
                 "(Neves et al. (2007) Figs. 5-6 in kind)")
        papers = [_inputs(ds).get("restoring") == "neves-rodriguez" for ds in runs]
        if any(papers):
            title += ("; the paper's third-order (Neves-Rodriguez) restoring" if all(papers) else
                      "; " + ", ".join(label for label, paper in zip(labels or [], papers) if paper)
                      + ": the paper's third-order (Neves-Rodriguez) restoring")
    fig.suptitle(_wrap(mathtext(title), 120), fontsize=9.5)
    return fig


def coupled_time_series(datasets, path, labels=None, title=None, subject="heave, roll and pitch in regular waves"):
    """Write :func:`coupled_time_series_figure` to ``path`` (PNG); returns the path."""
    return _save(coupled_time_series_figure(datasets, labels, title, subject), path)


def _settings_of(ds) -> dict:
    try:
        return json.loads(ds.attrs.get("solver_settings", "{}"))
    except (TypeError, ValueError):
        return {}


def _map_axes(ax):
    ax.set_xlabel(r"encounter to roll natural frequency ratio $\omega_e/\omega_4$")
    ax.set_ylabel("wave amplitude $A_w$ [m]")
    ax.grid(alpha=0.25)


def cell_edges(centres) -> np.ndarray:
    """The edges of the cells around grid points ``centres`` (sorted): midway between neighbours,
    half a spacing beyond the first and the last (as ``pcolormesh(shading="nearest")`` draws them)."""
    c = np.asarray(centres, dtype=float)
    if c.size == 1:
        half = 0.5 * (abs(c[0]) or 1.0) * 0.1
        return np.array([c[0] - half, c[0] + half])
    middle = 0.5 * (c[1:] + c[:-1])
    return np.concatenate([[c[0] - (middle[0] - c[0])], middle, [c[-1] + (c[-1] - middle[-1])]])


def cell_outlines(x, y, mask) -> list[np.ndarray]:
    """The outlines of the cells where ``mask`` (shape (y, x)) is true, along the cell edges of
    :func:`cell_edges`: closed loops of (x, y) vertices (the first repeated last), counter-clockwise
    around the marked cells (clockwise around holes), closed along the grid's edge where the marked
    cells reach it."""
    mask = np.asarray(mask, dtype=bool)
    ny, nx = mask.shape
    padded = np.pad(mask, 1)
    outgoing = {}  # lattice vertex (row, column) -> the boundary edges leaving it, marked cells on the left
    for i, j in zip(*np.nonzero(mask)):
        p, q = i + 1, j + 1
        for neighbour, start, stop in (((p - 1, q), (i, j), (i, j + 1)), ((p, q + 1), (i, j + 1), (i + 1, j + 1)),
                                       ((p + 1, q), (i + 1, j + 1), (i + 1, j)), ((p, q - 1), (i + 1, j), (i, j))):
            if not padded[neighbour]:
                outgoing.setdefault(start, []).append(stop)
    xe, ye = cell_edges(x), cell_edges(y)
    loops = []
    while outgoing:
        start = next(iter(outgoing))
        vertices, here = [start], start
        while True:  # every vertex has as many edges in as out: the walk comes back to its start
            ahead = outgoing[here].pop()
            if not outgoing[here]:
                del outgoing[here]
            vertices.append(ahead)
            here = ahead
            if here == start:
                break
        points = np.array([(xe[j], ye[i]) for i, j in vertices])
        before, after = points[1:-1] - points[:-2], points[2:] - points[1:-1]
        turns = before[:, 0] * after[:, 1] - before[:, 1] * after[:, 0] != 0  # drop the middles of straight runs
        loops.append(points[np.r_[True, turns, True]])
    return loops


def _unstable(state) -> np.ndarray:
    """The cells counted in the unstable area: unstable or capsized (a failed cell, no result, in neither)."""
    state = np.asarray(state)
    return (state == 1) | (state == 2)


def _draw_outlines(ax, ds, state, colour, lw, ls="-") -> bool:
    """The outlines of the unstable and capsized cells of one map (those of its unstable area), drawn
    along the cell edges; False if the map has none."""
    x, y = ds["frequency_ratio"].values, ds["wave_amplitude"].values
    loops = cell_outlines(x, y, _unstable(state))
    for loop in loops:
        ax.plot(loop[:, 0], loop[:, 1], ls, color=colour, lw=lw, gid="stability boundary")
    return bool(loops)


def map_value_range(datasets) -> tuple[float, float]:
    """One colour range for several limits-of-stability maps (with and without a tank, say), so
    that the same colour means the same value on each: the steady roll amplitude [deg] from 0 to
    the largest of all, or the largest Floquet multiplier over the range of all (1 inside it)."""
    floquet = any("largest_multiplier" in ds for ds in datasets)
    values = np.concatenate([(ds["largest_multiplier"].values if floquet else np.degrees(ds["roll_amplitude"].values)).ravel()
                             for ds in datasets])
    finite = values[np.isfinite(values)]
    if floquet:
        low, high = (float(finite.min()), float(finite.max())) if finite.size else (0.9, 1.1)
        return min(low, 1.0 - 1e-3), max(high, 1.0 + 1e-3)
    return 0.0, max(float(finite.max()) if finite.size else 0.0, 1.0)


def stability_map_figure(ds, value_range=None):
    """Limits of stability over (w_e/w4, A_w) (Neves et al. (2007) Figs. 7-11 in kind) from
    :func:`shiproll.studies.coupled.stability_map`: the steady roll amplitude in colour (time
    domain) or the largest Floquet multiplier (``method = "floquet"``), the outline of the unstable
    and capsized cells in black along the cell edges, capsized and failed points hatched, the points
    whose motion left the restoring's fit box marked; a map without an unstable cell says so.

    Parameters
    ----------
    ds : xarray.Dataset
        The result of :func:`shiproll.studies.coupled.stability_map`.
    value_range : (float, float) or None
        The colour scale's (lowest, highest), shared by maps to be compared (:func:`map_value_range`);
        default this map's own range.

    Returns
    -------
    matplotlib.figure.Figure
    """
    inputs, settings = _inputs(ds), _settings_of(ds)
    x, y = ds["frequency_ratio"].values, ds["wave_amplitude"].values
    state = ds["state"].values
    fig, ax = _new((8.2, 5.8))
    floquet = "largest_multiplier" in ds
    if floquet:
        values, label = ds["largest_multiplier"].values, "largest Floquet multiplier modulus [-] (> 1 unstable)"
    else:
        values, label = np.degrees(ds["roll_amplitude"].values), "steady roll amplitude [deg]"
    low, high = value_range if value_range is not None else map_value_range([ds])
    if np.isfinite(values).any():
        mesh = ax.pcolormesh(x, y, np.ma.masked_invalid(values), shading="nearest", cmap="viridis", vmin=low, vmax=high)
        fig.colorbar(mesh, ax=ax, label=label)
    handles = []
    if x.size > 1 and y.size > 1 and _draw_outlines(ax, ds, state, "k", 1.6):
        handles.append(Line2D([], [], color="k", lw=1.6, label="stability boundary: unstable or capsized cells inside"))
    for code, (colour, hatch, what) in _STATE_COLOURS.items():
        where = state == code
        if where.any():
            if x.size > 1 and y.size > 1:
                ax.contourf(x, y, where.astype(float), levels=[0.5, 1.5], colors="none", hatches=[hatch])
            ax.plot(np.broadcast_to(x, state.shape)[where], np.broadcast_to(y[:, None], state.shape)[where], "s",
                    mfc="none", mec=colour, ms=5, ls="none")
            handles.append(Line2D([], [], marker="s", mfc="none", mec=colour, ls="none",
                                  label=f"{what}: {int(where.sum())} of {state.size} points"))
    if "outside_fit_box" in ds and (ds["outside_fit_box"].values == 1).any():
        outside = ds["outside_fit_box"].values == 1
        ax.plot(np.broadcast_to(x, state.shape)[outside], np.broadcast_to(y[:, None], state.shape)[outside], ".",
                color="w", mec="0.3", mew=0.4, ms=4, ls="none")
        handles.append(Line2D([], [], marker=".", color="w", mec="0.3", mew=0.4, ms=6, ls="none",
                              label=f"motion outside the restoring's fit box (polynomial extrapolated): "
                                    f"{int(outside.sum())} of {state.size} points"))
    if not _unstable(state).any():
        died = "point" if not (state == 3).any() else "point with a result"
        ax.text(0.5, 0.5, f"no unstable cell on this {x.size} x {y.size} grid:\na disturbed roll dies out at every {died}",
                transform=ax.transAxes, ha="center", va="center", fontsize=10,
                bbox={"boxstyle": "round", "facecolor": "w", "alpha": 0.85, "edgecolor": "0.6"})
    _map_axes(ax)
    if handles:  # below the map: at the top left it would cover the largest wave amplitudes
        _legend_below(fig, handles)
    tank = inputs.get("tank", "none")
    ship = _ship_label(inputs.get("ship", "ship"))
    how = "Floquet onset, upright heave-pitch response" if floquet else (
        f"time domain from {settings.get('initial_heel_deg', math.nan):.3g} deg heel, "
        f"{settings.get('periods', '?')} encounter periods")
    ax.set_title(_wrap(mathtext(f"Limits of stability (Neves et al. (2007) Figs. 7-11 in kind): {ship}, "
                                f"{'no tank' if tank == 'none' else 'tank ' + str(tank)}, "
                                f"Fn {inputs.get('froude_number', math.nan):.2f} {_seas(inputs)}; {how}; "
                                f"{_restoring_text(inputs)}")
                       + _area_text(ds.attrs.get("unstable_area", math.nan), unbroken=True), 95), fontsize=8.5)
    return fig


def _restoring_text(inputs: dict) -> str:
    """What a coupled result's restoring was, for its title: the paper's polynomial said so plainly."""
    restoring = inputs.get("restoring", "exact")
    if restoring == "neves-rodriguez":
        return "the paper's third-order (Neves-Rodriguez) restoring; "
    return "" if restoring in ("exact", "mathieu") else f"{restoring} restoring; "


def stability_map(ds, path, value_range=None):
    """Write :func:`stability_map_figure` of ``ds`` to ``path`` (PNG); returns the path."""
    return _save(stability_map_figure(ds, value_range), path)


def stability_boundaries_figure(ds):
    """The stability boundaries (unstable and capsized cells) of one set of maps on one axes (Neves et al. (2007)
    Figs. 7-11 in kind), from :func:`shiproll.studies.neves2007.map_set`, each the outline of its
    unstable cells along the cell edges; each map's unstable area in the legend, the tuning
    convention in the caption.

    Parameters
    ----------
    ds : xarray.Dataset
        The result of :func:`shiproll.studies.neves2007.map_set`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    parameter = ds.attrs["parameter"]
    fig, ax = _new((8.2, 6.0))
    colours = plt.cm.plasma(np.linspace(0.0, 0.85, ds[parameter].size))
    handles = []
    names = {"froude_number": "Fn {:.2f}", "tuning_ratio": r"$\omega_t/\omega_4$ = {:.2f}", "mass_ratio": "fluid {:.0%}"}
    x, y = ds["frequency_ratio"].values, ds["wave_amplitude"].values
    for i, value in enumerate(ds[parameter].values):
        one = ds.isel({parameter: i})
        style = _RUN_STYLES[i % len(_RUN_STYLES)]  # outlines on the same cell edges stay apart by their dashes
        drawn = x.size > 1 and y.size > 1 and _draw_outlines(ax, one, one["state"].values, colours[i], 1.5, style)
        text = names[parameter].format(value) + ": " + _area_text(one["unstable_area"])
        handles.append(Line2D([], [], color=colours[i], lw=1.5, ls=style if drawn else ":",
                              label=text + ("" if drawn else " (no unstable cell on this grid)")))
    xe, ye = cell_edges(x), cell_edges(y)
    ax.set_xlim(xe[0], xe[-1])
    ax.set_ylim(ye[0], ye[-1])
    _map_axes(ax)
    _legend_below(fig, handles, note=mathtext(f"tank tuning convention: {ds.attrs.get('tuning_convention', '')}"),
                  width=120)  # off the boundaries
    inputs = _inputs(ds)
    ax.set_title(_wrap(mathtext(f"{ds.attrs.get('figure', 'Limits of stability')}: {_ship_label(inputs.get('ship', 'ship'))}, "
                                f"{ds.attrs.get('tank', '')}; fixed {ds.attrs.get('fixed', 'none')}; unstable (or capsized) "
                                "inside each line"), 95), fontsize=8.5)
    return fig


def stability_boundaries(ds, path):
    """Write :func:`stability_boundaries_figure` of ``ds`` to ``path`` (PNG); returns the path."""
    return _save(stability_boundaries_figure(ds), path)


def quasi_static_gm_figure(ds):
    """Why the ship rolls where it does (:func:`shiproll.studies.neves2007.quasi_static_gm`): the
    quasi-static h = dGM/GM of the hull on the wave met at each w_e and the dynamic one along the
    coupled model's upright heave-pitch response, against the damped Mathieu threshold (Conceição &
    Neves eq. 7), and the upright heave and pitch amplitudes.

    Parameters
    ----------
    ds : xarray.Dataset
        The result of :func:`shiproll.studies.neves2007.quasi_static_gm`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    x = ds["frequency_ratio"].values
    fig, (top, bottom) = _new((8.2, 7.0), 2, 1, sharex=True)
    top.plot(x, ds["gm_ratio"].values, "k.-", label=r"$h = \delta GM/GM$ of the hull on the wave met (quasi-static)")
    if "dynamic_gm_ratio" in ds:
        top.plot(x, ds["dynamic_gm_ratio"].values, "m.-",
                 label="h along the coupled model's upright heave-pitch response (dynamic)")
    top.plot(x, ds["h_critical"].values, "r--", label=f"damped Mathieu threshold, $\\zeta$ = {ds.attrs['damping_ratio']:.3f}")
    top.set_ylabel(r"$h = \delta GM/GM$ [-]")
    top.legend(fontsize=7.5)
    top.grid(alpha=0.3)
    bottom.plot(x, ds["heave_amplitude"].values, "b.-", label="heave amplitude [m]")
    bottom.plot(x, np.degrees(ds["pitch_amplitude"].values), "g.-", label="pitch amplitude [deg]")
    bottom.set_ylabel("upright response (coupled model)")
    bottom.set_xlabel(r"encounter to roll natural frequency ratio $\omega_e/\omega_4$")
    bottom.legend(fontsize=7.5)
    bottom.grid(alpha=0.3)
    inputs = _inputs(ds)
    fig.suptitle(_wrap(f"{_ship_label(inputs.get('ship', 'ship'))}: GM variation met along the frequency axis of "
                       f"Neves et al. (2007) Figs. 7-11, Fn {ds.attrs['froude_number']:.2f} head seas, "
                       f"$A_w$ = {ds.attrs['wave_amplitude']:.3g} m", 110), fontsize=9)
    _caption(fig, mathtext(ds.attrs.get("note", "")), 120)
    return fig


def quasi_static_gm(ds, path):
    """Write :func:`quasi_static_gm_figure` of ``ds`` to ``path`` (PNG); returns the path."""
    return _save(quasi_static_gm_figure(ds), path)


def damping_against_amplitude_figure(ds):
    """Roll damping components of the simplified Ikeda method against the roll amplitude, and the
    equivalent linear damping ratio (:func:`shiproll.studies.damping.damping_against_amplitude`).

    Parameters
    ----------
    ds : xarray.Dataset
        The result of :func:`shiproll.studies.damping.damping_against_amplitude`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, (ax, ax_ratio) = _new((7.5, 6.4), 2, 1, sharex=True)
    amplitude = ds["roll_amplitude"]
    parts = [("friction", "friction"), ("wave", "wave"), ("eddy", "eddy"), ("bilge_keel", "bilge keels")]
    bottom = np.zeros(amplitude.size)
    for (name, label), colour in zip(parts, ("#92c5de", "#4393c3", "#f4a582", "#d6604d")):
        values = ds[name].values
        ax.fill_between(amplitude, bottom, bottom + values, color=colour, alpha=0.8, lw=0, label=label)
        bottom = bottom + values
    ax.plot(amplitude, ds["b44_hat"], "k-", lw=1.2, label=r"total $\hat B_{44}$")
    ax.set_ylabel(r"$\hat B_{44} = B_{44} / (\rho \nabla B^2) \, \sqrt{B / 2g}$")
    ax.legend(fontsize=8, loc="upper left")
    ax.grid(alpha=0.3)
    ax_ratio.plot(amplitude, ds["damping_ratio"], "k.-")
    ax_ratio.set_xlabel(r"roll amplitude $\phi_a$ [deg]")
    ax_ratio.set_ylabel(r"damping ratio $\zeta$ [-]")
    ax_ratio.grid(alpha=0.3)
    outside = json.loads(ds.attrs.get("outside_ranges", "[]"))
    ax.set_title(_wrap(f"Roll damping from the hull, simplified Ikeda method, zero speed, at "
                       f"$\\omega$ = {float(ds['omega']):.3g} rad/s ($\\hat\\omega$ = {float(ds['omega_hat']):.3g})"),
                 fontsize=9)
    _caption(fig, "inside the method's ranges" if not outside else
             f"outside the method's ranges in {', '.join(outside)}: the fit is extrapolated")
    return fig


def damping_against_amplitude(ds, path):
    """Write :func:`damping_against_amplitude_figure` of ``ds`` to ``path`` (PNG); returns the path."""
    return _save(damping_against_amplitude_figure(ds), path)


def sgisc_level1_against_kg_figure(ds, loading_kg=None, level2=None):
    """The IMO parametric-roll checks against KG: Level 1 (:func:`shiproll.studies.sgisc.level1_against_kg`),
    dGM1/GM on each route against R_PR with the KG at which the loading becomes vulnerable; and, if
    ``level2`` is given (:func:`shiproll.studies.sgisc_level2.level2_against_kg`), C1 and C2 against
    their limits below it. The loading's own KG is marked if given.

    Parameters
    ----------
    ds : xarray.Dataset
        The Level 1 sweep.
    loading_kg : float or None
        The loading's KG [m], marked.
    level2 : xarray.Dataset or None
        The Level 2 sweep over KG.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = _new((7.5, 5.0 if level2 is None else 8.5), nrows=1 if level2 is None else 2)
    ax = axes if level2 is None else axes[0]
    kg = ds["kg"].values
    for route, style in (("simplified", "k.-"), ("alternative", "b.-")):
        ratio = ds["ratio"].sel(route=route).values
        if not np.isfinite(ratio).any():
            continue
        ax.plot(kg, ratio, style, label=rf"$\delta GM_1/GM$, {route} route")
        critical = ds.attrs.get(f"critical_kg_{route}", math.nan)
        if math.isfinite(critical):
            ax.axvline(critical, color=style[0], lw=0.9, ls=":",
                       label=f"{route} route: vulnerable above KG = {critical:.3f} m")
    r_pr = ds["r_pr"].sel(route="simplified").values
    ax.plot(kg, r_pr, "r--", label=r"$R_{PR}$ (limit)")
    if loading_kg is not None:
        ax.axvline(loading_kg, color="0.4", lw=1.2, label=f"the loading's KG = {loading_kg:.3f} m")
    ax.set_xlabel("KG, height of G above the baseline [m]")
    ax.set_ylabel(r"Level 1: $\delta GM_1/GM$ [-]")
    drawn = np.concatenate([ds["ratio"].values.ravel(), r_pr.ravel()])
    drawn = drawn[np.isfinite(drawn)]
    ax.set_ylim(0, 1.08 * float(drawn.max()) if drawn.size and drawn.max() > 0 else 1.0)  # every curve inside
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    what = "Level 1" if level2 is None else "Levels 1 and 2"
    ax.set_title(_wrap(f"IMO second-generation criteria, parametric roll {what} against KG: "
                       f"{json.loads(ds.attrs.get('inputs', '{}')).get('hull', 'hull')}", 90), fontsize=9)
    if level2 is not None:
        ax2 = axes[1]
        k2 = level2["kg"].values
        ax2.plot(k2, level2["c1"].values, "k.-", label="C1 (GM on the 16 wave cases)")
        ax2.plot(k2, level2["c2"].values, "b.-", label="C2 (roll in the effective wave > 25 deg)")
        # undetermined cases: C1 and C2 known only between the curve and its upper bound
        for name, colour in (("c1", "k"), ("c2", "b")):
            upper = level2[f"{name}_upper"].values
            if np.any(upper > level2[name].values):
                ax2.fill_between(k2, level2[name].values, upper, color=colour, alpha=0.15, lw=0,
                                 label=f"{name.upper()} with its undetermined cases (could be up to)")
        ax2.axhline(level2.attrs["r_pr1"], color="k", ls="--", lw=0.8, label=f"$R_{{PR1}}$ = {level2.attrs['r_pr1']:g}")
        ax2.axhline(level2.attrs["r_pr2"], color="b", ls="--", lw=0.8, label=f"$R_{{PR2}}$ = {level2.attrs['r_pr2']:g}")
        vulnerable = level2["vulnerable"].values == 1
        if vulnerable.any():
            ax2.plot(k2[vulnerable], np.zeros(vulnerable.sum()), "rv", ms=8, label="vulnerable at Level 2 (C1 and C2 above)")
        undetermined = level2["vulnerable"].values == -1
        if undetermined.any():
            ax2.plot(k2[undetermined], np.zeros(undetermined.sum()), "o", mfc="none", mec="r", ms=8,
                     label="undetermined at Level 2 (the failed cases decide)")
        if loading_kg is not None:
            ax2.axvline(loading_kg, color="0.4", lw=1.2)
        ax2.set_xlabel("KG, height of G above the baseline [m]")
        ax2.set_ylabel("Level 2: C1, C2 [-]")
        ax2.set_ylim(-0.05, 1.05)
        ax2.grid(alpha=0.3)
        ax2.legend(fontsize=8)
    _caption(fig, "Constants as quoted by secondary sources (shiproll/data/sgisc_parametric_roll.toml), not checked "
                  "against the text of MSC.1/Circ.1627; C2 over the 16 wave cases taken as sea states, not the "
                  "circular's scatter table. Level 1: above the line of a route the loading is vulnerable. Level 2: "
                  "vulnerable where both C1 > R_PR1 and C2 > R_PR2; a shaded band is a C1 or C2 with undetermined "
                  "cases (a failed balance or roll run), known only within it.", 120)
    return fig


def sgisc_level1_against_kg(ds, path, loading_kg=None, level2=None):
    """Write :func:`sgisc_level1_against_kg_figure` of ``ds`` (and ``level2``) to ``path`` (PNG); returns the path."""
    return _save(sgisc_level1_against_kg_figure(ds, loading_kg, level2), path)


def design_trade_off_figure(ds):
    """The tank design search's trade-off (``shiproll.studies.design.design_search``): the risk
    measure (unstable area [m] or largest growth rate [1/s]) of every design evaluated against its fluid mass [t] (grey, feasible ones only),
    the trade-off front (the smallest objective with at most that fluid mass) as a line, the
    no-tank level dashed, the best design marked and the deadweight limit dotted.

    Parameters
    ----------
    ds : xarray.Dataset
        The result of ``design_search``.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, ax = _new((7.4, 4.8))
    units = ds["objective"].attrs.get("units", "m")
    shown_units = AREA_UNIT if units == "m" else units  # an unstable area is in (w_e/w4) x m
    probability = units == "1"  # the irregular seas' weighted exceedance probability
    objective = ds["objective"].values
    shown = (ds["status"].values == 0) & np.isfinite(objective)
    tonnes = ds["fluid_mass"].values / 1000.0
    left_out = ds.sizes["design"] - int(shown.sum())
    reasons = [text for code, text in ((1, "do not fit the ship"), (2, "are over the deadweight limit"))
               if (ds["status"].values == code).any()]
    if ((ds["status"].values == 0) & ~np.isfinite(objective)).any():
        reasons.append("have no finite objective")
    ax.plot(tonnes[shown], objective[shown], "o", color="0.45", mec="w", mew=0.6, ms=5, ls="none", zorder=5,
            label=f"designs evaluated: {int(shown.sum())} shown" + (
                f", {left_out} not shown (they {' or '.join(reasons)})" if left_out else ""))
    ax.plot(ds["front_fluid_mass"].values / 1000.0, ds["front_objective"].values, "-", color="C0", lw=1.8,
            drawstyle="steps-post", label="trade-off front: least objective with at most this fluid mass")
    ax.axhline(float(ds["no_tank_objective"]), color="k", ls="--", lw=1.2,
               label=f"no tank: {float(ds['no_tank_objective']):.3g} {shown_units}")
    limit = float(ds["max_mass_ratio"]) * float(ds["displacement"]) / 1000.0
    ax.axvline(limit, color="0.3", ls=":", lw=1.2, label=f"deadweight limit {limit:.3g} t")
    if "best_design" in ds:  # an open star around the best design's point, which stays visible inside it
        ax.plot(float(ds["best_fluid_mass"]) / 1000.0, float(ds["best_objective"]), "*", mfc="none", mec="C3", mew=1.4,
                ms=17, ls="none", zorder=4,
                label=rf"best (ringed): $\omega_t/\omega_4$ {float(ds['best_tuning_ratio']):.3g}, "
                      rf"{100 * float(ds['best_mass_ratio']):.3g} % mass, $\eta_t$ {float(ds['best_damping_ratio']):.3g}")
    what = ds.attrs.get("objective", "objective").replace("_", " ")
    ax.set_xlabel("tank fluid mass [t]")
    ax.set_ylabel(f"{what} over the speeds [{shown_units}]")
    values = np.append(objective[shown], float(ds["no_tank_objective"]))
    finite = values[np.isfinite(values)]
    if units == "m" or probability:  # an area or a probability: from 0, with room above the no-tank level for the legend
        top = float(finite.max()) if finite.size else 0.0
        top = 1.6 * top if top > 0 else 1.0
        ax.set_ylim(-0.03 * top if probability else 0.0, top)  # a probability of 0 (a tank that clears it) stays in view
    elif finite.size:  # a growth rate, of either sign: the legend's room above the largest
        low, high = float(finite.min()), float(finite.max())
        span = high - low if high > low else max(abs(high), 1e-3)
        ax.set_ylim(low - 0.1 * span, high + 0.8 * span)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7.5, loc="upper right")
    speeds = ", ".join(f"{v:g}" for v in ds["froude_number"].values)
    kind = "irregular seas" if probability else f"{ds.attrs.get('method', '')} maps"
    ax.set_title(_wrap(f"Tank design search ({kind}): {what} against fluid mass, Fn {speeds}", 90),
                 fontsize=9)
    measure = ("the unstable area of the limits-of-stability maps" if units == "m" else
               "the probability that the roll exceeds the threshold within the exposure, weighted over the sea states"
               if probability else
               r"the largest Floquet growth rate $\omega_e \ln|\mu| / 2\pi$ over the cells of its onset maps (negative: every "
               "cell stable, a disturbed roll dying out at least that fast; the more negative, the wider the margin)")
    _caption(fig, f"Each grey point is one tank design (tuning, fluid mass, damping) mapped at every speed; its {what} is "
                  f"{measure}, over the speeds. The line is the smallest value "
                  f"reached with at most that fluid mass, the dashed line the same {'runs' if probability else 'maps'} "
                  "without a tank. A grid search: "
                  "the best of the designs evaluated.")
    return fig


def design_trade_off(ds, path):
    """Write :func:`design_trade_off_figure` of ``ds`` to ``path`` (PNG); returns the path."""
    return _save(design_trade_off_figure(ds), path)


# --- irregular seas -------------------------------------------------------------------------------

_TANK_COLOURS = {"with tank": "tab:blue", "without tank": "k"}


def _irregular_sea_text(ds, sea: int = 0) -> str:
    """'jonswap H_s 2 m, T_p 7 s' (or T_z; a table's spectrum by name) of sea state ``sea``."""
    spectrum = str(ds["spectrum"].values[sea]) if "spectrum" in ds.coords else str(ds.attrs.get("spectrum", ""))
    if spectrum == "table":
        return "a spectrum table"
    hs = float(ds["significant_height"].values[sea])
    if "peak_period" in ds.coords and np.isfinite(ds["peak_period"].values[sea]):
        period = f"$T_p$ {float(ds['peak_period'].values[sea]):.3g} s"
    else:
        period = f"$T_z$ {float(ds['zero_crossing_period'].values[sea]):.3g} s"
    return f"{spectrum} $H_s$ {hs:.3g} m, {period}"


def _irregular_run_text(ds) -> str:
    """'20 realizations of 600 s each, 3 h exposure' of an irregular-seas result."""
    settings = _settings_of(ds)
    return (f"{settings.get('realizations', '?')} realizations of {settings.get('record', math.nan):.0f} s each, "
            f"exposure {settings.get('exposure', math.nan) / 3600:.3g} h")


def irregular_roll_maxima_figure(ds, sea: int = 0, froude_number: int = 0):
    """The largest roll in irregular seas (:func:`shiproll.studies.irregular.irregular_study`), one sea
    state and speed, each tank label (with tank, without) in its colour: on the left the probability that
    the largest |roll| exceeds x within the exposure, against x, from the records' largest roll (their
    empirical exceedance share taken over the exposure by the study's rule, ``exposure_rule``), with the
    thresholds and the study's probability and confidence interval at each; on the right the standard
    deviations of roll, pitch and the tank angle [deg], and of heave and the realized H_s [m] (root mean
    square over the completed records, as the summary gives them; the bars' whiskers the lowest and
    highest record's).

    Returns
    -------
    matplotlib.figure.Figure
    """
    from shiproll.interfaces.summary import FAILED, irregular_summary
    from shiproll.solvers.exceedance import over_exposure

    settings, inputs = _settings_of(ds), _inputs(ds)
    records_per_exposure = max(1.0, settings.get("exposure", 1.0) / settings.get("record", 1.0))
    labels = ds["tank"].values.tolist()
    thresholds = ds["threshold"].values
    fig = plt.figure(figsize=(12.0, 5.2), layout="constrained")
    grid = fig.add_gridspec(1, 3, width_ratios=[2.3, 1.2, 0.9])
    ax, angles, metres = (fig.add_subplot(grid[0, k]) for k in range(3))
    width = 0.8 / len(labels)
    largest = max(float(thresholds.max()), 1.0)
    for k, label in enumerate(labels):
        one = ds.sel(tank=label).isel(sea=sea, froude_number=froude_number)
        colour = _TANK_COLOURS.get(label, _RUN_COLOURS[k % len(_RUN_COLOURS)])
        status = one["status"].values
        maxima = np.sort(one["roll_max"].values[status != FAILED])
        finite = maxima[np.isfinite(maxima)]
        largest = max(largest, float(finite.max()) if finite.size else 0.0)
        summary = irregular_summary(ds, label, sea, froude_number)
        if maxima.size:
            n, f = maxima.size, finite.size
            # the share of records whose largest roll exceeds x: (n - i) / n from the i-th largest on (a capsized
            # record's is inf: it exceeds every x)
            share = (n - np.arange(f + 1)) / n
            ax.step(np.r_[0.0, finite, 1e3], over_exposure(np.r_[share, share[-1]], records_per_exposure),
                    where="post", color=colour, lw=1.4)
        p = one["exceedance_probability"].values
        low, high = one["ci_low"].values, one["ci_high"].values
        shift = (k - (len(labels) - 1) / 2) * 0.25
        ax.errorbar(thresholds + shift, p, yerr=[p - low, high - p], fmt="o", color=colour, ms=5, capsize=3, lw=1.2)
        ax.plot([], [], color=colour, marker="o", lw=1.4,
                label=f"{str(label).replace('_', ' ')}: {summary['capsized']} capsized, {summary['failed']} failed of "
                      f"{summary['realizations']}")
        values = [summary["roll_std_deg"], summary["pitch_std_deg"], summary["tank_std_deg"]]
        spread = [one[name].values[status == 0] for name in ("roll_std", "pitch_std", "tank_std")]
        _std_bars(angles, np.arange(3) + (k - (len(labels) - 1) / 2) * width, values, spread, width, colour)
        _std_bars(metres, np.arange(2) + (k - (len(labels) - 1) / 2) * width,
                  [summary["heave_std"], summary["hs_realized_mean"]],
                  [one[name].values[status == 0] for name in ("heave_std", "hs_realized")], width, colour)
    for t in thresholds:
        ax.axvline(t, color="0.5", ls=":", lw=1)
    ax.set_xlim(0, 1.15 * largest)
    ax.set_ylim(-0.02, 1.02)
    ax.set_xlabel("roll angle x [deg]")
    ax.set_ylabel(f"P(largest |roll| > x within {settings.get('exposure', math.nan) / 3600:.3g} h)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7.5, loc="upper right", title="points: the thresholds' probability and "
              f"{100 * settings.get('confidence', 0.95):.0f} % interval", title_fontsize=7)
    angles.set_xticks(range(3), ["roll", "pitch", "tank fluid"])
    angles.set_ylabel("standard deviation [deg]")
    metres.set_xticks(range(2), ["heave", "realized $H_s$"])
    metres.set_ylabel("[m]")
    nominal = float(ds["significant_height"].values[sea]) if "significant_height" in ds.coords else math.nan
    if np.isfinite(nominal):
        metres.axhline(nominal, color="tab:red", ls="--", lw=1)
        metres.text(1.45, nominal, " target $H_s$", color="tab:red", fontsize=7, va="bottom", ha="right")
    for a in (angles, metres):
        a.grid(axis="y", alpha=0.3)
    fn = float(ds["froude_number"].values[froude_number])
    fig.suptitle(_wrap(mathtext(f"Largest roll in irregular seas: {_ship_label(ds.attrs.get('ship', 'ship'))}, "
                                f"{_irregular_sea_text(ds, sea)}, Fn {fn:.2f} {_seas(inputs)}; "
                                f"{_irregular_run_text(ds)}"), 120), fontsize=9.5)
    _caption(fig, ds.attrs.get("exposure_rule", ""))
    return fig


def _std_bars(ax, x, values, records, width, colour):
    """Bars of ``values`` at ``x``, whiskers from the lowest to the highest of each one's ``records``."""
    values = np.asarray(values, float)
    low = np.array([np.nanmin(r) if np.isfinite(r).any() else np.nan for r in records])
    high = np.array([np.nanmax(r) if np.isfinite(r).any() else np.nan for r in records])
    ax.bar(x, np.nan_to_num(values), width, color=colour, alpha=0.75)
    shown = np.isfinite(low) & np.isfinite(values)
    ax.errorbar(x[shown], values[shown], yerr=[values[shown] - low[shown], high[shown] - values[shown]], fmt="none",
                ecolor="0.2", capsize=2, lw=0.8)


def irregular_roll_maxima(ds, path, sea: int = 0, froude_number: int = 0):
    """Write :func:`irregular_roll_maxima_figure` of ``ds`` to ``path`` (PNG); returns the path."""
    return _save(irregular_roll_maxima_figure(ds, sea, froude_number), path)


def irregular_map_figure(ds, threshold: int = 0):
    """Heat maps of the probability that |roll| exceeds a threshold within the exposure over the sea
    states (H_s against T_p or T_z) of an irregular-seas map (the study's Dataset on its
    (significant_height, period) grid, as ``shiproll irregular-map`` writes it): one row per speed, a
    column per tank label (with tank, without) and, with both, their difference (with minus without:
    blue where the tank lowers it). Each cell carries its value; cells beyond the breaking limit (not
    run) are hatched grey.

    Returns
    -------
    matplotlib.figure.Figure
    """
    settings = _settings_of(ds)
    period = "peak_period" if "peak_period" in ds.dims else "zero_crossing_period"
    x, y = ds[period].values, ds["significant_height"].values
    labels = ds["tank"].values.tolist()
    both = "with tank" in labels and "without tank" in labels
    speeds = ds["froude_number"].values
    knots = ds["speed_kn"].values if "speed_kn" in ds.coords else np.full(speeds.size, np.nan)
    columns = labels + (["difference"] if both else [])
    fig, axes = _new((4.1 * len(columns) + 1.2, 3.3 * speeds.size + 1.4), speeds.size, len(columns), squeeze=False)
    breaking = ds["breaking"].values == 1 if "breaking" in ds else np.zeros((y.size, x.size), bool)
    pick = ds["exceedance_probability"].isel(threshold=threshold)
    level = float(ds["threshold"].values[threshold])
    mesh = diff_mesh = None
    for row, (fn, kn) in enumerate(zip(speeds, knots)):
        grids = {label: pick.sel(tank=label, froude_number=fn).transpose("significant_height", period).values
                 for label in labels}
        if both:
            grids["difference"] = grids["with tank"] - grids["without tank"]
        for col, name in enumerate(columns):
            ax, values = axes[row, col], grids[name]
            if name == "difference":
                span = max(0.1, float(np.nanmax(np.abs(values))) if np.isfinite(values).any() else 0.1)
                diff_mesh = ax.pcolormesh(x, y, np.ma.masked_invalid(values), shading="nearest", cmap="RdBu_r",
                                          vmin=-span, vmax=span)
            else:
                mesh = ax.pcolormesh(x, y, np.ma.masked_invalid(values), shading="nearest", cmap="YlOrRd", vmin=0,
                                     vmax=1)
            _cell_values(ax, x, y, values, signed=name == "difference")
            if breaking.any():
                _hatch_cells(ax, x, y, breaking)
            ax.set_title(f"{name}, Fn {fn:.2f}" + (f" ({kn:.3g} kn)" if np.isfinite(kn) else ""), fontsize=9)
            ax.set_xlabel(f"{'peak' if period == 'peak_period' else 'zero-crossing'} period "
                          f"{'$T_p$' if period == 'peak_period' else '$T_z$'} [s]", fontsize=8)
            ax.set_ylabel("significant wave height $H_s$ [m]", fontsize=8)
            ax.tick_params(labelsize=7.5)
    exposure = settings.get("exposure", math.nan) / 3600
    if mesh is not None:
        fig.colorbar(mesh, ax=axes[:, :len(labels)], label=f"P(|roll| > {level:g} deg within {exposure:.3g} h)",
                     shrink=0.85)
    if diff_mesh is not None:
        fig.colorbar(diff_mesh, ax=axes[:, -1], label="with tank - without [-]", shrink=0.85)
    handles = [Patch(facecolor="0.85", hatch="///", edgecolor="0.5",
                     label="beyond the breaking limit (DNV-RP-C205: $H_s/\\lambda_p$ > 1/15 to 1/25): not run")] \
        if breaking.any() else []
    note = (f"{_irregular_run_text(ds)}; {100 * settings.get('confidence', 0.95):.0f} % intervals of every cell in "
            f"the file (ci_low, ci_high). {ds.attrs.get('exposure_rule', '')}")
    _legend_below(fig, handles, note=note) if handles else _caption(fig, note)
    inputs = _inputs(ds)
    fig.suptitle(_wrap(mathtext(f"P(|roll| > {level:g} deg within {exposure:.3g} h) in irregular "
                                f"{_seas(inputs)}: {_ship_label(ds.attrs.get('ship', 'ship'))}, "
                                f"{ds.attrs.get('spectrum', '')} spectrum"), 120), fontsize=10)
    return fig


def _cell_values(ax, x, y, values, signed=False):
    """Each cell's value written in it (up to 15 x 15 cells; beyond, the colours alone)."""
    if x.size > 15 or y.size > 15:
        return
    for i, yy in enumerate(y):
        for j, xx in enumerate(x):
            v = values[i, j]
            if np.isfinite(v):
                dark = abs(v) > 0.6 if signed else v > 0.6
                ax.text(xx, yy, f"{v:+.2f}" if signed else f"{v:.2f}", ha="center", va="center", fontsize=7,
                        color="w" if dark else "k")


def _hatch_cells(ax, x, y, mask):
    """Grey hatched rectangles over the cells of ``mask`` (shape (y, x)), along :func:`cell_edges`."""
    from matplotlib.patches import Rectangle

    xe, ye = cell_edges(x), cell_edges(y)
    for i, j in zip(*np.nonzero(mask)):
        ax.add_patch(Rectangle((xe[j], ye[i]), xe[j + 1] - xe[j], ye[i + 1] - ye[i], facecolor="0.85",
                               edgecolor="0.5", hatch="///", lw=0.3))


def irregular_map(ds, path, threshold: int = 0):
    """Write :func:`irregular_map_figure` of ``ds`` to ``path`` (PNG); returns the path."""
    return _save(irregular_map_figure(ds, threshold), path)


_TANK_STYLES = {"none": ("k", "-"), "passive": ("tab:blue", "--"), "roll-rate": ("tab:orange", "-"),
                "lyapunov": ("tab:green", "-"), "tuning": ("tab:purple", "-.")}


def controller_comparison_figure(ds):
    """No tank, the passive tank and each active law on one grid (``shiproll.studies.active_comparison``):
    left, the outline of each variant's unstable and capsized cells over (w_e/w4, A_w); right, each variant's
    unstable area and the energy its pump draws per hour (mean over the cells) and its largest power."""
    inputs = _inputs(ds)
    fig, (ax, bars) = _new((11.5, 5.0), 1, 2, gridspec_kw={"width_ratios": [1.6, 1.0]})
    handles = []
    names = [str(name) for name in ds["tank"].values]
    for name in names:
        colour, style = _TANK_STYLES.get(name, ("0.4", ":"))
        one = ds.sel(tank=name)
        drawn = _draw_outlines(ax, one, one["state"].values, colour, 1.8, style)
        area = float(one["unstable_area"])
        handles.append(Line2D([], [], color=colour, ls=style, lw=1.8,
                              label=f"{name}: unstable area {area:.3g}" + ("" if drawn else " (no unstable cell)")))
    _map_axes(ax)
    ratios, amplitudes = ds["frequency_ratio"].values, ds["wave_amplitude"].values
    for axis_set, values in ((ax.set_xlim, ratios), (ax.set_ylim, amplitudes)):  # the whole grid, not the outlines
        half = (values[-1] - values[0]) / (2 * (values.size - 1)) if values.size > 1 else 0.5
        axis_set(values[0] - half, values[-1] + half)
    ax.legend(handles=handles, fontsize=7.5, loc="upper left")
    ax.set_title(_wrap(f"Unstable and capsized cells, Fn {inputs.get('froude_number', math.nan):.2f}, head seas, "
                       "one tank for every variant (equal fluid mass)", 70), fontsize=8.5)
    x = np.arange(len(names))
    bars.bar(x - 0.2, ds["unstable_area"].values, 0.4, color="0.6", label="unstable area [w_e/w4 x m]")
    energy = bars.twinx()
    energy.bar(x + 0.2, np.nan_to_num(ds["mean_pump_energy_per_hour"].values), 0.4, color="tab:green",
               label="pump energy per hour, mean over the cells [kWh]")
    for i, power in enumerate(ds["peak_pump_power"].values):
        if np.isfinite(power):
            energy.annotate(f"{power / 1e3:.2g} kW peak", (x[i] + 0.2, 0), xytext=(0, 3), textcoords="offset points",
                            ha="center", fontsize=7, rotation=90)
    bars.set_xticks(x, names, rotation=20, fontsize=8)
    bars.set_ylabel("unstable area [w_e/w4 x m]")
    energy.set_ylabel("pump energy per hour [kWh]")
    bars.set_title("What each variant leaves unstable, and what its pump costs", fontsize=8.5)
    lines = bars.get_legend_handles_labels()[0] + energy.get_legend_handles_labels()[0]
    bars.legend(handles=lines, fontsize=7, loc="upper right")
    return fig


def controller_comparison(ds, path):
    """Write :func:`controller_comparison_figure` of ``ds`` to ``path`` (PNG); returns the path."""
    return _save(controller_comparison_figure(ds), path)
