#!/usr/bin/env bash
# A tiny sweep (2 activities x 2 seeds, a few hundred steps each) through Snakemake on
# this machine: expand, run, collect, check the CSV; then kill Snakemake midway through
# a second sweep, start it again, and check that it finishes without redoing done runs.
# usage: sweep.sh BUILD_DIR SOURCE_DIR
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
B=$1 S=$(cd "$2" && pwd) V=$(cd "$1" && pwd)/vmflow
command -v snakemake >/dev/null || skip "snakemake not installed (apt-get install snakemake)"
# the shared fixture, its base made absolute for this scratch copy
TINY=$T/tiny.yaml
sed "s#^base: .*#base: $S/configs/channel_internal.yaml#" "$S/tests/data/tiny_sweep.yaml" >"$TINY"
"$V" sweep expand "$TINY" -o "$T/sw" >"$T/expand.log" 2>&1 && ok || { bad "expand"; cat "$T/expand.log"; }
[ "$(ls "$T/sw/runs" | wc -l)" = 4 ] && ok || bad "expected 4 run folders"
# no vmflow=: the binary that expanded the sweep (sw/vmflow.path) runs it
snakemake -s "$S/workflow/Snakefile" --config sweep="$T/sw" --cores 2 -q \
	>"$T/snake.log" 2>&1 && ok || { bad "snakemake"; tail -20 "$T/snake.log"; }
python3 - "$T/sw/results.csv" <<'PY' && ok || bad "results.csv"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) == 4, len(rows)
for r in rows:
    assert r["status"] == "finished", r
    assert r["forces.1.zeta"] in ("0.05", "0.1") and r["seed"] in ("1", "2")
    float(r["v_bar"]); float(r["msd_beta"])
assert len({(r["forces.1.zeta"], r["seed"]) for r in rows}) == 4
PY
"$V" sweep status "$T/sw" | grep -q "4 done" && ok || bad "status: $("$V" sweep status "$T/sw")"
# the mean wall time: a summary that counts a resumed run's last invocation only (builds
# before wall_seconds added up over resumes) is less than its log.csv's invocations (that
# column starts again at each resume): their sum is taken, said to be a lower bound; a
# summary without a wall time is left out of the mean, and said so
"$V" sweep status "$T/sw" | grep -q "at least" && bad "a lower bound where every summary counts its run: $("$V" sweep status "$T/sw")" || ok
cp -r "$T/sw" "$T/swold"
python3 - "$T/swold/runs" <<'PY'
import json, os, sys
runs = sorted(os.listdir(sys.argv[1]))
d = os.path.join(sys.argv[1], runs[0])
with open(d + "/log.csv", "w") as f:  # two invocations: 1000 s, then 250 s from 0 again
    f.write("time,step,wall_seconds\n0,0,0.001\n10,1000,500\n20,2000,1000\n30,3000,100\n40,4000,250\n")
s = json.load(open(d + "/summary.json"))
s["wall_seconds"] = 250.0
json.dump(s, open(d + "/summary.json", "w"))
d = os.path.join(sys.argv[1], runs[1])
s = json.load(open(d + "/summary.json"))
del s["wall_seconds"]
json.dump(s, open(d + "/summary.json", "w"))
PY
"$V" sweep status "$T/swold" >"$T/swold.log"
grep -q "^mean wall time per run at least [0-9]* s" "$T/swold.log" && grep -q "(1 of the 3 runs timed from log.csv" "$T/swold.log" &&
	grep -q "(1 finished run without a wall time" "$T/swold.log" &&
	[ "$(sed -n 's/^mean wall time per run at least \([0-9]*\) s.*/\1/p' "$T/swold.log")" -ge 416 ] && ok ||
	bad "status with a last-invocation summary (want at least 1250 / 3 s): $(cat "$T/swold.log")"
