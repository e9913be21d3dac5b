"""``./dev moves``: the same moves made by two versions of the core, compared move by move.

    ./dev moves record OUT.npz [PRESET]   every move of the fixed set, by the core of this
                                          checkout, for Avatar() or Avatar.preset(PRESET)
    ./dev moves compare A.npz B.npz   a table: per scene, how many moves differ and by how much

A change that should not change walking (a restructuring) records before and after and
compares. The moves are independent (each from a fresh ``place``, so one difference does
not send the rest elsewhere): from random floor points of the bench's real meshes and
Recast levels toward random targets up to 1.5 m away, straight (``slide=False``, the
paper's behaviour and the acceptance checks') and sliding.
"""

import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))   # the core of this checkout, whatever is installed
from navcell.build import build  # noqa: E402
from navcell.ifc import read_ifc  # noqa: E402
from navcell.objfile import read_obj  # noqa: E402
from navcell.optional import MissingDependency  # noqa: E402
from navcell.scene import Avatar  # noqa: E402
from navcell.walker import Walker  # noqa: E402

MOVES = 400            # per scene and kind
REACH = 1.5            # metres: the longest move
SAME = 1e-6            # metres: positions closer are the same
EVENTS = ("moved", "stepped", "fell", "teleported", "crouched", "blocked", "outside")


def scenes():
    data = ROOT / "tests" / "data"
    for name in ("nav_test", "dungeon", "undulating"):
        yield f"recast {name}", read_obj(data / "recast" / f"{name}.obj")
    for name in ("recast4j_house", "recast4j_bridge"):
        yield name.replace("_", " "), read_obj(data / "real" / f"{name}.obj")
    try:
        yield "IFC duplex", read_ifc(data / "real" / "duplex.ifc")
    except MissingDependency as exc:
        print(f"IFC duplex left out: {exc}", file=sys.stderr)


def moves_of(cells, scene, rng):
    """(start, target) pairs of the fixed set: starts on a floor, any target."""
    walker = Walker(cells)
    lo, hi = scene.vertices[:, :2].min(axis=0), scene.vertices[:, :2].max(axis=0)
    pairs = []
    while len(pairs) < MOVES:
        x, y = rng.uniform(lo, hi).tolist()
        placed = walker.place(x, y)
        if placed.face < 0:
            continue
        heading, length = rng.uniform(0, 2 * math.pi), rng.uniform(0, REACH)
        pairs.append(((placed.x, placed.y, placed.z),
                      (x + length * math.cos(heading), y + length * math.sin(heading))))
    return pairs


def record(out, preset=None):
    avatar = Avatar.preset(preset) if preset else Avatar()
    results = {}
    for name, scene in scenes():
        cells = build(scene, avatar)
        pairs = moves_of(cells, scene, np.random.default_rng(7))
        walker = Walker(cells)
        for slide in (False, True):
            rows = []
            for start, (tx, ty) in pairs:
                walker.place(*start)
                step = walker.move(tx, ty, slide=slide)
                rows.append((step.x, step.y, step.z, EVENTS.index(step.event), step.face))
            results[f"{name}|{'slide' if slide else 'straight'}"] = np.array(rows)
        print(f"{name}: {len(pairs)} moves each way", file=sys.stderr)
    np.savez(out, **results)


def compare(a_path, b_path):
    a, b = np.load(a_path), np.load(b_path)
    print("| scene | moves | kind | differ | events differ | faces differ | "
          "largest distance m |")
    print("|---|---|---|---|---|---|---|")
    for key in a.files:
        if key not in b.files:
            print(f"| {key} | | | only in {a_path} | | | |")
            continue
        name, kind = key.split("|")
        ra, rb = a[key], b[key]
        distance = np.hypot(np.hypot(ra[:, 0] - rb[:, 0], ra[:, 1] - rb[:, 1]),
                            ra[:, 2] - rb[:, 2])
        events = ra[:, 3] != rb[:, 3]
        faces = ra[:, 4] != rb[:, 4]
        differ = (distance > SAME) | events | faces
        print(f"| {name} | {len(ra)} | {kind} | {int(differ.sum())} | {int(events.sum())} | "
              f"{int(faces.sum())} | {distance.max():.2g} |")


def main(argv):
    if len(argv) in (2, 3) and argv[0] == "record":
        return record(*argv[1:])
    if len(argv) == 3 and argv[0] == "compare":
        return compare(argv[1], argv[2])
    print(__doc__, file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
