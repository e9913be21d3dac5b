"""``navcell.save`` / ``navcell.load``: the cell structure as a file (docs/FORMAT.md).

Two encodings of one schema: ``.navcell.npz`` (compact: numpy's zip of arrays, read with
``allow_pickle=False``) and ``.navcell.json`` (readable: every array as a JSON list).
Loading checks every field, so a truncated, corrupt, inconsistent or future-version file
raises ``FormatError`` naming the file and the field, and never runs code.
"""

import io
import json
import math
import zipfile

import numpy as np

from .cells import CellStructure
from .files import write_atomically
from .geometry import Grid
from .halfedge import Topology
from .pieces import STEEP, VERTICAL, VERTICAL_NZ, WALKABLE, Pieces
from .scene import Avatar, SceneMesh

FORMAT = "navcell"
VERSION = 2

# name: (dtype, trailing shape) of every array a file holds; the pieces differ by version
PIECES = {
    2: {
        "piece_start": ("int64", ()),
        "facet_face_start": ("int64", ()),
        "facet_face": ("int32", ()),
        "facet_edge_start": ("int64", ()),
        "facet_edge": ("int32", (2,)),
        "facet_plane": ("float64", (4,)),
        "facet_kind": ("int8", ()),
    },
    1: {
        "piece_face": ("int32", ()),
        "piece_walkable": ("bool", ()),
        "piece_vertical": ("bool", ()),
        "piece_start": ("int64", ()),
        "piece_vertex": ("int32", ()),
    },
}
COMMON = {
    "vertices": ("float64", (3,)),
    "polygon_start": ("int64", ()),
    "polygon_vertex": ("int32", ()),
    "object_ids": ("int64", ()),
    "halfedge_origin": ("int32", ()),
    "halfedge_twin": ("int32", ()),
    "halfedge_edge": ("int32", ()),
    "cell_start": ("int32", ()),
    "edge_line": ("int32", ()),
    "edge_ref_start": ("int32", ()),
    "edge_refs": ("int32", ()),
    "vertex_xy": ("float64", (2,)),
    "line_ab": ("int32", (2,)),
    "line_c": ("int64", ()),
    "tree_line": ("int32", ()),
    "tree_children": ("int32", ()),
}


def schema(version=VERSION):
    """{array name: (dtype, trailing shape)} of a file of ``version``."""
    return {**COMMON, **PIECES[version]}


class FormatError(ValueError):
    """A file that is not a valid navcell file; the message names the file and field."""


def save(cells, path):
    """Write ``cells`` to ``path`` (.navcell.json or .navcell.npz), atomically."""
    path = str(path)
    write_atomically(path, dumps(cells, _kind(path)))


def load(path):
    """Read a structure written by ``save``; same walker behaviour as before saving."""
    path = str(path)
    kind = _kind(path)
    try:
        with open(path, "rb") as f:
            raw = f.read()
    except FileNotFoundError:
        raise
    except OSError as exc:
        raise FormatError(f"{path}: cannot read: {exc}") from None
    return loads(raw, kind, name=path)


def dumps(cells, kind="npz"):
    """The bytes of a file of ``kind`` 'npz' or 'json' holding ``cells`` (an incremental
    structure is completed first: files hold whole structures)."""
    if hasattr(cells, "completed"):
        cells = cells.completed()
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
    meta, arrays = (_read_npz if kind == "npz" else _read_json)(name, raw)
    return _from_record(name, meta, arrays)


def _kind(path):
    lower = path.lower()
    if lower.endswith(".navcell.npz"):
        return "npz"
    if lower.endswith(".navcell.json"):
        return "json"
    raise ValueError(f"{path}: a navcell file name ends in .navcell.json or .navcell.npz")


