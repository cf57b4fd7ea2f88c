"""Where the suite finds vmflow: VMFLOW_SOURCE_DIR and VMFLOW_BUILD_DIR (set by ctest;
defaulting to this source tree and its build/)."""
import os
import subprocess

import pytest

SRC = os.environ.get("VMFLOW_SOURCE_DIR") or os.path.abspath(
    os.path.join(os.path.dirname(__file__), "..", ".."))
BUILD = os.environ.get("VMFLOW_BUILD_DIR") or os.path.join(SRC, "build")
os.environ.setdefault("VMFLOW_BUILD_DIR", BUILD)
VMFLOW = os.path.join(BUILD, "vmflow")

# a short active channel: 12 x 6 cells, t = 20 develop + 20 measure (4000 steps); zeta =
# 0.3 makes T1s happen within it
CHANNEL = os.path.join(SRC, "configs", "channel_internal.yaml")
SHORT = {"tissue.cells": [12, 6], "stages.0.until": 20, "stages.1.until": 40,
         "forces.1.zeta": 0.3, "integrator": {"plugin": "euler", "dt": 0.01}}


def cli(*args, check=True):
    """Run the vmflow command line; returns the CompletedProcess."""
    p = subprocess.run([VMFLOW] + [str(a) for a in args], stdout=subprocess.PIPE,
                       stderr=subprocess.PIPE, text=True)
    if check and p.returncode:
        raise AssertionError("vmflow %s failed:\n%s" % (" ".join(map(str, args)), p.stderr))
    return p


def sets(d):
    """--set arguments for the command line from a dict"""
    from vmflow.run import _sets
    out = []
    for kv in _sets(d):
        out += ["--set", kv]
    return out


@pytest.fixture(scope="session")
def channel_run(tmp_path_factory):
    """One short channel run with the study's observers, states and the h5 file."""
    import vmflow
    out = tmp_path_factory.mktemp("runs") / "channel"
    obs = [{"plugin": "msd", "interval": 1, "window": "measure"},
           {"plugin": "profiles", "interval": 1, "window": "measure"},
           {"plugin": "correlations", "interval": 5, "window": "measure", "r_max": 4},
           {"plugin": "mean_velocity", "interval": 1, "window": "measure"},
           {"plugin": "state", "interval": 10},
           {"plugin": "h5", "interval": 2},
           {"plugin": "vtk", "interval": 20}]
    return vmflow.run(CHANNEL, out, set=dict(SHORT, observers=obs))
