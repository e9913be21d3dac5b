"""The NavCell settings of a scene: the avatar (defaults equal navcell.Avatar()) and what
to bake. Lengths are in scene units; presets are in metres and follow the unit scale."""

import math

import bpy

from ..navcell.scene import PRESETS, Avatar

DEFAULT = Avatar()


def _apply_preset(settings, context):
    if settings.preset == "CUSTOM":
        return
    avatar = Avatar.preset(settings.preset.lower())
    metre = 1.0 / context.scene.unit_settings.scale_length
    settings.eye_height = avatar.eye_height * metre
    settings.clearance = avatar.clearance * metre
    settings.step_height = avatar.step_height * metre
    settings.max_slope = math.radians(avatar.max_slope)
    settings.use_max_drop = avatar.max_drop is not None
    if avatar.max_drop is not None:
        settings.max_drop = avatar.max_drop * metre
    settings.radius = avatar.radius * metre
    settings.leave_model = avatar.leave_model


PRESET_ITEMS = [(name.upper(), name.title(), f"The {name} preset") for name in PRESETS] + [
    ("CUSTOM", "Custom", "The fields below as set")]


class NavCellSettings(bpy.types.PropertyGroup):
    initialized: bpy.props.BoolProperty(options={"HIDDEN"})
    preset: bpy.props.EnumProperty(
        name="Avatar", description="Body to walk with: a preset fills in the fields below",
        items=PRESET_ITEMS, default="ADULT", update=_apply_preset)
    eye_height: bpy.props.FloatProperty(
        name="Eye Height", description="Eye above the feet", default=DEFAULT.eye_height,
        min=0.01, subtype="DISTANCE")
    clearance: bpy.props.FloatProperty(
        name="Clearance", description="Free height the body needs above the feet",
        default=DEFAULT.clearance, min=0.01, subtype="DISTANCE")
    step_height: bpy.props.FloatProperty(
        name="Step Height", description="Highest step up", default=DEFAULT.step_height,
        min=0.0, subtype="DISTANCE")
    max_slope: bpy.props.FloatProperty(
        name="Max Slope", description="Steepest walkable face",
        default=math.radians(DEFAULT.max_slope), min=math.radians(0.1),
        max=math.radians(89.9), subtype="ANGLE")
    use_max_drop: bpy.props.BoolProperty(
        name="Limit Drops", description="Stop at drops longer than Max Drop instead of "
        "falling", default=DEFAULT.max_drop is not None)
    max_drop: bpy.props.FloatProperty(
        name="Max Drop", description="Longest allowed fall", default=1.0, min=0.0,
        subtype="DISTANCE")
    radius: bpy.props.FloatProperty(
        name="Radius", description="Horizontal distance the body keeps from obstacles",
        default=DEFAULT.radius, min=0.0, subtype="DISTANCE")
    leave_model: bpy.props.BoolProperty(
        name="Leave Model", description="Walk off the model into empty space",
        default=DEFAULT.leave_model)
    source: bpy.props.EnumProperty(
        name="Bake", description="Which objects to bake",
        items=[("VISIBLE", "Visible", "All visible mesh objects of the view layer"),
               ("SELECTED", "Selected", "The selected mesh objects"),
               ("COLLECTION", "Collection", "The visible mesh objects of one collection")],
        default="VISIBLE")
    show_overlay: bpy.props.BoolProperty(
        name="Show Cells", description="Draw the cell structure on the ground, shaded by "
        "the number of faces over each cell", default=False)
    collection: bpy.props.PointerProperty(
        name="Collection", description="The collection to bake", type=bpy.types.Collection)
    check_headroom: bpy.props.FloatProperty(
        name="Headroom", description="Free height a check asks for (UK 2.0 m, US IRC "
        "2.03 m)", default=2.0, min=0.01, subtype="DISTANCE")
    check_riser: bpy.props.FloatProperty(
        name="Riser", description="Highest rise a check lets pass (codes: 0.196-0.22 m)",
        default=0.2, min=0.001, subtype="DISTANCE")
    show_findings: bpy.props.BoolProperty(
        name="Show Findings", description="Shade the last check's findings on the floor",
        default=True)

    def avatar(self):
        """The navcell.Avatar of these settings (ValueError names a bad field)."""
        return Avatar(eye_height=self.eye_height, clearance=self.clearance,
                      step_height=self.step_height, max_slope=math.degrees(self.max_slope),
                      max_drop=self.max_drop if self.use_max_drop else None,
                      radius=self.radius, leave_model=self.leave_model)


classes = (NavCellSettings,)
