"""The NavCell tab of the 3D viewport's sidebar (avatar, bake, what changed since, the
check) and the Pass Through toggle in the Object properties."""

import textwrap

import bpy

from ..state import findings, stale, storage
from ..state.sources import passes_through
from .prefs import apply_default_avatar, follow_unit_scales
from .settings import CUSTOM, PRESET_ITEMS, metre, preset_of, square_metres

MAX_LISTED = 5      # findings of each kind listed in the panel (all are in the report and
                    # the overlay): every kind has some to click
MAX_STALE = 8       # objects listed as changed since the bake
WRAP = 42           # characters a line of a long message in the sidebar
FINDING_ICONS = {"unreachable": "ERROR", "roofs": "HOME", "low_headroom": "TRIA_DOWN_BAR",
                 "high_risers": "SORT_DESC", "steep_ramps": "IPO_LINEAR"}
WHY = {"edited": ("edited or moved", "OBJECT_DATA"), "gone": ("deleted, hidden or passing",
                                                             "HIDE_ON"),
       "new": ("new, shown or no longer passing", "ADD")}
def describe(values, scene, preset=None):
    """'Adult 1.8 m', or 'Custom 1.75 m, eye 1.55 m': an avatar's preset and height."""
    key = preset or preset_of(values, scene)
    title = next((item[1] for item in [*PRESET_ITEMS, CUSTOM] if item[0] == key), "Custom")
    height = f"{values['clearance'] / metre(scene):.2f}".rstrip("0").rstrip(".")
    if key != CUSTOM[0]:
        return f"{title} {height} m"
    return f"{title} {height} m, eye {values['eye_height'] / metre(scene):.2f} m"


def same_avatar(a, b):
    """Do two avatars' fields (dicts, scene units) agree, float32 noise aside?"""
    for name in set(a) | set(b):
        x, y = a.get(name), b.get(name)
        if isinstance(x, float) and isinstance(y, float):
            if abs(x - y) > 1e-5 * max(1.0, abs(y)):
                return False
        elif x != y:
            return False
    return True


def _wrapped(layout, text, icon="NONE"):
    for i, line in enumerate(textwrap.wrap(text, WRAP)):
        layout.label(text=line, icon=icon if i == 0 else "BLANK1")


