#!/usr/bin/env bash
# A run's folder holds that run, and a checkpoint is the run's, whole, or refused
# (docs/reliability.md): links planted in the folder are never written through, a folder
# in use is refused naming the run that holds it, a folder with an earlier run's files is
# refused unless --resume or --overwrite (which keeps the user's files), a resume with an
# edited pipeline is refused naming the keys, and damaged, truncated or forged
# checkpoints are refused with a message and exit 1, never a crash.
# usage: folder.sh BUILD_DIR SOURCE_DIR
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
V=$1/vmflow S=$2
CFG=$S/tests/data/resume.yaml
SHORT=(--set 'stages=[{name: develop, until: 2}, {name: measure, until: 4}]')
cleanup() { kill $(jobs -p) 2>/dev/null; }
run() { "$V" run "$CFG" -q "${SHORT[@]}" "$@"; } # a short run of every observer
# no sanitizer report and no signal: a clean refusal is exit 1 with a message
clean() { ! grep -q "Sanitizer\|runtime error" "$1"; }

# ---- links in the folder are never written through ----
mkdir -p "$T/outside"
for name in log.csv msd.csv t1.csv summary.json.tmp checkpoint.tmp tissue.pvd.tmp \
	state_final.json pipeline.resolved.yaml .vmflow-files .vmflow.lock vtk frames states; do
	d="$T/link_${name//\//_}" target="$T/outside/$name"
	mkdir -p "$d"
	case $name in
	vtk | frames | states) mkdir -p "$target" ;;
	*) echo precious >"$target" ;;
	esac
	ln -s "$target" "$d/$name"
	run -o "$d" >"$d.log" 2>&1
	rc=$?
	if [ $rc -eq 1 ] && grep -q "symbolic link" "$d.log" && clean "$d.log"; then ok; else
		bad "link at $name: exit $rc: $(head -2 "$d.log")"; fi
	case $name in
	vtk | frames | states) [ -z "$(ls -A "$target")" ] && ok || bad "wrote into $target through $name" ;;
	*) [ "$(cat "$target")" = precious ] && ok || bad "wrote $target through $name" ;;
	esac
done
# a link deeper down, in a folder vmflow writes into: refused when it is met
d=$T/deep
mkdir -p "$d/vtk"
echo precious >"$T/outside/frame"
ln -s "$T/outside/frame" "$d/vtk/frame_000001.vtp"
run -o "$d" >"$d.log" 2>&1
rc=$?
[ $rc -eq 1 ] && grep -q "vtk/frame_000001.vtp exists (a symbolic link) and was not written by this run" "$d.log" &&
	[ "$(cat "$T/outside/frame")" = precious ] && ok || bad "link in vtk/: exit $rc: $(grep error "$d.log" | head -2)"
# vmflow movie has ffmpeg write DIR/movie.mp4: not through a link either
mkdir -p "$T/movie/frames"
touch "$T/movie/frames/frame_000000.png"
echo precious >"$T/outside/movie"
ln -s "$T/outside/movie" "$T/movie/movie.mp4"
"$V" movie "$T/movie" >"$T/movie.log" 2>&1
rc=$?
[ $rc -eq 1 ] && grep -q "movie.mp4: error: exists and is not a regular file (a symbolic link)" "$T/movie.log" &&
	[ "$(cat "$T/outside/movie")" = precious ] && ok || bad "movie through a link: exit $rc: $(cat "$T/movie.log")"
# the folder's own path may go through a link: the user chose it
mkdir -p "$T/real"
ln -s "$T/real" "$T/alias"
run -o "$T/alias/x" >"$T/alias.log" 2>&1 && [ -s "$T/real/x/summary.json" ] && ok ||
	bad "a link in the folder's path: $(tail -2 "$T/alias.log")"

# ---- one run per folder at a time ----
d=$T/busy
"$V" run "$CFG" -q -o "$d" --set 'stages=[{name: develop, until: 1e5}, {name: measure, until: 2e5}]' \
	>"$T/busy.log" 2>&1 &
