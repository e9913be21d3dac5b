"""Menu entries, so that every operator is found with F3 too: View > NavCell, and
File > Export > NavCell."""

import bpy


class NAVCELL_MT_view(bpy.types.Menu):
    bl_label = "NavCell"
    bl_idname = "NAVCELL_MT_view"

    def draw(self, context):
        layout = self.layout
        layout.operator("navcell.walk")
        layout.operator("navcell.bake")
        layout.operator("navcell.update")
        layout.operator("navcell.clear")
        layout.operator("navcell.export")
        layout.operator("navcell.check")


def view_menu(self, context):
    self.layout.menu(NAVCELL_MT_view.bl_idname)


def export_menu(self, context):
    self.layout.operator("navcell.export", text="NavCell (.navcell.npz, .navcell.json)")


classes = (NAVCELL_MT_view,)
menus = ((bpy.types.VIEW3D_MT_view, view_menu), (bpy.types.TOPBAR_MT_file_export, export_menu))
