"""navcell.bake_ifc: bake an IFC file straight into the scene's bake, importing nothing.

The file is read with ifcopenshell (bpy-free: ``navcell.ifc``), so the bake holds every
product's GlobalId and class, doors pass unless asked to block, and the scene's objects
are not touched. ifcopenshell comes with Bonsai; without it the operator says so.
"""

import bpy
from bpy_extras.io_utils import ImportHelper

from ..navcell.build import build
from ..navcell.ifc import read_ifc
from ..navcell.optional import MissingDependency
from ..state import stale, storage
from ..ui.settings import metre


class NAVCELL_OT_bake_ifc(bpy.types.Operator, ImportHelper):
    """Bake an IFC file's building for walking without importing its geometry (doors are
    walked through unless kept closed); needs ifcopenshell, which Bonsai brings"""

    bl_idname = "navcell.bake_ifc"
    bl_label = "Bake IFC File"
    bl_options = {"REGISTER", "UNDO"}

    filename_ext = ".ifc"
    filter_glob: bpy.props.StringProperty(default="*.ifc", options={"HIDDEN"})
    doors: bpy.props.EnumProperty(
        name="Doors", description="What the avatar does at IfcDoor products",
        items=[("PASS", "Walk Through", "Doors are left out: the avatar walks through"),
               ("BLOCK", "Closed", "Doors are kept as geometry: closed doors stop the avatar")],
        default="PASS")

    def execute(self, context):
        wm = context.window_manager
        wm.progress_begin(0, 100)
        try:
            avatar = context.scene.navcell.avatar()
            scene = read_ifc(self.filepath, doors=self.doors.lower(), scale=metre(context.scene),
                             progress=lambda share: wm.progress_update(int(90 * share)))
            cells = build(scene, avatar)
        except (ValueError, FileNotFoundError, MissingDependency) as exc:
            self.report({"ERROR"}, f"NavCell IFC bake: {exc}")
            return {"CANCELLED"}
        finally:
            wm.progress_end()
        return self._finish(context, cells)

    def _finish(self, context, cells):
        # no Blender object went into this bake: none of them can make it stale
        try:
            data = storage.store(context.scene, cells, {}, preset=context.scene.navcell.preset,
                                 source={"kind": "IFC", "file": self.filepath})
        except ValueError as exc:
            self.report({"ERROR"}, f"NavCell IFC bake: {exc}")
            return {"CANCELLED"}
        stale.bake_finished(context.scene, data)
        if storage.warning(data):
            self.report({"WARNING"}, f"NavCell IFC bake: {storage.warning(data)}")
        stats = cells.stats()
        self.report({"INFO"}, f"NavCell: baked {bpy.path.basename(self.filepath)}: "
                              f"{len(cells.scene.objects)} IFC products, {stats['faces']} "
                              f"faces, {stats['cells']} cells")
        return {"FINISHED"}


def import_menu(self, context):
    self.layout.operator(NAVCELL_OT_bake_ifc.bl_idname, text="NavCell: Bake IFC File (.ifc)")


classes = (NAVCELL_OT_bake_ifc,)
menus = ((bpy.types.TOPBAR_MT_file_import, import_menu),)
