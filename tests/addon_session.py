"""Run by test_addon.py in a fresh bpy process: install the extension zip and use it.

argv: ZIP WORKDIR DEMO (the output folder of `python -m navcell demo`). Prints 'ADDON OK'
at the end; any failed check raises.
"""

import math
import os
import sys
from pathlib import Path

import bpy  # noqa: I001  (bpy before mathutils and numpy-using modules)
import numpy as np

zip_path, work, demo = (Path(a) for a in sys.argv[-3:])
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
import navcell  # noqa: E402  (the repository's core, to check the add-on against)
import navcell.scenes  # noqa: E402
from navcell.scenes import demo_building  # noqa: E402

MODULE = "bl_ext.user_default.navcell_walk"

bpy.ops.wm.read_factory_settings(use_empty=True)
result = bpy.ops.extensions.package_install_files(filepath=str(zip_path), repo="user_default",
                                                  enable_on_install=True)
assert "FINISHED" in result, result
assert hasattr(bpy.ops.navcell, "bake") and hasattr(bpy.types.Scene, "navcell")

# the demo building, one Blender object per object id, the stair moved by its transform
mesh = demo_building()
world = {}
for oid in np.unique(mesh.object_ids).tolist():
    faces = [p for p, o in zip(mesh.polygons, mesh.object_ids) if o == oid]
    used = sorted({v for p in faces for v in p})
    remap = {v: i for i, v in enumerate(used)}
    verts = mesh.vertices[used]
    offset = np.array([0.0, 0.0, 0.0])
    if oid == 5:  # the stair: stored 10 m off in x, put back by the object's location
        offset = np.array([10.0, 0.0, 0.0])
    data = bpy.data.meshes.new(f"part{oid}")
    data.from_pydata((verts + offset).tolist(), [], [[remap[v] for v in p] for p in faces])
    obj = bpy.data.objects.new(f"part{oid}", data)
    obj.location = tuple(-offset)
    bpy.context.scene.collection.objects.link(obj)
    world[obj.name] = (verts, [[remap[v] for v in p] for p in faces])
hidden = bpy.data.objects.new("hidden", bpy.data.meshes.new("hidden"))
hidden.data.from_pydata([(0, 0, 1), (1, 0, 1), (0, 1, 1)], [], [[0, 1, 2]])
bpy.context.scene.collection.objects.link(hidden)
hidden.hide_set(True)
before = {o.name: np.array([v.co[:] for v in o.data.vertices]) for o in bpy.data.objects}

assert "FINISHED" in bpy.ops.navcell.bake()
for obj in bpy.data.objects:
    assert np.array_equal(before[obj.name], np.array([v.co[:] for v in obj.data.vertices])), \
        f"baking changed {obj.name}"
assert "_navcell_structure" in bpy.context.scene and "navcell" not in bpy.context.scene.keys()


def moves(cells):
    rng = np.random.default_rng(9)
    walker = navcell.Walker(cells)
    out = []
    for _ in range(80):
        x, y = rng.uniform((-1, -1), (21, 13))
        walker.place(x, y)
        a, d = rng.uniform(0, 2 * math.pi), rng.uniform(0.1, 3)
        s = walker.move(x + d * math.cos(a), y + d * math.sin(a), slide=False)
        out.append((s.x, s.y, s.z, s.event))
    return out


def same_moves(a, b):
    """Equal moves: the same events, positions within float32 noise of Blender's meshes."""
    return all(math.isclose(p, q, abs_tol=1e-5) for m, n in zip(a, b) for p, q in
               zip(m[:3], n[:3])) and [m[3] for m in a] == [n[3] for n in b]


# the same geometry built directly: every visible object's faces, in object order
verts, polys, offset = [], [], 0
for name in sorted(world, key=lambda n: int(n[4:])):
    v, faces = world[name]
    verts.append(v)
    polys += [[i + offset for i in p] for p in faces]
    offset += len(v)
