"""Run by test_addon.py inside the real GUI Blender, on the IFC duplex imported as OBJ (as
an architect would): bake with doors passing and walk through an inner door with
real keys; turn Pass Through Doors off, Update Changed, and walk again: stopped at the
door, the header naming it; then a Check of the house cancelled with a real Esc.
Screenshots: door_open.png, door_closed.png, check_esc.png.

Environment: NAVCELL_ZIP, NAVCELL_OUT (see gui_common), NAVCELL_HOUSE (the OBJ).
"""

import math
import os
import sys
import time

import bpy
from mathutils import Vector

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gui_common as gui  # noqa: E402

bpy.context.preferences.view.show_splash = False
state = {}
THROUGH = 0.5       # metres past the door's plane that count as through it
BACK = 1.5          # metres before the door the walks start (1 in small rooms)
AHEAD = 0.8         # metres past the door a straight walk must get to


def setup():
    try:
        gui.install()
        bpy.ops.wm.obj_import(filepath=os.environ["NAVCELL_HOUSE"], forward_axis="Y",
                              up_axis="Z")
        for obj in bpy.context.selected_objects:   # the import selects all: outlines
            obj.select_set(False)
        meshes = [o for o in bpy.data.objects if o.type == "MESH"]
        gui.report(f"IMPORTED {len(meshes)} objects {sum(len(o.data.polygons) for o in meshes)}"
                   " faces")
        with gui.override():
            bpy.ops.view3d.view_all()
            bpy.ops.navcell.bake("INVOKE_DEFAULT")
    except Exception as exc:  # written for the test to read
        return gui.finish(f"ERROR {type(exc).__name__}: {exc}")
    storage = gui.module("state.storage")
    return gui.wait(lambda: storage.record(bpy.context.scene) is not None and
                not gui.modal_running("NAVCELL_OT_bake"), pick_door, "the bake")


def indoors(cells, x, y, floor):
    """A ceiling over the floor at (x, y): inside the house, not out on the ground."""
    return any(2.0 < z - floor < 4.0 for _, z in cells.surfaces_at(x, y))


def pick_door():
    """An inner door, with floor and ceiling on both sides, that a body walks straight
    through (doors passing): its name, a start BACK metres before it, the way through."""
    blender = gui.module("navcell.blender")
    cells = gui.module("state.storage").structure(bpy.context.scene)
    walker = gui.module("navcell.walker").Walker(cells)
    doors = sorted((o for o in bpy.data.objects if blender.is_door(o)), key=lambda o: o.name)
    for obj in doors:
        corners = [obj.matrix_world @ Vector(c) for c in obj.bound_box]
        low, high = (Vector([f(c[i] for c in corners) for i in range(3)]) for f in (min, max))
        centre, size = (low + high) / 2, high - low
        through = Vector((1, 0, 0)) if size.x < size.y else Vector((0, 1, 0))
        for sign, back in ((1, BACK), (-1, BACK), (1, 1.0), (-1, 1.0)):
            start = centre - back * sign * through
            target = centre + AHEAD * sign * through
            placed = walker.place(start.x, start.y, low.z + 0.3)
            if placed.face < 0 or not indoors(cells, start.x, start.y, placed.z):
                continue
            step = walker.move(target.x, target.y, slide=False)
            if step.event != "blocked" and math.hypot(step.x - target.x, step.y - target.y) \
                    < 1e-3 and indoors(cells, step.x, step.y, step.z):
                state.update(door=obj.name, start=(start.x, start.y, placed.z),
                             through=sign * through, centre=centre)
                gui.report(f"DOOR {obj.name}")
                return walk_open()
    return gui.finish("ERROR no door to walk through")


def past_door():
    """How far the eye is past the door's plane, along the way through."""
    return (gui.eye() - state["centre"]).dot(state["through"])


def start_walk(then, shot_name):
    x, y, z = state["start"]
    d = state["through"]
    gui.look((x, y, z + 1.6), math.atan2(d.y, d.x))
    gui.pointer_to_viewport()
    with gui.override():
        bpy.ops.navcell.walk("INVOKE_DEFAULT")
    gui.keys("sleep 0.5; xdotool keydown w")
    state["trail"] = []
    state["released"] = False

    def sample():
        state["trail"].append((time.perf_counter(), past_door()))
        trail = state["trail"]
        settled = len(trail) > 20 and abs(trail[-1][1] - trail[-15][1]) < 1e-4
        if not state["released"] and (trail[-1][1] > THROUGH or settled or len(trail) > 400):
            state["released"] = ("through" if trail[-1][1] > THROUGH else
                                 "settled" if settled else "timeout")
            op = gui.modal("NAVCELL_OT_walk")
            header = op.controller.status() if hasattr(op, "controller") else "unavailable"
            gui.report(f"HEADER {header}")
            gui.shot(shot_name)
            gui.keys("xdotool keyup w; sleep 0.3; xdotool key Return")
        if gui.modal_running("NAVCELL_OT_walk"):
            return 0.1
        return then()
    return gui.later(sample, 0.1)


def walk_open():
    return start_walk(close_doors, "door_open.png")


def close_doors():
    gui.report(f"OPEN past {past_door():.3f} released {state['released']}")
    scene = bpy.context.scene
    scene.navcell.pass_through_doors = False
    stale = gui.module("state.stale")
    with gui.override():
        changed = stale.stale_objects(bpy.context)
        gui.report(f"STALE {len(changed)} {sorted({why for _, why in changed})}")
        bpy.ops.navcell.update()
    return start_walk(check, "door_closed.png")


def check():
    gui.report(f"CLOSED past {past_door():.3f} released {state['released']}")
    x, y, z = state["start"]
    bpy.context.scene.cursor.location = (x, y, z)
    slow_checks()
    with gui.override():
        bpy.ops.navcell.check("INVOKE_DEFAULT")
    state["checking"] = gui.modal_running("NAVCELL_OT_check")
    gui.pointer_to_viewport()
    gui.keys("sleep 3; xdotool key Escape")
    return gui.wait(lambda: not gui.modal_running("NAVCELL_OT_check"), cancelled, "Esc")


def slow_checks():
    """The check of the house takes a second or two: each of its progress calls waits a
    second more, so that Esc, three seconds on, lands in a check still running however
    fast the machine is (the check stands for one of a bigger model)."""
    operator = gui.module("operators.check")
    real = operator.check

    def check(*args, progress, **options):
        def slower(fraction):
            time.sleep(1.0)
            progress(fraction)
        return real(*args, progress=slower, **options)

    operator.check = check


def cancelled():
    checks = gui.module("state.findings")
    gui.report(f"CHECKESC running {state['checking']} report {checks.report_of(bpy.context.scene)}")
    gui.shot("check_esc.png")
    return gui.finish("DONE")


bpy.app.timers.register(setup, first_interval=1.0)
