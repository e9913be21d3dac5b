"""Facets and pieces as the walker reads them: plain Python floats, made once per facet.

x, y are grid units, heights world units. A ``Facet`` is planar: its height is its plane's,
clamped to the heights it reaches. A ``VerticalFacet`` lies in a vertical plane: its outline
is kept as (s, z) segments along the wall. A ``Piece`` is what the cell structure toggles:
one facet, or a walkable patch of several, whose height at a point is that of the facet
there.
"""

import math
from itertools import compress

import numpy as np

from .geometry import float_array, int_array
from .pieces import STEEP, VERTICAL, WALKABLE, first_least

LOOKUP_FACETS = 4      # a patch with more facets than this finds them through buckets


class Facet:
    """A planar region: z = z0 + gx (x - x0) + gy (y - y0), clamped to [zmin, zmax];
    ``segments`` its outline (ax, ay, bx, by), ``box`` (x0, y0, x1, y1)."""

    vertical = False
    one_face = False        # one scene face of the facet (FacetFace), or the whole facet

    __slots__ = ("index", "piece", "face", "walkable", "loose", "nz", "x0", "y0", "z0", "gx",
                 "gy", "slope", "zmin", "zmax", "segments", "box")

    def height(self, x, y):
        z = self.plane(x, y)
        return self.zmin if z < self.zmin else (self.zmax if z > self.zmax else z)

    def plane(self, x, y):
        """The plane's height, unclamped (off the facet it runs on past its heights)."""
        return self.z0 + self.gx * (x - self.x0) + self.gy * (y - self.y0)

    def contains(self, x, y):
        x0, y0, x1, y1 = self.box       # off its box a point is off the outline
        if x < x0 or x > x1 or y < y0 or y > y1:
            return False
        return inside(self.segments, x, y)


class VerticalFacet:
    """A region of a vertical plane through (x0, y0) along the unit (ux, uy): ``segments``
    its outline as (sa, za, sb, zb), s in grid units from (x0, y0); s in [smin, smax];
    ``above`` the outline seen from above, one segment (ax, ay, bx, by)."""

    vertical = True
    walkable = False
    loose = False
    one_face = False

    __slots__ = ("index", "piece", "face", "x0", "y0", "ux", "uy", "segments", "zmin", "zmax",
                 "smin", "smax", "box", "foot", "above")

    def along(self, x, y):
        return (x - self.x0) * self.ux + (y - self.y0) * self.uy

    def across(self, x, y):
        return (y - self.y0) * self.ux - (x - self.x0) * self.uy

    def distance(self, x, y):
        """Horizontal distance from (x, y) to the facet's segment."""
        s = self.along(x, y)
        s = self.smin if s < self.smin else (self.smax if s > self.smax else s)
        return math.hypot(x - self.x0 - self.ux * s, y - self.y0 - self.uy * s)


class FacetFace(Facet):
    """One scene face of a facet of several, its own outline on the facet's plane: rule 6
    holds a body by each face (cells.face_views)."""

    __slots__ = ()
    one_face = True


class WallFace(VerticalFacet):
    """One scene face of a vertical facet of several (see FacetFace)."""

    __slots__ = ()
    one_face = True