direct = navcell.build(navcell.SceneMesh(np.concatenate(verts), polys))
bake_module = sys.modules[MODULE + ".state.storage"]
baked = bake_module.structure(bpy.context.scene)
assert baked.stats()["faces"] == direct.stats()["faces"] == len(polys)
assert same_moves(moves(baked), moves(direct)), "the bake walks differently from a direct build"

blend = work / "baked.blend"
bpy.ops.wm.save_as_mainfile(filepath=str(blend))
bpy.ops.wm.read_homefile(use_empty=True)
assert bake_module.structure(bpy.context.scene) is None
bpy.ops.wm.open_mainfile(filepath=str(blend))
reloaded = bake_module.structure(bpy.context.scene)
assert same_moves(moves(reloaded), moves(direct)), "the bake changed on save and reload"

# appending the scene into another file brings the bake along
bpy.ops.wm.read_homefile(use_empty=True)
bpy.ops.wm.append(filepath=str(blend) + "/Scene/Scene", directory=str(blend) + "/Scene/",
                  filename="Scene")
appended = next(s for s in bpy.data.scenes if s.get("_navcell_record"))
assert same_moves(moves(bake_module.structure(appended)), moves(direct)), "appending lost the bake"
bpy.ops.wm.open_mainfile(filepath=str(blend))

# ----- no bake is ever lost: re-bake, undo, redo, save, reopen, append -------------------
scene = bpy.context.scene
raw = "_navcell_structure"
child = navcell.Avatar.preset("child")
direct_child = navcell.build(navcell.SceneMesh(np.concatenate(verts), polys), child)
scene.navcell.preset = "CHILD"
assert scene.navcell.avatar().to_dict() == child.to_dict(), scene.navcell.avatar()
bpy.ops.ed.undo_push(message="before the second bake")
assert "FINISHED" in bpy.ops.navcell.bake("EXEC_DEFAULT", True)     # True: an undo step
record = bake_module.record(scene)
assert len(bytes(scene[raw])) == record["size"] > 1000, len(bytes(scene[raw]))
assert record["preset"] == "CHILD" and record["avatar"] == child.to_dict()


def is_child_bake(cells):
    return cells.avatar.to_dict() == child.to_dict() and cells.stats()["cells"] == \
        direct_child.stats()["cells"] and same_moves(moves(cells), moves(direct_child))


assert is_child_bake(bake_module.structure(scene))
bpy.ops.ed.undo()
undone = bake_module.structure(bpy.context.scene)
assert undone.avatar.to_dict() == navcell.Avatar().to_dict()
assert same_moves(moves(undone), moves(direct))
bpy.ops.ed.redo()
assert is_child_bake(bake_module.structure(bpy.context.scene)), "redo lost the second bake"
rebaked = work / "rebaked.blend"
bpy.ops.wm.save_as_mainfile(filepath=str(rebaked))
bpy.ops.wm.read_homefile(use_empty=True)
bpy.ops.wm.open_mainfile(filepath=str(rebaked))
assert bake_module.problem(bpy.context.scene) is None
assert is_child_bake(bake_module.structure(bpy.context.scene)), "reopening lost the bake"
assert "FINISHED" in bpy.ops.navcell.export(filepath=str(work / "child.navcell.npz"))
assert is_child_bake(navcell.load(work / "child.navcell.npz"))
bpy.ops.wm.read_homefile(use_empty=True)
bpy.ops.wm.append(filepath=str(rebaked) + "/Scene/Scene", directory=str(rebaked) + "/Scene/",
                  filename="Scene")
appended = next(s for s in bpy.data.scenes if s.get("_navcell_record"))
assert is_child_bake(bake_module.structure(appended)), "appending lost the second bake"

