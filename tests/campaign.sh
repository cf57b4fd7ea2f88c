#!/usr/bin/env bash
# tools/campaign.sh on the tiny sweep: start a campaign of two queued sweeps in a scratch
# folder, pause it (every process of its group stopped) and resume it,
# kill -9 it and start it again (the stale Snakemake locks removed), let it finish,
# harvest into a scratch "repository" (the finished runs' small files, results.csv by
# vmflow sweep collect, no checkpoint or frames), harvest again (nothing rewritten), and
# refuse a sweep file changed after it was expanded.
# usage: campaign.sh BUILD_DIR SOURCE_DIR
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
B=$(cd "$1" && pwd) S=$(cd "$2" && pwd)
command -v snakemake >/dev/null || skip "snakemake not installed (apt-get install snakemake)"
C=$T/campaign
cleanup() { [ -f "$C/campaign.pid" ] && /bin/kill -s KILL -- "-$(cat "$C/campaign.pid")" 2>/dev/null; }
CS="env VMFLOW_BUILD_DIR=$B sh $S/tools/campaign.sh"
mkdir -p "$T/sweeps"
sed "s#^base: .*#base: $S/configs/channel_internal.yaml#" "$S/tests/data/tiny_sweep.yaml" >"$T/sweeps/tiny_a.yaml"
sed 's/values: \[0.05, 0.1\]/values: [0.15]/' "$T/sweeps/tiny_a.yaml" >"$T/sweeps/tiny_b.yaml"
# a sweep's plots are drawn by the frozen copy of tools/ and python/ (the Snakefile's plot
# rule), where a matplotlib is there to draw them
plots=
if /usr/bin/python3 -c 'import matplotlib, numpy, pandas, yaml' 2>/dev/null; then
	plots=1
	printf 'plots:\n  - {out: vbar.png, x: forces.1.zeta, y: v_bar}\n' >>"$T/sweeps/tiny_b.yaml"
fi

# its usage is its header, to the header's last line
sh "$S/tools/campaign.sh" >"$T/usage.log" 2>&1; [ $? = 2 ] && [ "$(tail -1 "$T/usage.log")" = "$(sed -n '/^[^#]/{x;p;q};h' "$S/tools/campaign.sh" | sed 's/^# \{0,1\}//')" ] && ok ||
	bad "usage: $(tail -2 "$T/usage.log")"
$CS start "$C" "$T/sweeps/tiny_a.yaml" "$T/sweeps/tiny_b.yaml" >"$T/start.log" 2>&1 && ok || { bad "start"; cat "$T/start.log"; }
[ "$(cat "$C/queue")" = "$(printf 'tiny_a\ntiny_b')" ] && ok || bad "queue: $(cat "$C/queue")"
pg=$(cat "$C/campaign.pid")
# each sweep keeps the build it was expanded with
[ "$(cat "$C/tiny_a/campaign.build")" = "$(cat "$C/build")" ] && [ -x "$(cat "$C/tiny_b/campaign.build")/bin/vmflow" ] && ok ||
	bad "campaign.build: $(cat "$C/tiny_a/campaign.build" "$C/tiny_b/campaign.build" "$C/build" 2>&1)"
# the campaign leads its own process group, every process of it at nice 19 but the leader
# (start returns only once setsid has made the group, so a pause straight after it
# reaches every process)
leads() { [ "$(ps -o pgid= -p "$pg" | tr -d ' ')" = "$pg" ]; }
leads && ok || bad "start returned before the campaign ($pg) led its own process group: $(ps -o pid=,pgid= -p "$pg")"
$CS pause "$C" >/dev/null && ok || bad "pause"
# SIGSTOP reaches each process when it next runs: every one stopped (T), or ended and
# not yet reaped by its stopped parent (Z), or a shell caught between its vfork and the
# child's exec, waiting (D) on that child, stopped
stopped() {
	ps -o pid=,ppid=,stat= -g "$pg" | awk '{ st[$1] = $3; pp[$1] = $2 }
		END { for (p in st) if (st[p] !~ /^[TZ]/) { k = 0
			for (c in pp) if (pp[c] == p && st[c] ~ /^T/) k = 1
			if (st[p] !~ /^D/ || !k) exit 1 } }'
}
wait_for 60 "every process of the paused campaign to stop" stopped && ok ||
	echo "  still running: $(ps -o pid,stat,cmd -g "$pg")"
