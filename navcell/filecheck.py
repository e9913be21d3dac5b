"""What a navcell file must hold (docs/FORMAT.md), and the checks that make a loaded
structure safe to walk: every index in range, every number finite and on the grid, the
BSP tree a tree, twins paired, cells convex rings that tile the root square.

Everything is table-driven, so that a new version of the format is a few lines:
- ``FIELDS``: each array's dtype, trailing shape, and the count its rows are; what its
  values index (``index_of``) or offset into (``offsets_of``); ``since`` / ``until``
  name the file versions that have it.
- ``SIZES``: how counts bound each other (``Size``), checked on the sizes alone, before
  any array is read (an archive member is then never read past the size these allow).
- ``@check(...)``: a structural check, run in order of definition after the generic ones
  (finite floats, index ranges, CSR offsets), on a ``Record``; it raises ``Invalid``.
"""

import functools
import math
from dataclasses import dataclass

import numpy as np

from .arguments import MAX_COORDINATE
from .geometry import GRID, ROOT_MARGIN, ranks
from .pieces import STEEP, VERTICAL, VERTICAL_NZ, WALKABLE

TOLERANCE = 0.01          # grid units: how far a cell vertex may be off a line it lies on
LINE_COEFFICIENT = 2 ** 26     # |a|, |b| of a line stay below this (int32, exact products)
LINE_REACH = 2.0 ** 28    # grid units: the farthest a line may pass from the grid's origin
ROOT_LO, ROOT_HI = -ROOT_MARGIN, GRID + ROOT_MARGIN   # the root cell: the outer boundary
CELL_LINES = 64           # distinct boundary lines a cell may have (the builder makes <= 8)
PAIRS_PER_CHUNK = 1 << 22      # (line, vertex) pairs tested at once
TREE_WORK = 10 ** 9       # the most the leaves' depths may add up to (a chain of cells)


class Invalid(Exception):
    """A field that breaks the format: ``field`` and ``what`` is wrong with it."""

    def __init__(self, field, what):
        super().__init__(f"field {field!r} {what}")
        self.field, self.what = field, what


@dataclass(frozen=True)
class Field:
    dtype: str
    rows: str                  # the count its rows are; "name+1" for CSR offsets
    tail: tuple = ()           # the shape of one row
    index_of: str = None       # its values index the rows of this count ...
    nullable: bool = False     # ... or are -1 (none)
    offsets_of: str = None     # CSR offsets into the rows of this count
    min_row: int = 0           # CSR: the fewest entries a row holds
    since: int = 1             # the first file version that has it
    until: int = None          # the last one (None: still current)

    @property
    def count(self):
        return self.rows.removesuffix("+1")


@dataclass(frozen=True)
class Size:
    field: str                 # the field blamed when the sizes do not hold
    holds: object              # counts -> True when such a structure could exist
    what: str
    since: int = 1
    until: int = None


