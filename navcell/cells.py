"""``CellStructure``: the built subdivision plus what the walker reads from it.

Arrays (numpy) are the stored form. The walker reads cells through small per-cell
records of plain Python floats, made the first time a cell is entered and kept, so the
per-frame path never touches numpy scalars.
"""

import gc
import math
import time
from fractions import Fraction
from typing import NamedTuple

import numpy as np

from .bsp import Partition
from .geometry import ROOT_MARGIN, float_array, int_array
from .halfedge import Topology, face_edge_refs
from .nearby import NearIndex
from .pieces import VERTICAL, WALKABLE
from .shapes import FacetTable, distance_to, face_view, inside, make_piece
from .traverse import crossing, faces_over

INDEX_BUCKET = 0.25   # scene units: the NearIndex buckets are at least this big
FEW_FACES = 16        # a facet's faces face_views looks through in plain Python


class CellRecord:
    """One cell as the walker needs it.

    ``lines``: (a, b, c, inside_positive) per distinct boundary line; ``crossings``:
    per line index, the half-edges on it as (t0, t1, edge, neighbour cell) with t along
    the unit direction (-b, a) / |(a, b)|.
    """

    __slots__ = ("cell", "lines", "crossings", "xs", "ys", "edges")

    def __init__(self, cell, lines, crossings, xs, ys, edges):
        self.cell = cell
        self.lines = lines
        self.crossings = crossings
        self.xs = xs            # vertices, CCW, grid units
        self.ys = ys
        self.edges = edges      # edge of the half-edge leaving each vertex


class Location(NamedTuple):
    """Where a point lies in the subdivision (CGAL's locate): ``kind`` is "vertex", "edge"
    or "cell"; ``cell`` holds the point (for a point on an edge, the cell on the negative
    side of its line, as the tree puts it); ``edge`` is the edge it lies on, for a vertex
    the one leaving it in ``cell``; ``corner`` the vertex's place among the cell's corners
    (its record's ``xs``, ``ys``)."""

    kind: str
    cell: int
    edge: int | None
    corner: int | None


def _between(px, py, ax, ay, bx, by):
    """Whether p, on the line through a and b, lies between them (ends included)."""
    return min(ax, bx) <= px <= max(ax, bx) and min(ay, by) <= py <= max(ay, by)


def sided_record(cell, line_index, lines, run, crossings, xs, ys, edges):
    """The CellRecord of a cell's gathered lines, knowing for each line id in
    ``line_index`` the summed direction ``run`` of the cell's edges along it."""
    # a CCW cell lies left of its half-edges: on the negative side of a line whose
    # direction (-b, a) they follow, on the positive side otherwise; where they are too
    # short to tell (vertices merged), the cell's centre says
    cx, cy = sum(xs) / len(xs), sum(ys) / len(ys)
    lines = [(a, b, c, run[ln] < 0 if abs(run[ln]) > 1e-6 * math.hypot(a, b)
              else a * cx + b * cy + c > 0)
             for ln, (a, b, c) in zip(line_index, lines)]
    return CellRecord(cell, tuple(lines), tuple(tuple(c) for c in crossings),
                      tuple(xs), tuple(ys), tuple(edges))


