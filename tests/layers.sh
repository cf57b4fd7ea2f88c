#!/usr/bin/env bash
# The core's layers read forwards (core/src/base/base.h): base <- tissue <- io <- config
# <- run. A file of core/src/L includes public headers (vmflow/...), headers of its own
# folder, and of a layer below L only that layer's header (io/io.h), never a folder's
# private one; internal.h is for programs outside core/src; every layer has its header.
# usage: layers.sh SOURCE_DIR
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
S=$(cd "$1" && pwd)/core/src
order="base tissue io config run"
rank() { local i=0; for l in $order; do [ "$l" = "$1" ] && { echo $i; return; }; i=$((i + 1)); done; echo 99; }
seen=0
for l in $order; do
	[ -f "$S/$l/$l.h" ] || { bad "core/src/$l has no $l.h"; }
done
for d in "$S"/*/; do
	l=$(basename "$d")
	[ "$(rank "$l")" = 99 ] && { bad "core/src/$l is no layer of: $order"; continue; }
	for f in "$d"*.[ch]; do
		while IFS= read -r inc; do
			seen=$((seen + 1))
			case "$inc" in vmflow/*) continue ;; esac
			# as the compiler finds it: beside the file, else on the include path core/src
			p=$(realpath -m "$d$inc")
			[ -f "$p" ] || p=$(realpath -m "$S/$inc")
			rel=${p#"$S"/}
			to=${rel%%/*}
			where="core/src/$l/$(basename "$f"): #include \"$inc\""
			if [ ! -f "$p" ]; then
				bad "$where: no such header"
			elif [ "$rel" = internal.h ]; then
				bad "$where: a core file includes its layer's header, not internal.h"
			elif [ "$to" = "$l" ]; then
				:
			elif [ "$(rank "$to")" -gt "$(rank "$l")" ]; then
				bad "$where: $l/ is below $to/ ($order)"
			elif [ "$rel" != "$to/$to.h" ]; then
				bad "$where: of a layer below, include only its header $to/$to.h"
			fi
		done < <(sed -n 's/^#include "\(.*\)".*/\1/p' "$f")
	done
done
[ "$seen" -ge 50 ] || { bad "only $seen includes found under $S"; }
[ "$fail" = 0 ] && { ok; echo "ok: $seen includes of core/src follow the layers"; }
finish
