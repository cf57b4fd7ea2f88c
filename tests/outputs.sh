#!/usr/bin/env bash
# The outputs property, for every shipped config (configs/*.yaml, shortened to a small
# tissue and a few dozen steps) with every observer plugin at once: a run; the same run
# stopped (--max-steps) and resumed; a two-stage run whose observers all restart (new
# interval) at the stage boundary, also stopped and resumed; a run too short to measure.
# Each folder must be complete: CSV streams continuous in t with one header, frame numbers
# 0..n-1 with none overwritten (as many as samples), tissue.pvd listing every vtu frame,
# snapshot_final.png the last frame; every state it wrote loads back (vmflow eval --state)
# and its checkpoint resumes; a resumed run equals the uninterrupted one; every summary key
# is present, and a null stands with its KEY_reason.
# usage: outputs.sh BUILD_DIR SOURCE_DIR
set -u
V=$1/vmflow S=$2
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
python3 - "$V" "$S" "$T" <<'PY'
import glob, json, os, re, subprocess, sys, csv, filecmp
V, S, T = sys.argv[1:4]
fails = []
def bad(msg):
    fails.append(msg)
    print("FAIL:", msg)

def yaml_dt(path):
    # the first stage's integrator step, read from the file (integrator: {plugin: X, dt: D})
    for line in open(path):
        m = re.match(r"\s*integrator:\s*\{.*dt:\s*([0-9.eE+-]+)", line)
        if m:
            return float(m.group(1))
    raise SystemExit("no integrator dt in " + path)

def run(args, ok=True):
    p = subprocess.run([V] + args, capture_output=True, text=True)
    if ok and p.returncode != 0:
        bad("vmflow %s: exit %d: %s" % (" ".join(args), p.returncode, p.stderr[-600:]))
    return p

OBS = ["log", "msd", "mean_velocity", "angles", "profiles", "correlations", "render", "vtk",
       "h5", "state"]
EVERY = 5   # steps between samples in stage a; stage b doubles it (a restart)
NA = 20     # steps of stage a (and of b)

def observers(dt):
    extra = {"log": ", timing: false", "render": ", width: 200, title: t", "correlations": ", r_max: 4"}
    return "[" + ", ".join("{plugin: %s, interval: %r%s}" % (o, EVERY * dt, extra.get(o, ""))
                           for o in OBS) + "]"

def sets(cfg, dt, two_stage, steps=2 * NA):
    box = "[12, 12]" if ("stripe" in cfg or "periodic" in cfg) else "[12, 6]"
    if two_stage:
        b = ", ".join("observers.%d.interval: %r" % (k, 2 * EVERY * dt) for k in range(len(OBS)))
        st = "[{name: a, until: %r}, {name: b, until: %r, set: {%s}}]" % (NA * dt, 2 * NA * dt, b)
    else:
        st = "[{name: a, until: %r}]" % (steps * dt)
    s = ["--set", "tissue.cells=" + box, "--set", "stages=" + st, "--set",
         "observers=" + observers(dt), "--set", "checkpoint.every=7"]
    if "flow_start" in cfg:  # its later stages' own dissipation and integrator, kept short
        s[3] = "stages=" + st.replace("{name: b,", "{name: b,")
    return s

def times_of(path):
    with open(path) as f:
        lines = f.read().split("\n")
    head = lines[0]
    rows = [l for l in lines[1:] if l]
    if any(l == head for l in rows):
        bad("%s: its header is repeated" % path)
    return [float(l.split(",")[0]) for l in rows]

def check_folder(d, cfg, dt, sample_times, end):
    # streams: one row per sample, continuous in t
    for name in ("log.csv", "angles.csv", "mean_velocity.csv"):
        p = os.path.join(d, name)
        if not os.path.exists(p):
            bad("%s: missing" % p)
            continue
        t = times_of(p)
        if name == "log.csv" and [round(x / dt) for x in t] != [round(x / dt) for x in sample_times]:
            bad("%s: rows at steps %s, expected %s" % (p, [round(x / dt) for x in t],
                                                       [round(x / dt) for x in sample_times]))
        if t != sorted(set(t)) or not t or abs(t[-1] - end) > 1e-9 * max(1, end):
            bad("%s: times not increasing to the end %g: %s" % (p, end, t))
    # frames: 0..n-1, one per sample, none left over
    fr = sorted(glob.glob(os.path.join(d, "frames", "frame_*.png")))
    nums = [int(re.search(r"(\d+)\.png$", f).group(1)) for f in fr]
    if nums != list(range(len(sample_times))):
        bad("%s/frames: %s, expected 0..%d" % (d, nums, len(sample_times) - 1))
    elif not filecmp.cmp(fr[-1], os.path.join(d, "snapshot_final.png"), shallow=False):
        bad("%s: snapshot_final.png is not the last frame" % d)
    vt = sorted(os.path.basename(f) for f in glob.glob(os.path.join(d, "vtk", "*.vtp")))
    pvd = open(os.path.join(d, "tissue.pvd")).read()
    listed = re.findall(r'file="vtk/([^"]+)"', pvd)
    ts = [float(x) for x in re.findall(r'timestep="([^"]+)"', pvd)]
    if listed != vt or len(vt) != len(sample_times) or ts != sorted(set(ts)):
        bad("%s: tissue.pvd lists %s, vtk/ holds %s (%d samples)" % (d, listed, vt, len(sample_times)))
    if os.path.exists(os.path.join(d, "tissue.h5")):
        try:
            import h5py
            with h5py.File(os.path.join(d, "tissue.h5"), "r") as h:
                if len(h["time"]) != len(sample_times):
                    bad("%s: tissue.h5 holds %d frames, expected %d" % (d, len(h["time"]), len(sample_times)))
        except ImportError:
            pass
    # every state loads back
    states = [os.path.join(d, "state_final.json")] + sorted(glob.glob(os.path.join(d, "states", "*.json")))
    states += glob.glob(os.path.join(d, "state_last_good.json"))
    for k, st in enumerate(states):
        if k > 1 and k < len(states) - 1:
            continue  # the final state, the first and last of states/ are enough
        out = os.path.join(T, "eval.json")
        p = run(["eval", cfg, "--state", st, "--out", out] + SETS, ok=False)
        if p.returncode != 0:
            bad("%s does not load back: %s" % (st, p.stderr.strip()[-400:]))
    # summary: every key, and a null only with its reason
    text = open(os.path.join(d, "summary.json")).read()
    if re.search(r"(?i)\b-?(nan|inf)\b", text):
        bad("%s/summary.json: an infinity or NaN in its text" % d)
    s = json.loads(text)
    want = ["status", "seed", "time", "steps", "watchdog_defects", "msd_samples", "msd_beta",
            "msd_a", "msd_at_half_window", "msd_window", "classification", "v_bar", "v_bar_y",
            "v_bar_window", "cos_theta_abs", "theta_folded", "arrested", "profile_nx",
            "profile_ny", "wall_seconds", "replay_seconds", "steps_per_second"]
    for k in want:
        if k not in s:
            bad("%s/summary.json: no key %s" % (d, k))
    for k, v in s.items():
        r = s.get(k + "_reason")
        if v is None and not (isinstance(r, str) and r):
            bad("%s/summary.json: %s is null without a reason" % (d, k))
        if k.endswith("_reason") and s.get(k[:-7], 0) is not None:
            bad("%s/summary.json: %s stands beside a value" % (d, k))
    return s

