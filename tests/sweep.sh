#!/usr/bin/env bash
# A tiny sweep (2 activities x 2 seeds, a few hundred steps each) through Snakemake on
# this machine: expand, run, collect, check the CSV; then kill Snakemake midway through
# a second sweep, start it again, and check that it finishes without redoing done runs.
# usage: sweep.sh BUILD_DIR SOURCE_DIR
set -u
B=$1 S=$(cd "$2" && pwd) V=$(cd "$1" && pwd)/vmflow
command -v snakemake >/dev/null || { echo "SKIP: snakemake not installed (apt-get install snakemake)"; exit 77; }
T=$(mktemp -d)
trap '[ -n "${KEEP:-}" ] || rm -rf "$T"' EXIT
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { echo "FAIL: $*"; fail=$((fail + 1)); }
cat >"$T/tiny.yaml" <<YAML
vmflow_sweep: 1
base: $S/configs/channel_internal.yaml
set: {tissue.cells: [12, 6], stages.0.until: 2, stages.1.until: 5,
      observers: [{plugin: msd, interval: 0.5, window: measure},
                  {plugin: mean_velocity, interval: 0.5, window: measure}]}
vary:
  - {key: forces.1.zeta, values: [0.05, 0.1]}
seeds: 2
YAML
"$V" sweep expand "$T/tiny.yaml" -o "$T/sw" >"$T/expand.log" 2>&1 && ok || { bad "expand"; cat "$T/expand.log"; }
[ "$(ls "$T/sw/runs" | wc -l)" = 4 ] && ok || bad "expected 4 run folders"
snakemake -s "$S/workflow/Snakefile" --config sweep="$T/sw" vmflow="$V" --cores 2 -q \
	>"$T/snake.log" 2>&1 && ok || { bad "snakemake"; tail -20 "$T/snake.log"; }
python3 - "$T/sw/results.csv" <<'PY' && ok || bad "results.csv"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) == 4, len(rows)
for r in rows:
    assert r["status"] == "finished", r
    assert r["forces.1.zeta"] in ("0.05", "0.1") and r["seed"] in ("1", "2")
    float(r["v_bar"]); float(r["msd_beta"])
assert len({(r["forces.1.zeta"], r["seed"]) for r in rows}) == 4
PY
"$V" sweep status "$T/sw" | grep -q "4 done" && ok || bad "status: $("$V" sweep status "$T/sw")"
# kill midway, restart: finished runs are not redone
sed -i 's/stages.1.until: 5/stages.1.until: 40/' "$T/tiny.yaml"
"$V" sweep expand "$T/tiny.yaml" -o "$T/sw2" >/dev/null 2>&1
snakemake -s "$S/workflow/Snakefile" --config sweep="$T/sw2" vmflow="$V" --cores 1 -q >"$T/s2.log" 2>&1 &
pid=$!
for i in $(seq 600); do
	n=$(ls "$T"/sw2/runs/*/summary.json 2>/dev/null | wc -l)
	[ "$n" -ge 1 ] && break
	sleep 0.1
done
kill -INT $pid; wait $pid 2>/dev/null
sleep 0.5
first=$(ls "$T"/sw2/runs/*/summary.json 2>/dev/null | head -1)
if [ -n "$first" ]; then
	stamp=$(stat -c %Y.%N "$first" | cut -c1-40)
	snakemake -s "$S/workflow/Snakefile" --config sweep="$T/sw2" vmflow="$V" --cores 2 -q \
		--rerun-incomplete >>"$T/s2.log" 2>&1 && ok || { bad "snakemake after the kill"; tail -20 "$T/s2.log"; }
	[ "$(stat -c %Y.%N "$first" | cut -c1-40)" = "$stamp" ] && ok || bad "a finished run was redone"
	[ "$(ls "$T"/sw2/runs/*/summary.json | wc -l)" = 4 ] && [ -s "$T/sw2/results.csv" ] && ok || bad "the restarted sweep did not finish"
else
	bad "no run finished before the kill"
fi
echo "$pass passed, $fail failed"
[ $fail -eq 0 ]
