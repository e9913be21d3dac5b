"""The cell structure's arrays: a half-edge subdivision of the ground plane (§3.1).

Vocabulary as in CGAL's arrangements: each half-edge has an ``origin`` vertex (CGAL's
source) and a ``target``, a ``twin`` running the other way along the same cell edge,
``next``/``prev`` around its ``cell`` (CCW; CGAL's face, a word kept here for the scene's
faces), the ``line`` it lies on and its undirected ``edge``. Each edge holds references to the scene
pieces whose projected edges overlap it (CSR: ``ref_start``, ``refs``).
"""

from functools import cmp_to_key

import numpy as np

from . import exact
from .geometry import ranks, unique_rows
from .pieces import _components


class Topology:
    """Stored: ``origin``, ``twin``, ``edge`` per half-edge (half-edges of a cell are
    contiguous and CCW, from ``cell_start``); ``edge_line`` per edge; and ``vertex_xy``.
    ``cell``, ``next``, ``prev`` and ``line`` follow from those."""

    STORED = ("origin", "twin", "edge", "cell_start", "edge_line", "vertex_xy")

    def __init__(self, **arrays):
        self.__dict__.update(arrays)

    @property
    def cell_count(self):
        return len(self.cell_start) - 1

    @property
    def cell(self):
        return np.repeat(np.arange(self.cell_count, dtype=np.int32), np.diff(self.cell_start))

    @property
    def next(self):
        he = np.arange(len(self.origin))
        start = self.cell_start[:-1].astype(np.int64)
        last = self.cell_start[1:].astype(np.int64) - 1
        nxt = he + 1
        nxt[last] = start
        return nxt

    @property
    def prev(self):
        prev = np.empty(len(self.origin), dtype=np.int64)
        prev[self.next] = np.arange(len(self.origin))
        return prev

    @property
    def target(self):
        return self.origin[self.next]

    @property
    def line(self):
        return self.edge_line[self.edge]

    @property
    def nbytes(self):
        return sum(getattr(self, name).nbytes for name in self.STORED)

    @classmethod
    def from_cells(cls, abc, counts, xs, ys, line):
        """Stitch convex CCW cell polygons (CSR: vertex counts, vertices, the line of each
        edge) into half-edges.

        Returns the topology and each edge's (t0, t1) along its line, for the references.

        Each polygon vertex is the crossing of its two edges' lines. Along every line the
        crossings on it are ordered, and those at one point merged, exactly
        (navcell.exact); cell edges on a line are cut at every crossing either side has
        there, so each half-edge has exactly one twin (or none, on the root cell's outer
        boundary).
        """
        cell = np.repeat(np.arange(len(counts)), counts)
        ring_start = np.concatenate([[0], np.cumsum(counts)])
        nxt = np.arange(len(xs)) + 1
        nxt[ring_start[1:] - 1] = ring_start[:-1]
        prev = np.empty_like(nxt)
        prev[nxt] = np.arange(len(xs))
        # the crossings each edge starts and ends at: (its line, the neighbouring line)
        bp_line = np.concatenate([line, line])
        bp_other = np.concatenate([line[prev], line[nxt]])
        bp_xy = np.concatenate([np.column_stack([xs, ys]),
                                np.column_stack([xs[nxt], ys[nxt]])])
        point, first, vertex_of_point = _crossing_points(abc, bp_line, bp_other)
        k_line, k_xy = bp_line[first], bp_xy[first]
        coef = abc[k_line].astype(np.float64)
        k_t = exact.positions(abc[k_line], abc[bp_other[first]])[0] / np.hypot(coef[:, 0],
                                                                            coef[:, 1])
        ka, kb = point[:len(line)], point[len(line):]
        forward = kb > ka
        span = np.abs(kb - ka)
        owner = np.repeat(np.arange(len(line)), span)
        step = ranks(span)
        interval = np.where(forward[owner], ka[owner] + step, ka[owner] - 1 - step)
        origin_point = np.where(forward[owner], interval, interval + 1)
        he_cell = cell[owner]
        # a forward half-edge runs along (-b, a): its cell is on the negative side
        positive_side = (~forward[owner]).astype(np.int64)
        slots = np.full((len(k_line), 2), -1, dtype=np.int64)
        he = np.arange(len(owner))
        slots[interval, positive_side] = he
        if (slots[interval, positive_side] != he).any():
            raise RuntimeError("cell structure: two cells claim the same side of an edge")
        twin = slots[interval, 1 - positive_side]
        cell_counts = np.bincount(he_cell, minlength=len(counts))
        used, edge = np.unique(interval, return_inverse=True)
        vertex_xy = np.zeros((vertex_of_point.max() + 1 if len(k_line) else 0, 2))
        vertex_xy[vertex_of_point] = k_xy
        return cls(
            origin=vertex_of_point[origin_point].astype(np.int32),
            twin=twin.astype(np.int32), edge=edge.reshape(-1).astype(np.int32),
            vertex_xy=vertex_xy,
            cell_start=np.concatenate([[0], np.cumsum(cell_counts)]).astype(np.int32),
            edge_line=k_line[used].astype(np.int32)), (k_t[used], k_t[used + 1])


def _crossing_points(abc, on, other):
    """Per crossing of line ``on`` with line ``other``, the point it is at, numbered along
    each line in order (crossings at one point share it); one crossing at each point; and
    each point's vertex (the same vertex is a point on each line through it).

    Each crossing of two lines is met by every cell corner there: the distinct pairs are
    a few times fewer, and only they are ordered."""
    pair_key = on.astype(np.int64) * len(abc) + other
    _, first_of_pair, pair = np.unique(pair_key, return_index=True, return_inverse=True)
    order, fresh = _order_crossings(abc, on[first_of_pair], other[first_of_pair])
    point_of_pair = np.empty(len(order), dtype=np.int64)
    point_of_pair[order] = np.cumsum(fresh) - 1
    vertex = _vertices(on[first_of_pair], other[first_of_pair], point_of_pair, int(fresh.sum()))
    return point_of_pair[pair], first_of_pair[order[fresh]], vertex


