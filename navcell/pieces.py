"""Pieces: the scene's faces as the cell structure sees them.

Two merges, so that a triangulated floor, wall or terrain adds no lines inside it:

1. Faces that share an edge and lie in one plane become one *facet*: a planar region
   (holes and non-convex outlines included) whose outline is all that is left of their
   edges. Two faces join when they share an edge (vertices welded by snapped position),
   lie on opposite sides of it, and every vertex of each lies within ``MERGE_TOLERANCE``
   of the other's plane; a facet takes the plane of its largest face and keeps every
   vertex of every face within ``MERGE_TOLERANCE`` of it (a gently curved surface whose
   faces drift further is split again). So heights change by at most MERGE_TOLERANCE,
   inside RULES.md's 0.001. A non-planar polygon is fanned into triangles first.
2. Walkable facets that share an outline edge, lying on either side of it seen from
   above, become one walkable *piece*: a patch of surface (a floor at slightly different
   slopes, a warped board, a ramp, a terrain). Its height at a point is the height of its
   facet there, so nothing is approximated. A patch that would overlap itself seen from
   above (a helical ramp) is split back into its facets.

Every facet is of one kind, and so is every piece:

- *walkable* (``|n_z| >= cos(max_slope)``): the piece's outline goes into the BSP, and
  crossing it toggles the piece in the candidate set (§3.3). Except for a *loose* one,
  whose box is under LOOSE_SIZE along x and y (a post's top, a tread, a sill, a shelf):
  its outline would cut every cell of the storeys above and below it, for a few square
  decimetres of floor, so it stays out of the BSP and the walker finds it in the index,
  like a steep piece, and tests it where the move crosses its outline as at a cell edge;
- *vertical* (``|n_z|`` under VERTICAL_NZ, or no area once snapped): it projects to a
  segment, which the walker finds in the index and tests where it crosses the segment; it
  stays out of the BSP, where its segment's line would cut every cell it passes. A face
  that near vertical leans by 10 micrometres a metre at most: as a plane, its projection
  is a sliver the point crosses in a hair (a window frame's triangle: 0.13 micrometres),
  and it is a wall all the same, judged as one where the floor changes at it (a parapet
  rising from a floor's edge stops the point, a slab's side under it does not);
- *steep* (everything else: walls a few degrees off vertical, roofs, the sides of sloped
  things): it never carries the body, so it does not go into the BSP, where its thin
  projection would cut slivers into every cell around it; the walker finds steep
  pieces near it in an index instead and tests them exactly as it tests the candidates.
"""

import numpy as np

from .geometry import lex_order, ranks, row_dot, unique_rows

MERGE_TOLERANCE = 5e-4   # scene units: how far off its facet's plane a merged vertex may be
VERTICAL_NZ = 1e-5       # |n_z| below this (unit normal) is a vertical face (a wall)
MERGE_ROUNDS = 8         # times a facet that drifted off its plane is split again
# scene units: a walkable piece whose box is smaller along x and y is loose (not in the
# BSP); on the real buildings the small pieces cut half their cells: the recast4j house
# 3.8 -> 1.4 cells per face, the IFC duplex 0.27 -> 0.22
LOOSE_SIZE = 1.5
WALKABLE, STEEP, VERTICAL = 0, 1, 2


