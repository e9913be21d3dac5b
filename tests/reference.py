"""A brute-force walker for RULES.md, independent of the cell structure.

It samples a move densely (every ``SPACING``, and at most a radius apart) and, at every
sample q, looks at every face near q directly: no cells, no edges, no caches. What it finds
there is exact, not sampled: each rule is decided by testing the finitely many points of a
face where the answer can first change (its vertices, the nearest point of each edge, the
points where an edge crosses the knee or the rounded head, the point of the knee line and of
the head nearest to q), moved by ``NUDGE`` into the band where the band is open. Only the
move is sampled. tests/test_reference.py checks these points against a dense grid.

The readings of RULES.md it implements (the real walker implements the same ones). Let
k = max(step_height, 0.001), r = radius, foot = min(r, 0.05), c = clearance, the band's top
t = crouch_clearance when it is set (rule 7) or else c, and z = the floor height just
before q: the following face's own floor at q (its plane at q with r == 0; with r > 0
min(its highest height over the foot disk, z_prev + step_height)), or the previous floor
when the following face no longer reaches q or there is none.

- A face whose unit normal has |n_z| < VERTICAL is a vertical face (RULES.md's n_z == 0):
  a plane that steep has no height to test at nudged points, and its projection may be
  thinner than any sampling (a window frame's triangle crossed in 0.13 micrometres); as a
  wall it is off by 1e-5 m a metre.
- Rule 1 / 5, the floor. With r == 0 among walkable faces over q, the highest whose height
  is <= z + step_height. With r > 0 over the foot disk D(q, foot): F(q) = the max, over
  walkable faces f whose projection meets D with lo_f <= z + step_height, of
  min(hi_f, z + step_height), [lo_f, hi_f] being the range of f's heights over
  D ∩ proj(f) (on a slope inside the disk: the plane at q plus |gradient| * foot). The
  following face is the f achieving it (on a tie the current one). None: the model's
  edge, the move stops before q; with leave_model it teleports onto the face meeting the
  foot (or over q) with the lowest lo_f, at min(hi_f, lo_f + step_height), or with no face
  at all goes outside (keeps z, follows no face). Past the start, where F(q) leads to a
  face whose own floor under the foot is higher again (within a step), the chain is
  followed to its top at the same sample (up to CHAIN links): the rules are continuous,
  so what a finer sampling would climb one link at a time counts as climbed.
- Rule 2: z - F(q) > max_drop stops the move before q.
- b = max(z, F(q)); b_r = max(b, max over walkable f meeting D(q, r) with
  lo_f <= b + step_height of min(hi_f, b + step_height)).
- Rules 3 and 4: a face breaks them at q with a point at horizontal distance d <= r
  (d = 0 included) whose height (non-vertical face) or vertical extent (vertical face)
  reaches into the open band (b_r + k, b_r + t - r + sqrt(r^2 - d^2)), or, at q itself,
  into (b + k, b + t) (rule 3). With r == 0 a vertical face between two samples is tested
  where the move crosses it, against the band of the higher b of the two (the body steps
  up before it crosses and drops after).
- Rule 6: d_p(q) = the horizontal distance from q to the nearest point of face p that
  breaks rule 3 or 4 at q (infinite when none does). A face with a finite d_p at the
  start is held: it stops the move only at the first sample where d_p < d_p(start) - 1e-9;
  at the first sample where d_p is infinite it becomes an ordinary face for the rest of
  the move. Every other face stops the move before the first sample where it breaks rule
  3 or 4. (So a fall off a ledge higher than the knee ends the move where the body lands,
  inside its radius of the ledge; the next move may walk away.)
- Rule 7: the free height G(q) = min over face parts above the knee of h - b (over q) and
  h - b_r + r - sqrt(r^2 - d^2) (within r), so the band test above is G < t. The body is
  crouched where G < c; the eye at the end is eye_height - max(0, c - G(end)), never below
  avatar.lowest_eye; the move reports 'crouched' when it is not blocked, not outside and
  the body was crouched at any sample after the start.
- The event: 'blocked' (stopped early; blocked_by the face, -1 for the edge or a drop),
  else 'outside' when it ends over no face, else the first of 'crouched', 'teleported',
  'fell', 'stepped' that happened, else 'moved'. A change of following face is a step or a
  fall when the height changes by more than 0.001 (plus what a sample's length of slope
  can make).
"""

import math
from typing import NamedTuple

import numpy as np

SPACING = 0.004   # world units between samples of a move (at most the radius, too)
NUDGE = 1e-7      # world units: a test point on an open boundary of the band is moved
                  # this far into it
NEARER = 1e-9     # how much nearer a held face must come to stop the move (rule 6)
CHAIN = 16        # links of a chain of floors under the foot followed at one sample
EVENTS = ("crouched", "teleported", "fell", "stepped")


