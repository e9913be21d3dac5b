"""The architect's checks: what a body can reach from a start, and what stands in its way.

``reachable`` searches the floor by the walking rules themselves: states are points of a
grid aligned on the start (``spacing`` apart) together with the face the body stands on
there, and a state leads to its eight neighbours when the walker, moved straight there by
RULES.md (walls, railings, the body band, the radius, steps, drops), arrives. A query point
is reachable when a reached state near it can walk straight to it, onto the same face. So
every answer is a walk by the rules; a passage narrower than ``spacing`` beyond what the
body needs, at an angle no grid line follows, can be missed.

``check`` adds what is not reached, where the free height is under a building code's
headroom, the rises met on the way that exceed a code's riser, and (for a wheelchair-like
avatar) ramps steeper than 1:12.
"""

import math
from collections import deque
from dataclasses import dataclass, field

import numpy as np

from .scene import PRESETS, Avatar
from .walker import Walker

SPACING = 0.2            # scene units between grid points of the search
MAX_STATES = 2_000_000   # a search bigger than this asks for a coarser spacing
MIN_REGION = 4           # samples: smaller unreached patches are noise along walls
WHEELCHAIR_GRADIENT = 1 / 12
WHEELCHAIR_SLOPE = PRESETS["wheelchair"]["max_slope"]   # avatars this strict get ramp findings
OFFSET = (0.381966, 0.618034)   # of the spacing: where the grid sits off the start
NEIGHBOURS = ((1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1))


@dataclass
class Region:
    """A connected patch of floor samples on one storey."""

    level: float                 # the lowest floor height in it
    area: float                  # square scene units
    centroid: tuple              # (x, y, z)
    faces: list                  # scene face indices
    value: float = math.nan      # least headroom, largest rise, steepest gradient ...
    points: list = field(default_factory=list, repr=False)   # its grid points (i, j)

    def to_dict(self):
        return {"level": self.level, "area": self.area, "centroid": list(self.centroid),
                "faces": self.faces, "value": None if math.isnan(self.value) else self.value}


class Reach:
    """What ``reachable`` found: ``contains``, ``area``, ``faces``, ``regions``."""

    def __init__(self, cells, avatar, start, spacing, states, rises):
        self.cells, self.avatar, self.start, self.spacing = cells, avatar, start, spacing
        # grid points sit off the start by odd fractions of the spacing, so that they do
        # not fall, row after row, exactly a radius from walls on round coordinates
        self.origin = (start[0] + OFFSET[0] * spacing, start[1] + OFFSET[1] * spacing)
        self._states = states          # (i, j, face) -> walker snapshot there
        self.rises = rises             # [(x, y, z_from, z_to)] of each step taken up
        self._walker = Walker(cells, avatar)
        self._near = None          # (i, j) -> faces reached there, made on first query

    def point(self, i, j):
        return self.origin[0] + i * self.spacing, self.origin[1] + j * self.spacing

    def index(self, x, y):
        """The grid point nearest (x, y)."""
        return (round((x - self.origin[0]) / self.spacing),
                round((y - self.origin[1]) / self.spacing))

    @property
    def area(self):
        """Square scene units of reachable walkable floor (one sample per grid square)."""
        return len(self._states) * self.spacing ** 2

    @property
    def faces(self):
        return sorted({face for _, _, face in self._states})

    def samples(self):
        """(i, j, face, z) of every reached state."""
        return [(i, j, face, snap[2]) for (i, j, face), snap in self._states.items()]

    @property
    def regions(self):
        return regions_of(self.cells, self, [(i, j, f, z) for i, j, f, z in self.samples()])

    def reached(self, i, j, face):
        return (i, j, face) in self._states

    def contains(self, x, y, z):
        """Is (x, y), on the walkable face nearest below z + step_height, reachable?"""
        walker = self._walker
        placed = walker.place(x, y, z)
        if placed.face < 0 or placed.event == "teleported":
            return False
        face = placed.face
        if self._near is None:
            self._near = {}
            for i, j, f in self._states:
                self._near.setdefault((i, j), []).append(f)
        fi = (x - self.origin[0]) / self.spacing
        fj = (y - self.origin[1]) / self.spacing
        near = [(math.hypot(i - fi, j - fj), i, j, f)
                for i in range(math.floor(fi) - 1, math.floor(fi) + 3)
                for j in range(math.floor(fj) - 1, math.floor(fj) + 3)
                for f in self._near.get((i, j), ())]
        for _, i, j, f in sorted(near):
            walker.restore(self._states[(i, j, f)])
            step = walker.move(x, y, slide=False)
            if step.event != "blocked" and step.face == face and \
                    math.hypot(step.x - x, step.y - y) < 1e-6:
                return True
        return False


