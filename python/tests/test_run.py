"""Run, Sweep and vmflow.run: a run folder read as dicts, DataFrames and States."""
import os

import numpy as np
import pandas as pd
import pytest

import vmflow
from conftest import CHANNEL, SHORT, SRC, cli


def test_summary_pipeline_tables(channel_run):
    r = channel_run
    assert r.summary["status"] == "finished" and r.summary["time"] == 40
    assert r.pipeline["forces"][1]["zeta"] == 0.3
    assert r.value("tissue.cells") == [12, 6]
    assert {"msd", "profile_grid", "profile_rows", "correlations", "mean_velocity"} <= set(r.tables())
    msd = r.table("msd")
    assert isinstance(msd, pd.DataFrame) and list(msd.columns) == ["tau", "msd", "pairs", "fit"]
    assert len(msd) == 20 and (msd["msd"] > 0).all()
    assert r.table("msd.csv").equals(msd)
    with pytest.raises(vmflow.Error, match="no table nope"):
        r.table("nope")


def test_states_in_time_order(channel_run):
    states = channel_run.states()
    times = [s.time for s in states]
    assert times == sorted(times) and times[0] == 0 and times[-1] == 40
    # h5 frames every 2, JSON states every 10: one State per distinct time
    assert len(times) == len(set(times)) == 21
    final = channel_run.final
    assert np.array_equal(states[-1].vertices, final.vertices)


def test_bad_pipeline_raises_with_place(tmp_path):
    with pytest.raises(vmflow.Error) as e:
        vmflow.run(os.path.join(SRC, "tests", "data", "bad", "unknown_param.yaml"), tmp_path / "x")
    assert "unknown_param.yaml:7:45: error: forces[0].kp: unknown parameter 'kp'" in str(e.value)
    with pytest.raises(vmflow.Error, match="forces.9"):
        vmflow.run(CHANNEL, tmp_path / "y", set={"forces.9.zeta": 1})
    assert not os.path.exists(tmp_path / "x")


def test_run_arguments_are_never_options_or_cut(tmp_path, monkeypatch):
    """a config named -x.yaml is a file, not an option; a NUL byte is an error, not cut"""
    import shutil
    shutil.copy(CHANNEL, tmp_path / "-x.yaml")
    monkeypatch.chdir(tmp_path)
    r = vmflow.run("-x.yaml", tmp_path / "dash", set=SHORT, max_steps=3)
    assert r.summary["steps"] == 3
    with pytest.raises(vmflow.Error, match="NUL"):
        vmflow.run(CHANNEL, tmp_path / "nul", set={"seed": "1\0 9"})
    with pytest.raises(vmflow.Error, match="not a folder name"):
        vmflow.Run(None)
    with pytest.raises(vmflow.Error, match="not a folder name"):
        vmflow.Sweep(3.5)


def test_wrong_arguments_raise_vmflow_error(channel_run, tmp_path):
    """the documented exception, never a raw TypeError / AttributeError / OSError"""
    st = channel_run.final
    calls = [
        lambda: channel_run.table(3),
        lambda: vmflow.State.load(None),
        lambda: vmflow.State.load(tmp_path),  # a folder
        lambda: vmflow.State("x", [[0, 0]], [[0, 0, 0]], st.box),
        lambda: st.save(None),
        lambda: vmflow.run(CHANNEL, tmp_path / "a", set=3),
        lambda: vmflow.run(CHANNEL, tmp_path / "b", set=[None]),
        lambda: vmflow.run(CHANNEL, tmp_path / "c", max_steps="x"),
        lambda: vmflow.run(CHANNEL, tmp_path / "d", max_steps=0.5),
        lambda: vmflow.Simulation(CHANNEL, set=3),
        lambda: vmflow.Simulation(CHANNEL, set=SHORT, out=3),
        lambda: vmflow.Simulation(CHANNEL, set=SHORT).run_until("soon"),
    ]
    for k, call in enumerate(calls):
        with pytest.raises(vmflow.Error):
            call()
    assert sorted(os.listdir(tmp_path)) == []


