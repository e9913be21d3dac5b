"""Run by test_addon.py in a fresh bpy process: the modal walk operator driven through
invoke() and modal() with stand-in events and context (background bpy has no event loop).

argv: ZIP. Prints 'WALK OK' at the end; any failed check raises.
"""

import gc
import importlib
import math
import sys
import time

import bpy  # noqa: I001
import numpy as np
from mathutils import Matrix, Quaternion, Vector
from stand_ins import RegionView, clock, context_for, driven, event, hold

MODULE = "bl_ext.user_default.navcell_walk"
bpy.ops.wm.read_factory_settings(use_empty=True)
assert "FINISHED" in bpy.ops.extensions.package_install_files(
    filepath=sys.argv[-1], repo="user_default", enable_on_install=True)
walk = sys.modules[MODULE + ".operators.walk"]
bake = sys.modules[MODULE + ".operators.bake"]
check = sys.modules[MODULE + ".operators.check"]
findings = sys.modules[MODULE + ".state.findings"]
scenes = importlib.import_module(MODULE + ".navcell.scenes")



def link(name, mesh):
    data = bpy.data.meshes.new(name)
    data.from_pydata(mesh.vertices.tolist(), [], mesh.polygons)
    obj = bpy.data.objects.new(name, data)
    bpy.context.scene.collection.objects.link(obj)
    return obj


# a stair of 10 steps of 0.18 up to a landing at 1.8 along +x, and a wall at x = 9
b = scenes.SceneBuilder().floor(-5, -5, 15, 5).stairs(0, -1, 2, 10, 0.18, 0.3)
link("course", b.box(3, -1, 6, 1, 0, 1.8).mesh())
link("IfcWall/East wall", scenes.SceneBuilder().wall(9, -5, 9, 5, 0, 3).mesh())
assert "FINISHED" in bpy.ops.navcell.bake()


walk.time = clock


# 1. up the stair to the landing, one step at a time, facing +x; then Enter
rv3d = RegionView((-2, 0, 1.6), yaw=0.0)
ctx = context_for(rv3d)
op = driven(walk.NAVCELL_OT_walk)
assert op.invoke(ctx, event("NONE", "NOTHING")) == {"RUNNING_MODAL"}
assert gc.get_freeze_count() > 0     # no full collection of Blender's objects mid-walk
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
assert gc.get_freeze_count() == 0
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
assert "stopped by IfcWall/East wall (wall)" in ctx.calls.header[-1], ctx.calls.header[-1]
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
camera.matrix_world = Matrix.Translation((-2, 0, 1.6)) @ walk.view_rotation(0.0, 0.0).to_4x4()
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
op.modal(ctx, event("ESC"))

# 5. from an orbit view high over the model the walk starts on the floor under the view's
# centre, looking level; with the centre off the model, under the 3D cursor
assert "FINISHED" in bpy.ops.navcell.bake()
orbit = RegionView((-3, -20, 14), yaw=math.pi / 2)
orbit.view_rotation = walk.view_rotation(math.pi / 2, -0.6).to_quaternion()
orbit.view_location = Vector((-3, 0, 1))
orbit.view_distance = 20.0
ctx = context_for(orbit)
op = driven(walk.NAVCELL_OT_walk)
op.invoke(ctx, event("NONE", "NOTHING"))
assert (orbit.eye() - Vector((-3, 0, 1.6))).length < 1e-6, orbit.eye()
assert op.controller.pitch == 0.0

# 6. at 2 frames a second the walk keeps its speed: a frame is walked as several moves
op.modal(ctx, event("W"))
for _ in range(4):
    clock.now += 0.5
    op.modal(ctx, event("TIMER", "NOTHING"))
