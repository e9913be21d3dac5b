"""``python -m navcell.bench paper``: the paper's §5 results, ours next to Steed's.

Table 1 (cells and cell crossings per frame on five random-box worlds), Figure 7 (cell
sizes), Figure 8 (cells against faces, cell edges against face edges, with linear fits)
and §5.4 (lines an incremental build inserts on one circuit of a spiral staircase).
Numbers depend on the random worlds, not on the machine. The structures are the paper's:
every walkable outline and vertical segment in the BSP (``every_edge``), where ours
leaves out the small pieces and the walls (pieces.py).
"""

import math

import numpy as np

from .cells import CellStructure
from .incremental import IncrementalCells
from .scene import Avatar
from .scenes import SceneBuilder, random_boxes
from .walker import Walker

SIZES = (504, 1019, 2071, 4031, 7807)
PAPER_CELLS = (476, 1023, 2091, 4064, 8499)
PAPER_CROSSINGS = (0.25, 0.28, 0.30, 0.35, 0.35)
EXTENT = 200.0          # every world one extent, as in the paper: bigger ones are denser
FRAMES = 2000
SPEED, HZ = 1.4, 10      # walking pace at a 1997 frame rate (the paper gives neither)
SPIRAL_STEPS, SPIRAL_TURNS = 16, 3   # steps a turn; up to three steps over a point (§3.3)
SPIRAL_RISE = 0.2
PAPER_SPIRAL = (26, 57, 75, 104, 204)


def obstacle_tour(walker, scene, rng, frames=FRAMES):
    """Cell crossings per frame on a walk that heads for the nearest box not yet visited
    (each box is an object of ``random_boxes``), taking another when stopped."""
    ids = scene.object_ids
    centres = np.array([scene.face_lo[ids == i].mean(axis=0) / 2 +
                        scene.face_hi[ids == i].mean(axis=0) / 2
                        for i in range(1, int(ids.max()) + 1)])
    lo, hi = scene.face_lo.min(axis=0), scene.face_hi.max(axis=0)
    walker.place(*rng.uniform(lo, hi))
    visited = np.zeros(len(centres), dtype=bool)
    stride = SPEED / HZ
    crossed, goal, stuck = 0, None, 0
    for _ in range(frames):
        x, y, _ = walker.position
        if goal is None or math.hypot(goal[0] - x, goal[1] - y) < 1.0 or stuck > 30:
            distance = np.hypot(centres[:, 0] - x, centres[:, 1] - y)
            distance[visited] = np.inf
            if np.isinf(distance).all():
                visited[:] = False
                continue
            target = int(np.argmin(distance))
            visited[target] = True
            goal, stuck = centres[target], 0
        dx, dy = goal[0] - x, goal[1] - y
        length = math.hypot(dx, dy)
        step = walker.move(x + dx / length * stride, y + dy / length * stride)
        crossed += step.cells_crossed
        stuck = stuck + 1 if step.event == "blocked" else 0
    return crossed / frames


def table_1(rng):
    rows, built = [], []
    for n, paper_cells, paper_crossing in zip(SIZES, PAPER_CELLS, PAPER_CROSSINGS):
        scene = random_boxes(n, seed=int(rng.integers(1 << 30)), extent=EXTENT)
        cells = CellStructure.built(scene, Avatar.preset("paper"), every_edge=True)
        stats = cells.stats()
        per_frame = obstacle_tour(Walker(cells), scene, rng)
        built.append((scene, cells, stats))
        rows.append((n, stats["faces"], stats["cells"], paper_cells,
                     f"{stats['cells'] / stats['faces']:.2f}",
                     f"{paper_cells / n:.2f}", f"{per_frame:.2f}", paper_crossing))
    table(("paper faces", "faces", "cells", "paper cells", "cells/face", "paper cells/face",
           "crossings/frame", "paper crossings/frame"), rows)
    return built


def figure_7(built):
    sizes = [np.diff(cells.topology.cell_start) for _, cells, _ in built]
    columns = [str(k) for k in range(3, 10)] + ["10+"]
    rows = []
    for (_, _, stats), count in zip(built, sizes):
        share = [np.mean(count == k) for k in range(3, 10)] + [np.mean(count >= 10)]
        rows.append((stats["faces"], *(f"{100 * s:.0f}%" for s in share)))
    table(("faces", *(f"{c} vertices" for c in columns)), rows)


