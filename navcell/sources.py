"""Scene files whose coordinates Blender's importers would repair without a word.

The OBJ, PLY, STL and glTF importers turn a NaN or infinite coordinate into 0 (the mesh
then has a face through the origin that the file does not), so ``python -m navcell bake``
looks at the file first and refuses it, saying where. FBX and .blend files are not
scanned: a .blend keeps what it holds, and the baked scene's checks catch it.
"""

import base64
import json
import math
import re
import struct
from pathlib import Path

import numpy as np

from .objfile import vertex_lines

# a token that float() may read as NaN or infinity: cheap to find in the raw bytes first
SUSPECT = re.compile(rb"(?i)nan|inf|[0-9.][ed][+]?[0-9]{3}")


def nonfinite_coordinate(path):
    """Where the file at ``path`` holds a NaN or infinite vertex coordinate (a short
    phrase), or None; None too for formats not scanned, and for files too broken to scan
    (the importer then says what is wrong with them)."""
    path = Path(path)
    scan = _SCANNERS.get(path.suffix.lower())
    try:
        return None if scan is None else scan(path)
    except (ValueError, KeyError, IndexError, TypeError, AttributeError, struct.error,
            RecursionError):
        return None


def _obj(path):
    if not SUSPECT.search(path.read_bytes()):
        return None
    for number, values in vertex_lines(path):
        if not all(math.isfinite(v) for v in values):
            return f"line {number} has vertex coordinates {values}"
    return None


def _stl(path):
    data = path.read_bytes()
    if len(data) >= 84 and len(data) == 84 + 50 * struct.unpack_from("<I", data, 80)[0]:
        records = np.frombuffer(data, np.dtype([("normal", "<f4", 3), ("corners", "<f4", 9),
                                                ("attribute", "<u2")]), offset=84)
        bad = ~np.isfinite(records["corners"]).all(axis=1)
        return f"triangle {int(np.argmax(bad))} has a NaN or infinite corner" if bad.any() \
            else None
    if not SUSPECT.search(data):
        return None
    for number, line in enumerate(data.decode("latin-1").splitlines(), 1):
        parts = line.split()
        if parts[:1] == ["vertex"] and not all(math.isfinite(_float(p)) for p in parts[1:4]):
            return f"line {number} is {line.strip()!r}"
    return None


def _ply(path):
    data = path.read_bytes()
    end = data.find(b"end_header")
    if not data.startswith(b"ply") or end < 0:
        return None            # Blender's own error says what is wrong
    header = data[:end].decode("latin-1").split("\n")
    fmt = next((line.split()[1] for line in header if line.startswith("format ")), "")
    elements = _ply_elements(header)
    if not elements or elements[0][0] != "vertex":
        return None            # vertices after other elements: not scanned
    _, count, properties = elements[0]
    body = data.index(b"\n", end) + 1
    if fmt == "ascii":
        names = [name for name, _ in properties]
        columns = [names.index(axis) for axis in "xyz" if axis in names]
        lines = data[body:].decode("latin-1").split("\n")[:count]
        for number, line in enumerate(lines):
            values = line.split()
            if not all(math.isfinite(_float(values[c])) for c in columns if c < len(values)):
                return f"vertex {number} is {line.strip()!r}"
        return None
    order = "<" if fmt == "binary_little_endian" else ">"
    if any(kind is None for _, kind in properties):
        return None            # list properties on vertices: not scanned
    dtype = np.dtype([(name, order + kind) for name, kind in properties])
    records = np.frombuffer(data, dtype, count=count, offset=body)
    axes = [records[a] for a in "xyz" if a in dtype.names and dtype[a].kind == "f"]
    if not axes:
        return None
    bad = ~np.logical_and.reduce([np.isfinite(a) for a in axes])
    return f"vertex {int(np.argmax(bad))} is NaN or infinite" if bad.any() else None


PLY_TYPES = {"char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1", "short": "i2",
             "int16": "i2", "ushort": "u2", "uint16": "u2", "int": "i4", "int32": "i4",
             "uint": "u4", "uint32": "u4", "float": "f4", "float32": "f4",
             "double": "f8", "float64": "f8"}


def _ply_elements(header):
    """[(name, count, [(property, numpy kind or None for a list)])] of a PLY header."""
    elements = []
    for line in header:
        parts = line.split()
        if parts[:1] == ["element"] and len(parts) == 3 and parts[2].isdigit():
            elements.append((parts[1], int(parts[2]), []))
        elif parts[:1] == ["property"] and elements and len(parts) >= 3:
            kind = None if parts[1] == "list" else PLY_TYPES.get(parts[1])
            elements[-1][2].append((parts[-1], kind))
    return elements


def _gltf(path):
    data = path.read_bytes()
    binary = None
    if data[:4] == b"glTF":
        length = struct.unpack_from("<I", data, 12)[0]
        document = json.loads(data[20:20 + length])
        if len(data) >= 28 + length:
            size = struct.unpack_from("<I", data, 20 + length)[0]
            binary = data[28 + length:28 + length + size]
    else:
        document = json.loads(data)
    for accessor in _position_accessors(document):
        values = _accessor_floats(document, accessor, path.parent, binary)
        if values is not None and not np.isfinite(values).all():
            return f"accessor {accessor} (POSITION) holds a NaN or infinite coordinate"
    return None


def _position_accessors(document):
    found = set()
    for mesh in document.get("meshes", []):
        for primitive in mesh.get("primitives", []):
            index = primitive.get("attributes", {}).get("POSITION")
            if isinstance(index, int) and "extensions" not in primitive:   # not Draco
                found.add(index)
    return sorted(found)


def _accessor_floats(document, index, folder, binary):
    """The (count, 3) float32 values of a plain VEC3 float accessor, or None."""
    accessor = document["accessors"][index]
    if accessor.get("componentType") != 5126 or accessor.get("type") != "VEC3" \
            or "sparse" in accessor or "bufferView" not in accessor:
        return None
    view = document["bufferViews"][accessor["bufferView"]]
    buffer = document["buffers"][view["buffer"]]
    uri = buffer.get("uri")
    if uri is None:
        raw = binary
    elif uri.startswith("data:"):
        raw = base64.b64decode(uri.split(",", 1)[1])
    else:
        raw = (folder / uri).read_bytes()
    if raw is None:
        return None
    start = view.get("byteOffset", 0) + accessor.get("byteOffset", 0)
    stride = view.get("byteStride", 12)
    count = accessor["count"]
    rows = np.frombuffer(raw, np.uint8, count=(count - 1) * stride + 12, offset=start)
    rows = np.lib.stride_tricks.as_strided(rows, (count, 12), (stride, 1))
    return rows.copy().view("<f4")


def _float(text):
    try:
        return float(text)
    except ValueError:
        return 0.0      # not a number at all: the importer's own concern


_SCANNERS = {".obj": _obj, ".stl": _stl, ".ply": _ply, ".gltf": _gltf, ".glb": _gltf}
