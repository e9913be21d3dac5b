"""The explicit BSP of a scene's face edges (§3.2, §4.1): convex cells split by face-edge
lines, breadth-first, every cell that still holds face edges in the same numpy pass, so
the work per pass is vectorized over all face-edge pieces at once. Only the cell polygons
are cut in Python, one short loop per split cell.
"""

import numpy as np

from . import exact
from .geometry import (
    GRID,
    ROOT_MARGIN,
    Grid,
    canonical_lines,
    closed_lines,
    meeting_edges,
    outline_ends,
    ranks,
    unique_rows,
)
from .pieces import scene_pieces

MAX_CELL_LINES = 8      # §4.3 footnote: bound on a cell's non-collinear boundary lines
CANDIDATES = 12         # §4.2: splitters tried per cell
SCORE_SAMPLE = 96       # pieces of a cell the candidates are scored on
CUT_WEIGHT = 4          # pieces of imbalance a cut is worth in a candidate's score: the
                        # house 35 -> 27 passes, the dungeon 56 -> 25, cells within 5%
ON_LINE = 1e-6          # grid units: a segment end this close to a line is on it


class Partition:
    """The explicit BSP of a scene (§4.1): its lines, the tree with each node's polygon,
    and the face-edge pieces not inserted yet, waiting in the leaf they fall in.

    A full build refines every leaf; an incremental one only the leaves the walker needs.
    Objects can be added (their pieces filtered down the tree) and removed (subtrees that
    no longer need their split collapse and are split again). ``every_edge``: the paper's
    structure, with the outlines of loose pieces and the segments of vertical ones too
    (its §5 tables are of that structure); the walker needs neither.
    """

    def __init__(self, scene, avatar, grid=None, every_edge=False):
        self.avatar = avatar
        self.every_edge = every_edge
        self.grid = grid or Grid.fitting(scene)
        self.lines = None
        self._use_scene(scene)
        self._start_tree()
        self.set_segments(*self.edges.bsp_segments())
        self.queue(np.arange(len(self.seg_line)), 0)

    def _start_tree(self):
        """The root cell, around everything, with nothing waiting in it yet."""
        root = _root_polygon(self.lines)
        self.root_lines = frozenset(root[2])
        self.tree = BspTree(root)
        self.pending = {}
        self._rng = np.random.default_rng(0)

    def _use_scene(self, scene):
        """Pieces and face edges of ``scene``, their lines added to the line table."""
        self.scene = scene
        self.pieces = scene_pieces(scene, self.grid, self.avatar.min_walkable_nz)
        if self.every_edge:
            self.pieces.loose[:] = False
        self.edges = face_edges(self.pieces, walls=self.every_edge)
        if self.lines is None:
            self.lines = LineTable(self.edges.unique_lines)
        else:
            self.edges.line = self.lines.ids_of(self.edges.unique_lines)[self.edges.line]
        self.face_line_count = len(self.edges.unique_lines)

    def set_segments(self, line, p, q):
        self.seg_line, self.seg_p, self.seg_q = line, p, q

    def queue(self, seg, node):
        """Queue whole segments at ``node`` (0: the root) for insertion. A node with none
        is not waiting (as ``put`` leaves it): a scene whose pieces all stay out of the
        BSP (small treads, walls) has a root with nothing to split."""
        seg = np.asarray(seg, dtype=np.int64)
        if len(seg):
            self.pending[node] = (seg, np.zeros(len(seg)), np.ones(len(seg)))

    # ----- pending pieces -------------------------------------------------------------------
    def take(self, nodes=None):
        """Remove and return the pending pieces (segment, u0, u1, node) of ``nodes`` (all)."""
        nodes = list(self.pending) if nodes is None else nodes
        parts = [(self.pending.pop(n), n) for n in nodes if n in self.pending]
        if not parts:
            empty = np.zeros(0, dtype=np.int64)
            return empty, np.zeros(0), np.zeros(0), empty
        return (np.concatenate([p[0][0] for p in parts]),
                np.concatenate([p[0][1] for p in parts]),
                np.concatenate([p[0][2] for p in parts]),
                np.concatenate([np.full(len(p[0][0]), p[1], dtype=np.int64) for p in parts]))

    def waiting(self):
        """All pending pieces (segment, u0, u1, node), left pending."""
        taken = self.take()
        self.put(*taken)
        return taken

    def put(self, seg, u0, u1, node):
        """Leave pieces waiting in their nodes."""
        order = np.argsort(node, kind="stable")
        seg, u0, u1, node = seg[order], u0[order], u1[order], node[order]
        bounds = np.flatnonzero(np.diff(node)) + 1
        for s, a, b, n in zip(*(np.split(v, bounds) for v in (seg, u0, u1, node))):
            if len(s):
                key = int(n[0])
                if key in self.pending:
                    old = self.pending[key]
                    s, a, b = (np.concatenate([o, v]) for o, v in zip(old, (s, a, b)))
                self.pending[key] = (s, a, b)

    # ----- splitting ----------------------------------------------------------------------
    def refine_all(self, progress=None):
        """Split every leaf until no piece waits (the full build), then bound cell sizes."""
        self.descend(*self.take(), choose=self.choose_full, progress=progress)
        bound_cell_lines(self.lines, self.tree, self.tree.leaves())
        self.tree.trim()

    def choose_full(self, seg, u0, u1, node):
        return choose_splitters(self.lines.abc, self.seg_line, self.seg_p, self.seg_q, seg,
                                u0, u1, node, self._rng)

    def descend(self, seg, u0, u1, node, choose=None, inserted=None, progress=None):
        """Send pieces down the tree. An inner node sends them by its line; a leaf is split
        by the line ``choose`` gives it, or, without ``choose``, keeps them waiting.
        ``inserted`` (an array per node) counts the pieces inserted at each node;
        ``progress`` gets the share of the segments inserted so far after each pass."""
        tree = self.tree
        total = max(len(seg), 1)
        while len(seg):
            if progress is not None:
                progress(min(1.0, 1.0 - len(np.unique(seg)) / total))
            leaf = tree.line.data[node] < 0
            if choose is None:
                if leaf.any():
                    self.put(seg[leaf], u0[leaf], u1[leaf], node[leaf])
                    seg, u0, u1, node = seg[~leaf], u0[~leaf], u1[~leaf], node[~leaf]
                chosen_nodes = chosen = node[:0]
            else:
                chosen_nodes, chosen = choose(seg[leaf], u0[leaf], u1[leaf], node[leaf])
                tree.cut(chosen_nodes, chosen, self.lines)
            seg, u0, u1, node = self.classify(seg, u0, u1, node, chosen_nodes, chosen,
                                              inserted)

    def classify(self, seg, u0, u1, node, chosen_nodes, chosen, inserted=None):
        """One step down: pieces at an inner node go to its children; at a leaf just given
        a line, the pieces on it are inserted."""
        node_line = self.tree.line.data.copy()
        node_line[chosen_nodes] = chosen
        tree = self.tree
        line = node_line[node]
        return _classify(self.lines.abc[line], self.seg_line[seg] == line, self.seg_p,
                         self.seg_q, seg, u0, u1, node, tree.positive.data,
                         tree.negative.data, inserted)

    # ----- editing -----------------------------------------------------------------------
    def add_object(self, object_id, vertices, polygons):
        """Filter the new object's face edges down the tree; they wait in the leaves they
        reach (``refine_all`` or the walker inserts them)."""
        scene = self.scene.with_object(object_id, vertices, polygons)
        if not self._fits(scene.vertices[len(self.scene.vertices):]):
            self.__init__(scene, self.avatar, every_edge=self.every_edge)   # a new grid
            return
        old_pieces = len(self.pieces)
        self._use_scene(scene)
        line, p, q = self.edges.bsp_segments(np.flatnonzero(self.edges.piece >= old_pieces))
        first = len(self.seg_line)
        self.set_segments(np.concatenate([self.seg_line, line]),
                          np.concatenate([self.seg_p, p]), np.concatenate([self.seg_q, q]))
        seg = np.arange(first, first + len(line))
        self.descend(seg, np.zeros(len(seg)), np.ones(len(seg)), np.zeros(len(seg), np.int64))

    def remove_object(self, object_id):
        """Drop an object's faces, and merge the cells that were apart only for them: every
        subtree whose split line no longer carries a face edge becomes one leaf again, its
        pieces waiting to be split afresh."""
        self._use_scene(self.scene.without_object(object_id))
        self.set_segments(*self.edges.bsp_segments())
        inserted = np.zeros(self.tree.line.size, dtype=np.int64)
        self._refilter(inserted)
        self._collapse(inserted)
        self._refilter()
        new_id = self.tree.compact()
        self.pending = {int(new_id[n]): v for n, v in self.pending.items()}

    def _refilter(self, inserted=None):
        """Every segment from the root down the tree as it is."""
        self.pending = {}
        n = len(self.seg_line)
        self.descend(np.arange(n), np.zeros(n), np.ones(n), np.zeros(n, np.int64),
                     inserted=inserted)

    def _collapse(self, inserted):
        """Turn the topmost inner nodes that insert nothing (and are not size bounds) into
        leaves."""
        tree = self.tree
        line, bound = tree.line.data, tree.bound.data
        positive, negative = tree.positive.data, tree.negative.data
        level = np.zeros(1, dtype=np.int64)
        while len(level):
            inner = level[line[level] >= 0]
            needed = (inserted[inner] > 0) | bound[inner]
            drop = inner[~needed]
            line[drop] = positive[drop] = negative[drop] = -1
            keep = inner[needed]
            level = np.concatenate([positive[keep], negative[keep]])

    def _fits(self, vertices):
        if len(vertices) == 0:
            return True
        gx, gy = self.grid.to_grid(vertices[:, 0], vertices[:, 1])
        limit = ROOT_MARGIN / 2
        return bool(np.all((gx > -limit) & (gx < GRID + limit) &
                           (gy > -limit) & (gy < GRID + limit)))

