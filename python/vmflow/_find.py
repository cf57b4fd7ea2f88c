"""Where the vmflow executable and libvmflow.so are.

Looked for, in order:
  1. $VMFLOW_BIN (the executable) and $VMFLOW_LIB (the library), when set (the library
     of $VMFLOW_BIN's tree before any other);
  2. $VMFLOW_BUILD_DIR, a build tree (BUILD/vmflow, BUILD/libvmflow.so);
  3. the build tree of the source tree this package sits in (python/../build), so that
     PYTHONPATH=python works after `make`;
  4. the build tree of the source tree the current folder is in (the folder, or its
     nearest parent, holding python/vmflow/ and build/vmflow), so that a pip-installed
     package run from a clone uses that clone's build;
  5. `vmflow` on PATH, with the library next to it (a build tree) or in ../lib*/ (an
     install, the .deb).
An installed tree is relocatable: the library finds its plugins relative to itself."""
import glob
import os
import shutil

from .errors import Error

_HERE = os.path.dirname(os.path.abspath(__file__))
_LIBNAME = "libvmflow.so"


def _build_dirs():
    env = os.environ.get("VMFLOW_BUILD_DIR")
    if env:
        yield env
    yield os.path.join(_HERE, "..", "..", "build")
    try:
        d = os.getcwd()
    except OSError:         # the current folder was removed
        return
    while True:
        if os.path.isdir(os.path.join(d, "python", "vmflow")) and \
                os.path.isfile(os.path.join(d, "build", "vmflow")):
            yield os.path.join(d, "build")
            break
        up = os.path.dirname(d)
        if up == d:
            break
        d = up


def _libs_near(bindir):
    """the library for an executable in bindir: same folder (build tree) or ../lib*/"""
    yield os.path.join(bindir, _LIBNAME)
    prefix = os.path.dirname(bindir)
    for d in sorted(glob.glob(os.path.join(prefix, "lib*"))):
        yield os.path.join(d, _LIBNAME)
        yield from sorted(glob.glob(os.path.join(d, "*", _LIBNAME)))


def executable():
    """Path of the vmflow command line; Error when there is none."""
    env = os.environ.get("VMFLOW_BIN")
    if env:
        if not os.access(env, os.X_OK):
            raise Error("VMFLOW_BIN=%s is not an executable file" % env)
        return env
    for d in _build_dirs():
        p = os.path.join(d, "vmflow")
        if os.path.isfile(p) and os.access(p, os.X_OK):
            return os.path.abspath(p)
    p = shutil.which("vmflow")
    if p:
        return p
    raise Error("cannot find the vmflow executable: build it (make) or install it, or set "
                "VMFLOW_BIN=/path/to/vmflow (or VMFLOW_BUILD_DIR=/path/to/build)")


def library():
    """Path of libvmflow.so; Error when there is none."""
    env = os.environ.get("VMFLOW_LIB")
    if env:
        if not os.path.isfile(env):
            raise Error("VMFLOW_LIB=%s does not exist" % env)
        return env
    tried = []
    if os.environ.get("VMFLOW_BIN"):
        tried.extend(_libs_near(os.path.dirname(os.path.realpath(os.environ["VMFLOW_BIN"]))))
    tried.extend(os.path.join(d, _LIBNAME) for d in _build_dirs())
    if shutil.which("vmflow"):
        tried.extend(_libs_near(os.path.dirname(os.path.realpath(shutil.which("vmflow")))))
    for p in tried:
        if os.path.isfile(p):
            return os.path.abspath(p)
    raise Error("cannot find libvmflow.so (looked in: %s); build vmflow (make) or set "
                "VMFLOW_LIB=/path/to/libvmflow.so" % ", ".join(tried))
