"""The tutorial notebook runs from top to bottom without an error (nbclient), and is
committed without outputs."""
import os

import nbformat
import pytest

from conftest import SRC

NB = os.path.join(SRC, "examples", "tutorial.ipynb")


def test_committed_without_outputs():
    nb = nbformat.read(NB, as_version=4)
    for c in nb.cells:
        if c.cell_type == "code":
            assert not c.outputs and c.execution_count is None, c.source[:60]


def test_tutorial_executes(tmp_path, monkeypatch):
    nbclient = pytest.importorskip("nbclient")
    monkeypatch.setenv("VMFLOW_OUT", str(tmp_path))
    monkeypatch.setenv("MPLBACKEND", "Agg")
    nb = nbformat.read(NB, as_version=4)
    # 900 s a cell: a hang's limit for a loaded CI runner (its sweep cell runs six runs
    # one after another); nbclient says the cell timed out when it fires
    client = nbclient.NotebookClient(nb, timeout=900, kernel_name="python3",
                                     resources={"metadata": {"path": os.path.dirname(NB)}})
    client.execute()  # raises CellExecutionError, naming the cell, on any error
    assert os.path.exists(tmp_path / "internal" / "tissue.h5")
    assert len(os.listdir(tmp_path / "sweep" / "runs")) == 6
