"""Test meshes: the Recast levels and real buildings kept in tests/data (each folder's
SOURCE.md says where they come from and under which licence), and random obstacle scenes."""

import math
from pathlib import Path

from navcell.objfile import read_obj  # noqa: F401  (tests import it from here)
from navcell.scenes import SceneBuilder

DATA = Path(__file__).resolve().parent / "data"
RECAST = DATA / "recast"
REAL = DATA / "real"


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