# a stored bake that cannot be read is said as such, on load too, and never walked on
bpy.ops.wm.open_mainfile(filepath=str(rebaked))
scene = bpy.context.scene
del scene[raw]
scene[raw] = b"PK\x03\x04-"          # what the old truncation left
damaged = work / "damaged.blend"
bpy.ops.wm.save_as_mainfile(filepath=str(damaged))
bpy.ops.wm.open_mainfile(filepath=str(damaged))
scene = bpy.context.scene
assert "5 of" in bake_module.problem(scene), bake_module.problem(scene)
try:
    bake_module.structure(scene)
    raise AssertionError("a damaged bake was loaded")
except ValueError as exc:
    assert "cannot be read" in str(exc) and "bake again" in str(exc), exc
try:
    bpy.ops.navcell.export(filepath=str(work / "damaged.navcell.npz"))
    raise AssertionError("a damaged bake was exported")
except RuntimeError as exc:
    assert "cannot be read" in str(exc), exc
assert not (work / "damaged.navcell.npz").exists()
assert "FINISHED" in bpy.ops.navcell.bake()        # baking again mends it
assert bake_module.problem(scene) is None and is_child_bake(bake_module.structure(scene))
bpy.ops.wm.open_mainfile(filepath=str(blend))

for name in ("demo.navcell.npz", "demo.navcell.json"):
    assert "FINISHED" in bpy.ops.navcell.export(filepath=str(work / name))
    assert same_moves(moves(navcell.load(work / name)), moves(direct))
try:
    bpy.ops.navcell.export(filepath=str(work / "missing" / "x.navcell.npz"))
    raise AssertionError("export into a missing folder did not fail")
except RuntimeError as exc:
    assert "NavCell export" in str(exc) and "no such folder" in str(exc), exc
assert not (work / "missing").exists()
# a typed ending picks the format, a picked format names the file; // is the .blend's folder
for given, options, written in (("plan.json", {}, "plan.navcell.json"),
                                ("plan.npz", {}, "plan.navcell.npz"),
                                ("plan2", {"format": "JSON"}, "plan2.navcell.json"),
                                ("//beside.navcell.npz", {}, "beside.navcell.npz")):
    path = given if given.startswith("//") else str(work / given)
    assert "FINISHED" in bpy.ops.navcell.export(filepath=path, **options)
    assert same_moves(moves(navcell.load(blend.parent / written)), moves(direct)), given
    assert not (work / given).exists() or given == written
for nameless in ("", str(work), str(work / ".navcell.npz")):
    before = sorted(os.listdir(work)), sorted(os.listdir(os.getcwd()))
    try:
        bpy.ops.navcell.export(filepath=nameless)
        raise AssertionError(f"export to {nameless!r} did not fail")
    except RuntimeError as exc:
        assert "names no file" in str(exc), exc
    assert (sorted(os.listdir(work)), sorted(os.listdir(os.getcwd()))) == before



def world_mesh():
    """The visible objects' faces in world space, as a SceneMesh."""
    verts, polys = [], []
    for obj in bpy.context.scene.objects:
        if obj.type == "MESH" and obj.visible_get():
            base = sum(len(v) for v in verts)
            verts.append([(obj.matrix_world @ v.co)[:] for v in obj.data.vertices])
            polys += [[base + i for i in p.vertices] for p in obj.data.polygons]
    return navcell.SceneMesh(np.concatenate(verts), polys)


# re-bake only what changed: one object moved, one deleted
bpy.data.objects["part3"].location.x += 0.5
bpy.data.objects.remove(bpy.data.objects["part2"])
bpy.context.view_layer.update()
assert "FINISHED" in bpy.ops.navcell.update()
updated = bake_module.structure(bpy.context.scene)
fresh_moves = moves(navcell.build(world_mesh()))
assert same_moves(moves(updated), fresh_moves), \
    [(m, n) for m, n in zip(moves(updated), fresh_moves) if m != n][:5]
