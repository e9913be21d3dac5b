"""From Blender to the core and back: open or import a file, read a view layer's meshes,
tell doors, and write the demo building as a baked .blend and a .glb.

The only module of ``navcell`` that uses bpy, and it imports bpy inside its functions, so
``import navcell`` never needs Blender. Used by ``python -m navcell bake`` and ``demo``
and by the add-on's operators.
"""

import hashlib
import os
import re
from pathlib import Path

import numpy as np

from . import stored
from .build import build
from .scene import SceneMesh
from .walker import Walker

# Bonsai names an IFC product's object "{class}/{Name}" ("IfcDoor/M_Single-Flush:..."),
# other IFC importers put the class in the name too; IfcConvert's OBJ names its groups
# "product-<guid>-body" (or the IFC Name), which says nothing of the class
DOOR_CLASS = re.compile(r"(?<![A-Za-z])IfcDoor(StandardCase)?(?![A-Za-z])")
DOOR_WORD = re.compile(r"(?<![a-z])(ifc)?doors?(?![a-z])", re.IGNORECASE)
DOOR_PROPERTIES = ("door", "Door", "DOOR")

# file ending -> (bpy.ops importer, its keyword arguments): Blender's defaults throughout,
# so a Y-up file comes out Z-up exactly as File > Import gives it
IMPORTERS = {
    ".obj": ("wm", "obj_import"),
    ".gltf": ("import_scene", "gltf"),
    ".glb": ("import_scene", "gltf"),
    ".fbx": ("import_scene", "fbx"),
    ".ply": ("wm", "ply_import"),
    ".stl": ("wm", "stl_import"),
}
SUFFIXES = (".blend", *IMPORTERS)
# the axis names of the OBJ, PLY and STL importers; FBX's spell the negative ones "-Z"
AXES = ("X", "Y", "Z", "NEGATIVE_X", "NEGATIVE_Y", "NEGATIVE_Z")


def open_scene(path, up_axis=None, forward_axis=None):
    """Open a .blend, or import any other supported file into an empty scene; the axes
    (AXES names) override the importer's own defaults (OBJ, FBX, PLY and STL only)."""
    import bpy

    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in SUFFIXES:
        raise ValueError(f"{path}: cannot read {suffix or 'files without an ending'}; "
                         f"supported: {', '.join(SUFFIXES)}")
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such file")
    axes = _axis_options(suffix, up_axis, forward_axis)
    if suffix == ".blend":
        bpy.ops.wm.open_mainfile(filepath=str(path))
        return
    bpy.ops.wm.read_factory_settings(use_empty=True)
    module, name = IMPORTERS[suffix]
    result = getattr(getattr(bpy.ops, module), name)(filepath=str(path), **axes)
    if "FINISHED" not in result:
        raise ValueError(f"{path}: Blender's importer could not read it")


def _axis_options(suffix, up_axis, forward_axis):
    """The importer's keyword arguments for the axes asked for ({} for its defaults)."""
    import bpy

    if up_axis is None and forward_axis is None:
        return {}
    for axis in (up_axis, forward_axis):
        if axis is not None and axis not in AXES:
            raise ValueError(f"{axis!r} is not an axis: one of {', '.join(AXES)}")
    if suffix in (".blend", ".gltf", ".glb"):
        raise ValueError(f"a {suffix} file says its own axes: --up-axis and --forward-axis "
                         "are for .obj, .fbx, .ply and .stl")
    module, name = IMPORTERS[suffix]
    if suffix == ".fbx":
        fbx = {axis: axis.replace("NEGATIVE_", "-") for axis in AXES}
        options = {"use_manual_orientation": True}
        keys = ("axis_up", "axis_forward")
        values = [fbx[a] if a is not None else None for a in (up_axis, forward_axis)]
    else:
        options, keys, values = {}, ("up_axis", "forward_axis"), [up_axis, forward_axis]
    defaults = getattr(getattr(bpy.ops, module), name).get_rna_type().properties
    values = [v if v is not None else defaults[k].default for k, v in zip(keys, values)]
    if values[0].lstrip("-").removeprefix("NEGATIVE_") == \
            values[1].lstrip("-").removeprefix("NEGATIVE_"):
        raise ValueError(f"the up and forward axes must differ, got {values[0]} and "
                         f"{values[1]}")
    return {**options, **dict(zip(keys, values))}


def mesh_objects(view_layer, collection=None, names=None, selected_only=False):
    """The visible mesh objects of a view layer; or those of one collection (its name),
    those named, or the selected ones."""
    import bpy

    objects = [o for o in view_layer.objects if o.type == "MESH" and o.visible_get()]
    if collection is not None:
        coll = bpy.data.collections.get(collection)
        if coll is None:
            raise ValueError(f"no collection named {collection!r}")
        members = set(coll.all_objects)
        objects = [o for o in objects if o in members]
    if names is not None:
        by_name = {o.name: o for o in view_layer.objects}
        missing = [n for n in names if n not in by_name]
        if missing:
            raise ValueError(f"no object named {missing[0]!r} in the view layer")
        objects = [by_name[n] for n in names if by_name[n].type == "MESH"]
    if selected_only:
        objects = [o for o in objects if o.select_get()]
    return objects


