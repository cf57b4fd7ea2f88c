#!/usr/bin/env bash
# Kill a run with SIGKILL at random moments (several times), resume it each time with
# `vmflow run --resume`, and compare the final state and every output file byte for byte
# with an uninterrupted run. summary.json may differ only in its wall-clock figures.
# One more run is stopped with SIGTERM: it must exit 130 and say how to resume.
# The lock file (pid, start time) and the order of .vmflow-files are the run's own.
# usage: resume.sh BUILD_DIR SOURCE_DIR
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
V=$1/vmflow S=$2
CFG=$S/tests/data/resume.yaml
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
    for k in ("wall_seconds", "replay_seconds", "steps_per_second"):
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
# SIGTERM: clean stop, non-zero exit, a one-line hint, then a resume that matches. The
# signal goes midway, once the run has drawn its frame of t = 120 (of 250): a moment the
# run itself marks, not a guess at this machine's speed
rm -rf "$T/term"
"$V" run "$CFG" -o "$T/term" -q >"$T/term.log" 2>&1 &
pid=$!
wait_for -p $pid 300 "run $pid to reach t = 120 (its frames/frame_000006.png)" test -f "$T/term/frames/frame_000006.png"
kill -TERM $pid
wait $pid; rc=$?
if [ $rc -eq 130 ] && grep -q "continue with: vmflow run --resume" "$T/term.log"; then ok; else
	bad "SIGTERM: exit $rc, log: $(tail -2 "$T/term.log")"; fi
"$V" run --resume "$T/term" -q >>"$T/term.log" 2>&1 && same "$T/ref" "$T/term" && ok || bad "resume after SIGTERM differs"
# SIGHUP (a closed terminal) and SIGPIPE (`vmflow run ... | head -1`: the reader gone)
# end a run as SIGTERM does: exit 130, a checkpoint and a summary, then a resume that matches
rm -rf "$T/hup"
"$V" run "$CFG" -o "$T/hup" -q >"$T/hup.log" 2>&1 &
pid=$!
wait_for -p $pid 300 "run $pid's first checkpoint" test -f "$T/hup/checkpoint"
kill -HUP $pid
wait $pid; rc=$?
[ $rc = 130 ] && grep -q '"status": "interrupted"' "$T/hup/summary.json" && ok || bad "SIGHUP: exit $rc, $(tail -2 "$T/hup.log")"
"$V" run --resume "$T/hup" -q >>"$T/hup.log" 2>&1 && same "$T/ref" "$T/hup" && ok || bad "resume after SIGHUP differs"
# a message in the middle of the run (a test observer's line at t = 100; the run has no
# other) meets the closed pipe
export VMFLOW_PLUGIN_PATH=$1/tests/plugins
P="observers=[{plugin: log, every: 100, timing: false}, {plugin: say, interval: 100}]"
"$V" run "$CFG" -o "$T/pref" -q --set "$P" >"$T/pref.log" 2>&1 || { bad "say reference run"; tail -3 "$T/pref.log"; }
rm -rf "$T/pipe"
"$V" run "$CFG" -o "$T/pipe" --set "$P" 2>&1 | head -1 >/dev/null
rc=${PIPESTATUS[0]}
[ $rc = 130 ] && grep -q '"status": "interrupted"' "$T/pipe/summary.json" && [ -f "$T/pipe/checkpoint" ] && ok ||
	bad "SIGPIPE: exit $rc, $(cat "$T/pipe/summary.json" 2>&1 | head -3)"
"$V" run --resume "$T/pipe" -q >"$T/pipe.log" 2>&1 && same "$T/pref" "$T/pipe" && ok || bad "resume after SIGPIPE differs: $(tail -2 "$T/pipe.log")"
unset VMFLOW_PLUGIN_PATH
# SIGTERM while the run starts: whatever is left, --resume or --overwrite takes it on
for delay in 0 0.002 0.005 0.01 0.02 0.05; do
	d="$T/start_$delay"
	"$V" run "$CFG" -o "$d" -q >"$d.log" 2>&1 &
	pid=$!
	sleep $delay
	kill -TERM $pid
	wait $pid
	if [ ! -e "$d" ]; then ok; continue; fi
	if [ -f "$d/checkpoint" ]; then "$V" run --resume "$d" -q >>"$d.log" 2>&1
	else "$V" run "$CFG" -o "$d" -q --overwrite >>"$d.log" 2>&1; fi &&
		same "$T/ref" "$d" && ok || bad "SIGTERM after $delay s of start-up: $(tail -2 "$d.log")"
