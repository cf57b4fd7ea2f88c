"""tools/before_after_table.py: the same sweep by two builds, compared seed by seed and in
standard errors (docs/physics.md, "The physics unchanged")."""
import json
import math
import os
import re
import subprocess
import sys

from conftest import SRC


def _tool(*args):
    return subprocess.run([sys.executable, os.path.join(SRC, "tools", "before_after_table.py")]
                          + [str(a) for a in args], capture_output=True, text=True)


def _run(sweep, name, **s):
    d = sweep / "runs" / name
    d.mkdir(parents=True)
    summary = {"vmflow_summary": 1, "status": "finished", "time": 100, "classification": "ballistic",
               "watchdog_defects": 0}
    summary.update(s)
    (d / "summary.json").write_text(json.dumps(summary))


def _row(out, label):
    for line in out.splitlines():
        if line.startswith("| " + label + " |"):
            # cells split at the pipes a label does not escape (\\|v_bar\\|)
            return [c.strip() for c in re.split(r"(?<!\\)\|", line.strip()[1:-1])]
    raise AssertionError("no row %r in:\n%s" % (label, out))


def test_difference_in_two_standard_errors_seed_by_seed(tmp_path):
    b, a = tmp_path / "before", tmp_path / "after"
    for seed, (bb, ba) in enumerate([(1.0, 1.3), (1.2, 1.5), (1.4, 1.4)], start=1):
        _run(b, "seed=%d" % seed, seed=seed, msd_beta=bb, t1_count=1000 * seed, v_bar=-0.02)
        _run(a, "seed=%d" % seed, seed=seed, msd_beta=ba, t1_count=1000 * seed, v_bar=0.02)
    p = _tool(b, a)
    assert p.returncode == 0, p.stderr
    beta = _row(p.stdout, "beta")
    assert beta[1] == "1 / 1.3" and beta[3] == "1.4 / 1.4", beta
    # before: mean 1.2, s.e. 0.2/sqrt(3); after: mean 1.4, s.e. 0.1/sqrt(3)
    se_b, se_a = 0.2 / math.sqrt(3), 0.1 / math.sqrt(3)
    assert beta[5] == "%.2g" % (0.2 / (2 * math.sqrt(se_b ** 2 + se_a ** 2))), beta
    # the T1 rate is t1_count over the simulated time, the same on both sides; |v_bar|'s sign
    # does not count
    assert _row(p.stdout, "T1s per unit time")[5] == "0", p.stdout
    assert _row(p.stdout, "\\|v_bar\\|")[4] == "0.02 +- 0 / 0.02 +- 0", p.stdout
    assert _row(p.stdout, "\\|v_bar\\|")[5] == "0 (identical)", p.stdout
    # beta differs by 0.2 against a combined 2 s.e. of ~0.26: within; no theta recorded
    assert "Within 2 standard errors" in p.stdout
    assert _row(p.stdout, "<theta~>")[5] == "n/a" and "Not compared" in p.stdout, p.stdout


def test_beyond_two_standard_errors_and_what_is_left_out_are_said(tmp_path):
    b, a = tmp_path / "before", tmp_path / "after"
    for seed in (1, 2, 3):
        _run(b, "seed=%d" % seed, seed=seed, msd_beta=1.0 + 0.01 * seed)
        _run(a, "seed=%d" % seed, seed=seed, msd_beta=1.5 + 0.01 * seed)
    # a run still going and a failed one: named, not counted
    (a / "runs" / "seed=4").mkdir()
    _run(a, "seed=5", seed=5, msd_beta=9.0, status="failed")
    # a summary that says finished of a run stopped before its end (edited by hand)
    _run(a, "seed=6", seed=6, msd_beta=9.0, stopped_by="--max-steps")
    p = _tool(b, a)
    assert p.returncode == 0, p.stderr
    assert "Beyond 2 standard errors: beta." in p.stdout, p.stdout
    assert "seed=4 (after): no summary.json" in p.stdout
    assert "seed=5 (after): status failed, not finished" in p.stdout
    assert 'seed=6 (after): says finished but was stopped by "--max-steps"' in p.stdout, p.stdout
    assert "9" not in _row(p.stdout, "beta")[4], p.stdout


