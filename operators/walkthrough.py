"""navcell.walkthrough: walk a curve by the walking rules and key a camera on every frame;
navcell.save_viewpoint / navcell.go_to_viewpoint: named cameras to come back to.

The walking is ``navcell.walkthrough.walk_path``; these operators only read the curve,
key the poses it returns and report where the path ran into something.
"""

import math

import bpy
from mathutils import Vector
from mathutils.geometry import interpolate_bezier

from ..navcell.controller import Pose
from ..navcell.walkthrough import walk_path
from ..state import storage
from ..state.viewpoints import save_viewpoint, viewpoints
from ..ui.settings import metre as scene_metre
from .camera_keys import (
    camera_for,
    eye_over_floor,
    fps,
    key_walk,
    view_from,
)
from .walk import prefs

MAX_SLIDES_LISTED = 3


class NAVCELL_OT_walkthrough(bpy.types.Operator):
    """Walk the avatar along a curve by the walking rules (up stairs, crouching under
    beams, sliding along walls) and key the camera at eye height on every frame"""

    bl_idname = "navcell.walkthrough"
    bl_label = "Walkthrough Animation"
    bl_options = {"REGISTER", "UNDO"}

    path: bpy.props.StringProperty(
        name="Path", description="The curve object to walk along (empty: the active object)")
    camera: bpy.props.StringProperty(
        name="Camera", description="The camera to key (empty: the scene's camera, made if "
        "there is none)")
    speed: bpy.props.FloatProperty(
        name="Speed (m/s)", description="Walking speed, metres per second", default=1.4,
        min=0.05, soft_max=5.0)
    look_ahead: bpy.props.FloatProperty(
        name="Look Ahead (m)", description="Look at the eye this many metres further along the "
        "walk (tilts the view up and down stairs); 0 looks level", default=0.0, min=0.0,
        soft_max=5.0)

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.prop_search(self, "path", context.scene, "objects", icon="CURVE_DATA")
        layout.prop_search(self, "camera", context.scene, "objects", icon="CAMERA_DATA")
        layout.prop(self, "speed")
        layout.prop(self, "look_ahead")

    def execute(self, context):
        scene = context.scene
        try:
            curve = self._curve(context)
            camera = camera_for(context, self.camera)
            cells, names, note = storage.structure_or_build(context)
            metre = scene_metre(scene)
            settings = prefs(context)
            walk = walk_path(cells, curve_points(curve), fps=fps(scene),
                             speed=self.speed * metre, look_ahead=self.look_ahead * metre,
                             ease=settings.ease_eye if settings else True, metre=metre)
            key_walk(context, camera, walk.poses)
        except ValueError as exc:
            self.report({"ERROR"}, f"NavCell walkthrough: {exc}")
            return {"CANCELLED"}
        if note:
            self.report({"INFO"}, note)
        self.report({"INFO"}, f"NavCell walkthrough: {walk.frames} frames "
                    f"({walk.frames / fps(scene):.1f} s) keyed on camera {camera.name!r}, "
                    f"frames {scene.frame_start}-{scene.frame_end}")
        trouble = self._trouble(scene.frame_start, cells, names, walk, metre)
        if trouble:
            self.report({"WARNING"}, f"NavCell walkthrough: {trouble}")
        return {"FINISHED"}

    def _curve(self, context):
        if self.path:
            curve = bpy.data.objects.get(self.path)
            if curve is None:
                raise ValueError(f"no object named {self.path!r}")
        else:
            curve = context.active_object
            if curve is None:
                raise ValueError("make the path's curve the active object, or name it")
        if curve.type != "CURVE":
            raise ValueError(f"{curve.name!r} is not a curve object (it is {curve.type})")
        return curve

    def _trouble(self, start, cells, names, walk, metre):
        """What went other than the path said: where it ran into things, where it ended
        (the scene having ``metre`` units to the metre)."""
        parts = []
        if walk.slides:
            listed = [f"frames {start + s.first}-{start + s.last} at ({s.x / metre:.2f}, "
                      f"{s.y / metre:.2f}) m along {_what(cells, names, s.face)}"
                      for s in walk.slides[:MAX_SLIDES_LISTED]]
            more = len(walk.slides) - MAX_SLIDES_LISTED
            parts.append(f"the path runs into something {len(walk.slides)} time(s); the "
                         f"avatar slid instead: {'; '.join(listed)}"
                         + (f"; and {more} more" if more > 0 else ""))
        if walk.short_by:
            parts.append(f"the walk ended {walk.short_by / metre:.2f} m short of the path's "
                         f"end")
        return ". ".join(parts)


