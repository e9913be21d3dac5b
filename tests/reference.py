"""A brute-force walker for RULES.md, independent of the cell structure.

It samples a move densely and, at every sample, looks at every face of the scene directly:
heights by point-in-polygon, walls by segment intersection between samples, the body
radius by distances to every face. Slow and simple on purpose: tests compare the real
walker with it.
"""

import math

import numpy as np

SPACING = 0.004   # world units between samples


class Face:
    def __init__(self, pts, max_slope):
        self.pts = np.asarray(pts, dtype=float)
        p = self.pts
        q = np.roll(p, -1, axis=0)
        n = np.array([((p[:, 1] - q[:, 1]) * (p[:, 2] + q[:, 2])).sum(),
                      ((p[:, 2] - q[:, 2]) * (p[:, 0] + q[:, 0])).sum(),
                      ((p[:, 0] - q[:, 0]) * (p[:, 1] + q[:, 1])).sum()])
        n = n / np.linalg.norm(n)
        self.vertical = abs(n[2]) < 1e-9
        self.walkable = not self.vertical and abs(n[2]) >= math.cos(math.radians(max_slope))
        self.centre = p.mean(axis=0)
        if not self.vertical:
            self.gx, self.gy = -n[0] / n[2], -n[1] / n[2]
        else:
            d = p[:, :2] - p[0, :2]
            far = int(np.argmax((d ** 2).sum(axis=1)))
            u = d[far] / np.linalg.norm(d[far])
            self.u = u
            self.s = d @ u
            self.seg = (p[int(np.argmin(self.s)), :2], p[int(np.argmax(self.s)), :2])

    def height(self, x, y):
        c = self.centre
        z = c[2] + self.gx * (x - c[0]) + self.gy * (y - c[1])
        return np.clip(z, self.pts[:, 2].min(), self.pts[:, 2].max())

    def covers(self, x, y):
        """Even-odd point in the projected polygon, vectorized over points."""
        xs, ys = self.pts[:, 0], self.pts[:, 1]
        inside = np.zeros(np.shape(x), dtype=bool)
        n = len(xs)
        for i in range(n):
            xa, ya, xb, yb = xs[i], ys[i], xs[(i + 1) % n], ys[(i + 1) % n]
            with np.errstate(divide="ignore", invalid="ignore"):
                cross = ((ya > y) != (yb > y)) & (x < xa + (y - ya) * (xb - xa) / (yb - ya))
            inside ^= cross
        return inside

    def extent_meets(self, s0, s1, lo, hi):
        """Vertical face: does its outline reach into s in [s0, s1], z in (lo, hi)?"""
        ring = list(zip(self.s, self.pts[:, 2]))
        zs = []
        n = len(ring)
        for i in range(n):
            (sa, za), (sb, zb) = ring[i], ring[(i + 1) % n]
            if sa == sb:
                if s0 <= sa <= s1:
                    zs.append((min(za, zb), max(za, zb)))
                continue
            u = sorted([(s0 - sa) / (sb - sa), (s1 - sa) / (sb - sa)])
            u0, u1 = max(u[0], 0), min(u[1], 1)
            if u0 <= u1:
                z0, z1 = za + (zb - za) * u0, za + (zb - za) * u1
                zs.append((min(z0, z1), max(z0, z1)))
        if any(a < hi and b > lo for a, b in zs):
            return True
        # the box lies wholly inside the outline
        sm, zm = (s0 + s1) / 2, (lo + hi) / 2
        inside = False
        for i in range(n):
            (sa, za), (sb, zb) = ring[i], ring[(i + 1) % n]
            if (za > zm) != (zb > zm) and sm < sa + (zm - za) * (sb - sa) / (zb - za):
                inside = not inside
        return inside


