#!/usr/bin/env python3
"""The same sweep run by two builds, side by side: a Markdown table of the study's
observables seed by seed, their mean +- standard error over the seeds on each side, and the
difference of the means in units of two standard errors of that difference
(|mean_after - mean_before| / (2 sqrt(se_before^2 + se_after^2))): below 1, the two builds
agree within 2 standard errors (docs/physics.md, "The physics unchanged").

usage: before_after_table.py BEFORE AFTER [--names BEFORE_NAME,AFTER_NAME]

BEFORE and AFTER are sweep folders (their runs/*/summary.json: a campaign's harvest, e.g.
docs/data/study/exp1_internal_euler_before) or a single run folder each. Runs are paired
by their summary's seed. Only finished runs count; a run that did not finish, or a seed on
one side only, is named under the table and left out of that side's figures. A value a
summary does not have is "not recorded"; a mean of one seed has no standard error, and
then no difference in standard errors is given (said, not guessed). The T1 rate is the
run's T1s over the simulated time since its first log.csv row (a run from a state begins at
the state's time with none counted). Needs only the Python standard library.
"""
import argparse
import json
import math
import os
import signal
import statistics
import sys

from run_wall import log_rows

# label, how to read it from a summary (None: not recorded); runs() has checked that
# each key it reads (NUMBERS) is a finite number or null
ROWS = [
    ("beta", lambda s: s.get("msd_beta")),
    ("MSD prefactor a", lambda s: s.get("msd_a")),
    ("MSD(T/2)", lambda s: s.get("msd_at_half_window")),
    ("\\|v_bar\\|", lambda s: None if s.get("v_bar") is None else abs(s["v_bar"])),
    ("\\|<cos theta>\\|", lambda s: s.get("cos_theta_abs")),
    ("<theta~>", lambda s: s.get("theta_folded")),
    ("T1s per unit time", lambda s: (s["t1_count"] - s["_t1_0"]) / (s["time"] - s["_t0"])
     if s.get("t1_count") is not None and s.get("time") is not None and s["time"] > s["_t0"]
     else None),
]


def start_of(d):
    """(time, t1_count) of a run's first log.csv row: where it began (a run from a state
    begins at the state's time with no T1s counted), or (0, 0) without a log, said so"""
    for r in log_rows(d):
        try:
            t, n = float(r["time"]), float(r.get("t1_count") or 0)
        except (KeyError, TypeError, ValueError):
            continue
        if math.isfinite(t) and math.isfinite(n):
            return t, n, None
    return 0.0, 0.0, "no log.csv with a time: its T1 rate taken from t = 0"

# the summary keys ROWS reads: each a finite number or null in a finished run's summary
NUMBERS = ("msd_beta", "msd_a", "msd_at_half_window", "v_bar", "cos_theta_abs", "theta_folded",
           "t1_count", "time")


def runs(path, side):
    """{seed: summary} of the finished runs under path, and the runs left out (why)"""
    if os.path.isfile(os.path.join(path, "summary.json")):
        dirs = [path]
    elif os.path.isdir(os.path.join(path, "runs")):
        dirs = sorted(os.path.join(path, "runs", d) for d in os.listdir(os.path.join(path, "runs")))
    elif os.path.isfile(os.path.join(path, "sweep.tsv")):
        dirs = []  # a sweep none of whose runs has landed yet
    else:
        sys.exit("before_after_table.py: %s: neither a run folder (summary.json) nor a sweep "
                 "folder (sweep.tsv, runs/): expected one of them for the %s side" % (path, side))
    got, out = {}, []
    for d in dirs:
        f = os.path.join(d, "summary.json")
        if not os.path.isfile(f):
            out.append("left out: %s (%s): no summary.json (not run yet, or still running)" % (d, side))
            continue
        try:
            with open(f) as fh:
                s = json.load(fh)
        except (OSError, ValueError) as e:
            sys.exit("before_after_table.py: %s: cannot read it: %s" % (f, e))
        if not isinstance(s, dict):
            sys.exit("before_after_table.py: %s: holds a JSON %s: expected an object (a run's "
                     "summary)" % (f, type(s).__name__))
        if s.get("status") != "finished":
            out.append("left out: %s (%s): status %s, not finished" % (d, side, s.get("status")))
            continue
        if "stopped_by" in s:
            # vmflow writes stopped_by only for a run that stopped before its end, and
            # `vmflow run --resume` does not take such a summary for finished either
            out.append("left out: %s (%s): says finished but was stopped by %s" % (
                d, side, json.dumps(s["stopped_by"])))
            continue
        seed = s.get("seed")
        if isinstance(seed, (list, dict, bool)) or (isinstance(seed, float) and not math.isfinite(seed)):
            sys.exit("before_after_table.py: %s: seed is %s: expected a number or a name"
                     % (f, json.dumps(seed)))
        # a NaN would fall through every comparison and be counted within 2 standard
        # errors, a string would stop the table with a traceback, true would count as 1
        for k in NUMBERS:
            v = s.get(k)
            if v is not None and (isinstance(v, bool) or not isinstance(v, (int, float))
                                  or not math.isfinite(v)):
                sys.exit("before_after_table.py: %s: %s is %s: expected a finite number or "
                         "null (not recorded)" % (f, k, json.dumps(v)))
        if seed in got:
            sys.exit("before_after_table.py: %s: seed %s given twice on the %s side (%s and %s): "
                     "expected one run per seed" % (f, seed, side, got[seed]["_dir"], d))
        s["_dir"] = d
        s["_t0"], s["_t1_0"], why = start_of(d)
        if why:
            out.append("note: %s (%s): %s" % (d, side, why))
        got[seed] = s
    return got, out


