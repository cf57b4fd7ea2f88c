#!/usr/bin/env python3
"""The doc test: every fenced block of README.md and docs/*.md, checked for what it is.

Each block carries an HTML comment on the line before its fence saying how it is checked
and, where the block is a long run, the shortening the test applies, so a reader sees both:

    <!-- doctest: run sub='--cores 2=>--cores 2 -n' before='vmflow run ... -o out/x' -->

A block without one is a failure: no example goes unchecked. The kinds:

  run         the block's commands (lines, `\\` continued; `#` comments dropped), each must
              exit 0. `vmflow` is the build tree's, `build/` the build tree.
  python      the block, run by the Python that has numpy (python=tree: PYTHONPATH=python;
              python=installed: the package pip-installed into a venv; python=both);
              prelude='CODE' runs first (what the block takes as given, e.g. its import).
  output      the block is what `cmd=...` prints (stdout and stderr): compared with runs of
              white space as one space, `...` matching anything.
  file=PATH   the block is PATH's text, blank lines and whole-line comments aside (a .yaml file is also accepted by `vmflow check`).
  excerpt=PATH  the block's pieces between `...` lines appear in PATH, in order.
  set-lines=CONFIG  each line `KEY: VALUE` is accepted by `vmflow check CONFIG --set KEY=VALUE`.
  sweep=PATH  the block, written to PATH, is accepted by `vmflow sweep expand`.
  tree        every file and folder the listing names exists in the tree.
  keys=JSON   the block names exactly the keys of the JSON file (made by `before=`).
  skip='why'  not run (the reason is printed); every program it names must exist:
              `make X` a target (make -n), a path a file.

Options shared by all: run-args='...' (appended to every `vmflow run` that does not say
its length: no --max-steps, no --resume), expand-args='...' (to every `vmflow sweep
expand`), before=CMD, after=CMD (run before and after, must exit 0),
sub='OLD=>NEW' (literal replacement in the block before it runs; the shortening).
All of it runs in a scratch folder that looks like the repository root (configs/ copied,
the rest linked, build/ the build tree).

And no file of the tree may point at the workbench beside it or its spec file: the model
is docs/model.md.

usage: docs.py BUILD_DIR SOURCE_DIR [FILE.md...]"""
import glob
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import time

B = os.path.abspath(sys.argv[1])
S = os.path.abspath(sys.argv[2])
FILES = sys.argv[3:] or ["README.md"] + sorted(
	os.path.relpath(p, S) for p in glob.glob(os.path.join(S, "docs", "*.md")))
PY = "/usr/bin/python3" if os.access("/usr/bin/python3", os.X_OK) else sys.executable
FENCE = re.compile(r"^(\s*)```(\w*)\s*$")
NOTE = re.compile(r"^\s*<!--\s*doctest:(.*?)-->\s*$")


def blocks(path):
	"""(line, language, annotation text or None, body) of every fenced block"""
	lines = open(os.path.join(S, path), encoding="utf-8").read().split("\n")
	out, i = [], 0
	while i < len(lines):
		m = FENCE.match(lines[i])
		if not m:
			i += 1
			continue
		indent, lang, start = len(m.group(1)), m.group(2), i
		note = None
		j = start - 1
		while j >= 0 and lines[j].strip() == "":
			j -= 1
		# the annotation may span lines: <!-- doctest: ... --> ending on the line before
		if j >= 0 and lines[j].rstrip().endswith("-->"):
			k = j
			while k >= 0 and "<!--" not in lines[k]:
				k -= 1
			text = " ".join(l.strip() for l in lines[k:j + 1])
			n = NOTE.match(text)
			if n:
				note = n.group(1).strip()
		i += 1
		body = []
		while i < len(lines) and not FENCE.match(lines[i]):
			body.append(lines[i][indent:] if lines[i][:indent].strip() == "" else lines[i])
			i += 1
		out.append((start + 1, lang, note, "\n".join(body) + "\n"))
		i += 1
	return out


def parse_note(note):
	words = shlex.split(note)
	kind, opts = None, {"sub": [], "before": [], "after": []}
	for w in words:
		k, eq, v = w.partition("=")
		if kind is None:
			kind = k
			if eq:
				opts[k] = v
			continue
		if k in ("sub", "before", "after"):
			opts[k].append(v)
		else:
			opts[k] = v
	return kind, opts


