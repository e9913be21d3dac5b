"""``python -m navcell.bench``: the yardstick on real meshes, in four parts.

Build: the structure's size, build time against Blender's ``BVHTree.FromPolygons``, memory,
a save and load, an incremental start. Walk and check: a frame-by-frame tour's per-move
times against Blender's ray casts, and ``navcell.check``. Recast/Detour, side by side: the
navigation mesh users would pick instead, run by ``tools/recast/compare.mjs`` in node on
the same meshes. Where the time goes: cProfile of a build and of the slowest frames on
the real meshes. Scenes: random boxes, the Recast demo levels and the real meshes of
``tests/data``; the default avatar everywhere.

Not part of the test run; numbers depend on the machine. Targets are printed, not asserted.
"""

import argparse
import contextlib
import cProfile
import gc
import heapq
import io
import json
import math
import pstats
import shutil
import subprocess
import sys
import tempfile
import time
import tracemalloc
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .build import build
from .check import check
from .fileformat import dumps, loads
from .ifc import read_ifc
from .objfile import read_obj
from .optional import MissingDependency
from .paper import main as paper_tables
from .paper import table
from .scene import Avatar
from .scenes import random_boxes
from .walker import Walker

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "tests" / "data"   # the test meshes of the repository (tests/data/*/SOURCE.md)
RECAST = ROOT / "tools" / "recast"
SPEED, HZ = 1.4, 60             # walking pace (m/s) and frame rate of every tour
TURN_SECONDS = 4                # a tour turns at random this often, and when blocked
SEEDS = (1, 2, 3, 4, 5, 6)      # one tour start each
FRAMES = 3000                   # of each tour
START_TRIES = 1000              # random points tried for a start on a floor
RAYS = 2000                     # Blender ray casts timed per scene
PROBE_FRAMES = 120              # walked by a saved and loaded structure, and compared
INCREMENTAL_FRAMES = 200        # walked after an incremental start
RECAST_CELL = (0.125, 0.1)      # Recast's voxel (m): the radius 0.25 is 2 voxels, 0.3 is 3
RECAST_EDGE = 12.0              # RecastDemo's longest contour edge (m)
RECAST_TIMEOUT = 600            # seconds for one scene's node run
VOXEL_SLACK = 1e-9              # so that 0.3 m over 0.1 m voxels is 3, not 2.999...
CHECK_TIMES_BUILD = 5           # "a check within a few times the build"
BUILD_RUNS = 3                  # builds (and BVH builds, checks) timed at least: the best counts
TIMED_SECONDS = 0.5             # and more while they add up to less than this (short ones vary)
MOST_RUNS = 200                 # but no more runs than this
PROFILED = ("IFC duplex", "recast4j house")   # where the time goes, on the real meshes
PROFILE_LINES = 8               # functions listed per profile
SLOWEST = 30                    # frames of the tours profiled, the slowest


@dataclass
class Subject:
    """One row of every table: a scene and what the tables measured on it."""

    name: str
    scene: object
    building: bool = False      # an IFC building, held to a stricter cells/face
    cells: object = None
    starts: list = field(default_factory=list)   # (x, y, z) of each tour's start
    seeds: list = field(default_factory=list)    # the seed each start was found with
    measured: dict = field(default_factory=dict)


def subjects(sizes):
    """The rows, and notes on the scenes left out."""
    rows, notes = [], []
    for n in sizes:
        rows.append(Subject(f"boxes {n // 1000}k" if n % 1000 == 0 else f"boxes {n}",
                            random_boxes(n)))
    for name in ("nav_test", "dungeon", "undulating"):
        rows.append(Subject(f"recast {name}", read_obj(DATA / "recast" / f"{name}.obj")))
    try:
        rows.append(Subject("IFC duplex", read_ifc(DATA / "real" / "duplex.ifc"),
                            building=True))
    except MissingDependency as exc:
        notes.append(f"IFC duplex left out: {exc}")
    for name in ("recast4j_house", "recast4j_bridge"):
        rows.append(Subject(name.replace("_", " "), read_obj(DATA / "real" / f"{name}.obj")))
    return rows, notes


