"""The walking rules of docs/RULES.md as small pure functions on facet records.

Units: x, y (and radii, unless named ``_w``) in grid units; heights in world units;
``scale`` grid units per world unit. ``segments`` are the parts of a facet's outline that
may come within the disk in question (all of them will do); ``inside`` says whether the
disk's centre lies over the facet.

The body (rules 3, 4 and 7) is summed up by its *free height*: for a face part at
horizontal distance d <= r from the axis and height h above the knee, the clearance the
body could have at most there, h - b_r + r - sqrt(r^2 - d^2) (rule 4's rounded head), and
over the axis itself h - b (rule 3). A part blocks exactly when that is under the
clearance in use (crouch_clearance with rule 7); the body crouches where it is under the
clearance. One minimum over the parts near the body answers all three rules.
"""

import math

from . import shapes
from .shapes import crossings, point_segment, segments_within

INF = math.inf
# grid units: a disk that touches an outline meets it. The walker looks at exactly such
# points (where the foot leaves its floor, from touch_times); without this, the facets
# either side of one outline line (a slab and the layer under it, one segment run each
# way) could disagree there by a rounding, and the foot stand on the lower alone. A
# thousandth of a grid unit is a million times those roundings and changes no height
TOUCHING = 1e-3
BAND_NUDGE = 1e-7   # world units: a point on the open band's boundary is looked at this far in


# ----- heights of a planar facet over a disk (rules 1, 4, 5) --------------------------------
def flat_range(f, qx, qy, rad, segments, inside):
    """(lowest, highest) height of facet ``f`` over the disk of radius ``rad`` around q,
    or None when the disk does not meet it."""
    rad += TOUCHING
    if not inside:
        x0, y0, x1, y1 = f.box
        if qx < x0 - rad or qx > x1 + rad or qy < y0 - rad or qy > y1 + rad:
            return None
    rr = rad * rad
    if f.slope == 0:
        # a level facet has one height: all there is to know is whether the disk meets it
        if inside or any(_clip_to_disk(*s, qx, qy, rr) is not None for s in segments):
            h = f.height(qx, qy)
            return h, h
        return None
    heights = []
    met = []            # the segments that meet the disk: no other crosses a radius of it
    for segment in segments:
        clip = _clip_to_disk(*segment, qx, qy, rr)
        if clip is not None:
            ax, ay, bx, by = segment
            u0, u1 = clip
            ex, ey = bx - ax, by - ay
            heights.append(f.height(ax + ex * u0, ay + ey * u0))
            heights.append(f.height(ax + ex * u1, ay + ey * u1))
            met.append(segment)
    if inside:
        heights.append(f.height(qx, qy))
    if f.slope > 0 and (inside or heights):
        ux, uy = f.gx / f.slope * rad, f.gy / f.slope * rad
        for px, py in ((qx + ux, qy + uy), (qx - ux, qy - uy)):
            if _inside_from(met, inside, qx, qy, px, py):
                heights.append(f.height(px, py))
    if not heights:
        return None
    return min(heights), max(heights)


def _inside_from(segments, inside, qx, qy, px, py):
    """Whether p lies over the facet, from q's answer and the outline between them."""
    return inside != (crossings(segments, qx, qy, px, py) % 2 == 1)


def _clip_to_disk(ax, ay, bx, by, qx, qy, rr):
    """(u0, u1) of the part of segment a-b (a + u (b - a), u in [0, 1]) inside the disk of
    squared radius rr around q, or None."""
    ex, ey = bx - ax, by - ay
    fx, fy = ax - qx, ay - qy
    aa = ex * ex + ey * ey
    if aa == 0:
        return (0.0, 0.0) if fx * fx + fy * fy <= rr else None
    bb = fx * ex + fy * ey
    cc = fx * fx + fy * fy - rr
    disc = bb * bb - aa * cc
    if disc < 0:
        return None
    root = math.sqrt(disc)
    u0 = max((-bb - root) / aa, 0.0)
    u1 = min((-bb + root) / aa, 1.0)
    return (u0, u1) if u0 <= u1 else None


def height_bounds(f, qx, qy, rad):
    """(lowest, highest) heights a planar facet may have within the disk: its plane's
    over the whole disk, inside the heights it reaches."""
    h = f.plane(qx, qy)
    spread = f.slope * rad
    return max(h - spread, f.zmin), min(h + spread, f.zmax)