PLANAR = 5e-4     # world units a polygon's vertices may stray in height from its plane
VERTICAL = 1e-5   # |n_z| under this: a vertical polygon (above), whose vertices may stray PLANAR


def _planar(pts):
    """Whether a polygon is one plane: its vertices' heights within PLANAR of the plane's
    there (off the plane by d is d / |n_z| in height, so a face a little off vertical and
    a little bent is fanned: its plane's heights would be metres off its corners')."""
    q = np.roll(pts, -1, axis=0)
    n = np.array([((pts[:, 1] - q[:, 1]) * (pts[:, 2] + q[:, 2])).sum(),
                  ((pts[:, 2] - q[:, 2]) * (pts[:, 0] + q[:, 0])).sum(),
                  ((pts[:, 0] - q[:, 0]) * (pts[:, 1] + q[:, 1])).sum()])
    length = np.linalg.norm(n)
    if length == 0:
        return True
    nz = abs(n[2]) / length
    off = np.abs((pts - pts.mean(axis=0)) @ (n / length)).max()
    return off <= PLANAR * (nz if nz >= VERTICAL else 1.0)


class Move(NamedTuple):
    x: float
    y: float
    z: float
    face: int
    event: str
    blocked_by: int | None
    eye: float


class Faces:
    """Every face of a scene as padded arrays; a face's pads repeat its first vertex, so
    the padded edges have no length. A polygon that is not planar (a vertex more than
    PLANAR off its Newell plane) is the fan of triangles from its first vertex, as
    Blender draws it; ``of`` gives the scene face of each row."""

    def __init__(self, vertices, polygons, max_slope):
        v = np.asarray(vertices, dtype=float).reshape(-1, 3)
        polys, self.of = [], []
        for i, p in enumerate(polygons):
            p = [int(k) for k in p]
            if len(p) > 3 and not _planar(v[p]):
                polys += [[p[0], p[k], p[k + 1]] for k in range(1, len(p) - 1)]
                self.of += [i] * (len(p) - 2)
            else:
                polys.append(p)
                self.of.append(i)
        self.of = np.array(self.of, dtype=int)
        self.count = np.array([len(p) for p in polys], dtype=int)
        width = int(self.count.max(initial=3))
        index = np.array([p + [p[0]] * (width - len(p)) for p in polys],
                         dtype=int).reshape(-1, width)
        pts = v[index]
        self.xy, self.zv = pts[..., :2], pts[..., 2]
        nxt = np.roll(pts, -1, axis=1)
        normal = np.stack([((pts[..., 1] - nxt[..., 1]) * (pts[..., 2] + nxt[..., 2])).sum(1),
                           ((pts[..., 2] - nxt[..., 2]) * (pts[..., 0] + nxt[..., 0])).sum(1),
                           ((pts[..., 0] - nxt[..., 0]) * (pts[..., 1] + nxt[..., 1])).sum(1)],
                          axis=1)
        length = np.linalg.norm(normal, axis=1)
        self.valid = length > 1e-12
        nz = np.abs(normal[:, 2]) / np.where(self.valid, length, 1.0)
        self.vertical = self.valid & (nz < VERTICAL)
        self.walkable = self.valid & ~self.vertical & (nz >= math.cos(math.radians(max_slope)))
        real = np.arange(width)[None, :] < self.count[:, None]
        self.centre = (pts * real[..., None]).sum(1) / self.count[:, None]
        flat = self.valid & ~self.vertical
        nzs = np.where(flat, normal[:, 2], 1.0)
        self.grad = np.where(flat[:, None], -normal[:, :2] / nzs[:, None], 0.0)
        # a face whose corners share one height is level at it exactly (RULES.md's open
        # band: a sill exactly a step over the floor is on the knee, not a rounding over)
        level = flat & (self.zv.max(axis=1) == self.zv.min(axis=1))
        self.grad[level] = 0.0
        self.centre[level, 2] = self.zv[level, 0]
        self.slope = np.hypot(self.grad[:, 0], self.grad[:, 1])
        self.lo, self.hi = self.xy.min(axis=1), self.xy.max(axis=1)
        # heights: of a non-vertical face its plane's (a mesh's quad may not be planar)
        zs = np.where(flat[:, None], self.height(np.arange(len(polys))[:, None],
                                                 self.xy[..., 0], self.xy[..., 1]), self.zv)
        self.zmin, self.zmax = zs.min(axis=1), zs.max(axis=1)
        # a vertical face in its own plane: s along its projected segment, z up
        rel = self.xy - self.xy[:, :1]
        far = np.argmax((rel ** 2).sum(-1), axis=1)
        u = rel[np.arange(len(polys)), far]
        ulen = np.linalg.norm(u, axis=1)
        self.u = np.where(ulen[:, None] > 0, u / np.where(ulen > 0, ulen, 1.0)[:, None], 0.0)
        self.s = (rel * self.u[:, None, :]).sum(-1)

    def height(self, f, x, y):
        """The plane of (non-vertical) faces f at (x, y); arrays broadcast."""
        c = self.centre
        return c[f, 2] + self.grad[f, 0] * (x - c[f, 0]) + self.grad[f, 1] * (y - c[f, 1])

    def edges(self, f):
        """(a, b): the start and end of every edge of faces f, shape (len(f), E, 2)."""
        width = int(self.count[f].max(initial=3))
        a = self.xy[f, :width]
        return a, np.roll(a, -1, axis=1)


