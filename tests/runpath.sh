#!/usr/bin/env bash
# Code is loaded only from where the user put it: no binary or plugin of the
# build tree or of an install has an empty or working-directory-relative RPATH/RUNPATH
# entry, and a library planted in the working directory is not loaded.
# usage: runpath.sh BUILD_DIR SOURCE_DIR
set -eu
B=$(cd "$1" && pwd) S=$2
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
cmake --install "$B" --prefix "$T/prefix" >/dev/null
fail=0 checked=0
while IFS= read -r -d '' f; do
	head -c 4 "$f" | grep -q 'ELF' || continue
	checked=$((checked + 1))
	# "Library runpath: [a:b]" / "Library rpath: [a:b]"
	paths=$(readelf -d "$f" 2>/dev/null | sed -n 's/.*Library r\(un\)\{0,1\}path: \[\(.*\)\]/\2/p')
	[ -n "$paths" ] || continue
	# split on ':' keeping empty entries
	while IFS= read -r entry; do
		case "$entry" in
		/* | '$ORIGIN' | '$ORIGIN/'*) ;;
		*) echo "FAIL: $f: run path entry '${entry}' is empty or relative ($paths)"; fail=1 ;;
		esac
	done < <(printf '%s\n' "$paths" | tr ':' '\n')
done < <(find "$B" "$T/prefix" -type f \( -name '*.so*' -o -perm -u+x \) -not -path '*/CMakeFiles/*' -print0)
[ "$checked" -ge 20 ] || { echo "FAIL: only $checked ELF files found"; exit 1; }

# a libcjson.so.1 in the working directory, whose constructor leaves a mark, is not loaded
mkdir "$T/cwd"
cat > "$T/evil.c" <<'C'
#include <stdio.h>
__attribute__((constructor)) static void mark(void) { FILE *f = fopen("LOADED", "w"); if (f) fclose(f); }
C
cc -shared -fPIC -o "$T/cwd/libcjson.so.1" "$T/evil.c"
cp "$T/cwd/libcjson.so.1" "$T/cwd/libyaml-0.so.2"
for exe in "$B/vmflow" "$T/prefix/bin/vmflow"; do
	(cd "$T/cwd" && "$exe" --version >/dev/null && "$exe" plugins >/dev/null)
	if [ -e "$T/cwd/LOADED" ]; then
		echo "FAIL: $exe loaded a library from the working directory"
		fail=1
		rm -f "$T/cwd/LOADED"
	fi
done
[ $fail = 0 ] || exit 1
echo "$checked ELF files: no empty or relative run path entry; nothing loaded from the working directory"