record = bake_module.record(bpy.context.scene)
assert "part2" not in record["objects"] and "part3" in record["objects"]
assert "FINISHED" in bpy.ops.navcell.update()      # nothing changed now: a no-op
assert same_moves(moves(bake_module.structure(bpy.context.scene)), moves(updated))

# hiding, showing, adding objects and marking them Pass Through make the bake stale too;
# Update takes their faces out or puts them in, as a fresh bake of what is there now
stale = sys.modules[MODULE + ".state.stale"]
scene = bpy.context.scene
bpy.data.objects["part1"].hide_set(True)
bpy.data.objects["hidden"].hide_set(False)
table = bpy.data.objects.new("table", bpy.data.meshes.new("table"))
table.data.from_pydata([(4, 4, 0.8), (5, 4, 0.8), (5, 5, 0.8), (4, 5, 0.8)], [], [[0, 1, 2, 3]])
scene.collection.objects.link(table)
bpy.context.view_layer.update()
changed = dict(stale.stale_objects(bpy.context))
assert changed == {"part1": "gone", "hidden": "new", "table": "new"}, changed
assert "FINISHED" in bpy.ops.navcell.update()
updated = bake_module.structure(scene)
assert updated.stats()["faces"] == world_mesh().face_count
assert same_moves(moves(updated), moves(navcell.build(world_mesh())))
assert stale.stale_objects(bpy.context) == []
table.navcell.pass_through = True
bpy.context.view_layer.update()
assert stale.stale_objects(bpy.context) == [("table", "gone")]
assert "FINISHED" in bpy.ops.navcell.update()
assert bake_module.structure(scene).stats()["faces"] == world_mesh().face_count - 1
assert "table" not in bake_module.record(scene)["objects"]
bpy.data.objects.remove(table)

# the avatar of the panel and the baked one are kept apart; numbers of no preset are Custom
panel = sys.modules[MODULE + ".ui.panel"]
settings = scene.navcell
record = bake_module.record(scene)
assert panel.describe(record["avatar"], scene, record.get("preset")) == "Custom 1.8 m, eye 1.60 m"
settings.preset = "ADULT"
assert settings.preset == "ADULT" and math.isclose(settings.avatar().crouch_clearance, 1.2,
                                                            rel_tol=1e-6)
assert panel.describe(settings.values(), scene) == "Adult 1.8 m"
assert not panel.same_avatar(settings.values(), record["avatar"])   # re-bake to apply
settings.eye_height = 1.5
assert settings.preset == "CUSTOM" and math.isclose(settings.eye_height, 1.5, rel_tol=1e-6)
settings.preset = "CHILD"
assert settings.avatar().to_dict() == navcell.Avatar.preset("child").to_dict()
settings.preset = "CUSTOM"                           # keeps the numbers as they are
assert settings.avatar().to_dict() == navcell.Avatar.preset("child").to_dict()
assert settings.preset == "CHILD"

# the lengths keep their metres when the unit scale changes (on a change: the handler);
# a scene given its settings starts with the preferred avatar and the check's limits, in
# its units (before: a 1.6 cm avatar and a headroom of 2 cm in a centimetre scene)
prefs = sys.modules[MODULE + ".ui.prefs"]
assert prefs.follow_unit_scales in bpy.app.handlers.depsgraph_update_post
prefs.apply_default_avatar()         # as on loading a file (background bpy runs no timer)
settings.preset = "CHILD"
scene.unit_settings.scale_length = 0.01
prefs.follow_unit_scales()
assert settings.preset == "CHILD" and math.isclose(settings.eye_height, 100, rel_tol=1e-5)
assert math.isclose(settings.check_headroom, 200, rel_tol=1e-5)
scene.unit_settings.scale_length = 1.0
prefs.follow_unit_scales()
assert settings.preset == "CHILD" and math.isclose(settings.check_riser, 0.2, rel_tol=1e-5)
added = bpy.data.scenes.new("Added")
added.unit_settings.scale_length = 0.001
prefs.apply_default_avatar()
assert added.navcell.preset == "ADULT" and math.isclose(added.navcell.eye_height, 1600,
                                                        rel_tol=1e-5)
