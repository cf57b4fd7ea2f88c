"""Reading the h5 observer's file (layout: docs/state-format.md) with h5py."""
import numpy as np

from .errors import Error
from .state import State


def _open(path):
    try:
        import h5py
    except ImportError:
        raise Error("reading %s needs h5py (Debian: apt-get install python3-h5py)" % path) from None
    try:
        f = h5py.File(path, "r")
    except OSError as e:
        raise Error("%s: cannot read as HDF5: %s" % (path, e)) from None
    if int(np.ravel(f.attrs.get("vmflow_h5", [0]))[0]) != 1:
        f.close()
        raise Error("%s: not a vmflow h5 file (attribute vmflow_h5 = 1 missing)" % path)
    return f


def frame_cells(f, k):
    """The cells of frame k as a list of int arrays (counter-clockwise)."""
    offs = f["cell_offsets"][k]
    start = int(f["frame_start"][k])
    flat = f["cell_vertices"][start:start + int(offs[-1])]
    return [flat[offs[c]:offs[c + 1]].astype(int) for c in range(len(offs) - 1)]


def read_frames(path):
    """Every frame as a State (positions, velocities, forces when stored, topology, the
    cells' polarity angles when the run has them)."""
    with _open(path) as f:
        box_l = np.ravel(f.attrs["box"])
        per = np.ravel(f.attrs["periodic"])
        box = {"lx": float(box_l[0]), "ly": float(box_l[1]), "periodic_x": bool(per[0]),
               "periodic_y": bool(per[1])}
        fixed = f["fixed"][:].astype(bool)
        time = f["time"][:]
        pos, vel = f["positions"][:], f["velocities"][:]
        force = f["forces"][:] if "forces" in f else None
        img, types = f["images"][:], f["cell_types"][:]
        pol = f["polarity"][:] if "polarity" in f else None
        out = []
        for k in range(len(time)):
            out.append(State(time[k], pos[k], frame_cells(f, k), box, fixed=fixed,
                             cell_type=types[k], velocity=vel[k],
                             force=None if force is None else force[k], image=img[k],
                             polarity=None if pol is None else pol[k]))
        return out


def pipeline_text(path):
    """The resolved pipeline stored in the file, as YAML text."""
    with _open(path) as f:
        v = f.attrs["pipeline"]
        return v.decode() if isinstance(v, bytes) else str(v)
