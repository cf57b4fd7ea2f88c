#!/usr/bin/env python3
"""The figures of docs/stochastic.md, from the tests' measurements and the example configs.

usage: plot_stochastic.py BUILD_DIR SOURCE_DIR OUT_DIR

Runs BUILD_DIR/tests/test_noise and test_voronoi (which print what they measure) and the
configs thermal_tissue, motile_tissue, voronoi_tissue and voronoi_channel (two shape
indices each for the first two, three relax counts for the third), then writes into
OUT_DIR:
  noise_tests.png     weak order, free diffusion, equipartition, active Brownian MSD
  tissues_msd.png     cell MSD of the thermal and the motile tissue, solid and fluid
  voronoi.png         random starts at relax 0, 5 and 40, and the share of hexagons
  voronoi_channel.png the study's channel from a random start (voronoi_channel.yaml),
                      at t = 0 and t = 100
Needs numpy and matplotlib (Debian: python3-numpy python3-matplotlib)."""
import csv
import os
import re
import subprocess
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

B, S, OUT = sys.argv[1:4]
os.makedirs(OUT, exist_ok=True)
ENV = dict(os.environ, VMFLOW_SOURCE_DIR=S, VMFLOW_BUILD_DIR=B)
COL = {"euler": "#1b9e77", "heun": "#d95f02", "rk4": "#7570b3",
       "substrate": "#1b9e77", "internal": "#d95f02", "mixed": "#7570b3"}


def test_output(name):
    r = subprocess.run([os.path.join(B, "tests", name)], env=ENV, capture_output=True,
                       text=True, check=True)
    return r.stdout


def num(s):
    return float(s)


noise = test_output("test_noise")
vor = test_output("test_voronoi")

weak = {}
for m in re.finditer(r"weak order (\w+): h = ([\d.e-]+): stationary variance ratio ([\d.]+), "
                     r"E x\(2\)\^2 ratio ([\d.]+)", noise):
    weak.setdefault(m[1], []).append((num(m[2]), num(m[3]), num(m[4])))
diff = [(m[1], m[2] is not None, num(m[3]), num(m[4]))
        for m in re.finditer(r"free diffusion (\w+)( \(channel\))?: MSD ([\d.e-]+) \+- "
                             r"([\d.e-]+)", noise)]
equi = [(m[1], num(m[2]), num(m[3]))
        for m in re.finditer(r"equipartition (\w+) .*?\(ratio ([\d.]+) \+- ([\d.]+)\)", noise)]
abp = [(num(m[1]), num(m[2]), num(m[3]), num(m[4]))
       for m in re.finditer(r"active brownian: t = ([\d.]+): MSD ([\d.e-]+) \+- ([\d.e-]+), "
                            r"formula ([\d.e-]+)", noise)]
hexa = [(int(m[1]), num(m[2]))
        for m in re.finditer(r"relax (\d+): ([\d.]+) of the cells are hexagons", vor)]

fig, ax = plt.subplots(1, 4, figsize=(17, 4))
for name, rows in weak.items():
    h = np.array([r[0] for r in rows])
    e = np.abs(np.array([r[1] for r in rows]) - 1)
    ax[0].loglog(h, e, "o-", color=COL[name], label=name)
hh = np.array([0.05, 0.4])
ax[0].loglog(hh, 0.5 * hh, "k:", lw=1, label="slope 1")
ax[0].loglog(hh, 0.3 * hh ** 2, "k--", lw=1, label="slope 2")
ax[0].set(xlabel="lambda dt", ylabel="|stationary variance / exact - 1|",
          title="weak error, Ornstein-Uhlenbeck")
ax[0].legend(fontsize=8)
want = 4 * 0.005 * 2 / 2
for k, (name, ch, msd, err) in enumerate(diff):
    ax[1].errorbar(k, msd / want, yerr=err / want, fmt="s" if ch else "o", color=COL[name],
                   label=name + (" (channel)" if ch else ""))
ax[1].axhline(1, color="k", lw=1)
ax[1].set(xticks=[], ylabel="MSD / (4 T t / xi)", title="free diffusion, substrate")
ax[1].legend(fontsize=7)
for k, (name, ratio, err) in enumerate(equi):
    ax[2].errorbar(k, ratio, yerr=err, fmt="o", color=COL[name], capsize=4)
