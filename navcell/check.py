"""The architect's checks: what a body can reach from a start, and what stands in its way.

``reachable`` judges the walking rules on a grid of floor samples, ``spacing`` apart and
set off the start by odd fractions of it: a sample is a point of the grid on a walkable
facet over it, at the facet's height there. All of it is whole-array work, a few times a
build's time:

- What may stand in the way is cut in *parts*: each facet's outline (and a vertical
  facet's segment) in short segments, with the heights they cover, and a point at every
  grid point over a facet. Distances to parts are exact distances to segments.
- A sample is *standable* when nothing within the body's radius reaches into its band
  (RULES.md 3, 4 and 7: the rounded head, the base b_r raised by the highest floor
  within the radius and a step). Where that fails at the grid point but might not a
  little way off, the sample moves to the best point of its grid square (a finer grid),
  so a door a little wider than the body is found however the grid falls.
- A sample leads to each of its eight neighbours' samples that a body on it would take
  as its floor there (rule 1: the highest within a step, or the same piece: a ramp;
  lower ones by a fall, up to max_drop), if that one is standable and nothing comes
  nearer the body on the way than it may (checked exactly, segment to segment, where an
  end is less than half the way from being stopped). The reachable floor is every sample
  led to from the start's (a start held inside its radius may walk away: rule 6).
- Open floor, a sample highest at its grid point that the body may stand on and is not
  near being stopped, is joined into patches: two such samples at neighbouring points,
  of one piece or a step apart at most, lead to each other, so a patch is reached as a
  whole and its interior needs no links (most of open ground, and of a storey's floor
  under nothing but its slab's underside: a test checks it reaches the same).

So the check keeps the radius from walls and railings, lets the body's centre go up to a
ledge and over it by a fall (RULES.md: it drops when its foot has passed the edge), where
Recast keeps the radius back from drop-offs too; its reachable area is a little larger
than Recast's. ``contains`` answers a point by the walker itself, from the nearest
reached sample.

``check`` adds what is not reached, and apart from it *roofs*: floor open to the sky,
above the start, that nobody reaches, not even the default avatar on foot. It also finds
where the free height is under a building code's headroom, the rises met on the way that
exceed a code's riser, and (for a wheelchair-like avatar) ramps steeper than 1:12.
"""

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .bsp import vertical_segments
from .build import build
from .geometry import decimals, lexsort, ranks, unique_rows
from .picture import Panel, compose_map, storey_levels, storeys, walkable_facets
from .pieces import VERTICAL, WALKABLE, _components
from .scene import PRESETS, Avatar
from .walker import Walker

SPACING = 0.2            # scene units between grid points of the search
MAX_SAMPLES = 20_000_000  # a search bigger than this asks for a coarser spacing
MIN_REGION = 4           # samples: smaller unreached patches are noise along walls
WHEELCHAIR_GRADIENT = 1 / 12
WHEELCHAIR_SLOPE = PRESETS["wheelchair"]["max_slope"]   # avatars this strict get ramp findings
OFFSET = (0.381966, 0.618034)   # of the spacing: where the grid sits off the start
HALF_DIAGONAL = math.sqrt(0.5)  # of the spacing: half the longest link between samples
LONGEST_LINK = 2 * math.sqrt(2)  # of the spacing: a diagonal link with both ends nudged
LEVEL_NZ = 1 - 1e-9      # |n_z| of a level facet
RISE = 1e-6              # scene units: a step up between pieces higher than this is a rise
LONGEST_PART = 4         # spacings: a level outline's parts, a wall's of one height
HEIGHT_BINS = 64         # slices of the samples' heights a part's band is looked for in
SLICE_SAMPLE = 100_000   # samples whose heights set the slices' edges
SWAPPED_ROWS = 8          # samples at one point sorted by height by swaps, at most
NUDGES = 5               # per side of a grid square: where a sample may move to stand
PAIR_BATCH = 2_000_000   # (part, grid point) candidates looked at in one go
ROUNDING = 1e-6          # of a height, when slicing heights
TOUCH = 1e-9             # nearer than its stopping distance plus this, a part stops the body
NEIGHBOURS = ((1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1))
FORWARD = ((0, 1), (1, -1), (1, 0), (1, 1))   # half of them: each neighbouring pair once


class Cancelled(Exception):
    """Raised by a ``progress`` callback to end a build or a check early."""


def walkable_area(cells):
    """The area seen from above of the walkable facets: what a search could reach at most
    (in square scene units)."""

    return float(walkable_facets(cells)[1].sum())


@dataclass
class Region:
    """A connected patch of floor samples on one storey."""

    level: float                 # the lowest floor height in it
    area: float                  # square scene units
    centroid: tuple              # (x, y, z)
    faces: list                  # scene face indices
    value: float = math.nan      # least headroom, largest rise, steepest gradient ...
    points: np.ndarray = field(default=None, repr=False)     # (N, 2) its grid points (i, j)
    positions: np.ndarray = field(default=None, repr=False)  # (N, 3) its samples, x y z

    def to_dict(self):
        return {"level": self.level, "area": self.area, "centroid": list(self.centroid),
                "faces": self.faces, "value": None if math.isnan(self.value) else self.value}


class PointTable:
    """Where the rows of each grid point are, for rows sorted by point: a dense table
    over their box. ``runs``: the first row of each point's run of rows, and
    ``run_cells`` its point's place in the table, flat."""

    def __init__(self, i, j, key=None):
        key = _point_key(i, j) if key is None else key
        if len(i):
            self.i0, self.j0 = int(i.min()), int(j.min())
            self.shape = (int(i.max()) - self.i0 + 1, int(j.max()) - self.j0 + 1)
        else:
            # no rows (a grid that misses the only floor, 2 cm wide): one empty point, so
            # that every look-up has a place to fall on
            self.i0 = self.j0 = 0
            self.shape = (1, 1)
        self._first = np.zeros(self.shape, dtype=np.int64)
        self._count = np.zeros(self.shape, dtype=np.int64)
        self.runs = _run_starts(key)
        self.run_cells = (i[self.runs] - self.i0) * self.shape[1] + (j[self.runs] - self.j0)
        self._first.ravel()[self.run_cells] = self.runs
        self._count.ravel()[self.run_cells] = np.diff(np.append(self.runs, len(i)))

    def at(self, i, j):
        """(first, count) of the rows at each grid point (i, j)."""
        a, b, inside = self.cell(i, j)
        return self._first[a, b], np.where(inside, self._count[a, b], 0)

    def beside(self, i, j, offsets):
        """(first, count) of the rows at (i + di, j + dj) for each (di, dj) of ``offsets``
        (a step at most), in turn: (i, j) are points of the table's own rows."""
        first, count = np.pad(self._first, 1).ravel(), np.pad(self._count, 1).ravel()
        width = self.shape[1] + 2
        at = (np.asarray(i) - self.i0 + 1) * width + (np.asarray(j) - self.j0 + 1)
        for di, dj in offsets:
            yield first[at + di * width + dj], count[at + di * width + dj]

    def occupied(self):
        """Per point of the table: has it rows?"""
        return self._count > 0

    def top(self):
        """Per point of the table: its last row (the highest sample), and whether it has
        rows."""
        return self._first + self._count - 1, self._count > 0

    def own(self, i, j):
        """(a, b) in the table of grid points of its own rows (inside it)."""
        return i - self.i0, j - self.j0

    def cell(self, i, j):
        """(a, b) of grid points (i, j) in the table (0 outside), and whether inside."""
        a, b = np.asarray(i) - self.i0, np.asarray(j) - self.j0
        inside = (a >= 0) & (a < self.shape[0]) & (b >= 0) & (b < self.shape[1])
        return np.where(inside, a, 0), np.where(inside, b, 0), inside


class Samples:
    """The floor samples of a grid, sorted by point then height: grid point (i, j),
    facet, its piece, height z, and where it is (x, y): the grid point, or a point of its
    grid square where only there the body can stand. ``_judge_samples`` sets ``free``
    (the height to the next facet above), ``base`` (rule 4's b_r), ``margin`` and
    ``standable``."""

    def __init__(self, i, j, facet, piece, z, grid):
        key = _point_key(i, j)                  # in the order of (i, j)
        order = _by_point_then_height(key, z)
        self.i, self.j, self.z = i[order], j[order], z[order]
        self.facet, self.piece = facet[order], piece[order]
        self.x, self.y = grid.x(self.i), grid.y(self.j)
        self.key = key[order]
        self.free = np.full(len(self.z), np.inf)
        self.standable = np.ones(len(self.z), dtype=bool)
        self.table = PointTable(self.i, self.j, self.key)

    def __len__(self):
        return len(self.z)

    def at(self, i, j):
        """(first, count) of the samples at each grid point (i, j)."""
        return self.table.at(i, j)