$CS resume "$C" >/dev/null && ok || bad "resume"
# the machine going away: kill -9 of the whole group while Snakemake holds its locks; start
# again removes the stale locks (else that sweep's Snakemake exits at once) and goes on
locked() { [ -n "$(ls -A "$C/tiny_a/.snakemake/locks" 2>/dev/null)" ]; }
wait_for 300 "Snakemake's lock in tiny_a (the campaign's first sweep running)" locked
/bin/kill -s KILL -- "-$pg" 2>/dev/null
# start again sees a running campaign while any process of the group lives: wait for the
# kill to have taken them all
gone() { ! ps -o stat= -g "$pg" | grep -qv '^Z'; }
wait_for 60 "the killed campaign's processes to end" gone
locked && ok || bad "no lock left by the killed campaign (the test proves nothing)"
# a sweep runs with its own build (here a copy), whatever DIR/build names now
cp -r "$(cat "$C/build")" "$C/vmflow-copy" && echo "$C/vmflow-copy" >"$C/tiny_b/campaign.build"
# how many runs go at once: a bad count is refused before anything is made; the restart
# runs two at a time where the machine has two cores
VMFLOW_CAMPAIGN_CORES=0 $CS start "$T/nocamp" "$T/sweeps/tiny_a.yaml" >"$T/cores.log" 2>&1 && bad "VMFLOW_CAMPAIGN_CORES=0 accepted" ||
	{ grep -q "VMFLOW_CAMPAIGN_CORES is '0': expected how many runs go at once" "$T/cores.log" && [ ! -e "$T/nocamp" ] && ok || bad "cores=0: $(cat "$T/cores.log"; ls "$T/nocamp" 2>&1)"; }
cores=2; [ "$(nproc)" -ge 2 ] || cores=1
VMFLOW_CAMPAIGN_CORES=$cores $CS start "$C" "$T/sweeps/tiny_a.yaml" "$T/sweeps/tiny_b.yaml" >"$T/restart.log" 2>&1 && ok || { bad "restart"; cat "$T/restart.log"; }
grep -q "$cores run(s) at a time" "$T/restart.log" && ok || bad "restart did not say it runs $cores at a time: $(cat "$T/restart.log")"
grep -q "tiny_a: removed the Snakemake lock" "$T/restart.log" && ok || bad "restart said: $(cat "$T/restart.log")"
pg=$(cat "$C/campaign.pid")
# (its group first: before setsid has made it, no process is in it, as when it has ended)
started() { leads || ! th_alive "$pg"; }
wait_for 60 "the restarted campaign ($pg) to lead its own process group" started
wait_for 480 "the restarted campaign to finish its queue" gone
grep -q "Provided cores: $cores" "$C/campaign.log" && ok || bad "Snakemake not given $cores cores: $(grep 'Provided cores' "$C/campaign.log")"
grep -q "queue done" "$C/campaign.log" && ok || { bad "queue not done"; tail -20 "$C/campaign.log"; }
grep -q "Directory cannot be locked" "$C/campaign.log" && bad "a sweep skipped for a stale lock" || ok
[ -z "$plots" ] || { [ -s "$C/tiny_b/vbar.png" ] && ok || bad "the sweep's plot was not drawn: $(grep -B2 -A8 'rule plot' "$C/campaign.log" | tail -20)"; }
grep -q "tiny_b: running with $C/vmflow-copy " "$C/campaign.log" && ok || bad "tiny_b not run with its own build: $(grep 'running with' "$C/campaign.log")"
$CS status "$C" >"$T/status.log" 2>&1
grep -q "tiny_a: 4 runs: 4 done" "$T/status.log" && grep -q "tiny_b: 2 runs: 2 done" "$T/status.log" &&
	grep -q "not running" "$T/status.log" && ok || bad "status: $(cat "$T/status.log")"

