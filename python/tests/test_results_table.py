"""tools/results_table.py: summaries side by side, saying what is null and why, and timing a
resumed run whose build counted its last invocation only from its log.csv (a lower bound)."""
import json
import os
import subprocess
import sys

from conftest import SRC


def _table(*args):
    p = subprocess.run([sys.executable, os.path.join(SRC, "tools", "results_table.py")]
                       + [str(a) for a in args], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    return {line.split(" | ")[0][2:]: line.split(" | ")[1:] for line in p.stdout.splitlines()[2:]}


def test_nulls_missing_and_lower_bounds(tmp_path):
    old, new = tmp_path / "old", tmp_path / "new"
    old.mkdir()
    new.mkdir()
    # old: resumed once, its summary the last invocation's 250 s of the run's 1000 + 250
    (old / "summary.json").write_text(json.dumps({"status": "finished", "steps": 5000,
                                                  "wall_seconds": 250.0, "steps_per_second": 8.0,
                                                  "msd_beta": None, "msd_beta_reason": "window too short"}))
    (old / "log.csv").write_text("time,step,wall_seconds\n0,0,0\n10,1000,1000\n20,2000,50\n30,3000,250\n")
    # new: its summary counts both invocations (1300 >= 1000 + 250)
    (new / "summary.json").write_text(json.dumps({"status": "finished", "steps": 5000,
                                                  "wall_seconds": 1300.0, "steps_per_second": 3.85,
                                                  "msd_beta": 1.9}))
    (new / "log.csv").write_text("time,step,wall_seconds\n0,0,0\n10,1000,1000\n20,2000,50\n30,3000,250\n")
    t = _table("old=%s" % (old / "summary.json"), "new=%s" % (new / "summary.json"))
    assert t["wall time (s)"] == [">= 1250", "1300 |"], t
    assert t["steps per second"] == ["<= 4", "3.85 |"], t
    assert t["MSD exponent beta"] == ["null (window too short)", "1.9 |"], t
    assert t["MSD class"] == ["-", "- |"], t
