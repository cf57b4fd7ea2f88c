"""vmflow.analysis (the threshold bracket, the correlation length) and the tool that plans
a campaign's refining sweep from it."""
import csv
import math
import os
import subprocess
import sys

import pytest

from conftest import SRC, cli
from vmflow.analysis import correlation_length, correlation_length_why, seed_thresholds, threshold


def test_threshold_brackets_the_smallest_majority_ballistic():
    pts = [(0.02, False)] * 3 + [(0.04, True), (0.04, True), (0.04, False)] + [(0.06, True)] * 3
    assert threshold(pts) == (0.02, 0.04)
    # one seed of three is not most of them
    assert threshold([(0.02, False), (0.04, True), (0.04, False), (0.04, False), (0.06, True)]) == (0.04, 0.06)
    # half is not more than half
    assert threshold([(0.1, True), (0.1, False), (0.2, True)]) == (0.1, 0.2)
    # outside the grid on either side
    assert threshold([(0.01, True), (0.02, True)]) == (None, 0.01)
    assert threshold([(0.01, False), (0.03, False)]) == (0.03, None)
    with pytest.raises(ValueError):
        threshold([])


def test_correlation_length_of_an_exponential_and_of_the_table_format():
    R = list(range(0, 21))
    for ell in (1.5, 4.0, 9.0):
        C = [math.exp(-r / ell) for r in R]
        # linear interpolation between bins: within one bin of the true length, and exact
        # for a straight line
        assert abs(correlation_length(R, C) - ell) < 0.05 * ell + 0.1
    assert correlation_length([0, 1, 2], [1.0, 0.5, 0.0]) == pytest.approx(1 + (0.5 - math.exp(-1)) / 0.5)
    # C(1) above 1 (docs/model.md: the bin (0, 1] holds few pairs) and empty bins are
    # skipped; the table need not carry R = 0
    assert correlation_length(["1", "2", "3"], ["1.2", "", "0.2"]) == pytest.approx(1 + (1.2 - math.exp(-1)) / 1.0 * 2)
    # never below 1/e: no length (longer than the table), not the table's end
    assert correlation_length([0, 1, 2], [1.0, 0.9, 0.8]) is None


def _write(folder, name, rows):
    with open(os.path.join(folder, name), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]), delimiter="\t" if name.endswith("tsv") else ",")
        w.writeheader()
        w.writerows(rows)


