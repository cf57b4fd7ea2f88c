#!/usr/bin/env bash
# Every way a run ends, through the command line: its exit code, summary.json's status and
# stopped_by, a closing line that names only what the folder holds (and all of the core's
# files it holds), and what `vmflow run --resume` does after it:
#   ending                    exit  status       stopped_by                  --resume
#   its last stage's end      0     finished     (none)                      does nothing, says so:
#                                                                            no file changes
#   --max-steps               0     stopped      --max-steps                 goes on, bit for bit
#   SIGTERM, SIGINT           130   interrupted  the signal, step and t      goes on, bit for bit
#   the watchdog's stop       1     failed       the run's own error: says   stops the same way
#   a non-finite force        1     failed       the run's own error: plugin stops the same way
#   a plugin's error          1     failed       the run's own error: says   stops the same way
#   an unreadable input       1     failed       a file that could not be    once readable, finishes
#                                                read: names it
# (a disk full: tests/sweep.sh; out of memory: tests/oom_sweep.sh). Whatever the ending, a
# --resume leaves every file the run wrote up to its checkpoint as it was (bytes and mtime):
# it redoes only what came after (kept, below).
# usage: endings.sh BUILD_DIR SOURCE_DIR
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
B=$(cd "$1" && pwd) S=$2 V=$B/vmflow
PY=/usr/bin/python3; [ -x $PY ] || PY=python3
export VMFLOW_PLUGIN_PATH=$B/tests/plugins
Q=$S/tests/data/periodic_substrate.yaml
ONE=(--set stages.0.until=1 --set "observers=[{plugin: log, every: 10}, {plugin: state, every: 50}]")

# summary.json's status and stopped_by (its start), and the closing line against the folder
# usage: ends DIR LOG EXIT WANT_EXIT STATUS STOPPED_BY (STOPPED_BY "-": none; else a prefix)
ends() {
	ran "$@"
	$PY - "$1" "$2" <<'PY' && ok || bad "$1: the closing line: $(grep '^vmflow: .*outputs in' "$2")"
import os, re, sys
d, log = sys.argv[1:]
lines = [l for l in open(log).read().splitlines() if re.match(r"vmflow: (no )?outputs in ", l)]
if len(lines) != 1:
    sys.exit("%d closing lines" % len(lines))
core = ["pipeline.resolved.yaml", "checkpoint", "summary.json", "state_final.json",
        "state_last_good.json"]
m = re.match(r"vmflow: outputs in (.*)/ \((.*)\)$", lines[0])
# a state_last_good.json an earlier attempt wrote (a failed run resumed since) is said to be
# that attempt's
earlier = " (an earlier attempt's last sound state)"
named = [n[:-len(earlier)] if n.endswith(earlier) else n for n in m.group(2).split(", ")] if m else []
# the core's files named are those there
want = [f for f in core if os.path.isfile(os.path.join(d, f))]
if [f for f in named if f in core] != want:
    sys.exit("core files named %s, there %s" % (named, want))
# the count of the others is the regular files vmflow listed that are there
listed = {l for l in open(os.path.join(d, ".vmflow-files")).read().splitlines()
          if l and l not in core and not l.endswith(("/", ".tmp"))}
there = [l for l in listed if os.path.isfile(os.path.join(d, l))]
more = re.search(r"(\d+) more files?: ", lines[0])
n = int(more.group(1)) if more else 0
if n != len(there):
    sys.exit("%d more files named, %d there" % (n, len(there)))
PY
}
# the same, but for the closing line (a resume refused at its start has none)
ran() {
	local d=$1 log=$2 got=$3 want=$4 status=$5 by=$6
	[ "$got" = "$want" ] && ok || bad "$d: exit $got, expected $want: $(grep error "$log" | head -2)"
	$PY - "$d" "$status" "$by" <<'PY' && ok || bad "$d: the summary: $(cat "$d/summary.json" | grep -E 'status|stopped_by')"
import json, sys
d, status, by = sys.argv[1:]
s = json.load(open(d + "/summary.json"))
if s.get("status") != status:
    sys.exit("status %r" % s.get("status"))
if by == "-":
    if "stopped_by" in s:
        sys.exit("stopped_by %r" % s["stopped_by"])
elif not str(s.get("stopped_by", "")).startswith(by):
    sys.exit("stopped_by %r" % s.get("stopped_by"))
PY
}

