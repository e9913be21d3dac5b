"""Run by test_walkthrough_addon.py in a fresh bpy process: install the extension zip, then
the walkthrough operator on curves through the demo building and an imported house, Bake
IFC File, and Record / Save Viewpoint in the modal walk driven with stand-in events.

argv: ZIP WORKDIR. Prints 'WALKTHROUGH OK' at the end; any failed check raises.
"""

import math
import sys
from pathlib import Path

import bpy  # noqa: I001  (bpy before mathutils)
from mathutils import Vector

zip_path, work = Path(sys.argv[-2]), Path(sys.argv[-1])
TESTS = Path(__file__).resolve().parent
sys.path[:0] = [str(TESTS.parent), str(TESTS)]
import stand_ins  # noqa: E402
from ifc_models import room_with_door  # noqa: E402

import navcell  # noqa: E402  (the repository's core, to check the add-on against)
from navcell.scenes import demo_building  # noqa: E402
from navcell.walkthrough import walk_path  # noqa: E402

MODULE = "bl_ext.user_default.navcell_walk"
HOUSE = TESTS / "data" / "real" / "recast4j_house.obj"
THROUGH_THE_HOUSE = [(2.6, -1.5, 0.0), (2.6, 1.0, 0.0), (7.0, 3.0, 0.0), (7.0, 5.5, 0.0),
                     (9.0, 5.5, 0.0), (9.5, 0.8, 0.0), (17.5, 0.8, 0.0), (18.5, 1.0, 0.0)]

bpy.ops.wm.read_factory_settings(use_empty=True)
assert "FINISHED" in bpy.ops.extensions.package_install_files(
    filepath=str(zip_path), repo="user_default", enable_on_install=True)
storage = sys.modules[MODULE + ".state.storage"]
walkthrough = sys.modules[MODULE + ".operators.walkthrough"]
camera_keys = sys.modules[MODULE + ".operators.camera_keys"]
viewpoints = sys.modules[MODULE + ".state.viewpoints"].viewpoints
scene = bpy.context.scene
FPS = scene.render.fps / scene.render.fps_base


def mesh_object(name, mesh):
    data = bpy.data.meshes.new(name)
    data.from_pydata(mesh.vertices.tolist(), [], mesh.polygons)
    obj = bpy.data.objects.new(name, data)
    scene.collection.objects.link(obj)
    return obj


def curve(name, points, kind="POLY"):
    data = bpy.data.curves.new(name, "CURVE")
    data.dimensions = "3D"
    spline = data.splines.new(kind)
    if kind == "POLY":
        spline.points.add(len(points) - 1)
        for point, (x, y, z) in zip(spline.points, points):
            point.co = (x, y, z, 1.0)
    else:
        spline.bezier_points.add(len(points) - 1)
        for point, co in zip(spline.bezier_points, points):
            point.co = co
            point.handle_left_type = point.handle_right_type = "VECTOR"
    obj = bpy.data.objects.new(name, data)
    scene.collection.objects.link(obj)
    return obj


def camera(name):
    obj = bpy.data.objects.new(name, bpy.data.cameras.new(name))
    scene.collection.objects.link(obj)
    return obj


def keys(obj, path):
    """{array index: [(frame, value), ...]} of an object's keys on one channel."""
    fcurves = camera_keys._fcurves(obj)
    return {fc.array_index: [tuple(k.co) for k in fc.keyframe_points]
            for fc in fcurves if fc.data_path == path}


def forward_at(obj, frame):
    scene.frame_set(frame)
    return obj.matrix_world.to_3x3() @ Vector((0, 0, -1)), obj.matrix_world.translation.copy()


# ----- 1. the demo building, no bake yet: through the doors and up the stair --------------
mesh_object("demo", demo_building())
path = curve("Path", THROUGH_THE_HOUSE)
cam = camera("Cam")
assert storage.structure(scene) is None
assert "FINISHED" in bpy.ops.navcell.walkthrough(path="Path", camera="Cam", speed=1.4)
# the add-on's avatar is of its own copy of navcell: the same numbers in the repository's
avatar = navcell.Avatar(**scene.navcell.avatar().to_dict())
direct = walk_path(navcell.build(demo_building(), avatar), THROUGH_THE_HOUSE,
                   fps=FPS, speed=1.4)
location = keys(cam, "location")
assert sorted(location) == [0, 1, 2]
frames = [f for f, _ in location[2]]
assert frames == list(range(scene.frame_start, scene.frame_start + direct.frames)), frames[:5]
assert scene.frame_end == frames[-1]
end = direct.poses[-1]
assert abs(location[2][-1][1] - (3.4 + 1.6)) < 1e-3, location[2][-1]   # eye on the gallery
assert abs(location[0][-1][1] - end.x) < 1e-4 and abs(location[1][-1][1] - end.y) < 1e-4
assert sorted(keys(cam, "rotation_euler")) == [0, 1, 2]
forward, eye = forward_at(cam, scene.frame_start)
assert forward.y > 0.99 and abs(eye.z - 1.6) < 1e-4, (forward, eye)   # north, into the door
forward, eye = forward_at(cam, scene.frame_start + 300)                 # on the hall, east
assert forward.x > 0.95, forward