pid=$!
busy() { holds_lock "$d" $pid && [ -s "$d/pipeline.resolved.yaml" ]; }
if wait_for -p $pid 300 "run $pid to hold $d's lock and write pipeline.resolved.yaml" busy; then
	for how in "-o $d" "-o $d --overwrite" "--resume $d"; do
		if [ "${how%% *}" = --resume ]; then "$V" run --resume "$d" -q >"$T/second.log" 2>&1
		else run $how >"$T/second.log" 2>&1; fi
		rc=$?
		if [ $rc -eq 1 ] && grep -q "$d: error: in use by vmflow pid $pid on host .* since 20..-..-.. ..:.. UTC" "$T/second.log"; then
			ok; else bad "second run ($how) on a folder in use: exit $rc: $(head -2 "$T/second.log")"; fi
	done
	[ -s "$d/pipeline.resolved.yaml" ] && th_alive $pid && ok || bad "the first run lost its files, or ended (it runs to t = 2e5)"
fi
kill -9 $pid
wait $pid 2>/dev/null
# its lock file is left behind, but the lock died with the process
run -o "$d" --overwrite >"$T/stale.log" 2>&1 && ok || bad "a dead run's lock file blocks: $(head -2 "$T/stale.log")"

# ---- a folder with another run's files ----
d=$T/reuse
run -o "$d" >/dev/null 2>&1 || bad "first run into $d"
run -o "$d" >"$T/reuse.log" 2>&1
rc=$?
[ $rc -eq 1 ] && grep -q "$d: error: holds the files of an earlier run (pipeline.resolved.yaml, " "$T/reuse.log" &&
	grep -q "vmflow run --resume $d" "$T/reuse.log" && grep -q -- "--overwrite" "$T/reuse.log" && ok ||
	bad "reuse: exit $rc: $(cat "$T/reuse.log")"
echo mine >"$d/notes.txt"
echo mine >"$d/vtk/mine.txt"
echo victim >"$T/victim"
# a hostile list of files: --overwrite never reaches outside the folder
printf '../victim\n%s/victim\nvtk/../../victim\n' "$T" >>"$d/.vmflow-files"
"$V" run "$CFG" -q -o "$d" --overwrite "${SHORT[@]}" --set 'observers=[{plugin: log, every: 100}]' \
	>"$T/over.log" 2>&1 && ok || bad "--overwrite: $(head -3 "$T/over.log")"
for f in notes.txt vtk/mine.txt; do [ "$(cat "$d/$f")" = mine ] && ok || bad "--overwrite removed the user's $f"; done
[ "$(cat "$T/victim")" = victim ] && ok || bad "--overwrite followed a hostile .vmflow-files"
for f in msd.csv angles.csv frames vtk/frame_000000.vtp; do [ ! -e "$d/$f" ] && ok || bad "--overwrite left the earlier run's $f"; done
grep -q "note: --overwrite removed" "$T/over.log" && ok || bad "--overwrite says nothing"
mkdir -p "$T/empty" "$T/foreign"
echo mine >"$T/foreign/notes.txt"
run -o "$T/empty" >/dev/null 2>&1 && ok || bad "an empty folder is refused"
run -o "$T/foreign" >/dev/null 2>&1 && [ "$(cat "$T/foreign/notes.txt")" = mine ] && ok ||
	bad "a folder with only the user's files is refused"
"$V" run --resume "$d" --overwrite >/dev/null 2>&1
[ $? -eq 2 ] && ok || bad "--resume with --overwrite is not refused"

# ---- a resume continues the run that wrote the checkpoint, with its pipeline ----
# (a run stopped midway: a finished one's --resume reads nothing, tests/endings.sh)
d=$T/edit
run -o "$d" --max-steps 150 >/dev/null 2>&1 || bad "run into $d"
cp -a "$d" "$T/edit.before"
sed -i 's/K_P: 0.02/K_P: 0.04/; s/dt: 0.01/dt: 0.02/' "$d/pipeline.resolved.yaml"
"$V" run --resume "$d" -q >"$T/edit.log" 2>&1
rc=$?
[ $rc -eq 1 ] && grep -q "pipeline.resolved.yaml:[0-9]*:[0-9]*: error: forces\[0\].K_P: 0.02 in the checkpoint, 0.04 in pipeline.resolved.yaml" "$T/edit.log" &&
	grep -q "error: integrator.dt: 0.01 in the checkpoint, 0.02 in pipeline.resolved.yaml" "$T/edit.log" &&
	grep -q "2 keys differ" "$T/edit.log" && ok || bad "edited pipeline: exit $rc: $(cat "$T/edit.log")"
