"""An index of the facets near a point, for the body's radius and foot (RULES.md 4, 5).

The cell structure says which pieces lie over a point; the body also needs what lies
within its radius. Every facet's outline (a vertical facet's segment) is bucketed on a grid
of squares, and the whole box of every facet the cells leave out (steep and loose ones), so
a question about a disk looks at the few facets around it, whatever the scene's size.
"""

import math

import numpy as np

from .geometry import lex_order
from .pieces import VERTICAL


class NearIndex:
    """Buckets ``size`` grid units across, each listing (facet, part) entries: the part is
    the segment's position in the facet's ``segments``, or -1 for a vertical facet's
    footprint and for a facet out of the cells whose box covers the bucket. Each entry keeps its
    segment (a box for a facet out of the cells), so a question is answered by exact distances,
    over arrays. ``heights``: per facet, the least and greatest height it reaches and
    its floor slope (|n_z| of a walkable facet, else -1), so that a question for a band
    of heights leaves the others out before it looks at their distances."""

    def __init__(self, pieces, size, heights):
        self.size = float(size)
        # the buckets, and the entries of each (sorted by bucket)
        self.buckets, self._facets, self._parts, self._shape, self._by_box = \
            _bucket(pieces, self.size)
        self._zmin, self._zmax, self._floor_nz = (v[self._facets] for v in heights)
        self._part_span = int(self._parts.max()) + 2 if len(self._parts) else 1

    def around(self, qx, qy, reach, lo=-math.inf, hi=math.inf, min_nz=math.inf):
        """{facet index: its parts (as registered), ascending} of the parts that lie
        within ``reach`` of q (a boxed facet's box: within reach along x and y), of the
        facets that reach into the heights (lo, hi) or are floors at least as level as
        ``min_nz``."""
        rows = self._rows_near(qx, qy, reach)
        if len(rows) == 0:
            return {}
        wanted = ((self._zmax[rows] > lo) & (self._zmin[rows] < hi)) | \
            (self._floor_nz[rows] >= min_nz)
        rows = rows[wanted]
        ax, ay, ex, ey, inverse = self._shape[rows].T
        dx, dy = qx - ax, qy - ay
        u = np.minimum(np.maximum((dx * ex + dy * ey) * inverse, 0.0), 1.0)
        dx -= u * ex
        dy -= u * ey
        near = dx * dx + dy * dy <= reach * reach
        box = self._by_box[rows]
        if box.any():       # within reach of the box along x and y
            near[box] = (ax[box] <= qx + reach) & (ex[box] >= qx - reach) & \
                (ay[box] <= qy + reach) & (ey[box] >= qy - reach)
        rows = rows[near]
        if len(rows) == 0:
            return {}
        # distinct (facet, part) pairs, sorted: one key each
        keys = np.unique(self._facets[rows] * self._part_span + self._parts[rows] + 1)
        facets, parts = np.divmod(keys, self._part_span)
        firsts = np.flatnonzero(np.concatenate([[True], facets[1:] != facets[:-1]]))
        ends = np.append(firsts[1:], len(keys)).tolist()
        parts = (parts - 1).tolist()
        return {f: tuple(parts[a:b]) for f, a, b in zip(facets[firsts].tolist(),
                                                        firsts.tolist(), ends)}

    def _rows_near(self, qx, qy, reach):
        """The entries of the buckets that may hold a part within ``reach`` of q."""
        size = self.size
        pad = reach + size / 2          # registration samples lie up to size/2 apart
        runs = self.buckets.column_runs(
            math.floor((qx - pad) / size), math.floor((qx + pad) / size),
            math.floor((qy - pad) / size), math.floor((qy + pad) / size))
        if not runs:
            return np.zeros(0, dtype=np.int64)
        return np.concatenate([np.arange(a, b) for a, b in runs])

    def facets_in_box(self, x0, y0, x1, y1):
        """Indices of the facets registered in the buckets a box meets."""
        size = self.size
        found = set()
        for a, b in self.buckets.column_runs(math.floor(x0 / size), math.floor(x1 / size),
                                             math.floor(y0 / size), math.floor(y1 / size)):
            found.update(self._facets[a:b].tolist())
        return found