def reach_top(facets, qx, qy, rad, limit, hint=None):
    """Rule 5's floor and rule 4's b_r: the highest height <= ``limit`` that any of
    ``facets`` ((facet, segments, inside) of walkable facets) reaches within the disk, and
    the facet reaching it; (None, None) when none reaches that low. ``hint``, the facet
    likely to win (the floor the body is on), is looked at first: then every facet lower
    than it is passed over on its height range alone."""
    best, best_facet = None, None
    ordered = facets
    if hint is not None:
        ordered = [part for part in facets if part[0] is hint]
        ordered += [part for part in facets if part[0] is not hint]
    pad = rad + TOUCHING
    for f, segments, inside in ordered:
        if f.zmin > limit or (best is not None and f.zmax <= best):
            continue
        if not inside:
            x0, y0, x1, y1 = f.box
            if qx < x0 - pad or qx > x1 + pad or qy < y0 - pad or qy > y1 + pad:
                continue
        lo, hi = height_bounds(f, qx, qy, rad)
        if lo > limit or (best is not None and hi <= best):
            continue
        rng = flat_range(f, qx, qy, rad, segments, inside)
        if rng is None or rng[0] > limit:
            continue
        top = rng[1] if rng[1] < limit else limit
        if best is None or top > best:
            best, best_facet = top, f
    return best, best_facet


def lowest_above(facets, qx, qy, rad):
    """(lowest height, facet) any of the walkable ``facets`` reaches within the disk:
    where a body with leave_model teleports (heuristic 4 of §3.3)."""
    best, best_facet = None, None
    for f, segments, inside in facets:
        rng = flat_range(f, qx, qy, rad, segments, inside)
        if rng is not None and (best is None or rng[0] < best):
            best, best_facet = rng[0], f
    return best, best_facet


# ----- the free height over the body (rules 3, 4, 7) ----------------------------------------
def flat_free(f, qx, qy, r, scale, base, knee, segments, inside):
    """The least free height a planar facet leaves the body of radius ``r`` standing at
    q on ``base`` (rule 4: parts within r, above base + knee), or INF."""
    low = base + knee
    r_w = r / scale
    rr = r * r
    best = INF
    slope = f.slope
    if slope == 0 and inside and f.z0 >= low:
        return f.height(qx, qy) - base       # level, over the axis: the nearest point is q
    clips = [(segment, clip) for segment, clip in
             ((s, _clip_to_disk(*s, qx, qy, rr)) for s in segments) if clip is not None]
    if slope > 0:
        met = [segment for segment, _ in clips]     # no other crosses a radius of the disk
        gx, gy = f.gx / slope, f.gy / slope            # unit, uphill
        s_w = slope * scale                            # world rise per world unit
        # where the plane touches the head's sphere, and the lowest point of the rim
        touch = r * s_w / math.sqrt(1.0 + s_w * s_w)
        # where the plane crosses the knee, along the steepest way (from the plane's
        # height at q: off the facet, a steep one's is far past the heights it reaches)
        knee_at = (low - f.plane(qx, qy)) / slope
        points = [(-touch, None), (-r, None)]
        if abs(knee_at) <= r:
            points.append((knee_at, low))
        for t, z in points:
            px, py = qx + gx * t, qy + gy * t
            if _inside_from(met, inside, qx, qy, px, py):
                h = f.height(px, py) if z is None else z
                if h >= low:
                    best = min(best, _free(h, base, r_w, abs(t) / scale))
    for (ax, ay, bx, by), clip in clips:
        best = min(best, _segment_free(f, ax, ay, bx, by, clip, qx, qy, scale, base, low,
                                       r_w))
    return best


def _free(h, base, r_w, d_w):
    """The free height a part at height h, horizontal distance d_w (world), leaves."""
    return h - base + r_w - math.sqrt(max(r_w * r_w - d_w * d_w, 0.0))


def _head_top(head, r_w, d_w):
    """The rounded head's top at horizontal distance d_w (world) from the axis, ``head``
    its top at the radius r_w (RULES.md rule 4)."""
    return head + math.sqrt(max(r_w * r_w - d_w * d_w, 0.0))


