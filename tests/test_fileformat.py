"""navcell.save / navcell.load: round trips, and every way a file can be bad."""

import io
import json
import math
import os
import pickle
import zipfile

import numpy as np
import pytest

import navcell
from navcell import pieces
from navcell.filecheck import fields_of
from navcell.scenes import demo_building


@pytest.fixture(scope="module")
def cells():
    return navcell.build(demo_building())


def moves(cells, seed=4, count=60):
    rng = np.random.default_rng(seed)
    walker = navcell.Walker(cells)
    out = []
    for _ in range(count):
        x, y = rng.uniform((-1, -1), (21, 13))
        placed = walker.place(x, y)
        angle, dist = rng.uniform(0, 2 * math.pi), rng.uniform(0.1, 3)
        step = walker.move(x + dist * math.cos(angle), y + dist * math.sin(angle),
                           slide=bool(rng.integers(0, 2)))
        out.append((placed.z, placed.face, step.x, step.y, step.z, step.face, step.event,
                    step.blocked_by, step.cells_crossed))
    return out


@pytest.mark.parametrize("ext", ["npz", "json"])
def test_round_trip_gives_the_same_moves(cells, tmp_path, ext):
    path = tmp_path / f"demo.navcell.{ext}"
    navcell.save(cells, path)
    loaded = navcell.load(path)
    assert moves(loaded) == moves(cells)
    assert loaded.avatar == cells.avatar
    before, after = cells.stats(), loaded.stats()
    before.pop("build_seconds"), after.pop("build_seconds")
    assert before == after
    assert loaded.surfaces_at(15, 0.8) == cells.surfaces_at(15, 0.8)


def test_version_2_files_walk_as_they_did(cells, tmp_path, monkeypatch):
    """A version 2 file has every walkable piece in its cells and no piece_loose; it walks
    as the structure it was made from, and as one with loose pieces (moves without the
    cells crossed, which differ)."""
    monkeypatch.setattr(pieces, "LOOSE_SIZE", 0.0)
    old = navcell.build(demo_building())
    assert not old.pieces.loose.any() and cells.pieces.loose.any()
    path = tmp_path / "old.navcell.json"
    navcell.save(old, path)
    record = json.loads(path.read_text())
    record["version"] = 2
    del record["arrays"]["piece_loose"]
    path.write_text(json.dumps(record))
    loaded = navcell.load(path)
    assert not loaded.pieces.loose.any()
    assert moves(loaded) == moves(old)
    assert [m[:-1] for m in moves(loaded)] == [m[:-1] for m in moves(cells)]


def test_json_is_readable(cells, tmp_path):
    path = tmp_path / "demo.navcell.json"
    navcell.save(cells, path)
    record = json.loads(path.read_text())
    assert record["format"] == "navcell" and record["version"] == 3
    assert record["avatar"]["eye_height"] == 1.6
    assert set(record["arrays"]) == set(fields_of(3))


def test_bad_names_and_missing_files(cells, tmp_path):
    with pytest.raises(ValueError, match="ends in .navcell.json or .navcell.npz"):
        navcell.save(cells, tmp_path / "demo.npz")
    with pytest.raises(FileNotFoundError):
        navcell.load(tmp_path / "none.navcell.npz")


def test_saved_files_get_the_usual_permissions(cells, tmp_path):
    path = tmp_path / "demo.navcell.npz"
    navcell.save(cells, path)
    mask = os.umask(0)
    os.umask(mask)
    assert path.stat().st_mode & 0o777 == 0o666 & ~mask


