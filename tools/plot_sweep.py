#!/usr/bin/env python3
"""Figures across runs: a summary value against a parameter, or a phase diagram.

usage: plot_sweep.py RUN_DIR... --x PATH [--y KEY] [--group PATH] [--phase] -o FIG.png

PATH is a key path into each run's pipeline.resolved.yaml (forces.1.zeta, dissipation.xi,
tissue.cells.1, dissipation.plugin); KEY a summary.json key (msd_beta, v_bar, ...).
Without --phase: KEY against --x, one curve per value of --group, mean and standard error
over runs that share both (independent seeds). With --phase: the (x, group) plane coloured
by the classification (non-motile / sub-ballistic / ballistic).
Needs numpy, matplotlib and PyYAML (Debian: python3-numpy python3-matplotlib python3-yaml)."""
import argparse
import collections
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import yaml  # noqa: E402


def lookup(tree, path):
    for part in path.split("."):
        tree = tree[int(part)] if isinstance(tree, list) else tree[part]
    if isinstance(tree, list) and len(tree) == 1:
        tree = tree[0]
    return tree


def load(run):
    s = json.load(open(os.path.join(run, "summary.json")))
    p = yaml.safe_load(open(os.path.join(run, "pipeline.resolved.yaml")))
    return s, p


COLOURS = {"non-motile": "#3b4cc0", "sub-ballistic": "#f4a582", "ballistic": "#b40426"}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--x", required=True)
    ap.add_argument("--y", default="msd_beta")
    ap.add_argument("--group")
    ap.add_argument("--phase", action="store_true")
    ap.add_argument("--logx", action="store_true")
    ap.add_argument("-o", "--out", required=True)
    a = ap.parse_args()
    pts = []
    for r in a.runs:
        try:
            s, p = load(r)
        except (OSError, ValueError) as e:
            print("plot_sweep: skipping %s: %s" % (r, e), file=sys.stderr)
            continue
        x = float(lookup(p, a.x))
        g = lookup(p, a.group) if a.group else ""
        pts.append((x, g, s))
    if not pts:
        print("plot_sweep: no usable runs", file=sys.stderr)
        return 1
    fig, ax = plt.subplots(figsize=(5.5, 4))
    if a.phase:
        for x, g, s in pts:
            c = s.get("classification", "?")
            ax.scatter([x], [float(g) if g != "" else 0], s=120, marker="s",
                       color=COLOURS.get(c, "grey"))
        for c, col in COLOURS.items():
            ax.scatter([], [], marker="s", color=col, label=c)
        ax.set_ylabel(a.group or "")
        ax.legend(fontsize=8)
    else:
        by = collections.defaultdict(lambda: collections.defaultdict(list))
        for x, g, s in pts:
            v = s.get(a.y)
            if isinstance(v, (int, float)):
                by[g][x].append(v)
        for g in sorted(by, key=str):
            xs = sorted(by[g])
            m = [np.mean(by[g][x]) for x in xs]
            e = [np.std(by[g][x], ddof=1) / np.sqrt(len(by[g][x])) if len(by[g][x]) > 1 else 0
                 for x in xs]
            ax.errorbar(xs, m, yerr=e, marker="o", capsize=3,
                        label="%s = %s" % (a.group, g) if a.group else None)
        ax.set_ylabel(a.y)
        if a.group:
            ax.legend(fontsize=8)
    ax.set_xlabel(a.x)
    if a.logx:
        ax.set_xscale("log")
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)
    print("plot_sweep: %d runs -> %s" % (len(pts), a.out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
