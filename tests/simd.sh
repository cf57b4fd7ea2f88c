#!/usr/bin/env bash
# The supernodal refresh's dense kernels on each vector unit (plugins/dissipation/friction/
# dense.c): no fused multiply-add in the friction plugins' code, each set as wide as its
# unit, $VMFLOW_SIMD's values, and the final states of a run refreshing by supernodes at
# every T1 step the same bytes on every path the CPU has, also resumed on another path
# (tests/test_physics.c,
# `refresh_paths`, compares the factor itself).
# usage: simd.sh BUILD_DIR SOURCE_DIR
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
B=$1 S=$(cd "$2" && pwd) V=$1/vmflow
O=$B/plugins/CMakeFiles/internal.dir/dissipation/friction/dense.c.o
fails() { # fails WHAT EXPECTED-TEXT CMD...: exits nonzero and says EXPECTED-TEXT
	local what=$1 says=$2; shift 2
	if "$@" >"$T/last.out" 2>&1; then bad "$what: accepted"; return; fi
	if grep -qF -- "$says" "$T/last.out"; then ok; else bad "$what: said"; sed 's/^/  | /' "$T/last.out" | head -5; fi
}
[ "$(uname -m)" = x86_64 ] || skip "the vector units' sets are x86-64's"
command -v objdump >/dev/null || skip "no objdump to read the plugins' code"

# a fused multiply-add rounds once where the kernels' product and sum round twice: none in
# either plugin (GCC fuses a * b + c wherever the target has FMA, AVX-512F's does)
for so in internal mixed; do
	n=$(objdump -d "$B/plugins/$so.so" | grep -cE '\svf(n)?m(add|sub|addsub|subadd)[0-9]*[ps]d\s')
	[ "$n" = 0 ] && ok || bad "$so.so has $n fused multiply-add instructions"
done
# each set uses its unit's registers: SSE2's none of AVX's, AVX2's ymm, AVX-512's zmm
objdump -d "$O" >"$T/dense.dis"
body() { sed -n "/^[0-9a-f]* <$1>:/,/^\$/p" "$T/dense.dis"; }
for k in gemm_sub panel_factor panel_rows panel_update; do
	[ -n "$(body ${k}_sse2)" ] || { bad "no ${k}_sse2 in dense.c.o"; continue; }
	body ${k}_sse2 | grep -qE '%[yz]mm' && bad "${k}_sse2 uses AVX registers" || ok
	body ${k}_avx2 | grep -q '%ymm' && ok || bad "${k}_avx2 uses no ymm register"
	body ${k}_avx2 | grep -q '%zmm' && bad "${k}_avx2 uses zmm registers" || ok
	body ${k}_avx512 | grep -q '%zmm' && ok || bad "${k}_avx512 uses no zmm register"
done

# $VMFLOW_SIMD: a name it does not know, and a unit the CPU lacks, are refused at init
Q=$S/configs/quickstart.yaml
fails "VMFLOW_SIMD=avx3" "\$VMFLOW_SIMD: unknown vector unit 'avx3' (expected auto, sse2, avx2 or avx512)" \
	env VMFLOW_SIMD=avx3 "$V" run "$Q" -o "$T/bad" --max-steps 1 -q
# names are lower case, exactly: upper case and stray spaces are refused, not guessed at
fails "VMFLOW_SIMD=AVX2" "\$VMFLOW_SIMD: unknown vector unit 'AVX2' (expected auto" \
	env VMFLOW_SIMD=AVX2 "$V" run "$Q" -o "$T/bad3" --max-steps 1 -q
fails "VMFLOW_SIMD=' sse2'" "\$VMFLOW_SIMD: unknown vector unit ' sse2'" \
	env VMFLOW_SIMD=' sse2' "$V" run "$Q" -o "$T/bad4" --max-steps 1 -q
# set but empty is unset: auto, the same run
env -u VMFLOW_SIMD "$V" run "$Q" -o "$T/unset" --max-steps 3 -q >"$T/last.out" 2>&1 && ok || bad "unset VMFLOW_SIMD did not run"
env VMFLOW_SIMD= "$V" run "$Q" -o "$T/empty" --max-steps 3 -q >"$T/last.out" 2>&1 && ok || bad "empty VMFLOW_SIMD did not run"
cmp -s "$T/unset/state_final.json" "$T/empty/state_final.json" && ok || bad "empty VMFLOW_SIMD runs otherwise than unset"
paths="sse2"
grep -qw avx2 /proc/cpuinfo && paths="$paths avx2"
grep -qw avx512f /proc/cpuinfo && paths="$paths avx512"
grep -qw avx512f /proc/cpuinfo ||
	fails "VMFLOW_SIMD=avx512 without AVX-512" "\$VMFLOW_SIMD: this CPU has no avx512" \
		env VMFLOW_SIMD=avx512 "$V" run "$Q" -o "$T/bad2" --max-steps 1 -q

# the same bytes on every path: a disordered 24 x 24 periodic box refreshed by supernodes at
# every T1 step (panels up to ~100 rows), on one thread and, on the widest path, on two
# with the top separators' rows by ranges
obs='observers=[{plugin: log, every: 10, timing: false}]'
run() { # NAME PATH THREADS [OPTIONS...]
	local name=$1 path=$2 threads=$3
	shift 3
	env VMFLOW_SIMD=$path "$V" run "$S/configs/periodic_internal.yaml" -o "$T/$name" -q --threads $threads "$@" \
		--set 'tissue={lattice: voronoi, cells: [24, 24], relax: 5, perturb: 0}' \
		--set 'dissipation={plugin: internal, update: refresh, supernodal_flops: 0}' \
		--set 'stages=[{until: 3}]' --set t1.log=true --set "$obs" >"$T/$name.log" 2>&1 ||
		{ bad "$name did not run"; sed 's/^/  | /' "$T/$name.log" | head -5; }
}
widest=${paths##* } others=""
for p in $paths; do
	run "$p.1" $p 1
	[ $p = sse2 ] || others="$others $p.1"
done
run "$widest.2" $widest 2
# a checkpoint is not tied to its path: the run stopped on the widest path and resumed on
# SSE2, on another number of threads, ends where the uninterrupted ones do
run "$widest.part" $widest 1 --set checkpoint.every=50 --max-steps 170
env VMFLOW_SIMD=sse2 "$V" run --resume "$T/$widest.part" --threads 2 -q >"$T/resume.log" 2>&1 ||
	{ bad "the resume on sse2 did not run"; sed 's/^/  | /' "$T/resume.log" | head -5; }
t1s=$(sed -n 's/.*"t1_count": \([0-9]*\).*/\1/p' "$T/sse2.1/summary.json")
[ "${t1s:-0}" -ge 50 ] && ok || bad "${t1s:-no} T1s, fewer than the 50 the box is chosen for"
for r in $others $widest.2 $widest.part; do
	for f in state_final.json t1.csv log.csv; do
		cmp -s "$T/sse2.1/$f" "$T/$r/$f" && ok || bad "$f on $r differs from sse2's"
	done
done
echo "paths compared: $paths ($widest also on 2 threads)"
finish
