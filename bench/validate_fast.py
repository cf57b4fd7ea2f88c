#!/usr/bin/env python3
"""The fast integrator setting against the study's Euler dt = 0.01, scene by scene.

Reads the runs of validation sweeps (configs/study/validate_fast*.yaml, run with
Snakemake), each run labelled by its `scene`, `method` and `seed` (sweep.tsv), and
prints a markdown table: for every scene and observable the mean over seeds of each
method, the difference, and whether it lies within 2 standard errors
(sqrt(se_euler^2 + se_fast^2), se = sd / sqrt(seeds)); the classification of every run;
and the wall time per unit of simulated time. With -o it draws the chart.

usage: validate_fast.py SWEEP_DIR... [-o chart.png] [--fast heun] [--reference euler]
                        [--use SCENE=METHOD]...
(--use: the fast setting of one scene, when it is not --fast's: the scene's table rows,
classification and chart compare that method.)
"""
import argparse
import csv
import math
import os
import sys

import sweep_runs

OBS = [  # (key, label, how to read it from a run)
    ("msd_beta", "beta", lambda s, p: s.get("msd_beta")),
    ("msd_at_half_window", "MSD(T/2)", lambda s, p: s.get("msd_at_half_window")),
    ("v_bar", "|v_bar|", lambda s, p: abs(s["v_bar"]) if s.get("v_bar") is not None else None),
    ("cos_theta_abs", "|<cos theta>|", lambda s, p: s.get("cos_theta_abs")),
    ("theta_folded", "<theta~>", lambda s, p: s.get("theta_folded")),
    ("vx_span", "row v_x span", lambda s, p: p),
]


def row_span(path):
    """max - min of the row profile's v_x (the plug or shear across the tissue)."""
    try:
        with open(path, newline="") as f:
            vx = [float(r["vx"]) for r in csv.DictReader(f) if r["vx"] not in ("", "nan")]
    except (OSError, KeyError, ValueError):
        return None
    return max(vx) - min(vx) if vx else None


def load(dirs):
    runs = []
    for d in dirs:
        for row, s, rd in sweep_runs.runs(d):
            span = row_span(os.path.join(rd, "profile_rows.csv"))
            runs.append({"scene": row["scene"], "method": row["method"],
                         "seed": row["seed"], "summary": s, "span": span})
    return runs