class Pieces:
    """The facets and pieces of one scene, as flat arrays.

    Facets are numbered piece by piece: piece i is facets ``piece_start[i]`` to
    ``piece_start[i + 1]``. Per facet: its scene faces (CSR ``face_start``, ``face``; the
    largest first), its outline as segments between scene vertices (CSR ``edge_start``,
    ``edge`` of shape (E, 2)), its plane (``plane``: unit normal and offset, n . p = d, in
    world units) and its kind (``kind``: WALKABLE, STEEP or VERTICAL). Per piece:
    ``loose``, a walkable piece the cells leave out (default: those under LOOSE_SIZE).
    """

    def __init__(self, piece_start, face_start, face, edge_start, edge, plane, kind, vertices,
                 grid, loose=None):
        self.piece_start = piece_start
        self.face_start = face_start
        self.face = face
        self.edge_start = edge_start
        self.edge = edge
        self.plane = plane
        self.kind = kind
        self.grid = grid
        gx, gy = grid.to_grid(vertices[:, 0], vertices[:, 1])
        self.vertex_xy = np.column_stack([gx, gy])     # every scene vertex, grid units
        self.vertex_snapped = np.rint(self.vertex_xy)
        self.vertex_z = vertices[:, 2]
        self._welded = None
        self.loose = self._small_walkable() if loose is None else np.asarray(loose, bool)

    def __len__(self):
        return len(self.piece_start) - 1

    @property
    def facet_count(self):
        return len(self.kind)

    @property
    def piece_kind(self):
        return self.kind[self.piece_start[:-1]]

    @property
    def walkable(self):
        return self.piece_kind == WALKABLE

    @property
    def in_cells(self):
        """The walkable pieces whose outlines are in the cells."""
        return self.walkable & ~self.loose

    @property
    def vertical(self):
        return self.piece_kind == VERTICAL

    @property
    def steep(self):
        return self.piece_kind == STEEP

    @property
    def boxed(self):
        """Per facet: is it found in the index by its box (steep, or loose)?"""
        return (self.kind == STEEP) | self.loose[self.facet_piece()]

    def _small_walkable(self):
        if len(self) == 0:
            return np.zeros(0, bool)
        lo, hi = self.bounds()
        return self.walkable & ((hi - lo).max(axis=1) < LOOSE_SIZE * self.grid.scale)

    def facet_piece(self):
        """The piece of every facet."""
        return np.repeat(np.arange(len(self)), np.diff(self.piece_start))

    def facets_of(self, i):
        return range(int(self.piece_start[i]), int(self.piece_start[i + 1]))

    def faces_of(self, i):
        """The scene faces of piece i, its largest facet's largest face first."""
        lo, hi = self.face_start[self.piece_start[i]], self.face_start[self.piece_start[i + 1]]
        return self.face[lo:hi]

    @property
    def first_face(self):
        """The face each piece is named by."""
        return self.face[self.face_start[self.piece_start[:-1]]]

    def facet_edges(self, f):
        """(a, b) scene vertex indices of facet f's outline segments."""
        return self.edge[self.edge_start[f]:self.edge_start[f + 1]]

    def edge_facet(self):
        """The facet of every outline segment."""
        return np.repeat(np.arange(self.facet_count), np.diff(self.edge_start))

    def vertical_extremes(self, facets):
        """(lo, hi): per vertical facet, the scene vertices of its outline furthest apart
        along it, in the order of its direction (from its first corner to the furthest)."""
        counts = 2 * np.diff(self.edge_start)[facets]
        corner = self.edge[_csr_rows(self.edge_start, facets)].ravel()
        owner = np.repeat(np.arange(len(facets)), counts)
        xy = self.vertex_xy[corner]
        first = xy[np.cumsum(counts) - counts]
        rel = xy - first[owner]
        far = first_least(-row_dot(rel, rel), owner, len(facets))
        s = row_dot(rel, (xy[far] - first)[owner])
        return (corner[first_least(s, owner, len(facets))],
                corner[first_least(-s, owner, len(facets))])

    def facet_boxes(self, facets):
        """(lo, hi): each facet's x, y box in grid units (unsnapped)."""
        rows = _csr_rows(self.edge_start, facets)
        xy = self.vertex_xy[self.edge[rows]]                  # (E, 2 ends, 2)
        starts = np.cumsum(np.diff(self.edge_start)[facets]) - np.diff(self.edge_start)[facets]
        return (np.minimum.reduceat(xy.min(axis=1), starts, axis=0),
                np.maximum.reduceat(xy.max(axis=1), starts, axis=0))

    def outline(self, ids=None):
        """(piece, a, b) of the outline segments of pieces ``ids`` (default all): a
        walkable piece's facets share the edges between them, which cancel."""
        ids = np.arange(len(self)) if ids is None else np.asarray(ids, dtype=np.int64)
        facets = _csr_rows(self.piece_start, ids)
        rows = _csr_rows(self.edge_start, facets)
        piece = np.repeat(ids, np.diff(self.piece_start)[ids])
        piece = np.repeat(piece, np.diff(self.edge_start)[facets])
        a, b = self.edge[rows, 0], self.edge[rows, 1]
        keys, inverse = self._edge_keys(rows, piece)
        odd = np.bincount(inverse, minlength=len(keys)) % 2 == 1
        first = np.zeros(len(keys), dtype=np.int64)
        first[inverse[::-1]] = np.arange(len(rows))[::-1]
        keep = first[odd]
        return piece[keep], a[keep], b[keep]

    def inner_edges(self):
        """Per outline segment of every facet (rows of ``edge``): is it an edge between
        facets of its piece, which the piece's outline leaves out?"""
        piece = np.repeat(self.facet_piece(), np.diff(self.edge_start))
        keys, inverse = self._edge_keys(np.arange(len(self.edge)), piece)
        return np.bincount(inverse, minlength=len(keys))[inverse] % 2 == 0

    def _edge_keys(self, rows, piece):
        """Unique (piece, welded end, welded end) of edge ``rows``, and each row's key."""
        welded = self.welded()
        a, b = welded[self.edge[rows, 0]], welded[self.edge[rows, 1]]
        return unique_rows(np.column_stack([piece, np.minimum(a, b), np.maximum(a, b)]))

    def welded(self):
        """One id per snapped position of the scene's vertices (see ``weld``)."""
        if self._welded is None:
            self._welded = _weld_grid(self.vertex_snapped, self.vertex_z, self.grid)
        return self._welded

    def bounds(self):
        """(lo, hi): each piece's x, y bounding box in grid units (unsnapped)."""
        a, b = self.vertex_xy[self.edge[:, 0]], self.vertex_xy[self.edge[:, 1]]
        lo = np.minimum.reduceat(np.minimum(a, b), self.edge_start[:-1], axis=0)
        hi = np.maximum.reduceat(np.maximum(a, b), self.edge_start[:-1], axis=0)
        starts = self.piece_start[:-1]
        return np.minimum.reduceat(lo, starts, axis=0), np.maximum.reduceat(hi, starts, axis=0)


