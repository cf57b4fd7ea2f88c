#!/usr/bin/env bash
# The run's threads from the command line: --threads N and its bad values, the count in
# summary.json and the resolved pipeline, a checkpoint resumed on another number of
# threads, and the final states of scenes with T1s the same bit for bit on 1, 2 and 3.
# usage: threads.sh BUILD_DIR SOURCE_DIR
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
B=$1 S=$(cd "$2" && pwd) V=$1/vmflow
check() { local what=$1; shift; if "$@" >"$T/last.out" 2>&1; then ok; else bad "$what"; sed 's/^/  | /' "$T/last.out" | head -20; fi; }
fails() { # fails WHAT EXPECTED-TEXT CMD...: exits nonzero and says EXPECTED-TEXT
	local what=$1 says=$2; shift 2
	if "$@" >"$T/last.out" 2>&1; then bad "$what: accepted"; return; fi
	if grep -qF -- "$says" "$T/last.out"; then ok; else bad "$what: said"; sed 's/^/  | /' "$T/last.out" | head -5; fi
}
Q=$S/configs/quickstart.yaml

check "run --help names --threads" sh -c "$V run --help | grep -q -- '--threads N'"
for v in 0 -1 two 1.5 257 ''; do
	fails "--threads '$v'" "--threads $v: expected a whole number from 1 to 256" \
		"$V" run "$Q" -o "$T/bad" --threads "$v" --max-steps 1 -q
done
[ -e "$T/bad" ] && bad "a refused --threads made a folder" || ok
fails "check --threads" "--threads is for 'vmflow run' only" "$V" check "$Q" --threads 2
# the pipeline key's bad value through --set: file, key, value and what is expected
fails "--set threads=0" "threads: 0 is out of range; expected 1 <= threads <= 256" \
	"$V" run "$Q" -o "$T/bad" --set threads=0 --max-steps 1 -q

# the count in summary.json and the resolved pipeline; --threads overrides the key
check "run --threads 2" "$V" run "$Q" -o "$T/two" --set threads=3 --threads 2 --max-steps 3 -q
check "summary says 2 threads" grep -q '"threads": 2' "$T/two/summary.json"
check "resolved pipeline says 2 threads" grep -qx 'threads: 2' "$T/two/pipeline.resolved.yaml"
check "the key alone" "$V" run "$Q" -o "$T/three" --set threads=3 --max-steps 3 -q
check "summary says 3 threads" grep -q '"threads": 3' "$T/three/summary.json"

# a checkpoint is not tied to its thread count: a run stopped on 1 thread and resumed on
# 3 ends where an uninterrupted run on 2 does
R=$S/tests/data/resume.yaml
short=(--set 'stages=[{name: develop, until: 2}, {name: measure, until: 4}]' --set checkpoint.every=50)
check "whole run, 2 threads" "$V" run "$R" -o "$T/whole" "${short[@]}" --threads 2 -q
check "first part, 1 thread" "$V" run "$R" -o "$T/parts" "${short[@]}" --threads 1 --max-steps 170 -q
check "resumed on 3 threads" "$V" run --resume "$T/parts" --threads 3 -q
check "summary of the resumed run says 3" grep -q '"threads": 3' "$T/parts/summary.json"
check "resumed final state identical" cmp "$T/whole/state_final.json" "$T/parts/state_final.json"
check "resumed t1.csv identical" cmp "$T/whole/t1.csv" "$T/parts/t1.csv"

# the same bits on 1, 2 and 3 threads: final state (positions, forces, velocities), the T1
# log, the energies; two scenes with T1s, large enough for several items of each pass
# (the core cuts its passes into a fixed number of cells or vertices per item)
obs='observers=[{plugin: log, every: 10, timing: false}]'
scene() { # NAME CONFIG SETS...
	local name=$1 cfg=$2; shift 2
	for n in 1 2 3; do
		"$V" run "$cfg" -o "$T/$name.$n" -q --threads $n --set t1.log=true --set "$obs" "$@" \
			>"$T/$name.$n.log" 2>&1 || { bad "$name on $n threads did not run"; sed 's/^/  | /' "$T/$name.$n.log" | head -5; return; }
	done
	t1s=$(sed -n 's/.*"t1_count": \([0-9]*\).*/\1/p' "$T/$name.1/summary.json")
	[ "${t1s:-0}" -ge "$min_t1" ] && ok || bad "$name: ${t1s:-no} T1s, fewer than the $min_t1 it is chosen for"
	for n in 2 3; do
		for f in state_final.json t1.csv log.csv; do
			cmp -s "$T/$name.1/$f" "$T/$name.$n/$f" && ok || bad "$name: $f on $n threads differs from 1 thread's"
		done
	done
}
# a disordered 20 x 20 periodic tissue, internal friction, active: T1s from the start
min_t1=50
scene periodic20 "$S/configs/periodic_internal.yaml" \
	--set 'tissue={lattice: voronoi, cells: [20, 20], relax: 5, perturb: 0}' --set 'stages=[{until: 5}]'
# the 12 x 10 channel in a T1 storm (tests/data/storm_12x10.json, test_physics.c has its recipe)
min_t1=300
scene storm "$S/configs/channel_internal.yaml" --set "tissue={state: $S/tests/data/storm_12x10.json}" \
	--set forces.1.zeta=0.06 --set 'integrator={plugin: heun, dt: 0.08}' --set 'stages=[{until: 6008}]' \
	--set watchdog.on_defect=warn

finish
