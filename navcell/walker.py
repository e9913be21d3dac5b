"""The walker: §3.3's traversal with the rules of RULES.md.

Inside one cell every height along a straight move is a linear function of the move's
parameter t, so the body-band rule (rule 3) and a face rising through the floor are found
exactly by solving for t. Leaving the cell crosses one cell edge: its vertical pieces are
tested at the crossing point and its flat pieces toggle the candidate set (exclusive-or).
The body radius (rule 4) is checked at sample points spaced at most radius / 3 apart and
refined by bisection; a cached disk that no obstacle reaches lets most frames skip it.
"""

import math

from .arguments import walker_move, walker_place
from .cells import UNRESOLVED

EPS_H = 1e-9          # height noise: a face must rise more than this to take over the floor
EQUAL_H = 0.001       # RULES.md: heights within this are equal (no step, no fall)
REFINE = 2e-7         # world units: how close a radius stop is pinned down (well under
                      # the tolerance a full and an incremental build agree within)
BACKOFF = 1e-6        # world units: a stopped body stands this far short of the stop
SNAP = 1.0            # grid units: how far snapping moves a face edge off the face itself
SAFE_REACH = 2.0      # radii: the most a cached obstacle-free disk may span
MAX_CROSSINGS = 100000
MAX_SLIDES = 4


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
    """The result of ``Walker.place`` or ``Walker.move``; ``stop`` says why a blocked move
    stopped (a ``Stop``; None when it was not blocked)."""

    __slots__ = ("x", "y", "z", "face", "event", "blocked_by", "cells_crossed", "eye", "stop")

    def __init__(self, x, y, z, face, event, blocked_by, cells_crossed, eye, stop=None):
        self.x, self.y, self.z = x, y, z
        self.face = face
        self.event = event
        self.blocked_by = blocked_by
        self.cells_crossed = cells_crossed
        self.eye = eye
        self.stop = stop

    def __repr__(self):
        return (f"Step(x={self.x:.4f}, y={self.y:.4f}, z={self.z:.4f}, face={self.face}, "
                f"event={self.event!r}, blocked_by={self.blocked_by}, "
                f"cells_crossed={self.cells_crossed})")


class _Stop(Exception):
    """Internal: the move stops at parameter t, stopped by a piece (or -1) along a normal;
    ``held`` when the body was already inside its radius of the piece where it started."""

    def __init__(self, t, piece, nx, ny, held=False):
        self.t, self.piece, self.nx, self.ny = t, piece, nx, ny
        self.held = held


# ----- walking a straight line through the cells ---------------------------------------
def exit_of(rec, px, py, tx, ty):
    """(t, line index) where the segment p -> t leaves the cell; t > 1 when it stays."""
    best_t, best = 2.0, -1
    for i, (a, b, c, positive) in enumerate(rec.lines):
        dt = a * tx + b * ty + c
        if (dt > 0) == positive:
            continue
        dp = a * px + b * py + c
        denom = dp - dt
        t = dp / denom if denom != 0 else 0.0
        t = 0.0 if t < 0.0 else (1.0 if t > 1.0 else t)
        if t < best_t:
            best_t, best = t, i
    return best_t, best


def crossing(rec, line, qx, qy):
    """(edge, neighbour cell) of the half-edge on ``line`` nearest to the point q."""
    a, b = rec.lines[line][0], rec.lines[line][1]
    s = (qy * a - qx * b) / math.hypot(a, b)
    best, best_gap = None, math.inf
    for t0, t1, edge, other in rec.crossings[line]:
        gap = t0 - s if s < t0 else (s - t1 if s > t1 else 0.0)
        if gap < best_gap:
            best, best_gap = (edge, other), gap
    return best


def faces_over(cells, gx, gy):
    """(cell, flat pieces over it) at a grid point, by traversal from outside (§3.3)."""
    ox, oy = cells.outside_point(gy)
    cell = cells.locate(ox, oy)
    faces = frozenset()
    px, py = ox, oy
    for _ in range(MAX_CROSSINGS):
        rec = cells.record(cell)
        t, line = exit_of(rec, px, py, gx, gy)
        if line < 0:
            return cell, faces
        qx, qy = px + t * (gx - px), py + t * (gy - py)
        edge, other = crossing(rec, line, qx, qy)
        if other < 0:
            return -1, frozenset()
        faces = faces ^ cells.edge_toggles(edge)
        cell, px, py = other, qx, qy
    raise RuntimeError(f"traversal to ({gx}, {gy}) did not end")


