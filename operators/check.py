"""navcell.check and navcell.frame_finding: the architect's checks from the 3D cursor.

The check runs in a thread like a bake (progress in the status bar, Esc cancels); framing
a finding puts the view at eye height on reached floor nearby, looking at it.
"""

import math

import bpy
import numpy as np
from mathutils import Vector

from ..navcell.blender import scene_mesh
from ..navcell.build import build
from ..navcell.check import check
from ..state import findings, storage
from ..state.sources import bake_objects
from ..ui.settings import metre, square_metres
from .background import BackgroundJob
from .bake import redraw_all
from .walk import view_rotation

VIEW_FROM = 3.0           # metres: how far from a finding the view likes to stand
NEAREST_VIEW = 1.0        # metres: never nearer than this
VIEWS_TRIED = 40          # candidate viewpoints ray cast before taking the best one blind


class NAVCELL_OT_check(BackgroundJob, bpy.types.Operator):
    """Check what the avatar reaches from the 3D cursor: unreachable floor, roofs nobody
    reaches, headroom and rises over the limits, ramps too steep for a wheelchair (Esc
    cancels)"""

    bl_idname = "navcell.check"
    bl_label = "Check from 3D Cursor"
    bl_options = {"REGISTER"}
    cancelled_text = "NavCell check cancelled"

    def _work(self, context):
        """work(progress) checking from the 3D cursor on the bake, or with no bake on a
        structure of what a bake would take, built in the same thread."""
        scene = context.scene
        settings = scene.navcell
        options = {"headroom": settings.check_headroom, "riser": settings.check_riser,
                   "spacing": 0.2 * metre(scene)}
        cells = storage.structure(scene)
        self._note, self._bake = None, storage.bake_token(scene)
        avatar = settings.avatar() if cells is None else cells.avatar
        # the cursor on a floor or a little under it (at z = 0 under a house on a plinth)
        x, y, z = scene.cursor.location
        start = (x, y, avatar.placed_from(z))
        if cells is not None:
            return lambda progress: check(cells, start, progress=progress, **options)
        mesh = scene_mesh(context.evaluated_depsgraph_get(), bake_objects(context))
        self._note = f"NavCell: no bake yet, built {mesh.face_count:,} faces for this check"

        def work(progress):
            built = build(mesh, avatar, progress=lambda f: progress(f / 2))
            return check(built, start, avatar, progress=lambda f: progress(0.5 + f / 2),
                         **options)
        return work

    def execute(self, context):
        try:
            report = self._work(context)(lambda fraction: None)
        except ValueError as exc:
            self.report({"ERROR"}, f"NavCell check: {exc}")
            return {"CANCELLED"}
        return self.job_done(context, report)

    def invoke(self, context, event):
        try:
            work = self._work(context)
        except ValueError as exc:
            self.report({"ERROR"}, f"NavCell check: {exc}")
            return {"CANCELLED"}
        return self.start_job(context, "NavCell check from the 3D cursor", work)

    def job_done(self, context, report):
        if storage.bake_token(context.scene) != self._bake:
            # an undo, a new bake or another file while it ran: it is of no bake there is
            self.report({"WARNING"}, "NavCell check: the bake changed while it ran; check "
                                     "again")
            return {"CANCELLED"}
        if self._note:
            self.report({"INFO"}, self._note)
        findings.keep(context.scene, report)
        counts = ", ".join(f"{len(getattr(report, kind))} {findings.LABELS[kind].lower()}"
                           for kind in report.KINDS if getattr(report, kind))
        area = square_metres(context.scene, report.reachable_area)
        if report.reach.on_floor:
            self.report({"INFO"}, f"NavCell check: {area} reachable; "
                                  f"{counts or 'no findings'}")
        else:       # one message, the warning: the status bar shows the last
            x, y, _ = report.start
            self.report({"WARNING"}, f"NavCell check: the 3D cursor ({x:.2f}, {y:.2f}) is "
                                     f"over no floor the avatar may stand on: nothing is "
                                     f"reached; {counts or 'no findings'}")
        redraw_all(context)
        return {"FINISHED"}


def view_3d(context):
    """The RegionView3D to frame in: the region's, or the 3D view's from its sidebar."""
    if context.region_data is not None:
        return context.region_data
    space = context.space_data
    return space.region_3d if space is not None and space.type == "VIEW_3D" else None


def viewpoint(report, kind, region, units, sight):
    """(eye, target) to look at a finding from: at eye height over reached floor of its
    storey, about VIEW_FROM metres away, with a clear line of sight (``sight(eye, target)``
    is the share of the line that is free), else the clearest tried; a roof, or a finding
    with no reached floor near, from above at 45°."""
    avatar = report.avatar
    target = Vector(region.centroid)
    if kind == "low_headroom" and not math.isnan(region.value):
        target.z = region.level + region.value     # look at what is too low
    x, y, z = report.reach.positions().T
    distance = np.hypot(x - region.centroid[0], y - region.centroid[1])
    usable = (distance >= NEAREST_VIEW * units) & (np.abs(z - region.level) < avatar.clearance)
    if kind == "roofs" or not usable.any():
        away = max(4.0 * units, 2.0 * math.sqrt(region.area))
        return target + Vector((0.0, -away, away)), target
    order = np.flatnonzero(usable)[np.argsort(np.abs(distance[usable] - VIEW_FROM * units))]
    best, free = None, -1.0
    for k in order[:VIEWS_TRIED]:
        eye = Vector((x[k], y[k], z[k] + avatar.eye_height))
        share = sight(eye, target)
        if share >= 1.0:
            return eye, target
        if share > free:
            best, free = eye, share
    return best, target


class NAVCELL_OT_frame_finding(bpy.types.Operator):
    """Look at one finding of the last check, at eye height from reached floor nearby"""

    bl_idname = "navcell.frame_finding"
    bl_label = "Frame Finding"
    bl_options = {"REGISTER"}

    index: bpy.props.IntProperty(name="Finding", min=0)

    @classmethod
    def poll(cls, context):
        return view_3d(context) is not None and findings.report_of(context.scene) is not None

    def execute(self, context):
        report = findings.report_of(context.scene)
        found = report.findings()
        if self.index >= len(found):
            self.report({"ERROR"}, f"NavCell: no finding {self.index}")
            return {"CANCELLED"}
        kind, region = found[self.index]
        scene = context.scene
        depsgraph = context.evaluated_depsgraph_get()
        units = metre(scene)

        def sight(eye, target):
            ray = target - eye
            free = max(ray.length - 0.3 * units, 1e-6)   # short of the floor looked at
            hit, location, *_ = scene.ray_cast(depsgraph, eye, ray.normalized(), distance=free)
            return (location - eye).length / free if hit else 1.0

        eye, target = viewpoint(report, kind, region, units, sight)
        look = target - eye
        rv3d = view_3d(context)
        rv3d.view_perspective = "PERSP"
        rv3d.view_rotation = view_rotation(math.atan2(look.y, look.x), math.atan2(
            look.z, math.hypot(look.x, look.y))).to_quaternion()
        rv3d.view_location = target
        rv3d.view_distance = look.length
        redraw_all(context)
        return {"FINISHED"}


classes = (NAVCELL_OT_check, NAVCELL_OT_frame_finding)