def test_refine_threshold_writes_a_sweep_inside_each_bracket(tmp_path):
    coarse = tmp_path / "coarse.yaml"
    coarse.write_text("vmflow_sweep: 1\nbase: %s\nset: {stages.0.until: 2, stages.1.until: 4}\n"
                      "vary:\n  - {key: forces.0.p0, values: [3.7, 4.0]}\n"
                      "  - {key: forces.1.zeta, values: [0.02, 0.04, 0.06]}\nseeds: 2\n"
                      % os.path.join(SRC, "configs", "channel_internal.yaml"))
    res = tmp_path / "res"
    res.mkdir()
    rows = []
    for p0 in ("3.7", "4.0"):
        for z in ("0.02", "0.04", "0.06"):
            for seed in (1, 2):
                flows = p0 == "3.7" and z != "0.02"
                rows.append({"name": "p0=%s_zeta=%s_seed=%d" % (p0, z, seed), "forces.0.p0": p0,
                             "forces.1.zeta": z, "seed": seed, "status": "finished",
                             "classification": "ballistic" if flows else "non-motile"})
    _write(str(res), "sweep.tsv", [{k: r[k] for k in ("name", "forces.0.p0", "forces.1.zeta", "seed")} for r in rows])
    _write(str(res), "results.csv", rows[:-1])
    tool = [sys.executable, os.path.join(SRC, "tools", "refine_threshold.py"), str(coarse), str(res),
            "--x", "forces.1.zeta", "--group", "forces.0.p0", "-o", str(tmp_path / "refine.yaml")]
    # a run not finished: no bracket drawn from part of the seeds
    p = subprocess.run(tool, capture_output=True, text=True)
    assert p.returncode and "1 of 12 runs" in p.stderr and not (tmp_path / "refine.yaml").exists()
    # a run that failed in an error of its own (the watchdog's stop) has ended: it is never
    # run again, so it does not hold the refinement back; it is left out of the brackets,
    # named (the 4.0 group's other seed at 0.06 still says the grid is too narrow)
    failed = dict(rows[-1], status="failed", classification="undetermined")
    _write(str(res), "results.csv", rows[:-1] + [failed])
    p = subprocess.run(tool + ["-o", str(tmp_path / "with_failed.yaml")], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert "left out of the brackets: 1 run that failed in an error of its own (p0=4.0_zeta=0.06_seed=2" in p.stdout, p.stdout
    assert "forces.0.p0 = 3.7: threshold in (0.02, 0.04]" in p.stdout
    assert "forces.0.p0 = 4: no forces.1.zeta sampled has most seeds ballistic (largest 0.06)" in p.stdout
    _write(str(res), "results.csv", rows)
    p = subprocess.run(tool + ["--step", "0.005"], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert "forces.0.p0 = 3.7: threshold in (0.02, 0.04]: new points 0.025, 0.03, 0.035" in p.stdout
    assert "forces.0.p0 = 4: no forces.1.zeta sampled has most seeds ballistic (largest 0.06): widen the grid" in p.stdout
    # the sweep it wrote expands, with the coarse file's seeds and settings
    cli("sweep", "expand", tmp_path / "refine.yaml", "-o", tmp_path / "sw")
    with open(tmp_path / "sw" / "sweep.tsv", newline="") as f:
        names = [r["name"] for r in csv.DictReader(f, delimiter="\t")]
    assert len(names) == 6 and "point=p0_3.7_zeta_0.03_seed=2" in names, names
    resolved = (tmp_path / "sw" / "runs" / "point=p0_3.7_zeta_0.03_seed=1" / "pipeline.yaml").read_text()
    assert "0.03" in resolved and "3.7" in resolved
    # never overwrites a sweep file
    p = subprocess.run(tool, capture_output=True, text=True)
    assert p.returncode and "never overwritten" in p.stderr
    # a swept value that is not a number is named, not a traceback
    rows[0]["forces.1.zeta"] = "fast"
    _write(str(res), "results.csv", rows)
    p = subprocess.run(tool[:-1] + [str(tmp_path / "other.yaml")], capture_output=True, text=True)
    assert p.returncode and "has forces.1.zeta = 'fast': expected a number" in p.stderr, p.stderr


def test_correlation_length_why_gives_a_reason_never_the_table_end():
    R = [0, 1, 2, 3]
    assert correlation_length_why(R, [1.0, 0.8, 0.3, 0.1], "C_v") == (pytest.approx(1 + (0.8 - math.exp(-1)) / 0.5), None)
    ell, why = correlation_length_why(R, [1.0, 0.9, 0.8, 0.6], "C_v")
    assert ell is None and "C_v stays above 1/e to the table's last bin (C_v(3) = 0.6)" in why, why
    # an empty table (the observer's window never reached, or no pairs)
    ell, why = correlation_length_why([], [], "C_Q")
    assert ell is None and "no bin of the table has a value of C_Q" in why
    # a table whose every value is NaN (rows, but no pairs anywhere) is said the same way
    ell, why = correlation_length_why([0, 1, 2], [float("nan")] * 3, "C_v")
    assert ell is None and "no bin of the table has a value of C_v" in why and "NaN" in why, why
    # empty bins at the end (a box smaller than r_max: no pairs there) are not the end
    ell, why = correlation_length_why([0, 1, 2, 3], [1.0, 0.9, 0.5, float("nan")], "C_v")
    assert ell is None and "C_v(2) = 0.5" in why


def test_seed_thresholds_show_how_far_the_seeds_disagree():
    pts = [(1, 0.03, False), (1, 0.04, True), (2, 0.03, True), (2, 0.04, True),
           (3, 0.03, False), (3, 0.04, False), (3, 0.05, True)]
    assert seed_thresholds(pts) == {1: (0.03, 0.04), 2: (None, 0.03), 3: (0.04, 0.05)}


def _corr_run(folder, name, seed, R, C_v, C_Q, status="finished"):
    d = folder / "runs" / name
    d.mkdir(parents=True)
    (d / "summary.json").write_text('{"vmflow_summary": 1, "status": "%s", "seed": %d}' % (status, seed))
    with open(d / "correlations.csv", "w") as f:
        f.write("R,C_v,C_Q,pairs\n")
        for r, v, q in zip(R, C_v, C_Q):
            f.write("%g,%s,%s,100\n" % (r, "" if v is None else v, "" if q is None else q))


def _tool(name, *args):
    return subprocess.run([sys.executable, os.path.join(SRC, "tools", name)] + [str(a) for a in args],
                          capture_output=True, text=True)


def test_correlation_table_and_the_legend_give_each_length_or_why_not(tmp_path):
    sw = tmp_path / "sweep"
    R = list(range(0, 6))
    _corr_run(sw, "model=internal_seed=1", 1, R, [1, 0.9, 0.8, 0.7, 0.6, 0.5], [1, 0.5, 0.2, 0.1, 0, 0])
    _corr_run(sw, "model=substrate_seed=1", 1, R, [1, 0.2, 0, 0, 0, 0], [1, 0.3, 0, 0, 0, 0])
    _corr_run(sw, "model=substrate_seed=2", 2, R, [1, 0.1, 0, 0, 0, 0], [1, 0.1, 0, 0, 0, 0])
    _corr_run(sw, "model=substrate_seed=3", 3, R, [1, 0, 0, 0, 0, 0], [1, 0, 0, 0, 0, 0], status="interrupted")
    _write(str(sw), "sweep.tsv", [{"name": "model=%s_seed=%d" % (m, s), "model": m, "seed": s}
                                  for m, s in (("internal", 1), ("substrate", 1), ("substrate", 2), ("substrate", 3))]
           + [{"name": "model=internal_seed=2", "model": "internal", "seed": 2}])
    p = _tool("correlation_table.py", sw, "--group", "model", "--at", 1)
    assert p.returncode == 0, p.stderr
    rows = {l.split(" | ")[0].strip("| "): l for l in p.stdout.splitlines() if l.startswith("| ")}
    # internal: C_v never falls to 1/e within the table: none, and why; C_Q's length
    assert rows["internal"] == "| internal | 1 | none (below) | %.3g | 0.9 |" % (1 + (0.5 - math.exp(-1)) / 0.3), p.stdout
    assert "no C_v length: C_v stays above 1/e to the table's last bin (C_v(5) = 0.5)" in p.stdout
    # substrate: the two finished seeds, mean +- standard error and each seed's length
    l1, l2 = (1 - math.exp(-1)) / 0.8, (1 - math.exp(-1)) / 0.9
    m, se = (l1 + l2) / 2, abs(l1 - l2) / 2
    assert rows["substrate"].startswith("| substrate | 2 | %.3g +- %.2g (%.3g, %.3g) |" % (m, se, l1, l2)), p.stdout
    # the run that did not finish is named and left out; the one never run too
    assert "leaving out" in p.stderr and "model=substrate_seed=3" in p.stderr
    assert "model=internal_seed=2" in p.stderr
    # the figure's legend: the length of each curve drawn, or that it stays above 1/e
    from vmflow import plot
    runs = plot.sweep_runs([str(sw)])
    ax = plot.sweep_correlations(runs, ["model"])
    labels = ax.get_legend_handles_labels()[1]
    assert any("internal" in l and "C_v" in l and "> 5: above 1/e throughout" in l for l in labels), labels
    assert any("substrate" in l and "C_v" in l and "= %.3g)" % ((1 - math.exp(-1)) / 0.85) in l for l in labels), labels


def test_threshold_table_gives_the_grid_step_and_the_seeds_spread(tmp_path):
    sw = tmp_path / "sweep"
    rows = []
    for z, flows in (("0.02", (False, False, False)), ("0.03", (False, True, False)),
                     ("0.04", (True, True, False)), ("0.05", (True, True, True))):
        for seed, b in zip((1, 2, 3), flows):
            name = "zeta=%s_seed=%d" % (z, seed)
            rows.append({"name": name, "forces.1.zeta": z, "seed": seed})
            d = sw / "runs" / name
            d.mkdir(parents=True)
            (d / "summary.json").write_text('{"vmflow_summary": 1, "status": "finished", "seed": %d, '
                                            '"classification": "%s"}' % (seed, "ballistic" if b else "sub-ballistic"))
    _write(str(sw), "sweep.tsv", rows)
    p = _tool("threshold_table.py", sw, "--x", "forces.1.zeta")
    assert p.returncode == 0, p.stderr
    assert ("| 12 | (0.03, 0.04] | 0.01 | 0/3 at 0.02, 1/3 at 0.03, 2/3 at 0.04, 3/3 at 0.05 | "
            "seed 1: (0.03, 0.04], 2: (0.02, 0.03], 3: (0.04, 0.05] | 0.02 |") in p.stdout, p.stdout
    # the threshold of motion: every run here moves, so it lies at or below the grid
    p = _tool("threshold_table.py", sw, "--x", "forces.1.zeta", "--motile")
    assert "| 12 | at or below 0.02 (the smallest x sampled) | none (outside the grid) |" in p.stdout, p.stdout
    assert "none (a seed's threshold lies outside the grid)" in p.stdout


def test_profile_norm_scales_each_curve_and_where_names_a_missing_column(tmp_path):
    # two runs flowing either way at different speeds, one plug-like and one parabolic:
    # --norm scales each to its largest row value, so the wall rows' fraction reads off
    rows = []
    for z, shape in (("0.03", [0.25, 1, 1, 0.25]), ("0.06", [0.1, 0.9, 1, 0.1])):
        name = "zeta=%s_seed=1" % z
        rows.append({"name": name, "forces.1.zeta": z, "seed": 1})
        d = tmp_path / "sw" / "runs" / name
        d.mkdir(parents=True)
        (d / "summary.json").write_text('{"vmflow_summary": 1, "status": "finished", "seed": 1}')
        sign, speed = (-1, 0.002) if z == "0.03" else (1, 0.01)
        with open(d / "profile_rows.csv", "w") as f:
            f.write("row,y,samples,vx\n" + "".join("%d,%g,10,%g\n" % (i, i + 0.5, sign * speed * v)
                                                   for i, v in enumerate(shape)))
    _write(str(tmp_path / "sw"), "sweep.tsv", rows)
    from vmflow import plot
    runs = plot.sweep_runs([str(tmp_path / "sw")])
    ax = plot.sweep_profile(runs, "forces.1.zeta", norm=True)
    curves = {l.get_label(): list(l.get_xdata()) for l in ax.get_lines() if l.get_label().startswith("activity")}
    assert curves == {r"activity $\zeta$ = 0.03 (max $v_x$ 0.002)": pytest.approx([0.25, 1, 1, 0.25]),
                      r"activity $\zeta$ = 0.06 (max $v_x$ 0.01)": pytest.approx([0.1, 0.9, 1, 0.1])}, curves
    out = tmp_path / "p.png"
    p = _tool("plot_sweep.py", tmp_path / "sw", "--profile", "--norm", "--x", "forces.1.zeta", "-o", out)
    assert p.returncode == 0 and out.exists(), p.stderr
    p = _tool("plot_sweep.py", tmp_path / "sw", "--norm", "--x", "forces.1.zeta", "-o", out)
    assert p.returncode == 2 and "--norm scales --profile's curves" in p.stderr, p.stderr
    # a --where column neither in sweep.tsv nor in the runs' pipelines: said, no traceback
    p = _tool("plot_sweep.py", *sorted((tmp_path / "sw" / "runs").iterdir()), "--profile", "--x",
              "forces.1.zeta", "--where", "start=flow", "-o", out)
    assert p.returncode == 1 and "plot_sweep: error: " in p.stderr and "Traceback" not in p.stderr, p.stderr


def _class_run(sw, name, seed, cls, rows, zeta=None):
    """a run folder under sw/runs with a summary of that classification (None: no key),
    and with zeta its pipeline's forces.1.zeta (for a run given alone, not by sweep.tsv)"""
    d = sw / "runs" / name
    d.mkdir(parents=True)
    if zeta is not None:
        (d / "pipeline.resolved.yaml").write_text(
            "seed: %d\nforces:\n  - {plugin: area_perimeter}\n  - {plugin: active_nematic, zeta: %s}\n"
            % (seed, zeta))
    s = {"vmflow_summary": 1, "status": "finished", "seed": seed}
    if cls is not None:
        s["classification"] = cls
    import json
    (d / "summary.json").write_text(json.dumps(s))
    return d


def test_threshold_tools_leave_out_a_run_without_a_class_never_count_it_against(tmp_path):
    # two seeds: at 0.03 seed 1 is ballistic and seed 2 measured nothing (undetermined: too
    # few samples in its window); counted as "not ballistic" it made 1 of 2, no majority,
    # and moved the threshold to (0.03, 0.04]; at 0.04 seed 2 has no classification at all
    sw = tmp_path / "sweep"
    rows = []
    for z, classes in (("0.02", ("non-motile", "non-motile")), ("0.03", ("ballistic", "undetermined")),
                       ("0.04", ("ballistic", None))):
        for seed, c in zip((1, 2), classes):
            name = "zeta=%s_seed=%d" % (z, seed)
            rows.append({"name": name, "forces.1.zeta": z, "seed": seed, "status": "finished",
                         "classification": c or ""})
            _class_run(sw, name, seed, c, rows)
    _write(str(sw), "sweep.tsv", [{k: r[k] for k in ("name", "forces.1.zeta", "seed")} for r in rows])
    p = _tool("threshold_table.py", sw, "--x", "forces.1.zeta")
    assert p.returncode == 0, p.stderr
    assert "| 4 | (0.02, 0.03] | 0.01 | 0/2 at 0.02, 1/1 at 0.03, 1/1 at 0.04 |" in p.stdout, p.stdout
    assert ("leaving out %s: its classification is 'undetermined'" % (sw / "runs" / "zeta=0.03_seed=2")) in p.stderr, p.stderr
    assert "zeta=0.04_seed=2: its classification is missing" in p.stderr, p.stderr
    # the figure's threshold: the same runs, the same rule
    from vmflow import plot
    said = []
    ax = plot.threshold(plot.sweep_runs([str(sw)]), "forces.1.zeta", ["seed"], warn=said.append)
    assert len(said) == 2 and all("counts for no threshold" in s for s in said), said
    # drawn against a whole-number group (here the seed; a width Ny in experiment 3): seed
    # 1 flows from 0.03, seed 2 has no threshold left in the grid (NaN: no point)
    (line,) = [c.lines[0] for c in ax.containers]
    assert list(line.get_xdata()) == [1, 2] and line.get_ydata()[0] == 0.03 and math.isnan(line.get_ydata()[1])
    # against a text group (experiment 3's start: flow, stationary): categories side by side,
    # each threshold's point with its bracket's bar, never an empty figure
    sw2 = tmp_path / "starts"
    rows2 = []
    for start, ok in (("flow", ("0.02", "0.03")), ("stationary", ("0.03",))):
        for z in ("0.01", "0.02", "0.03"):
            name = "start=%s_zeta=%s_seed=1" % (start, z)
            rows2.append({"name": name, "start": start, "forces.1.zeta": z, "seed": 1})
            _class_run(sw2, name, 1, "ballistic" if z in ok else "non-motile", None)
    _write(str(sw2), "sweep.tsv", rows2)
    ax = plot.threshold(plot.sweep_runs([str(sw2)]), "forces.1.zeta", ["start"])
    (c,) = ax.containers
    assert list(c.lines[0].get_xdata()) == [0, 1] and list(c.lines[0].get_ydata()) == [0.02, 0.03]
    assert [t.get_text() for t in ax.get_xticklabels()] == ["flow", "stationary"]
    (bars,) = c.lines[2]
    assert [list(seg[:, 1]) for seg in bars.get_segments()] == [pytest.approx([0.01, 0.02]), pytest.approx([0.02, 0.03])]
    # the refining sweep's planner: left out and named, the bracket drawn from the rest
    coarse = tmp_path / "coarse.yaml"
    coarse.write_text("vmflow_sweep: 1\nbase: %s\nvary:\n  - {key: forces.1.zeta, values: [0.02, 0.03, 0.04]}\n"
                      "  - {key: forces.0.p0, values: [3.85]}\nseeds: 2\n"
                      % os.path.join(SRC, "configs", "channel_internal.yaml"))
    _write(str(sw), "results.csv", [dict(r, **{"forces.0.p0": "3.85"}) for r in rows])
    p = _tool("refine_threshold.py", coarse, sw, "--x", "forces.1.zeta", "--group", "forces.0.p0",
              "-o", tmp_path / "refine.yaml")
    assert p.returncode == 0, p.stderr
    assert "left out of the brackets: 2 runs without a classification (zeta=0.03_seed=2, zeta=0.04_seed=2)" in p.stdout, p.stdout
    assert "forces.0.p0 = 3.85: threshold in (0.02, 0.03]" in p.stdout, p.stdout


def test_sweep_tools_say_what_is_wrong_with_their_input_never_a_traceback(tmp_path):
    from vmflow import plot
    from vmflow.errors import Error
    # a text column as the x of a threshold or an axis
    sw = tmp_path / "sw"
    for z in ("0.02", "0.04"):
        _class_run(sw, "zeta=%s_seed=1" % z, 1, "ballistic", None)
    _write(str(sw), "sweep.tsv", [{"name": "zeta=%s_seed=1" % z, "start": "flow", "forces.1.zeta": z, "seed": 1}
                                  for z in ("0.02", "0.04")])
    out = tmp_path / "f.png"
    for mode in (["--threshold", "--group", "forces.1.zeta"], ["--y", "seed"]):
        p = _tool("plot_sweep.py", sw, "--x", "start", *mode, "-o", out)
        assert p.returncode == 1 and "start = 'flow': expected a number" in p.stderr, p.stderr
        assert "Traceback" not in p.stderr
    p = _tool("threshold_table.py", sw, "--x", "start")
    assert p.returncode == 1 and "start = 'flow': expected a number" in p.stderr and "Traceback" not in p.stderr, p.stderr
    # a NaN x has no place on a grid
    _write(str(sw), "sweep.tsv", [{"name": "zeta=%s_seed=1" % z, "forces.1.zeta": z if z == "0.02" else "nan", "seed": 1}
                                  for z in ("0.02", "0.04")])
    p = _tool("threshold_table.py", sw, "--x", "forces.1.zeta")
    assert p.returncode == 1 and "forces.1.zeta = 'nan': expected a finite number" in p.stderr, p.stderr
    # a correlations.csv without a column the table reads
    c = tmp_path / "c"
    _corr_run(c, "a", 1, [0, 1, 2], [1, 0.5, 0.1], [1, 0.2, 0.1])
    with open(c / "runs" / "a" / "correlations.csv", "w") as f:
        f.write("R,C_v\n0,1\n1,0.5\n2,0.1\n")
    p = _tool("correlation_table.py", c / "runs" / "a")
    assert p.returncode == 1 and "correlations.csv has no column C_Q (columns: R, C_v)" in p.stderr, p.stderr
    p = _tool("plot_sweep.py", c / "runs" / "a", "--corr", "-o", out)
    assert p.returncode == 1 and "correlations.csv has no column C_Q" in p.stderr and "Traceback" not in p.stderr, p.stderr
    # row profiles of channels of different widths at one x do not average silently
    pr = tmp_path / "pr"
    for seed, n in ((1, 4), (2, 6)):
        d = _class_run(pr, "s%d" % seed, seed, "ballistic", None)
        with open(d / "profile_rows.csv", "w") as f:
            f.write("row,y,samples,vx\n" + "".join("%d,%g,10,0.01\n" % (i, i + 0.5) for i in range(n)))
    _write(str(pr), "sweep.tsv", [{"name": "s%d" % s, "forces.1.zeta": "0.05", "seed": s} for s in (1, 2)])
    with pytest.raises(Error, match="different numbers of rows"):
        plot.sweep_profile(plot.sweep_runs([str(pr)]), "forces.1.zeta")


def test_threshold_table_says_a_majority_lost_above_and_refuses_a_run_given_twice(tmp_path):
    sw = tmp_path / "sweep"
    rows = []
    for z, classes in (("0.02", ("non-motile",) * 3), ("0.03", ("ballistic",) * 3),
                       ("0.04", ("ballistic", "sub-ballistic", "sub-ballistic")), ("0.05", ("ballistic",) * 3)):
        for seed, c in zip((1, 2, 3), classes):
            name = "zeta=%s_seed=%d" % (z, seed)
            rows.append({"name": name, "forces.1.zeta": z, "seed": seed})
            _class_run(sw, name, seed, c, rows, zeta=z)
    _write(str(sw), "sweep.tsv", rows)
    p = _tool("threshold_table.py", sw, "--x", "forces.1.zeta")
    assert p.returncode == 0, p.stderr
    assert "| 12 | (0.02, 0.03] | 0.01 | 0/3 at 0.02, 3/3 at 0.03, 1/3 at 0.04, 3/3 at 0.05 |" in p.stdout, p.stdout
    assert "- the runs: most seeds ballistic at 0.03 but not at 0.04 above it" in p.stdout, p.stdout
    # the sweep's runs given again beside it: one vote per seed and point, or an error
    p = _tool("threshold_table.py", *sorted((sw / "runs").iterdir()), sw / "runs" / "zeta=0.03_seed=1",
              "--x", "forces.1.zeta")
    assert p.returncode == 1 and "seed 1 has two runs at forces.1.zeta = 0.03" in p.stderr, p.stderr


def test_a_column_that_is_nowhere_names_the_run_and_the_columns_there(tmp_path):
    sw = tmp_path / "sw"
    _class_run(sw, "zeta=0.02_seed=1", 1, "ballistic", None)
    _write(str(sw), "sweep.tsv", [{"name": "zeta=0.02_seed=1", "forces.1.zeta": "0.02", "seed": 1}])
    (sw / "runs" / "zeta=0.02_seed=1" / "pipeline.resolved.yaml").write_text("seed: 1\n")
    p = _tool("threshold_table.py", sw, "--x", "forces.1.zeta", "--group", "start")
    assert p.returncode == 1 and "Traceback" not in p.stderr, p.stderr
    assert ("zeta=0.02_seed=1: no column start: not in sweep.tsv (name, forces.1.zeta, seed), and "
            in p.stderr), p.stderr


def test_a_run_without_the_table_a_figure_averages_is_named(tmp_path):
    sw = tmp_path / "sw"
    _corr_run(sw, "a", 1, [0, 1, 2], [1, 0.5, 0.1], [1, 0.2, 0.1])
    _class_run(sw, "b", 2, "ballistic", None)   # no correlations.csv: the run's window not reached
    _write(str(sw), "sweep.tsv", [{"name": n, "seed": s} for n, s in (("a", 1), ("b", 2))])
    p = _tool("plot_sweep.py", sw, "--corr", "-o", tmp_path / "c.png")
    assert p.returncode == 0, p.stderr
    assert "leaving out %s: no correlations.csv with rows" % (sw / "runs" / "b") in p.stderr, p.stderr


def test_an_empty_sweep_and_a_one_point_grid_are_said(tmp_path):
    # a sweep folder whose runs have not landed: said, exit 1, no table
    sw = tmp_path / "empty"
    sw.mkdir()
    _write(str(sw), "sweep.tsv", [{"name": "zeta=0.02_seed=1", "forces.1.zeta": "0.02", "seed": 1}])
    for tool, args in (("threshold_table.py", ["--x", "forces.1.zeta"]), ("correlation_table.py", [])):
        p = _tool(tool, sw, *args)
        assert p.returncode == 1 and "no usable runs" in p.stderr and "no such run folder" in p.stderr, p.stderr
        assert p.stdout == "" and "Traceback" not in p.stderr
    # one x sampled: the threshold is at or below it, or above it, never a bracket
    one = tmp_path / "one"
    _class_run(one, "zeta=0.03_seed=1", 1, "ballistic", None)
    _write(str(one), "sweep.tsv", [{"name": "zeta=0.03_seed=1", "forces.1.zeta": "0.03", "seed": 1}])
    p = _tool("threshold_table.py", one, "--x", "forces.1.zeta")
    assert "| 1 | at or below 0.03 (the smallest x sampled) | none (outside the grid) | 1/1 at 0.03 |" in p.stdout, p.stdout