# a sweep queued as the campaign ends is run, not said to be queued in a campaign about to
# be gone: the campaign's last look at its queue is under the queue's lock, which a start
# holds while it appends (here the test holds it, until the campaign waits on it)
[ ! -e "$C/campaign.pid" ] && ok || bad "a campaign that ended left campaign.pid"
VMFLOW_CAMPAIGN_LOOK=1 $CS start "$C" "$T/sweeps/tiny_b.yaml" >"$T/late.log" 2>&1 && ok || { bad "start of the finished campaign"; cat "$T/late.log"; }
pg=$(cat "$C/campaign.pid")
exec 8>>"$C/.campaign/queue.lock"
flock 8
waits() { grep -e '->' /proc/locks | grep -q ":$(stat -c %i "$C/.campaign/queue.lock") "; }
wait_for 120 "the campaign to end its queue and wait on the queue's lock" waits
echo tiny_late >>"$C/queue"
exec 8>&-
wait_for 60 "the campaign to end" gone
grep -q "tiny_late: in the queue but not a sweep of this campaign (no $C/tiny_late/sweep.tsv): skipped" "$C/campaign.log" && ok ||
	bad "the sweep queued as the campaign ended was not taken up: $(grep 'campaign.sh' "$C/campaign.log" | tail -5)"
[ "$(grep -c 'queue done' "$C/campaign.log")" = 2 ] && [ ! -e "$C/campaign.pid" ] && ok || bad "the campaign did not end: $(tail -3 "$C/campaign.log")"
sed -i '/^tiny_late$/d' "$C/queue"

R=$T/repo/docs/data/study
$CS harvest "$C" "$R" >"$T/h1.log" 2>&1 && ok || { bad "harvest"; cat "$T/h1.log"; }
grep -q "tiny_a: 4 new finished runs" "$T/h1.log" && grep -q "tiny_b: 2 new finished runs" "$T/h1.log" && ok ||
	bad "harvest said: $(cat "$T/h1.log")"
python3 - "$R" <<'PY' && ok || bad "harvested data"
import csv, json, os, sys
R = sys.argv[1]
for sw, n in (("tiny_a", 4), ("tiny_b", 2)):
    rows = list(csv.DictReader(open(os.path.join(R, sw, "results.csv"))))
    assert len(rows) == n and all(r["status"] == "finished" for r in rows), rows
    for r in rows:
        d = os.path.join(R, sw, "runs", r["name"])
        s = json.load(open(os.path.join(d, "summary.json")))
        assert s["status"] == "finished"
        assert float(r["v_bar"]) == s["v_bar"]
        names = set(os.listdir(d))
        assert {"summary.json", "pipeline.yaml", "msd.csv", "mean_velocity.csv"} <= names, names
        assert not names & {"checkpoint", "frames", "state_final.json"}, names
    assert open(os.path.join(R, sw, "build")).read().startswith("vmflow-")
PY
touch -d '2001-01-01' "$R/tiny_a/runs/"*/summary.json
$CS harvest "$C" "$R" >"$T/h2.log" 2>&1
grep -q "tiny_a: 0 new finished runs" "$T/h2.log" && ok || bad "second harvest: $(cat "$T/h2.log")"
[ -z "$(find "$R/tiny_a/runs" -name summary.json -newer "$T/h1.log")" ] && ok || bad "a committed run was rewritten"
# a sweep file changed after its expansion would resume old runs under new settings
sed -i 's/seeds: 2/seeds: 3/' "$T/sweeps/tiny_a.yaml"
$CS start "$C" "$T/sweeps/tiny_a.yaml" >"$T/changed.log" 2>&1 && bad "a changed sweep file was taken" ||
	{ grep -q "differs from the one this campaign expanded" "$T/changed.log" && ok || bad "changed: $(cat "$T/changed.log")"; }

