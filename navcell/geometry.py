"""Snapping grid and canonical lines.

Every x, y the structure stores is in *grid units*: world x, y shifted to the scene's
bounding-box corner and scaled so the box spans ``GRID`` units. Face vertices are snapped
to whole grid units, so the lines through face edges have small integer coefficients and
the side of a snapped point against such a line is an exact float computation. That makes
collinearity, coincident walls and T-junctions exact decisions, at any distance from the
origin.
"""

import math
from array import array

import numpy as np

GRID = 2 ** 24           # at most this many grid units across the scene (at least half)
ROOT_MARGIN = 2 ** 26    # empty border around the scene inside the root cell: 4 scenes wide
ORIGIN_OFFSET = 0.381966   # grid units between the origin and a whole multiple of a unit


class Grid:
    """World x, y <-> grid units. Heights (z) stay in world units."""

    def __init__(self, origin_x, origin_y, scale):
        self.origin_x = float(origin_x)
        self.origin_y = float(origin_y)
        self.scale = float(scale)

    @classmethod
    def fitting(cls, scene):
        """The grid of a scene's faces (vertices no face uses do not count): a power of two
        units per world unit, so that the scene spans between GRID / 2 and GRID units, and
        an origin ORIGIN_OFFSET off a whole multiple of a unit. A point then snaps to the
        same world position in every grid of that scale: a scene edited in place snaps as
        a fresh build of it does, unless the edit halves or doubles the scene's extent."""
        if scene.face_count == 0:
            return cls(0.0, 0.0, 1.0)
        lo = scene.face_lo.min(axis=0)
        extent = float((scene.face_hi.max(axis=0) - lo).max())
        scale = 2.0 ** math.floor(math.log2(GRID / extent)) if extent > 0 else 1.0
        # a fraction of a unit off: round world coordinates then fall between grid points
        # (as with any other scale), not exactly on the lines through them
        return cls(*((math.floor(v * scale) - ORIGIN_OFFSET) / scale for v in lo[:2]), scale)

    def to_grid(self, x, y):
        return (x - self.origin_x) * self.scale, (y - self.origin_y) * self.scale

    def to_world(self, gx, gy):
        return gx / self.scale + self.origin_x, gy / self.scale + self.origin_y

    def snapped(self, xy):
        return np.rint((xy - (self.origin_x, self.origin_y)) * self.scale)


def canonical_lines(p, q):
    """Integer lines ``a x + b y + c = 0`` through snapped points p -> q, one row per segment.

    Coefficients are divided by their gcd and signed so a > 0 or (a == 0 and b > 0): the
    same geometric line always gets the same row, whichever segment it came from.
    """
    p = p.astype(np.int64)
    q = q.astype(np.int64)
    a = q[:, 1] - p[:, 1]
    b = p[:, 0] - q[:, 0]
    g = np.gcd(a, b)
    g[g == 0] = 1
    a //= g
    b //= g
    flip = (a < 0) | ((a == 0) & (b < 0))
    a[flip] *= -1
    b[flip] *= -1
    c = -(a * p[:, 0] + b * p[:, 1])
    return np.stack([a, b, c], axis=1)


def ranks(counts):
    """0, 1, ..., n - 1 for each count n, concatenated: positions within CSR rows."""
    return np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)


def row_dot(a, b):
    """Per row, the dot product of (N, k) arrays: column by column, as ``(a * b).sum(axis=1)``
    adds them (the same bits) but several times faster."""
    total = a[:, 0] * b[:, 0]
    for column in range(1, a.shape[1]):
        total = total + a[:, column] * b[:, column]
    return total