# finished runs of tissues of other sizes give no time left for the runs to go
cp -r "$T/sw" "$T/swsize"
python3 - "$T/swsize/runs" <<'PY'
import json, os, sys
runs = sorted(os.listdir(sys.argv[1]))
for name, cells in ((runs[0], 960), (runs[1], None)):
    d = os.path.join(sys.argv[1], name)
    s = json.load(open(d + "/summary.json"))
    if cells:
        s["cells"] = cells
    else:
        os.remove(d + "/summary.json")  # one run to go
        continue
    json.dump(s, open(d + "/summary.json", "w"))
PY
"$V" sweep status "$T/swsize" >"$T/swsize.log"
grep -q "over tissues of other sizes (.*960.* cells among them): no time left from it" "$T/swsize.log" &&
	! grep -q "left on" "$T/swsize.log" && ok || bad "status over runs of other sizes: $(cat "$T/swsize.log")"
# a run that ends in an error of its own (here the watchdog's stop at a fold, at t = 43)
# is a result: Snakemake keeps its summary.json (status "failed") and is done, a second
# call runs nothing again, status counts it failed and leaves it out of the time left
cat >"$T/fails.yaml" <<YAML
vmflow_sweep: 1
base: $S/configs/quickstart.yaml
set: {watchdog.on_defect: stop, observers: [], stages: [{name: run, until: 60}], checkpoint.every: 1000}
vary:
  - {key: forces.1.zeta, values: [0.15, 0.35]}
YAML
"$V" sweep expand "$T/fails.yaml" -o "$T/fl" >/dev/null 2>&1 && ok || bad "expand the failing sweep"
snakemake -s "$S/workflow/Snakefile" --config sweep="$T/fl" --cores 2 -q >"$T/fl.log" 2>&1 && ok ||
	{ bad "snakemake on a sweep with a failing run"; tail -20 "$T/fl.log"; }
grep -q '"status": "failed"' "$T/fl/runs/zeta=0.35/summary.json" 2>/dev/null &&
	grep -q "mesh watchdog at step 4300" "$T/fl/runs/zeta=0.35/vmflow.log" && ok ||
	bad "the failed run's summary: $(cat "$T/fl/runs/zeta=0.35/summary.json" 2>&1 | head -3)"
grep -c ',failed,\|,failed$' "$T/fl/results.csv" >/dev/null && [ "$(wc -l <"$T/fl/results.csv")" = 3 ] && ok ||
	bad "results.csv of the failing sweep: $(cat "$T/fl/results.csv" 2>&1 | cut -c1-200)"
stamp=$(stat -c %Y.%N "$T/fl/runs/zeta=0.35/summary.json")
snakemake -s "$S/workflow/Snakefile" --config sweep="$T/fl" --cores 2 >"$T/fl2.log" 2>&1 && ok || bad "second call"
grep -q "Nothing to be done" "$T/fl2.log" && [ "$(stat -c %Y.%N "$T/fl/runs/zeta=0.35/summary.json")" = "$stamp" ] && ok ||
	bad "the failed run was run again: $(tail -5 "$T/fl2.log")"
"$V" sweep status "$T/fl" >"$T/fl3.log"
grep -q "2 runs: 1 done, 0 running, 0 stopped (to resume), 0 pending, 1 failed" "$T/fl3.log" &&
	grep -q "about 0:00:00 left" "$T/fl3.log" && ok || bad "status of the failing sweep: $(cat "$T/fl3.log")"
# the failed run changed (here its activity lowered in its pipeline.yaml) and its summary
# removed, as docs/sweeps.md says: it runs the changed pipeline from its start, not the old
# one from the old run's checkpoint (which would only fail again where it did)
[ -f "$T/fl/runs/zeta=0.35/checkpoint" ] && ok || bad "the failed run left no checkpoint (the test needs one)"
sed -i 's/zeta: 0.35}/zeta: 0.15}/' "$T/fl/runs/zeta=0.35/pipeline.yaml" &&
	rm "$T/fl/runs/zeta=0.35/summary.json" "$T/fl/results.csv"
