#!/usr/bin/env python3
"""Large tissues: the step's cost against the tissue's size, threads and memory.

For periodic boxes of n x n cells (configs/periodic_internal.yaml, heun dt = 0.16), each
stepped from a state early in its development: the lattice run to the same simulated time
(--until, default t = 168.64, the 200 x 200 scene of bench/make_scenes.sh, whose file is
reused), so that every size is in the same stage of the same process and its T1 rate per
cell is comparable. Each state is made once and kept in --cache (default BUILD/scenes,
where `make bench` keeps its scenes; $VMFLOW_SCENES is looked in too, read only); a making
that is interrupted resumes from its checkpoint at the next invocation.

Per size, vmflow_bench steps the state (--warmup steps, then --steps timed, the floor
interleaved) and the table gives per step: T1s, the mean and median in ms, the floor (one
force pass and two-column solve per right-hand side on a fresh factor), x = mean / floor,
forces + solve, and the T1 upkeep (the T1 pass and the factor's upkeep of the topology:
updates, refreshes, new orderings and the rest of it) per step in ms and per T1 in us; the
peak resident memory of `vmflow run --state` for --memory-steps steps; exp5_h, the hours
of an experiment 5 run (2e4 units of time) at the mean. From the two largest sizes, the
growth of the per-T1 cost with N and what a 1000 x 1000 run would take.

--threads 1,2 runs each size with each thread count, interleaved (1, 2, 1, 2 ... for
--rounds rounds), and prints the speed-up, the serial fraction f by Amdahl's law from the
T-thread speed-up S (S = 1 / (f + (1 - f) / T), so f = (T / S - 1) / (T - 1)) and the
speed-ups it predicts on 8 and 16 cores. The build must know the pipeline key `threads`.

Memory: the peak resident set of a few steps of `vmflow run` (no observers) from the
lattice for every size and --memory-sizes, from the developed state where there is one;
bytes per cell from the two largest lattice sizes below 1000 x 1000, scaled by developed /
lattice at the largest developed size, give the prediction for 1000 x 1000 (which fits
here: --memory-sizes 600,800,1000 measures it too, from the lattice, as a check).

Wall times are only worth what the machine's quiet is: run it with nothing else running.

usage: scaling.py BUILD [--sizes 50,100,200,400] [--steps 25] [--warmup 3] [--until 168.64]
                  [--threads 1,2] [--rounds 2] [--memory-sizes 600,800] [--memory-steps 3]
                  [--cache DIR] [--states-only]

--states-only makes the missing states and stops (it needs no quiet machine).
"""
import argparse
import gzip
import math
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

SRC = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CONFIG = os.path.join(SRC, "configs", "periodic_internal.yaml")
DT = 0.16
INTEGRATOR = "integrator={plugin: heun, dt: %g}" % DT
BIG = 1000  # the predicted size: BIG x BIG cells
EXP5_UNITS = 2e4  # experiment 5's run length (configs/study/exp5_correlations.yaml)


def die(msg):
	print("scaling.py: " + msg, file=sys.stderr)
	sys.exit(2)


def int_list(s, what):
	try:
		v = [int(x) for x in s.split(",") if x.strip()]
	except ValueError:
		die("%s: '%s' is not a comma-separated list of integers" % (what, s))
	if any(x < 1 for x in v):
		die("%s: '%s': every value must be >= 1" % (what, s))
	return v


def cells_set(n):
	return "tissue.cells=[%d, %d]" % (n, n)


def run_rss(cmd):
	"""(exit code, peak resident set in MB, wall seconds, CPU seconds, stderr) of one child"""
	w0 = time.monotonic()
	with tempfile.TemporaryFile() as err:
		p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=err)
		_, status, ru = os.wait4(p.pid, 0)
		p.returncode = os.waitstatus_to_exitcode(status)
		err.seek(0)
		msg = err.read().decode(errors="replace")
	return (p.returncode, ru.ru_maxrss / 1024.0, time.monotonic() - w0, ru.ru_utime + ru.ru_stime,
		msg)


