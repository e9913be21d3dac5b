"""Snapping grid, canonical lines, and the scene's faces turned into planar pieces.

Every x, y the structure stores is in *grid units*: world x, y shifted to the scene's
bounding-box corner and scaled so the box spans ``GRID`` units. Face vertices are snapped
to whole grid units, so the lines through face edges have small integer coefficients and
the side of a snapped point against such a line is an exact float computation. That makes
collinearity, coincident walls and T-junctions exact decisions, at any distance from the
origin.
"""

import math

import numpy as np

GRID = 2 ** 24           # at most this many grid units across the scene (at least half)
ROOT_MARGIN = 2 ** 26    # empty border around the scene inside the root cell: 4 scenes wide
ORIGIN_OFFSET = 0.381966   # grid units between the origin and a whole multiple of a unit
VERTICAL_NZ = 1e-9       # |n_z| below this (unit normal) is a vertical face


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


def unique_rows(rows):
    """(distinct rows in lexicographic order, index of each input row among them), for an
    (N, k) integer array; much faster than np.unique(axis=0)."""
    if len(rows) == 0:
        return rows[:0], np.zeros(0, dtype=np.int64)
    order = np.lexsort(rows.T[::-1])
    ordered = rows[order]
    fresh = np.concatenate([[True], (ordered[1:] != ordered[:-1]).any(axis=1)])
    group = np.cumsum(fresh) - 1
    inverse = np.empty(len(rows), dtype=np.int64)
    inverse[order] = group
    return ordered[fresh], inverse


def along(lines, xy):
    """Position of points along their lines, in the direction (-b, a); exact for grid points."""
    return xy[..., 1] * lines[..., 0] - xy[..., 0] * lines[..., 1]


class Pieces:
    """Planar pieces of the scene's faces, in grid units for x, y.

    A planar face is one piece; a non-planar one is fanned into triangles, each a piece
    that keeps the face's index. Pieces are *vertical* (they project to a segment) or
    *flat* (they project to a polygon, whose plane gives a height everywhere over it).
    """

    def __init__(self, face, walkable, vertical, starts, vertex, vertices, grid):
        self.face = face              # (P,) scene face index of each piece
        self.walkable = walkable      # (P,) bool
        self.vertical = vertical      # (P,) bool
        self.starts = starts          # (P + 1,) CSR offsets into vertex
        self.vertex = vertex          # (N,) scene vertex index of each ring corner
        gx, gy = grid.to_grid(vertices[vertex, 0], vertices[vertex, 1])
        self.xy = np.column_stack([gx, gy])   # (N, 2) grid units, unsnapped
        self.z = vertices[vertex, 2]          # (N,) world heights
        self.snapped = np.rint(self.xy)       # (N, 2) whole grid units

    def __len__(self):
        return len(self.face)

    def joined(self, other, vertices, grid):
        """These pieces, then ``other``'s (both of one scene's ``vertices``)."""
        return Pieces(np.concatenate([self.face, other.face]),
                      np.concatenate([self.walkable, other.walkable]),
                      np.concatenate([self.vertical, other.vertical]),
                      np.concatenate([self.starts, other.starts[1:] + self.starts[-1]]),
                      np.concatenate([self.vertex, other.vertex]), vertices, grid)

    def ring(self, i):
        s, e = self.starts[i], self.starts[i + 1]
        return self.xy[s:e], self.z[s:e], self.snapped[s:e]


def scene_pieces(scene, grid, min_walkable_nz):
    """Split the scene's polygons into planar pieces and classify each one."""
    verts = scene.vertices
    gxy = np.column_stack(grid.to_grid(verts[:, 0], verts[:, 1]))
    snapped = np.rint(gxy)
    gverts = np.column_stack([gxy, verts[:, 2]])
    rings, faces = _planar_rings(scene.corner_start, scene.corners, gverts)
    groups = []
    for idx, face in zip(rings, faces):
        normal = _newell(gverts[idx], grid.scale)
        length = np.linalg.norm(normal, axis=1)
        keep = length > 1e-12 * (1.0 + np.abs(gverts[idx][:, :, 2]).max(axis=1))
        idx, face, normal, length = idx[keep], face[keep], normal[keep], length[keep]
        nz = np.abs(normal[:, 2]) / length
        area2 = _snapped_area2(snapped[idx])
        vertical = (nz < VERTICAL_NZ) | (area2 == 0)
        walkable = ~vertical & (nz >= min_walkable_nz)
        groups.append((idx, face, walkable, vertical))
    return _gather(groups, verts, grid)


