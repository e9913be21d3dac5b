"""``python -m navcell.bench``: one table of build and walk costs, with Blender's ray casts
measured in the same process on the same scenes for comparison.

Not part of the test run; numbers depend on the machine.
"""

import argparse
import math
import statistics
import time
from pathlib import Path

import numpy as np

from .build import build
from .objfile import read_obj
from .paper import main as paper_tables
from .scene import Avatar
from .scenes import random_boxes
from .walker import Walker

# the test meshes of the repository (tests/data/*/SOURCE.md)
DATA = Path(__file__).resolve().parent.parent / "tests" / "data"
FRAMES = 3000
SPEED = 1.4
HZ = 60


def scenes(sizes):
    for n in sizes:
        yield f"boxes {n // 1000}k", random_boxes(n)
    for name in ("nav_test", "dungeon", "undulating"):
        path = DATA / "recast" / f"{name}.obj"
        if path.exists():
            yield f"recast {name}", read_obj(path)


def scene_bytes(scene):
    """The scene's own arrays: float64 vertices, int64 indices and polygon offsets."""
    return scene.vertices.nbytes + 8 * len(scene.corners) + 8 * (scene.face_count + 1)


def tour(walker, scene, rng):
    """3,000 frames at walking speed: straight on, turning when stopped or every 4 s."""
    lo, hi = scene.vertices[:, :2].min(axis=0), scene.vertices[:, :2].max(axis=0)
    for _ in range(1000):
        # start on a floor, clear of obstacles (a body inside its radius cannot move)
        x, y = rng.uniform(lo, hi)
        if walker.place(x, y).face >= 0 and walker.move(x + 0.01, y).event != "blocked":
            break
    heading = rng.uniform(0, 2 * math.pi)
    times, crossed = [], 0
    stride = SPEED / HZ
    for frame in range(FRAMES):
        if frame % (4 * HZ) == 0:
            heading = rng.uniform(0, 2 * math.pi)
        x, y, _ = walker.position
        tx, ty = x + stride * math.cos(heading), y + stride * math.sin(heading)
        start = time.perf_counter()
        step = walker.move(tx, ty)
        times.append(time.perf_counter() - start)
        crossed += step.cells_crossed
        if step.event == "blocked":
            heading = rng.uniform(0, 2 * math.pi)
    return statistics.median(times) * 1e6, crossed / FRAMES


def incremental_start(scene, rng):
    """(seconds for an incremental build + place + first move, share of face edges
    inserted after 200 more frames of walking)."""
    lo, hi = scene.face_lo.min(axis=0), scene.face_hi.max(axis=0)
    started = time.perf_counter()
    cells = build(scene, Avatar(), incremental=True)
    walker = Walker(cells)
    x, y = rng.uniform(lo, hi)
    walker.place(x, y)
    walker.move(x + 0.01, y)
    seconds = time.perf_counter() - started
    heading = rng.uniform(0, 2 * math.pi)
    for frame in range(200):
        if frame % 60 == 0:
            heading = rng.uniform(0, 2 * math.pi)
        x, y, _ = walker.position
        walker.move(x + SPEED / HZ * math.cos(heading), y + SPEED / HZ * math.sin(heading))
    stats = cells.stats()
    return seconds, stats["face_edges_inserted"] / stats["face_edges"]


def blender_costs(scene, rng):
    """(BVHTree.FromPolygons s, median us of BVHTree.ray_cast, of scene.ray_cast)."""
    try:
        import bpy
        from mathutils import Vector
        from mathutils.bvhtree import BVHTree
    except ImportError:
        return None
    verts = scene.vertices.tolist()
    polys = scene.polygons.tolist()
    started = time.perf_counter()
    tree = BVHTree.FromPolygons(verts, polys)
    from_polygons = time.perf_counter() - started
    bpy.ops.wm.read_factory_settings(use_empty=True)
    mesh = bpy.data.meshes.new("bench")
    mesh.from_pydata(verts, [], polys)
    mesh.update()
    obj = bpy.data.objects.new("bench", mesh)
    bpy.context.scene.collection.objects.link(obj)
    depsgraph = bpy.context.evaluated_depsgraph_get()
    lo, hi = scene.vertices.min(axis=0), scene.vertices.max(axis=0)
    down = Vector((0.0, 0.0, -1.0))
    origins = [Vector((x, y, hi[2] + 1.0)) for x, y in rng.uniform(lo[:2], hi[:2], (2000, 2))]
    bvh_times, scene_times = [], []
    for origin in origins:
        start = time.perf_counter()
        tree.ray_cast(origin, down)
        bvh_times.append(time.perf_counter() - start)
        start = time.perf_counter()
        bpy.context.scene.ray_cast(depsgraph, origin, down)
        scene_times.append(time.perf_counter() - start)
    bpy.data.objects.remove(obj)
    bpy.data.meshes.remove(mesh)
    return from_polygons, statistics.median(bvh_times) * 1e6, statistics.median(scene_times) * 1e6


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m navcell.bench", description=__doc__)
    parser.add_argument("what", nargs="?", choices=("costs", "paper"), default="costs",
                        help="costs: build and walk costs against Blender's (default); "
                             "paper: the paper's tables, ours next to its own")
    parser.add_argument("--sizes", type=int, nargs="*", default=[1000, 10000, 100000],
                        help="random-box scene sizes in faces (default: 1k 10k 100k)")
    args = parser.parse_args(argv)
    if args.what == "paper":
        paper_tables()
        return
    rng = np.random.default_rng(1)
    columns = ("scene", "faces", "cells", "cell edges", "cells/face", "build s",
               "BVH build s", "build/BVH", "nbytes/scene", "move us", "crossed/frame",
               "BVH ray us", "scene ray us", "move/scene ray", "incremental start s",
               "start/build", "inserted after 200 frames")
    print("| " + " | ".join(columns) + " |")
    print("|" + "|".join("---" for _ in columns) + "|")
    for name, scene in scenes(args.sizes):
        cells = build(scene, Avatar())
        stats = cells.stats()
        move_us, per_frame = tour(Walker(cells), scene, rng)
        start_seconds, inserted = incremental_start(scene, rng)
        blender = blender_costs(scene, rng)
        if blender is None:
            bvh_build, bvh_us, scene_us = (math.nan,) * 3
        else:
            bvh_build, bvh_us, scene_us = blender
        row = (name, stats["faces"], stats["cells"], stats["cell_edges"],
               f"{stats['cells'] / stats['faces']:.2f}", f"{stats['build_seconds']:.2f}",
               f"{bvh_build:.3f}", f"{stats['build_seconds'] / bvh_build:.0f}",
               f"{stats['nbytes'] / scene_bytes(scene):.2f}", f"{move_us:.1f}",
               f"{per_frame:.3f}", f"{bvh_us:.1f}", f"{scene_us:.1f}",
               f"{move_us / scene_us:.2f}", f"{start_seconds:.3f}",
               f"{start_seconds / stats['build_seconds']:.1%}", f"{inserted:.1%}")
        print("| " + " | ".join(str(v) for v in row) + " |", flush=True)


if __name__ == "__main__":
    main()