class FaceEdges:
    """Projected face edges: per row, the piece it bounds and its snapped segment."""

    def __init__(self, piece, p, q, grid):
        self.piece = piece
        self.p = p
        self.q = q
        # line ids: rows of unique_lines at first, a LineTable's ids once one is used
        meeting = meeting_edges(p, q, piece)
        self.unique_lines, self.line = closed_lines(*unique_rows(canonical_lines(p, q)), p, q,
                                                    meeting, grid)
        self.abc = abc = self.unique_lines[self.line]
        # where each lies on its line in the structure
        start, end, tp, tq = outline_ends(abc, p, q, meeting)
        swap = tq < tp
        self.t0 = np.where(swap, tq, tp)
        self.t1 = np.where(swap, tp, tq)
        self.start = np.where(swap[:, None], end, start)
        self.end = np.where(swap[:, None], start, end)

    def __len__(self):
        return len(self.piece)

    def bsp_segments(self, rows=None):
        """Per line, the union of its face edges (of ``rows``, default all): what the BSP
        has to insert."""
        rows = np.arange(len(self)) if rows is None else rows
        return union_segments(self.line[rows], self.t0[rows], self.t1[rows], self.start[rows],
                              self.end[rows])


def union_segments(line, t0, t1, start, end):
    """The union of face edges (line, extent t0..t1 along it, end points) per line, as
    (line, start, end) of each connected run."""
    order = np.lexsort((t0, line))
    line, t0, t1 = line[order], t0[order], t1[order]
    start, end = start[order], end[order]
    if len(order) == 0:
        return line, start.astype(np.float64), end.astype(np.float64)
    new_line = np.concatenate([[True], line[1:] != line[:-1]])
    group_id = np.cumsum(new_line) - 1
    run_max = grouped_running_max(t1, group_id)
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


