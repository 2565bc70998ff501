#!/usr/bin/python3
"""coplan-figures DIR: the paper's figures of a coplan run, from DIR/map.nc, trace.csv and
summary.json (written by coplan-sim or coplan-mapper).

  fig_truth.png  truth snapshots (paper Fig. 3)                      1600 x 450 px
  fig_map.png    map snapshots, formation trajectory and agents (Fig. 4)  1600 x 450 px
  fig_std.png    per-node std of the map (ensemble estimator only)    1600 x 450 px
  fig_theta.png  theta-hat per term over time, truth dashed (Fig. 5)   800 x 450 px
  fig_rmse.png   RMSE and relative RMSE over time (Fig. 6)              800 x 450 px
  fig_source.png where the leak is: the final map with the identifier's leak (its 2-sigma
                 ellipse) and the map's maximum, and the final source density (ensemble only,
                 once its leak fit has run)                              1600 x 450 px
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import netCDF4  # noqa: E402
import numpy as np  # noqa: E402

DPI = 100
WIDE = (16.0, 4.5)
SMALL = (8.0, 4.5)


def fail(msg):
    print("coplan-figures: " + msg, file=sys.stderr)
    sys.exit(2)


def load(d):
    for f in ("map.nc", "trace.csv", "summary.json"):
        if not os.path.exists(os.path.join(d, f)):
            fail(f"{d}: missing {f}")
    nc = netCDF4.Dataset(os.path.join(d, "map.nc"))
    with open(os.path.join(d, "summary.json")) as f:
        summary = json.load(f)
    with open(os.path.join(d, "trace.csv")) as f:
        rows = list(csv.DictReader(f))
    if not rows:
        fail(f"{d}/trace.csv: no rows")
    return nc, summary, rows


def snapshots(nc, n=4):
    t = np.asarray(nc["time"][:])
    if len(t) == 0:
        fail("map.nc has no snapshots")
    idx = np.unique(np.linspace(0, len(t) - 1, n).round().astype(int))
    return idx, t


def field_row(nc, var, title, scenario, out, tracks=False):
    if var not in nc.variables:
        return False
    idx, t = snapshots(nc)
    x, y = np.asarray(nc["x"][:]), np.asarray(nc["y"][:])
    data = np.ma.filled(nc[var][:], np.nan)
    units = nc[var].units
    fig, axes = plt.subplots(1, len(idx), figsize=WIDE, dpi=DPI, constrained_layout=True)
    axes = np.atleast_1d(axes)
    step_t = np.asarray(nc["step_time"][:])
    for ax, i in zip(axes, idx):
        # One colour scale per panel: the plume spans decades over the run (as in the paper).
        vmax = float(np.nanmax(data[i])) if np.isfinite(np.nanmax(data[i])) else 1.0
        vmin = min(0.0, float(np.nanmin(data[i])))
        if vmax <= vmin:
            vmax = vmin + 1.0
        im = ax.pcolormesh(x, y, data[i], shading="auto", vmin=vmin, vmax=vmax, cmap="viridis")
        if np.nanmax(data[i]) > np.nanmin(data[i]):
            ax.contour(x, y, data[i], levels=8, colors="white", linewidths=0.5)
        fig.colorbar(im, ax=ax, label=units, shrink=0.8)
        if tracks:
            k = int(np.searchsorted(step_t, t[i], side="right"))
            cx, cy = np.asarray(nc["center_x"][:k]), np.asarray(nc["center_y"][:k])
            for f in range(cx.shape[1]):
                ax.plot(cx[:, f], cy[:, f], ":", color="red", lw=1.2)
            if k > 0:
                axp, ayp = np.asarray(nc["agent_x"][k - 1]), np.asarray(nc["agent_y"][k - 1])
                ax.plot(axp, ayp, "*", color="orange", ms=9, mec="black", mew=0.5)
        ax.set_title(f"t = {t[i]:.0f} s")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.set_aspect("equal")
    fig.suptitle(f"{scenario}: {title}")
    fig.savefig(out, dpi=DPI)
    plt.close(fig)
    return True


def theta_figure(rows, summary, scenario, out):
    terms = summary["terms"]
    t = np.array([float(r["t_s"]) for r in rows if r["formation"] == "0"])
    fig, axes = plt.subplots(len(terms), 1, figsize=SMALL, dpi=DPI, sharex=True, constrained_layout=True, squeeze=False)
    units = {"lap": "m²/s", "z_x": "m/s", "z_y": "m/s", "z": "1/s"}
    formations = sorted({r["formation"] for r in rows})
    for ax, name in zip(axes[:, 0], terms):
        for f in formations:
            th = np.array([float(r["theta_" + name]) for r in rows if r["formation"] == f])
            ax.plot(t, th, lw=1.2, label=f"formation {f}")
        truth = summary["theta"][name]["truth"]
        if truth is not None:
            ax.axhline(truth, ls="--", color="black", lw=1, label="truth")
        # Scale to the settled part (after the first 10 % of the run): the start-up transient is
        # large and would flatten the rest.
        settled = [float(r["theta_" + name]) for r in rows[len(rows) // 10 :]]
        lo, hi = min(settled + ([truth] if truth is not None else [])), max(settled + ([truth] if truth is not None else []))
        pad = 0.25 * (hi - lo) if hi > lo else (abs(hi) * 0.1 + 1e-12)
        ax.set_ylim(lo - pad, hi + pad)
        ax.set_ylabel(f"θ {name} ({units.get(name, '1')})")
        ax.legend(loc="best", fontsize=8)
    axes[-1, 0].set_xlabel("t (s)")
    fig.suptitle(f"{scenario}: identified coefficients")
    fig.savefig(out, dpi=DPI)
    plt.close(fig)


def rmse_figure(rows, scenario, units, out):
    r0 = [r for r in rows if r["formation"] == "0"]
    t = np.array([float(r["t_s"]) for r in r0])
    rmse = np.array([float(r["rmse"]) for r in r0])
    rel = np.array([float(r["rmse_rel"]) for r in r0])
    fig, ax = plt.subplots(figsize=SMALL, dpi=DPI, constrained_layout=True)
    ax.plot(t, rmse, color="tab:blue", label="RMSE")
    ax.set_xlabel("t (s)")
    ax.set_ylabel(f"RMSE ({units})", color="tab:blue")
    ax2 = ax.twinx()
    ax2.plot(t, rel, color="tab:red", label="relative RMSE")
    ax2.set_ylabel("relative RMSE (1 = empty map)", color="tab:red")
    ax2.set_ylim(0, max(1.05, float(np.nanmax(rel[np.isfinite(rel)])) if np.isfinite(rel).any() else 1.05))
    ax.set_title(f"{scenario}: map error over time")
    fig.savefig(out, dpi=DPI)
    plt.close(fig)


def source_figure(nc, summary, scenario, out):
    if "source_density" not in nc.variables or summary.get("leak_x_m") is None:
        return False
    x, y = np.asarray(nc["x"][:]), np.asarray(nc["y"][:])
    last = len(nc["time"][:]) - 1
    z = np.ma.filled(nc["z_bar"][last], np.nan)
    p = np.ma.filled(nc["source_density"][last], np.nan)
    lx, ly, sx, sy = (summary[k] for k in ("leak_x_m", "leak_y_m", "leak_x_std", "leak_y_std"))
    fig, axes = plt.subplots(1, 2, figsize=WIDE, dpi=DPI, constrained_layout=True)
    im = axes[0].pcolormesh(x, y, z, shading="auto", cmap="viridis")
    fig.colorbar(im, ax=axes[0], label=nc["z_bar"].units, shrink=0.8)
    a = np.linspace(0, 2 * np.pi, 100)
    for ax in axes:
        ax.plot(lx + 2 * sx * np.cos(a), ly + 2 * sy * np.sin(a), color="red", lw=1.2)
        ax.plot(lx, ly, "+", color="red", ms=12, mew=2, label="leak (identifier, 2 sigma)")
        if summary.get("map_peak_x_m") is not None:
            ax.plot(summary["map_peak_x_m"], summary["map_peak_y_m"], "x", color="white", ms=9, mew=2,
                    label="the map's maximum")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.set_aspect("equal")
    axes[0].legend(loc="upper right", fontsize=8)
    axes[0].set_title(f"final map; identified: {summary.get('identified', '?')}")
    im = axes[1].pcolormesh(x, y, p, shading="auto", cmap="magma")
    fig.colorbar(im, ax=axes[1], label="m⁻²", shrink=0.8)
    axes[1].set_title("where the leak is: its density over the map's cells")
    fig.suptitle(f"{scenario}: leak at ({lx:.3f} ± {sx:.3f}, {ly:.3f} ± {sy:.3f}) m, rate "
                 f"{summary['leak_rate_per_s']:.1f} ± {summary['leak_rate_std']:.1f} per s, from "
                 f"t = {summary['leak_start_s']:.0f} ± {summary['leak_start_std']:.0f} s")
    fig.savefig(out, dpi=DPI)
    plt.close(fig)
    return True


def main():
    if len(sys.argv) != 2 or sys.argv[1] in ("-h", "--help"):
        print(__doc__)
        sys.exit(0 if len(sys.argv) == 2 else 2)
    d = sys.argv[1]
    nc, summary, rows = load(d)
    scenario = summary.get("scenario", "coplan")
    units = nc["z_bar"].units
    wrote = []
    if field_row(nc, "z_true", "true field", scenario, os.path.join(d, "fig_truth.png")):
        wrote.append("fig_truth.png")
    field_row(nc, "z_bar", "map z̄, formation trajectory (red) and agents (stars)", scenario, os.path.join(d, "fig_map.png"), tracks=True)
    if field_row(nc, "z_std", "map standard deviation (ensemble spread), formation trajectory (red)", scenario,
                 os.path.join(d, "fig_std.png"), tracks=True):
        wrote.append("fig_std.png")
    theta_figure(rows, summary, scenario, os.path.join(d, "fig_theta.png"))
    rmse_figure(rows, scenario, units, os.path.join(d, "fig_rmse.png"))
    wrote += ["fig_map.png", "fig_theta.png", "fig_rmse.png"]
    if source_figure(nc, summary, scenario, os.path.join(d, "fig_source.png")):
        wrote.append("fig_source.png")
    print(f"coplan-figures: wrote {', '.join(wrote)} in {d}")


if __name__ == "__main__":
    main()
