#!/usr/bin/env bash
# Hostile sweeps: a sweep stays inside its folder and runs what it
# says. Shell metacharacters, quotes, tabs, newlines and ../ in every name a user gives
# (vary labels, case-list labels and case names, string values, plot options) are expanded
# and run through Snakemake (--cores 1, a few steps per run): nothing runs (no marker file
# appears anywhere), nothing is written outside -o, and every value reaches its run exactly.
# Then the seed, number round-trip, collision, run-cap, overwrite, symlink and CSV cases,
# each with its exact message. Skips (77) the Snakemake part when snakemake is missing.
# usage: sweep_hostile.sh BUILD_DIR SOURCE_DIR
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
export LC_COLLATE=C # ls orders names byte by byte
S=$(cd "$2" && pwd) V=$(cd "$1" && pwd)/vmflow
PY=/usr/bin/python3
[ -x $PY ] || PY=python3
# expect_error NAME PATTERN SWEEP [ARGS]: expand fails (exit 1), says PATTERN, writes nothing
expect_error() {
	local name=$1 pat=$2 f=$3
	shift 3
	"$V" sweep expand "$f" -o "$T/o_$name" "$@" >"$T/$name.log" 2>&1
	local rc=$?
	if [ $rc = 1 ] && grep -qE -- "$pat" "$T/$name.log" && [ ! -e "$T/o_$name" ]; then ok; else
		bad "$name: exit $rc, expected 1 and /$pat/ with nothing written:"; cat "$T/$name.log"
	fi
}
BASE=$S/configs/channel_internal.yaml
# a tiny run: 12 x 6 channel, 10 steps of dt 0.01
TINYSET='set: {tissue.cells: [12, 6], stages.0.until: 0.05, stages.1.until: 0.1,
      integrator: {plugin: euler, dt: 0.01},
      observers: [{plugin: mean_velocity, interval: 0.05, window: measure}]}'
TOKEN=pwn$$

# ---- 1. metacharacters in every user-named field, run through Snakemake ----
# markers: absolute ones in $T, relative ones wherever a shell would have run
cat >"$T/h.yaml" <<YAML
vmflow_sweep: 1
base: $BASE
$TINYSET
vary:
  - key: stages.0.name
    label: "\$(touch $T/${TOKEN}_1)\`touch $T/${TOKEN}_2\`"
    values: ["\$(touch $T/${TOKEN}_3)", "; touch $T/${TOKEN}_4 | touch ${TOKEN}_5 'q' \"d\" ../../../up"]
  - label: "../../\$(touch ${TOKEN}_6);|, \"x\""
    cases:
      "a\$(touch $T/${TOKEN}_7)\ttab\nnewline": {forces.1.zeta: 0.05}
      "../../b \`touch ${TOKEN}_8\`, \"q\" & rm -rf /": {forces.1.zeta: 0.1}
      "..": {forces.1.zeta: 0.15}