# walked again faster: the keys are replaced, not added to
bpy.ops.navcell.walkthrough(path="Path", camera="Cam", speed=2.8)
faster = keys(cam, "location")
assert len(faster[0]) < 0.6 * len(location[0]) and scene.frame_end == faster[0][-1][0]

# a camera in quaternion mode gets quaternion keys; a parented one is refused
quat = camera("Quat")
quat.rotation_mode = "QUATERNION"
bpy.ops.navcell.walkthrough(path="Path", camera="Quat", speed=2.8)
assert sorted(keys(quat, "rotation_quaternion")) == [0, 1, 2, 3]
forward, _ = forward_at(quat, scene.frame_start)
assert forward.y > 0.99, forward
quat.parent = path
try:
    bpy.ops.navcell.walkthrough(path="Path", camera="Quat")
    raise AssertionError("a parented camera was keyed")
except RuntimeError as exc:
    assert "has a parent" in str(exc), exc
for name, message in (("Nope", "no object named 'Nope'"), ("demo", "is not a curve")):
    try:
        bpy.ops.navcell.walkthrough(path=name, camera="Cam")
        raise AssertionError(f"path={name!r} did not fail")
    except RuntimeError as exc:
        assert message in str(exc), exc

# a Bezier path, the active object, and the scene camera (made when there is none)
bezier = curve("Bezier", [(2.6, -1.5, 0.0), (2.6, 1.0, 0.0), (4.0, 2.5, 0.0)], "BEZIER")
points = walkthrough.curve_points(bezier)
assert len(points) == 2 * (bezier.data.splines[0].resolution_u + 1) - 1
bpy.context.view_layer.objects.active = bezier
assert scene.camera is None
assert "FINISHED" in bpy.ops.navcell.walkthrough()
assert scene.camera is not None and scene.camera.name == camera_keys.NEW_CAMERA
last = keys(scene.camera, "location")
assert abs(last[0][-1][1] - 4.0) < 0.01 and abs(last[1][-1][1] - 2.5) < 0.01

# into a wall (the inner wall at x = 8, its door at y 5..6): slides, reported with frames
assert "FINISHED" in bpy.ops.navcell.bake()
into_wall = curve("IntoWall", [(5.0, 1.0, 0.0), (11.0, 4.0, 0.0)])
op = stand_ins.driven(walkthrough.NAVCELL_OT_walkthrough, path="IntoWall", camera="Cam", speed=1.4,
            look_ahead=0.0)
assert op.execute(bpy.context) == {"FINISHED"}
warning = [text for kinds, text in op.reports if "WARNING" in kinds]
assert warning and "runs into something 1 time(s)" in warning[0], op.reports
assert "along object 'demo'" in warning[0] and "short of the path's end" in warning[0]
assert max(x for _, x in keys(cam, "location")[0]) <= 8 - 0.25 + 0.01
bpy.ops.navcell.clear()

# ----- 2. imported houses: the demo building through OBJ, in at its south door; the Recast
# house (a real mesh, its floor on a plinth 0.3 up, the path drawn at z = 0) across its
# room to the east doorway
for obj in scene.objects:
    obj.select_set(obj.name == "demo")
bpy.ops.wm.obj_export(filepath=str(work / "demo.obj"), export_selected_objects=True)
for source, points, floor in ((work / "demo.obj", THROUGH_THE_HOUSE[:3], 0.0),
                              (HOUSE, [(0.0, -4.0, 0.0), (5.0, -0.2, 0.0)], 0.301)):
    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    bpy.ops.wm.obj_import(filepath=str(source))
    curve("Path", points)
    house_camera = camera("Cam")
    assert "FINISHED" in bpy.ops.navcell.walkthrough(path="Path", camera="Cam")
    location = keys(house_camera, "location")
    assert len(location[0]) == scene.frame_end - scene.frame_start + 1 > 24
    end = [location[i][-1][1] for i in range(3)]
    assert math.dist(end[:2], points[-1][:2]) < 0.01, (source, end)   # beyond the door
    assert abs(end[2] - (floor + 1.6)) < 2e-3, (source, end)            # at eye height

# ----- 3. Bake IFC File: straight into the scene's bake, nothing imported -----------------
room = work / "room.ifc"
ids = room_with_door(room)
objects_before = len(bpy.data.objects)
assert "FINISHED" in bpy.ops.navcell.bake_ifc(filepath=str(room))
assert len(bpy.data.objects) == objects_before
baked = storage.structure(scene)
assert {e["global_id"] for e in baked.scene.objects.values()} == {ids["Floor"],
                                                                   ids["Middle wall"]}
