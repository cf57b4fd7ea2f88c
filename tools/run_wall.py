"""A finished run's wall time, whichever build ran it (the Python tools' one home for the
rule; `vmflow sweep status` applies the same in core/cli/sweep.c).

summary.json's `wall_seconds` counts every invocation of a resumed run, except where the
build that ran it counted its last invocation only (builds before commit a4c7733, e.g.
7ef78a1's, which the campaign's "before" sweeps run). The summary then holds less than the
invocations' own figures in log.csv, whose `wall_seconds` column starts again from 0 at
each invocation, and the sum of each invocation's last row is taken instead: a lower
bound (an invocation's time after its last row, up to the checkpoint it was stopped at,
is in no file). Plain Python: any python3 imports it.
"""
import csv
import math
import os


def log_rows(run):
    """a run folder's log.csv as dicts, or [] without one"""
    try:
        with open(os.path.join(run, "log.csv"), newline="") as f:
            return list(csv.DictReader(f))
    except OSError:
        return []


def number(x):
    """x as a finite float, else None (a null, an empty cell, a NaN)"""
    try:
        v = float(x)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def invocations(rows):
    """each invocation's last wall_seconds in a run's log rows (the column restarts at
    each resume)"""
    walls = [w for w in (number(r.get("wall_seconds")) for r in rows) if w is not None]
    ends = [a for a, b in zip(walls, walls[1:]) if b < a]
    return ends + walls[-1:]


def cumulative(rows):
    """the log rows' (time, wall seconds since the run began, invocation) where both are
    numbers: each invocation's wall_seconds plus the invocations' before it (their last
    rows, so a lower bound past the first resume)"""
    out, offset, prev, inv = [], 0.0, None, 0
    for r in rows:
        t, w = number(r.get("time")), number(r.get("wall_seconds"))
        if t is None or w is None:
            continue
        if prev is not None and w < prev:
            offset += prev
            inv += 1
        prev = w
        out.append((t, offset + w, inv))
    return out


def run_wall(summary, rows):
    """(seconds or None, 1 if a lower bound from log.csv) for a finished run's summary
    (a dict) and its log rows"""
    w = number(summary.get("wall_seconds"))
    ends = invocations(rows)
    if len(ends) > 1 and (w is None or w < sum(ends)):
        return sum(ends), 1
    return w, 0