plots: [{out: fig.png, x: forces.1.zeta, y: v_bar, title: "\$(touch $T/${TOKEN}_9); \`touch ${TOKEN}_10\`"}]
YAML
"$V" sweep expand "$T/h.yaml" -o "$T/sw" >"$T/h.log" 2>&1 && ok || { bad "expand the hostile sweep"; cat "$T/h.log"; }
# the run folders: 6, each one name of the safe alphabet, all inside sw/runs
n=0
for d in "$T"/sw/runs/*; do
	n=$((n + 1))
	b=$(basename "$d")
	[[ "$b" =~ ^[A-Za-z0-9_+=][A-Za-z0-9._+=-]*$ ]] && [ ${#b} -le 255 ] && [ -f "$d/pipeline.yaml" ] ||
		bad "run folder '$b' is not a safe name"
done
[ $n = 6 ] && ok || bad "expected 6 run folders, found $n: $(ls -A "$T/sw/runs")"
[ "$(ls -A "$T/sw" | tr '\n' ' ')" = "plots.yaml runs sweep.tsv vmflow.path " ] && ok ||
	bad "sweep folder holds $(ls -A "$T/sw")"
# sweep.tsv reads back (Python's csv, as the Snakefile and plot_sweep.py read it) exactly
$PY - "$T/sw/sweep.tsv" "$T" "$TOKEN" <<'PY' && ok || bad "sweep.tsv does not read back"
import csv, sys
path, T, tok = sys.argv[1:]
rows = list(csv.reader(open(path, newline=""), delimiter="\t"))
lab = '../../$(touch %s_6);|, "x"' % tok
assert rows[0] == ["name", "stages.0.name", lab, "seed"], rows[0]
vals = {"$(touch %s/%s_3)" % (T, tok),
        "; touch %s/%s_4 | touch %s_5 'q' \"d\" ../../../up" % (T, tok, tok)}
cases = {"a$(touch %s/%s_7)\ttab\nnewline" % (T, tok),
         '../../b `touch %s_8`, "q" & rm -rf /' % tok, ".."}
assert {r[1] for r in rows[1:]} == vals, rows
assert {r[2] for r in rows[1:]} == cases, rows
assert len(rows) == 7 and {r[3] for r in rows[1:]} == {"1"}
PY
"$V" sweep status "$T/sw" | grep -q "6 runs: 0 done" && ok || bad "status: $("$V" sweep status "$T/sw" 2>&1)"
if command -v snakemake >/dev/null; then
	mkdir "$T/w"
	find "$T" -path "$T/sw" -prune -o -print | sort >"$T/before.txt"
	(cd "$T/w" && snakemake -s "$S/workflow/Snakefile" --config sweep="$T/sw" --cores 1 -q \
		>"$T/snake.log" 2>&1) && ok || { bad "snakemake"; tail -20 "$T/snake.log"; }
	# nothing ran: no marker anywhere (here, the working folder, the run folders, /tmp, ~)
	found=$( (find "$T" -name "${TOKEN}_*"; find /tmp "$HOME" "$S" -maxdepth 1 -name "${TOKEN}_*") 2>/dev/null | head -3)
	[ -z "$found" ] && ok || bad "a command ran: $found"
	# nothing written outside -o but Snakemake's own .snakemake in its working folder (and
	# this test's listings: sort creates before.txt while find may still be reading $T, so
	# the first listing holds it or not, as the two processes happen to run)
	find "$T" -path "$T/sw" -prune -o -path "$T/w/.snakemake" -prune -o -print | sort >"$T/after.txt"
	extra=$(comm -13 "$T/before.txt" "$T/after.txt" | grep -v "^$T/\(snake.log\|before.txt\|after.txt\|w/.snakemake\)$")
	[ -z "$extra" ] && ok || bad "written outside -o: $extra"
	[ "$(ls -A "$T/sw" | tr '\n' ' ')" = "fig.png plots.yaml results.csv runs sweep.tsv vmflow.path " ] &&
		ok || bad "sweep folder after the runs: $(ls -A "$T/sw")"
	# every value reached its run exactly; results.csv quotes what it must, one column a name
	$PY - "$T/sw" "$T" "$TOKEN" <<'PY' && ok || bad "values or results.csv"
import csv, os, sys, yaml
sw, T, tok = sys.argv[1:]
tsv = list(csv.DictReader(open(os.path.join(sw, "sweep.tsv"), newline=""), delimiter="\t"))
lab = '../../$(touch %s_6);|, "x"' % tok
zeta = {"a$(touch %s/%s_7)\ttab\nnewline" % (T, tok): 0.05,
        '../../b `touch %s_8`, "q" & rm -rf /' % tok: 0.1, "..": 0.15}
for r in tsv:
    p = yaml.safe_load(open(os.path.join(sw, "runs", r["name"], "pipeline.resolved.yaml")))
    assert p["stages"][0]["name"] == r["stages.0.name"], (p["stages"][0], r)
    assert p["forces"][1]["zeta"] == zeta[r[lab]], (p["forces"][1], r)
head = next(csv.reader(open(os.path.join(sw, "results.csv"), newline="")))
assert len(head) == len(set(head)), head
assert head[:4] == ["name", "stages.0.name", lab, "seed"], head
rows = list(csv.DictReader(open(os.path.join(sw, "results.csv"), newline="")))
assert len(rows) == 6
assert sorted((r["name"], r["stages.0.name"], r[lab], r["seed"]) for r in rows) == \
    sorted((r["name"], r["stages.0.name"], r[lab], r["seed"]) for r in tsv)
assert all(r["status"] == "finished" for r in rows), rows
PY
else
	echo "SKIP: snakemake not installed: the hostile sweep was expanded, not run"
	skipped=1
fi

# ---- 2. names that could leave the folder are refused, or kept inside it ----
for out in '../evil.png' '$(touch x).png' '.hidden.png' 'a/b.png' 'sweep.tsv' '-o.png'; do
	printf 'vmflow_sweep: 1\nbase: %s\nvary:\n  - {key: forces.1.zeta, values: [0.1]}\nplots:\n  - {out: %s}\n' \
		"$BASE" "'$out'" >"$T/p.yaml"
	expect_error plot_out "p.yaml:6:11: error: plots\[0\]\.out: '.*' is not a figure's file name in the sweep folder" "$T/p.yaml"
done
printf 'vmflow_sweep: 1\nbase: %s\nvary:\n  - {key: forces.1.zeta, values: [0.1]}\nplots: [{out: a.png, ou: ../../x.png}]\n' \
	"$BASE" >"$T/p.yaml"
expect_error plot_opt "p.yaml:5:22: error: plots\[0\]: unknown option 'ou' \(expected out, x, y, group, where, phase, msd, profile, corr, threshold, abs, logx, logy, title\)" "$T/p.yaml"
# an unknown key in a vary entry or a case list names the keys that entry takes
printf 'vmflow_sweep: 1\nbase: %s\nvary:\n  - {key: forces.1.zeta, valeus: [0.1]}\n' "$BASE" >"$T/u1.yaml"
expect_error vary_key "u1.yaml:4:26: error: vary\[0\]: unknown key 'valeus' \(expected key, label, values, range, logrange\)" "$T/u1.yaml"
printf 'vmflow_sweep: 1\nbase: %s\nvary:\n  - {label: c, cases: {a: {forces.1.zeta: 1}}, values: [1]}\n' "$BASE" >"$T/u2.yaml"
expect_error case_key "u2.yaml:4:48: error: vary\[0\]: unknown key 'values' \(expected label, cases\)" "$T/u2.yaml"
# a hand-edited sweep.tsv or plots.yaml cannot lead outside either
cp -r "$T/sw" "$T/tampered"
rm -f "$T/tampered/results.csv"
printf 'name\tseed\n../../evil\t1\n' >"$T/tampered/sweep.tsv"
"$V" sweep collect "$T/tampered" >"$T/t.log" 2>&1
[ $? = 1 ] && grep -q "sweep.tsv: error: row 1: '../../evil' is not a run folder's name" "$T/t.log" &&
	[ ! -e "$T/tampered/results.csv" ] && ok || bad "collect of a tampered sweep.tsv: $(cat "$T/t.log")"
"$V" sweep status "$T/tampered" >"$T/t.log" 2>&1
[ $? = 1 ] && grep -q "is not a run folder's name" "$T/t.log" && ok || bad "status of a tampered sweep.tsv"
if [ -z "${skipped:-}" ]; then
	(cd "$T/w" && snakemake -s "$S/workflow/Snakefile" --config sweep="$T/tampered" --cores 1 -q \
		>"$T/t.log" 2>&1)
	[ $? != 0 ] && grep -q "'../../evil' is not a run folder's name" "$T/t.log" && ok ||
		bad "Snakemake ran a tampered sweep.tsv: $(tail -5 "$T/t.log")"
	cp "$T/sw/sweep.tsv" "$T/tampered/sweep.tsv"
	echo "[{out: ../evil.png, x: forces.1.zeta}]" >"$T/tampered/plots.yaml"
	(cd "$T/w" && snakemake -s "$S/workflow/Snakefile" --config sweep="$T/tampered" --cores 1 -q \
		>"$T/t.log" 2>&1)
	[ $? != 0 ] && grep -q "'../evil.png' is not a figure's file name in the sweep folder" "$T/t.log" &&
		[ ! -e "$T/evil.png" ] && ok || bad "Snakemake drew a tampered plot: $(tail -5 "$T/t.log")"
fi
# a link inside the sweep folder is never written through
mkdir -p "$T/elsewhere" "$T/linked"
ln -s "$T/elsewhere" "$T/linked/runs"
printf 'vmflow_sweep: 1\nbase: %s\n%s\nvary:\n  - {key: forces.1.zeta, values: [0.1]}\n' "$BASE" "$TINYSET" >"$T/l.yaml"
"$V" sweep expand "$T/l.yaml" -o "$T/linked" >"$T/l.log" 2>&1
[ $? = 1 ] && grep -q "linked/runs: error: is a symbolic link" "$T/l.log" && [ -z "$(ls -A "$T/elsewhere")" ] &&
	[ ! -e "$T/linked/sweep.tsv" ] && ok || bad "wrote through a link: $(cat "$T/l.log")"

# ---- 3. seed is a key like any other ----
printf 'vmflow_sweep: 1\nbase: %s\n%s\nvary:\n  - {key: seed, values: [5, 6, 7]}\n' "$BASE" "$TINYSET" >"$T/s.yaml"
"$V" sweep expand "$T/s.yaml" -o "$T/seed" >"$T/s.log" 2>&1 && ok || { bad "expand seeds"; cat "$T/s.log"; }
[ "$(ls "$T/seed/runs" | tr '\n' ' ')" = "seed=5 seed=6 seed=7 " ] && ok || bad "seed folders: $(ls "$T/seed/runs")"
for s in 5 6 7; do
	"$V" run "$T/seed/runs/seed=$s/pipeline.yaml" -o "$T/seed/runs/seed=$s" -q >/dev/null 2>&1 || bad "run seed $s"
done
"$V" sweep collect "$T/seed" >/dev/null 2>&1 && ok || bad "collect seeds"
$PY - "$T/seed" <<'PY' && ok || bad "the varied seed did not reach its runs"
import csv, json, os, sys, yaml
sw = sys.argv[1]
tsv = list(csv.reader(open(os.path.join(sw, "sweep.tsv"), newline=""), delimiter="\t"))
assert tsv[0] == ["name", "seed"], tsv[0]
for s in (5, 6, 7):
    run = os.path.join(sw, "runs", "seed=%d" % s)
    assert yaml.safe_load(open(os.path.join(run, "pipeline.yaml")))["seed"] == s
    assert json.load(open(os.path.join(run, "summary.json")))["seed"] == s
head = next(csv.reader(open(os.path.join(sw, "results.csv"), newline="")))
assert head.count("seed") == 1 and len(head) == len(set(head)), head
assert [r["seed"] for r in csv.DictReader(open(os.path.join(sw, "results.csv")))] == ["5", "6", "7"]
PY
# a summary whose seed is not the one sweep.tsv lists: collect refuses it
sed -i 's/"seed": 6/"seed": 1/' "$T/seed/runs/seed=6/summary.json"
rm "$T/seed/results.csv"
"$V" sweep collect "$T/seed" >"$T/s.log" 2>&1
[ $? = 1 ] && grep -q "seed=6/summary.json: error: seed 1, but sweep.tsv lists seed 6 for this run: it did not run what the sweep says" "$T/s.log" &&
	[ ! -e "$T/seed/results.csv" ] && ok || bad "collect with a wrong seed: $(cat "$T/s.log")"
# a seed written as a string, or left out, is no evidence either
for bad_seed in '"seed": "6"' '"seedx": 6'; do
	sed -i "s/\"seed\": 1/$bad_seed/; s/\"seed\": \"6\"/$bad_seed/; s/\"seedx\": 6/$bad_seed/" "$T/seed/runs/seed=6/summary.json"
	"$V" sweep collect "$T/seed" >"$T/s.log" 2>&1
	[ $? = 1 ] && grep -q "seed=6/summary.json: error: seed .*, but sweep.tsv lists seed 6 for this run" "$T/s.log" &&
		[ ! -e "$T/seed/results.csv" ] && ok || bad "collect with $bad_seed: $(cat "$T/s.log")"
done
sed -i 's/"seedx": 6/"seed": 6/' "$T/seed/runs/seed=6/summary.json"
# a summary that is a JSON array, or a FIFO: an error naming it, no crash, no wait
cp "$T/seed/runs/seed=7/summary.json" "$T/s7.json"
echo '[1, 2, {"seed": 7}]' >"$T/seed/runs/seed=7/summary.json"
timeout 10 "$V" sweep collect "$T/seed" >"$T/s.log" 2>&1
[ $? = 1 ] && grep -q "seed=7/summary.json: error: not a JSON object; vmflow writes a JSON object there" "$T/s.log" && ok ||
	bad "collect, an array summary: $(cat "$T/s.log")"
rm "$T/seed/runs/seed=7/summary.json"; mkfifo "$T/seed/runs/seed=7/summary.json"
timeout 10 "$V" sweep collect "$T/seed" >"$T/s.log" 2>&1
[ $? = 1 ] && grep -qF "seed=7/summary.json: error: is a FIFO (named pipe), not a regular file; vmflow writes a JSON object there" "$T/s.log" && ok ||
	bad "collect, a FIFO summary: exit $?, $(cat "$T/s.log")"
timeout 10 "$V" sweep status "$T/seed" >"$T/s.log" 2>&1 && grep -q "3 runs: 2 done, 0 running, 0 stopped (to resume), 0 pending, 0 failed (.*), 1 whose summary.json cannot be read (named above)$" "$T/s.log" && ok ||
	bad "status, a FIFO summary: $(cat "$T/s.log")"
timeout 20 $PY -c "import sys; sys.path.insert(0, sys.argv[2]); import vmflow
try:
    vmflow.Sweep(sys.argv[1]).results()
except vmflow.Error as e:
    assert 'not a regular file' in str(e), e
else:
    raise SystemExit('no error')" "$T/seed" "$S/python" >"$T/s.log" 2>&1 && ok || bad "Sweep.results(), a FIFO summary: $(tail -3 "$T/s.log")"
rm "$T/seed/runs/seed=7/summary.json"
# 200000 summary keys: collect reads them in linear time (it was quadratic: hours)
$PY - "$T/s7.json" "$T/seed/runs/seed=7/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
s.update({"k%d" % i: i for i in range(200000)})
json.dump(s, open(sys.argv[2], "w"))
PY
timeout 60 "$V" sweep collect "$T/seed" >"$T/s.log" 2>&1 && [ "$(head -1 "$T/seed/results.csv" | tr ',' '\n' | wc -l)" -gt 200000 ] &&
	[ "$(sed -n 4p "$T/seed/results.csv" | tr ',' '\n' | tail -1)" = 199999 ] && ok || bad "collect, 200000 keys: $(tail -2 "$T/s.log")"
cp "$T/s7.json" "$T/seed/runs/seed=7/summary.json"
# status counts as running only this sweep's run, by its folder's lock: another sweep's
# run of the same name (seed=7, running now elsewhere) is not
mkdir -p "$T/other/runs"
"$V" run "$T/seed/runs/seed=5/pipeline.yaml" -o "$T/other/runs/seed=6" -q --set stages.1.until=1e5 >/dev/null 2>&1 &
opid=$!
mv "$T/seed/runs/seed=6/summary.json" "$T/s6.json"
# (wait for this run's own pid in the lock: the file exists before flock is taken)
if wait_for -p $opid 300 "run $opid to hold $T/other/runs/seed=6's lock" holds_lock "$T/other/runs/seed=6" $opid; then
	"$V" sweep status "$T/seed" >"$T/s.log" 2>&1
	grep -q "3 runs: 2 done, 0 running, 1 stopped (to resume), 0 pending, 0 failed" "$T/s.log" && ok || bad "status counted another sweep's run: $(cat "$T/s.log")"
fi
"$V" sweep status "$T/other" >"$T/s.log" 2>&1 # no sweep.tsv there: an error, not a crash
[ $? = 1 ] && grep -qF "other/sweep.tsv: error: no sweep here (run vmflow sweep expand first)" "$T/s.log" && ok ||
	bad "status, no sweep.tsv: $(cat "$T/s.log")"
# a sweep.tsv that is a FIFO or empty: named, not waited on
mkdir -p "$T/tsv" && mkfifo "$T/tsv/sweep.tsv"
timeout 10 "$V" sweep status "$T/tsv" >"$T/s.log" 2>&1
[ $? = 1 ] && grep -qF "tsv/sweep.tsv: error: is a FIFO (named pipe), not a regular file" "$T/s.log" && ok ||
	bad "status, a FIFO sweep.tsv: $(cat "$T/s.log")"
rm "$T/tsv/sweep.tsv" && : >"$T/tsv/sweep.tsv"
"$V" sweep status "$T/tsv" >"$T/s.log" 2>&1
[ $? = 1 ] && grep -qF "tsv/sweep.tsv: error: the file is empty" "$T/s.log" && ok ||
	bad "status, an empty sweep.tsv: $(cat "$T/s.log")"
kill $opid; wait $opid 2>/dev/null
# and a run of its own that holds its folder's lock is running
"$V" run "$T/seed/runs/seed=6/pipeline.yaml" -o "$T/seed/runs/seed=6" --overwrite -q --set stages.1.until=1e5 >/dev/null 2>&1 &
opid=$!
# (the folder's lock file is left by the finished run, with its pid: wait for this run's)
if wait_for -p $opid 300 "run $opid to hold $T/seed/runs/seed=6's lock" holds_lock "$T/seed/runs/seed=6" $opid; then
	"$V" sweep status "$T/seed" >"$T/s.log" 2>&1
	grep -q "3 runs: 2 done, 1 running" "$T/s.log" && ok || bad "status missed a running run: $(cat "$T/s.log")"
fi
kill $opid; wait $opid 2>/dev/null
# re-expanding into the folder with other settings is refused (the old checkpoints would
# come back as the new results); the same settings again are accepted
"$V" sweep expand "$T/s.yaml" -o "$T/seed" >"$T/s.log" 2>&1 && ok || bad "re-expand, same settings: $(cat "$T/s.log")"
cp "$T/seed/sweep.tsv" "$T/tsv0"
"$V" sweep expand "$T/s.yaml" -o "$T/seed" --set stages.1.until=0.2 >"$T/s.log" 2>&1
[ $? = 1 ] && grep -q "seed/runs holds 3 runs expanded with other settings (seed=5, seed=6, seed=7: its pipeline.yaml differs from what .*s.yaml gives now)" "$T/s.log" &&
	cmp -s "$T/tsv0" "$T/seed/sweep.tsv" && ! grep -q "until: 0.2" "$T/seed/runs/seed=5/pipeline.yaml" && ok ||
	bad "re-expand with other settings: $(cat "$T/s.log")"
printf 'vmflow_sweep: 1\nbase: %s\nvary:\n  - {key: seed, values: [5, 6, 7]}\nseeds: 2\n' "$BASE" >"$T/s2.yaml"
expect_error seeds_and_seed "s2.yaml:5:1: error: seeds: 2 and vary\[0\] \(key: seed\) \(.*s2.yaml:4:5\) both set the seed: drop seeds:, or that entry" "$T/s2.yaml"
printf 'vmflow_sweep: 1\nbase: %s\nset: {seed: 9}\nvary:\n  - {key: forces.1.zeta, values: [0.1]}\nseeds: 2\n' "$BASE" >"$T/s3.yaml"
expect_error set_seed "s3.yaml:6:1: error: seeds: 2 and set: \{seed: ..\} \(.*s3.yaml:3:13\) both set the seed" "$T/s3.yaml"
# set: {seed: 9} alone: every run has seed 9, and no seed= in the folder names
printf 'vmflow_sweep: 1\nbase: %s\nset: {seed: 9}\nvary:\n  - {key: forces.1.zeta, values: [0.1, 0.2]}\n' "$BASE" >"$T/s4.yaml"
"$V" sweep expand "$T/s4.yaml" -o "$T/s4" >/dev/null 2>&1 && [ "$(ls "$T/s4/runs" | tr '\n' ' ')" = "zeta=0.1 zeta=0.2 " ] &&
	grep -q "^seed: 9$" "$T/s4/runs/zeta=0.1/pipeline.yaml" && [ "$(cut -f3 "$T/s4/sweep.tsv" | tr '\n' ' ')" = "seed 9 9 " ] &&
	ok || bad "set: {seed: 9}: $(ls "$T/s4/runs" 2>&1)"

# ---- 4. every number reaches its run exactly ----
cat >"$T/n.yaml" <<YAML
vmflow_sweep: 1
base: $BASE
vary:
  - {key: forces.1.zeta, values: [0.1000001, 0.1000002]}
  - {key: forces.0.p0, range: [3.7, 4.0, 4]}
  - {key: dissipation.xi, logrange: [1e-5, 1, 6]}
  - {key: dissipation.eta, range: [1, 2, 7]}
  - {key: t1.threshold, range: [0.1000001, 0.1000002, 3]}
YAML
"$V" sweep expand "$T/n.yaml" -o "$T/num" --max-runs 1008 >"$T/n.log" 2>&1 && ok || { bad "expand numbers"; cat "$T/n.log"; }
$PY - "$T/num" <<'PY' && ok || bad "numbers do not round-trip"
import csv, os, sys, yaml
sw = sys.argv[1]
rows = list(csv.DictReader(open(os.path.join(sw, "sweep.tsv"), newline=""), delimiter="\t"))
assert len(rows) == 2 * 4 * 6 * 7 * 3 and len({r["name"] for r in rows}) == len(rows)
col = lambda k: sorted({r[k] for r in rows}, key=float)
assert col("forces.1.zeta") == ["0.1000001", "0.1000002"], col("forces.1.zeta")
assert col("forces.0.p0") == ["3.7", "3.8", "3.9", "4"], col("forces.0.p0")
assert col("dissipation.xi") == ["1e-05", "0.0001", "0.001", "0.01", "0.1", "1"], col("dissipation.xi")
assert col("t1.threshold") == ["0.1000001", "0.10000015", "0.1000002"], col("t1.threshold")
# 1 + 1/6, 1 + 1/3, ..: no short decimal is near: the double computed, in its shortest text
want = [1 + (i / 6) * (2 - 1) for i in range(6)] + [2]
got = col("dissipation.eta")
assert [float(t) for t in got] == want, got
assert all(t == (repr(float(t))[:-2] if repr(float(t)).endswith(".0") else repr(float(t))) for t in got), got
# each run's pipeline holds exactly the text sweep.tsv lists, and the folder name shows it
keys = [("forces.1.zeta", ("forces", 1, "zeta")), ("forces.0.p0", ("forces", 0, "p0")),
        ("dissipation.xi", ("dissipation", "xi")), ("dissipation.eta", ("dissipation", "eta")),
        ("t1.threshold", ("t1", "threshold"))]
for r in rows[::37]:
    p = yaml.safe_load(open(os.path.join(sw, "runs", r["name"], "pipeline.yaml")))
    for k, path in keys:
        v = p
        for part in path:
            v = v[part]
        assert float(v) == float(r[k]), (k, v, r[k])
        assert ("=" + r[k] + "_") in r["name"] + "_", (r["name"], r[k])
PY

# ---- 5. two runs in one folder: an error naming both ----
printf 'vmflow_sweep: 1\nbase: %s\nvary:\n  - {key: stages.0.name, values: [a/b, "a:b", "a,b"]}\n' "$BASE" >"$T/c.yaml"
expect_error collision "c.yaml:4:3: error: vary: runs 1 \{stages.0.name: 'a/b'\} and 2 \{stages.0.name: 'a:b'\} would share the folder runs/name=axb" "$T/c.yaml"
grep -q "runs 2 {stages.0.name: 'a:b'} and 3 {stages.0.name: 'a,b'} would share" "$T/collision.log" && ok ||
	bad "the second collision is not reported"
printf 'vmflow_sweep: 1\nbase: %s\nvary:\n  - {key: forces.1.zeta, values: [0.1, 0.1]}\n' "$BASE" >"$T/c2.yaml"
expect_error repeated "runs 1 \{forces.1.zeta: '0.1'\} and 2 \{forces.1.zeta: '0.1'\} would share the folder runs/zeta=0.1" "$T/c2.yaml"
printf 'vmflow_sweep: 1\nbase: %s\nvary:\n  - {key: stages.0.name, values: ["[]"]}\n' "$BASE" >"$T/c3.yaml"
expect_error empty_name "c3.yaml:4:35: error: vary.stages.0.name: the value '\[\]' has nothing to name a folder by" "$T/c3.yaml"

# ---- 6. the run cap, before anything is made ----
{
	printf 'vmflow_sweep: 1\nbase: %s\nvary:\n' "$BASE"
	for k in forces.1.zeta forces.0.p0 forces.0.K_P forces.0.K_A dissipation.xi dissipation.eta t1.threshold; do
		printf '  - {key: %s, range: [0.1, 1, 10000]}\n' $k
	done
	printf 'seeds: 100000\n'
} >"$T/cap.yaml"
expect_error cap "cap.yaml:4:3: error: vary: the sweep has 1e\+33 runs \(10000 x 10000 x 10000 x 10000 x 10000 x 10000 x 10000 x 100000 seeds\), more than the cap of 100000 \(vmflow sweep expand SWEEP -o DIR --max-runs N raises it\)" "$T/cap.yaml"
printf 'vmflow_sweep: 1\nbase: %s\nvary:\n  - {key: forces.1.zeta, range: [0, 1, 1e25]}\n' "$BASE" >"$T/cap2.yaml"
expect_error cap_range "cap2.yaml:4:33: error: vary.forces.1.zeta.range: 1e\+25 points, more than the cap of 100000 runs \(vmflow sweep expand SWEEP -o DIR --max-runs N raises it\)" "$T/cap2.yaml"
printf 'vmflow_sweep: 1\nbase: %s\n%s\nvary:\n  - {key: forces.1.zeta, values: [0.1, 0.2, 0.3]}\nseeds: 2\n' "$BASE" "$TINYSET" >"$T/cap3.yaml"
expect_error cap_flag "the sweep has 6 runs \(3 x 2 seeds\), more than the cap of 5 " "$T/cap3.yaml" --max-runs 5
"$V" sweep expand "$T/cap3.yaml" -o "$T/cap3" --max-runs 6 >/dev/null 2>&1 && [ "$(ls "$T/cap3/runs" | wc -l)" = 6 ] && ok ||
	bad "--max-runs 6 does not allow 6 runs"
"$V" sweep expand "$T/cap3.yaml" -o "$T/cap4" --max-runs 1e3 >"$T/cap4.log" 2>&1
[ $? = 2 ] && grep -q "error: --max-runs: expected a whole number from 1 to 1e9, got '1e3'" "$T/cap4.log" && [ ! -e "$T/cap4" ] && ok ||
	bad "--max-runs 1e3: $(cat "$T/cap4.log")"

# ---- 7. no override silently undoes another ----
printf 'vmflow_sweep: 1\nbase: %s\nset: {forces.1.zeta: 0.1}\nvary:\n  - {key: forces.1.zeta, values: [0.2]}\n' "$BASE" >"$T/o.yaml"
expect_error overwrite "o.yaml:5:6: error: vary\[0\] sets 'forces.1.zeta', which would undo 'forces.1.zeta' set before it by set: \(.*o.yaml:3:7\)" "$T/o.yaml"
printf 'vmflow_sweep: 1\nbase: %s\nvary:\n  - {key: dissipation.xi, values: [1]}\n  - {key: dissipation, values: [{plugin: substrate, xi: 2}]}\n' "$BASE" >"$T/o2.yaml"
expect_error overwrite_parent "o2.yaml:5:6: error: vary\[1\] sets 'dissipation', which would undo 'dissipation.xi' set before it by vary\[0\]" "$T/o2.yaml"
printf 'vmflow_sweep: 1\nbase: %s\nset: {"forces.1.zeta=1": 2}\nvary:\n  - {key: "seed; rm", values: [1]}\n' "$BASE" >"$T/o3.yaml"
expect_error key_path "o3.yaml:3:7: error: set: 'forces.1.zeta=1' is not a key path" "$T/o3.yaml"
# the sweep takes the key paths --set takes: each path tests/data/bad/set_path_* gives --set
# is refused by the sweep's set:, vary: key and cases: for the same reason
for c in "$S"/tests/data/bad/set_path_*.yaml; do
	n=$(basename "$c" .yaml) kv=$(sed -n 's/^# set: //p' "$c") why=$(sed -n 's/^# expect: .*error: //p' "$c")
	p=${kv%=*}
	printf 'vmflow_sweep: 1\nbase: %s\nset: {"%s": 1}\nvary:\n  - {key: forces.1.zeta, values: [1]}\n' "$BASE" "$p" >"$T/$n.1.yaml"
	printf 'vmflow_sweep: 1\nbase: %s\nvary:\n  - {key: "%s", values: [1]}\n' "$BASE" "$p" >"$T/$n.2.yaml"
	printf 'vmflow_sweep: 1\nbase: %s\nvary:\n  - {label: c, cases: {a: {"%s": 1}}}\n' "$BASE" "$p" >"$T/$n.3.yaml"
	for k in 1 2 3; do
		"$V" sweep expand "$T/$n.$k.yaml" -o "$T/o_$n.$k" >"$T/$n.$k.log" 2>&1
		[ $? = 1 ] && grep -qF "is not a key path ($why" "$T/$n.$k.log" && [ ! -e "$T/o_$n.$k" ] && ok ||
			bad "$n.$k: '$p' not refused as --set refuses it ($why): $(cat "$T/$n.$k.log")"
	done
done
[ -n "${p:-}" ] || bad "no set_path_* cases in tests/data/bad"

finish
