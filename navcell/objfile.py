"""A small Wavefront OBJ reader (vertices and faces only), for benchmarks and tests.

OBJ files are usually Y up; Blender's importer (forward -Z, up Y) maps (x, y, z) to
(x, -z, y), and so does this reader, so walks agree with what File > Import shows.
"""

from pathlib import Path

import numpy as np

from .scene import SceneMesh


def read_obj(path, y_up=True):
    verts, polys = [], []
    for number, kind, parts in _records(path):
        if kind == "v":
            try:
                x, y, z = (float(v) for v in parts[:3])
            except ValueError:
                raise ValueError(f"{path}:{number}: bad vertex line "
                                 f"{' '.join(['v', *parts])!r}") from None
            verts.append((x, -z, y) if y_up else (x, y, z))
        elif kind == "f":
            try:
                idx = [int(p.split("/")[0]) for p in parts]
            except ValueError:
                raise ValueError(f"{path}:{number}: bad face line "
                                 f"{' '.join(['f', *parts])!r}") from None
            polys.append([i - 1 if i > 0 else len(verts) + i for i in idx])
    return SceneMesh(np.array(verts, dtype=np.float64).reshape(-1, 3), polys)


def vertex_lines(path):
    """(line number, coordinates) of each vertex line whose coordinates are numbers."""
    for number, kind, parts in _records(path):
        if kind == "v":
            try:
                yield number, tuple(float(v) for v in parts[:3])
            except ValueError:
                continue


def _records(path):
    with open(Path(path), encoding="utf-8", errors="replace") as f:
        for number, line in enumerate(f, 1):
            parts = line.split()
            if parts:
                yield number, parts[0], parts[1:]
