"""The incremental build (§4.1, Figure 4): cells are split only where the walker goes.

Face-edge pieces wait in the BSP leaf they fall in. A leaf is split when the walker (or a
neighbour search around it) enters it, with a line that cuts the point it was entered at
away from as many waiting pieces as possible, until the point sits in a leaf with nothing
left to insert: a *finished* cell, never split again. A finished cell's record lists its
neighbours along each edge; finding them finishes the leaves on the other side of that
edge, so every record the walker reads is complete, and stays valid while the rest of the
tree is refined. The walker reads these records exactly as it reads a full build's.

Nothing is done for the whole scene up front but a bounding box per face: faces become
pieces and face edges only when a leaf holding them is opened, and a leaf holding many
faces is first halved by an axis-parallel line (a regular partition, §4.2), so opening
the leaf under the walker touches only the faces around it.
"""

import math
import time
from types import SimpleNamespace

import numpy as np

from .build import (
    CANDIDATES,
    ON_LINE,
    SCORE_SAMPLE,
    Growing,
    LineTable,
    Partition,
    bound_cell_lines,
    build,
    face_edges,
    grouped_running_max,
    intersections,
    union_segments,
)
from .cells import UNRESOLVED, CellsBase, sided_record
from .geometry import Grid, along, ranks
from .pieces import Pieces, scene_pieces
from .halfedge import Topology, packed

BIG_LEAF = 256        # build_ahead splits a leaf with more waiting pieces one line at a time
MEDIAN_SAMPLE = 1001  # faces sampled for where to halve a big leaf
KD_FACES = 48         # a leaf holding more raw faces than this is halved before it is opened
NUDGE = 1e-3          # grid units: half the piece of an edge searched for the cell across
MERGE = 1e-4          # grid units: face-edge ends closer than this to a cell corner do not cut its edge