class Reach:
    """What ``reachable`` found: ``contains``, ``area``, ``faces``, ``regions``."""

    def __init__(self, cells, avatar, start, spacing, origin, samples, reached, rises,
                 on_floor):
        self.cells, self.avatar, self.start, self.spacing = cells, avatar, start, spacing
        self.origin = origin
        self.on_floor = on_floor        # does the start stand on a floor (else none reached)
        self.floor = samples            # every floor sample (Samples)
        self.reached_mask = reached     # per sample
        self.rises = rises              # (sample from, sample to) of each step up taken
        self._walker = Walker(cells, avatar)

    @property
    def area(self):
        """Square scene units of reachable walkable floor (one sample per grid square)."""
        return int(self.reached_mask.sum()) * self.spacing ** 2

    @cached_property
    def faces(self):
        """The scene faces of the facets reached."""
        pieces = self.cells.pieces
        found = set()
        for f in np.unique(self.floor.facet[self.reached_mask]).tolist():
            found.update(pieces.face[pieces.face_start[f]:pieces.face_start[f + 1]].tolist())
        return sorted(found)

    @cached_property
    def regions(self):
        return regions_of(self, np.flatnonzero(self.reached_mask))

    def positions(self):
        """(N, 3) x, y, z of every reached sample: where it is, on its floor."""
        s, m = self.floor, self.reached_mask
        return np.column_stack([s.x[m], s.y[m], s.z[m]])

    def contains(self, x, y, z):
        """Is (x, y), on the walkable face nearest below z + step_height, reachable? Yes
        when the walker, from a reached sample near it, walks straight there onto it."""
        walker = self._walker
        placed = walker.place(x, y, z)
        if placed.face < 0 or placed.event == "teleported":
            return False
        target = walker.floor
        fi = (x - self.origin[0]) / self.spacing
        fj = (y - self.origin[1]) / self.spacing
        ii, jj = np.meshgrid(np.arange(math.floor(fi) - 1, math.floor(fi) + 3),
                             np.arange(math.floor(fj) - 1, math.floor(fj) + 3), indexing="ij")
        first, count = self.floor.at(ii.ravel(), jj.ravel())
        rows = np.repeat(first, count) + ranks(count)
        rows = rows[self.reached_mask[rows]]
        s = self.floor
        near = sorted(rows.tolist(), key=lambda k: (s.facet[k] != target.index,
                                                   math.hypot(s.i[k] - fi, s.j[k] - fj)))
        for k in near[:8]:
            walker.place(float(s.x[k]), float(s.y[k]), float(s.z[k]))
            step = walker.move(x, y, slide=False)
            if step.event != "blocked" and walker.floor is not None and \
                    walker.floor.piece == target.piece and \
                    math.hypot(step.x - x, step.y - y) < 1e-6:
                return True
        return False


def reachable(cells, start, avatar=None, spacing=SPACING, progress=None):
    """Everything a body can walk to from ``start`` (x, y, z) by RULES.md (see module).

    ``progress``, if given, is called now and then with the fraction done; an exception
    it raises (``Cancelled``) ends the search."""
    avatar = avatar or cells.avatar
    if hasattr(cells, "completed"):
        cells = cells.completed()
    start = _start_point(start)
    if not (isinstance(spacing, (int, float)) and math.isfinite(spacing) and spacing > 0):
        raise ValueError(f"reachable: spacing must be a positive number, got {spacing!r}")
    report = progress or (lambda fraction: None)
    origin = (start[0] + OFFSET[0] * spacing, start[1] + OFFSET[1] * spacing)
    grid = _Grid(origin, spacing)
    samples = _floor_samples(cells, avatar, grid)
    if not len(samples):                # no floor this avatar may stand on: nothing to reach
        samples.base = samples.margin = samples.z.copy()
        none = np.zeros(0, dtype=np.int64)
        report(1.0)
        return Reach(cells, avatar, start, spacing, origin, samples, np.zeros(0, dtype=bool),
                     (none, none), on_floor=False)
    report(0.2)
    parts = _parts(cells, grid, samples)
    report(0.4)
    pairs = _judge_samples(samples, parts, avatar, grid)
    report(0.7)
    first = _start_sample(cells, avatar, samples, grid, start)
    patches = _OpenFloor(samples, avatar, grid)
    src, dst, slot = _links(samples, parts, pairs, grid, avatar, first, patches.interior)
    report(0.8)
    reached = _spread(len(samples), src, dst, slot, first, patches)
    rise = samples.z[dst] - samples.z[src]
    taken = reached[src] & (rise > RISE) & (samples.piece[dst] != samples.piece[src])
    in_patch = reached[patches.rises[0]]
    low = np.concatenate([src[taken], patches.rises[0][in_patch]])
    high = np.concatenate([dst[taken], patches.rises[1][in_patch]])
    order = lexsort((high, low))
    report(1.0)
    return Reach(cells, avatar, start, spacing, origin, samples, reached,
                 (low[order], high[order]), on_floor=first is not None)


def _start_point(start):
    try:
        values = tuple(float(v) for v in start)
    except (TypeError, ValueError):
        raise ValueError(f"reachable: start must be (x, y, z) numbers, got {start!r:.60}") \
            from None
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise ValueError(f"reachable: start must be three finite numbers (x, y, z), got "
                         f"{start!r:.60}")
    return values


class _Grid:
    def __init__(self, origin, spacing):
        self.x0, self.y0 = origin
        self.s = spacing

    def x(self, i):
        return self.x0 + i * self.s

    def y(self, j):
        return self.y0 + j * self.s


def _point_key(i, j):
    return (np.asarray(i, dtype=np.int64) << 32) + (np.asarray(j, dtype=np.int64) + (1 << 31))


def _by_point_then_height(key, z):
    """``lexsort((z, key))``'s order. The rows come in ascending runs of ``key`` (a facet's
    scanlines), which a stable sort of the key alone takes in a few passes; then each
    point's few rows are put in order of height by odd-even transposition (a stable
    swap of neighbours, as many passes as the most rows a point has), or, at points with
    more than SWAPPED_ROWS, by a lexsort of the points with several. A lexsort of all by
    a height's rank took a quarter of boxes 10k's check."""
    order = np.argsort(key, kind="stable")
    sorted_key = key[order]
    count = np.diff(np.append(_run_starts(sorted_key), len(key)))
    most = int(count.max()) if len(count) else 0
    if most > SWAPPED_ROWS:
        shared = np.repeat(count > 1, count)
        rows = order[shared]
        order[shared] = rows[lexsort((z[rows], sorted_key[shared]))]
        return order
    rank = ranks(count)
    # rows with a next row at their point, by the parity of their rank there
    pairs = np.flatnonzero(rank < np.repeat(count, count) - 1)
    pairs = [pairs[rank[pairs] % 2 == parity] for parity in (0, 1)]
    height = z[order]
    for k in range(most):
        a = pairs[k % 2]
        a = a[height[a] > height[a + 1]]
        order[a], order[a + 1] = order[a + 1], order[a]
        height[a], height[a + 1] = height[a + 1], height[a]
    return order


def _run_starts(key):
    """Where each run of equal values of ``key`` (sorted) starts."""
    return np.flatnonzero(np.concatenate([[True], key[1:] != key[:-1]])) if len(key) else \
        np.zeros(0, dtype=np.int64)


# ----- sampling the facets on the grid --------------------------------------------------------
def _rows(pieces, facets):
    """The outline segment rows of ``facets``, facet by facet."""
    return np.repeat(pieces.edge_start[facets], np.diff(pieces.edge_start)[facets]) + \
        ranks(np.diff(pieces.edge_start)[facets])


def _outlines(cells, facets, keep=None):
    """(facet, ax, ay, bx, by) of the world-space outline segments of ``facets`` (those
    of them ``keep`` says, per row of ``pieces.edge``, if given)."""
    pieces = cells.pieces
    rows = _rows(pieces, facets)
    owner = np.repeat(facets, np.diff(pieces.edge_start)[facets])
    if keep is not None:
        owner, rows = owner[keep[rows]], rows[keep[rows]]
    v = cells.scene.vertices
    a, b = v[pieces.edge[rows, 0]], v[pieces.edge[rows, 1]]
    return owner, a[:, 0], a[:, 1], b[:, 0], b[:, 1]


def _raster(cells, facets, grid):
    """(i, j, facet) of every grid point inside each of ``facets`` seen from above (even-odd
    on their outlines: holes are holes), by scanlines."""
    owner, ax, ay, bx, by = _outlines(cells, facets)
    lo, hi = np.minimum(ay, by), np.maximum(ay, by)
    # rows j with lo <= y_j < hi cross the segment (a vertex counts once)
    j0 = np.ceil((lo - grid.y0) / grid.s).astype(np.int64)
    j1 = np.ceil((hi - grid.y0) / grid.s).astype(np.int64)
    count = np.maximum(j1 - j0, 0)
    seg = np.repeat(np.arange(len(owner)), count)
    j = j0[seg] + ranks(count)
    y = grid.y(j)
    t = (y - ay[seg]) / (by[seg] - ay[seg])
    x = ax[seg] + t * (bx[seg] - ax[seg])
    facet = owner[seg]
    order = lexsort((x, j, facet))
    x, j, facet = x[order], j[order], facet[order]
    row = _point_key(facet, j)
    # pair the crossings of each (facet, row): inside between the 1st and 2nd, 3rd and 4th
    rank = ranks(np.diff(np.append(_run_starts(row), len(x))))
    opens = np.flatnonzero(rank % 2 == 0)
    opens = opens[(opens + 1 < len(x))]
    opens = opens[row[opens + 1] == row[opens]]
    i0 = np.ceil((x[opens] - grid.x0) / grid.s).astype(np.int64)
    i1 = np.ceil((x[opens + 1] - grid.x0) / grid.s).astype(np.int64)
    width = np.maximum(i1 - i0, 0)
    span = np.repeat(np.arange(len(opens)), width)
    return i0[span] + ranks(width), j[opens][span], facet[opens][span]


def _plane_heights(cells, facets, x, y):
    # by each facet's three coefficients, not its plane's row: a gather of millions of
    # rows of four is most of the cost
    plane = cells.pieces.plane
    with np.errstate(divide="ignore", invalid="ignore"):
        a, b, c = (plane[:, k] / plane[:, 2] for k in (0, 1, 3))
    return c[facets] - a[facets] * x - b[facets] * y


def _floor_samples(cells, avatar, grid):
    """The Samples of every facet this avatar may walk on."""
    pieces = cells.pieces
    walk = np.flatnonzero((pieces.kind == WALKABLE) &
                          (np.abs(pieces.plane[:, 2]) >= avatar.min_walkable_nz))
    estimate = walkable_area(cells) / grid.s ** 2
    if estimate > MAX_SAMPLES:
        raise ValueError(f"reachable: about {estimate:.3g} floor samples, more than "
                         f"{MAX_SAMPLES}; use a spacing of "
                         f"{math.sqrt(walkable_area(cells) / MAX_SAMPLES):.3g} or more")
    i, j, facet = _raster(cells, walk, grid)
    z = _plane_heights(cells, facet, grid.x(i), grid.y(j))
    return Samples(i, j, facet, pieces.facet_piece()[facet], z, grid)


