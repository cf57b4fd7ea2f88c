#!/usr/bin/env python3
"""Markdown table of summary.json values side by side (for docs/results.md).
usage: results_table.py NAME=RUN_DIR/summary.json ...

A value the summary holds as null is shown as "null" with its reason (the summary's
KEY_reason); one it does not have at all, as "-". The wall time is tools/run_wall.py's: a
resumed run whose build counted its last invocation only (before commit a4c7733) is timed
from its log.csv's invocations, shown ">=" (a lower bound), and its steps per second then
as "<=" (the run's steps over that bound, not the summary's figure, which was the last
invocation's own)."""
import json
import os
import sys

from run_wall import log_rows, run_wall

ROWS = [("status", "status"), ("classification", "MSD class"), ("msd_beta", "MSD exponent beta"),
        ("msd_a", "MSD prefactor a"),
        ("msd_at_half_window", "MSD(t2/2)"), ("v_bar", "v_bar"), ("cos_theta_abs", "\\|<cos theta>\\|"),
        ("theta_folded", "<theta~> (rad)"), ("t1_count", "T1 transitions"),
        ("watchdog_defects", "watchdog: self-intersecting checks"),
        ("wall_seconds", "wall time (s)"), ("replay_seconds", "of it, the watchdog's replay (s)"),
        ("steps_per_second", "steps per second")]


def cell(d, key, run):
    if key in ("wall_seconds", "steps_per_second") and d.get("wall_seconds") is not None:
        w, low = run_wall(d, log_rows(run))
        if low:
            if key == "wall_seconds":
                return ">= %.4g" % w
            steps = d.get("steps")
            return "<= %.4g" % (steps / w) if isinstance(steps, (int, float)) and w else "-"
    if key not in d:
        return "-"
    v = d[key]
    if v is None:
        why = d.get(key + "_reason")
        return "null (%s)" % why if why else "null"
    return "%.4g" % v if isinstance(v, float) else str(v)


def main():
    cols = [a.split("=", 1) for a in sys.argv[1:]]
    if not cols or any(len(c) != 2 for c in cols):
        sys.exit("usage: results_table.py NAME=RUN_DIR/summary.json ...")
    data = []
    for _, p in cols:
        try:
            with open(p) as f:
                data.append(json.load(f))
        except (OSError, ValueError) as e:
            sys.exit("results_table.py: %s: cannot read it: %s" % (p, e))
    print("| | " + " | ".join(n for n, _ in cols) + " |")
    print("|---|" + "---|" * len(cols))
    for key, label in ROWS:
        cells = [cell(d, key, os.path.dirname(os.path.abspath(p))) for d, (_, p) in zip(data, cols)]
        print("| %s | %s |" % (label, " | ".join(cells)))


if __name__ == "__main__":
    main()