done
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
# a run stopped where the thermal noise holds a wall cell's free vertex against the wall
# (vertex 178 at step 19063 of this seed, the top wall's inside, ly - 1e-9, where the
# channel put it back; before the walls confined the tissue it was past the wall line):
# no free vertex lies past a wall, and the resume is identical
"$V" run "$CFG" -o "$T/past" -q --max-steps 19063 >"$T/past.log" 2>&1
python3 - "$T/past/state_final.json" <<'PY' && ok || bad "at step 19063: a free vertex past the wall, or none held on it (the scene changed: pick another step)"
import json, sys
s = json.load(open(sys.argv[1]))
ly = s["box"]["ly"]
free = [v[1] for v, f in zip(s["vertices"], s["fixed"]) if not f]
past = [y for y in free if y < 0 or y > ly]
held = [y for y in free if y == 1e-9 or y == ly - 1e-9]
sys.exit(0 if not past and held else 1)
PY
"$V" run --resume "$T/past" -q >>"$T/past.log" 2>&1 && same "$T/ref" "$T/past" && ok ||
	{ bad "resume with a vertex held on the wall"; grep error "$T/past.log" | head -2; }
# the adaptive integrator keeps its step size and first-same-as-last stage in the
# checkpoint: a killed bs32 run resumes bit for bit too (without the thermal noise, which
# an adaptive integrator refuses)
A="integrator={plugin: bs32, dt: 0.01, atol: 1e-5, max_dt: 0.5}"
F="forces=[{plugin: area_perimeter, K_P: 0.02, p0: 3.85}, {plugin: active_nematic, zeta: 0.15}]"
# (measured to t = 1000, not 250: the run's steps after its first checkpoint then take a
# second or more, where to 250 they took ~0.15 s, less than the poll and the pause below
# on a quiet machine, so the run could end before the kill)
L="stages.1.until=1000"
"$V" run "$CFG" -o "$T/aref" -q --set "$A" --set "$F" --set "$L" >"$T/aref.log" 2>&1 || { bad "bs32 run"; tail -3 "$T/aref.log"; }
"$V" run "$CFG" -o "$T/akill" -q --set "$A" --set "$F" --set "$L" >"$T/akill.log" 2>&1 &
pid=$!
# killed a moment after its first checkpoint (step 300), so that the resume redoes
# steps past it
if wait_for -p $pid 300 "the bs32 run's first checkpoint" test -f "$T/akill/checkpoint"; then
	sleep 0.05
	kill -9 $pid 2>/dev/null
	wait $pid 2>/dev/null
	if [ -f "$T/akill/summary.json" ]; then
		bad "bs32: the run ended before the kill: $(tail -1 "$T/akill.log")"
	else
		"$V" run --resume "$T/akill" -q >>"$T/akill.log" 2>&1 && same "$T/aref" "$T/akill" && ok ||
			bad "bs32: the resumed run differs"
	fi