# every file and folder of DIR (dot-files too): name, kind, size, mtime to the nanosecond,
# and a regular file's checksum
snap() { (cd "$1" && find . -printf '%p %y %s %T@\n' | sort && find . -type f -exec md5sum {} + | sort); }
# what a --resume did to the files DIR held before it (the snapshot SNAP): the ones it
# continues (the summary, the checkpoint, the logs it appends to, the folder's own lists)
# aside, a file the run wrote before its checkpoint is as it was, and one it writes again
# after it (a sample, the final and last good states of a run that fails the same way)
# with the same bytes keeps its mtime too: only the ending's states may change, and only
# in bytes (the run went on otherwise)
# usage: kept DIR SNAP
kept() {
	local d=$1 snap=$2 why
	snap "$d" >"$snap.now"
	why=$($PY - "$snap" "$snap.now" 2>&1 <<'PY'
import sys
goes_on = {"./summary.json", "./checkpoint", "./.vmflow.lock", "./.vmflow-files", "./log.csv", "./t1.csv"}
ending = {"./state_final.json", "./state_last_good.json"}
def entries(lines):
    # "NAME KIND SIZE MTIME" lines, then "MD5  NAME" lines: {name: [md5, size mtime]}
    out = {}
    for l in lines:
        f = l.split()
        if len(f) == 4 and f[1] == "f":
            out.setdefault(f[0], [None, None])[1] = " ".join(f[2:])
        elif len(f) == 2:
            out.setdefault(f[1], [None, None])[0] = f[0]
    return out
was, now = (entries(open(p).read().splitlines()) for p in sys.argv[1:3])
bad = []
for n in sorted(set(was) - goes_on):
    if n not in now:
        bad.append("%s is gone" % n)
    elif was[n][0] == now[n][0] and was[n][1] != now[n][1]:
        bad.append("%s was written again with the same bytes (size mtime %s, now %s)"
                   % (n, was[n][1], now[n][1]))
    elif was[n][0] != now[n][0] and n not in ending:
        bad.append("%s changed" % n)
if bad:
    sys.exit("; ".join(bad))
PY
) && ok || bad "--resume of $d: $why"
}

# its last stage's end: --resume of it takes no step, says in one line that the run is
# finished, exits 0, and changes no file of the folder (bytes, mtime; the lock file too)
$V run $Q -o "$T/fin" -q "${ONE[@]}" >"$T/fin.log" 2>&1
ends "$T/fin" "$T/fin.log" $? 0 finished -
snap "$T/fin" >"$T/fin.snap" && cp "$T/fin/summary.json" "$T/fin.summary.json"
sleep 0.05 # an mtime rewritten would be another
$V run --resume "$T/fin" -q >"$T/fin.res.log" 2>&1
ran "$T/fin" "$T/fin.res.log" $? 0 finished -
[ "$(wc -l <"$T/fin.res.log")" = 1 ] &&
	grep -qxF "vmflow: $T/fin: the run is finished (its summary.json says so): nothing was done, no file of it changed (to run it again: vmflow run $T/fin/pipeline.resolved.yaml -o ANOTHER_DIR)" "$T/fin.res.log" &&
	ok || bad "--resume of a finished run said: $(cat "$T/fin.res.log")"
snap "$T/fin" | diff "$T/fin.snap" - >"$T/fin.diff" && ok || bad "--resume of a finished run changed its folder: $(cat "$T/fin.diff")"
# the same with options that would change a run (another thread count, --max-steps)
$V run --resume "$T/fin" -q --threads 2 --max-steps 0 >"$T/fin.res2.log" 2>&1 &&
	snap "$T/fin" | cmp -s "$T/fin.snap" - && ok || bad "--resume --threads 2 --max-steps 0 of a finished run: $(cat "$T/fin.res2.log")"
