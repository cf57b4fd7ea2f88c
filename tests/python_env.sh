# Sourced by the tests that load libvmflow into Python (python.sh, package.sh): in a
# sanitizer build (make test-sanitize) the library links ASan, whose runtime must be the
# first library of the process; Python itself leaks by design, so leak checks are off.
# usage: . python_env.sh LIBVMFLOW
asan=$(ldd "$1" 2>/dev/null | sed -n 's/.*libasan[^ ]* => \([^ ]*\) .*/\1/p' | head -1)
if [ -n "$asan" ]; then
	export LD_PRELOAD="$asan${LD_PRELOAD:+:$LD_PRELOAD}"
	export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0" # the last one counts
fi