def fmt(v):
    return "not recorded" if v is None else "%.4g" % v


def mean_se(vals):
    """mean and standard error of the mean (None with fewer than two values), or Nones"""
    vals = [v for v in vals if v is not None]
    if not vals:
        return None, None
    m = statistics.fmean(vals)
    return m, (statistics.stdev(vals) / math.sqrt(len(vals)) if len(vals) > 1 else None)


def table(before, after, names):
    seeds = sorted(set(before) | set(after), key=str)
    head = ["observable"] + ["seed %s, %s / %s" % (k, names[0], names[1]) for k in seeds] + \
        ["mean +- s.e., %s / %s" % tuple(names), "difference / 2 s.e."]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    beyond, unmeasured = [], []
    for label, get in ROWS:
        cells = [label]
        for k in seeds:
            b = get(before[k]) if k in before else None
            a = get(after[k]) if k in after else None
            cells.append("%s / %s" % (fmt(b) if k in before else "no run",
                                      fmt(a) if k in after else "no run"))
        mb, sb = mean_se([get(before[k]) for k in before])
        ma, sa = mean_se([get(after[k]) for k in after])
        side = lambda m, s: "not recorded" if m is None else \
            "%.4g +- %s" % (m, "%.2g" % s if s is not None else "n/a (one seed)")
        cells.append("%s / %s" % (side(mb, sb), side(ma, sa)))
        if None in (mb, ma, sb, sa):
            cells.append("n/a")
            unmeasured.append(label)
        elif sb == 0 and sa == 0:
            cells.append("0 (identical)" if mb == ma else "inf (no spread, different)")
            if mb != ma:
                beyond.append(label)
        else:
            r = abs(ma - mb) / (2 * math.sqrt(sb * sb + sa * sa))
            cells.append("%.2g" % r)
            if r >= 1:
                beyond.append(label)
        lines.append("| " + " | ".join(cells) + " |")
    cls = ["classification"] + ["%s / %s" % (before[k].get("classification", "not recorded") if k in before else "no run",
                                             after[k].get("classification", "not recorded") if k in after else "no run")
                                for k in seeds] + ["", ""]
    defects = ["watchdog defects"] + ["%s / %s" % (before[k].get("watchdog_defects", "not recorded") if k in before else "no run",
                                                   after[k].get("watchdog_defects", "not recorded") if k in after else "no run")
                                      for k in seeds] + ["", ""]
    lines.append("| " + " | ".join(cls) + " |")
    lines.append("| " + " | ".join(str(c) for c in defects) + " |")
    return lines, beyond, unmeasured


def main():
    signal.signal(signal.SIGPIPE, signal.SIG_DFL)  # a reader that stops early (| head) ends it quietly
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("before")
    ap.add_argument("after")
    ap.add_argument("--names", default="before,after",
                    help="what to call the two sides (default: before,after)")
    a = ap.parse_args()
    names = a.names.split(",")
    if len(names) != 2 or not all(names):
        sys.exit("before_after_table.py: --names %r: expected two names with a comma between" % a.names)
    before, out_b = runs(a.before, names[0])
    after, out_a = runs(a.after, names[1])
    if not before or not after:
        sys.exit("before_after_table.py: no finished run on the %s side: nothing to compare "
                 "(%s)" % (names[0] if not before else names[1], "; ".join(out_b + out_a) or "no runs"))
    lines, beyond, unmeasured = table(before, after, names)
    print("\n".join(lines))
    notes = out_b + out_a
    one = sorted(set(before) ^ set(after), key=str)
    if one:
        notes.append("seed(s) on one side only: %s (counted on their side)" % ", ".join(map(str, one)))
    print()
    compared = len(ROWS) - len(unmeasured)
    if beyond:
        print("Beyond 2 standard errors: %s." % ", ".join(beyond))
    elif compared:
        print("Within 2 standard errors: all %d observables compared." % compared)
    if unmeasured:
        print("Not compared (a side has no value, or one seed and so no standard error): %s."
              % ", ".join(unmeasured))
    for n in notes:
        print("- " + n)


if __name__ == "__main__":
    main()