FIELDS = {
    "vertices": Field("float64", "vertices", (3,)),
    "polygon_start": Field("int64", "faces+1", offsets_of="corners", min_row=3),
    "polygon_vertex": Field("int32", "corners", index_of="vertices"),
    "object_ids": Field("int64", "faces"),
    # version 1: a piece is one planar ring of scene vertices
    "piece_face": Field("int32", "pieces", index_of="faces", until=1),
    "piece_walkable": Field("bool", "pieces", until=1),
    "piece_vertical": Field("bool", "pieces", until=1),
    "piece_start": Field("int64", "pieces+1", offsets_of="piece_corners", min_row=3,
                         until=1),
    "piece_vertex": Field("int32", "piece_corners", index_of="vertices", until=1),
    # version 2: a piece is one facet or a walkable patch of facets (pieces.py)
    "piece_facet_start": Field("int64", "pieces+1", offsets_of="facets", min_row=1,
                               since=2),
    "facet_face_start": Field("int64", "facets+1", offsets_of="facet_faces", min_row=1,
                              since=2),
    "facet_face": Field("int32", "facet_faces", index_of="faces", since=2),
    "facet_edge_start": Field("int64", "facets+1", offsets_of="facet_edges", min_row=1,
                              since=2),
    "facet_edge": Field("int32", "facet_edges", (2,), index_of="vertices", since=2),
    "facet_plane": Field("float64", "facets", (4,), since=2),
    "facet_kind": Field("int8", "facets", since=2),
    # version 3: small walkable pieces may stay out of the cells
    "piece_loose": Field("bool", "pieces", since=3),
    "halfedge_origin": Field("int32", "halfedges", index_of="cell_vertices"),
    "halfedge_twin": Field("int32", "halfedges", index_of="halfedges", nullable=True),
    "halfedge_edge": Field("int32", "halfedges", index_of="edges"),
    "cell_start": Field("int32", "cells+1", offsets_of="halfedges", min_row=3),
    "edge_line": Field("int32", "edges", index_of="lines"),
    "edge_ref_start": Field("int32", "edges+1", offsets_of="refs"),
    "edge_refs": Field("int32", "refs", index_of="pieces"),
    "vertex_xy": Field("float64", "cell_vertices", (2,)),
    "line_ab": Field("int32", "lines", (2,)),
    "line_c": Field("int64", "lines"),
    "tree_line": Field("int32", "nodes"),
    "tree_children": Field("int32", "nodes"),
}

# how the counts of FIELDS' rows bound each other: a structure of these counts could exist
SIZES = [
    Size("vertices", lambda n: n["vertices"] <= n["corners"], "at most one per polygon corner"),
    Size("pieces", lambda n: n["pieces"] <= n["corners"] - 2 * n["faces"],
         "at most n - 2 for a face of n corners", until=1),
    Size("piece_vertex", lambda n: n["piece_corners"] <= 3 * n["corners"],
         "at most three per polygon corner", until=1),
    Size("piece_facet_start", lambda n: n["pieces"] <= n["facets"] <= n["corners"] -
         2 * n["faces"], "a facet or more per piece, at most n - 2 for a face of n corners",
         since=2),
    Size("facet_face", lambda n: n["facet_faces"] <= n["corners"] - 2 * n["faces"],
         "at most one facet per triangle of a face", since=2),
    Size("facet_edge", lambda n: n["facet_edges"] <= 3 * n["corners"],
         "at most three per polygon corner", since=2),
    Size("cell_start", lambda n: n["cells"] >= 1, "at least one cell"),
    Size("tree_line", lambda n: n["nodes"] == 2 * n["cells"] - 1,
         "2 cells - 1 nodes (a binary tree with a leaf per cell)"),
    Size("edge_line", lambda n: n["halfedges"] / 2 <= n["edges"] <= n["halfedges"],
         "one edge per half-edge or per pair of twins"),
    Size("vertex_xy", lambda n: n["cell_vertices"] <= n["halfedges"],
         "at most one vertex per half-edge"),
    Size("line_ab", lambda n: n["lines"] <= n.get("piece_corners", n.get("facet_edges", 0))
         + n["nodes"] + 4, "at most one per piece edge, tree node and side of the root"),
    Size("edge_refs", lambda n: n["refs"] <= n["edges"] * n["pieces"],
         "at most every piece on every edge"),
]


def _in(version, since, until):
    return since <= version and (until is None or version <= until)


def fields_of(version):
    return {name: f for name, f in FIELDS.items() if _in(version, f.since, f.until)}


def dtype_fits(field, dtype):
    """May an array of ``dtype`` (numpy) hold this field? The exact dtype, in either byte
    order, or any integer type for an integer field (its values are range-checked)."""
    want = np.dtype(field.dtype)
    if want.kind in "iu":
        return dtype.kind in "iu"
    return dtype.kind == want.kind and dtype.itemsize == want.itemsize