# a run that reached its end, checkpointed it, and lost its summary in the wrap-up (killed
# there, a disk full) is not finished: --resume redoes the wrap-up only, taking no step,
# and writes the same files (the summary's clock figures add the wrap-up's)
cp -a "$T/fin" "$T/wrap" && rm "$T/wrap/summary.json"
sums() { (cd "$1" && find . -type f ! -name .vmflow.lock ! -name summary.json ! -name checkpoint -exec md5sum {} + | sort); }
sums "$T/wrap" >"$T/wrap.sum"
$V run --resume "$T/wrap" -q >"$T/wrap.res.log" 2>&1
ends "$T/wrap" "$T/wrap.res.log" $? 0 finished -
grep -q "^vmflow: finished at t = 1 after 0 steps" "$T/wrap.res.log" && ok || bad "--resume of a run ended before its summary took steps: $(cat "$T/wrap.res.log")"
sums "$T/wrap" | diff "$T/wrap.sum" - >"$T/wrap.diff" && ok || bad "--resume of a run ended before its summary changed its files: $(cat "$T/wrap.diff")"
$PY - "$T/fin.summary.json" "$T/wrap/summary.json" <<'PY' && ok || bad "the wrap-up redone wrote another summary"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
for s in (a, b):
    for k in ("wall_seconds", "replay_seconds", "steps_per_second"):
        s.pop(k, None)
sys.exit(a != b)
PY

# --max-steps, then --resume: the finished run's state, bit for bit
$V run $Q -o "$T/ms" -q "${ONE[@]}" --max-steps 37 >"$T/ms.log" 2>&1
ends "$T/ms" "$T/ms.log" $? 0 stopped "--max-steps"
snap "$T/ms" >"$T/ms.snap"
$V run --resume "$T/ms" -q >"$T/ms.res.log" 2>&1
ends "$T/ms" "$T/ms.res.log" $? 0 finished -
kept "$T/ms" "$T/ms.snap"
cmp -s "$T/fin/state_final.json" "$T/ms/state_final.json" && ok || bad "--max-steps then --resume: another final state"

# the same, its summary hand-edited to say finished: it names its stop (stopped_by), which a
# finished run's never does, so --resume says so and goes on from the checkpoint
$V run $Q -o "$T/ms2" -q "${ONE[@]}" --max-steps 37 >"$T/ms2.log" 2>&1
sed -i 's/"status": "stopped"/"status": "finished"/' "$T/ms2/summary.json"
$V run --resume "$T/ms2" -q >"$T/ms2.res.log" 2>&1
ends "$T/ms2" "$T/ms2.res.log" $? 0 finished -
grep -qF "vmflow: warning: $T/ms2/summary.json: \"status\": \"finished\" beside \"stopped_by\": \"--max-steps\"" "$T/ms2.res.log" &&
	ok || bad "--resume of a stopped run whose summary says finished: $(cat "$T/ms2.res.log")"
cmp -s "$T/fin/state_final.json" "$T/ms2/state_final.json" && ok || bad "--resume of a stopped run whose summary says finished: another final state"