class Piece:
    """One facet, or a walkable patch of facets (see pieces.py). A patch's facet records
    are made as they are met: a scanned courtyard's ground is one patch of ten thousand
    facets, whose records all at once would stall the frame that first meets it."""

    __slots__ = ("index", "face", "walkable", "vertical", "loose", "box", "_ids", "_boxes",
                 "_facet", "_facets", "_buckets")

    @property
    def facet_count(self):
        return len(self._ids)

    @property
    def facets(self):
        """Every facet's record, small facets first (made on first use)."""
        if self._facets is None:
            self._facets = tuple(map(self._facet, self._ids))
        return self._facets

    def facet_at(self, x, y):
        """The facet over (x, y) (a point of the piece; the nearest facet off it)."""
        if len(self._ids) == 1:
            return self._facet(self._ids[0])
        if len(self._ids) <= LOOKUP_FACETS:
            candidates = self.facets
        else:
            if self._buckets is None:
                self._buckets = _Buckets(self._boxes, self.box)
            candidates = self._buckets.at(x, y, self._ids, self._facet)
            if candidates is None:          # no facet's box meets the square: off the piece
                return self._nearest(x, y)
        # every facet but the last is tested: a point of the piece is in the last if in no
        # other (the biggest facets come last)
        for f in candidates[:-1]:
            x0, y0, x1, y1 = f.box
            if x0 <= x <= x1 and y0 <= y <= y1 and inside(f.segments, x, y):
                return f
        last = candidates[-1]
        x0, y0, x1, y1 = last.box
        if len(candidates) == len(self._ids) or \
                (x0 <= x <= x1 and y0 <= y <= y1 and inside(last.segments, x, y)):
            return last
        return self._nearest(x, y)

    def _nearest(self, x, y):
        """The facet whose outline is nearest (x, y), the first of equals."""
        b = self._boxes
        bound = np.hypot(np.maximum(np.maximum(b[:, 0] - x, x - b[:, 2]), 0.0),
                         np.maximum(np.maximum(b[:, 1] - y, y - b[:, 3]), 0.0))
        best, best_k = math.inf, -1
        for k in np.argsort(bound, kind="stable").tolist():
            if bound[k] > best:
                break
            d = distance_to(self._facet(self._ids[k]).segments, x, y)
            if d < best or (d == best and k < best_k):
                best, best_k = d, k
        return self._facet(self._ids[best_k])

    def _meeting(self, x0, y0, x1, y1):
        """Positions (in facet order) of the facets whose boxes meet the box."""
        b = self._boxes
        return np.flatnonzero((b[:, 0] <= x1) & (b[:, 2] >= x0) & (b[:, 1] <= y1) &
                              (b[:, 3] >= y0)).tolist()

    def height(self, x, y):
        return self.facet_at(x, y).height(x, y)

    def facets_meeting(self, box):
        """The facets whose boxes meet ``box`` (x0, y0, x1, y1), in facet order."""
        if len(self._ids) <= LOOKUP_FACETS:
            x0, y0, x1, y1 = box
            return [f for f in self.facets if f.box[0] <= x1 and f.box[2] >= x0 and
                    f.box[1] <= y1 and f.box[3] >= y0]
        return [self._facet(self._ids[k]) for k in self._meeting(*box)]

    def covers(self, x, y):
        """Whether (x, y) lies over one of the facets."""
        return any(inside(f.segments, x, y) for f in self.facets_meeting((x, y, x, y)))

    def facets_along(self, ax, ay, bx, by):
        """The facets whose boxes meet the box of the segment a-b, in facet order."""
        return self.facets_meeting((min(ax, bx), min(ay, by), max(ax, bx), max(ay, by)))


class _Buckets:
    """A patch's facets by square of a grid, about a facet a square: per square the
    positions (in facet order: small facets first) of the facets whose boxes meet it,
    from arrays; a square's records are made when it is first looked up (``found``)."""

    def __init__(self, boxes, box):
        x0, y0, x1, y1 = box
        n = len(boxes)
        self.x0, self.y0 = x0, y0
        self.size = size = max(math.sqrt(max((x1 - x0) * (y1 - y0), 1.0) / n) * 2.0, 1.0)
        i0 = np.floor_divide(boxes[:, 0] - x0, size).astype(np.int64)
        i1 = np.floor_divide(boxes[:, 2] - x0, size).astype(np.int64)
        j0 = np.floor_divide(boxes[:, 1] - y0, size).astype(np.int64)
        j1 = np.floor_divide(boxes[:, 3] - y0, size).astype(np.int64)
        ni, nj = i1 - i0 + 1, j1 - j0 + 1
        count = ni * nj
        k = np.repeat(np.arange(n), count)
        rank = np.arange(len(k)) - np.repeat(np.cumsum(count) - count, count)
        i, j = i0[k] + rank // nj[k], j0[k] + rank % nj[k]
        self.columns = int(j1.max()) + 2
        key = i * self.columns + j
        order = np.lexsort((k, key))
        self.keys, starts = np.unique(key[order], return_index=True)
        self.starts = np.append(starts, len(order))
        self.positions = k[order]
        self.found = {}

    def at(self, x, y, ids, facet):
        """The records of the facets whose boxes meet the square at (x, y) (``ids``: the
        patch's facet indices, ``facet`` makes a record), or None where none does."""
        square = (int((x - self.x0) // self.size), int((y - self.y0) // self.size))
        if square in self.found:
            return self.found[square]
        i, j = square
        key = i * self.columns + j
        at = int(np.searchsorted(self.keys, key))
        found = None
        if 0 <= j < self.columns - 1 and at < len(self.keys) and self.keys[at] == key:
            found = tuple(facet(ids[k]) for k in
                          self.positions[self.starts[at]:self.starts[at + 1]].tolist())
        self.found[square] = found
        return found


# ----- making the records -------------------------------------------------------------------
def make_piece(pieces, table, i, facet):
    """The record of piece i; ``facet(f)`` gives facet f's record, ``table`` the
    FacetTable's arrays."""
    p = Piece()
    p.index = i
    p.face = int(pieces.face[pieces.face_start[pieces.piece_start[i]]])
    kind = int(pieces.kind[pieces.piece_start[i]])
    p.walkable, p.vertical = kind == WALKABLE, kind == VERTICAL
    p.loose = bool(pieces.loose[i])
    first, end = int(pieces.piece_start[i]), int(pieces.piece_start[i + 1])
    # small facets first: facet_at tests all but the last
    counts = np.diff(pieces.edge_start[first:end + 1])
    ids = first + np.argsort(counts, kind="stable")
    p._ids = tuple(ids.tolist())
    p._boxes = table.boxes()[ids]
    lo, hi = p._boxes[:, :2].min(axis=0), p._boxes[:, 2:].max(axis=0)
    p.box = (float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1]))
    p._facet, p._facets, p._buckets = facet, None, None
    return p


