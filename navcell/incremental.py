"""The incremental build (§4.1, Figure 4): cells are split only where the walker goes.

Face-edge pieces wait in the BSP leaf they fall in. A leaf is split when the walker (or a
neighbour search around it) enters it, with a line that cuts the point it was entered at
away from as many waiting pieces as possible, until the point sits in a leaf with nothing
left to insert: a *finished* cell, never split again. A finished cell's record lists its
neighbours along each edge; finding them finishes the leaves on the other side of that
edge, so every record the walker reads is complete, and stays valid while the rest of the
tree is refined. The walker reads these records exactly as it reads a full build's.
"""

import math
import time

import numpy as np

from .build import (
    CANDIDATES,
    ON_LINE,
    SCORE_SAMPLE,
    grouped_running_max,
    bound_cell_lines,
    intersections,
)
from .cells import CellRecord, CellsBase, CellStructure
from .geometry import along
from .halfedge import Topology, packed

BIG_LEAF = 256        # build_ahead splits a leaf with more waiting pieces one line at a time


class IncrementalCells(CellsBase):
    """A cell structure that builds itself as it is walked (see ``navcell.build``)."""

    def __init__(self, partition, build_seconds):
        super().__init__(partition.scene, partition.avatar, partition.grid, partition.pieces)
        self._partition = partition
        self.build_seconds = build_seconds
        self.face_edge_count = len(partition.edges)
        self._rng = np.random.default_rng(0)
        self._edge_index = None
        self._flat_boxes = None
        self._focus = (0.0, 0.0)

    # ----- point location, splitting on the way ----------------------------------------------
    def locate(self, gx, gy):
        """The finished cell holding a grid point; leaves on the way are split toward it."""
        self._focus = (gx, gy)
        splits = self._partition.splits
        node = 0
        while True:
            line = int(splits.line.data[node])
            if line >= 0:
                a, b, c = self._coef(line)
                node = int(splits.positive.data[node] if a * gx + b * gy + c > 0
                           else splits.negative.data[node])
            elif node in self._partition.pending:
                self._split_toward(node, gx, gy)
            else:
                return node

    def _coef(self, line):
        a, b, c = self._partition.lines.abc[line].tolist()
        return float(a), float(b), float(c)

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
        partition.splits.cut(nodes, line, partition.lines)
        here = np.full(len(seg), node, dtype=np.int64)
        partition.put(*partition.classify(seg, u0, u1, here, nodes, line))
        self._bound_finished(node)

    def _bound_finished(self, node):
        """Apply the cell-size bound (§4.3) to the leaves under ``node`` that finished."""
        partition, splits = self._partition, self._partition.splits
        todo, done = [node], []
        while todo:
            n = todo.pop()
            if splits.line.data[n] >= 0:
                todo += [int(splits.positive.data[n]), int(splits.negative.data[n])]
            elif n not in partition.pending:
                done.append(n)
        bound_cell_lines(partition.lines, splits, np.array(done, dtype=np.int64))

    def _line_toward(self, seg, u0, u1, gx, gy):
        partition = self._partition
        rng = self._rng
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
        partition = self._partition
        _, x, y, edge_line = partition.splits.polygons(np.array([cell]))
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
            along = (xs[j] - xs[k]) * -b + (ys[j] - ys[k]) * a
            run[ln] = run.get(ln, 0.0) + along
            parts = self._across(ln, xs[k], ys[k], xs[j], ys[j], 1 if along > 0 else -1)
            norm = math.hypot(a, b)
            first = None
            for other, (px, py, qx, qy) in parts:
                t0, t1 = sorted(((py * a - px * b) / norm, (qy * a - qx * b) / norm))
                key = (ln, t0, t1)
                first = first or key
                crossings[line_index[ln]].append((t0, t1, key, other))
            edges.append(first)
        # which side of each line the cell is on: as CellStructure._make_record decides
        cx, cy = sum(xs) / count, sum(ys) / count
        lines = [(a, b, c, run[ln] < 0 if abs(run[ln]) > 1e-6 * math.hypot(a, b)
                  else a * cx + b * cy + c > 0)
                 for ln, (a, b, c) in zip(line_index, lines)]
        return CellRecord(cell, tuple(lines), tuple(tuple(c) for c in crossings),
                          tuple(xs), tuple(ys), tuple(edges))

    def _across(self, line, ax, ay, bx, by, side):
        """The finished cells on ``side`` (+1: a x + b y + c > 0) of ``line`` along the
        segment a-b of it: [(cell, (x0, y0, x1, y1)), ...]; the root's border has one
        entry with cell -1."""
        partition = self._partition
        if line in partition.root_lines:
            return [(-1, (ax, ay, bx, by))]
        splits = partition.splits
        found = []
        stack = [(0, ax, ay, bx, by)]
        while stack:
            node, ax, ay, bx, by = stack.pop()
            while True:
                ln = int(splits.line.data[node])
                if ln < 0:
                    if node in partition.pending:
                        self._split_toward(node, (ax + bx) / 2, (ay + by) / 2)
                        continue
                    found.append((node, (ax, ay, bx, by)))
                    break
                positive, negative = int(splits.positive.data[node]), \
                    int(splits.negative.data[node])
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

    def _edge_piece_ids(self, edge):
        """The pieces a cell edge refers to, found among the face edges on its line, with
        the rules of ``halfedge.face_edge_refs``: flat pieces covering its middle an odd
        number of times, vertical pieces overlapping it at all."""
        line, t0, t1 = edge
        lines, lo, hi, piece, vertical = self._face_edges_by_line()
        first, last = np.searchsorted(lines, [line, line + 1])
        lo, hi, piece, vertical = lo[first:last], hi[first:last], piece[first:last], \
            vertical[first:last]
        mid = (t0 + t1) / 2
        flat_hits = piece[~vertical & (lo <= mid) & (hi > mid)]
        ids, count = np.unique(flat_hits, return_counts=True)
        walls = np.unique(piece[vertical & (hi > t0) & (lo < t1)])
        return ids[count % 2 == 1].tolist() + walls.tolist()

    def _face_edges_by_line(self):
        if self._edge_index is None:
            edges = self._partition.edges
            order = np.argsort(edges.line, kind="stable")
            norm = np.hypot(*edges.abc[order, :2].T.astype(np.float64))
            self._edge_index = (edges.line[order], edges.t0[order] / norm,
                                edges.t1[order] / norm, edges.piece[order],
                                self.pieces.vertical[edges.piece[order]])
        return self._edge_index

    # ----- the faces over a point ------------------------------------------------------------
    def faces_at(self, gx, gy):
        """(cell, flat pieces over it): the cell is finished, so the pieces over its inner
        point are the pieces over all of it (point in polygon, with whole-unit rings)."""
        cell = self.locate(gx, gy)
        _, x, y, _ = self._partition.splits.polygons(np.array([cell]))
        px, py = float(x.mean()), float(y.mean())
        lo, hi, candidates = self._boxes()
        inside = candidates[(lo[:, 0] <= px) & (hi[:, 0] >= px) & (lo[:, 1] <= py) &
                            (hi[:, 1] >= py)]
        pieces = self.pieces
        faces = []
        for i in inside.tolist():
            ring = pieces.snapped[pieces.starts[i]:pieces.starts[i + 1]].tolist()
            if _inside(ring, px, py):
                faces.append(i)
        return cell, frozenset(faces)

    def _boxes(self):
        """Bounding boxes of the flat pieces (lo, hi, piece ids)."""
        if self._flat_boxes is None:
            pieces = self.pieces
            flat = np.flatnonzero(~pieces.vertical)
            if len(flat):
                lo = np.minimum.reduceat(pieces.snapped, pieces.starts[:-1])[flat]
                hi = np.maximum.reduceat(pieces.snapped, pieces.starts[:-1])[flat]
            else:
                lo = hi = np.zeros((0, 2))
            self._flat_boxes = (lo, hi, flat)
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
                nodes, chosen = partition.choose_full(seg, u0, u1, here)
                self._split(node, seg, u0, u1, chosen)
            else:
                partition.descend(*partition.take([node]), choose=partition.choose_full)
                self._bound_finished(node)
        return not partition.pending

    def _nearest_waiting(self):
        nodes = np.fromiter(self._partition.pending, dtype=np.int64)
        counts, x, y, _ = self._partition.splits.polygons(nodes)
        owner = np.repeat(np.arange(len(nodes)), counts)
        cx = np.bincount(owner, weights=x) / counts
        cy = np.bincount(owner, weights=y) / counts
        fx, fy = self._focus
        return int(nodes[np.argmin((cx - fx) ** 2 + (cy - fy) ** 2)])

    def completed(self):
        """The full structure: every waiting piece inserted (for saving, say)."""
        started = time.perf_counter()
        partition = self._partition
        partition.descend(*partition.take(), choose=partition.choose_full)
        bound_cell_lines(partition.lines, partition.splits, partition.splits.leaves())
        return CellStructure.from_partition(
            partition, self.build_seconds + time.perf_counter() - started)

    def add_object(self, object_id, vertices, polygons):
        """Add an object's faces: they wait in the leaves they reach."""
        self._partition.add_object(object_id, vertices, polygons)
        self._restart()

    def remove_object(self, object_id):
        """Remove an object's faces; leaves apart only for them merge."""
        self._partition.remove_object(object_id)
        self._restart()

    def _restart(self):
        version = self.version
        self.__init__(self._partition, self.build_seconds)
        self.version = version + 1

    # ----- reports -----------------------------------------------------------------------
    def stats(self):
        partition = self._partition
        splits = partition.splits
        topology, _ = Topology.from_cells(partition.lines.abc, *splits.polygons(splits.leaves()))
        return self._stats(topology.cell_count, len(topology.edge_line),
                           len(topology.vertex_xy), self._inserted_count())

    def _inserted_count(self):
        """Face edges that no waiting piece overlaps."""
        partition, edges = self._partition, self._partition.edges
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
        return int(len(edges) - overlapped.sum())

    @property
    def nbytes(self):
        splits = self._partition.splits
        stores = (splits.line, splits.positive, splits.negative, splits.bound, splits.start,
                  splits.count, splits.x, splits.y, splits.edge_line)
        waiting = sum(a.nbytes for v in self._partition.pending.values() for a in v)
        return sum(g.data.nbytes for g in stores) + self._partition.lines.abc.nbytes + waiting

    @property
    def lines_inserted(self):
        """Distinct face-edge lines some split has used, and how many lines there are."""
        splits = self._partition.splits
        used = splits.line.data[(splits.line.data >= 0) & ~splits.bound.data]
        used = used[used < self._partition.face_line_count]
        return len(np.unique(used)), self._partition.face_line_count


def _inside(ring, px, py):
    """Crossing-number test of a point against a ring of (x, y) pairs."""
    inside = False
    x1, y1 = ring[-1]
    for x2, y2 in ring:
        if (y1 > py) != (y2 > py) and px < x1 + (py - y1) * (x2 - x1) / (y2 - y1):
            inside = not inside
        x1, y1 = x2, y2
    return inside
