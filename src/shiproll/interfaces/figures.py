"""Figures of the seed papers, drawn from result Datasets (matplotlib, no display needed)."""

import json

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def _save(fig, path):
    fig.savefig(path, dpi=130, bbox_inches="tight")
    plt.close(fig)
    return path


def mathieu_chart(ds, path):
    """Seed 002 Fig. 3: stability regions (damped, shaded) and the undamped transition curves."""
    xname, yname = ds["unstable"].dims[1], ds["unstable"].dims[0]
    x, y = ds[xname].values, ds[yname].values
    fig, ax = plt.subplots(figsize=(8, 5.5))
    verdict = ds["unstable"].values
    ax.contourf(x, y, verdict, levels=[-0.5, 0.5, 1.5], colors=["white", "#f4a582"])
    if np.isnan(verdict).any():  # canonical axes with damping: sigma^2 <= 0 is no ship with GM > 0
        ax.contourf(x, y, np.isnan(verdict).astype(float), levels=[0.5, 1.5], colors=["0.85"])
    trace = ds["trace_undamped"].values
    ax.contour(x, y, np.abs(trace), levels=[2.0], colors="k", linewidths=1.0)
    zeta = json.loads(ds.attrs["inputs"])["damping_ratio"]
    if "dlmf_a" in ds:
        for name, style in (("dlmf_a", "--"), ("dlmf_b", ":")):
            for m in ds["order"].values:
                ax.plot(ds[name].sel(order=m).values, y, style, color="tab:blue", lw=0.8)
        ax.set_xlim(x[0], x[-1])
    ax.set_xlabel(ds[xname].attrs["long_name"])
    ax.set_ylabel(ds[yname].attrs["long_name"])
    ax.set_title("Mathieu stability chart: shaded = unstable with damping, black = undamped transition curves"
                 + ("\nblue = DLMF a_m (dashed), b_m (dotted)" if "dlmf_a" in ds else ""), fontsize=9)
    ax.text(0.99, 0.01, f"damping ratio {zeta:g}; grey: no ship with GM > 0", transform=ax.transAxes,
            ha="right", va="bottom", fontsize=7, color="0.4")
    return _save(fig, path)


def threshold_curve(ds, path):
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.plot(ds["frequency_ratio"], ds["h_critical"], "k-")
    ax.set_xlabel("encounter to roll natural frequency ratio w_e/w4")
    ax.set_ylabel("critical dGM/GM")
    zeta = json.loads(ds.attrs["inputs"])["damping_ratio"]
    ax.set_title(f"Smallest GM variation that makes roll unstable, damping ratio {zeta:g}", fontsize=9)
    ax.grid(alpha=0.3)
    return _save(fig, path)


def roll_histories(datasets, labels, path, title):
    """Seed 002 Fig. 5a/5b: roll time histories (degrees)."""
    fig, axes = plt.subplots(len(datasets), 1, figsize=(8, 2.6 * len(datasets)), sharex=True, squeeze=False)
    for ax, ds, label in zip(axes[:, 0], datasets, labels):
        ax.plot(ds["time"], np.degrees(ds["roll_angle"]), "k-", lw=1)
        status = ds.attrs.get("status", "")
        ax.set_title(f"{label} ({status})", fontsize=9)
        ax.set_ylabel("roll [deg]")
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("time [s]")
    fig.suptitle(title, fontsize=10)
    return _save(fig, path)


def roll_history(ds, path):
    return roll_histories([ds], ["roll"], path, ds.attrs.get("message", ""))


def response_curve(ds, path):
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for sweep, marker in (("up", "o"), ("down", "s")):
        sub = ds.sel(sweep=sweep)
        amp = np.degrees(sub["amplitude"].values)
        stable = sub["spectral_radius"].values < 1
        f = sub["frequency"].values
        ax.plot(f, amp, "-", color="0.6", lw=0.8)
        ax.plot(f[stable], amp[stable], marker, ms=4, mfc="none", mec="k", label=f"sweep {sweep}, stable")
        ax.plot(f[~stable], amp[~stable], marker, ms=4, color="tab:red", label=f"sweep {sweep}, unstable")
    ax.set_xlabel("forcing frequency [rad/s]")
    ax.set_ylabel("steady roll amplitude [deg]")
    ax.set_title("Steady roll in regular beam waves, Floquet stability of each response", fontsize=9)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    return _save(fig, path)


