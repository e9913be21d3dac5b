"""The cell structure drawn in the 3D viewport, like the paper's Figure 5(b): the cells of
one storey on its floors (each cell at the height of its floor there), shaded by how many
faces lie over them, the walker's cell highlighted; and the last check's findings. Both
are depth-tested, so walls and floors in front hide them (unless X-ray is on)."""

import bpy
import gpu
import numpy as np
from gpu_extras.batch import batch_for_shader

from ..navcell.cells import CellStructure
from ..navcell.geometry import ranks
from ..navcell.pieces import VERTICAL
from ..state import findings, storage
from ..state.storeys import bands_of, per_structure, storey_at
from ..state.walking import walking

LIGHT, DEEP = np.array([0.85, 0.9, 1.0, 0.25]), np.array([0.15, 0.35, 0.75, 0.55])
EDGE = (0.1, 0.1, 0.2, 0.6)
CURRENT = (1.0, 0.55, 0.1, 0.7)
LIFT = 0.01            # scene units the cells are drawn over their floor
FINDING_COLOURS = {"unreachable": (0.85, 0.2, 0.15, 0.6), "roofs": (0.5, 0.5, 0.5, 0.6),
                   "low_headroom": (0.95, 0.6, 0.1, 0.6),
                   "high_risers": (0.15, 0.35, 0.9, 0.8), "steep_ramps": (0.6, 0.25, 0.75, 0.6)}
_floors = {}      # (id(cells), version) -> (cells, the floors over every cell)
_batches = {}     # (id(cells), version, storey) -> (cells, triangles, lines)
_findings = [None, {}]                  # the report drawn, its batches per kind
_handle = None


def cell_polygons(cells):
    """Per cell its CCW corners in grid units, as (counts, gx, gy)."""
    topo = cells.topology
    counts = np.diff(topo.cell_start).astype(np.int64)
    xy = topo.vertex_xy[topo.origin]
    return counts, xy[:, 0].astype(np.float64), xy[:, 1].astype(np.float64)


def fans(counts):
    """Triangle corner indices of every convex cell's fan, and the cell of each triangle."""
    starts = np.cumsum(counts) - counts
    tris = counts - 2
    cell = np.repeat(np.arange(len(counts)), tris)
    k = ranks(tris)
    first = starts[cell]
    return np.column_stack([first, first + k + 1, first + k + 2]).ravel(), cell


def floors_of(cells):
    """(storey bands [lo, hi), Floors of every cell), made once per structure and edit."""
    return bands_of(cells), per_structure(_floors, cells, Floors)


class Floors:
    """Every flat facet over every cell's centre, as arrays: ``cell``, ``z`` (the facet's
    height there), ``row`` (into the facets' planes ``plane``: x0, y0, z0, gx, gy, zmin,
    zmax) and ``walkable``; ``over`` counts the facets over each cell. Found facet by
    facet with numpy (a cell lies wholly inside or outside each facet: its edges split
    cells), not by walking every cell."""

    def __init__(self, cells):
        counts, gx, gy = cell_polygons(cells)
        starts = np.cumsum(counts) - counts
        cx = np.add.reduceat(gx, starts) / counts
        cy = np.add.reduceat(gy, starts) / counts
        by_x = np.argsort(cx)
        sorted_x = cx[by_x]
        found, planes, walkable = [], [], []
        for f in np.flatnonzero(cells.pieces.kind != VERTICAL).tolist():
            facet = cells.facet(f)
            x0, y0, x1, y1 = facet.box
            near = by_x[np.searchsorted(sorted_x, x0):np.searchsorted(sorted_x, x1)]
            near = near[(cy[near] >= y0) & (cy[near] <= y1)]
            near = near[_inside(np.array(facet.segments, dtype=np.float64), cx[near], cy[near])]
            if len(near):
                found.append(near)
                planes.append((facet.x0, facet.y0, facet.z0, facet.gx, facet.gy, facet.zmin,
                               facet.zmax))
                walkable.append(facet.walkable)
        sizes = [len(f) for f in found]
        self.cell = np.concatenate(found) if found else np.zeros(0, np.int64)
        self.row = np.repeat(np.arange(len(found)), sizes)
        self.plane = np.array(planes, dtype=np.float64).reshape(-1, 7)
        self.walkable = np.repeat(np.array(walkable, dtype=bool), sizes)
        self.z = self.height(self.row, cx[self.cell], cy[self.cell])
        self.over = np.bincount(self.cell, minlength=len(counts)).astype(np.float64)

    def height(self, row, x, y):
        """Heights of the planes ``row`` at grid points (x, y), clamped as the walker does."""
        x0, y0, z0, gx, gy, zmin, zmax = self.plane[row].T
        return np.clip(z0 + gx * (x - x0) + gy * (y - y0), zmin, zmax)

    def storey(self, lo, hi):
        """Per cell the row of its highest walkable facet with height in [lo, hi), or -1."""
        pick = np.flatnonzero(self.walkable & (self.z >= lo) & (self.z < hi))
        pick = pick[np.lexsort((self.z[pick], self.cell[pick]))]
        cell = self.cell[pick]
        highest = pick[np.append(cell[1:] != cell[:-1], True)] if len(pick) else pick
        rows = np.full(len(self.over), -1)
        rows[self.cell[highest]] = self.row[highest]
        return rows


def _inside(segments, px, py):
    """Which points (px, py) are inside the outline ``segments`` (ax, ay, bx, by rows):
    even-odd crossings."""
    inside = np.zeros(len(px), dtype=bool)
    for ax, ay, bx, by in segments.tolist():
        crosses = (ay > py) != (by > py)
        with np.errstate(divide="ignore", invalid="ignore"):
            at = ax + (py - ay) * (bx - ax) / (by - ay)
        inside ^= crosses & (px < at)
    return inside


