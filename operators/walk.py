"""navcell.walk: walk the viewport (or the active camera) at eye height on the bake.

The walking itself is ``navcell.controller.WalkController``; this operator only turns
Blender's events into its inputs on a 60 Hz timer and applies the pose it returns.
"""

import gc
import math
import time

import bpy
from mathutils import Matrix, Vector

from ..navcell.controller import Inputs, WalkController, start_point
from ..state import storage
from ..state.walking import walking
from ..ui.settings import metre as scene_metre
from .camera_keys import Recording

TIMER_HZ = 60
LONGEST_FRAME = 1.0         # seconds: a longer stall (saving a file, say) walks only this long
BUILD_AHEAD_MIN = 0.002     # seconds a frame must have left to build ahead in
MOVE_KEYS = {  # event type -> (input, value)
    "W": ("forward", 1), "UP_ARROW": ("forward", 1), "S": ("forward", -1),
    "DOWN_ARROW": ("forward", -1), "D": ("right", 1), "RIGHT_ARROW": ("right", 1),
    "A": ("right", -1), "LEFT_ARROW": ("right", -1), "E": ("up", 1), "Q": ("up", -1),
}
FASTER = {"WHEELUPMOUSE", "NUMPAD_PLUS", "EQUAL", "PLUS"}
SLOWER = {"WHEELDOWNMOUSE", "NUMPAD_MINUS", "MINUS"}
CONFIRM = {"RET", "NUMPAD_ENTER", "LEFTMOUSE"}
CANCEL = {"ESC", "RIGHTMOUSE"}
HINTS = ("W A S D / arrows: walk    mouse: look    Shift: run    Alt: slow    wheel +/-: "
         "speed    Space / middle mouse: teleport    Tab / G: fly    C: collision    Q E: down "
         "up (fly)    R: record    V: save viewpoint    Enter / left mouse: confirm    Esc / right "
         "mouse: cancel")


def prefs(context):
    """The add-on's preferences, or defaults when they are not registered."""
    addon = context.preferences.addons.get(__package__.rsplit(".", 1)[0])
    return addon.preferences if addon is not None else None