# no core left idle while a run is still to go (VMFLOW_CAMPAIGN_LOOK=2: a look every 2 s, not
# 10). tiny_c's long run goes on alone after its two short ones, and the core they leave goes
# to tiny_c_mid (a name tiny_c's is a prefix of: its runs are not tiny_c's), three runs that
# go on for hours; never more than two runs at once, in any phase below.
if [ "$(nproc)" -ge 2 ]; then
	cat >"$T/sweeps/tiny_c.yaml" <<EOF
vmflow_sweep: 1
base: $S/configs/channel_internal.yaml
set: {tissue.cells: [12, 6], stages.0.until: 2, integrator: {plugin: euler, dt: 0.01}, observers: [],
      checkpoint: {every: 20000}}
vary:
  - label: len
    cases:
      s1: {stages.1.until: 5}
      s2: {stages.1.until: 5, forces.1.zeta: 0.1}
      long: {stages.1.until: 1e7}
seeds: 1
EOF
	cat >"$T/sweeps/tiny_c_mid.yaml" <<EOF
vmflow_sweep: 1
base: $S/configs/channel_internal.yaml
set: {tissue.cells: [12, 6], stages.0.until: 2, stages.1.until: 1e7, integrator: {plugin: euler, dt: 0.01},
      observers: [], checkpoint: {every: 20000}}
vary:
  - {key: forces.1.zeta, values: [0.05, 0.1, 0.15]}
