#!/bin/sh
# The watchdog's survey of the field's standard scenes (docs/reliability.md, "The step,
# the forces or the start"): random Voronoi tissues and channels, motile and thermal
# cells, each to t = 50 with a check every 10 steps and on_defect: warn, seeds 1 to 4, the
# step as shipped and a quarter of it. One line a run: its name, watchdog_defects, status,
# T1s and end time, then the first defect's verdict (the replay's) where there is one.
# Runs at nice 5; nothing is written outside OUT (a new folder under /tmp by default).
# usage: bench/defect_survey.sh BUILD [OUT]
set -eu
B=$(cd "$1" && pwd)
cd "$(dirname "$0")/.."
OUT=${2:-$(mktemp -d /tmp/defect_survey.XXXXXX)}
mkdir -p "$OUT"
one() { # name config args...
	name=$1 cfg=$2
	shift 2
	nice -n 5 "$B/vmflow" run "$cfg" -q -o "$OUT/$name" --set observers=[] \
		--set watchdog.every=10 --set watchdog.on_defect=warn "$@" >"$OUT/$name.err" 2>&1 || true
	line=$(python3 -c "import json; s = json.load(open('$OUT/$name/summary.json')); \
print(s.get('watchdog_defects'), s['status'], s['t1_count'], s['time'])" 2>/dev/null || echo "no summary")
	why=$(grep -o 'the step is the cause\|not the step.s size\|the step.s size is not the cause\|not replayed[^;]*' "$OUT/$name.err" | head -1 || true)
	echo "$name $line${why:+ ($why)}"
}
for seed in 1 2 3 4; do
	for relax in 0 5; do
		for p0 in 1 3.7 3.85 4; do
			for dt in 0.01 0.0025; do
				one "voronoi_tissue_p${p0}_r${relax}_s${seed}_dt$dt" configs/voronoi_tissue.yaml \
					--set forces.0.p0=$p0 --set tissue.relax=$relax --set seed=$seed \
					--set integrator.dt=$dt --set "stages=[{name: run, until: 50}]"
				zetas=0.1
				[ $p0 = 3.85 ] && zetas="0.05 0.1 0.2"
				for z in $zetas; do
					one "voronoi_channel_p${p0}_z${z}_r${relax}_s${seed}_dt$dt" \
						configs/voronoi_channel.yaml --set forces.0.p0=$p0 \
						--set forces.1.zeta=$z --set tissue.relax=$relax --set seed=$seed \
						--set integrator.dt=$dt --set "stages=[{name: run, until: 50}]"
				done
			done
		done
	done
	for dt in 0.02 0.005; do
		for p0 in 3.6 4; do
			one "motile_tissue_p${p0}_s${seed}_dt$dt" configs/motile_tissue.yaml \
				--set forces.0.p0=$p0 --set seed=$seed --set integrator.dt=$dt \
				--set "stages=[{name: run, until: 50}]"
		done
		for p0 in 3.7 4; do
			one "thermal_tissue_p${p0}_s${seed}_dt$dt" configs/thermal_tissue.yaml \
				--set forces.0.p0=$p0 --set seed=$seed --set integrator.dt=$dt \
				--set "stages=[{name: run, until: 50}]"
		done
	done
done
echo "runs in $OUT"