class Cancelled(Exception):
    """Raised by a ``progress`` callback to end a build or a check early."""


def reachable(cells, start, avatar=None, spacing=SPACING, progress=None):
    """Everything a body can walk to from ``start`` (x, y, z) by RULES.md (see module).

    ``progress``, if given, is called now and then with an estimate of the fraction done;
    an exception it raises (``Cancelled``) ends the search."""
    avatar = avatar or cells.avatar
    if not spacing > 0:
        raise ValueError(f"reachable: spacing must be positive, got {spacing}")
    start = tuple(float(v) for v in start)
    walker = Walker(cells, avatar)
    first = walker.place(*start)
    states, rises = {}, []
    reach = Reach(cells, avatar, start, spacing, states, rises)
    if first.face >= 0:
        states[(*reach.index(first.x, first.y), first.face)] = walker.snapshot()
    queue = deque(states)
    floor_estimate = max(1.0, _walkable_area(cells) / spacing ** 2)
    while queue:
        if progress is not None and len(states) % 256 == 0:
            progress(min(0.99, len(states) / floor_estimate))
        key = queue.popleft()
        i, j, face = key
        snap = states[key]
        for di, dj in NEIGHBOURS:
            if (i + di, j + dj, face) in states:
                continue    # reached on this same floor already: nothing new that way
            walker.restore(snap)
            # sliding along what stops it finds door gaps a straight move to a grid point
            # misses; wherever the body ends, it stood there by the rules
            step = walker.move(*reach.point(i + di, j + dj), slide=True)
            if step.face < 0:
                continue
            reached = (*reach.index(step.x, step.y), step.face)
            if reached in states:
                continue
            rises += [(step.x, step.y, low, high) for low, high in walker.rises]
            states[reached] = walker.snapshot()
            queue.append(reached)
            if len(states) > MAX_STATES:
                raise ValueError(f"reachable: more than {MAX_STATES} floor samples; use a "
                                 f"coarser spacing than {spacing}")
    return reach


def _walkable_area(cells):
    """The projected area of the walkable faces: what a search could reach at most."""
    pieces = cells.pieces
    total = 0.0
    for i in np.flatnonzero(pieces.walkable).tolist():
        xy = pieces.xy[pieces.starts[i]:pieces.starts[i + 1]]
        x, y = xy[:, 0], xy[:, 1]
        total += abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))) / 2
    return total / cells.grid.scale ** 2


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
    floor: list = field(default_factory=list, repr=False)   # floor_samples

    KINDS = ("unreachable", "roofs", "low_headroom", "high_risers", "steep_ramps")

    def findings(self):
        """(kind, region) of every finding, in report order."""
        return [(kind, region) for kind in self.KINDS for region in getattr(self, kind)]

    def to_dict(self):
        return {"start": list(self.start), "avatar": self.avatar.to_dict(),
                "reachable_area": self.reachable_area, "headroom": self.headroom,
                "riser": self.riser,
                **{kind: [r.to_dict() for r in getattr(self, kind)] for kind in self.KINDS}}

    def lines(self):
        """The report as text, a line a finding."""
        out = [f"reachable from {_xyz(self.start)}: {self.reachable_area:.1f} square units"]
        labels = {"unreachable": "not reachable", "roofs": "roof nobody reaches",
                  "low_headroom": "headroom under "
                  f"{self.headroom:g}", "high_risers": f"rise over {self.riser:g}",
                  "steep_ramps": "ramp steeper than 1:12"}
        for kind, region in self.findings():
            value = "" if math.isnan(region.value) else f" ({_value(kind, region.value)})"
            out.append(f"{labels[kind]}: {region.area:.2f} square units at "
                       f"{_xyz(region.centroid)}, level {region.level:.2f}{value}")
        if len(out) == 1:
            out.append("no findings")
        return out


def _xyz(point):
    return "(" + ", ".join(f"{v:.2f}" for v in point) + ")"


def _value(kind, value):
    if kind == "low_headroom":
        return f"least {value:.2f}"
    if kind == "high_risers":
        return f"rise {value:.3f}"
    return f"gradient 1:{1 / value:.1f}"