def commands(text):
	"""the shell commands of a block: `\\` lines joined, comment lines dropped"""
	out, cur = [], ""
	for line in text.split("\n"):
		if cur == "" and (line.strip() == "" or line.lstrip().startswith("#")):
			continue
		if line.rstrip().endswith("\\"):
			cur += line.rstrip()[:-1] + " "
			continue
		out.append(re.sub(r"\s+#\s.*$", "", cur + line))
		cur = ""
	return [c for c in out if c.strip()]


def lengthen(cmds, o):
	"""the shortening: run-args after every `vmflow run` that does not say its length
	(--max-steps, --resume), expand-args after every `vmflow sweep expand`"""
	out = []
	for c in cmds:
		if re.search(r"(^|/|\s)vmflow run\s", c) and "--max-steps" not in c and "--resume" not in c:
			c += " " + o.get("run-args", "")
		if re.search(r"(^|/|\s)vmflow sweep expand\s", c):
			c += " " + o.get("expand-args", "")
		out.append(c)
	return out


class Scratch:
	def __init__(self):
		self.dir = tempfile.mkdtemp(prefix="vmflow-docs-")
		for name in os.listdir(S):
			if name in ("build", "out", "sweeps", ".git") or name.startswith("build-"):
				continue
			src = os.path.join(S, name)
			if name in ("configs", "python", "docs", "workflow"):   # written to (examples, pip,
				# publish_run; Snakemake writes .snakemake into the tree its Snakefile is in)
				shutil.copytree(src, os.path.join(self.dir, name),
						ignore=shutil.ignore_patterns("__pycache__"))
			else:
				os.symlink(src, os.path.join(self.dir, name))
		os.symlink(B, os.path.join(self.dir, "build"))
		self.env = dict(os.environ)
		self.env["PATH"] = B + os.pathsep + self.env.get("PATH", "")
		self.env["MPLBACKEND"] = "Agg"
		self.env["T"] = self.dir
		self.env["HOME"] = self.dir       # ~/vmflow-venv and caches stay in the scratch
		for k in ("VMFLOW_BUILD_DIR", "VMFLOW_BIN", "VMFLOW_LIB", "PYTHONPATH"):
			self.env.pop(k, None)
		self.env["VMFLOW_PYTHON"] = PY

	# a block's commands may take 900 s: a hang's limit, not a speed. The longest block
	# (README's quick sweep through Snakemake) takes two minutes on a loaded two-core
	# machine, and a CI runner can be slower still (tests/README.md, "Waiting for another
	# process"); subprocess says "timed out after 900 seconds" when it fires
	def sh(self, cmd, timeout=900):
		t0 = time.monotonic()
		p = subprocess.run(["bash", "-c", cmd], cwd=self.dir, env=self.env, timeout=timeout,
				   stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, errors="replace")
		return p.returncode, p.stdout, time.monotonic() - t0

	def venv(self):
		"""a venv with the package pip-installed as python.md says (offline)"""
		v = os.path.join(self.dir, "vmflow-venv")
		if not os.path.exists(v):
			rc, out, _ = self.sh("%s -m venv --system-site-packages ~/vmflow-venv && "
					     "~/vmflow-venv/bin/pip install --quiet --no-index "
					     "--no-build-isolation ./python" % PY)
			if rc:
				raise Failure("pip install ./python --no-build-isolation into a venv", out)
		return os.path.join(v, "bin", "python")


class Failure(Exception):
	def __init__(self, what, out=""):
		Exception.__init__(self, what)
		self.out = out


def norm(s):
	return " ".join(s.split())


def matches(sample, out):
	"""sample against output: white space runs as one space, `...` anything"""
	parts = [re.escape(norm(p)) for p in norm(sample).split("...")]
	return re.search(r"\s*.*?\s*".join(parts), norm(out), re.S) is not None


def apply_subs(text, subs):
	for s in subs:
		old, arrow, new = s.partition("=>")
		if not arrow or old not in text:
			raise Failure("sub '%s': '%s' is not in the block" % (s, old))
		text = text.replace(old, new)
	return text


