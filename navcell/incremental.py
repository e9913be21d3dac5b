"""The incremental build (§4.1, Figure 4): cells are split only where the walker goes.

The scene's pieces and face edges are made at once (they are what a full build starts
from, so every move is the full build's move); only the BSP is lazy. Face-edge pieces wait
in the leaf they fall in. A leaf is split when the walker (or a neighbour search around it)
enters it, with a line that cuts the point it was entered at away from as many waiting
pieces as possible, until the point sits in a leaf with nothing left to insert: a
*finished* cell, never split again. A finished cell's record lists its neighbours along
each edge; finding them finishes the leaves on the other side of that edge, so every
record the walker reads is complete, and stays valid while the rest of the tree is
refined. The walker reads these records exactly as it reads a full build's.
"""

import math
import time
from types import SimpleNamespace

import numpy as np

from .bsp import (
    CANDIDATES,
    ON_LINE,
    SCORE_SAMPLE,
    Partition,
    bound_cell_lines,
    grouped_running_max,
    intersections,
)
from .cells import CellsBase, CellStructure, sided_record
from .geometry import along
from .halfedge import Topology, packed
from .traverse import UNRESOLVED

BIG_LEAF = 256        # build_ahead splits a leaf with more waiting pieces one line at a time
NUDGE = 1e-3          # grid units: half the piece of an edge searched for the cell across
MERGE = 1e-4          # grid units: face-edge ends closer than this to a corner do not cut


class LazyPartition(Partition):
    """A ``Partition`` refined only where asked, with the face edges found by line."""

    def __init__(self, scene, avatar, every_edge=False):
        super().__init__(scene, avatar, every_edge=every_edge)
        edges = self.edges
        norm = np.hypot(*edges.abc[:, :2].T.astype(np.float64))
        order = np.argsort(edges.line, kind="stable")
        self._line = edges.line[order]
        self._t0, self._t1 = (edges.t0 / norm)[order], (edges.t1 / norm)[order]
        self._piece = edges.piece[order]
        # each line's run, found when first asked for: a dict of every line's arrays made
        # at once took half an incremental start on a big scene
        self._by_line = {}

    def edges_on(self, line):
        """(t0, t1, piece) of the face edges on ``line``, or None."""
        found = self._by_line.get(line)
        if found is None:
            first, end = np.searchsorted(self._line, (line, line + 1)).tolist()
            found = self._by_line[line] = (self._t0[first:end], self._t1[first:end],
                                           self._piece[first:end]) if end > first else ()
        return found or None


