"""Run by test_addon.py in a fresh bpy process: install the extension zip and use it.

argv: ZIP WORKDIR. Prints 'ADDON OK' at the end; any failed check raises.
"""

import math
import os
import sys
from pathlib import Path

import bpy  # noqa: I001  (bpy before mathutils and numpy-using modules)
import numpy as np

zip_path, work = Path(sys.argv[-2]), Path(sys.argv[-1])
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
import navcell  # noqa: E402  (the repository's core, to check the add-on against)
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
bake_module = sys.modules[MODULE + ".operators.storage"]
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

for name in ("demo.navcell.npz", "demo.navcell.json"):
    assert "FINISHED" in bpy.ops.navcell.export(filepath=str(work / name))
    assert same_moves(moves(navcell.load(work / name)), moves(direct))
try:
    bpy.ops.navcell.export(filepath=str(work / "missing" / "x.navcell.npz"))
    raise AssertionError("export into a missing folder did not fail")
except RuntimeError as exc:
    assert "NavCell export" in str(exc) and "no such folder" in str(exc), exc
assert not (work / "missing").exists()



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

# the check from the 3D cursor: a report kept for the panel and the overlay
bpy.context.scene.cursor.location = (1.0, 1.0, 0.0)
assert "FINISHED" in bpy.ops.navcell.check()
checks = sys.modules[MODULE + ".operators.check"]
report = checks.report_of(bpy.context.scene)
direct_report = navcell.check(bake_module.structure(bpy.context.scene), (1.0, 1.0, 0.0))
assert math.isclose(report.reachable_area, direct_report.reachable_area)
assert len(report.findings()) == len(direct_report.findings())
overlay = sys.modules[MODULE + ".ui.overlay"]
points = overlay.finding_points(report)
assert sum(len(p) for p in points.values()) == sum(len(r.points) for _, r in report.findings())

assert "FINISHED" in bpy.ops.navcell.clear()
assert bake_module.structure(bpy.context.scene) is None



def registered():
    return {name for name in dir(bpy.types) if name.startswith("NAVCELL_")}


assert registered() == {"NAVCELL_OT_bake", "NAVCELL_OT_check", "NAVCELL_OT_clear",
                        "NAVCELL_OT_export", "NAVCELL_OT_frame_finding", "NAVCELL_OT_update",
                        "NAVCELL_OT_walk", "NAVCELL_PT_main", "NAVCELL_MT_view",
                        "NAVCELL_OT_bake_ifc", "NAVCELL_OT_walkthrough",
                        "NAVCELL_OT_save_viewpoint", "NAVCELL_OT_go_to_viewpoint",
                        "NAVCELL_PT_ifc", "NAVCELL_PT_walkthrough"}, registered()
bpy.ops.preferences.addon_disable(module=MODULE)
assert not hasattr(bpy.types.Scene, "navcell") and not registered(), registered()
assert all("navcell" not in getattr(h, "__module__", "") for h in
           bpy.app.handlers.depsgraph_update_post + bpy.app.handlers.load_post)
bpy.ops.preferences.addon_enable(module=MODULE)
assert "FINISHED" in bpy.ops.navcell.bake()
bpy.ops.preferences.addon_disable(module=MODULE)
print("ADDON OK", os.getpid())