class Walker:
    """Follows the floor through a ``CellStructure`` by the rules of RULES.md."""

    def __init__(self, cells, avatar=None):
        self.cells = cells
        self.avatar = avatar = avatar or cells.avatar
        self._use_grid(cells.grid)
        self._step = avatar.step_height
        self._knee = avatar.knee
        self._clear = avatar.clearance
        self._drop = avatar.max_drop
        self._leave = avatar.leave_model
        self._min_nz = avatar.min_walkable_nz   # the walker's own avatar decides walkability
        self._gx = self._gy = 0.0
        self._z = 0.0
        self._cell = -1
        self._faces = frozenset()
        self._objects = ()
        self._floor = None
        self._safe = None        # (cell, floor, x, y, r): a disk no obstacle reaches into
        self._calm = {}
        self._near = {}
        self._placed = False
        self._version = cells.version
        self.held_away = None    # set by a move that the radius rule held at its start
        self.rises = []          # (from, to) of each step up the last move took

    def _use_grid(self, grid):
        self._grid = grid
        self._scale = grid.scale
        self._radius = self.avatar.radius * grid.scale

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
    def position(self):
        x, y = self._grid.to_world(self._gx, self._gy)
        return (x, y, self._z)

    def place(self, x, y, z=None):
        """Stand on the highest walkable face at (x, y) within a step of ``z`` (RULES.md)."""
        walker_place(self._grid, x, y, z)
        gx, gy = self._grid.to_grid(float(x), float(y))
        cell, faces = self.cells.faces_at(gx, gy)
        self._version = self.cells.version
        self._calm.clear()
        self._near.clear()
        self._set_cell(cell, faces)
        self._gx, self._gy = gx, gy
        heights = [(p.height(gx, gy), p) for p in self._objects if p.nz >= self._min_nz]
        event = "moved"
        if z is None:
            below = heights
        else:
            below = [hp for hp in heights if hp[0] <= float(z) + self._step]
        if below:
            self._z, self._floor = max(below, key=lambda hp: hp[0])
        elif heights:
            self._z, self._floor = min(heights, key=lambda hp: hp[0])
            event = "teleported"
        else:
            self._floor = None
            self._z = 0.0 if z is None else float(z)
            event = "outside"
        self._safe = None
        self._placed = True
        return self._result(event, None, 0)

    def snapshot(self):
        """The walker's whole state, for ``restore``: a search can try several moves from
        one place without placing the walker again."""
        return (self._gx, self._gy, self._z, self._cell, self._faces, self._objects,
                self._floor)

    def restore(self, state):
        self._gx, self._gy, self._z, self._cell, self._faces, self._objects, self._floor = \
            state
        self.held_away = None

    def stand(self, cell, faces, floor, x, y):
        """Stand on piece ``floor`` at (x, y) in ``cell`` whose flat pieces are ``faces``,
        without searching (for sweeps over a structure's cells); returns the walker."""
        self._set_cell(cell, faces)
        self._gx, self._gy = self._grid.to_grid(float(x), float(y))
        self._floor = floor
        self._z = floor.height(self._gx, self._gy)
        self._placed = True
        return self

    def fits(self):
        """True when nothing reaches into the body's band within its radius where it
        stands (rule 4): the body could stand here at all."""
        if self._radius <= 0:
            return True
        return self._radius_hit(self._gx, self._gy, self._floor_height(self._gx, self._gy)) \
            is None

    def escape(self, x, y):
        """Move as a point, ignoring the body's radius.

        For a walk controller whose body already stands inside its radius of an obstacle
        (after dropping off a ledge, say) and wants to walk away from it: RULES.md leaves
        such a body unable to move. ``held_away`` after a blocked ``move`` says which way
        is away. Every other move should use ``move``.
        """
        radius, self._radius = self._radius, 0.0
        try:
            return self.move(x, y)
        finally:
            self._radius = radius
            self._safe = None

    def move(self, x, y, slide=True):
        """Walk straight toward (x, y); see RULES.md for where it stops and why."""
        walker_move(self._grid, x, y, slide)
        if not self._placed:
            raise RuntimeError("Walker.move: place the walker first (Walker.place)")
        if self._version != self.cells.version:
            # the scene was edited: its cells and pieces are new; stand where we were
            x0, y0, z0 = self.position
            self._use_grid(self.cells.grid)
            self.place(x0, y0, z0)
        tx, ty = self._grid.to_grid(float(x), float(y))
        if self._floor is None and not self._leave:
            return self._result("blocked", -1, 0)   # rule 1: over no floor, nowhere to go
        if self.rises:
            self.rises = []
        fast = self._fast_move(tx, ty)
        if fast is not None:
            return fast
        self._flags = set()
        self._crossed = 0
        stop = self._advance(tx, ty)
        first = stop
        # the way out of a radius the body is already inside: away from the piece
        self.held_away = (stop.nx, stop.ny) if stop is not None and stop.held else None
        slides = 0
        while stop is not None and slide and slides < MAX_SLIDES:
            rx, ry = tx - self._gx, ty - self._gy
            nn = stop.nx * stop.nx + stop.ny * stop.ny
            if nn == 0:
                break
            k = (rx * stop.nx + ry * stop.ny) / nn
            sx, sy = rx - k * stop.nx, ry - k * stop.ny
            if sx * sx + sy * sy < 1e-12 * self._scale * self._scale:
                break
            tx, ty = self._gx + sx, self._gy + sy
            stop = self._advance(tx, ty)
            slides += 1
        if first is not None:
            return self._result("blocked", first.piece, self._crossed)
        for event in ("teleported", "fell", "stepped"):
            if event in self._flags:
                return self._result(event, None, self._crossed)
        return self._result("moved", None, self._crossed)

    # ----- results ----------------------------------------------------------------------
    def _result(self, event, blocker, crossed):
        x, y = self._grid.to_world(self._gx, self._gy)
        floor = self._floor
        if floor is None:
            face = -1
            if event != "blocked":
                event = "outside"
        else:
            face = floor.face
        stop = None
        if event == "blocked":
            blocked_by = -1 if blocker is None or blocker < 0 else self.cells.piece(blocker).face
            stop = Stop("edge" if blocked_by < 0 else "wall")
        else:
            blocked_by = None
        return Step(x, y, self._z, face, event, blocked_by, crossed, self.avatar.eye_height,
                    stop)

    # ----- state ------------------------------------------------------------------------
    def _set_cell(self, cell, faces):
        self._cell = cell
        self._faces = faces
        piece = self.cells.piece
        self._objects = tuple(_in_face_order(piece(p) for p in faces))

    def _floor_height(self, gx, gy):
        return self._floor.height(gx, gy) if self._floor is not None else self._z

    # ----- the fast path: one point-in-cell test --------------------------------------
    def _fast_move(self, tx, ty):
        cell = self._cell
        if cell < 0:
            return None
        rec = self.cells.record(cell)
        for a, b, c, positive in rec.lines:
            if (a * tx + b * ty + c > 0) != positive:
                return None
        floor = self._floor
        key = (cell, floor, self._z if floor is None else None)
        calm = self._calm.get(key)
        if calm is None:
            calm = self._calm[key] = self._cell_is_calm(rec, floor)
        if not calm:
            return None
        if self._radius > 0 and not self._is_safe(tx, ty):
            return None
        self._gx, self._gy = tx, ty
        if floor is not None:
            self._z = floor.height(tx, ty)
        return self._result("moved", None, 0)

    def _cell_is_calm(self, rec, floor):
        """True when nothing over the cell can rise through the floor or enter the band."""
        xs, ys = rec.xs, rec.ys
        for p in self._objects:
            if p is floor:
                continue
            d = [p.height(x, y) - (floor.height(x, y) if floor else self._z)
                 for x, y in zip(xs, ys)]
            lo, hi = min(d), max(d)
            if hi > self._knee and lo < self._clear:
                return False
            if p.nz >= self._min_nz and lo <= EPS_H < hi:
                return False
        return True

    # ----- moving -------------------------------------------------------------------------
    def _advance(self, tx, ty):
        """Move straight toward (tx, ty) in grid units; the _Stop that ended it, or None."""
        px, py = self._gx, self._gy
        dx, dy = tx - px, ty - py
        t = 0.0
        cells = self.cells
        length = math.hypot(dx, dy)
        backoff = BACKOFF * self._scale / length if length > 0 else 0.0
        for _ in range(MAX_CROSSINGS):
            if self._cell < 0:
                return _Stop(0.0, -1, dx, dy)
            rec = cells.record(self._cell)
            t_exit, line = exit_of(rec, px, py, tx, ty) if t == 0.0 else \
                exit_of(rec, px + t * dx, py + t * dy, tx, ty)
            if line >= 0:
                t_exit = t + (1.0 - t) * t_exit
            t_end = 1.0 if line < 0 else t_exit
            try:
                self._scan(px, py, dx, dy, t, t_end)
                if line < 0:
                    self._settle(tx, ty)
                    return None
                qx, qy = px + t_exit * dx, py + t_exit * dy
                edge, other = crossing(rec, line, qx, qy)
                a, b = rec.lines[line][0], rec.lines[line][1]
                self._cross(edge, other, qx, qy, t_exit, a, b)
            except _Stop as stop:
                # stand a hair short of the stop, so a slide along it starts in free space,
                # but never back across the edge into the cell before (t: where this one
                # was entered; the state is this cell's)
                t_stop = max(stop.t - backoff, t)
                self._settle(px + t_stop * dx, py + t_stop * dy)
                return stop
            self._crossed += 1
            t = t_exit
        raise RuntimeError("move crossed too many cells")

    def _settle(self, gx, gy):
        self._gx, self._gy = gx, gy
        if self._floor is not None:
            self._z = self._floor.height(gx, gy)

    # ----- inside one cell ----------------------------------------------------------------
    def _scan(self, px, py, dx, dy, ta, tb):
        """Apply rules 1, 3 and 4 continuously for t in [ta, tb] inside the current cell."""
        for _ in range(4 * len(self._objects) + 4):
            event = self._first_event(px, py, dx, dy, ta, tb)
            t_limit = tb if event is None else event[0]
            if self._radius > 0:
                self._radius_scan(px, py, dx, dy, ta, t_limit)
            if event is None:
                return
            t, piece, nx, ny = event
            if piece.nz >= self._min_nz and nx is None:
                self._floor = piece          # a face rising through the floor takes over
                ta = t
                continue
            raise _Stop(t, piece.index, nx, ny)

    def _first_event(self, px, py, dx, dy, ta, tb):
        """The first (t, piece, nx, ny) in [ta, tb]: band entry, or a walkable face rising
        above the floor (nx None). None when nothing happens."""
        floor = self._floor
        if floor is None:
            f0, fd, fgx, fgy = self._z, 0.0, 0.0, 0.0
        else:
            f0 = floor.z0 + floor.gx * (px - floor.x0) + floor.gy * (py - floor.y0)
            fd = floor.gx * dx + floor.gy * dy
            fgx, fgy = floor.gx, floor.gy
        knee, clear = self._knee, self._clear
        best = None
        for p in self._objects:
            if p is floor:
                continue
            h0 = p.z0 + p.gx * (px - p.x0) + p.gy * (py - p.y0)
            hd = p.gx * dx + p.gy * dy
            limit = tb if best is None else best[0]
            t = _first_in_band(h0, hd, p.zmin, p.zmax, f0, fd, knee, clear, ta, limit)
            if t is not None and (best is None or t < best[0]):
                best = (t, p, p.gx - fgx, p.gy - fgy)
            if p.nz >= self._min_nz:
                t = _first_above(h0, hd, p.zmin, p.zmax, f0, fd, ta, limit)
                if t is not None and (best is None or t < best[0]):
                    best = (t, p, None, None)
        return best

    # ----- crossing a cell edge -------------------------------------------------------------
    def _cross(self, edge, other, qx, qy, t, a, b):
        cells = self.cells
        if other < 0:
            if other != UNRESOLVED:
                raise _Stop(t, -1, a, b)      # the root cell's border: the end of the world
            other = cells.resolve(edge, qx, qy)
        faces = self._faces ^ cells.edge_toggles(edge)
        verticals = cells.edge_verticals(edge)
        piece = cells.piece
        flat = _in_face_order(piece(i) for i in faces)
        walkable = [(p.height(qx, qy), p) for p in flat if p.nz >= self._min_nz]
        z0 = self._floor_height(qx, qy)
        floor, z = self._landing(walkable, z0, t, a, b)
        base = max(z0, z)
        while True:
            self._band_at_crossing(flat, verticals, qx, qy, base, floor, t, a, b)
            if floor is None:
                break
            # just past the edge the floor is again the highest within a step: cascade
            higher = [hp for hp in walkable if z + EPS_H < hp[0] <= z + self._step]
            if not higher:
                break
            z, floor = max(higher, key=lambda hp: hp[0])
            base = z
        self._set_cell(other, faces)
        self._floor = floor
        self._z = z
        if self._landed_event is not None:
            self._flags.add(self._landed_event)
        if z - z0 > EQUAL_H:
            self._flags.add("stepped")
            self.rises.append((z0, z))
        elif z0 - z > EQUAL_H:
            self._flags.add("fell")

    def _landing(self, walkable, z0, t, a, b):
        """Rule 1 (and 2, 4, 5 of §3.3) at a crossing: the new floor and its height."""
        self._landed_event = None
        reach = [hp for hp in walkable if hp[0] <= z0 + self._step]
        if reach:
            z, floor = max(reach, key=lambda hp: hp[0])
            if self._drop is not None and z0 - z > self._drop:
                raise _Stop(t, -1, a, b)
            return floor, z
        if not self._leave:
            raise _Stop(t, -1, a, b)
        if walkable:
            z, floor = min(walkable, key=lambda hp: hp[0])
            self._landed_event = "teleported"
            return floor, z
        return None, z0

    def _band_at_crossing(self, flat, verticals, qx, qy, base, floor, t, a, b):
        lo, hi = base + self._knee, base + self._clear
        for p in flat:
            if p is not floor and lo < p.height(qx, qy) < hi:
                raise _Stop(t, p.index, a, b)
        for p in verticals:
            s = (qx - p.x0) * p.ux + (qy - p.y0) * p.uy
            if _ring_meets_box(p.ring, s, s, lo, hi):
                raise _Stop(t, p.index, a, b)

    # ----- rule 4: the body's radius --------------------------------------------------------
    def _radius_scan(self, px, py, dx, dy, ta, tb):
        """Sample [ta, tb] for rule 4; raise _Stop at the first point that breaks it."""
        length = math.hypot(dx, dy)
        spacing = self._radius / 3.0
        count = max(1, int(math.ceil((tb - ta) * length / spacing))) if length > 0 else 1
        ok = None
        for i in range(count + 1):
            t = ta + (tb - ta) * i / count
            qx, qy = px + t * dx, py + t * dy
            if self._is_safe(qx, qy):
                ok = t
                continue
            hit = self._radius_hit(qx, qy, self._floor_height(qx, qy))
            if hit is None:
                ok = t
                continue
            if ok is None:
                raise _Stop(t, hit[0], hit[1], hit[2], held=t == 0.0)
            bad = t
            while (bad - ok) * length > REFINE * self._scale:
                mid = (ok + bad) / 2
                mx, my = px + mid * dx, py + mid * dy
                mid_hit = self._radius_hit(mx, my, self._floor_height(mx, my))
                if mid_hit is None:
                    ok = mid
                else:
                    # the way out is the one at the stop, not at the sample that found it
                    bad, hit = mid, mid_hit
            raise _Stop(ok, hit[0], hit[1], hit[2])

    def _is_safe(self, qx, qy):
        safe = self._safe
        if safe is None or safe[0] != self._cell or safe[1] is not self._floor:
            return False
        dx, dy = qx - safe[2], qy - safe[3]
        return dx * dx + dy * dy < safe[4] * safe[4]

    def _radius_hit(self, qx, qy, b):
        """(piece, nx, ny) of a piece within the radius that reaches into the band."""
        r = self._radius
        step = self._step
        min_nz = self._min_nz
        # every piece that can matter here or for the obstacle-free disk below
        near = self._near_pieces().around(qx, qy, r * (1.0 + SAFE_REACH))
        top = b
        for p in near:
            if not p.vertical and p.nz >= min_nz and p.zmax > b and p.zmin <= b + step:
                rng = _flat_range_in_disk(p, qx, qy, r)
                if rng is not None and rng[0] <= b + step:
                    top = max(top, min(rng[1], b + step))
        lo, hi = top + self._knee, top + self._clear
        for p in near:
            if p.zmax <= lo or p.zmin >= hi:
                continue
            if not p.vertical:
                if _distance_to_ring(p.xs, p.ys, qx, qy) < r:
                    rng = _flat_range_in_disk(p, qx, qy, r)
                    if rng is not None and rng[1] > lo and rng[0] < hi:
                        nx, ny = _away_from_flat(p, qx, qy)
                        return p.index, nx, ny
            else:
                s, sc, gap = _segment_param_distance(p, qx, qy)
                if gap < r:
                    # the disk meets the wall's line over s +- half: from the distance to
                    # the line, not to the segment (they differ past the wall's ends)
                    across = (qx - p.x0) * -p.uy + (qy - p.y0) * p.ux
                    half = math.sqrt(max(r * r - across * across, 0.0))
                    if _ring_meets_box(p.ring, s - half, s + half, lo, hi):
                        nx, ny = qx - (p.x0 + p.ux * sc), qy - (p.y0 + p.uy * sc)
                        if gap <= SNAP:     # on the wall, as far as snapping can tell
                            nx, ny = self._into_cell(qx, qy, -p.uy, p.ux)
                        return p.index, nx, ny
        for reach in (SAFE_REACH * r, SAFE_REACH * r / 8):
            safe = self._clear_reach(qx, qy, b, near, reach)
            if safe > reach / 4:
                self._safe = (self._cell, self._floor, qx, qy, safe)
                break
        return None

    def _clear_reach(self, qx, qy, b, near, reach):
        """How far (at most ``reach``) the body may go from q on this floor before any
        piece could come within its radius inside its band."""
        r = self._radius
        floor = self._floor
        sway = 0.0 if floor is None else math.hypot(floor.gx, floor.gy) * reach
        # the widest band over the disk: b may change by sway, b_r adds up to a step
        lo, hi = b - sway + self._knee, b + sway + self._step + self._clear
        nearest = math.inf
        for p in near:
            if p.zmax <= lo or p.zmin >= hi:
                continue
            if not p.vertical:
                rng = _flat_range_in_disk(p, qx, qy, r + reach)
                if rng is None or rng[1] <= lo or rng[0] >= hi:
                    continue
                gap = _distance_to_ring(p.xs, p.ys, qx, qy)
            else:
                gap = _segment_param_distance(p, qx, qy)[2]
            if gap < nearest:
                nearest = gap
        return min(nearest - r, reach) * 0.999

    def _into_cell(self, qx, qy, nx, ny):
        """The direction (nx, ny) or its opposite, whichever points from q into the
        current cell: 'away' from a wall the body stands on."""
        rec = self.cells.record(self._cell)
        cx, cy = sum(rec.xs) / len(rec.xs), sum(rec.ys) / len(rec.ys)
        return (nx, ny) if (cx - qx) * nx + (cy - qy) * ny >= 0 else (-nx, -ny)

    def _near_pieces(self):
        """Every piece whose projection may come within the radius of the current cell."""
        cell = self._cell
        near = self._near.get(cell)
        if near is None:
            near = self._near[cell] = _near_pieces(self.cells, cell, self._faces, self._radius)
        return near


