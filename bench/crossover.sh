#!/bin/sh
# Where the factor's upkeep should switch from rank-1 updates to a refresh, measured: the
# same scenes and steps with `update: updown` (updates, and a refresh once they grew the
# factor) and `update: refresh` (a refresh at every T1 step), at steps that make from a few
# to a thousand T1s each, and what the default chose. docs/integrators.md shows the table.
# usage: bench/crossover.sh BUILD_DIR [SCENES_DIR]      (default: BUILD_DIR/scenes, made
#        by bench/make_scenes.sh when missing)
set -eu
B=$(cd "$1" && pwd)
cd "$(dirname "$0")/.."
S=${2:-$B/scenes}
[ -n "${2:-}" ] || sh bench/make_scenes.sh "$B/vmflow" "$S"
run() { # label config state steps sets...
	label=$1 config=$2 state=$3 steps=$4
	shift 4
	for u in updown refresh auto; do
		"$B/vmflow_bench" "$config" --state "$S/$state" --steps "$steps" \
			--set dissipation.profile=true --set dissipation.update=$u "$@" 2>/dev/null |
			tail -1 | sed "s|^$config *|$label, $u|"
	done
}
storm=channel48x14_zeta0.04_t1storm.json
run "storm euler 0.01" configs/channel_internal.yaml $storm 1000 --set forces.1.zeta=0.04
run "storm euler 0.04" configs/channel_internal.yaml $storm 250 --set forces.1.zeta=0.04 \
	--set "integrator={plugin: euler, dt: 0.04}"
for dt in 0.08 0.16 0.3; do
	run "storm heun $dt" configs/channel_internal.yaml $storm 150 --set forces.1.zeta=0.04 \
		--set "integrator={plugin: heun, dt: $dt}"
done
run "flowing euler 0.01" configs/channel_internal.yaml channel48x14_zeta0.1_flowing.json 1000
run "flowing heun 0.16" configs/channel_internal.yaml channel48x14_zeta0.1_flowing.json 300 \
	--set "integrator={plugin: heun, dt: 0.16}"
box="configs/periodic_internal.yaml periodic200x200_zeta0.1_t168.json.gz"
run "box euler 0.01" $box 6 --set "tissue.cells=[200, 200]"
run "box heun 0.16" $box 4 --set "tissue.cells=[200, 200]" \
	--set "integrator={plugin: heun, dt: 0.16}"