def is_door(obj):
    """Is the object a door: named with the IFC class IfcDoor (or IfcDoorStandardCase),
    given a Door/door custom property that is set or an IFC class property that says
    IfcDoor, or in a collection named Door(s)? A "Cabinet-Double Door" is no door."""
    if DOOR_CLASS.search(obj.name):
        return True
    if any(obj.get(key) for key in DOOR_PROPERTIES):
        return True
    if any(isinstance(value, str) and DOOR_CLASS.fullmatch(value) for value in
           (obj.get(key) for key in obj.keys())):
        return True
    return any(DOOR_WORD.search(c.name) for c in obj.users_collection)


def scene_mesh(depsgraph, objects, fingerprints=None):
    """One SceneMesh of the objects' evaluated meshes (modifiers applied) in world space,
    with one object id per object (its position in ``objects``). The objects' own meshes
    are never changed. A dict given as ``fingerprints`` gets each object's fingerprint."""
    vertices, polygons, object_ids = [], [], []
    offset = 0
    for object_id, obj in enumerate(objects):
        verts, polys, matrix = _evaluated(obj, depsgraph)
        if fingerprints is not None:
            fingerprints[obj.name] = _digest(verts, polys, matrix)
        world = verts @ matrix[:3, :3].T + matrix[:3, 3]
        vertices.append(world)
        polygons.extend([p + offset for p in polys])
        object_ids.extend([object_id] * len(polys))
        offset += len(verts)
    verts = np.concatenate(vertices) if vertices else np.zeros((0, 3))
    return SceneMesh(verts, [p.tolist() for p in polygons], np.asarray(object_ids, np.int64))


def fingerprint(obj, depsgraph):
    """A digest of an object's evaluated geometry and world transform: it changes exactly
    when a re-bake of the object would give different faces."""
    return _digest(*_evaluated(obj, depsgraph))


def _evaluated(obj, depsgraph):
    """(vertices, polygons, world matrix) of an object's evaluated mesh, object space."""
    evaluated = obj.evaluated_get(depsgraph)
    mesh = evaluated.to_mesh()
    try:
        count = len(mesh.vertices)
        co = np.empty(count * 3, dtype=np.float32)
        mesh.vertices.foreach_get("co", co)
        loops = np.empty(len(mesh.loops), dtype=np.int32)
        mesh.loops.foreach_get("vertex_index", loops)
        starts = np.empty(len(mesh.polygons), dtype=np.int32)
        totals = np.empty(len(mesh.polygons), dtype=np.int32)
        mesh.polygons.foreach_get("loop_start", starts)
        mesh.polygons.foreach_get("loop_total", totals)
        matrix = np.array(evaluated.matrix_world, dtype=np.float64)
    finally:
        evaluated.to_mesh_clear()
    polys = [loops[s:s + t] for s, t in zip(starts.tolist(), totals.tolist())]
    return co.reshape(-1, 3).astype(np.float64), polys, matrix


def _digest(verts, polys, matrix):
    digest = hashlib.sha1(verts.tobytes())
    for p in polys:
        digest.update(p.tobytes())
    digest.update(matrix.tobytes())
    return digest.hexdigest()


def write_demo_files(scene, avatar, preset, start, folder):
    """``folder``/demo.blend: one object per object id of ``scene``, baked for ``avatar``
    exactly as the add-on's Bake does (``preset`` names it), a camera at eye height over
    ``start`` (x, y) looking along +y; and ``folder``/demo.glb of the same objects and
    camera. Returns the two paths. ImportError when bpy is not installed."""
    import bpy

    bpy.ops.wm.read_factory_settings(use_empty=True)
    blender_scene = bpy.context.scene
    objects = [_add_object(blender_scene, f"demo part {oid}", scene, oid)
               for oid in np.unique(scene.object_ids).tolist()]
    fingerprints = {}
    mesh = scene_mesh(bpy.context.evaluated_depsgraph_get(), objects, fingerprints)
    cells = build(mesh, avatar)
    stored.write(blender_scene, cells, fingerprints, preset=preset.upper(),
                 source={"kind": "VISIBLE"})
    feet = Walker(cells).place(*start)
    camera = bpy.data.objects.new("start", bpy.data.cameras.new("start"))
    camera.location = (feet.x, feet.y, feet.z + avatar.eye_height)
    camera.rotation_euler = (np.pi / 2, 0.0, 0.0)       # level, looking along +y
    blender_scene.collection.objects.link(camera)
    blender_scene.camera = camera
    folder = Path(folder)
    blend, glb = folder / "demo.blend", folder / "demo.glb"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend), check_existing=False)
    partial = folder / "demo.partial.glb"     # glTF writes in place: rename when whole
    debug, bpy.app.debug_value = bpy.app.debug_value, 1   # the exporter logs warnings only
    try:
        result = bpy.ops.export_scene.gltf(filepath=str(partial), export_format="GLB",
                                           export_cameras=True)
        if "FINISHED" not in result:
            raise OSError(f"{glb}: Blender's glTF exporter failed")
        os.replace(partial, glb)
    finally:
        bpy.app.debug_value = debug
        partial.unlink(missing_ok=True)
    return blend, glb


def _add_object(blender_scene, name, scene, object_id):
    """A mesh object of the faces of one object id, linked to the scene."""
    import bpy

    faces = [p for p, o in zip(scene.polygons, scene.object_ids.tolist()) if o == object_id]
    used = sorted({v for p in faces for v in p})
    index = {v: i for i, v in enumerate(used)}
    data = bpy.data.meshes.new(name)
    data.from_pydata(scene.vertices[used].tolist(), [], [[index[v] for v in p] for p in faces])
    obj = bpy.data.objects.new(name, data)
    blender_scene.collection.objects.link(obj)
    return obj
