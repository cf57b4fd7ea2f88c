#!/usr/bin/env bash
# tools/campaign.sh harvest and tools/campaign_table.py on a sweep with a run that ended in
# an error of its own (the watchdog's stop at a fold): the finished run's small files and
# the failed run's record (summary, pipelines, the log that says why) go into the
# "repository", the table counts the failed run as ended (no core-hours left for it), a
# failed record is replaced once a rerun finishes the run, and a finished one is never
# rewritten. No Snakemake: the runs are made by hand in a folder laid out as a campaign's.
# usage: campaign_harvest.sh BUILD_DIR SOURCE_DIR
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
B=$(cd "$1" && pwd) S=$(cd "$2" && pwd)
C=$T/campaign R=$T/repo/docs/data/study
mkdir -p "$C/inst/bin" && ln -s "$B/vmflow" "$C/inst/bin/vmflow" && echo "$C/inst" >"$C/build"
cat >"$T/fl.yaml" <<YAML
vmflow_sweep: 1
base: $S/configs/quickstart.yaml
set: {watchdog.on_defect: stop, observers: [{plugin: msd, interval: 5, window: run}], stages: [{name: run, until: 60}]}
vary:
  - {key: forces.1.zeta, values: [0.15, 0.35]}
YAML
"$B/vmflow" sweep expand "$T/fl.yaml" -o "$C/fl" >/dev/null 2>&1 && ok || bad "expand"
for z in 0.15 0.35; do
	"$B/vmflow" run "$C/fl/runs/zeta=$z/pipeline.yaml" -o "$C/fl/runs/zeta=$z" -q >"$C/fl/runs/zeta=$z/vmflow.log" 2>&1
done
grep -q '"status": "failed"' "$C/fl/runs/zeta=0.35/summary.json" && grep -q '"status": "finished"' "$C/fl/runs/zeta=0.15/summary.json" &&
	ok || bad "the runs did not end as the test needs (one finished, one failed at the watchdog)"
sh "$S/tools/campaign.sh" harvest "$C" "$R" >"$T/h1.log" 2>&1 && ok || { bad "harvest"; cat "$T/h1.log"; }
grep -q "fl: 1 new finished runs in $R/fl (and 1 that failed: their summaries and logs)" "$T/h1.log" && ok || bad "harvest said: $(cat "$T/h1.log")"
f=$R/fl/runs/zeta=0.35
[ -f "$f/summary.json" ] && grep -q "mesh watchdog at step" "$f/vmflow.log" && [ ! -e "$f/state_final.json" ] && [ ! -e "$f/msd.csv" ] && ok ||
	bad "the failed run's record: $(ls "$f" 2>&1)"
[ -f "$R/fl/runs/zeta=0.15/msd.csv" ] && [ ! -e "$R/fl/runs/zeta=0.15/vmflow.log" ] && ok || bad "the finished run's files: $(ls "$R/fl/runs/zeta=0.15")"
python3 "$S/tools/campaign_table.py" "$R" >"$T/table.md" 2>&1 && ok || bad "campaign_table.py: $(cat "$T/table.md")"
grep -q "^| fl | 2 | 1 | 1 | .* | 0.0 |$" "$T/table.md" && ok || bad "table: $(cat "$T/table.md")"
# the failed run run again (after a change: here at a higher activity) fails again, at
# another step: its record is the new failure's, not the first one's
"$B/vmflow" run "$C/fl/runs/zeta=0.35/pipeline.yaml" -o "$C/fl/runs/zeta=0.35" --overwrite -q --set forces.1.zeta=0.5 >"$C/fl/runs/zeta=0.35/vmflow.log" 2>&1
sh "$S/tools/campaign.sh" harvest "$C" "$R" >"$T/h15.log" 2>&1
grep -q "fl: 0 new finished runs in $R/fl (and 1 that failed" "$T/h15.log" && cmp -s "$C/fl/runs/zeta=0.35/summary.json" "$f/summary.json" &&
	grep -q "mesh watchdog at step 2500" "$f/vmflow.log" && ! grep -q "mesh watchdog at step 4300" "$f/vmflow.log" && ok ||
	bad "the failed record after a second failure: $(cat "$T/h15.log"; grep -o 'mesh watchdog at step [0-9]*' "$f/vmflow.log")"
sh "$S/tools/campaign.sh" harvest "$C" "$R" >"$T/h16.log" 2>&1
grep -q "fl: 0 new finished runs in $R/fl$" "$T/h16.log" && ok || bad "a failed record taken again unchanged: $(cat "$T/h16.log")"
# the failed run run again (after a fix: here at a lower activity) and finished: its record
# is replaced; the finished run's files are never rewritten
touch -d '2001-01-01' "$R/fl/runs/zeta=0.15/summary.json"
"$B/vmflow" run "$C/fl/runs/zeta=0.35/pipeline.yaml" -o "$C/fl/runs/zeta=0.35" --overwrite -q --set forces.1.zeta=0.15 >/dev/null 2>&1
sh "$S/tools/campaign.sh" harvest "$C" "$R" >"$T/h2.log" 2>&1
grep -q "fl: 1 new finished runs" "$T/h2.log" && grep -q '"status": "finished"' "$f/summary.json" && [ -f "$f/msd.csv" ] && [ ! -e "$f/vmflow.log" ] && ok ||
	bad "second harvest: $(cat "$T/h2.log"; ls "$f")"
