#!/usr/bin/env python3
"""Markdown table of summary.json values side by side (for docs/results.md).
usage: results_table.py NAME=RUN_DIR/summary.json ..."""
import json
import sys

ROWS = [("classification", "MSD class"), ("msd_beta", "MSD exponent beta"), ("msd_a", "MSD prefactor a"),
        ("msd_at_half_window", "MSD(t2/2)"), ("v_bar", "v_bar"), ("cos_theta_abs", "\\|<cos theta>\\|"),
        ("theta_folded", "<theta~> (rad)"), ("t1_count", "T1 transitions"),
        ("watchdog_defects", "watchdog: self-intersecting checks"),
        ("wall_seconds", "wall time (s)"), ("replay_seconds", "of it, the watchdog's replay (s)"),
        ("steps_per_second", "steps per second")]
cols = [a.split("=", 1) for a in sys.argv[1:]]
data = [json.load(open(p)) for _, p in cols]
print("| | " + " | ".join(n for n, _ in cols) + " |")
print("|---|" + "---|" * len(cols))
for key, label in ROWS:
    cells = []
    for d in data:
        v = d.get(key, "")
        cells.append("%.4g" % v if isinstance(v, float) else str(v))
    print("| %s | %s |" % (label, " | ".join(cells)))
