"""Procedural scenes: building blocks, the paper's objects, random boxes and a demo building.

Used by the demo, the benchmark and the tests. Every builder appends to one
``SceneBuilder`` whose ``mesh()`` gives a ``SceneMesh``; each call may start a new object.
"""

import math

import numpy as np

from .scene import SceneMesh


class SceneBuilder:
    def __init__(self):
        self.vertices = []
        self.polygons = []
        self.object_ids = []
        self.object = 0

    def new_object(self):
        self.object += 1
        return self

    def face(self, *points):
        base = len(self.vertices)
        self.vertices.extend(tuple(map(float, p)) for p in points)
        self.polygons.append(tuple(range(base, base + len(points))))
        self.object_ids.append(self.object)
        return self

    def mesh(self):
        return SceneMesh(np.array(self.vertices, dtype=np.float64).reshape(-1, 3),
                         self.polygons, np.array(self.object_ids, dtype=np.int64))

    # ----- blocks ---------------------------------------------------------------------
    def floor(self, x0, y0, x1, y1, z=0.0):
        return self.face((x0, y0, z), (x1, y0, z), (x1, y1, z), (x0, y1, z))

    def wall(self, x0, y0, x1, y1, z0, z1):
        """A vertical rectangle from (x0, y0) to (x1, y1)."""
        return self.face((x0, y0, z0), (x1, y1, z0), (x1, y1, z1), (x0, y0, z1))

    def box(self, x0, y0, x1, y1, z0, z1, bottom=False):
        """An axis-aligned box sharing its 8 corners: top, four sides and, if asked, the
        bottom."""
        base = len(self.vertices)
        self.vertices.extend((float(x), float(y), float(z)) for z in (z0, z1)
                             for x, y in ((x0, y0), (x1, y0), (x1, y1), (x0, y1)))
        faces = [(4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7)]
        if bottom:
            faces.append((0, 3, 2, 1))
        for f in faces:
            self.polygons.append(tuple(base + i for i in f))
            self.object_ids.append(self.object)
        return self

    def ramp(self, x0, y0, x1, y1, z0, z1):
        """A slope rising along +x from z0 at x0 to z1 at x1."""
        return self.face((x0, y0, z0), (x1, y0, z1), (x1, y1, z1), (x0, y1, z0))

    def stairs(self, x0, y0, width, steps, rise, going, z0=0.0):
        """A straight flight climbing along +x: treads and risers, solid to the ground."""
        for i in range(steps):
            x = x0 + i * going
            self.box(x, y0, x + going, y0 + width, z0, z0 + (i + 1) * rise)
        return self

    def spiral(self, cx, cy, inner, outer, steps, rise, turn=2 * math.pi, z0=0.0):
        """The paper's spiral staircase (Figure 5): wedge steps around a column."""
        for i in range(steps):
            a0, a1 = turn * i / steps, turn * (i + 1) / steps
            z = z0 + (i + 1) * rise
            pts = [(cx + r * math.cos(a), cy + r * math.sin(a))
                   for r, a in ((inner, a0), (outer, a0), (outer, a1), (inner, a1))]
            self.face(*[(x, y, z) for x, y in pts])
            self.face((*pts[0], z - rise), (*pts[1], z - rise), (*pts[1], z), (*pts[0], z))
            self.face((*pts[2], z - rise), (*pts[3], z - rise), (*pts[3], z), (*pts[2], z))
        return self

    def arch(self, x0, y0, width, span, height, thickness, segments=8):
        """The paper's arch (Figure 6): two piers and a curved deck over a gap along +x."""
        piers = thickness
        self.box(x0, y0, x0 + piers, y0 + width, 0, height)
        self.box(x0 + piers + span, y0, x0 + 2 * piers + span, y0 + width, 0, height)
        for i in range(segments):
            u0, u1 = i / segments, (i + 1) / segments
            xa, xb = x0 + piers + span * u0, x0 + piers + span * u1
            za = height + thickness * math.sin(math.pi * u0)
            zb = height + thickness * math.sin(math.pi * u1)
            self.face((xa, y0, za), (xb, y0, zb), (xb, y0 + width, zb), (xa, y0 + width, za))
            self.face((xa, y0, za - thickness), (xa, y0 + width, za - thickness),
                      (xb, y0 + width, zb - thickness), (xb, y0, zb - thickness))
        return self

    def pyramid(self, cx, cy, base, levels, rise):
        """The paper's stepped pyramid (Figure 6): solid boxes stacked, smaller each level."""
        for i in range(levels):
            half = base / 2 * (levels - i) / levels
            self.box(cx - half, cy - half, cx + half, cy + half, i * rise, (i + 1) * rise)
        return self


