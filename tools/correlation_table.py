#!/usr/bin/env python3
"""The correlation lengths of C_v(R) and C_Q(R) across runs (experiment 5), as a Markdown
table: one row per combination of the --group columns, the length of each run's
correlations.csv (vmflow.analysis.correlation_length: where C first falls to 1/e,
docs/model.md), their mean and standard error over the runs that share the group (seeds),
and C_v at --at (default R = 10).

usage: correlation_table.py SWEEP_DIR | RUN_DIR... [--group COL]... [--where COL=VALUE]...
                            [--at R]

SWEEP_DIR, RUN_DIR, COL and --where as for tools/plot_sweep.py (the same runs: one that
did not finish is named and left out). A run whose C stays above 1/e over its whole table
has no length: the cell says "none" and the notes under the table say why (the length is
longer than the table reaches), never the table's last R; a group with such a run has no
mean. Needs numpy, pandas and PyYAML (Debian: python3-numpy python3-pandas python3-yaml)."""
import argparse
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
import vmflow  # noqa: E402
from vmflow import analysis, plot  # noqa: E402


def _mean(vals):
    """'m +- se (v1, v2, ...)' of lengths, or the one value"""
    if len(vals) == 1:
        return "%.3g" % vals[0]
    m = sum(vals) / len(vals)
    se = math.sqrt(sum((v - m) ** 2 for v in vals) / (len(vals) - 1) / len(vals))
    return "%.3g +- %.2g (%s)" % (m, se, ", ".join("%.3g" % v for v in vals))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--group", action="append", default=[])
    ap.add_argument("--where", action="append", default=[])
    ap.add_argument("--at", type=float, default=10, help="also report C_v at this R (default 10)")
    a = ap.parse_args()
    runs = plot.sweep_runs(a.runs, a.where, warn=lambda m: print("correlation_table: " + m, file=sys.stderr))
    groups, notes = {}, []
    for r in runs:
        t = r.arrays("correlations")
        key = tuple(r.col(c) for c in a.group)
        g = groups.setdefault(key, {"runs": 0, "C_v": [], "C_Q": [], "none": {"C_v": 0, "C_Q": 0}, "at": []})
        g["runs"] += 1
        if t is None:
            notes.append("%s: no correlations.csv (did the run have the correlations observer, "
                         "and reach its window?)" % r.folder)
            g["none"]["C_v"] += 1
            g["none"]["C_Q"] += 1
            continue
        missing = [c for c in ("R", "C_v", "C_Q") if c not in t]
        if missing:
            raise vmflow.Error("%s: correlations.csv has no column %s (columns: %s)"
                               % (r.folder, ", ".join(missing), ", ".join(t)))
        for c in ("C_v", "C_Q"):
            ell, why = analysis.correlation_length_why(t["R"], t[c], c)
            if ell is None:
                g["none"][c] += 1
                notes.append("%s: no %s length: %s" % (r.folder, c, why))
            else:
                g[c].append(ell)
        at = [cv for R, cv in zip(t["R"], t["C_v"]) if R == a.at and not math.isnan(cv)]
        g["at"].append(at[0] if at else None)
        if not at:
            notes.append("%s: no C_v(%g): the table has no pairs at R = %g" % (r.folder, a.at, a.at))
    if not groups:
        print("correlation_table: no usable runs", file=sys.stderr)
        return 1
    head = list(a.group) + ["runs", "C_v length", "C_Q length", "C_v(%g)" % a.at]
    rows = []
    for key in plot._groups(groups):
        g = groups[key]
        cells = list(key) + [str(g["runs"])]
        for c in ("C_v", "C_Q"):
            n = g["none"][c]
            cells.append(_mean(g[c]) if not n else
                         "none (%d of %d runs: below)" % (n, g["runs"]) if g["runs"] > 1 else "none (below)")
        at = g["at"]
        cells.append(_mean(at) if at and None not in at else "none (below)")
        rows.append(cells)
    plot.print_table(head, rows, notes)
    return 0


if __name__ == "__main__":
    plot.tool_main(main, "correlation_table")