def grouped_running_max(values, group_id):
    """Running maximum of ``values`` restarting at each new group (groups are contiguous)."""
    span = values.max() - values.min() + 1.0 if len(values) else 1.0
    shifted = values + group_id * span * 2.0 if len(values) else values
    return np.maximum.accumulate(shifted) - group_id * span * 2.0


def face_edges(pieces, ids=None, walls=False):
    """The snapped outline segments of the walkable pieces in the cells, of the pieces
    ``ids`` (default all); steep, vertical and loose pieces have none (pieces.py), but
    with ``walls`` each vertical piece has its segment."""
    ids = np.arange(len(pieces)) if ids is None else np.asarray(ids, dtype=np.int64)
    piece, a, b = pieces.outline(ids[pieces.in_cells[ids]])
    p, q = pieces.vertex_snapped[a], pieces.vertex_snapped[b]
    if walls:
        vp, vq, vpiece = vertical_segments(pieces, ids[pieces.vertical[ids]])
        p, q = np.concatenate([p, vp]), np.concatenate([q, vq])
        piece = np.concatenate([piece, vpiece])
    keep = (p != q).any(axis=1)
    return FaceEdges(piece[keep], p[keep].astype(np.int64), q[keep].astype(np.int64),
                     pieces.grid)


def vertical_segments(pieces, ids):
    """The snapped extreme points of each vertical piece (one facet) along its horizontal
    direction."""
    lo, hi = pieces.vertical_extremes(pieces.piece_start[ids])
    return pieces.vertex_snapped[lo], pieces.vertex_snapped[hi], ids


