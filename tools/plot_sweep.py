#!/usr/bin/env python3
"""Figures across runs: a summary value against a parameter, a phase diagram, MSD curves,
row profiles.

usage: plot_sweep.py SWEEP_DIR | RUN_DIR... --x COL [--y KEY] [--group COL]... [--phase]
                     [--msd] [--profile] [--corr] [--threshold] [--where COL=VALUE]...
                     [--logx] [--logy]
                     [--title T] -o FIG.png

SWEEP_DIR is a folder made by `vmflow sweep expand` (its sweep.tsv names the runs and their
parameters); RUN_DIRs are run output folders. COL is a column of sweep.tsv (forces.1.zeta,
tissue.cells, a case label like model) or, failing that, a key path into each run's
pipeline.resolved.yaml (dissipation.xi, tissue.cells.1); KEY a summary.json key (msd_beta,
v_bar, cos_theta, ...).

  default    KEY against --x, one curve per combination of the --group columns, mean and
             standard error over runs that share them (independent seeds)
  --phase    the (x, first group) plane coloured by classification (non-motile /
             sub-ballistic / ballistic); the majority over seeds, the spread as a number
  --msd      MSD(tau) of each group (mean over seeds), log-log, with the tau^1 and tau^2
             slopes for reference; --x is ignored
  --profile  the row profile of v_x across the channel, one curve per value of --x
             (profile_rows.csv, mean over seeds, each run turned to flow to +x)
  --abs      plot |KEY| (a channel flows either way: |v_bar|)
  --corr     C_v(R) and C_Q(R) of each group (correlations.csv, mean over seeds)
  --threshold  the smallest --x at which most runs of a group are ballistic (how the
             threshold activity zeta_c is detected), against the first --group, one
             curve per value of the other groups
  --where    keep only runs whose COL equals VALUE (repeatable)

Needs numpy, matplotlib and PyYAML (Debian: python3-numpy python3-matplotlib python3-yaml)."""
import argparse
import collections
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import yaml  # noqa: E402

COLOURS = {"non-motile": "#3b4cc0", "sub-ballistic": "#f4a582", "ballistic": "#b40426"}


def lookup(tree, path):
    for part in path.split("."):
        tree = tree[int(part)] if isinstance(tree, list) else tree[part]
    return tree


class Run:
    def __init__(self, folder, params):
        self.folder = folder
        self.params = params  # sweep.tsv columns, as text
        self.summary = json.load(open(os.path.join(folder, "summary.json")))
        self._pipe = None

    def value(self, col):
        if col in self.params:
            return self.params[col]
        if self._pipe is None:
            self._pipe = yaml.safe_load(open(os.path.join(self.folder, "pipeline.resolved.yaml")))
        v = lookup(self._pipe, col)
        return json.dumps(v) if isinstance(v, (list, dict)) else str(v)

    def table(self, name):
        path = os.path.join(self.folder, name)
        if not os.path.exists(path):
            return None
        rows = list(csv.DictReader(open(path)))
        return {k: np.array([float(r[k]) if r[k] != "" else np.nan for r in rows])
                for k in (rows[0] if rows else {})}


def load_runs(paths):
    runs = []
    if len(paths) == 1 and os.path.exists(os.path.join(paths[0], "sweep.tsv")):
        with open(os.path.join(paths[0], "sweep.tsv"), newline="") as f:
            entries = [(os.path.join(paths[0], "runs", r["name"]), r)
                       for r in csv.DictReader(f, delimiter="\t")]
    else:
        entries = [(p, {}) for p in paths]
    for folder, params in entries:
        try:
            runs.append(Run(folder, params))
        except (OSError, ValueError) as e:
            print("plot_sweep: skipping %s: %s" % (folder, e), file=sys.stderr)
    return runs


def number(text):
    try:
        return float(text)
    except ValueError:
        return text


def sort_key(v):
    n = number(v)
    return (0, n, "") if isinstance(n, float) else (1, 0, str(n))


def group_name(a, g):
    return ", ".join("%s = %s" % (c, v) for c, v in zip(a.group, g))