# ----- writing ------------------------------------------------------------------------------
def _to_record(cells):
    scene, pieces, topo = cells.scene, cells.pieces, cells.topology
    lengths = np.array([len(p) for p in scene.polygons], dtype=np.int64)
    arrays = {
        "vertices": scene.vertices,
        "polygon_start": np.concatenate([[0], np.cumsum(lengths)]),
        "polygon_vertex": np.fromiter((v for p in scene.polygons for v in p), np.int64,
                                      int(lengths.sum())),
        "object_ids": scene.object_ids,
        "piece_start": pieces.piece_start, "facet_face_start": pieces.face_start,
        "facet_face": pieces.face, "facet_edge_start": pieces.edge_start,
        "facet_edge": pieces.edge, "facet_plane": pieces.plane, "facet_kind": pieces.kind,
        "halfedge_origin": topo.origin, "halfedge_twin": topo.twin,
        "halfedge_edge": topo.edge,
        "cell_start": topo.cell_start, "edge_line": topo.edge_line,
        "edge_ref_start": cells.ref_start, "edge_refs": cells.refs,
        "vertex_xy": topo.vertex_xy, "line_ab": cells.line_ab, "line_c": cells.line_c,
        "tree_line": cells.tree_line, "tree_children": cells.tree_children,
    }
    arrays = {name: np.asarray(a).astype(schema()[name][0]) for name, a in arrays.items()}
    grid = cells.grid
    meta = {
        "format": FORMAT, "version": VERSION,
        "avatar": cells.avatar.to_dict(),
        "grid": {"origin_x": grid.origin_x, "origin_y": grid.origin_y, "scale": grid.scale},
        "face_edges": int(cells.face_edge_count),
        "build_seconds": float(cells.build_seconds),
    }
    return meta, arrays


# ----- reading ------------------------------------------------------------------------------
def _read_npz(path, raw):
    try:
        with np.load(io.BytesIO(raw), allow_pickle=False) as archive:
            names = set(archive.files)
            if "meta" not in names:
                raise FormatError(f"{path}: field 'meta' is missing")
            meta_bytes = archive["meta"]
            if meta_bytes.dtype != np.uint8 or meta_bytes.ndim != 1:
                raise FormatError(f"{path}: field 'meta' must be bytes of JSON")
            meta = _parse_meta(path, meta_bytes.tobytes())
            wanted = schema(meta["version"])
            missing = set(wanted) - names
            if missing:
                raise FormatError(f"{path}: field {sorted(missing)[0]!r} is missing")
            arrays = {name: archive[name] for name in wanted}
    except FormatError:
        raise
    except (zipfile.BadZipFile, ValueError, OSError, EOFError, KeyError) as exc:
        raise FormatError(f"{path}: not a readable .navcell.npz file ({exc})") from None
    return meta, arrays


def _read_json(path, raw):
    record = _parse_meta(path, raw)
    stored = record.get("arrays")
    if not isinstance(stored, dict):
        raise FormatError(f"{path}: field 'arrays' must be an object")
    arrays = {}
    for name, (dtype, _) in schema(record["version"]).items():
        entry = stored.get(name)
        if not isinstance(entry, dict) or not {"dtype", "shape", "data"} <= set(entry):
            raise FormatError(f"{path}: field 'arrays.{name}' is missing or malformed")
        shape = entry["shape"]
        if not isinstance(shape, list) or not all(isinstance(n, int) and n >= 0
                                                  for n in shape):
            raise FormatError(f"{path}: field 'arrays.{name}.shape' must be a list of sizes")
        data = entry["data"]
        if not isinstance(data, list) or len(data) != math.prod(shape):
            raise FormatError(f"{path}: field 'arrays.{name}.data' does not fit its shape "
                              f"{shape}")
        if entry["dtype"] != dtype:
            raise FormatError(f"{path}: field 'arrays.{name}.dtype' is {entry['dtype']!r}, "
                              f"expected {dtype!r}")
        kinds = (bool,) if dtype == "bool" else ((int, float) if dtype.startswith("float")
                                                 else (int,))
        if not all(isinstance(v, kinds) and (dtype == "bool" or not isinstance(v, bool))
                   for v in data):
            raise FormatError(f"{path}: field 'arrays.{name}.data' holds values that are not "
                              f"{dtype}")
        try:
            arrays[name] = np.array(data, dtype=dtype).reshape(shape)
        except (OverflowError, ValueError) as exc:
            raise FormatError(f"{path}: field 'arrays.{name}': {exc}") from None
    return record, arrays


