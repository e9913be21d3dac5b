"""The walker: §3.3's traversal with the rules of docs/RULES.md.

Two ways of moving, by the avatar's radius:

- radius 0, the paper's point: inside one cell every height along a straight move is a
  linear function of the move's parameter (per facet of a patch), so the body band
  (rule 3), crouching (rule 7) and a face rising through the floor are found exactly by
  solving for t; at a cell edge the walkable pieces toggle (exclusive-or), and where the
  move crosses the outline of a loose piece or the segment of a vertical one (which the
  cells leave out: pieces.py) the point lands, and meets walls, as at a cell edge;
- radius > 0, the body: a capsule standing on the disk of its foot (rules 4 and 5). The
  move is looked at in samples a quarter of the radius apart; at each the facets near the
  body come from the NearIndex, and rules 3, 4 and 7 are one free-height minimum
  (navcell.rules). Between two samples the move also looks where the foot may be over a
  gap or over another floor, where the way comes within the radius of something out of
  the radius of both samples, and toward a jump of rule 4's b_r. A stop between two
  samples is pinned where the body's circle first touches what stopped it, or by
  bisection.

A body already touching something is not held by it (rule 6): what it is inside at the
start of a move stops it only where the move brings its part in the band nearer. A *safe
disk* (a region round a point where nothing near can matter) lets most frames skip all of
this: the cells along the way, and a height.
"""

import math
from itertools import chain

from . import rules
from .arguments import walker_move, walker_place
from .geometry import LINE_MAX, LINE_UNITS
from .pieces import WALKABLE
from .shapes import distance_to, point_segment
from .traverse import MAX_CROSSINGS, UNRESOLVED, contains, crossing, exit_of

EPS_H = 1e-9          # height noise: a face must rise more than this to take over the floor
EQUAL_H = 0.001       # RULES.md: heights within this are equal (no step, no fall)
# how close a stop is pinned down (world units): RULES.md asks 0.01 of a stop's position
# and 0.001 of its height, so a third of the one, or where the floor slopes the length
# over which it rises half the other; a millimetre at the least, and for a body that may
# crouch (its eye follows the ceiling's slope)
REFINE = 3e-3
REFINE_RISE = 5e-4
REFINE_LEAST = 1e-3
SLIVER_FLOOR = 1e-3   # world units: a floor the foot is over for less of a move than
                      # this, between two others, is passed over (a slab's underside whose
                      # edge is a few micrometres past its top's: a fall off the slab's side
                      # drops to the ground, not inside the slab)
BACKOFF = 1e-6        # world units: a stopped body stands this far short of the stop
SNAPPED = 2.0         # grid units: and at least this far (two snappings' worth)
# world units: what holds a body must come this much nearer to stop it (rule 6); its part
# in the band is found to a tenth of this (rules.BAND_NUDGE)
NEARER = 1e-6
RIM = 1e-4            # world units: a face this little over the head's rim is under it for
                      # rule 6 (the rounded head cuts it only within 1e-8 of the radius)
PROBE = 4e-3          # world units: how far into a look's way rule 6 looks again
# a jump of b_r is narrowed down this many times finer than a stop: what stops the body
# on one side of it may do so only for a millimetre before it (the foot leaving a plank
# a millimetre after a rail comes within the radius)
JUMP_REFINE = 8
JUMP_INWARD = 1e-6    # radii: the disk b_r is bounded from below over, short of the radius
CROUCH_REFINE = 256   # times finer a crouched stop is narrowed, at most, for its eye
BLOCKER_ROUNDS = 4    # narrowings of a stop by what stopped the body alone, before all
CHAIN = 16            # floors of a chain under the foot climbed at once, at most
# grid units: the longest span along a move between two outlines a grid unit apart (two
# snappings' worth) that is taken for an outline, a degree off the line of both
SLIVER = 64
SAMPLE = 0.25         # radii between the samples of a body's move
SAFE_REACH = 2.0      # units (LEAST_UNIT): the most a safe disk may span
CLEAR_REACH = 0.5     # world units: the most the point's clear disk may span
CLEAR_MOVES = 8       # moves: how far round the point a clear disk is looked for
NEAR_CACHE = 4096     # squares of near facets a walker keeps
DISTANCES = 4096      # rule 6's distances a walker keeps
NEAR_REACH = (0.125, 0.5, SAFE_REACH)   # units beyond the radius each near list covers
NEAR_SQUARE = (0.5, 1.0, 2.0)           # units: the squares near lists are kept for
# world units: near lists and safe disks are sized in units of the radius, this at least.
# A thin body looks a quarter radius apart all the same (its disks must overlap), but a
# list per square a fraction of a millimetre across would be dozens a frame (a list for
# a wider square holds what a narrower one would, and a few facets more), and a safe disk
# a few millimetres across would hold no frame's move: every one would take the looks
LEAST_UNIT = 0.05
NEAR_SLICE = 1.0      # world units: the height slices of the floor near lists are kept for
MAX_SLIDES = 4
SAME_LEG = 1e-6       # of a leg's length: a slide this near it from its start is that leg
FREE, OTHER = "free", "other"   # what _narrow found at its last free time
EXIT = "exit"         # _walls_at: the edge a cell is left by
# facets a wider near list would meet, other than floors (and all): the safe disk is not
# widened (a floor scanned or triangulated is many facets, each cheap to look at)
CROWDED = 64
CROWDED_FLOORS = 256


class Stop:
    """Why a move was blocked: ``rule`` is 'wall' (something in the body's way), 'step' (a
    rise higher than the step height; ``height`` is the rise), 'headroom' (something
    over the head; ``height`` is the free height there), 'drop' (a fall longer than
    max_drop) or 'edge' (the model's edge)."""

    __slots__ = ("rule", "height")

    def __init__(self, rule, height=None):
        self.rule, self.height = rule, height

    def __repr__(self):
        return f"Stop({self.rule!r}, {self.height!r})"


class Step:
    """The result of ``Walker.place`` or ``Walker.move`` (API.md); ``stop`` says why a
    blocked move stopped (None when it was not blocked). ``face`` and ``blocked_by`` are
    scene face indices, looked up when first read."""

    __slots__ = ("x", "y", "z", "event", "cells_crossed", "eye", "stop", "_cells", "_floor",
                 "_blocker", "_gx", "_gy", "_face", "_blocked_by")

    def __init__(self, x, y, z, event, cells_crossed, eye, stop, cells, floor, blocker,
                 gx, gy):
        self.x, self.y, self.z = x, y, z
        self.event = event
        self.cells_crossed = cells_crossed
        self.eye = eye
        self.stop = stop
        self._cells, self._floor, self._blocker, self._gx, self._gy = cells, floor, blocker, \
            gx, gy
        self._face = self._blocked_by = None

    @property
    def face(self):
        """The face followed at the end, -1 when outside."""
        if self._face is None:
            self._face = -1 if self._floor is None else \
                self._cells.face_at(self._floor.index, self._gx, self._gy)
        return self._face

    @property
    def blocked_by(self):
        """The face that stopped the move, -1 for the model's edge or a drop, None if the
        move was not blocked."""
        if self.event != "blocked":
            return None
        if self._blocked_by is None:
            blocker = self._blocker
            self._blocked_by = -1 if blocker is None else blocker.face if blocker.one_face \
                else self._cells.face_at(blocker.index, self._gx, self._gy)
        return self._blocked_by

    def __repr__(self):
        return (f"Step(x={self.x:.4f}, y={self.y:.4f}, z={self.z:.4f}, face={self.face}, "
                f"event={self.event!r}, blocked_by={self.blocked_by}, "
                f"cells_crossed={self.cells_crossed}, eye={self.eye:.3f})")


class _Stop(Exception):
    """Internal: the move stops at parameter t, by ``facet`` (None: the edge or a drop),
    with (nx, ny) pointing away from it, for ``why`` (a Stop); ``kept``: for a facet the
    body was inside from its start (rule 6), the distance it may not come nearer than."""

    def __init__(self, t, facet, nx, ny, why, kept=None):
        self.t, self.facet, self.nx, self.ny, self.why = t, facet, nx, ny, why
        self.kept = kept
        self.before = None      # the point path's cell state before the edge it stopped at


class _Run:
    """What one move has met so far: events, cells crossed, rises."""

    __slots__ = ("flags", "crossed")

    def __init__(self):
        self.flags = set()
        self.crossed = 0


class _Sample:
    """The body's state at a point (body mode): the floor and its height there, the free
    height over the body, the _Stop if it may not be there, the facets still holding it
    (rule 6), and whether it got there by teleporting; ``first``, where the rules were
    looked at again from a new floor, the sample from the old one or what it is looked at
    with (see Walker._first_look); ``base_r``, rule 4's
    b_r there (None where the rules were not looked at); ``over``, whether the axis is
    over its floor (not only the foot), and ``outline`` the floor's outline segments near
    (both None where not looked at)."""

    __slots__ = ("z", "floor", "free", "stop", "held", "teleported", "first", "settled",
                 "base_r", "over", "outline")

    def __init__(self, z, floor, free, stop, held, teleported=False):
        self.z, self.floor, self.free, self.stop, self.held = z, floor, free, stop, held
        self.teleported = teleported
        self.first = None
        self.base_r = self.over = self.outline = None
        # what a body standing there would find as its start sample: looked at
        # everything from its own height, nothing inside its radius (_body_sample)
        self.settled = False