def counts_of(shapes, version):
    """{count: size} from each field's (dtype, shape), checking shapes and SIZES; raises
    Invalid. Nothing has been read yet but the sizes."""
    counts, source = {}, {}
    for name, field in fields_of(version).items():
        if name not in shapes:
            raise Invalid(name, "is missing")
        dtype, shape = shapes[name]
        if not dtype_fits(field, dtype):
            raise Invalid(name, f"has dtype {dtype}, expected {field.dtype}")
        if len(shape) != 1 + len(field.tail) or tuple(shape[1:]) != field.tail:
            want = f"(n, {', '.join(map(str, field.tail))})" if field.tail else "(n,)"
            raise Invalid(name, f"has shape {tuple(shape)}, expected {want}")
        size = shape[0] - (1 if field.rows.endswith("+1") else 0)
        if size < 0:
            raise Invalid(name, "is empty: CSR offsets hold at least one entry")
        known = counts.setdefault(field.count, size)
        source.setdefault(field.count, name)
        if known != size:
            raise Invalid(name, f"gives {size} {field.count}, but field "
                          f"{source[field.count]!r} gives {known}")
    for size in SIZES:
        if _in(version, size.since, size.until) and not size.holds(counts):
            raise Invalid(size.field, f"has an impossible size for the others: {size.what} "
                          f"({_sizes(counts)})")
    return counts


def _sizes(counts):
    return ", ".join(f"{n} {name}" for name, n in counts.items())


def nbytes(version, counts):
    """How many bytes the arrays of these counts take."""
    total = 0
    for field in fields_of(version).values():
        rows = counts[field.count] + (1 if field.rows.endswith("+1") else 0)
        total += rows * math.prod(field.tail) * np.dtype(field.dtype).itemsize
    return total


# ----- the record and its checks ------------------------------------------------------------
class Record:
    """A file's arrays (of the fields' dtypes), counts, grid and version, with what the
    checks derive from them made once."""

    def __init__(self, arrays, counts, grid, version):
        self.a, self.n, self.grid, self.version = arrays, counts, grid, version

    @functools.cached_property
    def cell_of(self):
        """The cell of each half-edge."""
        return np.repeat(np.arange(self.n["cells"]), np.diff(self.a["cell_start"]))

    @functools.cached_property
    def next(self):
        start = self.a["cell_start"].astype(np.int64)
        nxt = np.arange(self.n["halfedges"]) + 1
        full = start[1:] > start[:-1]
        nxt[start[1:][full] - 1] = start[:-1][full]
        return nxt

    @functools.cached_property
    def parent(self):
        """Each tree node's parent (the root's: itself)."""
        line, children = self.a["tree_line"], self.a["tree_children"]
        inner = np.flatnonzero(line >= 0)
        parent = np.zeros(self.n["nodes"], dtype=np.int64)
        parent[children[inner]] = inner
        parent[children[inner] + 1] = inner
        return parent

    @functools.cached_property
    def abc(self):
        """Each half-edge's line as float (a, b, c), and |(a, b)|."""
        line = self.a["edge_line"][self.a["halfedge_edge"]]
        abc = np.column_stack([self.a["line_ab"][line], self.a["line_c"][line]])
        abc = abc.astype(np.float64)
        return abc, np.hypot(abc[:, 0], abc[:, 1])

    @functools.cached_property
    def ends(self):
        """Each half-edge's start and end, grid units."""
        xy, origin = self.a["vertex_xy"], self.a["halfedge_origin"]
        return xy[origin], xy[origin[self.next]]


CHECKS = []   # (since, until, check), run in this order: each may rely on those before


def check(since=1, until=None):
    """Register a structural check of files of versions ``since`` to ``until``."""
    def register(function):
        CHECKS.append((since, until, function))
        return function
    return register


def validate(record):
    """Run the generic checks of every field, then the structural ones; raises Invalid."""
    # hostile numbers overflow: the checks compare so that inf and NaN fail them
    with np.errstate(all="ignore"):
        for name, field in fields_of(record.version).items():
            _generic(record, name, field)
        for since, until, function in CHECKS:
            if _in(record.version, since, until):
                function(record)