class FacetTable:
    """The fields of every facet's record, worked out for all facets at once with numpy
    and kept as plain Python values, so that making a record is a few look-ups (the walk
    meets facets by the thousand in a detailed model): numbers in arrays of the standard
    library, which the garbage collector need not look through on its full passes, and
    outline segments as tuples made once."""

    def __init__(self, pieces):
        self.kind = int_array(pieces.kind)
        self.face = int_array(pieces.face[pieces.face_start[:-1]])
        self.piece = int_array(pieces.facet_piece())
        self.loose = int_array(pieces.loose[pieces.facet_piece()])
        self.start = int_array(pieces.edge_start)
        # per outline segment: on its piece's outline, not between two of its facets (a
        # walkable patch's crease); per facet: whether it has a crease
        inner = pieces.inner_edges()
        self.outer = bytes((~inner).astype(np.uint8))
        self.creased = bytes(np.add.reduceat(inner, pieces.edge_start[:-1]).astype(bool)
                             .astype(np.uint8)) if len(inner) else b""
        counts = np.diff(pieces.edge_start)
        owner = pieces.edge_facet()
        starts = pieces.edge_start[:-1]
        with np.errstate(divide="ignore", invalid="ignore"):
            flat = self._flat(pieces, counts, owner, starts)
            wall = self._vertical(pieces, counts, owner, starts)
        # each facet's outline segments as its record has them, (ax, ay, bx, by) or a
        # vertical facet's (sa, za, sb, zb): tuples made once (records of big facets share
        # them), a tuple of tuples of numbers, which the garbage collector soon stops
        # looking at (a list of them it looks through on every full pass: 3 ms for a
        # scanned courtyard's). Zipped from the columns: a list per row on the way (50,000
        # on the IFC duplex) would outlive the collector's young passes and bring on a
        # full pass in the walk's first frames
        vertical = (pieces.kind == VERTICAL)[owner]
        self.segments = tuple(zip(*np.where(vertical[:, None], wall, flat).T.tolist()))

    def _flat(self, pieces, counts, owner, starts):
        # a walkable facet's outline is the cell structure's, snapped to the grid; a steep
        # one is in no cell and keeps its own: on a face a hair off vertical, the plane's
        # height half a grid unit off its outline is metres off
        steep = (pieces.kind == STEEP)[owner]
        corners = np.where(steep[:, None, None], pieces.vertex_xy[pieces.edge],
                           pieces.vertex_snapped[pieces.edge])       # (E, 2 ends, 2)
        lo = np.minimum.reduceat(corners.min(axis=1), starts, axis=0)
        hi = np.maximum.reduceat(corners.max(axis=1), starts, axis=0)
        x0, y0 = (lo[:, 0] + hi[:, 0]) / 2, (lo[:, 1] + hi[:, 1]) / 2
        nx, ny, nz, d = pieces.plane.T
        scale = pieces.grid.scale
        gx, gy = -nx / nz / scale, -ny / nz / scale
        wx, wy = pieces.grid.to_world(x0, y0)          # the plane n . p = d, at the box centre
        z0 = (d - nx * wx - ny * wy) / nz
        z = z0[owner, None] + gx[owner, None] * (corners[:, :, 0] - x0[owner, None]) + \
            gy[owner, None] * (corners[:, :, 1] - y0[owner, None])
        self.x0, self.y0, self.z0 = float_array(x0), float_array(y0), float_array(z0)
        self.gx, self.gy = float_array(gx), float_array(gy)
        self.slope = float_array(np.hypot(gx, gy))     # world height per grid unit, steepest way
        self.nz = float_array(np.abs(nz))
        self.zmin = float_array(np.minimum.reduceat(z.min(axis=1), starts))
        self.zmax = float_array(np.maximum.reduceat(z.max(axis=1), starts))
        self.box = float_array(np.column_stack([lo, hi]))             # 4 per facet
        return corners.reshape(-1, 4)

    def _vertical(self, pieces, counts, owner, starts):
        """Along each vertical facet from its first corner toward the one furthest from it:
        the s and z it spans, its box; and its footprint between its extreme corners
        snapped to the grid, the segment the walkable outlines ending on it share (the
        point's crossings are of that). Returns its (s, z) segments (rows sa, za, sb,
        zb)."""
        xy = pieces.vertex_xy[pieces.edge]                           # (E, 2 ends, 2)
        z = pieces.vertex_z[pieces.edge]
        first = xy[starts, 0]
        rel = xy - first[owner, None]
        far = first_least(-(rel ** 2).sum(axis=2).ravel(), np.repeat(owner, 2), len(counts))
        far_rel = rel.reshape(-1, 2)[far]
        length = np.hypot(far_rel[:, 0], far_rel[:, 1])
        ux = np.where(length > 0, far_rel[:, 0] / length, 1.0)
        uy = np.where(length > 0, far_rel[:, 1] / length, 0.0)
        along = rel[:, :, 0] * ux[owner, None] + rel[:, :, 1] * uy[owner, None]
        smin = np.minimum.reduceat(along.min(axis=1), starts)
        smax = np.maximum.reduceat(along.max(axis=1), starts)
        # the footprint: the segment bsp.vertical_segments gives the paper's structure
        walls = np.flatnonzero(pieces.kind == VERTICAL)
        foot = np.zeros((len(counts), 4))
        if len(walls):
            lo_end, hi_end = pieces.vertical_extremes(walls)
            foot[walls] = np.column_stack([pieces.vertex_snapped[lo_end],
                                           pieces.vertex_snapped[hi_end]])
        self.wall_foot = float_array(foot)
        ends_x = first[:, 0, None] + ux[:, None] * np.column_stack([smin, smax])
        ends_y = first[:, 1, None] + uy[:, None] * np.column_stack([smin, smax])
        self.wall_x0, self.wall_y0 = float_array(first[:, 0]), float_array(first[:, 1])
        self.ux, self.uy = float_array(ux), float_array(uy)
        self.smin, self.smax = float_array(smin), float_array(smax)
        self.wall_zmin = float_array(np.minimum.reduceat(z.min(axis=1), starts))
        self.wall_zmax = float_array(np.maximum.reduceat(z.max(axis=1), starts))
        self.wall_box = float_array(np.column_stack([ends_x.min(axis=1), ends_y.min(axis=1),
                                                 ends_x.max(axis=1), ends_y.max(axis=1)]))
        return np.column_stack([along[:, 0], z[:, 0], along[:, 1], z[:, 1]])

    def heights(self):
        """Per facet as numpy arrays, as its record has them: the least and greatest
        height it reaches, and |n_z| for a walkable facet (-1 for the others)."""
        kind = np.frombuffer(self.kind, dtype=np.int64)
        vertical = kind == VERTICAL
        zmin, zmax = (np.where(vertical, np.frombuffer(wall), np.frombuffer(flat))
                      for wall, flat in ((self.wall_zmin, self.zmin),
                                         (self.wall_zmax, self.zmax)))
        return zmin, zmax, np.where(kind == WALKABLE, np.frombuffer(self.nz), -1.0)

    def boxes(self):
        """Every facet's box (x0, y0, x1, y1) as rows of an array (a view of ``box``)."""
        return np.frombuffer(self.box, dtype=np.float64).reshape(-1, 4)

    def on_outline(self, f, positions, segments):
        """Of facet f's ``segments`` (at ``positions`` of its outline), those on its piece's
        outline: a walkable patch's creases between its facets left out (a facet without
        any, ``creased`` says, has them all there)."""
        first = self.start[f]
        return tuple(compress(segments, map(self.outer.__getitem__,
                                            map(first.__add__, positions))))

    def record(self, f):
        """The record of facet f."""
        first, end = self.start[f], self.start[f + 1]
        if self.kind[f] == VERTICAL:
            r = VerticalFacet()
            r.x0, r.y0, r.ux, r.uy = self.wall_x0[f], self.wall_y0[f], self.ux[f], self.uy[f]
            r.segments = self.segments[first:end]
            r.zmin, r.zmax = self.wall_zmin[f], self.wall_zmax[f]
            r.smin, r.smax, r.box = self.smin[f], self.smax[f], _four(self.wall_box, f)
            r.foot = _four(self.wall_foot, f)
            r.above = (_ends(r),)
        else:
            r = Facet()
            r.walkable = self.kind[f] == WALKABLE
            r.loose = self.loose[f] == 1
            r.x0, r.y0, r.z0, r.gx, r.gy = self.x0[f], self.y0[f], self.z0[f], self.gx[f], \
                self.gy[f]
            r.slope, r.nz, r.zmin, r.zmax = self.slope[f], self.nz[f], self.zmin[f], \
                self.zmax[f]
            r.segments = self.segments[first:end]
            r.box = _four(self.box, f)
        r.index, r.piece, r.face = f, self.piece[f], self.face[f]
        return r


