"""``navcell.save`` / ``navcell.load``: the cell structure as a file (docs/FORMAT.md).

Two encodings of one schema: ``.navcell.npz`` (compact: numpy's zip of arrays) and
``.navcell.json`` (readable: every array as a JSON list). Loading trusts nothing: sizes
are checked against each other before an array is read, no archive member is decompressed
past what they allow, and the structure is checked (``filecheck``) before it is built, so
a truncated, corrupt, inconsistent, hostile or future-version file raises ``FormatError``
naming the file and the field, and never runs code.
"""

import io
import json
import math
import os
import re
import stat
from typing import NamedTuple

import numpy as np

from . import npz
from .arguments import MAX_COORDINATE, WrongType
from .cells import CellStructure
from .filecheck import FIELDS, Invalid, Record, counts_of, fields_of, nbytes, validate
from .files import write_atomically
from .geometry import Grid
from .halfedge import Topology
from .pieces import STEEP, VERTICAL, WALKABLE, Pieces
from .scene import Avatar, SceneMesh, checked_objects

FORMAT = "navcell"
VERSION = 3
SUFFIXES = {".navcell.npz": "npz", ".navcell.json": "json"}
MAX_META = 1 << 26       # bytes of the meta JSON in an .npz
# the arrays of an .npz may take at most this many times the file's size: numpy's deflate
# gives 2-4 on real structures, a zip bomb about 1000
MAX_EXPANSION = 32
EXPANSION_SLACK = 1 << 20


class Settings(NamedTuple):
    """What a file's meta says, checked."""

    grid: Grid
    avatar: Avatar
    face_edges: int
    build_seconds: float
    objects: dict           # what the object ids are (SceneMesh.objects)


class FormatError(ValueError):
    """A file that is not a valid navcell file; the message names the file and field."""


def save(cells, path):
    """Write ``cells`` to ``path`` (.navcell.json or .navcell.npz), atomically."""
    path = _path("save", path)
    write_atomically(path, dumps(cells, _kind(path)))


def load(path):
    """Read a structure written by ``save``; same walker behaviour as before saving."""
    path = _path("load", path)
    kind = _kind(path)
    try:
        mode = os.stat(path).st_mode
    except FileNotFoundError:
        raise
    except OSError as exc:
        raise FormatError(f"{path}: cannot read: {exc}") from None
    if not stat.S_ISREG(mode):    # a folder, or a pipe or device that might never end
        raise FormatError(f"{path}: is not a regular file")
    try:
        with open(path, "rb") as f:
            return _load(f, kind, path)
    except OSError as exc:
        raise FormatError(f"{path}: cannot read: {exc}") from None


def dumps(cells, kind="npz"):
    """The bytes of a file of ``kind`` 'npz' or 'json' holding ``cells`` (an incremental
    structure is completed first: files hold whole structures)."""
    if kind not in ("npz", "json"):
        raise ValueError(f"dumps: kind must be 'npz' or 'json', got {kind!r}")
    if hasattr(cells, "completed"):
        cells = cells.completed()
    if not isinstance(cells, CellStructure):
        raise WrongType(f"save: cells must be a navcell.CellStructure, got "
                        f"{type(cells).__name__}")
    meta, arrays = _to_record(cells)
    if kind == "npz":
        buffer = io.BytesIO()
        np.savez_compressed(buffer, meta=np.frombuffer(json.dumps(meta).encode(), np.uint8),
                            **arrays)
        return buffer.getvalue()
    record = dict(meta, arrays={name: {"dtype": str(a.dtype), "shape": list(a.shape),
                                       "data": a.ravel().tolist()}
                                for name, a in arrays.items()})
    return json.dumps(record, separators=(",", ":")).encode()


def loads(raw, kind="npz", name="<bytes>"):
    """A structure from the bytes of a file of ``kind``; errors name ``name``."""
    if kind not in ("npz", "json"):
        raise ValueError(f"loads: kind must be 'npz' or 'json', got {kind!r}")
    if not isinstance(raw, (bytes, bytearray, memoryview)):
        raise WrongType(f"loads: raw must be bytes, got {type(raw).__name__}")
    return _load(io.BytesIO(raw), kind, name)


def _path(what, path):
    try:
        return os.fsdecode(os.fspath(path))
    except TypeError:
        raise WrongType(f"{what}: path must be a file name, got {path!r:.60}") from None