def state_name(n, until):
	# t168 is bench/make_scenes.sh's name for t = 168.64: its 200 x 200 scene is this one
	tag = "t168" if until == 168.64 else "t%g" % until
	return "periodic%dx%d_zeta0.1_%s.json.gz" % (n, n, tag)


def making_run(cache, n, until):
	"""the run folder a state is made in, beside it in the cache: kept until the state is,
	so that an interrupted making (Ctrl-C, a kill, a crash) resumes from its checkpoint"""
	return os.path.join(cache, "." + state_name(n, until)[:-len(".json.gz")] + ".run")


def making_cmd(vmflow, n, until, run):
	"""the making run's command line: the lattice to t = until, checkpointed every 200 steps"""
	return [vmflow, "run", CONFIG, "-o", run, "-q", "--set", "observers=[]",
		"--set", "checkpoint.every=200", "--set", cells_set(n), "--set", INTEGRATOR,
		"--set", "stages=[{name: run, until: %r}]" % until]


def find_or_make_state(vmflow, n, until, cache):
	"""the developed state's path: found in the cache or $VMFLOW_SCENES, else made into the
	cache (a new file only: an existing one is never remade), resuming an interrupted making"""
	name = state_name(n, until)
	for d in [cache, os.environ.get("VMFLOW_SCENES", "")]:
		if d and os.path.isfile(os.path.join(d, name)) and os.path.getsize(os.path.join(d, name)):
			print("state %d x %d: %s (kept)" % (n, n, os.path.join(d, name)), file=sys.stderr)
			return os.path.join(d, name)
	os.makedirs(cache, exist_ok=True)
	path, run = os.path.join(cache, name), making_run(cache, n, until)
	if os.path.isfile(os.path.join(run, "checkpoint")):
		cmd = [vmflow, "run", "--resume", run, "-q"]
		how = "resuming %s" % run
	else:
		cmd = making_cmd(vmflow, n, until, run)
		if os.path.isdir(run):  # a making that stopped before its first checkpoint
			cmd.append("--overwrite")
		how = "the lattice to t = %g" % until
	print("state %d x %d: making %s (%s) ..." % (n, n, path, how), file=sys.stderr, flush=True)
	rc, rss, wall, cpu, err = run_rss(cmd)
	if rc:
		sys.stderr.write(err)
		print("scaling.py: making the %d x %d state %s (exit %d): %s%s" %
		      (n, n, "was interrupted" if rc == 130 else "failed", rc, " ".join(cmd),
		       "; the next invocation resumes it" if os.path.isfile(os.path.join(run, "checkpoint"))
		       else ""), file=sys.stderr)
		return None
	part = path + ".part%d" % os.getpid()
	with open(os.path.join(run, "state_final.json"), "rb") as f, gzip.open(part, "wb") as g:
		shutil.copyfileobj(f, g)
	os.replace(part, path)
	shutil.rmtree(run)  # its product is kept: the state, compressed
	print("state %d x %d: made in %.0f s (%.0f s of CPU%s; peak %.0f MB)" %
	      (n, n, wall, cpu, ", since the resumption" if "--resume" in cmd else "", rss),
	      file=sys.stderr, flush=True)
	return path


def nums(tokens, what, line):
	out = []
	for t in tokens:
		try:
			out.append(float(t))
		except ValueError:
			raise ValueError("%s: '%s' is not a number in vmflow_bench's line: %s" % (what, t, line))
	return out


def parse_bench(text):
	"""the figures of vmflow_bench's one scene line (its header's columns)"""
	lines = [l for l in text.splitlines() if l.count("|") == 3]
	if len(lines) != 2:
		raise ValueError("vmflow_bench printed %d table lines, not a header and one scene:\n%s" %
				 (len(lines), text))
	line = lines[1]
	g = [s.split() for s in line.split("|")]
	if len(g[0]) < 6 or len(g[1]) != 4 or len(g[2]) != 9 or len(g[3]) != 2:
		raise ValueError("vmflow_bench's line does not have its header's columns: " + line)
	nv, median, mean, floor, x = nums(g[0][-5:], "nv median mean floor x", line)
	ms_time, t1s, fac, ordn = nums(g[1], "ms/time T1s fac ord", line)
	forces, solve, t1, upd, ref, order, other, obs, wdog = nums(g[2], "time split", line)
	setup, rss = nums(g[3], "setup RSS", line)
	return {"nv": int(nv), "median_us": median, "mean_us": mean, "floor_us": floor, "x": x,
		"t1_per_unit": t1s, "fac_per_unit": fac, "ord_per_unit": ordn, "forces_us": forces,
		"solve_us": solve, "upkeep_us": t1 + upd + ref + order + other, "setup_ms": setup}