class CellsBase:
    """What the walker reads from a structure, full or incremental: per-cell records,
    pieces and facets, the pieces each edge toggles or carries, and an index of the facets
    near a point. ``version`` changes with every edit of the scene (a walker then stands
    again where it was)."""

    def __init__(self, avatar, grid):
        self.avatar = avatar
        self.grid = grid
        self.version = 0
        self._records = {}
        self._refs_cache = {}
        self._piece_objects = {}
        self._facet_objects = {}
        self._facet_table = None
        self._facet_faces = {}
        self._face_views = {}
        self._fanned_faces = None
        self._collected = False
        self._indexed = {}      # index bucket: its facets out of the cells
        self._out = None
        self._index = None

    def record(self, cell):
        rec = self._records.get(cell)
        if rec is None:
            rec = self._records[cell] = self._make_record(cell)
        return rec

    def neighbours(self, rec, near=None):
        """(edge, cell across it) for every half-edge of a record (``near``: see
        ``IncrementalCells.neighbours``; a full structure has them all already)."""
        return [(edge, other) for entries in rec.crossings for _, _, edge, other in entries]

    def outline(self, cell):
        """The cell's polygon (.xs, .ys); a full structure has it in the record."""
        return self.record(cell)

    def locate(self, gx, gy):
        """Where a grid point lies, as a ``Location``: on a corner of its cell, on an edge,
        or inside the cell (exactly, from the cell's integer lines). An incremental
        structure knows the corners of its finished cells only: a point where a
        neighbour's corner lies on a cell's side is on that side's edge."""
        cell = self.cell_at(gx, gy)
        rec = self.record(cell)
        x, y = Fraction(gx), Fraction(gy)
        lines = [self._line_of(edge) for edge in rec.edges]
        on = [self._on_line(line, x, y) for line in lines]
        count = len(lines)
        for k in range(count):
            if (gx, gy) == (rec.xs[k], rec.ys[k]) or \
                    (on[k] and on[k - 1] and lines[k] != lines[k - 1]):
                return Location("vertex", cell, rec.edges[k], k)
        for k in range(count):
            if on[k] and _between(gx, gy, rec.xs[k], rec.ys[k], rec.xs[(k + 1) % count],
                                  rec.ys[(k + 1) % count]):
                # a side may be several edges (an incremental record's, cut where face
                # edges end): the one the point is on
                edge, _ = crossing(rec, list(dict.fromkeys(lines)).index(lines[k]), gx, gy)
                return Location("edge", cell, edge, None)
        return Location("cell", cell, None, None)

    def _on_line(self, line, x, y):
        a, b, c = self._line_ints(line)
        return a * x + b * y + c == 0

    def edge_toggles(self, edge):
        """The walkable pieces whose outlines cover ``edge``: crossing it toggles them (the
        vertical pieces a file of version 2 also names there are found in the index)."""
        refs = self._refs_cache.get(edge)
        if refs is None:
            vertical = self.pieces.vertical
            refs = self._refs_cache[edge] = frozenset(
                p for p in self._edge_piece_ids(edge) if not vertical[p])
        return refs

    def piece(self, i):
        obj = self._piece_objects.get(i)
        if obj is None:
            obj = self._piece_objects[i] = make_piece(self.pieces, self.facet_table(), i,
                                                      self.facet)
        return obj

    def facet(self, f):
        obj = self._facet_objects.get(f)
        if obj is None:
            obj = self._facet_objects[f] = self.facet_table().record(f)
        return obj

    def facets(self, ids):
        """The facet records of the facet indices ``ids``, as a tuple."""
        try:
            return tuple(map(self._facet_objects.__getitem__, ids))
        except KeyError:
            return tuple(map(self.facet, ids))

    def collect_garbage(self):
        """A full pass of Python's garbage collector, once per structure (its first
        walker): a build leaves it much to look at, and its pass (tens of milliseconds
        with bpy imported) would otherwise fall in a frame of the first walk."""
        if not self._collected:
            gc.collect()
            self._collected = True

    def face_views(self, f, x0, y0, x1, y1):
        """((scene face, its view), ...) of the faces of facet f whose boxes meet the grid
        box: a face's view is the facet's record cut down to that face (rule 6 holds a
        body per face). () for a facet of one face, or with a fanned polygon, whose
        triangles stay together."""
        faces = self._facet_faces.get(f)
        if faces is None:
            faces = self._facet_faces[f] = self._face_boxes(f)
        # a grid unit wider: a walkable face's view is of its corners snapped to the grid
        x0, y0, x1, y1 = x0 - 1.0, y0 - 1.0, x1 + 1.0, y1 + 1.0
        if isinstance(faces, np.ndarray):
            meet = (faces[:, 1] <= x1) & (faces[:, 3] >= x0) & (faces[:, 2] <= y1) & \
                (faces[:, 4] >= y0)
            near = faces[meet, 0].astype(np.int64).tolist()
        else:
            near = [face for face, lx, ly, hx, hy in faces
                    if lx <= x1 and hx >= x0 and ly <= y1 and hy >= y0]
        return tuple((face, self.face_view(f, face)) for face in near)

    def _face_boxes(self, f):
        """The scene faces of facet f with their boxes in grid units, for face_views: a
        tuple of (face, x0, y0, x1, y1) for FEW_FACES or fewer (looked through in plain
        Python), else an array of those rows."""
        pieces = self.pieces
        faces = pieces.face[pieces.face_start[f]:pieces.face_start[f + 1]]
        if len(faces) < 2 or self._fanned()[faces].any():
            return ()
        lo = np.column_stack(self.grid.to_grid(*self.scene.face_lo[faces].T))
        hi = np.column_stack(self.grid.to_grid(*self.scene.face_hi[faces].T))
        rows = np.column_stack([faces, lo, hi])
        if len(faces) > FEW_FACES:
            return rows
        return tuple((int(face), *box) for face, *box in rows.tolist())

    def face_view(self, f, face):
        """The view of scene face ``face`` of facet f (see face_views)."""
        view = self._face_views.get(face)
        if view is None:
            record, pieces = self.facet(f), self.pieces
            corners = pieces.vertex_snapped if record.walkable else pieces.vertex_xy
            ring = self.scene.polygons[face]
            view = self._face_views[face] = face_view(record, face, corners[ring].tolist(),
                                                      pieces.vertex_z[ring].tolist())
        return view

    def _fanned(self):
        """Per scene face: whether its polygon is in the pieces as more than one unit."""
        if self._fanned_faces is None:
            self._fanned_faces = np.bincount(self.pieces.face,
                                             minlength=self.scene.face_count) > 1
        return self._fanned_faces

    def facet_table(self):
        """The FacetTable the facet records are made from (made on first use)."""
        if self._facet_table is None:
            self._facet_table = FacetTable(self.pieces)
        return self._facet_table

    def index(self):
        """The NearIndex of every facet (made on first use)."""
        if self._index is None:
            size = max(2.0 * self.avatar.radius, INDEX_BUCKET) * self.grid.scale
            self._index = NearIndex(self.pieces, size, self.facet_table().heights())
        return self._index

    def indexed_near(self, x0, y0, x1, y1):
        """The facets out of the cells (steep, vertical and loose walkable ones: pieces.py)
        that may meet the box, from the index's buckets round it, in scene-face order:
        what the point tests beside its cell's pieces, however big the cell."""
        size = self.index().size
        i0, i1, j0, j1 = _buckets_round(x0, y0, x1, y1, size)
        return self._indexed_in([(i, j) for i in range(i0, i1 + 1) for j in range(j0, j1 + 1)])

    def indexed_along(self, ax, ay, bx, by):
        """``indexed_near`` for the segment a-b: the buckets round it, not round its box
        (a long move across open ground looks at a strip, not a square)."""
        size = self.index().size
        steps = int(max(abs(bx - ax), abs(by - ay)) / (size / 2)) + 1
        if steps <= 2:          # a short move: its box is as narrow as a strip
            return self.indexed_near(min(ax, bx), min(ay, by), max(ax, bx), max(ay, by))
        keys = set()
        for k in range(steps + 1):
            x, y = ax + (bx - ax) * k / steps, ay + (by - ay) * k / steps
            i0, i1, j0, j1 = _buckets_round(x, y, x, y, size)
            keys.update((i, j) for i in range(i0, i1 + 1) for j in range(j0, j1 + 1))
        return self._indexed_in(keys)

    def _indexed_in(self, keys):
        keys = list(keys)
        if len(keys) == 1:
            return self._indexed_bucket(*keys[0])
        found = {}
        for key in keys:
            for f in self._indexed_bucket(*key):
                found[f.index] = f
        return tuple(sorted(found.values(), key=_face_order))

    def _indexed_bucket(self, i, j):
        found = self._indexed.get((i, j))
        if found is None:
            size = self.index().size
            x, y = (i + 0.5) * size, (j + 0.5) * size
            indexed = self._out_of_cells()
            found = self._indexed[(i, j)] = tuple(sorted(
                (self.facet(f) for f in self.index().facets_in_box(x, y, x, y) if indexed[f]),
                key=_face_order))
        return found

    def _out_of_cells(self):
        if self._out is None:
            self._out = self.pieces.boxed | (self.pieces.kind == VERTICAL)
        return self._out

    def face_at(self, facet, gx, gy):
        """The scene face of ``facet`` over (or nearest) the grid point."""
        faces = self.pieces.face[self.pieces.face_start[facet]:
                                 self.pieces.face_start[facet + 1]]
        if len(faces) == 1:
            return int(faces[0])
        return int(faces[_nearest_polygon(self.scene, faces, self.grid, gx, gy)])

    def surfaces_at(self, x, y):
        """[(face_index, z), ...] of walkable faces over (x, y), z ascending."""
        gx, gy = self.grid.to_grid(float(x), float(y))
        _, over = self.faces_at(gx, gy)
        facets = [self.piece(p).facet_at(gx, gy) for p in over] + \
            [f for f in self.indexed_near(gx, gy, gx, gy) if f.walkable and f.contains(gx, gy)]
        found = {}
        for facet in facets:
            if facet.walkable:
                z = facet.height(gx, gy)
                face = self.face_at(facet.index, gx, gy)
                found.setdefault((face, round(z, 9)), (face, z))
        return sorted(found.values(), key=lambda fz: (fz[1], fz[0]))

    def _stats(self, cells, cell_edges, cell_vertices, inserted):
        pieces = self.pieces
        face_walkable = np.zeros(self.scene.face_count, dtype=bool)
        member_walkable = np.repeat(pieces.kind == WALKABLE, np.diff(pieces.face_start))
        face_walkable[pieces.face[member_walkable]] = True
        return {
            "faces": self.scene.face_count,
            "walkable_faces": int(face_walkable.sum()),
            "steep_faces": int(self.scene.face_count - face_walkable.sum()),
            "cells": int(cells),
            "cell_edges": int(cell_edges),
            "cell_vertices": int(cell_vertices),
            "face_edges": int(self.face_edge_count),
            "face_edges_inserted": int(inserted),
            "build_seconds": float(self.build_seconds),
            "nbytes": int(self.nbytes),
        }

    def _edited(self, fresh):
        """Take over the state of ``fresh``, a structure of the edited scene."""
        version = self.version + 1
        self.__dict__.update(fresh.__dict__)
        self.version = version