def scene_bytes(scene):
    """The scene's own arrays: float64 vertices, int64 indices and polygon offsets."""
    return scene.vertices.nbytes + 8 * len(scene.corners) + 8 * (scene.face_count + 1)


def walk(walker, rng, frames):
    """(step, seconds of the move) of each frame of a walk at SPEED from where ``walker``
    stands: straight on, turning at random when blocked and every TURN_SECONDS."""
    stride = SPEED / HZ
    heading = 0.0
    for frame in range(frames):
        if frame % (TURN_SECONDS * HZ) == 0:
            heading = rng.uniform(0, 2 * math.pi)
        x, y, _ = walker.position
        target = x + stride * math.cos(heading), y + stride * math.sin(heading)
        started = time.perf_counter()
        step = walker.move(*target)
        seconds = time.perf_counter() - started
        yield step, seconds
        if step.event == "blocked":
            heading = rng.uniform(0, 2 * math.pi)


def floor_start(cells, scene, rng):
    """(x, y, z) of a random point on a floor whose first move is not blocked (a body
    inside its radius of a wall cannot move), or None when none is found."""
    walker = Walker(cells)
    lo, hi = scene.vertices[:, :2].min(axis=0), scene.vertices[:, :2].max(axis=0)
    for _ in range(START_TRIES):
        x, y = rng.uniform(lo, hi)
        placed = walker.place(x, y)
        if placed.face >= 0 and walker.move(x + 0.01, y).event != "blocked":
            return placed.x, placed.y, placed.z
    return None


def tour_rng(seed):
    """The random turns of the tour from the start found with ``seed``."""
    return np.random.default_rng((seed, 1))


# ----- table 1: build --------------------------------------------------------------------
def peak_build_memory(scene):
    """Bytes allocated at the peak of a build, over what was allocated before it
    (tracemalloc: numpy reports its arrays to it)."""
    tracemalloc.start()
    try:
        before = tracemalloc.get_traced_memory()[0]
        build(scene, Avatar())
        return tracemalloc.get_traced_memory()[1] - before
    finally:
        tracemalloc.stop()


def bvh_build_seconds(scene):
    """Seconds of mathutils' ``BVHTree.FromPolygons`` on the scene (best_seconds, as the
    build's), None without bpy."""
    try:
        import bpy  # noqa: F401 (mathutils needs bpy imported first)
        from mathutils.bvhtree import BVHTree
    except ImportError:
        return None
    verts, polys = scene.vertices.tolist(), scene.polygons.tolist()
    return best_seconds(lambda: BVHTree.FromPolygons(verts, polys))


def best_seconds(run):
    """The least seconds of BUILD_RUNS calls of ``run``, or of as many as fit in
    TIMED_SECONDS (up to MOST_RUNS): a first call pays for warming caches, and a slow one
    for the machine's other work, which a timing of a millisecond feels most."""
    times = []
    while len(times) < BUILD_RUNS or (sum(times) < TIMED_SECONDS and len(times) < MOST_RUNS):
        started = time.perf_counter()
        run()
        times.append(time.perf_counter() - started)
    return min(times)


def probe(cells, start):
    """What a short walk from ``start`` does, step by step."""
    walker = Walker(cells)
    walker.place(*start)
    return [(s.x, s.y, s.z, s.event, s.face)
            for s, _ in walk(walker, np.random.default_rng(0), PROBE_FRAMES)]


def round_trip(cells, start):
    """'ok' when the structure, saved and loaded as npz and as json, walks like the
    original; else what went wrong. Also the size of the npz file."""
    expected = probe(cells, start)
    sizes = {}
    for kind in ("npz", "json"):
        raw = dumps(cells, kind)
        sizes[kind] = len(raw)
        if probe(loads(raw, kind), start) != expected:
            return f"{kind} walks differently", sizes["npz"]
    return "ok", sizes["npz"]