seeds: 1
EOF
	sed 's/values: \[0.05, 0.1\]/values: [0.15]/; s/seeds: [0-9]*/seeds: 1/' "$T/sweeps/tiny_a.yaml" >"$T/sweeps/tiny_e.yaml"
	F=$T/fill
	FS="env VMFLOW_CAMPAIGN_CORES=2 VMFLOW_CAMPAIGN_LOOK=2 $CS start $F $T/sweeps/tiny_c.yaml $T/sweeps/tiny_c_mid.yaml"
	most=0
	# the runs of sweep $1 going (their vmflow processes), and the most seen at once
	going() { ps -o args= -g "$pgf" | grep -F -- "/bin/vmflow run " | grep -cF -- "$F/$1/runs/"; }
	counted() {
		local k
		k=$(ps -o comm= -g "$pgf" | grep -cx vmflow)
		[ "$k" -gt "$most" ] && most=$k
		return 0
	}
	logged() { counted; grep -qF -- "$1" "$F/campaign.log"; }
	goes() { counted; [ "$(going "$1")" -ge "$2" ]; }
	fgone() { counted; ! ps -o stat= -g "$pgf" | grep -qv '^Z'; }
	# the campaign's log since the last start
	since() { wc -l <"$F/campaign.log" >"$T/fill.mark"; }
	sincelog() { tail -n "+$(($(cat "$T/fill.mark") + 1))" "$F/campaign.log"; }
	# the run folders of the runs going
	folders() { ps -o args= -g "$pgf" | grep -F -- "/bin/vmflow run " | grep -oE -- "$F/[^/ ]+/runs/[^/ ]+" | sort -u; }
	$FS >"$T/fill.log" 2>&1 && ok || { bad "start of the filling campaign"; cat "$T/fill.log"; }
	pgf=$(cat "$F/campaign.pid")
	wait_for 300 "tiny_c_mid to start beside tiny_c's long run" goes tiny_c_mid 1
	grep -q "tiny_c_mid: running with .* (on 1 core(s)" "$F/campaign.log" && ok || bad "tiny_c_mid not started on the freed core: $(grep 'running with' "$F/campaign.log")"
	[ "$(going tiny_c)" = 1 ] && ps -o args= -g "$pgf" | grep -q "tiny_c/runs/len=long" && ok || bad "tiny_c's long run is not running: $(ps -o args= -g "$pgf")"
	# status says which sweeps go, on how many cores each, with how many runs
	$CS status "$F" >"$T/fill_status.log" 2>&1 && grep -qx "  tiny_c: on 2 core(s), 1 run(s) going" "$T/fill_status.log" &&
		grep -qx "  tiny_c_mid: on 1 core(s), 1 run(s) going" "$T/fill_status.log" && ok || bad "status while filling: $(cat "$T/fill_status.log")"

	# stop while the two sweeps run side by side: each run checkpoints, none is taken for
	# finished; start again resumes both, in the queue's order
	was=$(folders)
	[ "$(echo "$was" | grep -c /)" = 2 ] && ok || bad "not two runs going: $was"
	$CS stop "$F" >/dev/null && ok || bad "stop of the filling campaign"
	wait_for 60 "the filling campaign to stop" fgone
	grep -q "stopped by 'campaign.sh stop'" "$F/campaign.log" && ok || bad "the stop is not in campaign.log: $(tail -3 "$F/campaign.log")"
	for r in $was; do
		[ -s "$r/checkpoint" ] && [ ! -e "$r/summary.json" ] && ok || bad "$r after the stop: $(ls "$r")"
	done
	since
	$FS >"$T/fill.log" 2>&1 && ok || { bad "start after the stop"; cat "$T/fill.log"; }
	pgf=$(cat "$F/campaign.pid")
	wait_for 300 "tiny_c_mid to start again beside tiny_c's long run" goes tiny_c_mid 1
	sincelog | grep -o 'tiny_c[a-z_]*: running with' | tr '\n' ' ' | grep -qx 'tiny_c: running with tiny_c_mid: running with ' && ok ||
		bad "after the stop, not tiny_c then tiny_c_mid: $(sincelog | grep 'campaign.sh')"
	# (Snakemake takes a sweep's runs in its own order: tiny_c_mid's stopped run may wait
	# behind another, kept as it was, never begun again from its start)
	# (tiny_c_mid may start in the look that starts tiny_c, before tiny_c's Snakemake has
	# started its run: waited for)
	resumed() { ps -o args= -g "$pgf" | grep -q -- "--resume $F/tiny_c/runs/len=long_seed=1 "; }
	wait_for 120 "tiny_c's long run to be resumed" resumed && ok || bad "tiny_c's long run not resumed: $(ps -o args= -g "$pgf" | grep 'vmflow run')"
	for r in $was; do
		ps -o args= -g "$pgf" | grep -q -- "-o $r --overwrite" && bad "$r begun again from its start" || ok
	done

	# the machine gone while the two sweeps run side by side: start again removes the stale
	# locks of both
	/bin/kill -s KILL -- "-$pgf" 2>/dev/null
	wait_for 60 "the killed filling campaign to end" fgone
	since
	$FS >"$T/fill.log" 2>&1 && ok || { bad "start after the kill"; cat "$T/fill.log"; }
	grep -q "tiny_c: removed the Snakemake lock" "$T/fill.log" && grep -q "tiny_c_mid: removed the Snakemake lock" "$T/fill.log" && ok ||
		bad "the stale locks of both sweeps not removed: $(cat "$T/fill.log")"
	pgf=$(cat "$F/campaign.pid")
	wait_for 300 "tiny_c_mid to start beside tiny_c's long run after the kill" goes tiny_c_mid 1

	# the queue edited while it runs: a sweep put before those started is the next to start,
	# and none of those is started twice. tiny_c's long run then ends (here: stopped), its
	# core goes to tiny_e; when tiny_e ends, nothing is left to start and tiny_c_mid, on one
	# core with three runs to go, starts again on both (its stopped run resumes later)
	# (and a count of cores given to a start that queues in a running campaign is said not
	# to be taken)
	VMFLOW_CAMPAIGN_CORES=1 $CS start "$F" "$T/sweeps/tiny_e.yaml" >"$T/fill_e.log" 2>&1 && grep -q "queued in the running campaign" "$T/fill_e.log" && ok ||
		bad "tiny_e not queued: $(cat "$T/fill_e.log")"
	grep -q "warning: VMFLOW_CAMPAIGN_CORES=1 not taken: the running campaign goes on with 2 run(s) at a time" "$T/fill_e.log" && ok ||
		bad "a count of cores not taken not said: $(cat "$T/fill_e.log")"
	{ echo tiny_e; grep -vx tiny_e "$F/queue"; } >"$F/queue.new" && mv "$F/queue.new" "$F/queue"
	was=$(folders | grep /tiny_c_mid/)
	# (tiny_c_mid may start after the kill before tiny_c's Snakemake has started its long
	# run again, as above: waited for, else the stop finds nothing to stop)
	longrun() { ps -o pid=,args= -g "$pgf" | grep -F -- "/bin/vmflow run " | grep -F -- "$F/tiny_c/runs/len=long" | awk '{print $1}'; }
	has_longrun() { [ -n "$(longrun)" ]; }
	wait_for 120 "tiny_c's long run to go again after the kill" has_longrun
	kill -TERM $(longrun)
	wait_for 300 "tiny_e to end" logged "tiny_e: ended"
	wait_for 300 "tiny_c_mid to go on two cores" goes tiny_c_mid 2
	sincelog | grep "running with" | grep -q "tiny_e: running with .* (on 1 core(s)" && ok || bad "tiny_e not run on the freed core: $(sincelog | grep 'campaign.sh')"
	sincelog | grep -q "tiny_c_mid: stopped to start again on 2 core(s)" && sincelog | grep -q "tiny_c_mid: running with .* (on 2 core(s)" && ok ||
		bad "tiny_c_mid not started again on two cores: $(sincelog | grep 'campaign.sh')"
	[ "$(sincelog | grep -c "running with")" = 4 ] && ok || bad "a sweep started twice: $(sincelog | grep 'campaign.sh')"
	grep -q "Directory cannot be locked" "$F/campaign.log" && bad "a sweep's Snakemake started while another held it" || ok
	for r in $was; do
		[ -s "$r/checkpoint" ] && ok || bad "$r, stopped to start again, left no checkpoint"
	done
	[ "$most" -le 2 ] && [ "$most" -ge 1 ] && ok || bad "at most $most runs went at once (expected 1 or 2 on 2 cores)"
	$CS stop "$F" >/dev/null && ok || bad "stop of the filling campaign"
	wait_for 60 "the filling campaign to stop" fgone