def test_bad_input_is_named(tmp_path):
    b, a = tmp_path / "before", tmp_path / "after"
    _run(b, "x", seed=1, msd_beta=1.0)
    _run(b, "y", seed=1, msd_beta=1.1)
    _run(a, "x", seed=1, msd_beta=1.0)
    p = _tool(b, a)
    assert p.returncode != 0 and "seed 1 given twice on the before side" in p.stderr, p.stderr
    empty = tmp_path / "empty"
    empty.mkdir()
    (empty / "sweep.tsv").write_text("name\tseed\n")
    p = _tool(a, empty)
    assert p.returncode != 0 and "no finished run on the after side" in p.stderr, p.stderr
    p = _tool(a, tmp_path / "nowhere")
    assert p.returncode != 0 and "neither a run folder" in p.stderr and "nowhere" in p.stderr, p.stderr
    p = _tool(a, a, "--names", "old")
    assert p.returncode != 0 and "expected two names" in p.stderr, p.stderr


def test_a_value_that_is_not_a_finite_number_is_named(tmp_path):
    b = tmp_path / "before"
    for seed in (1, 2):
        _run(b, "seed=%d" % seed, seed=seed, msd_beta=1.0 + 0.1 * seed)
    # NaN (Python's json reads it) fell through every comparison and was counted within 2
    # s.e.; a string and a list stopped the tool with a traceback; true counted as 1
    for i, (key, bad) in enumerate([("msd_beta", "NaN"), ("msd_beta", '"1.1"'),
                                    ("time", "Infinity"), ("theta_folded", "true")]):
        a = tmp_path / ("after%d" % i)
        _run(a, "seed=1", seed=1, msd_beta=1.1)
        d = a / "runs" / "seed=2"
        d.mkdir(parents=True)
        (d / "summary.json").write_text('{"status": "finished", "seed": 2, "msd_beta": 1.2, '
                                        '"time": 100, "%s": %s}' % (key, bad))
        p = _tool(b, a)
        assert p.returncode == 1 and "Traceback" not in p.stderr, p.stderr
        assert str(d / "summary.json") in p.stderr and "%s is %s" % (key, bad) in p.stderr, p.stderr
        assert "expected a finite number or null" in p.stderr and p.stdout == "", p.stderr
    (d / "summary.json").write_text("[1, 2]")
    p = _tool(b, a)
    assert p.returncode == 1 and "holds a JSON list: expected an object" in p.stderr, p.stderr


def test_t1_rate_from_where_the_run_began(tmp_path):
    # a run from a state begins at the state's time with no T1s counted: its rate is over
    # the time since its first log.csv row, not over the time since t = 0
    b, a = tmp_path / "before", tmp_path / "after"
    for seed in (1, 2):
        _run(b, "seed=%d" % seed, seed=seed, time=500, t1_count=50000)
        _run(a, "seed=%d" % seed, seed=seed, time=500, t1_count=9500)
        (b / "runs" / ("seed=%d" % seed) / "log.csv").write_text(
            "time,step,t1_count,wall_seconds\n0,0,0,0\n500,50000,50000,9\n")
        (a / "runs" / ("seed=%d" % seed) / "log.csv").write_text(
            "time,step,t1_count,wall_seconds\n400,0,0,0\n500,10000,9500,2\n")
    p = _tool(b, a)
    assert p.returncode == 0, p.stderr
    assert _row(p.stdout, "T1s per unit time")[1] == "100 / 95", p.stdout
    assert "no log.csv" not in p.stdout
    # without a log the run is taken to begin at t = 0, and that is said
    (a / "runs" / "seed=1" / "log.csv").unlink()
    p = _tool(b, a)
    assert _row(p.stdout, "T1s per unit time")[1] == "100 / 19", p.stdout
    assert "seed=1 (after): no log.csv with a time: its T1 rate taken from t = 0" in p.stdout, p.stdout
