"""Stand-ins for what background bpy lacks, to drive modal and view operators through
invoke(), modal() and execute(): a clock, a RegionView3D, a context, events, and an
operator's methods on a plain object (no event loop, no window, no bare operator)."""

import math
from types import SimpleNamespace

import bpy  # noqa: I001  (bpy before mathutils)
from mathutils import Matrix, Vector


class Clock:
    """Replaces an operator module's ``time``: advanced by hand."""

    now = 100.0

    def perf_counter(self):
        return self.now


clock = Clock()


class RegionView:
    """Stand-in for RegionView3D looking level along ``yaw``: the eye is view_location +
    rotation @ (0, 0, distance)."""

    def __init__(self, eye, yaw, perspective="PERSP"):
        forward = Vector((math.cos(yaw), math.sin(yaw), 0.0))
        right = Vector((math.sin(yaw), -math.cos(yaw), 0.0))
        self.view_perspective = perspective
        self.view_distance = 5.0
        self.view_rotation = Matrix((right, Vector((0, 0, 1)), -forward)).transposed() \
            .to_quaternion()
        self.view_location = Vector(eye) - self.view_rotation @ Vector((0, 0, 5.0))

    @property
    def view_matrix(self):
        raise AssertionError("view_matrix is stale until a redraw: do not read it")

    def eye(self):
        return self.view_location + self.view_rotation @ Vector((0, 0, self.view_distance))


def context_for(rv3d):
    """A context for a viewport showing ``rv3d``; ``calls`` records header, status,
    cursor and progress changes."""
    calls = SimpleNamespace(header=[], status=[], cursor=[], progress=[])
    noop = lambda *a, **k: None  # noqa: E731
    return SimpleNamespace(
        scene=bpy.context.scene, view_layer=bpy.context.view_layer,
        evaluated_depsgraph_get=bpy.context.evaluated_depsgraph_get,
        preferences=bpy.context.preferences, region_data=rv3d,
        region=SimpleNamespace(x=0, y=0, width=800, height=600),
        space_data=SimpleNamespace(lens=50.0, region_3d=rv3d),
        window_manager=SimpleNamespace(event_timer_add=lambda *a, **k: "timer",
                                       event_timer_remove=noop, modal_handler_add=noop,
                                       progress_begin=noop, progress_end=noop,
                                       progress_update=calls.progress.append, windows=[]),
        window=SimpleNamespace(cursor_modal_set=calls.cursor.append, cursor_warp=noop,
                               cursor_modal_restore=lambda: calls.cursor.append("restore")),
        workspace=SimpleNamespace(status_text_set=calls.status.append),
        area=SimpleNamespace(header_text_set=calls.header.append, tag_redraw=noop,
                             type="VIEW_3D"), calls=calls)


def driven(operator, **properties):
    """An operator's own methods and settings (its mixins' too) and the given property
    values on a plain object (bpy will not make a bare instance); what it reports is kept
    in ``reports``."""
    methods = {}
    for klass in reversed(operator.__mro__[:operator.__mro__.index(bpy.types.Operator)]):
        methods.update({name: value for name, value in vars(klass).items()
                        if not name.startswith("__")})
    methods["report"] = lambda self, kinds, text: self.reports.append((kinds, text))
    op = type(f"Driven{operator.__name__}", (), methods)()
    op.reports = []
    op.__dict__.update(properties)
    return op


def event(kind, value="PRESS", x=400, y=300):
    return SimpleNamespace(type=kind, value=value, mouse_x=x, mouse_y=y)


def hold(op, ctx, key, seconds):
    """Hold ``key`` for ``seconds`` of 60 Hz timer ticks of ``clock``."""
    assert op.modal(ctx, event(key)) == {"RUNNING_MODAL"}
    for _ in range(int(seconds * 60)):
        clock.now += 1 / 60
        assert op.modal(ctx, event("TIMER", "NOTHING")) == {"RUNNING_MODAL"}
    op.modal(ctx, event(key, "RELEASE"))