def bench(vb, n, state, args, threads):
	cmd = [vb, CONFIG, "--state", state, "--steps", str(args.steps), "--warmup",
	       str(args.warmup), "--set", "dissipation.profile=true", "--set", cells_set(n),
	       "--set", INTEGRATOR]
	if threads is not None:
		cmd += ["--set", "threads=%d" % threads]
	p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
	if p.returncode:
		raise ValueError("vmflow_bench failed (exit %d): %s\n%s" % (p.returncode, " ".join(cmd),
									 p.stderr))
	return parse_bench(p.stdout)


def mid(v):
	"""the median over rounds: a round that another job slowed does not move it (two
	rounds: their mean)"""
	return statistics.median(v)


def fmt(v, spec):
	return "n/a" if v is None or not math.isfinite(v) else spec % v


def power(n1, y1, n2, y2):
	"""the exponent a of y ~ N^a through two sizes (None where it is not defined)"""
	if None in (y1, y2) or y1 <= 0 or y2 <= 0 or n1 == n2:
		return None
	return math.log(y2 / y1) / math.log(n2 / n1)


def threads_known(vmflow):
	p = subprocess.run([vmflow, "check", CONFIG, "--set", "threads=1"], stdout=subprocess.PIPE,
			   stderr=subprocess.STDOUT, text=True)
	return p.returncode == 0, p.stdout.strip()


