#!/usr/bin/env bash
# The command line as a user meets it: help, plugin listing, validation that writes
# nothing, a short run whose outputs ParaView can read, eval, every shipped config.
# usage: cli.sh BUILD_DIR SOURCE_DIR
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
B=$1 S=$2 V=$1/vmflow
check() { local what=$1; shift; if "$@" >"$T/last.out" 2>&1; then ok; else bad "$what"; sed 's/^/  | /' "$T/last.out" | head -20; fi; }

check "--help answers" sh -c "$V --help | grep -q 'usage: vmflow'"
check "--version" sh -c "$V --version | grep -q 'plugin ABI'"
# one version everywhere: the binary (from CMake's project()), the Python package and its
# pyproject, the plugin header's ABI
ver=$("$V" --version | sed -n 's/^vmflow \([0-9.]*\) (plugin ABI \([0-9.]*\)).*/\1 \2/p')
abi=$(sed -n 's/^#define VM_ABI_MAJOR \([0-9]*\)/\1/p' "$S/core/include/vmflow/plugin.h").$(sed -n 's/^#define VM_ABI_MINOR \([0-9]*\)/\1/p' "$S/core/include/vmflow/plugin.h")
rel=${ver%% *}
[ "$ver" = "$(sed -n 's/^__version__ = "\(.*\)"/\1/p' "$S/python/vmflow/__init__.py") $abi" ] &&
	grep -q "^version = \"$rel\"" "$S/python/pyproject.toml" &&
	grep -q "find_package(vmflow ${rel%.*} REQUIRED)" "$S/examples/out_of_tree_plugin/CMakeLists.txt" && ok ||
	bad "versions disagree: vmflow --version says '$ver', ABI $abi, python/ and examples/ say otherwise"
# the CMake package exports both (a plugin's build checks its ABI against it), and the
# plugin guide names this release's ABI and says what its minor added
grep -q "^set(PACKAGE_VERSION \"$rel\")" "$B/vmflowConfigVersion.cmake" &&
	grep -q "^set(VMFLOW_ABI_VERSION \"$abi\")" "$B/vmflowConfig.cmake" &&
	grep -q "^set(VMFLOW_ABI_VERSION \"$abi\")" "$B/install/vmflowConfig.cmake" && ok ||
	bad "the CMake package's versions are not $rel and ABI $abi"
tr -s ' \n' ' ' <"$S/docs/plugin-guide.md" | grep -q "vmflow ${rel%.*} has plugin ABI $abi" &&
	grep -q "^## .*(ABI $abi)" "$S/docs/plugin-guide.md" && ok ||
	bad "docs/plugin-guide.md does not say 'vmflow ${rel%.*} has plugin ABI $abi' or has no section '(ABI $abi)'"
ex=$(sed -n 's/^vmflow_add_plugin(.* ABI \([0-9.]*\))$/\1/p' "$S/examples/out_of_tree_plugin/CMakeLists.txt")
[ "${ex%%.*}" = "${abi%%.*}" ] && [ "${ex#*.}" -le "${abi#*.}" ] && ok ||
	bad "examples/out_of_tree_plugin says ABI '$ex', which this vmflow (ABI $abi) does not build"
check "plugins lists area_perimeter" sh -c "$V plugins | grep -q area_perimeter"
check "plugins NAME shows parameters" sh -c "$V plugins area_perimeter | grep -q K_P"
check "check quickstart" "$V" check "$S/configs/quickstart.yaml"
# messages in English: one stage is "1 stage", an integrator is "an integrator plugin"
check "check says 1 stage" sh -c "$V check '$S/configs/quickstart.yaml' | grep -q ', 1 stage, ends'"
printf 'vmflow: 1\ntissue: {cells: [6, 6]}\nboundary: {plugin: periodic}\nforces: []\n' >"$T/noint.yaml"
$V check "$T/noint.yaml" >"$T/noint.out" 2>&1
grep -q "missing section 'integrator' (an integrator plugin" "$T/noint.out" && ok || bad "an integrator: $(cat "$T/noint.out")"

# a bad file: clear error, non-zero exit, nothing written
$V run "$S/tests/data/bad/unknown_param.yaml" -o "$T/never" >"$T/bad.out" 2>&1
rc=$?
[ $rc -ne 0 ] && ok || bad "bad file exits non-zero"
[ ! -e "$T/never" ] && ok || bad "bad file wrote to the output directory"
grep -q "unknown_param.yaml:7:45: error: forces\[0\].kp: unknown parameter 'kp' (did you mean 'K_P'?)" "$T/bad.out" && ok || bad "bad file message: $(cat "$T/bad.out")"

# an output folder that cannot be made: a clear error before anything runs
$V run "$S/configs/quickstart.yaml" -o /proc/vmflow-cannot/out -q >"$T/ro.out" 2>&1
[ $? -ne 0 ] && grep -q "cannot create the output directory" "$T/ro.out" && ok || bad "unwritable output: $(cat "$T/ro.out")"

