"""Top-down pictures of a cell structure, like the paper's Figure 5(b), as PNG files.

Cells are shaded by how many faces lie over them; cell edges are drawn dark, edges that
hold face references darker. ``compose_map`` turns map rasters into a picture a reader
can read on its own: a titled panel per storey with its floor height, axes in scene units,
a scale bar, a north arrow and a legend of the colours (the check's maps use it too).
Plain numpy and zlib, text in a built-in 5 x 7 bitmap font: no imaging library needed.
"""

import math
import struct
import zlib
from typing import NamedTuple

import numpy as np

from .files import write_atomically
from .pieces import VERTICAL, WALKABLE

BACKGROUND = (250, 250, 248)
EDGE = (150, 150, 160)
FACE_EDGE = (40, 40, 60)
PATH = (220, 40, 30)
PAPER = (255, 255, 255)
INK = (40, 40, 48)
WALL = (120, 60, 40)
LOOSE = (150, 185, 140)

# 5 x 7 glyphs and a row for descenders: eight rows, top first, two hex digits each;
# bit 4 is the leftmost column
FONT = {
    'A': "0e11111f11111100", 'B': "1e11111e11111e00", 'C': "0e11101010110e00",
    'D': "1c12111111121c00", 'E': "1f10101e10101f00", 'F': "1f10101e10101000",
    'G': "0e11101711110f00", 'H': "1111111f11111100", 'I': "0e04040404040e00",
    'J': "0702020202120c00", 'K': "1112141814121100", 'L': "1010101010101f00",
    'M': "111b151511111100", 'N': "1111191513111100", 'O': "0e11111111110e00",
    'P': "1e11111e10101000", 'Q': "0e11111115120d00", 'R': "1e11111e14121100",
    'S': "0f10100e01011e00", 'T': "1f04040404040400", 'U': "1111111111110e00",
    'V': "11111111110a0400", 'W': "1111111515150a00", 'X': "11110a040a111100",
    'Y': "1111110a04040400", 'Z': "1f01020408101f00", 'a': "00000e010f110f00",
    'b': "1010161911111e00", 'c': "00000e1010110e00", 'd': "01010d1311110f00",
    'e': "00000e111f100e00", 'f': "0609081c08080800", 'g': "00000f11110f010e",
    'h': "1010161911111100", 'i': "04000c0404040e00", 'j': "020006020202120c",
    'k': "1010121418141200", 'l': "0c04040404040e00", 'm': "00001a1515111100",
    'n': "0000161911111100", 'o': "00000e1111110e00", 'p': "00001e11111e1010",
    'q': "00000f11110f0101", 'r': "0000161910101000", 's': "00000f100e011e00",
    't': "08081c0808090600", 'u': "0000111111130d00", 'v': "00001111110a0400",
    'w': "0000111115150a00", 'x': "0000110a040a1100", 'y': "00001111110f010e",
    'z': "00001f0204081f00", '0': "0e11131519110e00", '1': "040c040404040e00",
    '2': "0e11010204081f00", '3': "1f02040201110e00", '4': "02060a121f020200",
    '5': "1f101e0101110e00", '6': "0608101e11110e00", '7': "1f01020408080800",
    '8': "0e11110e11110e00", '9': "0e11110f01020c00", '.': "00000000000c0c00",
    ',': "000000000c040800", ':': "000c0c000c0c0000", ';': "000c0c000c040800",
    '-': "0000001f00000000", '+': "0004041f04040000", '=': "00001f001f000000",
    '(': "0204080808040200", ')': "0804020202040800", '[': "0e08080808080e00",
    ']': "0e02020202020e00", '/': "0001020408100000", '%': "1819020408130300",
    "'": "0c04080000000000", '!': "0404040404000400", '?': "0e11010204000400",
    '_': "0000000000001f00", '<': "0204081008040200", '>': "0804020102040800",
}
GLYPHS = {ch: np.array([[row >> (4 - col) & 1 for col in range(5)]
                        for row in bytes.fromhex(rows)], dtype=bool)
          for ch, rows in FONT.items()}
MARGIN = 16
GAP = 28          # between panels
TITLE_SCALE = 2


class Panel(NamedTuple):
    """One storey's map for ``compose_map``."""

    title: str
    height: float | None      # the storey's floor height; None where there is no floor
    raster: np.ndarray        # (H, W, 3) uint8, rows from north (+y) to south
    corner: tuple             # world (x, y) of the raster's lower-left corner
    pixel: float              # world size of a pixel


