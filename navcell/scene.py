"""Scene input and avatar parameters, with the checks that make bad input fail early."""

import itertools
import math
import numbers
import operator
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields, replace

import numpy as np

from .arguments import MAX_COORDINATE, WrongType, integer

MIN_RADIUS = 0.001   # RULES.md: a radius is 0 or at least this (smaller models nothing)


class Polygons(Sequence):
    """A scene's polygons, read-only, over its corner arrays: item i is polygon i's vertex
    indices (an int64 array, so ``vertices[polygons[i]]`` gives its corners). One object,
    not a list per face: the garbage collector has nothing to look at during a walk."""

    __slots__ = ("_start", "_corners")
    __hash__ = None

    def __init__(self, start, corners):
        self._start, self._corners = start, corners

    def __len__(self):
        return len(self._start) - 1

    def __getitem__(self, i):
        if isinstance(i, slice):
            return [self[k] for k in range(*i.indices(len(self)))]
        k = operator.index(i)
        if k < 0:
            k += len(self)
        if not 0 <= k < len(self):
            raise IndexError(f"polygon {i} of {len(self)}")
        return self._corners[self._start[k]:self._start[k + 1]]

    def __eq__(self, other):
        try:
            return len(self) == len(other) and all(
                len(a) == len(b) and np.array_equal(a, b) for a, b in zip(self, other))
        except TypeError:
            return NotImplemented

    def tolist(self):
        """The polygons as lists of ints (what Blender's mathutils and bpy take)."""
        flat = self._corners.tolist()
        ends = self._start.tolist()
        return [flat[a:b] for a, b in zip(ends[:-1], ends[1:])]


class SceneMesh:
    """World-space vertices and n-gon polygons, as Blender keeps them.

    ``object_ids`` says which object each face belongs to (all 0 when omitted).
    ``objects`` optionally describes them: {object_id: {"name": ..., "ifc_class": ...,
    "global_id": ...}} (string fields; a file keeps them, docs/FORMAT.md). The polygons
    are kept as arrays (CSR: ``corner_start``, ``corners``); ``polygons`` reads them.
    """

    def __init__(self, vertices, polygons, object_ids=None, objects=None):
        verts = _checked_vertices(vertices)
        try:
            items = list(polygons)
        except TypeError:
            raise WrongType(f"polygons must be a sequence of vertex-index sequences, got "
                            f"{polygons!r:.80}") from None
        polys = [_checked_polygon(i, p, len(verts)) for i, p in enumerate(items)]
        lengths = np.fromiter(map(len, polys), np.int64, len(polys))
        corners = np.fromiter(itertools.chain.from_iterable(polys), np.int64,
                              int(lengths.sum()))
        self._set(verts, np.concatenate([[0], np.cumsum(lengths)]), corners,
                  _checked_object_ids(object_ids, len(polys)), checked_objects(objects))
        _check_grid_resolution(self)

    def _set(self, vertices, corner_start, corners, object_ids, objects):
        self.vertices, self.object_ids, self.objects = vertices, object_ids, objects
        self.corner_start, self.corners = corner_start, corners
        # each face's x, y bounding box: where an incremental build looks for faces
        if len(corner_start) > 1:
            corner_xy = vertices[corners, :2]
            self.face_lo = np.minimum.reduceat(corner_xy, corner_start[:-1])
            self.face_hi = np.maximum.reduceat(corner_xy, corner_start[:-1])
        else:
            self.face_lo = self.face_hi = np.zeros((0, 2))

    @property
    def polygons(self):
        return Polygons(self.corner_start, self.corners)

    @property
    def face_count(self):
        return len(self.corner_start) - 1

    @classmethod
    def _checked_parts(cls, vertices, corner_start, corners, object_ids, objects):
        """A scene from arrays already checked: no per-polygon work."""
        scene = cls.__new__(cls)
        scene._set(vertices, np.asarray(corner_start, dtype=np.int64),
                   np.asarray(corners, dtype=np.int64), object_ids, objects)
        return scene

    def with_object(self, object_id, vertices, polygons):
        """This scene and one more object after it: its faces continue the face indices."""
        part = SceneMesh(vertices, polygons)
        ids = np.full(part.face_count, integer("with_object", "object_id", object_id),
                      dtype=np.int64)
        return SceneMesh._checked_parts(
            np.vstack([self.vertices, part.vertices]),
            np.concatenate([self.corner_start[:-1], part.corner_start + len(self.corners)]),
            np.concatenate([self.corners, part.corners + len(self.vertices)]),
            np.concatenate([self.object_ids, ids]), self.objects)

    def without_object(self, object_id):
        """This scene without the faces of ``object_id``; later faces move up, unused
        vertices go."""
        keep = self.object_ids != integer("without_object", "object_id", object_id)
        if keep.all():
            known = ", ".join(map(str, np.unique(self.object_ids).tolist()))
            raise ValueError(f"no faces belong to object {object_id} (objects: {known})")
        counts = np.diff(self.corner_start)
        corners = self.corners[np.repeat(keep, counts)]
        used = np.zeros(len(self.vertices), dtype=bool)
        used[corners] = True
        objects = {k: v for k, v in self.objects.items() if k != operator.index(object_id)}
        return SceneMesh._checked_parts(self.vertices[used],
                                        np.concatenate([[0], np.cumsum(counts[keep])]),
                                        (np.cumsum(used) - 1)[corners], self.object_ids[keep],
                                        objects)


