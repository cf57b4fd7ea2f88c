#!/usr/bin/env bash
# Figures of a finished run for docs/: the plot tools' PNGs, the movie, the last frame
# and the summary, into docs/figures/NAME.
# usage: tools/publish_run.sh RUN_DIR NAME [BUILD_DIR]
set -eu
run=$1 name=$2 B=${3:-build}
S=$(cd "$(dirname "$0")/.." && pwd)
out="$S/docs/figures/$name"
mkdir -p "$out"
py=/usr/bin/python3
$py -c 'import numpy, matplotlib' 2>/dev/null || py=python3
"$py" "$S/tools/plot_run.py" "$run" -o "$out" --title "$name"
last=$(ls "$run"/frames/frame_*.png | tail -1)
cp "$last" "$out/snapshot_final.png"
if command -v ffmpeg >/dev/null; then
	"$B/vmflow" movie "$run" --fps 12 >/dev/null
	# a small copy for the repository
	ffmpeg -loglevel error -y -i "$run/movie.mp4" -vf scale=900:-2 -c:v libx264 -crf 32 -preset veryfast \
		-pix_fmt yuv420p "$out/movie.mp4"
else
	echo "publish_run: no ffmpeg (apt-get install ffmpeg): no movie" >&2
fi
cp "$run/summary.json" "$out/summary.json"
echo "publish_run: $run -> $out"