# a short run: ParaView files that parse, with consistent counts
check "short quickstart run" "$V" run "$S/configs/quickstart.yaml" -o "$T/q" --set stages.0.until=1 -q \
	--set 'observers=[{plugin: vtk, every: 50, format: ascii}, {plugin: log, every: 100}]'
for f in pipeline.resolved.yaml state_final.json log.csv tissue.pvd vtk/frame_000000.vtp; do
	[ -s "$T/q/$f" ] && ok || bad "missing output $f"
done
check "VTK files are well-formed and consistent" python3 - "$T/q" <<'PY'
import sys, xml.etree.ElementTree as ET, os
d = sys.argv[1]
pvd = ET.parse(os.path.join(d, "tissue.pvd")).getroot()
sets = pvd.findall(".//DataSet")
assert len(sets) >= 2, "expected frames at t=0 and the end"
for s in sets:
    root = ET.parse(os.path.join(d, s.get("file"))).getroot()
    piece = root.find(".//Piece")
    npts, npoly = int(piece.get("NumberOfPoints")), int(piece.get("NumberOfPolys"))
    pts = piece.find("Points/DataArray").text.split()
    assert len(pts) == 3 * npts
    offs = piece.find("Polys/DataArray[@Name='offsets']").text.split()
    assert len(offs) == npoly and int(offs[-1]) == npts
    for a in piece.findall("CellData/DataArray"):
        nc = int(a.get("NumberOfComponents", "1"))
        assert len(a.text.split()) == nc * npoly, a.get("Name")
    for a in piece.findall("PointData/DataArray"):
        nc = int(a.get("NumberOfComponents", "1"))
        assert len(a.text.split()) == nc * npts, a.get("Name")
    names = {a.get("Name") for a in piece.iter("DataArray")}
    for want in ("area", "perimeter", "type", "Q", "velocity", "force"):
        assert want in names, want
PY
check "resolved pipeline validates" "$V" check "$T/q/pipeline.resolved.yaml"

# eval: with substrate friction xi = 1, velocity = force on free vertices
check "eval" "$V" eval "$S/configs/quickstart.yaml" --state "$T/q/state_final.json" --out "$T/e.json" \
	--set 'dissipation={plugin: substrate, xi: 1}'
check "eval output: v = f / xi" python3 - "$T/e.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
f, v = s["force"], s["velocity"]
assert len(f) == len(s["vertices"]) and max(abs(a) for p in f for a in p) > 0
fixed = s.get("fixed", [0] * len(f))
for (fx, fy), (vx, vy), fx_ in zip(f, v, fixed):
    if fx_:  # a wall vertex: v = 0 whatever the force
        assert vx == 0 and vy == 0
    else:
        assert abs(fx - vx) < 1e-15 and abs(fy - vy) < 1e-15
PY

# eval takes a state at or after the last stage's end
check "eval at the end" "$V" eval "$S/configs/quickstart.yaml" --set stages.0.until=1 \
	--state "$T/q/state_final.json" --out "$T/e_end.json"

# each command's --help answers with that command's options
check "run --help" sh -c "$V run --help | grep -q -- '--resume DIR' && $V run --help | grep -q -- '--max-steps N'"
check "check --help" sh -c "$V check --help | grep -q 'usage: vmflow check'"
check "eval --help" sh -c "$V eval --help | grep -q -- '--out OUT.json'"
check "help plugins" sh -c "$V help plugins | grep -q -- '--markdown'"
check "movie --help" sh -c "$V movie --help | grep -q -- '--fps N'"
check "sweep --help" sh -c "$V sweep --help | grep -q -- '--set KEY=VALUE   applied to every run'"

# a warning is printed when it happens, not held to the end of the run: a long active
# channel whose watchdog warns early; its output is read while it still runs
$V run "$S/configs/channel_internal.yaml" -o "$T/warn" -q --set tissue.cells=[24,10] \
	--set 'integrator={plugin: euler, dt: 0.01}' --set forces.1.zeta=0.3 --set watchdog.every=1 --set watchdog.on_defect=warn --set "observers=[]" >"$T/warn.out" 2>&1 &
wpid=$!
# (the run goes to t = 2e5: it is alive when the warning shows, unless it died; th_alive,
# not kill -0, which a run ended but not yet reaped passes)
if wait_for -p $wpid 180 "the watchdog's warning in the output of run $wpid while it runs" grep -q "warning: mesh watchdog at step" "$T/warn.out"; then
	th_alive $wpid && ok || bad "the warning came only as the run ended: $(head -3 "$T/warn.out")"
else
	echo "  its output: $(head -3 "$T/warn.out")"
fi
kill -KILL $wpid 2>/dev/null; wait $wpid 2>/dev/null