def _fresh(rows):
    """True for each row of a sorted (N, k) array that differs from the one before."""
    if len(rows) == 0:
        return np.zeros(0, dtype=bool)
    return np.concatenate([[True], (rows[1:] != rows[:-1]).any(axis=1)])


def _offsets(counts):
    return np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)


def first_least(values, group, groups):
    """Per group 0 .. groups - 1, the index (into values) of its smallest value, the first
    of equals; len(values) for a group with none."""
    least = np.full(groups, np.inf)
    np.minimum.at(least, group, values)
    smallest = np.flatnonzero(values == least[group])
    first = np.full(groups, len(values), dtype=np.int64)
    np.minimum.at(first, group[smallest], smallest)
    return first


def _csr_rows(starts, ids):
    counts = starts[ids + 1] - starts[ids]
    return np.repeat(starts[ids], counts) + ranks(counts)


# ----- from a scene to pieces -------------------------------------------------------------
def scene_pieces(scene, grid, min_walkable_nz):
    """The scene's faces merged into facets and pieces, and classified (see the module)."""
    vertices = scene.vertices
    units = _Units(scene, grid)
    label = _merge_coplanar(units, vertices)
    facets = _Facets(units, label, vertices, grid, min_walkable_nz)
    piece = _patches(facets, units)
    return facets.table(piece, vertices, grid)