def _generic(r, name, field):
    values = r.a[name]
    if values.dtype.kind == "f" and not np.isfinite(values).all():
        raise Invalid(name, "holds a value that is not a finite number")
    if field.index_of is not None:
        _in_range(name, values, -1 if field.nullable else 0, r.n[field.index_of])
    if field.offsets_of is not None:
        total = r.n[field.offsets_of]
        if values[0] != 0 or values[-1] != total:
            raise Invalid(name, f"must run from 0 to {total}, runs from {values[0]} to "
                          f"{values[-1]}")
        lengths = np.diff(values)
        if len(lengths) and lengths.min() < field.min_row:
            row = int(np.argmax(lengths < field.min_row))
            raise Invalid(name, f"gives row {row} {lengths[row]} entries"
                          + (f", fewer than {field.min_row}" if lengths[row] >= 0 else ""))


def _in_range(name, values, lo, count):
    if len(values) and (values.min() < lo or values.max() >= count):
        bad = values[(values < lo) | (values >= count)][0]
        raise Invalid(name, f"holds {bad}, an index outside {lo}..{count - 1}")


# ----- the scene and its pieces -------------------------------------------------------------
@check()
def _vertices_on_the_grid(r):
    v, grid = r.a["vertices"], r.grid
    gx, gy = (v[:, 0] - grid.origin_x) * grid.scale, (v[:, 1] - grid.origin_y) * grid.scale
    outside = (np.minimum(gx, gy) < ROOT_LO) | (np.maximum(gx, gy) > ROOT_HI) \
        | (np.abs(v[:, 2]) > MAX_COORDINATE)
    if outside.any():
        i = int(np.argmax(outside))
        raise Invalid("vertices", f"holds vertex {i} {v[i].tolist()}, outside what the "
                      "structure's grid covers")


@check()
def _polygons_have_distinct_vertices(r):
    _distinct_in_rows("polygon_vertex", r.a["polygon_start"], r.a["polygon_vertex"],
                      "a polygon repeats a vertex")


@check(until=1)
def _pieces_are_flat_or_vertical(r):
    if (r.a["piece_walkable"] & r.a["piece_vertical"]).any():
        raise Invalid("piece_walkable", "marks a vertical piece walkable")
    flat = ~r.a["piece_vertical"]
    if not flat.any():
        return
    # relative to the grid's origin, as the builder classified them; with half its
    # threshold, so that rounding never tells a real flat piece apart
    corners = r.a["vertices"][r.a["piece_vertex"]] - (r.grid.origin_x, r.grid.origin_y, 0)
    normal = _newell(r.a["piece_start"], corners)[flat]
    length = np.linalg.norm(normal, axis=1)
    steep = ~(np.abs(normal[:, 2]) >= VERTICAL_NZ / 2 * length) | (length == 0)
    if steep.any():
        piece = int(np.flatnonzero(flat)[np.argmax(steep)])
        raise Invalid("piece_vertical", f"calls piece {piece} flat, but it stands vertical")


@check(since=2)
def _facets_are_planes_of_one_kind_per_piece(r):
    kind, plane = r.a["facet_kind"], r.a["facet_plane"]
    if ((kind != WALKABLE) & (kind != STEEP) & (kind != VERTICAL)).any():
        raise Invalid("facet_kind", f"holds a kind other than {WALKABLE}, {STEEP} or "
                      f"{VERTICAL}")
    length = np.linalg.norm(plane[:, :3], axis=1)
    if (np.abs(length - 1) > 1e-6).any() or (np.abs(plane[:, 3]) > 3 * MAX_COORDINATE).any():
        raise Invalid("facet_plane", "must hold unit normals and offsets within the grid")
    if (np.abs(plane[kind != VERTICAL, 2]) < VERTICAL_NZ).any():
        raise Invalid("facet_plane", "gives a facet that is not vertical a vertical normal")
    starts = r.a["piece_facet_start"]
    first = kind[starts[:-1]]
    piece_of = np.repeat(np.arange(r.n["pieces"]), np.diff(starts))
    if (kind != first[piece_of]).any():
        raise Invalid("facet_kind", "mixes kinds in one piece")
    if ((np.diff(starts) > 1) & (first != WALKABLE)).any():
        raise Invalid("piece_facet_start", "joins facets that are not walkable")


