#!/usr/bin/env bash
# The command line as a user meets it: help, plugin listing, validation that writes
# nothing, a short run whose outputs ParaView can read, eval, every shipped config.
# usage: cli.sh BUILD_DIR SOURCE_DIR
set -u
B=$1 S=$2 V=$1/vmflow
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { echo "FAIL: $*"; fail=$((fail + 1)); }
check() { local what=$1; shift; if "$@" >"$T/last.out" 2>&1; then ok; else bad "$what"; sed 's/^/  | /' "$T/last.out" | head -20; fi; }

check "--help answers" sh -c "$V --help | grep -q 'usage: vmflow'"
check "--version" sh -c "$V --version | grep -q 'plugin ABI'"
check "plugins lists area_perimeter" sh -c "$V plugins | grep -q area_perimeter"
check "plugins NAME shows parameters" sh -c "$V plugins area_perimeter | grep -q K_P"
check "check quickstart" "$V" check "$S/configs/quickstart.yaml"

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
check "short quickstart run" "$V" run "$S/configs/quickstart.yaml" -o "$T/q" --set stages.0.until=1 -q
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
check "eval" "$V" eval "$S/configs/quickstart.yaml" --state "$T/q/state_final.json" --out "$T/e.json"
check "eval output: v = f / xi" python3 - "$T/e.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
f, v = s["force"], s["velocity"]
assert len(f) == len(s["vertices"]) and max(abs(a) for p in f for a in p) > 0
for (fx, fy), (vx, vy) in zip(f, v):
    assert abs(fx - vx) < 1e-15 and abs(fy - vy) < 1e-15
PY

# every shipped config validates and runs a few steps (no example rots)
for c in "$S"/configs/*.yaml; do
	[ -f "$c" ] || continue
	n=$(basename "$c" .yaml)
	check "config $n runs" "$V" run "$c" -o "$T/cfg_$n" --max-steps 20 -q
done
# every study sweep expands, and its first and last runs start
for c in "$S"/configs/study/*.yaml; do
	n=$(basename "$c" .yaml)
	check "sweep $n expands" "$V" sweep expand "$c" -o "$T/sw_$n"
	# (a sweep of one run has one folder: run it once, a run folder holds one run)
	for r in $(ls "$T/sw_$n/runs" | sed -n '1p;$p' | uniq); do
		check "sweep $n: $r runs" "$V" run "$T/sw_$n/runs/$r/pipeline.yaml" \
			-o "$T/sw_$n/runs/$r" --max-steps 20 -q
	done
done

# the plugin reference in docs/ is the one the plugins describe
"$V" plugins --markdown > "$T/ref.md" 2>/dev/null
if diff -q "$T/ref.md" "$S/docs/config-reference.md" >/dev/null; then ok; else
	bad "docs/config-reference.md is stale: run 'make docs'"; fi

echo "$pass passed, $fail failed"
[ $fail -eq 0 ]
