"""The NavCell settings of a scene (the avatar, what to bake, what to draw) and of an
object (does the body pass through it). Avatar defaults equal navcell.Avatar(); lengths
are in scene units; presets are in metres and follow the unit scale."""

import math

import bpy

from ..navcell.scene import PRESETS, Avatar
from ..state import stale
from ..state.storeys import storey_items

DEFAULT = Avatar()
LENGTH_DIGITS = 4   # digits Blender's unit display shows (its trailing zeros dropped): a
                    # clearance of 1.755 or a riser of 0.196 shows as typed
LENGTHS = ("eye_height", "clearance", "step_height", "max_drop", "radius", "crouch_clearance")
CHECK_LIMITS = {"check_headroom": 2.0, "check_riser": 0.2}     # metres
PRESET_ITEMS = [(name.upper(), name.title(), f"The {name} preset", i)
                for i, name in enumerate(PRESETS)]
CUSTOM = ("CUSTOM", "Custom", "Numbers of no preset: the fields below as set", len(PRESETS))


def metre(scene):
    """Scene units per metre."""
    return 1.0 / scene.unit_settings.scale_length


def square_metres(scene, area):
    """An area in scene units, as square metres to one decimal."""
    return f"{area / metre(scene) ** 2:.1f} m²"


def scaled(avatar, units):
    """The avatar's numbers with every length times ``units`` (metres to scene units)."""
    values = avatar.to_dict()
    for name in LENGTHS:
        if values[name] is not None:
            values[name] *= units
    return values


def preset_of(values, scene):
    """The preset key ('ADULT', ...) whose numbers ``values`` (Avatar fields, scene units)
    are, or 'CUSTOM'."""
    for key, *_ in PRESET_ITEMS:
        preset = scaled(Avatar.preset(key.lower()), metre(scene))
        if all(_same(values[name], preset[name]) for name in preset):
            return key
    return CUSTOM[0]


def _same(a, b):
    if a is None or b is None or isinstance(a, bool):
        return a == b
    return abs(a - b) <= 1e-5 * max(1.0, abs(b))     # the fields are float32


def _typed(value):
    return float(f"{value:.6g}")


def _get_preset(settings):
    key = preset_of(settings.values(), settings.id_data)
    return next(item[3] for item in [*PRESET_ITEMS, CUSTOM] if item[0] == key)


def _set_preset(settings, number):
    """Choosing a preset fills in its numbers; choosing Custom keeps the fields as set."""
    key = next(item[0] for item in [*PRESET_ITEMS, CUSTOM] if item[3] == number)
    if key == CUSTOM[0]:
        return
    settings.set_values(scaled(Avatar.preset(key.lower()), metre(settings.id_data)))


def _membership_changed(owner, context):
    """What a bake would take changed: the panel looks at its objects again."""
    stale.membership_changed()


_storey_items = {}   # scene pointer -> the enum items last given (Blender needs them kept)


def _storeys(settings, context):
    items = [("STANDING", "Where You Stand", "The storey of the walker's feet, or of the 3D "
              "cursor when not walking", 0)] + storey_items(settings.id_data)
    _storey_items[settings.id_data.as_pointer()] = items
    return items


def follow_unit_scale(scene):
    """Keep the length fields' metres when the scene's unit scale changes (a unit is a
    centimetre now: a 1.6 m eye is 160 units, not 1.6): they were set for ``lengths_for``.
    0 is not known (a file from before it was kept): the fields are taken as they are,
    but the check's limits still at their numbers in metres, which no scene in other
    units means (a headroom of 2 cm), are put in its units."""
    settings, now = scene.navcell, scene.unit_settings.scale_length
    was = settings.lengths_for
    if was > 0 and abs(was - now) > 1e-9 * now:
        for name in (*LENGTHS, *CHECK_LIMITS):
            setattr(settings, name, getattr(settings, name) * was / now)
    elif was == 0 and abs(now - 1.0) > 1e-9 and \
            all(_same(getattr(settings, name), m) for name, m in CHECK_LIMITS.items()):
        start_check_limits(scene)
    if was != now:
        settings.lengths_for = now


def start_check_limits(scene):
    """The check's limits at their defaults, in the scene's units."""
    for name, metres in CHECK_LIMITS.items():
        setattr(scene.navcell, name, metres * metre(scene))