def _what(cells, names, face):
    """A face's object as a person would name it (``names``: {object id: name})."""
    if face < 0:
        return "the model's edge (or a drop)"
    object_id = int(cells.scene.object_ids[face])
    described = cells.scene.objects.get(object_id)
    if described:
        return f"{described.get('ifc_class', 'object')} {described.get('name', '')!r}"
    return f"object {names[object_id]!r}" if object_id in names else f"face {face}"


def curve_points(curve):
    """A curve object's first spline as world-space points: Bezier segments at the curve's
    resolution, poly and NURBS splines by their points."""
    if not curve.data.splines:
        raise ValueError(f"curve {curve.name!r} has no points")
    spline = curve.data.splines[0]
    if spline.type == "BEZIER":
        knots = list(spline.bezier_points)
        if spline.use_cyclic_u:
            knots.append(knots[0])
        points = [knots[0].co.copy()]
        for a, b in zip(knots, knots[1:]):
            points += interpolate_bezier(a.co, a.handle_right, b.handle_left, b.co,
                                         spline.resolution_u + 1)[1:]
    else:
        points = [p.co.xyz for p in spline.points]
        if spline.use_cyclic_u:
            points.append(points[0])
    matrix = curve.matrix_world
    return [tuple(matrix @ Vector(p)) for p in points]


def region_3d(context):
    """The 3D view's RegionView3D, from its main region or its sidebar (where
    ``context.region_data`` is None), or None outside a 3D view."""
    if context.area is None or context.area.type != "VIEW_3D":
        return None
    return context.region_data or context.space_data.region_3d


def view_pose(context):
    """The pose of the viewport's eye (or its camera, in camera view)."""
    rv3d = region_3d(context)
    if rv3d.view_perspective == "CAMERA" and context.scene.camera is not None:
        matrix = context.scene.camera.matrix_world
        eye, rotation = matrix.translation, matrix.to_3x3().normalized()
    else:
        rotation = rv3d.view_rotation.to_matrix()
        eye = rv3d.view_location + rotation @ Vector((0.0, 0.0, rv3d.view_distance))
    forward = rotation @ Vector((0.0, 0.0, -1.0))
    eye = eye_over_floor(context.scene, eye)
    return Pose(eye.x, eye.y, eye.z, math.atan2(forward.y, forward.x),
                math.asin(max(-1.0, min(1.0, forward.normalized().z))))


class NAVCELL_OT_save_viewpoint(bpy.types.Operator):
    """Save the view as a named camera in the NavCell Viewpoints collection, its eye at eye
    height over the floor"""

    bl_idname = "navcell.save_viewpoint"
    bl_label = "Save Viewpoint"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        return region_3d(context) is not None

    def execute(self, context):
        try:
            pose = view_pose(context)
        except ValueError as exc:
            self.report({"ERROR"}, f"NavCell: {exc}")
            return {"CANCELLED"}
        obj = save_viewpoint(context, pose, context.space_data.lens)
        self.report({"INFO"}, f"NavCell: saved {obj.name!r}")
        return {"FINISHED"}


class NAVCELL_OT_go_to_viewpoint(bpy.types.Operator):
    """Jump the view back to this viewpoint, at eye height over the floor"""

    bl_idname = "navcell.go_to_viewpoint"
    bl_label = "Go to Viewpoint"

    name: bpy.props.StringProperty(name="Viewpoint", description="The viewpoint camera")

    @classmethod
    def poll(cls, context):
        return region_3d(context) is not None

    def execute(self, context):
        obj = next((o for o in viewpoints(context.scene) if o.name == self.name), None)
        if obj is None:
            self.report({"ERROR"}, f"NavCell: no viewpoint named {self.name!r}")
            return {"CANCELLED"}
        try:
            eye = eye_over_floor(context.scene, obj.matrix_world.translation)
        except ValueError as exc:
            self.report({"ERROR"}, f"NavCell: {exc}")
            return {"CANCELLED"}
        matrix = obj.matrix_world.normalized()
        matrix.translation = eye
        view_from(region_3d(context), matrix)
        context.area.tag_redraw()
        return {"FINISHED"}


classes = (NAVCELL_OT_walkthrough, NAVCELL_OT_save_viewpoint, NAVCELL_OT_go_to_viewpoint)
