#!/bin/sh
# A campaign: the study's full-size sweeps run in the background, at the lowest priority,
# in a folder outside the work tree, their finished results copied into the repository as
# they land (docs/study.md, "The campaign").
#
#   tools/campaign.sh start   DIR SWEEP.yaml...  freeze this build into DIR, expand each
#                                                sweep there (once), run them with Snakemake
#                                                under nice -n 19, one run at a time
#                                                (VMFLOW_CAMPAIGN_CORES=2: two at a time,
#                                                the next sweep taking a core the last
#                                                runs of one leave free)
#   tools/campaign.sh status  DIR                vmflow sweep status of each sweep in DIR, and
#                                                the sweeps going: cores given, runs going
#   tools/campaign.sh pause   DIR | resume DIR   kill -STOP / -CONT of the whole process group
#   tools/campaign.sh stop    DIR                SIGTERM to it: each run checkpoints and stops
#   tools/campaign.sh harvest DIR DEST           copy each finished run's small files to
#                                                DEST/SWEEP/runs/NAME and collect
#                                                DEST/SWEEP/results.csv
#
# A run killed at any moment loses at most its checkpoint interval (the campaign sweep files
# set one of seconds to a few minutes of wall time); `start` again resumes where it stopped:
# Snakemake skips finished runs and the Snakefile resumes checkpointed ones. The build
# frozen is VMFLOW_BUILD_DIR (default: the build folder of this checkout). A campaign that
# did not stop cleanly (kill -9, the machine gone) leaves Snakemake locks: `start` removes
# them when no campaign is running in DIR. VMFLOW_CAMPAIGN_CORES (default 1) is how many
# runs go at once: 2 uses both cores of a two-core machine when nothing else needs them (the
# runs at nice 19 yield to any other work), at the price of a slower machine for timing.
# DIR/queue may be edited while the campaign runs: a sweep not started yet is taken up in
# the queue's order, wherever its line was put, and no sweep starts twice. campaign.log says
# when each sweep started, on how many cores, and when it ended (VMFLOW_CAMPAIGN_LOOK, default
# 10: the seconds between the campaign's looks at the runs going). DIR/SWEEP/campaign.first
# names runs (one a line) that go first in their sweep (Snakemake's --prioritize);
# DIR/SWEEP/campaign.cores, a whole number, the most cores that sweep takes (so that two
# sweeps go side by side, e.g. a before and an after of the same runs, rather than one
# after the other).
set -eu