def chosen_storey(scene, bands):
    settings = scene.navcell
    if settings.overlay_storey != "STANDING":
        return min(int(settings.overlay_storey) - 1, len(bands) - 1)
    z = walking["z"] if walking["z"] is not None else scene.cursor.location.z
    return storey_at(bands, z)


def _build(cells, storey):
    """Batches of one storey's cells: each cell that has floor in the band, drawn at that
    floor's height at every corner (stairs and ramps follow their slope)."""
    bands, floors = floors_of(cells)
    rows = floors.storey(*bands[storey])
    counts, gx, gy = cell_polygons(cells)
    starts = np.cumsum(counts) - counts
    corner_row = np.repeat(rows, counts)
    z = np.full(len(gx), np.nan)
    shown_corner = corner_row >= 0
    z[shown_corner] = floors.height(corner_row[shown_corner], gx[shown_corner],
                                    gy[shown_corner]) + LIFT
    x, y = cells.grid.to_world(gx, gy)
    corners = np.column_stack([x, y, z]).astype(np.float32)
    index, tri_cell = fans(counts)
    shown = rows[tri_cell] >= 0
    over = floors.over
    level = over / max(over.max(), 1.0) if len(over) else over
    colour = LIGHT + (DEEP - LIGHT) * level[:, None]
    colour[over == 0, 3] = 0.0
    tri_index = index.reshape(-1, 3)[shown].ravel()
    tri_colour = np.repeat(colour[tri_cell[shown]], 3, axis=0).astype(np.float32)
    smooth = gpu.shader.from_builtin("SMOOTH_COLOR")
    triangles = batch_for_shader(smooth, "TRIS", {"pos": corners[tri_index],
                                                  "color": tri_colour})
    nxt = np.arange(len(x)) + 1
    nxt[starts + counts - 1] = starts
    segments = np.column_stack([np.arange(len(x)), nxt])[shown_corner].ravel()
    flat = gpu.shader.from_builtin("UNIFORM_COLOR")
    lines = batch_for_shader(flat, "LINES", {"pos": corners[segments]})
    return triangles, lines


def _current(cells, cell, z):
    outline = cells.outline(cell)
    x, y = cells.grid.to_world(np.array(outline.xs), np.array(outline.ys))
    n = len(x)
    corners = np.column_stack([x, y, np.full(n, z + 2 * LIFT)]).astype(np.float32)
    index, _ = fans(np.array([n]))
    return batch_for_shader(gpu.shader.from_builtin("UNIFORM_COLOR"), "TRIS",
                            {"pos": corners[index]})


def draw():
    context = bpy.context
    scene = context.scene
    report = findings.report_of(scene)
    gpu.state.blend_set("ALPHA")
    # behind walls and floors hidden, as everything in the viewport; X-ray shows through
    xray = context.space_data is not None and context.space_data.shading.show_xray
    gpu.state.depth_test_set("NONE" if xray else "LESS_EQUAL")
    if report is not None and scene.navcell.show_findings:
        _draw_findings(report)
    if scene.navcell.show_overlay:
        _draw_cells(scene)
    gpu.state.depth_test_set("NONE")
    gpu.state.blend_set("NONE")


def _draw_cells(scene):
    cells = walking["cells"]
    if cells is None:
        try:
            cells = storage.structure(scene)
        except ValueError:
            return
    if cells is None:
        return
    flat = gpu.shader.from_builtin("UNIFORM_COLOR")
    if isinstance(cells, CellStructure):   # an incremental build has no whole map yet
        storey = chosen_storey(scene, floors_of(cells)[0])
        key = (id(cells), cells.version, storey)
        if key not in _batches or _batches[key][0] is not cells:
            _batches.clear()
            _batches[key] = (cells, *_build(cells, storey))
        _, triangles, lines = _batches[key]
        triangles.draw(gpu.shader.from_builtin("SMOOTH_COLOR"))
        flat.uniform_float("color", EDGE)
        lines.draw(flat)
    if walking["cells"] is cells and walking["cell"] >= 0:
        flat.uniform_float("color", CURRENT)
        _current(cells, walking["cell"], walking["z"]).draw(flat)


def finding_points(report):
    """{kind: (N, 3) float32 points} of the report's findings: a point per grid sample,
    just above the floor it is on."""
    points = {}
    for kind, region in report.findings():
        points.setdefault(kind, []).append(region.positions + (0.0, 0.0, 0.02))
    return {kind: np.concatenate(p).astype(np.float32) for kind, p in points.items()}


def _draw_findings(report):
    shader = gpu.shader.from_builtin("UNIFORM_COLOR")
    if _findings[0] is not report:
        _findings[:] = [report, {kind: batch_for_shader(shader, "POINTS", {"pos": pts})
                                 for kind, pts in finding_points(report).items()}]
    gpu.state.point_size_set(6.0)
    for kind, batch in _findings[1].items():
        shader.uniform_float("color", FINDING_COLOURS[kind])
        batch.draw(shader)
    gpu.state.point_size_set(1.0)


def register():
    global _handle
    _handle = bpy.types.SpaceView3D.draw_handler_add(draw, (), "WINDOW", "POST_VIEW")


def unregister():
    global _handle
    if _handle is not None:
        bpy.types.SpaceView3D.draw_handler_remove(_handle, "WINDOW")
        _handle = None
    _batches.clear()
    _floors.clear()
    _findings[:] = [None, {}]
    walking.update(cells=None, cell=-1, z=None)
