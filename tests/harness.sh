#!/usr/bin/env bash
# The shell tests' harness itself (lib.sh): its folder T outlives a signal that meets a
# process the script has just started, as tests that stop runs at start-up send one
# (resume.sh's SIGTERM after 0 .. 50 ms). `cmd &` forks a copy of the shell that keeps the
# script's traps until it execs cmd; before lib.sh ignored the trap there, that copy
# removed T, and the script's later assertions failed on missing files.
# usage: harness.sh BUILD_DIR SOURCE_DIR
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
echo kept >"$T/mark"
gone=0
for i in $(seq 200); do
	sleep 5 &
	pid=$!
	kill -TERM $pid
	wait $pid
	[ -f "$T/mark" ] || { gone=$i; break; }
done 2>/dev/null
[ $gone = 0 ] && ok || bad "T removed by a signal to a process started at iteration $gone"
# and a subshell's exit leaves it too
(exit 0)
(: ) &
wait
[ -f "$T/mark" ] && ok || bad "T removed when a subshell exited"
finish
