"""The bake as custom data of the scene: survives save, reload, undo and appending.

Two ID properties whose names start with an underscore, so Blender's Custom Properties
panel does not list them: the structure as the bytes of a .navcell.npz file, and a small
JSON record (format version, stats, avatar, a fingerprint and object id per baked
object, and a token naming this bake).
"""

import json
import uuid

from ..navcell.build import build
from ..navcell.fileformat import dumps, loads

STRUCTURE = "_navcell_structure"
RECORD = "_navcell_record"
VERSION = 1

_cache = {}   # scene pointer -> (bake token, the loaded structure)


def store(scene, cells, objects, ids=None):
    """Save ``cells`` baked from ``objects`` ({name: fingerprint}, in object id order, or
    with ``ids`` {name: object id}) into the scene."""
    stats = cells.stats()
    token = uuid.uuid4().hex
    ids = ids if ids is not None else {name: i for i, name in enumerate(objects)}
    scene[STRUCTURE] = dumps(cells, "npz")
    scene[RECORD] = json.dumps({"version": VERSION, "stats": stats, "objects": objects,
                                "ids": ids, "avatar": cells.avatar.to_dict(),
                                "bake": token})
    # the structure in hand stays the loaded one: an update edits it in place next time
    _cache[scene.as_pointer()] = (token, cells)


def object_ids(record):
    """{object name: object id in the baked scene} of a bake's record."""
    return record.get("ids") or {name: i for i, name in enumerate(record["objects"])}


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
    token = record(scene).get("bake")
    key = scene.as_pointer()
    cached = _cache.get(key)
    if cached is not None and token is not None and cached[0] == token:
        return cached[1]
    cells = loads(bytes(raw), "npz", name=f"the bake in scene {scene.name!r}")
    _cache[key] = (token, cells)
    return cells


def clear(scene):
    for key in (STRUCTURE, RECORD):
        if key in scene:
            del scene[key]
    _cache.pop(scene.as_pointer(), None)


def structure_or_build(context, incremental=False):
    """(the scene's bake, None), or with no bake (a structure of the visible meshes built
    now, a note saying so)."""
    cells = structure(context.scene)
    if cells is not None:
        return cells, None
    from ..navcell.blender import mesh_objects, scene_mesh

    objects = mesh_objects(context.view_layer)
    if not objects:
        raise ValueError("no visible mesh objects to walk on")
    mesh = scene_mesh(context.evaluated_depsgraph_get(), objects)
    cells = build(mesh, context.scene.navcell.avatar(), incremental=incremental)
    how = "incrementally as you walk" if incremental else "for this once"
    return cells, f"NavCell: no bake yet, building {mesh.face_count} faces {how}"
