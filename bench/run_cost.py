#!/usr/bin/env python3
"""What a run costs across the flow threshold, and which runs storm.

Reads the runs of a cost sweep (configs/study/cost_threshold.yaml, run with Snakemake):
each run's summary.json (wall_seconds, t1_count, v_bar, classification) and log.csv (the
T1 rate and the wall clock every few hundred time units). Prints, per activity zeta and
method: milliseconds of wall time and T1s per unit of simulated time over the whole run,
the same over its last half, the share of the run spent storming (log rows whose T1 rate
exceeds --storm T1s per unit time while the tissue does not flow, |mean v_x| below
--still), and the flow. With -o it charts milliseconds per unit time against zeta.

A run's wall time is tools/run_wall.py's (a resumed run whose build counted its last
invocation only is timed from log.csv's invocations: ">=", a lower bound); log.csv's
wall_seconds starts again at each resume, so the intervals across one are left out of the
last half and the storming shares. Runs not finished are named and left out; "-" is a
figure not measured.

usage: run_cost.py SWEEP_DIR [-o chart.png] [--storm 400] [--still 0.002]
"""
import argparse
import os
import sys

import sweep_runs

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tools"))
from run_wall import cumulative, log_rows, number as fnum, run_wall  # noqa: E402


def load(d):
    """the finished runs (the others named on stderr and left out)"""
    runs = []
    for row, s, rd in sweep_runs.runs(d):
        if s.get("status") != "finished":
            print("run_cost.py: %s: %s, not finished: left out" % (rd, s.get("status")), file=sys.stderr)
            continue
        runs.append({"row": row, "summary": s, "log": log_rows(rd)})
    return runs


def storm_share(log, storm, still):
    """(share of the run's time, share of its wall time) in rows that storm; the interval
    across a resume (log.csv's wall_seconds starts again there) is left out of both."""
    t_prev = w_prev = i_prev = None
    t_all = w_all = t_st = w_st = 0.0
    cum = {id(r): c for r, c in zip([r for r in log if fnum(r.get("time")) is not None and
                                     fnum(r.get("wall_seconds")) is not None], cumulative(log))}
    for r in log:
        if id(r) not in cum:
            continue
        t, w, inv = cum[id(r)]
        rate, vx = fnum(r.get("t1_rate")), fnum(r.get("vx_mean"))
        if t_prev is not None and t > t_prev and inv == i_prev:
            dt, dw = t - t_prev, w - w_prev
            t_all += dt
            w_all += dw
            if rate is not None and rate > storm and (vx is None or abs(vx) < still):
                t_st += dt
                w_st += dw
        t_prev, w_prev, i_prev = t, w, inv
    return (t_st / t_all if t_all else float("nan"), w_st / w_all if w_all else float("nan"))


def last_half(log):
    """(ms per unit time, T1s per unit time) over the last half of the run's time, None
    where not measured; the wall time over the intervals within one invocation (one
    across a resume, where log.csv's wall_seconds starts again, is left out of both the
    time and the wall)."""
    rows = [r for r in log if fnum(r.get("time")) is not None and fnum(r.get("wall_seconds")) is not None]
    pts = [(t, w, inv, fnum(r.get("t1_count"))) for r, (t, w, inv) in zip(rows, cumulative(log))]
    pts = [p for p in pts if p[3] is not None]
    if len(pts) < 3:
        return None, None
    t_end = pts[-1][0]
    k = min(range(len(pts)), key=lambda i: abs(pts[i][0] - t_end / 2))
    dt = pts[-1][0] - pts[k][0]
    if dt <= 0:
        return None, None
    wt = tt = 0.0
    for a, b in zip(pts[k:], pts[k + 1:]):
        if a[2] == b[2] and b[0] > a[0]:
            wt += b[1] - a[1]
            tt += b[0] - a[0]
    return (1e3 * wt / tt if tt > 0 else None), (pts[-1][3] - pts[k][3]) / dt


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
        # the simulated time since the run began (its first log row: a run from a state
        # begins at the state's time, with no T1s counted)
        c = cumulative(r["log"])
        t = fnum(s.get("time"))
        t = t - c[0][0] if t is not None and c else t
        wall, low = run_wall(s, r["log"])
        ms = 1e3 * wall / t if wall is not None and t else None
        t1 = fnum(s.get("t1_count"))
        t1 = t1 / t if t1 is not None and t else None
        lh_ms, lh_t1 = last_half(r["log"])
        st_t, st_w = storm_share(r["log"], a.storm, a.still)
        vb = fnum(s.get("v_bar"))

        def f(x, fmt):
            return "-" if x is None or x != x else fmt % x
        ge = ">= " if low else ""
        print("| %g | %s | %s%s | %s | %s / %s | %s / %s | %s | %s | %s%s |"
              % (z, m, ge, f(ms, "%.2f"), f(t1, "%.0f"), f(lh_ms, "%.2f"), f(lh_t1, "%.0f"),
                 f(100 * st_t, "%.0f%%"), f(100 * st_w, "%.0f%%"),
                 "%.3g" % abs(vb) if vb is not None else "-", s.get("classification", "-"),
                 ge, f(wall, "%.0f")))
        if ms is not None and t1 is not None:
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