def incremental_start(scene, start):
    """(seconds for an incremental build + walker + place + first move, share of face
    edges inserted after INCREMENTAL_FRAMES more frames of walking)."""
    started = time.perf_counter()
    cells = build(scene, Avatar(), incremental=True)
    walker = Walker(cells)
    x, y, z = start
    walker.place(x, y, z)
    walker.move(x + 0.01, y)
    seconds = time.perf_counter() - started
    for _ in walk(walker, np.random.default_rng(0), INCREMENTAL_FRAMES):
        pass
    stats = cells.stats()
    return seconds, stats["face_edges_inserted"] / stats["face_edges"]


def measure_build(subject):
    scene = subject.scene
    subject.cells = build(scene, Avatar())
    stats = subject.cells.stats()
    for seed in SEEDS:
        start = floor_start(subject.cells, scene, np.random.default_rng(seed))
        if start is not None:
            subject.starts.append(start)
            subject.seeds.append(seed)
    m = subject.measured
    m.update(faces=stats["faces"], cells=stats["cells"],
             build=best_seconds(lambda: build(scene, Avatar())),
             bvh=bvh_build_seconds(scene), nbytes=stats["nbytes"])
    m["memory"] = peak_build_memory(scene) / scene_bytes(scene)
    m["nbytes/scene"] = stats["nbytes"] / scene_bytes(scene)
    m["cells/face"] = stats["cells"] / stats["faces"]
    m["build/BVH"] = None if m["bvh"] is None else m["build"] / m["bvh"]
    if subject.starts:
        m["round trip"], m["npz bytes"] = round_trip(subject.cells, subject.starts[0])
        m["incremental"], m["inserted"] = incremental_start(scene, subject.starts[0])
    return (subject.name, m["faces"], m["cells"], f"{m['cells/face']:.2f}",
            f"{m['build']:.2f}", number(m["bvh"], ".4f"), number(m["build/BVH"], ".0f"),
            f"{m['memory']:.1f}", f"{m['nbytes/scene']:.2f}", m.get("round trip", "no start"),
            number(m.get("incremental"), ".3f"), number(m.get("inserted"), ".1%"))


BUILD_COLUMNS = ("scene", "faces", "cells", "cells/face", "build s", "BVH build s",
                 "build/BVH", "peak memory/scene", "nbytes/scene", "save+load",
                 "incremental start s", f"inserted after {INCREMENTAL_FRAMES} frames")
BUILD_TARGETS = (
    ("cells/face <= 1.5 on IFC buildings, <= 2.0 on the others", "cells/face",
     lambda s, v: v <= (1.5 if s.building else 2.0)),
    ("build <= 50x BVH", "build/BVH", lambda s, v: v <= 50),
    ("peak memory growth <= 50x the scene's arrays", "memory", lambda s, v: v <= 50),
    ("nbytes <= 3x the scene's arrays", "nbytes/scene", lambda s, v: v <= 3),
)


# ----- table 2: walk and check -----------------------------------------------------------
def ray_cast_medians(scene, rng):
    """(median us of BVHTree.ray_cast, of scene.ray_cast) straight down from above at
    random points, or None without bpy."""
    try:
        import bpy
        from mathutils import Vector
        from mathutils.bvhtree import BVHTree
    except ImportError:
        return None
    verts = scene.vertices.tolist()
    polys = scene.polygons.tolist()
    tree = BVHTree.FromPolygons(verts, polys)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    mesh = bpy.data.meshes.new("bench")
    mesh.from_pydata(verts, [], polys)
    mesh.update()
    obj = bpy.data.objects.new("bench", mesh)
    bpy.context.scene.collection.objects.link(obj)
    depsgraph = bpy.context.evaluated_depsgraph_get()
    lo, hi = scene.vertices.min(axis=0), scene.vertices.max(axis=0)
    down = Vector((0.0, 0.0, -1.0))
    origins = [Vector((x, y, hi[2] + 1.0)) for x, y in rng.uniform(lo[:2], hi[:2], (RAYS, 2))]
    bvh_times, scene_times = [], []
    for origin in origins:
        started = time.perf_counter()
        tree.ray_cast(origin, down)
        bvh_times.append(time.perf_counter() - started)
        started = time.perf_counter()
        bpy.context.scene.ray_cast(depsgraph, origin, down)
        scene_times.append(time.perf_counter() - started)
    bpy.data.objects.remove(obj)
    bpy.data.meshes.remove(mesh)
    return np.median(bvh_times) * 1e6, np.median(scene_times) * 1e6