class _Parts:
    """What may stand in a body's way, in short pieces: per part the centre (x, y) and
    half (hx, hy) of a segment in world space, the heights it covers there [lo, hi], its
    facet, its plane's n_z and whether it is walkable. The first ``len(i)`` are points,
    at the grid points (i, j) over flat facets; of those, ``level`` ones only matter to
    the other samples at their grid point (elsewhere the facet's outline is nearer, at
    the same height: _parts leaves out those with none), and ``gentle_floors`` only as
    floors."""

    def __init__(self, x, y, hx, hy, lo, hi, facet, nz, walkable, i, j):
        self.x, self.y, self.hx, self.hy, self.lo, self.hi = x, y, hx, hy, lo, hi
        self.facet, self.i, self.j = facet, i, j
        self.floor_nz = np.where(walkable, np.abs(nz), 0.0)
        on_grid = np.arange(len(x)) < len(i)
        self.level = on_grid & (np.abs(nz) >= LEVEL_NZ)
        self.sloped_floor = on_grid & walkable & (nz > 0) & ~self.level

    def floors(self, avatar):
        """Which parts this avatar may stand on."""
        return self.floor_nz >= avatar.min_walkable_nz

    def gentle_floors(self, avatar):
        """Which parts are grid points of a sloped floor this avatar may stand on, too
        gentle to rise into its band within its radius: inside the radius such a floor
        stays under b_r plus the knee (RULES.md 4; b_r is at most a step up), so its
        outline is all of it that may stop the body. A floor too steep for the avatar
        stops it anywhere in its radius."""
        gentle = self.rise(avatar.radius) <= avatar.step_height + avatar.knee
        return self.sloped_floor & self.floors(avatar) & gentle

    def rise(self, spacing):
        """How much the height of each part's facet changes within ``spacing`` of it."""
        nz = np.maximum(self.floor_nz, 1e-9)
        return spacing * np.sqrt(np.maximum(1 - nz * nz, 0.0)) / nz

    def ends(self, part):
        """(x0, y0, x1, y1) of the segments of ``part``."""
        x, y, hx, hy = self.x[part], self.y[part], self.hx[part], self.hy[part]
        return x - hx, y - hy, x + hx, y + hy


def _parts(cells, grid, samples):
    """Every facet but a vertical one at the grid points over it and its outline in
    pieces of at most half a spacing; a vertical one in such pieces along its segment,
    with each height interval it covers there. A level facet's grid point that has no
    floor sample, or its own alone, is left out: it matters only to its point's other
    samples (see _Parts), and on open floor that is most points."""
    pieces = cells.pieces
    flat = np.flatnonzero(pieces.kind != VERTICAL)
    i, j, facet = _raster(cells, flat, grid)
    first, count = samples.at(i, j)
    alone = (count == 0) | ((count == 1) & (samples.facet[first] == facet))
    keep = ~alone | (np.abs(pieces.plane[facet, 2]) < LEVEL_NZ)
    i, j, facet = i[keep], j[keep], facet[keep]
    x, y = grid.x(i), grid.y(j)
    z = _plane_heights(cells, facet, x, y)
    # between two facets of a sloped floor the floor goes on: no edge to meet there
    upward = (pieces.kind == WALKABLE) & (pieces.plane[:, 2] > 0)
    crease = pieces.inner_edges() & np.repeat(upward, np.diff(pieces.edge_start))
    owner, ax, ay, bx, by = _outlines(cells, flat, ~crease & ~_steep_copies(pieces, flat, ~crease))
    # along a level facet's outline the height does not change: cut only to keep the
    # pairing stencil small
    most = np.where(np.abs(pieces.plane[owner, 2]) >= LEVEL_NZ, LONGEST_PART * grid.s,
                    grid.s / 2)
    t0, t1, seg = _pieces_along(np.hypot(bx - ax, by - ay), most)
    owner = owner[seg]
    x0, y0 = ax[seg] + t0 * (bx - ax)[seg], ay[seg] + t0 * (by - ay)[seg]
    x1, y1 = ax[seg] + t1 * (bx - ax)[seg], ay[seg] + t1 * (by - ay)[seg]
    z0, z1 = _plane_heights(cells, owner, x0, y0), _plane_heights(cells, owner, x1, y1)
    vx, vy, vhx, vhy, vlo, vhi, vfacet = _vertical_parts(cells, grid)
    facet = np.concatenate([facet, owner, vfacet])
    point = np.zeros(len(i))
    return _Parts(np.concatenate([x, (x0 + x1) / 2, vx]), np.concatenate([y, (y0 + y1) / 2, vy]),
                  np.concatenate([point, (x1 - x0) / 2, vhx]),
                  np.concatenate([point, (y1 - y0) / 2, vhy]),
                  np.concatenate([z, np.minimum(z0, z1), vlo]),
                  np.concatenate([z, np.maximum(z0, z1), vhi]),
                  facet, pieces.plane[facet, 2], pieces.kind[facet] == WALKABLE, i, j)


def _steep_copies(pieces, facets, keep):
    """Per row of ``pieces.edge``: whether it is a steep facet's copy of an edge (its two
    ends, welded) that another of ``facets`` has too, among the rows ``keep`` says: one
    obstacle, found again (a rock face of many triangles has each edge twice). The
    copy of a walkable facet, or else the first, is the one kept."""
    rows = _rows(pieces, facets)
    kind = np.repeat(pieces.kind[facets], np.diff(pieces.edge_start)[facets])
    rows, kind = rows[keep[rows]], kind[keep[rows]]
    _, edge = unique_rows(np.sort(pieces.welded()[pieces.edge[rows]], axis=1))
    order = lexsort((rows, kind, edge))
    again = np.zeros(len(order), dtype=bool)
    again[1:] = edge[order[1:]] == edge[order[:-1]]
    copies = np.zeros(len(pieces.edge), dtype=bool)
    copies[rows[order[again & (kind[order] != WALKABLE)]]] = True
    return copies


def _pieces_along(length, most):
    """Segments of ``length`` cut in equal pieces of at most ``most`` (per segment):
    (t0, t1) of each piece along its segment, and the segment of each."""
    count = np.maximum(np.ceil(length / most).astype(np.int64), 1)
    seg = np.repeat(np.arange(len(length)), count)
    k = ranks(count)
    return k / count[seg], (k + 1) / count[seg], seg


def _vertical_parts(cells, grid):
    """(x, y, hx, hy, lo, hi, facet) of the vertical facets' segments in pieces of at most
    half a spacing: the height intervals their outlines cover on the vertical line through
    each piece's centre (even-odd), pieces next to each other with the same heights
    joined."""
    pieces = cells.pieces
    ids = np.flatnonzero(pieces.vertical)
    facets = pieces.piece_start[ids]               # a vertical piece is one facet
    lo_end, hi_end, _ = vertical_segments(pieces, ids)
    ax0, ay0 = cells.grid.to_world(lo_end[:, 0], lo_end[:, 1])
    bx0, by0 = cells.grid.to_world(hi_end[:, 0], hi_end[:, 1])
    length = np.hypot(bx0 - ax0, by0 - ay0)
    ux, uy = (bx0 - ax0) / np.maximum(length, 1e-12), (by0 - ay0) / np.maximum(length, 1e-12)
    owner, ax, ay, bx, by = _outlines(cells, facets)
    index = np.searchsorted(facets, owner)
    z = cells.scene.vertices[pieces.edge[_rows(pieces, facets)]][..., 2]
    sa = (ax - ax0[index]) * ux[index] + (ay - ay0[index]) * uy[index]
    sb = (bx - ax0[index]) * ux[index] + (by - ay0[index]) * uy[index]
    t0, t1, which = _pieces_along(length, np.full(len(length), grid.s / 2))
    s_at = (t0 + t1) / 2 * length[which]
    # the outline segments of each piece's facet that the vertical line there crosses
    seg_start = np.searchsorted(index, np.arange(len(ids)))
    seg_count = np.bincount(index, minlength=len(ids))
    point = np.repeat(np.arange(len(which)), seg_count[which])
    seg = np.repeat(seg_start[which], seg_count[which]) + ranks(seg_count[which])
    s, s0, s1 = s_at[point], sa[seg], sb[seg]
    cross = (np.minimum(s0, s1) <= s) & (s < np.maximum(s0, s1))
    point, seg, s = point[cross], seg[cross], s[cross]
    zc = z[seg, 0] + (s - sa[seg]) / (sb[seg] - sa[seg]) * (z[seg, 1] - z[seg, 0])
    order = lexsort((zc, point))
    point, zc = point[order], zc[order]
    # pair the crossings of each point: covered between the 1st and 2nd, 3rd and 4th ...
    rank = ranks(np.diff(np.append(_run_starts(point), len(point))))
    opens = np.flatnonzero(rank % 2 == 0)
    opens = opens[opens + 1 < len(point)]
    opens = opens[point[opens + 1] == point[opens]]
    first, last, lo, hi = _same_heights(point[opens], which, zc[opens], zc[opens + 1])
    f = which[first]
    centre = (t0[first] + t1[last]) / 2 * length[f]
    reach = (t1[last] - t0[first]) / 2 * length[f]
    return (ax0[f] + ux[f] * centre, ay0[f] + uy[f] * centre, ux[f] * reach, uy[f] * reach,
            lo, hi, facets[f])


def _same_heights(piece, which, lo, hi):
    """Runs of pieces of a segment next to each other that cover the same heights [lo,
    hi] (a wall's pieces under its level top, most of them), of at most LONGEST_PART
    spacings: (first piece, last piece, lo, hi) of each. One part for a run is the same
    as its pieces, nearest where the nearest of them is, a few times fewer to look at."""
    if not len(piece):
        return piece, piece, lo, hi
    order = lexsort((piece, hi, lo))
    piece, lo, hi = piece[order], lo[order], hi[order]
    goes_on = np.zeros(len(piece), dtype=bool)
    goes_on[1:] = (piece[1:] == piece[:-1] + 1) & (which[piece[1:]] == which[piece[:-1]]) & \
        (lo[1:] == lo[:-1]) & (hi[1:] == hi[:-1])
    run_first = np.flatnonzero(~goes_on)
    rank = np.arange(len(piece)) - run_first[np.cumsum(~goes_on) - 1]
    first = np.flatnonzero(~goes_on | (rank % (2 * LONGEST_PART) == 0))   # pieces of s / 2
    last = np.append(first[1:], len(piece)) - 1
    return piece[first], piece[last], lo[first], hi[first]


