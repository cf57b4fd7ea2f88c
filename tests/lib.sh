# The harness of the shell tests (tests/README.md), sourced by each tests/*.sh that counts
# its assertions, after `set -u`:
#     . "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
# It gives
#   T          a fresh temporary folder, removed at exit; KEEP=1 keeps it and says where.
#              TH_TMP, set before sourcing, is mktemp's template (a folder outside /tmp).
#   ok         one assertion held
#   bad MSG    one assertion failed: prints "FAIL: MSG" and the script goes on, so that one
#              run reports every failure
#   skip MSG   prints "SKIP: MSG" and exits 77, which ctest reports as skipped (the test's
#              SKIP_RETURN_CODE in tests/CMakeLists.txt); for what the machine lacks, never
#              for a failure
#   cleanup    run at exit before T is removed: a script that starts processes redefines it
#              to stop them
#   finish     the last line: prints "N passed, M failed" and exits 1 if any failed, else 77
#              if the script set skipped=1 (a part it could not run), else 0
# bash only (the tests run as `bash tests/NAME.sh BUILD_DIR SOURCE_DIR`).

pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() {
	echo "FAIL: $*"
	fail=$((fail + 1))
}
skip() {
	echo "SKIP: $*"
	exit 77
}
cleanup() { :; }
finish() {
	echo "$pass passed, $fail failed"
	[ "$fail" -eq 0 ] || exit 1
	[ -z "${skipped:-}" ] || exit 77
	exit 0
}
# Only the script's own shell cleans up. `cmd &` forks a copy of this shell that keeps its
# traps until it execs cmd: a signal in that window (a test that kills a run as it starts,
# `kill -TERM $!` right after `&`) made the copy run this trap and remove T from under the
# script, whose later assertions then failed on missing files.
TH_SHELL=$BASHPID
th_exit() {
	[ "$BASHPID" = "$TH_SHELL" ] || return 0
	cleanup
	if [ -n "${KEEP:-}" ]; then
		echo "kept $T"
	else
		rm -rf "$T"
	fi
}
T=$(mktemp -d ${TH_TMP:+"$TH_TMP"}) || {
	echo "FAIL: cannot make a temporary folder"
	exit 1
}
trap th_exit EXIT