def _segment_free(f, ax, ay, bx, by, clip, qx, qy, scale, base, low, r_w):
    """The least free height along the part u in ``clip`` of an outline segment of f:
    h(u) - sqrt(r^2 - d(u)^2) is convex along a line, its minimum found in closed form."""
    u0, u1 = clip
    ex, ey = bx - ax, by - ay
    h0, h1 = f.height(ax + ex * u0, ay + ey * u0), f.height(ax + ex * u1, ay + ey * u1)
    # keep the part above the knee
    if h0 < low and h1 < low:
        return INF
    if h0 < low or h1 < low:
        cut = u0 + (u1 - u0) * (low - h0) / (h1 - h0)
        u0, u1 = (cut, u1) if h0 < low else (u0, cut)
    length = math.hypot(ex, ey)
    if length == 0:
        return _free(h0, base, r_w, math.hypot(ax - qx, ay - qy) / scale)
    centre = ((qx - ax) * ex + (qy - ay) * ey) / (length * length)
    across = abs((qx - ax) * ey - (qy - ay) * ex) / length
    half = math.sqrt(max((r_w * scale) ** 2 - across * across, 0.0))
    gamma = (f.gx * ex + f.gy * ey) / length          # world rise per grid unit along it
    g = gamma * scale
    best = centre - g * half / math.sqrt(1.0 + g * g) / length
    u = min(max(best, u0), u1)
    px, py = ax + ex * u, ay + ey * u
    return _free(f.height(px, py), base, r_w, math.hypot(px - qx, py - qy) / scale)


def vertical_free(f, qx, qy, r, scale, base, knee):
    """The least free height a vertical facet leaves the body (rule 4), or INF."""
    e = abs(f.across(qx, qy))
    if e >= r:
        return INF
    half = math.sqrt(r * r - e * e)
    sq = f.along(qx, qy)
    lo_s, hi_s = sq - half, sq + half
    low = base + knee
    r_w = r / scale
    best = INF

    def free_at(s, z):
        return _free(z, base, r_w, math.hypot(e, s - sq) / scale)

    for sa, za, sb, zb in f.segments:
        if sa == sb:
            if lo_s <= sa <= hi_s and max(za, zb) > low:
                best = min(best, free_at(sa, max(min(za, zb), low)))
            continue
        if sa > sb:
            sa, za, sb, zb = sb, zb, sa, za
        s0, s1 = max(sa, lo_s), min(sb, hi_s)
        if s0 > s1:
            continue
        gradient = (zb - za) / (sb - sa)
        z0, z1 = za + gradient * (s0 - sa), za + gradient * (s1 - sa)
        if z0 < low and z1 < low:
            continue
        if z0 < low or z1 < low:
            cut = s0 + (s1 - s0) * (low - z0) / (z1 - z0)
            s0, s1 = (cut, s1) if z0 < low else (s0, cut)
        # z(s) - sqrt(half^2 - (s - sq)^2) is convex: its minimum in closed form
        g = gradient * scale
        s = min(max(sq - g * half / math.sqrt(1.0 + g * g), s0), s1)
        best = min(best, free_at(s, max(za + gradient * (s - sa), low)))
    # the knee's level inside the facet, beside the axis
    if shapes.inside(f.segments, sq, low + 1e-9):
        best = min(best, free_at(sq, low))
    return best


def vertical_extent_meets(f, s, lo, hi):
    """Rule 3 for a vertical facet at a point on its line: does its vertical extent at
    ``s`` reach into the open band (lo, hi)?"""
    return shapes.inside(f.segments, s, (lo + hi) / 2) or any(
        _edge_meets(sa, za, sb, zb, s, lo, hi) for sa, za, sb, zb in f.segments)


def _edge_meets(sa, za, sb, zb, s, lo, hi):
    if sa == sb:
        return sa == s and max(za, zb) > lo and min(za, zb) < hi
    if not min(sa, sb) <= s <= max(sa, sb):
        return False
    z = za + (zb - za) * (s - sa) / (sb - sa)
    return lo < z < hi


# ----- rule 6: distances to what holds the body ---------------------------------------------
def distance(f, qx, qy, inside, segments):
    """Horizontal distance from q to facet f (0 over it). ``segments``: f's outline parts
    near q, which hold the nearest one when f comes within the disk they were found for."""
    if f.vertical:
        return f.distance(qx, qy)
    if inside:
        return 0.0
    return shapes.distance_to(segments, qx, qy)


def band_distance(f, qx, qy, r, scale, base, base_r, knee, top, segments, inside):
    """Rule 6's measure of what holds the body: the horizontal distance from q to the
    nearest point of facet f that breaks rule 3 (over q, band from ``base``) or rule 4
    (within r, band from ``base_r`` under the rounded head) for the clearance ``top``, or
    INF. A roof over the head is held by where it comes down into the band, not by being
    overhead. The nearest point lies where a boundary of that part is nearest q (the
    knee's line and the head's, the outline) or where two of them meet: each such point,
    a hair (BAND_NUDGE) into the open band, is looked at."""
    if f.vertical:
        return _wall_band_distance(f, qx, qy, r, scale, base_r + knee,
                                   base_r + top - r / scale)
    return _flat_band_distance(f, qx, qy, r, scale, base, base_r, knee, top, segments, inside)