def _parse_meta(path, raw):
    try:
        meta = json.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise FormatError(f"{path}: not valid JSON ({exc})") from None
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        raise FormatError(f"{path}: field 'format' must be {FORMAT!r}: not a navcell file")
    version = meta.get("version")
    if not isinstance(version, int) or isinstance(version, bool):
        raise FormatError(f"{path}: field 'version' must be an integer")
    if version > VERSION:
        raise FormatError(f"{path}: field 'version' is {version}, newer than this reader "
                          f"(version {VERSION}); update NavCell Walk")
    if version < 1:
        raise FormatError(f"{path}: field 'version' is {version}, not a known version")
    return meta


def _from_record(path, meta, arrays):
    def fail(field, what):
        raise FormatError(f"{path}: field {field!r} {what}")

    for name, (dtype, tail) in schema(meta["version"]).items():
        a = arrays[name]
        if a.dtype != np.dtype(dtype) and not (np.issubdtype(a.dtype, np.integer)
                                               and dtype.startswith("int")):
            fail(name, f"has dtype {a.dtype}, expected {dtype}")
        if a.ndim != 1 + len(tail) or a.shape[1:] != tail:
            fail(name, f"has shape {a.shape}, expected (n, {', '.join(map(str, tail))})"
                 if tail else f"has shape {a.shape}, expected a flat array")
    try:
        avatar = Avatar(**meta.get("avatar", {}))
    except (TypeError, ValueError) as exc:
        fail("avatar", f"is not a valid avatar: {exc}")
    grid_meta = meta.get("grid")
    if not isinstance(grid_meta, dict):
        fail("grid", "must be an object")
    try:
        grid = Grid(grid_meta["origin_x"], grid_meta["origin_y"], grid_meta["scale"])
    except (KeyError, TypeError, ValueError):
        fail("grid", "must hold origin_x, origin_y and scale")
    if not all(math.isfinite(v) for v in (grid.origin_x, grid.origin_y, grid.scale)) \
            or grid.scale <= 0:
        fail("grid", "must be finite with a positive scale")
    a = arrays
    nv = len(a["vertices"])
    _offsets(fail, "polygon_start", a["polygon_start"], len(a["polygon_vertex"]))
    _in_range(fail, "polygon_vertex", a["polygon_vertex"], 0, nv)
    starts = a["polygon_start"]
    polygons = [a["polygon_vertex"][starts[i]:starts[i + 1]].tolist()
                for i in range(len(starts) - 1)]
    if len(a["object_ids"]) != len(polygons):
        fail("object_ids", f"has {len(a['object_ids'])} entries for {len(polygons)} polygons")
    try:
        scene = SceneMesh(a["vertices"], polygons, a["object_ids"])
    except ValueError as exc:
        fail("vertices/polygons", f"are not a valid scene: {exc}")
    read_pieces = _pieces_v2 if meta["version"] == 2 else _pieces_v1
    pieces = read_pieces(fail, a, len(polygons), scene.vertices, grid)
    pieces_n = len(pieces)
    halfedges = len(a["halfedge_origin"])
    for name in ("halfedge_twin", "halfedge_edge"):
        if len(a[name]) != halfedges:
            fail(name, f"has {len(a[name])} entries for {halfedges} half-edges")
    _offsets(fail, "cell_start", a["cell_start"], halfedges)
    cells_n = len(a["cell_start"]) - 1
    if (np.diff(a["cell_start"]) < 3).any():
        fail("cell_start", "gives a cell fewer than three half-edges")
    _in_range(fail, "halfedge_origin", a["halfedge_origin"], 0, len(a["vertex_xy"]))
    _in_range(fail, "halfedge_twin", a["halfedge_twin"], -1, halfedges)
    twin = a["halfedge_twin"]
    inner = np.flatnonzero(twin >= 0)
    if (twin[twin[inner]] != inner).any():
        fail("halfedge_twin", "is not an involution (twin of twin must be the half-edge)")
    edges_n = len(a["edge_line"])
    _in_range(fail, "halfedge_edge", a["halfedge_edge"], 0, edges_n)
    if (a["halfedge_edge"][inner] != a["halfedge_edge"][twin[inner]]).any():
        fail("halfedge_edge", "differs between a half-edge and its twin")
    lines_n = len(a["line_ab"])
    if len(a["line_c"]) != lines_n:
        fail("line_c", f"has {len(a['line_c'])} entries for {lines_n} lines")
    if (a["line_ab"] == 0).all(axis=1).any():
        fail("line_ab", "holds a line with a = b = 0")
    _in_range(fail, "edge_line", a["edge_line"], 0, lines_n)
    _offsets(fail, "edge_ref_start", a["edge_ref_start"], len(a["edge_refs"]), edges_n)
    _in_range(fail, "edge_refs", a["edge_refs"], 0, pieces_n)
    if not np.isfinite(a["vertex_xy"]).all():
        fail("vertex_xy", "holds a non-finite coordinate")
    nodes = len(a["tree_line"])
    if len(a["tree_children"]) != nodes or nodes == 0:
        fail("tree_children", f"must have one entry per tree node ({nodes})")
    tree_line = a["tree_line"]
    inner_nodes = tree_line >= 0
    _in_range(fail, "tree_line", tree_line[inner_nodes], 0, lines_n)
    leaves = -2 - tree_line[~inner_nodes]
    if len(leaves) != cells_n or not np.array_equal(np.sort(leaves), np.arange(cells_n)):
        fail("tree_line", "does not name every cell exactly once as a leaf")
    _in_range(fail, "tree_children", a["tree_children"][inner_nodes], 1, nodes - 1)
    face_edges = meta.get("face_edges", 0)
    build_seconds = meta.get("build_seconds", 0.0)
    if not isinstance(face_edges, int) or not isinstance(build_seconds, (int, float)):
        fail("face_edges/build_seconds", "must be numbers")
    topology = Topology(origin=a["halfedge_origin"], twin=twin, edge=a["halfedge_edge"],
                        cell_start=a["cell_start"],
                        edge_line=a["edge_line"], vertex_xy=a["vertex_xy"])
    lines = np.column_stack([a["line_ab"].astype(np.int64), a["line_c"]])
    return CellStructure(scene, avatar, grid, pieces, lines, (tree_line, a["tree_children"]),
                         topology, (a["edge_ref_start"], a["edge_refs"]),
                         face_edge_count=face_edges, build_seconds=float(build_seconds))


