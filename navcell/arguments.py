"""Checks of the arguments of the public API: a bad one is a ``ValueError`` naming it, or
a ``WrongType`` (both a ``TypeError`` and a ``ValueError``) when it is not even the right
kind of thing.

What coordinates may be: the snapping grid puts 2^24 units across the scene and keeps
its lines' coefficients in int64, so any finite extent could be gridded; the limits come
from the float64 arithmetic around it. World coordinates stay within ``MAX_COORDINATE``
(products of two, as in face normals, stay far from overflow), and a point given to a
walker stays within ``WALK_LIMIT`` grid units of the grid's origin (beyond the structure's
outer cells nothing changes: such a point is outside, a move there stops at the edge).
"""

import math
import numbers

import numpy as np

MAX_COORDINATE = 1e15        # scene units: the largest |x|, |y|, |z| of a vertex or point
WALK_LIMIT = 2.0 ** 40       # grid units from the grid's origin: where a walker may aim


class WrongType(TypeError, ValueError):
    """An argument of the wrong kind: a ``TypeError``, and a ``ValueError`` too, because
    the API promises ``ValueError`` for every bad input."""


def real(where, name, value, what="must be a number"):
    """``value`` as a float: a real number (not a bool, a string or a complex)."""
    if type(value) is float:
        return value
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise WrongType(f"{where}: {name} {what}, got {value!r:.60}")
    try:
        return float(value)
    except OverflowError:
        raise ValueError(f"{where}: {name} = {value} is too large") from None


def coordinate(where, name, value):
    """A finite world coordinate within +-MAX_COORDINATE."""
    v = real(where, name, value)
    if not -MAX_COORDINATE <= v <= MAX_COORDINATE:
        raise ValueError(f"{where}: {name} must be a finite coordinate within "
                         f"+-{MAX_COORDINATE:g}, got {v!r}")
    return v


def integer(where, name, value, lo=-2 ** 63, hi=2 ** 63 - 1):
    """``value`` as an int in [lo, hi] (int64 unless told): not a bool or a float."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise WrongType(f"{where}: {name} must be an integer, got {value!r}")
    v = int(value)
    if not lo <= v <= hi:
        raise ValueError(f"{where}: {name} = {v} is outside {lo}..{hi}")
    return v


def flag(where, name, value):
    if not isinstance(value, (bool, np.bool_)):
        raise WrongType(f"{where}: {name} must be True or False, got {value!r}")
    return bool(value)


def walker_place(grid, x, y, z):
    """Check the arguments of ``Walker.place``."""
    _walker_point("Walker.place", grid, x, y)
    if z is not None:
        coordinate("Walker.place", "z", z)


def walker_move(grid, x, y, slide):
    """Check the arguments of ``Walker.move`` (once a frame: the usual case is quick)."""
    _walker_point("Walker.move", grid, x, y)
    if slide is not True and slide is not False:
        flag("Walker.move", "slide", slide)


def _walker_point(where, grid, x, y):
    """Numbers within what the structure's grid can represent."""
    if type(x) is not float or type(y) is not float:
        x, y = (real(where, name, v, "must be a number (coordinates are numbers)")
                for name, v in (("x", x), ("y", y)))
    gx, gy = grid.to_grid(x, y)
    # written so that NaN fails too
    if not (-WALK_LIMIT <= gx <= WALK_LIMIT and -WALK_LIMIT <= gy <= WALK_LIMIT):
        if not (math.isfinite(x) and math.isfinite(y)):
            raise ValueError(f"{where}: coordinates must be finite, got ({x!r}, {y!r})")
        reach = WALK_LIMIT / grid.scale
        raise ValueError(
            f"{where}: ({x!r}, {y!r}) is beyond what this structure's grid can represent: "
            f"x and y within {reach:.4g} scene units of ({grid.origin_x:.6g}, "
            f"{grid.origin_y:.6g}) (2^40 grid units of 1/{grid.scale:g})")


def described(value):
    """A value as an error message shows it: its type and a short repr."""
    return "None" if value is None else f"{type(value).__name__} {value!r:.60}"
