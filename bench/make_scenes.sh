#!/bin/sh
# The developed states the benchmarks step from (a T1 storm, a flowing channel, a
# substrate-friction channel, a young 200 x 200 box), made from the shipped configs with fixed seeds, so that a clone has
# everything `make bench`, bench/crossover.sh and bench/before_after.sh need. Each scene is
# made once (a few minutes in all on one core) and kept; an existing file is not remade.
# The figures in docs/ were measured on scenes made by this recipe with earlier builds: a
# scene made today is the same kind of state (same config, seed, time), not the same bytes,
# so its T1 rate differs within what one trajectory to another does.
# usage: bench/make_scenes.sh VMFLOW [DIR]          (default DIR: the build tree's scenes/)
#   channel48x14_zeta0.1_flowing.json    configs/channel_internal.yaml, seed 7, to t = 4e4:
#                                        a developed unidirectional flow
#   channel48x14_zeta0.04_t1storm.json   the same at zeta = 0.04 (near its flow threshold),
#                                        heun dt = 0.08, to t = 37652: hundreds of T1s per
#                                        unit time, most of them junctions flipping back
#   channel48x14_substrate_t2000.json    configs/channel_substrate.yaml (seed 1, Euler dt =
#                                        0.01) to t = 2000: developed chaotic motion under
#                                        substrate friction, ~30 T1s per step
#   periodic200x200_zeta0.1_t168.json.gz configs/periodic_internal.yaml at 200 x 200 cells,
#                                        heun dt = 0.16, to t = 168.64 (early development)
set -eu
V=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
D=${2:-$(dirname "$V")/scenes}
mkdir -p "$D"
D=$(cd "$D" && pwd)
cd "$(dirname "$0")/.."
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
one() { # file config sets...
	f=$1 c=$2
	shift 2
	[ -s "$D/$f" ] && return 0
	echo "make_scenes: $D/$f ($c $*)" >&2
	"$V" run "$c" -o "$T/$f.run" -q --set 'observers=[]' --set checkpoint.enabled=false "$@"
	case $f in
	*.gz) gzip -c "$T/$f.run/state_final.json" >"$D/$f.tmp" ;;
	*) cp "$T/$f.run/state_final.json" "$D/$f.tmp" ;;
	esac
	mv "$D/$f.tmp" "$D/$f"
}
one channel48x14_zeta0.1_flowing.json configs/channel_internal.yaml --set seed=7 \
	--set 'stages=[{name: develop, until: 4e4}]'
one channel48x14_zeta0.04_t1storm.json configs/channel_internal.yaml --set forces.1.zeta=0.04 \
	--set 'integrator={plugin: heun, dt: 0.08}' --set 'stages=[{name: develop, until: 37652}]'
one channel48x14_substrate_t2000.json configs/channel_substrate.yaml \
	--set 'stages=[{name: develop, until: 2000}]'
one periodic200x200_zeta0.1_t168.json.gz configs/periodic_internal.yaml \
	--set 'tissue.cells=[200, 200]' --set 'integrator={plugin: heun, dt: 0.16}' \
	--set 'stages=[{name: run, until: 168.64}]'
