"""State: the JSON state format read and written bit for bit."""
import json

import numpy as np
import pytest

import vmflow
from conftest import cli


def test_final_state_reads_as_arrays(channel_run):
    s = channel_run.final
    assert s.vertices.shape == (s.nv, 2) and s.vertices.dtype == float
    assert len(s.cells) == s.nc == channel_run.summary["cells"]
    assert s.nv == channel_run.summary["vertices"]
    assert s.fixed.dtype == bool and s.fixed.any() and not s.fixed.all()  # channel walls
    assert s.force is not None and s.velocity is not None
    assert s.box["periodic_x"] and not s.box["periodic_y"]
    assert (s.areas() > 0).all()  # counter-clockwise cells


def test_save_round_trips_bit_for_bit(channel_run, tmp_path):
    s = channel_run.final
    p = tmp_path / "copy.json"
    s.save(p)
    t = vmflow.State.load(p)
    assert np.array_equal(s.vertices, t.vertices) and np.array_equal(s.velocity, t.velocity)
    assert all(np.array_equal(a, b) for a, b in zip(s.cells, t.cells))
    # and vmflow reads what Python wrote: eval of both gives the same forces
    # (the state is at the run's end, t = 40: a later end lets eval take it)
    pipe, later = channel_run.folder + "/pipeline.resolved.yaml", ["--set", "stages.1.until=100"]
    cli("eval", pipe, "--state", p, "--out", tmp_path / "e1.json", *later)
    cli("eval", pipe, "--state", channel_run.folder + "/state_final.json", "--out",
        tmp_path / "e2.json", *later)
    a, b = (json.load(open(tmp_path / n)) for n in ("e1.json", "e2.json"))
    assert a["force"] == b["force"] and a["velocity"] == b["velocity"]


def test_bad_state_files_raise_error(tmp_path):
    p = tmp_path / "bad.json"
    p.write_text("{not json")
    with pytest.raises(vmflow.Error, match="cannot read a state"):
        vmflow.State.load(p)
    p.write_text('{"time": 1}')
    with pytest.raises(vmflow.Error, match="not a vmflow state file"):
        vmflow.State.load(p)
    p.write_text('{"vmflow_state": 1, "time": 0, "box": {"lx": 1, "ly": 1, "periodic_x": true, '
                 '"periodic_y": true}, "vertices": [[0, 0], [1, 0], [0, 1]], "cells": [[0, 1, 7]]}')
    with pytest.raises(vmflow.Error, match="out of range"):
        vmflow.State.load(p)


def test_save_refuses_nan(channel_run, tmp_path):
    s = channel_run.final
    s.vertices[0, 0] = np.nan
    with pytest.raises(vmflow.Error, match="non-finite"):
        vmflow.State(s.time, s.vertices, s.cells, s.box)


def test_save_refuses_nan_anywhere(channel_run, tmp_path):
    """a NaN time or box, or an infinite velocity, is never written (JSON has no NaN)"""
    for what in ("time", "lx", "velocity"):
        s = channel_run.final
        if what == "time":
            s.time = float("nan")
        elif what == "lx":
            s.box["lx"] = float("inf")
        else:
            s.velocity[3, 1] = float("inf")
        with pytest.raises(vmflow.Error, match="refusing to write"):
            s.save(tmp_path / "s.json")
        assert not list(tmp_path.iterdir())
    with pytest.raises(vmflow.Error, match="cannot write the state"):
        channel_run.final.save(tmp_path / "missing" / "s.json")


def test_the_installed_package_is_tested():
    """Under make test (tests/python.sh) vmflow comes from the venv pip installed it in."""
    import os
    venv = os.environ.get("VMFLOW_EXPECT_INSTALLED")
    if venv:
        assert os.path.realpath(vmflow.__file__).startswith(os.path.realpath(venv))
