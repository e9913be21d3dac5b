"""Helpers of the scripts run inside the real GUI Blender (gui-blender): results written
to NAVCELL_OUT/result.txt, the 3D viewport, real keys and mouse, screenshots, waiting.

Environment: NAVCELL_ZIP (the extension), NAVCELL_OUT (a folder for results and shots).
"""

import os
import subprocess

import bpy
from mathutils import Vector

ZIP, OUT = os.environ["NAVCELL_ZIP"], os.environ["NAVCELL_OUT"]
MODULE = "bl_ext.user_default.navcell_walk"
_polls = {"count": 0}


def report(text):
    with open(os.path.join(OUT, "result.txt"), "a") as f:
        f.write(text + "\n")


def finish(text):
    report(text)
    bpy.ops.wm.quit_blender()
    return None


def later(step, seconds=0.5):
    """Run ``step`` in ``seconds`` (a timer that lives on when a file is opened)."""
    bpy.app.timers.register(step, first_interval=seconds, persistent=True)
    return None


def wait(condition, then, what, seconds=0.5, most=600):
    """Run ``then`` once ``condition()`` holds, polling every ``seconds``; after ``most``
    polls report that ``what`` did not happen, and quit."""
    def poll():
        if condition():
            _polls["count"] = 0
            return later(then, 0.5)
        _polls["count"] += 1
        if _polls["count"] < most:
            return seconds
        return finish(f"ERROR {what} did not happen")
    return later(poll, seconds)


def install():
    """Install and enable the extension, and empty the startup scene."""
    bpy.ops.extensions.package_install_files(filepath=ZIP, repo="user_default",
                                             enable_on_install=True)
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)


def module(name):
    """A module of the installed add-on, e.g. module('state.storage')."""
    return __import__(f"{MODULE}.{name}", fromlist=["_"])


def view3d():
    """(window, area, region) of the first 3D viewport."""
    window = bpy.context.window_manager.windows[0]
    area = next(a for a in window.screen.areas if a.type == "VIEW_3D")
    region = next(r for r in area.regions if r.type == "WINDOW")
    return window, area, region


def override():
    window, area, region = view3d()
    return bpy.context.temp_override(window=window, area=area, region=region)


def rv3d():
    return view3d()[1].spaces.active.region_3d


def eye():
    r = rv3d()
    return r.view_location + r.view_rotation @ Vector((0, 0, r.view_distance))


def look(at_eye, yaw):
    """Put the viewport's eye at ``at_eye`` looking level along ``yaw`` (radians from +x)."""
    walk = module("operators.walk")
    r = rv3d()
    r.view_perspective = "PERSP"
    r.view_rotation = walk.view_rotation(yaw, 0.0).to_quaternion()
    r.view_location = Vector(at_eye) - r.view_rotation @ Vector((0, 0, r.view_distance))


def pointer_to_viewport():
    """The mouse over the viewport's centre (Xvfb sends keys to the window under it)."""
    window, _, region = view3d()
    x = region.x + region.width // 2
    y = window.height - (region.y + region.height // 2)
    xdo("mousemove", str(x), str(y))


def xdo(*args):
    subprocess.run(["gui-blender", "xdo", *args], check=False, timeout=30)


def keys(script):
    """Real key presses from a background shell (does not block Blender)."""
    subprocess.Popen(["bash", "-c", script])


def shot(name):
    done = subprocess.run(["gui-blender", "shot", os.path.join(OUT, name)], timeout=60,
                          check=False)
    if done.returncode != 0:
        report(f"ERROR screenshot {name} failed")


def open_tab():
    """Show the sidebar and click its NavCell tab: the vertical tabs sit at its right edge,
    NavCell's 120 pixels down, below Blender's own."""
    window, area, _ = view3d()
    area.spaces.active.show_region_ui = True
    ui = next(r for r in area.regions if r.type == "UI")
    xdo("mousemove", str(ui.x + ui.width - 8), str(window.height - (ui.y + ui.height - 120)),
        "click", "1")


def modal_running(idname):
    window = bpy.context.window_manager.windows[0]
    return any(op.bl_idname == idname for op in window.modal_operators)


def modal(idname):
    window = bpy.context.window_manager.windows[0]
    return next((op for op in window.modal_operators if op.bl_idname == idname), None)


def redraw():
    for area in view3d()[0].screen.areas:
        area.tag_redraw()