class Walker:
    """Follows the floor through a cell structure by the rules of RULES.md."""

    def __init__(self, cells, avatar=None):
        self.cells = cells
        self.avatar = avatar = avatar or cells.avatar
        if avatar.min_walkable_nz < cells.avatar.min_walkable_nz - 1e-12:
            raise ValueError(
                f"Walker: the structure was built for slopes up to "
                f"{cells.avatar.max_slope} degrees; an avatar walking {avatar.max_slope} "
                f"degrees needs a structure built for it")
        self._step = avatar.step_height
        self._knee = avatar.knee
        self._clear = avatar.clearance
        self._crouch = avatar.crouch_clearance is not None
        self._block = avatar.crouch_clearance if self._crouch else avatar.clearance
        self._drop = avatar.max_drop
        self._leave = avatar.leave_model
        self._min_nz = avatar.min_walkable_nz
        # how far the band over the widest safe disk may tilt on the steepest floor
        steepest = math.sqrt(max(1.0 - self._min_nz ** 2, 0.0)) / max(self._min_nz, 1e-9)
        self._steepest = steepest
        self._tilt = steepest * (avatar.radius + SAFE_REACH * max(avatar.radius, LEAST_UNIT))
        self._use_grid(cells.grid)
        self._gx = self._gy = 0.0
        self._z = 0.0
        self._eye = avatar.eye_height
        self._cell = -1
        self._faces = frozenset()
        self._objects = ()
        self._floor = None
        # (cell, floor piece, x, y, radius, its facets near): where nothing near matters
        self._safe = None
        self._held = None        # (where, the body's sample there: see _start_sample_from)
        self._held_faces = {}     # the point's held facets: the face it started over
        self._base_r = None      # (where, rule 4's b_r there), from the sample it stands at
        self._stood = None       # (where, the sample there), for its over and outline too
        # where the last move ended where it began, blocked; whether its first leg did
        self._stuck, self._pressed = None, False
        self._probed = None      # (where, its bands): the last probe of rule 6 (_nearer)
        self._distances = {}     # _band_distance, by facet, point and band (see there)
        self._leg = None         # (x, y, dx, dy) of the body's straight leg under way
        self._first_leg = None   # (x, y, dx, dy, cells, z, floor) of a move's first leg
        self._crouched_between = False  # a free look on the way was crouched
        self._receding = {}      # held key: whether it recedes all the leg (_recedes)
        self._convex = {}        # facet or face key: whether its outline is convex
        self._calm = {}
        self._clear_disk = None  # (cell, floor piece, x, y, radius): see _point_clear
        self._near_cache = {}
        self._facts = {}         # near key: its _near_facts
        self._lists_made = 0     # near lists this move had to make (see _remember_safe)
        self._placed = False
        # placed, the feet are at the height under the axis (RULES.md's place); the foot
        # may reach another floor there, which the body stands on as soon as it moves
        self._from_place = False
        self._version = cells.version
        cells.facet_table()      # made now rather than in the first move that needs them
        if avatar.radius > 0:
            cells.index()
        cells.collect_garbage()
        self.rises = []          # (from, to) of each step up the last move took

    def _follow_edits(self):
        """After an edit of the scene, its cells, pieces and grid are new (an edit that
        reaches out of the old grid, or any edit of an incremental structure, makes a new
        grid): take its grid, and forget what was kept by facet."""
        if self._version == self.cells.version:
            return
        self._use_grid(self.cells.grid)
        self._near_cache.clear()
        self._facts.clear()
        self._convex.clear()
        self._version = self.cells.version

    def _use_grid(self, grid):
        self._grid = grid
        self._scale = grid.scale
        self._radius = self.avatar.radius * grid.scale
        self._unit = max(self.avatar.radius, LEAST_UNIT) * grid.scale
        # the foot's disk is closed, and snapping moves an outline by up to half a unit:
        # it reaches what comes within a unit of its rim
        self._foot = min(self.avatar.radius, 0.05) * grid.scale + 1.0
        self._line_tolerance = min(LINE_UNITS, LINE_MAX * grid.scale)

    # ----- public API -------------------------------------------------------------------
    @property
    def cell(self):
        """The cell the walker stands in (-1 before it is placed)."""
        return self._cell

    @property
    def outside(self):
        """True when the walker follows no face (placed over none, or walked off the
        model with ``leave_model``)."""
        return self._floor is None

    @property
    def floor(self):
        """The facet record the walker stands on (None outside)."""
        return self._floor

    @property
    def position(self):
        x, y = self._grid.to_world(self._gx, self._gy)
        return (x, y, self._z)

    @property
    def eye(self):
        """The eye's height above the feet now (lower when crouched: rule 7)."""
        return self._eye

    def place(self, x, y, z=None):
        """Stand on the highest walkable face at (x, y) within a step of ``z`` (RULES.md)."""
        self._follow_edits()
        walker_place(self._grid, x, y, z)
        gx, gy = self._grid.to_grid(float(x), float(y))
        cell, faces = self.cells.faces_at(gx, gy)
        self._calm.clear()
        self._clear_disk = None
        self._safe = None
        self._set_cell(cell, faces)
        self._gx, self._gy = gx, gy
        floors = [(f.height(gx, gy), f) for f in self._facets_over(gx, gy)
                  if self._is_floor(f)]
        event = "moved"
        below = floors if z is None else [hf for hf in floors if hf[0] <= float(z) +
                                          self._step]
        if below:
            self._z, self._floor = max(below, key=lambda hf: hf[0])
        elif floors:
            self._z, self._floor = min(floors, key=lambda hf: hf[0])
            event = "teleported"
        else:
            self._floor = None
            self._z = 0.0 if z is None else float(z)
            event = "outside"
        self._placed = True
        self._from_place = True
        self._pressed = False   # the last move's, from where it ended: not this place's
        self._eye = self._eye_here()
        return self._result(event, None, 0)

    def snapshot(self):
        """The walker's whole state, for ``restore``: a search can try several moves from
        one place without placing the walker again."""
        return (self._gx, self._gy, self._z, self._cell, self._faces, self._objects,
                self._floor, self._eye, self._from_place, self._pressed)

    def restore(self, state):
        (self._gx, self._gy, self._z, self._cell, self._faces, self._objects, self._floor,
         self._eye, self._from_place, self._pressed) = state
        self._safe = None

    def move(self, x, y, slide=True):
        """Walk straight toward (x, y); see RULES.md for where it stops and why."""
        walker_move(self._grid, x, y, slide)
        if not self._placed:
            raise RuntimeError("Walker.move: place the walker first (Walker.place)")
        if self._version != self.cells.version:
            # the scene was edited: its cells and pieces are new; stand where we were
            # (the position in the old grid)
            self.place(*self.position)
        tx, ty = self._grid.to_grid(float(x), float(y))
        if self._floor is None and not self._leave:
            return self._result("blocked", None, 0, Stop("edge"))   # rule 1: no floor
        if self.rises:
            self.rises = []
        self._lists_made = 0
        self._crouched_between = False
        pressed, self._pressed = self._pressed or self._stuck == self._standing(), False
        fast = self._fast_move(tx, ty)
        if fast is not None:
            return fast
        run = _Run()
        leg = (self._gx, self._gy, tx, ty)
        # crouched where it stands (rule 7), the body is crouched on the first stretch of
        # any move from there, before the next look
        crouched = self._eye < self.avatar.eye_height
        start = (self._gx, self._gy)
        self._first_leg = None
        stop = self._advance(tx, ty, run, pressed)
        first = stop
        self._pressed = self._nowhere(stop, start)
        # a slide that went nowhere: the next slide from there most often goes nowhere
        # either (the first, along a wall the leg went into, most often gets somewhere)
        nowhere = False
        slides = 0
        # the stops of this move, as (normal, which side of it the body pushed into): a
        # slide keeps out of all of them, so that between two nearly parallel obstacles
        # (a wall along a ledge) the body slides along both rather than zigzag
        pressed = []
        # slides already tried from where the body stands: in a corner the body would be
        # sent back and forth between its walls, stopped where it is each time
        tried = set()
        while stop is not None and slide and slides < MAX_SLIDES:
            if stop.nx == 0 and stop.ny == 0:
                break
            pressed.append((stop.nx, stop.ny,
                            (leg[2] - leg[0]) * stop.nx + (leg[3] - leg[1]) * stop.ny))
            along = _slide(tx - self._gx, ty - self._gy, pressed)
            if along is None:
                break
            sx, sy = along
            if sx * sx + sy * sy < 1e-12 * self._scale * self._scale:
                break
            attempt = (self._gx, self._gy, stop.facet, stop.nx, stop.ny,
                       sx * stop.ny - sy * stop.nx > 0)
            if attempt in tried or nowhere and _same_way(leg, sx, sy):
                break   # tried from here, or the slide that went nowhere once more
            tried.add(attempt)
            tx, ty = self._gx + sx, self._gy + sy
            leg = (self._gx, self._gy, tx, ty)
            stop = self._advance(tx, ty, run, nowhere or self._stuck == self._standing())
            nowhere = self._nowhere(stop, leg[:2])
            slides += 1
        if first is not None:
            if (self._gx, self._gy) == start:
                self._stuck = self._standing()
            return self._result("blocked", first.facet, run.crossed, first.why)
        if self._crouched_between or crouched and (self._gx, self._gy) != start and \
                "crouched" not in run.flags and self._crouched_past_start():
            run.flags.add("crouched")
        for event in ("crouched", "teleported", "fell", "stepped"):
            if event in run.flags:
                return self._result(event, None, run.crossed)
        return self._result("moved", None, run.crossed)

    def _crouched_past_start(self):
        """Whether a body crouched where a move started (rule 7) is crouched on the way,
        which a probe's distance into the move's first leg tells: it is not where the
        foot steps up at once onto another floor clear of what crouched it (placed on a
        roof's underside, the top is within a step of what the foot reaches), nor where
        what crouched it was at the rim of its radius and is out of it at once (held at
        the start by a box's edge, it walks away). The point's are looked at all
        along."""
        if self._radius == 0 or self._first_leg is None:
            return True
        px, py, dx, dy, mark, z, floor = self._first_leg
        t = min(1.0, PROBE * self._scale / math.hypot(dx, dy))
        ahead = (self._cell, self._faces, self._objects)
        look = self._look_between((px, py, dx, dy, 0.0, t, mark, z, floor), t, {}, None)
        self._cell, self._faces, self._objects = ahead
        return look is None or look.floor is None or floor is None or look.free < self._clear

    def _nowhere(self, stop, start):
        """Whether a leg from ``start`` (grid x, y) was stopped where it began: the next
        move's first leg, or the next slide after a slide, is most often stopped there too."""
        return stop is not None and (self._gx, self._gy) == start

    # ----- results and state ------------------------------------------------------------
    def _result(self, event, blocker, crossed, why=None):
        x, y = self._grid.to_world(self._gx, self._gy)
        if self._floor is None and event != "blocked":
            event = "outside"
        return Step(x, y, self._z, event, crossed, self._eye, why, self.cells, self._floor,
                    blocker, self._gx, self._gy)

    def _set_cell(self, cell, faces):
        self._cell = cell
        self._faces = faces
        piece = self.cells.piece
        self._objects = tuple(sorted((piece(p) for p in faces), key=lambda p: (p.face,
                                                                              p.index)))

    def _is_floor(self, f):
        return f.walkable and f.nz >= self._min_nz

    def _facets_over(self, gx, gy):
        """The facets over a point of the current cell: its pieces' facets there and the
        facets out of the cells it lies in."""
        return self._facets_at(gx, gy, self.cells.indexed_near(gx, gy, gx, gy))

    def _eye_here(self):
        """Rule 7: the eye lowered by the shortfall of the free height where the body
        stands (eye_height without crouching)."""
        if not self._crouch or self._floor is None:
            return self.avatar.eye_height
        if self._radius > 0:
            free = self._body_sample(self._gx, self._gy, self._z, None).free
        else:
            free = self._point_free(self._gx, self._gy, self._z)
        return self._eye_for(free)

    def _eye_for(self, free):
        shortfall = self._clear - free
        if not self._crouch or shortfall <= 0:
            return self.avatar.eye_height
        return max(self.avatar.eye_height - shortfall, self.avatar.lowest_eye)

    def _settle(self, gx, gy):
        self._gx, self._gy = gx, gy
        if self._floor is not None:
            self._z = self._floor.height(gx, gy)

    def _advance(self, tx, ty, run, pressed=False):
        """Move toward (tx, ty) in grid units; the _Stop that ended it, or None.
        ``pressed``: the body is likely stopped where it stands (see _advance_body)."""
        if self._radius > 0:
            stop = self._advance_body(tx, ty, run, pressed)
        else:
            stop = self._advance_point(tx, ty, run)
        self._keep_cell_under_feet()
        return stop

    def _keep_cell_under_feet(self):
        """The cell the walker is in holds its feet (one point-in-cell test a leg): a stop
        pinned a hair short of a cell edge that the move runs nearly along may lie past the
        edge by a rounding (on the dungeon, the point stopped by wall 9773), and the next
        leg (a slide along the wall) would start from the cell before it, without the
        pieces over this one. The feet are a hair past one of its edges: a walk from its
        centre crosses that one (a locate from outside the scene costs a frame on boxes
        100k)."""
        if self._cell < 0:
            return
        rec = self.cells.record(self._cell)
        if contains(rec, self._gx, self._gy):
            return
        cx, cy = sum(rec.xs) / len(rec.xs), sum(rec.ys) / len(rec.ys)
        if self._walk_to(cx, cy, self._gx, self._gy) is None:
            self._set_cell(*self.cells.faces_at(self._gx, self._gy))

    # ----- the fast path ----------------------------------------------------------------
    def _fast_move(self, tx, ty):
        """A move needing no rule at all: inside a calm cell and a clear disk (the point),
        or a safe disk (the body). None when the full path must decide."""
        if self._cell < 0 or self._floor is None:
            return None
        if self._radius > 0:
            return self._fast_body(tx, ty)
        rec = self.cells.record(self._cell)
        if not contains(rec, tx, ty):
            return None
        floor = self._floor
        key = (self._cell, floor.piece)
        if key not in self._calm:
            self._calm[key] = self._cell_is_calm(rec, floor)
        calm = self._calm[key]
        if calm is None or not self._point_clear(key, tx, ty, *calm):
            return None
        self._floor = self.cells.piece(floor.piece).facet_at(tx, ty)
        self._settle(tx, ty)
        return self._result("moved", None, 0)

    def _cell_is_calm(self, rec, floor):
        """Whether, over the whole cell, nothing in the cells can rise through the floor or
        reach into the body's band (or crouch it), and the floor piece is walkable
        throughout: taken conservatively, from the heights every facet reaches over the
        cell. If so, (the least floor height, the top of the band, a loose floor's
        outline) for _point_clear, else None."""
        xs, ys = rec.xs, rec.ys
        box = (min(xs), min(ys), max(xs), max(ys))
        floor_piece = self.cells.piece(floor.piece)
        floors = floor_piece.facets_meeting(box)
        if any(not self._is_floor(f) for f in floors):
            return None
        spans = [_heights_over(f, xs, ys) for f in floors]
        lo = min(h[0] for h in spans)
        band_hi = max(h[1] for h in spans) + self._clear
        for p in self._objects:
            if p is floor_piece:
                continue
            for f in p.facets_meeting(box):
                f_lo, f_hi = _heights_over(f, xs, ys)
                if f_hi > lo - EPS_H and f_lo < band_hi:
                    return None
        outline = tuple(s for f in floor_piece.facets for s in f.segments) \
            if floor_piece.loose else ()
        return lo, band_hi, outline

    def _point_clear(self, key, tx, ty, lo, band_hi, outline):
        """Whether the move to t stays in a disk round where the point stands (kept while
        it does) that meets no facet out of the cells in the heights (lo, band_hi) and
        stays on a loose floor's ``outline``: a grid unit short, since the walls' crossings
        are of their snapped footprints. The disk is looked for out to CLEAR_MOVES times
        the move, CLEAR_REACH at most: in a crowded place a small look costs little."""
        gx, gy = self._gx, self._gy
        move = math.hypot(tx - gx, ty - gy)
        clear = self._clear_disk
        if clear is not None and clear[0] == key:
            _, cx, cy, r = clear
            off = math.hypot(gx - cx, gy - cy)
            if off < r and math.hypot(tx - cx, ty - cy) < r:
                return True
            if r + off <= move:     # what was that near is still too near
                return False
        reach = min(CLEAR_REACH * self._scale, CLEAR_MOVES * move)
        xs = (gx - reach, gx + reach, gx + reach, gx - reach)
        ys = (gy - reach, gy - reach, gy + reach, gy + reach)
        r = min(reach, distance_to(outline, gx, gy))
        for f in self.cells.indexed_near(xs[0], ys[0], xs[1], ys[2]):
            if f.piece != key[1]:
                f_lo, f_hi = _heights_over(f, xs, ys)
                if f_hi > lo and f_lo < band_hi:
                    r = min(r, _box_distance(f.box, gx, gy))
        self._clear_disk = (key, gx, gy, r - 1.0)
        return move < r - 1.0

    def _fast_body(self, tx, ty):
        safe = self._safe
        if safe is None or safe[1] != self._floor.piece:
            return None
        _, piece, cx, cy, reach, ground = safe
        if (tx - cx) ** 2 + (ty - cy) ** 2 >= reach * reach:
            return None
        mark = (self._cell, self._faces, self._objects)
        crossed = self._walk_to(self._gx, self._gy, tx, ty)
        if crossed is None:
            self._cell, self._faces, self._objects = mark
            return None
        if ground is None:
            floor = self._floor
            z = min(floor.height(tx, ty) + floor.slope * self._foot, floor.zmax)
        else:
            z, floor = self._feet_on(piece, ground, tx, ty)
        self._gx, self._gy = tx, ty
        self._z, self._floor = z, floor
        return self._result("moved", None, crossed)

    def _feet_on(self, piece, ground, tx, ty):
        """Rule 5's floor at t, inside a safe disk: the highest the foot reaches of the
        facets of the floor's ``piece`` there (as _floor_at finds it, among them alone)."""
        under = next((p.facet_at(tx, ty) for p in self._objects if p.index == piece), None)
        parts = [(f, segments, f is under or (by_box and f.contains(tx, ty)))
                 for f, segments, by_box in ground]
        return rules.reach_top(parts, tx, ty, self._foot, self._z + self._step, self._floor)

    # ----- radius 0: the point ------------------------------------------------------------
    def _advance_point(self, tx, ty, run):
        """Move the point straight toward (tx, ty) in grid units; the _Stop that ended it,
        or None."""
        px, py = self._gx, self._gy
        dx, dy = tx - px, ty - py
        t = 0.0
        cells = self.cells
        length = math.hypot(dx, dy)
        backoff = BACKOFF * self._scale / length if length > 0 else 0.0
        held = self._point_held(px, py)
        self._held_faces = {f: view for f in held for view in [self._face_over(f, px, py)]
                            if view is not None}
        # the loose facets over the point (their outlines are crossed in _scan_point), the
        # walls looked at so far (each once, though found from two cells at an edge), and
        # the cell edge just crossed, where the point lands on what lies past it
        loose = _loose(self._facets_over(px, py))
        tested = set()
        entry = None
        t_before = t
        came = None     # (t, floor, z) where the point came into this cell, and the cells before
        for _ in range(MAX_CROSSINGS):
            if self._cell < 0:
                return _Stop(0.0, None, dx, dy, Stop("edge"))
            came, last_came = (t, self._floor, self._z, entry and entry[3]), came
            rec = cells.record(self._cell)
            t_exit, line = exit_of(rec, px + t * dx, py + t * dy, tx, ty)
            if line >= 0:
                t_exit = t + (1.0 - t) * t_exit
            t_end = 1.0 if line < 0 else t_exit
            try:
                loose, ahead = self._scan_point(px, py, dx, dy, t, t_end,
                                                rec.lines[line] if line >= 0 else None, held,
                                                loose, tested, entry, run)
                entry = None
                if line < 0:
                    self._settle(tx, ty)
                    self._eye = self._eye_here()
                    return None
                qx, qy = px + t_exit * dx, py + t_exit * dy
                edge, other = crossing(rec, line, qx, qy)
                a, b = rec.lines[line][0], rec.lines[line][1]
                entry = self._cross_point(edge, other, qx, qy, t_exit, a, b, ahead)
            except _Stop as stop:
                if stop.before is not None:     # stopped at the edge: in the cell before
                    self._cell, self._faces, self._objects = stop.before
                    t = t_before
                    run.crossed -= 1
                    if self._sliver_before(stop, last_came, length):
                        # its floor was a sliver the point passes over (SLIVER_FLOOR):
                        # it stands on the floor before it, at its edge
                        t, self._floor, self._z, before = last_came
                        self._cell, self._faces, self._objects = before
                        run.crossed -= 1
                # stand a hair short of the stop, so a slide along it starts in free space,
                # but never back across the edge into the cell before
                t_stop = max(stop.t - backoff, t)
                self._settle(px + t_stop * dx, py + t_stop * dy)
                self._eye = self._eye_here()
                return stop
            run.crossed += 1
            t_before, t = t, t_exit
        raise RuntimeError("move crossed too many cells")

    def _sliver_before(self, stop, came, length):
        """Whether the point, stopped where the cells' floor ends (``stop``), stands on a
        floor it came onto (``came``: where it came into the cell, on what) less than
        SLIVER_FLOOR before, from another: a slab's underside whose edge lies a quarter
        millimetre past its top's, which the point would fall onto, 0.35 m down, and
        stand on at its edge."""
        return stop.facet is None and came is not None and came[3] is not None and \
            came[1] is not None and came[1] is not self._floor and \
            (stop.t - came[0]) * length <= SLIVER_FLOOR * self._scale

    def _point_held(self, gx, gy):
        """Rule 6: the facets already in the point's band where it stands."""
        if self._floor is None:
            return set()
        z = self._z
        lo, hi = z + self._knee, z + self._block
        return {f.index for f in self._facets_over(gx, gy)
                if f is not self._floor and lo < f.height(gx, gy) < hi}

    def _point_free(self, gx, gy, z):
        """Rule 7 for the point: the least height above the knee of a facet over it."""
        low = z + self._knee
        return min((h - z for h in (f.height(gx, gy) for f in self._facets_over(gx, gy))
                    if h > low), default=math.inf)

    def _scan_point(self, px, py, dx, dy, ta, tb, exit_line, held, loose, tested, entry,
                    run):
        """Rules 1, 3 and 7 continuously for t in [ta, tb] inside the current cell, coming
        over the ``loose`` facets, and across the cell edge ``entry`` (_cross_point) at ta;
        the walls (vertical facets) crossed are tested where they are (_walls_at), each
        once (``tested`` holds their indices). Returns the loose facets over the point at
        tb, and the walls to test at the edge it exits by there (on ``exit_line``, or
        None where the move ends in the cell)."""
        unit = 1.0 / math.hypot(dx, dy) if dx or dy else math.inf     # a move on the spot
        exits = exit_line is not None
        spans, walls = self._spans(px, py, dx, dy, ta, tb, unit, tested)
        entry_line = None
        if entry is not None:               # the edge's line, through the point at ta
            a, b = entry[1], entry[2]
            entry_line = (a, b, -(a * (px + ta * dx) + b * (py + ta * dy)))
        kept = _off_outlines(spans, px, py, dx, dy, unit, entry_line, exit_line)
        # the way through the cell lies on outlines all along: a sliver between two
        # outlines on one line, snapped apart (a wall top's edge and the floor's below it,
        # in a scene turned and moved 5 km; the dungeon's floor edge and one 10 m below
        # it, half a unit further). It is no gap, nor a way down: the point goes on
        # across it on its floor, and what it crosses at the edge it entered by, or in
        # the cell, is met at the edge it leaves by, less than a unit on
        sliver = not kept and exits and entry is not None
        spans = [] if sliver else kept or spans[-1:]
        at, ahead = self._walls_at(spans, walls, loose, entry, tb, exits, dx, dy, unit)
        tested.update(f.index for _, f in walls)
        if sliver:
            return loose, entry[0] + ahead
        for i, (t0, t1, over) in enumerate(spans):
            mx, my = px + (t0 + t1) / 2 * dx, py + (t0 + t1) / 2 * dy
            now = _loose(over)
            qx, qy = px + t0 * dx, py + t0 * dy
            here = at.get(i, [])
            if entry is not None:
                at_edge, a, b, before = entry
                try:
                    self._change_floor(over, at_edge + here, qx, qy, t0, a, b, held, run)
                except _Stop as stop:
                    stop.before = before
                    raise
                entry = None
            elif now != loose or here:
                # onto or off a loose piece (its outline is a cell edge the cells left
                # out), or across a wall
                # (a wall's snapped footprint: the line a cell edge on it would have)
                a, b = _segment_normal(here[0].foot) if here else \
                    _outline_normal(now ^ loose, qx, qy)
                self._change_floor(over, here, qx, qy, t0, a, b, held, run)
            loose = now
            if self._floor is not None:
                floor = self.cells.piece(self._floor.piece).facet_at(mx, my)
                if floor is not self._floor:
                    self._floor_changes(floor, over, px + t0 * dx, py + t0 * dy, t0, dx, dy,
                                        run)
            for _ in range(4 * len(over) + 4):
                event = self._first_event(px, py, dx, dy, t0, t1, over, held, run)
                if event is None:
                    break
                t, facet, nx, ny, why = event
                if why is None:
                    # a face rising through the floor takes over, or one above it where
                    # the span begins (rule 1: a step up onto it)
                    qx, qy = px + t * dx, py + t * dy
                    below = self._floor.height(qx, qy) if self._floor is not None else self._z
                    self._floor = facet
                    self._note_change(below, facet.height(qx, qy), run)
                    t0 = t
                    continue
                raise _Stop(t, facet, nx, ny, why)
            ex, ey = px + t1 * dx, py + t1 * dy
            z = self._floor.height(ex, ey) if self._floor is not None else self._z
            held.intersection_update(f.index for f in over if z + self._knee <
                                     f.height(ex, ey) < z + self._block)
        return loose, ahead

    def _walls_at(self, spans, walls, loose, entry, tb, exits, dx, dy, unit):
        """({span index: walls}, walls for the exit at tb): a wall is tested where the
        floor changes (the cell edge entered, a loose outline, the edge it exits by) if it
        is crossed within LINE tolerance of there, as it would be were its line merged with
        that outline's (geometry.merged_lines: a ledge's side, a parapet on a slab's edge);
        else at the first span from where it is crossed."""
        if not walls:
            return {}, []
        changes = []
        before = loose
        for i, (t0, _, over) in enumerate(spans):
            now = _loose(over)
            if (i == 0 and entry is not None) or now != before:
                changes.append((t0, i))
            before = now
        if exits:
            changes.append((tb, EXIT))
        tolerance = self._line_tolerance
        at = {}
        for t, f in walls:
            ax, ay, bx, by = f.foot
            across = abs(dx * (by - ay) - dy * (bx - ax)) / math.hypot(bx - ax, by - ay)
            window = max(unit, tolerance / across)
            near = [(abs(t - tc), key) for tc, key in changes if abs(t - tc) <= window]
            if near:
                key = min(near)[1]
            else:
                key = next((i for i, span in enumerate(spans) if t <= span[0] + unit),
                           EXIT if exits else None)
            at.setdefault(key, []).append(f)
        return at, at.pop(EXIT, [])

    def _floor_changes(self, floor, over, qx, qy, t, dx, dy, run):
        """The floor piece's facet changes inside a cell (a patch): it carries on if this
        walker may walk it, else the point lands as at a crossing."""
        if self._is_floor(floor):
            self._floor = floor
            return
        z0 = self._floor.height(qx, qy)
        walkable = [(f.height(qx, qy), f) for f in over if self._is_floor(f)]
        floor, z = self._landing(walkable, z0, t, dx, dy, run)
        self._floor, self._z = floor, z

    def _spans(self, px, py, dx, dy, ta, tb, unit, tested):
        """(t0, t1, facets over the point) for the parts of [ta, tb] over which the facets
        over the point stay the same: split where a patch's facet or a facet out of the
        cells begins or ends, or the move crosses a wall; and [(t, wall)] of the walls
        not ``tested`` it crosses in (ta, tb], or within a grid unit past tb, by t (one
        crossed at ta was found in the cell before)."""
        cuts = [ta, tb]
        walls = []
        ax, ay, bx, by = px + ta * dx, py + ta * dy, px + tb * dx, py + tb * dy
        box = (min(ax, bx) - 1.0, min(ay, by) - 1.0, max(ax, bx) + 1.0, max(ay, by) + 1.0)
        indexed = self.cells.indexed_along(ax, ay, bx, by)
        for p in self._objects:
            if p.facet_count > 1:
                for f in p.facets_along(ax, ay, bx, by):
                    cuts += _cuts(f.segments, px, py, dx, dy, ta, tb)
        for f in indexed:
            if not _boxes_meet(f.box, box):
                continue
            if not f.vertical:
                cuts += _cuts(f.segments, px, py, dx, dy, ta, tb)
            elif f.index not in tested:
                t = _crossing_of(f, px, py, dx, dy)
                if t is not None and ta < t <= tb + unit:
                    walls.append((t, f))
                    if ta < t < tb:
                        cuts.append(t)
        walls.sort(key=lambda tf: (tf[0], tf[1].face, tf[1].index))
        if len(cuts) == 2:
            mx, my = (ax + bx) / 2, (ay + by) / 2
            return [(ta, tb, self._facets_at(mx, my, indexed))], walls
        cuts = sorted(set(cuts))
        spans = []
        for t0, t1 in zip(cuts, cuts[1:]):
            if t1 > t0:
                tm = (t0 + t1) / 2
                spans.append((t0, t1, self._facets_at(px + tm * dx, py + tm * dy,
                                                      indexed)))
        return spans or [(ta, tb, self._facets_at(ax, ay, indexed))], walls

    def _facets_at(self, x, y, indexed):
        return [p.facet_at(x, y) for p in self._objects] + \
            [f for f in indexed if not f.vertical and f.contains(x, y)]

    def _first_event(self, px, py, dx, dy, ta, tb, over, held, run):
        """The first (t, facet, nx, ny, why) in [ta, tb]: a band entry (why a Stop), or a
        walkable facet rising above the floor (why None). Marks a crouch on ``run``."""
        floor = self._floor
        if floor is None:
            f0, fd, fgx, fgy = self._z, 0.0, 0.0, 0.0
        else:
            f0 = floor.plane(px, py)
            fd = floor.gx * dx + floor.gy * dy
            fgx, fgy = floor.gx, floor.gy
        knee, block, clear = self._knee, self._block, self._clear
        best = None
        for f in over:
            if f is floor or f.vertical:
                continue
            h0 = f.plane(px, py)
            hd = f.gx * dx + f.gy * dy
            limit = tb if best is None else best[0]
            if f.index not in held:
                t = _first_in_band(h0, hd, f.zmin, f.zmax, f0, fd, knee, block, ta, limit)
                by = f
            else:
                t, by = self._off_held_face(f, h0, hd, f0, fd, px, py, dx, dy, ta, limit)
            if t is not None and (best is None or t < best[0]):
                rise = f.height(px + t * dx, py + t * dy) - (f0 + fd * t)
                best = (t, by, f.gx - fgx, f.gy - fgy, self._why(f, rise))
            if self._crouch and "crouched" not in run.flags and \
                    _first_in_band(h0, hd, f.zmin, f.zmax, f0, fd, knee, clear, ta,
                                   limit) is not None:
                run.flags.add("crouched")
            if self._is_floor(f):
                t = _first_above(h0, hd, f.zmin, f.zmax, f0, fd, ta, limit, self._step)
                if t is not None and (best is None or t < best[0]):
                    best = (t, f, None, None, None)
        return best

    def _off_held_face(self, f, h0, hd, f0, fd, px, py, dx, dy, ta, tb):
        """Rule 6 face by face for the point: (t, the face) where, in [ta, tb], the point
        leaves the face of held facet f it started over (self._held_faces) and is over
        another of its faces in the band; (None, f) where it does not."""
        view = self._held_faces.get(f.index)
        cuts = _cuts(view.segments, px, py, dx, dy, ta, tb) if view is not None else ()
        if not cuts:
            return None, f
        t = _first_in_band(h0, hd, f.zmin, f.zmax, f0, fd, self._knee, self._block,
                           min(cuts), tb)
        if t is None:
            return None, f
        past = t + (tb - t) * 1e-6
        return t, self._face_over(f.index, px + past * dx, py + past * dy) or f

    def _face_over(self, facet, x, y):
        """The face view (cells.face_views) of ``facet`` over the grid point, or None."""
        return next((view for _, view in self.cells.face_views(facet, x, y, x, y)
                     if view.contains(x, y)), None)

    def _why(self, f, rise):
        """The Stop of a face part ``rise`` above the feet: a step too high for a walkable
        one low down, headroom for one over half the body, else a wall."""
        if rise >= self._clear / 2:
            return Stop("headroom", rise)
        if f.walkable:
            return Stop("step", rise)
        return Stop("wall")

    def _cross_point(self, edge, other, qx, qy, t, a, b, walls):
        """Into the cell past ``edge``: (the ``walls`` crossed there, the edge's line
        normal, the cell state before), for the landing just past it (_scan_point)."""
        cells = self.cells
        if other < 0:
            if other != UNRESOLVED:
                raise _Stop(t, None, a, b, Stop("edge"))   # the root cell's border
            other = cells.resolve(edge, qx, qy)
        before = (self._cell, self._faces, self._objects)
        self._set_cell(other, self._faces ^ cells.edge_toggles(edge))
        return walls, a, b, before

    def _change_floor(self, over, verticals, qx, qy, t, a, b, held, run):
        """Where the facets over the point change (a cell edge, a loose piece's outline)
        or it crosses ``verticals`` (walls): the floor it lands on (rule 1), the band there
        (rule 3), and up again while a floor is a step above the new one."""
        walkable = [(f.height(qx, qy), f) for f in over if self._is_floor(f)]
        z0 = self._floor.height(qx, qy) if self._floor is not None else self._z
        floor, z = self._landing(walkable, z0, t, a, b, run)
        base = max(z0, z)
        while True:
            self._band_at_crossing(over, verticals, qx, qy, base, floor, t, a, b, held, run)
            if floor is None:
                break
            # just past the edge the floor is again the highest within a step: cascade
            higher = [hf for hf in walkable if z + EPS_H < hf[0] <= z + self._step]
            if not higher:
                break
            z, floor = max(higher, key=lambda hf: hf[0])
            base = z
        self._floor = floor
        self._z = z
        self._note_change(z0, z, run)

    def _note_change(self, z0, z, run):
        if z - z0 > EQUAL_H:
            run.flags.add("stepped")
            self.rises.append((z0, z))
        elif z0 - z > EQUAL_H:
            run.flags.add("fell")

    def _landing(self, walkable, z0, t, nx, ny, run):
        """Rule 1 (and 2, and §3.3's heuristics 4, 5) where the floor changes: the new
        floor and its height."""
        reach = [hf for hf in walkable if hf[0] <= z0 + self._step]
        if reach:
            z, floor = max(reach, key=lambda hf: hf[0])
            if self._drop is not None and z0 - z > self._drop:
                raise _Stop(t, None, nx, ny, Stop("drop"))
            return floor, z
        if not self._leave:
            raise _Stop(t, None, nx, ny, Stop("edge"))
        if walkable:
            z, floor = min(walkable, key=lambda hf: hf[0])
            run.flags.add("teleported")
            return floor, z
        return None, z0

    def _band_at_crossing(self, over, verticals, qx, qy, base, floor, t, a, b, held, run):
        lo, hi = base + self._knee, base + self._block
        for f in over:
            if f is floor or f.index in held:
                continue
            h = f.height(qx, qy)
            if lo < h < hi:
                raise _Stop(t, f, a, b, self._why(f, h - base))
            if self._crouch and lo < h < base + self._clear:
                run.flags.add("crouched")
        for f in verticals:
            s = f.along(qx, qy)
            if rules.vertical_extent_meets(f, s, lo, hi):
                raise _Stop(t, f, a, b, Stop("wall"))

    # ----- radius > 0: the body -------------------------------------------------------------
    def _advance_body(self, tx, ty, run, pressed=False):
        """Move the body straight toward (tx, ty) in grid units; the _Stop that ended it,
        or None. ``pressed``: the last move went nowhere from here, or its first leg
        went nowhere (it slid along a wall, and goes into it again), or this is a slide
        after one that went nowhere (held by a guard's balusters): the body is most
        often stopped again right where it stands, which a look a stop's precision on
        settles (else a look at the way's end, then one back here)."""
        px, py = self._gx, self._gy
        dx, dy = tx - px, ty - py
        length = math.hypot(dx, dy)
        if length == 0:
            return None
        self._leg, self._receding = (px, py, dx, dy), {}
        if self._first_leg is None:
            self._first_leg = (px, py, dx, dy, (self._cell, self._faces, self._objects),
                               self._z, self._floor)
        count = max(1, math.ceil(length / (SAMPLE * self._radius)))
        # what the body is inside where it stands (rule 6) matters only where something
        # would stop it: the start sample is looked at only then, or first where it is at
        # hand or the body was inside something at its last start (it often still is)
        start, held = None, {}
        z, floor, t_prev = self._z, self._floor, 0.0
        mark = (self._cell, self._faces, self._objects)
        if self._floor is not None and self._held is not None and \
                (self._held[1].held or self._held[0] == self._standing()):
            start = self._start_sample_from(mark)
            held = start.held
        if self._from_place:
            self._from_place = False
            if self._floor is not None and start is None:
                start = self._start_sample_from(mark)
                held = start.held
            if start is not None and start.floor is not None and \
                    start.floor.index != floor.index:
                # place stood the feet on the facet under the axis, a move stands them on
                # what the foot reaches (rule 5): where that is another face's facet, even
                # of the same piece (two slopes meeting under the foot), a step or a fall
                # from the old facet's own height under the foot; not another triangle of
                # the same polygon (a non-planar quad's), which is the same face
                self._body_flags(self._chain_top(start, held), run)
                if start.floor.face != floor.face:
                    self._note_change(self._floor_was(floor, px, py), start.z, run)
                z, floor = start.z, start.floor
            elif start is not None and start.floor is floor and start.z - z > EQUAL_H:
                self._placed_face_change(floor, px, py, start.z, run)
        base_r = start.base_r if start is not None else \
            self._base_r[1] if self._base_r and self._base_r[0] == self._standing() else None
        last = self._stood[1] if self._stood and self._stood[0] == self._standing() else None
        i, t_gap = 1, None
        if pressed:
            t_gap = min(self._precision(floor) / length, 1.0 / count)
        # the start stepped the feet up onto what the foot reaches (rule 5): a floor within
        # a step of that may be under the foot from the start of the way (once)
        stepped = self._z != z
        while i <= count:
            t = i / count if t_gap is None else t_gap
            qx, qy = px + t * dx, py + t * dy
            crossed = self._walk_to(px + t_prev * dx, py + t_prev * dy, qx, qy)
            if crossed is None:
                self._cell, self._faces, self._objects = mark
                if t_prev == 0.0 and start is None and self._floor is not None:
                    start = self._start_sample_from(mark)
                    held = start.held
                return self._pin(px, py, dx, dy, t_prev, t, mark, z, floor, held, None, run,
                                 start if t_prev == 0.0 else None, None, last=last)
            run.crossed += crossed
            since = (px + t_prev * dx, py + t_prev * dy, mark)
            sample = self._arrive(qx, qy, z, floor, held, since=since)
            if sample.stop is not None and t_prev == 0.0 and start is None and \
                    self._floor is not None:
                start = self._start_sample_from(mark)
                if start.held:
                    held = start.held
                    sample = self._arrive(qx, qy, z, floor, held, since=since)
            # a gap the foot crossed since the last look (look there first: the body drops
            # into it before it gets to a floor beyond, stopped there or not), a stop the
            # looks passed over, and the floor's events
            leg = (px, py, dx, dy, t_prev, t, mark, z, floor)
            t_gap = self._foot_gap(leg, last, sample, stepped) \
                if sample.outline is not None else None
            stepped = False
            if base_r is None and t_gap is None and t_prev == 0.0 and \
                    self._floor is not None and self._start_base_r_matters(leg, sample):
                base_r = self._start_base_r(mark)
            if sample.stop is not None and t_gap is None:
                # across a jump of b_r on the way, the band may have met something else
                # first, for less than the looks' spacing
                found, released = self._jumped(leg, held, since, base_r, sample)
                t_stop, look = found or (t, sample)
                return self._pin(px, py, dx, dy, t_prev, t_stop, mark, z, floor, held,
                                 None if look is None else look.stop, run,
                                 start if t_prev == 0.0 else None, look, released, last)
            if t_gap is not None:
                self._cell, self._faces, self._objects = mark
                run.crossed -= crossed
                continue
            stopped, released = self._grazed(leg, held, since), {}
            if stopped is None:
                stopped = self._under_axis(leg, held, since, base_r, sample)
            if stopped is None and self._jump_between(leg, base_r, sample):
                if t_prev == 0.0 and start is None and self._floor is not None:
                    start = self._start_sample_from(mark)
                    held = start.held or held
                stopped, released = self._across_jump(leg, held, since, base_r, sample)
                if stopped is None and released:
                    # what a look on the way found out of reach holds the body no more:
                    # past there it is like anything else, at the end too
                    sample = self._look_between(leg, t, _still_held(held, released, t),
                                                since)
                    if sample is None or sample.stop is not None:
                        stopped = (t, sample)
            if stopped is None:
                self._body_flags(sample, run)
                change = self._floor_change(floor, sample, qx, qy, (t - t_prev) * length)
                if change is not None and change[1]:
                    stopped = self._settle_change(leg, held, since, sample, run)
                elif change is not None:
                    self._note_change(change[0], sample.z, run)
            if stopped is not None:
                t_stop, look = stopped
                return self._pin(px, py, dx, dy, t_prev, t_stop, mark, z, floor, held,
                                 None if look is None else look.stop, run,
                                 start if t_prev == 0.0 else None, look, released, last)
            base_r, last = sample.base_r, sample
            z, floor, held = sample.z, sample.floor, sample.held
            i += t == i / count
            t_prev = t
            mark = (self._cell, self._faces, self._objects)
        self._gx, self._gy = tx, ty
        self._stand(sample)
        self._eye = self._eye_for(sample.free)
        self._remember_safe(tx, ty, sample)
        return None

    def _placed_face_change(self, floor, px, py, z, run):
        """The step of a first move where place stood the feet on ``floor`` under the
        axis and the foot reaches higher on it, z, over another of its faces: the
        following face changes (RULES.md), from the placed face's own height under the
        foot (a triangle of a slope, 5 mm below its neighbour's within the foot), held to
        a step over the placed height as the foot's reach is (on a slope steeper than a
        step over the foot's radius, the foot reaches higher on the placed face itself
        than a step: that is no fall)."""
        placed = self._face_over(floor.index, px, py)
        if placed is not None:
            heights = rules.flat_range(placed, px, py, self._foot, placed.segments, True)
            if heights is not None:
                self._note_change(min(heights[1], self._z + self._step), z, run)

    def _foot_gap(self, leg, last, sample, stepped=False):
        """A time in (ta, tb) of ``leg`` (see _look_between) where the foot's disk reaches
        neither the floor of the look at ta (``last``, its sample, if at hand) nor that of
        ``sample``, the look at tb, or reaches another floor it may step onto; or None.
        Looks a quarter radius apart can pass over a gap a little wider than the foot
        (rule 5: the body drops into it) that has those floors on both sides, cutting
        across a stairwell's corner, and over a floor the foot reaches only between them
        (the corner where a stair's winders meet: the body is on it for a few centimetres,
        its band higher): between the times the foot's circle touches their outlines it
        reaches each all along or nowhere, and a point of each span tells (of the first
        span too where the look at ta ``stepped`` the feet up onto its floor: the foot may
        be over another within a step of that one from there on). Where both looks have
        the axis over the floor, a gap between them is longer than their distance if that
        is under two feet."""
        px, py, dx, dy, ta, tb, _, z, floor = leg
        if floor is None or sample.floor is None:
            return None
        if last is None or last.floor is not floor:
            facets, segments, _, _ = self._near(px + ta * dx, py + ta * dy, z)
            before, over = segments[facets.index(floor)] if floor in facets else (), None
        else:
            before, over = last.outline, last.over
        rad = self._foot + rules.TOUCHING
        others = self._floors_on_the_way(leg, sample, rad)
        # no gap: both axes over the floor, nearer than two feet
        whole = over and sample.over and (tb - ta) * math.hypot(dx, dy) <= 2 * self._foot
        if whole and not others:
            return None
        near = {}
        if not whole:
            near = {floor: set(before)}
            near.setdefault(sample.floor, set()).update(sample.outline)
        times = sorted(set(rules.segments_touch_times(
            [s for mine in (*near.values(), *others.values()) for s in mine],
            px, py, dx, dy, ta, tb, rad)))
        bounds = [ta] + [t for t in times if ta < t < tb] + [tb]
        # the first and the last span hold looks, where the foot is on the floor (and on
        # no other, unless the look at ta stepped); up or down a slope another floor may
        # come within a step in a span, and then it is still within one at its end (a
        # step is more than the span makes of two walkable slopes). A floor the foot
        # comes onto at its outline may be above the one it comes from there alone (a
        # landing 14 mm over a ramp, which overtakes it 33 mm on): just past each touch
        # too, in the last span as well
        last = len(bounds) - 2
        for k, (t0, t1) in enumerate(zip(bounds[:-1], bounds[1:])):
            begin, mid, end = t0 + (t1 - t0) * 1e-3, (t0 + t1) / 2, t1 - (t1 - t0) * 1e-3
            if k == last:
                looks = (begin,) if k > 0 else ()
            else:
                qx, qy = px + mid * dx, py + mid * dy
                if k > 0 and near and not any(distance_to(mine, qx, qy) <= rad or
                                              f.contains(qx, qy) for f, mine in near.items()):
                    return mid
                looks = (begin, mid, end) if k > 0 else (mid, end) if stepped else (end,)
            for t in looks:
                if others and self._raises(others, floor, before, px + t * dx, py + t * dy,
                                           z):
                    return t
        return None

    def _raises(self, others, floor, before, qx, qy, z):
        """Whether any floor of ``others`` ({facet: its outline segments near}) under the
        foot at q is higher than the floor just before q and within a step of it, coming
        from ``floor`` at height z, its outline segments near ``before``."""
        z = self._under_foot(floor, before, floor.contains(qx, qy), qx, qy, z)
        for f, segments in others.items():
            heights = rules.flat_range(f, qx, qy, self._foot, segments, f.contains(qx, qy))
            if heights is not None and heights[1] > z + EQUAL_H and \
                    heights[0] <= z + self._step:
                return True
        return False

    def _floors_on_the_way(self, leg, sample, rad):
        """{facet: outline segments near} of the floors other than (and of other pieces
        than) those of the looks at the ends of ``leg`` and ``sample`` whose outline the
        foot's circle (radius ``rad``) may meet on the way and that it may step onto:
        within a step over the floor it comes from, over the lower of the looks' floors."""
        px, py, dx, dy, ta, tb, _, z, floor = leg
        pieces = (floor.piece, sample.floor.piece)
        low, high = min(z, sample.z) + EQUAL_H, max(z, sample.z) + self._step
        # b's near list covers the foot along the way where it is at most 7/8 of the
        # radius (the way is a quarter radius, the list reaches 1/8 radius beyond it)
        ends = (tb,) if self._foot <= 0.875 * self._radius else (ta, tb)
        return {f: segments for f, segments, _ in self._floors_along(leg, rad, ends)
                if f.zmax > low and f.zmin <= high and f.piece not in pieces}

    def _floors_along(self, leg, rad, ends):
        """(facet, outline segments near, those on its piece's outline) of the floors in
        the near lists at the times ``ends`` of ``leg`` (see _look_between) whose boxes
        come within ``rad`` of its way."""
        px, py, dx, dy, ta, tb, _, z, _ = leg
        xs, ys = sorted((px + ta * dx, px + tb * dx)), sorted((py + ta * dy, py + tb * dy))
        facet = self.cells.facet
        for t in ends:
            for i, segments, (x0, y0, x1, y1), outline in _floors(
                    self._near_facts(px + t * dx, py + t * dy, z)):
                if x1 >= xs[0] - rad and x0 <= xs[1] + rad and y1 >= ys[0] - rad and \
                        y0 <= ys[1] + rad:
                    yield facet(i), segments, outline

    def _rise_bound(self, leg, distance):
        """The most rule 4's b_r changes over ``distance`` (grid units) of ``leg`` (see
        _look_between) on floors that go on. Its highest floor within the radius is at
        most the radius's diameter and the distance away from the last: by the steepest
        floor that may come within the radius on the way (the floor under it, and those
        of the near lists of the leg's ends, which cover the way's radius: a floor partly
        within the radius has its outline there) over that, and (a bound the rim of the
        radius sweeping along a ramp's edge may break) the steepest walkable slope over
        the distance. More is a jump: a higher floor came within the radius or left it (a
        threshold 2 cm high on level floor), or the foot stepped up or dropped."""
        px, py, dx, dy, ta, tb, _, z, floor = leg
        slope = max(self._near_facts(px + ta * dx, py + ta * dy, z)[0],
                    self._near_facts(px + tb * dx, py + tb * dy, z)[0],
                    0.0 if floor is None else floor.slope)
        return min(slope * (2 * self._radius + distance),
                   self._steepest * distance / self._scale) + EQUAL_H

    def _near_facts(self, qx, qy, z):
        """The facts of the near list at q coming from a floor at height z, in its slice of
        heights (b_r is at least z and at most two steps over it, and what stays under the
        knee of every band from there, or over the head, stops nothing), kept as one _flat
        tuple, as the near lists are: the steepest floor, world height per grid unit, that
        may be rule 4's b_r (its first item); the facets that may stop the body
        (_obstacles) and the floors (_floors)."""
        key = self._near_key(qx, qy, z, 0)
        found = self._facts.get(key)
        if found is None:
            bottom, top = key[3] * NEAR_SLICE, (key[3] + 1) * NEAR_SLICE
            near = tuple(zip(*self._near(qx, qy, z)))
            floors = [(f, segments, outline) for f, segments, _, outline in near
                      if self._is_floor(f) and f.zmin <= top + 2 * self._step and
                      f.zmax >= bottom - self._step]
            slope = max((f.slope for f, _, _ in floors), default=0.0)
            floors = [(f.index, segments, f.box, outline) for f, segments, outline in floors]
            low, high = bottom + self._knee, top + 2.0 * self._step + self._clear
            obstacles = [(f.index, segments, f.above if f.vertical else segments, f.box)
                         for f, segments, _, _ in near if f.zmax > low and f.zmin < high]
            obstacles = _flat(obstacles)
            found = self._facts[key] = (slope, len(obstacles)) + obstacles + _flat(floors)
        return found

    def _look_between(self, leg, t, held, since):
        """The body's sample at time t of ``leg`` (px, py, dx, dy, ta, tb, mark, z, floor:
        free looks at ta, on ``floor`` at height z, with cells ``mark``, and at tb), its
        cells walked there from ta's; None where the cells end. The cells are left at
        t: the caller puts back its own."""
        px, py, dx, dy, ta, _, mark, z, floor = leg
        self._cell, self._faces, self._objects = mark
        qx, qy = px + t * dx, py + t * dy
        if self._walk_to(px + ta * dx, py + ta * dy, qx, qy) is None:
            return None
        look = self._arrive(qx, qy, z, floor, held, since=since)
        if self._crouch and look.stop is None and look.free < self._clear:
            # a free look between two others is where the body passes, unless the move
            # is stopped before it (then it is blocked): crouched there (by the ledge it
            # fell from, a few centimetres on out of its radius), the move is crouched
            self._crouched_between = True
        return look

    def _bisect(self, leg, held, since, after, passed=None):
        """Looks between the free looks of ``leg`` (see _look_between), halving the span
        toward a change, to the precision of a stop: ``after(look, ta, t)`` says whether
        the change is past t (True), before it (False), or cannot be told (None: no more
        looks); ``passed(look, ta, t, tb)``, whether a stopped look is passed over (the
        looks end there). ((time, sample) of a look that is stopped, the sample None where
        the cells end, or None; and the span left)."""
        px, py, dx, dy, ta, tb, _, _, floor = leg
        length = math.hypot(dx, dy)
        precision = self._precision(floor)
        ahead = (self._cell, self._faces, self._objects)
        found = None
        while (tb - ta) * length > precision:
            mid = (ta + tb) / 2
            look = self._look_between(leg, mid, held, since)
            if look is not None and look.stop is not None and passed is not None and \
                    passed(look, ta, mid, tb):
                break
            if look is None or look.stop is not None:
                found = (mid, look)
                break
            side = after(look, ta, mid)
            if side is None:
                break
            ta, tb = (mid, tb) if side else (ta, mid)
        self._cell, self._faces, self._objects = ahead
        return found, ta, tb

    def _jump_between(self, leg, base_r, sample):
        """Whether rule 4's b_r jumped between the look at the start of ``leg``
        (``base_r``) and ``sample``, the look at its end (see _rise_bound)."""
        return base_r is not None and sample.base_r is not None and \
            abs(sample.base_r - base_r) > self._rise_bound(leg, (leg[5] - leg[4]) *
                                                           math.hypot(leg[2], leg[3]))

    def _jumped(self, leg, held, since, base_r, sample):
        """Where b_r jumped on the way to ``sample``, a stopped look, and stopped by
        something else than it: an earlier stop (see _across_jump). ((time, sample) of that
        look or None, the held facets' releases met)."""
        if not self._jump_between(leg, base_r, sample):
            return None, {}
        found, released = self._across_jump(leg, held, since, base_r, sample)
        if found is not None and found[1] is not None and \
                found[1].stop.facet is sample.stop.facet:
            found = None        # the same stop, pinned down from the leg's looks alike
        return found, released

    def _across_jump(self, leg, held, since, base_r, sample):
        """Between the free looks of ``leg`` (see _look_between), rule 4's b_r jumped from
        ``base_r`` to that of ``sample``, the look at its end: the band on one side of a
        jump may have met what stopped the body for a stretch shorter than the looks'
        spacing (a slab edge the next tread's rise lifts the band over, a sill beside
        where it landed). RULES.md stops a move at the first point that stops it: looks
        toward each jump, the first first, halving every span whose ends differ by more
        than the slopes make of it, or, where the times b_r may jump at are known (see
        _jump_times), looking either side of each and at no span without one (the rim of
        the radius sweeping along a ramp's edge changes b_r faster than its slope, and is
        no jump: a span of only that needs no look). A facet that held the body and is
        out of its reach at a look (in the band before the jump) holds it no more past
        there (rule 6: then it is like any other). ((time, sample) of the first stopped
        look met, the sample None where the cells end, or None; and ``released``: {held
        facet: the first time a look found it out of reach})."""
        length = math.hypot(leg[2], leg[3])
        least = self._precision(leg[8]) / JUMP_REFINE
        jumps = self._jump_times(leg, sample)
        ahead = (self._cell, self._faces, self._objects)
        spans = [(leg[4], base_r, leg[5], sample.base_r)]      # the first span last
        pieces = (leg[8].piece, sample.floor.piece if sample.floor is not None else None)
        found = None
        released = {}           # held facet: the first time a look found it out of reach
        while spans:
            ta, b_a, tb, b_b = spans.pop()
            span = (tb - ta) * length
            if span <= least or abs(b_b - b_a) <= self._rise_bound(leg, span):
                continue
            mid = (ta + tb) / 2
            if jumps is not None:
                within = [t for t in jumps if ta < t < tb]
                if not within:
                    continue
                # a look just before the first jump, then just after it
                half, first = least / 2 / length, within[0]
                if first - half > ta:
                    mid = first - half
                elif first + half < tb:
                    mid = first + half
                else:
                    continue
            still = _still_held(held, released, mid)
            look = self._look_between(leg, mid, still, since)
            if look is not None and look.stop is not None:
                ends = self._sliver_ends(leg, still, since, look, ta, mid, tb, pieces)
                if ends is not None:
                    # passed over: the spans either side of the sliver, from its ends
                    (t0, before), (t1, after) = ends
                    spans += [(t1, b_b if after is None else after.base_r, tb, b_b),
                              (ta, b_a, t0, b_a if before is None else before.base_r)]
                    continue
            if look is None or look.stop is not None:
                found = (mid, look)
                break
            for key in still.keys() - look.held.keys():
                released[key] = min(released.get(key, math.inf), mid)
            if look.base_r is not None:
                spans += [(mid, look.base_r, tb, b_b), (ta, b_a, mid, look.base_r)]
        self._cell, self._faces, self._objects = ahead
        return found, released

    def _jump_times(self, leg, sample):
        """The times in (ta, tb) of ``leg`` (see _look_between) at which rule 4's b_r may
        jump on the way to ``sample``, the look at tb, or None where they cannot be told.
        On one floor facet, with no floor within the radius near a step over it (where
        b_r is held to that height, a floor leaves or joins it there) but triangles that
        reach down to within a step at both looks (a triangle's lowest within the disk
        falls and rises as a convex function of the way: it stays within a step, and b_r
        at that step, all the way) or stay out of the radius, b_r is the highest
        of the floors' heights within the radius and of the floor's own: each changes
        without a jump while the radius's circle meets its piece's outline nowhere anew
        (the part of a floor within a disk moves with the disk; between two facets of a
        piece, a crease, heights go on), so it may jump only where that circle touches a
        floor's outline, and by no more than the floor's height at the touch is over what
        b_r is at least there, on both sides of it: the floor underfoot, and the floors'
        highest within a hair less than the radius (the next triangle of a handrail's top
        the rim sweeps onto is no higher than the last). Touches no higher are passed
        over."""
        px, py, dx, dy, ta, tb, _, z, floor = leg
        if floor is None or sample.floor is not floor:
            return None
        low, high = min(z, sample.z), max(z, sample.z)
        r = self._radius + rules.TOUCHING
        floors, straddling = {}, set()
        for f, segments, outline in self._floors_along(leg, r, (ta, tb)):
            if f.zmax <= low + EQUAL_H or f.zmin > high + self._step + EQUAL_H:
                continue                # never over the floor, or over a step up
            if f.zmax > low + self._step - EQUAL_H:
                if len(f.segments) != 3:
                    return None
                straddling.add(f)
            known = floors.setdefault(f, (set(), set()))
            known[0].update(segments)
            known[1].update(outline)
        for f in straddling:
            ends = [rules.flat_range(f, px + t * dx, py + t * dy, self._radius,
                                     floors[f][0], f.contains(px + t * dx, py + t * dy))
                    for t in (ta, tb)]
            if ends == [None, None] and not rules.segments_touch_times(
                    floors[f][0], px, py, dx, dy, ta, tb, r):
                del floors[f]           # out of the radius all the way
            elif None in ends or ends[0][0] > z + self._step - EQUAL_H or \
                    ends[1][0] > sample.z + self._step - EQUAL_H:
                return None
        jumps = []
        for f, (_, outline) in floors.items():
            for segment in outline:
                for t in rules.segments_touch_times((segment,), px, py, dx, dy, ta, tb, r):
                    if ta < t < tb and self._may_jump(f, segment, px + t * dx, py + t * dy,
                                                      (low, high), floors):
                        jumps.append(t)
        return sorted(jumps)

    def _may_jump(self, f, segment, qx, qy, floor_heights, floors):
        """Whether b_r may jump where the radius's circle round q touches ``segment`` of
        floor f's outline (see _jump_times), the floor underfoot between ``floor_heights``
        (low, high) on the way: the floor's height at the touch, up to a step over the
        higher, is more than EQUAL_H over the lower and over the highest, up to a step
        over the lower, of ``floors`` ({facet: (segments near, outline segments near)})
        within a hair less than the radius and reaching down to that step there."""
        r = self._radius + rules.TOUCHING
        low, high = floor_heights
        ax, ay, bx, by = segment
        touches = (point_segment(qx, qy, ax, ay, bx, by)[1:], (ax, ay), (bx, by))
        cx, cy = min(touches, key=lambda c: abs(math.hypot(c[0] - qx, c[1] - qy) - r))
        height = min(f.height(cx, cy), high + self._step) - EQUAL_H
        if height <= low:
            return False
        inside, limit = self._radius * (1.0 - JUMP_INWARD), low + self._step
        for g, (segments, _) in floors.items():
            if g.zmax >= height:
                heights = rules.flat_range(g, qx, qy, inside, segments, g.contains(qx, qy))
                if heights is not None and heights[0] <= limit and \
                        min(heights[1], limit) >= height:
                    return False
        return True

    def _grazed(self, leg, held, since):
        """Between the free looks of ``leg`` (see _look_between): the way may come within
        the radius of what might stop the body, out of the radius of both looks (a box's
        corner passed 0.3 mm inside the radius: by up to the looks' sagitta, about
        r / 128): a look where it comes nearest. (time, sample) of that look if it is
        stopped (the sample None where the cells end), or None."""
        px, py, dx, dy, ta, tb, _, z, _ = leg
        ax, ay, bx, by = px + ta * dx, py + ta * dy, px + tb * dx, py + tb * dy
        mx, my = (ax + bx) / 2, (ay + by) / 2
        r, half = self._radius, (tb - ta) * math.hypot(dx, dy) / 2
        if half == 0:
            return None
        # a point within r of the way and not of its ends lies in one of two crescents
        # beside its middle, each as long as the way and as wide as the sagitta: a facet
        # with such a point has its box meet one of theirs (and is in b's near list: the
        # crescents are within 1.04 r of b)
        sagitta = r - math.sqrt(max(r * r - half * half, 0.0))
        ux, uy = (bx - ax) / (2 * half), (by - ay) / (2 * half)
        wx = abs(ux) * half + abs(uy) * sagitta / 2
        wy = abs(uy) * half + abs(ux) * sagitta / 2
        off = r - sagitta / 2
        ex, ey = uy * off, -ux * off
        for i, segments, outline, (x0, y0, x1, y1) in _obstacles(self._near_facts(bx, by, z)):
            if (x1 < mx + ex - wx or x0 > mx + ex + wx or y1 < my + ey - wy or
                    y0 > my + ey + wy) and (x1 < mx - ex - wx or x0 > mx - ex + wx or
                                            y1 < my - ey - wy or y0 > my - ey + wy):
                continue
            if i in held:
                continue
            # only the outline within r of the way's box can come within r of the way (a
            # big facet's is long)
            box = (min(ax, bx) - r, min(ay, by) - r, max(ax, bx) + r, max(ay, by) + r)
            f = self.cells.facet(i)
            if not f.vertical:
                segments = _meeting(segments, box)
                if not segments:
                    continue
            if _within(_meeting(outline, box), ((ax, ay), (bx, by)), r) or \
                    not rules.path_within(f, ax, ay, bx, by, False, segments, r):
                continue
            t = ta + rules.nearest_on_path(f, ax, ay, bx, by, segments) * (tb - ta)
            ahead = (self._cell, self._faces, self._objects)
            look = self._look_between(leg, t, held, since)
            self._cell, self._faces, self._objects = ahead
            if look is None or look.stop is not None:
                return t, look
        return None

    def _under_axis(self, leg, held, since, base_r, sample):
        """Between the free looks of ``leg`` (see _look_between): where a floor up to a
        step higher is within the radius, rule 4's b_r and its knee are over rule 3's, so
        what the axis passes under between the looks, in rule 3's band and under rule 4's,
        is seen by neither look (a sliver face between a ramp and the deck over it; the
        next face of a roof the body is inside, in a valley): looks where it is over the
        axis in rule 3's band, the first first. (time, sample) of the first of them that
        is stopped (the sample None where the cells end), or None."""
        px, py, dx, dy, ta, tb, _, z, floor = leg
        if floor is None or sample.floor is None or base_r is None or \
                max(base_r - z, sample.base_r - sample.z) <= EQUAL_H:
            return None
        ax, ay, bx, by = px + ta * dx, py + ta * dy, px + tb * dx, py + tb * dy
        box = (min(ax, bx), min(ay, by), max(ax, bx), max(ay, by))
        # rule 3's b along the way: on the floor at ta, or at tb where it changed (a step
        # or a fall on the way), each floor's own slope through its look's height
        bases = {(z - ta * (floor.gx * dx + floor.gy * dy), floor.gx * dx + floor.gy * dy)}
        if sample.floor is not floor:
            fd = sample.floor.gx * dx + sample.floor.gy * dy
            bases.add((sample.z - tb * fd, fd))
        low, high = min(z, sample.z) + self._knee, max(z, sample.z) + self._block
        times = []
        for i, segments, _, (x0, y0, x1, y1) in _obstacles(self._near_facts(bx, by, z)):
            if x1 < box[0] or x0 > box[2] or y1 < box[1] or y0 > box[3]:
                continue
            f = self.cells.facet(i)
            if f.vertical or f is floor or f.zmax <= low or f.zmin >= high:
                continue
            if i not in held:
                parts = [(f, segments)]
            else:
                # held face by face (rule 6): another of its faces may come over the axis
                parts = [(view, view.segments) for face, view in
                         self.cells.face_views(i, *box) if (i, face) not in held]
            for part, base in ((part, base) for part in parts for base in bases):
                times += self._in_band_over_axis(*part, leg, base)
        ahead = (self._cell, self._faces, self._objects)
        for t in sorted(times):
            look = self._look_between(leg, t, held, since)
            if look is None or look.stop is not None:
                self._cell, self._faces, self._objects = ahead
                return t, look
        self._cell, self._faces, self._objects = ahead
        return None

    def _in_band_over_axis(self, f, segments, leg, base):
        """[t] of ``leg`` where f (outline near ``segments``) is over the axis in rule 3's
        band from ``base`` (f0, fd: b = f0 + fd t), one time inside each stretch of it:
        halfway to where the axis leaves the band or f."""
        px, py, dx, dy, ta, tb = leg[:6]
        f0, fd = base
        h0, hd = f.plane(px, py), f.gx * dx + f.gy * dy
        a0, ad = h0 - f0, hd - fd
        times = []
        for t0, t1 in self._over_axis(f, segments, px, py, dx, dy, ta, tb):
            t = _first_in_band(h0, hd, f.zmin, f.zmax, f0, fd, self._knee, self._block, t0, t1)
            if t is not None:
                out = t1 if ad == 0 else \
                    (self._block - a0) / ad if ad > 0 else (self._knee - a0) / ad
                times.append((t + min(t1, out)) / 2)
        return times

    @staticmethod
    def _over_axis(f, segments, px, py, dx, dy, ta, tb):
        """The spans (t0, t1) of [ta, tb] over which the axis at (px, py) + t (dx, dy) is
        over facet f, whose outline near is ``segments``."""
        cuts = sorted({ta, tb, *rules.segments_touch_times(segments, px, py, dx, dy, ta, tb,
                                                          0.0)})
        return [(t0, t1) for t0, t1 in zip(cuts, cuts[1:])
                if f.contains(px + (t0 + t1) / 2 * dx, py + (t0 + t1) / 2 * dy)]

    def _start_base_r_matters(self, leg, sample):
        """Whether b_r where the body stands, where it was not kept, may differ from that
        of ``sample``, the look at the end of ``leg`` (see _look_between), by a jump (see
        _jump_between): it is at least the floor's height, and its floor's uphill a hair
        inside the radius when that is on it (a roof), and at most the highest the floors
        near reach within a step over it (most often one of these: a floor of several
        pieces at one height, the roof)."""
        px, py, dx, dy, ta, tb, _, z, floor = leg
        if sample.base_r is None:
            return False
        r, limit = self._radius + rules.TOUCHING, z + self._step
        ax, ay = px + ta * dx, py + ta * dy
        lowest = highest = z
        if floor.slope > 0:
            reach = self._radius * (1.0 - JUMP_INWARD) / floor.slope
            ux, uy = ax + floor.gx * reach, ay + floor.gy * reach
            if floor.contains(ux, uy):
                lowest = min(max(z, floor.height(ux, uy)), limit)
        # the floors near the whole way: a few more than near the start, to no harm
        for f, _, _ in self._floors_along(leg, r, (ta,)):
            low, high = rules.height_bounds(f, ax, ay, r)
            if low <= limit:
                highest = max(highest, min(high, limit))
        bound = self._rise_bound(leg, (tb - ta) * math.hypot(dx, dy))
        return abs(sample.base_r - lowest) > bound or abs(sample.base_r - highest) > bound

    def _start_base_r(self, mark):
        """Rule 4's b_r where the body stands, its cells ``mark``, as its start sample
        has it, for a move that did not look at that (after moves inside a safe disk, or
        a restore): a jump on its first leg is found as on any other."""
        ahead = (self._cell, self._faces, self._objects)
        self._cell, self._faces, self._objects = mark
        bands = self._bands_at(self._gx, self._gy, self._z, None)
        self._cell, self._faces, self._objects = ahead
        return None if bands is None else bands[1]

    def _start_sample_from(self, mark):
        """The body's sample where it stands, its cells ``mark``, nothing stopping it
        there: its ``held`` are the facets it is inside (rule 6). Kept while it stands
        there: a slide that cannot start asks again from the same place."""
        ahead = (self._cell, self._faces, self._objects)
        self._cell, self._faces, self._objects = mark
        where = self._standing()
        if self._held is None or self._held[0] != where:
            self._held = (where, self._body_sample(self._gx, self._gy, self._z, None))
        self._cell, self._faces, self._objects = ahead
        return self._held[1]

    def _standing(self):
        """Where the body stands, as far as its start sample goes."""
        return (self._gx, self._gy, self._z, self._floor, self._cell, self._faces,
                self.cells.version)

    def _stand(self, sample):
        """The body now stands where ``sample`` was taken, on its floor: a settled sample
        is the start sample the next move would look for there (the same parts, floor,
        height and hint), so it is kept as that."""
        self._z, self._floor = sample.z, sample.floor
        self._base_r = (self._standing(), sample.base_r)
        self._stood = (self._standing(), sample)
        if sample.settled:
            self._held = (self._standing(), sample)

    def _arrive(self, qx, qy, z, floor, held, only=None, since=None):
        """The body's sample at q, coming from floor ``floor`` at height ``z``. Where the
        floor changed on the way (a step, a fall), the rules at q see the new floor as the
        floor "just before q" (RULES.md): a body that dropped off a ledge stands on the
        floor below, and what is beside it there counts, and what was beside it up there
        no more (a beam over a roof's eave, in the band of the roof, not of the ground)."""
        found = self._floor_here(qx, qy, z, held or {}, floor)
        if not isinstance(found, _Sample):
            _, _, z_new, new, teleported = found
            if floor is not None and new.piece != floor.piece and abs(z_new - z) > EQUAL_H:
                again = self._body_sample(qx, qy, z_new, held, only, since)
                if again.stop is not None or again.floor is not None:
                    # the rules from the old floor are looked at only if asked for
                    again.teleported = teleported
                    again.first = ((self._cell, self._faces, self._objects),
                                   (qx, qy, z, held, only, since, floor, found))
                    return again
        return self._body_sample(qx, qy, z, held, only, since, floor, found)

    def _first_look(self, sample):
        """The sample from the old floor where _arrive looked at the rules again from a
        new one, else ``sample``."""
        if sample.first is None:
            return sample
        if not isinstance(sample.first, _Sample):
            (mark, args), ahead = sample.first, (self._cell, self._faces, self._objects)
            self._cell, self._faces, self._objects = mark
            sample.first = self._body_sample(*args)
            self._cell, self._faces, self._objects = ahead
        return sample.first

    def _chain_top(self, start, held):
        """The sample where the body stands once the foot, stood at a move's start on
        another floor than place found, climbs on at once onto floors each within a step
        of the one before (a roof's valley: one face 9 cm up, another 17 more): what
        crouched it on the chain's first link does not crouch it on the way."""
        sample = start
        for _ in range(CHAIN):
            top = self._body_sample(self._gx, self._gy, sample.z, held)
            if top.stop is not None or top.floor is None or top.z <= sample.z + EQUAL_H:
                break
            sample = top
        return sample

    def _body_events(self, floor, sample, qx, qy, run):
        """Events of reaching a sample: crouching; a step or a fall where the following
        piece changes with a jump (walking a ramp, or across a patch, is neither)."""
        self._body_flags(sample, run)
        new = sample.floor
        if new is None or floor is None or new.piece == floor.piece:
            return
        self._note_change(self._floor_was(floor, qx, qy), sample.z, run)

    def _body_flags(self, sample, run):
        """The events a sample says of itself: crouching, teleporting."""
        if self._crouch and sample.free < self._clear:
            run.flags.add("crouched")
        if sample.teleported:
            run.flags.add("teleported")

    def _floor_was(self, floor, qx, qy):
        """The old floor's height at q: the highest it reaches under the foot (rule 5), or
        with the foot past its edge its plane's there (held to the heights it has)."""
        reach = self._foot_reach(floor, qx, qy)
        return floor.height(qx, qy) if reach is None else reach

    def _foot_reach(self, floor, qx, qy):
        """The highest ``floor`` reaches under the foot at q, or None where the foot is
        off it."""
        for f, segments, inside in self._body_parts(qx, qy, floor.height(qx, qy)):
            if f is floor:
                heights = rules.flat_range(f, qx, qy, self._foot, segments, inside)
                return None if heights is None else heights[1]
        return None

    def _floor_change(self, floor, sample, qx, qy, distance):
        """None where the floor piece is the same at two looks ``distance`` (grid units)
        apart, and the foot went on over its surface; else (the old floor's height at q,
        whether the jump is unsure): within what the two floors' slopes could make over
        that distance, a crease (the floor going on at another slope) or a small step or
        fall, which looks nearer together tell apart."""
        new = sample.floor
        if new is None or floor is None or new is floor or \
                new.piece == floor.piece and not self._over_outline(new, qx, qy, distance):
            return None
        was = self._floor_was(floor, qx, qy)
        jump = abs(sample.z - was)
        return was, EQUAL_H < jump <= EQUAL_H + (floor.slope + new.slope) * distance

    def _over_outline(self, facet, qx, qy, distance):
        """Whether the foot may have come onto ``facet`` over its piece's outline within
        ``distance`` (grid units) before q: a piece whose facets meet at a corner alone,
        or across a gap, is a surface the foot may step up or down on (the dungeon's
        stair of two triangles meeting at a corner, 2.4 cm apart); over an edge its
        facets share, the floor goes on."""
        for f, _, _, outline in zip(*self._near(qx, qy, self._z)):
            if f is facet:
                return distance_to(outline, qx, qy) <= self._foot + distance
        return True

    def _settle_change(self, leg, held, since, sample, run):
        """Between the free looks of ``leg`` (see _look_between), on its floor and then on
        another piece (``sample``), where the jump is unsure (_floor_change): looks
        toward where the piece changes, and notes a step or a fall on ``run`` if the floor
        jumps there (RULES.md rule 1) by more than its slopes make of the looks' distance.
        (time, sample) of a look on the way that is stopped (the sample None where the
        cells end), else None."""
        px, py, dx, dy, _, tb, _, _, floor = leg
        old, new = floor, sample
        qx, qy = px + tb * dx, py + tb * dy
        # onto another piece, or (over its outline) onto another facet of the same one
        if sample.floor.piece == floor.piece:
            def on_old(f):
                return f is not sample.floor
        else:
            def on_old(f):
                return f.piece == floor.piece

        def after(look, ta, t):
            nonlocal old, new, qx, qy
            if look.floor is None:
                return None
            if on_old(look.floor):
                old = look.floor
                return True
            new, qx, qy = look, px + t * dx, py + t * dy
            return False

        def sliver(look, ta, t, tb):
            return self._sliver_ends(leg, held, since, look, ta, t, tb,
                                     (floor.piece, sample.floor.piece)) is not None

        found, ta, tb = self._bisect(leg, held, since, after, sliver)
        if found is None:
            # the highest the old floor reaches under the foot (rule 1's z just before);
            # with the foot wholly off it, where it last stood on it: its outline's
            # nearest point
            was = self._foot_reach(old, qx, qy)
            if was is None:
                _, cx, cy = min(point_segment(qx, qy, *s) for s in old.segments)
                was = old.height(cx, cy)
            slack = (old.slope + new.floor.slope) * (tb - ta) * math.hypot(dx, dy)
            if abs(new.z - was) > EQUAL_H + slack:
                self._note_change(was, new.z, run)
            if new.floor.piece != sample.floor.piece:
                self._body_events(new.floor, sample, px + leg[5] * dx, py + leg[5] * dy, run)
        return found

    def _sliver_ends(self, leg, held, since, look, ta, t, tb, pieces):
        """Where ``look``, at time t of ``leg`` (see _look_between), stands on a floor of
        none of ``pieces`` (the floors at ta and tb) that the foot is over for at most
        SLIVER_FLOOR of the way, and the looks just either side of it (to a quarter of
        SLIVER_FLOOR) are free: ((time, look) toward ta, (time, look) toward tb), a look
        None where it is the free look at ta or tb itself; else None."""
        between = look.floor
        if between is None or between.piece in pieces:
            return None
        length = math.hypot(leg[2], leg[3])
        ends = []
        for inside, outside in ((t, ta), (t, tb)):
            outer = None
            while abs(outside - inside) * length > SLIVER_FLOOR * self._scale / 4:
                mid = (inside + outside) / 2
                found = self._look_between(leg, mid, held, since)
                if found is not None and found.floor is not None and \
                        found.floor.piece == between.piece:
                    inside = mid
                else:
                    outside, outer = mid, found
            ends.append((outside, outer))
        if abs(ends[1][0] - ends[0][0]) * length > SLIVER_FLOOR * self._scale or \
                any(end[0] not in (ta, tb) and (end[1] is None or end[1].stop is not None)
                    for end in ends):
            return None
        return ends

    def _walk_to(self, ax, ay, bx, by):
        """Move the walker's cell along the segment a-b, toggling pieces at each edge
        crossed; the number crossed, or None at the root cell's border."""
        cells = self.cells
        count = 0
        px, py = ax, ay
        for _ in range(MAX_CROSSINGS):
            if self._cell < 0:
                return None
            rec = cells.record(self._cell)
            t, line = exit_of(rec, px, py, bx, by)
            if line < 0:
                return count
            qx, qy = px + t * (bx - px), py + t * (by - py)
            edge, other = crossing(rec, line, qx, qy)
            if other < 0:
                if other != UNRESOLVED:
                    return None
                other = cells.resolve(edge, qx, qy)
            self._set_cell(other, self._faces ^ cells.edge_toggles(edge))
            count += 1
            px, py = qx, qy
        raise RuntimeError("move crossed too many cells")

    def _pin(self, px, py, dx, dy, ta, tb, mark, z, floor, held, stop, run, at_start,
             at_stop, released=None, last=None):
        """The body is free at ta and stopped at tb: find the stop between them, stand a
        hair before it, and return it. ``at_start``: the start sample when ta is the
        move's start (where the body stands), else None; ``at_stop``: the sample at tb,
        when there is one; ``released``: {facet of ``held``: the time from which looks
        found it out of reach, and it holds the body no more} (rule 6); ``last``: the
        last look's sample, at ta, if at hand (its free height)."""
        length = math.hypot(dx, dy)
        precision = self._precision(floor)
        state = (self._cell, self._faces, self._objects)

        def at(t, only=None, single=False):
            self._cell, self._faces, self._objects = mark
            qx, qy = px + t * dx, py + t * dy
            if self._walk_to(px + ta * dx, py + ta * dy, qx, qy) is None:
                return None
            since = (px + ta * dx, py + ta * dy, mark)
            still = _still_held(held, released, t)
            if single:
                return self._body_sample(qx, qy, z, still, only, since)
            return self._arrive(qx, qy, z, floor, still, only, since)

        # what stopped the body is looked for alone (the floor's rules are always looked
        # at); the stop found is checked against everything
        blockers = () if stop is None or stop.facet is None else (stop.facet,)
        here = self._here(at_start, z, floor)

        def in_full(t):
            """The sample at t looking at everything (where the body stands: known)."""
            return here if t == ta and here is not None else at(t)

        good, bad, good_sample, bad_sample = ta, tb, None, at_stop
        known = here or last
        # a stop this near the move's start leaves the body where it stood (below)
        stays = REFINE_LEAST * self._scale / length if ta == 0.0 else 0.0
        looking = blockers
        for rounds_left in range(BLOCKER_ROUNDS - 1, -1, -1):
            if not rounds_left:
                looking = None
            good, bad, stop, good_sample, bad_sample, verdict = self._narrow(
                at, looking, stop, floor, px, py, dx, dy, good, bad, bad_sample,
                length / precision, None if known is None or good != ta else known.free,
                stays)
            if looking is None or verdict == FREE:
                break
            if verdict is None:
                check = in_full(good)
                if check is not None and check.stop is None:
                    good_sample = check
                    break
                bad, bad_sample = good, check
                if check is not None:
                    stop = check.stop        # its geometry says where to look first
            # something else stops the body before: look again, for that alone (in a
            # crevice of rock faces, each a few looks of one facet, not of the dozens
            # within the radius), and at last at everything
            looking = () if stop is None or stop.facet is None else (stop.facet,)
            good, good_sample = ta, None
        if good_sample is None:
            good_sample = in_full(good)
        if good_sample is None:
            self._cell, self._faces, self._objects = state
            return _Stop(tb, None, dx, dy, Stop("edge"))
        landing = self._landing_before(at, bad, good_sample, bad_sample)
        if landing is not None:
            good, good_sample = bad, landing       # it drops (or steps), then is stopped
        self._cell, self._faces, self._objects = mark
        if landing is not None or ta > 0.0 or good * length > REFINE_LEAST * self._scale:
            self._walk_to(px + ta * dx, py + ta * dy, px + good * dx, py + good * dy)
            self._gx, self._gy = px + good * dx, py + good * dy
            self._body_events(floor, good_sample, self._gx, self._gy, run)
            self._stand(good_sample)
        # else stopped where it stood, on its floor (within a millimetre): it
        # stays, its feet at their height (RULES.md: a move stops before the first point
        # that stops it), whatever the foot reaches there
        self._eye = self._eye_for(good_sample.free)
        self._safe = None
        if stop is None:
            return _Stop(good, None, dx, dy, Stop("edge"))
        return stop

    def _near(self, qx, qy, z, level=0):
        """(facets, their outline segments near, whether registered by their box, those
        of the segments on their piece's outline): four tuples, of the facets that may
        come within the radius and NEAR_REACH[level] units more of q and may matter to a
        body coming from a floor at height z, from the index, kept per square of the walk
        and slice of heights so that neighbouring samples share it (see _flat: its
        columns one after another, of plain values, facet indices for the facets). A
        wider list (``level`` > 0, for the safe disk alone) that would meet more than
        CROWDED facets other than floors, or CROWDED_FLOORS in all, is None: it is not
        made, whatever it costs to make."""
        r = self._radius
        size = self._unit * NEAR_SQUARE[level]
        key = self._near_key(qx, qy, z, level)
        found = self._near_cache.get(key)
        if found is None:
            self._lists_made += 1
            if len(self._near_cache) > NEAR_CACHE:
                self._near_cache.clear()
                self._facts.clear()
            cx, cy = (key[1] + 0.5) * size, (key[2] + 0.5) * size
            reach = r + NEAR_REACH[level] * self._unit + size * 0.7072
            # a body coming from a floor in the slice has its band within these heights
            # (rules 3, 4: b_r is at most two steps up; a sloped floor tilts the safe
            # disk's band by up to its slope over the disk): facets wholly above or below
            # cannot stop it, and only floors can carry it
            lo = key[3] * NEAR_SLICE + self._knee - self._tilt
            hi = (key[3] + 1) * NEAR_SLICE + 2.0 * self._step + self._clear + self._tilt
            facet, table = self.cells.facet, self.cells.facet_table()
            creased = table.creased
            around = self.cells.index().around(cx, cy, reach, lo, hi, self._min_nz)
            if level and _crowded(around, table.kind):
                self._near_cache[key] = False
                return None
            found = []
            for fid, parts in around.items():
                f = facet(fid)
                whole = -1 in parts
                segments = _near_segments(f, parts, whole)
                outline = table.on_outline(fid, range(len(segments)) if whole else parts,
                                           segments) if creased[fid] else segments
                found.append((f.face, fid, segments, whole and not f.vertical, outline))
            found.sort()
            # the columns but the first (the faces, for the order alone)
            found = self._near_cache[key] = _flat(list(zip(*found))[1:])
        if found is False:
            return None
        n = len(found) >> 2
        return (self.cells.facets(found[:n]), found[n:2 * n], found[2 * n:3 * n],
                found[3 * n:])

    def _near_key(self, qx, qy, z, level):
        size = self._unit * NEAR_SQUARE[level]
        return level, math.floor(qx / size), math.floor(qy / size), math.floor(z / NEAR_SLICE)

    def _body_parts(self, qx, qy, z):
        """[(facet, segments near, q over it)] of the facets within the radius of q that
        may matter coming from a floor at height z, and those over q (the cell's pieces
        there)."""
        r = self._radius + rules.TOUCHING
        over = [p.facet_at(qx, qy) for p in self._objects]
        over_ids = {f.index for f in over}
        parts, seen = [], set()
        for f, segments, by_box, _ in zip(*self._near(qx, qy, z)):
            x0, y0, x1, y1 = f.box
            if qx < x0 - r or qx > x1 + r or qy < y0 - r or qy > y1 + r:
                continue
            inside = f.index in over_ids or (by_box and f.contains(qx, qy))
            parts.append((f, segments, inside))
            seen.add(f.index)
        parts += [(f, (), True) for f in over if f.index not in seen]
        return parts

    @staticmethod
    def _here(at_start, z, floor):
        """The start sample, when the body stands where it says (it is what at(ta) would
        find there), else None."""
        if at_start is not None and at_start.floor is floor and at_start.z == z:
            return at_start
        return None

    def _landing_before(self, at, bad, good_sample, bad_sample):
        """Where the floor changes between the last free point and the first stopped one,
        the body gets onto the new floor before it is stopped (it is stopped only on it,
        once that is the floor just before it): the sample there, or None. ``bad_sample``,
        the sample at ``bad`` when known, often answers without looking again: stopped
        already from the old floor (whatever facets it looked at), or on the same floor."""
        def lands(sample):
            return sample is not None and sample.stop is None and sample.floor is not None \
                and good_sample.floor is not None \
                and sample.floor.piece != good_sample.floor.piece

        if bad_sample is not None and not lands(self._first_look(bad_sample)):
            return None
        sample = at(bad, single=True)
        return sample if lands(sample) else None

    def _precision(self, floor):
        """How close (grid units) a stop is pinned down on ``floor``."""
        slope = floor.slope * self._scale if floor is not None else 0.0
        world = REFINE if slope * REFINE <= REFINE_RISE else REFINE_RISE / slope
        return max(world, REFINE_LEAST) * self._scale

    def _narrow(self, at, only, stop, floor, px, py, dx, dy, good, bad, bad_sample, steps,
                good_free=None, stays=0.0):
        """Between ``good`` (free; ``good_free`` its free height, if known) and ``bad``
        (stopped; ``bad_sample`` the sample there, or None), the last free time within
        1 / ``steps`` (the precision of a stop, in the move's lengths) of the first
        stopped one (``stays``: up to this time a stop leaves the body where it stood,
        its eye too, so no narrowing for the eye goes there): at the times
        the geometry of what stopped the body changes, then by bisection, looking for a
        stop by the facets ``only`` (None: all). Returns (good, bad, stop, sample at good
        or None, sample at bad or None, verdict): verdict FREE when the sample at good was
        looked at in full and is free, OTHER when something else stops the body at the
        new ``bad``, else None."""
        step = 1.0 / steps
        # a stopped body stands a hair short of where its circle touches what stops it,
        # not on the touch (there the part is at the rim, and its free height under the
        # rounded head would crouch the body, though nothing is within the radius): a
        # hair away from it, so further back along a move that comes at it aslant (within
        # a quarter of the precision: no further looks for it), and at least two grid
        # units (a walkable facet's outline beside it is snapped to the grid: a box's top
        # beside its side may lie a unit nearer)
        away = max(BACKOFF * self._scale, SNAPPED)
        hair = min(away / _approach(stop, dx, dy), step / 4)
        good_sample, start = None, good
        earlier = None          # (time, free height) of the free look before the last

        def look(t):
            """The sample at t makes t the new good (True) or the new bad (False)."""
            nonlocal good, good_sample, bad, bad_sample, stop, earlier
            sample = at(t, only)
            if sample is None or sample.stop is not None:
                bad, bad_sample = t, sample
                if sample is not None:
                    stop = sample.stop
                return False
            if good_sample is not None:
                earlier = (good, good_sample.free)
            good, good_sample = t, sample
            return True

        def eye_settled():
            # the free height changes too little toward the stop for the eye to, by the
            # last two free looks: where the free height jumps at the stop (the next
            # tread under a slab, its band higher), no narrowing brings the two sides'
            # free heights together, and the free side's is the eye's already
            if earlier is None or good == earlier[0]:
                return False
            slope = abs(good_sample.free - earlier[1]) / (good - earlier[0])
            return slope * (bad - good) <= EQUAL_H / 4

        # where the body's circle touches the facet that blocks, or the foot's circle the
        # outline of the floor it leaves: the first such time it is stopped is the stop
        leaving = stop is None or stop.facet is None
        sliver = SLIVER_FLOOR * self._scale / math.hypot(dx, dy)
        for touch in self._stop_times(stop, floor, px, py, dx, dy, good, bad):
            touch -= hair
            if touch <= good or touch >= bad:
                continue
            if look(touch):
                # a foot's circle leaving the floor's outline is stopped just after it
                # touches it, or it is on the floor it steps onto there (a strip of
                # roof a step down, 2 mm wide before the drop), unless that is a sliver
                # passed over (SLIVER_FLOOR): look there before bisecting; the body's
                # circle touching a facet, a step on
                past = touch + (sliver if leaving else step)
                if past < bad and not look(past):
                    break
                continue
            if touch - step <= good:
                break           # stopped within a step of where it is free (against a wall)
            # where the body would stand: looked at in full, as the stop found must be
            before = at(touch - step)
            if before is None:
                break
            if before.stop is None:
                return touch - step, bad, stop, before, bad_sample, FREE
            if only is not None:
                return good, touch - step, before.stop, None, before, OTHER
            bad, stop, bad_sample = touch - step, before.stop, before
            break
        if good == start and good + step < bad:
            # no free time found past the start: pressed against what stops it, the body
            # is most often stopped right there
            look(good + step)
        while (bad - good) * steps > 1.0 + 1e-9:
            look((good + bad) / 2)
        # crouched where it is free, the eye goes with the free height (rule 7), which a
        # part coming into the band from above at the rim lowers fast (a wall leaning in
        # half a degree: 0.115 per millimetre): narrowed on until the free heights either
        # side of the stop are equal (a millimetre's stop would lower the eye 5 cm less),
        # then a hair back, as from a touch (a post's top, snapped, lies nearer than its
        # side: at the touch of the side it would crouch the body by 9 mm)
        narrowed = good

        def crouched_apart():
            # the free height on the free side, crouching the body, is more than a hair
            # over the stopped side's
            free = good_free if good_sample is None else good_sample.free
            return free is not None and bad_sample is not None and free < self._clear \
                and free - bad_sample.free > EQUAL_H

        while self._crouch and crouched_apart() and bad > stays and \
                (bad - good) * steps > 1.0 / CROUCH_REFINE and not eye_settled():
            look((good + bad) / 2)
        if good != narrowed and good - hair > start:
            back = at(good - hair, only)
            if back is not None and back.stop is None:
                good, good_sample = good - hair, back
        return good, bad, stop, good_sample, bad_sample, None

    def _stop_times(self, stop, floor, px, py, dx, dy, ta, tb):
        """Times in (ta, tb), ascending, where the body's circle touches the facet that
        stopped it (or, inside it from the start, comes nearer than it was), or its foot's
        circle the outline of the floor it leaves."""
        times = []
        if stop is not None and stop.facet is not None:
            times += rules.touch_times(stop.facet, px, py, dx, dy, ta, tb, self._radius)
            if stop.kept:
                times += rules.touch_times(stop.facet, px, py, dx, dy, ta, tb, stop.kept)
        if floor is not None and (stop is None or stop.facet is None):
            times += rules.touch_times(floor, px, py, dx, dy, ta, tb, self._foot)
        return sorted(t for t in times if ta < t < tb)

    def _body_sample(self, qx, qy, z_prev, held, only=None, since=None, came_on=None,
                     floor_here=None):
        """The rules at one point of a body's move, coming from floor height ``z_prev``
        (on facet ``came_on``, when known): a _Sample with the floor there, the free
        height, and a _Stop if the body may not be there; ``held`` ({facet: distance}) are
        the facets it is inside from its start (None: find them, at the start of a move).
        ``only``: look for a stop by these facets alone (pinning a stop down), besides the
        floor's. ``since``: the point the body came straight from (see _free_height).
        ``floor_here``: _floor_here at q from z_prev, when known."""
        kept = held or {}
        found = self._floor_here(qx, qy, z_prev, kept, came_on) if floor_here is None \
            else floor_here
        if isinstance(found, _Sample):
            return found
        parts, walk, z, floor, teleported = found
        base, base_r = self._bands(walk, qx, qy, z_prev, z, floor, came_on)
        if only is not None:
            ids = {f.index for f in only}       # a facet, or one face of it (a face view)
            parts = [part for part in parts if part[0].index in ids]
            # and rule 6 by them alone: what else held the body is judged by the look in
            # full the stop found is checked with (a guard's balusters: hundreds of faces)
            if held:
                held = {key: d for key, d in held.items()
                        if (key[0] if isinstance(key, tuple) else key) in ids}
        if since is not None:
            since = (*since, z_prev, came_on)
        free, stop, still = self._free_height(qx, qy, base, base_r, parts, held, since)
        sample = _Sample(z, floor, free, stop, still, teleported)
        sample.base_r = base_r
        for f, segments, inside in walk:
            if f is floor:
                sample.over = inside or f.contains(qx, qy)
                sample.outline = segments
        sample.settled = only is None and not held and not still and stop is None and \
            z == z_prev and not teleported and floor is self._floor
        return sample

    def _bands(self, walk, qx, qy, z_prev, z, floor, came_on=None):
        """(b, b_r) of rules 3 and 4 at q, on ``floor`` at height z coming from z_prev (on
        ``came_on``, when known); ``walk``: the floors near q (the body's parts). b is the
        higher of the floor at q and the floor just before q: where the floor goes on from
        the piece the body came on, a surface without a jump, that is the floor at q
        itself (down a ramp the look before, a quarter radius back, is higher)."""
        same = came_on is not None and floor is not None and floor.piece == came_on.piece
        base = z if same else max(z_prev, z)
        top = rules.reach_top(walk, qx, qy, self._radius, base + self._step, floor)[0]
        return base, base if top is None or top < base else top

    def _floor_here(self, qx, qy, z_prev, held, came_on=None):
        """(the body's parts at q, the floors among them, the floor's height and facet
        there, whether the body teleported onto it) coming from a floor at height z_prev
        (on ``came_on``, when known); or the _Sample where there is none (the model's
        edge, outside) or it is too far down (a drop), ``held`` its facets holding the
        body."""
        parts, walk, z, floor = self._floor_at(qx, qy, z_prev, came_on)
        teleported = False
        if z is None:
            if not self._leave:
                return _Sample(z_prev, None, math.inf, self._edge_stop(qx, qy, "edge", walk),
                               held)
            z, floor = rules.lowest_above(walk, qx, qy, self._foot)
            teleported = floor is not None
            if floor is None:
                return _Sample(z_prev, None, math.inf, None, held)
            parts = self._body_parts(qx, qy, z)     # its band is up there
        if self._drop is not None and z_prev - z > self._drop:
            return _Sample(z_prev, None, math.inf, self._edge_stop(qx, qy, "drop", walk), held)
        return parts, walk, z, floor, teleported

    def _floor_at(self, qx, qy, z_prev, came_on=None):
        """(the body's parts at q, the floors among them, and rule 5's floor: its height
        and facet, None where none is) coming from a floor at height z_prev (on
        ``came_on``, when known)."""
        parts = self._body_parts(qx, qy, z_prev)
        walk = [part for part in parts if self._is_floor(part[0])]
        limit = self._before(walk, qx, qy, z_prev, came_on) + self._step
        z, floor = rules.reach_top(walk, qx, qy, self._foot, limit, self._floor)
        return parts, walk, z, floor

    def _before(self, walk, qx, qy, z_prev, came_on):
        """The floor just before q (rule 1's z), coming from ``came_on`` at height z_prev:
        the highest that floor reaches under the foot at q, within a step of z_prev, or
        z_prev where the foot is off it. Up a slope it is higher than z_prev, a look
        back: what the foot may step onto is reckoned from it."""
        for f, segments, inside in walk:
            if f is came_on:
                return self._under_foot(f, segments, inside, qx, qy, z_prev)
        return z_prev

    def _under_foot(self, floor, segments, inside, qx, qy, z_prev):
        """The floor just before q coming from ``floor`` at height z_prev (see _before),
        its outline ``segments`` near q."""
        heights = rules.flat_range(floor, qx, qy, self._foot, segments, inside)
        return z_prev if heights is None else min(heights[1], z_prev + self._step)

    def _bands_at(self, qx, qy, z_prev, came_on):
        """_bands at q where the body comes straight from a floor at height z_prev, on
        ``came_on``; None where no floor is there."""
        _, walk, z, floor = self._floor_at(qx, qy, z_prev, came_on)
        return None if z is None else self._bands(walk, qx, qy, z_prev, z, floor, came_on)

    def _free_height(self, qx, qy, base, base_r, parts, held, since=None):
        """(least free height, the _Stop of the first facet in scene order that blocks or
        None, the facets the body is inside: {facet: distance}, those of ``held`` keeping
        their distance from the start) at q. ``held`` None: nothing holds the body yet.
        ``since``: (x, y, cells, floor height) where the body came straight from, free
        (None: q alone); a facet of ``held`` may come no nearer on the way from there
        either."""
        r, scale, knee = self._radius, self._scale, self._knee
        low = base_r + knee
        high = base_r + self._clear
        free, blocker, inside_of = math.inf, None, {}
        for f, segments, inside in parts:
            # every height a facet leaves is at least its lowest over b_r: one that cannot
            # lower the least free height found, nor block, needs no look (the railing on
            # the slab over a stair, above the slab's edge that crouches the body)
            least = f.zmin - base_r
            if least >= free and least >= self._block:
                continue
            g = math.inf
            # wholly under the knee or over the head, a facet is nowhere in the band
            reaches = f.zmax > low and f.zmin < high
            if not f.vertical:
                if inside:
                    h = f.height(qx, qy)
                    if h > base + knee:
                        g = h - base                       # rule 3, over the axis
                if reaches:
                    lowest, highest = rules.height_bounds(f, qx, qy, r)
                    reaches = highest > low and lowest < high
            if reaches:
                if f.vertical:
                    g = min(g, rules.vertical_free(f, qx, qy, r, scale, base_r, knee))
                else:
                    g = min(g, rules.flat_free(f, qx, qy, r, scale, base_r, knee, segments,
                                               inside))
            if g == math.inf:
                continue
            free = min(free, g)
            if g >= self._block:
                continue
            if held is None:
                # a facet of several faces holds by each (and is as near as the nearest):
                # only one of a single face, or whose faces the look misses, is looked
                # at whole (which, a big slab's, costs its whole outline)
                faces = self._face_distances(f, qx, qy, base, base_r)
                inside_of.update(faces)
                inside_of[f.index] = min(faces.values()) if faces else \
                    self._held_distance(f, qx, qy, base, base_r, segments, inside)
                continue
            start = held.get(f.index)
            # parts come in scene-face order: the first that blocks is the one reported,
            # and a blocked body needs no free height
            blocker = (f, segments, inside, g, start)
            if start is not None:
                inside_of[f.index] = start
                kept, face = self._faces_kept(f, qx, qy, base, base_r, held, since, inside_of)
                if kept or (kept is None and (
                        self._recedes(f.index, f, start, qx, qy, base, base_r) or
                        not self._nearer(f, qx, qy, base, base_r, segments, inside, since,
                                         start))):
                    blocker = None
                    continue
                if face is not None:            # that face stops it
                    view, inside, start = face
                    blocker = (view, view.segments, inside, g, start)
            break
        if blocker is None and held and since is not None:
            blocker = self._left_nearer(qx, qy, base, base_r, held, since, inside_of)
        stop = None
        if blocker is not None:
            f, segments, inside, g, kept = blocker
            # off it, its nearest outline part is near q (over it, the nearest may be far)
            nx, ny = rules.away(f, qx, qy, None if inside else segments)
            # how high above the feet the part is in the band (g is measured under the
            # rounded head, which says nothing of the step or the headroom)
            lowest = f.zmin if f.vertical else rules.height_bounds(f, qx, qy, r)[0]
            stop = _Stop(0.0, f, nx, ny, self._why(f, max(lowest, low) - base), kept)
        return free, stop, inside_of

    def _left_nearer(self, qx, qy, base, base_r, held, since, kept):
        """Rule 6 for what held the body at its start and is out of its band or radius at
        q (not ``kept``): it may not have come nearer on the way from ``since`` either (a
        column's face the body nears for a few millimetres, then leaves). The blocker
        (see _free_height) of the first that did, or None."""
        faced = {key[0] for key in held if isinstance(key, tuple)}
        for key, start in held.items():
            if key in kept or key in faced:
                continue
            f = self.cells.face_view(*key) if isinstance(key, tuple) else self.cells.facet(key)
            if self._recedes(key, f, start, qx, qy, base, base_r):
                continue
            inside = rules.over(f, qx, qy)
            if self._nearer(f, qx, qy, base, base_r, f.segments, inside, since, start,
                            math.inf):
                return f, f.segments, inside, math.inf, start
        return None

    def _band_distance(self, f, qx, qy, base, base_r, segments, inside):
        """Rule 6: how near q the part of f that breaks rule 3 or 4 is (rules.band_distance),
        kept for the last DISTANCES facets, points and bands: a held body pushing against
        what holds it looks at the same points frame after frame (where it stands, and
        where it pins its stop). A kept entry holds its facet and segments, so their ids
        in its key stay theirs."""
        key = (id(f), qx, qy, base, base_r, id(segments), inside)
        known = self._distances.get(key)
        if known is not None:
            return known[2]
        if len(self._distances) >= DISTANCES:
            self._distances.clear()
        d = rules.band_distance(f, qx, qy, self._radius, self._scale, base, base_r,
                                self._knee, self._block, segments, inside)
        self._distances[key] = (f, segments, d)
        return d

    def _held_distance(self, f, qx, qy, base, base_r, segments, inside):
        """_band_distance of a facet the free height has in the band; where the look
        misses its part there by a rounding, how near the facet is."""
        d = self._band_distance(f, qx, qy, base, base_r, segments, inside)
        return d if d < math.inf else rules.distance(f, qx, qy, inside, segments)

    def _face_distances(self, f, qx, qy, base, base_r, held=None):
        """{(facet, scene face): _band_distance} of the faces of a facet of several (see
        cells.face_views) whose part in the band is within the radius of q: rule 6 holds
        the body by each face. A face of ``held`` that recedes all the leg (_recedes) is
        not measured: None."""
        reach = self._radius + rules.TOUCHING
        found = {}
        for face, view in self.cells.face_views(f.index, qx - reach, qy - reach, qx + reach,
                                                qy + reach):
            key = (f.index, face)
            start = held.get(key) if held else None
            if start is not None and self._recedes(key, view, start, qx, qy, base, base_r):
                found[key] = None
                continue
            d = self._band_distance(view, qx, qy, base, base_r, view.segments,
                                    rules.over(view, qx, qy))
            if d < math.inf:
                found[key] = d
        return found

    def _recedes(self, key, f, start, qx, qy, base, base_r):
        """Rule 6 for the rest of the leg under way: whether held ``f`` (by ``key``, at
        ``start`` from the leg's start) comes no nearer anywhere on it past a probe's
        distance, as at q. Where the band is that of the start and f lies wholly under
        the head's rim (so the rounded head cuts none of it), the part of a convex f in
        the band is one convex region, and its distance along a straight way is a convex
        function: no nearer at the probe, it is no nearer anywhere after."""
        start_band = self._held[1].base_r if self._held is not None else None
        if base != base_r or base_r != start_band or self._leg is None:
            return False
        px, py, dx, dy = self._leg
        probe = PROBE * self._scale
        if (qx - px) ** 2 + (qy - py) ** 2 < probe * probe:
            return False
        known = self._receding.get(key)
        if known is None:
            known = self._receding[key] = self._moves_off(key, f, start, base_r, probe)
        return known

    def _moves_off(self, key, f, start, band, probe):
        """_recedes for held f from the leg's start on the band ``band``."""
        if f.zmax > band + self._block - self._radius / self._scale + RIM:
            return False
        convex = self._convex.get(key)
        if convex is None:
            convex = self._convex[key] = rules.convex(f.segments)
        if not convex:
            return False
        px, py, dx, dy = self._leg
        t = probe / math.hypot(dx, dy)
        x, y = px + t * dx, py + t * dy
        d = self._band_distance(f, x, y, band, band, f.segments, rules.over(f, x, y))
        return d >= start - NEARER * self._scale

    def _faces_kept(self, f, qx, qy, base, base_r, held, since, inside_of):
        """Rule 6 face by face, for a held facet of several faces: (True, None) where each
        face in the band at q held the body at its start and is no nearer (those go on
        holding it, into ``inside_of``); (False, (view, q over it, its start distance or
        None)) of the first that does not (a face of a wall coming within the radius stops
        a body walking along the face next to it); (None, None) where the facet is of one
        face, or the look finds none of its faces in the band (a rounding)."""
        found = self._face_distances(f, qx, qy, base, base_r, held)
        if not found:
            return None, None
        for key, here in found.items():
            start = held.get(key)
            if here is None:                    # receding all the leg
                inside_of[key] = start
                continue
            view = self.cells.face_view(*key)
            inside = rules.over(view, qx, qy)
            if start is None or self._nearer(view, qx, qy, base, base_r, view.segments,
                                             inside, since, start, here):
                return False, (view, inside, start)
            inside_of[key] = start
        return True, None

    def _nearer(self, f, qx, qy, base, base_r, segments, inside, since, start, here=None):
        """Rule 6: whether the part of f that holds the body (and is in the band at q) is
        nearer than ``start`` at q (``here``, when known), or was on the way from ``since``,
        where the way came nearest f (a wall the body stood within millimetres of is
        passed through between two looks)."""
        least = start - NEARER * self._scale
        if here is None:
            here = self._held_distance(f, qx, qy, base, base_r, segments, inside)
        if here < least:
            return True
        if since is None:
            return False
        ax, ay, mark, az, came_on = since
        length = math.hypot(qx - ax, qy - ay)

        def on_the_way(t, bands=(base, base_r)):
            px, py = ax + t * (qx - ax), ay + t * (qy - ay)
            return self._band_distance(f, px, py, *bands, f.segments, rules.over(f, px, py))

        # the way's ends are looks of their own, each against its own band; just past its
        # start, too (a part the move first nears, then leaves, stops it at once: in the
        # band there, as a look would see it), and between them where it comes nearest f
        # (q's band there). A way that comes no nearer f than ``start`` anywhere brings no
        # part of it nearer (the part in a band is of f): nothing to look at
        if not rules.path_within(f, ax, ay, qx, qy, inside, segments, least):
            return False
        if length > PROBE * self._scale:
            t = PROBE * self._scale / length
            bands = self._probe_bands(ax + t * (qx - ax), ay + t * (qy - ay), az, came_on,
                                      mark)
            if bands is not None and on_the_way(t, bands) < least:
                return True
        t = rules.nearest_on_path(f, ax, ay, qx, qy, segments)
        return 0 < t < 1 and on_the_way(t) < least

    def _probe_bands(self, px, py, z_prev, came_on, mark):
        """_bands_at the probe of a look's way, a few millimetres past its start, in the
        cells there (``mark``): the same for every facet that held the body, the last is
        kept."""
        key = (px, py, z_prev, came_on, mark, self.cells.version)
        if self._probed is None or self._probed[0] != key:
            here = (self._cell, self._faces, self._objects)
            self._cell, self._faces, self._objects = mark
            self._probed = (key, self._bands_at(px, py, z_prev, came_on))
            self._cell, self._faces, self._objects = here
        return self._probed[1]

    def _edge_stop(self, qx, qy, rule, walk):
        """The _Stop of leaving the floor at q, away from its outline; ``walk``: the
        floors near q (the body's parts), with their outline parts near it."""
        floor = self._floor
        if floor is None:
            return _Stop(0.0, None, 0.0, 0.0, Stop(rule))
        near = next((segments for f, segments, _ in walk if f is floor and segments), None)
        nx, ny = rules.away(floor, qx, qy, near, self._radius + NEAR_REACH[0] * self._unit)
        return _Stop(0.0, None, nx, ny, Stop(rule))

    def _remember_safe(self, qx, qy, sample):
        """After a free sample at q: the disk around q the body may walk in with nothing
        changing but its height on the floor's piece (the fast path). Small disks are looked
        for first, among few facets; a bigger one only where the small one was free, from
        near lists at hand or one new wider list a move: a frame makes few lists, however
        many it could use (the disk widens a move later)."""
        self._safe = None
        if sample.floor is None or sample.held:
            return
        widened = False
        for level in range(len(NEAR_REACH)):
            if level and self._near_key(qx, qy, sample.z, level) not in self._near_cache:
                if widened:
                    return
                widened = True
            reach = NEAR_REACH[level] * self._unit
            near = self._near(qx, qy, sample.z, level)
            if near is None:
                return          # crowded: the disk stays as small as it is
            room, ground = self._room(qx, qy, sample, reach, near)
            if room < reach:
                if room >= reach / 4:
                    self._safe = (self._cell, sample.floor.piece, qx, qy, room * 0.999, ground)
                return
            self._safe = (self._cell, sample.floor.piece, qx, qy, room * 0.999, ground)

    def _room(self, qx, qy, sample, reach, near):
        """(how far, up to ``reach``, the body may go from q before a facet could come
        under its foot or into its band; the facets of its floor's piece the foot may
        reach there, as (facet, segments, by box), or None when it is the floor facet
        alone). Over that disk the feet stay on the floor's piece (a walkable patch: a
        foot from its outline, off its creases) within the heights its facets have
        there: a facet matters if it may reach into the band there (whatever rule 4's
        b_r), or, being walkable and of another piece, may rise above the floor; the
        piece's own facets only where they may reach into the band."""
        floor, piece = sample.floor, sample.floor.piece
        r, foot = self._radius, self._foot
        mine = self._patch_near(qx, qy, floor, r + reach, near) \
            if self.cells.piece(piece).facet_count > 1 else ()
        # the heights the feet may have over the disk: the floor's plane there, and those
        # of the piece's other facets the foot may reach (rule 5: its highest over them)
        feet_lo = sample.z - floor.slope * reach
        feet_hi = sample.z + floor.slope * (r + reach)
        for f, _, _, d in mine:
            if f is not floor and d <= reach + foot:
                low, high = rules.height_bounds(f, qx, qy, reach + foot)
                feet_lo, feet_hi = min(feet_lo, low), max(feet_hi, high)
        band_lo = feet_lo + self._knee - EPS_H
        band_hi = feet_hi + self._step + self._clear
        floor_lo = feet_lo - EPS_H
        for p in self._objects:
            f = p.facet_at(qx, qy)
            if f.piece == piece:
                continue
            # over q: the heights it has within the disk (its outline, if near, is met below)
            low, high = rules.height_bounds(f, qx, qy, r + reach)
            if high > floor_lo and low < band_hi:
                return 0.0, None
        room = reach
        for f, segments, by_box, outline in zip(*near):
            x0, y0, x1, y1 = f.box
            if max(x0 - qx, qx - x1, y0 - qy, qy - y1) - r >= room:
                continue                       # too far to matter, whatever it is
            if f.piece == piece:
                room = min(room, distance_to(outline, qx, qy) - foot)
                continue
            if f.zmax <= floor_lo or f.zmin >= band_hi:
                continue                       # wholly under the feet or over the band
            if f.vertical:
                low, high = f.zmin, f.zmax
            else:
                low, high = rules.height_bounds(f, qx, qy, r + reach)
            if high > band_lo and low < band_hi:
                gap = r
            elif self._is_floor(f) and high > floor_lo and low < band_hi:
                gap = foot
            else:
                continue
            # a steep facet registered by its box may have q over it
            inside = by_box and f.contains(qx, qy)
            room = min(room, rules.distance(f, qx, qy, inside, segments) - gap)
            if room <= 0:
                return 0.0, None
        for f, _, _, d in mine:
            if f is not floor and rules.height_bounds(f, qx, qy, r + reach)[1] > band_lo:
                room = min(room, d - r)
        pad = room + foot + rules.TOUCHING
        ground = tuple((f, segments, by_box) for f, segments, by_box, d in mine if d <= pad)
        return room, ground if len(ground) > 1 else None

    @staticmethod
    def _patch_near(qx, qy, floor, reach, near):
        """[(facet, segments, by box, distance from q)] of the facets of the floor's
        piece within ``reach`` of q, in the near list's order (the floor at 0)."""
        mine = []
        for f, segments, by_box, _ in zip(*near):
            if f.piece != floor.piece:
                continue
            x0, y0, x1, y1 = f.box
            if f is floor:
                d = 0.0
            elif max(x0 - qx, qx - x1, y0 - qy, qy - y1) > reach:
                continue
            else:
                over = x0 <= qx <= x1 and y0 <= qy <= y1 and f.contains(qx, qy)
                d = 0.0 if over else distance_to(segments, qx, qy)
            if d <= reach:
                mine.append((f, segments, by_box, d))
        return mine