class LineTable:
    """Every line the structure uses: face-edge lines first, then root and extra lines."""

    def __init__(self, face_lines):
        self._abc = face_lines.astype(np.int64)
        self._added = []
        self._index = None

    @property
    def abc(self):
        if self._added:
            self._abc = np.vstack([self._abc, np.array(self._added, dtype=np.int64)])
            self._added = []
        return self._abc

    def ids_of(self, rows):
        """The id of each line (N, 3), adding the new ones."""
        known = self.abc
        groups, inverse = unique_rows(np.vstack([known, rows]))
        existing = np.full(len(groups), -1, dtype=np.int64)
        existing[inverse[:len(known)]] = np.arange(len(known))
        ids = existing[inverse[len(known):]]
        new = ids < 0
        if new.any():
            fresh, which = np.unique(inverse[len(known):][new], return_inverse=True)
            ids[new] = len(known) + which
            self._abc = np.vstack([known, groups[fresh]])
            self._index = None
        return ids

    def add(self, a, b, c):
        """A line known to be new (the root cell's, outside everything): its id."""
        self._added.append((a, b, c))
        if self._index is not None:
            self._index[(a, b, c)] = len(self._abc) + len(self._added) - 1
        return len(self._abc) + len(self._added) - 1

    def id_of(self, a, b, c):
        """The id of an axis-parallel line, added if new (cell-bound lines)."""
        if self._index is None:
            abc = self.abc
            parallel = np.flatnonzero((abc[:, 0] == 0) | (abc[:, 1] == 0))
            self._index = {tuple(abc[i].tolist()): int(i) for i in parallel}
        key = (a, b, c)
        if key not in self._index:
            self._index[key] = len(self._abc) + len(self._added)
            self._added.append(key)
        return self._index[key]


def _root_polygon(lines):
    lo, hi = -ROOT_MARGIN, GRID + ROOT_MARGIN
    # the scene lies inside [0, GRID]: no face line can be one of these
    left = lines.add(1, 0, -lo)
    right = lines.add(1, 0, -hi)
    bottom = lines.add(0, 1, -lo)
    top = lines.add(0, 1, -hi)
    xs = [lo, hi, hi, lo]
    ys = [lo, lo, hi, hi]
    return xs, ys, [bottom, right, top, left]


