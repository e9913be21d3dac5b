"""Test meshes: the Recast levels and real buildings kept in tests/data (each folder's
SOURCE.md says where they come from and under which licence), and random obstacle scenes."""

import math
from pathlib import Path

import numpy as np

from navcell.objfile import read_obj  # noqa: F401  (tests import it from here)
from navcell.scene import SceneMesh
from navcell.scenes import SceneBuilder

DATA = Path(__file__).resolve().parent / "data"
RECAST = DATA / "recast"
REAL = DATA / "real"
BUILT = DATA / "built"


def random_course(rng, size=12.0):
    """Ground plus a random mix of blocks, curbs, beams, tables, ramps and walls."""
    b = SceneBuilder().floor(0, 0, size, size)
    for _ in range(int(rng.integers(3, 10))):
        x, y = rng.uniform(0.5, size - 3, 2)
        w, d = rng.uniform(0.4, 3, 2)
        kind = int(rng.integers(0, 5))
        if kind == 0:
            b.box(x, y, x + w, y + d, 0, float(rng.choice([0.1, 0.2, 0.28, 0.5, 1.0, 2.5])))
        elif kind == 1:
            b.box(x, y, x + w, y + d, float(rng.uniform(0.6, 1.9)), float(rng.uniform(1.95, 2.2)),
                  bottom=True)
        elif kind == 2:
            b.ramp(x, y, x + w, y + d, 0, float(rng.uniform(0.2, 2.0)))
        elif kind == 3:
            b.wall(x, y, x + w, y + rng.uniform(-1, 1), 0, float(rng.uniform(0.2, 2.5)))
        else:
            b.box(x, y, x + w, y + d, 0, float(rng.uniform(0.05, 0.35)))
    return b.mesh()


def wall_course(rng, size=8.0):
    """Ground plus walls out of the cells: freestanding ones at any angle, low and high,
    some hung in the air, and slabs bigger than pieces.LOOSE_SIZE with a parapet on one
    edge (its wall on the slab's outline)."""
    b = SceneBuilder().floor(0, 0, size, size)
    for _ in range(16):
        x, y = rng.uniform(0.5, size - 0.5, 2)
        angle = float(rng.choice([0.0, math.pi / 2, rng.uniform(0, math.pi)]))
        length = rng.uniform(0.2, 3)
        z0 = float(rng.choice([0.0, 0.0, rng.uniform(0.2, 1.5)]))
        z1 = z0 + float(rng.choice([rng.uniform(0.05, 0.4), rng.uniform(0.4, 2.5)]))
        b.wall(x, y, x + length * math.cos(angle), y + length * math.sin(angle), z0, z1)
    for _ in range(4):
        x, y = rng.uniform(0.5, size - 3.5, 2)
        w, d = rng.uniform(1.6, 3, 2)
        z = float(rng.uniform(0.1, 0.3))
        b.box(x, y, x + w, y + d, 0, z)
        b.wall(x, y, x + w, y, z, z + float(rng.uniform(0.1, 1.1)))
    return b.mesh()


def loose_course(rng, size=8.0, sides=True):
    """Ground plus small plates in the air or low down, with steep sides to the ground
    (frusta) on about half of them if ``sides``, and stairs: walkable pieces under
    pieces.LOOSE_SIZE whose outlines no cell edge follows."""
    b = SceneBuilder().floor(0, 0, size, size)
    for _ in range(14):
        x, y = rng.uniform(0.5, size - 1.5, 2)
        w, d = rng.uniform(0.15, 1.3, 2)
        z = float(rng.choice([rng.uniform(0.05, 0.35), rng.uniform(0.3, 2.2)]))
        top = [(x, y, z), (x + w, y, z), (x + w, y + d, z), (x, y + d, z)]
        b.face(*top)
        if rng.random() < 0.5 and sides:
            e = z * rng.uniform(0.2, 0.6)      # sides steeper than the avatars walk
            foot = [(x - e, y - e, 0.0), (x + w + e, y - e, 0.0),
                    (x + w + e, y + d + e, 0.0), (x - e, y + d + e, 0.0)]
            for i in range(4):
                j = (i + 1) % 4
                b.face(foot[i], foot[j], top[j], top[i])
    x, y = rng.uniform(0.5, size - 3, 2)
    b.stairs(float(x), float(y), 1.0, 6, 0.17, 0.28)
    return b.mesh()