def face_view(record, face, xy, z):
    """Facet ``record`` cut down to its scene face ``face``: the same plane (or wall line),
    the face's ring (grid x, y and world heights of its corners) for outline."""
    n = len(xy)
    if record.vertical:
        view = WallFace()
        view.x0, view.y0, view.ux, view.uy = record.x0, record.y0, record.ux, record.uy
        s = [view.along(x, y) for x, y in xy]
        view.segments = tuple((s[i], z[i], s[(i + 1) % n], z[(i + 1) % n]) for i in range(n))
        view.zmin, view.zmax, view.smin, view.smax = min(z), max(z), min(s), max(s)
        view.above = (_ends(view),)
        ends = (view.above[0][:2], view.above[0][2:])
        view.foot = record.foot
    else:
        view = FacetFace()
        for name in ("walkable", "loose", "nz", "x0", "y0", "z0", "gx", "gy", "slope"):
            setattr(view, name, getattr(record, name))
        view.segments = tuple((*xy[i], *xy[(i + 1) % n]) for i in range(n))
        heights = [view.plane(x, y) for x, y in xy]
        view.zmin, view.zmax = min(heights), max(heights)
        ends = xy
    xs, ys = [x for x, _ in ends], [y for _, y in ends]
    view.box = (min(xs), min(ys), max(xs), max(ys))
    view.index, view.piece, view.face = record.index, record.piece, face
    return view


