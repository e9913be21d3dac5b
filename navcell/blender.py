"""From Blender to the core: open or import a file, and read a view layer's meshes.

The only module of ``navcell`` that uses bpy, and it imports bpy inside its functions, so
``import navcell`` never needs Blender. Used by ``python -m navcell bake`` and by the
add-on's bake operator.
"""

from pathlib import Path

import numpy as np

from .scene import SceneMesh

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


def open_scene(path):
    """Open a .blend, or import any other supported file into an empty scene."""
    import bpy

    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in SUFFIXES:
        raise ValueError(f"{path}: cannot read {suffix or 'files without an ending'}; "
                         f"supported: {', '.join(SUFFIXES)}")
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such file")
    if suffix == ".blend":
        bpy.ops.wm.open_mainfile(filepath=str(path))
        return
    bpy.ops.wm.read_factory_settings(use_empty=True)
    module, name = IMPORTERS[suffix]
    result = getattr(getattr(bpy.ops, module), name)(filepath=str(path))
    if "FINISHED" not in result:
        raise ValueError(f"{path}: Blender's importer could not read it")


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
    import hashlib

    digest = hashlib.sha1(verts.tobytes())
    for p in polys:
        digest.update(p.tobytes())
    digest.update(matrix.tobytes())
    return digest.hexdigest()
