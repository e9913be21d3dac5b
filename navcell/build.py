"""Building the cell structure (§3.2): BSP splitting of convex cells by face edges.

The split runs breadth-first: every cell that still holds face edges is split in the same
numpy pass, so the work per pass is vectorized over all face-edge pieces at once. Only the
cell polygons are cut in Python, one short loop per split cell.
"""

import math
import time

import numpy as np

from .cells import CellStructure, bsp_arrays
from .geometry import GRID, ROOT_MARGIN, Grid, along, canonical_lines, scene_pieces
from .halfedge import Topology, face_edge_refs
from .scene import Avatar

MAX_CELL_LINES = 8      # §4.3 footnote: bound on a cell's non-collinear boundary lines
CANDIDATES = 6          # §4.2: splitters tried per cell
ON_LINE = 1e-6          # grid units: a polygon vertex this close to a split line is on it


def build(scene, avatar=None, incremental=False):
    """The full cell structure of ``scene`` for ``avatar`` (defaults: ``Avatar()``)."""
    if incremental:
        raise NotImplementedError("incremental builds are not available yet")
    avatar = avatar or Avatar()
    started = time.perf_counter()
    grid = Grid.fitting(scene.vertices)
    pieces = scene_pieces(scene, grid, avatar.min_walkable_nz)
    edges = face_edges(pieces)
    lines = LineTable(edges.lines)
    splits = bsp(lines, edges.bsp_segments(), _root_polygon(lines))
    bound_cell_lines(lines, splits)
    topology, edge_spans = Topology.from_cells(lines.abc, splits.leaf_polygons())
    refs = face_edge_refs(topology, edge_spans, edges, pieces)
    return CellStructure(scene, avatar, grid, pieces, lines.abc, bsp_arrays(splits), topology,
                         refs,
                         face_edge_count=len(edges.piece),
                         build_seconds=time.perf_counter() - started)


class FaceEdges:
    """Projected face edges: per row, the piece it bounds and its snapped segment."""

    def __init__(self, piece, p, q):
        self.piece = piece
        self.p = p
        self.q = q
        abc = canonical_lines(p, q)
        self.lines, self.line = np.unique(abc, axis=0, return_inverse=True)
        self.line = self.line.reshape(-1)
        tp = along(abc.astype(np.float64), p)
        tq = along(abc.astype(np.float64), q)
        swap = tq < tp
        self.t0 = np.where(swap, tq, tp)
        self.t1 = np.where(swap, tp, tq)
        self.start = np.where(swap[:, None], q, p)
        self.end = np.where(swap[:, None], p, q)

    def bsp_segments(self):
        """Per line, the union of its face edges: what the BSP has to insert."""
        order = np.lexsort((self.t0, self.line))
        line, t0, t1 = self.line[order], self.t0[order], self.t1[order]
        start, end = self.start[order], self.end[order]
        new_line = np.concatenate([[True], line[1:] != line[:-1]])
        group_id = np.cumsum(new_line) - 1
        run_max = _grouped_running_max(t1, group_id)
        prev_max = np.concatenate([[-np.inf], run_max[:-1]])
        opens = new_line | (t0 > prev_max)
        run = np.cumsum(opens) - 1
        first = np.flatnonzero(opens)
        # the end point of each run: the member reaching furthest
        last = np.zeros(len(first), dtype=np.int64)
        best = np.full(len(first), -np.inf)
        np.maximum.at(best, run, t1)
        hit = t1 == best[run]
        last[run[hit]] = np.flatnonzero(hit)
        return line[first], start[first].astype(np.float64), end[last].astype(np.float64)


def _grouped_running_max(values, group_id):
    """Running maximum of ``values`` restarting at each new group (groups are contiguous)."""
    span = values.max() - values.min() + 1.0 if len(values) else 1.0
    shifted = values + group_id * span * 2.0 if len(values) else values
    return np.maximum.accumulate(shifted) - group_id * span * 2.0


