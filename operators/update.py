"""navcell.update: re-bake only the objects changed since the bake (§4.1's edits)."""

import bpy

from ..navcell.blender import scene_mesh
from ..ui.panel import bake_finished, stale_objects
from . import storage


class NAVCELL_OT_update(bpy.types.Operator):
    """Re-bake only the objects changed, moved or deleted since the bake: their faces are
    taken out of the cell structure and put back as they are now"""

    bl_idname = "navcell.update"
    bl_label = "Update NavCell Bake"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        return storage.record(context.scene) is not None

    def execute(self, context):
        scene = context.scene
        try:
            record = storage.record(scene)
            cells = storage.structure(scene)
            changed = stale_objects(context)
            fingerprints, ids = dict(record["objects"]), storage.object_ids(record)
            depsgraph = context.evaluated_depsgraph_get()
            for name in changed:
                self._update(cells, scene, depsgraph, name, fingerprints, ids)
        except ValueError as exc:
            self.report({"ERROR"}, f"NavCell update: {exc}")
            return {"CANCELLED"}
        storage.store(scene, cells, fingerprints, ids)
        bake_finished(scene)
        stats = cells.stats()
        self.report({"INFO"}, f"NavCell: updated {len(changed)} object(s); {stats['faces']} "
                              f"faces, {stats['cells']} cells")
        return {"FINISHED"}

    def _update(self, cells, scene, depsgraph, name, fingerprints, ids):
        object_id = ids[name]
        if object_id in cells.scene.object_ids:
            cells.remove_object(object_id)
        obj = scene.objects.get(name)
        if obj is None or obj.type != "MESH":
            del fingerprints[name], ids[name]
            return
        prints = {}
        mesh = scene_mesh(depsgraph, [obj], prints)
        if mesh.face_count:
            cells.add_object(object_id, mesh.vertices, mesh.polygons)
        fingerprints[name] = prints[name]


classes = (NAVCELL_OT_update,)
