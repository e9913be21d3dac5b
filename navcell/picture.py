"""Top-down pictures of a cell structure, like the paper's Figure 5(b), as PNG files.

Cells are shaded by how many faces lie over them; cell edges are drawn dark, edges that
hold face references darker. Plain numpy and zlib: no imaging library needed.
"""

import struct
import zlib

import numpy as np

from .files import write_atomically

BACKGROUND = (250, 250, 248)
EDGE = (150, 150, 160)
FACE_EDGE = (40, 40, 60)
PATH = (220, 40, 30)
GAP = 12               # pixels between storey panels


def render_storeys(cells, path=None, width=900):
    """One map panel per storey, side by side (lowest first), and the storeys' height
    bands. A walked ``path`` of (x, y, z) points is drawn on the storey of each point."""
    bands = storeys(cells)
    # the height of every face over each cell, at the cell's centre
    heights = []
    for cell, faces in enumerate(cells.cell_faces()):
        rec = cells.record(cell)
        cx, cy = sum(rec.xs) / len(rec.xs), sum(rec.ys) / len(rec.ys)
        heights.append([cells.piece(p).height(cx, cy) for p in faces])
    panels = []
    for lo, hi in bands:
        counts = np.array([sum(1 for h in hs if lo <= h < hi) for hs in heights],
                          dtype=np.int32)
        legs = None if path is None else [(x, y) if lo <= z < hi else None for x, y, z in path]
        panels.append(render_map(cells, legs, width=width, counts=counts))
    gap = np.full((panels[0].shape[0], GAP, 3), 255, dtype=np.uint8)
    joined = [panels[0]]
    for panel in panels[1:]:
        joined += [gap, panel]
    return np.concatenate(joined, axis=1), bands


def storeys(cells):
    """Height bands [lo, hi) of the storeys: levels holding a large share of the walkable
    area, at least a clearance apart; each band starts a step below its level."""
    pieces = cells.pieces
    walkable = np.flatnonzero(pieces.walkable & ~pieces.vertical)
    if len(walkable) == 0:
        return [(-np.inf, np.inf)]
    heights, areas = [], []
    for i in walkable.tolist():
        xy, z, _ = pieces.ring(i)
        heights.append(float(z.mean()))
        areas.append(abs(float(np.cross(xy - xy[0], np.roll(xy, -1, axis=0) - xy[0]).sum())))
    heights, areas = np.array(heights), np.array(areas)
    avatar = cells.avatar
    bins = np.round(heights / avatar.step_height)
    levels = []
    totals = {b: areas[bins == b].sum() for b in np.unique(bins)}
    largest = max(totals.values())
    for b, total in sorted(totals.items(), key=lambda bt: -bt[1]):
        level = float(heights[bins == b].min())
        if total >= 0.15 * largest and all(abs(level - k) >= avatar.clearance for k in levels):
            levels.append(level)
    levels.sort()
    starts = [-np.inf] + [k - avatar.step_height for k in levels[1:]]
    return list(zip(starts, starts[1:] + [np.inf]))


def render_map(cells, path=None, width=900, region=None, counts=None):
    """An (H, W, 3) uint8 image of the cells over ``region`` (x0, y0, x1, y1 in world
    units; default: the scene's bounding box), shaded by ``counts`` per cell (default:
    the number of faces over it), with an optional walked ``path`` of (x, y) points
    (None entries break the line)."""
    grid = cells.grid
    if region is None:
        region = scene_region(cells)
    x0, y0, x1, y1 = region
    scale = width / (x1 - x0)
    height = _panel_height(region, width)
    image = np.empty((height, width, 3), dtype=np.uint8)
    image[:] = BACKGROUND
    if counts is None:
        counts = np.array([len(f) for f in cells.cell_faces()], dtype=np.int32)
    shades = _shades(counts)
    topo = cells.topology
    for cell in range(topo.cell_count):
        rec = cells.record(cell)
        wx, wy = grid.to_world(np.asarray(rec.xs), np.asarray(rec.ys))
        _fill_convex(image, (wx - x0) * scale, (y1 - wy) * scale, shades[cell])
    referenced = np.diff(cells.ref_start) > 0
    for cell in range(topo.cell_count):
        rec = cells.record(cell)
        wx, wy = grid.to_world(np.asarray(rec.xs), np.asarray(rec.ys))
        px, py = (wx - x0) * scale, (y1 - wy) * scale
        n = len(px)
        for i, edge in enumerate(rec.edges):
            colour = FACE_EDGE if referenced[edge] else EDGE
            _line(image, px[i], py[i], px[(i + 1) % n], py[(i + 1) % n], colour)
    for a, b in zip(path or [], (path or [])[1:]):
        if a is not None and b is not None:
            _line(image, (a[0] - x0) * scale, (y1 - a[1]) * scale, (b[0] - x0) * scale,
                  (y1 - b[1]) * scale, PATH, thick=True)
    return image


