"""Run by test_addon.py in a fresh bpy process: the modal walk operator driven through
invoke() and modal() with stand-in events and context (background bpy has no event loop).

argv: ZIP. Prints 'WALK OK' at the end; any failed check raises.
"""

import importlib
import math
import sys
from types import SimpleNamespace

import bpy  # noqa: I001
from mathutils import Matrix, Quaternion, Vector

MODULE = "bl_ext.user_default.navcell_walk"
bpy.ops.wm.read_factory_settings(use_empty=True)
assert "FINISHED" in bpy.ops.extensions.package_install_files(
    filepath=sys.argv[-1], repo="user_default", enable_on_install=True)
walk = sys.modules[MODULE + ".operators.walk"]
scenes = importlib.import_module(MODULE + ".navcell.scenes")

# a stair of 10 steps of 0.18 up to a landing at 1.8 along +x, and a wall at x = 9
b = scenes.SceneBuilder().floor(-5, -5, 15, 5).stairs(0, -1, 2, 10, 0.18, 0.3)
b.box(3, -1, 6, 1, 0, 1.8).wall(9, -5, 9, 5, 0, 3)
mesh = b.mesh()
data = bpy.data.meshes.new("course")
data.from_pydata(mesh.vertices.tolist(), [], mesh.polygons)
bpy.context.scene.collection.objects.link(bpy.data.objects.new("course", data))
assert "FINISHED" in bpy.ops.navcell.bake()


class Clock:
    now = 100.0

    def perf_counter(self):
        return self.now


clock = Clock()
walk.time = clock


class RegionView:
    """Stand-in for RegionView3D: the eye is view_location + rotation @ (0, 0, distance)."""

    def __init__(self, eye, yaw, perspective="PERSP"):
        self.view_perspective = perspective
        self.view_distance = 5.0
        self.view_rotation = walk._rotation(yaw, 0.0).to_quaternion()
        self.view_location = Vector(eye) - self.view_rotation @ Vector((0, 0, 5.0))

    @property
    def view_matrix(self):
        raise AssertionError("view_matrix is stale until a redraw: do not read it")

    def eye(self):
        return self.view_location + self.view_rotation @ Vector((0, 0, self.view_distance))


def context_for(rv3d):
    calls = SimpleNamespace(header=[], status=[], cursor=[])
    noop = lambda *a, **k: None  # noqa: E731
    return SimpleNamespace(
        scene=bpy.context.scene, view_layer=bpy.context.view_layer,
        evaluated_depsgraph_get=bpy.context.evaluated_depsgraph_get,
        preferences=bpy.context.preferences, region_data=rv3d,
        region=SimpleNamespace(x=0, y=0, width=800, height=600),
        window_manager=SimpleNamespace(event_timer_add=lambda *a, **k: "timer",
                                       event_timer_remove=noop, modal_handler_add=noop),
        window=SimpleNamespace(cursor_modal_set=calls.cursor.append, cursor_warp=noop,
                               cursor_modal_restore=lambda: calls.cursor.append("restore")),
        workspace=SimpleNamespace(status_text_set=calls.status.append),
        area=SimpleNamespace(header_text_set=calls.header.append, tag_redraw=noop,
                             type="VIEW_3D"), calls=calls)


class Driven:
    """The operator's own methods on a plain object (bpy will not make a bare instance)."""

    def __init__(self):
        self.reports = []

    def report(self, kinds, text):
        self.reports.append((kinds, text))


for name, value in vars(walk.NAVCELL_OT_walk).items():
    if callable(value) and not name.startswith("__"):
        setattr(Driven, name, value)


def event(kind, value="PRESS", x=400, y=300):
    return SimpleNamespace(type=kind, value=value, mouse_x=x, mouse_y=y)


def hold(op, ctx, key, seconds):
    assert op.modal(ctx, event(key)) == {"RUNNING_MODAL"}
    for _ in range(int(seconds * 60)):
        clock.now += 1 / 60
        assert op.modal(ctx, event("TIMER", "NOTHING")) == {"RUNNING_MODAL"}
    op.modal(ctx, event(key, "RELEASE"))