class _Segments:
    """Segments (x0, y0) - (x1, y1), to measure points against, once or many times."""

    def __init__(self, x0, y0, x1, y1):
        self.x0, self.y0 = x0, y0
        self.dx, self.dy = x1 - x0, y1 - y0
        dd = self.dx * self.dx + self.dy * self.dy
        self.dd = np.where(dd > 0, dd, 1.0)        # a segment of no length: its start

    def distances(self, px, py):
        """Distances from points (px, py), one per segment."""
        rx, ry = px - self.x0, py - self.y0
        t = rx * self.dx
        t += ry * self.dy
        t /= self.dd
        np.clip(t, 0.0, 1.0, out=t)
        rx -= t * self.dx
        ry -= t * self.dy
        # the root of the sum, not np.hypot (which guards against overflow at twice the
        # cost): these are distances of metres, and most of the check's time
        rx *= rx
        ry *= ry
        rx += ry
        return np.sqrt(rx, out=rx)


def _point_segment(px, py, x0, y0, x1, y1):
    """Distances from points to segments."""
    return _Segments(x0, y0, x1, y1).distances(px, py)


def _segment_segment(ax, ay, bx, by, cx, cy, dx, dy):
    """Distances between segments ab and cd: zero where they cross."""
    ab, cd = _Segments(ax, ay, bx, by), _Segments(cx, cy, dx, dy)
    ends = np.minimum(np.minimum(cd.distances(ax, ay), cd.distances(bx, by)),
                      np.minimum(ab.distances(cx, cy), ab.distances(dx, dy)))
    c1 = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
    c2 = (bx - ax) * (dy - ay) - (by - ay) * (dx - ax)
    c3 = (dx - cx) * (ay - cy) - (dy - cy) * (ax - cx)
    c4 = (dx - cx) * (by - cy) - (dy - cy) * (bx - cx)
    return np.where((c1 * c2 < 0) & (c3 * c4 < 0), 0.0, ends)


# ----- the rules at the samples ---------------------------------------------------------------
def _relevant_parts(samples, parts, grid, reach, avatar, wanted):
    """Which parts might stop a body on some ``wanted`` floor within ``reach`` (between
    the lowest floor's knee and the highest floor's head there: floors per grid point,
    spread by the reach and a part's half length), and which might raise its band (a
    floor above the lowest, within a step of the highest): two index arrays."""
    table = samples.table
    lo = np.full(table.shape, np.inf)
    hi = np.full(table.shape, -np.inf)
    # the samples at a point go up in z: its lowest is the first, its highest the last
    rows = np.flatnonzero(wanted)
    first = _run_starts(samples.key[rows])
    last = np.append(first[1:], len(rows)) - 1
    a, b = table.own(samples.i[rows[first]], samples.j[rows[first]])
    lo[a, b] = samples.z[rows[first]]
    hi[a, b] = samples.z[rows[last]]
    ci, cj, inside = table.cell(
        np.rint((parts.x - grid.x0) / grid.s).astype(np.int64),
        np.rint((parts.y - grid.y0) / grid.s).astype(np.int64))
    most = float(np.hypot(parts.hx, parts.hy).max()) if len(parts.x) else 0.0
    spread_lo, spread_hi = _spread_table(lo, hi, (reach + most) / grid.s)
    floor_lo, floor_hi = spread_lo[ci, cj], spread_hi[ci, cj]
    top = floor_hi + avatar.step_height + avatar.clearance
    lo, hi = parts.lo, parts.hi
    raising = parts.floors(avatar) & (lo > floor_lo + 1e-3) & \
        (lo - parts.rise(grid.s) <= floor_hi + avatar.step_height)
    stops = (hi > floor_lo + avatar.knee) & (lo < top) & ~parts.gentle_floors(avatar)
    return np.flatnonzero(inside & stops), np.flatnonzero(inside & raising)


def _spread_table(lo, hi, steps):
    """The least of ``lo`` and the most of ``hi`` (tables over the grid) within ``steps``
    grid steps and half a diagonal of each grid point."""
    return _disk_spread(lo, steps, np.minimum), _disk_spread(hi, steps, np.maximum)


def _disk_spread(table, steps, op):
    """``op`` (a ufunc: minimum, maximum, logical_or) of ``table`` over the grid points
    within ``steps`` grid steps and half a diagonal of each point. The disk is a span of
    columns per row offset: the table spread along its rows by each span's half width,
    then moved by the row offsets of that width."""
    radius = steps + HALF_DIAGONAL
    stencil = math.ceil(steps) + 1
    half_width = {di: max(dj for dj in range(stencil + 1) if math.hypot(di, dj) <= radius)
                  for di in range(-stencil, stencil + 1) if abs(di) <= radius}
    out = table.copy()
    along = table.copy()
    rows = table.shape[0]
    for width in range(max(half_width.values()) + 1):
        if width:
            op(along[:, width:], table[:, :-width], out=along[:, width:])
            op(along[:, :-width], table[:, width:], out=along[:, :-width])
        for di in (di for di, w in half_width.items() if w == width):
            source = slice(max(0, -di), rows - max(0, di))
            target = slice(max(0, di), rows - max(0, -di))
            op(out[target], along[source], out=out[target])
    return out


class _Pairs:
    """(sample, part, distance) of the parts near each sample, by sample."""

    def __init__(self, sample, part, d, count):
        order = np.argsort(sample, kind="stable")
        self.sample, self.part, self.d = sample[order], part[order], d[order]
        self.start = np.concatenate([[0], np.cumsum(np.bincount(self.sample, minlength=count))])

    def rows_of(self, samples):
        """The pair rows of each of ``samples``, and which of them each row is for."""
        count = self.start[samples + 1] - self.start[samples]
        return (np.repeat(self.start[samples], count) + ranks(count),
                np.repeat(np.arange(len(samples)), count))


def _pairs(samples, parts, grid, reach, chosen, wanted, band):
    """The _Pairs of the ``chosen`` parts and the ``wanted`` samples within ``reach`` of
    them, of the parts in the ``band`` (lowest, highest) over each sample's floor. A level
    facet's grid part pairs only with its own grid point's samples; any other part with
    the grid points of its box grown by the reach, a bounded batch of parts at a time."""
    rows = np.flatnonzero(wanted)              # by point, as the samples are
    table = PointTable(samples.i[rows], samples.j[rows], samples.key[rows])
    slices = _Slices(samples, rows, table)
    bits = slices.of_parts(parts, chosen, band)
    keep = _near_in_band(slices, table, parts, grid, chosen, bits, reach)
    chosen, bits = chosen[keep], bits[keep]
    level = chosen[parts.level[chosen]]
    first, count = table.at(parts.i[level], parts.j[level])
    found = [_in_band(samples, parts, band, rows[np.repeat(first, count) + ranks(count)],
                      np.repeat(level, count), np.zeros(int(count.sum())))]
    other = ~parts.level[chosen]
    chosen, bits = chosen[other], bits[other]
    x0, y0, x1, y1 = parts.ends(chosen)
    i0 = np.floor((np.minimum(x0, x1) - reach - grid.x0) / grid.s).astype(np.int64)
    i1 = np.ceil((np.maximum(x0, x1) + reach - grid.x0) / grid.s).astype(np.int64)
    j0 = np.floor((np.minimum(y0, y1) - reach - grid.y0) / grid.s).astype(np.int64)
    j1 = np.ceil((np.maximum(y0, y1) + reach - grid.y0) / grid.s).astype(np.int64)
    ni, nj = i1 - i0 + 1, j1 - j0 + 1
    total = np.cumsum(ni * nj)
    capsules = _Capsules(x0, y0, x1, y1, reach)
    done = 0
    while done < len(chosen):
        end = int(np.searchsorted(total, (total[done - 1] if done else 0) + PAIR_BATCH)) + 1
        batch = np.arange(done, min(max(end, done + 1), len(chosen)))
        done = int(batch[-1]) + 1
        owner, pi, pj = _capsule_points(batch, i0, ni, j0, j1, capsules, grid)
        # only the grid points with samples in the part's slices (most have none), and
        # between their lowest and highest one, at heights in its band (as _in_band)
        a, b, inside = table.cell(pi, pj)
        maybe = np.flatnonzero(inside & (slices.at_point[a, b] & bits[owner] != 0) &
                               (slices.lowest[a, b] < parts.hi[chosen[owner]] - band[0]) &
                               (slices.highest[a, b] > parts.lo[chosen[owner]] - band[1]))
        owner, pi, pj = owner[maybe], pi[maybe], pj[maybe]
        d = _point_segment(grid.x(pi), grid.y(pj), x0[owner], y0[owner], x1[owner], y1[owner])
        near = np.flatnonzero(d <= reach)
        first, count = table.at(pi[near], pj[near])
        pair = np.repeat(near, count)
        found.append(_in_band(samples, parts, band, rows[np.repeat(first, count) + ranks(count)],
                              chosen[owner[pair]], d[pair]))
    return _Pairs(*(np.concatenate(column) for column in zip(*found)), len(samples))


def _capsule_points(batch, i0, ni, j0, j1, capsules, grid):
    """(part, i, j) of the grid points in each ``batch`` part's columns i0 .. i0 + ni - 1
    (and rows j0 .. j1) that may lie within reach of its segment (``capsules``), a grid
    step either way: by part, column and row."""
    col_part = np.repeat(batch, ni[batch])
    col = i0[col_part] + ranks(ni[batch])
    lo, hi = capsules.span(grid.x(col), col_part)
    first = np.maximum(np.floor((lo - grid.y0) / grid.s), j0[col_part])
    last = np.minimum(np.ceil((hi - grid.y0) / grid.s), j1[col_part])
    count = np.maximum(last - first + 1, 0).astype(np.int64)
    first = np.where(count > 0, first, 0).astype(np.int64)      # inf where none meets
    return (np.repeat(col_part, count), np.repeat(col, count),
            np.repeat(first, count) + ranks(count))


