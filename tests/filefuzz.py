"""A seeded generator of hostile .navcell files: byte flips, truncation, array edits,
cycles in the tree, self-twins, huge numbers, deep JSON, huge integers, .npy headers that
claim terabytes, zip bombs, a plain .npy named .npz, pickles.

``cases(seed, count)`` yields (name, kind, bytes); the name says how to make it again.
"""

import io
import json
import pickle
import struct
import warnings
import zipfile
import zlib
from pathlib import Path

import numpy as np

from navcell.fileformat import dumps


class Payload:
    """Unpickling this creates the file ``marker``: proof that a pickle ran."""

    marker = None

    def __reduce__(self):
        return (Path.touch, (Path(str(Payload.marker)),))


class Base:
    """A valid structure as npz arrays, meta and the bytes of both encodings."""

    def __init__(self, cells):
        self.npz = dumps(cells, "npz")
        self.json = dumps(cells, "json")
        with np.load(io.BytesIO(self.npz), allow_pickle=False) as f:
            self.arrays = {k: f[k] for k in f.files}
        self.meta = json.loads(self.arrays.pop("meta").tobytes())

    def archive(self, arrays=None, meta=None, compress=True):
        arrays = dict(self.arrays if arrays is None else arrays)
        meta = self.meta if meta is None else meta
        text = meta if isinstance(meta, bytes) else json.dumps(meta).encode()
        buffer = io.BytesIO()
        save = np.savez_compressed if compress else np.savez
        save(buffer, meta=np.frombuffer(text, np.uint8), **arrays)
        return buffer.getvalue()


def npy_bytes(array, header=None):
    """An .npy file of ``array``, or of its data under a different ``header`` dict."""
    if header is None:
        buffer = io.BytesIO()
        np.save(buffer, array, allow_pickle=array.dtype == object)
        return buffer.getvalue()
    text = repr(header).encode("latin-1")
    text += b" " * (63 - (len(text) + 10) % 64) + b"\n"
    return b"\x93NUMPY\x01\x00" + struct.pack("<H", len(text)) + text + array.tobytes()


def zip_of(members, method=zipfile.ZIP_DEFLATED):
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", method) as z:
        for name, data in members.items():
            z.writestr(name, data)
    return buffer.getvalue()


def deflated(data):
    compressor = zlib.compressobj(6, zlib.DEFLATED, -15)
    return compressor.compress(data) + compressor.flush()