class NavCellSettings(bpy.types.PropertyGroup):
    initialized: bpy.props.BoolProperty(options={"HIDDEN"})
    # the unit scale the length fields were set for (see follow_unit_scale)
    lengths_for: bpy.props.FloatProperty(options={"HIDDEN"})
    preset: bpy.props.EnumProperty(
        name="Avatar", description="Body to walk with: a preset fills in the fields below; "
        "numbers of no preset show Custom", items=[*PRESET_ITEMS, CUSTOM],
        get=_get_preset, set=_set_preset)
    eye_height: bpy.props.FloatProperty(
        name="Eye Height", description="Eye above the feet", default=DEFAULT.eye_height,
        min=0.01, subtype="DISTANCE", precision=LENGTH_DIGITS)
    clearance: bpy.props.FloatProperty(
        name="Clearance", description="Free height the body needs above the feet",
        default=DEFAULT.clearance, min=0.01, subtype="DISTANCE", precision=LENGTH_DIGITS)
    step_height: bpy.props.FloatProperty(
        name="Step Height", description="Highest step up", default=DEFAULT.step_height,
        min=0.0, subtype="DISTANCE", precision=LENGTH_DIGITS)
    max_slope: bpy.props.FloatProperty(
        name="Max Slope", description="Steepest walkable face",
        default=math.radians(DEFAULT.max_slope), min=math.radians(0.1),
        max=math.radians(89.9), subtype="ANGLE")
    use_max_drop: bpy.props.BoolProperty(
        name="Limit Drops", description="Stop at drops longer than Max Drop instead of "
        "falling", default=DEFAULT.max_drop is not None)
    max_drop: bpy.props.FloatProperty(
        name="Max Drop", description="Longest allowed fall", default=1.0, min=0.0,
        subtype="DISTANCE", precision=LENGTH_DIGITS)
    radius: bpy.props.FloatProperty(
        name="Radius", description="Horizontal distance the body keeps from obstacles",
        default=DEFAULT.radius, min=0.0, subtype="DISTANCE", precision=LENGTH_DIGITS)
    use_crouch: bpy.props.BoolProperty(
        name="Crouch", description="Crouch under what is lower than Clearance, down to "
        "Crouch Clearance (the eye lowers by the shortfall)",
        default=DEFAULT.crouch_clearance is not None)
    crouch_clearance: bpy.props.FloatProperty(
        name="Crouch Clearance", description="Lowest free height the body crouches under",
        default=1.2, min=0.01, subtype="DISTANCE", precision=LENGTH_DIGITS)
    leave_model: bpy.props.BoolProperty(
        name="Leave Model", description="Walk off the model into empty space",
        default=DEFAULT.leave_model)
    source: bpy.props.EnumProperty(
        name="Bake", description="Which objects to bake",
        items=[("VISIBLE", "Visible", "All visible mesh objects of the view layer"),
               ("SELECTED", "Selected", "The selected mesh objects"),
               ("COLLECTION", "Collection", "The visible mesh objects of one collection")],
        default="VISIBLE")
    collection: bpy.props.PointerProperty(
        name="Collection", description="The collection to bake", type=bpy.types.Collection)
    pass_through_doors: bpy.props.BoolProperty(
        name="Pass Through Doors", description="Leave doors out of the bake, as if open: "
        "objects named with the IFC class IfcDoor (as Bonsai names them), with a Door "
        "custom property, or in a collection named Doors", default=True,
        update=_membership_changed)
    show_overlay: bpy.props.BoolProperty(
        name="Show Cells", description="Draw the cells of one storey on its floor, shaded "
        "by the number of faces over each cell", default=False)
    overlay_storey: bpy.props.EnumProperty(
        name="Storey", description="Which storey's cells to draw", items=_storeys)
    check_headroom: bpy.props.FloatProperty(
        name="Headroom", description="Free height a check asks for (UK 2.0 m, US IRC "
        "2.03 m)", default=2.0, min=0.01, subtype="DISTANCE", precision=LENGTH_DIGITS)
    check_riser: bpy.props.FloatProperty(
        name="Riser", description="Highest rise a check lets pass (codes: 0.196-0.22 m)",
        default=0.2, min=0.001, subtype="DISTANCE", precision=LENGTH_DIGITS)
    show_findings: bpy.props.BoolProperty(
        name="Show Findings", description="Shade the last check's findings on the floor",
        default=True)

    def values(self):
        """The avatar's fields as set, in scene units, as typed: to the six digits a float
        property keeps (1.2, not float32's 1.2000000476837158)."""
        return {"eye_height": _typed(self.eye_height), "clearance": _typed(self.clearance),
                "step_height": _typed(self.step_height),
                "max_slope": _typed(math.degrees(self.max_slope)),
                "max_drop": _typed(self.max_drop) if self.use_max_drop else None,
                "radius": _typed(self.radius), "leave_model": self.leave_model,
                "crouch_clearance": _typed(self.crouch_clearance) if self.use_crouch else None}

    def set_values(self, values):
        """Set the avatar's fields from ``values`` (Avatar fields, scene units)."""
        self.eye_height = values["eye_height"]
        self.clearance = values["clearance"]
        self.step_height = values["step_height"]
        self.max_slope = math.radians(values["max_slope"])
        drop, crouch = values.get("max_drop"), values.get("crouch_clearance")
        self.use_max_drop = drop is not None
        if drop is not None:
            self.max_drop = drop
        self.radius = values["radius"]
        self.use_crouch = crouch is not None
        if crouch is not None:
            self.crouch_clearance = crouch
        self.leave_model = values["leave_model"]

    def avatar(self):
        """The navcell.Avatar of these settings (ValueError names a bad field)."""
        return Avatar(**self.values())


class NavCellObjectSettings(bpy.types.PropertyGroup):
    pass_through: bpy.props.BoolProperty(
        name="Pass Through", description="The body walks through this object (glass, "
        "curtains, vegetation, an open door): NavCell bakes leave it out", default=False,
        update=_membership_changed)


classes = (NavCellSettings, NavCellObjectSettings)