snakemake -s "$S/workflow/Snakefile" --config sweep="$T/fl" --cores 2 -q >"$T/fl4.log" 2>&1 &&
	grep -q '"status": "finished"' "$T/fl/runs/zeta=0.35/summary.json" &&
	grep -q 'zeta: 0.15}' "$T/fl/runs/zeta=0.35/pipeline.resolved.yaml" && ok ||
	bad "the changed run: $(grep '"status"\|"time"' "$T/fl/runs/zeta=0.35/summary.json" 2>&1; grep zeta "$T/fl/runs/zeta=0.35/pipeline.resolved.yaml")"
# a run stopped by its machine (a disk full, out of memory: here a file-size limit makes a
# frame unwritable, as a full disk does) is not a result: a rerun in a sound machine
# finishes it. Its summary says "interrupted" with what stopped it, the job fails, and
# the next call runs it again; a "failed" summary would be kept and never run again.
# The limit is set by a wrapper for the first vmflow only (Python's subprocess sets
# SIGXFSZ back to its default, so the wrapper ignores it after Snakemake's exec)
cat >"$T/full.yaml" <<YAML
vmflow_sweep: 1
base: $S/configs/quickstart.yaml
set: {observers: [{plugin: vtk, interval: 5}], stages: [{name: run, until: 1}]}
vary:
  - {key: forces.1.zeta, values: [0.15]}
YAML
"$V" sweep expand "$T/full.yaml" -o "$T/full" >/dev/null 2>&1 && ok || bad "expand the disk-full sweep"
cat >"$T/full_vmflow" <<SH
#!/bin/sh
[ -e "$T/full.once" ] || { touch "$T/full.once"; trap '' XFSZ; ulimit -f 40; }
exec "$V" "\$@"
SH
chmod +x "$T/full_vmflow"
snakemake -s "$S/workflow/Snakefile" --config sweep="$T/full" vmflow="$T/full_vmflow" --cores 1 -q >"$T/full1.log" 2>&1 &&
	bad "a run whose frames could not be written ended the job as done: $(cat "$T/full/runs/zeta=0.15/summary.json" 2>&1 | grep status)" || ok
grep -q "File too large" "$T/full/runs/zeta=0.15/vmflow.log" && ok || bad "the disk-full run's log: $(cat "$T/full/runs/zeta=0.15/vmflow.log" 2>&1)"
"$V" sweep status "$T/full" | grep -q "0 done, 0 running, 0 stopped (to resume), 1 pending, 0 failed" && ok ||
	bad "status of the disk-full sweep: $("$V" sweep status "$T/full")"
snakemake -s "$S/workflow/Snakefile" --config sweep="$T/full" vmflow="$T/full_vmflow" --cores 1 -q >"$T/full2.log" 2>&1 &&
	grep -q '"status": "finished"' "$T/full/runs/zeta=0.15/summary.json" && ok ||
	bad "the disk-full run was not run again to its end: $(tail -5 "$T/full2.log"; grep status "$T/full/runs/zeta=0.15/summary.json" 2>&1)"
# and by hand: the summary names what stopped it
mkdir -p "$T/fullh"
(trap '' XFSZ; ulimit -f 40; exec "$V" run "$T/full/runs/zeta=0.15/pipeline.yaml" -o "$T/fullh/r" -q) >"$T/fullh.log" 2>&1
grep -q '"status": "interrupted"' "$T/fullh/r/summary.json" && grep -q '"stopped_by": "a file that could not be written' "$T/fullh/r/summary.json" && ok ||
	bad "the summary of a run stopped by a disk full: $(grep 'status\|stopped_by' "$T/fullh/r/summary.json" 2>&1)"
grep -q "note: stopped by the machine (a file it could not write), not by the run: there is no checkpoint: once there is room, run it again (--overwrite)" "$T/fullh.log" && ok ||
	bad "the disk-full run's note: $(cat "$T/fullh.log")"