def face_edges(pieces):
    """Snapped face edges of flat pieces, and one segment for each vertical piece."""
    starts = pieces.starts
    counts = np.diff(starts)
    owner = np.repeat(np.arange(len(pieces)), counts)
    nxt = np.arange(len(owner)) + 1
    nxt[starts[1:] - 1] = starts[:-1]
    flat = ~pieces.vertical[owner]
    p = pieces.snapped[flat]
    q = pieces.snapped[nxt[flat]]
    piece = owner[flat]
    vp, vq, vpiece = _vertical_segments(pieces)
    p = np.concatenate([p, vp])
    q = np.concatenate([q, vq])
    piece = np.concatenate([piece, vpiece])
    keep = (p != q).any(axis=1)
    return FaceEdges(piece[keep], p[keep].astype(np.int64), q[keep].astype(np.int64))


def _vertical_segments(pieces):
    """The snapped extreme points of each vertical piece along its horizontal direction."""
    ids = np.flatnonzero(pieces.vertical)
    counts = (pieces.starts[ids + 1] - pieces.starts[ids]).astype(np.int64)
    owner = np.repeat(np.arange(len(ids)), counts)
    rows = np.repeat(pieces.starts[ids], counts) + (
        np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts))
    xy = pieces.xy[rows]
    first = pieces.xy[pieces.starts[ids]]
    rel = xy - first[owner]
    far = rows[_first_of_each(-(rel ** 2).sum(axis=1), owner, counts)]
    direction = pieces.xy[far] - first
    s = (rel * direction[owner]).sum(axis=1)
    lo = rows[_first_of_each(s, owner, counts)]
    hi = rows[_first_of_each(-s, owner, counts)]
    return pieces.snapped[lo], pieces.snapped[hi], ids


def _first_of_each(values, owner, counts):
    """Index (into values) of the smallest value of each owner's contiguous run."""
    order = np.lexsort((values, owner))
    return order[np.cumsum(counts) - counts]


class LineTable:
    """Every line the structure uses: face-edge lines first, then root and extra lines."""

    def __init__(self, face_lines):
        self.abc = face_lines.astype(np.int64)
        self.ints = self.abc.tolist()   # exact Python ints, for line intersections
        self._index = None

    def id_of(self, a, b, c):
        if self._index is None:
            self._index = {tuple(r): i for i, r in enumerate(self.abc.tolist())}
        key = (a, b, c)
        if key not in self._index:
            self._index[key] = len(self.abc)
            self.abc = np.vstack([self.abc, np.array([key], dtype=np.int64)])
            self.ints.append(list(key))
        return self._index[key]


def _root_polygon(lines):
    lo, hi = -ROOT_MARGIN, GRID + ROOT_MARGIN
    left = lines.id_of(1, 0, -lo)
    right = lines.id_of(1, 0, -hi)
    bottom = lines.id_of(0, 1, -lo)
    top = lines.id_of(0, 1, -hi)
    xs = [lo, hi, hi, lo]
    ys = [lo, lo, hi, hi]
    return xs, ys, [bottom, right, top, left]


class Splits:
    """The BSP tree: node polygons, split lines and children; leaves are the cells."""

    def __init__(self, root):
        self.polygon = [root]   # per node: (xs, ys, edge line ids), convex, CCW
        self.line = [-1]        # split line per internal node, -1 for a leaf
        self.positive = [-1]    # child on the side a x + b y + c > 0
        self.negative = [-1]

    def split(self, node, line, positive, negative):
        count = len(self.polygon)
        self.polygon += (positive, negative)
        self.line += (-1, -1)
        self.positive += (-1, -1)
        self.negative += (-1, -1)
        self.line[node] = line
        self.positive[node] = count
        self.negative[node] = count + 1

    def leaves(self):
        return [i for i, ln in enumerate(self.line) if ln < 0]

    def leaf_polygons(self):
        return [self.polygon[i] for i in self.leaves()]