def run_all(sc, cmds, what):
	"""the commands in one shell (an `export` carries to the next line), stopping at the
	first that fails"""
	if not cmds:
		return
	script = "".join("%s || { echo \"DOCTEST-FAILED $?: %s\"; exit 1; }\n" % (
		c, c.replace("\\", "\\\\").replace('"', '\\"').replace("$", "\\$").replace("`", "\\`"))
		for c in cmds)
	rc, out, secs = sc.sh(script)
	if rc != 0:
		m = re.search(r"DOCTEST-FAILED (\d+): (.*)", out)
		raise Failure("%s: `%s` exited %s" % (what, m.group(2), m.group(1)) if m else
			      "%s exited %d" % (what, rc), out)


def check_block(sc, path, line, lang, kind, o, body):
	run_all(sc, o["before"], "before")
	body = apply_subs(body, o["sub"])
	if kind == "run":
		run_all(sc, lengthen(commands(body), o), "command")
	elif kind == "python":
		which = o.get("python", "tree")
		for w in (["tree", "installed"] if which == "both" else [which]):
			if w == "tree":
				exe, env = PY, "PYTHONPATH=python "
			else:
				exe, env = sc.venv(), ""
			src = os.path.join(sc.dir, ".doc_%d.py" % line)
			with open(src, "w") as f:
				f.write(o.get("prelude", "") + "\n" + body)
			made = set(os.listdir(os.path.join(sc.dir, "out"))) if os.path.isdir(
				os.path.join(sc.dir, "out")) else set()
			rc, out, _ = sc.sh("%s%s %s" % (env, shlex.quote(exe), shlex.quote(src)))
			if rc:
				raise Failure("python (%s) exited %d" % (w, rc), out)
			if which == "both" and w == "tree":   # the installed run makes them anew
				for d in set(os.listdir(os.path.join(sc.dir, "out"))) - made:
					shutil.rmtree(os.path.join(sc.dir, "out", d))
	elif kind == "output":
		rc, out, _ = sc.sh(o["cmd"])
		if not matches(body, out):
			raise Failure("the sample is not what `%s` prints" % o["cmd"],
				      "it prints:\n" + out)
	elif kind == "file":
		f = os.path.join(S, o["file"])
		def code(t):   # blank lines and whole-line comments (# text, /* text */) aside
			return [l.rstrip() for l in t.split("\n")
				if l.strip() and not re.match(r"\s*(#(\s|$)|/\*|\*)", l)]
		if code(open(f, encoding="utf-8").read()) != code(body):
			raise Failure("the block is not %s's text (comment lines aside)" % o["file"])
		if f.endswith(".yaml"):
			run_all(sc, ["vmflow check " + shlex.quote(o["file"])], "check")
	elif kind == "excerpt":
		text = norm(open(os.path.join(S, o["excerpt"]), encoding="utf-8").read())
		pos = 0
		for piece in re.split(r"^\s*\.\.\.\s*$", body, flags=re.M):
			p = norm(piece)
			if not p:
				continue
			at = text.find(p, pos)
			if at < 0:
				raise Failure("not in %s (in this order): %s" % (o["excerpt"], piece.strip()[:200]))
			pos = at + len(p)
	elif kind == "set-lines":
		for l in body.split("\n"):
			l = l.split("#")[0].strip()
			if not l:
				continue
			k, _, v = l.partition(":")
			run_all(sc, ["vmflow check %s --set %s" % (o["set-lines"], shlex.quote(
				k.strip() + "=" + v.strip()))], "check")
	elif kind == "sweep":
		with open(os.path.join(sc.dir, o["sweep"]), "w") as f:
			f.write(body)
		run_all(sc, ["vmflow sweep expand %s -o sweeps/doc_%d" % (o["sweep"], line)], "expand")
	elif kind == "tree":
		# file names anywhere (x.c, x.h), folders where a line starts (name/)
		names = set(re.findall(r"\b[\w-]+\.[ch]\b", body))
		names |= set(m.split("/")[-1] for m in re.findall(r"^\s*([\w/-]+)/\s", body, re.M))
		missing = []
		for n in sorted(names):
			rc, out, _ = sc.sh("find -L . -path ./vmflow-venv -prune -o -name %s -print -quit" % shlex.quote(n))
			if not out.strip():
				missing.append(n)
		if missing:
			raise Failure("named but not in the tree: " + ", ".join(missing))
	elif kind == "keys":
		def keys(v):   # every key, at any depth
			if isinstance(v, dict):
				return set(v) | set().union(*(keys(x) for x in v.values()))
			return set().union(*(keys(x) for x in v)) if isinstance(v, list) else set()
		real = keys(json.load(open(os.path.join(sc.dir, o["keys"]))))
		shown = set(re.findall(r'"(\w+)"\s*:', body))
		if real != shown:
			raise Failure("keys: the block shows %s, %s has %s" % (
				sorted(shown), o["keys"], sorted(real)))
	elif kind == "skip":
		if not o.get("skip"):
			raise Failure("skip without a reason")
		for c in commands(body):
			w = shlex.split(c.replace("$(", "").replace(")", ""))
			while w and "=" in w[0]:
				w = w[1:]
			if not w:
				continue
			if w[0] == "make":
				target = next((x for x in w[1:] if "=" not in x and not x.startswith("-")), "")
				rc, out, _ = sc.sh("make -n %s >/dev/null" % target)
				if rc:
					raise Failure("skip: `make %s` is not a target" % target, out)
			else:
				prog = w[1] if w[0].endswith("python3") and len(w) > 1 else w[0]
				if "/" in prog and not os.path.exists(os.path.join(sc.dir, prog)):
					raise Failure("skip: %s does not exist" % prog)
				if "/" not in prog and not shutil.which(prog, path=sc.env["PATH"]):
					raise Failure("skip: %s is not on PATH" % prog)
		return "skipped: " + o["skip"]
	else:
		raise Failure("unknown doctest kind '%s'" % kind)
	run_all(sc, o["after"], "after")
	return ""


