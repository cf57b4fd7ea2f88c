#!/usr/bin/env python3
"""The speed-against-accuracy chart from vmflow_accuracy's CSVs.

usage: plot_accuracy.py DIR      (reads DIR/trajectory.csv, DIR/observables.csv; writes
                                  DIR/chart.png and prints the comparison table)

Left: trajectory error at t = 1 (no T1s) against wall time per unit of simulated time, one
curve per method, log-log. Middle and right: v_bar and the MSD beta over the window with
T1s and observers, mean and 2 standard errors over the states (seeds), against wall time
per unit time; the band is the study's setting, euler dt = 0.01. The table compares each
setting with it state by state (same start, same window): it agrees when the mean paired
difference is within 2 standard errors of zero and no run blew up.
Needs numpy and matplotlib (Debian: python3-numpy python3-matplotlib)."""
import collections
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

STYLE = {"euler": ("o", "#1b9e77"), "heun": ("s", "#d95f02"), "rk4": ("^", "#7570b3"),
         "bs32": ("D", "#e7298a")}


def val(row, key):
    """|v_bar|: the channel flows either way, the direction is not the observable"""
    v = float(row[key])
    return abs(v) if key == "v_bar" else v


def label(method, setting):
    return "%s %s=%s" % (method, "atol" if method == "bs32" else "dt", setting)


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    d = sys.argv[1]
    fig, ax = plt.subplots(1, 3, figsize=(14, 4.2))
    tr = list(csv.DictReader(open(os.path.join(d, "trajectory.csv"))))
    by = collections.defaultdict(list)
    for r in tr:
        by[r["method"]].append((float(r["wall_per_time"]), float(r["error"]), r["setting"]))
    for m, pts in by.items():
        pts.sort()
        mk, col = STYLE.get(m, ("x", "k"))
        ax[0].loglog([p[0] for p in pts], [p[1] for p in pts], marker=mk, color=col, label=m)
        for w, e, s in pts:
            ax[0].annotate(s, (w, e), fontsize=6, xytext=(3, 3), textcoords="offset points")
    ax[0].set_xlabel("wall seconds per unit of simulated time")
    ax[0].set_ylabel("max vertex error after 0.2 (vs rk4, dt = 1/2560)")
    ax[0].set_title("trajectory (48 x 14, internal, zeta 0.1, no T1s)", fontsize=9)
    ax[0].legend(fontsize=8)

    allobs = list(csv.DictReader(open(os.path.join(d, "observables.csv"))))
    failed = collections.Counter((r["method"], r["setting"]) for r in allobs
                                 if r["status"] != "finished")
    obs = [r for r in allobs if r["status"] == "finished"]
    groups = collections.defaultdict(list)
    for r in obs:
        groups[(r["method"], r["setting"])].append(r)
    ref = groups.get(("euler", "0.01"))
    rows = []
    for k, (key, name) in enumerate((("v_bar", r"$|\bar v|$ over the window"),
                                     ("msd_beta", r"MSD $\beta$"))):
        a = ax[1 + k]
        if ref:
            vals = np.array([val(r, key) for r in ref])
            m0, e0 = vals.mean(), vals.std(ddof=1) / np.sqrt(len(vals)) if len(vals) > 1 else 0
            a.axhspan(m0 - 2 * e0, m0 + 2 * e0, color="grey", alpha=0.25,
                      label="euler dt=0.01 (study), 2 s.e.")
            a.axhline(m0, color="grey", lw=0.8)
        for (m, s), rs in sorted(groups.items(), key=lambda g: (g[0][0], float(g[0][1]))):
            vals = np.array([val(r, key) for r in rs])
            w = np.mean([float(r["wall_per_time"]) for r in rs])
            mean = vals.mean()
            se = vals.std(ddof=1) / np.sqrt(len(vals)) if len(vals) > 1 else 0
            mk, col = STYLE.get(m, ("x", "k"))
            a.errorbar([w], [mean], yerr=[2 * se], marker=mk, color=col, capsize=3)
            a.annotate(s, (w, mean), fontsize=6, xytext=(3, 3), textcoords="offset points")
            if failed[(m, s)]:
                a.annotate("%d blew up" % failed[(m, s)], (w, mean), fontsize=6, color="red",
                           xytext=(3, -9), textcoords="offset points")
            if ref:
                # paired by state: the same start, the same window
                r0 = {r["state"]: val(r, key) for r in ref}
                diff = np.array([val(r, key) - r0[r["state"]] for r in rs if r["state"] in r0])
                dm = diff.mean()
                dse = diff.std(ddof=1) / np.sqrt(len(diff)) if len(diff) > 1 else 0
                agree = not failed[(m, s)] and abs(dm) <= 2 * max(dse, 1e-300)
                rows.append((key, m, s, mean, se, dm, dse, w, agree, failed[(m, s)]))
        for m, (mk, col) in STYLE.items():
            a.errorbar([], [], marker=mk, color=col, label=m)
        a.set_xscale("log")
        a.set_xlabel("wall seconds per unit of simulated time")
        a.set_ylabel(name)
        a.set_title("%s, T1s and observers on, mean and 2 s.e. over %d states" %
                    (name, len(ref) if ref else 0), fontsize=9)
        a.legend(fontsize=7)
    fig.tight_layout()
    out = os.path.join(d, "chart.png")
    fig.savefig(out, dpi=120)
    print("plot_accuracy: -> %s" % out)
    if ref:
        w0 = np.mean([float(r["wall_per_time"]) for r in ref])
        print("%-9s %-6s %-8s %11s %9s %11s %9s %9s %8s %s" % (
            "observable", "method", "setting", "mean", "s.e.", "diff", "s.e.", "wall/time",
            "speed-up", "agrees (paired diff within 2 s.e., no blow-up)"))
        for key, m, s, mean, se, dm, dse, w, agree, nf in rows:
            print("%-9s %-6s %-8s %11.6g %9.2g %11.3g %9.2g %9.4f %8.2f %s" % (
                key, m, s, mean, se, dm, dse, w, w0 / w,
                "yes" if agree else "NO" + (" (%d blew up)" % nf if nf else "")))
    return 0


if __name__ == "__main__":
    sys.exit(main())
