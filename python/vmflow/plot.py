"""Figures: a state, a run's measured curves, a sweep's summary values and phase diagram.

Every function draws into a matplotlib Axes (a new figure when ax is None) and returns the
Axes; run_figures() and the sweep functions back tools/plot_run.py and
tools/plot_sweep.py. A table with no rows, or no values in the columns a figure shows,
raises vmflow.Error instead of drawing an empty figure. Lengths are in cell lengths
(sqrt A0, the unit of the model), times in the model's time unit, velocities in both."""
import collections
import os
import sys

import numpy as np

from . import analysis
from .errors import Error
from .run import Run, Sweep, _number
from .state import State

LENGTH = r"(cell lengths $\sqrt{A_0}$)"
VELOCITY = r"($\sqrt{A_0}$ per unit time)"
# the unit of each colour field, for colour bars
UNITS = {"vx": VELOCITY, "vy": VELOCITY, "speed": VELOCITY, "area": r"($A_0$)",
         "perimeter": r"($\sqrt{A_0}$)"}
CLASS_COLOURS = {"non-motile": "#3b4cc0", "sub-ballistic": "#f4a582", "ballistic": "#b40426"}

# readable names of pipeline keys and summary values, for axes
NAMES = {
    "forces.1.zeta": r"activity $\zeta$", "zeta": r"activity $\zeta$",
    "forces.0.p0": r"shape index $p_0$", "p0": r"shape index $p_0$",
    "dissipation.xi": r"substrate friction $\xi$", "xi": r"substrate friction $\xi$",
    "dissipation.eta": r"internal dissipation $\eta$",
    "tissue.cells.0": r"length $N_x$ (cells)", "tissue.cells.1": r"width $N_y$ (rows)",
    "msd_beta": r"MSD exponent $\beta$", "msd_a": "MSD prefactor a",
    "msd_at_half_window": r"MSD($t_2/2$)", "v_bar": r"mean velocity $\bar v$",
    "cos_theta_abs": r"$|\langle\cos\theta\rangle|$",
    "theta_folded": r"$\langle\tilde\theta\rangle$ (rad)", "t1_count": "T1 transitions",
    "seed": "seed", "vx": r"$v_x$", "vy": r"$v_y$", "speed": "speed |v|", "area": "area",
    "perimeter": "perimeter", "Q": r"$|Q|$", "type": "cell type",
}


def name(key):
    """A readable axis name for a pipeline key or summary value (the key itself when
    there is none)."""
    return NAMES.get(key, key)


def _plt():
    import matplotlib
    if matplotlib.get_backend().lower() not in ("agg", "module://matplotlib_inline.backend_inline") \
            and not os.environ.get("DISPLAY"):
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _axes(ax, size=(6, 4)):
    if ax is not None:
        return ax
    return _plt().subplots(figsize=size)[1]


def _nonempty(df, what, cols=()):
    if df is None or len(df) == 0:
        raise Error("%s is empty: nothing to plot (did the run reach the observer's window? "
                    "a run stopped by --max-steps may end before it)" % what)
    for c in cols:
        if c not in df or not np.isfinite(np.asarray(df[c], float)).any():
            raise Error("%s has no values in column %s: nothing to plot (the observer "
                        "never sampled: did the run end before its window?)" % (what, c))
    return df


def _table(run, tname, cols=()):
    r = run if isinstance(run, Run) else Run(run)
    return _nonempty(r.table(tname), "%s/%s.csv" % (r.folder, tname), cols)


def _log_ticks(ax):
    """labelled ticks at 1, 2 and 5 times powers of ten on a log axis that spans less than
    two decades (matplotlib labels only the powers of ten: a short MSD gets one tick)"""
    from matplotlib import ticker
    for axis, (lo, hi) in ((ax.xaxis, ax.get_xlim()), (ax.yaxis, ax.get_ylim())):
        if axis.get_scale() == "log" and lo > 0 and hi / lo < 100:
            axis.set_major_locator(ticker.LogLocator(base=10, subs=(1, 2, 5)))
            axis.set_major_formatter(ticker.FuncFormatter(lambda v, _: "%g" % v))
            axis.set_minor_formatter(ticker.NullFormatter())


def scene_title(run):
    """What was run, in a few words: "channel_internal: 48 x 14 channel, internal
    dissipation (eta = 1, xi = 1e-05), zeta = 0.1"."""
    r = run if isinstance(run, Run) else Run(run)
    try:
        p = r.pipeline
    except Error:
        return os.path.basename(os.path.normpath(r.folder))
    words = []
    try:
        src = r.summary.get("pipeline", "")
    except Error:
        src = ""
    label = os.path.splitext(os.path.basename(src))[0] if src else \
        os.path.basename(os.path.normpath(r.folder))
    tissue, bnd = p.get("tissue", {}), p.get("boundary", {}).get("plugin", "")
    if isinstance(tissue.get("cells"), list):
        words.append("%d x %d %s" % (tissue["cells"][0], tissue["cells"][1],
                                      "channel" if bnd == "channel" else bnd + " tissue"))
    dis = p.get("dissipation", {})
    if dis:
        par = ", ".join("%s = %s" % (k, _g(dis[k])) for k in ("eta", "xi") if k in dis)
        words.append("%s dissipation%s" % (dis.get("plugin", "?"), " (%s)" % par if par else ""))
    for f in p.get("forces", []):
        if f.get("plugin") == "active_nematic" and "zeta" in f:
            z = f["zeta"]
            words.append("zeta = %s" % (", ".join(_g(v) for v in z) if isinstance(z, list)
                                         else _g(z)))
    return label + (": " + ", ".join(words) if words else "")


