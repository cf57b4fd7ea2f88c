#!/bin/sh
# Two builds' final states, byte for byte, for the runs a change to the T1 pass's checks
# must leave alone: the shipped configs shortened to N steps, and the bench states of
# `make bench` with its rows' settings (heun and Euler; the substrate channel), each on
# 1 and 2 threads. Prints one line a run, "same" or "DIFFERENT", and exits 1 on any
# difference. Nothing is written outside OUT (a new folder under /tmp by default).
# usage: bench/same_states.sh OLD_BUILD NEW_BUILD [STEPS] [SCENES_DIR]
#        (default 600 steps; scenes: $VMFLOW_SCENES, else NEW_BUILD/scenes)
set -eu
OLD=$(cd "$1" && pwd)
NEW=$(cd "$2" && pwd)
N=${3:-600}
cd "$(dirname "$0")/.."
S=${4:-${VMFLOW_SCENES:-$NEW/scenes}}
OUT=$(mktemp -d /tmp/same_states.XXXXXX)
P=dissipation.profile=true
E="integrator={plugin: euler, dt: 0.01}"
H16="integrator={plugin: heun, dt: 0.16}"
H08="integrator={plugin: heun, dt: 0.08}"
bad=0
one() { # name threads args...
	name=$1 th=$2
	shift 2
	for b in old new; do
		eval bin=\$$(echo $b | tr a-z A-Z)/vmflow
		"$bin" run -q --threads "$th" --max-steps "$N" -o "$OUT/$name.$th.$b" "$@" \
			>"$OUT/$name.$th.$b.log" 2>&1 || true
	done
	if [ -f "$OUT/$name.$th.old/state_final.json" ] &&
	   cmp -s "$OUT/$name.$th.old/state_final.json" "$OUT/$name.$th.new/state_final.json"; then
		echo "same      $name ($th thread(s), $N steps)"
	else
		echo "DIFFERENT $name ($th thread(s), $N steps): $OUT"
		bad=1
	fi
}
for th in 1 2; do
	for c in quickstart channel_internal stripe channel_substrate channel_mixed \
		 periodic_internal; do
		one "$c" $th "configs/$c.yaml"
	done
	one flowing-heun $th configs/channel_internal.yaml --set "$H16" \
		--state "$S/channel48x14_zeta0.1_flowing.json"
	one flowing-euler $th configs/channel_internal.yaml --set "$E" \
		--state "$S/channel48x14_zeta0.1_flowing.json"
	one storm-heun $th configs/channel_internal.yaml --set forces.1.zeta=0.04 --set "$H08" \
		--state "$S/channel48x14_zeta0.04_t1storm.json"
	one storm-euler $th configs/channel_internal.yaml --set forces.1.zeta=0.04 --set "$E" \
		--state "$S/channel48x14_zeta0.04_t1storm.json"
	one substrate $th configs/channel_substrate.yaml \
		--state "$S/channel48x14_substrate_t2000.json"
done
[ "$bad" = 0 ] && rm -rf "$OUT"
exit $bad
