"""One tissue state: the JSON state format of docs/state-format.md as numpy arrays."""
import json
import math
import os

import numpy as np

from .errors import Error


class State:
    """A tissue at one time.

    time      model time of the positions
    vertices  (N, 2) float array, wrapped into the box along periodic directions
    cells     list of int arrays, vertex indices counter-clockwise
    fixed     (N,) bool array, True for vertices that never move (walls)
    cell_type (C,) int array
    box       dict: lx, ly, periodic_x, periodic_y
    force, velocity  (N, 2) float arrays of the last evaluation, or None
    image     (N, 2) int array of periodic images crossed (unwrapped = x + image L)
    cell_shift (C, 2) int array (docs/state-format.md), or None
    polarity  (C,) float array of the cells' polarity angles (self_propulsion), or None
    """

    def __init__(self, time, vertices, cells, box, fixed=None, cell_type=None, force=None,
                 velocity=None, image=None, cell_shift=None, polarity=None):
        try:
            self._fill(time, vertices, cells, box, fixed, cell_type, force, velocity, image,
                       cell_shift, polarity)
        except (TypeError, ValueError) as e:
            raise Error("state: %s" % e) from None
        self._check()

    def _fill(self, time, vertices, cells, box, fixed, cell_type, force, velocity, image,
              cell_shift, polarity):
        self.time = float(time)
        self.vertices = np.asarray(vertices, dtype=float).reshape(-1, 2)
        self.cells = [np.asarray(c, dtype=int) for c in cells]
        n = len(self.vertices)
        self.fixed = (np.zeros(n, bool) if fixed is None else np.asarray(fixed, dtype=bool))
        self.cell_type = (np.zeros(len(self.cells), int) if cell_type is None
                          else np.asarray(cell_type, dtype=int))
        self.box = dict(box)
        self.force = None if force is None else np.asarray(force, dtype=float).reshape(-1, 2)
        self.velocity = (None if velocity is None
                         else np.asarray(velocity, dtype=float).reshape(-1, 2))
        self.image = (np.zeros((n, 2), int) if image is None
                      else np.asarray(image, dtype=int).reshape(-1, 2))
        self.cell_shift = (None if cell_shift is None
                           else np.asarray(cell_shift, dtype=int).reshape(-1, 2))
        self.polarity = None if polarity is None else np.asarray(polarity, dtype=float)

    def _check(self):
        n, nc = len(self.vertices), len(self.cells)
        for key in ("lx", "ly", "periodic_x", "periodic_y"):
            if key not in self.box:
                raise Error("state: box needs lx, ly, periodic_x, periodic_y (missing %s)" % key)
        if not np.isfinite(self.vertices).all():
            raise Error("state: non-finite vertex position")
        for name in ("fixed", "image"):
            if len(getattr(self, name)) != n:
                raise Error("state: %s has %d entries for %d vertices"
                            % (name, len(getattr(self, name)), n))
        if len(self.cell_type) != nc:
            raise Error("state: cell_type has %d entries for %d cells" % (len(self.cell_type), nc))
        if self.polarity is not None and (self.polarity.shape != (nc,)
                                          or not np.isfinite(self.polarity).all()):
            raise Error("state: polarity needs one finite angle for each of the %d cells" % nc)
        for name in ("force", "velocity"):
            a = getattr(self, name)
            if a is not None and a.shape != (n, 2):
                raise Error("state: %s has %d entries for %d vertices" % (name, len(a), n))
        for k, c in enumerate(self.cells):
            if len(c) < 3 or c.min() < 0 or c.max() >= n:
                raise Error("state: cell %d has fewer than 3 vertices or an index out of range"
                            % k)

    @property
    def nv(self):
        return len(self.vertices)

    @property
    def nc(self):
        return len(self.cells)

    @classmethod
    def load(cls, path):
        """Read a JSON state file (state_final.json, states/state_*.json, vmflow eval's)."""
        try:
            with open(path) as f:
                d = json.load(f)
        except (OSError, ValueError, TypeError) as e:
            raise Error("%s: cannot read a state: %s" % (path, e)) from None
        if not isinstance(d, dict) or d.get("vmflow_state") != 1:
            raise Error("%s: not a vmflow state file (no \"vmflow_state\": 1)" % path)
        try:
            return cls(d["time"], d["vertices"], d["cells"], d["box"], fixed=d.get("fixed"),
                       cell_type=d.get("cell_type"), force=d.get("force"),
                       velocity=d.get("velocity"), image=d.get("image"),
                       cell_shift=d.get("cell_shift"), polarity=d.get("polarity"))
        except (KeyError, TypeError, ValueError) as e:
            raise Error("%s: malformed state: %s" % (path, e)) from None

    def to_dict(self):
        def pairs(a):
            return [[float(x), float(y)] for x, y in a]

        d = {"vmflow_state": 1, "time": self.time,
             "box": {"lx": float(self.box["lx"]), "ly": float(self.box["ly"]),
                     "periodic_x": bool(self.box["periodic_x"]),
                     "periodic_y": bool(self.box["periodic_y"])},
             "vertices": pairs(self.vertices),
             "fixed": [int(b) for b in self.fixed],
             "cells": [[int(i) for i in c] for c in self.cells],
             "image": [[int(a), int(b)] for a, b in self.image],
             "cell_type": [int(t) for t in self.cell_type]}
        if self.cell_shift is not None:
            d["cell_shift"] = [[int(a), int(b)] for a, b in self.cell_shift]
        if self.polarity is not None:
            d["polarity"] = [float(a) for a in self.polarity]
        if self.force is not None:
            d["force"] = pairs(self.force)
        if self.velocity is not None:
            d["velocity"] = pairs(self.velocity)
        return d

    def save(self, path):
        """Write a JSON state that vmflow reads back bit for bit (Python's float repr is
        the shortest text that round-trips). Written to a temporary file, then renamed."""
        try:
            path = os.fspath(path)
        except TypeError as e:
            raise Error("save(%r): not a file name (%s)" % (path, e)) from None
        for name in ("vertices", "force", "velocity"):
            a = getattr(self, name)
            if a is not None and not np.isfinite(a).all():
                raise Error("state: refusing to write non-finite %s to %s" % (name, path))
        try:
            d = self.to_dict()
            text = json.dumps(d, allow_nan=False)  # NaN or inf anywhere (time, box): refused
        except (ValueError, TypeError) as e:
            raise Error("state: refusing to write %s: %s (vmflow reads finite numbers only)"
                        % (path, e)) from None
        tmp = "%s.tmp%d" % (path, os.getpid())
        try:
            with open(tmp, "w") as f:
                f.write(text)
            os.replace(tmp, path)
        except OSError as e:
            try:
                os.unlink(tmp)
            except OSError:
                pass
            raise Error("%s: cannot write the state: %s" % (path, e)) from None

    # ---- derived quantities, numpy only ----
    def unwrapped_vertices(self):
        """Vertex positions with the periodic images added back (continuous in time)."""
        L = np.array([self.box["lx"] if self.box["periodic_x"] else 0.0,
                      self.box["ly"] if self.box["periodic_y"] else 0.0])
        return self.vertices + self.image * L

    def polygons(self):
        """Each cell as an unbroken (n, 2) polygon: vertices unwrapped around the first one
        by the minimum image, so cells across a periodic edge stay whole."""
        out = []
        L = np.array([self.box["lx"], self.box["ly"]], float)
        per = np.array([bool(self.box["periodic_x"]), bool(self.box["periodic_y"])])
        for c in self.cells:
            p = self.vertices[c]
            d = np.diff(p, axis=0)
            d = np.where(per, d - L * np.round(d / np.where(per, L, 1)), d)
            out.append(np.vstack([p[:1], p[0] + np.cumsum(d, axis=0)]))
        return out

    def centres(self):
        """(C, 2) geometric centres (mean of the vertices) of the whole polygons."""
        return np.array([p.mean(axis=0) for p in self.polygons()])

    def areas(self):
        """(C,) signed areas (> 0 for counter-clockwise cells)."""
        out = np.empty(self.nc)
        for k, p in enumerate(self.polygons()):
            x, y = p[:, 0], p[:, 1]
            out[k] = 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)
        return out

    def shape_tensors(self):
        """(C, 2) Q_xx, Q_xy of docs/model.md, "Active nematic stress": (1/P) sum_j l_j t_j t_j - I/2."""
        out = np.empty((self.nc, 2))
        for k, p in enumerate(self.polygons()):
            d = np.roll(p, -1, axis=0) - p
            ln = np.hypot(d[:, 0], d[:, 1])
            per = ln.sum()
            t = d / ln[:, None]
            out[k, 0] = np.sum(ln * t[:, 0] * t[:, 0]) / per - 0.5
            out[k, 1] = np.sum(ln * t[:, 0] * t[:, 1]) / per
        return out

    def cell_velocities(self):
        """(C, 2) mean velocity of each cell's free vertices (docs/model.md, "Measurements"), or None."""
        if self.velocity is None:
            return None
        out = np.zeros((self.nc, 2))
        for k, c in enumerate(self.cells):
            free = c[~self.fixed[c]]
            if len(free):
                out[k] = self.velocity[free].mean(axis=0)
        return out

    def wall_cells(self):
        """(C,) bool: cells with a fixed vertex."""
        return np.array([bool(self.fixed[c].any()) for c in self.cells])

    def __repr__(self):
        return "State(t=%s, %d vertices, %d cells)" % (_fmt(self.time), self.nv, self.nc)


def _fmt(x):
    return "%g" % x if math.isfinite(x) else str(x)