ax[2].axhline(1, color="k", lw=1)
ax[2].set(xticks=range(len(equi)), xticklabels=[e[0] for e in equi],
          ylabel="<E - E_min> / (n T / 2)", title="equipartition, 62 harmonic modes")
t = np.array([a[0] for a in abp])
ax[3].errorbar(t, [a[1] for a in abp], yerr=[a[2] for a in abp], fmt="o", label="400 cells")
tt = np.linspace(0.3, 9, 100)
v0, dr = 0.5, 0.5
ax[3].loglog(tt, 2 * v0 ** 2 / dr ** 2 * (dr * tt - 1 + np.exp(-dr * tt)), "k-",
             label="active Brownian")
ax[3].set(xscale="log", yscale="log", xlabel="t", ylabel="cell centre MSD",
          title="self_propulsion, isolated cells")
ax[3].legend(fontsize=8)
fig.tight_layout()
fig.savefig(os.path.join(OUT, "noise_tests.png"), dpi=90)

tmp = tempfile.mkdtemp()


def run(cfg, out, *sets):
    args = [os.path.join(B, "vmflow"), "run", os.path.join(S, "configs", cfg), "-o",
            os.path.join(tmp, out), "-q"]
    for s in sets:
        args += ["--set", s]
    subprocess.run(args, check=True, capture_output=True)
    return os.path.join(tmp, out)


def msd(d):
    rows = list(csv.DictReader(open(os.path.join(d, "msd.csv"))))
    return np.array([num(r["tau"]) for r in rows]), np.array([num(r["msd"]) for r in rows])


fig, ax = plt.subplots(1, 2, figsize=(10, 4))
for k, (cfg, p0s, what) in enumerate([("thermal_tissue.yaml", ("3.7", "3.9"), "brownian, T = 0.01"),
                                        ("motile_tissue.yaml", ("3.6", "4.0"),
                                         "self_propulsion, v0 = 0.1, Dr = 1")]):
    for p0 in p0s:
        d = run(cfg, cfg[:-5] + p0, "forces.0.p0=" + p0,
                "observers=[{plugin: msd, interval: 1, window: measure}]")
        tau, m = msd(d)
        ax[k].loglog(tau, m, label="p0 = " + p0)
    ax[k].loglog([1, 100], [2e-3, 2e-1], "k:", lw=1, label="slope 1")
    ax[k].set(xlabel="tau", ylabel="cell MSD", title=what)
    ax[k].legend(fontsize=8)
fig.tight_layout()
fig.savefig(os.path.join(OUT, "tissues_msd.png"), dpi=90)

fig, ax = plt.subplots(1, 4, figsize=(17, 4.2))
for k, K in enumerate((0, 5, 40)):
    d = run("voronoi_tissue.yaml", "vor%d" % K, "tissue.relax=%d" % K, "stages.0.until=0.01",
            "integrator.dt=0.01", "observers=[{plugin: render, every: 1, colour_by: perimeter, "
            "width: 600, directors: false, title: 'relax %d', vmin: 3.5, vmax: 4.5}]" % K)
    ax[k].imshow(mpimg.imread(os.path.join(d, "frames", "frame_000000.png")))
    ax[k].axis("off")
ax[3].plot([h[0] for h in hexa], [h[1] for h in hexa], "o-")
ax[3].set(xscale="symlog", xlabel="Lloyd iterations (relax)", ylabel="share of hexagons",
          title="16 x 14 cells, 6 seeds")
fig.tight_layout()
fig.savefig(os.path.join(OUT, "voronoi.png"), dpi=90)

fig, ax = plt.subplots(2, 1, figsize=(10, 5.6))
d = run("voronoi_channel.yaml", "vorch", "stages.0.until=50", "stages.1.until=100",
        "observers=[{plugin: render, interval: 100, colour_by: perimeter, vmin: 3.5, "
        "vmax: 4.5, width: 900, "
        "title: 'voronoi_channel.yaml'}]")
for k, f in enumerate(("frame_000000.png", "frame_000001.png")):
    ax[k].imshow(mpimg.imread(os.path.join(d, "frames", f)))
    ax[k].axis("off")
fig.tight_layout()
fig.savefig(os.path.join(OUT, "voronoi_channel.png"), dpi=90)
print("wrote", OUT)