def _flat_band_distance(f, qx, qy, r, scale, base, base_r, knee, top, segments, inside):
    low, r_w = base_r + knee, r / scale
    head = base_r + top - r_w          # the head's top at distance d: head + sqrt(r^2 - d^2)
    eps = BAND_NUDGE * scale
    reach = r + 2 * eps
    if f.zmax <= min(low, base + knee) or f.zmin >= max(base_r, base) + top:
        return INF                      # wholly under the knee or over the head
    if low < f.zmin:
        # over the knee and under the head where it is nearest q (its heights are clamped
        # to zmin .. zmax): its nearest point is the part's nearest. Under the head even at
        # the radius (a rail's side), nothing farther is in the band either
        d = distance(f, qx, qy, inside, segments)
        if d <= reach and f.zmax < _head_top(head, r_w, d / scale):
            return d
        if f.zmax < head:
            return INF
    if inside:
        h = f.height(qx, qy)
        if base + knee < h < base + top or low < h < head + r_w:
            return 0.0
    clips = [(s, c) for s, c in ((s, _clip_to_disk(*s, qx, qy, reach * reach))
                                 for s in segments) if c is not None]

    def in_band(px, py, on_outline):
        # over the facet by its own outline: q may lie on it (a look where the way
        # crosses it), where no count of crossings from q can tell
        d = math.hypot(px - qx, py - qy)
        if d > reach or not (on_outline or f.contains(px, py)):
            return INF
        h = f.height(px, py)
        return d if low < h < _head_top(head, r_w, d / scale) else INF

    best = INF
    if f.slope > 0:
        ux, uy = f.gx / f.slope, f.gy / f.slope            # unit, uphill
        h_q = f.plane(qx, qy)
        knee_at = (low - h_q) / f.slope
        # a hair in height: on a face a hair off vertical, a hair across is metres up
        rise = min(eps, BAND_NUDGE / f.slope)
        points = [(t + e, 0.0) for t in _plane_head_times(f.slope, head - h_q, r_w, scale) +
                  [knee_at] for e in (-rise, rise)]
        meet = low - head               # the knee's height over where the head is r below
        if 0 <= meet <= r_w:
            across2 = (r_w * r_w - meet * meet) * scale * scale - knee_at * knee_at
            if across2 >= 0:
                w = math.sqrt(across2)
                points += [(knee_at + a, side * w + c) for side in (1, -1)
                           for a, c in ((rise, 0), (-rise, 0), (0, eps), (0, -eps))]
        for along, across in points:
            best = min(best, in_band(qx + along * ux - across * uy,
                                     qy + along * uy + across * ux, False))
    for (ax, ay, bx, by), (u0, u1) in clips:
        ex, ey = bx - ax, by - ay
        length = math.hypot(ex, ey)
        ha = f.height(ax, ay)
        dh = f.height(bx, by) - ha
        step = min(eps / length, BAND_NUDGE / abs(dh) if dh else 1.0) if length > 0 else 0.0
        us = [u0, u1]
        if length > 0:
            us.append(((qx - ax) * ex + (qy - ay) * ey) / (length * length))
            if dh:
                us.append((low - ha) / dh)
            rise = ha - head
            fx, fy = (ax - qx) / scale, (ay - qy) / scale
            us += _roots(dh * dh + (length / scale) ** 2, rise * dh + (fx * ex + fy * ey) / scale,
                         rise * rise + fx * fx + fy * fy - r_w * r_w)
        for u in us:
            for v in (u - step, u, u + step):
                if u0 <= v <= u1:
                    best = min(best, in_band(ax + v * ex, ay + v * ey, True))
    return best


def _plane_head_times(slope, c, r_w, scale):
    """The t (grid units along the steepest way, uphill) where a plane rising ``slope``
    per grid unit from c under the head's level meets the rounded head: slope t - c =
    sqrt(r^2 - (t / scale)^2)."""
    return [t for t in _roots(slope * slope + 1.0 / (scale * scale), -slope * c, c * c - r_w * r_w)
            if slope * t - c >= 0]