def _buckets_round(x0, y0, x1, y1, size):
    """(i0, i1, j0, j1): the index buckets that may hold a facet meeting the box; half a
    bucket wider all round, as a wall's footprint is registered at samples size/2 apart."""
    pad = size / 2
    return (math.floor((x0 - pad) / size), math.floor((x1 + pad) / size),
            math.floor((y0 - pad) / size), math.floor((y1 + pad) / size))


def _face_order(facet):
    """Facets by scene face (then facet): when two stop a move at once, the one reported
    is the same whatever the cells, full or incremental."""
    return (facet.face, facet.index)


def _nearest_polygon(scene, faces, grid, gx, gy):
    """Of the scene's polygons ``faces``, the position of the one containing the grid
    point seen from above, or else the nearest."""
    x, y = grid.to_world(gx, gy)
    best, best_gap = 0, math.inf
    vertices = scene.vertices
    for k, face in enumerate(faces.tolist()):
        ring = vertices[scene.polygons[face], :2].tolist()
        segments = [(*ring[i], *ring[(i + 1) % len(ring)]) for i in range(len(ring))]
        if inside(segments, x, y):
            return k
        gap = distance_to(segments, x, y)
        if gap < best_gap:
            best, best_gap = k, gap
    return best


class CellStructure(CellsBase):
    """The cell structure of a scene for one avatar (see API.md)."""

    def __init__(self, scene, avatar, grid, pieces, lines, tree, topology, refs,
                 face_edge_count, build_seconds):
        super().__init__(avatar, grid)
        self.scene = scene
        self.pieces = pieces
        # the lines a x + b y + c = 0 of all cell edges: |a|, |b| < 2^26 fit int32
        self.line_ab = lines[:, :2].astype(np.int32)
        self.line_c = lines[:, 2].copy()
        self.tree_line, self.tree_children = tree
        self._tree = None
        self.topology = topology
        self.ref_start, self.refs = refs
        self.face_edge_count = face_edge_count
        self.build_seconds = build_seconds
        self._partition = None

    @classmethod
    def built(cls, scene, avatar, progress=None, every_edge=False):
        """The full structure of ``scene``: its BSP refined everywhere (§3.2); with
        ``every_edge``, the paper's (bsp.Partition)."""
        started = time.perf_counter()
        partition = Partition(scene, avatar, every_edge=every_edge)
        partition.refine_all(progress)
        return cls.from_partition(partition, time.perf_counter() - started)

    @classmethod
    def from_partition(cls, partition, build_seconds):
        """The structure of a fully refined ``Partition``: half-edges of its leaves."""
        tree = partition.tree
        lines = partition.lines.abc
        topology, spans = Topology.from_cells(lines, *tree.polygons(tree.leaves()))
        refs = face_edge_refs(topology, spans, partition.edges, partition.pieces)
        cells = cls(partition.scene, partition.avatar, partition.grid, partition.pieces, lines,
                    bsp_arrays(tree), topology, refs, face_edge_count=len(partition.edges),
                    build_seconds=build_seconds)
        cells._partition = partition
        return cells

    # ----- editing (§4.1) ------------------------------------------------------------------
    def add_object(self, object_id, vertices, polygons):
        """Add an object's faces (indices continue after the last face)."""
        partition = self._kept_partition()
        partition.add_object(object_id, vertices, polygons)
        self._refined(partition)

    def remove_object(self, object_id):
        """Remove an object's faces; later faces move up, cells merge where they can."""
        partition = self._kept_partition()
        partition.remove_object(object_id)
        self._refined(partition)

    def _kept_partition(self):
        if self._partition is None:      # loaded from a file: the tree has no polygons
            self._partition = Partition(self.scene, self.avatar, self.grid)
        return self._partition

    def _refined(self, partition):
        started = time.perf_counter()
        partition.refine_all()
        self._edited(CellStructure.from_partition(partition, time.perf_counter() - started))

    # ----- per-cell records for the walker -------------------------------------------
    def _make_record(self, cell):
        topo = self.topology
        start, end = int(topo.cell_start[cell]), int(topo.cell_start[cell + 1])
        line_index = {}
        lines, crossings = [], []
        edges = topo.edge[start:end].tolist()
        twins = topo.twin[start:end].tolist()
        xy = topo.vertex_xy[topo.origin[start:end]]
        xs, ys = xy[:, 0].tolist(), xy[:, 1].tolist()
        count = end - start
        run = {}       # line -> summed direction of this cell's half-edges along it
        for k, (edge, twin) in enumerate(zip(edges, twins)):
            ln = int(topo.edge_line[edge])
            a, b = (float(v) for v in self.line_ab[ln])
            c = float(self.line_c[ln])
            j = (k + 1) % count
            if ln not in line_index:
                line_index[ln] = len(lines)
                lines.append((a, b, c))
                crossings.append([])
            run[ln] = run.get(ln, 0.0) + (xs[j] - xs[k]) * -b + (ys[j] - ys[k]) * a
            norm = math.hypot(a, b)
            t0 = (ys[k] * a - xs[k] * b) / norm
            t1 = (ys[j] * a - xs[j] * b) / norm
            other = self._cell_of(twin) if twin >= 0 else -1
            crossings[line_index[ln]].append((min(t0, t1), max(t0, t1), edge, other))
        return sided_record(cell, line_index, lines, run, crossings, xs, ys, edges)

    def _line_of(self, edge):
        return int(self.topology.edge_line[edge])

    def _line_ints(self, line):
        a, b = self.line_ab[line].tolist()
        return a, b, int(self.line_c[line])

    def _cell_of(self, half_edge):
        return int(np.searchsorted(self.topology.cell_start, half_edge, side="right")) - 1

    def _edge_piece_ids(self, edge):
        return self.refs[self.ref_start[edge]:self.ref_start[edge + 1]].tolist()

    def cell_faces(self):
        """The flat pieces over every cell, by a breadth-first exclusive-or walk from the
        empty margin (§3.3's traversal from outside, done for all cells at once)."""
        faces = [frozenset()] * self.topology.cell_count
        start = self.cell_at(*self.outside_point(0.0))
        seen = {start}
        queue = [start]
        while queue:
            cell = queue.pop()
            for entries in self.record(cell).crossings:
                for _, _, edge, other in entries:
                    if other >= 0 and other not in seen:
                        seen.add(other)
                        faces[other] = faces[cell] ^ self.edge_toggles(edge)
                        queue.append(other)
        return faces

    # ----- point location ---------------------------------------------------------------
    def cell_at(self, gx, gy):
        """The cell holding a point (grid units), by descending the BSP tree."""
        if self._tree is None:      # arrays, which the garbage collector need not look into
            coef = np.column_stack([self.line_ab, self.line_c]).astype(np.float64)
            self._tree = (int_array(self.tree_line), int_array(self.tree_children),
                          float_array(coef))
        line, children, coef = self._tree
        node = 0
        while line[node] >= 0:
            k = 3 * line[node]
            a, b, c = coef[k], coef[k + 1], coef[k + 2]
            # children come in pairs: the positive side first, then the negative
            node = children[node] if a * gx + b * gy + c > 0 else children[node] + 1
        return -2 - line[node]

    def outside_point(self, gy):
        """A point of the root cell's empty margin, level with gy."""
        return -ROOT_MARGIN / 2.0, gy

    def faces_at(self, gx, gy):
        """(cell, flat pieces over it) at a grid point: traversal from outside (§3.3)."""
        return faces_over(self, gx, gy)

    # ----- API ------------------------------------------------------------------------
    def stats(self):
        topo = self.topology
        return self._stats(topo.cell_count, len(topo.edge_line), len(topo.vertex_xy),
                           self.face_edge_count)

    @property
    def nbytes(self):
        arrays = [self.ref_start, self.refs, self.line_ab, self.line_c, self.tree_line,
                  self.tree_children]
        return self.topology.nbytes + sum(a.nbytes for a in arrays)


def bsp_arrays(tree):
    """The BSP tree as arrays: the split line and the first child of each node (the
    second is the next node); a leaf's line entry holds -2 - its cell, so that locating a
    point needs nothing else."""
    line = tree.line.data.copy()
    leaves = np.flatnonzero(line < 0)
    line[leaves] = -2 - np.arange(len(leaves))
    return line.astype(np.int32), tree.positive.data.astype(np.int32)