diff -r -x .vmflow.lock -x pipeline.resolved.yaml "$T/edit.before" "$d" >/dev/null && ok ||
	bad "a refused resume changed the folder"

# ---- damaged, truncated and forged checkpoints ----
cp "$d/checkpoint" "$T/good"
cp "$T/edit.before/pipeline.resolved.yaml" "$d/"
python3 - "$V" "$d" "$T/good" <<'PY' || bad "checkpoint cases (above)"
import random, struct, subprocess, sys
vm, d, good = sys.argv[1], sys.argv[2], open(sys.argv[3], "rb").read()
fails = 0

def fnv(b):
    h = 0xcbf29ce484222325
    for x in b:
        h = ((h ^ x) * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
    return h

def seal(b):
    return b[:-8] + struct.pack("<Q", fnv(b[:-8]))

def resume(data, want, what):
    global fails
    open(d + "/checkpoint", "wb").write(data)
    p = subprocess.run([vm, "run", "--resume", d, "-q"], capture_output=True, text=True)
    err = p.stderr
    if p.returncode != 1 or "Sanitizer" in err or "runtime error" in err or want not in err:
        fails += 1
        print("FAIL: %s: exit %d, wanted '%s':\n%s" % (what, p.returncode, want, err[-600:]))

# the offsets of format 3 (core/src/run/checkpoint.c), to forge fields behind the checksum
def layout(b):
    at = {}
    plen, = struct.unpack_from("<I", b, 16)
    p = at["header"] = 20 + plen
    nv, nc, ne, cs, nt = struct.unpack_from("<5i", b, p)
    p += 20 + 8 + 24 + 6 * 8 * nv + nv + 8 * nv
    at["cell_nv"] = p
    p += 4 * nc
    at["cell_v"] = p
    p += 4 * nc * cs + 4 * nc + nc + 8 * nc
    at["edge"] = p
    p += 8 * ne + 4 * nv + 3 * 3 * 4 * nv + 8 * nc  # ... the cells' polarity angles
    at["clock"] = p
    p += 24 + 24 + 4 + 32 + 8
    at["nobs"] = p
    nobs, = struct.unpack_from("<i", b, p)
    p += 4 + 8 * nobs
    at["nsum"] = p
    nsum, = struct.unpack_from("<i", b, p)
    p += 4
    for i in range(2 * nsum):
        n, = struct.unpack_from("<I", b, p)
        p += 4 + n
    at["ninst"] = p
    p += 4
    n, = struct.unpack_from("<I", b, p)
    at["inst0_path"] = p
    p += 4 + n
    n, = struct.unpack_from("<I", b, p)
    p += 4 + n
    at["inst0_len"] = p
    return at, (nv, nc, ne, cs, nt)

def forged(off, fmt, value):
    b = bytearray(good)
    struct.pack_into(fmt, b, off, value)
    return seal(bytes(b))

# 300 random byte flips: the checksum refuses every one before any byte is used
rnd = random.Random(12)
for k in range(300):
    b = bytearray(good)
    i = rnd.randrange(len(b))
    b[i] ^= rnd.randrange(1, 256)
    resume(bytes(b), "checkpoint", "flip %d of byte %d" % (k, i))
# cut short at any length
for n in (0, 7, 8, 16, 31, len(good) // 2, len(good) - 9, len(good) - 8, len(good) - 1):
    resume(good[:n], "not a vmflow checkpoint" if n < 32 else "damaged", "truncated to %d bytes" % n)
# forged behind the checksum: counts far beyond the file, indices out of range
at, (nv, nc, ne, cs, nt) = layout(good)
H = at["header"]
big = 2**31 - 1
cases = [
    (H, "<i", big, "its mesh header gives 2147483647 vertices"),
    (H + 4, "<i", big, "describes no tissue"),
    (H + 8, "<i", big, "describes no tissue"),
    (H + 12, "<i", big, "describes no tissue"),
    (H + 16, "<i", big, "describes no tissue"),
    (H, "<i", -1, "describes no tissue"),
    (16, "<I", 2**32 - 1, "ends inside the pipeline"),
    (at["cell_nv"], "<i", big, "cell 0: 2147483647 vertices"),
    (at["cell_v"], "<i", 10**6, "cell 0 lists vertex 1000000 (the mesh has %d)" % nv),
    (at["cell_v"], "<i", -5, "cell 0 lists vertex -5"),
    (at["edge"], "<i", nv, "junction 0 joins vertices %d" % nv),
    (at["clock"], "<d", float("nan"), "corrupt checkpoint: t = nan"),
    (at["clock"], "<d", -1e308, "corrupt checkpoint: t = -1e+308"),
    (at["nobs"], "<i", big, "2147483647 observers"),
    (at["nsum"], "<i", big, "2147483647 summary entries"),
    (at["ninst"], "<i", big, "2147483647 plugin instances"),
    (at["inst0_path"], "<I", 2**32 - 1, "ends inside the plugins' states"),
    (at["inst0_len"], "<Q", 2**64 - 1, "ends inside the plugins' states"),
]
for off, fmt, value, want in cases:
    resume(forged(off, fmt, value), want, "field at %d = %r" % (off, value))
# a pipeline text that is not this run's, sealed: refused by the key comparison
b = bytearray(good)
i = good.index(b"K_P: 0.02", 20)
b[i:i + 9] = b"K_P: 0.05"
resume(seal(bytes(b)), "forces[0].K_P: 0.05 in the checkpoint, 0.02 in pipeline.resolved.yaml", "forged pipeline")
# the format before checksums
b = bytearray(good)
struct.pack_into("<I", b, 8, 1)
resume(bytes(b), "checkpoint format 1", "format 1")
open(d + "/checkpoint", "wb").write(good)
sys.exit(1 if fails else 0)
PY
[ $? -eq 0 ] && ok
"$V" run --resume "$d" -q >"$T/intact.log" 2>&1 && ok || bad "the intact checkpoint no longer resumes: $(tail -3 "$T/intact.log")"

# ---- special files: a FIFO in vmflow's place is refused, never waited on ----
run -o "$T/base" --max-steps 150 >/dev/null 2>&1 || bad "the run to copy" # to go on
for name in checkpoint .vmflow-files .vmflow.lock; do
	for how in new overwrite resume; do
		d="$T/fifo_${how}_$name"
		if [ $how = new ]; then mkdir -p "$d"; else cp -a "$T/base" "$d"; rm -f "$d/$name"; fi
		mkfifo "$d/$name"
		case $how in
		new) timeout 20 "$V" run "$CFG" -q "${SHORT[@]}" -o "$d" ;;
		overwrite) timeout 20 "$V" run "$CFG" -q "${SHORT[@]}" -o "$d" --overwrite ;;
		resume) timeout 20 "$V" run --resume "$d" -q ;;
		esac >"$d.log" 2>&1
		rc=$?
		# refused with a message (a FIFO where --overwrite removes a listed name may also
		# just be removed: then the run goes on)
		if [ $rc = 124 ]; then bad "FIFO $name ($how): blocked"
		elif [ $rc = 1 ] && grep -qE "$name is not a regular file; move it away|holds the files of an earlier run" "$d.log"; then ok
		elif [ $rc = 0 ] && [ $how = overwrite ] && [ -f "$d/$name" ]; then ok
		else bad "FIFO $name ($how): exit $rc: $(tail -2 "$d.log")"; fi
	done
