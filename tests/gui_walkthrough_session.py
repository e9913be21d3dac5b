"""Run by test_walkthrough_addon.py inside the real GUI Blender: the demo building baked, a
curve through its south door and up the stair; the NavCell tab's Walkthrough sub-panel
(screenshot), the walkthrough run from it, the camera's last frame seen through the camera
(screenshot); then a modal walk with real keys: R records, W walks, V saves a viewpoint,
Return confirms; the viewpoint listed in the panel (screenshot) and jumped back to.

Environment: NAVCELL_ZIP, NAVCELL_OUT (a folder for result.txt and the screenshots).
"""

import importlib
import os
import subprocess

import bpy
from mathutils import Matrix, Vector

bpy.context.preferences.view.show_splash = False
ZIP, OUT = os.environ["NAVCELL_ZIP"], os.environ["NAVCELL_OUT"]
MODULE = "bl_ext.user_default.navcell_walk"
PATH = [(2.6, -1.5, 0.0), (2.6, 1.0, 0.0), (7.0, 3.0, 0.0), (7.0, 5.5, 0.0), (9.0, 5.5, 0.0),
        (9.5, 0.8, 0.0), (17.5, 0.8, 0.0), (18.5, 1.0, 0.0)]
state = {"ticks": 0}


def report(text):
    with open(os.path.join(OUT, "result.txt"), "a") as f:
        f.write(text + "\n")


def view3d():
    window = bpy.context.window_manager.windows[0]
    area = next(a for a in window.screen.areas if a.type == "VIEW_3D")
    region = next(r for r in area.regions if r.type == "WINDOW")
    return window, area, region


def shot(name):
    done = subprocess.run(["gui-blender", "shot", os.path.join(OUT, name)], timeout=60,
                          check=False)
    report(f"SHOT {name} {done.returncode}")


def xdo(script):
    """xdotool commands ('mousemove 10 20; click 1; ...') from a process of their own, so
    that Blender handles each event as it comes (a blocking call would queue them all)."""
    commands = "; ".join(f"gui-blender xdo {c.strip()}" if not c.strip().startswith("sleep")
                         else c.strip() for c in script.split(";"))
    subprocess.Popen(["bash", "-c", commands])


def click(x, y):
    """A real click: the pointer moves there in steps (Blender has to see it arrive and
    highlight what is under it), then the button goes down and up."""
    return (f"mousemove {x - 12} {y - 12}; sleep 0.3; mousemove {x - 4} {y - 4}; sleep 0.3; "
            f"mousemove {x} {y}; sleep 0.3; mousedown 1; sleep 0.15; mouseup 1; sleep 0.5")


def scroll_sidebar(notches):
    """Scroll the sidebar down (its sub-panels are below the main panel)."""
    window, area, _ = view3d()
    ui = next(r for r in area.regions if r.type == "UI")
    x, y = ui.x + ui.width // 2, window.height - (ui.y + ui.height // 2)
    return f"mousemove {x} {y}; sleep 0.3; " + "; ".join(["click 5; sleep 0.1"] * notches)


def later(function, seconds=1.0):
    def run():
        try:
            return function()
        except Exception as exc:  # written for the test to read
            return finish(f"ERROR {function.__name__}: {type(exc).__name__}: {exc}")
    bpy.app.timers.register(run, first_interval=seconds)


def setup():
    bpy.ops.extensions.package_install_files(filepath=ZIP, repo="user_default",
                                             enable_on_install=True)
    scenes = importlib.import_module(MODULE + ".navcell.scenes")
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    mesh = scenes.demo_building()
    data = bpy.data.meshes.new("demo")
    data.from_pydata(mesh.vertices.tolist(), [], mesh.polygons)
    bpy.context.scene.collection.objects.link(bpy.data.objects.new("demo", data))
    bpy.ops.navcell.bake()
    curve = bpy.data.curves.new("Path", "CURVE")
    curve.dimensions = "3D"
    spline = curve.splines.new("POLY")
    spline.points.add(len(PATH) - 1)
    for point, (x, y, z) in zip(spline.points, PATH):
        point.co = (x, y, z, 1.0)
    path = bpy.data.objects.new("Path", curve)
    bpy.context.scene.collection.objects.link(path)
    camera = bpy.data.objects.new("Cam", bpy.data.cameras.new("Cam"))
    bpy.context.scene.collection.objects.link(camera)
    bpy.context.scene.camera = camera
    bpy.context.view_layer.objects.active = path
    path.select_set(True)
    window, area, region = view3d()
    area.spaces.active.show_region_ui = True
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.view3d.view_all()
    bpy.ops.ed.undo_push(message="NavCell test scene")
    later(open_tab)


