#!/usr/bin/env bash
# Out of memory anywhere in a run (tests/failalloc.c fails one allocation of malloc, calloc
# or realloc, the N-th, and then every one from the N-th on, for N across all a short run
# makes: tests/data/oom_run.yaml), and the first allocation of each of its call sites once
# (however rarely a site allocates: one every N-th call misses a list grown once). Whatever
# fails, vmflow never crashes, and
#   - a run that exits 0 wrote exactly what the run without failures wrote (nothing lost
#     quietly: a sample, a T1 row, a checkpoint);
#   - a run that exits 1 either never started (said so, and left no summary) or ended
#     "interrupted" with stopped_by naming memory (a rerun in a sound machine goes on),
#     never "failed" or a disk full;
#   - no file of the folder holds NaN, every JSON file parses, no temporary is left
#     under a final name.
# The same for the run started from a state file (--state: the state reader's allocations,
# the first STATE_N of that run's, every 13th), and for `--resume` of a run stopped midway
# (the checkpoint's reader, every 4th of its call sites): one that fails there keeps its
# folder resumable, and a second --resume in a sound machine ends as the run without any.
# And out of memory before the run exists, while the pipeline is parsed and validated
# (VMFLOW_FAIL_PARSE: the YAML, --set, the schemas and defaults, the stages' copies), for a
# few shipped configs and the resolved file a --resume reads: the first allocation of each
# call site of the parsing fails once, then every allocation from a few points on.
# usage: oom_sweep.sh BUILD_DIR SOURCE_DIR [STRIDE] (every STRIDE-th N; 1: all of them)
# Skipped where LD_PRELOAD cannot reach vmflow (no glibc, a platform without it, ASAN).
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
B=$(cd "$1" && pwd) S=$2 V=$B/vmflow STRIDE=${3:-97}
PY=/usr/bin/python3; [ -x $PY ] || PY=python3
SO=$B/tests/failalloc.so
CFG=$S/tests/data/oom_run.yaml
[ -f "$SO" ] || skip "no $SO"
grep -q "^VMFLOW_ASAN:BOOL=ON" "$B/CMakeCache.txt" 2>/dev/null && skip "an ASAN build has its own allocator"
# a preload that works writes its count at exit, whatever the command: none, or a loader's
# error (no glibc's __libc_malloc), is this machine's, not vmflow's
VMFLOW_ALLOC_COUNT=$T/probe LD_PRELOAD=$SO $V --version >"$T/probe.log" 2>&1
[ -s "$T/probe" ] || skip "LD_PRELOAD of $SO does not reach $V here (it needs glibc's dynamic loader): $(head -c 300 "$T/probe.log")"

# the reference: no failure; it counts the allocations
ARGS=()
VMFLOW_ALLOC_COUNT=$T/count LD_PRELOAD=$SO $V run "$CFG" -o "$T/ref" -q >"$T/ref.log" 2>&1 &&
	grep -q '"status": "finished"' "$T/ref/summary.json" && ok || { bad "the reference run: $(tail -3 "$T/ref.log")"; finish; }
read -r n sites <"$T/count"
[ "$n" -gt 1000 ] && [ "$sites" -gt 100 ] && ok ||
	bad "the reference run made only $n allocations from ${sites:-?} call sites: does failalloc.so see vm_run_create?"

# the run's outputs, comparable: the figures of the wall clock left out
# usage: same_as_ref DIR [NAME...] (NAMEs: files left out)
same_as_ref() {
	$PY - "$T/ref" "$@" <<'PY'
import json, os, sys
ref, got = sys.argv[1:3]
clock = {"wall_seconds", "replay_seconds", "steps_per_second"}
def files(d):
    out = set()
    for root, _, names in os.walk(d):
        for f in names:
            out.add(os.path.relpath(os.path.join(root, f), d))
    return out - {".vmflow.lock", ".vmflow-files", "checkpoint"} - set(sys.argv[3:])
a, b = files(ref), files(got)
if a != b:
    sys.exit("files differ: %s" % sorted(a ^ b))
for f in sorted(a):
    x = open(os.path.join(ref, f), "rb").read()
    y = open(os.path.join(got, f), "rb").read()
    if f == "summary.json":
        x, y = ({k: v for k, v in json.loads(t).items() if k not in clock} for t in (x, y))
    elif f == "log.csv":
        x, y = ([l.split(b",")[:8] for l in t.splitlines()] for t in (x, y))
    if x != y:
        sys.exit("%s differs" % f)
PY
}