# ----- helpers on plain floats --------------------------------------------------------------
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


def _first_above(h0, hd, zmin, zmax, f0, fd, ta, tb):
    """First t in (ta, tb] where a walkable face rises more than EPS_H above the floor."""
    d0 = min(max(h0 + hd * ta, zmin), zmax) - (f0 + fd * ta)
    if d0 > EPS_H:
        return None
    d1 = min(max(h0 + hd * tb, zmin), zmax) - (f0 + fd * tb)
    if d1 <= EPS_H:
        return None
    rel = hd - fd
    if rel <= 0:
        return None
    t = ta + (EPS_H - d0) / rel
    return min(max(t, ta), tb)


def _ring_meets_box(ring, s0, s1, lo, hi):
    """Does a closed (s, z) ring reach into the box s in [s0, s1], z in (lo, hi)?"""
    n = len(ring)
    for i in range(n):
        sa, za = ring[i]
        sb, zb = ring[(i + 1) % n]
        if sa == sb:
            if s0 <= sa <= s1 and max(za, zb) > lo and min(za, zb) < hi:
                return True
            continue
        u0 = (s0 - sa) / (sb - sa)
        u1 = (s1 - sa) / (sb - sa)
        if u0 > u1:
            u0, u1 = u1, u0
        u0, u1 = max(u0, 0.0), min(u1, 1.0)
        if u0 > u1:
            continue
        z0, z1 = za + (zb - za) * u0, za + (zb - za) * u1
        if max(z0, z1) > lo and min(z0, z1) < hi:
            return True
    return _inside_ring(ring, (s0 + s1) / 2, (lo + hi) / 2)