class Growing:
    """A numpy array that grows at its end (along its first axis) in amortized constant
    time."""

    def __init__(self, dtype, values=(), row_shape=()):
        self._data = np.asarray(values, dtype=dtype).reshape((-1,) + row_shape)
        self.size = len(self._data)

    def extend(self, values):
        values = np.asarray(values, dtype=self._data.dtype)
        need = self.size + len(values)
        if need > len(self._data):
            grown = np.empty((max(need, 2 * len(self._data), 16),) + self._data.shape[1:],
                             dtype=self._data.dtype)
            grown[:self.size] = self._data[:self.size]
            self._data = grown
        self._data[self.size:need] = values
        self.size = need

    @property
    def data(self):
        return self._data[:self.size]

    def trim(self):
        """Let go of the room kept for growing (up to as much again as it holds)."""
        self._data = self._data[:self.size].copy()


class BspTree:
    """The BSP tree: per node a split line and children, and the node's convex CCW
    polygon (vertices and the line of each edge, CSR); leaves are the cells."""

    def __init__(self, root):
        xs, ys, lines = root
        self.line = Growing(np.int64, [-1])        # split line, -1 for a leaf
        self.positive = Growing(np.int64, [-1])    # child on the side a x + b y + c > 0
        self.negative = Growing(np.int64, [-1])
        self.start = Growing(np.int64, [0])
        self.count = Growing(np.int64, [len(xs)])
        self.x = Growing(np.float64, xs)
        self.y = Growing(np.float64, ys)
        self.edge_line = Growing(np.int64, lines)
        self.bound = Growing(bool, [False])        # split by the cell-size bound, not a face

    def trim(self):
        """Keep no room for growing: a full tree grows again only by edits."""
        for store in (self.line, self.positive, self.negative, self.start, self.count,
                      self.x, self.y, self.edge_line, self.bound):
            store.trim()

    def polygons(self, nodes):
        """(counts, x, y, edge lines) of the nodes' polygons, concatenated."""
        counts = self.count.data[nodes]
        rows = np.repeat(self.start.data[nodes], counts) + ranks(counts)
        return counts, self.x.data[rows], self.y.data[rows], self.edge_line.data[rows]

    def leaves(self):
        return np.flatnonzero(self.line.data < 0)

    def compact(self):
        """Renumber the nodes reachable from the root, siblings next to each other, and
        drop the rest; returns each old node's new id (-1: dropped)."""
        line, positive, negative = self.line.data, self.positive.data, self.negative.data
        order, level = [np.zeros(1, dtype=np.int64)], np.zeros(1, dtype=np.int64)
        while len(level):
            inner = level[line[level] >= 0]
            level = np.column_stack([positive[inner], negative[inner]]).ravel()
            order.append(level)
        order = np.concatenate(order)
        new_id = np.full(self.line.size, -1, dtype=np.int64)
        new_id[order] = np.arange(len(order))
        counts = self.count.data[order]
        rows = np.repeat(self.start.data[order], counts) + ranks(counts)
        inner = line[order] >= 0
        self.line = Growing(np.int64, line[order])
        self.positive = Growing(np.int64, np.where(inner, new_id[positive[order]], -1))
        self.negative = Growing(np.int64, np.where(inner, new_id[negative[order]], -1))
        self.bound = Growing(bool, self.bound.data[order])
        self.start = Growing(np.int64, np.cumsum(counts) - counts)
        self.count = Growing(np.int64, counts)
        self.x = Growing(np.float64, self.x.data[rows])
        self.y = Growing(np.float64, self.y.data[rows])
        self.edge_line = Growing(np.int64, self.edge_line.data[rows])
        return new_id

    def cut(self, nodes, lines, table, bound=False):
        """Split each node's polygon by its line; returns the nodes actually split (a line
        that only touches a polygon leaves it whole)."""
        if len(nodes) == 0:
            return nodes
        halves = cut_polygons(*self.polygons(nodes), lines, table)
        if halves is None:
            return nodes[:0]
        done, pos_counts, neg_counts, pos, neg = halves
        nodes, lines = nodes[done], lines[done]
        first = self.line.size
        kids = len(nodes)
        self.line.data[nodes] = lines
        self.bound.data[nodes] = bound
        self.positive.data[nodes] = first + 2 * np.arange(kids)
        self.negative.data[nodes] = first + 2 * np.arange(kids) + 1
        counts = np.column_stack([pos_counts, neg_counts]).ravel()
        self.line.extend(np.full(2 * kids, -1))
        self.positive.extend(np.full(2 * kids, -1))
        self.negative.extend(np.full(2 * kids, -1))
        self.bound.extend(np.zeros(2 * kids, dtype=bool))
        self.start.extend(self.x.size + np.cumsum(counts) - counts)
        self.count.extend(counts)
        # children are stored pos, neg, pos, neg, ...: interleave the two halves' rows
        order = np.argsort(np.concatenate([
            np.repeat(2 * np.arange(kids), pos_counts),
            np.repeat(2 * np.arange(kids) + 1, neg_counts)]), kind="stable")
        for store, a, b in ((self.x, pos[0], neg[0]), (self.y, pos[1], neg[1]),
                            (self.edge_line, pos[2], neg[2])):
            store.extend(np.concatenate([a, b])[order])
        return nodes