# what any folder must be, however its run ended
sound_folder() {
	$PY - "$1" <<'PY'
import json, os, sys
d = sys.argv[1]
for root, _, names in os.walk(d):
    for f in names:
        p = os.path.join(root, f)
        if f.endswith(".tmp"):
            continue  # a temporary is listed in .vmflow-files: --resume, --overwrite clear it
        t = open(p, "rb").read()
        if f != "checkpoint" and (b"nan" in t.lower() or b"inf," in t.lower()):
            sys.exit("%s holds a non-finite value" % p)
        if f.endswith(".json"):
            try:
                json.loads(t)
            except ValueError as e:
                sys.exit("%s does not parse: %s" % (p, e))
PY
}

# one run with allocation N failing (MODE "": that one; "+": it and all after; "s": the
# first allocation of the N-th call site met)
try() {
	local N=$1 mode=$2 d=$T/r$1$2 how=VMFLOW_FAIL_ALLOC=$1$2 what="allocation $1$2"
	[ "$mode" = s ] && how=VMFLOW_FAIL_SITE=$N what="the first allocation of call site $N"
	env "$how" LD_PRELOAD=$SO $V run "$CFG" -o "$d" -q "${ARGS[@]}" >"$d.log" 2>&1
	local rc=$?
	what+="${ARGS[*]:+ (${ARGS[*]})}"
	if [ $rc -ge 2 ]; then
		bad "$what: exit $rc: $(tail -2 "$d.log")"
		return
	fi
	if [ $rc = 0 ]; then
		local why
		why=$(same_as_ref "$d" 2>&1) && ok || bad "$what: exit 0, but $why"
	elif [ -f "$d/summary.json" ]; then
		grep -q '"status": "interrupted"' "$d/summary.json" &&
			grep -q '"stopped_by": "out of memory' "$d/summary.json" && ok ||
			bad "$what: $(grep -E '"status"|"stopped_by"' "$d/summary.json" | tr -d '\n'); $(grep -m1 error: "$d.log")"
	elif [ -e "$d/pipeline.resolved.yaml" ]; then
		# ran, and could not write its summary at the end: said so, for memory
		grep -qE "error: .*summary.json: .*(out of memory|Cannot allocate memory)" "$d.log" && ok ||
			bad "$what: exit 1, no summary and no word of memory: $(tail -2 "$d.log")"
	else
		# never started: said why, and left nothing of its own
		grep -q "error" "$d.log" && ok || bad "$what: exit 1 and no summary, no error said: $(tail -2 "$d.log")"
		[ ! -e "$d" ] || [ -z "$(ls -A "$d" | grep -v '^\.vmflow')" ] && ok ||
			bad "$what: a run that never started left $(ls -A "$d" | tr '\n' ' ')"
	fi
	[ -d "$d" ] && { local s; s=$(sound_folder "$d" 2>&1) && ok || bad "$what: $s"; }
	rm -rf "$d" "$d.log"
}

for ((N = 1; N <= n; N += STRIDE)); do
	try $N ""
done
for ((N = 1; N <= sites; N++)); do
	try $N s
done
# memory gone for good, from a few points of the run on
for N in $((n / 4)) $((n / 2)) $((3 * n / 4)) $((n - 50)) $((n - 5)); do
	try $N +
done

# from a state file: its reader's allocations come first
cp "$T/ref/states/state_000000100.json" "$T/start.json" # t = 1
ARGS=(--state "$T/start.json")
rm -rf "$T/ref"
LD_PRELOAD=$SO $V run "$CFG" -o "$T/ref" -q "${ARGS[@]}" >"$T/ref.log" 2>&1 &&
	grep -q '"status": "finished"' "$T/ref/summary.json" && ok || { bad "the reference run from a state: $(tail -3 "$T/ref.log")"; finish; }
