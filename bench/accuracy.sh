#!/usr/bin/env bash
# The speed-against-accuracy chart of docs/integrators.md, from scratch:
#   1. three flowing 48 x 14 internal channels (zeta = 0.1, seeds 1-3, Euler dt = 0.01 to
#      t = 1e4: about 2 minutes each on one core), kept in out/flow/ for reuse;
#   2. vmflow_accuracy on them (trajectory errors, observables, stability limits: ~10 min);
#   3. tools/plot_accuracy.py: docs/figures/accuracy/chart.png and the comparison table.
# usage: bench/accuracy.sh BUILD_DIR PYTHON
set -eu
B=$1 PY=${2:-/usr/bin/python3}
S=$(cd "$(dirname "$0")/.." && pwd)
O=$S/out/flow
mkdir -p "$O"
states=()
for seed in 1 2 3; do
	if [ ! -s "$O/s$seed/state_final.json" ]; then
		echo "accuracy: making flowing state $seed in $O/s$seed"
		"$B/vmflow" run "$S/configs/channel_internal.yaml" -o "$O/s$seed" --overwrite -q \
			--set seed=$seed --set 'stages=[{name: develop, until: 1e4}]' \
			--set 'observers=[{plugin: mean_velocity, interval: 250}]'
	fi
	states+=("$O/s$seed/state_final.json")
done
"$B/vmflow_accuracy" "${states[@]}" -o "$S/docs/figures/accuracy" --window 1000 |
	grep -v "^vmflow: channel"
"$PY" "$S/tools/plot_accuracy.py" "$S/docs/figures/accuracy" |
	tee "$S/docs/figures/accuracy/comparison.txt"
