#!/usr/bin/env bash
# Soak: the 48 x 14 internal channel for STEPS steps (default 2e6) with the watchdog on,
# checkpoints every 1e5 steps; prints resident memory every 10 s, and at the end the
# watchdog's verdict, the total area drift and the T1 count. Not part of the tests.
# usage: bench/soak.sh [BUILD_DIR] [STEPS]
set -u
B=${1:-build} STEPS=${2:-2000000}
S=$(cd "$(dirname "$0")/.." && pwd)
T=$(mktemp -d)
t_end=$(awk -v n="$STEPS" 'BEGIN { print n * 0.01 }')
"$B/vmflow" run "$S/configs/channel_internal.yaml" -o "$T/soak" -q \
	--set "stages=[{name: soak, until: $t_end}]" --set checkpoint.every=100000 \
	--set 'observers=[{plugin: log, every: 100000}]' >"$T/soak.log" 2>&1 &
pid=$!
echo "soak: $STEPS steps of configs/channel_internal.yaml (pid $pid), RSS every 10 s:"
while kill -0 $pid 2>/dev/null; do
	rss=$(awk '/VmRSS/ { print $2 }' /proc/$pid/status 2>/dev/null)
	[ -n "$rss" ] && echo "  $(date +%T) RSS $((rss / 1024)) MB, $(tail -n1 "$T/soak/log.csv" 2>/dev/null | cut -d, -f1,5 | sed 's/,/ t, T1s: /')"
	sleep 10
done
wait $pid; rc=$?
grep -E "error|finished|stopped" "$T/soak.log" | grep -v "^vmflow: channel"
python3 - "$T/soak/state_final.json" "$T/soak/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1])); m = json.load(open(sys.argv[2]))
def area(c):
    lx = s["box"]["lx"]; p = [s["vertices"][v] for v in c]; a = 0; x0, y0 = p[0]; px = py = 0
    for k in range(len(p)):
        q = p[(k + 1) % len(p)]; r = p[k]
        dx = q[0] - r[0]; dx -= lx * round(dx / lx); dy = q[1] - r[1]
        a += px * dy - py * dx; px += dx; py += dy
    return a / 2
tot = sum(area(c) for c in s["cells"])
print("soak: total area %.12g (box %.12g, relative drift %.2e); watchdog defects %s; T1s %s; %.0f steps/s"
      % (tot, s["box"]["lx"] * s["box"]["ly"], tot / (s["box"]["lx"] * s["box"]["ly"]) - 1,
         m.get("watchdog_defects", 0), m["t1_count"], m["steps_per_second"]))
PY
rm -rf "$T"
exit $rc