def bsp(lines, segments, root):
    """Split the root cell until every face-edge segment lies on a cell edge."""
    seg_line, seg_p, seg_q = segments
    splits = Splits(root)
    piece_seg = np.arange(len(seg_line))
    u0 = np.zeros(len(seg_line))
    u1 = np.ones(len(seg_line))
    node = np.zeros(len(seg_line), dtype=np.int64)
    rng = np.random.default_rng(0)
    positive = np.full(1, -1, dtype=np.int64)
    negative = np.full(1, -1, dtype=np.int64)
    while len(piece_seg):
        nodes, chosen = choose_splitters(lines.abc, seg_line, seg_p, seg_q, piece_seg, u0, u1,
                                         node, rng)
        node_line = np.full(len(splits.line), -1, dtype=np.int64)
        node_line[nodes] = chosen
        done = []
        for n, ln in zip(nodes.tolist(), chosen.tolist()):
            halves = split_polygon(splits.polygon[n], ln, lines.ints)
            if halves is not None:
                splits.split(n, ln, *halves)
                done.append(n)
        grown = len(splits.line) - len(positive)
        positive = np.concatenate([positive, np.full(grown, -1, dtype=np.int64)])
        negative = np.concatenate([negative, np.full(grown, -1, dtype=np.int64)])
        done = np.asarray(done, dtype=np.int64)
        positive[done] = [splits.positive[n] for n in done.tolist()]
        negative[done] = positive[done] + 1
        piece_seg, u0, u1, node = _classify(lines.abc[node_line[node]], seg_p, seg_q,
                                            piece_seg, u0, u1, node, positive, negative)
    return splits


def choose_splitters(abc, seg_line, seg_p, seg_q, piece_seg, u0, u1, node, rng):
    """Per cell, the line of the candidate (§4.2) that cuts the fewest face edges.

    Up to CANDIDATES pieces per cell are tried, all cells at once; ties go to the more
    even split. Returns (cells, chosen lines).
    """
    order = np.lexsort((rng.random(len(node)), node))
    sorted_node = node[order]
    nodes, first, counts = np.unique(sorted_node, return_index=True, return_counts=True)
    rank = np.arange(len(order)) - np.repeat(first, counts)
    picked = order[rank < CANDIDATES]
    slot = rank[rank < CANDIDATES]
    node_index = np.searchsorted(nodes, node)
    cand = np.full((len(nodes), CANDIDATES), -1, dtype=np.int64)
    cand[np.searchsorted(nodes, node[picked]), slot] = seg_line[piece_seg[picked]]
    p, q = seg_p[piece_seg], seg_q[piece_seg]
    scores = np.full((len(nodes), CANDIDATES), np.inf)
    for j in range(CANDIDATES):
        line = cand[node_index, j]
        valid = line >= 0
        coef = abc[np.where(valid, line, 0)].astype(np.float64)
        d0 = coef[:, 0] * p[:, 0] + coef[:, 1] * p[:, 1] + coef[:, 2]
        d1 = coef[:, 0] * q[:, 0] + coef[:, 1] * q[:, 1] + coef[:, 2]
        crosses = ((d0 > 0) & (d1 < 0)) | ((d0 < 0) & (d1 > 0))
        with np.errstate(divide="ignore", invalid="ignore"):
            uc = np.where(crosses, d0 / (d0 - d1), 0.5)
        cut = crosses & (u0 < uc) & (u1 > uc) & valid
        side = np.where(d0 + d1 > 0, 1, -1) * valid
        cuts = np.bincount(node_index, weights=cut, minlength=len(nodes))
        balance = np.abs(np.bincount(node_index, weights=side, minlength=len(nodes)))
        score = cuts * len(node) + balance
        scores[:, j] = np.where(cand[:, j] >= 0, score, np.inf)
    best = np.argmin(scores, axis=1)
    return nodes, cand[np.arange(len(nodes)), best]