class NAVCELL_OT_walk(bpy.types.Operator):
    """Walk through the scene at eye height, up stairs and stopped by walls, on its NavCell
    bake (W A S D and the mouse; Enter confirms, Esc cancels)"""

    bl_idname = "navcell.walk"
    bl_label = "NavCell Walk"
    bl_options = {"REGISTER", "BLOCKING"}

    @classmethod
    def poll(cls, context):
        return context.area is not None and context.area.type == "VIEW_3D" and \
            context.region_data is not None

    def invoke(self, context, event):
        try:
            cells, names, note = storage.structure_or_build(context, incremental=True)
            self._begin(context, cells, names)
        except ValueError as exc:
            self.report({"ERROR"}, f"NavCell walk: {exc}")
            return {"CANCELLED"}
        if note:
            self.report({"INFO"}, note)
        wm = context.window_manager
        self._timer = wm.event_timer_add(1.0 / TIMER_HZ, window=context.window)
        wm.modal_handler_add(self)
        # a full garbage collection looks at every Python object in Blender, tens of
        # milliseconds: a hitch in the walk. Objects made before the walk are frozen out of
        # it until the walk ends; what the walk makes is collected as usual
        gc.freeze()
        context.window.cursor_modal_set("NONE")
        self._centre(context)
        context.workspace.status_text_set(HINTS)
        self._show(context)
        return {"RUNNING_MODAL"}

    def _begin(self, context, cells, names):
        rv3d = context.region_data
        self._camera = None
        centre = None
        if rv3d.view_perspective == "CAMERA":
            camera = context.scene.camera
            if camera is None:
                raise ValueError("camera view has no active camera")
            if camera.constraints:
                raise ValueError(f"cannot walk camera {camera.name!r}: it has constraints")
            if any(camera.lock_location) or any(camera.lock_rotation):
                raise ValueError(f"cannot walk camera {camera.name!r}: its transform is "
                                 "locked")
            self._camera = camera
            self._saved = camera.matrix_world.copy()
            eye = camera.matrix_world.translation
            rotation = camera.matrix_world.to_3x3().normalized()
        else:
            self._saved = (rv3d.view_location.copy(), rv3d.view_rotation.copy(),
                           rv3d.view_distance)
            # from the view's own fields: view_matrix is only refreshed on redraw
            rotation = rv3d.view_rotation.to_matrix()
            eye = rv3d.view_location + rotation @ Vector((0.0, 0.0, rv3d.view_distance))
            centre = tuple(rv3d.view_location)
        settings = prefs(context)
        metre = scene_metre(context.scene)
        self.controller = WalkController(
            cells, speed=(settings.walk_speed if settings else 1.4) * metre,
            sensitivity=settings.mouse_sensitivity if settings else 0.002,
            ease=settings.ease_eye if settings else True, object_names=names)
        forward = rotation @ Vector((0.0, 0.0, -1.0))
        yaw = math.atan2(forward.y, forward.x)
        pitch = math.asin(max(-1.0, min(1.0, forward.z / max(forward.length, 1e-12))))
        point, where = start_point(cells, self.controller.avatar, tuple(eye), centre,
                                   tuple(context.scene.cursor.location))
        # from an orbit view the walk begins on the floor, looking level
        self.controller.start_on(*point, yaw, pitch if where == "eye" else 0.0)
        walking.update(cells=cells, cell=self.controller.walker.cell, z=self.controller.floor_z)
        self._held = {}
        self._recording = Recording()
        self._look = [0.0, 0.0]
        self._last = time.perf_counter()
        self._metre = metre

    # ----- events -------------------------------------------------------------------------
    def modal(self, context, event):
        kind, value = event.type, event.value
        if kind == "TIMER":
            self._tick(context)
        elif kind == "MOUSEMOVE":
            self._mouse(context, event)
        elif kind in MOVE_KEYS and value in {"PRESS", "RELEASE"}:
            self._held[kind] = value == "PRESS"
        elif kind in {"LEFT_SHIFT", "RIGHT_SHIFT", "LEFT_ALT", "RIGHT_ALT"}:
            self._held[kind] = value == "PRESS"
        elif value == "PRESS":
            return self._press(context, event)
        return {"RUNNING_MODAL"}

    def _press(self, context, event):
        kind = event.type
        c = self.controller
        if kind in CONFIRM:
            self._finish(context, keep=True)
            return {"FINISHED"}
        if kind in CANCEL:
            self._finish(context, keep=False)
            return {"CANCELLED"}
        if kind in FASTER:
            c.change_speed(1)
        elif kind in SLOWER:
            c.change_speed(-1)
        elif kind in {"TAB", "G"}:
            c.toggle_fly()
        elif kind == "C":
            c.toggle_collision()
        elif kind in {"SPACE", "MIDDLEMOUSE"}:
            self._teleport(context)
        elif kind == "R":
            self._recording.toggle(time.perf_counter(), c.pose())
        elif kind == "V":
            lens = self._camera.data.lens if self._camera else context.space_data.lens
            name = self._recording.save_viewpoint(context, c.pose(), lens)
            self.report({"INFO"}, f"NavCell: saved {name!r}")
        self._show(context)
        return {"RUNNING_MODAL"}

    def _mouse(self, context, event):
        region = context.region
        cx, cy = region.x + region.width // 2, region.y + region.height // 2
        dx, dy = event.mouse_x - cx, event.mouse_y - cy
        if dx or dy:
            self._look[0] += dx
            self._look[1] += dy
            self._centre(context)

    def _centre(self, context):
        region = context.region
        context.window.cursor_warp(region.x + region.width // 2,
                                   region.y + region.height // 2)

    def _inputs(self):
        held = self._held
        axes = {"forward": 0.0, "right": 0.0, "up": 0.0}
        for key, (axis, sign) in MOVE_KEYS.items():
            if held.get(key):
                axes[axis] += sign
        inputs = Inputs(**{k: max(-1.0, min(1.0, v)) for k, v in axes.items()},
                        run=bool(held.get("LEFT_SHIFT") or held.get("RIGHT_SHIFT")),
                        slow=bool(held.get("LEFT_ALT") or held.get("RIGHT_ALT")),
                        look_x=self._look[0], look_y=self._look[1])
        self._look = [0.0, 0.0]
        return inputs

    def _tick(self, context):
        now = time.perf_counter()
        # a slow frame walks as far as a fast one would (the controller splits it into
        # several moves); only a stall longer than LONGEST_FRAME is cut short
        dt = min(now - self._last, LONGEST_FRAME)
        self._last = now
        self._recording.add(now, self.controller.update(self._inputs(), dt))
        walking.update(cell=self.controller.walker.cell, z=self.controller.floor_z)
        self._show(context)
        cells = self.controller.walker.cells
        spare = 1.0 / TIMER_HZ - (time.perf_counter() - now)
        if hasattr(cells, "build_ahead") and spare > BUILD_AHEAD_MIN:
            # an incremental build uses the rest of the frame to build around the walker
            cells.build_ahead(spare / 2)

    def _teleport(self, context):
        pose = self.controller.pose()
        origin = Vector((pose.x, pose.y, pose.z))
        direction = _forward(pose.yaw, pose.pitch)
        hit, location, *_ = context.scene.ray_cast(context.evaluated_depsgraph_get(), origin,
                                                   direction)
        if hit:
            self.controller.teleport(location.x, location.y, location.z)

    # ----- the view ------------------------------------------------------------------------
    def _show(self, context):
        pose = self.controller.pose()
        rotation = view_rotation(pose.yaw, pose.pitch)
        eye = Vector((pose.x, pose.y, pose.z))
        if self._camera is not None:
            self._camera.matrix_world = Matrix.Translation(eye) @ rotation.to_4x4()
        else:
            rv3d = context.region_data
            rv3d.view_rotation = rotation.to_quaternion()
            rv3d.view_location = eye - rotation @ Vector((0.0, 0.0, rv3d.view_distance))
        context.area.header_text_set(self._recording.label + self.controller.status(self._metre))
        context.area.tag_redraw()

    def cancel(self, context):
        """Blender ends the walk (a file loaded, the window closed): leave nothing behind."""
        self._release(context)

    def _release(self, context):
        gc.unfreeze()
        walking.update(cells=None, cell=-1, z=None)
        context.window_manager.event_timer_remove(self._timer)

    def _finish(self, context, keep):
        self._release(context)
        context.window.cursor_modal_restore()
        context.area.header_text_set(None)
        context.workspace.status_text_set(None)
        if self._camera is not None:
            if not keep:
                self._camera.matrix_world = self._saved
            elif context.scene.tool_settings.use_keyframe_insert_auto:
                rotation = "rotation_quaternion" if self._camera.rotation_mode == \
                    "QUATERNION" else "rotation_euler"
                self._camera.keyframe_insert("location")
                self._camera.keyframe_insert(rotation)
        elif not keep:
            rv3d = context.region_data
            rv3d.view_location, rv3d.view_rotation, rv3d.view_distance = self._saved
        try:
            recorded = self._recording.finish(context, self._camera, keep)
        except ValueError as exc:
            self.report({"ERROR"}, f"NavCell record: {exc}")
        else:
            if recorded:
                self.report({"INFO"}, recorded)
        context.area.tag_redraw()


def _forward(yaw, pitch):
    return Vector((math.cos(pitch) * math.cos(yaw), math.cos(pitch) * math.sin(yaw),
                   math.sin(pitch)))


def view_rotation(yaw, pitch):
    """The view's rotation: looking along (yaw, pitch), its up as close to +Z as can be."""
    forward = _forward(yaw, pitch)
    right = Vector((math.sin(yaw), -math.cos(yaw), 0.0))
    up = right.cross(forward)
    return Matrix((right, up, -forward)).transposed()


classes = (NAVCELL_OT_walk,)