def unique_rows(rows):
    """(distinct rows in lexicographic order, index of each input row among them), for an
    (N, k) integer array; much faster than np.unique(axis=0)."""
    if len(rows) == 0:
        return rows[:0], np.zeros(0, dtype=np.int64)
    if _fit_one_key(rows):
        _, first, inverse = np.unique(_row_keys(rows), return_index=True, return_inverse=True)
        return rows[first], inverse
    order = np.lexsort(rows.T[::-1])
    ordered = rows[order]
    fresh = np.concatenate([[True], (ordered[1:] != ordered[:-1]).any(axis=1)])
    group = np.cumsum(fresh) - 1
    inverse = np.empty(len(rows), dtype=np.int64)
    inverse[order] = group
    return ordered[fresh], inverse


def lex_order(rows):
    """The stable order of (N, k) integer rows, first column first (np.lexsort's with the
    keys reversed), by one packed key where the columns fit in one."""
    if len(rows) and _fit_one_key(rows):
        return np.argsort(_row_keys(rows), kind="stable")
    return np.lexsort(rows.T[::-1])


def lexsort(keys):
    """``np.lexsort(keys)``'s order (the last key first, ties kept in order), by one packed
    integer key where the keys' ranges fit in one: np.lexsort itself is several times
    slower on large arrays. A float key is taken by its rank among its values."""
    columns = [np.asarray(key) for key in keys[::-1]]
    if not len(columns[0]):
        return np.zeros(0, dtype=np.int64)
    rows = np.column_stack([_value_ranks(c) if c.dtype.kind == "f" else c.astype(np.int64)
                            for c in columns])
    if _fit_one_key(rows):
        return np.argsort(_row_keys(rows), kind="stable")
    return np.lexsort(keys)


def _value_ranks(values):
    """Per value, how many distinct values are smaller (equal ones share a rank, as do
    NaNs, which come last as in a sort)."""
    order = np.argsort(values)          # equal values get one rank: no need for stable
    ordered = values[order]
    same = (ordered[1:] == ordered[:-1]) | (np.isnan(ordered[1:]) & np.isnan(ordered[:-1]))
    rank = np.empty(len(values), dtype=np.int64)
    rank[order] = np.concatenate([[0], np.cumsum(~same)])
    return rank


def _fit_one_key(rows):
    """Whether the rows' columns, each shifted to start at 0, pack into one int64."""
    total = 1
    for column in range(rows.shape[1]):       # column by column: far faster than axis=0
        values = rows[:, column]
        total *= int(values.max()) - int(values.min()) + 1
    return total < 1 << 62


def _row_keys(rows):
    """One int64 per row that sorts as the rows do lexicographically (``_fit_one_key``)."""
    key = np.zeros(len(rows), dtype=np.int64)
    for column in range(rows.shape[1]):
        values = rows[:, column]
        low = values.min()
        key = key * (values.max() - low + 1) + (values - low)
    return key


def along(lines, xy):
    """Position of points along their lines, in the direction (-b, a); exact for grid points."""
    return xy[..., 1] * lines[..., 0] - xy[..., 0] * lines[..., 1]


LINE_ANGLE = 1e-3         # radians: lines further apart in direction are never merged
LINE_UNITS = 32           # grid units: lines closer than this (and LINE_MAX) may be merged
LINE_MAX = 5e-4           # scene units: never merge lines further apart than this