STATE_N=${STATE_N:-300}
for ((N = 1; N <= STATE_N; N += 13)); do
	try $N ""
done

# Out of memory while the pipeline is parsed: exit 1 saying "out of memory", no crash, and
# no block the parsing allocated left unfreed beyond those the run without failures leaves
# (the dynamic loader's own, for the stack walker); one that ends well parsed the pipeline
# it would have: the same failure in a run (its parsing is the same, allocation for
# allocation) writes the same pipeline.resolved.yaml (nothing defaulted quietly). The
# command: check (it parses as run does, and writes nothing).
# usage: parse_try WHAT ENV -- VMFLOW_ARGS...
parse_try() {
	local what="$1 ($2)" how=$2 rc live
	shift 3
	env VMFLOW_FAIL_PARSE=1 VMFLOW_ALLOC_LIVE=$T/live "$how" LD_PRELOAD=$SO $V check "$@" \
		>"$T/p.log" 2>&1
	rc=$?
	read -r live <"$T/live"
	if [ $rc = 0 ]; then
		rm -rf "$T/p"
		env VMFLOW_FAIL_PARSE=1 "$how" LD_PRELOAD=$SO $V run "$@" -o "$T/p" -q --max-steps 0 \
			>"$T/p.log" 2>&1 && cmp -s "$T/pref/pipeline.resolved.yaml" "$T/p/pipeline.resolved.yaml" && ok ||
			bad "$what: exit 0, but the run's pipeline.resolved.yaml differs: $(diff "$T/pref/pipeline.resolved.yaml" "$T/p/pipeline.resolved.yaml" 2>&1 | head -3)"
	elif [ $rc = 1 ] && grep -qE "error: .*(out of memory|Cannot allocate memory)" "$T/p.log"; then
		ok
	else
		bad "$what: exit $rc: $(head -c 400 "$T/p.log")"
	fi
	[ "$live" -ge 0 ] && [ "$live" -le "$live0" ] && ok || bad "$what: $live blocks of the parsing never freed (the run without failures leaves $live0)"
}
# one pipeline: the reference, then every call site, then memory gone from a few points on
parse_sweep() {
	local name=$1 n sites N
	shift
	rm -rf "$T/pref"
	VMFLOW_FAIL_PARSE=1 VMFLOW_ALLOC_COUNT=$T/pcount VMFLOW_ALLOC_LIVE=$T/live LD_PRELOAD=$SO \
		$V run "$@" -o "$T/pref" -q --max-steps 0 >"$T/pref.log" 2>&1 && ok ||
		{ bad "$name: the reference: $(tail -2 "$T/pref.log")"; return; }
	read -r n sites <"$T/pcount"
	read -r live0 <"$T/live"
	[ "$n" -gt 300 ] && [ "$sites" -gt 30 ] && [ "$live0" -ge 0 ] && ok ||
		bad "$name: the parsing made only $n allocations from ${sites:-?} call sites (does failalloc.so see vm_pipeline_load?)"
	for ((N = 1; N <= sites; N++)); do
		parse_try "$name: parsing, the first allocation of call site $N" VMFLOW_FAIL_SITE=$N -- "$@"
	done
	for N in $((n / 5)) $((n / 2)) $((4 * n / 5)) $((n - 3)); do
		parse_try "$name: parsing, allocations $N on" VMFLOW_FAIL_ALLOC=$N+ -- "$@"
	done
}
parse_sweep quickstart "$S/configs/quickstart.yaml" --set forces.0.K_P=0.04 \
	--set "observers=[{plugin: log, every: 10}]" --set watchdog.every=50 --set t1.log=true
parse_sweep channel_internal "$S/configs/channel_internal.yaml"
parse_sweep flow_start "$S/configs/flow_start.yaml" # stages that set keys: the stages' copies
parse_sweep voronoi_tissue "$S/configs/voronoi_tissue.yaml"

