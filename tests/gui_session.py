"""Run by test_gui.py inside the real GUI Blender: install the extension zip, load the demo
building, open the NavCell tab, bake through the UI (the threaded modal path), screenshot.

Environment: NAVCELL_ZIP, NAVCELL_OUT (a folder for result.txt and panel.png).
"""

import os
import sys

import bpy
from mathutils import Vector

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gui_common as gui  # noqa: E402
from gui_common import finish, report, view3d  # noqa: E402

bpy.context.preferences.view.show_splash = False
state = {}


def setup():
    try:
        gui.install()
        scenes = gui.module("navcell.scenes")
        mesh = scenes.demo_building()
        data = bpy.data.meshes.new("demo")
        data.from_pydata(mesh.vertices.tolist(), [], mesh.polygons)
        obj = bpy.data.objects.new("demo", data)
        bpy.context.scene.collection.objects.link(obj)
        window, area, region = view3d()
        area.spaces.active.show_region_ui = True
        with bpy.context.temp_override(window=window, area=area, region=region):
            bpy.ops.view3d.view_all()
            bpy.ops.navcell.bake("INVOKE_DEFAULT")
        report("invoked")
    except Exception as exc:  # written for the test to read
        report(f"ERROR {type(exc).__name__}: {exc}")
        bpy.ops.wm.quit_blender()
    return None


def after_bake():
    scene = bpy.context.scene
    if "_navcell_record" not in scene:
        state["waits"] = state.get("waits", 0) + 1
        return 0.5 if state["waits"] < 120 else finish("ERROR bake did not finish")
    window, area, region = view3d()
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.ed.undo()
        undone = "_navcell_record" not in bpy.context.scene
        bpy.ops.ed.redo()
    report(f"UNDO {undone and '_navcell_record' in bpy.context.scene}")
    scene = bpy.context.scene
    # the check from the 3D cursor, then framing its first finding from the panel's list
    scene.cursor.location = (1.0, 1.0, 0.0)
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.navcell.check()
        checks = gui.module("state.findings")
        findings = checks.report_of(scene).findings()
        framed = False
        if findings:
            bpy.ops.navcell.frame_finding(index=0)
            centre = findings[0][1].centroid
            framed = (area.spaces.active.region_3d.view_location - Vector(centre)).length < 1e-4
    report(f"CHECK {len(findings)} findings, framed {framed}")
    scene.navcell.show_overlay = True
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.view3d.view_axis(type="TOP")
        bpy.ops.view3d.view_all()
    for r in area.regions:
        r.tag_redraw()
    return finish_later()


def finish_later():
    bpy.app.timers.register(open_tab, first_interval=1.0)
    return None


def open_tab():
    gui.open_tab()
    bpy.app.timers.register(shoot, first_interval=1.5)
    return None


def shoot():
    gui.shot("panel.png")
    stats = gui.module("state.storage").structure(bpy.context.scene).stats()
    return finish(f"BAKED faces {stats['faces']} cells {stats['cells']}")


bpy.app.timers.register(setup, first_interval=1.0)
bpy.app.timers.register(after_bake, first_interval=3.0)