def _inside_ring(ring, x, y):
    inside = False
    n = len(ring)
    for i in range(n):
        xa, ya = ring[i]
        xb, yb = ring[(i + 1) % n]
        if (ya > y) != (yb > y) and x < xa + (y - ya) * (xb - xa) / (yb - ya):
            inside = not inside
    return inside


def _inside_xy(xs, ys, x, y):
    return _inside_ring(tuple(zip(xs, ys)), x, y)


def _flat_range_in_disk(p, qx, qy, r):
    """[lo, hi] of a flat piece's heights over its projection within the disk, or None."""
    xs, ys = p.xs, p.ys
    n = len(xs)
    heights = []
    rr = r * r
    for i in range(n):
        ax, ay = xs[i], ys[i]
        bx, by = xs[(i + 1) % n], ys[(i + 1) % n]
        ex, ey = bx - ax, by - ay
        fx, fy = ax - qx, ay - qy
        aa = ex * ex + ey * ey
        if aa == 0:
            continue
        bb = 2 * (fx * ex + fy * ey)
        cc = fx * fx + fy * fy - rr
        disc = bb * bb - 4 * aa * cc
        if disc < 0:
            continue
        root = math.sqrt(disc)
        u0 = max((-bb - root) / (2 * aa), 0.0)
        u1 = min((-bb + root) / (2 * aa), 1.0)
        if u0 > u1:
            continue
        heights.append(p.height(ax + ex * u0, ay + ey * u0))
        heights.append(p.height(ax + ex * u1, ay + ey * u1))
    inside = _inside_xy(xs, ys, qx, qy)
    if inside:
        heights.append(p.height(qx, qy))
        g = math.hypot(p.gx, p.gy)
        if g > 0:
            ux, uy = p.gx / g * r, p.gy / g * r
            for sx, sy in ((qx + ux, qy + uy), (qx - ux, qy - uy)):
                if _inside_xy(xs, ys, sx, sy):
                    heights.append(p.height(sx, sy))
    if not heights:
        return None
    return min(heights), max(heights)


