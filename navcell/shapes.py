"""Facets and pieces as the walker reads them: plain Python floats, made once per facet.

x, y are grid units, heights world units. A ``Facet`` is planar: its height is its plane's,
clamped to the heights it reaches. A ``VerticalFacet`` lies in a vertical plane: its outline
is kept as (s, z) segments along the wall. A ``Piece`` is what the cell structure toggles:
one facet, or a walkable patch of several, whose height at a point is that of the facet
there.
"""

import math

from .pieces import VERTICAL, WALKABLE

LOOKUP_FACETS = 4      # a patch with more facets than this finds them through buckets


class Facet:
    """A planar region: z = z0 + gx (x - x0) + gy (y - y0), clamped to [zmin, zmax];
    ``segments`` its outline (ax, ay, bx, by), ``box`` (x0, y0, x1, y1)."""

    vertical = False

    __slots__ = ("index", "piece", "face", "walkable", "nz", "x0", "y0", "z0", "gx", "gy",
                 "slope", "zmin", "zmax", "segments", "box")

    def height(self, x, y):
        z = self.z0 + self.gx * (x - self.x0) + self.gy * (y - self.y0)
        return self.zmin if z < self.zmin else (self.zmax if z > self.zmax else z)

    def contains(self, x, y):
        return inside(self.segments, x, y)


class VerticalFacet:
    """A region of a vertical plane through (x0, y0) along the unit (ux, uy): ``segments``
    its outline as (sa, za, sb, zb), s in grid units from (x0, y0); s in [smin, smax]."""

    vertical = True
    walkable = False

    __slots__ = ("index", "piece", "face", "x0", "y0", "ux", "uy", "segments", "zmin", "zmax",
                 "smin", "smax", "box")

    def along(self, x, y):
        return (x - self.x0) * self.ux + (y - self.y0) * self.uy

    def across(self, x, y):
        return (y - self.y0) * self.ux - (x - self.x0) * self.uy

    def distance(self, x, y):
        """Horizontal distance from (x, y) to the facet's segment."""
        s = self.along(x, y)
        s = self.smin if s < self.smin else (self.smax if s > self.smax else s)
        return math.hypot(x - self.x0 - self.ux * s, y - self.y0 - self.uy * s)


