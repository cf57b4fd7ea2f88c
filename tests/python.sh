#!/usr/bin/env bash
# The Python package as a user gets it: `pip install ./python --no-build-isolation` into a
# venv under the build tree (Debian's numpy, pandas, matplotlib, h5py seen through
# --system-site-packages; --no-index: nothing is downloaded), a Jupyter kernel for that
# venv, then the package's pytest suite (python/tests) with the installed copy, which also
# executes the tutorial notebook.
# usage: python.sh BUILD_DIR SOURCE_DIR PYTHON
set -u
B=$(cd "$1" && pwd) S=$(cd "$2" && pwd) PY=${3:-}
if [ -z "$PY" ]; then
	echo "SKIP: no python3 with numpy, matplotlib and yaml"
	exit 77
fi
missing=""
for m in venv:python3-venv pytest:python3-pytest pandas:python3-pandas h5py:python3-h5py \
	nbclient:python3-nbclient ipykernel:python3-ipykernel vtk:python3-vtk9; do
	"$PY" -c "import ${m%%:*}" 2>/dev/null || missing="$missing ${m#*:}"
done
if [ -n "$missing" ]; then
	echo "SKIP: $PY lacks modules; install them with: apt-get install$missing"
	exit 77
fi
. "$S/tests/python_env.sh" "$B/libvmflow.so"
V=$B/python-venv
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
if [ ! -x "$V/bin/python" ]; then
	"$PY" -m venv --system-site-packages "$V" || { echo "FAIL: python3 -m venv"; exit 1; }
fi
# install from a copy: pip builds in the source folder, which must stay clean
cp -r "$S/python" "$T/python"
"$V/bin/python" -m pip install --no-index --no-build-isolation --quiet "$T/python" >"$T/pip.log" 2>&1 ||
	{ echo "FAIL: pip install ./python --no-build-isolation"; cat "$T/pip.log"; exit 1; }
# a kernel that runs this venv's python, for the notebook
"$V/bin/python" -m ipykernel install --sys-prefix --name python3 >/dev/null 2>&1 ||
	{ echo "FAIL: ipykernel install"; exit 1; }
cd "$T"
VMFLOW_EXPECT_INSTALLED=$V VMFLOW_SOURCE_DIR=$S VMFLOW_BUILD_DIR=$B MPLBACKEND=Agg \
	"$V/bin/python" -m pytest -q -p no:cacheprovider "$S/python/tests"
