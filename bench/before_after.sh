#!/bin/sh
# The 48 x 14 scenes of `make bench`, for two builds interleaved scene by scene and
# ROUNDS times over (the machine's speed drifts between minutes: compare rows of one
# round, and the x column, mean over the floor of the same run, across rounds).
# usage: bench/before_after.sh OLD_BUILD NEW_BUILD [ROUNDS] [SCENES_DIR]
#        (default 2 rounds; scenes: NEW_BUILD/scenes, made by bench/make_scenes.sh when
#        missing)
# Each line: round, build (old/new), then vmflow_bench's columns for the scene; the
# substrate channel from t = 2000 last (SUB_STEPS, default 20000 as in `make bench`).
set -eu
OLD=$(cd "$1" && pwd)
NEW=$(cd "$2" && pwd)
ROUNDS=${3:-2}
cd "$(dirname "$0")/.."
S=${4:-$NEW/scenes}
[ -n "${4:-}" ] || sh bench/make_scenes.sh "$NEW/vmflow" "$S"
C=configs/channel_internal.yaml
P=dissipation.profile=true
E="integrator={plugin: euler, dt: 0.01}"
one() { # round tag label build args...
	r=$1 tag=$2 label=$3 b=$4
	shift 4
	"$b/vmflow_bench" "$C" --set $P "$@" --outputs 2>/dev/null | tail -1 |
		sed "s|^$C *|$r $tag $label |"
}
both() { # round label args...
	r=$1 label=$2
	shift 2
	one "$r" old "$label" "$OLD" "$@"
	one "$r" new "$label" "$NEW" "$@"
}
sub() { # round tag build: make bench's substrate row (its config keeps no factor to profile)
	"$3/vmflow_bench" configs/channel_substrate.yaml \
		--state "$S/channel48x14_substrate_t2000.json" --steps ${SUB_STEPS:-20000} --outputs \
		2>/dev/null | tail -1 | sed "s|^configs/channel_substrate.yaml *|$1 $2 substrate-euler |"
}
r=1
while [ "$r" -le "$ROUNDS" ]; do
	both $r "internal-euler-lattice" --set "$E" --warmup 20000 --steps 20000
	both $r "storm-heun0.08" --set forces.1.zeta=0.04 --set "integrator={plugin: heun, dt: 0.08}" \
		--state "$S/channel48x14_zeta0.04_t1storm.json" --steps 625
	both $r "storm-euler" --set forces.1.zeta=0.04 --set "$E" \
		--state "$S/channel48x14_zeta0.04_t1storm.json" --steps 5000
	both $r "flowing-heun0.16" --set "integrator={plugin: heun, dt: 0.16}" \
		--state "$S/channel48x14_zeta0.1_flowing.json" --steps 1563
	both $r "flowing-euler" --set "$E" \
		--state "$S/channel48x14_zeta0.1_flowing.json" --steps 25000
	sub $r old "$OLD"
	sub $r new "$NEW"
	r=$((r + 1))
done