def render_storeys(cells, path=None, width=900):
    """A map of the cells, one titled panel per storey (lowest first, ``width`` pixels
    wide each), with legend, axes, scale bar and north arrow; and the storeys' height
    bands. A walked ``path`` of (x, y, z) points is drawn on the storey of each point."""
    levels = storey_levels(cells)
    bands = storeys(cells, levels)
    # the height of every face over each cell, at the cell's centre
    heights = []
    for cell, faces in enumerate(cells.cell_faces()):
        rec = cells.record(cell)
        cx, cy = sum(rec.xs) / len(rec.xs), sum(rec.ys) / len(rec.ys)
        heights.append([cells.piece(p).height(cx, cy) for p in faces])
    counts = [np.array([sum(1 for h in hs if lo <= h < hi) for hs in heights], dtype=np.int32)
              for lo, hi in bands]
    # one shade per face count on every panel, so that the legend holds for all of them
    top = max([1] + [int(c.max()) for c in counts if len(c)])
    region = scene_region(cells)
    x0, _, x1, y1 = region
    pixel = (x1 - x0) / width
    panels = []
    for k, ((lo, hi), level, shown) in enumerate(zip(bands, levels, counts), 1):
        legs = None if path is None else [(x, y) if lo <= z < hi else None for x, y, z in path]
        raster = render_map(cells, legs, width=width, region=region, counts=shown, top=top,
                            storey=(lo, hi, level))
        panels.append(Panel(f"Storey {k}", level, raster, (x0, y1 - len(raster) * pixel),
                            pixel))
    legend = [(f"{n} face{'s' if n > 1 else ''} over a cell", tuple(_shades([n], top)[0]))
              for n in sorted({1, *(round(top * q) for q in (0.25, 0.5, 0.75)), top} - {0})]
    legend += [("no face over it", BACKGROUND), ("cell edge", EDGE),
               ("cell edge carrying faces", FACE_EDGE),
               ("small floor, in no cell (a tread, a post's top)", LOOSE), ("wall", WALL)]
    if path is not None:
        legend.append(("walked path", PATH))
    return compose_map(panels, legend), bands


def storey_levels(cells):
    """Floor heights of the storeys, lowest first: levels holding a large share of the
    walkable area, at least a clearance apart ([None] when nothing is walkable)."""
    heights, areas = walkable_facets(cells)
    if len(heights) == 0:
        return [None]
    avatar = cells.avatar
    bins = np.round(heights / avatar.step_height)
    levels = []
    totals = {b: areas[bins == b].sum() for b in np.unique(bins)}
    largest = max(totals.values())
    for b, total in sorted(totals.items(), key=lambda bt: -bt[1]):
        level = float(heights[bins == b].min())
        if total >= 0.15 * largest and all(abs(level - k) >= avatar.clearance for k in levels):
            levels.append(level)
    return sorted(levels)


def walkable_facets(cells):
    """(mean height, area seen from above) of every walkable facet, in scene units."""
    pieces, scene = cells.pieces, cells.scene
    walkable = np.flatnonzero(pieces.kind == WALKABLE)
    if len(walkable) == 0:
        return np.zeros(0), np.zeros(0)
    # a facet's area: its faces' areas seen from above (they do not overlap)
    xy = scene.vertices[scene.corners, :2]
    nxt = np.arange(len(xy)) + 1
    nxt[scene.corner_start[1:] - 1] = scene.corner_start[:-1]
    cross = xy[:, 0] * xy[nxt, 1] - xy[nxt, 0] * xy[:, 1]
    face_area = np.abs(np.add.reduceat(cross, scene.corner_start[:-1])) / 2
    counts = np.diff(pieces.face_start)
    owner = np.repeat(np.arange(pieces.facet_count), counts)
    area = np.bincount(owner, weights=face_area[pieces.face], minlength=pieces.facet_count)
    ends = pieces.edge.ravel()
    edge_owner = np.repeat(pieces.edge_facet(), 2)
    height = np.bincount(edge_owner, weights=pieces.vertex_z[ends],
                         minlength=pieces.facet_count) / np.maximum(
        np.bincount(edge_owner, minlength=pieces.facet_count), 1)
    return height[walkable], area[walkable]


