"""Run by test_addon.py inside the real GUI Blender: walk with real key presses (xdotool)
up a staircase to a landing (feet 1.8, eye 3.4) that runs to a wall, then along the
ground into the same wall; screenshot.

Environment: NAVCELL_ZIP, NAVCELL_OUT (a folder for result.txt and walk.png).
"""

import math
import os
import subprocess
import sys
import time

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gui_common as gui  # noqa: E402
from gui_common import OUT, eye, finish, keys, modal_running, report  # noqa: E402

bpy.context.preferences.view.show_splash = False
RISE, TREAD, SPEED = 0.18, 0.3, 1.4
samples = []
trail = []
state = {}


def start_walk(x, y, script):
    gui.look((x, y, 1.6), yaw=0.0)
    gui.pointer_to_viewport()
    with gui.override():
        bpy.ops.navcell.walk("INVOKE_DEFAULT")
    keys(script)


def setup():
    try:
        gui.install()
        scenes = gui.module("navcell.scenes")
        b = scenes.SceneBuilder().floor(-5, -5, 15, 5).stairs(0, -1, 2, 10, 0.18, 0.3)
        b.box(3, -1, 9, 1, 0, 1.8).wall(9, -5, 9, 5, 0, 3)
        mesh = b.mesh()
        data = bpy.data.meshes.new("course")
        data.from_pydata(mesh.vertices.tolist(), [], mesh.polygons)
        bpy.context.scene.collection.objects.link(bpy.data.objects.new("course", data))
        bpy.ops.navcell.bake()
        gui.view3d()[1].spaces.active.show_region_ui = True
        start_walk(-2, 0, "sleep 1; xdotool keydown w")
        bpy.app.timers.register(sample_stairs, first_interval=0.05)
    except Exception as exc:
        finish(f"ERROR {type(exc).__name__}: {exc}")
    return None


def stopped(trail):
    """W is held until the eye has not moved for the last 20 samples (at the wall): on a
    slow machine the walk takes longer, it does not end short."""
    return len(trail) > 40 and len(set(trail[-20:])) == 1


def sample_stairs():
    e = eye()
    samples.append((time.perf_counter(), e.z))
    trail.append((round(e.x, 2), round(e.y, 2), round(e.z, 2)))
    if len(samples) == 30:   # mid-climb
        subprocess.Popen(["gui-blender", "shot", os.path.join(OUT, "walk.png")])
    if stopped(trail) and not state.get("released"):
        state["released"] = True
        keys("xdotool keyup w; sleep 0.5; xdotool key Return")
    if modal_running("NAVCELL_OT_walk") or len(samples) < 20:
        return 0.05 if len(samples) < 3000 else finish("ERROR stair walk did not end")
    # the most the eye rose between two samples beyond what walking for that long climbs:
    # 0.18 a tread of 0.3, a tread more for where a step falls (a slow frame walks far)
    over = max(b - a - RISE * (1 + math.ceil(SPEED * (t1 - t0) / TREAD))
               for (t0, a), (t1, b) in zip(samples, samples[1:]))
    report(f"STAIRS eye {samples[-1][1]:.4f} over {over:.4f} x {eye().x:.4f} "
           f"seconds {samples[-1][0] - samples[0][0]:.1f}")
    report(f"TRAIL {trail[::10]}")
    trail.clear()
    state["released"] = False
    start_walk(6, 2.5, "sleep 1; xdotool keydown w")
    bpy.app.timers.register(sample_wall, first_interval=0.5)
    return None


def sample_wall():
    e = eye()
    trail.append((round(e.x, 3), round(e.y, 3)))
    if stopped(trail) and not state.get("released"):
        state["released"] = True
        keys("xdotool keyup w; sleep 0.5; xdotool key Return")
    if modal_running("NAVCELL_OT_walk"):
        return 0.1 if len(trail) < 3000 else finish("ERROR wall walk did not end")
    e = eye()
    report(f"WALL eye_x {e.x:.4f} eye_z {e.z:.4f} modal_left {modal_running('NAVCELL_OT_walk')}")
    return finish("DONE")


bpy.app.timers.register(setup, first_interval=1.0)
