"""navcell.export: write the scene's bake to a .navcell.npz or .navcell.json file."""

import os

import bpy
from bpy_extras.io_utils import ExportHelper

from ..navcell.fileformat import SUFFIXES, save
from ..state import storage

FORMATS = {kind.upper(): suffix for suffix, kind in SUFFIXES.items()}
# endings a typed name may have, the file format's first: each says its format
ENDINGS = (*((suffix, kind.upper()) for suffix, kind in SUFFIXES.items()),
           *((f".{kind}", kind.upper()) for kind in SUFFIXES.values()))


def split_ending(path):
    """(the path without a format's ending, that format or None)."""
    lower = path.lower()
    for ending, kind in ENDINGS:
        if lower.endswith(ending):
            return path[:-len(ending)], kind
    return path, None


class NAVCELL_OT_export(bpy.types.Operator, ExportHelper):
    """Export the baked cell structure for other tools (.navcell.npz compact, .navcell.json
    readable; the format is documented with the add-on)"""

    bl_idname = "navcell.export"
    bl_label = "Export NavCell"

    filename_ext = FORMATS["NPZ"]
    filter_glob: bpy.props.StringProperty(default="*.navcell.npz;*.navcell.json",
                                          options={"HIDDEN"})
    format: bpy.props.EnumProperty(
        name="Format", items=[("NPZ", "NPZ (compact)", ".navcell.npz: numpy arrays, zipped"),
                              ("JSON", "JSON (readable)", ".navcell.json: JSON text")])
    # the format the name was last given for: a format just picked renames the file, a
    # name just typed with an ending (.json, .npz) picks the format
    named_for: bpy.props.StringProperty(default="NPZ", options={"HIDDEN", "SKIP_SAVE"})

    @classmethod
    def poll(cls, context):
        return storage.RECORD in context.scene

    def check(self, context):
        stem, typed = split_ending(self.filepath)
        if typed is not None and self.format == self.named_for:
            self.format = typed
        self.named_for = self.format
        named = stem + FORMATS[self.format]
        changed = named != self.filepath
        self.filepath = named
        return changed

    def execute(self, context):
        try:
            given = bpy.path.abspath(self.filepath)       # // is the .blend file's folder
            if not os.path.basename(split_ending(given)[0]) or os.path.isdir(given):
                raise ValueError(f"{self.filepath!r} names no file: give the file a name")
            self.check(context)
            path = bpy.path.abspath(self.filepath)
            cells = storage.structure(context.scene)
            if cells is None:
                raise ValueError("this scene has no bake: bake first")
            save(cells, path)
        except (OSError, ValueError) as exc:
            self.report({"ERROR"}, f"NavCell export: {exc}")
            return {"CANCELLED"}
        self.report({"INFO"}, f"NavCell: exported {path}")
        return {"FINISHED"}


classes = (NAVCELL_OT_export,)
