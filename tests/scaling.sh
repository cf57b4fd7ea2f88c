#!/usr/bin/env bash
# The large-tissue harness (bench/scaling.py) on 20 x 20 and 30 x 30 boxes, two steps each:
# it makes each developed state once and keeps it, its tables hold numbers that agree with
# each other (x = mean / floor, us per T1 = upkeep / T1s, two vertices per cell of the
# periodic hexagonal lattice, T1s in the window), memory is measured for every size, bad
# options are refused, and --threads either runs the thread counts interleaved with the
# same trajectories or, in a build without the `threads` key, refuses before any run.
# No timing is asserted.
# usage: scaling.sh BUILD_DIR SOURCE_DIR
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
B=$(cd "$1" && pwd) S=$(cd "$2" && pwd)
PY=/usr/bin/python3
[ -x "$PY" ] || PY=python3
H="$S/bench/scaling.py"

# column NAME of the table whose title line starts with TITLE, row ROW (the first field)
col() { # file title row name
	awk -v title="$2" -v row="$3" -v name="$4" '
		index($0, title) == 1 { intable = 1; hdr = 0; next }
		intable && !hdr { for (i = 1; i <= NF; i++) c[$i] = i; hdr = 1; next }
		intable && /^$/ { intable = 0 }
		intable && $1 == row && (name in c) { print $(c[name]); exit }' "$1"
}
isnum() { [[ $1 =~ ^-?[0-9]+(\.[0-9]+)?$ ]]; }
close() { # a b rel [abs]: |a - b| <= rel * |b| + abs (default 0.0015: the last digit of
	# the tables' three-decimal columns; x is printed to two, so its checks pass 0.0065)
	awk -v a="$1" -v b="$2" -v r="$3" -v e="${4:-0.0015}" 'BEGIN { d = a - b; if (d < 0) d = -d;
		m = b < 0 ? -b : b; exit !(d <= r * m + e) }'
}

"$PY" "$H" "$B" --sizes 20,30 --steps 2 --warmup 1 --rounds 1 --memory-sizes 40 \
	--memory-steps 1 --cache "$T/scenes" >"$T/out" 2>"$T/err" &&
	ok || bad "scaling.py failed: $(cat "$T/out" "$T/err")"
for n in 20 30; do
	f="$T/scenes/periodic${n}x${n}_zeta0.1_t168.json.gz"
	gzip -t "$f" 2>/dev/null && ok || bad "no developed state $f: $(cat "$T/err")"
	grep -q "state $n x $n: made in" "$T/err" &&
		ok || bad "$n x $n: not said how long it took: $(cat "$T/err")"
	C="# cost against N"
	vs=$(col "$T/out" "$C" "${n}x$n" vertices) t1=$(col "$T/out" "$C" "${n}x$n" T1s/step)
	mean=$(col "$T/out" "$C" "${n}x$n" mean_ms) floor=$(col "$T/out" "$C" "${n}x$n" floor_ms)
	x=$(col "$T/out" "$C" "${n}x$n" x) up=$(col "$T/out" "$C" "${n}x$n" upkeep_ms)
	per=$(col "$T/out" "$C" "${n}x$n" us/T1) rest=$(col "$T/out" "$C" "${n}x$n" rest_ms)
	rss=$(col "$T/out" "$C" "${n}x$n" RSS_MB)
	all="vertices $vs T1s $t1 mean $mean floor $floor x $x upkeep $up per-T1 $per rest $rest RSS $rss"
	for v in "$vs" "$t1" "$mean" "$floor" "$x" "$up" "$per" "$rest" "$rss"; do
		isnum "$v" || { bad "$n x $n: a column is not a number ($all): $(cat "$T/out")"; continue 2; }
	done
	ok
	cs=$(col "$T/out" "$C" "${n}x$n" cells)
	[ "$cs" = $((n * n)) ] && [ "$vs" -eq $((2 * n * n)) ] &&
		ok || bad "$n x $n: $cs cells, $vs vertices (two per cell)"
	# the lattice at t = 168.64 has begun to rearrange: the per-T1 column is measured
	awk -v t="$t1" 'BEGIN { exit !(t > 0) }' && ok || bad "$n x $n: no T1s in the window ($all)"
	close "$x" "$(awk -v m="$mean" -v f="$floor" 'BEGIN { print m / f }')" 0.02 0.0065 &&
		ok || bad "$n x $n: x $x is not mean / floor ($all)"
	# vmflow_bench's own x (one round: the same run) against the parsed mean and floor
	bx=$(col "$T/out" "# per run" "$n" x)
	close "$bx" "$x" 0.02 0.0065 &&
		ok || bad "$n x $n: vmflow_bench's x $bx, mean / floor $x: columns misread"
	close "$per" "$(awk -v u="$up" -v t="$t1" 'BEGIN { print 1000 * u / t }')" 0.02 &&
		ok || bad "$n x $n: us per T1 $per is not upkeep / T1s ($all)"
	close "$rest" "$(awk -v m="$mean" -v u="$up" 'BEGIN { print m - u }')" 0.02 &&
		ok || bad "$n x $n: rest $rest is not mean - upkeep ($all)"
	awk -v r="$rss" 'BEGIN { exit !(r > 1) }' && ok || bad "$n x $n: RSS $rss MB"
	d=$(col "$T/out" "# memory" "${n}x$n" developed_MB)
	isnum "$d" && ok || bad "$n x $n: the developed state's memory '$d': $(cat "$T/out")"
