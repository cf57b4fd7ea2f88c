#!/usr/bin/env python3
"""Figures of one vmflow run, from the CSVs its observers wrote.

usage: plot_run.py RUN_DIR [-o OUT_DIR] [--title TEXT]

Writes, for each CSV present: msd.png (log-log MSD with the a tau^beta fit), vx_map.png
(plaquette map of v_x with averaged directors), row_profile.png (v_x and |Q| across the
channel), correlations.png (C_v(R), C_Q(R)), mean_velocity.png (mean cell v_x over time).
Needs numpy and matplotlib (Debian: python3-numpy python3-matplotlib)."""
import argparse
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_csv(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return rows


def col(rows, key):
    return np.array([float(r[key]) if r[key] != "" else np.nan for r in rows])


def summary(run):
    p = os.path.join(run, "summary.json")
    return json.load(open(p)) if os.path.exists(p) else {}


def plot_msd(run, out, title, s):
    rows = read_csv(os.path.join(run, "msd.csv"))
    tau, msd, fit = col(rows, "tau"), col(rows, "msd"), col(rows, "fit")
    fig, ax = plt.subplots(figsize=(5, 4))
    ax.loglog(tau, msd, "o", ms=3, label="MSD")
    if np.isfinite(fit).any():
        lab = "fit a tau^beta, beta = %.3g, a = %.3g" % (s.get("msd_beta", np.nan) or np.nan,
                                                       s.get("msd_a", np.nan) or np.nan)
        ax.loglog(tau, fit, "-", label=lab)
    ref = tau[len(tau) // 2] if len(tau) else 1
    for beta, ls in ((1, ":"), (2, "--")):
        if len(tau) and msd[len(tau) // 2] > 0:
            ax.loglog(tau, msd[len(tau) // 2] * (tau / ref) ** beta, ls, color="grey", lw=0.8,
                      label="slope %d" % beta)
    ax.set_xlabel("tau")
    ax.set_ylabel("MSD")
    ax.set_title("%s  (%s)" % (title, s.get("classification", "?")))
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "msd.png"), dpi=120)
    plt.close(fig)


def plot_map(run, out, title):
    rows = read_csv(os.path.join(run, "profile_grid.csv"))
    ix, iy = col(rows, "ix").astype(int), col(rows, "iy").astype(int)
    nx, ny = ix.max() + 1, iy.max() + 1
    vx = np.full((ny, nx), np.nan)
    qxx, qxy = np.full((ny, nx), np.nan), np.full((ny, nx), np.nan)
    vx[iy, ix] = col(rows, "vx")
    qxx[iy, ix], qxy[iy, ix] = col(rows, "Qxx"), col(rows, "Qxy")
    x, y = col(rows, "x"), col(rows, "y")
    lx, ly = x.max() + x.min(), y.max() + y.min()
    fig, ax = plt.subplots(figsize=(max(6, 12 * lx / max(lx, ly)), 1.2 + 10 * ly / max(lx, ly)))
    vmax = np.nanmax(np.abs(vx)) if np.isfinite(vx).any() else 1
    im = ax.imshow(vx, origin="lower", extent=(0, lx, 0, ly), cmap="coolwarm", vmin=-vmax,
                   vmax=vmax, aspect="equal")
    q = np.hypot(qxx, qxy)
    th = 0.5 * np.arctan2(qxy, qxx)
    scale = 0.45 * (lx / nx) / (np.nanmax(q) if np.isfinite(q).any() and np.nanmax(q) > 0 else 1)
    X, Y = np.meshgrid((np.arange(nx) + 0.5) * lx / nx, (np.arange(ny) + 0.5) * ly / ny)
    U, V = scale * q * np.cos(th), scale * q * np.sin(th)
    ax.quiver(X, Y, U, V, color="k", headwidth=0, headlength=0, headaxislength=0,
              pivot="middle", angles="xy", scale_units="xy", scale=1, width=0.002)
    fig.colorbar(im, ax=ax, label="v_x", shrink=0.8)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_title(title + ": v_x averaged over the window, directors")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "vx_map.png"), dpi=120)
    plt.close(fig)


def plot_rows(run, out, title):
    rows = read_csv(os.path.join(run, "profile_rows.csv"))
    y, vx, q = col(rows, "y"), col(rows, "vx"), col(rows, "Q")
    fig, ax = plt.subplots(1, 2, figsize=(8, 3.5))
    ax[0].plot(vx, y, "o-")
    ax[0].axvline(0, color="grey", lw=0.5)
    ax[0].set_xlabel("v_x")
    ax[0].set_ylabel("y")
    ax[1].plot(q, y, "s-", color="C3")
    ax[1].set_xlabel("|<Q>|")
    fig.suptitle(title + ": row profiles")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "row_profile.png"), dpi=120)
    plt.close(fig)


def plot_corr(run, out, title):
    rows = read_csv(os.path.join(run, "correlations.csv"))
    r, cv, cq = col(rows, "R"), col(rows, "C_v"), col(rows, "C_Q")
    fig, ax = plt.subplots(figsize=(5, 3.5))
    ax.plot(r, cv, "o-", ms=3, label="C_v(R)")
    ax.plot(r, cq, "s-", ms=3, label="C_Q(R)")
    ax.axhline(0, color="grey", lw=0.5)
    ax.set_xlabel("R")
    ax.legend()
    ax.set_title(title)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "correlations.png"), dpi=120)
    plt.close(fig)


def plot_mean_velocity(run, out, title):
    rows = read_csv(os.path.join(run, "mean_velocity.csv"))
    t, vx = col(rows, "time"), col(rows, "vx_cells")
    fig, ax = plt.subplots(figsize=(6, 3))
    ax.plot(t, vx, lw=1)
    ax.axhline(0, color="grey", lw=0.5)
    ax.set_xlabel("t")
    ax.set_ylabel("<v_x> of non-wall cells")
    ax.set_title(title)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "mean_velocity.png"), dpi=120)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("run")
    ap.add_argument("-o", "--out")
    ap.add_argument("--title")
    a = ap.parse_args()
    out = a.out or a.run
    os.makedirs(out, exist_ok=True)
    title = a.title or os.path.basename(os.path.normpath(a.run))
    s = summary(a.run)
    made = []
    for name, fn in (("msd.csv", lambda: plot_msd(a.run, out, title, s)),
                     ("profile_grid.csv", lambda: plot_map(a.run, out, title)),
                     ("profile_rows.csv", lambda: plot_rows(a.run, out, title)),
                     ("correlations.csv", lambda: plot_corr(a.run, out, title)),
                     ("mean_velocity.csv", lambda: plot_mean_velocity(a.run, out, title))):
        if os.path.exists(os.path.join(a.run, name)):
            fn()
            made.append(name.split(".")[0])
    if not made:
        print("plot_run: no observer CSVs in %s" % a.run, file=sys.stderr)
        return 1
    print("plot_run: wrote %s figures to %s" % (", ".join(made), out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