def scene_region(cells):
    """(x0, y0, x1, y1): the scene's bounding box with a small margin, world units."""
    verts = cells.scene.vertices
    if len(verts):
        (x0, y0), (x1, y1) = verts[:, :2].min(axis=0), verts[:, :2].max(axis=0)
    else:
        x0 = y0 = 0.0
        x1 = y1 = 1.0
    pad = 0.03 * max(x1 - x0, y1 - y0, 1e-9)
    return (x0 - pad, y0 - pad, x1 + pad, y1 + pad)


def _panel_height(region, width):
    x0, y0, x1, y1 = region
    return max(1, int(round((y1 - y0) * width / (x1 - x0))))


def map_size(cells, width=900):
    """(width, height) in pixels of what ``render_storeys`` draws: known before drawing."""
    panels = len(storeys(cells))
    return panels * width + GAP * (panels - 1), _panel_height(scene_region(cells), width)


def _shades(counts):
    """Light to dark blue-grey by the number of faces over a cell; white where none."""
    counts = np.asarray(counts)
    top = max(int(counts.max()) if len(counts) else 1, 1)
    level = counts / top
    base = np.array([235.0, 240.0, 250.0])
    deep = np.array([70.0, 110.0, 170.0])
    colours = base + (deep - base) * level[:, None]
    colours[counts == 0] = BACKGROUND
    return colours.astype(np.uint8)


def _fill_convex(image, px, py, colour):
    h, w = image.shape[:2]
    lo_x, hi_x = int(max(np.floor(px.min()), 0)), int(min(np.ceil(px.max()), w - 1))
    lo_y, hi_y = int(max(np.floor(py.min()), 0)), int(min(np.ceil(py.max()), h - 1))
    if lo_x > hi_x or lo_y > hi_y:
        return
    gx, gy = np.meshgrid(np.arange(lo_x, hi_x + 1) + 0.5, np.arange(lo_y, hi_y + 1) + 0.5)
    inside = np.ones(gx.shape, dtype=bool)
    n = len(px)
    # the image's y runs down, so a CCW cell turns clockwise here: inside is cross <= 0
    for i in range(n):
        ax, ay, bx, by = px[i], py[i], px[(i + 1) % n], py[(i + 1) % n]
        inside &= (bx - ax) * (gy - ay) - (by - ay) * (gx - ax) <= 0
    image[lo_y:hi_y + 1, lo_x:hi_x + 1][inside] = colour


def _line(image, ax, ay, bx, by, colour, thick=False):
    h, w = image.shape[:2]
    steps = int(max(abs(bx - ax), abs(by - ay))) + 1
    t = np.linspace(0.0, 1.0, steps + 1)
    xs = np.round(ax + (bx - ax) * t).astype(int)
    ys = np.round(ay + (by - ay) * t).astype(int)
    offsets = ((0, 0), (1, 0), (0, 1), (-1, 0), (0, -1)) if thick else ((0, 0),)
    for dx, dy in offsets:
        x, y = xs + dx, ys + dy
        ok = (x >= 0) & (x < w) & (y >= 0) & (y < h)
        image[y[ok], x[ok]] = colour


def write_png(path, image):
    """Write an (H, W, 3) uint8 image as PNG, atomically (temporary file, then rename)."""
    image = np.ascontiguousarray(image, dtype=np.uint8)
    h, w = image.shape[:2]
    raw = b"".join(b"\x00" + image[row].tobytes() for row in range(h))

    def chunk(kind, data):
        body = kind + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body))

    data = (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b""))
    write_atomically(path, data)