def tours(subject):
    """Per-move seconds over every frame of the tours from each start, and cell edges
    crossed per frame."""
    walkers = []
    for start in subject.starts:    # made before timing: a walker prepares indices
        walker = Walker(subject.cells)
        walker.place(*start)
        walkers.append(walker)
    times, crossed = [], 0
    gc.collect()    # the tours start from a collector with nothing pending (timeit turns it off)
    with full_collections() as pauses:
        for walker, seed in zip(walkers, subject.seeds):
            for step, seconds in walk(walker, tour_rng(seed), FRAMES):
                times.append(seconds)
                crossed += step.cells_crossed
    subject.measured["full collections"] = pauses
    return np.array(times), crossed / len(times)


@contextlib.contextmanager
def full_collections():
    """The seconds of each full pass of the garbage collector while in the block: it
    looks through every object of the process (Blender's too, with bpy imported), and
    the frame it falls in waits for it."""
    pauses, started = [], []

    def note(phase, info):
        if info["generation"] == 2:
            if phase == "start":
                started.append(time.perf_counter())
            elif started:
                pauses.append(time.perf_counter() - started.pop())

    gc.callbacks.append(note)
    try:
        yield pauses
    finally:
        gc.callbacks.remove(note)


def measure_walk(subject, notes):
    m = subject.measured
    if not subject.starts:
        notes.append(f"{subject.name}: no start on a floor in {START_TRIES} tries")
        return (subject.name, 0, *("" for _ in WALK_COLUMNS[2:]))
    times, per_frame = tours(subject)
    m["p50 us"] = np.percentile(times, 50) * 1e6
    m["p99 ms"], m["p99.9 ms"] = np.percentile(times, (99, 99.9)) * 1e3
    m["max ms"] = times.max() * 1e3
    if m["full collections"]:
        pauses = ", ".join(f"{p * 1e3:.0f} ms" for p in m["full collections"])
        notes.append(f"{subject.name}: the garbage collector's full passes in the tours "
                     f"({pauses}) are in their frames (the walk operator freezes the "
                     f"collector's older objects for a walk: gc.freeze)")
    bvh_us, scene_us = ray_cast_medians(subject.scene, np.random.default_rng(0)) or \
        (None, None)
    report = None

    def run_check():
        nonlocal report
        report = None       # the last run's arrays freed first, as a run's are for the next
        report = check(subject.cells, subject.starts[0])

    try:
        # timed as the build is: its first run in a process pays for memory it touches
        # first (a third more on boxes 10k), as a first build does
        m["check"] = best_seconds(run_check)
        m["reachable"] = report.reachable_area
        m["check/build"] = m["check"] / m["build"]
    except ValueError as exc:   # a search too big for the default spacing says so
        notes.append(f"{subject.name}: check refused: {exc}")
    return (subject.name, len(times), f"{m['p50 us']:.1f}", f"{m['p99 ms']:.2f}",
            f"{m['p99.9 ms']:.2f}", f"{m['max ms']:.2f}", f"{per_frame:.3f}",
            number(bvh_us, ".1f"), number(scene_us, ".1f"),
            number(None if scene_us is None else m["p50 us"] / scene_us, ".2f"),
            number(m.get("check"), ".2f"), number(m.get("check/build"), ".1f"),
            number(m.get("reachable"), ".0f"))


WALK_COLUMNS = ("scene", "frames", "move p50 us", "p99 ms", "p99.9 ms", "max ms",
                "crossed/frame", "BVH ray us", "scene ray us", "move/scene ray", "check s",
                "check/build", "reachable m²")