def auditorium(rows=6, depth=0.9, riser=0.15):
    """A raked floor: stepped seating rows between two aisles ramping up 1:10 and 1:8,
    seats (0.45 high, backs 0.85) on the rows, handrails along the aisles, a stage 0.9
    high with steps, and a balcony whose soffit slopes over the back rows."""
    b = SceneBuilder().floor(-2, -6, 18, 0)
    length, top = rows * depth, rows * riser
    b.floor(-2, length, 18, length + 3, top)
    aisles = ((3.0, 4.2, 1 / 10), (11.8, 13.0, 1 / 8))
    for k in range(rows):
        for xa, xb in ((-2, 3.0), (4.2, 11.8), (13.0, 18)):
            b.new_object().box(xa, k * depth, xb, (k + 1) * depth, -0.1, (k + 1) * riser)
            z, y = (k + 1) * riser, k * depth + 0.35
            for x in [xa + 0.3 + 0.65 * s for s in range(int((xb - xa - 0.6) / 0.65))]:
                b.box(x, y, x + 0.55, y + 0.45, z + 0.35, z + 0.45, bottom=True)
                b.box(x, y + 0.45, x + 0.55, y + 0.52, z, z + 0.85)
    for xa, xb, slope in aisles:
        start = length - top / slope
        b.new_object().face((xa, start, 0), (xb, start, 0), (xb, length, top), (xa, length, top))
        rail = [(xa + 0.02, start, 0.9), (xa + 0.07, start, 0.9), (xa + 0.07, length, top + 0.9),
                (xa + 0.02, length, top + 0.9)]
        b.new_object().face(*rail)
        b.face(*[(x, y, z + 0.05) for x, y, z in reversed(rail)])
    b.new_object().box(0, -6, 16, -3, -0.1, 0.9)
    for s in range(5):
        b.box(7.0, -3, 9.0, -3 + (5 - s) * 0.28, -0.1, 0.15 * (s + 1))
    front, back = length - 2.0, length + 3
    low, high = 4 * riser + 2.1, top + 2.7
    b.new_object().face((-2, front, low), (-2, back, high), (18, back, high), (18, front, low))
    return b.mesh()


def noisy_ground(rng, size=8.0, spacing=0.3, noise=0.012):
    """Ground as a scan gives it: a triangulated grid with centimetres of noise over a
    gentle hill (every triangle its own plane, all one walkable patch), with a bench,
    a kerb, a wall and a ridge of steeper triangles 20 cm high."""
    b = SceneBuilder()
    n = int(size / spacing)

    def height(i, j):
        x, y = i * spacing, j * spacing
        hill = 0.25 * math.exp(-((x - 5.5) ** 2 + (y - 5.5) ** 2) / 4)
        ridge = 0.2 if i == n // 3 and n // 2 <= j <= n - 3 else 0.0
        return hill + ridge + float(rng.normal(0, noise / 3))

    z = [[height(i, j) for j in range(n + 1)] for i in range(n + 1)]
    for i in range(n):
        for j in range(n):
            p = [(a * spacing, c * spacing, z[a][c]) for a, c in
                 ((i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1))]
            b.face(p[0], p[1], p[2]).face(p[0], p[2], p[3])
    b.new_object().box(1.0, 5.0, 2.8, 5.45, 0.3, 0.45)               # a bench
    b.box(5.0, 1.0, 7.5, 1.3, -0.05, 0.12)                            # a kerb
    b.wall(6.5, 3.0, 6.5, 7.0, -0.05, 1.5)
    return b.mesh()


def exported(mesh):
    """``mesh`` as exporters give it: every polygon a fan of triangles, from a corner that
    turns from one polygon to the next (so a floor's triangles meet along diagonals both
    ways)."""
    triangles, owners = [], []
    for k, (polygon, owner) in enumerate(zip(mesh.polygons, mesh.object_ids.tolist())):
        corners = list(polygon)
        turn = k % len(corners)
        corners = corners[turn:] + corners[:turn]
        for i in range(1, len(corners) - 1):
            triangles.append((corners[0], corners[i], corners[i + 1]))
            owners.append(owner)
    return SceneMesh(mesh.vertices, triangles, owners)


def round_rail(b, a, c, radius, sides=12):
    """A round rail (or baluster) from point a to point c: its sides and both ends."""
    a, c = np.asarray(a, dtype=float), np.asarray(c, dtype=float)
    axis = (c - a) / np.linalg.norm(c - a)
    u = np.cross(axis, (0.0, 0.0, 1.0) if abs(axis[2]) < 0.9 else (1.0, 0.0, 0.0))
    u /= np.linalg.norm(u)
    v = np.cross(axis, u)
    ring = [radius * (math.cos(t) * u + math.sin(t) * v)
            for t in np.linspace(0, 2 * math.pi, sides, endpoint=False)]
    for p, q in zip(ring, ring[1:] + ring[:1]):
        b.face(a + p, a + q, c + q, c + p)
    b.face(*[a + p for p in reversed(ring)]).face(*[c + p for p in ring])
    return b


