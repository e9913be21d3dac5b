"""The cell structure drawn on the ground of the 3D viewport, like the paper's Figure
5(b): cells shaded by how many faces lie over them, the walker's cell highlighted."""

import bpy
import gpu
import numpy as np
from gpu_extras.batch import batch_for_shader

from ..navcell.cells import CellStructure
from ..navcell.geometry import ranks
from ..operators import check as checks
from ..operators import storage

LIGHT, DEEP = np.array([0.85, 0.9, 1.0, 0.25]), np.array([0.15, 0.35, 0.75, 0.55])
EDGE = (0.1, 0.1, 0.2, 0.6)
CURRENT = (1.0, 0.55, 0.1, 0.7)
walking = {"cells": None, "cell": -1}   # set by the walk operator while it runs
_batches = {}                           # id(cells) -> (cells, triangles, lines)
_findings = [None, {}]                  # the report drawn, its batches per kind
_handle = None


def cell_polygons(cells):
    """Per cell its CCW corners in world x, y, as (counts, x, y)."""
    topo, grid = cells.topology, cells.grid
    counts = np.diff(topo.cell_start).astype(np.int64)
    xy = topo.vertex_xy[topo.origin]
    x, y = grid.to_world(xy[:, 0], xy[:, 1])
    return counts, x, y


def ground_height(cells):
    vertices = cells.scene.vertices
    return float(vertices[:, 2].min()) + 0.005 if len(vertices) else 0.0


def fans(counts):
    """Triangle corner indices of every convex cell's fan, and the cell of each triangle."""
    starts = np.cumsum(counts) - counts
    tris = counts - 2
    cell = np.repeat(np.arange(len(counts)), tris)
    k = ranks(tris)
    first = starts[cell]
    return np.column_stack([first, first + k + 1, first + k + 2]).ravel(), cell


def _build(cells):
    counts, x, y = cell_polygons(cells)
    z = ground_height(cells)
    corners = np.column_stack([x, y, np.full(len(x), z)]).astype(np.float32)
    index, tri_cell = fans(counts)
    faces = np.array([len(f) for f in cells.cell_faces()], dtype=np.float64)
    level = faces / max(faces.max(), 1.0) if len(faces) else faces
    colour = LIGHT + (DEEP - LIGHT) * level[:, None]
    colour[faces == 0, 3] = 0.0
    tri_colour = np.repeat(colour[tri_cell], 3, axis=0).astype(np.float32)
    smooth = gpu.shader.from_builtin("SMOOTH_COLOR")
    triangles = batch_for_shader(smooth, "TRIS", {"pos": corners[index], "color": tri_colour})
    starts = np.cumsum(counts) - counts
    nxt = np.arange(len(x)) + 1
    nxt[starts + counts - 1] = starts
    segments = np.column_stack([np.arange(len(x)), nxt]).ravel()
    flat = gpu.shader.from_builtin("UNIFORM_COLOR")
    lines = batch_for_shader(flat, "LINES", {"pos": corners[segments]})
    return triangles, lines


def _current(cells, cell):
    outline = cells.outline(cell)
    x, y = cells.grid.to_world(np.array(outline.xs), np.array(outline.ys))
    n = len(x)
    z = ground_height(cells) + 0.002
    corners = np.column_stack([x, y, np.full(n, z)]).astype(np.float32)
    index, _ = fans(np.array([n]))
    return batch_for_shader(gpu.shader.from_builtin("UNIFORM_COLOR"), "TRIS",
                            {"pos": corners[index]})


FINDING_COLOURS = {"unreachable": (0.85, 0.2, 0.15, 0.6), "roofs": (0.5, 0.5, 0.5, 0.6),
                   "low_headroom": (0.95, 0.6, 0.1, 0.6),
                   "high_risers": (0.15, 0.35, 0.9, 0.8), "steep_ramps": (0.6, 0.25, 0.75, 0.6)}


def draw():
    scene = bpy.context.scene
    report = checks.report_of(scene)
    if report is not None and scene.navcell.show_findings:
        _draw_findings(report)
    if not scene.navcell.show_overlay:
        return
    cells = walking["cells"]
    if cells is None:
        try:
            cells = storage.structure(scene)
        except ValueError:
            return
    if cells is None:
        return
    gpu.state.blend_set("ALPHA")
    # a map over everything, but under walls and floors while walking among them
    gpu.state.depth_test_set("LESS_EQUAL" if walking["cells"] is cells else "NONE")
    flat = gpu.shader.from_builtin("UNIFORM_COLOR")
    if isinstance(cells, CellStructure):   # an incremental build has no whole map yet
        key = id(cells)
        if key not in _batches or _batches[key][0] is not cells:
            _batches.clear()
            _batches[key] = (cells, *_build(cells))
        _, triangles, lines = _batches[key]
        triangles.draw(gpu.shader.from_builtin("SMOOTH_COLOR"))
        flat.uniform_float("color", EDGE)
        lines.draw(flat)
    if walking["cells"] is cells and walking["cell"] >= 0:
        flat.uniform_float("color", CURRENT)
        _current(cells, walking["cell"]).draw(flat)
    gpu.state.depth_test_set("NONE")
    gpu.state.blend_set("NONE")


def finding_points(report):
    """{kind: (N, 3) float32 points} of the report's findings: a point per grid sample,
    just above the floor it is on."""
    spacing, (x0, y0) = report.reach.spacing, report.reach.origin
    height = {(s[0], s[1], s[2]): s[3] for s in report.floor}
    points = {}
    for kind, region in report.findings():
        for i, j in region.points:
            z = next((height[(i, j, f)] for f in region.faces if (i, j, f) in height),
                     region.level)
            points.setdefault(kind, []).append((x0 + i * spacing, y0 + j * spacing, z + 0.02))
    return {kind: np.array(p, dtype=np.float32) for kind, p in points.items()}


def _draw_findings(report):
    shader = gpu.shader.from_builtin("UNIFORM_COLOR")
    if _findings[0] is not report:
        _findings[:] = [report, {kind: batch_for_shader(shader, "POINTS", {"pos": pts})
                                 for kind, pts in finding_points(report).items()}]
    gpu.state.blend_set("ALPHA")
    gpu.state.point_size_set(6.0)
    for kind, batch in _findings[1].items():
        shader.uniform_float("color", FINDING_COLOURS[kind])
        batch.draw(shader)
    gpu.state.point_size_set(1.0)
    gpu.state.blend_set("NONE")


def register():
    global _handle
    _handle = bpy.types.SpaceView3D.draw_handler_add(draw, (), "WINDOW", "POST_VIEW")


def unregister():
    global _handle
    if _handle is not None:
        bpy.types.SpaceView3D.draw_handler_remove(_handle, "WINDOW")
        _handle = None
    _batches.clear()
    _findings[:] = [None, {}]
    walking.update(cells=None, cell=-1)