op.modal(ctx, event("W", "RELEASE"))
assert abs(orbit.eye().y - 2.0 * 1.4) < 1e-6, orbit.eye()
op.modal(ctx, event("ESC"))
orbit.view_location = Vector((40, 0, 1))
bpy.context.scene.cursor.location = (-4, 3, 0)
op = driven(walk.NAVCELL_OT_walk)
op.invoke(ctx, event("NONE", "NOTHING"))
assert (orbit.eye() - Vector((-4, 3, 1.6))).length < 1e-6, orbit.eye()
op.modal(ctx, event("ESC"))

# 7. a check and a bake run in a thread with progress; Esc ends the thread (at its next
# progress call) and keeps what was; left alone they finish
storage = sys.modules[MODULE + ".state.storage"]
big = scenes.SceneBuilder().floor(0, 20, 60, 80)
rng = np.random.default_rng(3)
for x, y in rng.uniform((0, 20), (59, 79), size=(500, 2)):     # tops bigger than loose
    big.box(x, y, x + 1.6, y + 1.6, 0, float(rng.uniform(0.1, 2.5)))
bpy.context.scene.cursor.location = (-4, 0, 0)


def outcome():
    """What a check and a bake leave: the check's report, the bake's token."""
    return findings.report_of(bpy.context.scene), storage.record(bpy.context.scene)["bake"]


for operator in (check.NAVCELL_OT_check, bake.NAVCELL_OT_bake):
    if operator is bake.NAVCELL_OT_bake:
        link("blocks", big.mesh())         # a bake of some seconds
    before = outcome()
    ctx = context_for(RegionView((-2, 0, 1.6), 0.0))
    op = driven(operator)
    assert op.invoke(ctx, event("NONE", "NOTHING")) == {"RUNNING_MODAL"}
    assert "Esc to cancel" in ctx.calls.status[-1], ctx.calls.status
    assert op.modal(ctx, event("ESC")) == {"CANCELLED"}
    assert ctx.calls.status[-1] is None and "cancelled" in op.reports[-1][1]
    op._thread.join(300)
    assert not op._thread.is_alive() and outcome() == before, op._job
    if operator is bake.NAVCELL_OT_bake:    # a build reports progress often: it stopped there
        assert "cancelled" in op._job, op._job
    op = driven(operator)
    assert op.invoke(ctx, event("NONE", "NOTHING")) == {"RUNNING_MODAL"}
    result = {"RUNNING_MODAL"}
    while result == {"RUNNING_MODAL"}:
        # timer events far more often than Blender's 0.1 s: the build of these blocks
        # takes a few tens of milliseconds now, and its progress must be seen on the way
        time.sleep(0.001)
        result = op.modal(ctx, event("TIMER", "NOTHING"))
    assert result == {"FINISHED"} and outcome() != before, (result, op.reports)
assert max(ctx.calls.progress) > 0, ctx.calls.progress

# 8. a check whose bake changed while it ran (an undo, a new bake) is dropped, not shown
op = driven(check.NAVCELL_OT_check)
before = findings.report_of(bpy.context.scene)
assert op.invoke(ctx, event("NONE", "NOTHING")) == {"RUNNING_MODAL"}
assert "FINISHED" in bpy.ops.navcell.bake()       # meanwhile, on the main thread
op._thread.join(300)
assert op.modal(ctx, event("TIMER", "NOTHING")) == {"CANCELLED"}
assert "bake changed" in op.reports[-1][1] and findings.report_of(bpy.context.scene) is before

# 9. a check from a cursor over no floor says so, in its one message
bpy.context.scene.cursor.location = (500, 500, 0)
op = driven(check.NAVCELL_OT_check)
assert op.invoke(ctx, event("NONE", "NOTHING")) == {"RUNNING_MODAL"}
op._thread.join(300)
assert op.modal(ctx, event("TIMER", "NOTHING")) == {"FINISHED"}
assert [kinds for kinds, _ in op.reports] == [{"WARNING"}], op.reports
assert "over no floor" in op.reports[0][1], op.reports
print("WALK OK", math.pi > 3, Quaternion() is not None)