def _distance_to_ring(xs, ys, qx, qy):
    if _inside_xy(xs, ys, qx, qy):
        return 0.0
    n = len(xs)
    return min(_point_segment(qx, qy, xs[i], ys[i], xs[(i + 1) % n], ys[(i + 1) % n])
               for i in range(n))


def _point_segment(qx, qy, ax, ay, bx, by):
    ex, ey = bx - ax, by - ay
    aa = ex * ex + ey * ey
    u = 0.0 if aa == 0 else min(max(((qx - ax) * ex + (qy - ay) * ey) / aa, 0.0), 1.0)
    return math.hypot(qx - ax - u * ex, qy - ay - u * ey)


def _away_from_flat(p, qx, qy):
    """A horizontal direction pointing from a flat piece's nearest boundary toward q."""
    xs, ys = p.xs, p.ys
    n = len(xs)
    best, direction = math.inf, (p.gx, p.gy)
    for i in range(n):
        ax, ay, bx, by = xs[i], ys[i], xs[(i + 1) % n], ys[(i + 1) % n]
        ex, ey = bx - ax, by - ay
        aa = ex * ex + ey * ey
        if aa == 0:
            continue
        u = min(max(((qx - ax) * ex + (qy - ay) * ey) / aa, 0.0), 1.0)
        cx, cy = ax + u * ex, ay + u * ey
        d = math.hypot(qx - cx, qy - cy)
        if d < best:
            best = d
            direction = (qx - cx, qy - cy) if d > 0 else (-ey, ex)
    return direction


