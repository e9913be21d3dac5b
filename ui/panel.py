"""The NavCell tab of the 3D viewport's sidebar: avatar, bake, stats, stale objects."""

import bpy

from ..navcell.blender import fingerprint
from ..operators import check as checks
from ..operators import storage
from .prefs import apply_default_avatar

MAX_LISTED = 12     # findings listed in the panel (all are in the report and the overlay)
_changed = set()     # names of objects the depsgraph reported changed since last checked
_stale = {}          # scene pointer -> set of baked object names that no longer match


@bpy.app.handlers.persistent
def note_changes(scene, depsgraph):
    for update in depsgraph.updates:
        if isinstance(update.id, bpy.types.Object) and (update.is_updated_geometry
                                                        or update.is_updated_transform):
            _changed.add(update.id.original.name)


@bpy.app.handlers.persistent
def forget_changes(*_):
    _changed.clear()
    _stale.clear()


def stale_objects(context):
    """Baked objects changed, or gone, since the bake (checked only when reported)."""
    scene = context.scene
    record = storage.record(scene)
    if record is None:
        return []
    baked = record["objects"]
    key = scene.as_pointer()
    if key not in _stale:
        _stale[key] = set()
        _changed.update(baked)
    if _changed:
        depsgraph = context.evaluated_depsgraph_get()
        for name in list(_changed & set(baked)):
            obj = scene.objects.get(name)
            if obj is None or fingerprint(obj, depsgraph) != baked[name]:
                _stale[key].add(name)
            else:
                _stale[key].discard(name)
        _changed.clear()
    return sorted(n for n in _stale[key] if n in baked)


def bake_finished(scene):
    """A new bake matches the scene: nothing is stale."""
    _stale[scene.as_pointer()] = set()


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
        row = col.row(heading="Limit Drops")
        row.prop(settings, "use_max_drop", text="")
        sub = row.row()
        sub.active = settings.use_max_drop
        sub.prop(settings, "max_drop", text="")
        col.prop(settings, "leave_model")
        layout.separator()
        col = layout.column()
        col.prop(settings, "source")
        if settings.source == "COLLECTION":
            col.prop(settings, "collection")
        layout.operator("navcell.walk", icon="MOD_DYNAMICPAINT")
        row = layout.row(align=True)
        row.operator("navcell.bake", icon="MOD_REMESH")
        row.operator("navcell.clear", text="", icon="TRASH")
        layout.operator("navcell.export", icon="EXPORT")
        layout.prop(settings, "show_overlay")
        self._draw_bake(context, layout)
        self._draw_check(context, layout)

    def _draw_check(self, context, layout):
        settings = context.scene.navcell
        box = layout.box()
        box.label(text="Check", icon="VIEWZOOM")
        col = box.column(align=True)
        col.prop(settings, "check_headroom")
        col.prop(settings, "check_riser")
        box.operator("navcell.check", icon="PIVOT_CURSOR")
        report = checks.report_of(context.scene)
        if report is None:
            return
        box.prop(settings, "show_findings")
        box.label(text=f"Reachable: {report.reachable_area:.1f} square units")
        findings = report.findings()
        if not findings:
            box.label(text="No findings", icon="CHECKMARK")
        col = box.column(align=True)
        for index, (kind, region) in enumerate(findings[:MAX_LISTED]):
            text = f"{checks.LABELS[kind]}: {region.area:.1f} at level {region.level:.2f}"
            col.operator("navcell.frame_finding", text=text,
                         icon="ERROR").index = index
        if len(findings) > MAX_LISTED:
            col.label(text=f"... and {len(findings) - MAX_LISTED} more")

    def _draw_bake(self, context, layout):
        try:
            record = storage.record(context.scene)
        except ValueError as exc:
            layout.label(text=str(exc), icon="ERROR")
            return
        box = layout.box()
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
        stale = stale_objects(context)
        if stale:
            col = box.column(align=True)
            col.label(text=f"Changed since the bake ({len(stale)}):", icon="ERROR")
            for name in stale[:8]:
                col.label(text=name, icon="OBJECT_DATA")
            if len(stale) > 8:
                col.label(text=f"... and {len(stale) - 8} more")
            row = col.row(align=True)
            row.operator("navcell.update", text="Update Changed", icon="FILE_REFRESH")
            row.operator("navcell.bake", text="Bake All Again")


classes = (NAVCELL_PT_main,)
handlers = ((bpy.app.handlers.depsgraph_update_post, note_changes),
            (bpy.app.handlers.load_post, forget_changes),
            (bpy.app.handlers.load_post, checks.forget),
            (bpy.app.handlers.load_post, apply_default_avatar))