# a checkpointed run stopped by a disk full as it resumes: its checkpoint is intact and
# said to be; with room again, --resume finishes it
"$V" run "$T/full/runs/zeta=0.15/pipeline.yaml" -o "$T/fullh/c" -q --set 'stages=[{name: run, until: 30}]' \
	--set 'observers=[{plugin: vtk, interval: 2500}]' --set checkpoint.every=1000 --max-steps 2000 >/dev/null 2>&1
(trap '' XFSZ; ulimit -f 40; exec "$V" run --resume "$T/fullh/c" -q) >"$T/fullc.log" 2>&1
grep -q '"status": "interrupted"' "$T/fullh/c/summary.json" &&
	grep -q "the last checkpoint is intact: once there is room, continue with: vmflow run --resume $T/fullh/c" "$T/fullc.log" && ok ||
	bad "a resumed run stopped by a disk full: $(cat "$T/fullc.log")"
"$V" run --resume "$T/fullh/c" -q >/dev/null 2>&1 && grep -q '"status": "finished"' "$T/fullh/c/summary.json" && ok ||
	bad "the disk-full run resumed with room: $(grep status "$T/fullh/c/summary.json")"
# a run stopped by --max-steps (by hand, in the sweep's folder) has its checkpoint to go
# on from: stopped (to resume), not failed
"$V" run "$T/full/runs/zeta=0.15/pipeline.yaml" -o "$T/full/runs/zeta=0.15" --overwrite --max-steps 30 -q >/dev/null 2>&1
grep -q '"status": "stopped"' "$T/full/runs/zeta=0.15/summary.json" && "$V" sweep status "$T/full" |
	grep -q "0 done, 0 running, 1 stopped (to resume), 0 pending, 0 failed" && ok ||
	bad "status of a run stopped by --max-steps: $("$V" sweep status "$T/full")"
# its summary removed, Snakemake goes on from its checkpoint (its pipeline.yaml unchanged
# is the run its checkpoint holds): 70 steps, not the 100 from the start. Its summary alone
# removed is not enough: Snakemake 7 does not make a missing summary again under a
# results.csv it finds up to date ("Nothing to be done"), so results.csv goes too
rm "$T/full/runs/zeta=0.15/summary.json"
snakemake -s "$S/workflow/Snakefile" --config sweep="$T/full" --cores 1 >"$T/full4.log" 2>&1
if grep -q "Nothing to be done" "$T/full4.log"; then
	rm "$T/full/results.csv"
else
	ok # a Snakemake that remakes it
fi
snakemake -s "$S/workflow/Snakefile" --config sweep="$T/full" --cores 1 -q >"$T/full3.log" 2>&1 &&
	grep -q '"status": "finished"' "$T/full/runs/zeta=0.15/summary.json" &&
	grep -q "finished at t = 1 after 70 steps" "$T/full/runs/zeta=0.15/vmflow.log" && ok ||
	bad "the stopped run was not resumed: $(tail -3 "$T/full/runs/zeta=0.15/vmflow.log")"
# a run resumed by hand in the sweep's folder and stopped there (here by a disk full; a
# Ctrl-C the same) left a summary that says "interrupted": not a result, so the next
# Snakemake call resumes it (it took the summary there for a run that had ended)
"$V" run "$T/full/runs/zeta=0.15/pipeline.yaml" -o "$T/full/runs/zeta=0.15" --overwrite --max-steps 30 -q >/dev/null 2>&1
(trap '' XFSZ; ulimit -f 40; exec "$V" run --resume "$T/full/runs/zeta=0.15" -q) >/dev/null 2>&1
grep -q '"status": "interrupted"' "$T/full/runs/zeta=0.15/summary.json" && ok || bad "the run stopped by hand: $(grep status "$T/full/runs/zeta=0.15/summary.json")"
snakemake -s "$S/workflow/Snakefile" --config sweep="$T/full" --cores 1 -q >"$T/full5.log" 2>&1 &&
	grep -q '"status": "finished"' "$T/full/runs/zeta=0.15/summary.json" &&
	[ "$(tail -2 "$T/full/runs/zeta=0.15/vmflow.log" | grep -c 'finished at t = 1 after 70 steps')" = 1 ] && ok ||
	bad "the run interrupted by hand was not resumed: $(tail -3 "$T/full5.log"; grep status "$T/full/runs/zeta=0.15/summary.json")"
