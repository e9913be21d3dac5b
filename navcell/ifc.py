"""IFC in: a SceneMesh of an IFC file's products, read with ifcopenshell's geometry iterator.

No Blender: the iterator (the one Bonsai uses) tessellates every product's body in world
coordinates, in metres whatever the file's length unit, Z up as every IFC is. Each product
becomes one object id, with its Name, class and GlobalId kept in ``SceneMesh.objects``.
ifcopenshell is optional: without it, reading raises ``MissingDependency``.
"""

import os
from pathlib import Path

import numpy as np

from .optional import require
from .scene import SceneMesh

# not there to walk into: rooms as volumes, the voids cut into walls, drawings, and
# IfcVirtualElement, the invisible boundaries some tools draw between spaces
LEFT_OUT = ("IfcSpace", "IfcOpeningElement", "IfcAnnotation", "IfcVirtualElement")
DOORS = ("pass", "block")   # doors are open (left out) or closed (kept as geometry)


def read_ifc(path, doors="pass", scale=1.0, progress=None):
    """The products of the IFC file at ``path`` as one SceneMesh, ``scale`` scene units per
    metre. Doors are left out (walked through) unless ``doors`` is 'block'. ``progress``,
    when given, is called with the share read so far (0 to 1)."""
    path = Path(path)
    if doors not in DOORS:
        raise ValueError(f"doors must be one of {', '.join(DOORS)}, got {doors!r}")
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such file")
    ifcopenshell = require("ifcopenshell")
    require("ifcopenshell.geom")
    try:
        model = ifcopenshell.open(str(path))
    except Exception as exc:  # ifcopenshell raises its own types for unreadable files
        raise ValueError(f"{path}: not a readable IFC file ({exc})") from None
    shapes = _shapes(ifcopenshell, model, path, doors, progress)
    if not shapes:
        raise ValueError(f"{path}: no product of the IFC file has body geometry to bake")
    return _scene(model, shapes, scale)


def _shapes(ifcopenshell, model, path, doors, progress):
    """{product step id: (vertices, triangles)} of every product the iterator tessellates."""
    settings = ifcopenshell.geom.settings()
    settings.set("use-world-coords", True)   # and metres: convert-back-units stays off
    left_out = LEFT_OUT + (("IfcDoor",) if doors == "pass" else ())
    iterator = ifcopenshell.geom.iterator(settings, model, os.cpu_count() or 1,
                                          exclude=left_out)
    shapes = {}
    if not iterator.initialize():
        return shapes
    while True:
        shape = iterator.get()
        geometry = shape.geometry
        verts = np.asarray(geometry.verts, dtype=np.float64).reshape(-1, 3)
        faces = np.asarray(geometry.faces, dtype=np.int64).reshape(-1, 3)
        if len(faces):
            shapes[shape.id] = (verts, faces)
        if progress is not None:
            progress(iterator.progress() / 100.0)
        if not iterator.next():
            break
    return shapes


def _scene(model, shapes, scale):
    """One SceneMesh of the shapes in step-id order (threads finish in any order; a file
    bakes the same every time), one object id per product."""
    vertices, polygons, object_ids, objects = [], [], [], {}
    offset = 0
    for object_id, step_id in enumerate(sorted(shapes)):
        verts, faces = shapes[step_id]
        # a triangle the tessellator welded to a line or a point covers nothing
        faces = faces[(faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2])
                      & (faces[:, 0] != faces[:, 2])]
        product = model.by_id(step_id)
        objects[object_id] = {"name": product.Name or "", "ifc_class": product.is_a(),
                              "global_id": product.GlobalId}
        vertices.append(verts * scale)
        polygons.append(faces + offset)
        object_ids.append(np.full(len(faces), object_id, dtype=np.int64))
        offset += len(verts)
    return SceneMesh(np.concatenate(vertices), np.concatenate(polygons).tolist(),
                     np.concatenate(object_ids), objects)