WALK_TARGETS = (
    ("p99.9 <= 2 ms", "p99.9 ms", lambda s, v: v <= 2),
    ("max <= 16 ms (one frame at 60 Hz)", "max ms", lambda s, v: v <= 16),
    (f"check within a few times the build (here: <= {CHECK_TIMES_BUILD}x)", "check/build",
     lambda s, v: v <= CHECK_TIMES_BUILD),
)


# ----- where the time goes ---------------------------------------------------------------
def profiled_build(scene):
    """cProfile's statistics of one build of ``scene``."""
    profile = cProfile.Profile()
    profile.runcall(build, scene, Avatar())
    return pstats.Stats(profile)


def slowest_frames(subject):
    """(statistics of the SLOWEST frames of the tours, their seconds under the profiler):
    the same tours as the walk table's, each frame profiled on its own."""
    slowest, count = [], 0
    for start, seed in zip(subject.starts, subject.seeds):
        walker = Walker(subject.cells)
        walker.place(*start)
        moves = walk(walker, tour_rng(seed), FRAMES)
        while True:
            profile = cProfile.Profile()
            profile.enable()
            done = next(moves, None)
            profile.disable()
            if done is None:
                break
            count += 1
            heapq.heappush(slowest, (done[1], count, profile))
            if len(slowest) > SLOWEST:
                heapq.heappop(slowest)
    return pstats.Stats(*(p for _, _, p in slowest)), [t for t, _, _ in slowest]


def profile_rows(stats):
    """The functions of ``stats`` with the most time of their own: (function, own s, share
    of all the time measured, calls)."""
    total = sum(tt for _, _, tt, _, _ in stats.stats.values())
    top = sorted(stats.stats.items(), key=lambda item: -item[1][2])[:PROFILE_LINES]
    return [(f"`{Path(file).name}:{line} {name}`", f"{tt:.3f}", f"{tt / total:.0%}", calls)
            for (file, line, name), (_, calls, tt, _, _) in top]


def print_profiles(subject):
    print(f"\n### {subject.name}: a build, {subject.measured['build']:.2f} s unprofiled\n")
    table(PROFILE_COLUMNS, profile_rows(profiled_build(subject.scene)))
    stats, seconds = slowest_frames(subject)
    print(f"\n### {subject.name}: the {len(seconds)} slowest of "
          f"{len(subject.starts) * FRAMES} frames, {min(seconds) * 1e3:.1f} to "
          f"{max(seconds) * 1e3:.1f} ms under the profiler\n")
    table(PROFILE_COLUMNS, profile_rows(stats))


def measure(subject, notes):
    """Every measurement of one scene: its build and walk table rows, and its profiles
    (printed text, or ""). Its structure is let go at the end, so that each scene is
    walked with no other structure in memory for the garbage collector to look through."""
    built = measure_build(subject)
    walked = measure_walk(subject, notes)
    profiles = io.StringIO()
    if subject.name in PROFILED and subject.starts:
        with contextlib.redirect_stdout(profiles):
            print_profiles(subject)
    subject.cells = None
    gc.collect()
    print(f"measured {subject.name}", file=sys.stderr, flush=True)
    return built, walked, profiles.getvalue()


PROFILE_COLUMNS = ("function", "own s", "share", "calls")


# ----- table 3: Recast/Detour ------------------------------------------------------------
def recast_version():
    """The npm package that compare.mjs runs, and on which node."""
    package = RECAST / "node_modules" / "@recast-navigation" / "generators" / "package.json"
    node = subprocess.run(["node", "--version"], capture_output=True, text=True).stdout
    return (f"@recast-navigation {json.loads(package.read_text(encoding='utf-8'))['version']}"
            f" on node {node.strip()}")


def recast_missing():
    """Why the Recast table cannot run here, or None when it can."""
    if shutil.which("node") is None:
        return "no node on PATH"
    if not (RECAST / "node_modules" / "@recast-navigation" / "generators").is_dir():
        return f"the npm packages are not installed: run `npm ci` in {RECAST.relative_to(ROOT)}"
    return None


