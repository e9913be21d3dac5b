"""navcell.export: write the scene's bake to a .navcell.npz or .navcell.json file."""

import bpy
from bpy_extras.io_utils import ExportHelper

from ..navcell.fileformat import save
from ..state import storage

SUFFIXES = (".navcell.npz", ".navcell.json")


class NAVCELL_OT_export(bpy.types.Operator, ExportHelper):
    """Export the baked cell structure for other tools (.navcell.npz compact, .navcell.json
    readable; the format is documented with the add-on)"""

    bl_idname = "navcell.export"
    bl_label = "Export NavCell"

    filename_ext = ".navcell.npz"
    filter_glob: bpy.props.StringProperty(default="*.navcell.npz;*.navcell.json",
                                          options={"HIDDEN"})

    @classmethod
    def poll(cls, context):
        return storage.RECORD in context.scene

    def check(self, context):
        # either ending is fine; add the compact one only when neither is there
        if self.filepath.lower().endswith(SUFFIXES):
            return False
        self.filepath = bpy.path.ensure_ext(self.filepath, self.filename_ext)
        return True

    def execute(self, context):
        self.check(context)
        try:
            cells = storage.structure(context.scene)
            if cells is None:
                raise ValueError("this scene has no bake: bake first")
            save(cells, self.filepath)
        except (OSError, ValueError) as exc:
            self.report({"ERROR"}, f"NavCell export: {exc}")
            return {"CANCELLED"}
        self.report({"INFO"}, f"NavCell: exported {self.filepath}")
        return {"FINISHED"}


classes = (NAVCELL_OT_export,)