def checked_objects(objects):
    """``SceneMesh.objects`` checked: {int object id: {str field: str value}}."""
    if objects is None:
        return {}
    if not isinstance(objects, Mapping):
        raise ValueError(f"objects must map object ids to descriptions, got {objects!r}")
    checked = {}
    for key, entry in objects.items():
        try:
            object_id = operator.index(key)
        except TypeError:
            raise ValueError(f"objects: key {key!r} is not an integer object id") from None
        if not isinstance(entry, Mapping) or not all(
                isinstance(k, str) and isinstance(v, str) for k, v in entry.items()):
            raise ValueError(f"objects: object {object_id} must be described by text fields "
                             f"(name, ifc_class, global_id), got {entry!r}")
        checked[object_id] = dict(entry)
    return checked


def _checked_vertices(vertices):
    try:
        raw = np.asarray(vertices)
    except (TypeError, ValueError):
        raise ValueError("vertices must be a (V, 3) array of numbers") from None
    if raw.size == 0:
        raw = raw.reshape(0, 3)
    if raw.dtype.kind == "O" and all(isinstance(v, numbers.Real) and not isinstance(v, bool)
                                     for v in raw.flat):
        raw = raw.astype(np.float64)
    if raw.dtype.kind not in "iuf":
        what = {"b": "True/False", "c": "complex numbers"}.get(raw.dtype.kind, raw.dtype)
        raise WrongType(f"vertices must be a (V, 3) array of numbers, got {what}")
    if raw.ndim != 2 or raw.shape[1] != 3:
        raise ValueError(f"vertices must be a (V, 3) array, got shape {raw.shape}")
    verts = raw.astype(np.float64)
    bad = ~np.isfinite(verts).all(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(f"vertex {i} has a non-finite coordinate: {verts[i].tolist()}")
    far = (np.abs(verts) > MAX_COORDINATE).any(axis=1)
    if far.any():
        i = int(np.flatnonzero(far)[0])
        raise ValueError(f"vertex {i} {verts[i].tolist()} has a coordinate beyond "
                         f"+-{MAX_COORDINATE:g}, more than the snapping grid's float64 "
                         "arithmetic can represent")
    return verts


def _checked_polygon(index, polygon, vertex_count):
    if isinstance(polygon, np.ndarray) and polygon.dtype.kind in "iu":
        poly = polygon.tolist()
    else:
        try:
            values = list(polygon)
            if any(isinstance(v, (bool, np.bool_)) for v in values):
                raise TypeError
            poly = [operator.index(v) for v in values]
        except TypeError:
            raise WrongType(
                f"polygon {index} is not a sequence of integer vertex indices: "
                f"{polygon!r:.80}") from None
    if len(poly) < 3:
        raise ValueError(f"polygon {index} has fewer than three vertices: {poly}")
    for v in poly:
        if not 0 <= v < vertex_count:
            raise ValueError(
                f"polygon {index} uses vertex index {v}, outside 0..{vertex_count - 1}")
    if len(set(poly)) != len(poly):
        raise ValueError(f"polygon {index} repeats a vertex index: {poly}")
    return poly


def _checked_object_ids(object_ids, count):
    if object_ids is None:
        return np.zeros(count, dtype=np.int64)
    ids = np.asarray(object_ids)
    if ids.shape != (count,):
        raise ValueError(f"object_ids must be {count} integers (one per polygon), "
                         f"got shape {ids.shape}")
    if ids.dtype.kind == "O":      # Python integers too big for int64 land here
        return np.array([integer("SceneMesh", f"object_ids[{i}]", v)
                         for i, v in enumerate(ids.tolist())], dtype=np.int64)
    if count and ids.dtype.kind not in "iu":
        raise WrongType(f"object_ids must be integers, got {ids.dtype}")
    if ids.dtype.kind == "u" and count and ids.max() > np.iinfo(np.int64).max:
        i = int(np.argmax(ids))
        raise ValueError(f"object_ids[{i}] = {ids[i]} does not fit int64")
    return ids.astype(np.int64)


def _check_grid_resolution(scene):
    """The snapping grid puts 2^24 units across the faces' extent; float64 must still tell
    those units apart where the faces are, or snapping and the walker's small back-offs
    lose their meaning."""
    if scene.face_count == 0:
        return
    lo, hi = scene.face_lo.min(axis=0), scene.face_hi.max(axis=0)
    extent = float((hi - lo).max())
    far = float(np.abs(np.concatenate([lo, hi])).max())
    if extent > 0 and far > extent * 2.0 ** (52 - 24):
        raise ValueError(
            f"the faces span {extent:g} units at {far:g} from the origin: float64 numbers "
            f"there are {far * 2.0 ** -52:g} apart, coarser than the snapping grid's unit "
            f"({extent * 2.0 ** -24:g}, 1/2^24 of the span); move the scene nearer the "
            "origin")


@dataclass(frozen=True)
class Avatar:
    """The walking body: a point at the feet, an eye above it, a cylinder of ``radius``."""

    eye_height: float = 1.6
    clearance: float = 1.8
    step_height: float = 0.3
    max_slope: float = 45.0
    max_drop: float | None = None
    radius: float = 0.25
    leave_model: bool = False
    crouch_clearance: float | None = None

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name == "leave_model":
                if not isinstance(value, (bool, np.bool_)):
                    raise ValueError(f"Avatar leave_model must be True or False, got {value!r}")
                continue
            if value is None and f.name in ("max_drop", "crouch_clearance"):
                continue
            if isinstance(value, bool) or not isinstance(value, (int, float, np.number)) \
                    or not math.isfinite(value):
                raise ValueError(f"Avatar {f.name} must be a finite number, got {value!r}")
            object.__setattr__(self, f.name, float(value))
        if not self.eye_height > 0:
            raise ValueError(f"Avatar eye_height must be positive, got {self.eye_height}")
        if self.eye_height > self.clearance:
            raise ValueError(
                f"Avatar eye_height {self.eye_height} is above clearance {self.clearance}")
        if not 0 <= self.step_height < self.clearance:
            raise ValueError(
                f"Avatar step_height must be in [0, clearance={self.clearance}), "
                f"got {self.step_height}")
        if not 0 < self.max_slope < 90:
            raise ValueError(f"Avatar max_slope must be in (0, 90) degrees, got {self.max_slope}")
        if self.max_drop is not None and self.max_drop < 0:
            raise ValueError(f"Avatar max_drop must be None or >= 0, got {self.max_drop}")
        if not (self.radius == 0 or MIN_RADIUS <= self.radius < self.clearance / 2):
            raise ValueError(
                f"Avatar radius must be 0 or in [{MIN_RADIUS}, clearance / 2 = "
                f"{self.clearance / 2}), got {self.radius}")
        if self.crouch_clearance is not None and not (
                0 < self.crouch_clearance <= self.clearance
                and self.eye_height - (self.clearance - self.crouch_clearance) > 0):
            raise ValueError(
                f"Avatar crouch_clearance must be None or in (clearance - eye_height = "
                f"{self.clearance - self.eye_height}, clearance = {self.clearance}], "
                f"got {self.crouch_clearance}")

    @classmethod
    def preset(cls, name):
        """One of ``PRESETS``: 'paper', 'adult', 'child', 'wheelchair'."""
        try:
            return cls(**PRESETS[name])
        except KeyError:
            raise ValueError(
                f"unknown avatar preset {name!r}; choose one of {', '.join(PRESETS)}") from None

    @property
    def knee(self):
        """What stays below the knee is stepped over (RULES.md, rule 3)."""
        return max(self.step_height, 0.001)

    @property
    def lowest_eye(self):
        """The eye height above the feet when crouched as low as the body goes (rule 7)."""
        if self.crouch_clearance is None:
            return self.eye_height
        return self.crouch_clearance - (self.clearance - self.eye_height)

    def placed_from(self, z):
        """The height to place the feet from (``Walker.place``) for a point given on a floor
        or a little under it (a path drawn on the floor, the 3D cursor at z = 0 under a
        house on a plinth): half the clearance up, less a step, so that place takes the
        highest floor at most half the clearance over the point."""
        return z + max(self.clearance / 2 - self.step_height, 0.0)

    @property
    def min_walkable_nz(self):
        return math.cos(math.radians(self.max_slope))

    def to_dict(self):
        return {f.name: getattr(self, f.name) for f in fields(self)}

    def replaced(self, **changes):
        return replace(self, **changes)


PRESETS = {
    "paper": dict(eye_height=1.4, clearance=1.4, step_height=0.3, radius=0.0),
    "adult": dict(crouch_clearance=1.2),
    "child": dict(eye_height=1.0, clearance=1.2, step_height=0.2, radius=0.2,
                  crouch_clearance=0.9),
    "wheelchair": dict(eye_height=1.2, clearance=1.5, step_height=0.02,
                       max_slope=4.8, radius=0.4),  # 4.8 degrees lets a 1:12 ramp pass
}
