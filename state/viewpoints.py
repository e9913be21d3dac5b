"""The viewpoints saved while walking: cameras in the scene's NavCell Viewpoints collection."""

import bpy

from ..navcell.walkthrough import camera_euler

VIEWPOINTS = "NavCell Viewpoints"


def viewpoints(scene):
    """The viewpoint cameras of the scene's NavCell Viewpoints collection, by name."""
    collection = bpy.data.collections.get(VIEWPOINTS)
    if collection is None or collection not in scene.collection.children_recursive:
        return []
    return sorted((o for o in collection.objects if o.type == "CAMERA"), key=lambda o: o.name)


def save_viewpoint(context, pose, lens):
    """A camera "Viewpoint N" at the pose, in the NavCell Viewpoints collection."""
    scene = context.scene
    collection = bpy.data.collections.get(VIEWPOINTS)
    if collection is None:
        collection = bpy.data.collections.new(VIEWPOINTS)
    if collection not in scene.collection.children_recursive:
        scene.collection.children.link(collection)
    number = 1
    while bpy.data.objects.get(f"Viewpoint {number}") is not None:
        number += 1
    name = f"Viewpoint {number}"
    data = bpy.data.cameras.new(name)
    data.lens = lens
    obj = bpy.data.objects.new(name, data)
    obj.location = (pose.x, pose.y, pose.z)
    obj.rotation_euler = camera_euler(pose.yaw, pose.pitch)
    collection.objects.link(obj)
    return obj
