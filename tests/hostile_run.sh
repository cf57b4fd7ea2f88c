#!/usr/bin/env bash
# What is accepted means what it says, through the command line: stages that
# are not whole numbers of steps, states at absurd times or in absurd boxes, states that do
# not tile their box, channel states whose fixed vertices are not walls, --max-steps, a
# non-finite force named by its plugin, a state off the dt grid still sampled.
# usage: hostile_run.sh BUILD_DIR SOURCE_DIR
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
B=$(cd "$1" && pwd) S=$2 V=$B/vmflow
PY=/usr/bin/python3; [ -x $PY ] || PY=python3
# expect NAME RC PATTERN CMD...: exit code RC (nonzero: any nonzero) and PATTERN (grep -F) in
# the output
expect() {
	local name=$1 rc=$2 pat=$3; shift 3
	"$@" >"$T/out" 2>&1
	local got=$?
	if { [ "$rc" = 0 ] && [ $got = 0 ]; } || { [ "$rc" != 0 ] && [ $got != 0 ]; }; then
		grep -qF -- "$pat" "$T/out" && { ok; return; }
	fi
	bad "$name (exit $got): expected '$pat' in:"; sed 's/^/  | /' "$T/out" | head -8
}
Q=$S/tests/data/periodic_substrate.yaml
C=$S/configs/channel_internal.yaml
CH=(--set tissue.cells=[12,8] --set "stages=[{name: a, until: 1}]" --set "observers=[]"
	--set "integrator={plugin: euler, dt: 0.01}")

# stages that are not a whole number of steps
expect "dt 0.3 in a stage of 1" 1 "stages[0] ('relax'): from t = 0 to 1 is 3.33333 steps of dt = 0.3; a fixed-step integrator needs a whole number of steps, at least one (until 0.9 or 1.2 would be" \
	$V run $Q -o "$T/a" -q --set integrator.dt=0.3 --set stages.0.until=1
expect "dt longer than the stage" 1 "is 0.5 steps of dt = 2; a fixed-step integrator needs a whole number of steps, at least one (until 2 would be one" \
	$V check $Q --set integrator.dt=2 --set stages.0.until=1
expect "adaptive integrators land on the stage end" 0 "finished at t = 1 " \
	$V run $Q -o "$T/b" -q --set "integrator={plugin: bs32, dt: 0.3}" --set stages.0.until=1

# states at absurd times, in absurd boxes
$V run $Q -o "$T/s0" -q --set stages.0.until=0.1 >/dev/null 2>&1
st=$T/s0/state_final.json
$PY - "$st" "$T" <<'PY'
import json, sys
s = json.load(open(sys.argv[1])); d = sys.argv[2]
for name, t in (("neg", -1e308), ("late", 2e12)):
    s2 = dict(s); s2["time"] = t; json.dump(s2, open(f"{d}/{name}.json", "w"))
s2 = json.loads(json.dumps(s)); s2["box"]["lx"] = 1e308; json.dump(s2, open(f"{d}/bigbox.json", "w"))
# a triangle of three new vertices lying inside cell 0: every cell is sound, they overlap
s2 = json.loads(json.dumps(s)); c0 = s2["cells"][0]
s2.pop("force", None); s2.pop("velocity", None)
cx = sum(s2["vertices"][v][0] for v in c0) / len(c0); cy = sum(s2["vertices"][v][1] for v in c0) / len(c0)
n = len(s2["vertices"])
s2["vertices"] += [[cx, cy], [cx + 0.05, cy], [cx, cy + 0.05]]
s2["fixed"] += [0, 0, 0]; s2["image"] += [[0, 0]] * 3
s2["cells"].append([n, n + 1, n + 2]); s2["cell_type"].append(0); s2["cell_shift"].append([0, 0])
json.dump(s2, open(f"{d}/overlap.json", "w"))
PY
expect "a state at t = -1e308" 1 "error: the state's time is -1e+308; expected 0 <= time <= 1e+12" \
	$V run $Q -o "$T/c" -q --state "$T/neg.json"
expect "a state after every stage" 1 "error: the state's time is 2e+12" $V run $Q -o "$T/c2" -q --state "$T/late.json"
expect "a 1e308 box" 1 "the box is 1e+308 x" $V run $Q -o "$T/d" -q --state "$T/bigbox.json"
expect "overlapping cells" 1 "belongs to 1 cell: in a periodic box every junction is shared by two cells" \
	$V run $Q -o "$T/e" -q --state "$T/overlap.json" --set stages.0.until=1