[ -z "$(find "$R/fl/runs/zeta=0.15" -newer "$T/h1.log")" ] && ok || bad "a committed finished run was rewritten"
python3 "$S/tools/campaign_table.py" "$R" | grep -q "^| fl | 2 | 2 | 0 | " && ok || bad "table after: $(python3 "$S/tools/campaign_table.py" "$R")"
# a run resumed by a build whose summary counted its last invocation only (before
# wall_seconds added up over resumes): its log.csv's wall_seconds column starts again at
# the resume, and the table takes the sum of the invocations from it, marked as a lower
# bound; a summary that counts them all (as the build of today's does) is taken as it is
cp -r "$R/fl" "$R/old"
python3 - "$R/old/runs/zeta=0.15" <<'PY'
import json, sys
d = sys.argv[1]
# two invocations: to t = 30 in 1000 s, then from its checkpoint to 60 in 250 s
rows = [(0, 0.001), (10, 300), (20, 600), (30, 1000), (40, 50), (50, 150), (60, 250)]
with open(d + "/log.csv", "w") as f:
    f.write("time,step,wall_seconds\n")
    f.writelines("%d,%d,%g\n" % (t, 100 * t, w) for t, w in rows)
s = json.load(open(d + "/summary.json"))
s["wall_seconds"] = 250.0  # the last invocation's only
json.dump(s, open(d + "/summary.json", "w"))
PY
python3 "$S/tools/campaign_table.py" "$R" >"$T/table3.md"
# a sweep whose finished runs are tissues of other sizes has no mean cost per run to charge
# the runs left: unknown, said so (one run more planned, the two finished of 240 and 960 cells)
cp -r "$R/fl" "$R/mixed"
python3 - "$R/mixed" <<'PY'
import csv, sys
d = sys.argv[1]
rows = list(csv.DictReader(open(d + "/results.csv", newline="")))
rows[0]["cells"] = "960"
with open(d + "/results.csv", "w", newline="") as f:
    w = csv.DictWriter(f, list(rows[0].keys()))
    w.writeheader()
    w.writerows(rows)
t = open(d + "/sweep.tsv").read().splitlines()
open(d + "/sweep.tsv", "w").write("\n".join(t + [t[-1].replace("zeta=0.35", "zeta=0.55", 1)]) + "\n")
PY
python3 "$S/tools/campaign_table.py" "$R" | grep "^| mixed | 3 | 2 | 0 | .* | unknown (the finished runs are of 240 and 960 cells) |$" >/dev/null &&
	python3 "$S/tools/campaign_table.py" "$R" | grep -q "^| fl | 2 | 2 | 0 | .* | 0.0 |$" && ok ||
	bad "a sweep of runs of other sizes: $(python3 "$S/tools/campaign_table.py" "$R")"
# bench/run_cost.py on the same rule (tools/run_wall.py): that run's whole-run cost is the
# lower bound, and its last half is timed within its second invocation (100 -> 250 s over
# t = 30 .. 60, the interval across the resume left out: 150 s over 20 units), not read
# across the resume as one clock; a run not finished is named and left out
mkdir -p "$T/rc/runs/a" "$T/rc/runs/b"
printf 'name\tforces.1.zeta\tmethod\na\t0.1\teuler\nb\t0.1\teuler\n' >"$T/rc/sweep.tsv"
python3 - "$T/rc/runs" <<'PY'
import json, sys
open(sys.argv[1] + "/a/log.csv", "w").write("time,step,t1_count,wall_seconds\n0,0,0,0.001\n10,1000,10,300\n20,2000,20,600\n30,3000,30,1000\n40,4000,40,100\n50,5000,50,175\n60,6000,60,250\n")
json.dump({"status": "finished", "time": 60, "t1_count": 60, "wall_seconds": 250.0}, open(sys.argv[1] + "/a/summary.json", "w"))
json.dump({"status": "stopped", "time": 30, "t1_count": 30, "wall_seconds": 9.0}, open(sys.argv[1] + "/b/summary.json", "w"))
PY
python3 "$S/bench/run_cost.py" "$T/rc" >"$T/rc.md" 2>"$T/rc.err"
grep -q "^| 0.1 | euler | >= 20833.33 | 1 | 7500.00 / 1 | " "$T/rc.md" && grep -q "runs/b: stopped, not finished: left out" "$T/rc.err" &&
	[ "$(grep -c '^| 0.1 ' "$T/rc.md")" = 1 ] && ok || bad "run_cost.py on a resumed run: $(cat "$T/rc.md" "$T/rc.err")"
grep -q "^| old | 2 | 2 | 0 | >= [0-9]* s ([0-9]*-1250); 1 of them from log.csv" "$T/table3.md" && grep "^| fl |" "$T/table3.md" | grep -vq ">=" && ok ||
	bad "a last-invocation summary (want >= 1250 s): $(cat "$T/table3.md")"
finish
