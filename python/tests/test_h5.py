"""The h5 observer's file, read with h5py alone (the layout of docs/state-format.md)."""
import json
import os
import shutil

import h5py
import numpy as np
import yaml

from conftest import CHANNEL, SHORT, cli, sets


def test_layout_with_h5py_only(channel_run):
    path = os.path.join(channel_run.folder, "tissue.h5")
    final = json.load(open(os.path.join(channel_run.folder, "state_final.json")))
    with h5py.File(path, "r") as f:
        assert f.attrs["vmflow_h5"][0] == 1
        nv, nc = int(f.attrs["vertices"][0]), int(f.attrs["cells"][0])
        assert (nv, nc) == (len(final["vertices"]), len(final["cells"]))
        assert list(f.attrs["box"]) == [final["box"]["lx"], final["box"]["ly"]]
        pipe = yaml.safe_load(f.attrs["pipeline"])
        assert pipe["tissue"]["cells"] == [12, 6]
        t = f["time"][:]
        assert np.array_equal(t, np.arange(0, 41, 2.0)) and list(f["step"][:3]) == [0, 200, 400]
        F = len(t)
        for name, shape in (("positions", (F, nv, 2)), ("velocities", (F, nv, 2)),
                            ("forces", (F, nv, 2)), ("images", (F, nv, 2)),
                            ("cell_centres", (F, nc, 2)), ("cell_types", (F, nc)),
                            ("cell_offsets", (F, nc + 1)), ("frame_start", (F,)),
                            ("fixed", (nv,))):
            assert f[name].shape == shape, name
        assert f["positions"].compression == "gzip" and f["positions"].chunks is not None
        # the last frame is the final state: positions, velocities, topology
        assert np.array_equal(f["positions"][-1], np.array(final["vertices"]))
        assert np.array_equal(f["velocities"][-1], np.array(final["velocity"]))
        offs, start = f["cell_offsets"][-1], f["frame_start"][-1]
        flat = f["cell_vertices"][start:start + offs[-1]]
        cells = [list(flat[offs[c]:offs[c + 1]]) for c in range(nc)]
        assert cells == final["cells"]
        # T1s rewired the cells between the first and last frames
        o0 = f["cell_offsets"][0]
        first = f["cell_vertices"][:o0[-1]]
        assert not (np.array_equal(o0, offs) and np.array_equal(first, flat))
        assert list(f["fixed"][:]) == final["fixed"]
        # no self_propulsion: no polarity angles, no dataset for them
        assert "polarity" not in f and "polarity" not in final
        # centres are unwrapped: continuous in time (no jump by a box length)
        c = f["cell_centres"][:]
        assert np.abs(np.diff(c[:, :, 0], axis=0)).max() < 0.5 * final["box"]["lx"]


def test_resumed_run_has_identical_datasets(tmp_path):
    """A run stopped after its checkpoint and resumed writes the same datasets as one
    never stopped (the file itself may differ in layout: HDF5 reuses freed space)."""
    over = dict(SHORT, checkpoint={"every": 1500},
                observers=[{"plugin": "h5", "interval": 1}, {"plugin": "log", "every": 100}])
    cli("run", CHANNEL, "-o", tmp_path / "ref", "-q", *sets(over))
    # stop after 2100 steps: the checkpoint is at 1500; the frames after it are redone
    cli("run", CHANNEL, "-o", tmp_path / "cut", "-q", "--max-steps", 2100, *sets(over))
    with h5py.File(tmp_path / "cut" / "tissue.h5", "r") as f:
        assert f["time"][-1] == 21
    cli("run", "--resume", tmp_path / "cut", "-q")
    with h5py.File(tmp_path / "ref" / "tissue.h5", "r") as a, \
            h5py.File(tmp_path / "cut" / "tissue.h5", "r") as b:
        assert sorted(a) == sorted(b)
        for name in a:
            assert np.array_equal(a[name][:], b[name][:]), name
        assert a.attrs["pipeline"] == b.attrs["pipeline"]


def test_bad_file_name_is_refused(tmp_path):
    p = cli("run", CHANNEL, "-o", tmp_path / "x", "-q",
            *sets(dict(SHORT, observers=[{"plugin": "h5", "file": "../escape.h5"}])), check=False)
    assert p.returncode != 0 and "expected a file name (no folders)" in p.stderr


MOTILE = os.path.join(os.path.dirname(CHANNEL), "motile_tissue.yaml")
MOTILE_SHORT = {"tissue.cells": [8, 8], "stages.0.until": 1, "stages.1.until": 3,
                "integrator": {"plugin": "euler", "dt": 0.01}}


def test_polarity_angles(tmp_path):
    """self_propulsion's polarity angles are a dataset of every frame: the last frame's
    are the final state's, they diffuse between frames, read_frames gives them to each
    State, and a resumed run writes the same ones."""
    from vmflow.h5 import read_frames
    over = dict(MOTILE_SHORT, checkpoint={"every": 120},
                observers=[{"plugin": "h5", "interval": 0.1}])
    cli("run", MOTILE, "-o", tmp_path / "ref", "-q", *sets(over))
    final = json.load(open(tmp_path / "ref" / "state_final.json"))
    with h5py.File(tmp_path / "ref" / "tissue.h5", "r") as f:
        pol = f["polarity"][:]
        assert pol.shape == (31, 64) and pol.dtype == np.float64
        assert np.array_equal(pol[-1], np.array(final["polarity"]))
        # Dr = 1 over dt = 0.1 between frames: increments of rms sqrt(2 Dr dt) = 0.45
        rms = np.sqrt(np.mean(np.diff(pol, axis=0) ** 2))
        assert 0.35 < rms < 0.55, rms
    frames = read_frames(tmp_path / "ref" / "tissue.h5")
    assert len(frames) == 31
    assert np.array_equal(frames[-1].polarity, pol[-1])
    assert np.array_equal(frames[0].polarity, pol[0])
    # stopped after 200 steps (the checkpoint at 120), resumed: the same datasets
    cli("run", MOTILE, "-o", tmp_path / "cut", "-q", "--max-steps", 200, *sets(over))
    cli("run", "--resume", tmp_path / "cut", "-q")
    with h5py.File(tmp_path / "ref" / "tissue.h5", "r") as a, \
            h5py.File(tmp_path / "cut" / "tissue.h5", "r") as b:
        assert sorted(a) == sorted(b)
        for name in a:
            assert np.array_equal(a[name][:], b[name][:]), name