def stats(xs):
    xs = [x for x in xs if x is not None and math.isfinite(x)]
    if not xs:
        return None, None, 0
    m = sum(xs) / len(xs)
    if len(xs) < 2:
        return m, float("nan"), len(xs)
    sd = math.sqrt(sum((x - m) ** 2 for x in xs) / (len(xs) - 1))
    return m, sd / math.sqrt(len(xs)), len(xs)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dirs", nargs="+")
    ap.add_argument("-o", "--out")
    ap.add_argument("--fast", default="heun")
    ap.add_argument("--reference", default="euler")
    ap.add_argument("--use", action="append", default=[], metavar="SCENE=METHOD",
                    type=lambda u: tuple(u.split("=", 1)) if "=" in u else
                    ap.error("--use %r: expected SCENE=METHOD" % u))
    a = ap.parse_args()
    use = dict(a.use)
    every = load(a.dirs)
    # the figures are of the finished runs only; the others are named, and fail their
    # scene's verdict
    runs = [r for r in every if r["summary"].get("status") == "finished"]
    for r in every:
        if r["summary"].get("status") != "finished":
            print("validate_fast.py: %s %s seed %s: %s, not finished: left out of the figures" % (
                r["scene"], r["method"], r["seed"], r["summary"].get("status")), file=sys.stderr)
    if not runs:
        sys.exit("validate_fast.py: no finished runs in " + ", ".join(a.dirs))
    scenes = []
    for r in runs:
        if r["scene"] not in scenes:
            scenes.append(r["scene"])
    table, chart = [], {}
    print("| scene | observable | %s (mean +- s.e.) | fast setting | difference | 2 s.e. "
          "| agrees |" % a.reference)
    print("|---|---|---|---|---|---|---|")
    verdicts = {}
    for sc in scenes:
        fast = use.get(sc, a.fast)
        ok_all = True
        for key, label, get in OBS:
            vals = {}
            for meth in (a.reference, fast):
                sel = [r for r in runs if r["scene"] == sc and r["method"] == meth]
                vals[meth] = stats([get(r["summary"], r["span"]) for r in sel])
            (mr, sr, nr), (mf, sf, nf) = vals[a.reference], vals[fast]
            if mr is None or mf is None:
                continue
            diff = mf - mr
            tol = 2 * math.sqrt((sr if math.isfinite(sr) else 0) ** 2 +
                                (sf if math.isfinite(sf) else 0) ** 2)
            # two arrested runs agree on a zero; otherwise within 2 standard errors
            agree = abs(diff) <= tol or abs(diff) <= 1e-9 * max(1, abs(mr))
            ok_all &= agree
            name = sc if fast == a.fast else "%s (%s)" % (sc, fast)
            chart.setdefault(key, []).append((name, mr, sr, mf, sf))
            print("| %s | %s | %.4g +- %.2g (%d) | %s: %.4g +- %.2g (%d) | %+.3g | %.2g | %s |"
                  % (sc, label, mr, sr, nr, fast, mf, sf, nf, diff, tol,
                     "yes" if agree else "**no**"))
        cls, major = {}, {}
        for meth in (a.reference, fast):
            cl = [r["summary"].get("classification", "?") for r in runs
                  if r["scene"] == sc and r["method"] == meth]
            cls[meth] = ", ".join("%s %d" % (c, cl.count(c)) for c in sorted(set(cl)))
            top = max((cl.count(c) for c in set(cl)), default=0)
            major[meth] = sorted(c for c in set(cl) if cl.count(c) == top)
        # the class most seeds fall in is the same (a chaotic run near a class boundary
        # can fall either side on one seed)
        same_cls = bool(set(major[a.reference]) & set(major[fast]))
        walls = {}
        for meth in (a.reference, fast):
            w = [r["summary"]["wall_seconds"] / r["summary"]["time"] for r in runs
                 if r["scene"] == sc and r["method"] == meth and r["summary"].get("time")]
            walls[meth] = sum(w) / len(w) if w else float("nan")
        failed = [r for r in every if r["scene"] == sc and r["summary"].get("status") != "finished"]
        verdicts[sc] = (ok_all and same_cls and not failed, cls, walls, len(failed), fast)
    print()
    print("| scene | fast setting | all agree | classification, seeds (%s / fast) | ms per "
          "unit time (%s / fast) | speed-up |" % (a.reference, a.reference))
    print("|---|---|---|---|---|---|")
    for sc in scenes:
        ok, cls, walls, nfail, fast = verdicts[sc]
        note = "" if not nfail else " (%d runs did not finish)" % nfail
        print("| %s | %s | %s%s | %s / %s | %.2f / %.2f | %.1f |"
              % (sc, fast, "yes" if ok else "**no**", note, cls[a.reference], cls[fast],
                 1e3 * walls[a.reference], 1e3 * walls[fast],
                 walls[a.reference] / walls[fast] if walls[fast] > 0 else float("nan")))
    if a.out:
        draw(chart, a, a.out)


def draw(chart, a, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    keys = [k for k, _, _ in OBS if k in chart]
    labels = {k: l for k, l, _ in OBS}
    fig, axes = plt.subplots(len(keys), 1, figsize=(11, 2.3 * len(keys)), sharex=True)
    for ax, key in zip(axes, keys):
        rows = chart[key]
        xs = range(len(rows))
        for off, (idx_m, idx_s, name, col) in zip((-0.12, 0.12),
                                                   ((1, 2, a.reference, "0.3"),
                                                    (3, 4, a.fast, "tab:red"))):
            ax.errorbar([x + off for x in xs], [r[idx_m] for r in rows],
                        yerr=[2 * (r[idx_s] if math.isfinite(r[idx_s]) else 0) for r in rows],
                        fmt="o", ms=4, capsize=3, color=col, label=name)
        ax.set_ylabel(labels[key])
        if key == "msd_at_half_window":
            ax.set_yscale("log")  # from a solid's ~0 to a flow's ~1e3
        ax.grid(alpha=0.3)
    axes[0].legend(loc="best", fontsize=8, title="mean +- 2 s.e. over seeds")
    axes[-1].set_xticks(range(len(chart[keys[0]])))
    axes[-1].set_xticklabels([r[0] for r in chart[keys[0]]], rotation=30, ha="right")
    fig.suptitle("fast setting (red: %s unless the label says) against %s, 3 seeds"
                 % (a.fast, a.reference))
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print("\nwrote " + out)


if __name__ == "__main__":
    main()
