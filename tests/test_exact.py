"""The exact predicates against rational arithmetic, on lines where floating point cannot
decide: three lines through one far point, and the same with one line moved by one unit."""

from fractions import Fraction

import numpy as np

from navcell import exact
from navcell.geometry import lexsort
from navcell.halfedge import _order_crossings


def _concurrent_lines(rng, count):
    """Rows (a, b, c) of ``count`` random lines through each of several integer points
    about 2^27 from the origin (|c| near 2^54), and the lines moved by one unit in c."""
    point = rng.integers(2 ** 26, 2 ** 27, size=(count, 2))
    a, b = rng.integers(-2 ** 25, 2 ** 25, size=(2, 3, count))
    c = -(a * point[:, 0] + b * point[:, 1])
    lines = np.stack([a, b, c], axis=-1)                      # (3, count, 3)
    moved = lines.copy()
    moved[2, :, 2] += rng.choice([-1, 1], size=count)
    return lines, moved


def _crossing(l1, l2):
    a1, b1, c1 = (int(v) for v in l1)
    a2, b2, c2 = (int(v) for v in l2)
    d = a1 * b2 - a2 * b1
    return Fraction(b1 * c2 - b2 * c1, d), Fraction(a2 * c1 - a1 * c2, d)


def _sign(value):
    return (value > 0) - (value < 0)


def _side(m, l1, l2):
    x, y = _crossing(l1, l2)
    return _sign(int(m[0]) * x + int(m[1]) * y + int(m[2]))


def _along(line, other):
    x, y = _crossing(line, other)
    return int(line[0]) * y - int(line[1]) * x       # along (-b, a), times |(a, b)|


def test_side_of_a_line_through_the_crossing_and_of_one_a_unit_off():
    rng = np.random.default_rng(7)
    for lines in _concurrent_lines(rng, 200):
        got = exact.side(lines[2], lines[0], lines[1])
        want = [_side(m, l1, l2) for m, l1, l2 in zip(lines[2], lines[0], lines[1])]
        assert got.tolist() == want


def test_order_of_crossings_along_a_line_at_one_point_and_a_unit_apart():
    rng = np.random.default_rng(8)
    for lines in _concurrent_lines(rng, 200):
        got = exact.compare_crossings(lines[0], lines[1], lines[2])
        want = [_sign(_along(line, o1) - _along(line, o2))
                for line, o1, o2 in zip(lines[0], lines[1], lines[2])]
        assert got.tolist() == want


def test_crossings_floats_cannot_order_are_sorted_and_merged_exactly():
    # three lines crossing y = 0 at x = k, k + 1/3 and k again, k = 2^52: in floating
    # point the three positions are one, and the pair order puts the 1/3 in the middle
    k = 2 ** 52
    abc = np.array([[0, 1, 0], [3, 1, -3 * k], [3, 2, -3 * k - 1], [1, 5, -k]], dtype=np.int64)
    on, other = np.zeros(3, dtype=np.int64), np.arange(1, 4)
    t, _ = exact.positions(abc[on], abc[other])
    assert t[0] == t[1] == t[2]
    order, fresh = _order_crossings(abc, on, other)
    # along (-b, a) = (-1, 0) the crossing at k + 1/3 comes first; the two at k are one
    assert other[order].tolist() == [2, 1, 3]
    assert fresh.tolist() == [True, True, False]


def test_lexsort_is_numpys_with_ties_signed_zeros_and_nans():
    rng = np.random.default_rng(7)
    for _ in range(200):
        n = int(rng.integers(0, 40))
        ints = rng.integers(-3, 3, n)
        floats = rng.choice([0.5, -0.0, 0.0, np.nan, 1.5, -2.0, np.inf], n)
        flags = rng.integers(0, 2, n).astype(bool)
        for keys in [(floats, ints), (ints, floats), (floats, ints, flags), (flags, floats),
                     (ints,), (floats,)]:
            assert lexsort(keys).tolist() == np.lexsort(keys).tolist()
    # keys whose ranges do not fit in one integer
    wide = (rng.random(50), rng.integers(0, 1 << 62, 50), rng.integers(0, 1 << 62, 50))
    assert lexsort(wide).tolist() == np.lexsort(wide).tolist()