class IncrementalCells(CellsBase):
    """A cell structure that builds itself as it is walked (see ``navcell.build``)."""

    def __init__(self, scene, avatar, every_edge=False):
        started = time.perf_counter()
        self._partition = partition = LazyPartition(scene, avatar, every_edge=every_edge)
        super().__init__(avatar, partition.grid)
        self.build_seconds = time.perf_counter() - started
        self._flat_boxes = None
        self._focus = (0.0, 0.0)
        self._neighbours = {}
        # edges are ints, as in a full structure: the n-th part of a cell side met, kept
        # as (line, t0, t1, side: +1 when the cell across lies on the line's positive side)
        self._edges = []
        self._edge_ids = {}

    @property
    def scene(self):
        return self._partition.scene

    @property
    def pieces(self):
        return self._partition.pieces

    @property
    def face_edge_count(self):
        return len(self._partition.edges)

    # ----- point location, splitting on the way ----------------------------------------------
    def cell_at(self, gx, gy):
        """The finished cell holding a grid point; leaves on the way are split toward it."""
        self._focus = (gx, gy)
        tree = self._partition.tree
        node = 0
        while True:
            line = int(tree.line.data[node])
            if line >= 0:
                a, b, c = self._coef(line)
                node = int(tree.positive.data[node] if a * gx + b * gy + c > 0
                           else tree.negative.data[node])
            elif not self._open(node, gx, gy):
                return node

    def _line_of(self, edge):
        return self._edges[edge][0]

    def _line_ints(self, line):
        a, b, c = self._partition.lines.abc[line].tolist()
        return int(a), int(b), int(c)

    def _coef(self, line):
        a, b, c = self._partition.lines.abc[line].tolist()
        return float(a), float(b), float(c)

    def _open(self, node, gx, gy):
        """Split a leaf that is not finished once, toward a point; False if finished."""
        if node not in self._partition.pending:
            return False
        self._split_toward(node, gx, gy)
        return True

    def _waiting(self, node):
        return node in self._partition.pending

    def _split_toward(self, node, gx, gy):
        """Split a waiting leaf once, by the candidate line (§4.2, incremental) that leaves
        the fewest waiting pieces on the point's side."""
        partition = self._partition
        seg, u0, u1 = partition.pending.pop(node)
        line = self._line_toward(seg, u0, u1, gx, gy)
        self._split(node, seg, u0, u1, np.array([line]))

    def _split(self, node, seg, u0, u1, line):
        partition = self._partition
        nodes = np.array([node])
        partition.tree.cut(nodes, line, partition.lines)
        here = np.full(len(seg), node, dtype=np.int64)
        partition.put(*partition.classify(seg, u0, u1, here, nodes, line))
        self._bound_finished(node)

    def _bound_finished(self, node):
        """Apply the cell-size bound (§4.3) to the leaves under ``node`` that finished."""
        partition, tree = self._partition, self._partition.tree
        todo, done = [node], []
        while todo:
            n = todo.pop()
            if tree.line.data[n] >= 0:
                todo += [int(tree.positive.data[n]), int(tree.negative.data[n])]
            elif not self._waiting(n):
                done.append(n)
        bound_cell_lines(partition.lines, tree, np.array(done, dtype=np.int64))

    def _line_toward(self, seg, u0, u1, gx, gy):
        partition = self._partition
        rng = partition._rng
        candidates = partition.seg_line[seg[rng.choice(len(seg), min(CANDIDATES, len(seg)),
                                                       replace=False)]]
        sample = rng.choice(len(seg), min(SCORE_SAMPLE, len(seg)), replace=False)
        p, q = partition.seg_p[seg[sample]], partition.seg_q[seg[sample]]
        a0, a1 = u0[sample, None], u1[sample, None]
        start, end = p + a0 * (q - p), p + a1 * (q - p)
        coef = partition.lines.abc[candidates].astype(np.float64)
        d_start = start @ coef[:, :2].T + coef[:, 2]
        d_end = end @ coef[:, :2].T + coef[:, 2]
        # the point's side; on the line counts as the negative side, as in locate
        side = np.where(coef[:, 0] * gx + coef[:, 1] * gy + coef[:, 2] > 0, 1.0, -1.0)
        near = ((d_start * side > 0) | (d_end * side > 0)).sum(axis=0)
        return int(candidates[int(np.argmin(near))])

    # ----- records ---------------------------------------------------------------------------
    def _make_record(self, cell):
        """The record of a finished cell. Its neighbours are found only when the walker
        crosses to one (``resolve``) or searches around it (``neighbours``), so making a
        record splits nothing; each edge is cut where face edges on its line end, so that
        what crossing it toggles is the same all along each part."""
        _, x, y, edge_line = self._partition.tree.polygons(np.array([cell]))
        xs, ys, lines_of = x.tolist(), y.tolist(), edge_line.tolist()
        count = len(xs)
        line_index, lines, crossings, edges, run = {}, [], [], [], {}
        for k, ln in enumerate(lines_of):
            j = (k + 1) % count
            a, b, c = self._coef(ln)
            if ln not in line_index:
                line_index[ln] = len(lines)
                lines.append((a, b, c))
                crossings.append([])
            direction = (xs[j] - xs[k]) * -b + (ys[j] - ys[k]) * a
            run[ln] = run.get(ln, 0.0) + direction
            norm = math.hypot(a, b)
            t_start, t_end = sorted(((ys[k] * a - xs[k] * b) / norm,
                                     (ys[j] * a - xs[j] * b) / norm))
            other = -1 if ln in self._partition.root_lines else UNRESOLVED
            side = 1 if direction > 0 else -1
            cuts = self._face_edge_ends(ln, t_start, t_end)
            for t0, t1 in zip(cuts, cuts[1:]):
                crossings[line_index[ln]].append((t0, t1, self._edge_id(ln, t0, t1, side),
                                                  other))
            edges.append(self._edge_id(ln, cuts[0], cuts[1], side))
        return sided_record(cell, line_index, lines, run, crossings, xs, ys, edges)

    def _edge_id(self, line, t0, t1, side):
        key = (line, t0, t1, side)
        edge = self._edge_ids.get(key)
        if edge is None:
            edge = self._edge_ids[key] = len(self._edges)
            self._edges.append(key)
        return edge

    def _face_edge_ends(self, line, t_start, t_end):
        """t_start, the ends of face edges on ``line`` strictly between, and t_end."""
        on_line = self._partition.edges_on(line)
        inner = []
        if on_line is not None:
            ends = np.concatenate(on_line[:2])
            inner = np.unique(ends[(ends > t_start + MERGE) & (ends < t_end - MERGE)]).tolist()
        return [t_start, *inner, t_end]

    def resolve(self, edge, qx, qy):
        """The finished cell across ``edge`` (of a record) at the point q on it."""
        line, _, _, side = self._edges[edge]
        a, b, _ = self._coef(line)
        norm = math.hypot(a, b)
        ux, uy = -b / norm, a / norm
        found = self._across(line, qx - NUDGE * ux, qy - NUDGE * uy, qx + NUDGE * ux,
                             qy + NUDGE * uy, side)
        return found[len(found) // 2][0]

    def neighbours(self, rec, near=None):
        """(edge, cell) of the cells across the record's edges, finishing them; with
        ``near`` (a test of an outline), only those in unfinished leaves that pass it."""
        found = self._neighbours.get(rec.cell) if near is None else None
        if found is None:
            found = []
            for entries in rec.crossings:
                for t0, t1, edge, other in entries:
                    if other != UNRESOLVED:
                        found.append((edge, other))
                        continue
                    line, _, _, side = self._edges[edge]
                    ax, ay, bx, by = self._points_on(line, t0, t1)
                    found += [(edge, cell) for cell, _ in
                              self._across(line, ax, ay, bx, by, side, near)]
            if near is None:
                self._neighbours[rec.cell] = found
        return found

    def _points_on(self, line, t0, t1):
        """The points at t0 and t1 along a line (t as in the records)."""
        a, b, c = self._coef(line)
        nn = a * a + b * b
        norm = math.sqrt(nn)
        fx, fy = -a * c / nn, -b * c / nn       # the line's point nearest the origin
        ux, uy = -b / norm, a / norm
        return fx + t0 * ux, fy + t0 * uy, fx + t1 * ux, fy + t1 * uy

    def _across(self, line, ax, ay, bx, by, side, near=None):
        """The finished cells on ``side`` (+1: a x + b y + c > 0) of ``line`` along the
        segment a-b of it: [(cell, (x0, y0, x1, y1)), ...]; the root's border has one
        entry with cell -1. With ``near``, an unfinished leaf whose outline fails it is
        passed over, not split: none of the cells it will hold can pass either."""
        partition = self._partition
        if line in partition.root_lines:
            return [(-1, (ax, ay, bx, by))]
        tree = partition.tree
        found = []
        stack = [(0, ax, ay, bx, by)]
        while stack:
            node, ax, ay, bx, by = stack.pop()
            while True:
                ln = int(tree.line.data[node])
                if ln < 0:
                    if near is not None and self._waiting(node) and \
                            not near(self.outline(node)):
                        break
                    if self._open(node, (ax + bx) / 2, (ay + by) / 2):
                        continue
                    found.append((node, (ax, ay, bx, by)))
                    break
                positive, negative = int(tree.positive.data[node]), \
                    int(tree.negative.data[node])
                if ln == line:
                    node = positive if side > 0 else negative
                    continue
                a, b, c = self._coef(ln)
                eps = ON_LINE * math.hypot(a, b)
                da, db = a * ax + b * ay + c, a * bx + b * by + c
                if da > eps and db < -eps or da < -eps and db > eps:
                    ix, iy = (float(v[0]) for v in intersections(
                        partition.lines.abc[[line]], partition.lines.abc[[ln]]))
                    pa = (ax, ay, ix, iy)
                    pb = (ix, iy, bx, by)
                    stack.append((positive if da > 0 else negative, *pa))
                    node, ax, ay, bx, by = (positive if db > 0 else negative, *pb)
                    continue
                # touching the line at one end, or (numerically) along it: the rest decides
                node = positive if da + db > 0 else negative
        return found

    def outline(self, cell):
        """The cell's polygon (.xs, .ys), without finding its neighbours."""
        rec = self._records.get(cell)
        if rec is not None:
            return rec
        _, x, y, _ = self._partition.tree.polygons(np.array([cell]))
        return SimpleNamespace(xs=x.tolist(), ys=y.tolist())

    def _edge_piece_ids(self, edge):
        """The pieces a cell edge refers to, found among the face edges on its line, with
        the rules of ``halfedge.face_edge_refs``: the pieces covering its middle an odd
        number of times."""
        line, t0, t1, _ = self._edges[edge]
        on_line = self._partition.edges_on(line)
        if on_line is None:
            return []
        lo, hi, piece = on_line
        mid = (t0 + t1) / 2
        ids, count = np.unique(piece[(lo <= mid) & (hi > mid)], return_counts=True)
        return ids[count % 2 == 1].tolist()

    # ----- the pieces over a point ------------------------------------------------------------
    def faces_at(self, gx, gy):
        """(cell, walkable pieces over it): the cell is finished, so the pieces over its
        inner point are the pieces over all of it (point in polygon on their facets)."""
        cell = self.cell_at(gx, gy)
        _, x, y, _ = self._partition.tree.polygons(np.array([cell]))
        px, py = float(x.mean()), float(y.mean())
        lo, hi, candidates = self._boxes()
        hits = candidates[(lo[:, 0] <= px) & (hi[:, 0] >= px) & (lo[:, 1] <= py) &
                          (hi[:, 1] >= py)]
        found = [i for i in hits.tolist() if self.piece(i).covers(px, py)]
        return cell, frozenset(found)

    def _boxes(self):
        """Bounding boxes of the walkable pieces in the cells (lo, hi, piece ids), snapped."""
        if self._flat_boxes is None:
            pieces = self.pieces
            ids = np.flatnonzero(pieces.in_cells)
            piece, a, b = pieces.outline(ids)
            snapped = pieces.vertex_snapped
            lo = np.full((len(pieces), 2), np.inf)
            hi = np.full((len(pieces), 2), -np.inf)
            for ends in (a, b):
                np.minimum.at(lo, piece, snapped[ends])
                np.maximum.at(hi, piece, snapped[ends])
            self._flat_boxes = (lo[ids], hi[ids], ids)
        return self._flat_boxes

    # ----- building ahead, finishing, editing -----------------------------------------------
    def build_ahead(self, seconds):
        """Split waiting leaves, nearest to where the walker last was first, for about
        ``seconds`` (call it when a frame has time to spare). True once nothing waits."""
        deadline = time.perf_counter() + seconds
        partition = self._partition
        while partition.pending and time.perf_counter() < deadline:
            node = self._nearest_waiting()
            seg, u0, u1 = partition.pending[node]
            if len(seg) > BIG_LEAF:
                partition.pending.pop(node)
                here = np.full(len(seg), node, dtype=np.int64)
                _, chosen = partition.choose_full(seg, u0, u1, here)
                self._split(node, seg, u0, u1, chosen)
            else:
                partition.descend(*partition.take([node]), choose=partition.choose_full)
                self._bound_finished(node)
        return not partition.pending

    def _nearest_waiting(self):
        nodes = np.array(list(self._partition.pending), dtype=np.int64)
        counts, x, y, _ = self._partition.tree.polygons(nodes)
        owner = np.repeat(np.arange(len(nodes)), counts)
        cx = np.bincount(owner, weights=x) / counts
        cy = np.bincount(owner, weights=y) / counts
        fx, fy = self._focus
        return int(nodes[np.argmin((cx - fx) ** 2 + (cy - fy) ** 2)])

    def completed(self):
        """The full structure of the same scene (for saving, say)."""
        return CellStructure.built(self.scene, self.avatar,
                                   every_edge=self._partition.every_edge)

    def add_object(self, object_id, vertices, polygons):
        """Add an object's faces. The structure starts again on the edited scene, as
        lazily as at first."""
        self._restart(self.scene.with_object(object_id, vertices, polygons))

    def remove_object(self, object_id):
        """Remove an object's faces (later faces move up); starts again lazily."""
        self._restart(self.scene.without_object(object_id))

    def _restart(self, scene):
        version = self.version
        self.__init__(scene, self.avatar, self._partition.every_edge)
        self.version = version + 1

    # ----- reports -----------------------------------------------------------------------
    def stats(self):

        partition = self._partition
        tree = partition.tree
        topology, _ = Topology.from_cells(partition.lines.abc, *tree.polygons(tree.leaves()))
        return self._stats(topology.cell_count, len(topology.edge_line),
                           len(topology.vertex_xy), self._inserted_count())

    def _inserted_count(self):
        """Face edges that no waiting piece overlaps."""
        partition = self._partition
        edges = partition.edges
        seg, u0, u1, _ = partition.waiting()
        if not len(seg):
            return len(edges)
        line = partition.seg_line[seg]
        abc = partition.lines.abc[line].astype(np.float64)
        norm = np.hypot(abc[:, 0], abc[:, 1])
        p, q = partition.seg_p[seg], partition.seg_q[seg]
        ta = along(abc, p + u0[:, None] * (q - p)) / norm
        tb = along(abc, p + u1[:, None] * (q - p)) / norm
        order = np.lexsort((np.minimum(ta, tb), line))
        line, lo, hi = line[order], np.minimum(ta, tb)[order], np.maximum(ta, tb)[order]
        reach = grouped_running_max(hi, np.unique(line, return_inverse=True)[1])
        edge_norm = np.hypot(*edges.abc[:, :2].T.astype(np.float64))
        et0, et1 = edges.t0 / edge_norm, edges.t1 / edge_norm
        # the last waiting piece starting before each face edge ends, on the same line
        last = np.searchsorted(packed(line, lo), packed(edges.line, et1)) - 1
        found = last >= 0
        last = np.maximum(last, 0)
        overlapped = found & (line[last] == edges.line) & (reach[last] > et0)
        return int((~overlapped).sum())

    @property
    def nbytes(self):
        tree = self._partition.tree
        stores = (tree.line, tree.positive, tree.negative, tree.bound, tree.start,
                  tree.count, tree.x, tree.y, tree.edge_line)
        partition = self._partition
        waiting = sum(a.nbytes for v in partition.pending.values() for a in v)
        return sum(g.data.nbytes for g in stores) + partition.lines.abc.nbytes + waiting

    @property
    def lines_inserted(self):
        """Distinct face-edge lines some split has used, and how many lines there are."""
        tree = self._partition.tree
        used = tree.line.data[(tree.line.data >= 0) & ~tree.bound.data]
        return len(np.unique(used)), self._partition.face_line_count
