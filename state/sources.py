"""Which objects a bake takes: visible meshes (all, the selected ones, or one collection's)
less those the body passes through (doors, and objects marked Pass Through)."""

from ..navcell.blender import is_door, mesh_objects


def passes_through(obj, settings):
    """Does the body walk through ``obj`` (left out of the bake)?"""
    return obj.navcell.pass_through or (settings.pass_through_doors and is_door(obj))


def bake_objects(context):
    """The objects a bake takes now; ValueError names why there are none."""
    settings = context.scene.navcell
    view_layer = context.view_layer
    collection = None
    if settings.source == "COLLECTION":
        if settings.collection is None:
            raise ValueError("choose the collection to bake")
        collection = settings.collection.name
    meshes = mesh_objects(view_layer, collection=collection,
                          selected_only=settings.source == "SELECTED")
    if not meshes:
        raise ValueError(_why_none(view_layer, settings.source, collection))
    kept = [o for o in meshes if not passes_through(o, settings)]
    if not kept:
        raise ValueError(f"all {len(meshes)} mesh object(s) to bake pass through (doors, or "
                         "marked Pass Through)")
    return kept


def _why_none(view_layer, source, collection):
    if source == "SELECTED":
        selected = [o for o in view_layer.objects if o.select_get()]
        if not selected:
            return "nothing selected: select the objects to bake, or bake Visible"
        return f"none of the {len(selected)} selected object(s) is a visible mesh"
    if source == "COLLECTION":
        return f"collection {collection!r} has no visible mesh objects"
    meshes = [o for o in view_layer.objects if o.type == "MESH"]
    if meshes:
        return f"no visible mesh objects: all {len(meshes)} meshes are hidden"
    return "no mesh objects in the view layer"


def members(context, record):
    """{name: object} of what a bake chosen as ``record``'s was would take now (its
    selection is the objects it took: selecting others changes nothing; a bake of an IFC
    file takes none)."""
    settings = context.scene.navcell
    view_layer = context.view_layer
    source = record.get("source") or {"kind": "VISIBLE"}
    if source["kind"] == "IFC":         # baked from a file: no object of the scene is in it
        return {}
    if source["kind"] == "SELECTED":
        objects = [view_layer.objects.get(name) for name in record["objects"]]
        objects = [o for o in objects if o is not None and o.type == "MESH" and o.visible_get()]
    else:
        try:
            objects = mesh_objects(view_layer, collection=source.get("collection"))
        except ValueError:      # the collection is gone: so are its objects
            objects = []
    return {o.name: o for o in objects if not passes_through(o, settings)}
