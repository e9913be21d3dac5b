"""NavCell Walk: the Blender extension's entry point (register/unregister only)."""

import bpy

from .operators import bake, bake_ifc, check, clear, export, update, walk, walkthrough
from .ui import menus, overlay, panel, prefs, settings, walkthrough_panel

classes = (*settings.classes, *prefs.classes, *bake.classes, *update.classes, *clear.classes,
           *export.classes, *walk.classes, *check.classes, *panel.classes, *menus.classes,
           *bake_ifc.classes, *walkthrough.classes, *walkthrough_panel.classes)
entries = (*menus.menus, *bake_ifc.menus)


def register():
    for cls in classes:
        bpy.utils.register_class(cls)
    bpy.types.Scene.navcell = bpy.props.PointerProperty(type=settings.NavCellSettings)
    bpy.types.Object.navcell = bpy.props.PointerProperty(type=settings.NavCellObjectSettings)
    for handlers, handler in panel.handlers:
        handlers.append(handler)
    overlay.register()
    for menu, entry in entries:
        menu.append(entry)
    # scenes of the file already open get the preferred avatar once the add-on is on
    bpy.app.timers.register(prefs.apply_default_avatar, first_interval=0.0)


def unregister():
    if bpy.app.timers.is_registered(prefs.apply_default_avatar):
        bpy.app.timers.unregister(prefs.apply_default_avatar)
    overlay.unregister()
    for menu, entry in entries:
        menu.remove(entry)
    for handlers, handler in panel.handlers:
        if handler in handlers:
            handlers.remove(handler)
    del bpy.types.Scene.navcell
    del bpy.types.Object.navcell
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
