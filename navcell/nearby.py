"""An index of the facets near a point, for the body's radius and foot (RULES.md 4, 5).

The cell structure says which pieces lie over a point; the body also needs what lies
within its radius. Every facet's outline (a vertical facet's segment) is bucketed on a grid
of squares, and every steep facet's whole box (steep facets are not in the cells), so a
question about a disk looks at the few facets around it, whatever the scene's size.
"""

import math

import numpy as np

from .geometry import int_array
from .pieces import STEEP, VERTICAL


class NearIndex:
    """Buckets ``size`` grid units across, each listing (facet, outline segment) pairs:
    the segment's position in the facet's ``segments``, or -1 for a vertical facet's
    footprint and for a steep facet whose box covers the bucket."""

    def __init__(self, pieces, size, facet):
        self.size = float(size)
        self._facet = facet           # facet id -> record
        # bucket (i, j) -> (start, end) of its entries in the two arrays
        self.buckets, self._facets, self._parts = _bucket(pieces, self.size)

    def around(self, qx, qy, reach):
        """{facet index: set of its parts (as registered)} of the facets with a part that
        may lie within ``reach`` of q."""
        size = self.size
        pad = reach + size / 2          # registration samples lie up to size/2 apart
        found = {}
        buckets = self.buckets
        for i in range(math.floor((qx - pad) / size), math.floor((qx + pad) / size) + 1):
            for j in range(math.floor((qy - pad) / size), math.floor((qy + pad) / size) + 1):
                span = buckets.get((i, j))
                if span is None:
                    continue
                for f, seg in zip(self._facets[span[0]:span[1]], self._parts[span[0]:span[1]]):
                    entry = found.get(f)
                    if entry is None:
                        entry = found[f] = set()
                    entry.add(seg)
        return found

    def facets_around(self, qx, qy, reach):
        """The facet records near q, in scene-face order (see ``around``)."""
        facet = self._facet
        return sorted((facet(f) for f in self.around(qx, qy, reach)),
                      key=lambda r: (r.face, r.index))

    def facets_in_box(self, x0, y0, x1, y1):
        """Indices of the facets registered in the buckets a box meets."""
        size = self.size
        i0, i1 = math.floor(x0 / size), math.floor(x1 / size)
        j0, j1 = math.floor(y0 / size), math.floor(y1 / size)
        found = set()
        if (i1 - i0 + 1) * (j1 - j0 + 1) > len(self.buckets):
            # a box bigger than the scene (the empty margin's cells): look at every bucket
            spans = [span for (i, j), span in self.buckets.items()
                     if i0 <= i <= i1 and j0 <= j <= j1]
        else:
            spans = [span for span in (self.buckets.get((i, j)) for i in range(i0, i1 + 1)
                                       for j in range(j0, j1 + 1)) if span is not None]
        for a, b in spans:
            found.update(self._facets[a:b])
        return found


def _bucket(pieces, size):
    """({(i, j): (start, end)}, facets, parts): the entries of each bucket, facet and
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
    # steep facets: every bucket of the box too (the walker tests whether q is inside)
    steep = np.flatnonzero(pieces.kind == STEEP)
    if len(steep):
        lo, hi = pieces.facet_boxes(steep)
        c0, c1 = np.floor(lo / size).astype(np.int64), np.floor(hi / size).astype(np.int64)
        span = (c1 - c0 + 1)
        count = span.prod(axis=1)
        which = np.repeat(np.arange(len(steep)), count)
        r = np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count)
        cx = c0[which, 0] + r % span[which, 0]
        cy = c0[which, 1] + r // span[which, 0]
        entries.append(np.column_stack([cx, cy, len(facet) + which]))
        facet = np.concatenate([facet, steep])
        rows = np.concatenate([rows, np.full(len(steep), -1)])
    table = np.concatenate(entries)
    order = np.lexsort((table[:, 2], table[:, 1], table[:, 0]))
    table = table[order]
    fresh = np.concatenate([[True], (table[1:] != table[:-1]).any(axis=1)]) if len(table) \
        else np.zeros(0, bool)
    table = table[fresh]
    cell = np.concatenate([[True], (table[1:, :2] != table[:-1, :2]).any(axis=1)]) \
        if len(table) else np.zeros(0, bool)
    starts = np.flatnonzero(cell)
    ends = np.append(starts[1:], len(table))
    keys = zip(table[starts, 0].tolist(), table[starts, 1].tolist())
    buckets = dict(zip(keys, zip(starts.tolist(), ends.tolist())))
    return buckets, int_array(facet[table[:, 2]]), int_array(rows[table[:, 2]])
