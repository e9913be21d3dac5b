"""navcell.bake: build the cell structure of the scene's meshes and keep it in the scene."""

import bpy

from ..navcell.blender import scene_mesh
from ..navcell.build import build
from ..state import stale, storage
from ..state.sources import bake_objects
from .background import BackgroundJob


def redraw_all(context):
    """Redraw every area: the sidebar shows the new bake without waiting for the mouse."""
    for window in context.window_manager.windows:
        for area in window.screen.areas:
            area.tag_redraw()


class NAVCELL_OT_bake(BackgroundJob, bpy.types.Operator):
    """Bake the cell structure of the visible (or selected, or one collection's) meshes for
    walking, leaving out what passes through; Esc cancels and keeps the previous bake"""

    bl_idname = "navcell.bake"
    bl_label = "Bake NavCell"
    bl_options = {"REGISTER", "UNDO"}
    cancelled_text = "NavCell bake cancelled; the previous bake is kept"

    def _inputs(self, context):
        """The mesh and avatar to bake; keeps the objects' fingerprints and what the record
        says of the bake (the preset, how the objects were chosen)."""
        settings = context.scene.navcell
        objects = bake_objects(context)
        self._prints = {}
        mesh = scene_mesh(context.evaluated_depsgraph_get(), objects, self._prints)
        source = {"kind": settings.source}
        if settings.source == "COLLECTION":
            source["collection"] = settings.collection.name
        self._about = {"preset": settings.preset, "source": source}
        return mesh, settings.avatar()

    def execute(self, context):
        try:
            mesh, avatar = self._inputs(context)
            cells = build(mesh, avatar)
        except ValueError as exc:
            self.report({"ERROR"}, f"NavCell bake: {exc}")
            return {"CANCELLED"}
        return self.job_done(context, cells)

    def invoke(self, context, event):
        try:
            mesh, avatar = self._inputs(context)
        except ValueError as exc:
            self.report({"ERROR"}, f"NavCell bake: {exc}")
            return {"CANCELLED"}
        return self.start_job(context, f"Baking NavCell: {mesh.face_count:,} faces",
                              lambda progress: build(mesh, avatar, progress=progress))

    def job_done(self, context, cells):
        try:
            data = storage.store(context.scene, cells, self._prints, **self._about)
        except ValueError as exc:
            self.report({"ERROR"}, f"NavCell bake: {exc}")
            return {"CANCELLED"}
        stale.bake_finished(context.scene, data)
        redraw_all(context)
        if storage.warning(data):
            self.report({"WARNING"}, f"NavCell bake: {storage.warning(data)}")
        stats = cells.stats()
        self.report({"INFO"}, f"NavCell: {stats['faces']:,} faces, {stats['cells']:,} cells "
                              f"in {stats['build_seconds']:.2f} s")
        return {"FINISHED"}


classes = (NAVCELL_OT_bake,)