# a signal, then --resume: a run of as many steps in one go, bit for bit
for sig in TERM INT; do
	d=$T/sig$sig
	$V run $Q -o "$d" -q --set stages.0.until=100000 --set "observers=[{plugin: log, every: 10}]" \
		--set checkpoint.every=5 >"$d.log" 2>&1 &
	pid=$!
	wait_for -p $pid 60 "the first checkpoint of $d" test -f "$d/checkpoint"
	kill -$sig $pid
	wait $pid
	rc=$?
	want="SIGTERM at step"; [ $sig = INT ] && want="SIGINT (Ctrl-C) at step"
	ends "$d" "$d.log" $rc 130 interrupted "$want"
	n=$(sed -n 's/.*"steps": \([0-9]*\).*/\1/p' "$d/summary.json")
	snap "$d" >"$d.snap"
	$V run --resume "$d" -q --max-steps 20 >"$d.res.log" 2>&1
	ends "$d" "$d.res.log" $? 0 stopped "--max-steps"
	kept "$d" "$d.snap"
	$V run $Q -o "$d.ref" -q --set stages.0.until=100000 --set "observers=[{plugin: log, every: 10}]" \
		--set checkpoint.every=5 --max-steps $((n + 20)) >/dev/null 2>&1
	cmp -s "$d.ref/state_final.json" "$d/state_final.json" && ok || bad "SIG$sig after $n steps, then --resume: another state than $((n + 20)) steps in one go"
done

# the closing line of a resumed run counts its own invocation: its steps, time, pace and
# T1s (the summary has the whole run's)
$V run "$S/configs/quickstart.yaml" -o "$T/cl" --max-steps 5000 --set observers=[] >"$T/cl1.log" 2>&1
a=$(sed -n 's/.*"t1_count": \([0-9]*\).*/\1/p' "$T/cl/summary.json")
$V run --resume "$T/cl" --max-steps 1000 >"$T/cl2.log" 2>&1
b=$(sed -n 's/.*"t1_count": \([0-9]*\).*/\1/p' "$T/cl/summary.json")
[ -n "$a" ] && [ "$a" -gt 0 ] && grep -q "after 1000 steps in .* steps/s, $((b - a)) T1s)$" "$T/cl2.log" && ok ||
	bad "the closing line of a resumed run (T1s $a then $b in the summary): $(cat "$T/cl2.log")"

# a run that took no steps measured no pace: null with its reason, not 0, in the summary
# and in the closing line
$V run "$S/configs/quickstart.yaml" -o "$T/z0" --max-steps 0 --set observers=[] >"$T/z0.log" 2>&1
grep -q '"steps_per_second": null' "$T/z0/summary.json" && grep -q '"steps_per_second_reason": "no steps taken"' "$T/z0/summary.json" &&
	grep -q "after 0 steps in .* (no steps, 0 T1s)$" "$T/z0.log" && ok || bad "a run of no steps: $(cat "$T/z0.log" "$T/z0/summary.json")"

# the watchdog's stop: failed, and a resume from its last checkpoint stops the same way
WD=(--set watchdog.on_defect=stop --set observers=[] --set forces.1.zeta=0.35 --set stages.0.until=50 --set checkpoint.every=20)
$V run $S/configs/quickstart.yaml -o "$T/wd" -q "${WD[@]}" >"$T/wd.log" 2>&1
ends "$T/wd" "$T/wd.log" $? 1 failed "an error of the run's own (a rerun repeats it): mesh watchdog at step"
snap "$T/wd" >"$T/wd.snap"
$V run --resume "$T/wd" -q >"$T/wd.res.log" 2>&1
ends "$T/wd" "$T/wd.res.log" $? 1 failed "an error of the run's own (a rerun repeats it): mesh watchdog at step"
kept "$T/wd" "$T/wd.snap"
# its state_last_good.json is this attempt's again: not said to be an earlier one's
grep -q "state_last_good.json)$" "$T/wd.res.log" && ok || bad "the failed resume's closing line: $(tail -1 "$T/wd.res.log")"

# a non-finite force: failed, naming the plugin; a resume stops the same way
NAN=(--set "forces=[{plugin: area_perimeter, K_A: 1, A0: 1, K_P: 0.02, p0: 3.85}, {plugin: nanforce, vertex: 7, after: 0.5}]")
$V run $Q -o "$T/nan" -q "${ONE[@]}" "${NAN[@]}" --set checkpoint.every=20 >"$T/nan.log" 2>&1
ends "$T/nan" "$T/nan.log" $? 1 failed "an error of the run's own (a rerun repeats it): "
grep -q '"stopped_by": ".*nanforce' "$T/nan/summary.json" && ok || bad "a NaN's stopped_by does not name nanforce: $(grep stopped_by "$T/nan/summary.json")"
snap "$T/nan" >"$T/nan.snap"
$V run --resume "$T/nan" -q >"$T/nan.res.log" 2>&1
ends "$T/nan" "$T/nan.res.log" $? 1 failed "an error of the run's own (a rerun repeats it): "
kept "$T/nan" "$T/nan.snap"

