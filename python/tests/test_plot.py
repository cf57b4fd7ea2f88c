"""vmflow.plot and the tools that call it: figures written, empty tables refused."""
import os
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import pytest  # noqa: E402

import vmflow  # noqa: E402
from vmflow import plot  # noqa: E402
from conftest import SRC  # noqa: E402

PNG = b"\x89PNG\r\n\x1a\n"


def test_run_figures(channel_run, tmp_path):
    written = plot.run_figures(channel_run, tmp_path)
    names = sorted(os.path.basename(p) for p in written)
    assert names == ["correlations.png", "mean_velocity.png", "msd.png", "row_profile.png",
                     "snapshot_final.png", "vx_map.png"]
    for p in written:
        assert open(p, "rb").read(8) == PNG


def test_axes_have_labels_and_titles_name_the_scene(channel_run):
    ax = plot.correlations(channel_run)
    assert "C(R)" in ax.get_ylabel() and ax.get_xlabel()
    assert "12 x 6 channel" in ax.get_title() and "internal" in ax.get_title()
    ax = plot.state(channel_run.final)
    assert "cell lengths" in ax.get_xlabel()
    lo, hi = ax.collections[0].get_clim()
    assert lo == -hi > -1  # symmetric, fitted to this state's velocities


def test_colour_range_is_robust():
    lo, hi = plot.colour_range([0.01] * 99 + [5.0], symmetric=True)
    assert hi < 1 and lo == -hi  # one wild cell does not wash the others out
    assert plot.colour_range([2, 2, 2], symmetric=False) == (1.5, 2.5)