# a case list changes several keys at once; a plots list lands in plots.yaml
cat >"$T/cases.yaml" <<YAML
vmflow_sweep: 1
base: $S/configs/channel_internal.yaml
vary:
  - {key: tissue.cells, label: cells, values: [[12, 6]]}
  - label: model
    cases:
      substrate: {dissipation: {plugin: substrate, xi: 1}, stages.1.until: 3e5}
      internal: {}
plots: [{out: b.png, x: forces.1.zeta}]
YAML
"$V" sweep expand "$T/cases.yaml" -o "$T/cs" >"$T/cs.log" 2>&1 && ok || { bad "expand cases"; cat "$T/cs.log"; }
grep -q "plugin: substrate" "$T/cs/runs/cells=12x6_model=substrate/pipeline.yaml" &&
	grep -q "until: 3e5" "$T/cs/runs/cells=12x6_model=substrate/pipeline.yaml" &&
	grep -q "plugin: internal" "$T/cs/runs/cells=12x6_model=internal/pipeline.yaml" &&
	grep -q "model" "$T/cs/sweep.tsv" && grep -q "b.png" "$T/cs/plots.yaml" && ok ||
	bad "case list: $(ls "$T/cs/runs")"
# --set applies to every run after all the sweep file says, over what a case sets; a
# --set of a varied key is refused (its values would become one run under many names)
cat >"$T/integ.yaml" <<YAML
vmflow_sweep: 1
base: $S/configs/channel_internal.yaml
vary:
  - {key: forces.1.zeta, values: [0.05, 0.1]}
  - label: model
    cases:
      substrate: {dissipation: {plugin: substrate, xi: 1}, integrator: {plugin: heun, dt: 0.04}}
      internal: {integrator: {plugin: heun, dt: 0.16}}
YAML
"$V" sweep expand "$T/integ.yaml" -o "$T/is" --set 'integrator={plugin: euler, dt: 0.01}' \
	>"$T/is.log" 2>&1 && ok || { bad "expand --set"; cat "$T/is.log"; }
