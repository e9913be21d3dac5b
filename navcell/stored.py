"""The bake kept as custom properties of a Blender ID block (a scene), without bpy.

Works on anything that behaves like an ID block's properties (``in``, ``[]``, ``del``,
``get``), so ``python -m navcell demo`` writes the same bake the add-on reads. Two
properties whose names start with an underscore, so Blender's Custom Properties panel does
not list them:

- ``_navcell_structure``: the bytes of a .navcell.npz file;
- ``_navcell_record``: JSON with the format version, the stats, the avatar (and the preset
  it came from), a fingerprint and an object id per baked object, how the objects were
  chosen, the structure's size and SHA-256, and a token naming this bake.
"""

import hashlib
import json
import uuid

from .fileformat import dumps, loads

STRUCTURE = "_navcell_structure"
RECORD = "_navcell_record"
VERSION = 2      # 2: the structure's size and SHA-256 are in the record


class StoredBakeError(ValueError):
    """A stored bake that cannot be read back (damaged, truncated, or not a bake)."""


def write(block, cells, objects, ids=None, **about):
    """Store ``cells`` baked from ``objects`` ({name: fingerprint}, in object id order, or
    with ``ids`` {name: object id}); ``about`` adds fields to the record (preset, source).
    Returns the record; its 'unreadable' says why, when the bytes do not load back (the
    structure in hand still works, until the file is reopened). Raises StoredBakeError
    when the block does not keep the bytes."""
    raw = dumps(cells, "npz")
    ids = ids if ids is not None else {name: i for i, name in enumerate(objects)}
    record = {"version": VERSION, "stats": cells.stats(), "objects": objects, "ids": ids,
              "avatar": cells.avatar.to_dict(), "bake": uuid.uuid4().hex, "size": len(raw),
              "sha256": hashlib.sha256(raw).hexdigest(), **about}
    try:    # the structure in hand walks; one that does not read back is lost on reopening
        loads(raw, "npz", name="the bake")
    except ValueError as exc:
        record["unreadable"] = str(exc)
    _put(block, STRUCTURE, raw)
    _put(block, RECORD, json.dumps(record))
    return record


def _put(block, key, value):
    # assigning bytes to an ID property that exists keeps only the bytes before the first
    # NUL; a property made afresh keeps them all. Read back what was stored, to be sure.
    if key in block:
        del block[key]
    block[key] = value
    kept = block[key]
    kept = bytes(kept) if isinstance(value, bytes) else kept
    if kept != value:
        raise StoredBakeError(f"the scene kept {len(kept)} of {len(value)} bytes of "
                              f"{key}: the bake was not stored")


def record(block):
    """The bake's record, or None when there is no bake. Raises StoredBakeError for one
    that cannot be read and ValueError for one from a newer NavCell Walk."""
    raw = block.get(RECORD)
    if raw is None:
        return None
    try:
        data = json.loads(raw)
        if not isinstance(data, dict) or not isinstance(data.get("objects"), dict):
            raise ValueError("not a NavCell record")
    except (TypeError, ValueError) as exc:
        raise StoredBakeError(f"the bake's record cannot be read ({exc})") from None
    if data.get("version", 0) > VERSION:
        raise ValueError("this scene's bake is from a newer NavCell Walk: update the add-on "
                         "or bake again")
    return data


def structure_bytes(block, data):
    """The stored structure's bytes, checked against the record ``data``."""
    raw = block.get(STRUCTURE)
    if raw is None:
        raise StoredBakeError("the bake's structure is missing")
    raw = bytes(raw)
    size = data.get("size")
    if size is not None and len(raw) != size:
        raise StoredBakeError(f"the stored bake is damaged: {len(raw):,} of {size:,} bytes "
                              "are left")
    digest = data.get("sha256")
    if digest is not None and hashlib.sha256(raw).hexdigest() != digest:
        raise StoredBakeError("the stored bake is damaged: its bytes changed since the bake")
    return raw


def structure(block, name):
    """The stored CellStructure (``name`` names it in errors); StoredBakeError when it
    cannot be read."""
    data = record(block)
    if data is None:
        return None
    raw = structure_bytes(block, data)
    try:
        return loads(raw, "npz", name=name)
    except ValueError as exc:
        raise StoredBakeError(str(exc)) from None


def clear(block):
    for key in (STRUCTURE, RECORD):
        if key in block:
            del block[key]
