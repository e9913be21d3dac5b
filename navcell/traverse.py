"""Straight lines through the cells (§3.3): where a segment leaves a cell, which half-edge
it crosses there, and the pieces over a point by a traversal from outside."""

import math

MAX_CROSSINGS = 100000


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


def contains(rec, x, y):
    """Is the point inside the cell (on an edge: on its line's negative side)?"""
    for a, b, c, positive in rec.lines:
        if (a * x + b * y + c > 0) != positive:
            return False
    return True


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
    """(cell, walkable pieces over it) at a grid point, by traversal from outside (§3.3);
    (-1, empty) off the root cell."""
    ox, oy = cells.outside_point(gy)
    cell = cells.cell_at(ox, oy)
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
            other = cells.resolve(edge, qx, qy) if other == UNRESOLVED else other
            if other < 0:
                return -1, frozenset()
        faces = faces ^ cells.edge_toggles(edge)
        cell, px, py = other, qx, qy
    raise RuntimeError(f"traversal to ({gx}, {gy}) did not end")


UNRESOLVED = -3    # a record's neighbour not looked up yet (incremental builds)