class _Capsules:
    """The points within ``reach`` of segments a-b: per segment its two end disks and
    the two sides along it (a and b moved by the reach either way across it), each side
    as the x it spans and the line y = y_at + (x - x_at) * slope (none where it is
    upright: the disks span it)."""

    def __init__(self, ax, ay, bx, by, reach):
        self.ends = ((ax, ay), (bx, by))
        self.reach = reach
        length = np.hypot(bx - ax, by - ay)
        with np.errstate(divide="ignore", invalid="ignore"):
            nx = np.where(length > 0, (ay - by) / length, 0.0) * reach
            ny = np.where(length > 0, (bx - ax) / length, 0.0) * reach
            self.slope = np.where(bx != ax, (by - ay) / (bx - ax), 0.0)
        self.sides = []
        for sign in (1.0, -1.0):
            px, qx = ax + sign * nx, bx + sign * nx
            upright = qx == px
            self.sides.append((px, ay + sign * ny, np.where(upright, np.inf, np.minimum(px, qx)),
                               np.where(upright, -np.inf, np.maximum(px, qx))))

    def span(self, x, part):
        """(lowest, highest) y of the points on the vertical line at each ``x`` within the
        reach of the segment ``part`` (lowest > highest where none is). Those points are an
        interval (a capsule is convex) whose ends lie on the end disks or on the sides: the
        extremes of those meetings are its ends."""
        reach = self.reach
        lo, hi = np.full(len(x), np.inf), np.full(len(x), -np.inf)
        for ex, ey in self.ends:
            dx = x - ex[part]
            half = np.sqrt(np.maximum(reach * reach - dx * dx, 0.0))
            meets = np.abs(dx) <= reach
            y = ey[part]
            np.minimum(lo, y - half, out=lo, where=meets)
            np.maximum(hi, y + half, out=hi, where=meets)
        slope = self.slope[part]
        for x_at, y_at, x_lo, x_hi in self.sides:
            meets = (x >= x_lo[part]) & (x <= x_hi[part])
            y = y_at[part] + (x - x_at[part]) * slope
            np.minimum(lo, y, out=lo, where=meets)
            np.maximum(hi, y, out=hi, where=meets)
        return lo, hi


