#!/usr/bin/env python3
"""What a run costs across the flow threshold, and which runs storm.

Reads the runs of a cost sweep (configs/study/cost_threshold.yaml, run with Snakemake):
each run's summary.json (wall_seconds, t1_count, v_bar, classification) and log.csv (the
T1 rate and the wall clock every few hundred time units). Prints, per activity zeta and
method: milliseconds of wall time and T1s per unit of simulated time over the whole run,
the same over its last half, the share of the run spent storming (log rows whose T1 rate
exceeds --storm T1s per unit time while the tissue does not flow, |mean v_x| below
--still), and the flow. With -o it charts milliseconds per unit time against zeta.

usage: run_cost.py SWEEP_DIR [-o chart.png] [--storm 400] [--still 0.002]
"""
import argparse
import csv
import math
import os
import sys

import sweep_runs


def load(d):
    runs = []
    for row, s, rd in sweep_runs.runs(d):
        log = []
        try:
            with open(os.path.join(rd, "log.csv"), newline="") as f:
                log = list(csv.DictReader(f))
        except OSError:
            pass
        runs.append({"row": row, "summary": s, "log": log})
    return runs


def fnum(x):
    try:
        v = float(x)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def storm_share(log, storm, still):
    """(share of the run's time, share of its wall time) in rows that storm."""
    t_prev = w_prev = None
    t_all = w_all = t_st = w_st = 0.0
    for r in log:
        t, w = fnum(r.get("time")), fnum(r.get("wall_seconds"))
        rate, vx = fnum(r.get("t1_rate")), fnum(r.get("vx_mean"))
        if t is None or w is None:
            continue
        if t_prev is not None and t > t_prev:
            dt, dw = t - t_prev, w - w_prev
            t_all += dt
            w_all += dw
            if rate is not None and rate > storm and (vx is None or abs(vx) < still):
                t_st += dt
                w_st += dw
        t_prev, w_prev = t, w
    return (t_st / t_all if t_all else float("nan"), w_st / w_all if w_all else float("nan"))


def last_half(log):
    """(ms per unit time, T1s per unit time) over the last half of the run's time."""
    pts = [(fnum(r.get("time")), fnum(r.get("wall_seconds")), fnum(r.get("t1_count")))
           for r in log]
    pts = [p for p in pts if None not in p]
    if len(pts) < 3:
        return float("nan"), float("nan")
    t_end = pts[-1][0]
    mid = min(pts, key=lambda p: abs(p[0] - t_end / 2))
    dt = t_end - mid[0]
    if dt <= 0:
        return float("nan"), float("nan")
    return 1e3 * (pts[-1][1] - mid[1]) / dt, (pts[-1][2] - mid[2]) / dt


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dir")
    ap.add_argument("-o", "--out")
    ap.add_argument("--storm", type=float, default=400,
                    help="T1s per unit time above which a still tissue storms")
    ap.add_argument("--still", type=float, default=0.002,
                    help="|mean v_x| below which the tissue does not flow")
    a = ap.parse_args()
    runs = load(a.dir)
    if not runs:
        sys.exit("run_cost.py: no finished runs in " + a.dir)
    zkey = "forces.1.zeta"
    methods = []
    for r in runs:
        if r["row"]["method"] not in methods:
            methods.append(r["row"]["method"])
    print("| zeta | method | ms per unit time | T1s per unit time | last half: ms / T1s per "
          "unit time | storming (time / wall) | abs v_bar | class | wall s |")
    print("|---|---|---|---|---|---|---|---|---|")
    chart = {}
    for r in sorted(runs, key=lambda r: (float(r["row"][zkey]), methods.index(r["row"]["method"]))):
        s = r["summary"]
        z, m = float(r["row"][zkey]), r["row"]["method"]
        t = s.get("time") or float("nan")
        ms = 1e3 * s["wall_seconds"] / t
        t1 = s.get("t1_count", 0) / t
        lh_ms, lh_t1 = last_half(r["log"])
        st_t, st_w = storm_share(r["log"], a.storm, a.still)
        vb = fnum(s.get("v_bar"))
        print("| %g | %s | %.2f | %.0f | %.2f / %.0f | %.0f%% / %.0f%% | %s | %s | %.0f |"
              % (z, m, ms, t1, lh_ms, lh_t1, 100 * st_t, 100 * st_w,
                 "%.3g" % abs(vb) if vb is not None else "-", s.get("classification", "-"),
                 s["wall_seconds"]))
        chart.setdefault(m, []).append((z, ms, t1))
    if a.out:
        draw(chart, a.out)


def draw(chart, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 3.8))
    for m, pts in chart.items():
        pts.sort()
        ax1.plot([p[0] for p in pts], [p[1] for p in pts], "o-", label=m)
        ax2.plot([p[0] for p in pts], [p[2] for p in pts], "o-", label=m)
    ax1.set_yscale("log")
    ax1.set_xlabel("activity zeta")
    ax1.set_ylabel("ms of wall time per unit of simulated time")
    ax2.set_xlabel("activity zeta")
    ax2.set_ylabel("T1s per unit of simulated time")
    for ax in (ax1, ax2):
        ax.grid(alpha=0.3)
    ax1.legend(fontsize=8)
    fig.suptitle("48 x 14 internal channel from rest, t = 1e4: cost across the flow threshold")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print("\nwrote " + out)


if __name__ == "__main__":
    main()