def _segment_param_distance(p, qx, qy):
    """(s of q along a vertical piece, s of the segment's point nearest q, and the
    horizontal distance between the two)."""
    s = (qx - p.x0) * p.ux + (qy - p.y0) * p.uy
    sc = min(max(s, p.smin), p.smax)
    return s, sc, math.hypot(qx - (p.x0 + p.ux * sc), qy - (p.y0 + p.uy * sc))


class NearPieces:
    """The pieces near a cell, bucketed on a grid of squares ``size`` across, so that a
    question about one point looks only at the pieces around it. Pieces too big for the
    buckets (a whole floor) are always looked at."""

    SPAN = 16      # buckets a piece may cover in each axis before it is always looked at

    def __init__(self, pieces, size):
        self.size = size
        self.always = []
        self.buckets = {}
        for p in pieces:
            x0, y0, x1, y1 = _piece_box(p)
            i0, i1 = math.floor(x0 / size), math.floor(x1 / size)
            j0, j1 = math.floor(y0 / size), math.floor(y1 / size)
            if i1 - i0 >= self.SPAN or j1 - j0 >= self.SPAN:
                self.always.append(p)
                continue
            for i in range(i0, i1 + 1):
                for j in range(j0, j1 + 1):
                    self.buckets.setdefault((i, j), []).append(p)

    def around(self, qx, qy, reach):
        """The pieces whose boxes may come within ``reach`` of q, by piece index."""
        size = self.size
        found = {p.index: p for p in self.always}
        for i in range(math.floor((qx - reach) / size), math.floor((qx + reach) / size) + 1):
            for j in range(math.floor((qy - reach) / size),
                           math.floor((qy + reach) / size) + 1):
                for p in self.buckets.get((i, j), ()):
                    found[p.index] = p
        return _in_face_order(found.values())