def test_empty_table_is_refused(channel_run, tmp_path):
    import shutil
    d = tmp_path / "run"
    shutil.copytree(channel_run.folder, d)
    with open(d / "msd.csv", "w") as f:
        f.write("tau,msd,pairs,fit\n")
    with pytest.raises(vmflow.Error, match="msd.csv is empty"):
        plot.msd(vmflow.Run(str(d)))
    # the tool draws what it can and names what it skipped, and why
    p = subprocess.run([sys.executable, os.path.join(SRC, "tools", "plot_run.py"), str(d)],
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert p.returncode == 0 and "Traceback" not in p.stderr, p.stderr
    assert "skipped msd.png: " in p.stderr and "msd.csv is empty" in p.stderr
    assert not os.path.exists(d / "plots" / "msd.png")
    assert os.path.exists(d / "plots" / "vx_map.png")
    skipped = []
    written = plot.run_figures(vmflow.Run(str(d)), str(tmp_path / "f"), skipped=skipped)
    assert [s[0] for s in skipped] == ["msd.png"] and len(written) == 5


def test_values_missing_is_not_a_figure(channel_run, tmp_path):
    import shutil
    d = tmp_path / "run"
    shutil.copytree(channel_run.folder, d)
    with open(d / "profile_grid.csv") as f:
        head = f.readline().strip().split(",")
    with open(d / "profile_grid.csv", "w") as f:   # rows, but no sample: every value NaN
        f.write(",".join(head) + "\n")
        f.write(",".join("0" if c in ("ix", "iy", "x", "y") else "nan" for c in head) + "\n")
    with pytest.raises(vmflow.Error, match="no values in column vx"):
        plot.vx_map(vmflow.Run(str(d)))


def test_short_log_axes_get_several_ticks(channel_run):
    ax = plot.msd(channel_run)
    ax.figure.canvas.draw()
    lo, hi = ax.get_xlim()
    labels = [t.get_text() for t in ax.get_xticklabels() if t.get_text()
              and lo <= t.get_position()[0] <= hi]
    assert len(labels) >= 2, (lo, hi, labels)


def test_colour_bars_have_units(channel_run):
    ax = plot.state(channel_run.final)
    assert "per unit time" in ax.figure.axes[-1].get_ylabel()
    ax = plot.vx_map(channel_run)
    assert "per unit time" in ax.figure.axes[-1].get_ylabel()


def test_one_colour_range_for_a_run(channel_run):
    states = [s for s in channel_run.states() if s.velocity is not None]
    a, b = states[0], states[-1]
    lo, hi = plot.run_colour_range([a, b])
    ha = plot.colour_range(a.cell_velocities()[:, 0], True)[1]
    hb = plot.colour_range(b.cell_velocities()[:, 0], True)[1]
    assert lo == -hi and min(ha, hb) <= hi <= max(ha, hb) and ha != hb
    for s in (a, b):   # both panels on the one scale
        assert plot.state(s, vmin=lo, vmax=hi).collections[0].get_clim() == (lo, hi)


def test_make_plots_names_the_files(channel_run, tmp_path):
    p = subprocess.run(["make", "-s", "-C", SRC, "plots", "RUN=%s" % channel_run.folder,
                        "PYTHON=%s" % sys.executable],
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert p.returncode == 0, p.stderr
    listed = [l for l in p.stdout.splitlines() if l.endswith(".png")]
    # into RUN/plots: the run's own snapshot_final.png is left as the run wrote it
    assert os.path.join(channel_run.folder, "plots", "msd.png") in listed and len(listed) == 6
    assert all(os.path.exists(l) for l in listed)


def test_sweep_plots(channel_run, tmp_path):
    runs = plot.sweep_runs([channel_run.folder])
    ax = plot.phase(runs, "forces.1.zeta", "tissue.cells.1")
    # the legend lists only the classes that have a point
    shown = [t.get_text() for t in ax.get_legend().get_texts()]
    assert shown == [runs[0].summary.get("classification") or "?"], shown
    assert ax.get_xlabel() == plot.name("forces.1.zeta") and "zeta" in ax.get_xlabel()
    with pytest.raises(vmflow.Error, match="no run has"):
        plot.sweep_values(runs, "forces.1.zeta", "no_such_value")


def test_sweep_runs_leave_out_what_did_not_finish(channel_run, tmp_path):
    # a run stopped by the watchdog (status failed) or interrupted is not a measurement of
    # the protocol: left out of the figures, each named
    import json
    import shutil
    kept = []
    for st in ("failed", "interrupted"):
        d = tmp_path / st
        shutil.copytree(channel_run.folder, d)
        s = json.loads((d / "summary.json").read_text())
        s["status"] = st
        (d / "summary.json").write_text(json.dumps(s))
        kept.append(str(d))
    (tmp_path / "failed" / "vmflow.log").write_text("error: mesh watchdog at step 10\n")
    said = []
    runs = plot.sweep_runs([channel_run.folder] + kept, warn=said.append)
    assert [r.folder for r in runs] == [channel_run.folder], [r.folder for r in runs]
    assert len(said) == 2 and "did not finish (status failed: " in said[0], said
    assert "vmflow.log says why" in said[0], said
    assert said[1].endswith("did not finish (status interrupted)"), said


def test_sweep_msd_says_or_refuses_lags_it_cannot_average(channel_run, tmp_path):
    # runs of one curve reaching other lags (a shorter measuring window) are averaged over
    # the lags they share, and that is said, naming each run's last lag; runs at other lags
    # (another msd interval) cannot be averaged row by row: an error naming both
    import shutil
    short, other = tmp_path / "short", tmp_path / "other"
    for d in (short, other):
        shutil.copytree(channel_run.folder, d)
    lines = (short / "msd.csv").read_text().splitlines(True)
    assert len(lines) > 6, lines
    (short / "msd.csv").write_text("".join(lines[:len(lines) // 2]))
    t = channel_run.table("msd")
    t["tau"] = t["tau"] * 2
    t.to_csv(other / "msd.csv", index=False)
    said = []
    runs = plot.sweep_runs([channel_run.folder, str(short)], warn=said.append)
    plot.sweep_msd(runs, warn=said.append)
    full, cut = channel_run.table("msd")["tau"].iloc[-1], float(lines[len(lines) // 2 - 1].split(",")[0])
    assert len(said) == 1 and "reach different lags" in said[0], said
    assert "tau <= %g: " % cut in said[0] and "%s: tau <= %g" % (channel_run.folder, full) in said[0], said
    # one run's lags alone, or each in its own group: nothing said
    said.clear()
    plot.sweep_msd(plot.sweep_runs([channel_run.folder]), warn=said.append)
    assert not said, said
    with pytest.raises(vmflow.Error, match=r"have MSD at other lags \(row \d+: tau = "):
        plot.sweep_msd(plot.sweep_runs([channel_run.folder, str(other)]), warn=said.append)


def test_table_tools_share_their_markdown_and_their_exit(capsys):
    # tools/correlation_table.py and threshold_table.py print through these: docs/study.md
    # holds their output, which the docs test compares
    plot.print_table(["a", "runs"], [["x", "2"], ["y", "1"]], ["x: a note", "y: another"])
    assert capsys.readouterr().out == ("| a | runs |\n|---|---|\n| x | 2 |\n| y | 1 |\n\n"
                                       "- x: a note\n- y: another\n")
    plot.print_table(["a"], [])
    assert capsys.readouterr().out == "| a |\n|---|\n"   # no notes: no blank line either

    def fails():
        raise vmflow.Error("no column k")
    with pytest.raises(SystemExit) as e:
        plot.tool_main(fails, "some_table")
    assert e.value.code == "some_table: error: no column k"   # exit 1, the text on stderr
    with pytest.raises(SystemExit) as e:
        plot.tool_main(lambda: 0, "some_table")
    assert e.value.code == 0


def test_sweep_values_name_what_they_leave_out(channel_run, tmp_path):
    # a run whose value is null (with the summary's reason) is left out of the curve and
    # named; a point made of one run gets no error bar, and that is said
    import json
    import shutil
    d = tmp_path / "null"
    shutil.copytree(channel_run.folder, d)
    s = json.loads((d / "summary.json").read_text())
    s["msd_beta"], s["msd_beta_reason"] = None, "planted for the test"
    (d / "summary.json").write_text(json.dumps(s))
    said = []
    runs = plot.sweep_runs([channel_run.folder, str(d)], warn=said.append)
    ax = plot.sweep_values(runs, "forces.1.zeta", "msd_beta", warn=said.append)
    assert any("leaving out %s: msd_beta is null (planted for the test)" % d in m for m in said), said
    assert any("one run at" in m and "no error bar" in m for m in said), said
    assert len(ax.lines[0].get_xdata()) == 1