class Piece:
    """One facet, or a walkable patch of facets (see pieces.py)."""

    __slots__ = ("index", "face", "walkable", "vertical", "facets", "box", "_buckets",
                 "_size")

    def facet_at(self, x, y):
        """The facet over (x, y) (a point of the piece; the nearest facet off it)."""
        facets = self.facets
        if len(facets) == 1:
            return facets[0]
        candidates = facets if len(facets) <= LOOKUP_FACETS else self._near_lookup(x, y)
        # every facet but the last is tested: a point of the piece is in the last if in
        # no other, and the biggest facets come last
        for f in candidates[:-1]:
            x0, y0, x1, y1 = f.box
            if x0 <= x <= x1 and y0 <= y <= y1 and inside(f.segments, x, y):
                return f
        last = candidates[-1]
        if len(candidates) < len(facets):
            x0, y0, x1, y1 = last.box
            if not (x0 <= x <= x1 and y0 <= y <= y1 and inside(last.segments, x, y)):
                return min(facets, key=lambda f: distance_to(f.segments, x, y))
        return last

    def height(self, x, y):
        return self.facet_at(x, y).height(x, y)

    def _near_lookup(self, x, y):
        if self._buckets is None:
            self._buckets, self._size = _bucket_facets(self.facets, self.box)
        x0, y0, _, _ = self.box
        size = self._size
        found = self._buckets.get((int((x - x0) // size), int((y - y0) // size)))
        return found if found else self.facets

    def facets_along(self, ax, ay, bx, by):
        """The facets whose boxes meet the box of the segment a-b, in lookup order."""
        lo_x, hi_x = min(ax, bx), max(ax, bx)
        lo_y, hi_y = min(ay, by), max(ay, by)
        return [f for f in self.facets if f.box[0] <= hi_x and f.box[2] >= lo_x and
                f.box[1] <= hi_y and f.box[3] >= lo_y]


def _bucket_facets(facets, box):
    """{(i, j): facets whose boxes meet bucket (i, j)}, about a facet a bucket, each list
    ordered by outline length so that the biggest facet comes last."""
    x0, y0, x1, y1 = box
    size = max(math.sqrt(max((x1 - x0) * (y1 - y0), 1.0) / len(facets)) * 2.0, 1.0)
    buckets = {}
    for f in facets:
        fx0, fy0, fx1, fy1 = f.box
        for i in range(int((fx0 - x0) // size), int((fx1 - x0) // size) + 1):
            for j in range(int((fy0 - y0) // size), int((fy1 - y0) // size) + 1):
                buckets.setdefault((i, j), []).append(f)
    for key, found in buckets.items():
        buckets[key] = tuple(sorted(found, key=lambda f: len(f.segments)))
    return buckets, size


# ----- making the records -------------------------------------------------------------------
def make_piece(pieces, i, facet):
    """The record of piece i; ``facet(f)`` gives facet f's record."""
    p = Piece()
    p.index = i
    p.face = int(pieces.face[pieces.face_start[pieces.piece_start[i]]])
    kind = int(pieces.kind[pieces.piece_start[i]])
    p.walkable, p.vertical = kind == WALKABLE, kind == VERTICAL
    # small facets first: facet_at tests all but the last
    p.facets = tuple(sorted((facet(f) for f in pieces.facets_of(i)),
                            key=lambda f: len(f.segments)))
    boxes = [f.box for f in p.facets]
    p.box = (min(b[0] for b in boxes), min(b[1] for b in boxes), max(b[2] for b in boxes),
             max(b[3] for b in boxes))
    p._buckets = p._size = None
    return p


def make_facet(pieces, f, piece):
    """The record of facet f (of piece ``piece``)."""
    ends = pieces.facet_edges(f)
    face = int(pieces.face[pieces.face_start[f]])
    if pieces.kind[f] == VERTICAL:
        return _vertical(f, piece, face, pieces.vertex_xy[ends], pieces.vertex_z[ends])
    return _flat(f, piece, face, pieces.kind[f] == WALKABLE, pieces.plane[f],
                 pieces.vertex_snapped[ends], pieces.grid)


def _flat(index, piece, face, walkable, plane, snapped, grid):
    """``snapped``: (E, 2, 2) outline segment ends in whole grid units."""
    f = Facet()
    f.index, f.piece, f.face, f.walkable = index, piece, face, bool(walkable)
    (nx, ny, nz), d = (float(v) for v in plane[:3]), float(plane[3])
    corners = snapped.reshape(-1, 2)
    lo, hi = corners.min(axis=0), corners.max(axis=0)
    f.x0, f.y0 = float((lo[0] + hi[0]) / 2), float((lo[1] + hi[1]) / 2)
    scale = grid.scale
    f.gx, f.gy = -nx / nz / scale, -ny / nz / scale
    f.slope = math.hypot(f.gx, f.gy)            # world height per grid unit, steepest way
    f.nz = abs(nz)
    wx, wy = grid.to_world(f.x0, f.y0)           # the plane n . p = d, at the box centre
    f.z0 = (d - nx * wx - ny * wy) / nz
    z = f.z0 + f.gx * (corners[:, 0] - f.x0) + f.gy * (corners[:, 1] - f.y0)
    f.zmin, f.zmax = float(z.min()), float(z.max())
    f.segments = tuple(tuple(row) for row in snapped.reshape(-1, 4).tolist())
    f.box = (float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1]))
    return f


def _vertical(index, piece, face, xy, z):
    """``xy`` (E, 2, 2) and ``z`` (E, 2): outline segment ends, unsnapped."""
    import numpy as np

    f = VerticalFacet()
    f.index, f.piece, f.face = index, piece, face
    corners = xy.reshape(-1, 2)
    far = int(np.argmax(((corners - corners[0]) ** 2).sum(axis=1)))
    d = corners[far] - corners[0]
    length = math.hypot(*d)
    ux, uy = (d / length) if length > 0 else (1.0, 0.0)
    s = ((corners - corners[0]) @ np.array([ux, uy])).reshape(-1, 2)
    f.x0, f.y0 = float(corners[0, 0]), float(corners[0, 1])
    f.ux, f.uy = float(ux), float(uy)
    f.segments = tuple((sa, za, sb, zb) for (sa, sb), (za, zb) in zip(s.tolist(), z.tolist()))
    f.zmin, f.zmax = float(z.min()), float(z.max())
    f.smin, f.smax = float(s.min()), float(s.max())
    ends = [(f.x0 + f.ux * v, f.y0 + f.uy * v) for v in (f.smin, f.smax)]
    f.box = (min(e[0] for e in ends), min(e[1] for e in ends), max(e[0] for e in ends),
             max(e[1] for e in ends))
    return f


# ----- plane geometry on outlines (segments (ax, ay, bx, by)) -------------------------------
def inside(segments, x, y):
    """Even-odd test of a point against an outline of segments."""
    result = False
    for ax, ay, bx, by in segments:
        if (ay > y) != (by > y):
            # the same crossing whichever way the segment runs
            if ay > by:
                ax, ay, bx, by = bx, by, ax, ay
            if x < ax + (y - ay) * (bx - ax) / (by - ay):
                result = not result
    return result


def crossings(segments, ax, ay, bx, by):
    """How many outline segments the segment a-b crosses (ends excluded)."""
    count = 0
    dx, dy = bx - ax, by - ay
    for sx, sy, ex, ey in segments:
        fx, fy = ex - sx, ey - sy
        den = dx * fy - dy * fx
        if den == 0:
            continue
        t = ((sx - ax) * fy - (sy - ay) * fx) / den
        u = ((sx - ax) * dy - (sy - ay) * dx) / den
        if 0 < t < 1 and 0 <= u < 1:
            count += 1
    return count


def point_segment(qx, qy, ax, ay, bx, by):
    """(distance, nearest x, nearest y) from q to the segment a-b."""
    ex, ey = bx - ax, by - ay
    aa = ex * ex + ey * ey
    u = 0.0 if aa == 0 else min(max(((qx - ax) * ex + (qy - ay) * ey) / aa, 0.0), 1.0)
    cx, cy = ax + u * ex, ay + u * ey
    return math.hypot(qx - cx, qy - cy), cx, cy


def distance_to(segments, x, y):
    """Distance from a point to an outline (0 inside is not implied: see ``inside``)."""
    return min(point_segment(x, y, *s)[0] for s in segments) if segments else math.inf
