"""navcell.clear: remove the scene's bake."""

import bpy

from ..state import storage


class NAVCELL_OT_clear(bpy.types.Operator):
    """Remove the baked cell structure from this scene"""

    bl_idname = "navcell.clear"
    bl_label = "Clear NavCell Bake"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        return storage.RECORD in context.scene

    def execute(self, context):
        storage.clear(context.scene)
        self.report({"INFO"}, "NavCell bake cleared")
        return {"FINISHED"}


classes = (NAVCELL_OT_clear,)
