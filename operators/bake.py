"""navcell.bake: build the cell structure of the scene's meshes and keep it in the scene."""

import threading
import time

import bpy

from ..navcell.blender import mesh_objects, scene_mesh
from ..navcell.build import build
from . import storage


class NAVCELL_OT_bake(bpy.types.Operator):
    """Bake the cell structure of the visible (or selected, or one collection's) meshes for
    walking; Esc cancels and keeps the previous bake"""

    bl_idname = "navcell.bake"
    bl_label = "Bake NavCell"
    bl_options = {"REGISTER", "UNDO"}

    _timer = None
    _worker = None

    def _inputs(self, context):
        settings = context.scene.navcell
        collection = settings.collection.name if settings.source == "COLLECTION" and \
            settings.collection else None
        if settings.source == "COLLECTION" and collection is None:
            raise ValueError("choose the collection to bake")
        objects = mesh_objects(context.view_layer, collection=collection,
                               selected_only=settings.source == "SELECTED")
        if not objects:
            raise ValueError("no visible mesh objects to bake")
        prints = {}
        scene = scene_mesh(context.evaluated_depsgraph_get(), objects, prints)
        return scene, settings.avatar(), prints

    def execute(self, context):
        wm = context.window_manager
        wm.progress_begin(0, 2)
        try:
            scene, avatar, prints = self._inputs(context)
            wm.progress_update(1)
            cells = build(scene, avatar)
        except ValueError as exc:
            self.report({"ERROR"}, f"NavCell bake: {exc}")
            return {"CANCELLED"}
        finally:
            wm.progress_end()
        return self._finish(context, cells, prints)

    def invoke(self, context, event):
        try:
            scene, avatar, prints = self._inputs(context)
        except ValueError as exc:
            self.report({"ERROR"}, f"NavCell bake: {exc}")
            return {"CANCELLED"}
        self._prints = prints
        self._result = {}
        self._started = time.perf_counter()

        def work():
            try:
                self._result["cells"] = build(scene, avatar)
            except Exception as exc:  # reported from the main thread
                self._result["error"] = exc

        self._worker = threading.Thread(target=work, daemon=True)
        self._worker.start()
        wm = context.window_manager
        wm.progress_begin(0, 100)
        self._timer = wm.event_timer_add(0.1, window=context.window)
        wm.modal_handler_add(self)
        context.workspace.status_text_set(f"Baking NavCell: {scene.face_count} faces "
                                          "(Esc to cancel)")
        return {"RUNNING_MODAL"}

    def modal(self, context, event):
        if event.type == "ESC":
            self._stop(context)
            self.report({"WARNING"}, "NavCell bake cancelled; the previous bake is kept")
            return {"CANCELLED"}
        if event.type != "TIMER":
            return {"PASS_THROUGH"}
        elapsed = time.perf_counter() - self._started
        context.window_manager.progress_update(min(99, int(100 * (1 - 1 / (1 + elapsed)))))
        if self._worker.is_alive():
            return {"RUNNING_MODAL"}
        self._stop(context)
        if "error" in self._result:
            self.report({"ERROR"}, f"NavCell bake: {self._result['error']}")
            return {"CANCELLED"}
        return self._finish(context, self._result["cells"], self._prints)

    def _stop(self, context):
        wm = context.window_manager
        wm.event_timer_remove(self._timer)
        wm.progress_end()
        context.workspace.status_text_set(None)

    def _finish(self, context, cells, prints):
        from ..ui.panel import bake_finished

        storage.store(context.scene, cells, prints)
        bake_finished(context.scene)
        stats = cells.stats()
        self.report({"INFO"}, f"NavCell: {stats['faces']} faces, {stats['cells']} cells in "
                              f"{stats['build_seconds']:.2f} s")
        return {"FINISHED"}


classes = (NAVCELL_OT_bake,)