def plot_values(ax, a, runs):
    by = collections.defaultdict(lambda: collections.defaultdict(list))
    still = collections.defaultdict(lambda: collections.defaultdict(list))
    for r in runs:
        v = r.summary.get(a.y)
        if isinstance(v, (int, float)):
            v = abs(v) if a.abs else v
            key = tuple(r.value(c) for c in a.group)
            by[key][float(r.value(a.x))].append(v)
            still[key][float(r.value(a.x))].append(r.summary.get("classification") == "non-motile")
    marked = False
    for g in sorted(by, key=lambda g: [sort_key(v) for v in g]):
        xs = sorted(by[g])
        m = [np.mean(by[g][x]) for x in xs]
        e = [np.std(by[g][x], ddof=1) / np.sqrt(len(by[g][x])) if len(by[g][x]) > 1 else 0
             for x in xs]
        ax.errorbar(xs, m, yerr=e, marker="o", capsize=3, label=group_name(a, g) or None)
        # a non-motile run's beta describes a drift far below one cell: mark it
        nm = [(x, y) for x, y in zip(xs, m) if np.mean(still[g][x]) > 0.5]
        if nm and a.y == "msd_beta":
            ax.scatter(*zip(*nm), marker="x", s=50, color="k", zorder=5,
                       label=None if marked else "non-motile (MSD(T/2) < 1)")
            marked = True
    ax.set_xlabel(a.x)
    ax.set_ylabel("|%s|" % a.y if a.abs else a.y)
    if a.y == "msd_beta":
        for b in (1, 1.9, 2):
            ax.axhline(b, color="grey", lw=0.6, ls=":")
    if a.group:
        ax.legend(fontsize=7)


def plot_phase(ax, a, runs):
    if not a.group:
        raise SystemExit("plot_sweep: --phase needs --group COL for the second axis")
    cells = collections.defaultdict(list)
    for r in runs:
        cells[(float(r.value(a.x)), number(r.value(a.group[0])))].append(
            r.summary.get("classification", "?"))
    ys = sorted({y for _, y in cells}, key=sort_key)
    for (x, y), cl in cells.items():
        top = collections.Counter(cl).most_common(1)[0]
        yy = y if isinstance(y, float) else ys.index(y)
        ax.scatter([x], [yy], s=260, marker="s", color=COLOURS.get(top[0], "grey"))
        if len(cl) > 1:
            ax.annotate("%d/%d" % (top[1], len(cl)), (x, yy), ha="center", va="center",
                        fontsize=6, color="white")
    if not all(isinstance(y, float) for y in ys):
        ax.set_yticks(range(len(ys)), [str(y) for y in ys])
    for c, col in COLOURS.items():
        ax.scatter([], [], marker="s", color=col, label=c)
    ax.set_xlabel(a.x)
    ax.set_ylabel(a.group[0])
    ax.legend(fontsize=7, loc="best")


def tables_by(runs, name, col, key):
    """each run's table `name` that has rows (column `col`), grouped by key(run); none at
    all is an error (an empty figure would say nothing)"""
    by = collections.defaultdict(list)
    for r in runs:
        t = r.table(name)
        if t is not None and len(t.get(col, [])):
            by[key(r)].append(t)
    if not by:
        raise SystemExit("plot_sweep: no run has %s with a column %s (did the sweep run that "
                         "observer?)" % (name, col))
    return by


def plot_msd(ax, a, runs):
    by = tables_by(runs, "msd.csv", "tau", lambda r: tuple(r.value(c) for c in a.group))
    lo, hi = np.inf, 0
    for g in sorted(by, key=lambda g: [sort_key(v) for v in g]):
        n = min(len(t["tau"]) for t in by[g])
        tau = by[g][0]["tau"][:n]
        m = np.nanmean([t["msd"][:n] for t in by[g]], axis=0)
        ok = (tau > 0) & (m > 0)
        ax.loglog(tau[ok], m[ok], label=group_name(a, g) or None)
        if ok.any():
            lo, hi = min(lo, tau[ok][0]), max(hi, tau[ok][-1])
            ref = m[ok][0]
    if hi > 0:
        tt = np.array([lo, hi])
        ax.loglog(tt, ref * tt / lo, "k:", lw=0.8, label=r"$\propto\tau$")
        ax.loglog(tt, ref * (tt / lo) ** 2, "k--", lw=0.8, label=r"$\propto\tau^2$")
    ax.set_xlabel(r"$\tau$")
    ax.set_ylabel("MSD")
    ax.legend(fontsize=7)