# the header above, to its last line (the first line that is not a comment ends it)
usage() { sed -n '2,/^[^#]/s/^# \{0,1\}//p' "$0"; exit 2; }
[ $# -ge 2 ] || usage
cmd=$1 dir=$2
shift 2
here=$(cd "$(dirname "$0")/.." && pwd)

# the campaign's frozen vmflow (status and harvest read a folder `start` made)
bin() {
	[ -f "$dir/build" ] && [ -x "$(cat "$dir/build")/bin/vmflow" ] && { echo "$(cat "$dir/build")/bin/vmflow"; return; }
	echo "campaign.sh: $dir is not a campaign folder (no DIR/build naming its vmflow: made by 'start')" >&2
	return 1
}
pgid() { [ -f "$dir/campaign.pid" ] && cat "$dir/campaign.pid"; }
# a live process in the group (a killed campaign's zombies, not yet reaped, do not count)
alive() { p=$(pgid) && [ -n "$p" ] && ps -o stat= -g "$p" 2>/dev/null | grep -qv '^Z'; }

case $cmd in
start)
	[ $# -ge 1 ] || usage
	cores=${VMFLOW_CAMPAIGN_CORES:-1}
	case $cores in
	'' | *[!0-9]* | 0*) echo "campaign.sh: VMFLOW_CAMPAIGN_CORES is '$cores': expected how many runs go at once, a whole number from 1 (the default) to $(nproc), the cores of this machine" >&2; exit 2 ;;
	esac
	[ "$cores" -le "$(nproc)" ] || { echo "campaign.sh: VMFLOW_CAMPAIGN_CORES is $cores, more than the $(nproc) cores of this machine: expected 1 to $(nproc)" >&2; exit 2; }
	look=${VMFLOW_CAMPAIGN_LOOK:-10}
	case $look in
	'' | *[!0-9]* | 0*) echo "campaign.sh: VMFLOW_CAMPAIGN_LOOK is '$look': expected the seconds between two looks at the runs going, a whole number from 1 (the default is 10)" >&2; exit 2 ;;
	esac
	mkdir -p "$dir"
	dir=$(cd "$dir" && pwd)
	# the build a sweep runs is frozen into DIR when the sweep is expanded (DIR/build names
	# the current one, DIR/SWEEP/campaign.build the one each sweep keeps), so rebuilding the
	# work tree or a fresh checkout never changes a sweep midway; the commit names the
	# folder. To run the sweeps expanded from now on with a new build, remove DIR/build:
	# the sweeps expanded before keep theirs.
	if [ -f "$dir/build" ]; then
		# sweeps expanded before each recorded its build ran with DIR/build: record it
		for t in "$dir"/*/sweep.tsv; do
			[ -f "$t" ] && [ ! -f "$(dirname "$t")/campaign.build" ] && cp "$dir/build" "$(dirname "$t")/campaign.build"
		done
		inst=$(cat "$dir/build")
	else
		rev=$(git -C "$here" rev-parse --short HEAD)
		git -C "$here" diff --quiet HEAD -- core plugins || rev="$rev-dirty"
		inst=$dir/vmflow-$rev
	fi
	if [ ! -x "$inst/bin/vmflow" ]; then
		cmake --install "${VMFLOW_BUILD_DIR:-$here/build}" --prefix "$inst" >/dev/null
		mkdir -p "$inst/share/vmflow/src"
		(cd "$here" && tar -cf - workflow tools python) | tar -xf - -C "$inst/share/vmflow/src"
	fi
	echo "$inst" >"$dir/build"
	for sweep in "$@"; do
		name=$(basename "$sweep" .yaml)
		if [ -f "$dir/$name/sweep.tsv" ]; then
			echo "campaign.sh: $name: already expanded in $dir/$name (kept)"
			cmp -s "$sweep" "$dir/$name/campaign.sweep.yaml" || {
				echo "campaign.sh: $name: $sweep differs from the one this campaign expanded ($dir/$name/campaign.sweep.yaml): give the changed sweep another name" >&2
				exit 1
			}
		else
			"$inst/bin/vmflow" sweep expand "$sweep" -o "$dir/$name" >/dev/null
			cp "$sweep" "$dir/$name/campaign.sweep.yaml"
			echo "$inst" >"$dir/$name/campaign.build"
		fi
	done
	# DIR/queue: the sweeps in the order they run; a sweep given to a running campaign is
	# appended and taken up when the ones before it are done. Under the queue's lock, held
	# until the campaign started here leads its group: a campaign's last look at its queue
	# (it ends when nothing is left) and a start's append do not cross, nor do two starts
	mkdir -p "$dir/.campaign"
	exec 9>>"$dir/.campaign/queue.lock"
	flock 9
	for sweep in "$@"; do
		name=$(basename "$sweep" .yaml)
		grep -qxF -- "$name" "$dir/queue" 2>/dev/null || echo "$name" >>"$dir/queue"
	done
	if alive; then
		echo "campaign.sh: queued in the running campaign (process group $(pgid)): $(tr '\n' ' ' <"$dir/queue")"
		# it goes on with the cores it was started with
		was=$(cat "$dir/.campaign/cores" 2>/dev/null) || was="its"
		[ -z "${VMFLOW_CAMPAIGN_CORES:-}" ] || [ "$VMFLOW_CAMPAIGN_CORES" = "$was" ] ||
			echo "campaign.sh: warning: VMFLOW_CAMPAIGN_CORES=$VMFLOW_CAMPAIGN_CORES not taken: the running campaign goes on with $was run(s) at a time (stop, then start again to change it)" >&2
		exit 0
	fi
	# no campaign runs here, so a Snakemake lock left in a sweep is stale: the machine went
	# away or the campaign was killed with -9. Left in place it makes that sweep's Snakemake
	# exit at once ("Directory cannot be locked") and the queue move on without it.
	while read -r name; do
		[ -n "$(ls -A "$dir/$name/.snakemake/locks" 2>/dev/null)" ] || continue
		b=$(cat "$dir/$name/campaign.build" 2>/dev/null) || b=$inst
		snakemake -s "$b/share/vmflow/src/workflow/Snakefile" --config sweep="$dir/$name" \
			vmflow="$b/bin/vmflow" -d "$dir/$name" --unlock >/dev/null 2>&1 ||
			{ echo "campaign.sh: $name: cannot remove its stale Snakemake lock ($dir/$name/.snakemake/locks)" >&2; exit 1; }
		echo "campaign.sh: $name: removed the Snakemake lock a campaign that did not stop cleanly left"
	done <"$dir/queue"
	# one process group for the whole campaign (setsid: the shell below leads it), so that
	# pause and resume reach every run and a logout does not end it. The sweeps of the queue
	# are taken in its order (read afresh at each look: a line added anywhere, before the
	# sweeps already started too, is the next to start, and no sweep starts twice), and no
	# core is left idle while a run is still to go: a sweep starts on the cores free (at
	# first all of them). A sweep uses as many of the cores it was given as it has runs
	# going (the vmflow processes of this group that name its run folders: a run is one
	# process, its threads are not counted) and runs still to start (no summary.json, and
	# no .vmflow.lock written since its Snakemake began: vmflow writes it as a run starts),
	# the larger of two looks VMFLOW_CAMPAIGN_LOOK seconds apart (10); the cores its last
	# runs leave go to the next sweep of the queue. A sweep never uses more cores than it
	# was given, so no more than `cores` runs go at once (a sweep's collect and plot jobs,
	# seconds at its end, are not counted). When nothing is left to start and a sweep has more runs to go
	# than its cores while others are free (it started beside another that has ended since),
	# its Snakemake is stopped (its runs checkpoint, as on `stop`) and the sweep starts again
	# on every core free, its stopped runs resumed.
	setsid sh -c '
		inst=$1 dir=$2 cores=$3 look=$4
		cd "$dir"
		mkdir -p .campaign
		lanes="" started="" nl="
"
		# the vmflow runs of this group in sweep $1 (pid and arguments; the greps see each
		# other in ps: neither passes both)
		runs() { ps -o pid=,args= -g "$$" | grep -F -- "/bin/vmflow run " | grep -F -- "$dir/$1/runs/"; }
		# the sweeps running, for status
		putlanes() { printf "%s" "$lanes" >.campaign/lanes.new && mv .campaign/lanes.new .campaign/lanes; }
		# the most cores sweep $1 takes: its campaign.cores, else all (a value that is not a
		# whole number from 1 is said in the log and not taken)
		capof() {
			c=$(cat "$1/campaign.cores" 2>/dev/null) || { echo "$cores"; return; }
			case $c in
			"" | *[!0-9]* | 0*)
				echo "campaign.sh: $1: campaign.cores is \"$c\": expected the most cores the sweep takes, a whole number from 1; not taken: it may use all $cores" >&2
				echo "$cores" ;;
			*) echo "$c" ;;
			esac
		}
		# the next sweep: the first of the queue not started yet
		nextsweep() {
			while read -r q; do
				[ -n "$q" ] || continue
				printf "%s" "$started" | grep -qxF -- "$q" && continue
				echo "$q"
				break
			done <queue
		}
		# a sweep running: "PID GIVEN STATE LAST NAME", one a line (STATE: S once it is
		# stopped to start again on more cores, else -; LAST: what it used at the look before)
		while :; do
			used=0 keep="" grow=""
			while read -r pid given state last name; do
				[ -n "$pid" ] || continue
				if st=$(ps -o stat= -p "$pid" 2>/dev/null) && [ "${st#Z}" = "$st" ]; then :; else
					wait "$pid" 2>/dev/null
					# stopped to start on more cores: the queue takes it up again
					[ "$state" = S ] && { started=$(printf "%s" "$started" | grep -vxF -- "$name"; echo .); started=${started%.}; }
					continue
				fi
				if [ "$state" = S ]; then
					# (a run its Snakemake had started as it was told to stop)
					runs "$name" | while read -r p _; do kill -TERM "$p" 2>/dev/null; done
					u=$given
				else
					n=$(runs "$name" | wc -l)
					all=$(find "$name/runs" -mindepth 2 -maxdepth 2 -name pipeline.yaml | wc -l)
					fin=$(find "$name/runs" -mindepth 2 -maxdepth 2 -name summary.json | wc -l)
					gone=$(find "$name/runs" -mindepth 2 -maxdepth 2 \( -name summary.json -o -name .vmflow.lock -newer ".campaign/$name.started" \) -printf "%h\n" | sort -u | wc -l)
					u=$((n + all - gone))
					[ "$u" -gt "$given" ] && u=$given
					w=$u; [ "$last" -gt "$u" ] && u=$last
					last=$w
					[ -z "$grow" ] && [ "$given" -lt "$cores" ] && [ $((all - fin)) -gt "$given" ] &&
						[ "$given" -lt "$(capof "$name" 2>/dev/null)" ] && grow=$pid
				fi
				used=$((used + u))
				keep="$keep$pid $given $state $last $name$nl"
			done <<EOF
$lanes
EOF
			lanes=$keep
			putlanes
			free=$((cores - used))
			next=$(nextsweep)
			if [ -n "$next" ] && [ ! -f "$next/sweep.tsv" ]; then
				echo "campaign.sh: $next: in the queue but not a sweep of this campaign (no $dir/$next/sweep.tsv): skipped ($(date -u))"
				started="$started$next$nl"
				continue
			fi
			if [ "$free" -gt 0 ] && [ -n "$next" ]; then
				name=$next
				b=$(cat "$dir/$name/campaign.build" 2>/dev/null) || b=$inst   # each sweep runs with its own build
				cap=$(capof "$name")
				[ "$cap" -lt "$free" ] && free=$cap &&
					echo "campaign.sh: $name: takes at most $cap core(s) (campaign.cores)"
				echo "campaign.sh: $name: running with $b (on $free core(s), $(date -u))"
				touch ".campaign/$name.started"
				# its runs to go first (DIR/SWEEP/campaign.first, run names one a line):
				# Snakemake gives their targets the highest priority
				set -- x; first=""   # (x: shifted off below)
				if [ -f "$name/campaign.first" ]; then
					while read -r f; do
						[ -n "$f" ] || continue
						if tail -n +2 "$name/sweep.tsv" | cut -f1 | grep -qxF -- "$f"; then   # (its header is no run)
							set -- "$@" "$dir/$name/runs/$f/summary.json"
							first="$first $f"
						else
							echo "campaign.sh: $name: campaign.first names $f, not a run of this sweep (its sweep.tsv): ignored"
						fi
					done <"$name/campaign.first"
				fi
				shift
				[ $# -gt 0 ] && set -- --prioritize "$@" &&
					echo "campaign.sh: $name: first (campaign.first):$first"
				(nice -n 19 snakemake -s "$b/share/vmflow/src/workflow/Snakefile" \
					--config sweep="$dir/$name" vmflow="$b/bin/vmflow" \
					--cores "$free" --keep-going --rerun-incomplete "$@" -d "$dir/$name" ||
					echo "campaign.sh: $name: snakemake exited $?"
					echo "campaign.sh: $name: ended ($(date -u))") &
				# at the look straight after this one (no sleep between: the next sweep may
				# start in it) it counts as using the cores it was given, or as many as it
				# has runs left to go if fewer: a sweep whose runs are all done (only its
				# collect and plot left) takes no core from the next sweep. A summary that
				# says "interrupted" (a run stopped outside Snakemake) is a run left: the
				# Snakefile moves it aside and runs it again
				all=$(find "$name/runs" -mindepth 2 -maxdepth 2 -name pipeline.yaml | wc -l)
				fin=$(find "$name/runs" -mindepth 2 -maxdepth 2 -name summary.json -exec grep -L "\"status\": *\"interrupted\"" {} + | wc -l)
				left=$((all - fin))
				[ "$left" -gt "$free" ] && left=$free
				lanes="$lanes$! $free - $left $name$nl"
				putlanes
				started="$started$name$nl"
				continue
			fi
			if [ "$free" -gt 0 ] && [ -z "$next" ] && [ -n "$grow" ]; then
				keep=""
				while read -r pid given state last name; do
					[ -n "$pid" ] || continue
					if [ "$pid" = "$grow" ]; then
						echo "campaign.sh: $name: stopped to start again on $((given + free)) core(s): more runs to go than its $given, nothing else to start ($(date -u))"
						# its Snakemake first (it starts no more runs), then its runs (each checkpoints)
						ps -o pid=,ppid= -g "$$" | while read -r p pp; do [ "$pp" = "$pid" ] && kill -TERM "$p"; done
						runs "$name" | while read -r p _; do kill -TERM "$p" 2>/dev/null; done
						state=S
					fi
					keep="$keep$pid $given $state $last $name$nl"
				done <<EOF
$lanes
EOF
				lanes=$keep
				putlanes
			fi
			if [ -z "$lanes" ] && [ -z "$next" ]; then
				# the end, unless a start is appending to the queue: under its lock, the queue
				# read once more, and campaign.pid removed (a start waiting on the lock then
				# finds no campaign here and starts one)
				exec 9>>.campaign/queue.lock
				flock 9
				next=$(nextsweep)
				[ -z "$next" ] && rm -f campaign.pid .campaign/lanes && break
				exec 9>&-
				continue
			fi
			sleep "$look"
		done
		echo "campaign.sh: queue done $(date -u)"' campaign "$inst" "$dir" "$cores" "$look" </dev/null >>"$dir/campaign.log" 2>&1 9>&- &
	echo $! >"$dir/campaign.pid"
	echo "$cores" >"$dir/.campaign/cores"   # (read by a start that queues in it)
	# return once setsid has made the group (a pause or status straight after `start` would
	# otherwise find no group yet, or the group of this shell); a few seconds at most
	lead=$! n=0
	while [ "$(ps -o pgid= -p "$lead" 2>/dev/null | tr -d ' ')" != "$lead" ] && [ $n -lt 200 ]; do
		# ended (gone, or a zombie not yet reaped: kill -0 would still succeed on it)
		st=$(ps -o stat= -p "$lead" 2>/dev/null) && [ "${st#Z}" = "$st" ] || break
		sleep 0.05
		n=$((n + 1))
	done
	if [ "$(ps -o pgid= -p "$lead" 2>/dev/null | tr -d ' ')" != "$lead" ]; then
		st=$(ps -o stat= -p "$lead" 2>/dev/null) && [ "${st#Z}" = "$st" ] || {
			echo "campaign.sh: error: the campaign (process $lead) ended as it started, before it had a process group of its own: see $dir/campaign.log; nothing of the sweeps' runs was changed" >&2
			rm -f "$dir/campaign.pid"
			exit 1
		}
		echo "campaign.sh: warning: the campaign's process $lead has not become its own process group within 10 s (pause and status need it: see $dir/campaign.log)" >&2
	fi
	echo "campaign.sh: started in $dir (process group $!, $cores run(s) at a time, log $dir/campaign.log, build $inst)"
	;;
status)
	v=$(bin) || exit 1
	for t in "$dir"/*/sweep.tsv; do
		[ -f "$t" ] || continue
		"$v" sweep status "$(dirname "$t")"
		[ -f "$(dirname "$t")/campaign.build" ] && echo "  its build: $(cat "$(dirname "$t")/campaign.build")"
	done
	if alive; then
		echo "running: process group $(pgid)"
		# the sweeps going, as the campaign saw them at its last look
		d=$(cd "$dir" && pwd)
		if [ -f "$dir/.campaign/lanes" ]; then while read -r pid given state last name; do
			[ -n "$pid" ] || continue
			n=$(ps -o args= -g "$(pgid)" | grep -F -- "/bin/vmflow run " | grep -cF -- "$d/$name/runs/") || n=0
			w="$n run(s) going"
			[ "$state" = S ] && w="stopping, to start again on more cores"
			echo "  $name: on $given core(s), $w"
		done <"$dir/.campaign/lanes"; fi
	else
		echo "not running"
	fi
	;;
