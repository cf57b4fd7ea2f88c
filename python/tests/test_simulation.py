"""Simulation: in process through libvmflow.so, the command line's numbers exactly."""
import json
import os

import numpy as np
import pytest

import vmflow
from conftest import CHANNEL, SHORT, SRC, cli, sets


def test_evaluate_equals_vmflow_eval(channel_run, tmp_path):
    st = os.path.join(channel_run.folder, "state_final.json")
    for model in ({"plugin": "internal", "eta": 1, "xi": 1e-5}, {"plugin": "substrate", "xi": 1}):
        # the state is at t = 40, the run's end: a later end lets eval take it
        over = dict(SHORT, dissipation=model, **{"stages.1.until": 100})
        cli("eval", CHANNEL, "--state", st, "--out", tmp_path / "fv.json", *sets(over))
        ref = vmflow.State.load(tmp_path / "fv.json")
        with vmflow.Simulation(CHANNEL, set=over, state=st) as sim:
            f, v = sim.evaluate()
        assert abs(f - ref.force).max() <= 1e-15 * abs(ref.force).max()
        assert abs(v - ref.velocity).max() <= 1e-14 * abs(ref.velocity).max()
        assert abs(v).max() > 0


def test_step_is_the_cli_trajectory_bit_for_bit(tmp_path):
    # 2500 steps cross the stage boundary at step 2000 (and many T1s)
    cli("run", CHANNEL, "-o", tmp_path / "cli", "-q", "--max-steps", 2500, *sets(SHORT))
    ref = vmflow.State.load(tmp_path / "cli" / "state_final.json")
    with vmflow.Simulation(CHANNEL, set=SHORT) as sim:
        assert sim.t == 0 and sim.stage == 0
        sim.step(1000).step(1500)
        assert sim.steps == 2500 and sim.stage == 1 and sim.t == ref.time
        s = sim.state
    assert np.array_equal(s.vertices, ref.vertices)
    assert all(np.array_equal(a, b) for a, b in zip(s.cells, ref.cells))
    assert np.array_equal(s.image, ref.image)


def test_run_until_and_the_end(tmp_path):
    with vmflow.Simulation(CHANNEL, set=SHORT) as sim:
        sim.run_until(12.5)
        assert sim.t == 12.5 and sim.steps == 1250
        sim.run_until(1e9)  # stops at the last stage's end
        assert sim.done and sim.t == 40 == sim.t_end
        sim.step(10)  # nothing left: no error, no change
        assert sim.steps == 4000


def test_observers_write_into_out(tmp_path):
    over = dict(SHORT, observers=[{"plugin": "msd", "interval": 1, "window": "measure"},
                                  {"plugin": "h5", "interval": 5}])
    with vmflow.Simulation(CHANNEL, set=over, out=tmp_path / "sim") as sim:
        sim.run_until(40)
    r = vmflow.Run(tmp_path / "sim")
    assert r.summary["status"] == "finished" and r.summary["msd_samples"] == 21
    assert len(r.table("msd")) == 20 and r.h5
    cli("run", CHANNEL, "-o", tmp_path / "cli", "-q", *sets(over))
    assert r.table("msd").equals(vmflow.Run(tmp_path / "cli").table("msd"))


def test_closed_early_is_stopped_without_a_checkpoint(tmp_path):
    """closed before the end, or left by an exception: "stopped", and no checkpoint (a
    Simulation writes none); run to the end: "finished"."""
    over = dict(SHORT, observers=[{"plugin": "log", "every": 100}])
    with vmflow.Simulation(CHANNEL, set=over, out=tmp_path / "early") as sim:
        sim.step(300)
    with pytest.raises(RuntimeError):
        with vmflow.Simulation(CHANNEL, set=over, out=tmp_path / "raised") as sim:
            sim.step(200)
            raise RuntimeError("the user's own")
    for name, steps in (("early", 300), ("raised", 200)):
        s = vmflow.Run(tmp_path / name).summary
        assert s["status"] == "stopped" and s["steps"] == steps, s
        assert s["stopped_by"] == "closed before the end"
        assert not os.path.exists(tmp_path / name / "checkpoint")
    with vmflow.Simulation(CHANNEL, set=over, out=tmp_path / "whole") as sim:
        sim.run_until(40)
    assert vmflow.Run(tmp_path / "whole").summary["status"] == "finished"
    assert not os.path.exists(tmp_path / "whole" / "checkpoint")


def test_step_counts_are_whole_and_in_range():
    with vmflow.Simulation(CHANNEL, set=SHORT) as sim:
        for bad in (0.9, "3", None, True, -1):
            with pytest.raises(vmflow.Error, match="step"):
                sim.step(bad)
        assert sim.steps == 0
        sim.step(2.0).step(np.int64(3))
        assert sim.steps == 5
        sim.step(2 ** 63)  # more than a C long: runs to the end, as it says
        assert sim.done and sim.steps == 4000
    with pytest.raises(vmflow.Error, match="NUL"):
        vmflow.Simulation(CHANNEL, set={"seed": "1\0 9"})
    with pytest.raises(vmflow.Error, match="NUL"):
        vmflow.Simulation(CHANNEL + "\0x")


def test_errors_are_clear(tmp_path):
    with pytest.raises(vmflow.Error, match=r"unknown_param.yaml:7:45: error"):
        vmflow.Simulation(os.path.join(SRC, "tests", "data", "bad", "unknown_param.yaml"))
    with pytest.raises(vmflow.Error, match="cannot read|No such file"):
        vmflow.Simulation(CHANNEL, set=SHORT, state=tmp_path / "missing.json")
    sim = vmflow.Simulation(CHANNEL, set=SHORT)
    with pytest.raises(vmflow.Error, match="n = -1"):
        sim.step(-1)
    with pytest.raises(vmflow.Error, match="not a finite time"):
        sim.run_until(float("nan"))
    sim.close()
    with pytest.raises(vmflow.Error, match="closed"):
        sim.step()


def test_state_in_and_out(tmp_path):
    with vmflow.Simulation(CHANNEL, set=SHORT) as sim:
        sim.step(300)
        s = sim.state
    # a State handed back in starts exactly there
    with vmflow.Simulation(CHANNEL, set=SHORT, state=s) as sim2:
        assert sim2.t == s.time and np.array_equal(sim2.positions, s.vertices)
