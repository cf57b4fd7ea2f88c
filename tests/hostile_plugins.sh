#!/usr/bin/env bash
# Code is loaded only from where the user put it: a plugin name that is not an
# identifier is refused at file:line:col before any file is opened, through every command
# that reads a pipeline; an object whose constructor leaves a mark proves nothing ran.
# usage: hostile_plugins.sh BUILD_DIR SOURCE_DIR
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
B=$(cd "$1" && pwd) S=$2 V=$B/vmflow

# an "evil" plugin outside the search path; its constructor writes $T/RAN
mkdir -p "$T/elsewhere"
cat > "$T/evil.c" <<C
#include <stdio.h>
__attribute__((constructor)) static void mark(void) { FILE *f = fopen("$T/RAN", "w"); if (f) fclose(f); }
C
cc -shared -fPIC -o "$T/elsewhere/evil.so" "$T/evil.c"
$V run "$S/tests/data/periodic_substrate.yaml" -o "$T/s0" -q --set stages.0.until=0.1 >/dev/null 2>&1
rel=$(realpath --relative-to="$B/plugins" "$T/elsewhere/evil")
for name in "$rel" "$T/elsewhere/evil" "evil/../../x" "area_perimeter.so" "a b" "" ; do
	sed "s|plugin: area_perimeter|plugin: \"$name\"|" "$S/tests/data/periodic_substrate.yaml" > "$T/p.yaml"
	for cmd in check run eval; do
		rm -f "$T/RAN"
		extra=""
		[ $cmd = eval ] && extra="--state $T/s0/state_final.json --out $T/fv.json"
		$V $cmd "$T/p.yaml" -o "$T/out_$cmd" -q $extra >"$T/err" 2>&1
		rc=$?
		[ $rc -ne 0 ] && ok || bad "$cmd with plugin '$name' exited 0"
		[ ! -e "$T/RAN" ] && ok || bad "$cmd with plugin '$name' ran the object's constructor"
		if [ -n "$name" ]; then
			grep -qF "p.yaml:8:14: error: forces[0].plugin: '$name' is not a plugin name: letters, digits and '_' only" "$T/err" \
				&& ok || bad "$cmd '$name': message: $(cat "$T/err")"
		fi
	done
	rm -f "$T/RAN"
	$V plugins "$name" >"$T/err" 2>&1
	[ $? -ne 0 ] && [ ! -e "$T/RAN" ] && ok || bad "plugins '$name' ran or succeeded"
done

# through a sweep: the base pipeline names the object by path
sed "s|plugin: area_perimeter|plugin: $rel|" "$S/tests/data/periodic_substrate.yaml" > "$T/base.yaml"
printf 'vmflow_sweep: 1\nbase: base.yaml\nvary:\n  - {key: seed, values: [1, 2]}\n' > "$T/s.yaml"
rm -f "$T/RAN"
$V sweep expand "$T/s.yaml" -o "$T/sw" >"$T/err" 2>&1
[ $? -ne 0 ] && [ ! -e "$T/RAN" ] && ok || bad "sweep expand loaded a plugin by path: $(cat "$T/err")"

# through --resume: an edited pipeline.resolved.yaml (of a run stopped midway: a finished
# one's --resume reads nothing)
$V run "$S/tests/data/periodic_substrate.yaml" -o "$T/r" -q --set stages.0.until=0.5 --max-steps 10 >/dev/null 2>&1
sed -i "s|plugin: area_perimeter|plugin: $rel|" "$T/r/pipeline.resolved.yaml"
rm -f "$T/RAN"
$V run --resume "$T/r" >"$T/err" 2>&1
[ $? -ne 0 ] && [ ! -e "$T/RAN" ] && ok || bad "--resume loaded a plugin by path: $(cat "$T/err")"

# the unknown-plugin error names the search path and its variable
sed "s|plugin: area_perimeter|plugin: area_perimetr|" "$S/tests/data/periodic_substrate.yaml" > "$T/u.yaml"
$V check "$T/u.yaml" >"$T/err" 2>&1
grep -q "did you mean 'area_perimeter'" "$T/err" && grep -q 'VMFLOW_PLUGIN_PATH' "$T/err" &&
	grep -q "$B/plugins" "$T/err" && ok || bad "unknown plugin message: $(cat "$T/err")"

# a relative VMFLOW_PLUGIN_PATH entry is taken against the working directory once
mkdir -p "$T/cwd/p" && cp "$T/elsewhere/evil.so" "$T/cwd/p/evil.so"
(cd "$T/cwd" && VMFLOW_PLUGIN_PATH=p "$V" plugins) >"$T/err" 2>&1
grep -q "$T/cwd/p" "$T/err" && ok || bad "relative VMFLOW_PLUGIN_PATH not made absolute: $(head -2 "$T/err")"

finish