# channel states: fixed vertices must be the walls
$V run $C -o "$T/ch" -q "${CH[@]}" --max-steps 10 >/dev/null 2>&1
$PY - "$T/ch/state_final.json" "$T" <<'PY'
import json, random, sys
s = json.load(open(sys.argv[1])); d = sys.argv[2]; ly = s["box"]["ly"]
bulk = [i for i, f in enumerate(s["fixed"]) if not f]
s2 = json.loads(json.dumps(s)); random.seed(1)
for i in random.sample(bulk, int(0.3 * len(bulk))):
    s2["fixed"][i] = 1
json.dump(s2, open(f"{d}/chbulk.json", "w"))
s2 = json.loads(json.dumps(s))
for i, f in enumerate(s2["fixed"]):
    if f and s2["vertices"][i][1] > ly / 2:
        s2["vertices"][i][1] -= 0.05
json.dump(s2, open(f"{d}/choff.json", "w"))
PY
expect "channel state, bulk fixed" 1 "is fixed but lies at y = " $V run $C -o "$T/f" -q "${CH[@]}" --state "$T/chbulk.json"
expect "channel state, walls 0.05 off" 1 "not on a wall (y = 0 or y = " $V run $C -o "$T/g" -q "${CH[@]}" --state "$T/choff.json"

# --max-steps: "stopped", counted in this invocation, observers not reached named
expect "--max-steps stops" 0 "note: stopped after 20 steps (--max-steps) at t = 0.2" \
	$V run $C -o "$T/m" -q --set tissue.cells=[12,8] --set 'integrator={plugin: euler, dt: 0.01}' \
	--max-steps 20
grep -q '"status": "stopped"' "$T/m/summary.json" && grep -q '"stopped_by": "--max-steps"' "$T/m/summary.json" &&
	grep -q '"observers_not_sampled": "observers\[1\] (window from t = 100000)' "$T/m/summary.json" && ok ||
	bad "--max-steps summary: $(cat "$T/m/summary.json")"
expect "--max-steps 0 writes the starting state" 0 "stopped after 0 steps" \
	$V run $Q -o "$T/z" -q --max-steps 0
$PY -c "import json,sys; s=json.load(open(sys.argv[1])); assert s['time'] == 0 and 'velocity' in s" "$T/z/state_final.json" &&
	grep -q '"steps": 0' "$T/z/summary.json" && ok || bad "--max-steps 0: no t = 0 state"
# a run stopped by Ctrl-C and resumed with --max-steps counts this invocation's steps
$V run $Q -o "$T/r" -q --set stages.0.until=2 --max-steps 50 >/dev/null 2>&1
cp "$T/r/pipeline.resolved.yaml" "$T/r/p.yaml"
# (Ctrl-C once the run is in its loop, its first checkpoint written: after a fixed 2 s it
# could still be starting up on a loaded machine, and die before its handler was set)
$V run $Q -o "$T/r2" -q --set stages.0.until=1e4 --set checkpoint.every=100 >/dev/null 2>&1 &
pid=$!
wait_for -p $pid 300 "run $pid's first checkpoint" test -f "$T/r2/checkpoint"
kill -INT $pid
wait $pid
steps0=$(sed -n 's/.*"steps": \([0-9]*\).*/\1/p' "$T/r2/summary.json")
$V run --resume "$T/r2" -q --max-steps 30 >/dev/null 2>&1
steps1=$(sed -n 's/.*"steps": \([0-9]*\).*/\1/p' "$T/r2/summary.json")
[ -n "$steps0" ] && [ "$steps1" = $((steps0 + 30)) ] && ok || bad "--max-steps after --resume: $steps0 then $steps1 steps"

# a non-finite force names its plugin
export VMFLOW_PLUGIN_PATH=$B/tests/plugins
expect "NaN from a plugin" 1 "non-finite force at vertex 7 of cell" \
	$V run $Q -o "$T/n" -q --set "forces=[{plugin: area_perimeter, K_A: 1, A0: 1, K_P: 0.02, p0: 3.85}, {plugin: nanforce, vertex: 7, after: 0.5}]"
grep -qF "from forces[1] (plugin nanforce)" "$T/out" && ok || bad "NaN not blamed on nanforce: $(cat "$T/out")"
unset VMFLOW_PLUGIN_PATH

# a state off the dt grid (t = 0.0537, dt = 0.01): its observers still sample every 10 steps
$PY - "$st" "$T/offgrid.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1])); s["time"] = 0.0537; json.dump(s, open(sys.argv[2], "w"))
PY
$V run $Q -o "$T/o" -q --state "$T/offgrid.json" --set stages.0.until=1.0537 --set "observers=[{plugin: log, every: 10}]" >/dev/null 2>&1
rows=$(($(wc -l < "$T/o/log.csv") - 1))
[ "$rows" -ge 11 ] && ok || bad "off-grid start: $rows log rows, expected 11 (t0, 10 samples, end)"

