#!/usr/bin/env python3
"""Thresholds across runs with their two uncertainties, as a Markdown table: one row per
combination of the --group columns, the threshold (lo, hi] of --x by the study's rule
(vmflow.analysis.threshold: the smallest x at which most seeds are ballistic,
docs/model.md), the grid's step there (hi - lo), the seeds ballistic at each x sampled,
and each seed's own threshold (vmflow.analysis.seed_thresholds) with their spread: how far
the seeds disagree.

usage: threshold_table.py SWEEP_DIR | RUN_DIR... --x COL [--group COL]... [--where COL=VALUE]...
                          [--motile]

--motile places the threshold of motion instead of flow (experiment 8's arrest to motion):
the smallest x at which most seeds are motile (ballistic or sub-ballistic: MSD(T/2) >= 1).

SWEEP_DIR, RUN_DIR, COL and --where as for tools/plot_sweep.py (the same runs: one that
did not finish is named and left out, and so is one without a classification, which
measured nothing and is no vote against; the refining sweep's runs and the coarse ones may
be given together). A threshold outside the grid is said (at or below the smallest x, above
the largest), never given a bracket it does not have; a spread (the range of the seeds'
upper ends hi) is given only when every seed's threshold lies inside the grid. Where the
majority is lost at an x above the threshold (a flow that does not last), a note under the
table says so; a seed with two runs at one point (the same run given twice) is an error. Needs numpy, pandas and PyYAML (Debian:
python3-numpy python3-pandas python3-yaml)."""
import argparse
import collections
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
import vmflow  # noqa: E402
from vmflow import analysis, plot  # noqa: E402


def bracket(t):
    if t.hi is None:
        return "above %g (none of the x sampled)" % t.lo
    if t.lo is None:
        return "at or below %g (the smallest x sampled)" % t.hi
    return "(%g, %g]" % (t.lo, t.hi)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--x", required=True)
    ap.add_argument("--group", action="append", default=[])
    ap.add_argument("--where", action="append", default=[])
    ap.add_argument("--motile", action="store_true",
                    help="the threshold of motion instead: most seeds not non-motile (MSD(T/2) >= 1)")
    a = ap.parse_args()
    def counts(r):
        c = r.summary.get("classification")
        return c in ("ballistic", "sub-ballistic") if a.motile else c == "ballistic"
    warn = lambda m: print("threshold_table: " + m, file=sys.stderr)  # noqa: E731
    runs = plot.classified(plot.sweep_runs(a.runs, a.where, warn=warn), warn)
    if not runs:
        print("threshold_table: no usable runs", file=sys.stderr)
        return 1
    groups = collections.defaultdict(list)
    where = {}
    for r in runs:
        key, seed, x = tuple(r.col(c) for c in a.group), r.col("seed"), plot._x(r, a.x)
        if (key, seed, x) in where:   # the same point given twice (a sweep and its runs/*)
            raise vmflow.Error("seed %s has two runs at %s = %g%s (%s, %s): a seed votes once "
                               "at a point; give each run once" % (
                                   seed, a.x, x, "".join(", %s = %s" % kv for kv in zip(a.group, key)),
                                   where[(key, seed, x)], r.folder))
        where[(key, seed, x)] = r.folder
        groups[key].append((seed, x, counts(r)))
    notes = []
    head = list(a.group) + [
        "runs", "threshold", "grid step there", "seeds %s at each x" % ("motile" if a.motile else "ballistic"), "each seed's threshold",
        "seeds' spread"]
    rows = []
    for key in plot._groups(groups):
        pts = groups[key]
        t = analysis.threshold([(x, b) for _, x, b in pts])
        step = "%g" % round(t.hi - t.lo, 10) if t.lo is not None and t.hi is not None else "none (outside the grid)"
        at = collections.defaultdict(list)
        for _, x, b in pts:
            at[x].append(b)
        seen = ", ".join("%d/%d at %g" % (sum(at[x]), len(at[x]), x) for x in sorted(at))
        # the rule takes the smallest x with a majority; a majority lost above it is said
        lost = [x for x in sorted(at) if t.hi is not None and x > t.hi and not 2 * sum(at[x]) > len(at[x])]
        if lost:
            notes.append("%s: most seeds %s at %g but not at %s above it: the threshold is the "
                         "smallest x of a majority, and above it the majority is lost" % (
                             ", ".join("%s = %s" % kv for kv in zip(a.group, key)) or "the runs",
                             "motile" if a.motile else "ballistic", t.hi,
                             ", ".join("%g" % x for x in lost)))
        seeds = analysis.seed_thresholds(pts)
        order = sorted(seeds, key=plot._sort_key)
        each = ", ".join("%s: %s" % (s, bracket(seeds[s])) for s in order)
        his = [seeds[s].hi for s in order]
        if all(seeds[s].lo is not None and seeds[s].hi is not None for s in order):
            spread = "%g" % round(max(his) - min(his), 10)
        else:
            spread = "none (a seed's threshold lies outside the grid)"
        rows.append(list(key) + [str(len(pts)), bracket(t), step, seen, "seed " + each, spread])
    plot.print_table(head, rows, notes)
    return 0


if __name__ == "__main__":
    plot.tool_main(main, "threshold_table")