def _roots(a, b, c):
    """The real roots of a t^2 + 2 b t + c = 0."""
    disc = b * b - a * c
    if a == 0 or disc < 0:
        return []
    root = math.sqrt(disc)
    return [(-b - root) / a, (-b + root) / a]


def _wall_band_distance(f, qx, qy, r, scale, low, head):
    """band_distance of a vertical facet: at s along it, its vertical extent there (the
    outline's crossings, paired) against (low, head + sqrt(r^2 - d^2))."""
    e = f.across(qx, qy)
    r_w = r / scale
    if abs(e) > r or f.zmax <= low or f.zmin >= head + r_w:
        return INF                      # out of the radius, under the knee or over the head
    sq = f.along(qx, qy)
    eps = BAND_NUDGE * scale

    def in_band(s, d):
        top = _head_top(head, r_w, d / scale)
        return any(lo < top and hi > low for lo, hi in _extent(f.segments, s))

    # no point of f is nearer than its nearest to q (the foot of q's perpendicular, or
    # an end, itself one of the points below): most looks end there
    nearest = min(max(sq, f.smin), f.smax)
    d = math.hypot(e, nearest - sq)
    if d <= r + 2 * eps and in_band(nearest, d):
        return d
    ss = [sq]
    for sa, za, sb, zb in f.segments:
        ss.append(sa)
        ds, dz = sb - sa, zb - za
        if ds == 0:
            continue
        ts = _roots(dz * dz + (ds / scale) ** 2,
                    (za - head) * dz + (sa - sq) * ds / (scale * scale),
                    (za - head) ** 2 + (e * e + (sa - sq) ** 2) / (scale * scale) - r_w * r_w)
        if dz:
            ts.append((low - za) / dz)
        ss += [sa + t * ds for t in ts if 0 <= t <= 1]
    meet = low - head
    if 0 <= meet <= r_w:
        half2 = (r_w * r_w - meet * meet) * scale * scale - e * e
        if half2 >= 0:
            ss += [sq + math.sqrt(half2), sq - math.sqrt(half2)]
    # nearest first: the first point in the band is the answer (f covers no height off
    # smin .. smax)
    for s in sorted((s for s0 in ss for s in (s0 - eps, s0, s0 + eps) if f.smin <= s <= f.smax),
                    key=lambda s: abs(s - sq)):
        d = math.hypot(e, s - sq)
        if d > r + 2 * eps:
            break
        if in_band(s, d):
            return d
    return INF


def _extent(segments, s):
    """The intervals of z a vertical facet's outline ((s, z) segments) covers at s."""
    zs = sorted(za + (s - sa) * (zb - za) / (sb - sa) for sa, za, sb, zb in segments
                if (sa <= s) != (sb <= s))
    return list(zip(zs[0::2], zs[1::2]))


def convex(segments):
    """Whether ring-ordered outline ``segments`` (each from where the last ends) bound a
    convex polygon, once round: False for any other outline."""
    turns, sign = 0.0, 0
    for (ax, ay, bx, by), (cx, cy, dx, dy) in zip(segments, segments[1:] + segments[:1]):
        if (bx, by) != (cx, cy):
            return False
        cross = (bx - ax) * (dy - cy) - (by - ay) * (dx - cx)
        if cross:
            if sign and (cross > 0) != (sign > 0):
                return False
            sign = 1 if cross > 0 else -1
        turns += math.atan2(cross, (bx - ax) * (dx - cx) + (by - ay) * (dy - cy))
    return sign != 0 and abs(abs(turns) - 2 * math.pi) < 1e-6


def over(f, x, y):
    """Whether the point lies over facet f (never over a vertical one)."""
    return not f.vertical and f.contains(x, y)


def nearest_on_path(f, ax, ay, qx, qy, segments):
    """Where (0 <= t <= 1) on the path a + t (q - a) it comes nearest facet f's outline (a
    vertical one's segment), of its parts ``segments`` near q: where it crosses it, or
    else nearest."""
    if f.vertical:
        segments = f.above
    best, where = INF, 1.0
    ex, ey = qx - ax, qy - ay
    ee = ex * ex + ey * ey
    for cx, cy, dx, dy in segments:
        fx, fy = dx - cx, dy - cy
        den = ex * fy - ey * fx
        if den != 0:
            t = ((cx - ax) * fy - (cy - ay) * fx) / den
            u = ((cx - ax) * ey - (cy - ay) * ex) / den
            if 0 <= t <= 1 and 0 <= u <= 1:
                return t
        ts = [0.0, 1.0]
        if ee > 0:
            ts += [min(max(((px - ax) * ex + (py - ay) * ey) / ee, 0.0), 1.0)
                   for px, py in ((cx, cy), (dx, dy))]
        for t in ts:
            d = point_segment(ax + t * ex, ay + t * ey, cx, cy, dx, dy)[0]
            if d < best:
                best, where = d, t
    return where