def _planar_rings(corner_start, flat, gverts):
    """Group polygons (CSR) by vertex count; fan non-planar ones into triangles."""
    lengths = np.diff(corner_start)
    starts = corner_start[:-1]
    tris, tri_faces = [], []
    rings, faces = [], []
    for size in np.unique(lengths).tolist():
        ids = np.flatnonzero(lengths == size)
        idx = flat[starts[ids][:, None] + np.arange(size)]
        if size > 3:
            flat_ring = _is_planar(gverts[idx])
            bent = ~flat_ring
            if bent.any():
                for k in range(1, size - 1):
                    tris.append(idx[bent][:, [0, k, k + 1]])
                    tri_faces.append(ids[bent])
            idx, ids = idx[flat_ring], ids[flat_ring]
        rings.append(idx)
        faces.append(ids)
    if tris:
        rings.append(np.concatenate(tris))
        faces.append(np.concatenate(tri_faces))
    return rings, faces


def _newell(ring, scale):
    """Newell normals of (F, n, 3) rings with x, y in grid units, returned in world units."""
    world = ring.copy()
    world[:, :, :2] /= scale
    nxt = np.roll(world, -1, axis=1)
    x, y, z = world[:, :, 0], world[:, :, 1], world[:, :, 2]
    x2, y2, z2 = nxt[:, :, 0], nxt[:, :, 1], nxt[:, :, 2]
    return np.stack([((y - y2) * (z + z2)).sum(1),
                     ((z - z2) * (x + x2)).sum(1),
                     ((x - x2) * (y + y2)).sum(1)], axis=1)


def _is_planar(ring):
    """True where every vertex lies within a small tolerance of the ring's best plane."""
    world_normal = _newell(ring, 1.0)
    length = np.linalg.norm(world_normal, axis=1)
    unit = world_normal / np.where(length > 0, length, 1.0)[:, None]
    centre = ring.mean(axis=1, keepdims=True)
    offsets = ring - centre
    size = np.abs(offsets).max(axis=(1, 2))
    dist = np.abs((offsets * unit[:, None, :]).sum(axis=2)).max(axis=1)
    return (length == 0) | (dist <= 1e-6 * (size + 1.0))


def _snapped_area2(rings):
    """Twice the signed area of snapped rings, exact in int64."""
    r = rings.astype(np.int64)
    nxt = np.roll(r, -1, axis=1)
    return (r[:, :, 0] * nxt[:, :, 1] - nxt[:, :, 0] * r[:, :, 1]).sum(axis=1)


def _gather(groups, vertices, grid):
    """One Pieces table of the groups, in the order of the scene's faces."""
    if not groups:
        groups = [(np.zeros((0, 3), np.int64), np.zeros(0, np.int64), np.zeros(0, bool),
                   np.zeros(0, bool))]
    face = np.concatenate([g[1] for g in groups])
    order = np.argsort(face, kind="stable")
    counts = np.concatenate([np.full(len(g[0]), g[0].shape[1]) for g in groups])
    flat = np.concatenate([g[0].ravel() for g in groups])
    old_starts = np.cumsum(counts) - counts
    counts = counts[order]
    rows = np.repeat(old_starts[order], counts) + ranks(counts)
    starts = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
    walkable = np.concatenate([g[2] for g in groups])[order]
    vertical = np.concatenate([g[3] for g in groups])[order]
    return Pieces(face[order], walkable, vertical, starts, flat[rows], vertices, grid)