OUTSIDE = r"\.\./" + "sha" + r"red\b|\b" + "SP" + r"EC\b"   # split: this file passes


def outside_refs():
	"""files of the tree that point outside it, at the workbench beside the clone or its
	spec file (the fuzz corpora are mutated inputs, not text anyone reads)"""
	bad = []
	for root, dirs, files in os.walk(S):
		rel = os.path.relpath(root, S)
		dirs[:] = [d for d in dirs if not (d.startswith(".") or d.startswith("build") or
			   d in ("out", "sweeps", "__pycache__") or os.path.join(rel, d) == "tests/fuzz/corpus")]
		for name in files:
			p = os.path.join(root, name)
			try:
				text = open(p, encoding="utf-8").read()
			except (UnicodeDecodeError, OSError):
				continue
			for i, l in enumerate(text.split("\n")):
				if re.search(OUTSIDE, l):
					bad.append("%s:%d: %s" % (os.path.relpath(p, S), i + 1, l.strip()[:100]))
	return bad


def main():
	sc = Scratch()
	failed, n, t0 = 0, 0, time.monotonic()
	bad = outside_refs()
	for b in bad:
		print("FAIL %s (points outside the repository)" % b)
	failed += len(bad)
	try:
		for path in FILES:
			for line, lang, note, body in blocks(path):
				n += 1
				where = "%s:%d" % (path, line)
				if note is None:
					print("FAIL %s: a ```%s block without a <!-- doctest: ... --> note" % (where, lang))
					failed += 1
					continue
				kind, o = parse_note(note)
				t = time.monotonic()
				try:
					msg = check_block(sc, path, line, lang, kind, o, body)
					print("ok   %s %s (%.1f s) %s" % (where, kind, time.monotonic() - t, msg))
				except (Failure, subprocess.TimeoutExpired, OSError, KeyError) as e:
					failed += 1
					print("FAIL %s %s: %s" % (where, kind, e))
					for l in (getattr(e, "out", "") or "").strip().split("\n")[-25:]:
						print("     | " + l)
				sys.stdout.flush()
	finally:
		if os.environ.get("VMFLOW_DOCS_KEEP"):
			print("scratch kept: " + sc.dir)
		else:
			shutil.rmtree(sc.dir, ignore_errors=True)
	print("%d blocks, %d failed, %.0f s" % (n, failed, time.monotonic() - t0))
	return 1 if failed else 0


if __name__ == "__main__":
	sys.exit(main())