class _Units:
    """The polygons as planar units (fan triangles of non-planar ones), with their planes
    (oriented up, or +y, +x for vertical ones), welded corners and edges."""

    def __init__(self, scene, grid):
        vertices = scene.vertices
        self.start, self.vertex, self.face = _planar_units(scene.corner_start, scene.corners,
                                                           vertices)
        normal, self.twice_area = _newell(vertices, self.start, self.vertex)
        # faces with no area at all (every vertex on one line, or within rounding of it)
        scale_z = 1.0 + np.abs(vertices[:, 2]).max() if len(vertices) else 1.0
        keep = self.twice_area > 1e-12 * scale_z
        if not keep.all():
            rows = _csr_rows(self.start, np.flatnonzero(keep))
            self.start = _offsets(np.diff(self.start)[keep])
            self.vertex, self.face = self.vertex[rows], self.face[keep]
            normal, self.twice_area = normal[keep], self.twice_area[keep]
        unit = normal / np.where(self.twice_area > 0, self.twice_area, 1.0)[:, None]
        self.flip = (unit[:, 2] < 0) | ((unit[:, 2] == 0) & (
            (unit[:, 1] < 0) | ((unit[:, 1] == 0) & (unit[:, 0] < 0))))
        unit[self.flip] *= -1
        counts = np.diff(self.start)
        self.owner = np.repeat(np.arange(len(counts)), counts)     # unit of each corner
        centre = np.zeros((len(counts), 3))
        if len(self.vertex):
            np.add.at(centre, self.owner, vertices[self.vertex])
        centre /= np.maximum(counts, 1)[:, None]
        # a unit whose corners share one height is level at that height exactly, not at a
        # rounding of it by its normal or its centre (a sill a step over the floor beside
        # it is on the knee, not a hair over)
        level, height = _level(vertices[self.vertex, 2], self.start)
        unit[level] = (0.0, 0.0, 1.0)
        centre[level, 2] = height[level]
        self.normal = unit
        self.offset = row_dot(unit, centre)
        self.welded = weld(vertices, grid)[self.vertex]
        gx, gy = grid.to_grid(vertices[:, 0], vertices[:, 1])
        self.snapped_xy = np.column_stack([np.rint(gx), np.rint(gy)]).astype(np.int64)
        self.snapped_area = _snapped_area(self.snapped_xy, self.start, self.vertex,
                                          self.owner)
        # every edge: its unit, welded ends (low, high) and the side the unit lies on
        nxt = np.arange(len(self.vertex)) + 1
        nxt[self.start[1:] - 1] = self.start[:-1]
        a, b = self.welded, self.welded[nxt]
        side = np.where(a < b, 1, -1) * np.where(self.flip[self.owner], -1, 1)
        real = a != b
        self.edge_unit = self.owner[real]
        self.edge_lo, self.edge_hi = np.minimum(a, b)[real], np.maximum(a, b)[real]
        # +1: the unit lies left of low -> high seen against its (oriented) normal
        self.edge_side = side[real]
        self.edge_ends = np.column_stack([self.vertex, self.vertex[nxt]])[real]

    def __len__(self):
        return len(self.face)


def _planar_units(corner_start, corners, vertices):
    """The polygons as planar units (CSR start, vertices, face): a planar polygon is one
    unit, a non-planar one is fanned into triangles."""
    lengths = np.diff(corner_start)
    starts = corner_start[:-1]
    rings, faces = [], []
    for size in np.unique(lengths).tolist():
        ids = np.flatnonzero(lengths == size)
        idx = corners[starts[ids][:, None] + np.arange(size)]
        if size > 3:
            bent = ~_is_planar(vertices[idx])
            for k in range(1, size - 1):
                rings.append(idx[bent][:, [0, k, k + 1]])
                faces.append(ids[bent])
            idx, ids = idx[~bent], ids[~bent]
        rings.append(idx)
        faces.append(ids)
    counts = np.concatenate([np.full(len(r), r.shape[1]) for r in rings]) if rings else \
        np.zeros(0, np.int64)
    flat = np.concatenate([r.ravel() for r in rings]) if rings else np.zeros(0, np.int64)
    face = np.concatenate(faces) if faces else np.zeros(0, np.int64)
    # in the order of the scene's faces, so pieces are numbered the same on every build
    order = np.argsort(face, kind="stable")
    rows = _csr_rows(_offsets(counts), order)
    return _offsets(counts[order]), flat[rows], face[order]


def _is_planar(ring):
    """True where every vertex lies near enough the ring's Newell plane that its heights
    are the plane's within MERGE_TOLERANCE (``_merge_tolerance``)."""
    nxt = np.roll(ring, -1, axis=1)
    x, y, z = ring[:, :, 0], ring[:, :, 1], ring[:, :, 2]
    x2, y2, z2 = nxt[:, :, 0], nxt[:, :, 1], nxt[:, :, 2]
    normal = np.stack([((y - y2) * (z + z2)).sum(1), ((z - z2) * (x + x2)).sum(1),
                       ((x - x2) * (y + y2)).sum(1)], axis=1)
    length = np.linalg.norm(normal, axis=1)
    unit = normal / np.where(length > 0, length, 1.0)[:, None]
    offsets = ring - ring.mean(axis=1, keepdims=True)
    dist = np.abs((offsets * unit[:, None, :]).sum(axis=2)).max(axis=1)
    return (length == 0) | (dist <= _merge_tolerance(unit))