def flight(b, origin, width, treads, rise, going, nosing=0.0, open_risers=False, z0=0.0,
           along=(1.0, 0.0)):
    """Treads climbing from z0 along ``along`` (+x or +y) from ``origin``, ``width`` wide:
    solid to the tread below, or 4 cm slabs (open risers), each with a ``nosing``."""
    (x0, y0), (ux, uy) = origin, along
    for i in range(treads):
        z = z0 + (i + 1) * rise
        a0, a1 = i * going - nosing, (i + 1) * going
        xs = sorted((x0 + ux * a0, x0 + ux * a1)) if ux else (x0, x0 + width)
        ys = sorted((y0 + uy * a0, y0 + uy * a1)) if uy else (y0, y0 + width)
        b.new_object().box(xs[0], ys[0], xs[1], ys[1], z - (0.04 if open_risers else rise), z,
                           bottom=True)
    return b


def prism(b, ring, top, thickness):
    """A new object: the solid under the polygon ``ring`` (x, y, counter-clockwise) from
    height ``top`` down by ``thickness``."""
    low = top - thickness
    b.new_object()
    b.face(*[(x, y, top) for x, y in ring]).face(*[(x, y, low) for x, y in reversed(ring)])
    for (ax, ay), (cx, cy) in zip(ring, ring[1:] + ring[:1]):
        b.face((ax, ay, low), (cx, cy, low), (cx, cy, top), (ax, ay, top))
    return b


def _ray_exit(cx, cy, theta, x1, y0, y1):
    """Where the ray from c at angle theta leaves the box x <= x1, y0 <= y <= y1 (c on
    the box's left side)."""
    dx, dy = math.cos(theta), math.sin(theta)
    exits = []
    if dx > 1e-12:
        exits.append((x1 - cx) / dx)
    if dy > 1e-12:
        exits.append((y1 - cy) / dy)
    if dy < -1e-12:
        exits.append((y0 - cy) / dy)
    t = min(exits)
    return cx + t * dx, cy + t * dy


def stair_house(shape, rise, going, nosing=0.0, open_risers=False, storey=2.7, slab=0.25,
                headroom=2.0, width=1.0):
    """Two storeys joined by a stair as an exported house has it (triangles only): a
    straight flight along +x from (2, 0), or an L (a flight, a landing, a flight along
    +y), between stairwell walls, under an upper slab whose opening starts where the
    pitch line is ``headroom`` under it (the slab's edge over the flight: lower than the
    default avatar's clearance once the next tread is underfoot), with a handrail on the
    wall and a guard of balusters along the opening. Returns the mesh and the walk up
    it: waypoints from the ground floor to the upper floor."""
    risers = round(storey / rise)
    rise = storey / risers
    b = SceneBuilder().new_object().box(-4, -4, 12, 8, -0.3, 0.0, bottom=True)
    x0, y0, pitch = 2.0, 0.0, rise / going
    if shape == "straight":
        flight(b, (x0, y0), width, risers - 1, rise, going, nosing, open_risers)
        end = (x0 + (risers - 1) * going, y0 + width)
        walls = ((x0 - 0.5, y0 - 0.1, end[0], y0), (x0 - 0.5, end[1], end[0], end[1] + 0.1))
        walk = [(x0 - 1.5, y0 + width / 2), (end[0] + 1.5, y0 + width / 2)]
    else:
        first = risers // 2
        landing = x0 + (first - 1) * going
        flight(b, (x0, y0), width, first - 1, rise, going, nosing, open_risers)
        b.new_object().box(landing, y0, landing + width, y0 + width, first * rise - 0.2,
                           first * rise, bottom=True)
        flight(b, (landing, y0 + width), width, risers - first - 1, rise, going, nosing,
               open_risers, z0=first * rise, along=(0.0, 1.0))
        end = (landing + width, y0 + width + (risers - first - 1) * going)
        walls = ((x0 - 0.5, y0 - 0.1, end[0], y0), (end[0], y0 - 0.1, end[0] + 0.1, end[1]))
        centre = landing + width / 2
        walk = [(x0 - 1.5, y0 + width / 2), (centre, y0 + width / 2), (centre, end[1] + 1.5)]
    opening = (min(x0 + (storey - slab - headroom) / pitch, end[0] - going), y0, *end)
    for box in ((-4, -4, opening[0], 8), (opening[2], -4, 12, 8), (opening[0], -4, opening[2], y0),
                (opening[0], opening[3], opening[2], 8)):
        b.new_object().box(*box, storey - slab, storey, bottom=True)
    for wall in walls:
        b.new_object().box(*wall, 0.0, storey - slab, bottom=True)
    round_rail(b.new_object(), (x0, y0 + 0.06, 0.9), (x0 + (risers - 1) * going, y0 + 0.06,
                                                    0.9 + (risers - 1) * rise), 0.025)
    if shape == "straight":         # the guard along the opening's open side
        for x in np.arange(opening[0] + 0.06, opening[2], 0.12):
            round_rail(b, (x, end[1] + 0.05, storey), (x, end[1] + 0.05, storey + 0.9), 0.015,
                       sides=8)
    return exported(b.mesh()), walk