def _in_face_order(pieces):
    """Pieces by scene face (then piece): when two stop a move at once, the one reported
    is the same whatever the cells, full or incremental, and however pieces are numbered."""
    return sorted(pieces, key=lambda p: (p.face, p.index))


def _piece_box(p):
    if p.vertical:
        xa, ya = p.x0 + p.ux * p.smin, p.y0 + p.uy * p.smin
        xb, yb = p.x0 + p.ux * p.smax, p.y0 + p.uy * p.smax
        return min(xa, xb), min(ya, yb), max(xa, xb), max(ya, yb)
    return min(p.xs), min(p.ys), max(p.xs), max(p.ys)


def _near_pieces(cells, cell, faces, radius):
    """Breadth-first over cells within ``radius`` of ``cell``: their flat pieces (by
    exclusive-or along the search) and the vertical pieces on their edges."""
    home = cells.record(cell)

    def close(outline):
        return _polygon_gap(home, outline) <= radius

    seen = {cell: faces}
    found = set(faces)
    queue = [cell]
    while queue:
        c = queue.pop()
        for edge, other in cells.neighbours(cells.record(c), close):
            found.update(cells.edge_verticals_ids(edge))
            if other < 0 or other in seen:
                continue
            # the outline is enough to tell: a record is made only for cells searched
            if _polygon_gap(home, cells.outline(other)) > radius:
                continue
            seen[other] = seen[c] ^ cells.edge_toggles(edge)
            found.update(seen[other])
            queue.append(other)
    piece = cells.piece
    return NearPieces([piece(i) for i in sorted(found)], max(2.0 * radius, 1.0))


def _polygon_gap(a, b):
    """Distance between two convex cells (records or outlines: .xs, .ys) that do not
    overlap (0 when they touch)."""
    best = math.inf
    for p, q in ((a, b), (b, a)):
        n = len(q.xs)
        for x, y in zip(p.xs, p.ys):
            for i in range(n):
                d = _point_segment(x, y, q.xs[i], q.ys[i], q.xs[(i + 1) % n], q.ys[(i + 1) % n])
                if d < best:
                    best = d
    return best
