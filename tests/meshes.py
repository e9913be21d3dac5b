"""Test meshes: the Recast levels and real buildings kept in tests/data (each folder's
SOURCE.md says where they come from and under which licence), and random obstacle scenes."""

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