def _order_crossings(abc, on, other):
    """The crossings of lines ``on`` with lines ``other`` (distinct pairs) sorted by line,
    then along it; and, in that order, True where a crossing is at another point than the
    one before."""
    t, error = exact.positions(abc[on], abc[other])
    order = np.lexsort((other, t, on))
    s_on, s_t, s_err = on[order], t[order], error[order]
    same_line = s_on[1:] == s_on[:-1]
    unsure = same_line & (np.abs(s_t[1:] - s_t[:-1]) <= s_err[1:] + s_err[:-1])
    # the pairs are distinct: only crossings floating point cannot tell apart may be one
    same_point = _settle_unsure(abc, on, other, order, unsure) if unsure.any() else unsure
    fresh = np.concatenate([[True], ~same_point])
    return order, fresh


def _settle_unsure(abc, on, other, order, unsure):
    """Runs of crossings their floating-point positions cannot order: sorted in ``order``,
    and per neighbouring pair whether they are one point, exactly. Mostly they are one
    point met by several lines, in order already: each neighbouring pair is compared
    exactly, all at once, and only the runs found out of order are sorted."""
    same_point = np.zeros(len(unsure), dtype=bool)
    links = np.flatnonzero(unsure)
    ahead = exact.compare_crossings(abc[on[order[links]]], abc[other[order[links]]],
                                    abc[other[order[links + 1]]])
    same_point[links] = ahead == 0
    # maximal runs of sorted crossings chained by unsure neighbours (all on one line)
    run = np.cumsum(np.concatenate([[True], np.diff(links) > 1])) - 1
    for r in np.unique(run[ahead > 0]).tolist():
        members = links[run == r]
        _sort_run(abc, on, other, order, same_point, int(members[0]), int(members[-1]) + 1)
    return same_point


def _sort_run(abc, on, other, order, same_point, lo, hi):
    """Sort the crossings order[lo:hi + 1] (on one line) exactly, and merge equal ones."""
    line = abc[on[order[lo]]]
    members = order[lo:hi + 1].tolist()
    at = {i: exact.position(line, abc[other[i]]) for i in members}

    def cmp(i, j):
        return exact.compare_positions(at[i], at[j])

    order[lo:hi + 1] = sorted(members, key=cmp_to_key(cmp))
    for k in range(lo, hi):
        same_point[k] = cmp(order[k], order[k + 1]) == 0


def _vertices(on, other, cluster, clusters):
    """A vertex id per cluster: crossings of the same two lines are one point, and so are
    the crossings one cluster merges."""
    pair = np.column_stack([np.minimum(on, other), np.maximum(on, other)])
    _, pair_id = unique_rows(pair)
    n = pair_id.max() + 1 if len(pair_id) else 0
    # join every pair with the first pair of its cluster
    first = np.full(clusters, -1, dtype=np.int64)
    first[cluster[::-1]] = pair_id[::-1]
    label = _components(n, pair_id, first[cluster])
    vertex_of_pair = np.unique(label, return_inverse=True)[1]
    vertex = np.empty(clusters, dtype=np.int64)
    vertex[cluster] = vertex_of_pair[pair_id]
    return vertex


def face_edge_refs(topology, edge_spans, edges, pieces):
    """CSR of the pieces referenced by each cell edge (§3.2).

    A walkable piece is referenced where one of its edges covers the cell edge, counted
    modulo 2 so that edges of a piece folding back on itself cancel; a vertical piece
    (in the paper's structure: bsp.Partition) is not, the walker finds it in the index.
    """
    abc = edges.abc.astype(np.float64)
    norm = np.hypot(abc[:, 0], abc[:, 1])
    t0, t1 = edges.t0 / norm, edges.t1 / norm
    e_line, (e0, e1) = topology.edge_line, edge_spans
    # edges sort by (line, t): edge ids were assigned in that order
    mid = (e0 + e1) / 2
    lo = _count_below(e_line, mid, edges.line, t0)
    hi = _count_below(e_line, mid, edges.line, t1)
    span = np.maximum(hi - lo, 0)
    owner = np.repeat(np.arange(len(span)), span)
    which = ranks(span) + lo[owner]
    piece = edges.piece[owner]
    key, count = np.unique(which * len(pieces) + piece, return_counts=True)
    edge_id, piece_id = key // len(pieces), key % len(pieces)
    keep = (count % 2 == 1) & ~pieces.vertical[piece_id]
    edge_id, piece_id = edge_id[keep], piece_id[keep]
    ref_start = np.concatenate([[0], np.cumsum(np.bincount(edge_id, minlength=len(e_line)))])
    return ref_start.astype(np.int32), piece_id.astype(np.int32)


def _count_below(key_line, key_t, q_line, q_t):
    """For each query, how many keys sort before it by (line, t); keys are sorted.

    (line, t) is packed into one int64 with t in fixed point (QUANTUM grid units), so one
    searchsorted does it.
    """
    keys = packed(key_line, key_t)
    return np.searchsorted(keys, packed(q_line, q_t), side="left")


QUANTUM = 2.0 ** -12     # grid units: t resolution of the packed keys (cf. MERGE)
_T_BITS = 40             # |t| < 2^27 grid units needs 27 + 12 + 1 bits


def packed(line, t):
    fixed = np.floor(t / QUANTUM).astype(np.int64) + (1 << (_T_BITS - 1))
    return (line.astype(np.int64) << _T_BITS) | fixed
