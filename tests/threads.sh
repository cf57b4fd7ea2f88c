#!/usr/bin/env bash
# The run's threads from the command line: --threads N and its bad values, the count in
# summary.json and the resolved pipeline, a checkpoint resumed on another number of
# threads, and the final states of scenes with T1s the same bit for bit on 1, 2 and 3.
# usage: threads.sh BUILD_DIR SOURCE_DIR
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
B=$1 S=$2 V=$1/vmflow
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

finish