def _g(v):
    """%g of a number; PyYAML reads 1e-05 (no dot) as text"""
    try:
        return "%g" % float(v)
    except (TypeError, ValueError):
        return str(v)


# ---- a state ----
def _field(s, by):
    if by in ("vx", "vy", "speed"):
        v = s.cell_velocities()
        if v is None:
            raise Error("colour_by=%s: this state has no velocities (colour by area, Q or "
                        "type, or take it from vmflow eval / a Simulation)" % by)
        return v[:, 0] if by == "vx" else v[:, 1] if by == "vy" else np.hypot(v[:, 0], v[:, 1])
    if by == "area":
        return s.areas()
    if by == "perimeter":
        return np.array([np.sum(np.hypot(*(np.roll(p, -1, 0) - p).T)) for p in s.polygons()])
    if by == "Q":
        q = s.shape_tensors()
        return np.hypot(q[:, 0], q[:, 1])
    if by == "type":
        return s.cell_type.astype(float)
    raise Error("colour_by=%r: choose vx, vy, speed, area, perimeter, Q or type" % by)


def run_colour_range(states, colour_by="vx", percentile=98.0):
    """One colour range for several states (a run's, or panels side by side): fitted to
    all their values together, so that equal colours mean equal values in every panel.
    Pass it as state(..., vmin=lo, vmax=hi)."""
    vals = [_field(s if isinstance(s, State) else State.load(s), colour_by) for s in states]
    if not vals:
        raise Error("run_colour_range: no states")
    return colour_range(np.concatenate(vals), colour_by in ("vx", "vy"), percentile)


def colour_range(values, symmetric, percentile=98.0):
    """A range that fits the values shown: symmetric about 0 at the given percentile of
    |value| (velocities), else the (100 - p)th to pth percentiles; never empty."""
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    if not len(v):
        return (-1.0, 1.0) if symmetric else (0.0, 1.0)
    if symmetric:
        a = float(np.percentile(np.abs(v), percentile))
        a = a if a > 0 else float(np.abs(v).max()) or 1e-3
        return -a, a
    lo, hi = (float(np.percentile(v, q)) for q in (100 - percentile, percentile))
    return (lo, hi) if hi > lo else (lo - 0.5, lo + 0.5)


def state(s, ax=None, colour_by="vx", directors=True, vmin=None, vmax=None, cmap=None,
          title=None, colorbar=True, director_scale=3.0):
    """Cells as polygons coloured by a field (vx, vy, speed, area, perimeter, Q, type),
    red director bars of length director_scale |Q| along each cell's long axis, wall
    cells shaded, a colour bar, axes in cell lengths. The colour range fits this state
    (colour_range) unless vmin / vmax fix it. s: a State or a JSON state file."""
    from matplotlib.collections import LineCollection, PolyCollection
    if not isinstance(s, State):
        s = State.load(s)
    box = s.box
    ax = _axes(ax, (min(12, 2 + 8 * box["lx"] / max(box["lx"], box["ly"])),
                    1.5 + 8 * box["ly"] / max(box["lx"], box["ly"]) * 0.8))
    val = _field(s, colour_by)
    sym = colour_by in ("vx", "vy")
    lo, hi = colour_range(val, sym)
    lo = lo if vmin is None else vmin
    hi = hi if vmax is None else vmax
    if not hi > lo:
        raise Error("vmax (%g) must exceed vmin (%g)" % (hi, lo))
    cmap = cmap or ("coolwarm" if sym else "tab10" if colour_by == "type" else "viridis")
    polys, vals, walls, segs = [], [], [], []
    wall = s.wall_cells()
    q = s.shape_tensors() if directors else None
    L = (box["lx"], box["ly"])
    for k, p in enumerate(s.polygons()):
        c = p.mean(axis=0)
        # a cell across a periodic edge: draw it where its centre is, and its image
        shifts = [(0.0, 0.0)]
        for d in range(2):
            if box["periodic_x" if d == 0 else "periodic_y"]:
                if p[:, d].min() < 0:
                    shifts.append((L[0], 0.0) if d == 0 else (0.0, L[1]))
                if p[:, d].max() > L[d]:
                    shifts.append((-L[0], 0.0) if d == 0 else (0.0, -L[1]))
        for sx, sy in shifts:
            polys.append(p + (sx, sy))
            vals.append(val[k])
            walls.append(wall[k])
            if directors:
                mag, th = np.hypot(*q[k]), 0.5 * np.arctan2(q[k, 1], q[k, 0])
                h = 0.5 * director_scale * mag * np.array([np.cos(th), np.sin(th)])
                segs.append([c + (sx, sy) - h, c + (sx, sy) + h])
    pc = PolyCollection(polys, array=np.asarray(vals), cmap=cmap, edgecolors="0.15",
                        linewidths=np.where(walls, 1.2, 0.4))
    pc.set_clim(lo, hi)
    ax.add_collection(pc)
    if any(walls):
        ax.add_collection(PolyCollection([p for p, w in zip(polys, walls) if w],
                                         facecolors=(0.2, 0.2, 0.2, 0.35), edgecolors="none"))
    if directors and segs:
        ax.add_collection(LineCollection(segs, colors="#d00", linewidths=1.2))
    ax.set_xlim(0, box["lx"])
    ax.set_ylim(0, box["ly"])
    ax.set_aspect("equal")
    ax.set_xlabel("x " + LENGTH)
    ax.set_ylabel("y")
    if colorbar:
        ax.figure.colorbar(pc, ax=ax, label=(name(colour_by) + " " + UNITS.get(colour_by, "")).strip(),
                           shrink=0.8, pad=0.01,
                           extend="both" if vmin is None and vmax is None else "neither")
    _set_title(ax, title if title is not None else "t = %g" % s.time, 9)
    return ax


