"""The bake as custom data of the scene: survives save, reload, undo and appending.

Two ID properties whose names start with an underscore, so Blender's Custom Properties
panel does not list them: the structure as the bytes of a .navcell.npz file, and a small
JSON record (format version, stats, avatar, and a fingerprint per baked object).
"""

import json

from ..navcell.fileformat import dumps, loads

STRUCTURE = "_navcell_structure"
RECORD = "_navcell_record"
VERSION = 1

_cache = {}   # scene pointer -> (the bytes object's identity, the loaded structure)


def store(scene, cells, objects):
    """Save ``cells`` baked from ``objects`` ({name: fingerprint}) into the scene."""
    stats = cells.stats()
    scene[STRUCTURE] = dumps(cells, "npz")
    scene[RECORD] = json.dumps({"version": VERSION, "stats": stats, "objects": objects,
                                "avatar": cells.avatar.to_dict()})
    _cache.pop(scene.as_pointer(), None)


def record(scene):
    """The bake's record, or None when the scene has no bake.

    Raises ValueError for a bake written by a newer NavCell Walk.
    """
    raw = scene.get(RECORD)
    if raw is None:
        return None
    data = json.loads(raw)
    if data.get("version", 0) > VERSION:
        raise ValueError("this scene's bake is from a newer NavCell Walk: update the add-on "
                         "or bake again")
    return data


def structure(scene):
    """The baked CellStructure, or None. Loaded once per stored bake, then cached."""
    raw = scene.get(STRUCTURE)
    if raw is None:
        return None
    record(scene)
    key = scene.as_pointer()
    cached = _cache.get(key)
    if cached is not None and cached[0] == id(raw) and cached[1] == len(raw):
        return cached[2]
    cells = loads(bytes(raw), "npz", name=f"the bake in scene {scene.name!r}")
    _cache[key] = (id(raw), len(raw), cells)
    return cells


def clear(scene):
    for key in (STRUCTURE, RECORD):
        if key in scene:
            del scene[key]
    _cache.pop(scene.as_pointer(), None)