done

# ---- hard links: a resume appends to its own files, never through a link ----
# a `cp -al` snapshot of a stopped run, then the original resumed: the snapshot is as it was
"$V" run "$CFG" -q "${SHORT[@]}" -o "$T/hl" --max-steps 150 --set checkpoint.every=100 >/dev/null 2>&1
cp -al "$T/hl" "$T/hl_snap"
ln "$T/hl/log.csv" "$T/outside/log_linked.csv"
(cd "$T/hl_snap" && find . -type f -exec md5sum {} + | sort) >"$T/snap.md5"
cp "$T/outside/log_linked.csv" "$T/log_before.csv"
"$V" run --resume "$T/hl" -q >"$T/hl.log" 2>&1 || bad "resume of the linked run: $(tail -2 "$T/hl.log")"
(cd "$T/hl_snap" && find . -type f -exec md5sum {} + | sort) | cmp -s - "$T/snap.md5" && ok ||
	bad "resuming wrote into the cp -al snapshot: $(cd "$T/hl_snap" && md5sum -c "$T/snap.md5" 2>&1 | grep -v ': OK' | head -3)"
cmp -s "$T/outside/log_linked.csv" "$T/log_before.csv" && ok || bad "resuming wrote through a hard link to log.csv"
"$V" run --resume "$T/hl_snap" -q >"$T/hl_snap.log" 2>&1 && cmp -s "$T/hl/log.csv" "$T/hl_snap/log.csv" && ok ||
	bad "the snapshot does not resume to the same log: $(tail -2 "$T/hl_snap.log")"