def random_boxes(faces, seed=0, density=0.02, extent=None):
    """Table 1-like scenes: a ground plane and random boxes (five faces each), spread at
    ``density`` boxes per square unit, or over a square of side ``extent`` (the paper's
    worlds were all of one extent, so the larger ones were more cluttered)."""
    rng = np.random.default_rng(seed)
    boxes = max(1, (faces - 1) // 5)
    size = extent or math.sqrt(boxes / density)
    b = SceneBuilder().floor(0, 0, size, size)
    for _ in range(boxes):
        x, y = rng.uniform(0, size - 3, 2)
        w, d = rng.uniform(0.5, 3.0, 2)
        h = float(rng.choice([0.15, 0.25, 0.6, 1.0, 2.5]))
        b.new_object().box(x, y, x + w, y + d, 0, h)
    return b.mesh()


def demo_building():
    """Two storeys and a roof terrace: rooms with doors, a stair, a bridge over a hall."""
    b = SceneBuilder()
    storey = 3.4
    b.floor(-2, -2, 22, 14)                                  # the ground outside and in
    # outer walls of the ground floor, with a door in the south wall at x 2..3.2
    for x0, y0, x1, y1 in ((0, 0, 2, 0), (3.2, 0, 20, 0), (20, 0, 20, 12), (20, 12, 0, 12),
                           (0, 12, 0, 0)):
        b.new_object().wall(x0, y0, x1, y1, 0, storey)
    b.wall(2, 0, 3.2, 0, 2.1, storey)                         # lintel over the door
    # an inner wall with a door at y 5..6
    b.new_object().wall(8, 0, 8, 5, 0, storey).wall(8, 6, 8, 12, 0, storey)
    b.wall(8, 5, 8, 6, 2.1, storey)
    # a table and a low beam in the first room
    b.new_object().box(3, 7, 5, 8, 0.72, 0.76, bottom=True)
    b.new_object().box(1, 3.5, 6, 3.8, 1.5, 1.7, bottom=True)
    # the stair: 10 steps of 0.17 x 0.28 up to a landing at 1.7, then 10 more to 3.4
    b.new_object().stairs(10, 0.2, 1.2, 10, 0.17, 0.28)
    b.box(12.8, 0.2, 14.2, 1.4, 0, 1.7)
    b.stairs(14.2, 0.2, 1.2, 10, 0.17, 0.28, z0=1.7)
    # first floor: a slab over the west part and a gallery, with a hall open to below
    b.new_object().box(0, 0, 8, 12, storey - 0.2, storey, bottom=True)
    b.box(17, 0, 20, 12, storey - 0.2, storey, bottom=True)
    b.box(8, 0, 17, 0.2, storey - 0.2, storey, bottom=True)
    b.box(8, 1.4, 17, 2, storey - 0.2, storey, bottom=True)
    # a bridge across the hall, with railings
    b.new_object().box(8, 6, 17, 7.2, storey - 0.2, storey, bottom=True)
    b.wall(8, 6, 17, 6, storey, storey + 1.0).wall(17, 7.2, 8, 7.2, storey, storey + 1.0)
    # a ramp from the ground outside up to a terrace
    b.new_object().ramp(-2, 12.5, 4, 13.5, 0, 0.5)
    b.box(4, 12.5, 7, 13.5, 0, 0.5)
    return b.mesh()


DEMO_TOUR = [  # (x, y) waypoints for the demo building
    (2.6, -1.5),   # outside the south door
    (2.6, 1.0),    # through the door, under its lintel
    (2.6, 3.4),    # into the low beam: stopped a body radius short of it
    (7.0, 3.0),    # round the end of the beam
    (7.0, 5.5),
    (9.0, 5.5),    # through the inner door into the hall
    (9.5, 0.8),
    (17.5, 0.8),   # up the stair, over the landing, to the gallery at 3.4 m
    (18.5, 1.0),
    (18.5, 6.6),   # along the gallery
    (9.0, 6.6),    # across the bridge over the hall
    (4.0, 6.6),    # onto the west floor
]