def test_failed_save_leaves_no_file(cells, tmp_path, monkeypatch):
    path = tmp_path / "demo.navcell.npz"
    navcell.save(cells, path)
    before = path.read_bytes()

    def broken(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", broken)
    with pytest.raises(OSError, match="disk full"):
        navcell.save(navcell.build(navcell.scenes.random_boxes(200)), path)
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["demo.navcell.npz"]


def _npz(tmp_path, cells, change):
    path = tmp_path / "demo.navcell.npz"
    navcell.save(cells, path)
    with np.load(path, allow_pickle=False) as f:
        arrays = {k: f[k] for k in f.files}
    change(arrays)
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    path.write_bytes(buffer.getvalue())
    return path


def _meta(arrays, **changes):
    meta = json.loads(arrays["meta"].tobytes())
    meta.update(changes)
    arrays["meta"] = np.frombuffer(json.dumps(meta).encode(), np.uint8)


CORRUPTIONS = {
    "future version": (lambda a: _meta(a, version=4), "'version' is 4, newer"),
    "not navcell": (lambda a: _meta(a, format="other"), "'format'"),
    "bad avatar": (lambda a: _meta(a, avatar={"eye_height": 3.0}), "'avatar'"),
    "bad grid": (lambda a: _meta(a, grid={"origin_x": 0, "origin_y": 0, "scale": -1}),
                 "'grid.scale'"),
    "missing field": (lambda a: a.pop("halfedge_twin"), "'halfedge_twin' is missing"),
    "wrong dtype": (lambda a: a.update(vertex_xy=a["vertex_xy"].astype(np.float32)),
                    "'vertex_xy' has dtype"),
    "wrong shape": (lambda a: a.update(line_ab=a["line_ab"][:, :1]), "'line_ab' has shape"),
    "twin out of range": (lambda a: a["halfedge_twin"].__setitem__(0, 10 ** 6),
                          "'halfedge_twin' holds 1000000, an index outside"),
    "twin not mutual": (lambda a: a["halfedge_twin"].__setitem__(
        int(np.flatnonzero(a["halfedge_twin"] >= 0)[0]),
        int(np.flatnonzero(a["halfedge_twin"] >= 0)[5])), "'halfedge_twin'"),
    "ref out of range": (lambda a: a["edge_refs"].__setitem__(0, -3), "'edge_refs'"),
    "offsets backwards": (lambda a: a["cell_start"].__setitem__(3, 0), "'cell_start'"),
    "vertex nan": (lambda a: a["vertices"].__setitem__((0, 0), np.nan),
                   "'vertices' holds a value that is not a finite"),
    "polygon index": (lambda a: a["polygon_vertex"].__setitem__(0, 10 ** 6),
                      "'polygon_vertex'"),
    "leaf twice": (lambda a: a["tree_line"].__setitem__(
        int(np.flatnonzero(a["tree_line"] < 0)[0]),
        int(a["tree_line"][np.flatnonzero(a["tree_line"] < 0)[1]])), "'tree_line'"),
}


@pytest.mark.parametrize("case", CORRUPTIONS)
def test_corrupt_npz_raises_format_error(cells, tmp_path, case):
    change, match = CORRUPTIONS[case]
    path = _npz(tmp_path, cells, change)
    with pytest.raises(navcell.FormatError, match=match) as info:
        navcell.load(path)
    assert str(path) in str(info.value)


@pytest.mark.parametrize("ext", ["npz", "json"])
def test_truncated_and_random_files(cells, tmp_path, ext):
    path = tmp_path / f"demo.navcell.{ext}"
    navcell.save(cells, path)
    data = path.read_bytes()
    for cut in (0, 10, len(data) // 2, len(data) - 1):
        path.write_bytes(data[:cut])
        with pytest.raises(navcell.FormatError):
            navcell.load(path)
    rng = np.random.default_rng(0)
    path.write_bytes(rng.integers(0, 256, 5000, dtype=np.uint8).tobytes())
    with pytest.raises(navcell.FormatError):
        navcell.load(path)


def test_json_corruptions(cells, tmp_path):
    path = tmp_path / "demo.navcell.json"
    navcell.save(cells, path)
    record = json.loads(path.read_text())
    cases = [
        (dict(record, version=99), "newer"),
        (dict(record, arrays={**record["arrays"], "edge_refs": {"dtype": "int32",
                                                                "shape": [3], "data": [1]}}),
         "'arrays.edge_refs.data' does not fit"),
        (dict(record, arrays={**record["arrays"], "edge_refs": {
            "dtype": "int32", "shape": [1], "data": ["__import__('os')"]}}),
         "not int32"),
        ([1, 2, 3], "'format'"),
    ]
    for bad, match in cases:
        path.write_text(json.dumps(bad))
        with pytest.raises(navcell.FormatError, match=match):
            navcell.load(path)


class _Payload:
    def __reduce__(self):
        return (open, (str(_Payload.marker), "w"))


def test_a_pickle_in_the_file_never_runs(cells, tmp_path):
    _Payload.marker = tmp_path / "pwned"
    path = tmp_path / "evil.navcell.npz"
    navcell.save(cells, tmp_path / "good.navcell.npz")
    with np.load(tmp_path / "good.navcell.npz", allow_pickle=False) as f:
        arrays = {k: f[k] for k in f.files}
    arrays["meta"] = np.array([_Payload()], dtype=object)
    with zipfile.ZipFile(path, "w") as z:
        for name, a in arrays.items():
            buffer = io.BytesIO()
            np.save(buffer, a, allow_pickle=True)
            z.writestr(name + ".npy", buffer.getvalue())
    assert not _Payload.marker.exists()
    with pytest.raises(navcell.FormatError):
        navcell.load(path)
    assert not _Payload.marker.exists()
    # and the payload is real: unpickling it would have made the file
    pickle.loads(pickle.dumps(_Payload())).close()
    assert _Payload.marker.exists()
