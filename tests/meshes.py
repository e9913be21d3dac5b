"""Test meshes: a minimal OBJ reader for the Recast levels, and random obstacle scenes."""

from pathlib import Path

import numpy as np

from navcell.scene import SceneMesh
from navcell.scenes import SceneBuilder

RECAST = Path(__file__).resolve().parent.parent.parent / "shared" / "scenes" / "recast"


def read_obj(path):
    """Vertices and polygons of an OBJ, Y up turned Z up as Blender's importer does."""
    verts, polys = [], []
    for line in Path(path).read_text().splitlines():
        parts = line.split()
        if not parts:
            continue
        if parts[0] == "v":
            x, y, z = (float(v) for v in parts[1:4])
            verts.append((x, -z, y))
        elif parts[0] == "f":
            idx = [int(p.split("/")[0]) for p in parts[1:]]
            polys.append([i - 1 if i > 0 else len(verts) + i for i in idx])
    return SceneMesh(np.array(verts), polys)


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