fi

# DIR/SWEEP/campaign.cores: the most cores a sweep takes. On two cores, two sweeps of
# three long runs each, the first capped at one, go side by side instead of the first
# taking both; a value that is not a whole number from 1 is said in the log and not taken
if [ "$(nproc)" -ge 2 ]; then
	K=$T/cap
	sed 's/values: \[0.05, 0.1, 0.15\]/values: [0.06, 0.11, 0.16]/' "$T/sweeps/tiny_c_mid.yaml" >"$T/sweeps/tiny_d.yaml"
	for sw in tiny_c_mid tiny_d; do
		"$B/vmflow" sweep expand "$T/sweeps/$sw.yaml" -o "$K/$sw" >/dev/null 2>&1 && cp "$T/sweeps/$sw.yaml" "$K/$sw/campaign.sweep.yaml" || bad "expand $sw for campaign.cores"
	done
	echo 1 >"$K/tiny_c_mid/campaign.cores"
	echo two >"$K/tiny_d/campaign.cores"
	env VMFLOW_CAMPAIGN_CORES=2 VMFLOW_CAMPAIGN_LOOK=2 $CS start "$K" "$T/sweeps/tiny_c_mid.yaml" "$T/sweeps/tiny_d.yaml" >"$T/cap.log" 2>&1 && ok || { bad "start with campaign.cores"; cat "$T/cap.log"; }
	pgk=$(cat "$K/campaign.pid")
	kgoing() { ps -o args= -g "$pgk" | grep -F -- "/bin/vmflow run " | grep -cF -- "$K/$1/runs/"; }
	side() { [ "$(kgoing tiny_c_mid)" -ge 1 ] && [ "$(kgoing tiny_d)" -ge 1 ]; }
	wait_for 300 "tiny_d to run beside tiny_c_mid capped at one core" side && ok
	[ "$(kgoing tiny_c_mid)" = 1 ] && ok || bad "tiny_c_mid, capped at one core, runs $(kgoing tiny_c_mid)"
	grep -q "tiny_c_mid: takes at most 1 core(s) (campaign.cores)" "$K/campaign.log" && grep -q "tiny_c_mid: running with .* (on 1 core(s)" "$K/campaign.log" && ok ||
		bad "the cap not said: $(grep campaign.sh "$K/campaign.log")"
	grep -q 'tiny_d: campaign.cores is "two": expected the most cores the sweep takes, a whole number from 1; not taken' "$K/campaign.log" && ok ||
		bad "a bad campaign.cores not said: $(grep campaign.sh "$K/campaign.log")"
	$CS stop "$K" >/dev/null && ok || bad "stop of the capped campaign"
	kgone() { ! ps -o stat= -g "$pgk" | grep -qv '^Z'; }
	wait_for 60 "the capped campaign to stop" kgone