def _pieces_v2(fail, a, faces_n, vertices, grid):
    """The Pieces of a version 2 file: facets grouped into pieces (docs/FORMAT.md)."""
    facets_n = len(a["facet_kind"])
    pieces_n = len(a["piece_start"]) - 1
    _offsets(fail, "piece_start", a["piece_start"], facets_n)
    if (np.diff(a["piece_start"]) < 1).any():
        fail("piece_start", "gives a piece no facet")
    _offsets(fail, "facet_face_start", a["facet_face_start"], len(a["facet_face"]), facets_n)
    if (np.diff(a["facet_face_start"]) < 1).any():
        fail("facet_face_start", "gives a facet no face")
    _in_range(fail, "facet_face", a["facet_face"], 0, faces_n)
    _offsets(fail, "facet_edge_start", a["facet_edge_start"], len(a["facet_edge"]), facets_n)
    if (np.diff(a["facet_edge_start"]) < 1).any():
        fail("facet_edge_start", "gives a facet no outline")
    _in_range(fail, "facet_edge", a["facet_edge"].ravel(), 0, len(vertices))
    kind, plane = a["facet_kind"], a["facet_plane"]
    if len(plane) != facets_n:
        fail("facet_plane", f"has {len(plane)} rows for {facets_n} facets")
    _in_range(fail, "facet_kind", kind, 0, 3)
    if not np.isfinite(plane).all() or \
            (np.abs(np.linalg.norm(plane[:, :3], axis=1) - 1) > 1e-6).any():
        fail("facet_plane", "must hold unit normals and finite offsets")
    if (np.abs(plane[kind != VERTICAL, 2]) < VERTICAL_NZ).any():
        fail("facet_plane", "gives a facet that is not vertical a vertical normal")
    piece_of = np.repeat(np.arange(pieces_n), np.diff(a["piece_start"]))
    first = kind[a["piece_start"][:-1]]
    if (kind != first[piece_of]).any() or \
            ((np.diff(a["piece_start"]) > 1) & (first != WALKABLE)).any():
        fail("facet_kind", "mixes kinds in a piece, or joins facets that are not walkable")
    return Pieces(a["piece_start"].astype(np.int64), a["facet_face_start"].astype(np.int64),
                  a["facet_face"].astype(np.int64), a["facet_edge_start"].astype(np.int64),
                  a["facet_edge"].astype(np.int64), plane, kind, vertices, grid)


