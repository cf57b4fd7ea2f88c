#!/usr/bin/env python3
"""What the study's full sweeps cost, from what single runs were measured to cost.

Every run of every sweep file given is expanded (vmflow sweep expand) and its resolved
pipeline read: its cells, and per stage the dissipation model, the integrator, the activity
and the stage's length. A stage costs its length times the milliseconds per unit of simulated
time measured for runs of that kind on this machine (two at a time on two cores, observers
included):

  internal dissipation, 48 x 14, against zeta: the cost sweeps (configs/study/
      cost_threshold.yaml, from rest to 1e4; cost_threshold_full.yaml, full protocol, where
      it has the activity: its whole-run figure, storms included), for heun 0.16 and Euler;
  substrate friction, mixed dissipation, Ny = 8 and 20, the stripe: the validation sweeps
      (configs/study/validate_fast*.yaml, zeta = 0.1, to 6000), per method;
  a channel of Nx cells along x: in proportion to Nx / 48.

It prints, per sweep, the runs, the core-hours with the pipelines' own integrators and with
the study's Euler dt = 0.01 throughout, and the longest run. The periodic tissue (its own
sizes and T1 rates) is left out and said so: bench/scaling.py costs its runs.

A run of a SWEEP_DIR named as one of a SWEEP_DIR given before it on the command line with
the same folder name (a run measured again, e.g. one that overlapped other work on the
machine) replaces it: two folders of one name are one sweep's runs, not two sweeps to
average (a before and an after build go in separate invocations).

usage: study_cost.py --vmflow build/vmflow --measured SWEEP_DIR... -- SWEEP.yaml...
"""
import argparse
import math
import os
import subprocess
import sys
import tempfile

import yaml

import sweep_runs


def runs_of(d):
    """(row of sweep.tsv, summary) for every finished run of a sweep folder"""
    return [(row, s) for row, s, _ in sweep_runs.runs(d)
            if s.get("status") == "finished" and s.get("time")]


def ms_per_unit(s):
    return 1e3 * s["wall_seconds"] / s["time"]


def mean(xs):
    xs = [x for x in xs if x is not None]
    return sum(xs) / len(xs) if xs else None


class Costs:
    """milliseconds per unit time by (kind, method[, zeta]) from the measured sweeps"""

    def __init__(self, dirs):
        self.curve = {}   # (method) -> {zeta: ms}, internal 48 x 14
        self.full = {}    # zeta -> ms, full-protocol internal runs (heun0.16)
        self.scene = {}   # (scene, method) -> ms, zeta = 0.1
        # a run measured again (a later folder of the same sweep's name, e.g. one that
        # overlapped other work on the machine, run again) counts once: its last measure
        last = {}
        for d in dirs:
            for row, s in runs_of(d):
                last[(os.path.basename(os.path.normpath(d)), row["name"])] = (row, s)
        for row, s in last.values():
            m = row.get("method")
            if "forces.1.zeta" in row and m:
                z = float(row["forces.1.zeta"])
                if s["time"] >= 1e5:
                    self.full.setdefault(z, []).append(ms_per_unit(s))
                else:
                    self.curve.setdefault(m, {}).setdefault(z, []).append(ms_per_unit(s))
            elif "scene" in row and m:
                self.scene.setdefault((row["scene"], m), []).append(ms_per_unit(s))
        for m in self.curve:
            self.curve[m] = {z: mean(v) for z, v in self.curve[m].items()}
        self.full = {z: mean(v) for z, v in self.full.items()}
        self.scene = {k: mean(v) for k, v in self.scene.items()}

    def internal(self, method, zeta):
        if method == "heun0.16" and zeta in self.full:
            return self.full[zeta]
        c = self.curve[method]
        zs = sorted(c)
        z = min(max(zeta, zs[0]), zs[-1])
        for a, b in zip(zs, zs[1:]):
            if a <= z <= b:
                return c[a] + (c[b] - c[a]) * (z - a) / (b - a) if b > a else c[a]
        return c[zs[0]]

    def get(self, scene, method):
        v = self.scene.get((scene, method))
        if v is None:
            raise KeyError("no measured runs of scene %s with %s" % (scene, method))
        return v


def method_of(integ):
    """euler0.01, heun0.16, ...: the labels the measured sweeps give their methods"""
    return "%s%g" % (integ["plugin"], float(integ.get("dt", 0)))