def y_up(xyz):
    """A Z-up point as Recast's Y-up one (what objfile.read_obj undoes)."""
    x, y, z = xyz
    return x, z, -y


def write_y_up_obj(scene, path):
    with open(path, "w", encoding="utf-8") as f:
        f.writelines("v {} {} {}\n".format(*y_up(v)) for v in scene.vertices.tolist())
        f.writelines("f " + " ".join(str(i + 1) for i in p) + "\n"
                     for p in scene.polygons.tolist())


def recast_config():
    """Recast's settings for the default avatar: its lengths in voxels, rounded as
    RecastDemo rounds them (height and radius up, climb down); the rest are RecastDemo's
    defaults, which are the library's."""
    avatar = Avatar()
    cs, ch = RECAST_CELL
    return {"cs": cs, "ch": ch, "walkableSlopeAngle": avatar.max_slope,
            "walkableHeight": math.ceil(avatar.clearance / ch - VOXEL_SLACK),
            "walkableClimb": math.floor(avatar.step_height / ch + VOXEL_SLACK),
            "walkableRadius": math.ceil(avatar.radius / cs - VOXEL_SLACK),
            "maxEdgeLen": round(RECAST_EDGE / cs)}


def recast_request(subject, folder):
    """What compare.mjs is asked: Recast's settings, the tour, and the scene as a Y-up OBJ
    with our tour starts."""
    obj = Path(folder) / "scene.obj"
    write_y_up_obj(subject.scene, obj)
    scene = {"name": subject.name, "obj": str(obj), "starts": [y_up(s) for s in subject.starts],
             "seeds": subject.seeds}
    return {"config": recast_config(), "frames": FRAMES, "stride": SPEED / HZ,
            "turn_frames": TURN_SECONDS * HZ, "scene": scene}


def recast_result(subject):
    """compare.mjs's answer on ``subject``, in a node process of its own."""
    with tempfile.TemporaryDirectory(prefix="navcell-recast-") as folder:
        request = Path(folder) / "request.json"
        request.write_text(json.dumps(recast_request(subject, folder)), encoding="utf-8")
        try:
            done = subprocess.run(["node", "compare.mjs", str(request)], cwd=RECAST,
                                  capture_output=True, text=True, timeout=RECAST_TIMEOUT)
        except subprocess.TimeoutExpired:
            return {"error": f"node compare.mjs took more than {RECAST_TIMEOUT} s"}
    if done.returncode != 0:
        last = (done.stderr.strip().splitlines() or ["no message"])[-1]
        return {"error": f"node compare.mjs failed ({done.returncode}): {last}"}
    return json.loads(done.stdout)


def recast_row(subject, recast, notes):
    m = subject.measured
    if "error" in recast:
        notes.append(f"{subject.name}: {recast['error']}")
        recast = {}
    moved, height = recast.get("move_us") or {}, recast.get("height_us") or {}
    if recast and recast["starts_found"] < len(subject.starts):
        notes.append(f"{subject.name}: Detour found a polygon near {recast['starts_found']} "
                     f"of our {len(subject.starts)} starts")
    return (subject.name, f"{m['build']:.2f}", number(recast.get("build_ms"), ".2f", 1e-3),
            m["nbytes"], number(m.get("npz bytes"), "d"),
            number(recast.get("navmesh_bytes"), "d"), number(recast.get("polys"), "d"),
            number(m.get("p50 us"), ".1f"), number(moved.get("p50"), ".1f"),
            number(height.get("p50"), ".1f"), number(m.get("p99.9 ms"), ".0f", 1e3),
            number(moved.get("p999"), ".0f"), number(m.get("reachable"), ".0f"),
            number(recast.get("reachable_area"), ".0f"))


RECAST_COLUMNS = ("scene", "build s", "Recast build s", "nbytes", "npz bytes",
                  "Detour navmesh bytes", "Detour polys", "move p50 us",
                  "moveAlongSurface p50 us", "getPolyHeight p50 us", "move p99.9 us",
                  "moveAlongSurface p99.9 us", "reachable m²", "Recast reachable m²")