def _newell(vertices, starts, ring_vertex):
    """Newell normals (world units) of CSR rings, and their lengths (twice the area)."""
    counts = np.diff(starts)
    if len(counts) == 0:
        return np.zeros((0, 3)), np.zeros(0)
    nxt = np.arange(len(ring_vertex)) + 1
    nxt[starts[1:] - 1] = starts[:-1]
    p, q = vertices[ring_vertex], vertices[ring_vertex[nxt]]
    terms = np.stack([(p[:, 1] - q[:, 1]) * (p[:, 2] + q[:, 2]),
                      (p[:, 2] - q[:, 2]) * (p[:, 0] + q[:, 0]),
                      (p[:, 0] - q[:, 0]) * (p[:, 1] + q[:, 1])], axis=1)
    normal = np.add.reduceat(terms, starts[:-1], axis=0)
    return normal, np.linalg.norm(normal, axis=1)


def _level(z, starts):
    """(whether all of a CSR ring's heights ``z`` are one, that height where they are)."""
    if len(z) == 0:
        return np.zeros(len(starts) - 1, bool), np.zeros(len(starts) - 1)
    lowest = np.minimum.reduceat(z, starts[:-1])
    return lowest == np.maximum.reduceat(z, starts[:-1]), lowest


def weld(vertices, grid):
    """One id per position: vertices at the same snapped x, y and height."""
    gx, gy = grid.to_grid(vertices[:, 0], vertices[:, 1])
    return _weld_grid(np.column_stack([np.rint(gx), np.rint(gy)]), vertices[:, 2], grid)


def _weld_grid(snapped, z, grid):
    if len(z) == 0:
        return np.zeros(0, np.int64)
    key = np.column_stack([snapped, np.rint(z * grid.scale)])
    return unique_rows(key.astype(np.int64))[1]


def _snapped_area(snapped_xy, starts, ring_vertex, owner):
    """Twice the signed area of each unit seen from above, snapped, exact in int64."""
    snapped = snapped_xy[ring_vertex]
    nxt = np.arange(len(ring_vertex)) + 1
    nxt[starts[1:] - 1] = starts[:-1]
    cross = snapped[:, 0] * snapped[nxt, 1] - snapped[nxt, 0] * snapped[:, 1]
    area = np.zeros(len(starts) - 1, dtype=np.int64)
    np.add.at(area, owner, cross)
    return area


def _shared_edges(lo, hi, side, owner, allowed):
    """Pairs (a, b) of owners sharing an edge (lo, hi) that exactly two ``allowed`` rows
    carry, on opposite sides of it."""
    rows = np.flatnonzero(allowed)
    order = rows[lex_order(np.column_stack([lo[rows], hi[rows]]))]
    lo_s, hi_s = lo[order], hi[order]
    same = (lo_s[1:] == lo_s[:-1]) & (hi_s[1:] == hi_s[:-1])
    first = np.flatnonzero(same & np.concatenate([[True], ~same[:-1]]) &
                           np.concatenate([~same[1:], [True]]))
    a, b = owner[order[first]], owner[order[first + 1]]
    opposite = (side[order[first]] == -side[order[first + 1]]) & (a != b)
    return a[opposite], b[opposite]


def _merge_coplanar(units, vertices):
    """A facet label per unit: units of one plane joined across shared edges."""
    n = len(units)
    a, b = _shared_edges(units.edge_lo, units.edge_hi, units.edge_side, units.edge_unit,
                         np.ones(len(units.edge_unit), bool))
    tolerance = _merge_tolerance(units.normal)
    close = (_off_plane(units, a, b, vertices) <= tolerance[a]) & \
        (_off_plane(units, b, a, vertices) <= tolerance[b]) & \
        (row_dot(units.normal[a], units.normal[b]) > 0)
    a, b = a[close], b[close]
    final = np.full(n, -1, dtype=np.int64)
    for _ in range(MERGE_ROUNDS):
        label = _components(n, a, b)
        reference = _largest(label, units.twice_area)
        drift = np.zeros(n)
        if len(units.vertex):
            ref = reference[label[units.owner]]
            far = np.abs(row_dot(vertices[units.vertex], units.normal[ref]) - units.offset[ref])
            np.maximum.at(drift, units.owner, far)
        comp_drift = np.zeros(n)
        np.maximum.at(comp_drift, label, drift)
        allowed = tolerance[reference[label]]
        bad = comp_drift[label] > allowed
        settled = ~bad & (final < 0)
        final[settled] = label[settled]
        if not bad.any():
            break
        # split a facet that drifted: the faces near its plane, and the others
        near = drift <= allowed
        keep = bad[a] & bad[b] & (near[a] == near[b]) & (label[a] == label[b])
        a, b = a[keep], b[keep]
    rest = final < 0
    final[rest] = np.arange(n)[rest]          # still drifting: every face on its own
    return final