def merged_lines(lines, line, p, q, grid):
    """Near-collinear lines taken as one: (the lines kept, each edge's line among them).

    ``lines`` are distinct canonical lines, ``line`` each edge's row in them, ``p``, ``q``
    its snapped ends. Edges of one wall or floor outline that snapping (or the exporter)
    put a grid unit or two apart would make distinct, almost coincident lines, and every
    cell they both cross would keep a sliver between them. A line joins another when
    every end of its edges lies within ``tolerance`` of it; the line with the longest edges
    is the one kept. ``tolerance`` is LINE_UNITS grid units, at most LINE_MAX scene units
    (RULES.md's position tolerance is 0.01).
    """
    if len(lines) < 2:
        return lines, line
    tolerance = min(LINE_UNITS, LINE_MAX * grid.scale)
    coef = lines.astype(np.float64)
    norm = np.hypot(coef[:, 0], coef[:, 1])
    length = np.hypot(*(q - p).T.astype(np.float64))
    total = np.bincount(line, weights=length, minlength=len(lines))
    mid = np.zeros((len(lines), 2))
    mid[line] = (p + q) / 2.0                           # any edge's middle will do
    angle = np.arctan2(coef[:, 0], -coef[:, 1]) % np.pi  # direction (-b, a)
    order = np.argsort(angle)
    run = np.concatenate([[0], np.cumsum(np.diff(angle[order]) > LINE_ANGLE)])
    if angle[order[-1]] - angle[order[0]] > np.pi - LINE_ANGLE:
        run[run == run[-1]] = 0                          # directions near 0 and near pi
    run_of = np.empty(len(lines), dtype=np.int64)
    run_of[order] = run
    # within a run of directions, offsets along the normal of the run's first line
    first_of_run = np.zeros(run.max() + 1, dtype=np.int64)
    first_of_run[run[::-1]] = order[::-1]
    ref = first_of_run[run_of]
    normal = coef[ref, :2] / norm[ref, None]
    offset = row_dot(normal, mid)
    order = np.lexsort((offset, run_of))
    gap = np.diff(offset[order]) > 2 * tolerance
    new_run = np.diff(run_of[order]) != 0
    group = np.empty(len(lines), dtype=np.int64)
    group[order] = np.concatenate([[0], np.cumsum(gap | new_run)])
    # the longest line of each group is kept; the others join it if all their ends fit
    best = np.lexsort((-total, group))
    firsts = np.concatenate([[True], group[best][1:] != group[best][:-1]])
    keeper = np.empty(group.max() + 1, dtype=np.int64)
    keeper[group[best][firsts]] = best[firsts]
    target = keeper[group]
    edge_target = target[line]
    k = coef[edge_target]
    knorm = norm[edge_target]
    off = np.maximum(np.abs(k[:, 0] * p[:, 0] + k[:, 1] * p[:, 1] + k[:, 2]),
                     np.abs(k[:, 0] * q[:, 0] + k[:, 1] * q[:, 1] + k[:, 2])) / knorm
    fits = np.ones(len(lines), dtype=bool)
    np.logical_and.at(fits, line, off <= tolerance)
    target = np.where(fits, target, np.arange(len(lines)))
    kept, new_id = np.unique(target, return_inverse=True)
    return lines[kept], new_id[line]


def closed_lines(lines, line, p, q, meeting, grid):
    """``merged_lines``, then each outline kept closed: where two edges of one owner meet
    at a vertex but were put on two kept lines that cross far from it (nearly parallel
    lines, neither through the vertex), the structure would have no vertex there and a
    cell edge across the kink would be half the outline's: both edges keep their own
    lines, which cross at the vertex. ``meeting``: ``meeting_edges``. (The lines kept, each
    edge's line among them.)"""
    kept, edge_line = merged_lines(lines, line, p, q, grid)
    tolerance = min(LINE_UNITS, LINE_MAX * grid.scale)
    a, b, vertex = meeting
    every = np.concatenate([kept, lines])
    undone = False
    for _ in range(8):          # undoing a merge may open the edge's other end: again
        la, lb = edge_line[a], edge_line[b]
        x, y, d = _crossing_from(every[la], every[lb], vertex)
        with np.errstate(divide="ignore", invalid="ignore"):
            near = np.hypot(x / d, y / d) <= tolerance
        far = (la != lb) & ~near
        if not far.any():
            break
        undo = np.unique(np.concatenate([a[far], b[far]]))
        edge_line[undo] = len(kept) + line[undo]
        undone = True
    if not undone:
        return kept, edge_line
    distinct, inverse = unique_rows(every)
    used, edge_line = np.unique(inverse[edge_line], return_inverse=True)
    return distinct[used], edge_line