def main():
	ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
	ap.add_argument("build", help="the build folder (its vmflow and vmflow_bench)")
	ap.add_argument("--sizes", default="50,100,200,400",
			help="box sides n of the n x n tissues timed (default %(default)s)")
	ap.add_argument("--steps", type=int, default=25, help="timed steps per run (default %(default)s)")
	ap.add_argument("--warmup", type=int, default=3,
			help="untimed steps before them (default %(default)s)")
	ap.add_argument("--until", type=float, default=168.64,
			help="the time each state is developed to from its lattice (default %(default)s)")
	ap.add_argument("--threads", default=None,
			help="thread counts to compare, interleaved, e.g. 1,2 (default: the pipeline's)")
	ap.add_argument("--rounds", type=int, default=2,
			help="rounds of every size and count; medians over them (default %(default)s)")
	ap.add_argument("--memory-sizes", default="600,800",
			help="more sides whose memory is measured from the lattice (default %(default)s)")
	ap.add_argument("--memory-steps", type=int, default=3,
			help="steps of each memory run (default %(default)s)")
	ap.add_argument("--cache", default=None,
			help="where the developed states are kept (default BUILD/scenes)")
	ap.add_argument("--states-only", action="store_true",
			help="make the missing states and stop (any load will do)")
	a = ap.parse_args()
	a.build = os.path.abspath(a.build)
	vmflow = os.path.join(a.build, "vmflow")
	vb = os.path.join(a.build, "vmflow_bench")
	for f in (vmflow, vb):
		if not os.access(f, os.X_OK):
			die("no %s: build the tree first (cmake --build BUILD)" % f)
	sizes = sorted(set(int_list(a.sizes, "--sizes")))
	msizes = sorted(set(int_list(a.memory_sizes, "--memory-sizes")) - set(sizes))
	if a.steps < 1 or a.warmup < 0 or a.rounds < 1 or a.memory_steps < 1:
		die("--steps, --rounds and --memory-steps must be >= 1, --warmup >= 0")
	if not (a.until > 0 and math.isfinite(a.until)):
		die("--until: %g is not a positive time" % a.until)
	threads = None
	if a.threads is not None:
		threads = int_list(a.threads, "--threads")
		known, msg = threads_known(vmflow)
		if not known:
			die("--threads: this build's vmflow does not know the pipeline key 'threads' "
			    "(`vmflow check --set threads=1` says: %s); build a tree that has it, or run "
			    "without --threads" % (msg.splitlines()[0] if msg else "nothing"))
	cache = a.cache or os.path.join(a.build, "scenes")
	failed = 0

	ver = subprocess.run([vmflow, "--version"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
			     text=True).stdout.strip()
	print("# %s; %s" % (ver, time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())))
	print("# periodic n x n boxes, configs/periodic_internal.yaml, heun dt = %g, from the "
	      "lattice's state at t = %g; %d warm-up + %d timed steps each" %
	      (DT, a.until, a.warmup, a.steps), flush=True)
	states = {}
	for n in sizes:
		s = find_or_make_state(vmflow, n, a.until, cache)
		if s:
			states[n] = s
		else:
			failed = 1
	if a.states_only:
		sys.exit(1 if failed else 0)

	# memory first: a few steps each, one child each, so its peak is the run's own
	mem = {}
	with tempfile.TemporaryDirectory(prefix="vmflow-scaling-") as tmp:
		for n in sizes + msizes:
			for kind in ("lattice", "developed"):
				if kind == "developed" and n not in states:
					continue
				cmd = [vmflow, "run", CONFIG, "-o", os.path.join(tmp, "%s%d" % (kind, n)), "-q",
				       "--set", "observers=[]", "--set", "checkpoint.enabled=false",
				       "--set", cells_set(n), "--set", INTEGRATOR,
				       "--max-steps", str(a.memory_steps)]
				if kind == "developed":
					plain = os.path.join(tmp, "state%d.json" % n)
					with gzip.open(states[n], "rb") as f, open(plain, "wb") as g:
						shutil.copyfileobj(f, g)
					cmd += ["--state", plain]
				rc, rss, wall, _, err = run_rss(cmd)
				if kind == "developed":
					os.unlink(plain)
				if rc:
					sys.stderr.write(err)
					print("scaling.py: the memory run of %d x %d (%s) failed (exit %d)" %
					      (n, n, kind, rc), file=sys.stderr)
					failed = 1
					continue
				mem[n, kind] = (rss, wall)
				print("memory %d x %d (%s): %.0f MB, %.0f s" % (n, n, kind, rss, wall),
				      file=sys.stderr, flush=True)
				shutil.rmtree(os.path.join(tmp, "%s%d" % (kind, n)), ignore_errors=True)

	# the bench, interleaved over thread counts round by round
	tlist = threads or [None]
	rows = {}
	hdr = ("%6s %8s %8s %7s %5s %9s %9s %9s %6s %9s %9s %9s %8s %4s %4s" %
	       ("n", "cells", "vertices", "threads", "round", "T1s/step", "mean_ms", "median_ms",
		"x", "floor_ms", "frc+slv", "upkeep_ms", "us/T1", "fac", "ord"))
	print("\n# per run (ms per step; upkeep = T1 pass + the factor's topology upkeep; fac, ord: "
	      "factorizations and new orderings in the timed steps)")
	print(hdr, flush=True)
	for n in sizes:
		if n not in states:
			continue
		for r in range(a.rounds):
			for th in tlist:
				try:
					b = bench(vb, n, states[n], a, th)
				except ValueError as e:
					print("scaling.py: %d x %d, threads %s: %s" % (n, n, th, e), file=sys.stderr)
					failed = 1
					continue
				rows.setdefault((n, th), []).append(b)
				t1_step = b["t1_per_unit"] * DT
				units = a.steps * DT
				print("%6d %8d %8d %7s %5d %9.1f %9.3f %9.3f %6.2f %9.3f %9.3f %9.3f %8s %4.0f "
				      "%4.0f" %
				      (n, n * n, b["nv"], th or "-", r + 1, t1_step, b["mean_us"] / 1e3,
				       b["median_us"] / 1e3, b["x"], b["floor_us"] / 1e3,
				       (b["forces_us"] + b["solve_us"]) / 1e3, b["upkeep_us"] / 1e3,
				       fmt(b["upkeep_us"] / t1_step if t1_step > 0 else None, "%.1f"),
				       b["fac_per_unit"] * units, b["ord_per_unit"] * units),
				      flush=True)

	# the summary: one line per size (the first thread count), medians over rounds
	th0 = tlist[0]
	summ = {}
	for n in sizes:
		rs = rows.get((n, th0))
		if not rs:
			continue
		t1_step = mid([b["t1_per_unit"] for b in rs]) * DT
		up = mid([b["upkeep_us"] for b in rs])
		summ[n] = {"t1": t1_step, "mean": mid([b["mean_us"] for b in rs]),
			   "median": mid([b["median_us"] for b in rs]),
			   "floor": mid([b["floor_us"] for b in rs]), "up": up,
			   "per_t1": up / t1_step if t1_step > 0 else None, "nv": rs[0]["nv"]}
	print("\n# cost against N%s (medians over rounds; RSS: peak of `vmflow run --state`, %d "
	      "steps)" % ("" if th0 is None else ", %d thread%s" % (th0, "s" if th0 > 1 else ""),
			  a.memory_steps))
	print("%10s %8s %8s %9s %9s %9s %6s %9s %9s %9s %8s %7s %7s" %
	      ("size", "cells", "vertices", "T1s/step", "mean_ms", "floor_ms", "x", "rest_ms",
	       "upkeep_ms", "us/T1", "exponent", "RSS_MB", "exp5_h"))
	prev = None
	for n in sizes:
		if n not in summ:
			continue
		s = summ[n]
		grow = power(prev[0] ** 2, prev[1]["per_t1"], n * n, s["per_t1"]) if prev else None
		dev = mem.get((n, "developed"))
		print("%10s %8d %8d %9.1f %9.3f %9.3f %6.2f %9.3f %9.3f %9s %8s %7s %7.2f" %
		      ("%dx%d" % (n, n), n * n, s["nv"], s["t1"], s["mean"] / 1e3, s["floor"] / 1e3,
		       s["mean"] / s["floor"] if s["floor"] > 0 else float("nan"),
		       (s["mean"] - s["up"]) / 1e3, s["up"] / 1e3, fmt(s["per_t1"], "%.1f"),
		       fmt(grow, "%.2f"), fmt(dev[0] if dev else None, "%.0f"),
		       s["mean"] / 1e6 / DT * EXP5_UNITS / 3600))
		prev = (n, s)
	print("(exponent: a in us/T1 ~ N^a from the size above; rest = mean - upkeep: forces, "
	      "solve, the integrator, the watchdog; exp5_h: hours for %g units of time, an "
	      "experiment 5 run, at this mean)" % EXP5_UNITS)

	# 1000 x 1000 from the two largest sizes
	big = sorted(summ)[-2:]
	if len(big) == 2:
		(na, sa), (nb, sb) = [(n * n, summ[n]) for n in big]
		N = BIG * BIG
		rest_a, rest_b = sa["mean"] - sa["up"], sb["mean"] - sb["up"]
		e_rest = power(na, rest_a, nb, rest_b)
		e_t1 = power(na, sa["per_t1"], nb, sb["per_t1"])
		print("\n# %d x %d predicted from %d x %d and %d x %d (power laws through both)" %
		      (BIG, BIG, big[0], big[0], big[1], big[1]))
		if e_rest is None or e_t1 is None:
			print("not predicted: the two largest sizes need T1s and a positive rest")
		else:
			t1_big = sb["t1"] / nb * N
			per_t1 = sb["per_t1"] * (N / nb) ** e_t1
			rest = rest_b * (N / nb) ** e_rest
			step_ms = (rest + t1_big * per_t1) / 1e3
			unit_s = step_ms / 1e3 / DT
			print("T1s per step %.0f (the same per cell), upkeep %.1f us per T1 (~N^%.2f), "
			      "rest %.1f ms per step (~N^%.2f)" % (t1_big, per_t1, e_t1, rest / 1e3, e_rest))
			print("%.0f ms per step, %.1f s per unit of simulated time; an experiment 5 run "
			      "(%g units) %.1f hours on %s" % (step_ms, unit_s, EXP5_UNITS,
							    unit_s * EXP5_UNITS / 3600,
							    "one thread" if th0 in (None, 1) else
							    "%d threads" % th0))

	# threads
	if threads and len(threads) > 1:
		c0 = threads[0]
		print("\n# threads: speed-up over %d thread%s (medians over rounds), serial fraction f "
		      "by Amdahl's law, predicted speed-ups" % (c0, "s" if c0 > 1 else ""))
		print("%10s %7s %9s %8s %7s %7s %7s %7s %s" % ("size", "threads", "mean_ms", "speed-up",
								 "f", "S(8)", "S(16)", "exp5_h",
								 "same_T1s"))
		for n in sizes:
			if (n, c0) not in rows:
				continue
			base = mid([b["mean_us"] for b in rows[n, c0]])
			t1s = [b["t1_per_unit"] for b in rows[n, c0]]
			for th in threads:
				if (n, th) not in rows:
					continue
				m = mid([b["mean_us"] for b in rows[n, th]])
				S = base / m
				# Amdahl relative to the first count c0: time(T) = time(c0) (f + (1 - f) c0 / T)
				rel = th / c0
				f = (rel / S - 1) / (rel - 1) if rel != 1 else None
				# f outside 0..1 (faster than the threads added, or slower than on fewer) is
				# not a fraction: noise or a cost threads add; no prediction from it
				ok = f is not None and 0 <= f <= 1
				s8 = 1 / (f + (1 - f) * c0 / 8) if ok else None
				s16 = 1 / (f + (1 - f) * c0 / 16) if ok else None
				same = [b["t1_per_unit"] for b in rows[n, th]] == t1s
				print("%10s %7d %9.3f %8.3f %7s %7s %7s %7.2f %s" %
				      ("%dx%d" % (n, n), th, m / 1e3, S, fmt(f, "%.3f"), fmt(s8, "%.2f"),
				       fmt(s16, "%.2f"), m / 1e6 / DT * EXP5_UNITS / 3600,
				       "yes" if same else "NO: trajectories differ"))
				if not same:
					failed = 1

	# memory
	print("\n# memory: peak resident set of `vmflow run`, %d steps, no observers" % a.memory_steps)
	print("%10s %10s %12s %10s %12s" % ("size", "cells", "lattice_MB", "seconds", "developed_MB"))
	for n in sizes + msizes:
		lat, dev = mem.get((n, "lattice")), mem.get((n, "developed"))
		print("%10s %10d %12s %10s %12s" % ("%dx%d" % (n, n), n * n, fmt(lat and lat[0], "%.1f"),
						     fmt(lat and lat[1], "%.1f"), fmt(dev and dev[0], "%.1f")))
	# the fit is from the sizes below BIG: a measured BIG x BIG (--memory-sizes 1000) checks it
	lat = sorted(n for n in sizes + msizes if (n, "lattice") in mem and n < BIG)
	if len(lat) >= 2:
		na, nb = lat[-2], lat[-1]
		ra, rb = mem[na, "lattice"][0], mem[nb, "lattice"][0]
		per_cell = (rb - ra) * 2 ** 20 / (nb * nb - na * na)
		pred = rb + per_cell * (BIG * BIG - nb * nb) / 2 ** 20
		if per_cell <= 0:
			print("%d x %d not predicted: %d x %d and %d x %d have the same peak (sizes too small "
			      "to see the cells' memory)" % (BIG, BIG, na, na, nb, nb))
			sys.exit(1 if failed else 0)
		line = ("%d x %d: %.0f bytes per cell (lattice, %d x %d to %d x %d): %.2f GB from the "
			"lattice" % (BIG, BIG, per_cell, na, na, nb, nb, pred / 1024))
		devs = [n for n in sizes if (n, "developed") in mem and (n, "lattice") in mem]
		if devs:
			nd = devs[-1]
			ratio = mem[nd, "developed"][0] / mem[nd, "lattice"][0]
			line += ", %.2f GB developed (x %.2f, developed / lattice at %d x %d)" % (
				pred * ratio / 1024, ratio, nd, nd)
		if (BIG, "lattice") in mem:
			line += "; measured from the lattice: %.2f GB" % (mem[BIG, "lattice"][0] / 1024)
		print(line)
	sys.exit(1 if failed else 0)


if __name__ == "__main__":
	main()