# a plugin's error mid-run (readback's input is missing): failed, the plugin's words
RB=(--set stages.0.until=0.1 --set "observers=[{plugin: log, every: 1}, {plugin: readback, every: 2, from: 0.05}]")
$V run $Q -o "$T/pe" -q "${RB[@]}" >"$T/pe.log" 2>&1
ends "$T/pe" "$T/pe.log" $? 1 failed "an error of the run's own (a rerun repeats it): observers[1] (plugin readback) sample failed at step 6"

# an unreadable input: failed, naming it; before a checkpoint, --resume is refused saying
# how to run it again, and changes nothing; after one, once the file reads, --resume
# finishes the run as one that never met it
mkdir -p "$T/ur0/input.txt"
$V run $Q -o "$T/ur0" -q "${RB[@]}" >"$T/ur0.log" 2>&1
ends "$T/ur0" "$T/ur0.log" $? 1 failed "a file that could not be read: observers[1] (plugin readback) sample failed at step 6, t = 0.06: $T/ur0/input.txt is not a regular file"
(cd "$T/ur0" && ls -l --time-style=+%s.%N) >"$T/ur0.ls"
$V run --resume "$T/ur0" -q >"$T/ur0.res.log" 2>&1
ran "$T/ur0" "$T/ur0.res.log" $? 1 failed "a file that could not be read: "
grep -qF "$T/ur0/checkpoint: error: no checkpoint to resume from (the run ended before its first; to run it again from its start: vmflow run FILE.yaml -o $T/ur0 --overwrite)" "$T/ur0.res.log" &&
	ok || bad "--resume without a checkpoint: $(cat "$T/ur0.res.log")"
(cd "$T/ur0" && ls -l --time-style=+%s.%N) | cmp -s - "$T/ur0.ls" && ok || bad "the refused resume changed the folder"
RB+=(--set checkpoint.every=4)
mkdir -p "$T/ur/input.txt" "$T/urok" && echo hello >"$T/urok/input.txt"
$V run $Q -o "$T/ur" -q "${RB[@]}" >"$T/ur.log" 2>&1
ends "$T/ur" "$T/ur.log" $? 1 failed "a file that could not be read: observers[1] (plugin readback) sample failed at step 6, t = 0.06: $T/ur/input.txt is not a regular file"
rmdir "$T/ur/input.txt" && echo hello >"$T/ur/input.txt"
snap "$T/ur" >"$T/ur.snap" && cp "$T/ur/state_last_good.json" "$T/ur.snap.lg"
$V run --resume "$T/ur" -q >"$T/ur.res.log" 2>&1
ends "$T/ur" "$T/ur.res.log" $? 0 finished -
kept "$T/ur" "$T/ur.snap"
# the failed attempt's last sound state stays (nothing finished is erased), and the closing
# line says whose it is: not the finished run's end
grep -q "state_final.json, state_last_good.json (an earlier attempt's last sound state), and 1 more file" "$T/ur.res.log" &&
	cmp -s "$T/ur.snap.lg" "$T/ur/state_last_good.json" && ok ||
	bad "the failed attempt's state_last_good.json after the resume finished: $(tail -1 "$T/ur.res.log")"
$V run $Q -o "$T/urok" -q "${RB[@]}" >/dev/null 2>&1
cmp -s "$T/urok/state_final.json" "$T/ur/state_final.json" && ok ||
	bad "an unreadable input made readable, then --resume: not the run that never met it"
finish