# ---- one run's curves ----
def msd(run, ax=None, title=None):
    """MSD(tau) log-log with the a tau^beta fit and the slopes 1 and 2 for reference."""
    r = run if isinstance(run, Run) else Run(run)
    t = _table(r, "msd")
    tau, m = t["tau"].to_numpy(float), t["msd"].to_numpy(float)
    ok = (tau > 0) & (m > 0)
    if not ok.any():
        raise Error("%s/msd.csv: no positive MSD values (an arrested tissue): nothing to draw "
                    "on log axes" % r.folder)
    ax = _axes(ax, (5, 4))
    try:
        s = r.summary
    except Error:
        s = {}
    ax.loglog(tau[ok], m[ok], "o", ms=3, label="MSD")
    fit = t["fit"].to_numpy(float) if "fit" in t else np.full(len(t), np.nan)
    if np.isfinite(fit).any():
        ax.loglog(tau, fit, "-", label=r"fit $a\tau^\beta$: $\beta$ = %.3g, a = %.3g"
                  % (_num(s.get("msd_beta")), _num(s.get("msd_a"))))
    mid = np.flatnonzero(ok)[len(np.flatnonzero(ok)) // 2]
    for beta, ls in ((1, ":"), (2, "--")):
        ax.loglog(tau[ok], m[mid] * (tau[ok] / tau[mid]) ** beta, ls, color="grey", lw=0.8,
                  label=r"$\propto\tau^{%d}$" % beta)
    ax.set_xlabel(r"lag $\tau$ (model time)")
    ax.set_ylabel(r"MSD $\langle|\Delta r_c|^2\rangle$ ($A_0$)")
    _log_ticks(ax)
    _set_title(ax, (title or scene_title(r)) + "\n(%s)" % s.get("classification", "?"))
    ax.legend(fontsize=7)
    return ax


def _set_title(ax, text, fontsize=8):
    """a title wrapped to the width of its axes (scene titles are long)"""
    import textwrap
    width = max(30, int(ax.figure.get_figwidth() * ax.get_position().width * 110 / fontsize))
    ax.set_title("\n".join(textwrap.fill(line, width) for line in text.split("\n")),
                 fontsize=fontsize)


def _num(v):
    return np.nan if v is None else float(v)


def vx_map(run, ax=None, title=None):
    """The plaquette map of v_x averaged over the window, with averaged directors."""
    r = run if isinstance(run, Run) else Run(run)
    t = _table(r, "profile_grid", ("vx",))
    ix, iy = t["ix"].to_numpy(int), t["iy"].to_numpy(int)
    nx, ny = ix.max() + 1, iy.max() + 1
    grid = {k: np.full((ny, nx), np.nan) for k in ("vx", "Qxx", "Qxy")}
    for k in grid:
        grid[k][iy, ix] = t[k].to_numpy(float)
    x, y = t["x"].to_numpy(float), t["y"].to_numpy(float)
    lx, ly = x.max() + x.min(), y.max() + y.min()
    ax = _axes(ax, (max(6, 12 * lx / max(lx, ly)), 1.4 + 10 * ly / max(lx, ly)))
    vx = grid["vx"]
    vmax = float(np.nanmax(np.abs(vx))) if np.isfinite(vx).any() else 1.0
    im = ax.imshow(vx, origin="lower", extent=(0, lx, 0, ly), cmap="coolwarm",
                   vmin=-(vmax or 1), vmax=vmax or 1, aspect="equal")
    q = np.hypot(grid["Qxx"], grid["Qxy"])
    th = 0.5 * np.arctan2(grid["Qxy"], grid["Qxx"])
    qmax = np.nanmax(q) if np.isfinite(q).any() else 0
    scale = 0.45 * (lx / nx) / (qmax if qmax > 0 else 1)
    X, Y = np.meshgrid((np.arange(nx) + 0.5) * lx / nx, (np.arange(ny) + 0.5) * ly / ny)
    ax.quiver(X, Y, scale * q * np.cos(th), scale * q * np.sin(th), color="k", headwidth=0,
              headlength=0, headaxislength=0, pivot="middle", angles="xy", scale_units="xy",
              scale=1, width=0.002)
    ax.figure.colorbar(im, ax=ax, label=r"$v_x$ " + VELOCITY, shrink=0.8)
    ax.set_xlabel("x " + LENGTH)
    ax.set_ylabel("y")
    _set_title(ax, (title or scene_title(r)) + "\n" + r"$v_x$ averaged over the window, directors")
    return ax


def profile(run, axes=None, title=None):
    """Row profiles across the channel: v_x and |<Q>| against y (two Axes)."""
    r = run if isinstance(run, Run) else Run(run)
    t = _table(r, "profile_rows", ("vx",))
    if axes is None:
        fig, axes = _plt().subplots(1, 2, figsize=(8, 3.5))
    a0, a1 = axes
    y = t["y"].to_numpy(float)
    a0.plot(t["vx"].to_numpy(float), y, "o-")
    a0.axvline(0, color="grey", lw=0.5)
    a0.set_xlabel(r"$v_x$ (row mean) " + VELOCITY)
    a0.set_ylabel("y " + LENGTH)
    a1.plot(t["Q"].to_numpy(float), y, "s-", color="C3")
    a1.set_xlabel(r"$|\langle Q\rangle|$")
    a0.figure.suptitle((title or scene_title(r)) + ": row profiles", fontsize=8)
    return axes


def correlations(run, ax=None, title=None):
    """C_v(R) and C_Q(R) (docs/model.md, "Measurements")."""
    r = run if isinstance(run, Run) else Run(run)
    t = _table(r, "correlations", ("C_v",))
    ax = _axes(ax, (5, 3.5))
    ax.plot(t["R"], t["C_v"], "o-", ms=3, label=r"$C_v(R)$ velocity")
    ax.plot(t["R"], t["C_Q"], "s-", ms=3, label=r"$C_Q(R)$ shape")
    ax.axhline(0, color="grey", lw=0.5)
    ax.set_xlabel("R, cell centre distance " + LENGTH)
    ax.set_ylabel(r"correlation $C(R)$ ($C(0) = 1$)")
    ax.legend(fontsize=7)
    _set_title(ax, title or scene_title(r))
    return ax


def mean_velocity(run, ax=None, title=None):
    """The mean v_x of the non-wall cells over time."""
    r = run if isinstance(run, Run) else Run(run)
    t = _table(r, "mean_velocity", ("vx_cells",))
    ax = _axes(ax, (6, 3))
    ax.plot(t["time"], t["vx_cells"], lw=1)
    ax.axhline(0, color="grey", lw=0.5)
    ax.set_xlabel("t (model time)")
    ax.set_ylabel(r"$\langle v_x\rangle$ of non-wall cells " + VELOCITY)
    _set_title(ax, title or scene_title(r))
    return ax


def run_figures(run, out=None, title=None, dpi=120, skipped=None):
    """Every figure one run's tables allow, as PNGs in out (default: DIR/plots, so that
    the run's own snapshot_final.png and frames stay as the run wrote them). A figure
    with nothing to show (a table without rows, or without values: an observer whose
    window the run never reached) is not written; its file name and the reason are
    appended to skipped, a list, when given. Returns the paths written; raises Error,
    with every reason, when nothing could be drawn."""
    plt = _plt()
    r = run if isinstance(run, Run) else Run(run)
    out = out or os.path.join(r.folder, "plots")
    have = set(r.tables())
    written, why = [], []
    figs = (("msd", "msd", msd), ("profile_grid", "vx_map", vx_map),
            ("profile_rows", "row_profile", profile), ("correlations", "correlations", correlations),
            ("mean_velocity", "mean_velocity", mean_velocity))

    def save(fig, fname):
        os.makedirs(out, exist_ok=True)
        fig.tight_layout()
        path = os.path.join(out, fname + ".png")
        fig.savefig(path, dpi=dpi)
        written.append(path)

    for tname, fname, fn in figs:
        if tname not in have:
            continue
        try:
            res = fn(r, None, title)
        except Error as e:
            why.append((fname + ".png", str(e)))
            plt.close("all")
            continue
        fig = (res[0] if isinstance(res, (list, tuple, np.ndarray)) else res).figure
        save(fig, fname)
        plt.close(fig)
    if os.path.exists(os.path.join(r.folder, "state_final.json")):
        s = r.final
        ax = state(s, colour_by="vx" if s.velocity is not None else "area",
                   title="%s\nfinal state, t = %g" % (title or scene_title(r), s.time))
        save(ax.figure, "snapshot_final")
        plt.close(ax.figure)
    if skipped is not None:
        skipped.extend(why)
    if not written:
        raise Error("%s: nothing to plot: %s" % (r.folder, "; ".join(
            "%s: %s" % w for w in why) or "no observer tables and no final state"))
    return written


# ---- across runs (a sweep, or run folders side by side) ----
class _SweepRun(Run):
    """A run of a sweep: its sweep.tsv columns first, then its resolved pipeline."""

    def __init__(self, folder, params):
        super().__init__(folder)
        self.params = params
        _ = self.summary  # a run without summary.json is not usable here

    def col(self, key):
        if key in self.params:
            return self.params[key]
        try:
            v = self.value(key)
        except Error as e:   # a column the user named (--x, --group, --where) that is nowhere
            raise Error("%s: no column %s: %s%s" % (
                self.folder, key, "not in sweep.tsv (%s), and " % ", ".join(self.params)
                if self.params else "", e)) from None
        import json
        return json.dumps(v) if isinstance(v, (list, dict)) else str(v)

    def arrays(self, tname):
        if tname not in self.tables():
            return None
        t = self.table(tname)
        return {k: t[k].to_numpy(float) for k in t.columns}


def sweep_runs(paths, where=(), warn=None):
    """The usable runs of a sweep folder (one path with sweep.tsv) or of run folders;
    where: ("COL=VALUE", ...) filters. Runs that cannot be read are skipped, and so are
    runs that did not finish (a summary.json whose status is "failed", the watchdog's stop
    at a defect, or "interrupted": their values are not the protocol's measurements),
    each named through warn(text)."""
    paths = list(paths)
    if len(paths) == 1 and os.path.exists(os.path.join(paths[0], "sweep.tsv")):
        sw = Sweep(paths[0])
        entries = [(sw.folder_of(r), r) for r in sw.rows()]
    else:
        entries = [(p, {}) for p in paths]
    runs = []
    for folder, params in entries:
        try:
            r = _SweepRun(folder, params)
        except (Error, OSError, ValueError) as e:
            if warn:
                warn("skipping %s: %s" % (folder, e))
            continue
        st = r.summary.get("status")
        if st != "finished":
            if warn:
                log = os.path.join(folder, "vmflow.log")
                warn("leaving out %s: it did not finish (status %s%s)" % (
                    folder, st, ": %s says why" % log if os.path.isfile(log) else ""))
            continue
        runs.append(r)
    for w in where:
        key, _, val = w.partition("=")
        runs = [r for r in runs if _number(r.col(key)) == _number(val)]
    return runs


def print_table(head, rows, notes=()):
    """A table of the study's table tools (tools/*_table.py) as Markdown on stdout: the
    header row and its rule, one line per row (a list of cells, as text), then the notes
    under it as a list, after a blank line, when there are any."""
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for cells in rows:
        print("| " + " | ".join(cells) + " |")
    if notes:
        print()
        for n in notes:
            print("- " + n)


def tool_main(main, tool):
    """Run a tool's main() and exit with its code; a vmflow.Error it raises (a column
    that is nowhere, a run given twice) exits 1 with "TOOL: error: ..." on stderr."""
    try:
        sys.exit(main())
    except Error as e:
        sys.exit("%s: error: %s" % (tool, e))


def _x(run, key):
    """run's value of key as a finite number for an axis, or vmflow.Error naming the run,
    the key and the value (a text column such as start, or NaN, has no place on an axis)"""
    v = run.col(key)
    try:
        x = float(v)
    except (TypeError, ValueError):
        raise Error("%s: %s = %r: expected a number (for an axis or a threshold's x)"
                    % (run.folder, key, v)) from None
    if x != x or x in (float("inf"), float("-inf")):
        raise Error("%s: %s = %r: expected a finite number" % (run.folder, key, v))
    return x


def classified(runs, warn=None):
    """the runs that have one of the study's classes (vmflow.analysis.CLASSES); each other
    run (summary.json's "undetermined", or no classification: no msd observer) is named
    through warn and left out, for it measured nothing and a threshold must not count it
    as "not ballistic"."""
    kept = []
    for r in runs:
        c = r.summary.get("classification")
        if c in analysis.CLASSES:
            kept.append(r)
        elif warn:
            warn("leaving out %s: its classification is %s, none of %s: it counts for no "
                 "threshold" % (r.folder, "missing" if c is None else repr(c), ", ".join(analysis.CLASSES)))
    return kept


def _sort_key(v):
    """numbers first, in order, then any other text in order"""
    n = _number(v)
    number = isinstance(n, (int, float)) and not isinstance(n, bool)
    return (0, n, "") if number else (1, 0, str(n))


def _group_name(group, g):
    return ", ".join("%s = %s" % (name(c), v) for c, v in zip(group, g))


def _groups(d):
    return sorted(d, key=lambda g: [_sort_key(v) for v in (g if isinstance(g, tuple) else (g,))])


def sweep_values(runs, x, y="msd_beta", group=(), ax=None, absolute=False, warn=None):
    """Summary value y against parameter x, one curve per combination of the group
    columns: mean and standard error over the runs that share them (seeds). A run without
    a number for y (null, with the summary's reason, or absent) is left out and named
    through warn(text); a point of one run has no error bar (no standard error), and
    warn says which points those are."""
    ax = _axes(ax, (5.5, 4))
    by = collections.defaultdict(lambda: collections.defaultdict(list))
    still = collections.defaultdict(lambda: collections.defaultdict(list))
    for r in runs:
        v = r.summary.get(y)
        if not isinstance(v, (int, float)) or isinstance(v, bool) or v != v:
            if warn:
                why = r.summary.get(y + "_reason")
                if y not in r.summary:
                    what = "not in its summary"
                elif v is None:
                    what = "null (%s)" % why if why else "null"
                else:
                    what = repr(v)
                warn("leaving out %s: %s is %s" % (r.folder, y, what))
            continue
        v = abs(v) if absolute else v
        key = tuple(r.col(c) for c in group)
        by[key][_x(r, x)].append(v)
        still[key][_x(r, x)].append(r.summary.get("classification") == "non-motile")
    if not by:
        raise Error("no run has a numeric summary value %s: nothing to plot" % y)
    marked = False
    for g in _groups(by):
        xs = sorted(by[g])
        m = [np.mean(by[g][k]) for k in xs]
        e = [np.std(by[g][k], ddof=1) / np.sqrt(len(by[g][k])) if len(by[g][k]) > 1 else 0
             for k in xs]
        one = [k for k in xs if len(by[g][k]) == 1]
        if one and warn:
            warn("%s: one run at %s = %s: no error bar there (no standard error of one)" % (
                _group_name(group, g) or y, name(x), ", ".join(str(k) for k in one)))
        ax.errorbar(xs, m, yerr=e, marker="o", capsize=3, label=_group_name(group, g) or None)
        # a non-motile run's beta describes a drift far below one cell: mark it
        nm = [(a, b) for a, b in zip(xs, m) if np.mean(still[g][a]) > 0.5]
        if nm and y == "msd_beta":
            ax.scatter(*zip(*nm), marker="x", s=50, color="k", zorder=5,
                       label=None if marked else "non-motile (MSD(T/2) < 1)")
            marked = True
    ax.set_xlabel(name(x))
    ax.set_ylabel("|%s|" % name(y) if absolute else name(y))
    if y == "msd_beta":
        for b in (1, 1.9, 2):
            ax.axhline(b, color="grey", lw=0.6, ls=":")
    if group or marked:
        ax.legend(fontsize=7)
    return ax


def phase(runs, x, y, ax=None):
    """The (x, y) plane coloured by classification (non-motile / sub-ballistic /
    ballistic): the majority over seeds, the count when they disagree."""
    ax = _axes(ax, (5.5, 4))
    cells = collections.defaultdict(list)
    for r in runs:
        cells[(_x(r, x), _number(r.col(y)))].append(r.summary.get("classification") or "?")
    if not cells:
        raise Error("no runs to place in the phase diagram")
    ys = sorted({b for _, b in cells}, key=_sort_key)
    for (a, b), cl in cells.items():
        top = collections.Counter(cl).most_common(1)[0]
        yy = b if isinstance(b, float) else ys.index(b)
        ax.scatter([a], [yy], s=260, marker="s", color=CLASS_COLOURS.get(top[0], "grey"))
        if len(cl) > 1:
            ax.annotate("%d/%d" % (top[1], len(cl)), (a, yy), ha="center", va="center",
                        fontsize=6, color="white")
    if not all(isinstance(b, float) for b in ys):
        ax.set_yticks(range(len(ys)), [str(b) for b in ys])
    shown = {collections.Counter(cl).most_common(1)[0][0] for cl in cells.values()}
    for c, col in CLASS_COLOURS.items():   # the legend lists the classes a point has
        if c in shown:
            ax.scatter([], [], marker="s", color=col, label=c)
    for c in sorted(shown - set(CLASS_COLOURS)):
        ax.scatter([], [], marker="s", color="grey", label=c)
    ax.set_xlabel(name(x))
    ax.set_ylabel(name(y))
    ax.legend(fontsize=7, loc="best")
    return ax


def _tables_by(runs, tname, col, key, need=(), warn=None, owners=None):
    """each run's table with rows, grouped by key(run); none at all is an error, and so is
    a table without the columns need (the figure would read them); a run without the
    table is named through warn (the mean of its group is then over fewer runs).
    owners, a dict: filled with the same groups' runs, in the same order."""
    by = collections.defaultdict(list)
    for r in runs:
        t = r.arrays(tname)
        if (t is None or not len(t.get(col, []))) and warn:
            warn("leaving out %s: no %s.csv with rows (the mean of its group is over the "
                 "other runs)" % (r.folder, tname))
        if t is not None and len(t.get(col, [])):
            missing = [c for c in need if c not in t]
            if missing:
                raise Error("%s: %s.csv has no column %s (columns: %s)" % (
                    r.folder, tname, ", ".join(missing), ", ".join(t)))
            by[key(r)].append(t)
            if owners is not None:
                owners.setdefault(key(r), []).append(r)
    if not by:
        raise Error("no run has %s.csv with rows in column %s (did the sweep run that "
                    "observer, and reach its window?)" % (tname, col))
    return by


def _common_lags(g, group, runs, tables, warn):
    """The lags the MSD tables of group g share: the rows of the shortest, once every
    table has the same lags there (a mean row by row over tables of other lags, another
    msd interval or dt, would mix lags: an error naming the runs and the first lag that
    differs); through warn, that runs reaching other lags (a longer measuring window) are
    averaged over the shared ones only, naming each run's last lag."""
    n = min(len(t["tau"]) for t in tables)
    t0 = tables[0]["tau"][:n]
    for r, t in zip(runs[1:], tables[1:]):
        bad = np.flatnonzero(~np.isclose(t["tau"][:n], t0, rtol=1e-9, atol=0))
        if len(bad):
            i = bad[0]
            raise Error("%s: %s and %s have MSD at other lags (row %d: tau = %g and %g: another "
                        "msd interval or dt), which no mean over seeds can mix; draw them apart "
                        "with --group the key they differ in" % (
                            ", ".join("%s = %s" % cv for cv in zip(group, g)) or "the runs",
                            runs[0].folder, r.folder, i + 1, t0[i], t["tau"][i]))
    if warn and len({len(t["tau"]) for t in tables}) > 1:
        ends = sorted((t["tau"][-1], r.folder) for r, t in zip(runs, tables))
        warn("%s: runs whose msd.csv reach different lags (measuring windows of other "
             "lengths) are averaged over the lags they share only, tau <= %g: %s; to draw "
             "them apart, --group the key they differ in" % (
                 ", ".join("%s = %s" % cv for cv in zip(group, g)) or "the runs", t0[-1],
                 "; ".join("%s: tau <= %g" % (f, e) for e, f in ends)))
    return n


def sweep_msd(runs, group=(), ax=None, warn=None):
    """MSD(tau) of each group (mean over seeds), log-log, with slopes 1 and 2. Runs of a
    group whose tables reach different lags are averaged over the lags they share, and warn
    says so; tables of other lags (another msd interval) in one group are an error."""
    ax = _axes(ax, (5.5, 4))
    owners = {}
    by = _tables_by(runs, "msd", "tau", lambda r: tuple(r.col(c) for c in group), warn=warn,
                    owners=owners)
    lo, hi, ref = np.inf, 0, 1
    for g in _groups(by):
        n = _common_lags(g, group, owners[g], by[g], warn)
        tau = by[g][0]["tau"][:n]
        m = np.nanmean([t["msd"][:n] for t in by[g]], axis=0)
        ok = (tau > 0) & (m > 0)
        ax.loglog(tau[ok], m[ok], label=_group_name(group, g) or None)
        if ok.any():
            lo, hi = min(lo, tau[ok][0]), max(hi, tau[ok][-1])
            ref = m[ok][0]
    if hi > 0:
        tt = np.array([lo, hi])
        ax.loglog(tt, ref * tt / lo, "k:", lw=0.8, label=r"$\propto\tau$")
        ax.loglog(tt, ref * (tt / lo) ** 2, "k--", lw=0.8, label=r"$\propto\tau^2$")
    ax.set_xlabel(r"lag $\tau$ (model time)")
    ax.set_ylabel(r"MSD ($A_0$)")
    _log_ticks(ax)
    ax.legend(fontsize=7)
    return ax


def _length_label(R, C):
    """the correlation length of a curve drawn, for its legend: where it first falls to
    1/e, or that it stays above 1/e to the curve's end (longer than the table reaches)"""
    ell = analysis.correlation_length(R, C)
    if ell is not None:
        return r" ($\ell$ = %.3g)" % ell
    last = [r for r, c in zip(R, C) if not np.isnan(c)]
    return r" ($\ell$ > %g: above 1/e throughout)" % last[-1] if last else ""


def _r_max_key(run):
    """the key path of run's correlations observer's r_max (observers.K.r_max), for an
    option that tells runs of different r_max apart; None if it has none"""
    try:
        obs = run.value("observers")
    except Error:
        return None
    for k, o in enumerate(obs if isinstance(obs, list) else []):
        if isinstance(o, dict) and o.get("plugin") == "correlations":
            return "observers.%d.r_max" % k
    return None


def _common_range(g, group, runs, tables, warn):
    """Say (through warn) that the runs of group g, whose tables end at different R
    (another r_max), are averaged over the R they share only, naming each run's range
    and the options that keep them apart."""
    if not warn:
        return
    ends = sorted((t["R"][-1], r.folder) for r, t in zip(runs, tables))
    keys = sorted({k for k in map(_r_max_key, runs) if k})
    common = min(e for e, _ in ends)
    warn("%s: runs whose correlations.csv end at different R (another r_max) are averaged "
         "over the R they share only, R <= %g: %s; to draw them apart, --group %s (or keep "
         "one r_max: --where %s=VALUE)" % (
             ", ".join("%s = %s" % cv for cv in zip(group, g)) or "the runs", common,
             "; ".join("%s: R <= %g" % (f, e) for e, f in ends),
             " or ".join(keys) or "observers.K.r_max", keys[0] if keys else "observers.K.r_max"))


def sweep_correlations(runs, group=(), ax=None, warn=None):
    """C_v(R) (solid) and C_Q(R) (dashed) of each group, mean over seeds, each curve's
    correlation length (where it first falls to 1/e: vmflow.analysis) in the legend, and
    the level 1/e dotted. Runs of a group whose tables end at different R (another r_max)
    are averaged over the R they share, and warn says so, naming each run's range."""
    ax = _axes(ax, (5.5, 4))
    owners = {}
    by = _tables_by(runs, "correlations", "R", lambda r: tuple(r.col(c) for c in group),
                    need=("C_v", "C_Q"), warn=warn, owners=owners)
    for i, g in enumerate(_groups(by)):
        if len({len(t["R"]) for t in by[g]}) > 1:
            _common_range(g, group, owners[g], by[g], warn)
        n = min(len(t["R"]) for t in by[g])
        R = by[g][0]["R"][:n]
        col = "C%d" % (i % 10)
        lab = _group_name(group, g) or "C"
        for c, ls in (("C_v", "-"), ("C_Q", "--")):
            m = np.nanmean([t[c][:n] for t in by[g]], axis=0)
            ax.plot(R, m, ls, color=col, label=lab + r": $%s_%s$" % tuple(c.split("_")) + _length_label(R, m))
    ax.axhline(0, color="grey", lw=0.6)
    ax.axhline(np.exp(-1), color="grey", lw=0.6, ls=":")
    ax.set_xlabel("R, cell centre distance " + LENGTH)
    ax.set_ylabel(r"correlation $C(R)$")
    ax.legend(fontsize=6)
    return ax


def threshold(runs, x, group, ax=None, warn=None):
    """The threshold of x (e.g. zeta_c): per combination of the groups, the smallest x at
    which most runs are ballistic (the point) and the bracket (lo, hi] it lies in (the bar
    down to lo: the grid's step there); against the first group, one curve per value of
    the others. A first group of numbers (p0, a width Ny) is an axis; one of text (start:
    flow, stationary) is drawn as categories side by side. A threshold above every x sampled
    has no point. A run without one of the classes is left out, named through warn
    (classified())."""
    if not group:
        raise Error("threshold needs a group column for its axis, e.g. forces.0.p0")
    ax = _axes(ax, (5.5, 4))
    cells = collections.defaultdict(list)
    for r in classified(runs, warn):
        key = tuple(r.col(c) for c in group)
        cells[key].append((_x(r, x), r.summary.get("classification") == "ballistic"))
    if not cells:
        raise Error("no run has a classification (%s): no threshold to draw" % ", ".join(analysis.CLASSES))
    curves = collections.defaultdict(list)
    for key, pts in cells.items():
        curves[key[1:]].append((_number(key[0]), analysis.threshold(pts)))
    firsts = sorted({p[0] for c in curves.values() for p in c}, key=_sort_key)
    numeric = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in firsts)
    for rest in _groups(curves):
        pts = sorted(curves[rest], key=lambda p: _sort_key(p[0]))
        xs = [p[0] if numeric else firsts.index(p[0]) for p in pts]
        his = [np.nan if t.hi is None else t.hi for _, t in pts]
        down = [t.hi - t.lo if t.hi is not None and t.lo is not None else 0 for _, t in pts]
        ax.errorbar(xs, his, yerr=[down, [0] * len(pts)], fmt="o-" if numeric else "o", capsize=3,
                    label=_group_name(group[1:], rest) or None)
    if not numeric:
        ax.set_xticks(range(len(firsts)), [str(v) for v in firsts])
        ax.set_xlim(-0.5, len(firsts) - 0.5)
    ax.set_xlabel(name(group[0]))
    ax.set_ylabel("threshold %s: smallest ballistic,\nbar down to the x below" % name(x))
    if len(group) > 1:
        ax.legend(fontsize=7)
    return ax


