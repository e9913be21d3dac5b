"""Add-on preferences: the avatar new scenes start with, walking speed, mouse sensitivity."""

import bpy

from ..navcell import stored
from .settings import PRESET_ITEMS, follow_unit_scale, start_check_limits


class NavCellPreferences(bpy.types.AddonPreferences):
    bl_idname = __package__.rsplit(".", 1)[0]

    default_preset: bpy.props.EnumProperty(
        name="Default Avatar", description="The avatar a scene starts with",
        items=PRESET_ITEMS, default="ADULT")
    walk_speed: bpy.props.FloatProperty(
        name="Walk Speed", description="Walking speed in metres per second (Shift doubles "
        "it, Alt halves it)", default=1.4, min=0.05, max=50.0, unit="VELOCITY")
    mouse_sensitivity: bpy.props.FloatProperty(
        name="Mouse Sensitivity", description="Turn per pixel of mouse motion",
        default=0.002, min=0.0001, max=0.05, subtype="ANGLE", precision=4)
    ease_eye: bpy.props.BoolProperty(
        name="Ease Eye Height", description="Glide the eye over steps and falls instead of "
        "jumping", default=True)

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        for name in ("default_preset", "walk_speed", "mouse_sensitivity", "ease_eye"):
            layout.prop(self, name)


@bpy.app.handlers.persistent
def apply_default_avatar(*_):
    """Give every scene that has not had NavCell settings yet an avatar (the one its bake
    was made for, as in a file ``navcell demo`` writes, else the preferred) and the
    check's limits, in its units (on loading a file, and once on enabling the add-on);
    the others' lengths follow their unit scale at once (a file from before it was kept:
    a check may come before any change)."""
    addon = bpy.context.preferences.addons.get(NavCellPreferences.bl_idname)
    preset = addon.preferences.default_preset if addon is not None else "ADULT"
    for scene in bpy.data.scenes:
        settings = scene.navcell
        if settings.initialized:
            follow_unit_scale(scene)
            continue
        settings.initialized = True
        settings.lengths_for = scene.unit_settings.scale_length
        start_check_limits(scene)
        try:
            baked = stored.record(scene)
        except ValueError:
            baked = None
        if baked is not None:
            settings.set_values(baked["avatar"])
        else:
            settings.preset = preset


@bpy.app.handlers.persistent
def follow_unit_scales(*_):
    """On a change: every scene's lengths keep their metres when its unit scale changes."""
    for scene in bpy.data.scenes:
        if scene.navcell.initialized:
            follow_unit_scale(scene)


classes = (NavCellPreferences,)