class Reference:
    def __init__(self, vertices, polygons, avatar):
        v = np.asarray(vertices, dtype=float)
        self.all_faces = [Face(v[list(p)], avatar.max_slope) for p in polygons]
        self.lo = np.array([f.pts[:, :2].min(axis=0) for f in self.all_faces]).reshape(-1, 2)
        self.hi = np.array([f.pts[:, :2].max(axis=0) for f in self.all_faces]).reshape(-1, 2)
        self.faces = dict(enumerate(self.all_faces))
        self.av = avatar

    def focus(self, x0, y0, x1, y1):
        """Look only at faces near the box around two points (a speed-up, same answers)."""
        pad = self.av.radius + 0.05
        lo = np.minimum([x0, y0], [x1, y1]) - pad
        hi = np.maximum([x0, y0], [x1, y1]) + pad
        near = np.flatnonzero(((self.lo <= hi) & (self.hi >= lo)).all(axis=1))
        self.faces = {int(i): self.all_faces[i] for i in near}

    def floors(self, x, y):
        """[(z, face)] of walkable faces over the point."""
        out = []
        for i, f in self.faces.items():
            if f.walkable and f.covers(np.array(x), np.array(y)):
                out.append((float(f.height(x, y)), i))
        return out

    def place(self, x, y, z=None):
        self.focus(x, y, x, y)
        fl = self.floors(x, y)
        if z is not None:
            below = [h for h in fl if h[0] <= z + self.av.step_height]
        else:
            below = fl
        if below:
            return max(below)
        if fl:
            return min(fl)
        return (z if z is not None else 0.0, -1)

    def blocked_at(self, x, y, b, centre=True):
        """Rule 3 over flat faces at a point (unless not ``centre``), and rule 4 with the
        radius."""
        av = self.av
        k = max(av.step_height, 0.001)
        r = av.radius
        # rule 3 at q itself: the band starts from b
        for i, f in self.faces.items() if centre else ():
            if not f.vertical and f.covers(np.array(x), np.array(y)):
                h = float(f.height(x, y))
                if b + k < h < b + av.clearance:
                    return i
        if r == 0:
            return None
        # rule 4: sample the disk densely
        ang = np.linspace(0, 2 * math.pi, 48, endpoint=False)
        rings = [np.zeros(1)] + [np.full(48, rr) for rr in (r / 3, 2 * r / 3, r)]
        dx = np.concatenate([rings[0]] + [rr * np.cos(ang) for rr in rings[1:]])
        dy = np.concatenate([rings[0]] + [rr * np.sin(ang) for rr in rings[1:]])
        px, py = x + dx, y + dy
        top = b
        for f in self.faces.values():
            if f.walkable:
                m = f.covers(px, py)
                if m.any():
                    h = f.height(px[m], py[m])
                    h = h[h <= b + av.step_height]
                    if len(h):
                        top = max(top, float(h.max()))
        lo, hi = top + k, top + av.clearance
        for i, f in self.faces.items():
            if f.vertical:
                a, c = f.seg
                s, dist = _seg_param_distance(a, c, f.u, x, y)
                if dist < r:
                    # the disk's chord along the face's line: from the distance to the line
                    rel = np.asarray([x, y]) - f.pts[0, :2]
                    across = rel[0] * f.u[1] - rel[1] * f.u[0]
                    half = math.sqrt(max(r * r - across * across, 0.0))
                    s_a = rel @ f.u
                    if f.extent_meets(s_a - half, s_a + half, lo, hi):
                        return i
                del s
            else:
                m = f.covers(px, py)
                if m.any():
                    h = f.height(px[m], py[m])
                    if ((h > lo) & (h < hi)).any():
                        return i
        return None

    def move(self, start, target, leave_model=False):
        """(x, y, z, face, event, blocked_by) of a straight move, slide=False."""
        av = self.av
        x0, y0, z, face = start
        x1, y1 = target
        self.focus(x0, y0, x1, y1)
        length = math.hypot(x1 - x0, y1 - y0)
        n = max(1, int(math.ceil(length / SPACING)))
        k = max(av.step_height, 0.001)
        flags = set()
        px, py = x0, y0
        for i in range(1, n + 1):
            qx, qy = x0 + (x1 - x0) * i / n, y0 + (y1 - y0) * i / n
            # the floor height just before q: the current floor's plane at q
            zq = z if face < 0 else float(self.all_faces[face].height(qx, qy))
            fl = self.floors(qx, qy)
            reach = [h for h in fl if h[0] <= zq + av.step_height]
            if reach:
                z2, face2 = max(reach)
            elif leave_model:
                above = [h for h in fl if h[0] > zq + av.step_height]
                if above:
                    z2, face2 = min(above)
                    flags.add("teleported")
                else:
                    z2, face2 = zq, -1
            else:
                return px, py, z, face, "blocked", -1
            if av.max_drop is not None and zq - z2 > av.max_drop:
                return px, py, z, face, "blocked", -1
            b = max(zq, z2)
            hit = self.blocked_at(qx, qy, b)
            if hit is None:
                hit = self._wall_between(px, py, qx, qy, b, k)
            if hit is not None:
                return px, py, z, face, "blocked", hit
            # between samples a plane is extrapolated up to SPACING past its edge: allow
            # for that at creases before calling a change of face a step or a fall
            slack = 0.001
            if face >= 0 and face2 >= 0 and face2 != face:
                f1, f2 = self.all_faces[face], self.all_faces[face2]
                slack += SPACING * (math.hypot(f1.gx, f1.gy) + math.hypot(f2.gx, f2.gy))
            if z2 - zq > slack:
                flags.add("stepped")
            elif zq - z2 > slack:
                flags.add("fell")
            z, face = z2, face2
            px, py = qx, qy
        if face < 0:
            return px, py, z, face, "outside", None
        for ev in ("teleported", "fell", "stepped"):
            if ev in flags:
                return px, py, z, face, ev, None
        return px, py, z, face, "moved", None

    def _wall_between(self, px, py, qx, qy, b, k):
        if self.av.radius > 0:
            return None
        for i, f in self.faces.items():
            if not f.vertical:
                continue
            a, c = f.seg
            hit = _segment_cross(px, py, qx, qy, a[0], a[1], c[0], c[1])
            if hit is None:
                continue
            s = (np.asarray(hit) - f.pts[0, :2]) @ f.u
            if f.extent_meets(s, s, b + k, b + self.av.clearance):
                return i
        return None


def _segment_cross(px, py, qx, qy, ax, ay, bx, by):
    rx, ry = qx - px, qy - py
    sx, sy = bx - ax, by - ay
    den = rx * sy - ry * sx
    if den == 0:
        return None
    t = ((ax - px) * sy - (ay - py) * sx) / den
    u = ((ax - px) * ry - (ay - py) * rx) / den
    if 0 <= t <= 1 and 0 <= u <= 1:
        return (px + t * rx, py + t * ry)
    return None


def _seg_param_distance(a, c, u, x, y):
    d = c - a
    ll = float(d @ d)
    t = 0.0 if ll == 0 else min(max(float((np.array([x, y]) - a) @ d) / ll, 0.0), 1.0)
    p = a + t * d
    return t, math.hypot(x - p[0], y - p[1])