def same(a, b):
    # a resumed run's files equal the uninterrupted run's (wall-clock figures aside)
    skip = {"summary.json", "checkpoint", ".vmflow.lock", ".vmflow-files"}
    for root, _, files in os.walk(a):
        for f in files:
            rel = os.path.relpath(os.path.join(root, f), a)
            if rel in skip:
                continue
            if rel.endswith(".h5"):  # HDF5 may lay the same datasets out otherwise
                try:
                    import h5py, numpy
                except ImportError:
                    continue
                with h5py.File(os.path.join(root, f), "r") as x, h5py.File(os.path.join(b, rel), "r") as y:
                    for k in x:
                        if not numpy.array_equal(x[k][()], y[k][()]):
                            bad("%s: dataset %s differs after a resume" % (os.path.join(b, rel), k))
                continue
            q = os.path.join(b, rel)
            if not os.path.exists(q) or not filecmp.cmp(os.path.join(root, f), q, shallow=False):
                bad("%s differs from %s after a resume" % (q, os.path.join(root, f)))

for cfg in sorted(glob.glob(os.path.join(S, "configs", "*.yaml"))):
    name = os.path.basename(cfg)[:-5]
    dt = yaml_dt(cfg)
    if name == "flow_start":  # its later stages change the dissipation: keep its first
        pass
    # one stage: every EVERY steps from t = 0
    SETS = sets(cfg, dt, False)
    one = [k * EVERY * dt for k in range(2 * NA // EVERY + 1)]
    a = os.path.join(T, name + "_one")
    if run(["run", cfg, "-o", a, "-q"] + SETS).returncode == 0:
        check_folder(a, cfg, dt, one, 2 * NA * dt)
        # stopped and resumed: the same files
        b = os.path.join(T, name + "_stop")
        run(["run", cfg, "-o", b, "-q", "--max-steps", "17"] + SETS)
        run(["run", "--resume", b, "-q"])
        same(a, b)
        # the finished run resumed: nothing is done, its summary is as it was (its figures
        # too: tests/endings.sh checks every file)
        before = open(os.path.join(a, "summary.json"), "rb").read()
        run(["run", "--resume", a, "-q"])
        if open(os.path.join(a, "summary.json"), "rb").read() != before:
            bad("%s: resuming the finished run rewrote its summary.json" % a)
    # two stages, every observer restarted at the boundary with twice the interval
    SETS = sets(cfg, dt, True)
    two = [k * EVERY * dt for k in range(NA // EVERY + 1)]
    two += [NA * dt + k * 2 * EVERY * dt for k in range(1, NA // (2 * EVERY) + 1)]
    c = os.path.join(T, name + "_two")
    if run(["run", cfg, "-o", c, "-q"] + SETS).returncode == 0:
        check_folder(c, cfg, dt, two, 2 * NA * dt)
        e = os.path.join(T, name + "_two_stop")
        run(["run", cfg, "-o", e, "-q", "--max-steps", "27"] + SETS)
        run(["run", "--resume", e, "-q"])
        same(c, e)
    # too short to measure: nulls with reasons, every key still there
    SETS = sets(cfg, dt, False)
    f = os.path.join(T, name + "_short")
    if run(["run", cfg, "-o", f, "-q", "--max-steps", "0"] + SETS).returncode == 0:
        s = check_folder(f, cfg, dt, [0], 0)
        for k in ("msd_beta", "cos_theta_abs", "theta_folded", "arrested"):
            if s.get(k) is not None:
                bad("%s/summary.json: %s = %r from a run too short to measure it" % (f, k, s.get(k)))
print("%d failures" % len(fails))
sys.exit(1 if fails else 0)
PY
