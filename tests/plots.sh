#!/usr/bin/env bash
# The plot tools on real observer output: a short active channel run with every study
# observer and render, the figures of one run, a sweep figure across two runs and a movie.
# usage: plots.sh BUILD_DIR SOURCE_DIR PYTHON
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
B=$1 S=$2 PY=${3:-}
[ -n "$PY" ] || skip "no python3 with numpy, matplotlib and yaml (apt-get install python3-numpy python3-matplotlib python3-yaml)"
png() { [ "$(head -c 8 "$1" 2>/dev/null | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ]; }
for zeta in 0.05 0.15; do
	"$B/vmflow" run "$S/configs/channel_internal.yaml" -o "$T/z$zeta" -q \
		--set tissue.cells=[12,6] --set stages.0.until=20 --set stages.1.until=40 \
		--set 'integrator={plugin: euler, dt: 0.01}' \
		--set forces.1.zeta=$zeta \
		--set 'observers=[{plugin: msd, interval: 1, window: measure}, {plugin: mean_velocity, interval: 1, window: measure}, {plugin: angles, interval: 1, window: measure}, {plugin: profiles, interval: 1, window: measure}, {plugin: correlations, interval: 5, window: measure, r_max: 5}, {plugin: render, interval: 10}]' \
		>"$T/run.log" 2>&1 && ok || { bad "run zeta=$zeta"; cat "$T/run.log"; }
done
for f in summary.json msd.csv profile_grid.csv profile_rows.csv correlations.csv mean_velocity.csv angles.csv frames/frame_000000.png; do
	[ -s "$T/z0.05/$f" ] && ok || bad "missing $f"
done
png "$T/z0.05/frames/frame_000000.png" && ok || bad "render frame is not a PNG"
# the frame decodes (render writes its PNGs itself): its width, a white margin, cells in
# colour (blue and red for v_x), dark outlines
"$PY" - "$T/z0.05/frames/frame_000000.png" >"$T/d.log" 2>&1 <<'PYEOF' && ok || { bad "render frame does not decode as expected"; cat "$T/d.log"; }
import sys
import matplotlib.image as mpimg
import numpy as np
im = mpimg.imread(sys.argv[1])
assert im.ndim == 3 and im.shape[1] == 1400 and im.shape[2] >= 3, im.shape
rgb = im[..., :3]
assert (rgb[0] == 1).all(), "the top row is not white"
red = (rgb[..., 0] > rgb[..., 2] + 0.1).sum()
blue = (rgb[..., 2] > rgb[..., 0] + 0.1).sum()
dark = (rgb.max(axis=2) < 0.3).sum()
assert red > 100 and blue > 100 and dark > 100, (red, blue, dark)
PYEOF
"$PY" "$S/tools/plot_run.py" "$T/z0.05" -o "$T/fig" >"$T/p.log" 2>&1 && ok || { bad "plot_run"; cat "$T/p.log"; }
for f in msd vx_map row_profile correlations mean_velocity; do
	png "$T/fig/$f.png" && ok || bad "plot_run did not make $f.png"
done
"$PY" "$S/tools/plot_sweep.py" "$T"/z* --x forces.1.zeta --y msd_beta -o "$T/beta.png" >"$T/s.log" 2>&1 && png "$T/beta.png" && ok || { bad "plot_sweep"; cat "$T/s.log"; }
"$PY" "$S/tools/plot_sweep.py" "$T"/z* --x forces.1.zeta --group tissue.cells.1 --phase -o "$T/phase.png" >"$T/s.log" 2>&1 && png "$T/phase.png" && ok || { bad "plot_sweep --phase"; cat "$T/s.log"; }
for mode in msd corr profile; do # the modes that read per-run tables
	"$PY" "$S/tools/plot_sweep.py" "$T"/z* --x forces.1.zeta --group forces.1.zeta --$mode -o "$T/$mode.png" >"$T/s.log" 2>&1 && png "$T/$mode.png" && ok || { bad "plot_sweep --$mode"; cat "$T/s.log"; }
done
# runs of another r_max in one curve (no --group): averaged over the R they share, and
# said so, naming each run and its range and the option that draws them apart; with that
# option, two curves and nothing said; runs of one r_max: nothing said
"$PY" "$S/tools/plot_sweep.py" "$T"/z* --corr -o "$T/c1.png" >"$T/c1.log" 2>&1 && png "$T/c1.png" &&
	! grep -q "different R" "$T/c1.log" && ok || { bad "plot_sweep --corr, one r_max"; cat "$T/c1.log"; }
"$B/vmflow" run "$S/configs/channel_internal.yaml" -o "$T/r8" -q \
	--set tissue.cells=[12,6] --set stages.0.until=20 --set stages.1.until=40 \
	--set 'integrator={plugin: euler, dt: 0.01}' --set forces.1.zeta=0.05 \
	--set 'observers=[{plugin: msd, interval: 1, window: measure}, {plugin: mean_velocity, interval: 1, window: measure}, {plugin: angles, interval: 1, window: measure}, {plugin: profiles, interval: 1, window: measure}, {plugin: correlations, interval: 5, window: measure, r_max: 8}]' \
	>"$T/run.log" 2>&1 && ok || { bad "run r_max 8"; cat "$T/run.log"; }
"$PY" "$S/tools/plot_sweep.py" "$T/z0.05" "$T/r8" --corr -o "$T/c2.png" >"$T/c2.log" 2>&1 && png "$T/c2.png" &&
	grep -qxE "plot_sweep: the runs: runs whose correlations.csv end at different R \(another r_max\) are averaged over the R they share only, R <= 5: $T/z0.05: R <= 5; $T/r8: R <= [6-8]; to draw them apart, --group observers.4.r_max \(or keep one r_max: --where observers.4.r_max=VALUE\)" "$T/c2.log" &&
	ok || { bad "plot_sweep --corr over two r_max did not say so"; cat "$T/c2.log"; }
"$PY" "$S/tools/plot_sweep.py" "$T"/z* "$T/r8" --corr --group forces.1.zeta -o "$T/c3.png" >"$T/c3.log" 2>&1 &&
	grep -q "^plot_sweep: forces.1.zeta = 0.05: runs whose .*R <= 5: .*z0.05: R <= 5; .*r8: R <= [6-8]; " "$T/c3.log" &&
	[ "$(grep -c "different R" "$T/c3.log")" = 1 ] && ok || { bad "plot_sweep --corr --group, one group of two r_max"; cat "$T/c3.log"; }
"$PY" "$S/tools/plot_sweep.py" "$T/z0.05" "$T/r8" --corr --group observers.4.r_max -o "$T/c4.png" >"$T/c4.log" 2>&1 && png "$T/c4.png" &&
	! grep -q "different R" "$T/c4.log" && ok || { bad "plot_sweep --corr --group observers.4.r_max"; cat "$T/c4.log"; }
# a run too short for its windowed observers (the README's stripe quick look): the empty
# figures are not written, each is named with its reason, the rest is; make plots writes
# into RUN/plots and leaves the run's own snapshot_final.png as it was
"$B/vmflow" run "$S/configs/stripe.yaml" -o "$T/stripe" -q --max-steps 200 >"$T/stripe.log" 2>&1 ||
	{ bad "stripe run"; cat "$T/stripe.log"; }
cp "$T/stripe/snapshot_final.png" "$T/stripe_snapshot.png"
make -s -C "$S" plots RUN="$T/stripe" PYTHON="$PY" >"$T/mp.out" 2>"$T/mp.err" && ok || { bad "make plots on the stripe"; cat "$T/mp.err"; }
grep -q "skipped vx_map.png: .*profile_grid.csv has no values in column vx" "$T/mp.err" && ok || bad "vx_map not named as skipped: $(cat "$T/mp.err")"
grep -q "skipped row_profile.png" "$T/mp.err" && ok || bad "row_profile not named as skipped"
[ ! -e "$T/stripe/plots/vx_map.png" ] && [ ! -e "$T/stripe/plots/row_profile.png" ] && ok || bad "an empty figure was written"
png "$T/stripe/plots/snapshot_final.png" && ok || bad "make plots did not draw the final state into RUN/plots"
cmp -s "$T/stripe/snapshot_final.png" "$T/stripe_snapshot.png" && ok || bad "make plots replaced the run's snapshot_final.png"
grep -q "wrote 1 figure to $T/stripe/plots, skipped 2" "$T/mp.err" && ok || bad "the count: $(tail -1 "$T/mp.err")"
# nothing to draw at all: exit 1 with every reason
mkdir -p "$T/empty" && printf 'R,C_v,C_Q,pairs\n' >"$T/empty/correlations.csv" && cp "$T/stripe/summary.json" "$T/stripe/pipeline.resolved.yaml" "$T/empty/"
"$PY" "$S/tools/plot_run.py" "$T/empty" >"$T/e.out" 2>&1
[ $? -eq 1 ] && grep -q "nothing to plot: correlations.png: .*is empty" "$T/e.out" && ok || bad "nothing drawable: $(cat "$T/e.out")"
# RUN is one word, never a command: spaces, quotes, ; $( ) ` and make's own $(shell ...)
H="$T/we ird;touch pwn1;\$(touch pwn2)\`touch pwn3\`'x \$(shell touch pwn4)"
cp -r "$T/stripe" "$H" && rm -rf "$H/plots"
(cd "$T" && make -s -C "$S" plots RUN="$H" PYTHON="$PY" >"$T/h.out" 2>&1) && png "$H/plots/snapshot_final.png" && ok ||
	{ bad "make plots on a folder named with shell characters"; cat "$T/h.out"; }
[ -z "$(ls "$T"/pwn* "$S"/pwn* 2>/dev/null)" ] && ok || bad "make plots ran a command from RUN"
if command -v ffmpeg >/dev/null; then
	"$B/vmflow" movie "$T/z0.05" >/dev/null 2>&1 && [ -s "$T/z0.05/movie.mp4" ] && ok || bad "vmflow movie"
else
	"$B/vmflow" movie "$T/z0.05" 2>&1 | grep -q "ffmpeg not found" && ok || bad "vmflow movie without ffmpeg should say so"
fi
finish