def _roots(a, b, c):
    """Both roots of a t^2 + 2 b t + c = 0, nan where there is none."""
    with np.errstate(divide="ignore", invalid="ignore"):
        disc = b * b - a * c
        sq = np.sqrt(np.where(disc >= 0, disc, np.nan))
        return (-b - sq) / a, (-b + sq) / a


def _inside(px, py, a, b):
    """Even-odd test of points (N, K) in the polygons whose edges are a -> b (N, E, 2)."""
    px, py = px[..., None], py[..., None]
    ax, ay, bx, by = (t[:, None, :] for t in (a[..., 0], a[..., 1], b[..., 0], b[..., 1]))
    with np.errstate(divide="ignore", invalid="ignore"):
        cross = ((ay > py) != (by > py)) & (px < ax + (py - ay) * (bx - ax) / (by - ay))
    return np.logical_xor.reduce(cross, axis=-1)


def _group(samples, count, *columns):
    """Rows (sample, *columns) as one list of tuples per sample 0..count-1."""
    out = [[] for _ in range(count)]
    for row in zip(samples.tolist(), *(c.tolist() for c in columns)):
        out[row[0]].append(row[1:])
    return out


class Reference:
    def __init__(self, vertices, polygons, avatar):
        self.av = avatar
        self.f = Faces(vertices, polygons, avatar.max_slope)
        self.r = avatar.radius
        self.foot = min(self.r, 0.05)
        self.k = max(avatar.step_height, 0.001)
        self.top = avatar.clearance if avatar.crouch_clearance is None \
            else avatar.crouch_clearance
        self.spacing = SPACING if self.r == 0 else min(SPACING, self.r)
        self.near = np.flatnonzero(self.f.valid)

    def focus(self, x0, y0, x1, y1):
        """Look only at faces near the box around two points (a speed-up, same answers)."""
        pad = self.r + 0.05
        lo = np.minimum([x0, y0], [x1, y1]) - pad
        hi = np.maximum([x0, y0], [x1, y1]) + pad
        f = self.f
        self.near = np.flatnonzero(f.valid & ((f.lo <= hi) & (f.hi >= lo)).all(axis=1))

    # ----- which faces are near which samples -------------------------------------------
    def pairs(self, qx, qy, pad, kind):
        """(sample, face) for every face of ``kind`` (a mask over all faces) whose box
        comes within ``pad`` of a sample point."""
        cand = self.near[kind[self.near]]
        lo, hi = self.f.lo[cand], self.f.hi[cand]
        meets = ((lo[None, :, 0] <= qx[:, None] + pad) & (hi[None, :, 0] >= qx[:, None] - pad)
                 & (lo[None, :, 1] <= qy[:, None] + pad) & (hi[None, :, 1] >= qy[:, None] - pad))
        si, ci = np.nonzero(meets)
        return si, cand[ci]

    # ----- floors: rules 1 and 5, b_r ----------------------------------------------------
    @np.errstate(divide="ignore", invalid="ignore")
    def ranges(self, qx, qy, fi, rho):
        """(lo, hi): the range of each face's heights over the disk of radius rho around
        its q (over q alone when rho is 0), nan where the face misses it."""
        f = self.f
        a, b = f.edges(fi)
        h0 = f.height(fi, qx, qy)
        if rho == 0:
            h = np.where(_inside(qx[:, None], qy[:, None], a, b)[:, 0],
                         np.clip(h0, f.zmin[fi], f.zmax[fi]), np.nan)
            return h, h
        # the extremes of a plane over disk ∩ polygon: at a vertex inside the disk, where
        # an edge crosses the rim, or at the rim's highest or lowest point
        e = b - a
        fc = fi[:, None]
        ha = f.height(fc, a[..., 0], a[..., 1])
        dh = np.roll(ha, -1, axis=1) - ha
        wx, wy = a[..., 0] - qx[:, None], a[..., 1] - qy[:, None]
        ww = wx * wx + wy * wy
        t1, t2 = _roots((e ** 2).sum(-1), wx * e[..., 0] + wy * e[..., 1], ww - rho * rho)
        heights = [np.where(ww <= rho * rho, ha, np.nan)]
        for t in (t1, t2):
            heights.append(np.where((t >= 0) & (t <= 1), ha + t * dh, np.nan))
        gn = f.slope[fi]
        ux = np.where(gn > 0, f.grad[fi, 0] / np.where(gn > 0, gn, 1), 1.0)
        uy = np.where(gn > 0, f.grad[fi, 1] / np.where(gn > 0, gn, 1), 0.0)
        rim_x = qx[:, None] + rho * ux[:, None] * [1, -1]
        rim_y = qy[:, None] + rho * uy[:, None] * [1, -1]
        rim_h = h0[:, None] + rho * gn[:, None] * [1, -1]
        heights.append(np.where(_inside(rim_x, rim_y, a, b), rim_h, np.nan))
        h = np.concatenate(heights, axis=1)
        known = ~np.isnan(h)
        lo = np.where(known, h, np.inf).min(axis=1)
        hi = np.where(known, h, -np.inf).max(axis=1)
        return np.where(known.any(1), lo, np.nan), np.where(known.any(1), hi, np.nan)

    def floor_entries(self, qx, qy, rho):
        """Per sample: [(face, lo, hi)] of the walkable faces over the disk of radius rho."""
        si, fi = self.pairs(qx, qy, rho + 1e-9, self.f.walkable)
        lo, hi = self.ranges(qx[si], qy[si], fi, rho)
        keep = ~np.isnan(lo)
        return _group(si[keep], len(qx), fi[keep], lo[keep], hi[keep])

    def raised(self, b, entries):
        """b_r: the highest walkable height within the radius that is <= b + step, at
        least b."""
        step = self.av.step_height
        top = b
        for _, lo, hi in entries:
            if lo <= b + step:
                top = max(top, min(hi, b + step))
        return top

    # ----- the body band: rules 3, 4 (and 7's top) ---------------------------------------
    @np.errstate(divide="ignore", invalid="ignore")
    def nearest(self, qx, qy, fi, b, br, top, centre=True):
        """Distance from each q to the nearest point of its face that breaks rule 3 or 4
        with the band's top at ``top``; inf where none does. ``centre=False``: rule 4
        only."""
        out = np.full(len(fi), np.inf)
        # a face wholly under both knees or over both heads cannot reach into the band
        reach = (self.f.zmax[fi] > b + self.k) & (self.f.zmin[fi] < br + top)
        vertical = self.f.vertical[fi]
        for m, test in ((reach & ~vertical, self._flat_nearest),
                        (reach & vertical, self._wall_nearest if self.r > 0 else None)):
            if test is not None and m.any():
                out[m] = test(qx[m], qy[m], fi[m], b[m], br[m], top, centre)
        return out

    def _in_band(self, d, h, low, head):
        """Within the radius, above the knee ``low`` and under the rounded head, whose
        top over the axis is ``head + r``."""
        r = self.r
        return ((d <= r + 2 * NUDGE) & (h > low)
                & (h < head + np.sqrt(np.maximum(r * r - d * d, 0.0))))

    def _flat_nearest(self, qx, qy, fi, b, br, top, centre):
        f, r, k = self.f, self.r, self.k
        low, head = br + k, br + top - r
        a, bb = f.edges(fi)
        h0 = f.height(fi, qx, qy)
        at_q = (h0 > low) & (h0 < head + r)
        if centre:
            at_q |= (h0 > b + k) & (h0 < b + top)
        best = np.where(at_q & _inside(qx[:, None], qy[:, None], a, bb)[:, 0], 0.0, np.inf)
        if r == 0:
            return best
        # points on the edges: vertices, nearest points, crossings of the knee and the head
        e = bb - a
        ha = f.height(fi[:, None], a[..., 0], a[..., 1])
        dh = np.roll(ha, -1, axis=1) - ha
        wx, wy = a[..., 0] - qx[:, None], a[..., 1] - qy[:, None]
        ee = (e ** 2).sum(-1)
        we = wx * e[..., 0] + wy * e[..., 1]
        ww = wx * wx + wy * wy
        rise = ha - head[:, None]
        eps = NUDGE / np.sqrt(ee)
        knee = (low[:, None] - ha) / dh
        u1, u2 = _roots(ee + dh * dh, we + rise * dh, ww + rise * rise - r * r)
        ts = [np.zeros_like(ee), np.clip(-we / ee, 0, 1)]
        for t in (knee, u1, u2):
            ts += [t - eps, t + eps]
        t = np.stack(ts, axis=-1)
        px = a[..., 0, None] + t * e[..., 0, None]
        py = a[..., 1, None] + t * e[..., 1, None]
        d = np.hypot(px - qx[:, None, None], py - qy[:, None, None])
        hit = ((t >= 0) & (t <= 1)
               & self._in_band(d, ha[..., None] + t * dh[..., None], low[:, None, None],
                               head[:, None, None]))
        best = np.minimum(best, np.where(hit, d, np.inf).min(axis=(1, 2)))
        # points inside: the knee line's and the head's nearest points to q (on the line
        # of steepest slope through q) and where knee and head meet
        gn = f.slope[fi]
        ux = np.where(gn > 0, f.grad[fi, 0] / np.where(gn > 0, gn, 1), 1.0)
        uy = np.where(gn > 0, f.grad[fi, 1] / np.where(gn > 0, gn, 1), 0.0)
        along, across = [], []
        to_knee = (low - h0) / gn
        along.append(to_knee + NUDGE)
        across.append(np.zeros_like(gn))
        for sign in (1, -1):
            for root in _roots(1 + gn * gn, (h0 - head) * sign * gn,
                               (h0 - head) ** 2 - r * r):
                for nudge in (-NUDGE, NUDGE):
                    along.append(sign * (root + nudge))
                    across.append(np.zeros_like(gn))
        meet = k + r - top          # the head's height over the knee where they meet
        if 0 <= meet <= r:
            side = np.sqrt(r * r - meet * meet - to_knee ** 2)
            for sign in (1, -1):
                for da, dc in ((NUDGE, 0), (-NUDGE, 0), (0, NUDGE), (0, -NUDGE)):
                    along.append(to_knee + da)
                    across.append(sign * side + dc)
        along, across = np.stack(along, axis=1), np.stack(across, axis=1)
        px = qx[:, None] + along * ux[:, None] - across * uy[:, None]
        py = qy[:, None] + along * uy[:, None] + across * ux[:, None]
        h = h0[:, None] + gn[:, None] * along
        d = np.hypot(along, across)
        hit = (np.isfinite(d) & self._in_band(d, h, low[:, None], head[:, None])
               & _inside(np.nan_to_num(px), np.nan_to_num(py), a, bb))
        return np.minimum(best, np.where(hit, d, np.inf).min(axis=1))

    def _wall_nearest(self, qx, qy, fi, b, br, top, centre):
        f, r, k = self.f, self.r, self.k
        low, head = br + k, br + top - r
        ox, oy = f.xy[fi, 0, 0], f.xy[fi, 0, 1]
        ux, uy = f.u[fi, 0], f.u[fi, 1]
        s_q = (qx - ox) * ux + (qy - oy) * uy
        off = (qx - ox) * uy - (qy - oy) * ux
        half2 = r * r - off * off       # the disk's half chord along the wall, squared
        width = int(f.count[fi].max(initial=3))
        sa, za = f.s[fi, :width], f.zv[fi, :width]
        ds, dz = np.roll(sa, -1, axis=1) - sa, np.roll(za, -1, axis=1) - za
        # where along the wall the answer can change: over q, at the outline's vertices,
        # where the outline crosses the knee or the rounded head, where knee and head meet
        cands = [s_q[:, None], sa, sa - NUDGE, sa + NUDGE]
        rise = za - head[:, None]
        rel = sa - s_q[:, None]
        knee = (low[:, None] - za) / dz
        u1, u2 = _roots(dz * dz + ds * ds, rise * dz + rel * ds,
                        rise * rise + rel * rel - half2[:, None])
        for t in (knee, u1, u2):
            s = np.where((t >= 0) & (t <= 1), sa + t * ds, np.nan)
            cands += [s, s - NUDGE, s + NUDGE]
        meet = k + r - top
        if meet >= 0:
            side = np.sqrt(half2 - meet * meet)[:, None]
            for nudge in (-NUDGE, 0, NUDGE):
                cands += [s_q[:, None] + side + nudge, s_q[:, None] - side + nudge]
        s = np.concatenate(cands, axis=1)
        sigma = s - s_q[:, None]
        d = np.hypot(off[:, None], sigma)
        head_z = head[:, None] + np.sqrt(np.maximum(half2[:, None] - sigma * sigma, 0.0))
        lo, hi = self._extent(s, sa, za, ds, dz)
        hit = (np.isfinite(s) & (d <= r + 2 * NUDGE)
               & ((lo < head_z[..., None]) & (hi > low[:, None, None])).any(-1))
        if centre:
            over = (np.abs(off) < 1e-12)[:, None] & (sigma == 0)
            hit |= over & ((lo < (b + top)[:, None, None])
                           & (hi > (b + k)[:, None, None])).any(-1)
        return np.where(hit, d, np.inf).min(axis=1)

    @staticmethod
    def _extent(s, sa, za, ds, dz):
        """(lo, hi) of the intervals of z a wall outline covers over each s, (N, K, E/2);
        inf where there are fewer."""
        s = s[..., None]
        sb = np.roll(sa, -1, axis=1)[:, None, :]
        sa, za, ds, dz = (t[:, None, :] for t in (sa, za, ds, dz))
        cross = (sa <= s) != (sb <= s)
        z = np.where(cross, za + (s - sa) * dz / ds, np.inf)
        z.sort(axis=-1)
        pairs = z.shape[-1] // 2 * 2
        return z[..., 0:pairs:2], z[..., 1:pairs:2]

    @np.errstate(divide="ignore", invalid="ignore")
    def crossings(self, px, py, qx, qy, fi, b, top):
        """With r == 0: does the move p -> q cross vertical face fi where the face's
        vertical extent reaches into (b + k, b + top)?"""
        f = self.f
        ox, oy = f.xy[fi, 0, 0], f.xy[fi, 0, 1]
        ux, uy = f.u[fi, 0], f.u[fi, 1]
        width = int(f.count[fi].max(initial=3))
        sa, za = f.s[fi, :width], f.zv[fi, :width]
        ds, dz = np.roll(sa, -1, axis=1) - sa, np.roll(za, -1, axis=1) - za
        # the move's line against the wall's line: p + t (q - p) = o + s u
        mx, my = qx - px, qy - py
        den = mx * uy - my * ux
        t = ((ox - px) * uy - (oy - py) * ux) / den
        s = ((ox - px) * my - (oy - py) * mx) / den
        ok = (den != 0) & (t >= 0) & (t <= 1)
        lo, hi = self._extent(np.where(ok, s, np.nan)[:, None], sa, za, ds, dz)
        return ok & ((lo < (b + top)[:, None, None]) & (hi > (b + self.k)[:, None, None])).any(
            axis=(1, 2))

    # ----- the public judge --------------------------------------------------------------
    def place(self, x, y, z=None):
        """(z, scene face) of RULES.md's place; (z or 0, -1) outside."""
        self.focus(x, y, x, y)
        (fl,) = self.floor_entries(np.array([float(x)]), np.array([float(y)]), 0.0)
        fl = [(lo, face) for face, lo, _ in fl]
        below = fl if z is None else [h for h in fl if h[0] <= z + self.av.step_height]
        if below or fl:
            lo, face = max(below) if below else min(fl)
            return lo, int(self.f.of[face])
        return (z if z is not None else 0.0, -1)

    def blocked_at(self, x, y, b, centre=True):
        """The lowest-numbered face that breaks rule 3 (unless not ``centre``) or 4 at
        (x, y) for a body standing at b, or None."""
        qx, qy = np.array([float(x)]), np.array([float(y)])
        (entries,) = self.floor_entries(qx, qy, self.r) if self.r > 0 else ([],)
        br = self.raised(b, entries)
        _, fi = self.pairs(qx, qy, self.r, self.f.valid)
        ones = np.ones(len(fi))
        d = self.nearest(qx[0] * ones, qy[0] * ones, fi, b * ones, br * ones, self.top,
                         centre)
        hits = fi[np.isfinite(d)]
        return int(self.f.of[hits.min()]) if len(hits) else None

    def move(self, start, target, leave_model=None):
        """The Move (x, y, z, face, event, blocked_by, eye) of a straight move from
        ``start`` = (x, y, z, scene face) toward ``target`` = (x, y), slide=False."""
        leave = self.av.leave_model if leave_model is None else leave_model
        x0, y0 = start[:2]
        x1, y1 = target
        self.focus(x0, y0, x1, y1)
        n = max(1, math.ceil(math.hypot(x1 - x0, y1 - y0) / self.spacing))
        t = np.arange(n + 1) / n
        return _Walk(self, x0 + (x1 - x0) * t, y0 + (y1 - y0) * t, start, leave).run()