def _pieces_v1(fail, a, faces_n, vertices, grid):
    """The Pieces of a version 1 file: every piece a ring of its own, one facet."""
    pieces_n = len(a["piece_face"])
    for name in ("piece_walkable", "piece_vertical"):
        if len(a[name]) != pieces_n:
            fail(name, f"has {len(a[name])} entries for {pieces_n} pieces")
    _in_range(fail, "piece_face", a["piece_face"], 0, faces_n)
    _offsets(fail, "piece_start", a["piece_start"], len(a["piece_vertex"]), pieces_n)
    _in_range(fail, "piece_vertex", a["piece_vertex"], 0, len(vertices))
    starts = a["piece_start"].astype(np.int64)
    if (np.diff(starts) < 3).any():
        fail("piece_start", "gives a piece fewer than three corners")
    ring = a["piece_vertex"].astype(np.int64)
    nxt = np.arange(len(ring)) + 1
    nxt[starts[1:] - 1] = starts[:-1]
    p, q = vertices[ring], vertices[ring[nxt]]
    terms = np.stack([(p[:, 1] - q[:, 1]) * (p[:, 2] + q[:, 2]),
                      (p[:, 2] - q[:, 2]) * (p[:, 0] + q[:, 0]),
                      (p[:, 0] - q[:, 0]) * (p[:, 1] + q[:, 1])], axis=1)
    normal = np.add.reduceat(terms, starts[:-1], axis=0) if pieces_n else np.zeros((0, 3))
    length = np.linalg.norm(normal, axis=1)
    if (length == 0).any():
        fail("piece_vertex", "gives a piece no area")
    normal /= length[:, None]
    normal[normal[:, 2] < 0] *= -1
    counts = np.diff(starts)
    centre = np.add.reduceat(p, starts[:-1], axis=0) / counts[:, None] if pieces_n else \
        np.zeros((0, 3))
    kind = np.where(a["piece_vertical"], VERTICAL, np.where(a["piece_walkable"], WALKABLE,
                                                            STEEP)).astype(np.int8)
    normal[kind == VERTICAL, 2] = 0.0
    plane = np.column_stack([normal, (normal * centre).sum(axis=1)])
    ones = np.arange(pieces_n + 1, dtype=np.int64)
    return Pieces(ones, ones, a["piece_face"].astype(np.int64), starts,
                  np.column_stack([ring, ring[nxt]]), plane, kind, vertices, grid)


def _offsets(fail, name, offsets, total, count=None):
    """CSR offsets: start at 0, never decrease, end at ``total`` (and hold count + 1)."""
    if count is not None and len(offsets) != count + 1:
        fail(name, f"has {len(offsets)} offsets for {count} rows (expected {count + 1})")
    if len(offsets) == 0 or offsets[0] != 0 or offsets[-1] != total or \
            (np.diff(offsets) < 0).any():
        fail(name, f"must rise from 0 to {total}")


def _in_range(fail, name, values, lo, hi):
    if len(values) and (values.min() < lo or values.max() >= hi):
        fail(name, f"holds an index outside {lo}..{hi - 1}")
