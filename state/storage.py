"""The scene's bake (``navcell.stored``: custom properties that survive save, reload, undo
and appending), loaded once per bake and checked, so a bake that cannot be read is said
as such instead of walked on or shown as if it were fine."""

import bpy

from ..navcell import stored
from ..navcell.blender import scene_mesh
from ..navcell.build import build
from ..navcell.stored import StoredBakeError
from .sources import bake_objects

RECORD = stored.RECORD

_cache = {}      # scene pointer -> (bake token, the loaded structure)
_verdicts = {}   # (scene pointer, bake token) -> None when the stored bytes check out, or why not


def store(scene, cells, objects, ids=None, **about):
    """Save ``cells`` baked from ``objects`` ({name: fingerprint}) into the scene."""
    data = stored.write(scene, cells, objects, ids, **about)
    # the structure in hand stays the loaded one: an update edits it in place next time
    _cache[scene.as_pointer()] = (data["bake"], cells)
    _verdicts[(scene.as_pointer(), data["bake"])] = None
    return data


def warning(data):
    """What to warn of a bake just stored (its record ``data``), or None."""
    if data.get("unreadable"):
        return (f"walk on it now, but it will be lost when the file is reopened: it does not "
                f"read back ({data['unreadable']})")
    return None


def object_ids(record):
    """{object name: object id in the baked scene} of a bake's record."""
    return record.get("ids") or {name: i for i, name in enumerate(record["objects"])}


def object_names(record):
    """{object id: object name} of a bake's record."""
    return {i: name for name, i in object_ids(record).items()}


def record(scene):
    """The bake's record, or None when the scene has no bake (ValueError when unreadable)."""
    return stored.record(scene)


def problem(scene):
    """Why the scene's stored bake cannot be used, or None (also None with no bake).
    The bytes are checked once per bake, not on every redraw."""
    try:
        data = stored.record(scene)
    except ValueError as exc:
        return str(exc)
    if data is None:
        return None
    key = (scene.as_pointer(), data.get("bake"))
    cached = _cache.get(key[0])
    if data.get("unreadable") and (cached is None or cached[0] != key[1]):
        return f"it did not read back when it was made ({data['unreadable']})"
    if key not in _verdicts:
        try:
            stored.structure_bytes(scene, data)
            _verdicts[key] = None
        except StoredBakeError as exc:
            _verdicts[key] = str(exc)
    return _verdicts[key]


def bake_token(scene):
    """What tells the scene's stored bake from any other (None: no bake)."""
    data = stored.record(scene)
    return None if data is None else data.get("bake")


def structure(scene):
    """The baked CellStructure, or None. Loaded once per stored bake, then cached; raises
    ValueError (StoredBakeError) when the stored bake cannot be read."""
    data = stored.record(scene)
    if data is None:
        return None
    token = data.get("bake")
    key = scene.as_pointer()
    cached = _cache.get(key)
    if cached is not None and token is not None and cached[0] == token:
        return cached[1]
    try:
        cells = stored.structure(scene, f"the bake in scene {scene.name!r}")
    except StoredBakeError as exc:
        _verdicts[(key, token)] = str(exc)
        raise StoredBakeError(f"the bake in scene {scene.name!r} cannot be read: {exc}; "
                              "bake again") from None
    _cache[key] = (token, cells)
    return cells


def forget(scene):
    """Drop the structure in hand: the next use loads the stored one."""
    _cache.pop(scene.as_pointer(), None)


def clear(scene):
    stored.clear(scene)
    forget(scene)


@bpy.app.handlers.persistent
def check_stored(*_):
    """A file was opened: forget what was loaded, and check every scene's stored bake now
    (the panel then says which cannot be read)."""
    _cache.clear()
    _verdicts.clear()
    for scene in bpy.data.scenes:
        problem(scene)


def structure_or_build(context, incremental=False):
    """(the scene's bake, {object id: name}, None), or with no bake (a structure of the
    objects a bake would take, built now, their names, a note saying so)."""
    scene = context.scene
    cells = structure(scene)
    if cells is not None:
        return cells, object_names(record(scene)), None
    objects = bake_objects(context)
    mesh = scene_mesh(context.evaluated_depsgraph_get(), objects)
    cells = build(mesh, scene.navcell.avatar(), incremental=incremental)
    how = "incrementally as you walk" if incremental else "for this once"
    return cells, dict(enumerate(o.name for o in objects)), \
        f"NavCell: no bake yet, building {mesh.face_count} faces {how}"