class LazyPartition(Partition):
    """A ``Partition`` whose leaves hold *raw* faces (by bounding box) until opened."""

    def __init__(self, scene, avatar):
        self.avatar, self.scene = avatar, scene
        self.grid = grid = Grid.fitting(scene)
        self.lines = LineTable(np.zeros((0, 3), dtype=np.int64))
        self._start_tree()
        self.set_segments(np.zeros(0, np.int64), np.zeros((0, 2)), np.zeros((0, 2)))
        faces = scene.face_count
        origin = (grid.origin_x, grid.origin_y)
        # per axis, contiguous: halving a leaf reads one axis of many faces
        lo = (scene.face_lo - origin) * grid.scale
        hi = (scene.face_hi - origin) * grid.scale
        self.face_lo = (np.ascontiguousarray(lo[:, 0]), np.ascontiguousarray(lo[:, 1]))
        self.face_hi = (np.ascontiguousarray(hi[:, 0]), np.ascontiguousarray(hi[:, 1]))
        self.raw = {0: np.arange(faces)} if faces else {}
        self.face_done = np.zeros(faces, dtype=bool)
        self.face_rows = np.zeros((faces, 2), dtype=np.int64)   # its face edges' rows
        self.pieces = Pieces(*(np.zeros(0, t) for t in (np.int64, bool, bool)),
                             np.zeros(1, np.int64), np.zeros(0, np.int64), scene.vertices,
                             grid)
        self.edges = SimpleNamespace(
            piece=Growing(np.int64), line=Growing(np.int64), t0=Growing(np.float64),
            t1=Growing(np.float64), start=Growing(np.float64, row_shape=(2,)),
            end=Growing(np.float64, row_shape=(2,)), abc=Growing(np.int64, row_shape=(3,)))
        self._by_line = {}        # line -> [(t0, t1, piece, vertical) of its face edges]

    def waiting_nodes(self):
        return list(self.pending) + list(self.raw)

    # ----- opening a leaf of raw faces ---------------------------------------------------
    def open(self, node):
        """Halve a leaf of many raw faces, or turn its faces into waiting pieces."""
        faces = self.raw.pop(node)
        if len(faces) <= KD_FACES or not self._halve(node, faces):
            self._make_pieces(faces[~self.face_done[faces]])
            self._queue_clipped(node, faces)

    def _halve(self, node, faces):
        """Split by an axis line at the median face; False if that separates too little."""
        _, x, y, _ = self.splits.polygons(np.array([node]))
        axis = 0 if np.ptp(x) >= np.ptp(y) else 1
        ends = (x.min(), x.max()) if axis == 0 else (y.min(), y.max())
        lo, hi = self.face_lo[axis][faces], self.face_hi[axis][faces]
        # the median of a sample of faces is as good a place to halve as the exact one
        sample = faces if len(faces) <= MEDIAN_SAMPLE else \
            faces[self._rng.integers(0, len(faces), MEDIAN_SAMPLE)]
        centres = (self.face_lo[axis][sample] + self.face_hi[axis][sample]) / 2
        cut = round(float(np.median(centres)))
        if not ends[0] < cut < ends[1]:
            cut = round(float(sum(ends) / 2))
        # a face goes where its box reaches, one touching the line to both sides: every
        # face with an edge on a cell's border is then opened with the cell
        positive, negative = hi >= cut, lo <= cut
        if max(positive.sum(), negative.sum()) > 0.9 * len(faces):
            return False
        line = self.lines.id_of(1, 0, -cut) if axis == 0 else self.lines.id_of(0, 1, -cut)
        if not len(self.splits.cut(np.array([node]), np.array([line]), self.lines, bound=True)):
            return False
        child = int(self.splits.positive.data[node])
        for kid, inside in ((child, positive), (child + 1, negative)):
            if inside.any():
                self.raw[kid] = faces[inside]
        return True

    def _make_pieces(self, faces):
        """Pieces and face edges of faces seen for the first time."""
        if not len(faces):
            return
        scene, grid = self.scene, self.grid
        counts = scene.corner_start[faces + 1] - scene.corner_start[faces]
        corners = scene.corners[np.repeat(scene.corner_start[faces], counts) + ranks(counts)]
        used, local = np.unique(corners, return_inverse=True)
        part = SimpleNamespace(vertices=scene.vertices[used],
                               corner_start=np.concatenate([[0], np.cumsum(counts)]),
                               corners=local)
        pieces = scene_pieces(part, grid, self.avatar.min_walkable_nz)
        pieces.face, pieces.vertex = faces[pieces.face], used[pieces.vertex]
        first_piece = len(self.pieces)
        self.pieces = self.pieces.joined(pieces, scene.vertices, grid)
        edges = face_edges(pieces)
        ids = np.array([self.lines.id_of(*row) for row in edges.unique_lines.tolist()],
                       dtype=np.int64)
        line = ids[edges.line] if len(ids) else edges.line
        face = pieces.face[edges.piece]
        order = np.argsort(face, kind="stable")
        first_row = self.edges.piece.size
        store = self.edges
        for name, values in (("piece", edges.piece + first_piece), ("line", line),
                             ("t0", edges.t0), ("t1", edges.t1), ("start", edges.start),
                             ("end", edges.end), ("abc", edges.abc)):
            getattr(store, name).extend(values[order])
        per_face = np.bincount(np.searchsorted(faces, face), minlength=len(faces))
        ends = first_row + np.cumsum(per_face)
        self.face_rows[faces] = np.column_stack([ends - per_face, ends])
        self.face_done[faces] = True
        self._index_by_line(line[order], edges.abc[order], edges.t0[order], edges.t1[order],
                            edges.piece[order] + first_piece)

    def _index_by_line(self, line, abc, t0, t1, piece):
        norm = np.hypot(*abc[:, :2].T.astype(np.float64))
        vertical = self.pieces.vertical[piece]
        order = np.argsort(line, kind="stable")
        bounds = np.flatnonzero(np.diff(line[order])) + 1
        for rows in np.split(order, bounds):
            if len(rows):
                key = int(line[rows[0]])
                chunk = (t0[rows] / norm[rows], t1[rows] / norm[rows], piece[rows],
                         vertical[rows])
                self._by_line.setdefault(key, []).append(chunk)

    def edges_on(self, line):
        """(t0, t1, piece, vertical) of the face edges seen so far on ``line``."""
        chunks = self._by_line.get(line)
        if not chunks:
            return None
        if len(chunks) > 1:
            chunks[:] = [tuple(np.concatenate(parts) for parts in zip(*chunks))]
        return chunks[0]

    def _queue_clipped(self, node, faces):
        """The node's part of its faces' edges, as pieces waiting in it. Parts on the
        node's border are inserted already (its border is made of cell edges)."""
        counts = self.face_rows[faces, 1] - self.face_rows[faces, 0]
        rows = np.repeat(self.face_rows[faces, 0], counts) + ranks(counts)
        store = self.edges
        line, p, q = union_segments(*(getattr(store, name).data[rows]
                                      for name in ("line", "t0", "t1", "start", "end")))
        u0, u1 = self._clip(node, p, q)
        keep = u1 - u0 > 1e-12
        first = len(self.seg_line)
        self.set_segments(np.concatenate([self.seg_line, line[keep]]),
                          np.concatenate([self.seg_p, p[keep]]),
                          np.concatenate([self.seg_q, q[keep]]))
        if keep.any():
            self.pending[node] = (np.arange(first, len(self.seg_line)), u0[keep], u1[keep])

    def _clip(self, node, p, q):
        """The parameter range (u0, u1) of each segment p-q inside the node's polygon."""
        _, x, y, edge_line = self.splits.polygons(np.array([node]))
        cx, cy = x.mean(), y.mean()
        u0, u1 = np.zeros(len(p)), np.ones(len(p))
        for a, b, c in self.lines.abc[np.unique(edge_line)].astype(np.float64).tolist():
            inward = 1.0 if a * cx + b * cy + c > 0 else -1.0
            d0 = inward * (a * p[:, 0] + b * p[:, 1] + c)
            d1 = inward * (a * q[:, 0] + b * q[:, 1] + c)
            eps = ON_LINE * math.hypot(a, b)
            out = (d0 <= eps) & (d1 <= eps)
            with np.errstate(divide="ignore", invalid="ignore"):
                t = d0 / (d0 - d1)
            u0 = np.where(out, 1.0, np.where((d0 < 0) & (d1 > 0), np.maximum(u0, t), u0))
            u1 = np.where(out, 0.0, np.where((d0 > 0) & (d1 < 0), np.minimum(u1, t), u1))
        return u0, u1