def _merge_tolerance(normal):
    """Per unit: how far off its plane another unit's corners may lie to merge with it. A
    facet's heights are its plane's (but a vertical one's): off the plane by d, a corner
    is d / |n_z| off in height, so the tolerance shrinks with |n_z| to keep heights within
    MERGE_TOLERANCE."""
    nz = np.abs(normal[:, 2])
    return MERGE_TOLERANCE * np.where(nz < VERTICAL_NZ, 1.0, nz)


def _off_plane(units, a, b, vertices):
    """Per pair, the largest distance of unit b's corners from unit a's plane."""
    counts = units.start[b + 1] - units.start[b]
    rows = np.repeat(units.start[b], counts) + ranks(counts)
    pair = np.repeat(np.arange(len(b)), counts)
    dist = np.abs(row_dot(vertices[units.vertex[rows]], units.normal[a[pair]]) -
                  units.offset[a[pair]])
    out = np.zeros(len(b))
    np.maximum.at(out, pair, dist)
    return out


def _components(n, a, b):
    """Connected components of n nodes joined by the pairs (a, b): the smallest node of
    each, by label propagation with pointer jumping."""
    label = np.arange(n)
    while True:
        la, lb = label[a], label[b]
        low = np.minimum(la, lb)
        new = label.copy()
        np.minimum.at(new, la, low)
        np.minimum.at(new, lb, low)
        while True:
            jumped = new[new]
            if np.array_equal(jumped, new):
                break
            new = jumped
        if np.array_equal(new, label):
            return label
        label = new


def _largest(label, weight):
    """Per component (indexed by its label), its node of largest weight (first on ties)."""
    best = first_least(-weight, label, len(label))
    return np.where(best < len(label), best, -1)


class _Facets:
    """Units merged by label into facets: numbered by their first face, with member
    faces, outline edges (odd in the welded edge count), plane and kind."""

    def __init__(self, units, label, vertices, grid, min_walkable_nz):
        n = len(units)
        self.of_unit, roots, first_face = _numbered(label, units.face)
        self.count = len(roots)
        self.first_face = first_face[roots]
        reference = _largest(label, units.twice_area)[roots]
        self.reference = reference
        self.plane = np.column_stack([units.normal[reference], units.offset[reference]])
        self.twice_area = np.bincount(self.of_unit, weights=units.twice_area,
                                      minlength=self.count)
        # member faces: the reference face first, then the others in scene order
        is_ref = np.zeros(n, bool)
        is_ref[reference] = True
        order = lex_order(np.column_stack([self.of_unit, ~is_ref, units.face]))
        members = np.column_stack([self.of_unit[order], units.face[order]])
        self.members = members[_fresh(members)]
        # outline: the welded edges each facet has an odd number of times
        keys, inverse = unique_rows(np.column_stack([self.of_unit[units.edge_unit],
                                                     units.edge_lo, units.edge_hi]))
        count = np.bincount(inverse, minlength=len(keys))
        first = np.zeros(len(keys), dtype=np.int64)
        first[inverse[::-1]] = np.arange(len(inverse))[::-1]
        odd = np.flatnonzero(count % 2 == 1)
        rows = first[odd]
        self.edge_facet = keys[odd, 0]
        self.edge_lo, self.edge_hi = keys[odd, 1], keys[odd, 2]
        # the side a facet lies on is only known where one of its units has the edge
        self.edge_side = np.where(count[odd] == 1, units.edge_side[rows], 0)
        self.edge_ends = units.edge_ends[rows]
        nz = np.abs(self.plane[:, 2])
        has_area = np.zeros(self.count, bool)
        has_area[self.of_unit[units.snapped_area != 0]] = True
        vertical = (nz < VERTICAL_NZ) | ~has_area
        walkable = ~vertical & (nz >= min_walkable_nz)
        self.kind = np.where(vertical, VERTICAL, np.where(walkable, WALKABLE, STEEP)).astype(
            np.int8)

    def table(self, piece, vertices, grid):
        """The Pieces table with facets grouped by ``piece`` (numbered by first face).
        A facet whose outline cancelled out entirely (its corners welded onto each other)
        has no area to speak of and is left out."""
        empty = np.bincount(self.edge_facet, minlength=self.count) == 0
        if empty.any():
            piece = piece.copy()
            piece[empty] = -1
            kept = np.unique(piece[~empty])
            piece[~empty] = np.searchsorted(kept, piece[~empty])
        order = np.argsort(piece, kind="stable")
        order = order[piece[order] >= 0]
        count = len(order)
        new_id = np.full(self.count, -1, dtype=np.int64)
        new_id[order] = np.arange(count)
        kept = piece[order]
        piece_start = _offsets(np.bincount(kept, minlength=kept.max() + 1 if count else 0))
        members = self.members[new_id[self.members[:, 0]] >= 0]
        members = members[np.argsort(new_id[members[:, 0]], kind="stable")]
        face_start = _offsets(np.bincount(new_id[members[:, 0]], minlength=count))
        edge_order = np.argsort(new_id[self.edge_facet], kind="stable")
        edge_start = _offsets(np.bincount(new_id[self.edge_facet], minlength=count))
        return Pieces(piece_start, face_start, members[:, 1], edge_start,
                      self.edge_ends[edge_order], self.plane[order], self.kind[order],
                      vertices, grid)