class NAVCELL_PT_main(bpy.types.Panel):
    bl_label = "NavCell Walk"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "NavCell"

    def draw(self, context):
        layout = self.layout
        settings = context.scene.navcell
        layout.use_property_split = True
        layout.use_property_decorate = False
        col = layout.column()
        col.prop(settings, "preset")
        for name in ("eye_height", "clearance", "step_height", "max_slope", "radius"):
            col.prop(settings, name)
        for toggle, value in (("use_max_drop", "max_drop"), ("use_crouch", "crouch_clearance")):
            row = col.row(heading=settings.bl_rna.properties[toggle].name)
            row.prop(settings, toggle, text="")
            sub = row.row()
            sub.active = getattr(settings, toggle)
            sub.prop(settings, value, text="")
        col.prop(settings, "leave_model")
        layout.separator()
        col = layout.column()
        col.prop(settings, "source")
        if settings.source == "COLLECTION":
            col.prop(settings, "collection")
        col.prop(settings, "pass_through_doors")
        obj = context.active_object
        if obj is not None and obj.type == "MESH":
            row = col.row(heading="Active")
            row.prop(obj.navcell, "pass_through", text=f"{obj.name} passes through")
            if not obj.navcell.pass_through and passes_through(obj, settings):
                col.label(text="A door: passes through with the setting above", icon="INFO")
        layout.operator("navcell.walk", icon="MOD_DYNAMICPAINT")
        row = layout.row(align=True)
        row.operator("navcell.bake", icon="MOD_REMESH")
        row.operator("navcell.clear", text="", icon="TRASH")
        layout.operator("navcell.export", icon="EXPORT")
        row = layout.row(heading="Show Cells")
        row.prop(settings, "show_overlay", text="")
        if settings.show_overlay:     # its storeys are looked for only when asked
            row.prop(settings, "overlay_storey", text="")
        self._draw_bake(context, layout)
        self._draw_check(context, layout)

    def _draw_bake(self, context, layout):
        scene = context.scene
        box = layout.box()
        problem = storage.problem(scene)
        if problem is not None:
            _wrapped(box, f"The stored bake cannot be used: {problem}", icon="ERROR")
            box.operator("navcell.bake", text="Bake Again", icon="MOD_REMESH")
            return
        record = storage.record(scene)
        if record is None:
            box.label(text="Not baked yet", icon="INFO")
            return
        stats = record["stats"]
        col = box.column(align=True)
        col.label(text=f"{stats['faces']:,} faces, {stats['walkable_faces']:,} walkable")
        col.label(text=f"{stats['cells']:,} cells, {stats['cell_edges']:,} cell edges")
        size = stats["nbytes"]
        shown = f"{size / 1e6:.1f} MB" if size >= 1e6 else f"{size / 1e3:.0f} kB"
        col.label(text=f"Baked in {stats['build_seconds']:.2f} s, {shown}")
        if record.get("unreadable"):
            col = box.column(align=True)
            col.alert = True
            _wrapped(col, "Lost when the file is reopened: it does not read back ("
                     f"{record['unreadable']})", icon="ERROR")
        baked = describe(record["avatar"], scene, record.get("preset"))
        if same_avatar(scene.navcell.values(), record["avatar"]):
            col.label(text=f"Baked for {baked}", icon="CHECKMARK")
        else:
            col = box.column(align=True)
            col.alert = True
            col.label(text=f"Baked for {baked};", icon="ERROR")
            col.label(text="re-bake to apply the avatar above", icon="BLANK1")
            col.operator("navcell.bake", text="Bake Again", icon="MOD_REMESH")
        changed = stale.stale_objects(context)
        if changed:
            col = box.column(align=True)
            col.label(text=f"Changed since the bake ({len(changed)}):", icon="ERROR")
            for name, why in changed[:MAX_STALE]:
                text, icon = WHY[why]
                col.label(text=f"{name}: {text}", icon=icon)
            if len(changed) > MAX_STALE:
                col.label(text=f"... and {len(changed) - MAX_STALE} more")
            row = col.row(align=True)
            row.operator("navcell.update", text="Update Changed", icon="FILE_REFRESH")
            row.operator("navcell.bake", text="Bake All Again")

    def _draw_check(self, context, layout):
        scene = context.scene
        settings = scene.navcell
        box = layout.box()
        box.label(text="Check", icon="VIEWZOOM")
        col = box.column(align=True)
        col.prop(settings, "check_headroom")
        col.prop(settings, "check_riser")
        box.operator("navcell.check", icon="PIVOT_CURSOR")
        report = findings.report_of(scene)
        if report is None:
            return
        box.prop(settings, "show_findings")
        box.label(text=f"Reachable: {square_metres(scene, report.reachable_area)}")
        found = report.findings()
        if not found:
            box.label(text="No findings", icon="CHECKMARK")
        col = box.column(align=True)
        for kind in report.KINDS:
            of_kind = [(index, region) for index, (k, region) in enumerate(found) if k == kind]
            for index, region in of_kind[:MAX_LISTED]:
                col.operator("navcell.frame_finding", icon=FINDING_ICONS[kind],
                             text=findings.finding_text(kind, region, metre(scene))).index = index
            if len(of_kind) > MAX_LISTED:
                col.label(text=f"... and {len(of_kind) - MAX_LISTED} more", icon="BLANK1")


class NAVCELL_PT_object(bpy.types.Panel):
    """Object properties: does the walking body pass through this object?"""

    bl_label = "NavCell Walk"
    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"
    bl_context = "object"
    bl_options = {"DEFAULT_CLOSED"}

    @classmethod
    def poll(cls, context):
        return context.object is not None and context.object.type == "MESH"

    def draw(self, context):
        layout = self.layout
        obj = context.object
        layout.use_property_split = True
        layout.prop(obj.navcell, "pass_through")
        if not obj.navcell.pass_through and passes_through(obj, context.scene.navcell):
            layout.label(text="A door: the scene's Pass Through Doors leaves it out",
                         icon="INFO")


classes = (NAVCELL_PT_main, NAVCELL_PT_object)
handlers = ((bpy.app.handlers.depsgraph_update_post, stale.note_changes),
            (bpy.app.handlers.load_post, stale.forget_changes),
            (bpy.app.handlers.undo_post, stale.forget_changes),
            (bpy.app.handlers.redo_post, stale.forget_changes),
            (bpy.app.handlers.load_post, storage.check_stored),
            (bpy.app.handlers.load_post, findings.forget),
            (bpy.app.handlers.load_post, apply_default_avatar),
            (bpy.app.handlers.depsgraph_update_post, follow_unit_scales))