@check(since=3)
def _loose_pieces_are_walkable_and_in_no_cell(r):
    loose = r.a["piece_loose"]
    if (loose & (r.a["facet_kind"][r.a["piece_facet_start"][:-1]] != WALKABLE)).any():
        raise Invalid("piece_loose", "marks a piece that is not walkable loose")
    if loose[r.a["edge_refs"]].any():
        raise Invalid("edge_refs", "names a loose piece, which no cell edge carries")


def _newell(starts, corners):
    """Newell normals of the CSR rings of ``corners`` (world units)."""
    nxt = np.arange(len(corners)) + 1
    nxt[starts[1:] - 1] = starts[:-1]
    a, b = corners, corners[nxt]
    terms = np.column_stack([(a[:, 1] - b[:, 1]) * (a[:, 2] + b[:, 2]),
                             (a[:, 2] - b[:, 2]) * (a[:, 0] + b[:, 0]),
                             (a[:, 0] - b[:, 0]) * (a[:, 1] + b[:, 1])])
    return np.add.reduceat(terms, starts[:-1], axis=0)


def _distinct_in_rows(name, starts, values, what):
    row = np.repeat(np.arange(len(starts) - 1), np.diff(starts))
    order = np.lexsort((values, row))
    same = (row[order][1:] == row[order][:-1]) & (values[order][1:] == values[order][:-1])
    if same.any():
        raise Invalid(name, f"is wrong: {what} (row {row[order][1:][same][0]})")


# ----- lines and cells ----------------------------------------------------------------------
@check()
def _lines_are_canonical(r):
    ab, c = r.a["line_ab"].astype(np.int64), r.a["line_c"]
    a, b = ab[:, 0], ab[:, 1]
    if ((a == 0) & (b == 0)).any():
        raise Invalid("line_ab", "holds a line with a = b = 0")
    if (np.abs(ab) >= LINE_COEFFICIENT).any():
        raise Invalid("line_ab", f"holds a coefficient of {LINE_COEFFICIENT} or more")
    if ((a < 0) | ((a == 0) & (b < 0))).any() or (np.gcd(a, b) != 1).any():
        raise Invalid("line_ab", "holds a line not in lowest terms with a > 0 or "
                      "(a = 0, b > 0)")
    if (np.abs(c) > np.hypot(a, b) * LINE_REACH).any():
        raise Invalid("line_c", "holds a line farther from the grid than the structure")


@check()
def _cell_vertices_in_the_root(r):
    xy = r.a["vertex_xy"]
    if len(xy) and (xy.min() < ROOT_LO - TOLERANCE or xy.max() > ROOT_HI + TOLERANCE):
        raise Invalid("vertex_xy", f"holds a vertex outside the root cell [{ROOT_LO}, "
                      f"{ROOT_HI}]^2")


@check()
def _twins_pair_up(r):
    twin = r.a["halfedge_twin"]
    h = np.flatnonzero(twin >= 0)
    if (twin[h] == h).any():
        raise Invalid("halfedge_twin", f"makes half-edge {h[twin[h] == h][0]} its own twin")
    if (twin[twin[h]] != h).any():
        raise Invalid("halfedge_twin", "is not an involution (the twin of a twin must be "
                      f"the half-edge; not so for {h[twin[twin[h]] != h][0]})")
    if (r.cell_of[twin[h]] == r.cell_of[h]).any():
        raise Invalid("halfedge_twin", "pairs two half-edges of one cell")