def plot_corr(ax, a, runs):
    """C_v(R) (solid) and C_Q(R) (dashed) of each group, mean over seeds"""
    by = tables_by(runs, "correlations.csv", "R", lambda r: tuple(r.value(c) for c in a.group))
    for i, g in enumerate(sorted(by, key=lambda g: [sort_key(v) for v in g])):
        n = min(len(t["R"]) for t in by[g])
        R = by[g][0]["R"][:n]
        col = "C%d" % (i % 10)
        ax.plot(R, np.nanmean([t["C_v"][:n] for t in by[g]], axis=0), "-", color=col,
                label=(group_name(a, g) or "C") + ": C_v")
        ax.plot(R, np.nanmean([t["C_Q"][:n] for t in by[g]], axis=0), "--", color=col,
                label=(group_name(a, g) or "C") + ": C_Q")
    ax.axhline(0, color="grey", lw=0.6)
    ax.set_xlabel("R (cell centre distance)")
    ax.set_ylabel("correlation")
    ax.legend(fontsize=6)


def plot_threshold(ax, a, runs):
    """zeta_c: per combination of the groups, the smallest --x at which most runs are
    ballistic (classification beta > 1.9 and MSD(T/2) >= 1); plotted against the first
    group, one curve per value of the others"""
    if not a.group:
        raise SystemExit("plot_sweep: --threshold needs --group COL (the axis), e.g. forces.0.p0")
    cells = collections.defaultdict(list)
    for r in runs:
        key = tuple(r.value(c) for c in a.group)
        cells[key].append((float(r.value(a.x)), r.summary.get("classification") == "ballistic"))
    curves = collections.defaultdict(list)
    for key, pts in cells.items():
        by_x = collections.defaultdict(list)
        for x, ok in pts:
            by_x[x].append(ok)
        flowing = [x for x in sorted(by_x) if np.mean(by_x[x]) > 0.5]
        xc = flowing[0] if flowing else np.nan
        curves[key[1:]].append((number(key[0]), xc))
    for rest in sorted(curves, key=lambda g: [sort_key(v) for v in g]):
        pts = sorted(p for p in curves[rest] if isinstance(p[0], float))
        ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-",
                label=", ".join("%s = %s" % (c, v) for c, v in zip(a.group[1:], rest)) or None)
    ax.set_xlabel(a.group[0])
    ax.set_ylabel("threshold %s (smallest ballistic)" % a.x)
    if len(a.group) > 1:
        ax.legend(fontsize=7)


def plot_profile(ax, a, runs):
    by = tables_by(runs, "profile_rows.csv", "y", lambda r: float(r.value(a.x)))
    cmap = plt.get_cmap("viridis")
    xs = sorted(by)
    for i, x in enumerate(xs):
        y = by[x][0]["y"]
        # the flow picks its direction by symmetry breaking: show each run flowing to +x
        vx = np.nanmean([t["vx"] * (1 if np.nansum(t["vx"]) >= 0 else -1)
                         for t in by[x] if len(t["vx"]) == len(y)], axis=0)
        ax.plot(vx, y, "o-", ms=3, color=cmap(i / max(1, len(xs) - 1)),
                label="%s = %g" % (a.x, x))
    ax.axvline(0, color="grey", lw=0.6)
    ax.set_xlabel(r"$v_x$ (row mean; each run turned to flow to $+x$)")
    ax.set_ylabel("y")
    ax.legend(fontsize=7)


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
    ap.add_argument("--abs", action="store_true", help="plot |KEY| (v_bar: flow either way)")
    ap.add_argument("--logx", action="store_true")
    ap.add_argument("--logy", action="store_true")
    ap.add_argument("--title")
    ap.add_argument("-o", "--out", required=True)
    a = ap.parse_args()
    if not (a.msd or a.corr) and not a.x:
        ap.error("--x is required (except with --msd, --corr)")
    runs = load_runs(a.runs)
    for w in a.where:
        col, _, val = w.partition("=")
        runs = [r for r in runs if number(r.value(col)) == number(val)]
    if not runs:
        print("plot_sweep: no usable runs", file=sys.stderr)
        return 1
    fig, ax = plt.subplots(figsize=(5.5, 4))
    (plot_phase if a.phase else plot_msd if a.msd else plot_profile if a.profile
     else plot_corr if a.corr else plot_threshold if a.threshold else plot_values)(ax, a, runs)
    if a.logx and not a.msd:
        ax.set_xscale("log")
    if a.logy and not a.msd:
        ax.set_yscale("log")
    if a.title:
        ax.set_title(a.title, fontsize=9)
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)
    print("plot_sweep: %d runs -> %s" % (len(runs), a.out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