stop)
	# SIGTERM to every process: each run writes its checkpoint and stops; `start` resumes it
	alive || { echo "campaign.sh: $dir: not running" >&2; exit 1; }
	/bin/kill -s TERM -- "-$(pgid)"
	/bin/kill -s CONT -- "-$(pgid)"   # a paused campaign must run to act on the signal
	echo "campaign.sh: stop: process group $(pgid) (each run checkpoints; start again to go on)"
	echo "campaign.sh: stopped by 'campaign.sh stop' ($(date -u)): each run checkpoints; start again to go on" >>"$dir/campaign.log"
	;;
pause | resume)
	alive || { echo "campaign.sh: $dir: not running" >&2; exit 1; }
	sig=STOP; [ "$cmd" = resume ] && sig=CONT
	/bin/kill -s "$sig" -- "-$(pgid)"   # procps kill: dash's builtin takes no negative pid after -s
	echo "campaign.sh: $cmd: process group $(pgid)"
	;;
harvest)
	[ $# -eq 1 ] || usage
	dest=$1
	v=$(bin) || exit 1
	for t in "$dir"/*/sweep.tsv; do
		[ -f "$t" ] || continue
		src=$(dirname "$t") name=$(basename "$(dirname "$t")")
		out=$dest/$name
		mkdir -p "$out/runs"
		cp "$t" "$out/sweep.tsv"
		# which build ran it: the commit in the frozen build's name (vmflow-COMMIT)
		[ -f "$src/campaign.build" ] && basename "$(cat "$src/campaign.build")" >"$out/build"
		[ -f "$src/plots.yaml" ] && cp "$src/plots.yaml" "$out/plots.yaml"
		n=0 nf=0
		for r in "$src"/runs/*/; do
			r=${r%/}
			[ -f "$r/summary.json" ] || continue
			o=$out/runs/$(basename "$r")
			# failed: ended in an error of its own (the watchdog's stop at a defect), a
			# result that a rerun would repeat (the Snakefile keeps it): its summary, its
			# pipelines and the log that says why, so the table counts it as ended
			if grep -q '"status": *"failed"' "$r/summary.json"; then
				# committed already (this summary, or the run's finished record: never
				# rewritten); a rerun that failed again (after a change) replaces the
				# record of the failure before
				cmp -s "$r/summary.json" "$o/summary.json" && continue
				[ -f "$o/summary.json" ] && ! grep -q '"status": *"failed"' "$o/summary.json" && continue
				rm -f "$o/vmflow.log"
				mkdir -p "$o"
				for f in summary.json pipeline.yaml pipeline.resolved.yaml vmflow.log; do
					[ -f "$r/$f" ] && cp "$r/$f" "$o/$f"
				done
				nf=$((nf + 1))
				continue
			fi
			# finished: the summary says so and the final state is there (written last)
			[ -f "$r/state_final.json" ] || continue
			grep -q '"status": *"finished"' "$r/summary.json" || continue
			# committed already: never rewritten (a failed record a rerun has since
			# finished is replaced by the finished run)
			[ -f "$o/summary.json" ] && grep -q '"status": *"finished"' "$o/summary.json" && continue
			rm -f "$o/vmflow.log"
			mkdir -p "$o"
			for f in summary.json pipeline.yaml pipeline.resolved.yaml log.csv msd.csv \
				mean_velocity.csv angles.csv profile_rows.csv profile_grid.csv correlations.csv; do
				[ -f "$r/$f" ] && cp "$r/$f" "$o/$f"
			done
			# the final picture, 700 pixels wide in 64 colours (~60 kB instead of ~400)
			if [ -f "$r/snapshot_final.png" ]; then
				/usr/bin/python3 -c 'import sys
from PIL import Image
im = Image.open(sys.argv[1]).convert("RGB")
w = min(700, im.size[0])
im = im.resize((w, round(im.size[1] * w / im.size[0])), Image.LANCZOS)
im.quantize(64).save(sys.argv[2], optimize=True)' "$r/snapshot_final.png" "$o/snapshot_final.png" 2>/dev/null ||
					cp "$r/snapshot_final.png" "$o/snapshot_final.png"
			fi
			n=$((n + 1))
		done
		# results.csv from the repository's copy alone, by vmflow's own collector
		"$v" sweep collect "$out" >/dev/null
		fl=; [ "$nf" -gt 0 ] && fl=" (and $nf that failed: their summaries and logs)"
		echo "campaign.sh: $name: $n new finished runs in $out$fl"
	done
	;;
*) usage ;;
esac