# ----- helpers on plain floats --------------------------------------------------------------
def _same_way(leg, sx, sy):
    """Whether a slide (sx, sy) from where ``leg`` (x0, y0, x1, y1) began is that leg
    but for a hair: what stopped it, met at another point, has a normal a hair off the
    one before (a crevice's rock face), and the slide along both is the same."""
    lx, ly = leg[2] - leg[0], leg[3] - leg[1]
    return math.hypot(sx - lx, sy - ly) <= SAME_LEG * math.hypot(lx, ly)


def _slide(rx, ry, pressed):
    """The rest (rx, ry) of a stopped move projected onto the boundary of the last
    obstacle of ``pressed``; where that goes into an earlier one, along that one's
    boundary instead. None in a corner: every way along goes into one of them."""
    nx, ny, into = pressed[-1]
    sx, sy = _along(rx, ry, nx, ny)
    for mx, my, was_into in reversed(pressed[:-1]):
        if (sx * mx + sy * my) * was_into > 0:
            sx, sy = _along(sx, sy, mx, my)
            if (sx * nx + sy * ny) * into > 0:
                return None
    return sx, sy


def _along(rx, ry, nx, ny):
    """(rx, ry) less its part along the normal (nx, ny)."""
    k = (rx * nx + ry * ny) / (nx * nx + ny * ny)
    return rx - k * nx, ry - k * ny