fi
# The h5 observer under kill -9: HDF5 rewrites its metadata in place, so tissue.h5 is only
# ever replaced whole (at each checkpoint and at the end); a resume after a kill at any
# moment has an uninterrupted run's datasets, and a tissue.h5 changed since its checkpoint
# (cut short, a block zeroed) is refused, never regrown. Needs h5py (Debian's python3).
PYH=/usr/bin/python3
if "$PYH" -c "import h5py" 2>/dev/null; then
	H=(--set "observers=[{plugin: h5, interval: 1}, {plugin: log, every: 100, timing: false}]"
		--set checkpoint.every=150 --set stages.1.until=120)
	h5same() { # the datasets of two h5 files are equal
		"$PYH" - "$1" "$2" <<'PY'
import h5py, sys, numpy as np
a, b = (h5py.File(p, "r") for p in sys.argv[1:3])
bad = [k for k in set(a) | set(b) if k not in a or k not in b or not np.array_equal(a[k][:], b[k][:])]
if bad or a["time"].shape != b["time"].shape:
    print("h5 datasets differ:", bad, a["time"].shape, b["time"].shape)
    sys.exit(1)
PY
	}
	"$V" run "$CFG" -o "$T/href" -q "${H[@]}" >"$T/href.log" 2>&1 || { bad "h5 reference run"; tail -3 "$T/href.log"; }
	start=$(date +%s%N); "$V" run "$CFG" -o "$T/htime" -q "${H[@]}" >/dev/null 2>&1; end=$(date +%s%N)
	hms=$(( (end - start) / 1000000 )); [ $hms -lt 50 ] && hms=50
	for k in 1 2 3; do
		d="$T/h$k"
		"$V" run "$CFG" -o "$d" -q "${H[@]}" >"$d.log" 2>&1 &
		pid=$!
		for round in 1 2; do
			sleep "$(awk -v r=$RANDOM -v ms=$hms 'BEGIN { printf "%.3f", (0.1 + 0.8 * r / 32768) * ms / 1000 }')"
			kill -9 $pid 2>/dev/null
			wait $pid 2>/dev/null
			if [ -f "$d/checkpoint" ]; then
				"$V" run --resume "$d" -q >>"$d.log" 2>&1 &
			else
				rm -rf "$d"; "$V" run "$CFG" -o "$d" -q "${H[@]}" >>"$d.log" 2>&1 &
			fi
			pid=$!
		done
		wait $pid || { bad "h5 run $k did not finish after resuming"; tail -3 "$d.log"; continue; }
		h5same "$T/href/tissue.h5" "$d/tissue.h5" && cmp -s "$T/href/log.csv" "$d/log.csv" && ok ||
			bad "h5 run $k: killed and resumed, its datasets differ"
		[ ! -e "$d/.tissue.h5.tmp" ] && ok || bad "h5 run $k left its working copy"
	done
	# a run stopped with checkpoints behind it, then its tissue.h5 damaged in three ways
	"$V" run "$CFG" -o "$T/hs" -q "${H[@]}" --max-steps 9000 >/dev/null 2>&1
	hexp() { # NAME PATTERN: a resume of $T/hx is refused with PATTERN, tissue.h5 untouched
		local sum0; sum0=$(md5sum <"$T/hx/tissue.h5")
		if "$V" run --resume "$T/hx" -q >"$T/hx.log" 2>&1; then bad "h5 $1: resumed"
		elif ! grep -qF "$2" "$T/hx.log"; then bad "h5 $1: $(tail -2 "$T/hx.log")"
		elif [ "$(md5sum <"$T/hx/tissue.h5")" != "$sum0" ]; then bad "h5 $1: the file was changed"
		else ok; fi
	}
	rm -rf "$T/hx"; cp -a "$T/hs" "$T/hx"; truncate -s 400000 "$T/hx/tissue.h5"
	hexp "cut short" "tissue.h5 is not a readable HDF5 file (cut short or damaged since the checkpoint)"
	rm -rf "$T/hx"; cp -a "$T/hs" "$T/hx"; dd if=/dev/zero of="$T/hx/tissue.h5" bs=4096 seek=50 count=1 conv=notrunc 2>/dev/null
	hexp "4 kB zeroed" "(the file was damaged since the checkpoint)"
	# one frame's time changed in place (a readable file, other frames): the hash says so
	rm -rf "$T/hx"; cp -a "$T/hs" "$T/hx"
	"$PYH" -c "import h5py, sys; f = h5py.File(sys.argv[1], 'r+'); f['time'][3] = 99.0" "$T/hx/tissue.h5"
	hexp "a frame changed" "the frames of dataset time differ from those the checkpoint recorded"
	# another run's tissue.h5 (a smaller tissue) put in its place
	"$V" run "$CFG" -o "$T/hother" -q "${H[@]}" --set tissue.cells=[12,6] --max-steps 300 >/dev/null 2>&1
	rm -rf "$T/hx"; cp -a "$T/hs" "$T/hx"; cp "$T/hother/tissue.h5" "$T/hx/tissue.h5"
	hexp "another run's file" "has rows of another shape than this run's tissue (216 vertices, 96 cells): not this run's file"
	# a reader holding tissue.h5 open (HDF5 takes a shared lock) does not block the run:
	# the reader (a sleep that holds the lock) keeps it until it is killed after the run,
	# and the run starts only once the lock is held
	rm -rf "$T/hx"; cp -a "$T/hs" "$T/hx"
	(exec 9<"$T/hx/tissue.h5" && flock -s 9 && exec sleep 600) &
	lpid=$!
	if wait_for -p $lpid 60 "a reader's shared lock on $T/hx/tissue.h5" flock_held "$T/hx/tissue.h5"; then
		"$V" run --resume "$T/hx" -q >"$T/hx.log" 2>&1 && h5same "$T/href/tissue.h5" "$T/hx/tissue.h5" && ok ||
			bad "h5 resume while a reader holds the file: $(tail -2 "$T/hx.log")"
	fi
	kill $lpid 2>/dev/null; wait $lpid 2>/dev/null
	# disk full (a file size limit) during the resume: a clean stop, no crash at exit, and
	# the next resume finishes with the uninterrupted run's datasets
	rm -rf "$T/hx"; cp -a "$T/hs" "$T/hx"
	(trap '' XFSZ; ulimit -f 1000; exec "$V" run --resume "$T/hx" -q) >"$T/hx.log" 2>&1
	rc=$?
	[ $rc = 1 ] && grep -qF "disk full?" "$T/hx.log" && ok || bad "h5 disk full: exit $rc, $(tail -2 "$T/hx.log")"
	"$V" run --resume "$T/hx" -q >>"$T/hx.log" 2>&1 && h5same "$T/href/tissue.h5" "$T/hx/tissue.h5" && ok ||
		bad "h5 resume after disk full: $(tail -2 "$T/hx.log")"
else
	echo "note: no h5py for $PYH: the h5 kill tests are skipped"
fi
finish
