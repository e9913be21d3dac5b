"""Exact predicates on the structure's integer lines, filtered the usual way: evaluate in
floating point with an error bound, and redo in Python's integers only where the bound
cannot decide (CGAL's filtered kernels work so).

Every cell vertex is the crossing of two integer lines a x + b y + c = 0 (|a|, |b| < 2^26,
|c| < 2^54), so which side of a third line it lies on, and the order of crossings along a
line, are exact questions. Cutting cells and stitching them into half-edges ask only these,
so the structure's topology never depends on a tolerance.
"""

import numpy as np

EPS = 2.0 ** -53
SLACK = 8.0            # error bound factor, generous for the few operations below


def _floats(lines):
    return lines.astype(np.float64)


def crossing(l1, l2):
    """(X, Y, D, error of X, error of Y) with the crossing of l1 and l2 at (X / D, Y / D):
    D is exact, X and Y carry the given absolute error bounds."""
    a1, b1, c1 = _floats(l1).T
    a2, b2, c2 = _floats(l2).T
    d = a1 * b2 - a2 * b1                      # exact: products < 2^52
    px, qx = b1 * c2, b2 * c1
    py, qy = a2 * c1, a1 * c2
    x, y = px - qx, py - qy
    return x, y, d, (np.abs(px) + np.abs(qx)) * 2 * EPS, (np.abs(py) + np.abs(qy)) * 2 * EPS


def side(m, l1, l2):
    """Sign (-1, 0, 1) of line m (rows a, b, c) at the crossing of lines l1 and l2."""
    x, y, d, ex, ey = crossing(l1, l2)
    am, bm, cm = _floats(m).T
    terms = np.abs(am * x) + np.abs(bm * y) + np.abs(cm * d)
    value = am * x + bm * y + cm * d
    bound = np.abs(am) * ex + np.abs(bm) * ey + terms * SLACK * EPS
    result = np.sign(value) * np.sign(d)
    unsure = np.flatnonzero(np.abs(value) <= bound)
    if len(unsure):
        result[unsure] = _side_exact(m[unsure], l1[unsure], l2[unsure])
    return result.astype(np.int8)


def _ints(row):
    return [int(v) for v in row.tolist()]      # Python ints: products exact at any size


def _crossing_of(a1, b1, c1, a2, b2, c2):
    """(X, Y, D) of two lines' crossing, in Python integers (or object arrays of them)."""
    return b1 * c2 - b2 * c1, a2 * c1 - a1 * c2, a1 * b2 - a2 * b1


def _side_exact(m, l1, l2):
    """``side`` of rows of lines, in Python integers (object arrays)."""
    x, y, d = _crossing_of(*l1.astype(object).T, *l2.astype(object).T)
    am, bm, cm = m.astype(object).T
    value = (am * x + bm * y + cm * d) * _signs(d)
    return _sign_of(value)


def positions(line, other):
    """(t, error bound) of the crossing of ``line`` with ``other`` along ``line``, in the
    direction (-b, a), in units of |(a, b)| (that is, unnormalized)."""
    x, y, d, ex, ey = crossing(line, other)
    a, b, _ = _floats(line).T
    n = a * y - b * x
    en = np.abs(a) * ey + np.abs(b) * ex + (np.abs(a * y) + np.abs(b * x)) * SLACK * EPS
    t = n / d
    return t, (en / np.abs(d)) * (1 + SLACK * EPS) + np.abs(t) * SLACK * EPS


def position(line, other):
    """The crossing of ``line`` with ``other`` along ``line`` (as ``positions``), exactly:
    (n, d) of integers, d > 0, for the position n / d."""
    n, d = _numerator_denominator(*_ints(line), *_ints(other))
    return (n, d) if d > 0 else (-n, -d)


def compare_positions(p1, p2):
    """Sign of p1 - p2 for two ``position`` results."""
    value = p1[0] * p2[1] - p2[0] * p1[1]
    return (value > 0) - (value < 0)


def compare_crossings(line, first, second):
    """Sign of (position of ``first``'s crossing with ``line``) - (``second``'s), along
    ``line``, exactly, for many at once (Python integers in object arrays)."""
    a, b, c = line.astype(object).T
    n1, d1 = _numerator_denominator(a, b, c, *first.astype(object).T)
    n2, d2 = _numerator_denominator(a, b, c, *second.astype(object).T)
    return _sign_of((n1 * d2 - n2 * d1) * _signs(d1) * _signs(d2))


def _numerator_denominator(a1, b1, c1, a2, b2, c2):
    """(n, d) of the position n / d of the crossing of lines 1 and 2 along line 1."""
    x, y, d = _crossing_of(a1, b1, c1, a2, b2, c2)
    return a1 * y - b1 * x, d


def _signs(values):
    return np.where(values > 0, 1, -1).astype(object)


def _sign_of(values):
    return (values > 0).astype(np.int64) - (values < 0).astype(np.int64)
