#!/usr/bin/env python3
"""The campaign's progress table (docs/study.md, "The campaign"), from the repository alone.

    python3 tools/campaign_table.py [docs/data/study] [--update docs/study.md]

With --update, the table replaces the one between <!-- campaign-table --> and
<!-- /campaign-table --> in that file instead of being printed.

For each harvested sweep (DATA/SWEEP/sweep.tsv and results.csv, written by
`tools/campaign.sh harvest`): runs planned, runs finished and committed, the measured wall
time per finished run (mean and range, seconds of one core at nice 19 beside other work),
the runs that failed in an error of their own (their records committed; the Snakefile does
not run them again), and the core-hours left at that mean for the runs neither finished
nor failed (unknown where the finished runs are tissues of other sizes: their mean is no
run's cost). Plain Python: any python3 runs it.

A run's wall time is tools/run_wall.py's: its summary.json's `wall_seconds`, except for a
run whose build counted the last invocation of a resumed run only, timed from log.csv's
invocations instead, a lower bound, marked ">=" in the table with the number of runs so
taken.
"""
import csv
import json
import os
import sys

from run_wall import log_rows, run_wall as run_wall_of


def run_wall(run, summary_wall):
    """(seconds, 1 if a lower bound from log.csv) for a finished run (run_wall.py's rule)"""
    try:
        with open(os.path.join(run, "summary.json")) as f:
            s = json.load(f)
    except (OSError, ValueError):
        s = {}
    if not isinstance(s, dict) or "wall_seconds" not in s:
        s = {"wall_seconds": summary_wall}
    w, low = run_wall_of(s, log_rows(run))
    return (summary_wall if w is None else w), low


def main(argv):
    update = None
    if "--update" in argv:
        i = argv.index("--update")
        if i + 1 >= len(argv):
            sys.exit("campaign_table.py: --update needs a file")
        update = argv[i + 1]
        argv = argv[:i] + argv[i + 2:]
    data = argv[1] if len(argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "docs", "data", "study")
    rows = []
    for name in sorted(os.listdir(data)):
        tsv = os.path.join(data, name, "sweep.tsv")
        res = os.path.join(data, name, "results.csv")
        if not (os.path.isfile(tsv) and os.path.isfile(res)):
            continue
        with open(tsv, newline="") as f:
            planned = sum(1 for _ in csv.DictReader(f, delimiter="\t"))
        walls, failed, low, sizes = [], 0, 0, set()
        with open(res, newline="") as f:
            for r in csv.DictReader(f):
                if r.get("status") == "finished" and r.get("wall_seconds"):
                    sizes.add(r.get("cells"))
                    w, lb = run_wall(os.path.join(data, name, "runs", r.get("name", "")),
                                     float(r["wall_seconds"]))
                    walls.append(w)
                    low += lb
                elif r.get("status") == "failed":
                    failed += 1  # ended in an error of its own: not run again
        done = len(walls)
        if walls:
            mean = sum(walls) / done
            cost = "%.0f s (%.0f-%.0f)" % (mean, min(walls), max(walls))
            if low:
                cost = ">= %s; %d of them from log.csv, the summary counting the last invocation only" % (cost, low)
            left = "%.1f" % ((planned - done - failed) * mean / 3600)
            if len(sizes) > 1 and planned - done - failed > 0:
                # a mean over tissues of other sizes is no one run's cost
                left = "unknown (the finished runs are of %s cells)" % " and ".join(
                    sorted((c or "?" for c in sizes), key=lambda c: (len(c), c)))
        else:
            cost, left = "not measured yet (no run finished)", "unknown"
        rows.append("| %s | %d | %d | %d | %s | %s |" % (name, planned, done, failed, cost, left))
    table = "\n".join(["| sweep | runs | finished and committed | failed (committed: not run again) | wall time per run | core-hours left |",
                       "|---|---|---|---|---|---|"] + rows) + "\n"
    if update is None:
        sys.stdout.write(table)
        return
    with open(update) as f:
        text = f.read()
    a, b = "<!-- campaign-table -->\n", "<!-- /campaign-table -->"
    i, j = text.find(a), text.find(b)
    if i < 0 or j < i:
        sys.exit("campaign_table.py: %s has no %s ... %s to replace" % (update, a.strip(), b))
    with open(update, "w") as f:
        f.write(text[:i + len(a)] + table + text[j:])


if __name__ == "__main__":
    main(sys.argv)