def _patches(facets, units):
    """A piece number per facet: walkable facets joined across shared outline edges with
    a facet on each side, seen from above (pieces numbered by first face). A patch that
    would overlap itself seen from above stays split into its facets."""
    n = facets.count
    walkable = facets.kind == WALKABLE
    a, b = _shared_edges(facets.edge_lo, facets.edge_hi, facets.edge_side, facets.edge_facet,
                         walkable[facets.edge_facet] & (facets.edge_side != 0))
    label = _components(n, a, b)
    folded = _overlapping(label, facets, units)
    if folded.any():
        bad = folded[label]
        label = np.where(bad, np.arange(n), label)
    return _numbered(label, facets.first_face)[0]


def _overlapping(label, facets, units):
    """Per label, whether two of its units overlap seen from above (not merely touch).

    Only units of patches of several facets are compared, and only pairs whose boxes
    overlap and who share no corner: neighbours on a surface cannot overlap."""
    folded = np.zeros(len(label), bool)
    group = label[facets.of_unit]
    shared = np.bincount(label, minlength=len(label))[group] > 1
    tri_unit, tri = _fan_triangles(units, np.flatnonzero(shared))
    if len(tri) < 2:
        return folded
    xy = units.snapped_xy[tri]                                # (T, 3, 2) int64
    ta, tb = _box_pairs(group[tri_unit], xy.min(axis=1), xy.max(axis=1))
    ends = units.welded[tri]
    share = (ends[ta][:, :, None] == ends[tb][:, None, :]).any(axis=(1, 2))
    ta, tb = ta[~share], tb[~share]
    hit = _triangles_overlap(xy[ta], xy[tb])
    folded[group[tri_unit[ta[hit]]]] = True
    return folded


def _box_pairs(group, lo, hi):
    """Each pair (a, b) of boxes of one group whose interiors meet, once. Boxes meet in
    buckets the median box's size; the few spanning more than 64 buckets meet every box in
    buckets 64 times that size."""
    size = max(float(np.median((hi - lo).max(axis=1))), 1.0)
    cell_lo = np.floor(lo / size).astype(np.int64)
    cell_hi = np.floor(hi / size).astype(np.int64)
    span = cell_hi - cell_lo + 1
    big = span[:, 0] * span[:, 1] > 64
    pairs = [_bucket_pairs(group, cell_lo, cell_hi, np.flatnonzero(~big), None)]
    if big.any():
        pairs.append(_bucket_pairs(group, cell_lo // 64, cell_hi // 64,
                                   np.arange(len(group)), big))
    a = np.concatenate([p[0] for p in pairs])
    b = np.concatenate([p[1] for p in pairs])
    # columns one by one: numpy reduces along a short axis slowly
    meet = (lo[a, 0] < hi[b, 0]) & (lo[a, 1] < hi[b, 1]) & (lo[b, 0] < hi[a, 0]) & \
        (lo[b, 1] < hi[a, 1])
    return a[meet], b[meet]