# a state given by the user with a self-intersecting cell is blamed on the state, at load,
# naming the file and the cell: refused under on_defect: stop (run and eval), warned about
# under warn
"$V" run "$S/configs/quickstart.yaml" -o "$T/st0" --max-steps 5 -q >/dev/null 2>&1
python3 "$S/tests/data/fold_state.py" "$T/st0/state_final.json" "$T/folded.json"
for cmd in "run -o $T/st1 --max-steps 5" "eval --out $T/st1.json"; do
	"$V" $cmd "$S/configs/quickstart.yaml" --state "$T/folded.json" --set watchdog.on_defect=stop >"$T/fold.out" 2>&1
	rc=$?
	[ $rc -ne 0 ] && grep -q "^$T/folded.json: error: the state is not a sound tissue: cell [0-9]* is self-intersecting" "$T/fold.out" &&
		! grep -q "dt too large" "$T/fold.out" && ok || bad "folded state, ${cmd%% *}: exit $rc: $(cat "$T/fold.out")"
done
[ ! -e "$T/st1" ] && ok || bad "a refused state wrote a run folder"
"$V" run "$S/configs/quickstart.yaml" --state "$T/folded.json" -o "$T/st2" --max-steps 5 -q --set watchdog.on_defect=warn >"$T/fold.out" 2>&1
grep -q "^$T/folded.json: warning: the state is not sound: cell" "$T/fold.out" && ok || bad "folded state under warn: $(cat "$T/fold.out")"

# an integrator outside what was validated for the dissipation model is said, once, with
# the stage and the doc's section; one inside it is not
"$V" check "$S/configs/channel_internal.yaml" --set 'dissipation={plugin: substrate, xi: 1}' >"$T/val.out" 2>&1
[ "$(grep -c "integrator heun dt = 0.16 under substrate dissipation is outside what docs/integrators.md validated" "$T/val.out")" = 1 ] &&
	grep -q "stage 'develop'" "$T/val.out" && ok || bad "validated-integrator warning: $(cat "$T/val.out")"
"$V" check "$S/configs/channel_substrate.yaml" >"$T/val.out" 2>&1
! grep -q "outside what docs/integrators.md validated" "$T/val.out" && ok || bad "a validated setting warned: $(cat "$T/val.out")"

# every shipped config validates and runs a few steps (no example rots)
for c in "$S"/configs/*.yaml; do
	[ -f "$c" ] || continue
	n=$(basename "$c" .yaml)
	check "config $n runs" "$V" run "$c" -o "$T/cfg_$n" --max-steps 20 -q
done
# every study sweep expands, and its first and last runs start
for c in "$S"/configs/study/*.yaml "$S"/configs/study/campaign/*.yaml; do
	n=$(basename "$c" .yaml)
	check "sweep $n expands" "$V" sweep expand "$c" -o "$T/sw_$n"
	# (a sweep of one run has one folder: run it once, a run folder holds one run)
	for r in $(ls "$T/sw_$n/runs" | sed -n '1p;$p' | uniq); do
		check "sweep $n: $r runs" "$V" run "$T/sw_$n/runs/$r/pipeline.yaml" \
			-o "$T/sw_$n/runs/$r" --max-steps 20 -q
	done
done
# the watchdog's default, on_defect: stop, in every shipped config (none has a defect:
# docs/reliability.md, "The mesh watchdog"); warn in every run of a study sweep that reaches
# zeta = 0.2 at the fast setting (heun), where the model folds a cell now and then that no
# T1 repairs, and in no run of the others
for c in "$S"/configs/*.yaml; do
	n=$(basename "$c" .yaml)
	grep -q "^  on_defect: stop$" "$T/cfg_$n/pipeline.resolved.yaml" && ok ||
		bad "config $n: its watchdog's on_defect is not the default, stop"
done
for c in "$S"/configs/study/*.yaml; do
	n=$(basename "$c" .yaml) reach=0 warns=0 runs=0
	for p in "$T/sw_$n"/runs/*/pipeline.yaml; do
		runs=$((runs + 1))
		grep -q "^  on_defect: warn$" "$p" && warns=$((warns + 1))
		[ "$(awk '/active_nematic, zeta:/ { z = $NF; sub(/}.*/, "", z); if (z + 0 >= 0.2) hi = 1 }
			/plugin: heun/ { h = 1 } END { print hi && h ? 1 : 0 }' "$p")" = 1 ] && reach=1
	done
	if [ $reach = 1 ]; then [ $warns = $runs ]; else [ $warns = 0 ]; fi && ok ||
		bad "sweep $n: $warns of its $runs runs have on_defect: warn, but it $([ $reach = 1 ] ||
			echo "does not ")reach zeta = 0.2 at heun's step"
done

# the plugin reference in docs/ is the one the plugins describe
"$V" plugins --markdown > "$T/ref.md" 2>/dev/null
if diff -q "$T/ref.md" "$S/docs/config-reference.md" >/dev/null; then ok; else
	bad "docs/config-reference.md is stale: run 'make docs'"; fi

finish