class _Slices:
    """The heights of samples ``rows`` (the points of ``table``) in HEIGHT_BINS slices:
    per grid point, the slices its samples are in, as the bits of a uint64 (on several
    storeys, the walls of one are near the floors of all: a part is looked at only
    where there are samples at heights whose band it may reach into). The slices hold
    equal shares of the samples, so each storey's floors get slices of their own,
    however tall the building."""

    def __init__(self, samples, rows, table):
        z = samples.z[rows]
        # the shares need not be exact (any edges slice right): a sample of the heights
        share = z[::max(len(z) // SLICE_SAMPLE, 1)]
        self.edges = np.unique(np.quantile(share, np.linspace(0, 1, HEIGHT_BINS + 1))[1:-1]) \
            if len(z) else np.zeros(0)
        bins = np.searchsorted(self.edges, z, side="right")
        self.at_point = np.zeros(table.shape, dtype=np.uint64)
        # and each point's lowest and highest sample (its run of rows goes up)
        self.lowest, self.highest = np.full(table.shape, np.inf), np.full(table.shape, -np.inf)
        if len(z):
            # each point's bits are those of its run of rows
            self.at_point.ravel()[table.run_cells] = np.bitwise_or.reduceat(
                np.left_shift(np.uint64(1), bins.astype(np.uint64)), table.runs)
            self.lowest.ravel()[table.run_cells] = z[table.runs]
            self.highest.ravel()[table.run_cells] = z[np.append(table.runs[1:], len(z)) - 1]

    def of_parts(self, parts, chosen, band):
        """Per ``chosen`` part, the slices of the heights z with lo < z + band[1] and
        hi > z + band[0], widened by the roundings of a height (a micrometre)."""
        first = np.searchsorted(self.edges, parts.lo[chosen] - band[1] - ROUNDING, side="right")
        last = np.searchsorted(self.edges, parts.hi[chosen] - band[0] + ROUNDING, side="right")
        return _bit_span(first, last)


def _near_in_band(slices, table, parts, grid, chosen, bits, reach):
    """Which of the ``chosen`` parts (``bits``: the slices they may reach into) have a
    sample within ``reach`` (and a grid step) in those slices: the slices of the grid
    points spread like the points."""
    near = np.zeros(len(chosen), dtype=bool)
    if not table.occupied().any() or len(chosen) == 0:
        return near
    half = np.hypot(parts.hx[chosen], parts.hy[chosen])
    ci, cj, inside = table.cell(np.rint((parts.x[chosen] - grid.x0) / grid.s).astype(np.int64),
                                np.rint((parts.y[chosen] - grid.y0) / grid.s).astype(np.int64))
    # the short parts (a sloped outline's, most of them on a rugged level) look within a
    # disk of their own size: one grown by the longest part's half is thrice its area
    short = half <= grid.s / 2
    for group in (short, ~short):
        if group.any():
            spread = _disk_spread(slices.at_point, (reach + float(half[group].max())) / grid.s,
                                  np.bitwise_or)
            near[group] = spread[ci[group], cj[group]] & bits[group] != 0
    return inside & near


def _bit_span(first, last):
    """uint64 masks with bits first..last set (of 0..63; none where first > last)."""
    first = np.clip(first, 0, HEIGHT_BINS).astype(np.uint64)
    last = np.clip(last, -1, HEIGHT_BINS - 1)
    every = np.uint64(2 ** 64 - 1)
    upto = np.where(last >= 0, every >> (63 - np.maximum(last, 0)).astype(np.uint64),
                    np.uint64(0))
    below = np.where(first < HEIGHT_BINS, (np.uint64(1) << np.minimum(first, np.uint64(63)))
                     - np.uint64(1), every)
    return upto & ~below


def _in_band(samples, parts, band, sample, part, d):
    """The (sample, part, d) with the part reaching into the ``band`` (lowest,
    highest) over the sample's floor."""
    z = samples.z[sample]
    keep = (parts.hi[part] > z + band[0]) & (parts.lo[part] < z + band[1])
    return sample[keep], part[keep], d[keep]


def _stopping_distance(parts, part, base, avatar):
    """How near each part may come to the axis of a body whose band starts at ``base``
    before it stops the body (rule 3, with rule 4's rounded head); -inf where it is not
    in the band at all."""
    r = avatar.radius
    block = avatar.crouch_clearance or avatar.clearance
    eff = np.maximum(parts.lo[part], base + avatar.knee)
    # the head's top at distance d is base + block - r + sqrt(r^2 - d^2)
    over = eff - base + r - block
    stop = np.where(over <= 0, r, np.sqrt(np.maximum(r * r - over * over, 0.0)))
    inside = (parts.hi[part] > base + avatar.knee) & (over < r)
    return np.where(inside, stop, -np.inf)


def _judge_samples(samples, parts, avatar, grid):
    """Set each sample's free height over it, the base of its band (rule 4's b_r),
    whether the body may stand there, and its ``margin``: how much nearer the nearest
    part may come before it stops the body. Return the _Pairs within the radius and
    half a diagonal link."""
    r = avatar.radius
    # the point itself: the next facet above it (headroom)
    first, count = samples.at(parts.i, parts.j)
    sample = np.repeat(first, count) + ranks(count)
    part = np.repeat(np.arange(len(parts.i)), count)
    over = (parts.facet[part] != samples.facet[sample]) & \
        (parts.lo[part] > samples.z[sample] + 1e-6)
    above = np.full(len(samples), np.inf)
    np.minimum.at(above, sample[over], parts.lo[part[over]] - samples.z[sample[over]])
    samples.free = above
    # a sample with another walkable one a step above it is no floor: rule 1 takes the
    # higher one, from wherever the body comes (the underside of a slab under its top)
    dominated = np.zeros(len(samples), dtype=bool)
    dominated[:-1] = (samples.key[1:] == samples.key[:-1]) & \
        (samples.z[1:] - samples.z[:-1] <= avatar.step_height)
    # nor may the body stand where what is over its axis is in its band
    hopeless = dominated | ((samples.free > avatar.knee) &
                            (samples.free < (avatar.crouch_clearance or avatar.clearance)))
    reach = r + HALF_DIAGONAL * grid.s
    obstacle, floors = _relevant_parts(samples, parts, grid, reach, avatar, ~hopeless)
    # a part in the band of a body on the floor here or a step higher
    pairs = _pairs(samples, parts, grid, reach, obstacle, ~hopeless,
                   (avatar.knee, avatar.step_height + avatar.clearance))
    samples.base = samples.z.copy()
    if r > 0:
        # the floors that may raise the band, where something may be in it
        near = np.zeros(len(samples), dtype=bool)
        near[pairs.sample] = True
        rise = float(parts.rise(grid.s)[floors].max()) if len(floors) else 0.0
        raised = _pairs(samples, parts, grid, r, floors, near,
                        (1e-6, avatar.step_height + rise))
        within = pairs.d <= r
        samples.base = _raised_floors(
            samples, parts, avatar, grid, np.concatenate([pairs.sample[within], raised.sample]),
            np.concatenate([pairs.part[within], raised.part]))
    pairs.stop = _stopping_distance(parts, pairs.part, samples.base[pairs.sample], avatar)
    samples.margin = np.full(len(samples), np.inf)
    np.minimum.at(samples.margin, pairs.sample, pairs.d - pairs.stop)
    samples.standable = (samples.margin > TOUCH) & ~hopeless
    _nudge(samples, parts, pairs, grid, ~samples.standable & ~hopeless)
    return pairs


def _nudge(samples, parts, pairs, grid, stuck):
    """Move each sample the body cannot stand on, but might a little way off, to the
    point of its grid square (of a finer grid) where the parts are farthest from
    stopping it, if the body can stand there: so a door a little wider than the body is
    found wherever the grid falls."""
    hopeful = np.flatnonzero(stuck & (samples.margin > -HALF_DIAGONAL * grid.s))
    rows, which = pairs.rows_of(hopeful)
    segments = _Segments(*parts.ends(pairs.part[rows]))
    stop = pairs.stop[rows]
    x, y = samples.x[hopeful], samples.y[hopeful]
    # the rows of each sample are one run (rows_of): its margin is the least of its run
    count = np.bincount(which, minlength=len(hopeful))
    has = count > 0
    runs = (np.cumsum(count) - count)[has]
    px, py = x[which], y[which]
    best = np.full(len(hopeful), -np.inf)
    best_x, best_y = x.copy(), y.copy()
    offsets = ((np.arange(NUDGES) + 0.5) / NUDGES - 0.5) * grid.s
    for ox in offsets.tolist():
        for oy in offsets.tolist():
            margin = np.full(len(hopeful), np.inf)
            if len(rows):
                d = segments.distances(px + ox, py + oy)
                margin[has] = np.minimum.reduceat(d - stop, runs)
            better = margin > best
            best[better] = margin[better]
            best_x[better], best_y[better] = x[better] + ox, y[better] + oy
    moved = best > TOUCH
    keep = hopeful[moved]
    samples.x[keep], samples.y[keep] = best_x[moved], best_y[moved]
    samples.margin[keep] = best[moved]
    samples.standable[keep] = True


def _raised_floors(samples, parts, avatar, grid, sample, part):
    """Rule 4's b_r per sample, from its (sample, part) pairs within the radius: the
    highest floor there at most a step above the sample's. A part stands for its facet
    around it, whose height changes by its slope: between two parts of a ramp its floor
    passes the step's height."""
    b = samples.z[sample]
    step = avatar.step_height
    under = parts.floors(avatar)[part] & \
        (parts.lo[part] - parts.rise(grid.s)[part] <= b + step)
    raised = samples.z.copy()
    np.maximum.at(raised, sample[under], np.minimum(parts.lo[part[under]], b[under] + step))
    return raised


def _links(samples, parts, pairs, grid, avatar, start, interior):
    """(from, to, which of NEIGHBOURS) samples: a body on ``from`` (standable, or the
    ``start`` sample, where it may be held) stepping to the neighbouring point takes ``to``
    as its floor (rule 1, and 2's drop), may stand there, and nothing stops it on the
    way. An ``interior`` sample of open floor has none: its patch stands for them."""
    src, dst, slot = [], [], []
    from_here = samples.standable.copy()
    if start is not None:
        from_here[start] = True
    rows = np.flatnonzero(from_here & ~interior)
    z, piece = samples.z[rows], samples.piece[rows]
    limit = z + avatar.step_height
    beside = samples.table.beside(samples.i[rows], samples.j[rows], NEIGHBOURS)
    for k, (first, count) in enumerate(beside):
        to = _next_floor(samples, limit, piece, first, count)
        taken = np.maximum(to, 0)
        keep = (to >= 0) & samples.standable[taken]
        if avatar.max_drop is not None:
            keep &= z - samples.z[taken] <= avatar.max_drop
        src.append(rows[keep])
        dst.append(to[keep])
        slot.append(np.full(len(dst[-1]), k, dtype=np.int8))
    src, dst, slot = np.concatenate(src), np.concatenate(dst), np.concatenate(slot)
    clear = _clear_on_the_way(samples, parts, pairs, grid, avatar, src, dst)
    return src[clear], dst[clear], slot[clear]


class _OpenFloor:
    """Patches of open floor: samples highest at their grid point (the floor a body
    stepping there takes when it may take that one, whatever is under it: the underside
    of a slab, a storey below), standable and not near being stopped (not narrow).
    Between two of them at neighbouring points, of one piece or within a step of each
    other, ``_links`` goes both ways (the one floor there is taken and may be stood on;
    the way is looked at only from a narrow end), so a patch joined so is reached as a
    whole, and a sample whose eight neighbours are all of its patch (``interior``) needs
    no links of its own: on open ground and terrain, most. ``patch`` per sample (-1:
    none); ``rises`` (lower, higher) of the steps up between pieces that only an
    interior sample's links would take."""

    def __init__(self, samples, avatar, grid):
        self.patch = np.full(len(samples), -1, dtype=np.int64)
        self.interior = np.zeros(len(samples), dtype=bool)
        self.count = 0
        self._order, self._start = np.zeros(0, dtype=np.int64), np.zeros(1, dtype=np.int64)
        self.rises = (self._order, self._order)
        if len(samples):
            self._find(samples, avatar, grid)

    def _find(self, samples, avatar, grid):
        table = samples.table
        top, occupied = table.top()
        fit = samples.standable & (samples.margin >= LONGEST_LINK * grid.s / 2)
        open_ = occupied & fit[top]
        piece = np.where(open_, samples.piece[top], -1)
        z = samples.z[top]
        joins = np.zeros(table.shape, dtype=np.int8)
        joined, between = {}, []
        for da, db in FORWARD:
            here, there = _shifted(table.shape, da, db)
            # as _next_floor takes a neighbour's floor: of the same piece, or a step up at
            # most (here both ways)
            within = (z[there] <= z[here] + avatar.step_height) & \
                (z[here] <= z[there] + avatar.step_height)
            same = (piece[here] >= 0) & (piece[there] >= 0) & \
                ((piece[here] == piece[there]) | within)
            if avatar.max_drop is not None:
                same &= np.abs(z[here] - z[there]) <= avatar.max_drop
            joins[here] += same
            joins[there] += same
            joined[da, db] = same
            other = same & (piece[here] != piece[there])
            between.append((top[here][other], top[there][other]))
        run = self._runs(open_, joined)
        patch = np.full(table.shape, -1, dtype=np.int64)
        patch[open_] = run
        self.patch[top[open_]] = patch[open_]
        self.interior[top[open_ & (joins == len(NEIGHBOURS))]] = True
        self.rises = self._rises(samples.z, between)
        self.count = int(patch.max()) + 1
        members = np.flatnonzero(self.patch >= 0)
        self._order = members[np.argsort(self.patch[members], kind="stable")]
        self._start = np.searchsorted(self.patch[self._order], np.arange(self.count + 1))

    def _rises(self, z, between):
        """(lower, higher) of the joined samples of two pieces ``between`` that differ in
        height, where the lower is interior (a sample with links takes its rises by them)."""
        a, b = (np.concatenate(ends) for ends in zip(*between))
        low, high = np.where(z[a] < z[b], a, b), np.where(z[a] < z[b], b, a)
        taken = (z[high] - z[low] > RISE) & self.interior[low]
        return low[taken], high[taken]

    @staticmethod
    def _runs(open_, joined):
        """The patch of each open point (row-major order): runs of joined points along
        the table's rows, joined across rows (once per run and neighbouring run in a row
        of joins) into connected patches, numbered 0 ..."""
        shape = open_.shape
        along = np.zeros(shape, dtype=bool)
        along[:, 1:] = joined[0, 1]
        starts = open_ & ~along
        run = np.cumsum(starts.ravel()).reshape(shape) - 1
        a, b = [], []
        for da, db in FORWARD[1:]:            # across the rows
            here, there = _shifted(shape, da, db)
            same = joined[da, db]
            ra, rb = run[here][same], run[there][same]
            fresh = np.concatenate([[True], (ra[1:] != ra[:-1]) | (rb[1:] != rb[:-1])]) \
                if len(ra) else np.zeros(0, dtype=bool)
            a.append(ra[fresh])
            b.append(rb[fresh])
        label = _components(int(starts.sum()), np.concatenate(a), np.concatenate(b))
        return np.unique(label, return_inverse=True)[1].ravel()[run[open_]]

    def members(self, patches):
        """The samples of ``patches``."""
        count = self._start[patches + 1] - self._start[patches]
        return self._order[np.repeat(self._start[patches], count) + ranks(count)]


def _shifted(shape, da, db):
    """The slices (here, there) of a table of ``shape`` that pair each point with its
    neighbour (da, db) (da >= 0), where both are in it."""
    rows, cols = shape
    here = (slice(0, rows - da), slice(max(0, -db), cols - max(0, db)))
    there = (slice(da, rows), slice(max(0, db), cols - max(0, -db)))
    return here, there


def _next_floor(samples, limit, piece_from, first, count):
    """For each sample stepping from a floor of piece ``piece_from``, the floor it takes
    among the ``count`` samples from ``first`` at a neighbouring point, or -1: the highest
    at most a step above (up to ``limit``; samples at a point go up in z), or on the same
    piece (along a ramp the floor rises continuously, not in steps). Most points have one
    sample: those at once."""
    z, piece = samples.z, samples.piece
    to = np.where((count == 1) & ((z[first] <= limit) | (piece[first] == piece_from)),
                  first, -1)
    many = np.flatnonzero(count > 1)
    owner = np.repeat(many, count[many])
    cands = np.repeat(first[many], count[many]) + ranks(count[many])
    fine = (z[cands] <= limit[owner]) | (piece[cands] == piece_from[owner])
    np.maximum.at(to, owner[fine], cands[fine])
    return to


def _clear_on_the_way(samples, parts, pairs, grid, avatar, src, dst):
    """Which links no part stops the body along (rules 3 and 4 between the samples, not
    only at them). Only a link with an end less than half its length from being stopped
    needs looking at, against the parts near its ends, and a link and its way back (the
    same segment in the same band) once; one from a sample where the body is held
    already (the start) walks away (rule 6)."""
    # a link is at most a diagonal of a grid square and two nudges long
    narrow = samples.margin < LONGEST_LINK * grid.s / 2
    maybe = np.flatnonzero(samples.standable[src] & (narrow[src] | narrow[dst]))
    length = np.hypot(samples.x[dst[maybe]] - samples.x[src[maybe]],
                      samples.y[dst[maybe]] - samples.y[src[maybe]])
    tight = maybe[(samples.margin[src[maybe]] < length / 2) |
                  (samples.margin[dst[maybe]] < length / 2)]
    n = len(samples)
    pair, way = np.unique(np.minimum(src[tight], dst[tight]) * n +
                          np.maximum(src[tight], dst[tight]), return_inverse=True)
    a, b = pair // n, pair % n
    base = np.maximum(samples.base[a], samples.base[b])
    rows_a, link_a = pairs.rows_of(a)
    rows_b, link_b = pairs.rows_of(b)
    # a part near both ends is looked at once
    key = np.unique(np.concatenate([link_a, link_b]) * len(parts.x) +
                    pairs.part[np.concatenate([rows_a, rows_b])])
    link, part = key // len(parts.x), key % len(parts.x)
    stop = _stopping_distance(parts, part, base[link], avatar)
    use = stop > -np.inf
    link, part, stop = link[use], part[use], stop[use]
    d = _segment_segment(samples.x[a[link]], samples.y[a[link]],
                         samples.x[b[link]], samples.y[b[link]], *parts.ends(part))
    blocked = np.zeros(len(pair), dtype=bool)
    blocked[link[d - stop <= TOUCH]] = True
    clear = np.ones(len(src), dtype=bool)
    clear[tight[blocked[way]]] = False
    return clear


def _start_sample(cells, avatar, samples, grid, start):
    """The sample the start stands on: of the floor a walker placed at the start takes,
    the nearest grid point's; None over no floor."""
    walker = Walker(cells, avatar)
    placed = walker.place(*start)
    if placed.face < 0:
        return None
    fi, fj = (start[0] - grid.x0) / grid.s, (start[1] - grid.y0) / grid.s
    ii, jj = np.meshgrid(np.arange(math.floor(fi) - 1, math.floor(fi) + 3),
                         np.arange(math.floor(fj) - 1, math.floor(fj) + 3), indexing="ij")
    first, count = samples.at(ii.ravel(), jj.ravel())
    rows = np.repeat(first, count) + ranks(count)
    if not len(rows):
        return None
    piece_of = cells.pieces.facet_piece()
    same = piece_of[samples.facet[rows]] == walker.floor.piece
    gap = np.hypot(samples.i[rows] - fi, samples.j[rows] - fj) + \
        np.abs(samples.z[rows] - placed.z) * 10 + np.where(same, 0.0, 1e6)
    return int(rows[np.argmin(gap)])


def _spread(n, src, dst, slot, first, patches):
    """Which samples the links lead to from ``first`` (breadth first, all at once), a
    patch of open floor (``_OpenFloor``) all at once when one of its samples is reached.
    A sample links to at most one sample at each neighbouring point (``slot``: which):
    the links are a table of a row per sample with links, a column per neighbour."""
    reached = np.zeros(n, dtype=bool)
    if first is None:
        return reached
    # a row for each sample with links (the interior of open floor has none), and a last
    # row of none for the others
    row = np.full(n, -1, dtype=np.int64)
    has_links = np.zeros(n, dtype=bool)
    has_links[src] = True
    linked = np.flatnonzero(has_links)
    row[linked] = np.arange(len(linked))
    to = np.full((len(linked) + 1, len(NEIGHBOURS)), -1, dtype=np.int64)
    to[row[src], slot] = dst
    stamp = np.zeros(n, dtype=np.int64)
    # per patch, and last for "none" (patch -1): reached already
    patch_reached = np.zeros(patches.count + 1, dtype=bool)
    patch_reached[-1] = True
    reached[first] = True
    frontier = np.array([first])
    while len(frontier):
        nxt = to[row[frontier]].ravel()
        fresh = np.unique(patches.patch[frontier])
        fresh = fresh[fresh >= 0]
        fresh = fresh[~patch_reached[fresh]]
        patch_reached[fresh] = True
        nxt = np.concatenate([nxt[nxt >= 0], patches.members(fresh)])
        nxt = nxt[~reached[nxt]]
        # each once: the last of its copies writes its position
        stamp[nxt] = np.arange(len(nxt))
        nxt = nxt[stamp[nxt] == np.arange(len(nxt))]
        reached[nxt] = True
        # a sample leads on by its links, or to its patch while that is not reached: the
        # interior of a reached patch (most of open ground) leads nowhere new
        frontier = nxt[has_links[nxt] | ~patch_reached[patches.patch[nxt]]]
    return reached


# ----- the report ------------------------------------------------------------------------------
@dataclass
class Report:
    """Findings of ``check``, each a list of ``Region`` (location: its centroid)."""

    start: tuple
    avatar: Avatar
    reachable_area: float
    unreachable: list = field(default_factory=list)
    roofs: list = field(default_factory=list)
    low_headroom: list = field(default_factory=list)
    high_risers: list = field(default_factory=list)
    steep_ramps: list = field(default_factory=list)
    headroom: float = 2.0
    riser: float = 0.2
    reach: Reach = field(default=None, repr=False)

    KINDS = ("unreachable", "roofs", "low_headroom", "high_risers", "steep_ramps")

    def findings(self):
        """(kind, region) of every finding, in report order."""
        return [(kind, region) for kind in self.KINDS for region in getattr(self, kind)]

    def to_dict(self):
        return {"start": list(self.start), "avatar": self.avatar.to_dict(),
                "start_on_floor": self.reach is None or self.reach.on_floor,
                "reachable_area": self.reachable_area, "headroom": self.headroom,
                "riser": self.riser,
                **{kind: [r.to_dict() for r in getattr(self, kind)] for kind in self.KINDS}}

    def lines(self):
        """The report as text, a line a finding."""
        out = [f"reachable from {_xyz(self.start)}: {self.reachable_area:.1f} square units"]
        if self.reach is not None and not self.reach.on_floor:
            out[0] += " (the start is over no floor this avatar may stand on)"
        labels = {"unreachable": "not reachable", "roofs": "roof nobody reaches",
                  "low_headroom": f"headroom under {self.headroom:g}",
                  "high_risers": f"rise over {self.riser:g}",
                  "steep_ramps": "ramp steeper than 1:12"}
        for kind, region in self.findings():
            value = "" if math.isnan(region.value) else f" ({_value(kind, region.value)})"
            out.append(f"{labels[kind]}: {region.area:.2f} square units at "
                       f"{_xyz(region.centroid)}, level {decimals(region.level)}{value}")
        if len(out) == 1:
            out.append("no findings")
        return out


def _xyz(point):
    return "(" + ", ".join(decimals(v) for v in point) + ")"


def _value(kind, value):
    if kind == "low_headroom":
        return f"least {value:.2f}"
    if kind == "high_risers":
        return f"rise {value:.3f}"
    return f"gradient 1:{1 / value:.1f}"


def check(cells, start, avatar=None, headroom=2.0, riser=0.2, spacing=SPACING,
          progress=None):
    """Reachability from ``start`` and the findings an architect asks for (see module);
    ``progress`` as for ``reachable``."""
    avatar = avatar or cells.avatar
    for name, value in (("headroom", headroom), ("riser", riser)):
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise ValueError(f"check: {name} must be a positive number, got {value!r}")
    reach = reachable(cells, start, avatar, spacing, progress)
    cells, s = reach.cells, reach.floor
    report = Report(reach.start, avatar, reach.area, headroom=headroom, riser=riser,
                    reach=reach)
    lost = s.standable & ~reach.reached_mask
    # roofs: open to the sky, above the start, and nobody gets there, not even on foot
    # (what a wheelchair misses that a walker reaches is a finding, wherever it is)
    roof = lost & np.isinf(s.free) & (s.z > reach.start[2] + avatar.clearance)
    if roof.any() and avatar != Avatar():
        roof &= ~_reached_on_foot(reach, progress)
    report.unreachable = [r for r in regions_of(reach, np.flatnonzero(lost & ~roof))
                          if r.area >= MIN_REGION * spacing ** 2]
    if roof.sum() >= MIN_REGION:
        report.roofs = [_merged(reach, np.flatnonzero(roof))]
    # low headroom where the body gets to: reached floor and the floor within its radius
    low = (s.free >= avatar.clearance / 2) & (s.free < headroom)
    low = _near_reached(reach, np.flatnonzero(low), math.ceil(avatar.radius / spacing) + 1)
    report.low_headroom = regions_of(reach, low, values=s.free, fold=np.minimum)
    src, dst = reach.rises
    high = s.z[dst] - s.z[src] > riser
    rise = np.full(len(s), -np.inf)
    np.maximum.at(rise, src[high], (s.z[dst] - s.z[src])[high])
    report.high_risers = regions_of(reach, np.unique(src[high]), values=rise, fold=np.maximum)
    if avatar.max_slope <= WHEELCHAIR_SLOPE:
        report.steep_ramps = _steep_ramps(reach)
    return report


def _reached_on_foot(reach, progress):
    """Per sample of ``reach``: does the default avatar reach it, from the same start? On
    the structure, or on one built for it where the structure was built for gentler
    slopes (a wheelchair's): that one takes the walker's steeper floors for obstacles."""
    on_foot, cells = Avatar(), reach.cells
    if on_foot.min_walkable_nz < cells.avatar.min_walkable_nz - 1e-12:
        cells = build(cells.scene, on_foot)
    walking = reachable(cells, reach.start, on_foot, reach.spacing, progress)
    mine, theirs = reach.floor, walking.floor
    _, inverse = unique_rows(np.column_stack([np.concatenate([mine.key, theirs.key]),
                                              np.concatenate([mine.facet, theirs.facet])]))
    reached = np.zeros(int(inverse.max()) + 1, dtype=bool)
    reached[inverse[len(mine):][walking.reached_mask]] = True
    return reached[inverse[:len(mine)]]


def _near_reached(reach, rows, steps):
    """Of the samples ``rows``: those within ``steps`` grid points of a reached sample at
    about their height."""
    s, step = reach.floor, reach.avatar.step_height
    if not len(rows) or not reach.reached_mask.any():
        return rows[:0]
    # first by grid points alone: those within the steps of a reached sample's point
    table = s.table
    reached = np.zeros(table.shape, dtype=bool)
    reached[table.own(s.i[reach.reached_mask], s.j[reach.reached_mask])] = True
    around = _disk_spread(reached, steps, np.logical_or)
    rows = rows[around[table.own(s.i[rows], s.j[rows])]]
    near = reach.reached_mask[rows]
    # then by the lowest and highest reached floor in the square around (gathered at the
    # rows' points: they are few, the table is all of the floor): one of them near the
    # height, or both on one side of it and beyond a step, decides (most rows)
    lowest, highest, width = _reached_heights(reach, steps)
    a, b = table.own(s.i[rows], s.j[rows])
    at = (a + steps) * width + (b + steps)
    low, high = np.full(len(rows), np.inf), np.full(len(rows), -np.inf)
    for di in range(-steps, steps + 1):
        for dj in range(-steps, steps + 1):
            np.minimum(low, lowest[at + di * width + dj], out=low)
            np.maximum(high, highest[at + di * width + dj], out=high)
    z = s.z[rows]
    near |= (np.abs(z - low) <= step) | (np.abs(z - high) <= step)
    undecided = ~near & (low < z) & (high > z)
    for di in range(-steps, steps + 1):
        for dj in range(-steps, steps + 1):
            left = np.flatnonzero(undecided & ~near)        # those not found near yet
            first, count = s.at(s.i[rows[left]] + di, s.j[rows[left]] + dj)
            cand = np.repeat(first, count) + ranks(count)
            owner = np.repeat(left, count)
            ok = reach.reached_mask[cand] & (np.abs(s.z[cand] - s.z[rows[owner]]) <= step)
            near[owner[ok]] = True
    return rows[near]


def _reached_heights(reach, margin):
    """The lowest and the highest reached sample at each point of the floor's table (inf
    and -inf where none is), the table padded by ``margin`` points on every side and
    flat, and the padded table's width."""
    s, table = reach.floor, reach.floor.table
    rows = np.flatnonzero(reach.reached_mask)
    starts = _run_starts(s.key[rows])
    ends = np.append(starts[1:], len(rows)) - 1
    a, b = table.own(s.i[rows[starts]], s.j[rows[starts]])
    shape = (table.shape[0] + 2 * margin, table.shape[1] + 2 * margin)
    low, high = np.full(shape, np.inf), np.full(shape, -np.inf)
    low[a + margin, b + margin] = s.z[rows[starts]]
    high[a + margin, b + margin] = s.z[rows[ends]]
    return low.ravel(), high.ravel(), shape[1]


def _steep_ramps(reach):
    """Facets walkable at the default 45 degrees, steeper than 1:12, that reached floor
    meets (the part of them sampled is the finding)."""
    cells = reach.cells
    plane = cells.pieces.plane
    gradient = np.hypot(plane[:, 0], plane[:, 1]) / np.maximum(np.abs(plane[:, 2]), 1e-12)
    default = Avatar()
    grid = _Grid(reach.origin, reach.spacing)
    # a structure built for gentler slopes than the default's holds these as steep
    steep = np.flatnonzero((cells.pieces.kind != VERTICAL) &
                           (np.abs(plane[:, 2]) >= default.min_walkable_nz) &
                           (gradient > WHEELCHAIR_GRADIENT + 1e-9))
    if not len(steep):
        return []
    i, j, facet = _raster(cells, steep, grid)
    z = _plane_heights(cells, facet, grid.x(i), grid.y(j))
    # met from reached floor a grid step away, at most a step and the ramp's rise there
    # below or above it (not a roof's slope over the rooms)
    near = default.step_height + gradient[facet] * reach.spacing * math.sqrt(2)
    met = np.unique(facet[_met(reach, i, j, z, near)])
    mine = np.isin(facet, met)
    i, j, facet, z = i[mine], j[mine], facet[mine], z[mine]
    xyz = np.column_stack([grid.x(i), grid.y(j), z])
    return _regions(cells, np.searchsorted(met, facet), i, j, xyz, facet, reach.spacing,
                    (gradient[facet], np.maximum))


def _met(reach, i, j, z, near):
    """Whether each point (i, j) at height z is within a grid step of reached floor and
    ``near`` (per point) of its height."""
    s = reach.floor
    hit = np.zeros(len(i), dtype=bool)
    for di, dj in ((0, 0),) + NEIGHBOURS:
        first, count = s.at(i + di, j + dj)
        rows = np.repeat(first, count) + ranks(count)
        owner = np.repeat(np.arange(len(i)), count)
        ok = reach.reached_mask[rows] & (np.abs(s.z[rows] - z[owner]) <= near[owner])
        hit[owner[ok]] = True
    return hit


def regions_of(reach, rows, values=None, fold=None):
    """Connected patches (grid neighbours, heights within a step) of the samples ``rows``;
    ``fold`` (np.minimum or np.maximum) folds ``values`` of each patch's samples into its
    value."""
    rows = np.asarray(rows, dtype=np.int64)
    if not len(rows):
        return []
    s = reach.floor
    step = max(reach.avatar.step_height, 0.05)
    member = np.full(len(s), -1, dtype=np.int64)
    member[rows] = np.arange(len(rows))
    a, b = [], []
    for first, count in s.table.beside(s.i[rows], s.j[rows], FORWARD):
        cand = np.repeat(first, count) + ranks(count)
        owner = np.repeat(np.arange(len(rows)), count)
        ok = (member[cand] >= 0) & (np.abs(s.z[cand] - s.z[rows[owner]]) <= step)
        a.append(owner[ok])
        b.append(member[cand[ok]])
    label = _components(len(rows), np.concatenate(a), np.concatenate(b))
    found = _regions(reach.cells, label, s.i[rows], s.j[rows],
                     np.column_stack([s.x[rows], s.y[rows], s.z[rows]]), s.facet[rows],
                     reach.spacing, None if fold is None else (values[rows], fold))
    found.sort(key=lambda r: (r.level, -r.area))
    return found


def _merged(reach, rows):
    s = reach.floor
    return _regions(reach.cells, np.zeros(len(rows), dtype=np.int64), s.i[rows], s.j[rows],
                    np.column_stack([s.x[rows], s.y[rows], s.z[rows]]), s.facet[rows],
                    reach.spacing)[0]


def _regions(cells, label, i, j, xyz, facet, spacing, folded=None):
    """A Region per distinct ``label`` (in its order) of the points (i, j) at ``xyz`` on
    ``facet``, all at once: ``folded`` (values, np.minimum or np.maximum) gives each its
    value, and the scene faces of its facets are its faces."""
    if not len(label):
        return []
    order = np.argsort(label, kind="stable")
    label, i, j, xyz, facet = label[order], i[order], j[order], xyz[order], facet[order]
    starts = _run_starts(label)
    count = np.diff(np.append(starts, len(label)))
    level = np.minimum.reduceat(xyz[:, 2], starts).tolist()
    centroid = (np.add.reduceat(xyz, starts, axis=0) / count[:, None]).tolist()
    value = [math.nan] * len(starts) if folded is None else \
        folded[1].reduceat(folded[0][order], starts).tolist()
    # each region's faces: the scene faces of its facets, ascending
    pieces = cells.pieces
    which = np.repeat(np.arange(len(starts)), count)
    keys = np.unique(which * (cells.scene.face_count + 1) + pieces.face[pieces.face_start[facet]])
    owner, faces = np.divmod(keys, cells.scene.face_count + 1)
    cut = np.searchsorted(owner, np.arange(len(starts) + 1)).tolist()
    faces = faces.tolist()
    points = np.column_stack([i, j])
    ends = (starts + count).tolist()
    return [Region(level=level[k], area=int(n) * spacing ** 2, centroid=tuple(centroid[k]),
                   faces=faces[cut[k]:cut[k + 1]], value=value[k], points=points[a:b],
                   positions=xyz[a:b])
            for k, (a, b, n) in enumerate(zip(starts.tolist(), ends, count.tolist()))]


# ----- maps ----------------------------------------------------------------------------------
COLOURS = {"floor": (215, 215, 210), "reached": (120, 190, 120), "unreachable": (215, 60, 50),
           "roofs": (150, 150, 150), "low_headroom": (240, 160, 30),
           "high_risers": (40, 90, 220), "steep_ramps": (150, 60, 190)}
BACKGROUND = (255, 255, 255)


def report_maps(report, cells, pixels=4):
    """One map per storey (lowest first): floor grey, reached green, then the findings in
    their colours, ``pixels`` per grid sample, with the legend, axes, scale bar and north
    arrow of ``picture.compose_map``."""

    reach = report.reach
    s = reach.floor
    if not len(s):
        return []
    i0, j0 = int(s.i.min()) - 1, int(s.j.min()) - 1
    width, height = int(s.i.max()) - i0 + 2, int(s.j.max()) - j0 + 2
    # sample (i, j) sits at the centre of its pixels
    corner = (reach.origin[0] + (i0 - 0.5) * reach.spacing,
              reach.origin[1] + (j0 - 0.5) * reach.spacing)
    legend = [("floor, not reached" if kind == "floor" else kind.replace("_", " "), colour)
              for kind, colour in COLOURS.items()]
    levels = storey_levels(cells)
    images = []
    for k, ((lo, hi), level) in enumerate(zip(storeys(cells, levels), levels), 1):
        image = np.full((height, width, 3), BACKGROUND, dtype=np.uint8)
        here = (s.z >= lo) & (s.z < hi)
        rows, cols = height - 1 - (s.j[here] - j0), s.i[here] - i0
        image[rows, cols] = np.where(reach.reached_mask[here][:, None],
                                     COLOURS["reached"], COLOURS["floor"])
        for kind, region in report.findings():
            if lo <= region.level < hi and len(region.points):
                i, j = region.points.T
                image[height - 1 - (j - j0), i - i0] = COLOURS[kind]
        raster = np.repeat(np.repeat(image, pixels, axis=0), pixels, axis=1)
        panel = Panel(f"Storey {k}", level, raster, corner, reach.spacing / pixels)
        images.append(compose_map([panel], legend))
    return images
