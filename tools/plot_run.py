#!/usr/bin/env python3
"""Figures of one vmflow run, from the CSVs its observers wrote (vmflow.plot.run_figures).

usage: plot_run.py RUN_DIR [-o OUT_DIR] [--title TEXT]

Writes, for each table present: msd.png (log-log MSD with the a tau^beta fit), vx_map.png
(plaquette map of v_x with averaged directors), row_profile.png (v_x and |Q| across the
channel), correlations.png (C_v(R), C_Q(R)), mean_velocity.png (mean cell v_x over time),
and snapshot_final.png (the final state); prints the path of each file written. A table
with no rows is an error, not an empty figure. Titles name the scene (pipeline, tissue,
dissipation, activity) unless --title is given.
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
    try:
        written = vmflow.plot.run_figures(a.run, a.out, a.title)
    except vmflow.Error as e:
        print("plot_run: error: %s" % e, file=sys.stderr)
        return 1
    for p in written:
        print(p)
    print("plot_run: wrote %d figures to %s" % (len(written), a.out or a.run), file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