def outline_ends(abc, p, q, meeting):
    """Where each edge lies in the structure, from start to end, as points and positions
    along its line (``along``): its ends moved onto its line; but where it meets another
    edge of its owner on another line, both end at the two lines' crossing (near the
    vertex: ``closed_lines``), so that the outline closes at a vertex of the structure
    even where a third line passes between their ends. ``meeting``: ``meeting_edges``."""
    coef = abc.astype(np.float64)
    start, end = projected(abc, p), projected(abc, q)
    t_start, t_end = along(coef, p), along(coef, q)
    a, b, vertex = meeting
    x, y, d = _crossing_from(abc[a], abc[b], vertex)
    meet = d != 0                     # the same line (or parallel ones): nothing to close
    a, b, vertex = a[meet], b[meet], vertex[meet]
    crossing = vertex + np.column_stack([x[meet] / d[meet], y[meet] / d[meet]])
    for edge in (a, b):
        at_start = (p[edge] == vertex).all(axis=1)
        for ends, t, rows in ((start, t_start, at_start), (end, t_end, ~at_start)):
            ends[edge[rows]] = crossing[rows]
            t[edge[rows]] = along(coef[edge[rows]], crossing[rows])
    return start, end, t_start, t_end


def meeting_edges(p, q, owner):
    """Pairs (a, b) of edges of one owner with an end at the same point, and the point."""
    ends = np.concatenate([p, q])
    who = np.concatenate([owner, owner])
    edge = np.tile(np.arange(len(p)), 2)
    order = lex_order(np.column_stack([who, ends]))
    ends, who, edge = ends[order], who[order], edge[order]
    at = np.flatnonzero((who[1:] == who[:-1]) & (ends[1:, 0] == ends[:-1, 0]) &
                        (ends[1:, 1] == ends[:-1, 1]))
    return edge[at], edge[at + 1], ends[at]


def _crossing_from(l1, l2, origin):
    """(x, y, d): the crossing of integer lines l1 and l2 (rows a, b, c) at (x / d, y / d)
    from the integer points ``origin``; the lines are moved there first, exactly, so
    that the float products stay small where the crossing is near."""
    a1, b1, a2, b2 = l1[:, 0], l1[:, 1], l2[:, 0], l2[:, 1]
    c1 = (a1 * origin[:, 0] + b1 * origin[:, 1] + l1[:, 2]).astype(np.float64)
    c2 = (a2 * origin[:, 0] + b2 * origin[:, 1] + l2[:, 2]).astype(np.float64)
    a1, b1, a2, b2 = (v.astype(np.float64) for v in (a1, b1, a2, b2))
    return b1 * c2 - b2 * c1, a2 * c1 - a1 * c2, a1 * b2 - a2 * b1


def projected(lines, xy):
    """Points moved onto their lines (rows a, b, c), as floats; a point on its line stays
    exactly where it is."""
    coef = lines.astype(np.float64)
    d = (coef[:, 0] * xy[:, 0] + coef[:, 1] * xy[:, 1] + coef[:, 2]) / \
        (coef[:, 0] ** 2 + coef[:, 1] ** 2)
    return xy - d[:, None] * coef[:, :2]


# arrays of the standard library: read a number at a time as a plain Python value (no numpy
# scalars on the per-frame path), and nothing in them for the garbage collector to look
# through on its full passes, as it would through a list of a million numbers
def float_array(values):
    """An array('d') of the numbers, row after row."""
    return array("d", np.ascontiguousarray(values, dtype=np.float64).tobytes())


def int_array(values):
    """An array('q') of the integers, row after row."""
    return array("q", np.ascontiguousarray(values, dtype=np.int64).tobytes())


def decimals(value, digits=2):
    """``value`` written with ``digits`` decimals, never as '-0.00' (a floor a hair under
    zero)."""
    return f"{round(value, digits) + 0.0:.{digits}f}"