def choose_splitters(abc, seg_line, seg_p, seg_q, piece_seg, u0, u1, node, rng):
    """Per cell, the line of the candidate (§4.2) that cuts few face edges and splits the
    others evenly (CUT_WEIGHT).

    Up to CANDIDATES pieces per cell are tried, all cells at once. Returns (cells, chosen
    lines).
    """
    # a piece cut at both ends spans its cell: splitting along it extends no line past
    # face edges (a free cut), so those are sampled first and win
    free = (u0 > 0) & (u1 < 1)
    # one int64 key: the cell, then a random rank, so each cell's first few are a sample
    rank_key = rng.integers(0, 1 << 20, len(node)) | ((~free).astype(np.int64) << 20)
    order = np.argsort((node << 21) | rank_key)
    sorted_node = node[order]
    first = np.flatnonzero(np.concatenate([[True], sorted_node[1:] != sorted_node[:-1]]))
    nodes = sorted_node[first]
    counts = np.diff(np.append(first, len(order)))
    rank = np.arange(len(order)) - np.repeat(first, counts)
    picked = order[rank < CANDIDATES]
    slot = rank[rank < CANDIDATES]
    cand = np.full((len(nodes), CANDIDATES), -1, dtype=np.int64)
    cand[np.searchsorted(nodes, node[picked]), slot] = seg_line[piece_seg[picked]]
    # a cell with one piece has nothing to choose, and one with a free cut takes it (its
    # first candidate, as free ones come first): only the others are scored, on a sample
    # of each cell's pieces (an estimate is enough)
    scored = (counts > 1) & ~free[order[first]]
    group = np.repeat(np.arange(len(nodes)), counts)        # each sorted piece's cell
    in_sample = (rank < SCORE_SAMPLE) & scored[group]
    sample, node_index = order[in_sample], group[in_sample]
    p, q = seg_p[piece_seg[sample]], seg_q[piece_seg[sample]]
    lo, hi = u0[sample], u1[sample]
    # all candidates at once: rows are sampled pieces (sorted by cell), columns candidates
    line = cand[node_index]
    valid = line >= 0
    coef = abc[np.where(valid, line, 0)].astype(np.float64)
    d0 = coef[..., 0] * p[:, :1] + coef[..., 1] * p[:, 1:] + coef[..., 2]
    d1 = coef[..., 0] * q[:, :1] + coef[..., 1] * q[:, 1:] + coef[..., 2]
    crosses = ((d0 > 0) & (d1 < 0)) | ((d0 < 0) & (d1 > 0))
    with np.errstate(divide="ignore", invalid="ignore"):
        uc = np.where(crosses, d0 / (d0 - d1), 0.5)
    cut = crosses & (lo[:, None] < uc) & (hi[:, None] > uc) & valid
    side = np.where(d0 + d1 > 0, 1, -1) * valid
    cuts = np.zeros((len(nodes), CANDIDATES))
    balance = np.zeros((len(nodes), CANDIDATES))
    if len(sample):
        starts = np.flatnonzero(np.concatenate([[True], node_index[1:] != node_index[:-1]]))
        cuts[node_index[starts]] = np.add.reduceat(cut, starts, axis=0)
        balance[node_index[starts]] = np.abs(np.add.reduceat(side, starts, axis=0))
    # few cuts and an even split: a cut costs CUT_WEIGHT pieces of imbalance. Fewest cuts
    # first would peel a cell's outline a segment a pass (a line that cuts nothing often
    # leaves all else on one side): as many passes again, each a fixed fraction of a
    # millisecond, for a few per cent fewer cells
    scores = np.where(cand >= 0, cuts * CUT_WEIGHT + balance, np.inf)
    best = np.where(scored, np.argmin(scores, axis=1), 0)
    return nodes, cand[np.arange(len(nodes)), best]