def path_within(f, ax, ay, qx, qy, inside, segments, reach):
    """Whether the path a-q comes horizontally nearer facet f than ``reach`` (it does
    where it passes over it). ``inside``: whether q is over f; ``segments``: f's outline
    parts near q, among which are all the path crosses or passes nearest when it is
    shorter than their reach."""
    if inside:
        return reach > 0
    return segments_within(ax, ay, qx, qy, f.above if f.vertical else segments,
                           reach)


def away(f, qx, qy, segments=None, cover=INF):
    """A horizontal direction from facet f toward q: the way out from what blocks.
    ``segments``: f's outline parts near q, every one within ``cover`` of q among them
    (None: all of them); a nearest farther than that is looked for among all."""
    if f.vertical:
        s = min(max(f.along(qx, qy), f.smin), f.smax)
        nx, ny = qx - (f.x0 + f.ux * s), qy - (f.y0 + f.uy * s)
        if nx * nx + ny * ny > 1e-18:
            return nx, ny
        return -f.uy, f.ux
    best, direction = _nearest_way(f, qx, qy, f.segments if segments is None else segments)
    if best > cover:
        best, direction = _nearest_way(f, qx, qy, f.segments)
    return direction


def _nearest_way(f, qx, qy, segments):
    """(distance, direction toward q) from the nearest of ``segments`` of f's outline."""
    best, direction = INF, (f.gx, f.gy)
    for ax, ay, bx, by in segments:
        d, cx, cy = point_segment(qx, qy, ax, ay, bx, by)
        if d < best:
            best = d
            direction = (qx - cx, qy - cy) if d > 0 else (ay - by, bx - ax)
    return best, direction


# ----- where a moving body first touches a facet ------------------------------------------
def touch_times(f, px, py, dx, dy, ta, tb, r):
    """The times t in [ta, tb] at which the circle of radius r around p + t d touches
    facet f's outline seen from above (a vertical facet: its segment), going in or out."""
    if f.vertical:
        segments = f.above
    else:
        ax, bx = px + ta * dx, px + tb * dx
        ay, by = py + ta * dy, py + tb * dy
        lo_x, hi_x = min(ax, bx) - r, max(ax, bx) + r
        lo_y, hi_y = min(ay, by) - r, max(ay, by) + r
        segments = [s for s in f.segments if max(s[0], s[2]) >= lo_x and
                    min(s[0], s[2]) <= hi_x and max(s[1], s[3]) >= lo_y and
                    min(s[1], s[3]) <= hi_y]
    return segments_touch_times(segments, px, py, dx, dy, ta, tb, r)


def segments_touch_times(segments, px, py, dx, dy, ta, tb, r):
    """``touch_times`` of outline ``segments`` (ax, ay, bx, by)."""
    times = []
    for segment in segments:
        times += _segment_touch_times(segment, px, py, dx, dy, r)
    return [t for t in times if ta <= t <= tb]


def _segment_touch_times(segment, px, py, dx, dy, r):
    """Times at which the circle of radius r around p + t d touches segment a-b."""
    ax, ay, bx, by = segment
    found = []
    ex, ey = bx - ax, by - ay
    length = math.hypot(ex, ey)
    if length > 0:
        nx, ny = -ey / length, ex / length
        speed = nx * dx + ny * dy
        if speed != 0:
            offset = nx * (px - ax) + ny * (py - ay)
            for side in (r, -r):
                t = (side - offset) / speed
                u = ((px + t * dx - ax) * ex + (py + t * dy - ay) * ey) / (length * length)
                if 0 <= u <= 1:
                    found.append(t)
    aa = dx * dx + dy * dy
    for cx, cy in ((ax, ay), (bx, by)):
        # |p + t d - c| = r
        fx, fy = px - cx, py - cy
        bb = fx * dx + fy * dy
        cc = fx * fx + fy * fy - r * r
        disc = bb * bb - aa * cc
        if aa > 0 and disc >= 0:
            root = math.sqrt(disc)
            found += [(-bb - root) / aa, (-bb + root) / aa]
    return found
