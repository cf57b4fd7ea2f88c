#!/usr/bin/env python3
"""The refining sweep of a threshold campaign: from a coarse sweep's finished runs, the
threshold of each group placed in (lo, hi] (vmflow.analysis.threshold: the smallest x at
which most seeds are ballistic), and a new sweep file that samples the inside of every
bracket wider than --step at that step, with the coarse sweep's base, settings and seeds.

usage: refine_threshold.py COARSE.yaml RESULTS_DIR --x KEY --group KEY [--step S] -o OUT.yaml

COARSE.yaml is the coarse sweep file; RESULTS_DIR holds its sweep.tsv and results.csv (a
campaign's harvested folder, docs/data/study/NAME, or the sweep folder itself after
`vmflow sweep collect`). Every run of sweep.tsv must have ended: a bracket drawn from part
of the seeds would move when the rest land. A run that failed in an error of its own (status
"failed": a sweep does not run it again) is left out of the brackets and named, and so is a
finished run without a classification ("undetermined"). Prints each group's bracket; a group whose
threshold lies outside the coarse grid is named and gets no points (widen the grid).
Needs PyYAML (Debian: python3-yaml)."""
import argparse
import csv
import importlib.util
import os
import sys

# vmflow.analysis alone (plain Python): importing the package would need numpy
_spec = importlib.util.spec_from_file_location("vmflow_analysis", os.path.join(
    os.path.dirname(os.path.abspath(__file__)), "..", "python", "vmflow", "analysis.py"))
_analysis = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_analysis)
threshold = _analysis.threshold


def fail(msg):
    sys.exit("refine_threshold.py: " + msg)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("coarse")
    ap.add_argument("results")
    ap.add_argument("--x", required=True, help="the swept key, e.g. forces.1.zeta")
    ap.add_argument("--group", required=True, help="one threshold per value, e.g. forces.0.p0")
    ap.add_argument("--step", type=float, default=0.01, help="the spacing wanted (default 0.01)")
    ap.add_argument("-o", dest="out", required=True)
    a = ap.parse_args()
    try:
        import yaml
    except ImportError:
        fail("needs PyYAML (apt-get install python3-yaml; /usr/bin/python3 has it)")
    if not a.step > 0:
        fail("--step %g: expected a positive spacing" % a.step)
    try:
        with open(a.coarse) as f:
            coarse = yaml.safe_load(f)
        with open(os.path.join(a.results, "sweep.tsv"), newline="") as f:
            planned = [r["name"] for r in csv.DictReader(f, delimiter="\t")]
        with open(os.path.join(a.results, "results.csv"), newline="") as f:
            rows = list(csv.DictReader(f))
    except (OSError, yaml.YAMLError) as e:
        fail(str(e))
    if not isinstance(coarse, dict) or "base" not in coarse:
        fail("%s: not a sweep file (no base:)" % a.coarse)
    done = {r["name"]: r for r in rows if r.get("status") == "finished"}
    # failed: ended in an error of its own (the watchdog's stop at a defect), which a rerun
    # repeats: a sweep never runs it again, so it is left out of the brackets (named), not
    # waited for
    failed = [r["name"] for r in rows if r.get("status") == "failed" and r["name"] in planned]
    missing = [n for n in planned if n not in done and n not in failed]
    if missing:
        fail("%d of %d runs of %s are not finished (%s%s): refine after they land"
             % (len(missing), len(planned), a.results, ", ".join(missing[:3]),
                ", ..." if len(missing) > 3 else ""))
    if failed:
        print("left out of the brackets: %d run%s that failed in an error of %s own (%s): "
              "not measurements (vmflow.log of each says why)"
              % (len(failed), "" if len(failed) == 1 else "s", "its" if len(failed) == 1 else "their",
                 ", ".join(failed)))
    for k in (a.x, a.group):
        if k not in rows[0]:
            fail("%s: no column %s in results.csv (columns: %s)" % (a.results, k, ", ".join(rows[0])))
    def value(text):
        try:
            return float(text)
        except ValueError:
            return text
    # a finished run with no class (summary.json's "undetermined": too few samples in its
    # window) measured nothing: no vote against, so left out of the brackets and named
    unclassed = sorted(n for n, r in done.items() if r.get("classification") not in _analysis.CLASSES)
    if unclassed:
        print("left out of the brackets: %d run%s without a classification (%s): measured nothing"
              % (len(unclassed), "" if len(unclassed) == 1 else "s", ", ".join(unclassed)))
    groups = {}
    for r in done.values():
        if r["name"] in unclassed:
            continue
        x = value(r[a.x])
        if not isinstance(x, float):
            fail("%s: run %s has %s = %r: expected a number" % (a.results, r["name"], a.x, r[a.x]))
        groups.setdefault(value(r[a.group]), []).append((x, r.get("classification") == "ballistic"))
    cases = {}
    def show(v):
        return "%g" % v if isinstance(v, float) else v
    for g in sorted(groups, key=lambda v: (isinstance(v, str), v)):
        t = threshold(groups[g])
        if t.hi is None:
            print("%s = %s: no %s sampled has most seeds ballistic (largest %g): widen the grid" % (a.group, show(g), a.x, t.lo))
            continue
        if t.lo is None:
            print("%s = %s: most seeds ballistic at the smallest %s sampled (%g): widen the grid" % (a.group, show(g), a.x, t.hi))
            continue
        n = int(round((t.hi - t.lo) / a.step))
        inside = [round(t.lo + i * a.step, 10) for i in range(1, n)]
        print("%s = %s: threshold in (%g, %g]%s" % (a.group, show(g), t.lo, t.hi,
              ": new points " + ", ".join("%g" % v for v in inside) if inside else ", placed within %g" % a.step))
        for v in inside:
            cases["%s_%s_%s_%g" % (a.group.split(".")[-1], show(g), a.x.split(".")[-1], v)] = {a.group: g, a.x: v}
    if not cases:
        print("refine_threshold.py: every threshold is placed within %g (or outside the grid): no sweep written" % a.step)
        return
    base = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(a.coarse)), coarse["base"]))
    out = {"vmflow_sweep": coarse.get("vmflow_sweep", 1),
           "base": os.path.relpath(base, os.path.dirname(os.path.abspath(a.out)))}
    for k in ("set", "seeds", "plots"):
        if k in coarse:
            out[k] = coarse[k]
    out["vary"] = [{"label": "point", "cases": cases}]
    head = ("# The refining sweep of %s, written by tools/refine_threshold.py from the %d finished\n"
            "# runs in %s: each group's threshold bracket sampled at %s = %g.\n"
            % (os.path.basename(a.coarse), len(done), a.results, a.x, a.step))
    if os.path.exists(a.out):
        fail("%s exists: a sweep file is never overwritten (a campaign may have expanded it)" % a.out)
    with open(a.out, "w") as f:
        f.write(head)
        yaml.safe_dump(out, f, sort_keys=False, default_flow_style=None)
    print("refine_threshold.py: %d points x %s seeds -> %s" % (len(cases), out.get("seeds", 1), a.out))


if __name__ == "__main__":
    main()
