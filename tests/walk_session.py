"""Run by test_addon.py in a fresh bpy process: the modal walk operator driven through
invoke() and modal() with stand-in events and context (background bpy has no event loop).

argv: ZIP. Prints 'WALK OK' at the end; any failed check raises.
"""

import importlib
import math
import sys

import bpy  # noqa: I001
from mathutils import Matrix, Quaternion
from stand_ins import RegionView, clock, context_for, driven, event, hold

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


walk.time = clock


# 1. up the stair to the landing, one step at a time, facing +x; then Enter
rv3d = RegionView((-2, 0, 1.6), yaw=0.0)
ctx = context_for(rv3d)
op = driven(walk.NAVCELL_OT_walk)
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
op = driven(walk.NAVCELL_OT_walk)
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
op = driven(walk.NAVCELL_OT_walk)
op.invoke(ctx, event("NONE", "NOTHING"))
hold(op, ctx, "W", 1.0)
assert camera.matrix_world.translation.x > -2 + 1.0
assert op.modal(ctx, event("ESC")) == {"CANCELLED"}
assert (camera.matrix_world.translation - saved.translation).length < 1e-6
bpy.context.scene.tool_settings.use_keyframe_insert_auto = True
op = driven(walk.NAVCELL_OT_walk)
op.invoke(ctx, event("NONE", "NOTHING"))
hold(op, ctx, "W", 0.5)
assert op.modal(ctx, event("LEFTMOUSE")) == {"FINISHED"}
assert camera.animation_data and camera.animation_data.action
camera.constraints.new("TRACK_TO")
op = driven(walk.NAVCELL_OT_walk)
assert op.invoke(ctx, event("NONE", "NOTHING")) == {"CANCELLED"}
assert "constraints" in op.reports[-1][1]

# 4. no bake yet: it builds incrementally on the fly, says so, and builds ahead in spare time
bpy.ops.navcell.clear()
ctx = context_for(RegionView((-2, 0, 1.6), 0.0))
op = driven(walk.NAVCELL_OT_walk)
assert op.invoke(ctx, event("NONE", "NOTHING")) == {"RUNNING_MODAL"}
assert "no bake yet" in op.reports[-1][1] and "incrementally" in op.reports[-1][1]
cells = op.controller.walker.cells
assert isinstance(cells, importlib.import_module(MODULE + ".navcell.incremental").IncrementalCells)
before = cells.stats()["face_edges_inserted"]
hold(op, ctx, "W", 0.5)
assert cells.stats()["face_edges_inserted"] > before
print("WALK OK", math.pi > 3, Quaternion() is not None)
