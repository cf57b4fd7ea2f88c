#!/usr/bin/env python3
"""fold_state.py IN OUT: a copy of the state IN with one cell folded (two neighbouring
corners swapped, so that two of its junctions cross while its area stays positive), for the
tests and the docs' sample of a defect. Plain Python."""
import json
import sys

s = json.load(open(sys.argv[1]))
v = s["vertices"]


def area(c):
	return 0.5 * sum(v[a][0] * v[b][1] - v[b][0] * v[a][1] for a, b in zip(c, c[1:] + c[:1]))


for c in s["cells"][len(s["cells"]) // 2:]:
	v[c[0]], v[c[1]] = v[c[1]], v[c[0]]
	if area(c) > 0.2:
		break
	v[c[0]], v[c[1]] = v[c[1]], v[c[0]]
else:
	sys.exit("fold_state.py: no cell folds with a positive area")
json.dump(s, open(sys.argv[2], "w"))
