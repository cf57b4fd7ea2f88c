"""The study's derived measurements, one rule each, in plain Python (no numpy), so that the
plots, the tables and the tools that plan a campaign's next sweep agree.

    threshold(points)              where a quantity starts to flow: (lo, hi] around it
    correlation_length(R, C)       where a correlation C(R) first falls to 1/e
    correlation_length_why(R, C)   the same, or None and the reason there is none
    seed_thresholds(points)        each seed's own threshold: how far the seeds disagree
    CLASSES                        the three classes a threshold counts (any other is no vote)

docs/model.md ("Protocol": the threshold and the seeds' spread; "Measurements": the
classes and the correlation length) defines them."""
import collections
import math


# the classes of docs/model.md ("Classification"); a run with none of them (summary.json's
# "undetermined": too few samples in the window, or no msd observer) measured nothing, and
# a threshold that counted it as "not ballistic" would move: the tools leave it out, named
CLASSES = ("non-motile", "sub-ballistic", "ballistic")


Threshold = collections.namedtuple("Threshold", "lo hi")
Threshold.__doc__ = """The threshold lies in (lo, hi]: hi is the smallest sampled x at which
most runs are ballistic, lo the largest sampled x below it. lo is None when hi is the
smallest x sampled (the threshold is at or below it); hi is None when no x has most of its
runs ballistic (the threshold is above every x sampled, lo then the largest)."""


def threshold(points):
    """points: (x, ballistic) pairs, one per run (ballistic: the run's summary says
    "classification": "ballistic"). The threshold rule of the study's experiments 3 and 7:
    the smallest x at which more than half of the runs are ballistic."""
    by_x = collections.defaultdict(list)
    for x, ballistic in points:
        by_x[float(x)].append(bool(ballistic))
    xs = sorted(by_x)
    if not xs:
        raise ValueError("threshold: no runs")
    for i, x in enumerate(xs):
        if 2 * sum(by_x[x]) > len(by_x[x]):
            return Threshold(xs[i - 1] if i else None, x)
    return Threshold(xs[-1], None)


def correlation_length(R, C, level=math.exp(-1)):
    """The distance at which C(R) first falls to `level` (1/e), by linear interpolation
    between the bins on either side, from R = 0 (C = 1) outwards; None when C stays above
    it over the whole table (the length is then longer than the largest R). Bins without
    a value (no pairs: NaN, None or an empty field of correlations.csv) are skipped."""
    pts = [(float(r), float(c)) for r, c in zip(R, C)
           if c not in (None, "") and not math.isnan(float(c))]
    pts.sort()
    if not pts or pts[0][0] > 0:
        pts.insert(0, (0.0, 1.0))
    for (r0, c0), (r1, c1) in zip(pts, pts[1:]):
        if c1 <= level < c0:
            return r0 + (c0 - level) / (c0 - c1) * (r1 - r0)
    return None


def _bins(R, C):
    return sorted((float(r), float(c)) for r, c in zip(R, C)
                  if c not in (None, "") and not math.isnan(float(c)))


def correlation_length_why(R, C, name="C", level=math.exp(-1)):
    """(length, None) where correlation_length finds one, else (None, reason): the table
    has no bin with pairs, or C stays above 1/e to its last bin (the length is longer than
    the table reaches; never reported as that bin's R). name names C in the reason (C_v,
    C_Q)."""
    ell = correlation_length(R, C, level)
    if ell is not None:
        return ell, None
    pts = [p for p in _bins(R, C) if p[0] > 0]
    if not pts:
        return None, "no bin of the table has a value of %s (an empty correlations.csv, or " \
            "every bin empty or NaN)" % name
    r, c = pts[-1]
    return None, "%s stays above 1/e to the table's last bin (%s(%g) = %.3g): the length " \
        "is longer than the table reaches (its r_max, or half the box)" % (name, name, r, c)


def seed_thresholds(points):
    """points: (seed, x, ballistic) triples, one per run. Each seed's own threshold
    (threshold() on that seed's runs alone): {seed: Threshold}. Their spread is how far
    the seeds disagree about the threshold, beside the grid's step."""
    by = collections.defaultdict(list)
    for seed, x, ballistic in points:
        by[seed].append((x, ballistic))
    return {s: threshold(p) for s, p in by.items()}