def stage_cost(costs, pl, st, euler_only):
    """ms per unit time of one stage of pipeline pl (st: the stage's own set applied)"""
    nx, ny = pl["tissue"]["cells"]
    diss, integ = st["dissipation"], st["integrator"]
    meth = "euler0.01" if euler_only else method_of(integ)
    zeta = st["zeta"]
    if pl["boundary"]["plugin"] == "stripe":
        return costs.get("stripe", "euler" if meth == "euler0.01" else "heun")
    model = diss["plugin"]
    if model == "mixed" and float(diss.get("xi", 0)) <= 1e-3 and meth in ("euler0.01",
                                                                           "heun0.16"):
        model = "internal"  # eta-dominated: the validation's xi = 1e-5 costs as internal
    if model == "internal":
        if meth not in ("euler0.01", "heun0.16"):
            raise KeyError("no cost measured for internal with %s" % meth)
        c = costs.internal(meth, zeta)
        if ny != 14:
            sc = {8: "ny8", 20: "ny20"}[ny]
            short = "euler" if meth == "euler0.01" else "heun"
            c *= costs.get(sc, short) / costs.get("base", short)
    elif model == "substrate":
        c = costs.get("substrate", "euler" if meth == "euler0.01" else meth)
    else:  # mixed: the mean of the measured xi = 0.1 and 1
        m = "euler" if meth == "euler0.01" else meth
        c = mean([costs.get("xi0.1", m), costs.get("xi1", m)])
        if ny != 14:
            raise KeyError("no cost measured for mixed at Ny = %d" % ny)
    return c * nx / 48


def run_cost(costs, pl, euler_only):
    """seconds of one run"""
    t0, total = 0.0, 0.0
    base = {"dissipation": pl["dissipation"], "integrator": pl["integrator"],
            "zeta": pl["forces"][1]["zeta"] if len(pl["forces"]) > 1 else 0}
    for stg in pl["stages"]:
        st = dict(base)
        s = stg.get("set") or {}
        if "dissipation" in s:
            st["dissipation"] = {**base["dissipation"], **s["dissipation"]}
        if "integrator" in s:
            st["integrator"] = {**base["integrator"], **s["integrator"]}
        if "forces.1.zeta" in s:
            st["zeta"] = s["forces.1.zeta"]
        elif "forces" in s and len(s["forces"]) > 1 and "zeta" in s["forces"][1]:
            st["zeta"] = s["forces"][1]["zeta"]
        if isinstance(st["zeta"], list):
            st["zeta"] = max(st["zeta"])
        until = float(stg["until"])
        total += (until - t0) * stage_cost(costs, pl, st, euler_only) / 1e3
        t0 = until
    return total


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--vmflow", default="build/vmflow")
    ap.add_argument("--measured", nargs="+", required=True)
    ap.add_argument("sweeps", nargs="+")
    a = ap.parse_args()
    costs = Costs(a.measured)
    print("| sweep | runs | core-hours, its integrators | core-hours, Euler 0.01 throughout "
          "| ratio | longest run |")
    print("|---|---|---|---|---|---|")
    tot_new = tot_old = 0
    for f in a.sweeps:
        with tempfile.TemporaryDirectory() as tmp:
            p = subprocess.run([a.vmflow, "sweep", "expand", f, "-o", tmp],
                               stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
            if p.returncode:
                sys.exit(p.stderr)
            names = sorted(os.listdir(os.path.join(tmp, "runs")))
            pls = [yaml.safe_load(open(os.path.join(tmp, "runs", n, "pipeline.yaml")))
                   for n in names]
        if any(pl["boundary"]["plugin"] == "periodic" for pl in pls):
            print("| %s | %d | (periodic tissue: bench/scaling.py) | | | |"
                  % (os.path.basename(f), len(pls)))
            continue
        try:
            new = [run_cost(costs, pl, False) for pl in pls]
            old = [run_cost(costs, pl, True) for pl in pls]
        except KeyError as e:
            print("| %s | %d | (%s) | | | |" % (os.path.basename(f), len(pls), e.args[0]))
            continue
        tot_new += sum(new)
        tot_old += sum(old)
        print("| %s | %d | %.1f | %.1f | %.2f | %.0f min |"
              % (os.path.basename(f), len(pls), sum(new) / 3600, sum(old) / 3600,
                 sum(new) / sum(old), max(new) / 60))
    print("| all above | | %.0f | %.0f | %.2f | |" % (tot_new / 3600, tot_old / 3600,
                                                     tot_new / tot_old if tot_old else math.nan))


if __name__ == "__main__":
    main()