def u_stair_house(rise, going, first, winders, nosing=0.0, open_risers=False, storey=2.7,
                  slab=0.25, headroom=2.0, width=1.0, gap=0.1):
    """Two storeys joined by a U stair with winders, as an exported house has it: a
    flight of ``first`` treads along +x from (2, 0), ``winders`` fanned round the inner
    end of the wall between the flights (a half turn), and a flight back along -x beside
    the first, up to the upper floor. The flights are walled in, the first with a
    handrail; a guard of balusters stands on the wall between them. The upper floor
    reaches over the first flight to where its pitch line is ``headroom`` under the
    slab. Returns the mesh and the walk up it (see stair_house)."""
    risers = round(storey / rise)
    rise, second = storey / risers, risers - 1 - first - winders
    b = SceneBuilder().new_object().box(-4, -4, 14, 8, -0.3, 0.0, bottom=True)
    x0, turn, far = 2.0, 2.0 + first * going, 2 * width + gap
    flight(b, (x0, 0.0), width, first, rise, going, nosing, open_risers)
    centre = (turn, width + gap / 2)
    corners = [(turn + width, 0.0), (turn + width, far)]
    for k in range(winders):
        t0, t1 = (math.pi * (k / winders - 0.5), math.pi * ((k + 1) / winders - 0.5))
        ring = [centre, _ray_exit(*centre, t0, turn + width, 0.0, far)]
        ring += [c for c in corners if t0 < math.atan2(c[1] - centre[1], c[0] - turn) < t1]
        ring.append(_ray_exit(*centre, t1, turn + width, 0.0, far))
        z = (first + k + 1) * rise
        prism(b, ring, z, 0.04 if open_risers else z)
    for i in range(second):
        z = (first + winders + i + 1) * rise
        b.new_object().box(turn - (i + 1) * going, width + gap, turn - i * going + nosing, far,
                           z - (0.04 if open_risers else rise), z, bottom=True)
    arrive = turn - second * going          # where the second flight reaches the upper floor
    opening = min(x0 + (storey - slab - headroom) * going / rise, arrive)
    for box in ((-4, -4, opening, 8), (opening, width, arrive, far), (arrive, far, 14, 8),
                (arrive, -4, 14, 0.0), (turn + width, -4, 14, 8)):
        if box[0] < box[2] and box[1] < box[3]:
            b.new_object().box(*box, storey - slab, storey, bottom=True)
    for wall in ((x0 - 0.5, width, turn, width + gap), (x0 - 0.5, -0.1, turn + width, 0.0),
                 (turn + width, -0.1, turn + width + 0.1, far + 0.1),
                 (arrive, far, turn + width, far + 0.1)):
        b.new_object().box(*wall, 0.0, storey - slab, bottom=True)
    round_rail(b.new_object(), (x0, 0.06, 0.9), (turn, 0.06, 0.9 + first * rise), 0.025)
    b.new_object()
    for x in np.arange(opening + 0.06, turn, 0.12):
        round_rail(b, (x, centre[1], storey - slab), (x, centre[1], storey + 0.9), 0.015, sides=8)
    # the way: along the first flight, round the winders a hand's width outside the
    # middle of the treads, back along the second flight onto the upper floor
    middle = width / 2 + gap / 2 + 0.15
    walk = [(x0 - 1.5, width / 2), (turn - 0.05, width / 2)]
    walk += [(turn + middle * math.cos(t), centre[1] + middle * math.sin(t))
             for t in np.linspace(-math.pi / 2, math.pi / 2, 7)[1:-1]]
    walk += [(turn - 0.05, far - width / 2), (arrive - 1.5, far - width / 2)]
    return exported(b.mesh()), walk