def _heights_over(f, xs, ys):
    """(least, greatest) height facet f can have over the polygon of corners xs, ys: its
    plane's extremes there (at corners) within the heights it reaches."""
    if f.vertical:
        return f.zmin, f.zmax
    planes = [f.plane(x, y) for x, y in zip(xs, ys)]
    return min(max(min(planes), f.zmin), f.zmax), max(min(max(planes), f.zmax), f.zmin)


def _box_distance(box, x, y):
    x0, y0, x1, y1 = box
    return math.hypot(max(x0 - x, 0.0, x - x1), max(y0 - y, 0.0, y - y1))


def _boxes_meet(a, b):
    return a[0] <= b[2] and a[2] >= b[0] and a[1] <= b[3] and a[3] >= b[1]


def _cuts(segments, px, py, dx, dy, ta, tb):
    """The parameters in (ta, tb) where the line p + t d crosses outline segments."""
    found = []
    for sx, sy, ex, ey in segments:
        fx, fy = ex - sx, ey - sy
        den = dx * fy - dy * fx
        if den == 0:
            continue
        t = ((sx - px) * fy - (sy - py) * fx) / den
        u = ((sx - px) * dy - (sy - py) * dx) / den
        if ta < t < tb and 0 <= u <= 1:
            found.append(t)
    return found


