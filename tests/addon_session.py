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
        out.append((round(s.x, 6), round(s.y, 6), round(s.z, 6), s.event))
    return out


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
assert moves(baked) == moves(direct), "the bake walks differently from a direct build"

blend = work / "baked.blend"
bpy.ops.wm.save_as_mainfile(filepath=str(blend))
bpy.ops.wm.read_homefile(use_empty=True)
assert bake_module.structure(bpy.context.scene) is None
bpy.ops.wm.open_mainfile(filepath=str(blend))
reloaded = bake_module.structure(bpy.context.scene)
assert moves(reloaded) == moves(direct), "the bake changed on save and reload"

# appending the scene into another file brings the bake along
bpy.ops.wm.read_homefile(use_empty=True)
bpy.ops.wm.append(filepath=str(blend) + "/Scene/Scene", directory=str(blend) + "/Scene/",
                  filename="Scene")
appended = next(s for s in bpy.data.scenes if s.get("_navcell_record"))
assert moves(bake_module.structure(appended)) == moves(direct), "appending lost the bake"
bpy.ops.wm.open_mainfile(filepath=str(blend))

for name in ("demo.navcell.npz", "demo.navcell.json"):
    assert "FINISHED" in bpy.ops.navcell.export(filepath=str(work / name))
    assert moves(navcell.load(work / name)) == moves(direct)
try:
    bpy.ops.navcell.export(filepath=str(work / "missing" / "x.navcell.npz"))
    raise AssertionError("export into a missing folder did not fail")
except RuntimeError as exc:
    assert "NavCell export" in str(exc) and "no such folder" in str(exc), exc
assert not (work / "missing").exists()

assert "FINISHED" in bpy.ops.navcell.clear()
assert bake_module.structure(bpy.context.scene) is None



def registered():
    return {name for name in dir(bpy.types) if name.startswith("NAVCELL_")}


assert registered() == {"NAVCELL_OT_bake", "NAVCELL_OT_clear", "NAVCELL_OT_export",
                        "NAVCELL_OT_walk", "NAVCELL_PT_main", "NAVCELL_MT_view"}, registered()
bpy.ops.preferences.addon_disable(module=MODULE)
assert not hasattr(bpy.types.Scene, "navcell") and not registered(), registered()
assert all("navcell" not in getattr(h, "__module__", "") for h in
           bpy.app.handlers.depsgraph_update_post + bpy.app.handlers.load_post)
bpy.ops.preferences.addon_enable(module=MODULE)
assert "FINISHED" in bpy.ops.navcell.bake()
bpy.ops.preferences.addon_disable(module=MODULE)
print("ADDON OK", os.getpid())