def _ends(wall):
    """A vertical facet's ends seen from above, (ax, ay, bx, by)."""
    return (wall.x0 + wall.ux * wall.smin, wall.y0 + wall.uy * wall.smin,
            wall.x0 + wall.ux * wall.smax, wall.y0 + wall.uy * wall.smax)


def _four(flat, row):
    """Row ``row`` of an array of rows of four, as a tuple."""
    return tuple(flat[4 * row:4 * row + 4])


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


def segment_segment(ax, ay, bx, by, cx, cy, dx, dy):
    """Distance between the segments a-b and c-d (0 where they cross or touch)."""
    ex, ey, fx, fy = bx - ax, by - ay, dx - cx, dy - cy
    den = ex * fy - ey * fx
    if den != 0:
        t = ((cx - ax) * fy - (cy - ay) * fx) / den
        u = ((cx - ax) * ey - (cy - ay) * ex) / den
        if 0 <= t <= 1 and 0 <= u <= 1:
            return 0.0
    return min(point_segment(ax, ay, cx, cy, dx, dy)[0], point_segment(bx, by, cx, cy, dx, dy)[0],
               point_segment(cx, cy, ax, ay, bx, by)[0], point_segment(dx, dy, ax, ay, bx, by)[0])


def segments_within(ax, ay, bx, by, segments, reach):
    """Whether any of ``segments`` (cx, cy, dx, dy) comes nearer the segment a-b than
    ``reach``: those whose box lies farther along x or y, or whose circle round their
    middle does, are passed over without a distance."""
    lo_x, hi_x = min(ax, bx) - reach, max(ax, bx) + reach
    lo_y, hi_y = min(ay, by) - reach, max(ay, by) + reach
    mx, my, half = (ax + bx) / 2, (ay + by) / 2, math.hypot(bx - ax, by - ay) / 2
    for cx, cy, dx, dy in segments:
        if max(cx, dx) < lo_x or min(cx, dx) > hi_x or max(cy, dy) < lo_y or \
                min(cy, dy) > hi_y:
            continue
        if math.hypot((cx + dx) / 2 - mx, (cy + dy) / 2 - my) - \
                math.hypot(dx - cx, dy - cy) / 2 - half >= reach:
            continue
        if segment_segment(ax, ay, bx, by, cx, cy, dx, dy) < reach:
            return True
    return False


def distance_to(segments, x, y):
    """Distance from a point to an outline (0 inside is not implied: see ``inside``)."""
    return min(point_segment(x, y, *s)[0] for s in segments) if segments else math.inf