class _Walk:
    """One move: the geometry of a chunk of samples is computed at once, the floor and
    the held faces are followed sample by sample."""

    def __init__(self, ref, qx, qy, start, leave):
        self.ref, self.qx, self.qy, self.leave = ref, qx, qy, leave
        n = len(qx)
        self.z, self.face = np.zeros(n), np.full(n, -1)
        self.b, self.br = np.zeros(n), np.zeros(n)
        self.first = {}             # event -> the first sample where it happened
        z0 = float(start[2])
        foot, disk = self._entries(np.array([0]))
        face0 = self._row_of(int(start[3]), foot[0])
        self.z[0], self.face[0] = z0, face0
        z, _, how = self._floor(z0, foot[0], face0)
        b = z0 if how == "edge" else max(z0, z)
        self.b[0], self.br[0] = b, ref.raised(b, disk[0])
        self.held = {f: d for f, d in self._band(np.array([0]))[0][0]}

    def _row_of(self, face, entries):
        """The row (of Faces) of scene face ``face`` the body stands on: of a fanned
        polygon, its highest triangle under the foot."""
        if face < 0:
            return face
        rows = np.flatnonzero(self.ref.f.of == face)
        under = [(hi, f) for f, _, hi in entries if f in rows]
        return max(under)[1] if under else int(rows[0])

    def run(self):
        n, i, chunk = len(self.qx), 1, 16
        while i < n:
            j = min(n, i + chunk)
            chunk = min(2 * chunk, 256)
            reached = self._floors(i, j)
            hit = self._scan(i, reached)
            if hit is not None:
                return self._result(hit[0] - 1, hit[1])
            if reached < j:
                return self._result(reached - 1, -1)
            i = j
        return self._result(n - 1, None)

    def _entries(self, idx):
        ref = self.ref
        qx, qy = self.qx[idx], self.qy[idx]
        foot = ref.floor_entries(qx, qy, ref.foot)
        disk = ref.floor_entries(qx, qy, ref.r) if ref.r > 0 else [[] for _ in idx]
        return foot, disk

    def _floor(self, z, entries, current):
        """(height, face, how) of rule 1/5 from floor z: how is 'floor', 'teleported',
        'outside' or 'edge' (no floor: the move stops)."""
        step = self.ref.av.step_height
        reach = [(min(hi, z + step), f) for f, lo, hi in entries if lo <= z + step]
        if reach:
            best = max(h for h, _ in reach)
            ties = {f: h for h, f in reach if h >= best - 1e-9}
            face = current if current in ties else max(ties)
            return ties[face], face, "floor"
        if not self.leave:
            return z, -1, "edge"
        if entries:
            lo, face, hi = min((lo, f, hi) for f, lo, hi in entries)
            return min(hi, lo + step), face, "teleported"
        return z, -1, "outside"

    def _climbed(self, z, face, how, entries):
        """The floor a chain of floors under the foot leads to from (z, face), each within
        a step of the one before: the rules are continuous, so past the start the floor
        just before a sample is the chain's top, not its next link (a roof's valley: 9 cm
        up to one face under the foot, 17 more to another)."""
        for _ in range(CHAIN):
            if how != "floor":
                break
            higher, next_face, how = self._floor(z, entries, face)
            if how != "floor" or higher <= z + 1e-9:
                break
            z, face = higher, next_face
        return z, face

    def _before(self, s, entries):
        """z just before sample s: the following face's own floor there."""
        ref, f = self.ref, int(self.face[s - 1])
        z = float(self.z[s - 1])
        if f < 0:
            return z
        if ref.r == 0:
            h = float(ref.f.height(f, self.qx[s], self.qy[s]))
            return min(max(h, ref.f.zmin[f]), ref.f.zmax[f])
        for g, _, hi in entries:
            if g == f:
                return min(hi, z + ref.av.step_height)
        return z

    def _floors(self, i, j):
        """Floors of samples i..j-1; returns the first sample not reached (edge or
        drop)."""
        ref, av = self.ref, self.ref.av
        foot, disk = self._entries(np.arange(i, j))
        for m, s in enumerate(range(i, j)):
            zb = self._before(s, foot[m])
            f1 = int(self.face[s - 1])
            z2, f2, how = self._floor(zb, foot[m], f1)
            if how == "edge":
                return s
            z2, f2 = self._climbed(z2, f2, how, foot[m])
            if how == "teleported":
                self._mark("teleported", s)
            if av.max_drop is not None and zb - z2 > av.max_drop:
                return s
            if f2 != f1:
                slack = 0.001
                if f1 >= 0 and f2 >= 0:
                    # a plane reaches a sample's length past a crease before the next
                    # face takes over: that is no step
                    slack += ref.spacing * (ref.f.slope[f1] + ref.f.slope[f2])
                if z2 - zb > slack:
                    self._mark("stepped", s)
                elif zb - z2 > slack:
                    self._mark("fell", s)
            b = max(zb, z2)
            self.z[s], self.face[s], self.b[s] = z2, f2, b
            self.br[s] = ref.raised(b, disk[m])
        return j

    def _mark(self, event, s):
        self.first.setdefault(event, s)

    def _band(self, idx, crossed=False):
        """Per sample of idx: [(face, d_p)] of the faces that break rule 3 or 4 (d_p = 0
        for a wall crossed on the way there with r == 0), and whether the body is
        crouched there."""
        ref = self.ref
        qx, qy = self.qx[idx], self.qy[idx]
        kind = ref.f.valid if ref.r > 0 else ref.f.valid & ~ref.f.vertical
        si, fi = ref.pairs(qx, qy, ref.r, kind)
        b, br = self.b[idx][si], self.br[idx][si]
        args = (qx[si], qy[si], fi, b, br)
        d = ref.nearest(*args, ref.top)
        crouching = ref.av.crouch_clearance is not None
        crouch = np.isfinite(ref.nearest(*args, ref.av.clearance)) if crouching \
            else np.zeros(len(fi), bool)
        if crossed and ref.r == 0:
            # the move between the sample before and this one, against the walls
            px, py = self.qx[idx - 1], self.qy[idx - 1]
            ws, wf = ref.pairs((px + qx) / 2, (py + qy) / 2, ref.spacing, ref.f.vertical)
            ws, wf = self._swept(idx, ws, wf)
            # the body crosses at the higher of the floors on either side (rule 3's b)
            b = np.maximum(self.b[idx - 1], self.b[idx])[ws]
            args = (px[ws], py[ws], qx[ws], qy[ws], wf, b)
            hit = ref.crossings(*args, ref.top)
            hit_c = ref.crossings(*args, ref.av.clearance) if crouching else hit & False
            si = np.concatenate([si, ws])
            fi = np.concatenate([fi, wf])
            d = np.concatenate([d, np.where(hit, 0.0, np.inf)])
            crouch = np.concatenate([crouch, hit_c])
        block = np.isfinite(d)
        return (_group(si[block], len(idx), fi[block], d[block]),
                np.bincount(si[crouch], minlength=len(idx)) > 0)

    def _swept(self, idx, ws, wf):
        """Keep the (sample, wall) pairs whose wall box meets the box of the step to
        that sample."""
        f = self.ref.f
        px, py = self.qx[idx - 1][ws], self.qy[idx - 1][ws]
        qx, qy = self.qx[idx][ws], self.qy[idx][ws]
        keep = ((f.lo[wf, 0] <= np.maximum(px, qx)) & (f.hi[wf, 0] >= np.minimum(px, qx))
                & (f.lo[wf, 1] <= np.maximum(py, qy)) & (f.hi[wf, 1] >= np.minimum(py, qy)))
        return ws[keep], wf[keep]

    def _scan(self, i, j):
        """(sample, face) of the first stop by rules 3, 4 and 6 among samples i..j-1."""
        if j <= i:
            return None
        per_sample, crouched = self._band(np.arange(i, j), crossed=True)
        for m, s in enumerate(range(i, j)):
            found = {}
            for f, d in per_sample[m]:
                found[f] = min(d, found.get(f, math.inf))
            stops = [f for f, d in found.items()
                     if f not in self.held or d < self.held[f] - NEARER]
            if stops:
                return s, min(stops)
            for f in [f for f in self.held if f not in found]:
                del self.held[f]
            if crouched[m]:
                self._mark("crouched", s)
        return None

    def _eye(self, s):
        """The eye height over the feet at sample s (rule 7)."""
        ref, av = self.ref, self.ref.av
        if av.crouch_clearance is None:
            return av.eye_height
        idx = np.array([s])
        qx, qy = self.qx[idx], self.qy[idx]
        kind = ref.f.valid if ref.r > 0 else ref.f.valid & ~ref.f.vertical
        si, fi = ref.pairs(qx, qy, ref.r, kind)
        args = (qx[si], qy[si], fi, self.b[idx][si], self.br[idx][si])

        def crouched_under(top):
            return np.isfinite(ref.nearest(*args, top)).any()

        if not crouched_under(av.clearance):
            return av.eye_height
        if crouched_under(av.crouch_clearance):
            return av.lowest_eye
        # the free height G is the lowest top that some face part reaches under
        lo, hi = av.crouch_clearance, av.clearance
        for _ in range(30):
            mid = (lo + hi) / 2
            lo, hi = (lo, mid) if crouched_under(mid) else (mid, hi)
        return max(av.lowest_eye, av.eye_height - (av.clearance - hi))

    def _result(self, s, blocked_by):
        x, y = float(self.qx[s]), float(self.qy[s])
        z, face = float(self.z[s]), int(self.face[s])
        face = int(self.ref.f.of[face]) if face >= 0 else face
        if blocked_by is not None and blocked_by >= 0:
            blocked_by = int(self.ref.f.of[blocked_by])
        eye = self._eye(s)
        if blocked_by is not None:
            return Move(x, y, z, face, "blocked", blocked_by, eye)
        if face < 0:
            return Move(x, y, z, face, "outside", None, eye)
        for event in EVENTS:
            if self.first.get(event, math.inf) <= s:
                return Move(x, y, z, face, event, None, eye)
        return Move(x, y, z, face, "moved", None, eye)
