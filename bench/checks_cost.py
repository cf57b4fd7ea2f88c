#!/usr/bin/env python3
"""The checks' cost on the 48 x 14 rows of `make bench`, in instructions (callgrind).

    bench/checks_cost.py BUILD [--scenes DIR] [--rows NAME,...] [--keep DIR]

Each row runs BUILD/vmflow_bench with the bench row's settings from its developed state
(DIR: $VMFLOW_SCENES, else BUILD/scenes; bench/make_scenes.sh makes them), no warm-up,
under valgrind's callgrind, and prints per step: the checks, the step, their share, and
the looks' share of the checks. The checks are the inclusive counts of may_have_turned
(the turn-over looks), turned_over, unsound_cells (with cell_quick_sound or cell_margin,
and vm_cell_defect), undo_save, cells_simple (a look's cells known simple, cell_margin
where one is not known yet) and t1_kept less its done hook (the dissipation's, not a
check); the step is vm_run_advance. t1.c keeps those functions out of line (T1_CHECK) so
that the counts are theirs. Instruction counts do not depend on the machine's load:
this is the method of docs/physics.md's "What the checks cost". --keep DIR keeps the
callgrind files (DIR/ROW.out). Needs valgrind and callgrind_annotate.
"""
import argparse
import os
import re
import subprocess
import sys
import tempfile

C = "configs/channel_internal.yaml"
P = "dissipation.profile=true"
E = "integrator={plugin: euler, dt: 0.01}"
ROWS = [  # name, label, config, sets, state, steps
    ("flowing-heun", "flowing channel, heun 0.16", C,
     [P, "integrator={plugin: heun, dt: 0.16}"], "channel48x14_zeta0.1_flowing.json", 300),
    ("flowing-euler", "flowing channel, Euler 0.01", C, [P, E],
     "channel48x14_zeta0.1_flowing.json", 1500),
    ("storm-heun", "T1 storm, heun 0.08", C,
     [P, "forces.1.zeta=0.04", "integrator={plugin: heun, dt: 0.08}"],
     "channel48x14_zeta0.04_t1storm.json", 300),
    ("storm-euler", "T1 storm, Euler 0.01", C, [P, "forces.1.zeta=0.04", E],
     "channel48x14_zeta0.04_t1storm.json", 1500),
    ("lattice-euler", "channel from the lattice, Euler 0.01", C, [P, E], None, 1500),
    ("substrate-euler", "substrate channel, Euler 0.01", "configs/channel_substrate.yaml", [],
     "channel48x14_substrate_t2000.json", 1500),
]
CHECKS = ("may_have_turned", "turned_over", "unsound_cells", "undo_save", "t1_kept",
          "cells_simple")
# what t1_kept calls that is part of the checks (the rest is its done hook)
KEPT_OWN = ("due_mark_t1", "list_mark_t1", "scan_mark_t1", "cells_renew")


def counts(out):
    """inclusive count of each function, and t1_kept's callees' counts"""
    txt = subprocess.run(["callgrind_annotate", "--inclusive=yes", "--tree=calling",
                          "--threshold=100", out],
                         capture_output=True, text=True, check=True).stdout
    incl, kept_callees, cur = {}, {}, None
    line_re = re.compile(r"^\s*([\d,]+) \([^)]*\)\s+([*>])\s+\S*?:(\S+)")
    for line in txt.splitlines():
        mo = line_re.match(line)
        if not mo:
            continue
        n, mark, fn = int(mo.group(1).replace(",", "")), mo.group(2), mo.group(3)
        fn = fn.split("'")[0].split(".")[0]  # a clone (.isra.0) counts as its function
        if mark == "*":
            cur = fn
            incl[fn] = incl.get(fn, 0) + n
        elif cur == "t1_kept":
            kept_callees[fn] = kept_callees.get(fn, 0) + n
    return incl, kept_callees


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("build")
    ap.add_argument("--scenes", default=None)
    ap.add_argument("--rows", default=None, help="comma-separated row names")
    ap.add_argument("--keep", default=None)
    a = ap.parse_args()
    build = os.path.abspath(a.build)
    src = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    scenes = a.scenes or os.environ.get("VMFLOW_SCENES") or os.path.join(build, "scenes")
    want = a.rows.split(",") if a.rows else [r[0] for r in ROWS]
    unknown = [w for w in want if w not in [r[0] for r in ROWS]]
    if unknown:
        sys.exit("checks_cost.py: unknown row %s; known: %s"
                 % (", ".join(unknown), ", ".join(r[0] for r in ROWS)))
    # a check that is no function of this build (inlined, renamed: built without T1_CHECK)
    # would count as 0, as one a row never calls does: refused, named
    lib = os.path.join(build, "libvmflow.so")
    syms = subprocess.run(["nm", lib], capture_output=True, text=True)
    have = {ln.split()[-1].split(".")[0] for ln in syms.stdout.splitlines() if ln.strip()}
    missing = [fn for fn in CHECKS if fn not in have]
    if syms.returncode:
        sys.exit("checks_cost.py: %s: cannot list its functions (nm: %s)" % (lib, syms.stderr.strip()))
    if missing:
        sys.exit("checks_cost.py: %s: no function %s: the checks' functions must be out of "
                 "line (t1.c's T1_CHECK) for their counts to be theirs" % (lib, ", ".join(missing)))
    keep = a.keep or tempfile.mkdtemp(prefix="checks_cost.")
    os.makedirs(keep, exist_ok=True)
    print("| scene (steps) | checks a step | step | share | looks of the checks |")
    print("|---|---|---|---|---|")
    for name, label, cfg, sets, state, steps in ROWS:
        if name not in want:
            continue
        out = os.path.join(keep, name + ".out")
        cmd = ["valgrind", "--tool=callgrind", "--callgrind-out-file=" + out,
               os.path.join(build, "vmflow_bench"), cfg]
        for s in sets:
            cmd += ["--set", s]
        if state:
            path = os.path.join(scenes, state)
            if not os.path.exists(path):
                sys.exit("checks_cost.py: %s: no such state (bench/make_scenes.sh makes it)"
                         % path)
            cmd += ["--state", path]
        cmd += ["--steps", str(steps), "--warmup", "0"]
        r = subprocess.run(cmd, cwd=src, capture_output=True, text=True)
        if r.returncode:
            sys.exit("checks_cost.py: %s failed (%d):\n%s" % (name, r.returncode, r.stderr[-2000:]))
        incl, kept = counts(out)
        if "vm_run_advance" not in incl:
            sys.exit("checks_cost.py: %s: no vm_run_advance in %s" % (name, out))
        done = sum(n for fn, n in kept.items() if fn not in KEPT_OWN)
        checks = sum(incl.get(fn, 0) for fn in CHECKS) - done
        step = incl["vm_run_advance"]
        looks = incl.get("may_have_turned", 0)
        print("| %s (%d) | %.0f k | %.3f M | %.1f%% | %s |"
              % (label, steps, checks / steps / 1e3, step / steps / 1e6, 100.0 * checks / step,
                 "%.0f%%" % (100.0 * looks / checks) if checks else "no checks"), flush=True)


if __name__ == "__main__":
    main()
