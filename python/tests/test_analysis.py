"""vmflow.analysis (the threshold bracket, the correlation length) and the tool that plans
a campaign's refining sweep from it."""
import csv
import math
import os
import subprocess
import sys

import pytest

from conftest import SRC, cli
from vmflow.analysis import correlation_length, threshold


def test_threshold_brackets_the_smallest_majority_ballistic():
    pts = [(0.02, False)] * 3 + [(0.04, True), (0.04, True), (0.04, False)] + [(0.06, True)] * 3
    assert threshold(pts) == (0.02, 0.04)
    # one seed of three is not most of them
    assert threshold([(0.02, False), (0.04, True), (0.04, False), (0.04, False), (0.06, True)]) == (0.04, 0.06)
    # half is not more than half
    assert threshold([(0.1, True), (0.1, False), (0.2, True)]) == (0.1, 0.2)
    # outside the grid on either side
    assert threshold([(0.01, True), (0.02, True)]) == (None, 0.01)
    assert threshold([(0.01, False), (0.03, False)]) == (0.03, None)
    with pytest.raises(ValueError):
        threshold([])


def test_correlation_length_of_an_exponential_and_of_the_table_format():
    R = list(range(0, 21))
    for ell in (1.5, 4.0, 9.0):
        C = [math.exp(-r / ell) for r in R]
        # linear interpolation between bins: within one bin of the true length, and exact
        # for a straight line
        assert abs(correlation_length(R, C) - ell) < 0.05 * ell + 0.1
    assert correlation_length([0, 1, 2], [1.0, 0.5, 0.0]) == pytest.approx(1 + (0.5 - math.exp(-1)) / 0.5)
    # C(1) above 1 (docs/model.md: the bin (0, 1] holds few pairs) and empty bins are
    # skipped; the table need not carry R = 0
    assert correlation_length(["1", "2", "3"], ["1.2", "", "0.2"]) == pytest.approx(1 + (1.2 - math.exp(-1)) / 1.0 * 2)
    # never below 1/e: no length (longer than the table), not the table's end
    assert correlation_length([0, 1, 2], [1.0, 0.9, 0.8]) is None


def _write(folder, name, rows):
    with open(os.path.join(folder, name), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]), delimiter="\t" if name.endswith("tsv") else ",")
        w.writeheader()
        w.writerows(rows)


def test_refine_threshold_writes_a_sweep_inside_each_bracket(tmp_path):
    coarse = tmp_path / "coarse.yaml"
    coarse.write_text("vmflow_sweep: 1\nbase: %s\nset: {stages.0.until: 2, stages.1.until: 4}\n"
                      "vary:\n  - {key: forces.0.p0, values: [3.7, 4.0]}\n"
                      "  - {key: forces.1.zeta, values: [0.02, 0.04, 0.06]}\nseeds: 2\n"
                      % os.path.join(SRC, "configs", "channel_internal.yaml"))
    res = tmp_path / "res"
    res.mkdir()
    rows = []
    for p0 in ("3.7", "4.0"):
        for z in ("0.02", "0.04", "0.06"):
            for seed in (1, 2):
                flows = p0 == "3.7" and z != "0.02"
                rows.append({"name": "p0=%s_zeta=%s_seed=%d" % (p0, z, seed), "forces.0.p0": p0,
                             "forces.1.zeta": z, "seed": seed, "status": "finished",
                             "classification": "ballistic" if flows else "non-motile"})
    _write(str(res), "sweep.tsv", [{k: r[k] for k in ("name", "forces.0.p0", "forces.1.zeta", "seed")} for r in rows])
    _write(str(res), "results.csv", rows[:-1])
    tool = [sys.executable, os.path.join(SRC, "tools", "refine_threshold.py"), str(coarse), str(res),
            "--x", "forces.1.zeta", "--group", "forces.0.p0", "-o", str(tmp_path / "refine.yaml")]
    # a run not finished: no bracket drawn from part of the seeds
    p = subprocess.run(tool, capture_output=True, text=True)
    assert p.returncode and "1 of 12 runs" in p.stderr and not (tmp_path / "refine.yaml").exists()
    # a run that failed in an error of its own (the watchdog's stop) has ended: it is never
    # run again, so it does not hold the refinement back; it is left out of the brackets,
    # named (the 4.0 group's other seed at 0.06 still says the grid is too narrow)
    failed = dict(rows[-1], status="failed", classification="undetermined")
    _write(str(res), "results.csv", rows[:-1] + [failed])
    p = subprocess.run(tool + ["-o", str(tmp_path / "with_failed.yaml")], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert "left out of the brackets: 1 run that failed in an error of its own (p0=4.0_zeta=0.06_seed=2" in p.stdout, p.stdout
    assert "forces.0.p0 = 3.7: threshold in (0.02, 0.04]" in p.stdout
    assert "forces.0.p0 = 4: no forces.1.zeta sampled has most seeds ballistic (largest 0.06)" in p.stdout
    _write(str(res), "results.csv", rows)
    p = subprocess.run(tool + ["--step", "0.005"], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert "forces.0.p0 = 3.7: threshold in (0.02, 0.04]: new points 0.025, 0.03, 0.035" in p.stdout
    assert "forces.0.p0 = 4: no forces.1.zeta sampled has most seeds ballistic (largest 0.06): widen the grid" in p.stdout
    # the sweep it wrote expands, with the coarse file's seeds and settings
    cli("sweep", "expand", tmp_path / "refine.yaml", "-o", tmp_path / "sw")
    with open(tmp_path / "sw" / "sweep.tsv", newline="") as f:
        names = [r["name"] for r in csv.DictReader(f, delimiter="\t")]
    assert len(names) == 6 and "point=p0_3.7_zeta_0.03_seed=2" in names, names
    resolved = (tmp_path / "sw" / "runs" / "point=p0_3.7_zeta_0.03_seed=1" / "pipeline.yaml").read_text()
    assert "0.03" in resolved and "3.7" in resolved
    # never overwrites a sweep file
    p = subprocess.run(tool, capture_output=True, text=True)
    assert p.returncode and "never overwritten" in p.stderr
    # a swept value that is not a number is named, not a traceback
    rows[0]["forces.1.zeta"] = "fast"
    _write(str(res), "results.csv", rows)
    p = subprocess.run(tool[:-1] + [str(tmp_path / "other.yaml")], capture_output=True, text=True)
    assert p.returncode and "has forces.1.zeta = 'fast': expected a number" in p.stderr, p.stderr