def open_tab():
    """Click the sidebar's NavCell tab (the vertical tabs at its right edge, NavCell last)."""
    window, area, region = view3d()
    ui = next(r for r in area.regions if r.type == "UI")
    xdo(click(ui.x + ui.width - 8, window.height - (ui.y + ui.height - 175)) + "; " +
        scroll_sidebar(10))
    later(panel_shot, 6.0)


def panel_shot():
    shot("walkthrough-panel.png")
    window, area, region = view3d()
    ui = next(r for r in area.regions if r.type == "UI")
    with bpy.context.temp_override(window=window, area=area, region=ui):
        bpy.ops.navcell.walkthrough("EXEC_DEFAULT")     # what the button runs
    scene = bpy.context.scene
    camera = scene.camera
    keys_module = importlib.import_module(MODULE + ".operators.camera_keys")
    location = [fc for fc in keys_module._fcurves(camera) if fc.data_path == "location"]
    frames = len(location[0].keyframe_points) if location else 0
    scene.frame_set(scene.frame_end)
    eye = camera.matrix_world.translation
    report(f"WALKTHROUGH frames {frames} range {scene.frame_start}-{scene.frame_end} "
           f"end {eye.x:.3f} {eye.y:.3f} {eye.z:.3f}")
    scene.frame_set(scene.frame_start + 280)     # in the hall, the stair ahead
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.view3d.view_camera()
    later(camera_shot, 1.0)


def camera_shot():
    shot("walkthrough-camera.png")
    window, area, region = view3d()
    rv3d = area.spaces.active.region_3d
    rv3d.view_perspective = "PERSP"
    bpy.context.scene.frame_set(bpy.context.scene.frame_start)
    rotation = Matrix(((1, 0, 0), (0, 0, 1), (0, -1, 0)))   # looking along +y, up +z
    rv3d.view_rotation = rotation.to_quaternion()
    rv3d.view_location = Vector((2.6, -1.5, 1.6)) - rotation @ Vector((0, 0,
                                                                        rv3d.view_distance))
    cx = region.x + region.width // 2
    cy = window.height - (region.y + region.height // 2)
    subprocess.run(["gui-blender", "xdo", "mousemove", str(cx), str(cy)], timeout=30)
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.navcell.walk("INVOKE_DEFAULT")
    subprocess.Popen(["bash", "-c", "sleep 1; gui-blender xdo key r keydown w; sleep 2.5; "
                      "gui-blender xdo keyup w; sleep 0.3; gui-blender xdo key v; sleep 0.5; "
                      "gui-blender xdo key Return"])
    later(after_walk, 0.5)


def modal_running():
    window = bpy.context.window_manager.windows[0]
    return any(op.bl_idname == "NAVCELL_OT_walk" for op in window.modal_operators)


def viewpoints(scene):
    return importlib.import_module(MODULE + ".state.viewpoints").viewpoints(scene)


def after_walk():
    state["ticks"] += 1
    if modal_running() or state["ticks"] < 4:
        return 0.25 if state["ticks"] < 240 else finish("ERROR the walk did not end")
    scene = bpy.context.scene
    keys_module = importlib.import_module(MODULE + ".operators.camera_keys")
    location = [fc for fc in keys_module._fcurves(scene.camera) if fc.data_path == "location"]
    frames = len(location[0].keyframe_points) if location else 0
    saved = viewpoints(scene)
    report(f"RECORDED frames {frames} range {scene.frame_start}-{scene.frame_end}")
    report("VIEWPOINTS " + " ".join(f"{o.name.replace(' ', '_')}:{o.location.z:.3f}"
                                    for o in saved))
    window, area, region = view3d()
    for r in area.regions:
        r.tag_redraw()
    xdo(scroll_sidebar(10))
    later(list_shot, 4.0)
    return None


def list_shot():
    shot("walkthrough-viewpoints.png")
    window, area, region = view3d()
    saved = viewpoints(bpy.context.scene)
    rv3d = area.spaces.active.region_3d
    rv3d.view_location = Vector((15, 9, 6))
    ui = next(r for r in area.regions if r.type == "UI")
    with bpy.context.temp_override(window=window, area=area, region=ui):
        bpy.ops.navcell.go_to_viewpoint(name=saved[0].name)
    eye = rv3d.view_location + rv3d.view_rotation @ Vector((0, 0, rv3d.view_distance))
    report(f"JUMPED {(eye - saved[0].location).length:.6f}")
    later(lambda: finish("DONE"), 0.5)


def finish(text):
    report(text)
    bpy.ops.wm.quit_blender()
    return None


later(setup)
