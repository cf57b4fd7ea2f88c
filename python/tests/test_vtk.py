"""VTK files: binary (appended, zlib) by default, text on request, both read by VTK."""
import json
import os

import numpy as np
import pytest

from conftest import CHANNEL, SHORT, cli, sets

vtk = pytest.importorskip("vtk")
from vtk.util.numpy_support import vtk_to_numpy  # noqa: E402


def read(path):
    r = vtk.vtkXMLPolyDataReader()
    r.SetFileName(str(path))
    r.Update()
    return r.GetOutput()


@pytest.mark.parametrize("fmt", ["binary", "ascii"])
def test_vtk_reader_opens_and_values_match(tmp_path, fmt):
    out = tmp_path / fmt
    cli("run", CHANNEL, "-o", out, "-q",
        *sets(dict(SHORT, observers=[{"plugin": "vtk", "interval": 20, "format": fmt}])))
    final = json.load(open(out / "state_final.json"))
    frames = sorted(os.listdir(out / "vtk"))
    assert frames == ["frame_000000.vtp", "frame_000001.vtp", "frame_000002.vtp"]
    head = open(out / "vtk" / frames[-1], "rb").read(400)
    assert (b"vtkZLibDataCompressor" in head) == (fmt == "binary")
    pd = read(out / "vtk" / frames[-1])
    nc = len(final["cells"])
    assert pd.GetNumberOfCells() == nc
    assert pd.GetNumberOfPoints() == sum(len(c) for c in final["cells"])
    vid = vtk_to_numpy(pd.GetPointData().GetArray("vertex"))
    vel = vtk_to_numpy(pd.GetPointData().GetArray("velocity"))[:, :2]
    tol = 0 if fmt == "binary" else 1e-8  # binary keeps every bit; text 9 digits
    assert np.abs(vel - np.array(final["velocity"])[vid]).max() <= tol * max(1, np.abs(vel).max())
    assert vtk_to_numpy(pd.GetFieldData().GetArray("TIME"))[0] == 40
    area = vtk_to_numpy(pd.GetCellData().GetArray("area"))
    assert area.shape == (nc,) and (area > 0).all()
    assert set(vtk_to_numpy(pd.GetCellData().GetArray("wall"))) == {0, 1}


def test_binary_is_smaller(tmp_path):
    sizes = {}
    for fmt in ("binary", "ascii"):
        cli("run", CHANNEL, "-o", tmp_path / fmt, "-q",
            *sets(dict(SHORT, observers=[{"plugin": "vtk", "interval": 20, "format": fmt}])))
        sizes[fmt] = os.path.getsize(tmp_path / fmt / "vtk" / "frame_000002.vtp")
    assert sizes["binary"] < 0.5 * sizes["ascii"]


def test_polarity_cell_arrays(tmp_path):
    """With self_propulsion each frame has the cells' polarity angles and their unit
    vectors as cell data (the final frame's are the final state's); without, neither."""
    motile = os.path.join(os.path.dirname(CHANNEL), "motile_tissue.yaml")
    out = tmp_path / "m"
    cli("run", motile, "-o", out, "-q",
        *sets({"tissue.cells": [8, 8], "stages.0.until": 0.5, "stages.1.until": 1,
               "integrator": {"plugin": "euler", "dt": 0.01},
               "observers": [{"plugin": "vtk", "interval": 1}]}))
    final = json.load(open(out / "state_final.json"))
    cd = read(out / "vtk" / "frame_000001.vtp").GetCellData()
    th = vtk_to_numpy(cd.GetArray("polarity"))
    assert np.array_equal(th, np.array(final["polarity"]))
    n = vtk_to_numpy(cd.GetArray("polarity_direction"))
    assert n.shape == (64, 3)
    assert np.allclose(n[:, 0], np.cos(th)) and np.allclose(n[:, 1], np.sin(th))
    assert not n[:, 2].any()
    first = read(out / "vtk" / "frame_000000.vtp").GetCellData()
    assert not np.array_equal(vtk_to_numpy(first.GetArray("polarity")), th)
    # a channel without self_propulsion: no polarity arrays
    cli("run", CHANNEL, "-o", tmp_path / "c", "-q",
        *sets(dict(SHORT, observers=[{"plugin": "vtk", "interval": 40}])))
    cd = read(tmp_path / "c" / "vtk" / "frame_000001.vtp").GetCellData()
    assert cd.GetArray("polarity") is None and cd.GetArray("polarity_direction") is None
    assert cd.GetArray("area") is not None
