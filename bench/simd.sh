#!/bin/sh
# The 200 x 200 box of `make bench` (heun 0.16 from its t = 168.64 state) on each vector
# unit of the supernodal refresh's dense kernels that this CPU has ($VMFLOW_SIMD: sse2,
# avx2, avx512; plugins/dissipation/friction/README.md), interleaved path by path and
# ROUNDS times over, so that a drift of the machine's speed falls on every path alike.
# Every path computes the same factor to the bit, so the T1s, factorizations and orderings
# columns agree and only the times differ: compare the refresh column (ms a step) and the
# mean within a round. Wall times: run it with the machine quiet.
# usage: bench/simd.sh BUILD [ROUNDS] [STEPS] [SCENES_DIR]
#        (default 2 rounds of 50 steps; scenes: $VMFLOW_SCENES, else BUILD/scenes, made by
#        bench/make_scenes.sh when missing)
set -eu
B=$(cd "$1" && pwd)
ROUNDS=${2:-2}
STEPS=${3:-50}
cd "$(dirname "$0")/.."
S=${4:-${VMFLOW_SCENES:-$B/scenes}}
[ -f "$S/periodic200x200_zeta0.1_t168.json.gz" ] || sh bench/make_scenes.sh "$B/vmflow" "$S"
paths=sse2
grep -qw avx2 /proc/cpuinfo && paths="$paths avx2"
grep -qw avx512f /proc/cpuinfo && paths="$paths avx512"
C=configs/periodic_internal.yaml
r=1
while [ "$r" -le "$ROUNDS" ]; do
	for p in $paths; do
		VMFLOW_SIMD=$p "$B/vmflow_bench" "$C" --set dissipation.profile=true \
			--set "tissue.cells=[200, 200]" --set "integrator={plugin: heun, dt: 0.16}" \
			--state "$S/periodic200x200_zeta0.1_t168.json.gz" --steps "$STEPS" 2>/dev/null |
			if [ "$r$p" = 1sse2 ]; then sed "1s|^|round path |; 2s|^$C *|$r $p |"; else
				tail -1 | sed "s|^$C *|$r $p |"; fi
	done
	r=$((r + 1))
done