def _classify(coef, seg_p, seg_q, piece_seg, u0, u1, node, positive, negative):
    """Send each piece to the child cell it falls in, cutting the ones that straddle.

    ``coef`` is the line chosen for each piece's cell. Pieces on that line are inserted
    and leave the queue. A cell the line only touched (a sliver) was not split: its
    other pieces stay where they are.
    """
    coef = coef.astype(np.float64)
    p, q = seg_p[piece_seg], seg_q[piece_seg]
    d0 = coef[:, 0] * p[:, 0] + coef[:, 1] * p[:, 1] + coef[:, 2]
    d1 = coef[:, 0] * q[:, 0] + coef[:, 1] * q[:, 1] + coef[:, 2]
    keep = (d0 != 0) | (d1 != 0)
    piece_seg, u0, u1, node, d0, d1 = (a[keep] for a in (piece_seg, u0, u1, node, d0, d1))
    split = positive[node] >= 0
    crosses = ((d0 > 0) & (d1 < 0)) | ((d0 < 0) & (d1 > 0))
    with np.errstate(divide="ignore", invalid="ignore"):
        uc = np.where(crosses, d0 / (d0 - d1), 0.5)
    start_side = np.where(d0 != 0, d0 > 0, d1 > 0)
    end_side = np.where(d1 != 0, d1 > 0, d0 > 0)
    cut = crosses & (u0 < uc) & (u1 > uc) & split
    side = np.where(crosses & (u0 >= uc), end_side, start_side)
    # a cut piece: the part before uc keeps start_side, the part after takes end_side
    seg = np.concatenate([piece_seg, piece_seg[cut]])
    lo = np.concatenate([u0, uc[cut]])
    hi = np.concatenate([np.where(cut, uc, u1), u1[cut]])
    owner = np.concatenate([node, node[cut]])
    side = np.concatenate([side, end_side[cut]])
    moved = np.concatenate([split, np.ones(int(cut.sum()), bool)])
    child = np.where(side, positive[owner], negative[owner])
    owner = np.where(moved, child, owner)
    alive = hi - lo > 1e-12
    return seg[alive], lo[alive], hi[alive], owner[alive]


def split_polygon(polygon, line, line_ints):
    """Cut a convex CCW polygon by a line: (positive half, negative half), or None when
    the line does not cross its inside. Each half is (xs, ys, edge line ids)."""
    xs, ys, edge_lines = polygon
    ai, bi, ci = line_ints[line]
    a, b, c = float(ai), float(bi), float(ci)
    eps = ON_LINE * math.hypot(a, b)
    d = [a * x + b * y + c for x, y in zip(xs, ys)]
    if max(d) <= eps or min(d) >= -eps:
        return None
    side = [1 if v > eps else (-1 if v < -eps else 0) for v in d]
    px, py, pl, nx, ny, nl = [], [], [], [], [], []
    n = len(xs)
    for i in range(n):
        j = i + 1 if i + 1 < n else 0
        si, sj, li = side[i], side[j], edge_lines[i]
        x, y = xs[i], ys[i]
        if si == 0:
            # a vertex on the line starts the chord on the side the ring leaves for
            px.append(x), py.append(y), pl.append(line if sj < 0 else li)
            nx.append(x), ny.append(y), nl.append(line if sj > 0 else li)
            continue
        if si > 0:
            px.append(x), py.append(y), pl.append(li)
        else:
            nx.append(x), ny.append(y), nl.append(li)
        if si * sj < 0:
            cx, cy = _intersection(ai, bi, ci, line_ints[li])
            if cx is None:
                t = d[i] / (d[i] - d[j])
                cx, cy = x + t * (xs[j] - x), y + t * (ys[j] - y)
            # the crossing point: on the side being left the chord starts here
            px.append(cx), py.append(cy), pl.append(line if si > 0 else li)
            nx.append(cx), ny.append(cy), nl.append(line if si < 0 else li)
    return (px, py, pl), (nx, ny, nl)


def _intersection(a1, b1, c1, other):
    """The crossing of two integer lines, exact until the final rounding.

    Interpolating along an edge instead loses precision when the lines are nearly
    parallel, and the same vertex would then come out at slightly different places.
    """
    a2, b2, c2 = other
    det = a1 * b2 - a2 * b1
    if det == 0:
        return None, None
    return (b1 * c2 - b2 * c1) / det, (a2 * c1 - a1 * c2) / det


def bound_cell_lines(lines, splits):
    """Split cells with more than MAX_CELL_LINES boundary lines through their middle."""
    todo = [i for i in splits.leaves() if len(set(splits.polygon[i][2])) > MAX_CELL_LINES]
    while todo:
        node = todo.pop()
        xs, ys, _ = splits.polygon[node]
        cx, cy = sum(xs) / len(xs), sum(ys) / len(ys)
        wide = max(xs) - min(xs) >= max(ys) - min(ys)
        key = (1, 0, -round(cx)) if wide else (0, 1, -round(cy))
        ln = lines.id_of(*key)
        halves = split_polygon(splits.polygon[node], ln, lines.ints)
        if halves is None:
            continue
        splits.split(node, ln, *halves)
        for child in (splits.positive[node], splits.negative[node]):
            if len(set(splits.polygon[child][2])) > MAX_CELL_LINES:
                todo.append(child)
