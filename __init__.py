"""NavCell Walk: the Blender extension's entry point (register/unregister only)."""

import bpy

from .operators import bake, clear, export
from .ui import panel, settings

classes = (*settings.classes, *bake.classes, *clear.classes, *export.classes,
           *panel.classes)


def register():
    for cls in classes:
        bpy.utils.register_class(cls)
    bpy.types.Scene.navcell = bpy.props.PointerProperty(type=settings.NavCellSettings)
    for handlers, handler in panel.handlers:
        handlers.append(handler)


def unregister():
    for handlers, handler in panel.handlers:
        if handler in handlers:
            handlers.remove(handler)
    del bpy.types.Scene.navcell
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
