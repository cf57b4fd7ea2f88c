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
