#!/usr/bin/env python3
"""How much of each refresh a refresh of its dirty columns alone could skip (issue 26).

    bench/reach.py BUILD STATE... [--steps 10] [--callgrind] [--keep DIR]

BUILD is configured with -DFR_REACH_PROBES in CMAKE_C_FLAGS (which implies the kind probes
of -DFR_KIND_PROBES): at each refresh the friction plugin marks the columns of L that may
differ from the last refresh's (reach.c: M's changed columns and every ancestor of a
marked column in the new elimination tree or the old one), compares the factor with the
last one column by column and prints a line `fr_reach key=value ...` to stderr. Each STATE
(a periodic box, e.g. BUILD/scenes/periodic200x200_zeta0.1_t168.json.gz) is run with
`vmflow run configs/periodic_internal.yaml`, heun dt = 0.16, one thread, no observers, for
--steps steps. Per refresh the table gives: on the same ordering as the last refresh or
not, the rank-1 update steps since, the changed columns of M, and the dirty columns as a
share of n, of nnz(L) and of the multiply-adds sum_j c_j (c_j - 1) / 2 (the paths' mark,
the new tree's paths from the changed columns and from those whose parent or count
changed, in brackets), the wholly clean supernodes of each kind (one column, narrow 2-15,
wide 16 on), and the checks: clean columns whose pattern or bits differ from the last
factor's, in the fresh factor and in the factor as it stood before the refresh (after any
rank-1 updates since the last). With --callgrind the run goes under valgrind's callgrind
(AVX2 path: valgrind does not run AVX-512) and the inclusive instructions of the probes
split the refresh's numeric work and its schedule's walk by kind and by clean or dirty,
and the clean columns' patterns, made a second time by the probes, count the pattern
pass's share of them; the probes' own bookkeeping (fr_reach_mark, fr_reach_report with that
second pattern pass) is left out of the refresh's count. Instruction
counts do not depend on the machine's load. --keep DIR keeps the callgrind files and the
runs' folders.
"""
import argparse
import gzip
import os
import shutil
import re
import subprocess
import sys
import tempfile

SRC = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CONFIG = os.path.join(SRC, "configs", "periodic_internal.yaml")
SETS = ["integrator={plugin: heun, dt: 0.16}", "observers=[]"]
KINDS = ("col", "narrow", "wide")
FUNCS = (["fr_refresh", "fr_pattern", "fr_pattern_clean", "fr_counts", "fr_numeric_supernodal", "fr_reach_mark", "fr_reach_report",
          "vm_run_advance"]
         + ["%s_%s%s" % (w, k, c) for w in ("one", "walk") for k in KINDS for c in ("", "_clean")])


def die(msg):
    print("reach.py: " + msg, file=sys.stderr)
    sys.exit(2)


def parse(stderr):
    rows = []
    for line in stderr.splitlines():
        if line.startswith("fr_reach "):
            rows.append({k: float(v) for k, v in (t.split("=", 1) for t in line.split()[1:])})
    return rows


def inclusive(out):
    """each function's inclusive instructions in a callgrind file"""
    txt = subprocess.run(["callgrind_annotate", "--inclusive=yes", "--threshold=100", out],
                         capture_output=True, text=True, check=True).stdout
    incl = {}
    line_re = re.compile(r"^\s*([\d,]+) \([^)]*\)\s+\S*?:(\S+)")
    for line in txt.splitlines():
        mo = line_re.match(line)
        if mo:
            fn = mo.group(2).split("'")[0].split(".")[0]
            incl[fn] = incl.get(fn, 0) + int(mo.group(1).replace(",", ""))
    return incl


def pct(a, b):
    return "%.1f%%" % (100.0 * a / b) if b else "-"


def run(build, state, steps, grind, keep):
    out_dir = os.path.join(keep, os.path.basename(state).split(".json")[0])
    if state.endswith(".gz"):  # (vmflow run reads plain JSON)
        plain = out_dir + ".state.json"
        with gzip.open(state, "rb") as fin, open(plain, "wb") as fout:
            shutil.copyfileobj(fin, fout)
        state = plain
    cmd = [os.path.join(build, "vmflow"), "run", CONFIG, "-q", "-o", out_dir, "--overwrite",
           "--state", state, "--max-steps", str(steps), "--threads", "1"]
    for s in SETS:
        cmd += ["--set", s]
    env = dict(os.environ)
    cg = None
    if grind:
        cg = out_dir + ".callgrind"
        cmd = ["valgrind", "--tool=callgrind", "--callgrind-out-file=" + cg] + cmd
        env["VMFLOW_SIMD"] = "avx2"
    r = subprocess.run(cmd, cwd=SRC, capture_output=True, text=True, env=env)
    if r.returncode:
        die("%s failed (%d):\n%s" % (" ".join(cmd), r.returncode, r.stderr[-3000:]))
    rows = parse(r.stderr)
    if not rows:
        die("%s: no fr_reach lines: is %s built with -DFR_REACH_PROBES?" % (state, build))
    return rows, inclusive(cg) if cg else None