def storeys(cells, levels=None):
    """Height bands [lo, hi) of the storeys at ``levels`` (default: ``storey_levels``),
    lowest first; each band starts a step below its level."""
    levels = storey_levels(cells) if levels is None else levels
    starts = [-np.inf] + [k - cells.avatar.step_height for k in levels[1:]]
    return list(zip(starts, starts[1:] + [np.inf]))


def scene_region(cells):
    """(x0, y0, x1, y1): the scene's bounding box in world units, with a margin."""
    verts = cells.scene.vertices
    if len(verts):
        (x0, y0), (x1, y1) = verts[:, :2].min(axis=0), verts[:, :2].max(axis=0)
    else:
        x0 = y0 = 0.0
        x1 = y1 = 1.0
    pad = 0.03 * max(x1 - x0, y1 - y0, 1e-9)
    return float(x0 - pad), float(y0 - pad), float(x1 + pad), float(y1 + pad)


def map_size(cells, width=900):
    """(width, height) in pixels that ``render_storeys`` draws, at most (known before
    drawing): the panels' rasters side by side, with room for titles, axes and legend."""
    x0, y0, x1, y1 = scene_region(cells)
    panels = len(storeys(cells))
    height = max(1, int(round((y1 - y0) * width / (x1 - x0))))
    per_row = math.ceil(panels / math.ceil(panels / 3))
    rows = math.ceil(panels / per_row)
    return per_row * (width + 120 + GAP), rows * (height + 120 + GAP) + 200


def render_map(cells, path=None, width=900, region=None, counts=None, top=None,
               storey=None):
    """An (H, W, 3) uint8 image of the cells over ``region`` (x0, y0, x1, y1 in world
    units; default: ``scene_region``), shaded by ``counts`` per cell (default: the number
    of faces over it) from white to the deepest shade at ``top`` (default: the largest
    count); over them the loose floors and the walls of the ``storey`` (lo, hi, floor
    height: its band of heights; default: all), none of which are in the cells; and an
    optional walked ``path`` of (x, y) points (None entries break it)."""
    grid = cells.grid
    x0, y0, x1, y1 = scene_region(cells) if region is None else region
    scale = width / (x1 - x0)
    height = max(1, int(round((y1 - y0) * scale)))
    image = np.empty((height, width, 3), dtype=np.uint8)
    image[:] = BACKGROUND
    if counts is None:
        counts = np.array([len(f) for f in cells.cell_faces()], dtype=np.int32)
    shades = _shades(counts, top)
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
    loose, walls = _out_of_cells(cells, *(storey or (-np.inf, np.inf, None)))

    def to_image(gx, gy):
        wx, wy = grid.to_world(np.asarray(gx), np.asarray(gy))
        return (wx - x0) * scale, (y1 - wy) * scale

    for segments in loose:
        ax, ay = to_image(segments[:, 0], segments[:, 1])
        bx, by = to_image(segments[:, 2], segments[:, 3])
        _fill_outline(image, ax, ay, bx, by, LOOSE)
        for i in range(len(ax)):
            _line(image, ax[i], ay[i], bx[i], by[i], FACE_EDGE)
    for ax, ay, bx, by in walls:
        (pax, pbx), (pay, pby) = to_image([ax, bx], [ay, by])
        _line(image, pax, pay, pbx, pby, WALL, thick=True)
    for a, b in zip(path or [], (path or [])[1:]):
        if a is not None and b is not None:
            _line(image, (a[0] - x0) * scale, (y1 - a[1]) * scale, (b[0] - x0) * scale,
                  (y1 - b[1]) * scale, PATH, thick=True)
    return image


def _out_of_cells(cells, lo, hi, level):
    """The outlines (arrays of segments, grid units) of the loose floors whose middle
    height is in [lo, hi), and the snapped footprints of the walls standing on the floor
    at ``level`` (from below a step over it to above that; None: every wall)."""
    pieces = cells.pieces
    step = cells.avatar.step_height
    loose, walls = [], []
    for f in np.flatnonzero(pieces.loose[pieces.facet_piece()]).tolist():
        rec = cells.facet(f)
        if lo <= (rec.zmin + rec.zmax) / 2 < hi:
            loose.append(np.array(rec.segments, dtype=np.float64))
    for f in np.flatnonzero(pieces.kind == VERTICAL).tolist():
        rec = cells.facet(f)
        if level is None or rec.zmin < level + step < rec.zmax:
            walls.append(rec.foot)
    return loose, walls