def check(cells, start, avatar=None, headroom=2.0, riser=0.2, spacing=SPACING, progress=None):
    """Reachability from ``start`` and the findings an architect asks for (see module);
    ``progress`` as for ``reachable``."""
    avatar = avatar or cells.avatar
    for name, value in (("headroom", headroom), ("riser", riser)):
        if not value > 0:
            raise ValueError(f"check: {name} must be positive, got {value}")
    cells = cells.completed() if hasattr(cells, "completed") else cells
    reach = reachable(cells, start, avatar, spacing, progress)
    floor = floor_samples(cells, reach, avatar)
    report = Report(tuple(reach.start), avatar, reach.area, headroom=headroom, riser=riser,
                    reach=reach, floor=floor)
    standing = [s for s in floor if s[5] and not reach.reached(s[0], s[1], s[2])]
    report.unreachable = [r for r in regions_of(cells, reach, standing)
                          if r.area >= MIN_REGION * spacing ** 2]
    # low headroom where the body gets to: reached floor, and floor within its radius and
    # a grid step of it (under a beam or a stair soffit the body itself cannot go)
    near = _around(reach, math.ceil(avatar.radius / spacing) + 1)
    # a head strikes what is lower than the headroom but higher than half the body (lower
    # down it is furniture, a step, or the underside of a solid: no headroom question)
    low = [s for s in floor if avatar.clearance / 2 <= s[4] < headroom and
           near(s[0], s[1], s[3])]
    report.low_headroom = regions_of(cells, reach, low, value=min)
    high = [(*reach.index(x, y), -1, z0, z1 - z0) for x, y, z0, z1 in reach.rises
            if z1 - z0 > riser]
    report.high_risers = regions_of(cells, reach, high, value=max)
    if avatar.max_slope <= WHEELCHAIR_SLOPE:
        report.steep_ramps = _steep_ramps(cells, reach)
    return report


def floor_samples(cells, reach, avatar):
    """(i, j, face, z, free height, standable) of every grid point on every face walkable
    for ``avatar``: the grid of ``reach``, over the whole scene."""
    samples = []
    walker = Walker(cells, avatar)
    for cell, faces, i, j, x, y, heights in _grid_sweep(cells, reach):
        for k, (z, p) in enumerate(heights):
            if p.nz < avatar.min_walkable_nz:
                continue
            above = [h for h, _ in heights[k + 1:] if h > z + 1e-6]
            free = min(above) - z if above else math.inf
            # a point the body cannot stand on at all is no finding of 'not reachable'
            fits = free >= avatar.clearance and walker.stand(cell, faces, p, x, y).fits()
            samples.append((i, j, p.face, z, free, fits))
    return samples


def _grid_sweep(cells, reach):
    """(cell, its flat pieces, i, j, x, y, [(height, piece)] ascending) for every grid
    point of ``reach``'s grid inside a cell with pieces over it."""
    spacing, (x0, y0) = reach.spacing, reach.origin
    grid = cells.grid
    for cell, faces in enumerate(cells.cell_faces()):
        if not faces:
            continue
        flat = [cells.piece(p) for p in faces]
        for i, j in _grid_points_in(cells.record(cell), grid, x0, y0, spacing).tolist():
            x, y = x0 + i * spacing, y0 + j * spacing
            gx, gy = grid.to_grid(x, y)
            yield cell, faces, i, j, x, y, sorted(((p.height(gx, gy), p) for p in flat),
                                                  key=lambda hp: (hp[0], hp[1].index))


def _grid_points_in(rec, grid, x0, y0, spacing):
    """(i, j) of the grid points strictly inside a cell."""
    xs, ys = grid.to_world(np.array(rec.xs), np.array(rec.ys))
    i0, i1 = math.ceil((xs.min() - x0) / spacing), math.floor((xs.max() - x0) / spacing)
    j0, j1 = math.ceil((ys.min() - y0) / spacing), math.floor((ys.max() - y0) / spacing)
    if i1 < i0 or j1 < j0:
        return np.zeros((0, 2), dtype=np.int64)
    ii, jj = np.meshgrid(np.arange(i0, i1 + 1), np.arange(j0, j1 + 1), indexing="ij")
    ii, jj = ii.ravel(), jj.ravel()
    px, py = x0 + ii * spacing, y0 + jj * spacing
    inside = np.ones(len(ii), dtype=bool)
    n = len(xs)
    for k in range(n):
        ax, ay, bx, by = xs[k], ys[k], xs[(k + 1) % n], ys[(k + 1) % n]
        inside &= (bx - ax) * (py - ay) - (by - ay) * (px - ax) > 0     # CCW: left of each
    return np.column_stack([ii[inside], jj[inside]])