# --resume of a run stopped midway (--max-steps: a checkpoint in stage a), failing the
# first allocation of its K-th call site
ARGS=()
rm -rf "$T/ref"
$V run "$CFG" -o "$T/ref" -q >"$T/ref.log" 2>&1 && ok || bad "the reference run: $(tail -3 "$T/ref.log")"
$V run "$CFG" -o "$T/stop" -q --max-steps 250 >"$T/stop.log" 2>&1 && ok || bad "the stopped run: $(tail -3 "$T/stop.log")"
cp -a "$T/stop" "$T/rcount"
VMFLOW_ALLOC_COUNT=$T/count LD_PRELOAD=$SO $V run --resume "$T/rcount" -q >"$T/rcount.log" 2>&1 &&
	same_as_ref "$T/rcount" && ok || bad "the resumed run without failures: $(tail -2 "$T/rcount.log")"
read -r n sites <"$T/count"
for ((N = 1; N <= sites; N += 4)); do
	d=$T/res$N what="--resume, the first allocation of call site $N"
	cp -a "$T/stop" "$d"
	VMFLOW_FAIL_SITE=$N LD_PRELOAD=$SO $V run --resume "$d" -q >"$d.log" 2>&1
	rc=$?
	if [ $rc -ge 2 ]; then
		bad "$what: exit $rc: $(tail -2 "$d.log")"
	elif [ $rc = 0 ]; then
		why=$(same_as_ref "$d" 2>&1) && ok || bad "$what: exit 0, but $why"
	else
		grep -q "error" "$d.log" && ok || bad "$what: exit 1 and no error said: $(tail -2 "$d.log")"
		! grep -q '"status": "failed"' "$d/summary.json" && ok || bad "$what: failed: $(grep -E '"stopped_by"' "$d/summary.json")"
		s=$(sound_folder "$d" 2>&1) && ok || bad "$what: $s"
		# the last sound state the failed attempt wrote stays (the resumed run's end
		# does not remove it): the rest is the run's
		lg=; [ -f "$d/state_last_good.json" ] && lg=state_last_good.json
		$V run --resume "$d" -q >"$d.again.log" 2>&1 && why=$(same_as_ref "$d" $lg 2>&1) && ok ||
			bad "$what: the folder it left does not resume to the run's end: ${why:-$(grep -m2 error "$d.again.log")}"
	fi
	rm -rf "$d" "$d.log" "$d.again.log"
done

# --resume out of memory while it parses the run's pipeline.resolved.yaml: refused saying
# so, its folder as it was (names, sizes, mtimes, bytes), so that it resumes later
tree() { (cd "$1" && find . -printf '%p %y %s %T@\n' | sort && find . -type f -exec md5sum {} + | sort); }
tree "$T/stop" >"$T/stop.tree"
cp -a "$T/stop" "$T/pres"
VMFLOW_FAIL_PARSE=1 VMFLOW_ALLOC_COUNT=$T/pcount LD_PRELOAD=$SO $V run --resume "$T/pres" -q --max-steps 0 >"$T/pres.log" 2>&1 && ok ||
	bad "--resume, the reference: $(tail -2 "$T/pres.log")"
read -r n sites <"$T/pcount"
fresh=0 # the copy is the stopped run's still: a refused resume leaves it so
for ((N = 1; N <= sites; N++)); do
	[ $fresh = 1 ] || { rm -rf "$T/pres" && cp -a "$T/stop" "$T/pres" && fresh=1; }
	VMFLOW_FAIL_PARSE=1 VMFLOW_FAIL_SITE=$N LD_PRELOAD=$SO $V run --resume "$T/pres" -q --max-steps 0 >"$T/pres.log" 2>&1
	rc=$?
	what="--resume, parsing its pipeline, the first allocation of call site $N"
	if [ $rc = 1 ]; then
		grep -qE "error: .*(out of memory|Cannot allocate memory)" "$T/pres.log" && tree "$T/pres" | cmp -s "$T/stop.tree" - && ok ||
			{ fresh=0; bad "$what: exit 1, and $(grep -q 'out of memory' "$T/pres.log" && echo "the folder changed" || head -c 300 "$T/pres.log")"; }
	else
		fresh=0 # it went on
		[ $rc = 0 ] && ok || bad "$what: exit $rc: $(head -c 300 "$T/pres.log")"
	fi
done
finish
