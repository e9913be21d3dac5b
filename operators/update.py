"""navcell.update: re-bake only the objects changed since the bake (§4.1's edits)."""

import bpy

from ..navcell.blender import scene_mesh
from ..state import stale, storage
from ..state.sources import members
from .bake import redraw_all


class NAVCELL_OT_update(bpy.types.Operator):
    """Re-bake only what changed since the bake: faces of objects edited, moved, deleted,
    hidden or now passing through are taken out; those of objects edited, moved, added,
    shown or no longer passing through are put in"""

    bl_idname = "navcell.update"
    bl_label = "Update NavCell Bake"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        return storage.RECORD in context.scene

    def execute(self, context):
        scene = context.scene
        try:
            record = storage.record(scene)
            cells = storage.structure(scene)
            if cells is None:
                raise ValueError("this scene has no bake: bake first")
            stale.forget_changes()     # look at every object now, noticed changing or not
            changed = stale.stale_objects(context)
            now = members(context, record)
            fingerprints, ids = dict(record["objects"]), storage.object_ids(record)
            depsgraph = context.evaluated_depsgraph_get()
            for name, _ in changed:
                self._update(cells, depsgraph, now.get(name), name, fingerprints, ids)
            data = storage.store(scene, cells, fingerprints, ids, preset=record.get("preset"),
                                 source=record.get("source"))
        except ValueError as exc:
            # an edit that failed half way leaves the structure in hand unlike the stored one
            storage.forget(scene)
            self.report({"ERROR"}, f"NavCell update: {exc}")
            return {"CANCELLED"}
        stale.bake_finished(scene, data)
        redraw_all(context)
        if storage.warning(data):
            self.report({"WARNING"}, f"NavCell update: {storage.warning(data)}")
        stats = cells.stats()
        self.report({"INFO"}, f"NavCell: updated {len(changed)} object(s); {stats['faces']:,} "
                              f"faces, {stats['cells']:,} cells")
        return {"FINISHED"}

    def _update(self, cells, depsgraph, obj, name, fingerprints, ids):
        """Take the object's old faces out (if it had any) and its faces now in (if it
        is still one the bake takes)."""
        if name in ids and ids[name] in cells.scene.object_ids:
            cells.remove_object(ids[name])
        if obj is None:
            fingerprints.pop(name, None)
            ids.pop(name, None)
            return
        if name not in ids:
            ids[name] = max(ids.values(), default=-1) + 1
        prints = {}
        mesh = scene_mesh(depsgraph, [obj], prints)
        if mesh.face_count:
            cells.add_object(ids[name], mesh.vertices, mesh.polygons)
        fingerprints[name] = prints[name]


classes = (NAVCELL_OT_update,)