def _crossing_of(wall, px, py, dx, dy):
    """The t at which the line p + t d crosses the wall's (snapped) footprint, or None."""
    found = _cuts((wall.foot,), px, py, dx, dy, -math.inf, math.inf)
    return found[0] if found else None


def _segment_normal(segment):
    """(a, b): a normal of the segment (ax, ay, bx, by)."""
    ax, ay, bx, by = segment
    return by - ay, ax - bx


def _loose(facets):
    """The facets of loose pieces among ``facets``."""
    return frozenset(f for f in facets if f.loose)


def _outline_normal(facets, qx, qy):
    """(a, b): a normal of the outline segment of ``facets`` nearest q."""
    segments = [s for f in facets for s in f.segments]
    if not segments:
        return 0.0, 0.0
    return _segment_normal(min(segments, key=lambda s: point_segment(qx, qy, *s)[0]))


def _meeting(segments, box):
    """The segments (ax, ay, bx, by) whose boxes meet ``box`` (x0, y0, x1, y1)."""
    x0, y0, x1, y1 = box
    return tuple(s for s in segments if min(s[0], s[2]) <= x1 and max(s[0], s[2]) >= x0 and
                 min(s[1], s[3]) <= y1 and max(s[1], s[3]) >= y0)


def _within(segments, points, r):
    """Whether a segment of ``segments`` comes within r of one of ``points``."""
    return any(point_segment(qx, qy, *s)[0] < r for s in segments for qx, qy in points)