def _kind(path):
    lower = path.lower()
    for suffix, kind in SUFFIXES.items():
        if lower.endswith(suffix):
            return kind
    raise ValueError(f"{path}: a navcell file name ends in .navcell.json or .navcell.npz")


def _load(stream, kind, name):
    try:
        settings, version, arrays, counts = (_read_npz if kind == "npz" else _read_json)(
            stream)
        return _structure(settings, version, arrays, counts)
    except Invalid as exc:
        raise FormatError(f"{name}: {exc}") from None
    except npz.ArchiveError as exc:
        where = "not a readable .navcell.npz file: " if exc.member is None else \
            f"field {exc.member!r} "
        raise FormatError(f"{name}: {where}{exc.what}") from None


# ----- writing ------------------------------------------------------------------------------
def _to_record(cells):
    scene, pieces, topo = cells.scene, cells.pieces, cells.topology
    # only the vertices faces use: a reader can then bound their number by the corners
    used = np.zeros(len(scene.vertices), dtype=bool)
    used[scene.corners] = True
    new_index = np.cumsum(used) - 1
    arrays = {
        "vertices": scene.vertices[used],
        "polygon_start": scene.corner_start,
        "polygon_vertex": new_index[scene.corners],
        "object_ids": scene.object_ids,
        "piece_facet_start": pieces.piece_start, "facet_face_start": pieces.face_start,
        "facet_face": pieces.face, "facet_edge_start": pieces.edge_start,
        "facet_edge": new_index[pieces.edge], "facet_plane": pieces.plane,
        "facet_kind": pieces.kind, "piece_loose": pieces.loose,
        "halfedge_origin": topo.origin, "halfedge_twin": topo.twin,
        "halfedge_edge": topo.edge,
        "cell_start": topo.cell_start, "edge_line": topo.edge_line,
        "edge_ref_start": cells.ref_start, "edge_refs": cells.refs,
        "vertex_xy": topo.vertex_xy, "line_ab": cells.line_ab, "line_c": cells.line_c,
        "tree_line": cells.tree_line, "tree_children": cells.tree_children,
    }
    arrays = {name: np.asarray(a).astype(FIELDS[name].dtype) for name, a in arrays.items()}
    grid = cells.grid
    meta = {
        "format": FORMAT, "version": VERSION,
        "avatar": cells.avatar.to_dict(),
        "grid": {"origin_x": grid.origin_x, "origin_y": grid.origin_y, "scale": grid.scale},
        "face_edges": int(cells.face_edge_count),
        "build_seconds": float(cells.build_seconds),
    }
    if cells.scene.objects:
        meta["objects"] = {str(k): v for k, v in sorted(cells.scene.objects.items())}
    return meta, arrays


# ----- reading ------------------------------------------------------------------------------
def _read_npz(stream):
    """(settings, version, arrays, counts) of an .npz: the meta and every header first,
    the arrays only once their sizes fit each other and the file."""
    size = stream.seek(0, io.SEEK_END)
    stream.seek(0)
    archive = npz.open_archive(stream)
    with archive:
        found = npz.members(archive)
        if "meta" not in found:
            raise Invalid("meta", "is missing: not a .navcell.npz file")
        head = found["meta"]
        if head.dtype != np.uint8 or len(head.shape) != 1 or head.nbytes > MAX_META:
            raise Invalid("meta", f"must be up to {MAX_META} bytes of JSON (uint8)")
        settings, version = _checked_meta(_parsed(npz.read(archive, head).tobytes()))
        counts = counts_of({name: (m.dtype, m.shape) for name, m in found.items()}, version)
        need = nbytes(version, counts)
        if need > MAX_EXPANSION * size + EXPANSION_SLACK:
            raise Invalid("meta", f"comes with arrays of {need} bytes, more than "
                          f"{MAX_EXPANSION} times the file's {size}: not a real structure "
                          "(a zip bomb?)")
        arrays = {name: _as_field(name, npz.read(archive, found[name]))
                  for name in fields_of(version)}
    return settings, version, arrays, counts


