#!/bin/sh
# The periodic box from its developed state (t = 168.64, zeta 0.1) at heun 0.16 on 1 and 2
# threads, for two builds interleaved run by run and ROUNDS times over: the solves' and the
# refresh's columns (dissipation.profile) and the mean step, to read the threads' gain of
# each build in the same minutes (compare rows of one round).
# usage: bench/box_threads.sh OLD_BUILD NEW_BUILD [ROUNDS] [SIZE] [STEPS]
#        (default 2 rounds, 200 x 200, 40 steps; the states: $VMFLOW_SCENES, else
#        NEW_BUILD/scenes, periodicSIZExSIZE_zeta0.1_t168.json.gz from bench/make_scenes.sh)
# Each line: round, build (old/new), threads, then vmflow_bench's columns.
set -eu
OLD=$(cd "$1" && pwd)
NEW=$(cd "$2" && pwd)
ROUNDS=${3:-2}
N=${4:-200}
STEPS=${5:-40}
cd "$(dirname "$0")/.."
S=${VMFLOW_SCENES:-$NEW/scenes}
ST=$S/periodic${N}x${N}_zeta0.1_t168.json.gz
[ -f "$ST" ] || { echo "box_threads.sh: no state $ST (bench/make_scenes.sh makes it)" >&2; exit 1; }
C=configs/periodic_internal.yaml
one() { # round tag build threads
	"$3/vmflow_bench" "$C" --set dissipation.profile=true --set "tissue.cells=[$N, $N]" \
		--set "integrator={plugin: heun, dt: 0.16}" --state "$ST" --steps "$STEPS" \
		--set threads="$4" 2>/dev/null | tail -1 | sed "s|^$C *|$1 $2 $4 |"
}
"$NEW/vmflow_bench" "$C" --state "$ST" --steps 0 2>/dev/null | head -1 | sed 's|^|round build threads |'
r=1
while [ "$r" -le "$ROUNDS" ]; do
	for th in 1 2; do
		one "$r" old "$OLD" "$th"
		one "$r" new "$NEW" "$th"
	done
	r=$((r + 1))
done
