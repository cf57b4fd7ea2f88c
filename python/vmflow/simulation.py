"""A simulation stepped in this process through libvmflow.so (ctypes; the C API is
core/include/vmflow/session.h). Its trajectory is `vmflow run`'s bit for bit."""
import ctypes
import math
import os

import numpy as np

from . import _find
from .errors import Error
from .run import _sets, whole_steps
from .state import State

# vm_session_array (session.h)
POSITIONS, FORCES, VELOCITIES, FIXED, IMAGE, CELL_OFFSETS, CELL_VERTICES, CELL_TYPE, \
    CELL_SHIFT = range(1, 10)

_lib = None


def _load():
    global _lib
    if _lib is not None:
        return _lib
    path = _find.library()
    try:
        lib = ctypes.CDLL(path)
    except OSError as e:
        raise Error("cannot load %s: %s" % (path, e)) from None
    P, D, L, I = ctypes.c_void_p, ctypes.c_double, ctypes.c_long, ctypes.c_int
    sig = {
        "vm_session_open": (I, [ctypes.POINTER(P), ctypes.c_char_p,
                                ctypes.POINTER(ctypes.c_char_p), I, ctypes.c_char_p,
                                ctypes.c_char_p]),
        "vm_session_errors": (ctypes.c_char_p, [P]),
        "vm_session_time": (D, [P]),
        "vm_session_steps": (L, [P]),
        "vm_session_stage": (I, [P]),
        "vm_session_end_time": (D, [P]),
        "vm_session_nv": (I, [P]),
        "vm_session_nc": (I, [P]),
        "vm_session_box": (None, [P, ctypes.POINTER(D), ctypes.POINTER(I)]),
        "vm_session_size": (L, [P, I]),
        "vm_session_copy": (I, [P, I, P, L]),
        "vm_session_eval": (I, [P]),
        "vm_session_step": (I, [P, L]),
        "vm_session_run_until": (I, [P, D]),
        "vm_session_done": (I, [P]),
        "vm_session_finish": (I, [P]),
        "vm_session_close": (None, [P]),
    }
    for name, (res, args) in sig.items():
        try:
            fn = getattr(lib, name)
        except AttributeError:
            raise Error("%s has no %s: a vmflow older than this package?" % (path, name)) from None
        fn.restype, fn.argtypes = res, args
    _lib = lib
    return lib


def _enc(p, what="a path"):
    """p as bytes for C; a NUL byte (which C would cut the text at) is an error"""
    if p is None:
        return None
    try:
        b = os.fsencode(p)
    except (TypeError, UnicodeError) as e:
        raise Error("%s: %r is not %s (%s)" % (what, p, what, e)) from None
    if b"\0" in b:
        raise Error("%s %r holds a NUL byte" % (what, p))
    return b


_LONG_MAX = 2 ** 63 - 1


def _steps(n):
    """n as a whole number of steps >= 0; more than a C long holds is as many as it holds
    (the run ends long before)"""
    return min(whole_steps(n, "step(n)"), _LONG_MAX)