n=$(cat "$T"/is/runs/*/pipeline.yaml | grep -A2 '^integrator:' | grep -c 'dt: 0.01')
[ "$n" = 4 ] && ok || bad "--set integrator reached $n of 4 runs"
"$V" sweep expand "$T/integ.yaml" -o "$T/is2" --set forces.1.zeta=0.2 >"$T/is2.log" 2>&1 &&
	bad "--set of a varied key accepted" ||
	{ grep -q "varies 'forces.1.zeta'" "$T/is2.log" && [ ! -e "$T/is2" ] && ok ||
		bad "--set of a varied key: $(cat "$T/is2.log")"; }
# nor of the seed when seeds: N gives each combination its seeds (N runs would be one)
printf 'seeds: 2\n' | cat "$T/integ.yaml" - >"$T/integ2.yaml"
"$V" sweep expand "$T/integ2.yaml" -o "$T/is3" --set seed=5 >"$T/is3.log" 2>&1 &&
	bad "--set seed with seeds: 2 accepted" ||
	{ grep -q "gives its runs their seeds (seeds:)" "$T/is3.log" && [ ! -e "$T/is3" ] && ok ||
		bad "--set seed: $(cat "$T/is3.log")"; }
"$V" sweep expand "$T/integ.yaml" -o "$T/is4" --set seed=5 >"$T/is4.log" 2>&1 &&
	grep -q "^seed: 5" "$T"/is4/runs/*model=internal*/pipeline.yaml && ok ||
	bad "--set seed with one seed a combination: $(cat "$T/is4.log")"
# bad sweep files: the file, line and key, and what was expected
printf 'vmflow_sweep: 1\nbase: %s\nvari: []\n' "$S/configs/quickstart.yaml" >"$T/bad1.yaml"
"$V" sweep expand "$T/bad1.yaml" -o "$T/b1" >"$T/b1.log" 2>&1
[ $? -ne 0 ] && grep -q "bad1.yaml:3:.*unknown key 'vari'" "$T/b1.log" && ok || bad "unknown key: $(cat "$T/b1.log")"
printf 'vmflow_sweep: 1\nbase: %s\nvary:\n  - {label: m, cases: [a, b]}\n' "$S/configs/quickstart.yaml" >"$T/bad2.yaml"
"$V" sweep expand "$T/bad2.yaml" -o "$T/b2" >"$T/b2.log" 2>&1
[ $? -ne 0 ] && grep -q "bad2.yaml:4:.*cases" "$T/b2.log" && ok || bad "bad cases: $(cat "$T/b2.log")"
# Ctrl-C midway, restart: finished runs are not redone. Ctrl-C reaches the whole process
# group, as a terminal sends it (Snakemake and the run it started), so Snakemake leads its
# own here, with SIGINT not ignored: a simple command run with & by a script starts with
# SIGINT ignored, and Python then keeps it ignored, so the `snakemake ... &` and
# `kill -INT $pid` this test had stopped nothing and the sweep ran to its end
sed -i 's/stages.1.until: 5/stages.1.until: 40/' "$TINY"
"$V" sweep expand "$TINY" -o "$T/sw2" >/dev/null 2>&1
(trap - INT; exec setsid snakemake -s "$S/workflow/Snakefile" --config sweep="$T/sw2" vmflow="$V" --cores 1 -q) >"$T/s2.log" 2>&1 &
pid=$!
cleanup() { /bin/kill -s KILL -- "-$pid" 2>/dev/null; }
# one run finished (its summary says so: an interrupted run writes one too)
finished() { grep -l '"status": "finished"' "$T"/sw2/runs/*/summary.json 2>/dev/null; }
one_finished() { [ -n "$(finished)" ]; }
group() { [ "$(ps -o pgid= -p $pid | tr -d ' ')" = $pid ]; }
first=
if wait_for -p $pid 60 "snakemake $pid to lead its process group" group &&
	wait_for -p $pid 600 "a run of the sweep to finish" one_finished; then
	first=$(finished | head -1)
	/bin/kill -s INT -- "-$pid"
	wait $pid 2>/dev/null
	# the restart begins once nothing of the interrupted sweep runs (a run still stopping
	# holds its folder: the restarted one would be refused)
	ended() { ! ps -o stat= --sid $pid | grep -qv '^Z'; }
	wait_for 300 "the interrupted sweep's processes (session $pid) to end" ended || first=
fi
if [ -n "$first" ]; then
	n=$(finished | wc -l)
	[ "$n" -lt 4 ] && ok || bad "Ctrl-C did not stop the sweep: all $n runs finished"
	stamp=$(stat -c %Y.%N "$first" | cut -c1-40)
	snakemake -s "$S/workflow/Snakefile" --config sweep="$T/sw2" vmflow="$V" --cores 2 -q \
		--rerun-incomplete >>"$T/s2.log" 2>&1 && ok || { bad "snakemake after the kill"; tail -20 "$T/s2.log"; }
	[ "$(stat -c %Y.%N "$first" | cut -c1-40)" = "$stamp" ] && ok || bad "a finished run was redone"
	[ "$(ls "$T"/sw2/runs/*/summary.json | wc -l)" = 4 ] && [ -s "$T/sw2/results.csv" ] && ok || bad "the restarted sweep did not finish"
fi
finish
