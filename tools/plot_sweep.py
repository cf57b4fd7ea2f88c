#!/usr/bin/env python3
"""Figures across runs: a summary value against a parameter, a phase diagram, MSD curves,
row profiles (vmflow.plot's sweep functions).

usage: plot_sweep.py SWEEP_DIR | RUN_DIR... --x COL [--y KEY] [--group COL]... [--phase]
                     [--msd] [--profile [--norm]] [--corr] [--threshold] [--where COL=VALUE]...
                     [--logx] [--logy]
                     [--title T] -o FIG.png

SWEEP_DIR is a folder made by `vmflow sweep expand` (its sweep.tsv names the runs and their
parameters); RUN_DIRs are run output folders. COL is a column of sweep.tsv (forces.1.zeta,
tissue.cells, a case label like model) or, failing that, a key path into each run's
pipeline.resolved.yaml (dissipation.xi, tissue.cells.1); KEY a summary.json key (msd_beta,
v_bar, cos_theta, ...).

  default    KEY against --x, one curve per combination of the --group columns, mean and
             standard error over runs that share them (independent seeds); a run whose KEY
             is null (its reason given) or absent is named and left out, and a point of
             one run, drawn without an error bar, is said
  --phase    the (x, first group) plane coloured by classification (non-motile /
             sub-ballistic / ballistic); the majority over seeds, the spread as a number
  --msd      MSD(tau) of each group (mean over seeds), log-log, with the tau^1 and tau^2
             slopes for reference; --x is ignored. Runs of a group whose tables reach
             different lags (measuring windows of other lengths) are averaged over the
             lags they share, and a warning names each run's last lag; runs at other
             lags (another msd interval or dt) in one group are refused
  --profile  the row profile of v_x across the channel, one curve per value of --x
             (profile_rows.csv, mean over seeds, each run turned to flow to +x); with
             --norm each curve divided by its largest v_x (shapes at different speeds)
  --abs      plot |KEY| (a channel flows either way: |v_bar|)
  --corr     C_v(R) and C_Q(R) of each group (correlations.csv, mean over seeds); runs
             of a group whose tables end at different R (another r_max) are averaged
             over the R they share, and a warning names each run's range and the
             --group that draws them apart
  --threshold  the smallest --x at which most runs of a group are ballistic (how the
             threshold activity zeta_c is detected), against the first --group, one
             curve per value of the other groups; a bar down to the x sampled below it
             shows the bracket (lo, hi]; a first group of text (start) is drawn as
             categories side by side
  --where    keep only runs whose COL equals VALUE (repeatable)

Needs numpy, pandas, matplotlib and PyYAML (Debian: python3-numpy python3-pandas
python3-matplotlib python3-yaml)."""
import argparse
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
import vmflow  # noqa: E402
from vmflow import plot  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--x")
    ap.add_argument("--y", default="msd_beta")
    ap.add_argument("--group", action="append", default=[])
    ap.add_argument("--where", action="append", default=[])
    ap.add_argument("--phase", action="store_true")
    ap.add_argument("--msd", action="store_true")
    ap.add_argument("--profile", action="store_true")
    ap.add_argument("--corr", action="store_true")
    ap.add_argument("--threshold", action="store_true")
    ap.add_argument("--norm", action="store_true", help="--profile: each curve divided by its largest v_x")
    ap.add_argument("--abs", action="store_true", help="plot |KEY| (v_bar: flow either way)")
    ap.add_argument("--logx", action="store_true")
    ap.add_argument("--logy", action="store_true")
    ap.add_argument("--title")
    ap.add_argument("-o", "--out", required=True)
    a = ap.parse_args()
    if not (a.msd or a.corr) and not a.x:
        ap.error("--x is required (except with --msd, --corr)")
    if a.norm and not a.profile:
        ap.error("--norm scales --profile's curves: it needs --profile")
    if (a.phase or a.threshold) and not a.group:
        ap.error("--phase and --threshold need --group COL for the second axis")
    left = []  # the runs a plot left out, each named in a warning

    def warn(m):
        if m.startswith("leaving out ") and "did not finish" not in m and "skipping" not in m:
            left.append(m)
        print("plot_sweep: " + m, file=sys.stderr)
    try:
        runs = plot.sweep_runs(a.runs, a.where, warn=warn)
    except vmflow.Error as e:   # a --where column that is neither in sweep.tsv nor the pipeline
        print("plot_sweep: error: %s" % e, file=sys.stderr)
        return 1
    if not runs:
        print("plot_sweep: no usable runs", file=sys.stderr)
        return 1
    plt = plot._plt()
    fig, ax = plt.subplots(figsize=(5.5, 4))
    try:
        if a.phase:
            plot.phase(runs, a.x, a.group[0], ax)
        elif a.msd:
            plot.sweep_msd(runs, a.group, ax, warn=warn)
        elif a.profile:
            plot.sweep_profile(runs, a.x, ax, norm=a.norm, warn=warn)
        elif a.corr:
            plot.sweep_correlations(runs, a.group, ax, warn=warn)
        elif a.threshold:
            plot.threshold(runs, a.x, a.group, ax, warn=warn)
        else:
            plot.sweep_values(runs, a.x, a.y, a.group, ax, absolute=a.abs, warn=warn)
    except vmflow.Error as e:
        print("plot_sweep: error: %s" % e, file=sys.stderr)
        return 1
    if a.logx and not a.msd:
        ax.set_xscale("log")
    if a.logy and not a.msd:
        ax.set_yscale("log")
    if a.title:
        ax.set_title(a.title, fontsize=9)
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)
    print("plot_sweep: %d runs%s -> %s" % (len(runs), ", %d of them left out of the plot (above)" % len(left)
                                            if left else "", a.out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