def _flat(rows):
    """``rows`` (or columns) of values one after another, in one tuple: a cache's entry.
    The garbage collector stops looking at a tuple of plain values once the tuples in it
    are untracked, one level of nesting a collection, and what it still looks at when
    the middle generation's collection passes it on counts toward the next full pass:
    nested, a walk's cache entries brought one on every 18,000 frames or so (tens of
    milliseconds in one frame)."""
    return tuple(chain.from_iterable(rows))


def _rows(flat, width):
    """The rows of ``width`` values of a ``_flat`` tuple."""
    return zip(*[iter(flat)] * width)


def _obstacles(facts):
    """(index, outline segments near, outline seen from above, box) of the facets that
    may stop the body, of a _near_facts entry."""
    return _rows(facts[2:2 + facts[1]], 4)


def _floors(facts):
    """(index, outline segments near, box, those of the segments on its piece's outline)
    of the floors of a _near_facts entry."""
    return _rows(facts[2 + facts[1]:], 4)


def _crowded(around, kind):
    """Whether the facets ``around`` (indices) are too many for a safe disk to look at."""
    if len(around) <= CROWDED:
        return False
    return len(around) > CROWDED_FLOORS or \
        sum(kind[f] != WALKABLE for f in around) > CROWDED


def _off_outlines(spans, px, py, dx, dy, unit, first_line, last_line):
    """The spans (t0, t1, facets over) of a move in a cell but those that lie on a
    facet's outline, where the facet taken for it need not be over it (nor its plane right
    there): shorter than a grid unit, or between two outlines (or the cell edges
    ``first_line``, ``last_line`` crossed at its ends: (a, b, c) or None) that lie within
    a grid unit of its middle (a walkable facet's, snapped to the grid, and a steep
    one's that is not, where the two meet: crossed at a slant, they lie more than a unit
    apart along the move). Their ends are looked at by the spans either side; none is
    left where all are such."""
    kept = []
    for k, (t0, t1, over) in enumerate(spans):
        if t1 - t0 < unit:
            continue
        if t1 - t0 > SLIVER * unit:         # a span that long is a span, however it lies
            kept.append((t0, t1, over))
            continue
        mx, my = px + (t0 + t1) / 2 * dx, py + (t0 + t1) / 2 * dy
        before = _changes_near(over, spans[k - 1][2], mx, my) if k > 0 else \
            _line_near(first_line, mx, my)
        after = _changes_near(over, spans[k + 1][2], mx, my) if k + 1 < len(spans) else \
            _line_near(last_line, mx, my)
        if not (before and after):
            kept.append((t0, t1, over))
    return kept