# --max-steps before the first checkpoint: the stop is checkpointed, so --resume continues
# it to an uninterrupted run's end bit for bit
$V run $Q -o "$T/mref" -q --set stages.0.until=1 >/dev/null 2>&1
$V run $Q -o "$T/mcut" -q --set stages.0.until=1 --set checkpoint.every=100000 --max-steps 30 >"$T/mcut.log" 2>&1
[ -f "$T/mcut/checkpoint" ] && ok || bad "--max-steps: no checkpoint at the stop"
$V run --resume "$T/mcut" -q >>"$T/mcut.log" 2>&1 && cmp -s "$T/mref/state_final.json" "$T/mcut/state_final.json" &&
	grep -q '"status": "finished"' "$T/mcut/summary.json" && ok || bad "--max-steps then --resume: $(tail -2 "$T/mcut.log")"
# .. and its summary is the uninterrupted run's (no "stopped_by" carried over)
$PY - "$T/mref/summary.json" "$T/mcut/summary.json" <<'PY' && ok || bad "--max-steps then --resume: the summary differs"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
for s in (a, b):
    s.pop("wall_seconds"), s.pop("replay_seconds"), s.pop("steps_per_second")
if a != b:
    print({k: (a.get(k), b.get(k)) for k in set(a) | set(b) if a.get(k) != b.get(k)})
    sys.exit(1)