fi

# A sweep whose runs are all finished takes no core: on two cores, a queue of a done sweep
# (capped at one core), then two of three long runs each, gives the first of those both
# cores (it was given one: the done sweep counted its core at the look that started the
# next, and the third sweep took the other)
if [ "$(nproc)" -ge 2 ]; then
	D=$T/done_first
	sed 's/values: \[0.06, 0.11, 0.16\]/values: [0.07, 0.12, 0.17]/' "$T/sweeps/tiny_d.yaml" >"$T/sweeps/tiny_d2.yaml"
	"$B/vmflow" sweep expand "$T/sweeps/tiny_b.yaml" -o "$D/tiny_b" >/dev/null 2>&1 && cp "$T/sweeps/tiny_b.yaml" "$D/tiny_b/campaign.sweep.yaml" &&
		"$B/vmflow" sweep expand "$T/sweeps/tiny_d.yaml" -o "$D/tiny_d" >/dev/null 2>&1 && cp "$T/sweeps/tiny_d.yaml" "$D/tiny_d/campaign.sweep.yaml" && ok || bad "expand for the done sweep"
	$CS start "$D" "$T/sweeps/tiny_b.yaml" >"$T/done1.log" 2>&1 && ok || { bad "start of tiny_b alone"; cat "$T/done1.log"; }
	pgd=$(cat "$D/campaign.pid")
	dgone() { ! ps -o stat= -g "$pgd" | grep -qv '^Z'; }
	wait_for 300 "tiny_b alone to finish" dgone
	[ -f "$(ls -d "$D"/tiny_b/runs/*/ | head -1)summary.json" ] && ok || bad "tiny_b not finished: $(ls "$D"/tiny_b/runs/*)"
	echo 1 >"$D/tiny_b/campaign.cores"
	env VMFLOW_CAMPAIGN_CORES=2 VMFLOW_CAMPAIGN_LOOK=2 $CS start "$D" "$T/sweeps/tiny_d.yaml" "$T/sweeps/tiny_d2.yaml" >"$T/done2.log" 2>&1 && ok || { bad "start after the done sweep"; cat "$T/done2.log"; }
	pgd=$(cat "$D/campaign.pid")
	dgoing() { [ "$(ps -o args= -g "$pgd" | grep -F -- "/bin/vmflow run " | grep -cF -- "$D/tiny_d/runs/")" -ge 2 ]; }
	wait_for 300 "tiny_d to run two runs after the done tiny_b" dgoing && ok
	grep -q "tiny_d: running with .* (on 2 core(s)" "$D/campaign.log" && ! grep -q "tiny_d2: running with" "$D/campaign.log" && ok || bad "tiny_d not given both cores after a done sweep: $(grep campaign.sh "$D/campaign.log")"
	$CS stop "$D" >/dev/null && ok || bad "stop of the campaign after the done sweep"
	wait_for 60 "the campaign after the done sweep to stop" dgone