@check()
def _edges_join_twins(r):
    twin, edge = r.a["halfedge_twin"], r.a["halfedge_edge"]
    inner = twin >= 0
    if (edge[inner] != edge[twin[inner]]).any():
        raise Invalid("halfedge_edge", "differs between a half-edge and its twin")
    uses = np.bincount(edge, minlength=r.n["edges"])
    if (uses[edge] != 1 + inner).any() or (uses == 0).any():
        raise Invalid("halfedge_edge", "gives an edge to half-edges that are not one "
                      "half-edge on the boundary or a pair of twins")


@check()
def _halfedges_lie_on_their_lines(r):
    (abc, norm), (start, end) = r.abc, r.ends
    for xy in (start, end):
        off = np.abs(abc[:, 0] * xy[:, 0] + abc[:, 1] * xy[:, 1] + abc[:, 2]) / norm
        if (off > TOLERANCE).any():
            h = int(np.argmax(off))
            raise Invalid("vertex_xy", f"puts an end of half-edge {h} {off[h]:.3g} grid "
                          "units off the line of its edge")


@check()
def _twins_run_end_to_end(r):
    twin = r.a["halfedge_twin"]
    h = np.flatnonzero(twin >= 0)
    start, end = r.ends
    gap = np.maximum(np.abs(end[h] - start[twin[h]]).max(axis=1, initial=0),
                     np.abs(start[h] - end[twin[h]]).max(axis=1, initial=0))
    if (gap > TOLERANCE).any():
        raise Invalid("halfedge_twin", f"pairs half-edge {h[np.argmax(gap)]} with one "
                      "that does not run along it the other way")


@check()
def _cells_are_convex(r):
    """Every vertex of a cell lies on the cell's side of each of its boundary lines (the
    side its half-edges along the line give: left of their direction)."""
    (abc, norm), (start, end) = r.abc, r.ends
    run = ((end - start) * np.column_stack([-abc[:, 1], abc[:, 0]])).sum(axis=1) / norm
    long = np.flatnonzero(np.abs(run) > TOLERANCE)
    cell = r.cell_of[long]
    # the distinct (cell, line, side) of the cell's half-edges, in cell order
    line = r.a["edge_line"][r.a["halfedge_edge"][long]].astype(np.int64)
    key = (cell * r.n["lines"] + line) * 2 + (run[long] > 0)
    sides = long[np.unique(key, return_index=True)[1]]
    per_cell = np.bincount(r.cell_of[sides], minlength=r.n["cells"])
    if per_cell.max(initial=0) > CELL_LINES:
        raise Invalid("cell_start", f"gives cell {np.argmax(per_cell)} "
                      f"{per_cell.max()} boundary lines, more than {CELL_LINES}")
    starts = r.a["cell_start"].astype(np.int64)
    counts = np.diff(starts)[r.cell_of[sides]]
    pairs_before = np.cumsum(counts) - counts
    done = 0
    while done < len(sides):
        upto = max(done + 1, int(np.searchsorted(pairs_before,
                                                 pairs_before[done] + PAIRS_PER_CHUNK)))
        chunk, many = sides[done:upto], counts[done:upto]
        h = np.repeat(chunk, many)
        vertex = np.repeat(starts[r.cell_of[chunk]], many) + ranks(many)
        value = (abc[h, 0] * start[vertex, 0] + abc[h, 1] * start[vertex, 1] + abc[h, 2]) \
            / norm[h]
        outside = np.where(run[h] > 0, value, -value) > TOLERANCE
        if outside.any():
            raise Invalid("cell_start", f"gives cell {r.cell_of[h[np.argmax(outside)]]} a "
                          "vertex outside one of its boundary lines: not a convex ring")
        done = upto


@check()
def _cells_tile_the_root(r):
    start, end = r.ends
    twice = start[:, 0] * end[:, 1] - end[:, 0] * start[:, 1]
    area = np.bincount(r.cell_of, weights=twice, minlength=r.n["cells"]) / 2
    root = float(ROOT_HI - ROOT_LO) ** 2
    if abs(area.sum() - root) > 1e-6 * root:
        raise Invalid("cell_start", f"gives cells of total area {area.sum():.6g}, not the "
                      f"root cell's {root:.6g}: they overlap or leave gaps")