def _classify(coef, on_line, seg_p, seg_q, piece_seg, u0, u1, node, positive, negative,
              inserted=None):
    """Send each piece to the child cell it falls in, cutting the ones that straddle.

    ``coef`` is the line chosen for each piece's cell, ``on_line`` whether the piece lies
    on it. Pieces on that line are inserted and leave the queue (counted per node in
    ``inserted``, if given). A cell the line only touched (a sliver) was not split: its
    other pieces stay where they are.
    """
    coef = coef.astype(np.float64)
    p, q = seg_p[piece_seg], seg_q[piece_seg]
    # ends of merged lines' edges are projected onto them, so a hair off the exact value
    near = ON_LINE * np.hypot(coef[:, 0], coef[:, 1])
    d0 = coef[:, 0] * p[:, 0] + coef[:, 1] * p[:, 1] + coef[:, 2]
    d1 = coef[:, 0] * q[:, 0] + coef[:, 1] * q[:, 1] + coef[:, 2]
    d0 = np.where(np.abs(d0) <= near, 0.0, d0)
    d1 = np.where(np.abs(d1) <= near, 0.0, d1)
    keep = ~on_line
    if inserted is not None:
        np.add.at(inserted, node[~keep], 1)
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


def cut_polygons(counts, x, y, edge_line, lines, table):
    """Cut convex CCW polygons (CSR: counts, vertices, line of each edge) by one line each.

    Returns (cut, positive counts, negative counts, positive (x, y, lines), negative
    (x, y, lines)) for the polygons the line really crosses (``cut`` selects them), or
    None when it crosses none. Which side of the line each vertex lies on is decided
    exactly (a vertex is the crossing of its two edges' lines: navcell.exact), so the
    cells tile the plane exactly and stitch into half-edges without tolerances; crossing
    points are the two integer lines' intersections, rounded.
    """
    k = len(counts)
    owner = np.repeat(np.arange(k), counts)
    starts = np.cumsum(counts) - counts
    nxt = np.arange(len(x)) + 1
    nxt[starts + counts - 1] = starts
    prev = np.empty_like(nxt)
    prev[nxt] = np.arange(len(x))
    abc = table.abc
    side = exact.side(abc[lines[owner]], abc[edge_line[prev]], abc[edge_line]).astype(np.int64)
    cut = (np.maximum.reduceat(side, starts) > 0) & (np.minimum.reduceat(side, starts) < 0)
    if not cut.any():
        return None
    mine = cut[owner]
    sn = side[nxt]
    crossing = mine & (side * sn < 0)
    rows = np.flatnonzero(crossing)
    cx, cy = intersections(table.abc[lines[owner[rows]]], table.abc[edge_line[rows]])
    split_line = lines[owner]
    # every vertex is followed by its edge's crossing point, if any: interleave the two
    n = len(x)
    sx, sy = np.empty(2 * n), np.empty(2 * n)
    sx[0::2], sy[0::2] = x, y
    sx[1::2][rows], sy[1::2][rows] = cx, cy
    halves = []
    for sign in (1, -1):
        keep = np.zeros(2 * n, dtype=bool)
        keep[0::2] = mine & (side * sign >= 0)
        keep[1::2] = crossing
        line_of = np.empty(2 * n, dtype=np.int64)
        # a vertex on the line starts the chord on the side the ring leaves for; the
        # crossing point where the ring leaves this side starts it too
        line_of[0::2] = np.where((side == 0) & (sn * sign < 0), split_line, edge_line)
        line_of[1::2] = np.where(side * sign > 0, split_line, edge_line)
        halves.append((np.bincount(np.repeat(owner, 2)[keep], minlength=k)[cut],
                       (sx[keep], sy[keep], line_of[keep])))
    (pos_counts, pos), (neg_counts, neg) = halves
    return cut, pos_counts, neg_counts, pos, neg


