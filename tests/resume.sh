#!/usr/bin/env bash
# Kill a run with SIGKILL at random moments (several times), resume it each time with
# `vmflow run --resume`, and compare the final state and every output file byte for byte
# with an uninterrupted run. summary.json may differ only in its wall-clock figures.
# One more run is stopped with SIGTERM: it must exit 130 and say how to resume.
# The lock file (pid, start time) and the order of .vmflow-files are the run's own.
# usage: resume.sh BUILD_DIR SOURCE_DIR
set -u
V=$1/vmflow S=$2
CFG=$S/tests/data/resume.yaml
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { echo "FAIL: $*"; fail=$((fail + 1)); }
"$V" run "$CFG" -o "$T/ref" -q >"$T/ref.log" 2>&1 || { cat "$T/ref.log"; exit 1; }
# wall time of one run, to choose kill moments inside it
start=$(date +%s%N); "$V" run "$CFG" -o "$T/timing" -q >/dev/null 2>&1; end=$(date +%s%N)
ms=$(( (end - start) / 1000000 )); [ $ms -lt 50 ] && ms=50
same() { # compare two run folders
	local a=$1 b=$2 out
	out=$(diff -r -x summary.json -x checkpoint -x .vmflow.lock -x .vmflow-files "$a" "$b" 2>&1) ||
		{ echo "$out" | head -5; return 1; }
	# the list of what the run wrote (for --overwrite) names the same files, in any order
	out=$(diff <(sort -u "$a/.vmflow-files") <(sort -u "$b/.vmflow-files")) ||
		{ echo ".vmflow-files differ: $out" | head -5; return 1; }
	python3 - "$a/summary.json" "$b/summary.json" <<'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
for s in (a, b):
    for k in ("wall_seconds", "steps_per_second"):
        s.pop(k, None)
if a != b:
    print("summary.json differs:", {k: (a.get(k), b.get(k)) for k in set(a) | set(b) if a.get(k) != b.get(k)})
    sys.exit(1)
PY
}
RANDOM=12345
for k in 1 2 3 4; do
	d="$T/run$k"
	kills=0
	"$V" run "$CFG" -o "$d" -q >"$d.log" 2>&1 &
	pid=$!
	# kill it one to three times at random moments, resuming in between
	for round in $(seq $((1 + RANDOM % 3))); do
		sleep "$(awk -v r=$RANDOM -v ms=$ms 'BEGIN { printf "%.3f", (0.1 + 0.8 * r / 32768) * ms / 1000 }')"
		kill -9 $pid 2>/dev/null && kills=$((kills + 1))
		wait $pid 2>/dev/null
		if [ -f "$d/checkpoint" ]; then
			"$V" run --resume "$d" -q >>"$d.log" 2>&1 &
		else
			rm -rf "$d"; "$V" run "$CFG" -o "$d" -q >>"$d.log" 2>&1 &
		fi
		pid=$!
	done
	wait $pid || { bad "run $k did not finish after resuming"; tail -5 "$d.log"; continue; }
	if same "$T/ref" "$d"; then ok; echo "run $k: killed $kills times, resumed: identical"; else bad "run $k ($kills kills) differs from the uninterrupted run"; fi
done
# SIGTERM: clean stop, non-zero exit, a one-line hint, then a resume that matches
# (this machine's speed drifts: if the run ends before the signal, try again sooner)
frac=0.5
for attempt in 1 2 3 4; do
	rm -rf "$T/term"
	"$V" run "$CFG" -o "$T/term" -q >"$T/term.log" 2>&1 &
	pid=$!
	sleep "$(awk -v ms=$ms -v f=$frac 'BEGIN { printf "%.3f", f * ms / 1000 }')"
	kill -TERM $pid
	wait $pid; rc=$?
	[ $rc -ne 0 ] && break
	frac=$(awk -v f=$frac 'BEGIN { print f / 2 }')
done
if [ $rc -eq 130 ] && grep -q "continue with: vmflow run --resume" "$T/term.log"; then ok; else
	bad "SIGTERM: exit $rc, log: $(tail -2 "$T/term.log")"; fi
"$V" run --resume "$T/term" -q >>"$T/term.log" 2>&1 && same "$T/ref" "$T/term" && ok || bad "resume after SIGTERM differs"
# a plugin that draws from the run's generator in init (which runs again on resume) and
# at every step: the generator is restored after the inits, so the resumed run is the
# same run (tests/plugins/rnginit.c)
R="forces=[{plugin: area_perimeter, K_P: 0.02, p0: 3.85}, {plugin: rnginit}]"
export VMFLOW_PLUGIN_PATH=$1/tests/plugins
"$V" run "$CFG" -o "$T/gref" -q --set "$R" --set stages.1.until=80 >"$T/g.log" 2>&1
"$V" run "$CFG" -o "$T/g" -q --set "$R" --set stages.1.until=80 --max-steps 4321 >>"$T/g.log" 2>&1
"$V" run --resume "$T/g" -q >>"$T/g.log" 2>&1 && same "$T/gref" "$T/g" && ok ||
	{ bad "a plugin drawing from ctx->rng in init: the resumed run differs"; grep error "$T/g.log" | head -2; }
unset VMFLOW_PLUGIN_PATH
# a run stopped where the thermal noise has pushed a wall cell's free vertex past the
# wall line (vertex 178 at step 19300 of this seed): the channel takes its checkpoint back
"$V" run "$CFG" -o "$T/past" -q --max-steps 19300 >"$T/past.log" 2>&1
python3 - "$T/past/state_final.json" <<'PY' && ok || bad "no vertex past the wall at step 19300 (the scene changed: pick another step)"
import json, sys
s = json.load(open(sys.argv[1]))
ly = s["box"]["ly"]
sys.exit(0 if any(v[1] < 0 or v[1] > ly for v in s["vertices"]) else 1)
PY
"$V" run --resume "$T/past" -q >>"$T/past.log" 2>&1 && same "$T/ref" "$T/past" && ok ||
	{ bad "resume with a vertex past the wall"; grep error "$T/past.log" | head -2; }
# the adaptive integrator keeps its step size and first-same-as-last stage in the
# checkpoint: a killed bs32 run resumes bit for bit too (without the thermal noise, which
# an adaptive integrator refuses)
A="integrator={plugin: bs32, dt: 0.01, atol: 1e-5, max_dt: 0.5}"
F="forces=[{plugin: area_perimeter, K_P: 0.02, p0: 3.85}, {plugin: active_nematic, zeta: 0.15}]"
"$V" run "$CFG" -o "$T/aref" -q --set "$A" --set "$F" >"$T/aref.log" 2>&1 || { bad "bs32 run"; tail -3 "$T/aref.log"; }
"$V" run "$CFG" -o "$T/akill" -q --set "$A" --set "$F" >"$T/akill.log" 2>&1 &
pid=$!
for i in $(seq 200); do [ -f "$T/akill/checkpoint" ] && break; sleep 0.01; done
sleep 0.05
kill -9 $pid 2>/dev/null
wait $pid 2>/dev/null
if [ -f "$T/akill/checkpoint" ]; then
	"$V" run --resume "$T/akill" -q >>"$T/akill.log" 2>&1 && same "$T/aref" "$T/akill" && ok ||
		bad "bs32: the resumed run differs"
else
	bad "bs32: no checkpoint to resume from"
fi
echo "$pass passed, $fail failed"
[ $fail -eq 0 ]