def _fill_outline(image, ax, ay, bx, by, colour):
    """Fill the even-odd inside of an outline of segments a-b (image coordinates)."""
    h, w = image.shape[:2]
    lo_y = int(max(np.floor(min(ay.min(), by.min())), 0))
    hi_y = int(min(np.ceil(max(ay.max(), by.max())), h - 1))
    for row in range(lo_y, hi_y + 1):
        y = row + 0.5
        cross = (ay > y) != (by > y)
        if not cross.any():
            continue
        xs = np.sort(ax[cross] + (y - ay[cross]) * (bx[cross] - ax[cross]) /
                     (by[cross] - ay[cross]))
        for left, right in zip(xs[::2], xs[1::2]):
            c0, c1 = max(int(np.ceil(left - 0.5)), 0), min(int(np.floor(right - 0.5)), w - 1)
            if c0 <= c1:
                image[row, c0:c1 + 1] = colour


def _shades(counts, top=None):
    """Light to dark blue-grey by the number of faces over a cell (the darkest at
    ``top``, default the largest count); the background colour where there is none."""
    counts = np.asarray(counts)
    if top is None:
        top = int(counts.max()) if len(counts) else 1
    level = np.minimum(counts / max(top, 1), 1.0)
    base = np.array([235.0, 240.0, 250.0])
    deep = np.array([70.0, 110.0, 170.0])
    colours = base + (deep - base) * level[:, None]
    colours[counts == 0] = BACKGROUND
    return colours.astype(np.uint8)