def _read_json(stream):
    record = _parsed(stream.read())
    settings, version = _checked_meta(record)
    stored = record.get("arrays")
    if not isinstance(stored, dict):
        raise Invalid("arrays", "must be an object")
    entries = {}
    for name, field in fields_of(version).items():
        entry = stored.get(name)
        if not isinstance(entry, dict) or not {"dtype", "shape", "data"} <= set(entry):
            raise Invalid(f"arrays.{name}", "is missing or malformed")
        if entry["dtype"] != field.dtype:
            raise Invalid(f"arrays.{name}.dtype", f"is {entry['dtype']!r:.40}, expected "
                          f"{field.dtype!r}")
        shape = entry["shape"]
        if not isinstance(shape, list) or not all(type(n) is int and n >= 0 for n in shape):
            raise Invalid(f"arrays.{name}.shape", "must be a list of sizes")
        data = entry["data"]
        if not isinstance(data, list) or len(data) != math.prod(shape):
            raise Invalid(f"arrays.{name}.data", f"does not fit its shape {shape}")
        entries[name] = (np.dtype(field.dtype), shape, data)
    counts = counts_of({name: (dtype, shape) for name, (dtype, shape, _) in entries.items()},
                       version)
    arrays = {name: _json_array(name, *entry) for name, entry in entries.items()}
    return settings, version, arrays, counts


def _json_array(name, dtype, shape, data):
    if dtype.kind == "b":
        ok = all(type(v) is bool for v in data)
    elif dtype.kind == "f":
        ok = all(type(v) is float or type(v) is int for v in data)
    else:
        ok = all(type(v) is int for v in data)
    if not ok:
        raise Invalid(f"arrays.{name}.data", f"holds values that are not {dtype}")
    try:
        return np.array(data, dtype=dtype).reshape(shape)
    except (OverflowError, ValueError):
        raise Invalid(f"arrays.{name}.data", f"holds values beyond {dtype}") from None


def _as_field(name, array):
    """An array of the field's own dtype (native byte order, integers range-checked)."""
    want = np.dtype(FIELDS[name].dtype)
    if array.dtype == want:
        return array
    if want.kind in "iu" and len(array):
        info = np.iinfo(want)
        if array.min() < info.min or array.max() > info.max:
            raise Invalid(name, f"holds values beyond {want}")
    return array.astype(want)


def _parsed(raw):
    """The JSON text of a file's meta (or of a whole .json file), parsed."""
    try:
        return json.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, ValueError, RecursionError) as exc:
        # ValueError: bad JSON, or an integer of thousands of digits; RecursionError:
        # nesting deeper than the parser goes
        raise Invalid("meta", f"is not valid JSON ({str(exc)[:80]})") from None


def _checked_meta(meta):
    """(Settings, version) of a file's meta, every field checked."""
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        raise Invalid("format", f"must be {FORMAT!r}: not a navcell file")
    version = meta.get("version")
    if type(version) is not int:
        raise Invalid("version", "must be an integer")
    if version > VERSION:
        raise Invalid("version", f"is {version}, newer than this reader (version "
                      f"{VERSION}); update NavCell Walk")
    if version < 1:
        raise Invalid("version", f"is {version}, not a known version")
    face_edges = meta.get("face_edges", 0)
    if type(face_edges) is not int or not 0 <= face_edges < 2 ** 53:
        raise Invalid("face_edges", "must be a count")
    build_seconds = _number("build_seconds", meta.get("build_seconds", 0.0))
    if build_seconds < 0:
        raise Invalid("build_seconds", f"must not be negative, got {build_seconds}")
    return Settings(_grid(meta), _avatar(meta), face_edges, build_seconds,
                    _objects(meta.get("objects", {}))), version


def _grid(meta):
    grid = meta.get("grid")
    if not isinstance(grid, dict) or not {"origin_x", "origin_y", "scale"} <= set(grid):
        raise Invalid("grid", "must hold origin_x, origin_y and scale")
    origin_x, origin_y, scale = (_number(f"grid.{k}", grid[k])
                                 for k in ("origin_x", "origin_y", "scale"))
    if not (abs(origin_x) <= MAX_COORDINATE and abs(origin_y) <= MAX_COORDINATE):
        raise Invalid("grid", f"has an origin beyond +-{MAX_COORDINATE:g}")
    if not scale > 0 or math.frexp(scale)[0] != 0.5:
        raise Invalid("grid.scale", f"must be a positive power of two, got {scale!r}")
    return Grid(origin_x, origin_y, scale)


def _number(field, value):
    if type(value) not in (int, float):
        raise Invalid(field, f"must be a number, got {value!r:.40}")
    try:
        value = float(value)
    except OverflowError:
        raise Invalid(field, "is too large a number") from None
    if not math.isfinite(value):
        raise Invalid(field, f"must be finite, got {value!r}")
    return value