def test_not_a_run_folder(tmp_path):
    with pytest.raises(vmflow.Error, match="no such run folder"):
        vmflow.Run(tmp_path / "missing")
    with pytest.raises(vmflow.Error, match="no summary.json"):
        vmflow.Run(tmp_path).summary


def test_sweep_results(tmp_path):
    cli("sweep", "expand", os.path.join(SRC, "tests", "data", "tiny_sweep.yaml"), "-o", tmp_path)
    sw = vmflow.Sweep(tmp_path)
    runs = sw.runs()
    assert len(runs) == 4
    for r in runs[:3]:  # the last stays pending
        vmflow.run(os.path.join(r.folder, "pipeline.yaml"), r.folder)
    df = sw.results()
    assert len(df) == 4 and list(df["status"]) == ["done"] * 3 + ["pending"]
    assert sorted(set(df["forces.1.zeta"])) == [0.05, 0.1] and set(df["seed"]) == {1, 2}
    assert np.isfinite(df["msd_beta"][:3]).all() and np.isnan(df["msd_beta"][3])
    with pytest.raises(vmflow.Error, match="no sweep.tsv"):
        vmflow.Sweep(tmp_path / "runs")


def test_sweep_values_read_once():
    # one reading of a sweep.tsv field for Sweep.results() and the plots; the cases where
    # the two readings used to differ: digits were 1.0 in the plots, "1E3" an int in
    # results(), and " 1", "1_000", "inf", "nan" numbers to both, though vmflow reads none
    from vmflow.run import _number
    from vmflow.plot import _number as plot_number, _sort_key
    assert plot_number is _number
    cases = {"1": 1, "-3": -3, "0": 0, "0.1": 0.1, "1e-05": 1e-05, "1E3": 1000.0, ".5": 0.5,
             "5.": 5.0, "-0.25": -0.25, " 1": " 1", "1_000": "1_000", "inf": "inf",
             "nan": "nan", "0x10": "0x10", "true": "true", "[48, 14]": "[48, 14]", "": ""}
    for text, want in cases.items():
        got = _number(text)
        assert got == want and type(got) is type(want), (text, got)
    # numbers sort as numbers whether written as ints or floats, text after them
    assert sorted(["10", "a", "9", "1.5", "b"], key=_sort_key) == ["1.5", "9", "10", "a", "b"]


def test_sweep_tsv_read_once(tmp_path):
    # the plots read a sweep folder through Sweep: its checks hold for them too
    from vmflow import plot
    tsv = tmp_path / "sweep.tsv"
    tsv.write_text("name\tforces.1.zeta\nzeta=0.1\t0.1\nzeta=0.2\t\"0.2\"\n")
    sw = vmflow.Sweep(tmp_path)
    assert sw.rows() == [{"name": "zeta=0.1", "forces.1.zeta": "0.1"},
                         {"name": "zeta=0.2", "forces.1.zeta": "0.2"}]
    assert sw.folder_of(sw.rows()[1]) == os.path.join(str(tmp_path), "runs", "zeta=0.2")
    skipped = []
    assert plot.sweep_runs([tmp_path], warn=skipped.append) == [] and len(skipped) == 2
    assert "zeta=0.2: no such run folder" in skipped[1]
    tsv.write_text("zeta\n0.1\n")
    for read in (lambda: vmflow.Sweep(tmp_path), lambda: plot.sweep_runs([tmp_path])):
        with pytest.raises(vmflow.Error, match="line 1: expected a header starting with 'name'"):
            read()
    tsv.unlink()
    os.mkfifo(tsv)
    for read in (lambda: vmflow.Sweep(tmp_path), lambda: plot.sweep_runs([tmp_path])):
        with pytest.raises(vmflow.Error, match="sweep.tsv: not a regular file"):
            read()
