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
nor failed. Plain Python: any python3 runs it.

A run's wall time is its summary.json's `wall_seconds`, which counts every invocation of a
resumed run, except where the build that ran it counted its last invocation only (builds
before commit a4c7733, e.g. 7ef78a1's, which the "before" sweeps run): the summary then
holds less than the invocations' own figures in log.csv, whose `wall_seconds` column starts
again from 0 at each invocation. Such a run's time is taken from log.csv instead, the sum of
each invocation's last row: a lower bound (an invocation's time after its last row, up to
the checkpoint it was stopped at, is in no file), marked ">=" in the table with the number
of runs so taken.
"""
import csv
import json
import os
import sys


def invocations(log):
    """each invocation's last wall_seconds in a run's log.csv (the column restarts at each
    resume), or [] without one"""
    try:
        with open(log, newline="") as f:
            walls = [float(r["wall_seconds"]) for r in csv.DictReader(f) if r.get("wall_seconds")]
    except (OSError, KeyError, ValueError):
        return []
    ends = [a for a, b in zip(walls, walls[1:]) if b < a]
    return ends + walls[-1:]


def run_wall(run, summary_wall):
    """(seconds, 1 if a lower bound from log.csv) for a finished run"""
    try:
        with open(os.path.join(run, "summary.json")) as f:
            s = json.load(f)
        w = float(s["wall_seconds"])
    except (OSError, KeyError, ValueError, TypeError):
        w = summary_wall
    ends = invocations(os.path.join(run, "log.csv"))
    if len(ends) > 1 and w < sum(ends):
        return sum(ends), 1  # its summary has its last invocation only
    return w, 0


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
        walls, failed, low = [], 0, 0
        with open(res, newline="") as f:
            for r in csv.DictReader(f):
                if r.get("status") == "finished" and r.get("wall_seconds"):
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
