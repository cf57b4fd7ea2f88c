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
"""
import csv
import os
import sys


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
        walls, failed = [], 0
        with open(res, newline="") as f:
            for r in csv.DictReader(f):
                if r.get("status") == "finished" and r.get("wall_seconds"):
                    walls.append(float(r["wall_seconds"]))
                elif r.get("status") == "failed":
                    failed += 1  # ended in an error of its own: not run again
        done = len(walls)
        if walls:
            mean = sum(walls) / done
            cost = "%.0f s (%.0f-%.0f)" % (mean, min(walls), max(walls))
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