# a snapshot taken while a run goes on shares its lock file: a second run in the original
# folder is still refused as in use (the lock is replaced only once it is held)
"$V" run "$CFG" -q -o "$T/hr" --set stages.1.until=1e5 >/dev/null 2>&1 &
hpid=$!
if wait_for -p $hpid 300 "run $hpid to hold $T/hr's lock" holds_lock "$T/hr" $hpid; then
	cp -al "$T/hr" "$T/hr_snap" 2>/dev/null
	"$V" run --resume "$T/hr" -q >"$T/hr.log" 2>&1
	rc=$?
	[ $rc = 1 ] && grep -q "error: in use by vmflow pid $hpid" "$T/hr.log" && ok || bad "a linked lock let a second run in: exit $rc, $(cat "$T/hr.log")"
fi
kill $hpid; wait $hpid 2>/dev/null
# vmflow movie writes a new movie.mp4 (a stand-in ffmpeg records what it is given): a
# hard-linked one is replaced, not written into, and every name reaches ffmpeg as a file:
# path, never as a URL (a folder named http:)
mkdir -p "$T/bin" "$T/http:" && d="$T/http:/127.0.0.1:9%d"
mkdir -p "$d/frames" && touch "$d/frames/frame_000000.png"
cat >"$T/bin/ffmpeg" <<'SH'
#!/bin/sh
printf '%s\n' "$@" >"$FFARGS"
for a; do out=$a; done
case $out in file:*) echo movie >"${out#file:}" ;; *) exit 1 ;; esac
SH
chmod +x "$T/bin/ffmpeg"
echo precious >"$T/outside/movie.mp4" && ln "$T/outside/movie.mp4" "$d/movie.mp4"
(cd "$T/http:" && FFARGS="$T/ffargs" PATH="$T/bin:$PATH" "$V" movie "127.0.0.1:9%d") >"$T/movie2.log" 2>&1
rc=$?
[ $rc = 0 ] && [ "$(cat "$T/outside/movie.mp4")" = precious ] && [ "$(cat "$d/movie.mp4")" = movie ] && ok ||
	bad "movie over a hard link: exit $rc, $(cat "$T/movie2.log")"
grep -qx -- "-protocol_whitelist" "$T/ffargs" && grep -qx "file" "$T/ffargs" &&
	grep -qxF "file:${d//%/%%}/frames/frame_%06d.png" "$T/ffargs" && ! grep -v "^file:\|^-\|^[a-z0-9(),*/:=]*$" "$T/ffargs" | grep -q . && ok ||
	bad "ffmpeg was given: $(tr '\n' ' ' <"$T/ffargs")"
[ ! -e "$d/movie.mp4.tmp" ] && ok || bad "movie left its temporary file"

finish