def regions_of(cells, reach, samples, value=None):
    """Connected patches (grid neighbours, heights within a step) of (i, j, face, z, ...)
    samples; ``value`` folds each sample's fifth field into the region's."""
    spacing = reach.spacing
    step = max(reach.avatar.step_height, 0.05)
    by_point = {}
    for s in samples:
        by_point.setdefault((s[0], s[1]), []).append(s)
    seen, found = set(), []
    for s in samples:
        if id(s) in seen:
            continue
        patch, queue = [], [s]
        seen.add(id(s))
        while queue:
            a = queue.pop()
            patch.append(a)
            for di, dj in NEIGHBOURS:
                for b in by_point.get((a[0] + di, a[1] + dj), ()):
                    if id(b) not in seen and abs(b[3] - a[3]) <= step:
                        seen.add(id(b))
                        queue.append(b)
        found.append(patch)
    out = []
    for patch in found:
        xs = [reach.origin[0] + s[0] * spacing for s in patch]
        ys = [reach.origin[1] + s[1] * spacing for s in patch]
        zs = [s[3] for s in patch]
        out.append(Region(level=min(zs), area=len(patch) * spacing ** 2,
                          centroid=(sum(xs) / len(xs), sum(ys) / len(ys), sum(zs) / len(zs)),
                          faces=sorted({s[2] for s in patch if s[2] >= 0}),
                          value=value(s[4] for s in patch) if value else math.nan,
                          points=[(s[0], s[1]) for s in patch]))
    out.sort(key=lambda r: (r.level, -r.area))
    return out


def _around(reach, steps):
    """A test of floor samples (i, j, z): within ``steps`` grid points (in each axis) of a
    reached sample, at most a step above or below it."""
    offsets = [(di, dj) for di in range(-steps, steps + 1) for dj in range(-steps, steps + 1)]
    heights = {}
    for i, j, _, z in reach.samples():
        for di, dj in offsets:
            heights.setdefault((i + di, j + dj), []).append(z)
    step = reach.avatar.step_height + 1e-6

    def near(i, j, z):
        return any(abs(z - h) <= step for h in heights.get((i, j), ()))
    return near


def _steep_ramps(cells, reach):
    """Faces walkable at the default 45 degrees, steeper than 1:12, that reached floor
    meets (the whole face is the finding)."""
    default = Avatar()
    near = _around(reach, math.ceil(reach.avatar.radius / reach.spacing) + 1)
    ramps, met = {}, set()
    for _, _, i, j, _, _, heights in _grid_sweep(cells, reach):
        for z, piece in heights:
            gradient = math.hypot(piece.gx, piece.gy) * cells.grid.scale
            if piece.nz >= default.min_walkable_nz and gradient > WHEELCHAIR_GRADIENT + 1e-9:
                ramps.setdefault(piece.face, []).append((i, j, piece.face, z, gradient))
                if near(i, j, z):
                    met.add(piece.face)
    return [r for face in sorted(met) for r in regions_of(cells, reach, ramps[face], value=max)]


# ----- maps ----------------------------------------------------------------------------------
COLOURS = {"floor": (215, 215, 210), "reached": (120, 190, 120), "unreachable": (215, 60, 50),
           "roofs": (150, 150, 150),
           "low_headroom": (240, 160, 30), "high_risers": (40, 90, 220),
           "steep_ramps": (150, 60, 190)}
BACKGROUND = (255, 255, 255)


def report_maps(report, cells, pixels=4):
    """One map per storey (lowest first): floor grey, reached green, then the findings in
    their colours, ``pixels`` per grid sample, with the legend, axes, scale bar and north
    arrow of ``picture.compose_map``."""
    from .picture import Panel, compose_map, storey_levels, storeys

    reach = report.reach
    floor = report.floor
    if not floor:
        return []
    i0 = min(s[0] for s in floor) - 1
    j0 = min(s[1] for s in floor) - 1
    width = max(s[0] for s in floor) - i0 + 2
    height = max(s[1] for s in floor) - j0 + 2
    # sample (i, j) sits at the centre of its pixels
    corner = (reach.origin[0] + (i0 - 0.5) * reach.spacing,
              reach.origin[1] + (j0 - 0.5) * reach.spacing)
    legend = [("floor, not reached" if kind == "floor" else kind.replace("_", " "), colour)
              for kind, colour in COLOURS.items()]
    levels = storey_levels(cells)
    images = []
    for k, ((lo, hi), level) in enumerate(zip(storeys(cells, levels), levels), 1):
        image = np.full((height, width, 3), BACKGROUND, dtype=np.uint8)
        for i, j, face, z, _, _ in floor:
            if lo <= z < hi:
                image[height - 1 - (j - j0), i - i0] = \
                    COLOURS["reached"] if reach.reached(i, j, face) else COLOURS["floor"]
        for kind, region in report.findings():
            if lo <= region.level < hi:
                for i, j in region.points:
                    image[height - 1 - (j - j0), i - i0] = COLOURS[kind]
        raster = np.repeat(np.repeat(image, pixels, axis=0), pixels, axis=1)
        panel = Panel(f"Storey {k}", level, raster, corner, reach.spacing / pixels)
        images.append(compose_map([panel], legend))
    return images