class Simulation:
    """vmflow.Simulation(config, set=None, state=None, out=None)

    config: a pipeline YAML file; set: overrides as for vmflow.run (dict or "key=value"
    list); state: a JSON state file (or a State) to start from; out: an output folder for
    the pipeline's observers (None: observers do not run, nothing is written).
    A context manager: leaving it ends the run (observers finish, summary.json is
    written when there is an output folder: "status": "finished" only when the last stage
    has ended, "stopped" when it is left earlier, by an exception too) and frees it. It
    writes no checkpoint.

    .t, .steps, .stage, .done, .state (a State copied out now), .evaluate(), .step(n),
    .run_until(t), .finish(), .close()."""

    def __init__(self, config, set=None, state=None, out=None):
        lib = _load()
        self._lib, self._h = lib, ctypes.c_void_p()
        self._tmp_state = None
        for v, what in ((config, "a config path"), (state, "a state path"), (out, "an out folder")):
            if not isinstance(v, State):
                _enc(v, what)  # checked before anything is made
        if isinstance(state, State):
            import tempfile
            fd, self._tmp_state = tempfile.mkstemp(suffix=".json", prefix="vmflow_state_")
            os.close(fd)
            state.save(self._tmp_state)
            state = self._tmp_state
        sets = [_enc(kv, "a set= override") for kv in _sets(set)]
        arr = (ctypes.c_char_p * max(1, len(sets)))(*sets)
        rc = lib.vm_session_open(ctypes.byref(self._h), _enc(config, "a config path"), arr,
                                 len(sets), _enc(state, "a state path"), _enc(out, "an out folder"))
        if rc != 0:
            msg = self._errors()
            self.close()
            raise Error(msg or "cannot start the simulation (code %d)" % rc)

    # ---- lifetime ----
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass

    def close(self):
        """End and free the run (observers finish first when there is an output folder)."""
        if getattr(self, "_h", None) is not None and self._h.value:
            self._lib.vm_session_close(self._h)
            self._h = ctypes.c_void_p()
        if getattr(self, "_tmp_state", None):
            os.unlink(self._tmp_state)
            self._tmp_state = None

    def finish(self):
        """End the run as `vmflow run` does: observers' last sample, summary.json and
        state_final.json in the output folder. Stepping afterwards raises Error."""
        self._check(self._lib.vm_session_finish(self._live()))

    # ---- helpers ----
    def _live(self):
        if not self._h.value:
            raise Error("the simulation was closed")
        return self._h

    def _errors(self):
        if not self._h.value:
            return ""
        return self._lib.vm_session_errors(self._h).decode(errors="replace")

    def _check(self, rc):
        if rc != 0:
            raise Error(self._errors().strip() or "vmflow error %d" % rc)

    def _array(self, which, dtype, shape2=True):
        n = self._lib.vm_session_size(self._live(), which)
        a = np.empty(n, dtype=dtype)
        self._check(self._lib.vm_session_copy(self._h, which, a.ctypes.data_as(ctypes.c_void_p), n))
        return a.reshape(-1, 2) if shape2 else a

    # ---- what it is now ----
    @property
    def t(self):
        return self._lib.vm_session_time(self._live())

    @property
    def steps(self):
        return self._lib.vm_session_steps(self._live())

    @property
    def stage(self):
        return self._lib.vm_session_stage(self._live())

    @property
    def t_end(self):
        return self._lib.vm_session_end_time(self._live())

    @property
    def done(self):
        return bool(self._lib.vm_session_done(self._live()))

    @property
    def warnings(self):
        """Everything vmflow reported so far (warnings, notes), one per line."""
        return self._errors()

    @property
    def positions(self):
        return self._array(POSITIONS, np.float64)

    @property
    def forces(self):
        return self._array(FORCES, np.float64)

    @property
    def velocities(self):
        return self._array(VELOCITIES, np.float64)

    @property
    def state(self):
        """The tissue now, as a State (a copy: it does not change as the run goes on)."""
        h = self._live()
        ln, per = (ctypes.c_double * 2)(), (ctypes.c_int * 2)()
        self._lib.vm_session_box(h, ln, per)
        offs = self._array(CELL_OFFSETS, np.int32, False)
        flat = self._array(CELL_VERTICES, np.int32, False)
        cells = [flat[offs[c]:offs[c + 1]].astype(int) for c in range(len(offs) - 1)]
        box = {"lx": ln[0], "ly": ln[1], "periodic_x": bool(per[0]), "periodic_y": bool(per[1])}
        return State(self.t, self.positions, cells, box,
                     fixed=self._array(FIXED, np.int32, False).astype(bool),
                     cell_type=self._array(CELL_TYPE, np.int32, False),
                     force=self.forces, velocity=self.velocities,
                     image=self._array(IMAGE, np.int32), cell_shift=self._array(CELL_SHIFT, np.int32))

    # ---- doing ----
    def evaluate(self):
        """(force, velocity) at the current positions, (N, 2) arrays each: what
        `vmflow eval` writes for this state."""
        self._check(self._lib.vm_session_eval(self._live()))
        return self.forces, self.velocities

    def step(self, n=1):
        """Take n steps (observers, watchdog and T1s included); stops at the last stage's
        end. Returns self."""
        n = _steps(n)
        self._check(self._lib.vm_session_step(self._live(), n))
        return self

    def run_until(self, t):
        """Step until time t (or the end of the last stage). Returns self."""
        try:
            t = float(t)
        except (TypeError, ValueError):
            raise Error("run_until(t): t = %r is not a time" % (t,)) from None
        if not math.isfinite(t):
            raise Error("run_until(t): t = %r is not a finite time" % t)
        self._check(self._lib.vm_session_run_until(self._live(), t))
        return self

    def __repr__(self):
        if not self._h.value:
            return "Simulation(closed)"
        return "Simulation(t=%g, %d steps, stage %d)" % (self.t, self.steps, self.stage)
