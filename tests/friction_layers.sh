#!/usr/bin/env bash
# The friction plugin's files call only into the layers below their own, as the table at the
# top of plugins/dissipation/friction/friction.h lists them: in the objects of the `internal`
# plugin, every fr_ function a file uses is defined by a file of a lower layer (so no kernel
# asks the policy, and no policy is written into a kernel). Every source file of the folder
# has its place in the table, and the tests see the plugin through state_head.h only.
# usage: friction_layers.sh BUILD_DIR SOURCE_DIR
set -eu
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
B=$1 S=$2
D=$S/plugins/dissipation/friction
O=$B/plugins/CMakeFiles/internal.dir/dissipation/friction
declare -A layer home
n=0
while IFS= read -r line; do
	case "$line" in
	' *        |') n=$((n + 1)) ;;
	' *   '[a-z]*.c' '*) f=${line#' *   '}; layer[${f%% *}]=$n ;;
	' */') break ;;
	esac
done <"$D/friction.h"
[ ${#layer[@]} -ge 10 ] && [ $n -ge 3 ] ||
	{ echo "FAIL: no layer table in friction.h (${#layer[@]} files, $n bars)"; exit 1; }
for c in "$D"/*.c; do
	f=${c##*/}
	[ -n "${layer[$f]+x}" ] || bad "$f has no place in the layers of friction.h"
done
for f in "${!layer[@]}"; do
	[ -f "$O/$f.o" ] || { bad "no object $O/$f.o"; continue; }
	while read -r sym; do home[$sym]=$f; done < <(nm --defined-only -g "$O/$f.o" | awk '$3 ~ /^fr_/ {print $3}')
done
calls=0
for f in "${!layer[@]}"; do
	[ -f "$O/$f.o" ] || continue
	while read -r sym; do
		calls=$((calls + 1))
		h=${home[$sym]:-}
		if [ -z "$h" ]; then
			bad "$f calls $sym, which no file of the table defines"
		elif [ "${layer[$h]}" -le "${layer[$f]}" ]; then
			bad "$f (layer ${layer[$f]}) calls $sym of $h (layer ${layer[$h]}): not below it"
		fi
	done < <(nm -u "$O/$f.o" | awk '$2 ~ /^fr_/ {print $2}')
done
[ $calls -ge 20 ] || bad "only $calls calls between the files found"
if grep -n 'friction/friction\.h' "$S"/tests/*.c; then
	bad "a test includes the plugin's private friction.h (state_head.h is its surface for tests)"
fi
[ "$fail" = 0 ] && { ok; echo "friction layers: $calls calls between ${#layer[@]} files in $((n + 1)) layers, each one down"; }
finish