class IncrementalCells(CellsBase):
    """A cell structure that builds itself as it is walked (see ``navcell.build``)."""

    def __init__(self, scene, avatar):
        started = time.perf_counter()
        self._partition = partition = LazyPartition(scene, avatar)
        super().__init__(avatar, partition.grid)
        self.build_seconds = time.perf_counter() - started
        self._flat_boxes = None
        self._totals = None
        self._focus = (0.0, 0.0)
        self._neighbours = {}

    @property
    def scene(self):
        return self._partition.scene

    @property
    def pieces(self):
        """The pieces made so far (piece ids are in the order faces were opened)."""
        return self._partition.pieces

    @property
    def face_edge_count(self):
        return self._scene_totals()[0]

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
            elif not self._open(node, gx, gy):
                return node

    def _coef(self, line):
        a, b, c = self._partition.lines.abc[line].tolist()
        return float(a), float(b), float(c)

    def _open(self, node, gx, gy):
        """Work on a leaf that is not finished, toward a point; False if it is finished."""
        partition = self._partition
        if node in partition.raw:
            partition.open(node)
            self._bound_finished(node)
        elif node in partition.pending:
            self._split_toward(node, gx, gy)
        else:
            return False
        return True

    def _waiting(self, node):
        return node in self._partition.pending or node in self._partition.raw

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
            elif not self._waiting(n):
                done.append(n)
        bound_cell_lines(partition.lines, splits, np.array(done, dtype=np.int64))

    def _line_toward(self, seg, u0, u1, gx, gy):
        partition = self._partition
        rng = self._partition._rng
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
        _, x, y, edge_line = self._partition.splits.polygons(np.array([cell]))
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
            norm = math.hypot(a, b)
            t_start, t_end = sorted(((ys[k] * a - xs[k] * b) / norm,
                                     (ys[j] * a - xs[j] * b) / norm))
            other = -1 if ln in self._partition.root_lines else UNRESOLVED
            side = 1 if along > 0 else -1
            cuts = self._face_edge_ends(ln, t_start, t_end)
            for t0, t1 in zip(cuts, cuts[1:]):
                crossings[line_index[ln]].append((t0, t1, (ln, t0, t1, side), other))
            edges.append((ln, cuts[0], cuts[1], side))
        return sided_record(cell, line_index, lines, run, crossings, xs, ys, edges)

    def _face_edge_ends(self, line, t_start, t_end):
        """t_start, the ends of face edges on ``line`` strictly between, and t_end."""
        on_line = self._partition.edges_on(line)
        inner = []
        if on_line is not None:
            ends = np.concatenate(on_line[:2])
            inner = np.unique(ends[(ends > t_start + MERGE) & (ends < t_end - MERGE)]).tolist()
        return [t_start, *inner, t_end]

    def resolve(self, edge, qx, qy):
        """The finished cell across ``edge`` (a key of a record) at the point q on it."""
        line, _, _, side = edge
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
                    ax, ay, bx, by = self._points_on(edge[0], t0, t1)
                    found += [(edge, cell) for cell, _ in
                              self._across(edge[0], ax, ay, bx, by, edge[3], near)]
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
        splits = partition.splits
        found = []
        stack = [(0, ax, ay, bx, by)]
        while stack:
            node, ax, ay, bx, by = stack.pop()
            while True:
                ln = int(splits.line.data[node])
                if ln < 0:
                    if near is not None and self._waiting(node) and \
                            not near(self.outline(node)):
                        break
                    if self._open(node, (ax + bx) / 2, (ay + by) / 2):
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

    def outline(self, cell):
        """The cell's polygon (.xs, .ys), without finding its neighbours."""
        rec = self._records.get(cell)
        if rec is not None:
            return rec
        _, x, y, _ = self._partition.splits.polygons(np.array([cell]))
        return SimpleNamespace(xs=x.tolist(), ys=y.tolist())

    def _edge_piece_ids(self, edge):
        """The pieces a cell edge refers to, found among the face edges on its line, with
        the rules of ``halfedge.face_edge_refs``: flat pieces covering its middle an odd
        number of times, vertical pieces overlapping it at all."""
        line, t0, t1, _ = edge
        on_line = self._partition.edges_on(line)
        if on_line is None:
            return []
        lo, hi, piece, vertical = on_line
        mid = (t0 + t1) / 2
        ids, count = np.unique(piece[~vertical & (lo <= mid) & (hi > mid)], return_counts=True)
        walls = np.unique(piece[vertical & (hi > t0) & (lo < t1)])
        return ids[count % 2 == 1].tolist() + walls.tolist()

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
        """Bounding boxes of the flat pieces made so far (lo, hi, piece ids)."""
        if self._flat_boxes is None or self._flat_boxes[3] != len(self.pieces):
            pieces = self.pieces
            flat = np.flatnonzero(~pieces.vertical)
            if len(flat):
                lo = np.minimum.reduceat(pieces.snapped, pieces.starts[:-1])[flat]
                hi = np.maximum.reduceat(pieces.snapped, pieces.starts[:-1])[flat]
            else:
                lo = hi = np.zeros((0, 2))
            self._flat_boxes = (lo, hi, flat, len(pieces))
        return self._flat_boxes[:3]

    # ----- building ahead, finishing, editing -----------------------------------------------
    def build_ahead(self, seconds):
        """Split waiting leaves, nearest to where the walker last was first, for about
        ``seconds`` (call it when a frame has time to spare). True once nothing waits."""
        deadline = time.perf_counter() + seconds
        partition = self._partition
        while (partition.pending or partition.raw) and time.perf_counter() < deadline:
            node = self._nearest_waiting()
            if node in partition.raw:
                self._open(node, *self._focus)
                continue
            seg, u0, u1 = partition.pending[node]
            if len(seg) > BIG_LEAF:
                partition.pending.pop(node)
                here = np.full(len(seg), node, dtype=np.int64)
                nodes, chosen = partition.choose_full(seg, u0, u1, here)
                self._split(node, seg, u0, u1, chosen)
            else:
                partition.descend(*partition.take([node]), choose=partition.choose_full)
                self._bound_finished(node)
        return not (partition.pending or partition.raw)

    def _nearest_waiting(self):
        nodes = np.array(self._partition.waiting_nodes(), dtype=np.int64)
        counts, x, y, _ = self._partition.splits.polygons(nodes)
        owner = np.repeat(np.arange(len(nodes)), counts)
        cx = np.bincount(owner, weights=x) / counts
        cy = np.bincount(owner, weights=y) / counts
        fx, fy = self._focus
        return int(nodes[np.argmin((cx - fx) ** 2 + (cy - fy) ** 2)])

    def completed(self):
        """The full structure of the same scene (for saving, say)."""
        return build(self.scene, self.avatar)

    def add_object(self, object_id, vertices, polygons):
        """Add an object's faces. Nothing is built up front here, so the structure starts
        again on the edited scene, as lazily as at first."""
        self._restart(self.scene.with_object(object_id, vertices, polygons))

    def remove_object(self, object_id):
        """Remove an object's faces (later faces move up); starts again lazily."""
        self._restart(self.scene.without_object(object_id))

    def _restart(self, scene):
        version = self.version
        self.__init__(scene, self.avatar)
        self.version = version + 1

    # ----- reports -----------------------------------------------------------------------
    def stats(self):
        partition = self._partition
        splits = partition.splits
        topology, _ = Topology.from_cells(partition.lines.abc, *splits.polygons(splits.leaves()))
        return self._stats(topology.cell_count, len(topology.edge_line),
                           len(topology.vertex_xy), self._inserted_count())

    def _scene_totals(self):
        """(face edges, distinct face-edge lines) of the whole scene, counted once."""
        if self._totals is None:
            edges = face_edges(scene_pieces(self.scene, self.grid, self.avatar.min_walkable_nz))
            self._totals = (len(edges), len(edges.unique_lines))
        return self._totals

    def _inserted_count(self):
        """Face edges seen so far that no waiting piece overlaps, of faces no leaf holds
        raw."""
        partition = self._partition
        edges = SimpleNamespace(**{name: g.data for name, g in vars(partition.edges).items()})
        raw = np.zeros(self.scene.face_count, dtype=bool)
        for faces in partition.raw.values():
            raw[faces] = True
        settled = ~raw[self.pieces.face[edges.piece]]
        seg, u0, u1, _ = partition.waiting()
        if not len(seg):
            return int(settled.sum())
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
        return int((settled & ~overlapped).sum())

    @property
    def nbytes(self):
        splits = self._partition.splits
        stores = (splits.line, splits.positive, splits.negative, splits.bound, splits.start,
                  splits.count, splits.x, splits.y, splits.edge_line)
        partition = self._partition
        waiting = sum(a.nbytes for v in partition.pending.values() for a in v) + \
            sum(faces.nbytes for faces in partition.raw.values())
        seen = sum(g.data.nbytes for g in vars(partition.edges).values())
        return sum(g.data.nbytes for g in stores) + partition.lines.abc.nbytes + waiting + seen

    @property
    def lines_inserted(self):
        """Distinct face-edge lines some split has used, and how many lines there are."""
        splits = self._partition.splits
        used = splits.line.data[(splits.line.data >= 0) & ~splits.bound.data]
        return len(np.unique(used)), self._scene_totals()[1]


def _inside(ring, px, py):
    """Crossing-number test of a point against a ring of (x, y) pairs."""
    inside = False
    x1, y1 = ring[-1]
    for x2, y2 in ring:
        if (y1 > py) != (y2 > py) and px < x1 + (py - y1) * (x2 - x1) / (y2 - y1):
            inside = not inside
        x1, y1 = x2, y2
    return inside