done
# 40 x 40 is measured for memory only, from the lattice: its developed column says so
l=$(col "$T/out" "# memory" 40x40 lattice_MB) d=$(col "$T/out" "# memory" 40x40 developed_MB)
isnum "$l" && [ "$d" = n/a ] && ok || bad "40 x 40 memory: lattice '$l', developed '$d'"
grep -q "^1000 x 1000" "$T/out" && grep -q "^# 1000 x 1000 predicted" "$T/out" &&
	ok || bad "no 1000 x 1000 prediction: $(cat "$T/out")"

# the states are kept: a second invocation reuses them, byte for byte
cp "$T/scenes/periodic20x20_zeta0.1_t168.json.gz" "$T/kept.gz"
"$PY" "$H" "$B" --sizes 20 --states-only --cache "$T/scenes" >/dev/null 2>"$T/err2" &&
	grep -q "state 20 x 20: .*(kept)" "$T/err2" &&
	cmp -s "$T/kept.gz" "$T/scenes/periodic20x20_zeta0.1_t168.json.gz" &&
	ok || bad "the 20 x 20 state was not reused: $(cat "$T/err2")"

# an interrupted making resumes from its checkpoint (here: stopped by --max-steps in the
# making run's folder, with the making run's settings) and ends in the same state, byte for byte
R="$T/resume/.periodic20x20_zeta0.1_t168.run"
mkdir -p "$T/resume"
"$B/vmflow" run "$S/configs/periodic_internal.yaml" -o "$R" -q --set 'observers=[]' \
	--set checkpoint.every=200 --set 'tissue.cells=[20, 20]' \
	--set 'integrator={plugin: heun, dt: 0.16}' --set 'stages=[{name: run, until: 168.64}]' \
	--max-steps 500 >/dev/null 2>&1 &&
	"$PY" "$H" "$B" --sizes 20 --states-only --cache "$T/resume" >/dev/null 2>"$T/err3" &&
	grep -q "state 20 x 20: making .*(resuming " "$T/err3" &&
	cmp -s <(gzip -dc "$T/kept.gz") <(gzip -dc "$T/resume/periodic20x20_zeta0.1_t168.json.gz") &&
	[ ! -e "$R" ] && ok || bad "an interrupted making did not resume to its state: $(cat "$T/err3")"

# bad options: named, exit 2, nothing run
for o in "--sizes 0" "--sizes 20,two" "--threads 0" "--until -1" "--steps 0"; do
	# shellcheck disable=SC2086
	"$PY" "$H" "$B" $o --cache "$T/bad" >"$T/o" 2>"$T/e"
	rc=$?
	[ $rc -eq 2 ] && grep -q "^scaling.py: ${o%% *}" "$T/e" && [ ! -e "$T/bad" ] &&
		ok || bad "$o: exit $rc: $(cat "$T/o" "$T/e")"
done

# threads: interleaved, the same T1s for every count; or refused before anything runs
if "$B/vmflow" check "$S/configs/periodic_internal.yaml" --set threads=1 >/dev/null 2>&1; then
	"$PY" "$H" "$B" --sizes 20 --steps 2 --warmup 1 --rounds 2 --threads 1,2 --memory-sizes '' \
		--cache "$T/scenes" >"$T/th" 2>&1 && ok || bad "--threads 1,2 failed: $(cat "$T/th")"
	[ "$(awk '$1 == 20 && $4 ~ /^[12]$/ { printf "%s", $4 }' "$T/th")" = 1212 ] &&
		ok || bad "--threads 1,2 is not run 1, 2, 1, 2: $(cat "$T/th")"
	# the second row (2 threads): Amdahl's f = (T / S - 1) / (T - 1) = 2 / S - 1
	s=$(awk '$1 == "20x20" && $2 == 2 { print $4 }' "$T/th")
	f=$(awk '$1 == "20x20" && $2 == 2 { print $5 }' "$T/th")
	isnum "$s" && isnum "$f" && close "$f" "$(awk -v s="$s" 'BEGIN { print 2 / s - 1 }')" 0.05 &&
		ok || bad "speed-up '$s' and serial fraction '$f' of 2 threads: $(cat "$T/th")"
	grep -q "^ *20x20 *2 .* yes$" "$T/th" && ok || bad "1 and 2 threads differ in T1s: $(cat "$T/th")"
else
	"$PY" "$H" "$B" --sizes 20 --threads 1,2 --cache "$T/nothr" >"$T/th" 2>&1
	rc=$?
	[ $rc -eq 2 ] && grep -q "does not know the pipeline key 'threads'" "$T/th" &&
		[ ! -e "$T/nothr" ] && ok || bad "--threads in a build without the key: exit $rc: $(cat "$T/th")"
fi
finish