def table(name, rows):
    print("\n%s: %d refreshes, n = %d" % (name, len(rows), rows[0]["n"]))
    print("| refresh | same ordering | update steps since | changed columns | dirty of n "
          "[paths'] | of nnz(L) | of multiply-adds | clean supernodes: one column / narrow / "
          "wide | clean columns differing: pattern / bits (max rel.) / before the refresh |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        same = r["same"] > 0
        clean = " / ".join("%d of %d" % (r["clean_" + k], r["sn_" + k]) for k in KINDS)
        print("| %d | %s | %d | %s | %s [%s] | %s | %s | %s | %s |" % (
            r["refresh"], "yes" if same else "no (all dirty)", r["updates"],
            "%d" % r["changed"] if same else "-",
            pct(r["dirty"], r["n"]), pct(r["dirty_paths"], r["n"]),
            pct(r["dirty_lnz"], r["lnz"]), pct(r["dirty_flops"], r["flops"]),
            clean if same else "-",
            "%d / %d (%.2g) / %d" % (r["clean_pattern_differ"], r["clean_bits_differ"],
                                     r["clean_maxrel"], r["kept_differ"]) if same else "-"))
    same = [r for r in rows if r["same"] > 0]
    if not same:
        return
    tot = lambda key: sum(r[key] for r in same)
    print("\nover the %d refreshes on the same ordering as the last: changed columns %.0f a "
          "refresh; dirty %s of the columns [%s], %s of nnz(L) [%s], %s of the multiply-adds "
          "[%s]; clean columns differing from the last factor's: %d in pattern, %d in bits, %d "
          "in the factor as it stood before the refresh; "
          "dirty columns with the last factor's bits: %s of the dirty" % (
              len(same), tot("changed") / len(same), pct(tot("dirty"), tot("n")),
              pct(tot("dirty_paths"), tot("n")), pct(tot("dirty_lnz"), tot("lnz")),
              pct(tot("dirty_paths_lnz"), tot("lnz")), pct(tot("dirty_flops"), tot("flops")),
              pct(tot("dirty_paths_flops"), tot("flops")), tot("clean_pattern_differ"),
              tot("clean_bits_differ"), tot("kept_differ"),
              pct(tot("dirty_same_bits"), tot("dirty"))))
    for k in KINDS:
        print("  %-6s supernodes a refresh %.0f, wholly clean %s; their multiply-adds clean %s, "
              "entries clean %s" % (k, tot("sn_" + k) / len(same), pct(tot("clean_" + k), tot("sn_" + k)),
                                    pct(tot("clean_flops_" + k), tot("flops_" + k)),
                                    pct(tot("clean_lnz_" + k), tot("lnz_" + k))))
    print("  clean supernodes that were not a supernode of the last refresh: %.0f a refresh"
          % (tot("clean_moved") / len(same)))


def instructions(name, incl, rows):
    g = lambda f: incl.get(f, 0)
    probes = g("fr_reach_mark") + g("fr_reach_report")
    refresh = g("fr_refresh") - probes
    print("\n%s under callgrind: %d refreshes (%d on the same ordering), %d M instructions in "
          "the refreshes (the probes' %d M, their second pattern pass with them, left out), the run's steps %d M" % (
              name, len(rows), sum(r["same"] > 0 for r in rows), refresh / 1e6,
              probes / 1e6, g("vm_run_advance") / 1e6))
    print("| | M instructions, all | of them in wholly clean supernodes | clean share | of the "
          "refreshes |")
    print("|---|---|---|---|---|")
    total_clean = 0
    for w, label in (("one", "numeric"), ("walk", "the schedule's walk")):
        for k in KINDS:
            clean, dirty = g("%s_%s_clean" % (w, k)), g("%s_%s" % (w, k))
            total_clean += clean
            print("| %s: %s | %.1f | %.1f | %s | %s |" % (
                k, label, (clean + dirty) / 1e6, clean / 1e6, pct(clean, clean + dirty),
                pct(clean + dirty, refresh)))
    pat, pclean = g("fr_pattern"), g("fr_pattern_clean")
    total_clean += pclean
    print("| the patterns (fr_pattern; the clean columns' alone, run again) | %.1f | %.1f | %s "
          "| %s |" % (pat / 1e6, pclean / 1e6, pct(pclean, pat), pct(pat, refresh)))
    print("| the refresh | %.1f | %.1f | %s | |" % (refresh / 1e6, total_clean / 1e6,
                                                 pct(total_clean, refresh)))
    print("| (the counts pass before it, fr_counts) | %.1f | | | |" % (g("fr_counts") / 1e6))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("build")
    ap.add_argument("states", nargs="+")
    ap.add_argument("--steps", type=int, default=10)
    ap.add_argument("--callgrind", action="store_true")
    ap.add_argument("--keep")
    a = ap.parse_args()
    if a.steps < 1:
        die("--steps %d: must be >= 1" % a.steps)
    build = os.path.abspath(a.build)
    if not os.path.exists(os.path.join(build, "vmflow")):
        die("%s: no vmflow in it" % build)
    keep = os.path.abspath(a.keep) if a.keep else tempfile.mkdtemp(prefix="reach.")
    os.makedirs(keep, exist_ok=True)
    for st in a.states:
        if not os.path.exists(st):
            die("%s: no such state (bench/scaling.py --states-only makes the boxes)" % st)
        rows, incl = run(build, os.path.abspath(st), a.steps, a.callgrind, keep)
        name = os.path.basename(st)
        table(name, rows)
        if incl is not None:
            instructions(name, incl, rows)
        sys.stdout.flush()


if __name__ == "__main__":
    main()
