"""NavCell poses on cameras: keyed every frame (walkthrough, Record) or as viewpoint cameras.

A pose is ``navcell.controller.Pose``: the eye and where it looks (yaw, pitch).
"""

import bpy
from mathutils import Euler, Vector

from ..navcell.walker import Walker
from ..navcell.walkthrough import camera_euler, resample
from ..state import storage
from ..state.viewpoints import save_viewpoint

NEW_CAMERA = "NavCell Camera"
ROTATIONS = {"QUATERNION": "rotation_quaternion", "AXIS_ANGLE": "rotation_axis_angle"}


def fps(scene):
    return scene.render.fps / scene.render.fps_base


def camera_for(context, name=""):
    """The camera object named ``name``; with no name the scene's camera, made (and made
    the scene's) when there is none."""
    scene = context.scene
    if name:
        obj = bpy.data.objects.get(name)
        if obj is None or obj.type != "CAMERA":
            raise ValueError(f"no camera object named {name!r}")
        return obj
    if scene.camera is not None:
        return scene.camera
    obj = bpy.data.objects.new(NEW_CAMERA, bpy.data.cameras.new(NEW_CAMERA))
    scene.collection.objects.link(obj)
    scene.camera = obj
    return obj


def key_poses(camera, poses, frame_start):
    """Key the camera's location and rotation on every frame from ``frame_start``, one pose
    a frame, replacing the keys those channels had."""
    if camera.parent is not None or camera.constraints:
        raise ValueError(f"cannot key camera {camera.name!r}: it has a parent or constraints "
                         "that would move it off the walk")
    if any(camera.lock_location) or any(camera.lock_rotation):
        raise ValueError(f"cannot key camera {camera.name!r}: its transform is locked")
    rotation = ROTATIONS.get(camera.rotation_mode, "rotation_euler")
    channels = {"location": [(p.x, p.y, p.z) for p in poses],
                rotation: _rotations(camera.rotation_mode, poses)}
    for fcurve in list(_fcurves(camera)):
        if fcurve.data_path in channels:
            _fcurves(camera).remove(fcurve)
    for path, values in channels.items():
        setattr(camera, path, values[0])
        camera.keyframe_insert(path, frame=frame_start)
    frames = range(frame_start, frame_start + len(poses))
    for fcurve in _fcurves(camera):
        values = channels.get(fcurve.data_path)
        if values is None:
            continue
        # one key a frame: set them all at once (keyframe_insert per frame is far slower)
        points = fcurve.keyframe_points
        points.add(len(poses) - len(points))
        points.foreach_set("co", [c for frame, value in zip(frames, values)
                                  for c in (frame, value[fcurve.array_index])])
        fcurve.update()


def _rotations(mode, poses):
    """The camera rotations of the poses in the object's rotation mode, each continuous
    with the one before (no flips between frames)."""
    values, previous = [], None
    for pose in poses:
        euler = Euler(camera_euler(pose.yaw, pose.pitch), "XYZ")
        if mode == "QUATERNION":
            value = euler.to_quaternion()
            if previous is not None:
                value.make_compatible(previous)
        elif mode == "AXIS_ANGLE":
            axis, angle = euler.to_quaternion().to_axis_angle()
            value = (angle, *axis)
        elif mode == "XYZ":
            value = euler     # camera_euler's yaw is already continuous
        else:
            matrix = euler.to_matrix()
            value = matrix.to_euler(mode, previous) if previous else matrix.to_euler(mode)
        values.append(tuple(value))
        previous = value
    return values


def _fcurves(obj):
    """The F-curves of an object's action, in Blender 4.2 to 5.x."""
    animation = obj.animation_data
    if animation is None or animation.action is None:
        return []
    try:
        from bpy_extras.anim_utils import action_get_channelbag_for_slot
    except ImportError:   # before slotted actions (Blender 4.3 and older)
        return animation.action.fcurves
    bag = action_get_channelbag_for_slot(animation.action, animation.action_slot)
    return bag.fcurves if bag is not None else []


def key_walk(context, camera, poses):
    """Key ``poses`` on ``camera`` from the scene's start frame and end the scene's frame
    range with them."""
    scene = context.scene
    key_poses(camera, poses, scene.frame_start)
    scene.frame_end = scene.frame_start + len(poses) - 1
    scene.frame_set(scene.frame_start)


def eye_over_floor(scene, eye):
    """``eye`` moved to eye height over the floor below it, on the scene's bake (as it is
    when there is no bake or no floor there)."""
    cells = storage.structure(scene)
    if cells is None:
        return eye
    walker = Walker(cells)
    step = walker.place(eye.x, eye.y, eye.z - walker.avatar.eye_height)
    if step.face < 0:
        return eye
    return Vector((step.x, step.y, step.z + step.eye))


def view_from(rv3d, matrix):
    """Put a viewport's view at a camera's world matrix (its eye and rotation)."""
    rotation = matrix.to_quaternion()
    rv3d.view_perspective = "PERSP"
    rv3d.view_rotation = rotation
    rv3d.view_location = matrix.translation - rotation @ Vector((0.0, 0.0, rv3d.view_distance))


class Recording:
    """Record (R) and Save Viewpoint (V) during the modal walk: the walked poses while
    recording, keyed on the camera when the walk is confirmed."""

    def __init__(self):
        self.samples = []
        self.recording = False
        self.viewpoints = 0
        self._recorded = 0.0      # seconds recorded before the last resume
        self._resumed = None

    @property
    def label(self):
        return "\u25cf REC  " if self.recording else ""

    def toggle(self, now, pose):
        """R: start, pause or resume recording (paused time is left out)."""
        if self.recording:
            self._recorded += now - self._resumed
        else:
            self._resumed = now
        self.recording = not self.recording
        self.add(now, pose)

    def add(self, now, pose):
        if self.recording:
            self.samples.append((self._recorded + now - self._resumed, pose))

    def save_viewpoint(self, context, pose, lens):
        self.viewpoints += 1
        return save_viewpoint(context, pose, lens).name

    def finish(self, context, camera, keep):
        """When the walk ends: key what was recorded if confirmed; the message to report,
        and an undo step for what the walk made."""
        message = ""
        if keep and len(self.samples) > 1:
            camera = camera or camera_for(context)
            poses = resample(self.samples, fps(context.scene))
            key_walk(context, camera, poses)
            message = (f"NavCell: recorded {len(poses)} frames on camera {camera.name!r} "
                       f"(frames {context.scene.frame_start}-{context.scene.frame_end})")
        if message or self.viewpoints:
            bpy.ops.ed.undo_push(message="NavCell Walk")
        return message

