"""The runs of a sweep folder that have a summary, for the bench scripts (validate_fast.py,
run_cost.py, study_cost.py): one (sweep.tsv row, summary.json, run folder) per run; runs
not run yet, or whose summary is unreadable, are left out."""
import csv
import json
import os


def runs(d):
    out = []
    with open(os.path.join(d, "sweep.tsv"), newline="") as f:
        for row in csv.DictReader(f, delimiter="\t"):
            rd = os.path.join(d, "runs", row["name"])
            try:
                with open(os.path.join(rd, "summary.json")) as sf:
                    s = json.load(sf)
            except (OSError, ValueError):
                continue  # not run yet
            out.append((row, s, rd))
    return out
