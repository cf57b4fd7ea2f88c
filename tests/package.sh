#!/usr/bin/env bash
# make package as a user meets it: CPack builds the .deb, which is unpacked (dpkg-deb -x,
# not installed) into a scratch root; the vmflow in it must run a pipeline with the
# plugins of that root (found relative to its libvmflow, nothing on VMFLOW_PLUGIN_PATH),
# and the Python package must drive that root's libvmflow in process.
# usage: package.sh BUILD_DIR SOURCE_DIR PYTHON
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
B=$(cd "$1" && pwd) S=$(cd "$2" && pwd) PY=${3:-}
command -v dpkg-deb >/dev/null || skip "no dpkg-deb"
(cd "$B" && cpack -G DEB -B "$T/pkg") >"$T/cpack.log" 2>&1 || { cat "$T/cpack.log"; echo "FAIL: cpack"; exit 1; }
deb=$(ls "$T"/pkg/vmflow_*.deb 2>/dev/null | head -1)
[ -n "$deb" ] && ok || { bad "no .deb in $T/pkg"; ls "$T/pkg"; }
dpkg-deb -f "$deb" Depends | grep -q libcholmod && ok || bad "Depends lacks libcholmod: $(dpkg-deb -f "$deb" Depends)"
dpkg-deb -x "$deb" "$T/root"
R=$T/root/usr
unset VMFLOW_PLUGIN_PATH
[ -x "$R/bin/vmflow" ] && ok || bad "no usr/bin/vmflow in the package"
# plugins come from the unpacked root, first in the search path
"$R/bin/vmflow" plugins >"$T/plugins.out" 2>&1
grep -q "plugins found in: $R/" "$T/plugins.out" && grep -q area_perimeter "$T/plugins.out" && ok ||
	bad "the unpacked vmflow does not find its own plugins: $(head -2 "$T/plugins.out")"
"$R/bin/vmflow" run "$S/configs/quickstart.yaml" -o "$T/out" -q --max-steps 200 >"$T/run.log" 2>&1 &&
	[ -s "$T/out/snapshot_final.png" ] && [ -s "$T/out/vtk/frame_000000.vtp" ] && ok ||
	{ bad "a pipeline from the unpacked root"; tail -5 "$T/run.log"; }
[ -f "$R/include/vmflow/session.h" ] && ok || bad "headers missing"
# the package carries the experiments, the documentation and the copyright file
for f in share/doc/vmflow/copyright share/doc/vmflow/README.md share/doc/vmflow/docs/model.md \
	share/doc/vmflow/docs/config-reference.md share/vmflow/configs/quickstart.yaml \
	share/vmflow/configs/study/exp2_beta_zeta_quick.yaml; do
	[ -s "$R/$f" ] && ok || bad "the package lacks usr/$f"
done
cmp -s "$R/share/doc/vmflow/copyright" "$S/LICENSE" && ok || bad "copyright is not the LICENSE"
"$R/bin/vmflow" check "$R/share/vmflow/configs/channel_internal.yaml" >"$T/pcheck.log" 2>&1 && ok ||
	{ bad "the packaged channel_internal.yaml"; cat "$T/pcheck.log"; }
"$R/bin/vmflow" sweep expand "$R/share/vmflow/configs/study/exp2_beta_zeta_quick.yaml" -o "$T/psweep" \
	>"$T/psweep.log" 2>&1 && ok || { bad "a packaged sweep (its base: path)"; cat "$T/psweep.log"; }
if [ -n "$PY" ]; then
	. "$S/tests/python_env.sh" "$(ls "$R"/lib*/libvmflow.so* "$R"/lib/*/libvmflow.so* 2>/dev/null | head -1)"
	VMFLOW_BIN=$R/bin/vmflow PYTHONPATH=$S/python VMFLOW_BUILD_DIR=/nonexistent "$PY" - "$R" "$S" <<'PYEOF' && ok || bad "Python on the unpacked libvmflow"
import os, sys
import vmflow
root, src = sys.argv[1:3]
assert vmflow.library().startswith(root), vmflow.library()
with vmflow.Simulation(os.path.join(src, "configs", "quickstart.yaml")) as sim:
    sim.step(50)
    assert sim.steps == 50
PYEOF
fi
finish
