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
# and, for a test that waits for another process (tests/README.md, "Waiting for another
# process": never a bare sleep, never a file an earlier process could have left),
#   wait_for [-p PID] SECONDS WHAT CMD [ARG...]
#              runs CMD every 0.05 s until it succeeds (returns 0). After SECONDS, or once
#              process PID has ended (-p: what it waited for will not come), it says
#              "FAIL: timed out after SECONDS s waiting for WHAT" (or "process PID ended
#              before WHAT"), counts one failure and returns 1. SECONDS is the patience
#              of a loaded CI runner (5-10 times slower than a quiet machine), not of this
#              machine: a deadline is only ever a hang's limit.
#   th_alive PID        PID is a live process: not ended, and not a zombie (ended, not yet
#                       reaped by its parent: kill -0 still succeeds on one)
#   holds_lock DIR PID  run PID holds DIR's lock: DIR/.vmflow.lock says "pid=PID", which
#                       vmflow writes only once it holds the flock (and which the lock file
#                       keeps after the run ends: the pid of the run before is not this one)
#   flock_held FILE     some process holds a flock on FILE now (/proc/locks, by inode;
#                       read, never taken)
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
th_alive() {
	local ta_st
	ta_st=$(ps -o stat= -p "$1" 2>/dev/null) && [ -n "$ta_st" ] && [ "${ta_st#Z}" = "$ta_st" ]
}
wait_for() {
	# (its locals are prefixed: bash's scoping is dynamic, and CMD is often a function of
	# the script that reads the script's own pid or end)
	local wf_pid=
	if [ "$1" = -p ]; then
		wf_pid=$2
		shift 2
	fi
	local wf_secs=$1 wf_what=$2
	shift 2
	local wf_end=$((SECONDS + wf_secs))
	while :; do
		"$@" && return 0
		if [ -n "$wf_pid" ] && ! th_alive "$wf_pid"; then
			"$@" && return 0 # (met as it ended)
			bad "process $wf_pid ended before $wf_what"
			return 1
		fi
		if [ "$SECONDS" -ge "$wf_end" ]; then
			bad "timed out after $wf_secs s waiting for $wf_what"
			return 1
		fi
		sleep 0.05
	done
}
holds_lock() { grep -qx "pid=$2" "$1/.vmflow.lock" 2>/dev/null; }
flock_held() {
	local fh_ino
	fh_ino=$(stat -L -c '%i' "$1" 2>/dev/null) || return 1
	# by inode alone: the device /proc/locks prints is the file system's own, which on
	# overlayfs (a container's root) or btrfs subvolumes differs from what stat reports
	grep -v -e '->' /proc/locks | grep -q " FLOCK .*:$fh_ino " # (-> a waiter)
}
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