class Buckets:
    """The buckets (i, j) that hold entries, sorted by (i, j), with the run of entries of
    each (``starts``, ``ends``): one int64 key per bucket, found by binary search, so that
    a scene of millions of buckets makes no Python object per bucket."""

    def __init__(self, i, j, starts, ends):
        self.i0 = int(i.min()) if len(i) else 0
        self.i1 = int(i.max()) if len(i) else -1
        self.j0 = int(j.min()) if len(j) else 0
        self.j1 = int(j.max()) if len(j) else -1
        self.span = self.j1 - self.j0 + 1
        self.key = (i - self.i0) * self.span + (j - self.j0)     # ascending, as (i, j)
        self.starts, self.ends = starts, ends

    def column_runs(self, i_lo, i_hi, j_lo, j_hi):
        """[(start, end)] of the entries of the buckets i_lo..i_hi x j_lo..j_hi: one run
        per column of buckets that holds any (entries are sorted by bucket)."""
        i_lo, i_hi = max(i_lo, self.i0), min(i_hi, self.i1)
        j_lo, j_hi = max(j_lo, self.j0), min(j_hi, self.j1)
        if i_lo > i_hi or j_lo > j_hi:
            return []
        column = (np.arange(i_lo, i_hi + 1) - self.i0) * self.span
        lo = np.searchsorted(self.key, column + (j_lo - self.j0), side="left")
        hi = np.searchsorted(self.key, column + (j_hi - self.j0), side="right")
        met = hi > lo
        return list(zip(self.starts[lo[met]].tolist(), self.ends[hi[met] - 1].tolist()))


def _bucket(pieces, size):
    """(Buckets, facets, parts): the entries of each bucket, facet and
    part (segment position in the facet, or -1), as arrays of ints."""
    facet = pieces.edge_facet()
    a, b = pieces.vertex_xy[pieces.edge[:, 0]], pieces.vertex_xy[pieces.edge[:, 1]]
    vertical = pieces.kind[facet] == VERTICAL
    rows = np.arange(len(facet)) - pieces.edge_start[facet]     # within the facet
    # a vertical facet lies along one segment: its footprint, once
    if vertical.any():
        vf = np.unique(facet[vertical])
        lo_end, hi_end = (pieces.vertex_xy[v] for v in pieces.vertical_extremes(vf))
        keep = ~vertical
        facet, a, b, rows = facet[keep], a[keep], b[keep], rows[keep]
        facet = np.concatenate([facet, vf])
        a = np.concatenate([a, lo_end])
        b = np.concatenate([b, hi_end])
        rows = np.concatenate([rows, np.full(len(vf), -1)])
    length = np.hypot(*(b - a).T)
    samples = np.ceil(length / (size / 2)).astype(np.int64) + 1
    owner = np.repeat(np.arange(len(facet)), samples)
    k = np.arange(len(owner)) - np.repeat(np.cumsum(samples) - samples, samples)
    t = (k / np.maximum(samples[owner] - 1, 1))[:, None]
    xy = a[owner] + t * (b - a)[owner]
    cells = np.floor(xy / size).astype(np.int64)
    entries = [np.column_stack([cells, owner])]
    # each entry's segment as (a, b - a, 1 / |b - a|^2 or 0), or box as (lo, hi, 0)
    along = b - a
    length2 = (along * along).sum(axis=1)
    inverse = np.divide(1.0, length2, out=np.zeros(len(length2)), where=length2 > 0)
    shape = np.column_stack([a, along, inverse])
    by_box = np.zeros(len(facet), dtype=bool)
    # facets out of the cells: every bucket of the box too (the walker tests whether q is
    # inside)
    boxed = np.flatnonzero(pieces.boxed)
    if len(boxed):
        lo, hi = pieces.facet_boxes(boxed)
        c0, c1 = np.floor(lo / size).astype(np.int64), np.floor(hi / size).astype(np.int64)
        span = (c1 - c0 + 1)
        count = span.prod(axis=1)
        which = np.repeat(np.arange(len(boxed)), count)
        r = np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count)
        cx = c0[which, 0] + r % span[which, 0]
        cy = c0[which, 1] + r // span[which, 0]
        entries.append(np.column_stack([cx, cy, len(facet) + which]))
        facet = np.concatenate([facet, boxed])
        rows = np.concatenate([rows, np.full(len(boxed), -1)])
        shape = np.concatenate([shape, np.column_stack([lo, hi, np.zeros(len(boxed))])])
        by_box = np.concatenate([by_box, np.ones(len(boxed), dtype=bool)])
    table = np.concatenate(entries)
    order = lex_order(table)
    table = table[order]
    fresh = np.concatenate([[True], (table[1:] != table[:-1]).any(axis=1)]) if len(table) \
        else np.zeros(0, bool)
    table = table[fresh]
    cell = np.concatenate([[True], (table[1:, :2] != table[:-1, :2]).any(axis=1)]) \
        if len(table) else np.zeros(0, bool)
    starts = np.flatnonzero(cell)
    ends = np.append(starts[1:], len(table))
    buckets = Buckets(table[starts, 0], table[starts, 1], starts, ends)
    entry = table[:, 2]
    return buckets, facet[entry], rows[entry], shape[entry], by_box[entry]