assert math.isclose(added.navcell.check_riser, 200, rel_tol=1e-5)
bpy.data.scenes.remove(added)

# the bake says what is wrong: nothing selected is not "no visible meshes"
settings.source = "SELECTED"
for obj in bpy.context.view_layer.objects:
    obj.select_set(False)
try:
    bpy.ops.navcell.bake()
    raise AssertionError("baking nothing did not fail")
except RuntimeError as exc:
    assert "nothing selected" in str(exc), exc
settings.source = "VISIBLE"
settings.preset = "ADULT"
settings.eye_height = 1.6
settings.use_crouch = False
assert settings.avatar().to_dict() == navcell.Avatar().to_dict()

# the check from the 3D cursor: a report kept for the panel and the overlay
bpy.context.scene.cursor.location = (1.0, 1.0, 0.0)
assert "FINISHED" in bpy.ops.navcell.check()
checks = sys.modules[MODULE + ".state.findings"]
report = checks.report_of(bpy.context.scene)
baked = bake_module.structure(bpy.context.scene)
# from the cursor on the floor or a little under it (a house on a plinth, the cursor at 0)
direct_report = navcell.check(baked, (1.0, 1.0, baked.avatar.placed_from(0.0)))
assert report.reach.on_floor and report.start[2] == baked.avatar.placed_from(0.0)
assert math.isclose(report.reachable_area, direct_report.reachable_area)
assert len(report.findings()) == len(direct_report.findings())
overlay = sys.modules[MODULE + ".ui.overlay"]
points = overlay.finding_points(report)
assert sum(len(p) for p in points.values()) == sum(len(r.points) for _, r in report.findings())

assert "FINISHED" in bpy.ops.navcell.clear()
assert bake_module.structure(bpy.context.scene) is None


# doors pass through: named by the IFC class as Bonsai names them, a Door custom property,
# a Doors collection; a cabinet with "Door" in its name is no door; Pass Through objects
def link_objects(mesh, names, collection=None):
    """One object per object id of ``mesh``, named from ``names``."""
    objects = []
    for oid, name in enumerate(names):
        faces = [p for p, o in zip(mesh.polygons, mesh.object_ids) if o == oid]
        used = sorted({v for p in faces for v in p})
        remap = {v: i for i, v in enumerate(used)}
        data = bpy.data.meshes.new(name)
        data.from_pydata(mesh.vertices[used].tolist(), [], [[remap[v] for v in p] for p in faces])
        obj = bpy.data.objects.new(name, data)
        (collection or bpy.context.scene.collection).objects.link(obj)
        objects.append(obj)
    return objects


bpy.ops.wm.read_homefile(use_empty=True)
b = navcell.scenes.SceneBuilder().floor(0, 0, 12, 6)
for wall in ((0, 0, 12, 0), (12, 0, 12, 6), (12, 6, 0, 6), (0, 6, 0, 0)):
    b.wall(*wall, 0, 3)
b.new_object().wall(6, 0, 6, 2.5, 0, 3).wall(6, 3.5, 6, 6, 0, 3).wall(6, 2.5, 6, 3.5, 2.1, 3)
b.new_object().box(5.95, 2.5, 6.05, 3.5, 0, 2.05)                   # the door leaf, closed
b.new_object().box(1, 1, 2, 1.6, 0, 0.9)                             # a cabinet
b.new_object().box(10, 5, 10.8, 5.1, 0, 2)                           # in the Doors collection
b.new_object().box(10, 1, 10.8, 1.1, 0, 2)                           # Door custom property
b.new_object().box(8, 1, 8.1, 5, 0, 1)                               # glass, Pass Through
house = link_objects(b.mesh(), ["IfcSlab/Floor:1", "IfcWallStandardCase/Basic Wall:1",
                                "IfcDoor/M_Single-Flush:0864 x 2032mm:1",
                                "IfcFurnishingElement/M_Base Cabinet-Double Door & 2 Drawer:1",
                                "screen", "panel", "glass"])
