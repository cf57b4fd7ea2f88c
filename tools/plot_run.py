#!/usr/bin/env python3
"""Figures of one vmflow run, from the CSVs its observers wrote (vmflow.plot.run_figures).

usage: plot_run.py RUN_DIR [-o OUT_DIR] [--title TEXT]

Writes into OUT_DIR (default RUN_DIR/plots, so the run's own snapshot_final.png and frames
stay as the run wrote them), for each table present: msd.png (log-log MSD with the a tau^beta fit), vx_map.png
(plaquette map of v_x with averaged directors), row_profile.png (v_x and |Q| across the
channel), correlations.png (C_v(R), C_Q(R)), mean_velocity.png (mean cell v_x over time),
and snapshot_final.png (the final state); prints the path of each file written. A figure
with nothing to show (a table without rows or values: an observer whose window the run
never reached) is not drawn: it is named on stderr with the reason. Exit status 0 when at
least one figure was written (skipped ones are listed), 1 when none could be. Titles
name the scene (pipeline, tissue, dissipation, activity) unless --title is given.
Needs numpy, pandas, matplotlib, PyYAML (Debian: python3-numpy python3-pandas
python3-matplotlib python3-yaml)."""
import argparse
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
import vmflow  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("run")
    ap.add_argument("-o", "--out")
    ap.add_argument("--title")
    a = ap.parse_args()
    skipped = []
    try:
        written = vmflow.plot.run_figures(a.run, a.out, a.title, skipped=skipped)
    except vmflow.Error as e:
        print("plot_run: error: %s" % e, file=sys.stderr)
        return 1
    for p in written:
        print(p)
    for f, why in skipped:
        print("plot_run: skipped %s: %s" % (f, why), file=sys.stderr)
    print("plot_run: wrote %d figure%s to %s%s" % (
        len(written), "" if len(written) == 1 else "s", os.path.dirname(written[0]),
        ", skipped %d with nothing to show" % len(skipped) if skipped else ""), file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