def _changes_near(over, beside, mx, my):
    """Whether the outline of a facet over one of two neighbouring spans and not the
    other lies within a grid unit of (mx, my)."""
    return any(distance_to(f.segments, mx, my) <= 1.0 for f in set(over) ^ set(beside))


def _line_near(line, mx, my):
    """Whether the line (a, b, c) (None: no line) lies within a grid unit of (mx, my)."""
    return line is not None and \
        abs(line[0] * mx + line[1] * my + line[2]) <= math.hypot(line[0], line[1])


def _approach(stop, dx, dy):
    """How fast a move (dx, dy) per unit of time comes at what ``stop`` points away from
    (its normal), along that normal; its speed where it does not come at it so (an edge's
    or a drop's stop points along the move: it has no normal to slide along)."""
    speed = math.hypot(dx, dy)
    if stop is None or stop.facet is None or not (stop.nx or stop.ny):
        return speed
    along = -(dx * stop.nx + dy * stop.ny) / math.hypot(stop.nx, stop.ny)
    return along if along > 0 else speed


def _still_held(held, released, t):
    """The facets of ``held`` (rule 6) that still hold the body at time t of a move, of
    those ``released`` (facet: the time from which it holds no more)."""
    if not released:
        return held
    return {k: d for k, d in held.items() if released.get(k, math.inf) > t}