def figure_8(built):
    faces = np.array([s["faces"] for _, _, s in built], dtype=float)
    cells = np.array([s["cells"] for _, _, s in built], dtype=float)
    face_edges = np.array([len(scene.corners) for scene, _, _ in built],
                          dtype=float)
    cell_edges = np.array([s["cell_edges"] for _, _, s in built], dtype=float)
    rows = []
    for name, x, y in (("cells against faces", faces, cells),
                       ("cell edges against face edges", face_edges, cell_edges)):
        slope, intercept = np.polyfit(x, y, 1)
        r = np.corrcoef(x, y)[0, 1]
        rows.append((name, f"{slope:.3f}", f"{intercept:.0f}", f"{r * r:.4f}"))
    table(("fit", "slope", "intercept", "r^2"), rows)


def spiral_scene():
    """Figure 5(a): wedge steps winding three times round a central column, on a floor
    (the steps of every turn line up, so they share their lines)."""
    steps = SPIRAL_STEPS * SPIRAL_TURNS
    b = SceneBuilder().floor(-4, -4, 4, 4).spiral(0, 0, 0.6, 3.0, steps, SPIRAL_RISE,
                                                  turn=2 * math.pi * SPIRAL_TURNS)
    sides = 48
    ring = [(0.5 * math.cos(2 * math.pi * k / sides), 0.5 * math.sin(2 * math.pi * k / sides))
            for k in range(sides)]
    for (x0, y0), (x1, y1) in zip(ring, ring[1:] + ring[:1]):
        b.wall(x0, y0, x1, y1, 0, steps * SPIRAL_RISE + 2.0)
    return b.mesh()


def spiral_walk():
    """An incremental build walked up the spiral, every step once, floor to top: (lines
    inserted at each quarter of the walk, all lines, where the walk ended)."""
    cells = IncrementalCells(spiral_scene(), Avatar.preset("paper"), every_edge=True)
    walker = Walker(cells)
    radius = 1.8
    walker.place(radius, -0.05, 0.0)
    counts = []
    total = SPIRAL_STEPS * SPIRAL_TURNS * 4        # four frames a step
    for frame in range(1, total + 1):
        # the last target half a frame short of the top step's end: the stair has no landing
        angle = 2 * math.pi * SPIRAL_TURNS * (frame - 0.5) / total
        walker.move(radius * math.cos(angle), radius * math.sin(angle))
        if frame % (total // 4) == 0:
            counts.append(cells.lines_inserted[0])
    return counts, cells.lines_inserted[1], walker.position


def section_5_4():
    counts, lines, end = spiral_walk()
    table(("", "quarter 1", "quarter 2", "quarter 3", "whole walk", "all lines"),
          [("lines inserted", *counts, lines), ("paper", *PAPER_SPIRAL)])
    steps = SPIRAL_STEPS * SPIRAL_TURNS
    print(f"\n{counts[-1]} of {lines} lines ({counts[-1] / lines:.0%}) inserted; the walk "
          f"ended {end[2]:.1f} up ({steps} steps of {SPIRAL_RISE}).")


def table(columns, rows):
    print("| " + " | ".join(columns) + " |")
    print("|" + "|".join("---" for _ in columns) + "|")
    for row in rows:
        print("| " + " | ".join(str(v) for v in row) + " |", flush=True)


def main():
    rng = np.random.default_rng(1997)
    print(f"## Table 1: random boxes over {EXTENT:.0f} x {EXTENT:.0f} units, avatar 'paper', "
          f"{FRAMES} frames at {SPEED} units/s, {HZ} Hz\n")
    built = table_1(rng)
    print("\n## Figure 7: cell sizes (share of cells with each vertex count)\n")
    figure_7(built)
    print("\n## Figure 8: linear fits over the five worlds\n")
    figure_8(built)
    print(f"\n## Section 5.4: incremental build, walking up a spiral staircase that winds "
          f"{SPIRAL_TURNS} times\n")
    section_5_4()