def bomb_entry(name, header_shape, dtype, data_bytes):
    """A zip entry whose .npy header claims ``header_shape`` while its deflate stream
    inflates to ``data_bytes`` (a multiple of 4 MiB) of zeros after the header."""
    header = npy_bytes(np.zeros(0, dtype), {"descr": np.dtype(dtype).str,
                                            "fortran_order": False, "shape": header_shape})
    chunk = bytes(1 << 22)
    compressor = zlib.compressobj(9, zlib.DEFLATED, -15)
    head = compressor.compress(header) + compressor.flush(zlib.Z_FULL_FLUSH)
    # a full flush forgets the history, so every chunk of zeros compresses the same
    block = compressor.compress(chunk) + compressor.flush(zlib.Z_FULL_FLUSH)
    crc = zlib.crc32(header)
    for _ in range(data_bytes // len(chunk)):
        crc = zlib.crc32(chunk, crc)
    data = head + block * (data_bytes // len(chunk)) + compressor.flush()
    return name + ".npy", data, crc, len(header) + data_bytes


def raw_zip(entries):
    """A zip archive written by hand from (name, deflated data, crc, size) entries."""
    out = io.BytesIO()
    directory = []
    for name, data, crc, size in entries:
        offset, encoded = out.tell(), name.encode()
        out.write(struct.pack("<4s5H3L2H", b"PK\x03\x04", 20, 0, 8, 0, 0, crc, len(data),
                              size, len(encoded), 0) + encoded + data)
        directory.append(struct.pack("<4s6H3L5H2L", b"PK\x01\x02", 20, 20, 0, 8, 0, 0, crc,
                                     len(data), size, len(encoded), 0, 0, 0, 0, 0, offset)
                         + encoded)
    start = out.tell()
    out.write(b"".join(directory))
    out.write(struct.pack("<4s4H2LH", b"PK\x05\x06", 0, 0, len(entries), len(entries),
                          out.tell() - start, start, 0))
    return out.getvalue()


def entry(name, data):
    return name, deflated(data), zlib.crc32(data), len(data)


# ----- the mutations ------------------------------------------------------------------------
def pick(rng, options):
    return options[int(rng.integers(0, len(options)))]


def flip_bytes(rng, base):
    kind = str(rng.choice(["npz", "json"]))
    data = bytearray(getattr(base, kind))
    for _ in range(int(rng.integers(1, 17))):
        data[int(rng.integers(0, len(data)))] ^= int(rng.integers(1, 256))
    return kind, bytes(data)


def truncate(rng, base):
    kind = str(rng.choice(["npz", "json"]))
    data = getattr(base, kind)
    return kind, data[:int(rng.integers(0, len(data)))]


NASTY_INTS = [-1, 0, 1, -2, 2 ** 31 - 1, -2 ** 31, 7, 10 ** 6]
NASTY_FLOATS = [np.nan, np.inf, -np.inf, 1e308, -1e308, 1e15, -1e15, 0.0, 1e-300, 3.5e7]


def edit_array(rng, base):
    arrays = dict(base.arrays)
    name = str(rng.choice(sorted(arrays)))
    a = arrays[name].copy()
    how = int(rng.integers(0, 9))
    if how <= 2 and a.size:                       # one element to a nasty or random value
        flat = a.reshape(-1)
        i = int(rng.integers(0, flat.size))
        if a.dtype.kind == "f":
            flat[i] = rng.choice(NASTY_FLOATS) if how < 2 else flat[i] + rng.normal(0, 1e6)
        elif a.dtype.kind == "b":
            flat[i] = not flat[i]
        else:
            n = max(len(a), 1)
            value = int(rng.choice(NASTY_INTS + [n, n - 1, -n])) if how < 2 else \
                int(rng.integers(-2, n + 2))
            info = np.iinfo(a.dtype)
            flat[i] = min(max(value, info.min), info.max)
    elif how == 3 and len(a) > 1:                 # swap two rows
        i, j = rng.choice(len(a), 2, replace=False)
        a[[i, j]] = a[[j, i]]
    elif how == 4:                                # shuffle
        rng.shuffle(a)
    elif how == 5:                                # one row fewer or more
        a = a[:-1] if len(a) and rng.random() < 0.5 else np.concatenate([a, a[-1:]])
    elif how == 6:                                # another dtype
        a = a.astype(rng.choice([np.float32, np.int64, np.uint8, np.int8, bool, np.float64]))
    elif how == 7:                                # another shape
        a = a.reshape(-1) if a.ndim > 1 else a.reshape(-1, 1)
    else:
        a = a[:0]
    arrays[name] = a
    return "npz", base.archive(arrays, compress=bool(rng.random() < 0.7))


def _inner_nodes(base):
    return np.flatnonzero(base.arrays["tree_line"] >= 0)


def tree_cycle(rng, base):
    arrays = dict(base.arrays)
    children = arrays["tree_children"].copy()
    inner = _inner_nodes(base)
    node = int(rng.choice(inner[inner > 0])) if (inner > 0).any() else 0
    children[node] = int(rng.choice([0, node, max(node - 1, 0)]))
    arrays["tree_children"] = children
    return "npz", base.archive(arrays)


def tree_swap(rng, base):
    arrays = dict(base.arrays)
    line = arrays["tree_line"].copy()
    leaves = np.flatnonzero(line < 0)
    i, j = rng.choice(leaves, 2, replace=False)
    line[[i, j]] = line[[j, i]]
    if rng.random() < 0.5:               # or a split by another line
        inner = _inner_nodes(base)
        line[int(rng.choice(inner))] = int(rng.integers(0, len(arrays["line_c"])))
    arrays["tree_line"] = line
    return "npz", base.archive(arrays)


def twin_edit(rng, base):
    arrays = dict(base.arrays)
    twin = arrays["halfedge_twin"].copy()
    paired = np.flatnonzero(twin >= 0)
    h = int(rng.choice(paired))
    how = int(rng.integers(0, 3))
    if how == 0:                                  # its own twin
        twin[h] = h
        if rng.random() < 0.5:
            twin[twin == h] = h
    elif how == 1:                                # two pairs exchanged, still mutual
        g = int(rng.choice(paired[(paired != h) & (paired != twin[h])]))
        th, tg = twin[h], twin[g]
        twin[h], twin[g], twin[th], twin[tg] = g, h, tg, th
    else:                                         # cut: both on the outer boundary
        twin[twin[h]] = -1
        twin[h] = -1
    arrays["halfedge_twin"] = twin
    return "npz", base.archive(arrays)


def geometry_edit(rng, base):
    arrays = dict(base.arrays)
    name = str(rng.choice(["vertex_xy", "vertices", "line_c", "cell_start", "halfedge_origin"]))
    a = arrays[name].copy()
    i = int(rng.integers(1, len(a) - 1))
    if name == "cell_start":
        a[i] += int(rng.choice([-1, 1]))
    elif name == "halfedge_origin":
        a[i] = int(rng.integers(0, len(arrays["vertex_xy"])))
    elif a.ndim == 2:
        a[i, int(rng.integers(0, a.shape[1]))] += rng.choice([1.0, 1e3, -1e6, 0.5, 1e20])
    else:
        a[i] += int(rng.choice([1, -1, 1000, 10 ** 9]))
    arrays[name] = a
    return "npz", base.archive(arrays)


def semantic_edit(rng, base):
    """Edits a file can survive: a different grid, heights, avatar, references, piece
    flags and corners, cell vertices moved within rounding; the walk must still end."""
    meta, arrays = json.loads(json.dumps(base.meta)), dict(base.arrays)
    how = int(rng.integers(0, 8))
    if how == 0:
        meta["grid"]["scale"] *= 2.0 ** int(rng.integers(-60, 30))
    elif how == 1:
        meta["grid"]["origin_x"] += float(rng.normal(0, 10.0 ** rng.integers(0, 12)))
    elif how == 2:
        meta["avatar"] = dict(meta["avatar"], radius=pick(rng, [0.0, 0.1, 0.5, 0.85]),
                              step_height=float(rng.uniform(0, 1.7)),
                              leave_model=bool(rng.integers(0, 2)))
    else:
        name = ["vertices", "edge_refs", "facet_kind", "facet_edge", "vertex_xy",
                "object_ids"][how - 3]
        a = arrays[name].copy()
        i = int(rng.integers(0, len(a)))
        if name == "vertices":
            a[i, int(rng.integers(0, 3))] += rng.normal(0, 10.0 ** rng.integers(-3, 4))
        elif name == "vertex_xy":
            a += rng.uniform(-0.007, 0.007, a.shape)
        elif name == "facet_kind":
            a[i] = (a[i] + int(rng.integers(1, 3))) % 3
        elif name == "facet_edge":
            a[i, int(rng.integers(0, 2))] = int(rng.integers(0, len(arrays["vertices"])))
        else:
            pieces = len(arrays["piece_facet_start"]) - 1
            a[i] = int(rng.integers(0, pieces if name == "edge_refs" else
                                    len(arrays["vertices"])))
        arrays[name] = a
    return "npz", base.archive(arrays, meta)


META_EDITS = [
    ("version", [0, 4, "3", True, 1.5, -1, None]),
    ("format", ["navcel", None, 1]),
    ("grid", [None, [], {"origin_x": 0, "origin_y": 0}, {"origin_x": 1e308, "origin_y": 0,
                                                       "scale": 1.0},
              {"origin_x": 0, "origin_y": 0, "scale": 0}, {"origin_x": 0, "origin_y": 0,
                                                          "scale": 3.0},
              {"origin_x": 0, "origin_y": 0, "scale": 2.0 ** 1000},
              {"origin_x": "0", "origin_y": 0, "scale": 1.0}]),
    ("avatar", [None, [], {}, {"eye_height": 1e308}, {"radius": -1}, {"height": 1},
                {"eye_height": True}]),
    ("face_edges", [-1, 1.5, "x", 10 ** 30]),
    ("build_seconds", ["x", None, -1e308]),
]


def edit_meta(rng, base):
    field, values = META_EDITS[int(rng.integers(0, len(META_EDITS)))]
    meta = dict(base.meta)
    meta[field] = pick(rng, values)
    if rng.random() < 0.5:
        return "npz", base.archive(meta=meta)
    record = json.loads(base.json)
    record[field] = meta[field]
    return "json", json.dumps(record).encode()


def meta_text(rng, base):
    """Text no JSON parser should be trusted with: deep, huge, non-finite, not UTF-8."""
    kind = str(rng.choice(["npz", "json"]))
    valid = base.json.decode() if kind == "json" else json.dumps(base.meta)
    which = int(rng.integers(0, 7))
    if which == 0:
        text = "[" * 200000 + "]" * 200000
    elif which == 1:
        text = '{"format": "navcell", "version": ' + "9" * 5000 + "}"
    elif which == 2:
        text = valid.replace('"scale":', '"scale": 1e400, "x":', 1)
    elif which == 3:
        text = valid.replace('"origin_x":', '"origin_x": NaN, "x":', 1)
    elif which == 4:
        text = valid.replace('"scale":', '"scale": ' + "9" * 400 + ', "x":', 1)
    elif which == 5:
        text = '{"format": "navcell", "version": 2, "avatar": ' + '{"a":' * 100000 + "1" \
            + "}" * 100001
    else:
        text = None
    raw = b"\xff\xfe" + valid.encode()[:200] if text is None else text.encode()
    return kind, raw if kind == "json" else base.archive(meta=raw)


def json_arrays(rng, base):
    record = json.loads(base.json)
    name = str(rng.choice(sorted(record["arrays"])))
    entry = record["arrays"][name]
    how = int(rng.integers(0, 7))
    data = entry["data"]
    if how == 0 and data:
        data[int(rng.integers(0, len(data)))] = pick(
            rng, ["x", None, True, 1.5, [1], {"a": 1}, 10 ** 40, -10 ** 40])
    elif how == 1:
        entry["shape"] = [entry["shape"][0] + 1] + entry["shape"][1:]
    elif how == 2:
        entry["dtype"] = str(rng.choice(["object", "<i4", "float32", "int64", "bool"]))
    elif how == 3:
        entry["data"] = "[" * 100
    elif how == 4:
        entry["shape"] = [10 ** 12] + entry["shape"][1:]
    elif how == 5:
        text = json.dumps(record).replace(f'"{name}":{{', f'"{name}":{{"data":'
                                          + "[" * 50000 + "]" * 50000 + ',', 1)
        return "json", text.encode()
    else:
        del record["arrays"][name]
    return "json", json.dumps(record).encode()


def lying_header(rng, base):
    """An .npy header claiming terabytes (or other sizes) over the real data."""
    arrays = {k: npy_bytes(v) for k, v in base.arrays.items()}
    arrays["meta"] = npy_bytes(np.frombuffer(json.dumps(base.meta).encode(), np.uint8))
    name = str(rng.choice(sorted(base.arrays)))
    a = base.arrays[name]
    shapes = [(2 ** 40,) + a.shape[1:], (len(a) // 2,) + a.shape[1:],
              (len(a) + 5,) + a.shape[1:], (2 ** 62, 2 ** 62)]
    header = {"descr": a.dtype.str, "fortran_order": False, "shape": pick(rng, shapes)}
    if rng.random() < 0.3:
        header = {"descr": "|O", "fortran_order": False, "shape": (1,)}
    arrays[name] = npy_bytes(a, header)
    if rng.random() < 0.2:
        arrays[name] = npy_bytes(a)[:10] + b"\xff\xff" + b"__import__('os')" * 10
    return "npz", zip_of({k + ".npy": v for k, v in arrays.items()})


def zip_bomb(rng, base):
    """A member that inflates to hundreds of megabytes of zeros: claimed by its header, or
    hidden behind a small header."""
    members = {k: npy_bytes(v) for k, v in base.arrays.items()}
    members["meta"] = npy_bytes(np.frombuffer(json.dumps(base.meta).encode(), np.uint8))
    name = str(rng.choice(["vertices", "edge_refs", "vertex_xy", "line_c"]))
    a = base.arrays.get(name)
    size = int(rng.choice([200, 400])) << 20
    rows = size // (a.dtype.itemsize * int(np.prod(a.shape[1:], dtype=int)))
    shape = (rows,) + a.shape[1:] if rng.random() < 0.5 else a.shape
    del members[name]
    return "npz", raw_zip([entry(k + ".npy", v) for k, v in members.items()]
                          + [bomb_entry(name, shape, a.dtype, size)])


def other_file(rng, base):
    """Not a navcell archive at all."""
    which = int(rng.integers(0, 10))
    if which == 0:
        return "npz", npy_bytes(base.arrays["vertices"])
    if which == 1:
        return "npz", npy_bytes(np.array([Payload()], dtype=object))
    if which == 2:
        return "npz", pickle.dumps({"meta": Payload()})
    if which == 3:                             # pickled object arrays inside the zip
        members = {k + ".npy": npy_bytes(v) for k, v in base.arrays.items()}
        members["meta.npy"] = npy_bytes(np.array([Payload()], dtype=object))
        if rng.random() < 0.5:
            members["vertices.npy"] = npy_bytes(np.array([Payload()] * 3, dtype=object))
        return "npz", zip_of(members)
    if which == 4:
        return "npz", zip_of({k + ".npy": npy_bytes(v) for k, v in base.arrays.items()},
                             method=int(rng.choice([zipfile.ZIP_LZMA, zipfile.ZIP_BZIP2])))
    if which == 5:                             # encrypted flag
        data = bytearray(base.npz)
        for at in range(len(data) - 4):
            if data[at:at + 4] in (b"PK\x03\x04", b"PK\x01\x02"):
                data[at + (6 if data[at + 2] == 3 else 8)] |= 1
        return "npz", bytes(data)
    if which == 6:                             # every member twice
        members = [(k + ".npy", npy_bytes(v)) for k, v in base.arrays.items()]
        buffer = io.BytesIO()
        with zipfile.ZipFile(buffer, "w") as z, warnings.catch_warnings():
            warnings.simplefilter("ignore")        # zipfile warns of the duplicates
            for name, data in members + members[:3]:
                z.writestr(name, data)
        return "npz", buffer.getvalue()
    if which == 7:
        return "json", pickle.dumps(Payload())
    if which == 8:
        return str(rng.choice(["npz", "json"])), rng.integers(0, 256, int(rng.integers(
            0, 4000)), dtype=np.uint8).tobytes()
    return "npz", zip_of({})


MUTATIONS = [flip_bytes, truncate, edit_array, edit_array, edit_array, tree_cycle, tree_swap,
             twin_edit, twin_edit, geometry_edit, geometry_edit, edit_meta, meta_text,
             json_arrays, json_arrays, lying_header, other_file, other_file, semantic_edit,
             semantic_edit, semantic_edit]
BOMB_EVERY = 50          # one zip bomb (hundreds of MB of zeros to compress) per this many


def cases(bases, seed, count):
    """(name, kind, bytes) of ``count`` hostile files made from ``bases``."""
    for i in range(count):
        rng = np.random.default_rng([seed, i])
        base_index = int(rng.integers(0, len(bases)))
        mutation = zip_bomb if i % BOMB_EVERY == BOMB_EVERY - 1 else \
            MUTATIONS[int(rng.integers(0, len(MUTATIONS)))]
        kind, data = mutation(rng, bases[base_index])
        yield f"seed {seed} case {i}: {mutation.__name__} of base {base_index}", kind, data