# ----- the BSP tree ---------------------------------------------------------------------
@check()
def _tree_is_a_tree(r):
    line, children = r.a["tree_line"], r.a["tree_children"]
    nodes, cells = r.n["nodes"], r.n["cells"]
    inner = np.flatnonzero(line >= 0)
    _in_range("tree_line", line[inner], 0, r.n["lines"])
    leaves = -2 - line[line < 0]
    if len(leaves) != cells or not np.array_equal(np.sort(leaves), np.arange(cells)):
        raise Invalid("tree_line", "does not name every cell exactly once as a leaf")
    first = children[inner].astype(np.int64)
    _in_range("tree_children", first, 1, nodes - 1)
    kids = np.concatenate([first, first + 1])
    if len(np.unique(kids)) != len(kids) or (kids == 0).any():
        raise Invalid("tree_children", "gives a node two parents, or the root one")
    # every node reaches the root by following parents: doubling the step each round
    # (and adding up the depths passed), log2(nodes) rounds cover the longest path, and
    # a cycle never gets there
    up, depth = r.parent, (np.arange(nodes) > 0).astype(np.int64)
    for _ in range(max(1, nodes.bit_length())):
        depth = depth + depth[up]
        up = up[up]
    if (up != 0).any():
        raise Invalid("tree_children", f"puts node {np.argmax(up != 0)} in a cycle, not "
                      "under the root")
    # checking each cell against the splits above it costs the leaves' total depth
    total = int(depth[line < 0].sum())
    if total > TREE_WORK:
        raise Invalid("tree_children", f"makes a tree {depth.max()} deep, its leaves "
                      f"{total} deep in all: more than {TREE_WORK}, deeper than any "
                      "structure the builder makes")


@check()
def _tree_finds_each_cell(r):
    """Each cell's centre is on the side of every split above its leaf that leads there."""
    line, children = r.a["tree_line"], r.a["tree_children"]
    start, _ = r.ends
    size = np.maximum(np.diff(r.a["cell_start"]), 1)
    centre = np.column_stack([np.bincount(r.cell_of, weights=start[:, k],
                                          minlength=r.n["cells"]) / size for k in (0, 1)])
    leaf_of = np.empty(r.n["cells"], dtype=np.int64)
    leaves = np.flatnonzero(line < 0)
    leaf_of[-2 - line[leaves]] = leaves
    # per node, its parent's split line scaled to unit normal and signed so that the
    # node's side of it is where a x + b y + c >= 0
    inner = np.flatnonzero(line >= 0)
    ab, c = r.a["line_ab"][line[inner]].astype(np.float64), r.a["line_c"][line[inner]]
    unit = np.column_stack([ab, c]) / np.hypot(ab[:, 0], ab[:, 1])[:, None]
    test = np.zeros((r.n["nodes"], 3))
    test[children[inner]] = unit
    test[children[inner] + 1] = -unit
    a, b, c = test.T.copy()
    cell = np.flatnonzero((leaf_of != 0) & (np.diff(r.a["cell_start"]) > 0))
    node, x, y = leaf_of[cell], centre[cell, 0], centre[cell, 1]
    while len(cell):
        wrong = a[node] * x + b[node] * y + c[node] < -TOLERANCE
        if wrong.any():
            raise Invalid("tree_line", f"leads to cell {cell[np.argmax(wrong)]} from the "
                          "wrong side of a split")
        node = r.parent[node]
        going = node != 0
        cell, node, x, y = cell[going], node[going], x[going], y[going]


@check()
def _edge_refs_are_distinct(r):
    _distinct_in_rows("edge_refs", r.a["edge_ref_start"], r.a["edge_refs"],
                      "an edge references a piece twice")
