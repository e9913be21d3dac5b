"""Run by test_addon.py inside the real GUI Blender: no bake is lost. Bake the demo building
from the UI, bake again for the child, Ctrl+Z and Ctrl+Shift+Z with real keys, save,
reopen, and walk with real keys on what was reopened (a child's eye, 1.0 m); then check
from the 3D cursor and frame a finding at eye height. Screenshots: panel.png, finding.png,
stale.png (the avatar changed since the bake, an object hidden).

Environment: NAVCELL_ZIP, NAVCELL_OUT (see gui_common).
"""

import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gui_common as gui  # noqa: E402

bpy.context.preferences.view.show_splash = False
state = {}


def bake_token():
    record = gui.module("state.storage").record(bpy.context.scene)
    return None if record is None else record["bake"]


def baked_avatar():
    return gui.module("state.storage").structure(bpy.context.scene).avatar


def setup():
    try:
        gui.install()
        scenes = gui.module("navcell.scenes")
        mesh = scenes.demo_building()
        # one object per part of the demo building, as a modeller would have it
        for oid in sorted(set(mesh.object_ids.tolist())):
            faces = [p for p, o in zip(mesh.polygons, mesh.object_ids.tolist()) if o == oid]
            used = sorted({v for p in faces for v in p})
            index = {v: i for i, v in enumerate(used)}
            data = bpy.data.meshes.new(f"part {oid}")
            data.from_pydata(mesh.vertices[used].tolist(), [],
                             [[index[v] for v in p] for p in faces])
            bpy.context.scene.collection.objects.link(bpy.data.objects.new(f"part {oid}", data))
        with gui.override():
            bpy.ops.view3d.view_all()
            bpy.ops.navcell.bake("INVOKE_DEFAULT")
    except Exception as exc:  # written for the test to read
        return gui.finish(f"ERROR {type(exc).__name__}: {exc}")
    return gui.wait(lambda: bake_token() is not None and not gui.modal_running("NAVCELL_OT_bake"),
                bake_child, "the first bake")


def bake_child():
    state["first"] = bake_token()
    gui.report(f"BAKE1 {baked_avatar().eye_height}")
    bpy.context.scene.navcell.preset = "CHILD"
    with gui.override():
        bpy.ops.navcell.bake("INVOKE_DEFAULT")
    return gui.wait(lambda: bake_token() != state["first"] and
                not gui.modal_running("NAVCELL_OT_bake"), undo, "the second bake")


def undo():
    state["second"] = bake_token()
    gui.report(f"BAKE2 {baked_avatar().eye_height}")
    gui.pointer_to_viewport()
    gui.keys("sleep 0.5; xdotool key ctrl+z")
    return gui.wait(lambda: bake_token() == state["first"], redo, "Ctrl+Z")


def redo():
    gui.report(f"UNDO {baked_avatar().eye_height}")
    gui.keys("sleep 0.5; xdotool key ctrl+shift+z")
    return gui.wait(lambda: bake_token() == state["second"], save, "Ctrl+Shift+Z")


def save():
    gui.report(f"REDO {baked_avatar().eye_height}")
    path = os.path.join(gui.OUT, "data.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    return gui.later(reopen, 1.0)


def reopen():
    bpy.ops.wm.open_mainfile(filepath=os.path.join(gui.OUT, "data.blend"))
    return gui.later(walk, 1.5)


def walk():
    storage = gui.module("state.storage")
    gui.report(f"REOPEN problem {storage.problem(bpy.context.scene)} eye "
               f"{baked_avatar().eye_height}")
    # outside the south door, facing it: the child walks in
    gui.look((2.6, -1.5, 1.0), yaw=1.5708)
    state["start"] = gui.eye().copy()
    gui.pointer_to_viewport()
    with gui.override():
        bpy.ops.navcell.walk("INVOKE_DEFAULT")
    gui.keys("sleep 0.5; xdotool keydown w; sleep 1.5; xdotool keyup w; sleep 0.3; "
             "xdotool key Return")
    return gui.wait(lambda: not gui.modal_running("NAVCELL_OT_walk"), check, "the walk",
                seconds=0.2)


def check():
    e = gui.eye()
    gui.report(f"WALK eye_z {e.z:.3f} moved {e.y - state['start'].y:.2f}")
    bpy.context.scene.cursor.location = (2.6, 1.0, 0.0)
    with gui.override():
        bpy.ops.navcell.check("INVOKE_DEFAULT")
    checks = gui.module("state.findings")
    return gui.wait(lambda: checks.report_of(bpy.context.scene) is not None and
                not gui.modal_running("NAVCELL_OT_check"), frame, "the check")


def frame():
    checks = gui.module("state.findings")
    findings = checks.report_of(bpy.context.scene).findings()
    gui.report(f"CHECK {len(findings)} findings")
    if findings:
        with gui.override():
            bpy.ops.navcell.frame_finding(index=0)
        gui.report(f"FRAMED eye_z {gui.eye().z:.3f} level {findings[0][1].level:.3f}")
    bpy.context.scene.navcell.show_overlay = True
    gui.open_tab()
    return gui.later(shoot, 2.0)


def shoot():
    gui.shot("finding.png")
    with gui.override():
        bpy.ops.view3d.view_axis(type="TOP")
        bpy.ops.view3d.view_all()
    return gui.later(shoot_panel, 1.5)


def shoot_panel():
    gui.shot("panel.png")
    # the panel's avatar apart from the baked one, and an object hidden since the bake
    bpy.context.scene.navcell.eye_height = 0.95
    bpy.data.objects["part 3"].hide_set(True)
    gui.redraw()
    return gui.later(shoot_stale, 1.5)


def shoot_stale():
    gui.shot("stale.png")
    stale = gui.module("state.stale")
    with gui.override():
        gui.report(f"STALE {stale.stale_objects(bpy.context)} preset "
                   f"{bpy.context.scene.navcell.preset}")
    return gui.finish("DONE")


bpy.app.timers.register(setup, first_interval=1.0)