PY
# a folder copied without its dot-files: refused at the resume's start, nothing changed
$V run $Q -o "$T/mcut2" -q --set stages.0.until=1 --max-steps 30 >/dev/null 2>&1
mkdir "$T/nodot2" && cp -r "$T/mcut2"/* "$T/nodot2/"
(cd "$T/nodot2" && ls -l --time-style=+%s.%N) >"$T/nodot2.ls"
expect "resume without .vmflow-files" 1 ".vmflow-files is missing (the list of the files the run wrote): a folder copied without its hidden files" \
	$V run --resume "$T/nodot2" -q
(cd "$T/nodot2" && ls -l --time-style=+%s.%N) | cmp -s - "$T/nodot2.ls" && ok || bad "the refused resume changed the folder"
# summary.json comes last: a state_final.json that cannot be written stops the run, never
# "finished" beside a missing state; a write that failed is the machine's, not an error of
# the run's own (a sweep runs it again): "interrupted", and stopped_by says so
mkdir -p "$T/sl/state_final.json.tmp"
$V run $Q -o "$T/sl" -q --set stages.0.until=0.1 >"$T/sl.log" 2>&1
rc=$?
[ $rc = 1 ] && grep -q '"status": "interrupted"' "$T/sl/summary.json" &&
	grep -qF '"stopped_by": "a file that could not be written (disk full?): '"$T"'/sl/state_final.json.tmp exists (a folder)' "$T/sl/summary.json" && ok || bad "state_final.json not written: exit $rc, $(grep status "$T/sl/summary.json")"
# the closing line names what the folder holds, however the run ended: not the
# state_final.json it could not write, not observers' files a run without observers made
grep -q "^vmflow: outputs in $T/sl/ (pipeline.resolved.yaml, checkpoint, summary.json, and 4 more files: log.csv, vtk/, tissue.pvd)$" "$T/sl.log" &&
	! grep "^vmflow: outputs in" "$T/sl.log" | grep -q state_final && ok || bad "closing line of a run without state_final.json: $(tail -1 "$T/sl.log")"
$V run $S/configs/quickstart.yaml -o "$T/wdl" -q --set watchdog.on_defect=stop --set observers=[] \
	--set forces.1.zeta=0.35 --set stages.0.until=50 >"$T/wdl.log" 2>&1
grep -q "^vmflow: outputs in $T/wdl/ (pipeline.resolved.yaml, summary.json, state_final.json, state_last_good.json)$" "$T/wdl.log" &&
	ok || bad "closing line of a run the watchdog stopped: $(tail -1 "$T/wdl.log")"
# a file an observer reads mid-run that is there and cannot be read (tests/plugins/
# readback.c; here a folder) is not a disk full: a rerun reads it again, so the run has
# "failed", not "interrupted" (which a sweep resumes, to fail the same way), and the
# summary names the file, as stderr does; a file that reads is fine
RB=(--set stages.0.until=0.1 --set "observers=[{plugin: log, every: 1}, {plugin: readback, every: 2, from: 0.05}]")
mkdir -p "$T/rb/input.txt" "$T/rbok" && echo hello >"$T/rbok/input.txt"
VMFLOW_PLUGIN_PATH=$B/tests/plugins $V run $Q -o "$T/rb" -q "${RB[@]}" >"$T/rb.log" 2>&1
rc=$?
[ $rc = 1 ] && grep -q '"status": "failed"' "$T/rb/summary.json" &&
	grep -qF '"stopped_by": "a file that could not be read: observers[1] (plugin readback) sample failed at step 6, t = 0.06: '"$T"'/rb/input.txt is not a regular file' "$T/rb/summary.json" &&
	grep -qF "$T/rb/input.txt is not a regular file" "$T/rb.log" && ! grep -q "stopped by the machine" "$T/rb.log" &&
	ok || bad "an unreadable input mid-run: exit $rc, $(grep -E 'status|stopped_by' "$T/rb/summary.json")"
# the same from an observer that returns VM_EIO for any failure of its files (one built
# before VM_EREAD was: the ABI kept it): the core knows the read failed, so not a disk full
mkdir -p "$T/rbo/input.txt"
VMFLOW_PLUGIN_PATH=$B/tests/plugins $V run $Q -o "$T/rbo" -q --set stages.0.until=0.1 \
	--set "observers=[{plugin: log, every: 1}, {plugin: readback, every: 2, from: 0.05, eio: true}]" >"$T/rbo.log" 2>&1
rc=$?
[ $rc = 1 ] && grep -q '"status": "failed"' "$T/rbo/summary.json" &&
	grep -qF '"stopped_by": "a file that could not be read: observers[1] (plugin readback) sample failed at step 6, t = 0.06: '"$T"'/rbo/input.txt is not a regular file' "$T/rbo/summary.json" &&
	! grep -q "stopped by the machine" "$T/rbo.log" &&
	ok || bad "an unreadable input mid-run, said as VM_EIO: exit $rc, $(grep -E 'status|stopped_by' "$T/rbo/summary.json")"
VMFLOW_PLUGIN_PATH=$B/tests/plugins $V run $Q -o "$T/rbok" -q "${RB[@]}" >"$T/rbok.log" 2>&1 &&
	grep -q '"status": "finished"' "$T/rbok/summary.json" && ok || bad "a readable input mid-run: $(cat "$T/rbok.log")"

# two observers of one plugin would write the same files: refused at the check, naming both
expect "two log observers" 1 "--set:1:43: error: observers[2] (plugin log) would write the same files as observers[0] (--set:1:2): two observers of one plugin overwrite each other's; keep one" \
	$V check $Q --set "observers=[{plugin: log, every: 10}, {plugin: msd}, {plugin: log, every: 20}]"
expect "two vtk observers, one per window" 1 "observers[1] (plugin vtk) would write the same files as observers[0]" \
	$V check $Q --set "observers=[{plugin: vtk, interval: 1, window: [0, 1]}, {plugin: vtk, interval: 1, window: [2, 3]}]"
expect "a stage that makes a second log observer" 1 "observers[1] (plugin log) would write the same files as observers[0] (--set:1:2) in stage b" \
	$V check $Q --set "observers=[{plugin: log, every: 10}, {plugin: msd}]" \
	--set "stages=[{name: a, until: 1}, {name: b, until: 2, set: {observers.1: {plugin: log, every: 5}}}]"
expect "two h5 observers, one file" 1 "observers[1] (plugin h5) would write the same files as observers[0] (--set:1:2): two observers of one plugin overwrite each other's; give each its own file:" \
	$V check $Q --set "observers=[{plugin: h5, interval: 1}, {plugin: h5, interval: 2}]"
expect "two h5 observers, two files" 0 "ok (" \
	$V check $Q --set "observers=[{plugin: h5, interval: 1}, {plugin: h5, interval: 2, file: b.h5}]"
# an h5 file: may not name a file vmflow or another observer writes
for f in checkpoint summary.json state_final.json pipeline.resolved.yaml log.csv .vmflow-files; do
	expect "h5 file: $f" 1 "error: observers[0].file: '$f': " \
		$V check $Q --set "observers=[{plugin: h5, interval: 1, file: $f}]"
done
expect "h5 file: msd.csv" 1 "file 'msd.csv': expected a name ending in .h5 or .hdf5" \
	$V run $Q -o "$T/h5msd" -q --set "observers=[{plugin: h5, interval: 1, file: msd.csv}, {plugin: msd}]"

finish
