"""setuptools builds in the source folder by default (vmflow.egg-info, build/): build in a
scratch folder instead, so that `pip install ./python` leaves the tree as it was."""
import atexit
import shutil
import tempfile

import setuptools

_tmp = tempfile.mkdtemp(prefix="vmflow-pybuild-")
atexit.register(shutil.rmtree, _tmp, True)
setuptools.setup(options={"egg_info": {"egg_base": _tmp}, "build": {"build_base": _tmp}})
