"""A run's output folder, a sweep's folder, and running a pipeline with the command line."""
import csv
import glob
import io
import json
import os
import re
import stat
import subprocess

import numpy as np
import pandas as pd
import yaml

from . import _find
from .errors import Error
from .state import State


def _read_regular(path, what):
    """The bytes of a file vmflow wrote; vmflow.Error if it cannot be opened or is not a
    regular file (a FIFO is refused, not waited on), `what` saying what vmflow writes there."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
    except OSError as e:
        raise Error("%s: cannot read: %s" % (path, e.strerror)) from None
    with os.fdopen(fd, "rb") as f:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            raise Error("%s: not a regular file; vmflow writes %s there" % (path, what))
        return f.read()


def read_json_object(path):
    """A JSON file vmflow wrote (summary.json) as a dict; vmflow.Error if it is not a regular
    file (a FIFO is refused, not waited on), not JSON, or not a JSON object."""
    text = _read_regular(path, "a JSON object")
    try:
        s = json.loads(text)
    except ValueError as e:
        raise Error("%s: not valid JSON (%s)" % (path, e)) from None
    if not isinstance(s, dict):
        raise Error("%s: not a JSON object; vmflow writes a JSON object there" % path)
    return s


class Run:
    """The outputs of one `vmflow run` (a folder), read without the vmflow binary.

    .summary   dict of summary.json
    .pipeline  dict of pipeline.resolved.yaml (every parameter that was used)
    .tables()  names of the observers' CSV tables ("msd", "profile_rows", ...)
    .table(n)  one table as a pandas DataFrame
    .states()  every saved state in time order (the state observer's JSON files, the h5
               observer's frames, state_final.json)
    .final     state_final.json as a State
    .h5        path of the h5 observer's file, or None
    """

    def __init__(self, folder):
        try:
            folder = os.fspath(folder)
            there = os.path.isdir(folder)
        except (TypeError, ValueError) as e:
            raise Error("Run(%r): not a folder name (%s)" % (folder, e)) from None
        if not there:
            raise Error("%s: no such run folder" % folder)
        self.folder = folder
        self._summary = self._pipeline = None

    def _path(self, name):
        return os.path.join(self.folder, name)

    def __repr__(self):
        return "Run(%r)" % self.folder

    @property
    def summary(self):
        if self._summary is None:
            p = self._path("summary.json")
            if not os.path.lexists(p):
                raise Error("%s: no summary.json (the run has not finished, or never started)"
                            % self.folder)
            self._summary = read_json_object(p)
        return self._summary

    @property
    def pipeline(self):
        if self._pipeline is None:
            p = self._path("pipeline.resolved.yaml")
            if not os.path.exists(p):
                raise Error("%s: no pipeline.resolved.yaml: not a vmflow run folder"
                            % self.folder)
            try:
                with open(p) as f:
                    self._pipeline = yaml.safe_load(f)
            except (OSError, ValueError, yaml.YAMLError) as e:
                raise Error("%s: cannot read: %s" % (p, e)) from None
        return self._pipeline

    def value(self, path):
        """A value of the resolved pipeline by dotted path: "forces.1.zeta"."""
        return lookup(self.pipeline, path)

    def tables(self):
        return sorted(os.path.splitext(os.path.basename(p))[0]
                      for p in glob.glob(self._path("*.csv")))

    def table(self, name):
        """The CSV table `name` ("msd" or "msd.csv") as a DataFrame; empty fields are NaN."""
        if not isinstance(name, str):
            raise Error("table(%r): expected a table's name, e.g. \"msd\"" % (name,))
        base = name[:-4] if name.endswith(".csv") else name
        p = self._path(base + ".csv")
        if not os.path.exists(p):
            raise Error("%s: no table %s (tables here: %s)"
                        % (self.folder, base, ", ".join(self.tables()) or "none"))
        try:
            return pd.read_csv(p)
        except (OSError, ValueError) as e:  # pandas' parser errors are ValueErrors
            raise Error("%s: cannot read the table: %s" % (p, e)) from None

    @property
    def final(self):
        return State.load(self._path("state_final.json"))

    @property
    def h5(self):
        files = sorted(glob.glob(self._path("*.h5")))
        return files[0] if files else None

    def states(self):
        """Every saved state, in time order: JSON states first where two share a time."""
        found = {}
        for p in glob.glob(self._path(os.path.join("states", "state_*.json"))):
            s = State.load(p)
            found.setdefault(s.time, s)
        if self.h5:
            from .h5 import read_frames
            for s in read_frames(self.h5):
                found.setdefault(s.time, s)
        if os.path.exists(self._path("state_final.json")):
            s = self.final
            found.setdefault(s.time, s)
        return [found[t] for t in sorted(found)]


def lookup(tree, path):
    """tree["forces"][1]["zeta"] for "forces.1.zeta"."""
    for part in str(path).split("."):
        try:
            tree = tree[int(part)] if isinstance(tree, list) else tree[part]
        except (KeyError, IndexError, ValueError, TypeError):
            raise Error("no %s in the pipeline (stuck at %r)" % (path, part)) from None
    return tree


_WHOLE = re.compile(r"[+-]?[0-9]+\Z")
_DECIMAL = re.compile(r"[+-]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][+-]?[0-9]+)?\Z")


def _number(text):
    """A sweep.tsv field as the number it writes: an int when it is digits only ("10", "-3"),
    a float when it has a point or an exponent ("0.1", "1e-05", "1E3"); any other text ("a",
    "[48, 14]", "true", "inf", " 1", "1_000") is returned as it is, as vmflow reads none of
    those as a number. The one reading of sweep values, for Sweep.results() and the plots."""
    if isinstance(text, str):
        if _WHOLE.match(text):
            return int(text)
        if _DECIMAL.match(text):
            return float(text)
    return text


class Sweep:
    """A folder made by `vmflow sweep expand` (sweep.tsv, runs/NAME/)."""

    def __init__(self, folder):
        try:
            self.folder = folder = os.fspath(folder)
            tsv = os.path.join(folder, "sweep.tsv")
            there = os.path.exists(tsv)
        except (TypeError, ValueError) as e:
            raise Error("Sweep(%r): not a folder name (%s)" % (folder, e)) from None
        if not there:
            raise Error("%s: no sweep.tsv: not a folder made by `vmflow sweep expand`" % folder)
        text = _read_regular(tsv, "the table of a sweep's runs")
        try:
            f = io.StringIO(text.decode(), newline="")
            rows = list(csv.DictReader(f, delimiter="\t"))
        except (ValueError, csv.Error) as e:
            raise Error("%s: cannot read: %s" % (tsv, e)) from None
        if rows and "name" not in rows[0]:
            raise Error("%s: line 1: expected a header starting with 'name'" % tsv)
        self._rows = rows

    def rows(self):
        """sweep.tsv: one dict per run, its column names to their text."""
        return [dict(r) for r in self._rows]

    def folder_of(self, row):
        """The folder of the run of a row of rows()."""
        return os.path.join(self.folder, "runs", row["name"])

    def runs(self):
        return [Run(self.folder_of(r)) for r in self._rows]

    def results(self):
        """One row per run: name, a column per varied key (numbers where they are), status
        (done, pending, or the summary's own when it did not finish: failed, interrupted,
        stopped), then a column per summary value of the runs that have a summary (those
        of a run that did not finish are not the protocol's measurements: select
        status == "done" for them)."""
        rows = []
        for r in self._rows:
            row = {k: (v if k == "name" else _number(v)) for k, v in r.items()}
            p = os.path.join(self.folder, "runs", r["name"], "summary.json")
            if os.path.lexists(p):
                s = read_json_object(p)
                row["status"] = "done" if s.get("status") == "finished" else s.get("status")
                for k, v in s.items():
                    if k not in row and k != "vmflow_summary":
                        row[k] = np.nan if v is None else v
            else:
                row["status"] = "pending"
            rows.append(row)
        return pd.DataFrame(rows)


def run(config, out, set=None, state=None, max_steps=None, quiet=True, overwrite=False):
    """Run a pipeline with the vmflow command line into folder `out` and return its Run.

    set: overrides, a dict {"forces.1.zeta": 0.2} or a list of "key=value" strings (values
    are YAML); state: a JSON state file to start from; overwrite: `out` may hold an earlier
    run, whose files (only those) are removed first (vmflow run --overwrite; without it a
    folder holding another run is refused). A pipeline with errors raises vmflow.Error
    whose message is vmflow's file:line:col diagnostics."""
    config = os.fspath(config) if isinstance(config, os.PathLike) else str(config)
    if config.startswith("-"):  # a file name, never an option
        config = os.path.join(".", config)
    cmd = [_find.executable(), "run", config, "-o", str(out)]
    if overwrite:
        cmd.append("--overwrite")
    for kv in _sets(set):
        cmd += ["--set", kv]
    if state is not None:
        if isinstance(state, State):
            raise Error("run(state=...) takes a file; save the State first (State.save)")
        cmd += ["--state", str(state)]
    if max_steps is not None:
        cmd += ["--max-steps", str(whole_steps(max_steps, "run(max_steps)"))]
    if quiet:
        cmd.append("-q")
    for a in cmd:
        if "\0" in a:  # a command line cannot hold one: it would be cut there
            raise Error("run: %r holds a NUL byte" % a)
    try:
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    except OSError as e:
        raise Error("cannot start %s: %s" % (cmd[0], e)) from None
    if p.returncode != 0:
        closing = ("vmflow: outputs in", "vmflow: no outputs in")
        msg = "\n".join(l for l in p.stderr.splitlines() if not l.startswith(closing)).strip()
        raise Error(msg or "vmflow run exited with status %d" % p.returncode)
    return Run(str(out))


def whole_steps(n, what):
    """n as a whole number of steps >= 0 (a float only when it is whole: 1e3); vmflow.Error
    otherwise (0.9, "3", True, -1)"""
    import operator
    if isinstance(n, bool):
        raise Error("%s: %r is not a number of steps" % (what, n))
    try:
        k = operator.index(n)
    except TypeError:
        if isinstance(n, float) and n.is_integer():
            k = int(n)
        else:
            raise Error("%s: %r is not a whole number of steps" % (what, n)) from None
    if k < 0:
        raise Error("%s: n = %d must be >= 0" % (what, k))
    return k


def _sets(set):
    """--set texts from a dict or a list of "key=value" strings."""
    if set is None:
        return []
    if isinstance(set, dict):
        return ["%s=%s" % (k, _yaml_value(v)) for k, v in set.items()]
    if isinstance(set, str):
        return [set]
    if not isinstance(set, (list, tuple)) or not all(isinstance(s, str) for s in set):
        raise Error("set=%r: expected a dict {key: value} or a list of \"key=value\" strings"
                    % (set,))
    return list(set)


def _yaml_value(v):
    if isinstance(v, str):
        return v
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float, np.integer, np.floating)):
        return repr(float(v)) if isinstance(v, (float, np.floating)) else str(int(v))
    return json.dumps(v)  # lists and maps: JSON is YAML flow syntax