def recast_differences():
    """What the Recast table compares, and what differs."""
    avatar, config = Avatar(), recast_config()
    return (
        f"Recast: {recast_version()} (Recast/Detour compiled to wasm), a solo navmesh with "
        f"voxels {config['cs']} m wide and {config['ch']} m high: agent {avatar.clearance} m "
        f"tall ({config['walkableHeight']} voxels), radius {avatar.radius} m "
        f"({config['walkableRadius']}), climb {avatar.step_height} m "
        f"({config['walkableClimb']}), slope {avatar.max_slope:g}°, contour edges up to "
        f"{RECAST_EDGE:g} m, RecastDemo's other defaults. The same meshes (a Y-up OBJ "
        f"written from each scene), machine and starts (Detour's nearest polygon), and "
        f"walks of {FRAMES} frames at {SPEED} m/s and {HZ} Hz with their own random turns "
        f"(a Detour move shorter than half a stride counts as blocked).\n\n"
        f"What differs: `moveAlongSurface` slides a point over the navmesh's polygons and "
        f"gives no height (`getPolyHeight` does, timed apart); headroom, steps and slopes "
        f"are what the voxels baked in. `Walker.move` judges the body against the faces "
        f"themselves, from Python. Recast's reachable area is the plan area of the polygons "
        f"linked to the first start's: it links no floor below a drop higher than the "
        f"climb (no off-mesh links are made), where the default avatar falls any height, "
        f"and it keeps the radius from drop-offs too, where ours walks to the edge.")


# ----- printing --------------------------------------------------------------------------
def number(value, spec, scale=1):
    """``value`` * ``scale`` formatted, or 'n/a' where there is none."""
    return "n/a" if value is None else format(value * scale if scale != 1 else value, spec)


def print_targets(rows, targets):
    """The targets, and the rows that miss them."""
    print("\nTargets: " + "; ".join(text for text, _, _ in targets) + ".")
    missed = [f"{s.name} {key} {s.measured[key]:.3g}" for s in rows
              for _, key, meets in targets
              if s.measured.get(key) is not None and not meets(s, s.measured[key])]
    print("Missed: " + (", ".join(missed) if missed else "none") + ".")


def print_notes(notes):
    for note in notes:
        print(f"- {note}")


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m navcell.bench", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("what", nargs="?", choices=("costs", "paper"), default="costs",
                        help="costs: the four parts (default); paper: the paper's tables, "
                             "ours next to its own")
    parser.add_argument("--sizes", type=int, nargs="*", default=[1000, 10000, 100000],
                        help="random-box scene sizes in faces (default: 1k 10k 100k)")
    args = parser.parse_args(argv)
    if args.what == "paper":
        paper_tables()
        return
    rows, notes = subjects(args.sizes)
    walk_notes = []
    built, walked, profiles = zip(*(measure(s, walk_notes) for s in rows))
    print(f"## Build: default avatar, {len(rows)} scenes\n")
    table(BUILD_COLUMNS, built)
    print_targets(rows, BUILD_TARGETS)
    print_notes(notes)

    print(f"\n## Walk and check: {len(SEEDS)} starts x {FRAMES} frames at {SPEED} m/s, "
          f"{HZ} Hz\n")
    table(WALK_COLUMNS, walked)
    print_targets(rows, WALK_TARGETS)
    print_notes(walk_notes)

    print("\n## Where the time goes: cProfile, the functions with the most time of their own")
    print("".join(profiles), end="")

    print("\n## Recast/Detour, side by side\n")
    missing = recast_missing()
    if missing:
        print(f"Skipped: {missing}.")
        return
    notes = []
    table(RECAST_COLUMNS, (recast_row(s, recast_result(s), notes) for s in rows))
    print(f"\n{recast_differences()}")
    print_notes(notes)


if __name__ == "__main__":
    main()