def _bucket_pairs(group, cell_lo, cell_hi, members, big):
    """Pairs of ``members`` of one group sharing a bucket (cells ``cell_lo``..``cell_hi``),
    each once: in the first bucket both cover. With ``big`` given, only pairs with a big
    member; else all."""
    span = cell_hi[members] - cell_lo[members] + 1
    count = span[:, 0] * span[:, 1]
    owner = np.repeat(members, count)
    k = ranks(count)
    width = np.repeat(span[:, 0], count)
    cx = cell_lo[owner, 0] + k % width
    cy = cell_lo[owner, 1] + k // width
    order = lex_order(np.column_stack([group[owner], cx, cy]))
    owner, cx, cy = owner[order], cx[order], cy[order]
    fresh = np.concatenate([[True], (cx[1:] != cx[:-1]) | (cy[1:] != cy[:-1]) |
                            (group[owner[1:]] != group[owner[:-1]])])
    starts = np.flatnonzero(fresh)
    counts = np.diff(np.append(starts, len(owner)))
    bucket_start = np.repeat(starts, counts)             # per entry, its bucket's first
    bucket_count = np.repeat(counts, counts)
    if big is None:
        # each entry with the ones after it in its bucket
        at = np.arange(len(owner))
        others = bucket_start + bucket_count - at - 1
        at = np.repeat(at, others)
        partner = at + 1 + ranks(others)
    else:
        # each big entry with every other entry of its bucket; two big ones once
        at = np.flatnonzero(big[owner])
        others = bucket_count[at] - 1
        at = np.repeat(at, others)
        partner = bucket_start[at] + ranks(others)
        partner = np.where(partner >= at, partner + 1, partner)
        keep = ~big[owner[partner]] | (owner[at] < owner[partner])
        at, partner = at[keep], partner[keep]
    ta, tb = owner[at], owner[partner]
    first = (cx[at] == np.maximum(cell_lo[ta, 0], cell_lo[tb, 0])) & \
        (cy[at] == np.maximum(cell_lo[ta, 1], cell_lo[tb, 1]))
    return ta[first], tb[first]


def _fan_triangles(units, ids):
    """(unit, corner indices (T, 3)) of the fan triangles of the units ``ids``."""
    counts = np.diff(units.start)[ids] - 2
    unit = np.repeat(ids, counts)
    k = ranks(counts)
    first = units.start[unit]
    return unit, np.column_stack([units.vertex[first], units.vertex[first + k + 1],
                                  units.vertex[first + k + 2]])


def _triangles_overlap(p, q):
    """Whether triangles p and q (T, 3, 2 integer) share interior points: no edge of
    either separates them (touching along an edge or at a corner is no overlap)."""
    separated = np.zeros(len(p), bool)
    for a, b in ((p, q), (q, p)):
        orient = np.sign(_cross(a[:, 0], a[:, 1], a[:, 2]))
        for k in range(3):
            s, e = a[:, k], a[:, (k + 1) % 3]
            side = np.stack([_cross(s, e, b[:, m]) for m in range(3)], axis=1) * orient[:, None]
            separated |= (side <= 0).all(axis=1)
    degenerate = (_cross(p[:, 0], p[:, 1], p[:, 2]) == 0) | (_cross(q[:, 0], q[:, 1], q[:, 2])
                                                             == 0)
    return ~separated & ~degenerate


def _cross(o, a, b):
    return (a[:, 0] - o[:, 0]) * (b[:, 1] - o[:, 1]) - (a[:, 1] - o[:, 1]) * (b[:, 0] - o[:, 0])


def _numbered(label, face):
    """Groups of members (one label each, a label being a member's index) numbered in the
    order of their first face: (each member's group number, the groups' roots in that
    order, each member's group's first face by root)."""
    n = len(label)
    first = np.full(n, np.iinfo(np.int64).max)
    np.minimum.at(first, label, face)
    roots = np.flatnonzero(label == np.arange(n))
    roots = roots[np.argsort(first[roots], kind="stable")]
    number = np.full(n, -1, dtype=np.int64)
    number[roots] = np.arange(len(roots))
    return number[label], roots, first
