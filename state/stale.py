"""Which objects make a bake out of date: edited or moved, deleted, hidden or now passing
through, added, shown or no longer passing. Depsgraph updates note the objects touched;
each is looked at (its fingerprint against the baked one) when asked."""

import bpy

from ..navcell.blender import fingerprint
from . import storage
from .sources import members

_bakes = {}   # (scene pointer, bake token) -> what is known of the objects since that bake


@bpy.app.handlers.persistent
def note_changes(scene, depsgraph):
    """Remember which objects' geometry or transform changed, and that membership (what
    is visible, hidden, added, deleted, passing) must be looked at again."""
    edited = {update.id.original.name for update in depsgraph.updates
              if isinstance(update.id, bpy.types.Object) and
              (update.is_updated_geometry or update.is_updated_transform)}
    for known in _bakes.values():
        known["pending"] |= edited
    membership_changed()


def membership_changed():
    for known in _bakes.values():
        known["members"] = None


@bpy.app.handlers.persistent
def forget_changes(*_):
    """A file was opened, or undo or redo replaced the data: look at everything again."""
    _bakes.clear()


def _known(scene, record):
    key = (scene.as_pointer(), record.get("bake"))
    if key not in _bakes:      # nothing known yet: look at every baked object once
        _bakes[key] = {"pending": set(record["objects"]), "edited": set(), "members": None}
    return _bakes[key]


def stale_objects(context):
    """[(name, why)] of the objects that make the bake out of date: 'edited' (geometry or
    transform changed), 'gone' (deleted, hidden, or now passing through), 'new' (added,
    shown, or no longer passing through)."""
    scene = context.scene
    try:
        record = storage.record(scene)
    except ValueError:
        return []
    if record is None:
        return []
    baked = record["objects"]
    known = _known(scene, record)
    if known["members"] is None:
        known["members"] = members(context, record)
    now = known["members"]
    if known["pending"]:
        depsgraph = context.evaluated_depsgraph_get()
        for name in known["pending"] & set(baked) & set(now):
            if fingerprint(now[name], depsgraph) != baked[name]:
                known["edited"].add(name)
            else:
                known["edited"].discard(name)
        known["pending"].clear()
    stale = [(name, "gone") for name in baked if name not in now]
    stale += [(name, "new") for name in now if name not in baked]
    stale += [(name, "edited") for name in known["edited"] if name in now and name in baked]
    return sorted(stale)


def bake_finished(scene, record):
    """A new bake matches the scene: nothing is stale."""
    _bakes[(scene.as_pointer(), record["bake"])] = {"pending": set(), "edited": set(),
                                                    "members": None}
