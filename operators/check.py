"""navcell.check and navcell.frame_finding: the architect's checks from the 3D cursor."""

import math

import bpy

from ..navcell.check import check
from . import storage

results = {}     # scene pointer -> the last check's Report (not saved with the file)


@bpy.app.handlers.persistent
def forget(*_):
    """A new file: the last file's check results no longer apply."""
    results.clear()
LABELS = {"unreachable": "Not reachable", "roofs": "Roof", "low_headroom": "Low headroom",
          "high_risers": "High rise", "steep_ramps": "Ramp over 1:12"}


def report_of(scene):
    return results.get(scene.as_pointer())


class NAVCELL_OT_check(bpy.types.Operator):
    """Check what the avatar reaches from the 3D cursor: unreachable floor, headroom and
    rises over the limits, ramps too steep for a wheelchair"""

    bl_idname = "navcell.check"
    bl_label = "Check from 3D Cursor"
    bl_options = {"REGISTER"}

    def execute(self, context):
        scene = context.scene
        settings = scene.navcell
        try:
            cells, note = storage.structure_or_build(context)
            unit = scene.unit_settings.scale_length
            report = check(cells, tuple(scene.cursor.location), settings.avatar(),
                           headroom=settings.check_headroom, riser=settings.check_riser,
                           spacing=0.2 / unit)
        except ValueError as exc:
            self.report({"ERROR"}, f"NavCell check: {exc}")
            return {"CANCELLED"}
        if note:
            self.report({"INFO"}, note)
        results[scene.as_pointer()] = report
        findings = report.findings()
        self.report({"INFO"}, f"NavCell check: {report.reachable_area:.1f} reachable, "
                              f"{len(findings)} finding(s)")
        for area in context.screen.areas if context.screen else ():
            area.tag_redraw()
        return {"FINISHED"}


class NAVCELL_OT_frame_finding(bpy.types.Operator):
    """Frame one finding of the last check in the 3D viewport"""

    bl_idname = "navcell.frame_finding"
    bl_label = "Frame Finding"
    bl_options = {"REGISTER"}

    index: bpy.props.IntProperty(name="Finding", min=0)

    @classmethod
    def poll(cls, context):
        return context.region_data is not None and report_of(context.scene) is not None

    def execute(self, context):
        findings = report_of(context.scene).findings()
        if self.index >= len(findings):
            self.report({"ERROR"}, f"NavCell: no finding {self.index}")
            return {"CANCELLED"}
        _, region = findings[self.index]
        rv3d = context.region_data
        rv3d.view_location = region.centroid
        rv3d.view_distance = max(4.0, 3.0 * math.sqrt(region.area))
        return {"FINISHED"}


classes = (NAVCELL_OT_check, NAVCELL_OT_frame_finding)