def intersections(first, second):
    """Crossing points of pairs of integer lines (rows a, b, c), rounded once or twice.

    Interpolating along an edge instead loses precision when the lines are nearly
    parallel, and one vertex would come out at slightly different places. Here every
    product is exact in int64 (c is split into 26-bit halves), so the same two lines always
    give the same point, within an ulp of the true one.
    """
    a1, b1, c1 = first.T
    a2, b2, c2 = second.T
    det = (a1 * b2 - a2 * b1).astype(np.float64)
    high1, high2 = c1 >> 26, c2 >> 26
    low1, low2 = c1 - (high1 << 26), c2 - (high2 << 26)
    x = ((b1 * high2 - b2 * high1).astype(np.float64) * 2.0 ** 26
         + (b1 * low2 - b2 * low1).astype(np.float64))
    y = ((a2 * high1 - a1 * high2).astype(np.float64) * 2.0 ** 26
         + (a2 * low1 - a1 * low2).astype(np.float64))
    with np.errstate(divide="ignore", invalid="ignore"):
        return x / det, y / det


def bound_cell_lines(lines, tree, todo):
    """Split the cells ``todo`` (and their parts) while they have more than MAX_CELL_LINES
    boundary lines, through their middle."""
    while len(todo):
        counts, x, y, edge_line = tree.polygons(todo)
        owner = np.repeat(np.arange(len(todo)), counts)
        # a convex cell's edges on one line are consecutive: count where the line changes
        previous = np.arange(len(edge_line)) - 1
        starts = np.cumsum(counts) - counts
        previous[starts] = starts + counts - 1
        distinct = np.bincount(owner, weights=edge_line != edge_line[previous],
                               minlength=len(todo))
        big = distinct > MAX_CELL_LINES
        if not big.any():
            return
        todo, counts = todo[big], counts[big]
        mask = big[owner]
        x, y, owner = x[mask], y[mask], np.repeat(np.arange(len(todo)), counts)
        cx = np.bincount(owner, weights=x) / counts
        cy = np.bincount(owner, weights=y) / counts
        width = np.maximum.reduceat(x, np.cumsum(counts) - counts) - \
            np.minimum.reduceat(x, np.cumsum(counts) - counts)
        height = np.maximum.reduceat(y, np.cumsum(counts) - counts) - \
            np.minimum.reduceat(y, np.cumsum(counts) - counts)
        ids = np.array([lines.id_of(1, 0, -round(px)) if w >= h else lines.id_of(0, 1, -round(py))
                        for px, py, w, h in zip(cx.tolist(), cy.tolist(), width.tolist(),
                                                height.tolist())], dtype=np.int64)
        done = tree.cut(todo, ids, lines, bound=True)
        todo = np.concatenate([tree.positive.data[done], tree.negative.data[done]])