def sweep_profile(runs, x, ax=None, norm=False, warn=None):
    """The row profile of v_x across the channel, one curve per value of x (mean over
    seeds, each run turned to flow to +x: the direction is chosen by symmetry breaking).
    norm: each curve divided by its largest v_x, so that shapes at different speeds
    compare (a plug against a parabola; the wall rows' fraction of the middle's)."""
    plt = _plt()
    ax = _axes(ax, (5.5, 4))
    by = _tables_by(runs, "profile_rows", "y", lambda r: _x(r, x), need=("vx",), warn=warn)
    cmap = plt.get_cmap("viridis")
    xs = sorted(by)
    for i, k in enumerate(xs):
        y = by[k][0]["y"]
        if any(len(t["vx"]) != len(y) for t in by[k]):
            raise Error("%s = %g: the runs' row profiles have different numbers of rows (%s): "
                        "channels of different widths do not average; choose one (--where)"
                        % (x, k, ", ".join(sorted({"%d" % len(t["vx"]) for t in by[k]}))))
        vx = np.nanmean([t["vx"] * (1 if np.nansum(t["vx"]) >= 0 else -1) for t in by[k]], axis=0)
        lab = "%s = %g" % (name(x), k)
        if norm:
            top = np.nanmax(vx)
            if not top > 0:
                raise Error("%s = %g: the mean row profile has no positive v_x to scale by "
                            "(no flow): leave it out (--where) or draw it unscaled" % (x, k))
            vx, lab = vx / top, lab + r" (max $v_x$ %.2g)" % top
        ax.plot(vx, y, "o-", ms=3, color=cmap(i / max(1, len(xs) - 1)), label=lab)
    ax.axvline(0, color="grey", lw=0.6)
    ax.set_xlabel(r"$v_x$ / its largest row value (each run turned to flow to $+x$)" if norm
                  else r"$v_x$ (row mean; each run turned to flow to $+x$)")
    ax.set_ylabel("y " + LENGTH)
    ax.legend(fontsize=7)
    return ax