def _near_segments(f, registered, whole):
    """The outline segments of f the index found near a point (all of a steep facet's,
    registered ``whole`` by its box); ``registered``: their positions, ascending."""
    if f.vertical:
        return ()
    if whole:
        return f.segments
    return tuple(map(f.segments.__getitem__, registered))


def _first_in_band(h0, hd, zmin, zmax, f0, fd, knee, clear, ta, tb):
    """First t in [ta, tb] where clamp(h0 + hd t) - (f0 + fd t) lies in (knee, clear)."""
    # the clamp makes h piecewise linear: split where it meets zmin and zmax
    cuts = [ta]
    if hd != 0:
        for z in (zmin, zmax):
            tz = (z - h0) / hd
            if ta < tz < tb:
                cuts.append(tz)
    cuts.sort()
    cuts.append(tb)
    for t0, t1 in zip(cuts, cuts[1:]):
        tm = (t0 + t1) / 2
        hm = h0 + hd * tm
        if hm < zmin:
            a0, ad = zmin - f0, -fd
        elif hm > zmax:
            a0, ad = zmax - f0, -fd
        else:
            a0, ad = h0 - f0, hd - fd
        t = _linear_enters(a0, ad, knee, clear, t0, t1)
        if t is not None:
            return t
    return None


def _linear_enters(a0, ad, lo, hi, t0, t1):
    """First t in [t0, t1] with lo < a0 + ad t < hi (the open band), or None."""
    v0 = a0 + ad * t0
    if lo < v0 < hi:
        return t0
    if ad > 0 and v0 <= lo:
        t = (lo - a0) / ad
    elif ad < 0 and v0 >= hi:
        t = (hi - a0) / ad
    else:
        return None
    # the band is open: the body stops at its boundary, just before entering it
    return max(t, t0) if t < t1 else None


def _first_above(h0, hd, zmin, zmax, f0, fd, ta, tb, step):
    """First t in [ta, tb] where a walkable face rises more than EPS_H above the floor: ta
    where it is above it there, by ``step`` at most (rule 1 takes it: two faces of a fold
    meeting on an edge, the point a hair from the edge after a stop there), or where one
    more than a step above comes down to a step above (a deck over a ramp, nearing it
    downhill: the point inside it from the start of the move steps up onto it)."""
    d0 = min(max(h0 + hd * ta, zmin), zmax) - (f0 + fd * ta)
    d1 = min(max(h0 + hd * tb, zmin), zmax) - (f0 + fd * tb)
    if d0 > step:
        if d1 > step:
            return None
        rel = hd - fd
        return tb if rel >= 0 else min(max(ta + (step - d0) / rel, ta), tb)
    if d0 > EPS_H:
        return ta
    if d1 <= EPS_H:
        return None
    rel = hd - fd
    if rel <= 0:
        return None
    t = ta + (EPS_H - d0) / rel
    return min(max(t, ta), tb)