assert storage.record(scene)["objects"] == {}
walker = navcell.Walker(baked)
walker.place(5.0, 1.0)
assert walker.move(5.0, 5.0, slide=False).event == "moved"     # the door is walked through
assert "FINISHED" in bpy.ops.navcell.bake_ifc(filepath=str(room), doors="BLOCK")
walker = navcell.Walker(storage.structure(scene))
walker.place(5.0, 1.0)
assert walker.move(5.0, 5.0, slide=False).event == "blocked"
scene.unit_settings.scale_length = 0.01                         # a centimetre scene
bpy.ops.navcell.bake_ifc(filepath=str(room))
# 1000 within the float32 of scale_length
assert abs(storage.structure(scene).scene.vertices[:, 0].max() - 1000.0) < 1e-3
scene.unit_settings.scale_length = 1.0
for broken, message in ((work / "nowhere.ifc", "no such file"), (room, "needs ifcopenshell")):
    saved = sys.modules.get("ifcopenshell")
    if message == "needs ifcopenshell":
        sys.modules["ifcopenshell"] = None        # as if it were not installed
    try:
        bpy.ops.navcell.bake_ifc(filepath=str(broken))
        raise AssertionError(f"baking {broken} did not fail")
    except RuntimeError as exc:
        assert message in str(exc), exc
    finally:
        sys.modules["ifcopenshell"] = saved
assert len(storage.structure(scene).scene.objects) == 2      # a failed bake keeps the last

# ----- 4. Record and Save Viewpoint in the modal walk ---------------------------------------
for obj in list(bpy.data.objects):
    bpy.data.objects.remove(obj)
mesh_object("demo", demo_building())
bpy.ops.navcell.bake()
walk = sys.modules[MODULE + ".operators.walk"]
walk.time = stand_ins.clock
rv3d = stand_ins.RegionView((2.6, -1.5, 1.6), yaw=math.pi / 2)
ctx = stand_ins.context_for(rv3d)
op = stand_ins.driven(walk.NAVCELL_OT_walk)
assert op.invoke(ctx, stand_ins.event("NONE", "NOTHING")) == {"RUNNING_MODAL"}
op.modal(ctx, stand_ins.event("R"))
assert "REC" in ctx.calls.header[-1]
stand_ins.hold(op, ctx, "W", 2.0)                 # through the south door
op.modal(ctx, stand_ins.event("V"))
assert ("INFO" in op.reports[-1][0]) and "Viewpoint 1" in op.reports[-1][1], op.reports
op.modal(ctx, stand_ins.event("R"))                       # paused: not recorded
stand_ins.hold(op, ctx, "D", 1.0)
assert op.modal(ctx, stand_ins.event("RET")) == {"FINISHED"}
recorded = scene.camera
assert recorded is not None, "Record made no camera"
location = keys(recorded, "location")
assert abs(len(location[0]) - (2.0 * FPS + 1)) <= 2, len(location[0])
ys = [v for _, v in location[1]]
assert ys[0] < -1.4 and ys[-1] > 1.0 and all(b >= a - 1e-9 for a, b in zip(ys, ys[1:]))
assert scene.frame_end == location[0][-1][0]
assert any("recorded" in text for _, text in op.reports), op.reports
saved = viewpoints(scene)
assert [o.name for o in saved] == ["Viewpoint 1"]
assert abs(saved[0].location.z - 1.6) < 1e-3 and abs(saved[0].location.y - ys[-1]) < 1e-3

# cancelled, a recording is dropped
frames_before = len(keys(recorded, "location")[0])
op = stand_ins.driven(walk.NAVCELL_OT_walk)
op.invoke(ctx, stand_ins.event("NONE", "NOTHING"))
op.modal(ctx, stand_ins.event("R"))
stand_ins.hold(op, ctx, "W", 0.5)
assert op.modal(ctx, stand_ins.event("ESC")) == {"CANCELLED"}
assert len(keys(recorded, "location")[0]) == frames_before

# ----- 5. the viewpoint list: jump back at eye height; save the view as one -----------------
far = stand_ins.RegionView((15.0, 9.0, 6.0), yaw=0.0)
ctx = stand_ins.context_for(far)
go = stand_ins.driven(walkthrough.NAVCELL_OT_go_to_viewpoint, name="Viewpoint 1")
assert go.execute(ctx) == {"FINISHED"}
assert (far.eye() - saved[0].location).length < 1e-4, (far.eye(), saved[0].location)
look = far.view_rotation @ Vector((0, 0, -1))
assert look.y > 0.99, look
high = stand_ins.RegionView((2.6, 3.0, 2.9), yaw=0.0)  # eye 2.9 up
save = stand_ins.driven(walkthrough.NAVCELL_OT_save_viewpoint)
ctx = stand_ins.context_for(high)
ctx.space_data.lens = 35.0
assert save.execute(ctx) == {"FINISHED"}
second = bpy.data.objects["Viewpoint 2"]
assert abs(second.location.z - 1.6) < 1e-3 and second.data.lens == 35.0
assert [o.name for o in viewpoints(scene)] == ["Viewpoint 1", "Viewpoint 2"]
assert stand_ins.driven(walkthrough.NAVCELL_OT_go_to_viewpoint, name="Gone").execute(ctx) == \
    {"CANCELLED"}

print("WALKTHROUGH OK")