doors_collection = bpy.data.collections.new("Doors")
bpy.context.scene.collection.children.link(doors_collection)
doors_collection.objects.link(house[4])
house[5]["door"] = True
house[6].navcell.pass_through = True
scene = bpy.context.scene
reach = {}
for passing in (True, False):
    scene.navcell.pass_through_doors = passing
    assert "FINISHED" in bpy.ops.navcell.bake()
    baked = set(bake_module.record(scene)["objects"])
    doors = {house[2].name, house[4].name, house[5].name}
    assert house[3].name in baked and house[6].name not in baked, baked
    assert baked.isdisjoint(doors) if passing else doors <= baked, baked
    reach[passing] = navcell.reachable(bake_module.structure(scene), (3, 3, 0)).area
assert reach[True] > 1.8 * reach[False] > 50, reach
scene.navcell.pass_through_doors = True
bpy.context.view_layer.update()
assert {name for name, _ in stale.stale_objects(bpy.context)} == doors     # the doors left
assert "FINISHED" in bpy.ops.navcell.update()
assert math.isclose(navcell.reachable(bake_module.structure(scene), (3, 3, 0)).area,
                    reach[True], rel_tol=0.01)

# `python -m navcell demo` wrote the demo building baked into a .blend, and as glTF
bpy.ops.wm.open_mainfile(filepath=str(demo / "demo.blend"))
scene = bpy.context.scene
assert bake_module.problem(scene) is None and stale.stale_objects(bpy.context) == []
assert scene.camera is not None and bake_module.structure(scene).stats()["faces"] == \
    demo_building().face_count
assert (demo / "demo.glb").read_bytes()[:4] == b"glTF"
# Show Cells draws one storey at a time, each cell at its floor's height in that storey
overlay = sys.modules[MODULE + ".ui.overlay"]
bands, floors = overlay.floors_of(bake_module.structure(scene))
heights = []
for band in bands:
    rows = floors.storey(*band)
    heights.append(sorted({round(z, 3) for z in floors.plane[rows[rows >= 0], 5]}))
assert len(bands) == 2 and heights[0][0] == 0.0 and heights[1][-1] == 3.4, (bands, heights)
assert all(bands[1][0] <= z for z in heights[1]) and all(z < bands[1][0] for z in heights[0])


def registered():
    return {name for name in dir(bpy.types) if name.startswith("NAVCELL_")}


assert registered() == {"NAVCELL_OT_bake", "NAVCELL_OT_check", "NAVCELL_OT_clear",
                        "NAVCELL_OT_export", "NAVCELL_OT_frame_finding", "NAVCELL_OT_update",
                        "NAVCELL_OT_walk", "NAVCELL_PT_main", "NAVCELL_PT_object",
                        "NAVCELL_MT_view", "NAVCELL_OT_bake_ifc", "NAVCELL_OT_walkthrough",
                        "NAVCELL_OT_save_viewpoint", "NAVCELL_OT_go_to_viewpoint",
                        "NAVCELL_PT_ifc", "NAVCELL_PT_walkthrough"}, registered()
bpy.ops.preferences.addon_disable(module=MODULE)
assert not hasattr(bpy.types.Scene, "navcell") and not registered(), registered()
assert not hasattr(bpy.types.Object, "navcell")
assert all("navcell" not in getattr(h, "__module__", "") for h in
           bpy.app.handlers.depsgraph_update_post + bpy.app.handlers.load_post)
bpy.ops.preferences.addon_enable(module=MODULE)
assert "FINISHED" in bpy.ops.navcell.bake()
bpy.ops.preferences.addon_disable(module=MODULE)
print("ADDON OK", os.getpid())