# ----- composing a readable map --------------------------------------------------------------
def compose_map(panels, legend):
    """One RGB image of ``panels`` (``Panel``: one per storey, lowest first), each titled
    with its floor height, framed, with axes in scene units, a scale bar and a north
    arrow, up to three in a row; below them the ``legend``, [(label, (r, g, b))]."""
    if not panels:
        raise ValueError("compose_map: no panels to draw")
    blocks = [_panel_block(panel) for panel in panels]
    per_row = math.ceil(len(blocks) / math.ceil(len(blocks) / 3))
    rows = [blocks[i:i + per_row] for i in range(0, len(blocks), per_row)]
    inner = max(sum(b.shape[1] for b in row) + GAP * (len(row) - 1) for row in rows)
    key = _legend(legend, max(inner, 240))
    height = (MARGIN * 2 + sum(max(b.shape[0] for b in row) for row in rows)
              + GAP * (len(rows) - 1) + GAP // 2 + key.shape[0])
    image = np.empty((height, max(inner, key.shape[1]) + 2 * MARGIN, 3), dtype=np.uint8)
    image[:] = PAPER
    y = MARGIN
    for row in rows:
        x = MARGIN
        for block in row:
            image[y:y + block.shape[0], x:x + block.shape[1]] = block
            x += block.shape[1] + GAP
        y += max(b.shape[0] for b in row) + GAP
    y -= GAP - GAP // 2
    image[y:y + key.shape[0], MARGIN:MARGIN + key.shape[1]] = key
    return image


def _panel_block(panel):
    """A storey's panel: title, the framed raster with tick labels on its left and bottom
    edges, and under it a scale bar and a north arrow."""
    raster = np.asarray(panel.raster, dtype=np.uint8)
    h, w = raster.shape[:2]
    (x0, y0), pixel = panel.corner, panel.pixel
    if not (h and w and pixel > 0):
        raise ValueError(f"compose_map: panel {panel.title!r} needs a raster with pixels and "
                         f"a positive pixel size, got {h} x {w} and {pixel}")
    step = _round_length(max(w, h) * pixel / 5)
    xs = _ticks(x0, x0 + w * pixel, step)
    ys = _ticks(y0, y0 + h * pixel, step)
    left = max([_text_width(_number(v, step)) for v in ys] + [6]) + 6
    title = panel.title if panel.height is None else \
        f"{panel.title}, floor at z = {_number(panel.height, 0.01)}"
    top = 8 * TITLE_SCALE + 14
    fx, fy = left, top        # the frame's top-left pixel; the raster starts one further in
    # the x axis's letter goes right of where the last tick's label can reach
    x_letter = fx + w + 6 + max([_text_width(_number(v, step)) // 2 for v in xs] + [0])
    bar = _round_length(w * pixel / 4)
    bar_end = fx + 1 + round(bar / pixel) + _text_width(_scale_label(bar))
    arrow = max(fx + w + 2 - 9, bar_end + 12)
    width = max(x_letter + 6, arrow + 10, _text_width(title, TITLE_SCALE) + 1)
    block = np.empty((top + h + 2 + 16 + 24, width, 3), dtype=np.uint8)
    block[:] = PAPER
    _text(block, 0, 0, title, INK, TITLE_SCALE)
    block[fy:fy + h + 2, fx:fx + w + 2] = INK
    block[fy + 1:fy + 1 + h, fx + 1:fx + 1 + w] = raster
    for v in xs:
        px = fx + 1 + int(round((v - x0) / pixel))
        block[fy + h + 2:fy + h + 5, px] = INK
        label = _number(v, step)
        _text(block, px - _text_width(label) // 2, fy + h + 7, label, INK)
    for v in ys:
        py = fy + h - int(round((v - y0) / pixel))
        block[py, fx - 3:fx] = INK
        label = _number(v, step)
        _text(block, fx - 5 - _text_width(label), py - 3, label, INK)
    _text(block, x_letter, fy + h + 7, "x", INK)
    _text(block, fx - 5 - _text_width("y"), fy - 13, "y", INK)
    _scale_bar(block, fx + 1, fy + h + 2 + 20, bar, pixel)
    _north_arrow(block, arrow, fy + h + 2 + 16)
    return block


def _scale_label(length):
    return f"{_number(length, length)} scene units"


def _scale_bar(image, x, y, length, pixel):
    """A bar of ``length`` scene units in four segments, dark and light, labelled."""
    n = max(int(round(length / pixel)), 4)
    image[y:y + 6, x:x + n + 1] = INK
    for k in range(4):
        if k % 2:
            image[y + 1:y + 5, x + 1 + k * n // 4:x + (k + 1) * n // 4] = PAPER
    _text(image, x - 2, y + 9, "0", INK)
    _text(image, x + n - 2, y + 9, _scale_label(length), INK)


def _north_arrow(image, x, y):
    """An arrow pointing to +y, 9 pixels wide, with N above it; (x, y) its top-left."""
    _text(image, x + 2, y, "N", INK)
    for row in range(12):
        half = row * 4 // 11
        image[y + 9 + row, x + 4 - half:x + 5 + half] = INK


def _legend(legend, width):
    """Swatches and labels flowing in lines no wider than ``width`` pixels."""
    placed, x, y = [], 0, 0
    for label, colour in legend:
        item = 14 + _text_width(label)
        if x and x + item > width:
            x, y = 0, y + 16
        placed.append((x, y, label, colour))
        x += item + 18
    key = np.empty((y + 13, width, 3), dtype=np.uint8)
    key[:] = PAPER
    for x, y, label, colour in placed:
        key[y:y + 11, x:x + 11] = INK
        key[y + 1:y + 10, x + 1:x + 10] = colour
        _text(key, x + 15, y + 2, label, INK)
    return key


def _round_length(most):
    """The largest 1, 2 or 5 times a power of ten that is at most ``most``."""
    unit = 10.0 ** math.floor(math.log10(most))
    return next(m * unit for m in (5, 2, 1) if m * unit <= most)


def _ticks(lo, hi, step):
    return [k * step for k in range(math.ceil(lo / step), math.floor(hi / step) + 1)]


def _number(value, step):
    """``value`` with as many decimals as ``step`` needs."""
    decimals = max(0, -math.floor(math.log10(step) + 1e-9))
    text = f"{value:.{decimals}f}"
    return text.lstrip("-") if float(text) == 0 else text   # never "-0"


def _text_width(text, scale=1):
    return max(len(text) * 6 - 1, 0) * scale


def _text(image, x, y, text, colour, scale=1):
    """Draw ``text`` with its top-left corner at pixel (x, y), clipped to the image."""
    h, w = image.shape[:2]
    for ch in text:
        glyph = GLYPHS.get(ch, GLYPHS["?"]) if ch != " " else None
        if glyph is not None:
            mask = np.repeat(np.repeat(glyph, scale, axis=0), scale, axis=1)
            rows, cols = np.nonzero(mask)
            rows, cols = rows + y, cols + x
            ok = (rows >= 0) & (rows < h) & (cols >= 0) & (cols < w)
            image[rows[ok], cols[ok]] = colour
        x += 6 * scale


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
