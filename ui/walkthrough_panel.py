"""Sub-panels of the NavCell tab: baking an IFC file, the walkthrough animation and the
viewpoints saved while walking."""

import bpy

from ..state.viewpoints import viewpoints
from .panel import NAVCELL_PT_main


class InTheTab:
    """Where the sub-panels go: under the NavCell tab's main panel."""

    bl_space_type = NAVCELL_PT_main.bl_space_type
    bl_region_type = NAVCELL_PT_main.bl_region_type
    bl_category = NAVCELL_PT_main.bl_category
    bl_parent_id = NAVCELL_PT_main.__name__


class NAVCELL_PT_ifc(InTheTab, bpy.types.Panel):
    bl_label = "IFC"
    bl_options = {"DEFAULT_CLOSED"}

    def draw(self, context):
        layout = self.layout
        layout.label(text="No import: baked from the file")
        layout.operator("navcell.bake_ifc", text="Bake IFC File...", icon="FILE_3D")


class NAVCELL_PT_walkthrough(InTheTab, bpy.types.Panel):
    bl_label = "Walkthrough"

    def draw(self, context):
        layout = self.layout
        active = context.active_object
        camera = context.scene.camera
        col = layout.column(align=True)
        if active is not None and active.type == "CURVE":
            col.label(text=f"Path: {active.name}", icon="CURVE_DATA")
        else:
            col.label(text="Make a curve active to walk along it", icon="INFO")
        col.label(text=f"Camera: {camera.name if camera else 'a new one'}",
                  icon="CAMERA_DATA")
        row = layout.row()
        row.enabled = active is not None and active.type == "CURVE"
        row.operator("navcell.walkthrough", icon="RENDER_ANIMATION")
        layout.label(text="In the walk: R records, V saves a view")
        box = layout.box()
        row = box.row()
        row.label(text="Viewpoints", icon="OUTLINER_OB_CAMERA")
        row.operator("navcell.save_viewpoint", text="", icon="ADD")
        saved = viewpoints(context.scene)
        if not saved:
            box.label(text="None saved yet")
        col = box.column(align=True)
        for obj in saved:
            col.operator("navcell.go_to_viewpoint", text=obj.name,
                         icon="HIDE_OFF").name = obj.name


classes = (NAVCELL_PT_ifc, NAVCELL_PT_walkthrough)