# 1. up the stair to the landing, one step at a time, facing +x; then Enter
rv3d = RegionView((-2, 0, 1.6), yaw=0.0)
ctx = context_for(rv3d)
op = Driven()
assert op.invoke(ctx, event("NONE", "NOTHING")) == {"RUNNING_MODAL"}
heights = []
assert op.modal(ctx, event("W")) == {"RUNNING_MODAL"}
for _ in range(int(4.5 * 60)):
    clock.now += 1 / 60
    op.modal(ctx, event("TIMER", "NOTHING"))
    heights.append(rv3d.eye().z)
op.modal(ctx, event("W", "RELEASE"))
settled = heights[-1]
assert abs(settled - 3.4) < 1e-3, settled
assert max(b - a for a, b in zip(heights, heights[1:])) <= 0.18 + 1e-6
assert "NavCell Walk" in ctx.calls.header[-1] and "W A S D" in ctx.calls.status[0]
assert op.modal(ctx, event("RET")) == {"FINISHED"}
assert ctx.calls.header[-1] is None and ctx.calls.status[-1] is None
assert ctx.calls.cursor[-1] == "restore"

# 2. into the wall: stopped by the body radius; Esc puts the view back
rv3d = RegionView((7, 2, 1.6), yaw=0.0)
start = rv3d.eye().copy()
ctx = context_for(rv3d)
op = Driven()
op.invoke(ctx, event("NONE", "NOTHING"))
hold(op, ctx, "W", 3.0)
assert abs(rv3d.eye().x - (9 - 0.25)) < 3e-3, rv3d.eye()
op.modal(ctx, event("MOUSEMOVE", x=500, y=300))      # look right: yaw decreases
clock.now += 1 / 60
op.modal(ctx, event("TIMER", "NOTHING"))
assert op.controller.yaw < 0
op.modal(ctx, event("WHEELUPMOUSE"))
assert abs(op.controller.speed - 1.4 * 1.25) < 1e-6, op.controller.speed
assert op.modal(ctx, event("ESC")) == {"CANCELLED"}
assert (rv3d.eye() - start).length < 1e-6

# 3. camera view moves the camera; a constrained camera is refused
camera = bpy.data.objects.new("cam", bpy.data.cameras.new("cam"))
bpy.context.scene.collection.objects.link(camera)
bpy.context.scene.camera = camera
camera.matrix_world = Matrix.Translation((-2, 0, 1.6)) @ walk._rotation(0.0, 0.0).to_4x4()
saved = camera.matrix_world.copy()
ctx = context_for(RegionView((0, 0, 0), 0.0, perspective="CAMERA"))
op = Driven()
op.invoke(ctx, event("NONE", "NOTHING"))
hold(op, ctx, "W", 1.0)
assert camera.matrix_world.translation.x > -2 + 1.0
assert op.modal(ctx, event("ESC")) == {"CANCELLED"}
assert (camera.matrix_world.translation - saved.translation).length < 1e-6
bpy.context.scene.tool_settings.use_keyframe_insert_auto = True
op = Driven()
op.invoke(ctx, event("NONE", "NOTHING"))
hold(op, ctx, "W", 0.5)
assert op.modal(ctx, event("LEFTMOUSE")) == {"FINISHED"}
assert camera.animation_data and camera.animation_data.action
camera.constraints.new("TRACK_TO")
op = Driven()
assert op.invoke(ctx, event("NONE", "NOTHING")) == {"CANCELLED"}
assert "constraints" in op.reports[-1][1]

# 4. no bake yet: it builds incrementally on the fly, says so, and builds ahead in spare time
bpy.ops.navcell.clear()
ctx = context_for(RegionView((-2, 0, 1.6), 0.0))
op = Driven()
assert op.invoke(ctx, event("NONE", "NOTHING")) == {"RUNNING_MODAL"}
assert "no bake yet" in op.reports[-1][1] and "incrementally" in op.reports[-1][1]
cells = op.controller.walker.cells
assert isinstance(cells, importlib.import_module(MODULE + ".navcell.incremental").IncrementalCells)
before = cells.stats()["face_edges_inserted"]
hold(op, ctx, "W", 0.5)
assert cells.stats()["face_edges_inserted"] > before
print("WALK OK", math.pi > 3, Quaternion() is not None)