fi

# DIR/SWEEP/campaign.first: the runs it names go first (Snakemake's --prioritize); a name
# that is not a run of the sweep is said and ignored. On one core the runs go one by one:
# the one named finishes before every other (Snakemake's own order varies from call to
# call: it was last of four in one, first in another)
P=$T/first
"$B/vmflow" sweep expand "$T/sweeps/tiny_a.yaml" -o "$P/tiny_a" >/dev/null 2>&1 && cp "$T/sweeps/tiny_a.yaml" "$P/tiny_a/campaign.sweep.yaml" && ok || bad "expand for campaign.first"
last=$(tail -1 "$P/tiny_a/sweep.tsv" | cut -f1)
printf 'no_such_run\nname\n%s\n' "$last" >"$P/tiny_a/campaign.first"
$CS start "$P" "$T/sweeps/tiny_a.yaml" >"$T/first.log" 2>&1 && ok || { bad "start with campaign.first"; cat "$T/first.log"; }
pgp=$(cat "$P/campaign.pid")
pgone() { ! ps -o stat= -g "$pgp" | grep -qv '^Z'; }
wait_for 300 "the campaign with campaign.first to finish" pgone
grep -q "tiny_a: first (campaign.first): $last$" "$P/campaign.log" && grep -q "campaign.first names no_such_run, not a run of this sweep (its sweep.tsv): ignored" "$P/campaign.log" && grep -q "campaign.first names name, not a run" "$P/campaign.log" && ok ||
	bad "campaign.first not said: $(grep campaign.sh "$P/campaign.log")"
[ "$(ls -tr "$P"/tiny_a/runs/*/summary.json | head -1)" = "$P/tiny_a/runs/$last/summary.json" ] && ok ||
	bad "the run campaign.first names did not go first: $(ls -tr "$P"/tiny_a/runs/*/summary.json)"

# a folder that start did not make is refused, nothing written
mkdir -p "$T/other/sw" && cp "$C/tiny_a/sweep.tsv" "$T/other/sw/"
$CS harvest "$T/other" "$T/other_out" >"$T/other.log" 2>&1 && bad "harvest of a folder start did not make" ||
	{ grep -q "is not a campaign folder" "$T/other.log" && [ ! -e "$T/other_out" ] && ok || bad "other folder: $(cat "$T/other.log")"; }

# a campaign that ends as it starts (here a setsid that fails at once) is an error at
# once, not a campaign said to be started nor 10 s of waiting on a zombie
mkdir -p "$T/badsetsid" && printf '#!/bin/sh\nexit 3\n' >"$T/badsetsid/setsid" && chmod +x "$T/badsetsid/setsid"
s0=$(date +%s)
PATH="$T/badsetsid:$PATH" $CS start "$T/dead" "$T/sweeps/tiny_b.yaml" >"$T/dead.log" 2>&1 && bad "a campaign that ended at once was said to start" ||
	{ grep -q "ended as it started" "$T/dead.log" && [ ! -e "$T/dead/campaign.pid" ] && [ $(($(date +%s) - s0)) -lt 8 ] && ok ||
		bad "a campaign that ended at once: $(cat "$T/dead.log")"; }

finish