def _objects(stored):
    """The object table of a meta: JSON keys are decimal text, object ids integers."""
    if not isinstance(stored, dict):
        raise Invalid("objects", "must be an object mapping object ids to descriptions")
    objects = {}
    for key, entry in stored.items():
        if not re.fullmatch(r"-?[0-9]{1,19}", key) or not -2 ** 63 <= int(key) < 2 ** 63:
            raise Invalid("objects", f"has key {key!r:.40}, which is not an object id")
        try:
            objects.update(checked_objects({int(key): entry}))
        except ValueError:
            raise Invalid(f"objects.{key}", "must map text fields to text") from None
    return objects


def _avatar(meta):
    settings = meta.get("avatar")
    if not isinstance(settings, dict):
        raise Invalid("avatar", "must be an object")
    try:
        return Avatar(**settings)
    except (TypeError, ValueError, OverflowError) as exc:
        raise Invalid("avatar", f"is not a valid avatar: {exc}") from None


def _structure(settings, version, arrays, counts):
    """The CellStructure of a file's checked meta and arrays."""
    grid = settings.grid
    validate(Record(arrays, counts, grid, version))
    a = arrays
    scene = SceneMesh._checked_parts(a["vertices"], a["polygon_start"], a["polygon_vertex"],
                                     a["object_ids"], settings.objects)
    # before version 3 every walkable piece was in the cells
    loose = a["piece_loose"] if version >= 3 else np.zeros(counts["pieces"], dtype=bool)
    pieces = (_pieces_v2 if version >= 2 else _pieces_v1)(a, scene.vertices, grid, loose)
    topology = Topology(origin=a["halfedge_origin"], twin=a["halfedge_twin"],
                        edge=a["halfedge_edge"], cell_start=a["cell_start"],
                        edge_line=a["edge_line"], vertex_xy=a["vertex_xy"])
    lines = np.column_stack([a["line_ab"].astype(np.int64), a["line_c"]])
    return CellStructure(scene, settings.avatar, grid, pieces, lines,
                         (a["tree_line"], a["tree_children"]), topology,
                         (a["edge_ref_start"], a["edge_refs"]),
                         face_edge_count=settings.face_edges,
                         build_seconds=settings.build_seconds)


def _pieces_v2(a, vertices, grid, loose):
    """The Pieces of a version 2 or 3 file: facets grouped into pieces (docs/FORMAT.md)."""
    return Pieces(*(a[name].astype(np.int64) for name in (
        "piece_facet_start", "facet_face_start", "facet_face", "facet_edge_start",
        "facet_edge")), a["facet_plane"], a["facet_kind"], vertices, grid, loose)


def _pieces_v1(a, vertices, grid, loose):
    """The Pieces of a version 1 file: every piece one planar ring, one facet. Its
    structure's cells also toggle steep pieces, which walk as they did then."""
    starts = a["piece_start"].astype(np.int64)
    ring = a["piece_vertex"].astype(np.int64)
    count = len(starts) - 1
    nxt = np.arange(len(ring)) + 1
    nxt[starts[1:] - 1] = starts[:-1]
    p, q = vertices[ring], vertices[ring[nxt]]
    terms = np.stack([(p[:, 1] - q[:, 1]) * (p[:, 2] + q[:, 2]),
                      (p[:, 2] - q[:, 2]) * (p[:, 0] + q[:, 0]),
                      (p[:, 0] - q[:, 0]) * (p[:, 1] + q[:, 1])], axis=1)
    normal = np.add.reduceat(terms, starts[:-1], axis=0) if count else np.zeros((0, 3))
    normal /= np.maximum(np.linalg.norm(normal, axis=1), 1e-300)[:, None]
    normal[normal[:, 2] < 0] *= -1
    centre = np.add.reduceat(p, starts[:-1], axis=0) / np.diff(starts)[:, None] if count \
        else np.zeros((0, 3))
    kind = np.where(a["piece_vertical"], VERTICAL,
                    np.where(a["piece_walkable"], WALKABLE, STEEP)).astype(np.int8)
    plane = np.column_stack([normal, (normal * centre).sum(axis=1)])
    ones = np.arange(count + 1, dtype=np.int64)
    return Pieces(ones, ones, a["piece_face"].astype(np.int64), starts,
                  np.column_stack([ring, ring[nxt]]), plane, kind, vertices, grid, loose)
