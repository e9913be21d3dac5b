"""The README's pictures, taken in the real GUI Blender: ``./dev screenshots``.

Run inside Blender by gui-blender (environment: NAVCELL_ZIP, the built extension;
NAVCELL_OUT, the folder to write to): installs the extension, loads the demo building,
bakes it and runs the check from the 3D cursor at the entrance, draws the cells, then
writes panel.png (the sidebar's NavCell tab), overlay.png (the viewport with the cells
and the findings drawn on the floor) and map.png (the cells and the demo tour, per storey).
"""

import math
import os
import subprocess
import sys
import tempfile

import bpy
from mathutils import Euler, Vector

bpy.context.preferences.view.show_splash = False
bpy.context.preferences.system.use_region_overlap = False   # the sidebar on its own background
ZIP, OUT = os.environ["NAVCELL_ZIP"], os.environ["NAVCELL_OUT"]
MODULE = "bl_ext.user_default.navcell_walk"
SCREEN = os.path.join(tempfile.mkdtemp(prefix="navcell-shots-"), "screen.png")


def core(name):
    return __import__(f"{MODULE}.navcell.{name}", fromlist=["_"])


def view3d():
    window = bpy.context.window_manager.windows[0]
    area = next(a for a in window.screen.areas if a.type == "VIEW_3D")
    return window, area, {r.type: r for r in area.regions}


def fail(exc):
    print(f"SCREENSHOTS FAILED {type(exc).__name__}: {exc}", file=sys.stderr)
    bpy.ops.wm.quit_blender()


def setup():
    try:
        bpy.ops.extensions.package_install_files(filepath=ZIP, repo="user_default",
                                                 enable_on_install=True)
        mesh = core("scenes").demo_building()
        for obj in list(bpy.data.objects):
            bpy.data.objects.remove(obj)
        data = bpy.data.meshes.new("demo")
        data.from_pydata(mesh.vertices.tolist(), [], mesh.polygons)
        bpy.context.scene.collection.objects.link(bpy.data.objects.new("demo", data))
        scene = bpy.context.scene
        scene.cursor.location = (*core("scenes").DEMO_TOUR[0], 0.0)
        window, area, regions = view3d()
        space = area.spaces.active
        space.show_region_ui = True
        space.overlay.show_cursor = False
        space.show_region_toolbar = False
        space.show_gizmo_navigate = False
        with bpy.context.temp_override(window=window, area=area, region=regions["WINDOW"]):
            bpy.ops.navcell.bake()
            bpy.ops.navcell.check()
        scene.navcell.show_overlay = True
        view = space.region_3d
        view.view_perspective = "PERSP"
        view.view_rotation = Euler((math.radians(50), 0, math.radians(20))).to_quaternion()
        view.view_location = Vector((10.0, 5.5, 0.0))
        view.view_distance = 27.0
        bpy.app.timers.register(open_tab, first_interval=1.0)
    except Exception as exc:  # noqa: BLE001  (reported, then Blender quits)
        fail(exc)


def open_tab():
    """Click the sidebar's NavCell tab: the vertical tabs sit on its right edge."""
    window, _, regions = view3d()
    ui = regions["UI"]
    x, y = ui.x + ui.width - 8, window.height - (ui.y + ui.height - 120)
    subprocess.run(["gui-blender", "xdo", "mousemove", str(x), str(y), "click", "1"],
                   check=False, timeout=30)
    bpy.app.timers.register(shoot, first_interval=2.0)


def shoot():
    try:
        subprocess.run(["gui-blender", "shot", SCREEN], check=True, timeout=60)
        numpy = __import__("numpy")
        shot = bpy.data.images.load(SCREEN)
        w, h = shot.size
        pixels = numpy.empty(w * h * 4, dtype=numpy.float32)
        shot.pixels.foreach_get(pixels)
        # Blender's rows run bottom to top, as region coordinates do
        rgb = (pixels.reshape(h, w, 4)[:, :, :3] * 255 + 0.5).astype(numpy.uint8)
        window, area, regions = view3d()
        ui, main = regions["UI"], regions["WINDOW"]
        panel = rgb[ui.y:ui.y + ui.height, ui.x:ui.x + ui.width][::-1]
        # down to the last row the panel draws on (its background is the bottom row's colour)
        # down to the last row the panel draws on, left of the tabs (the bottom row's colour
        # is the region's background)
        body = panel[:, :-40].astype(int)
        drawn = numpy.flatnonzero((numpy.abs(body - body[-1, 0]) > 8).any(axis=(1, 2)))
        panel = panel[:drawn[-1] + 8]
        cx, cy = main.x + main.width // 2, main.y + main.height // 2
        overlay = rgb[cy - 240:cy + 240, cx - 390:cx + 390][::-1]
        picture = core("picture")
        picture.write_png(os.path.join(OUT, "panel.png"), panel)
        picture.write_png(os.path.join(OUT, "overlay.png"), overlay)
        scenes, cli = core("scenes"), core("cli")
        cells = __import__(f"{MODULE}.state.storage", fromlist=["_"]).structure(
            bpy.context.scene)
        path = cli.walk_tour(core("walker").Walker(cells), scenes.DEMO_TOUR, lambda _: None)
        image, _ = picture.render_storeys(cells, path=path, width=420)
        picture.write_png(os.path.join(OUT, "map.png"), image)
        print("SCREENSHOTS OK", OUT)
    except Exception as exc:  # noqa: BLE001
        fail(exc)
        return None
    bpy.ops.wm.quit_blender()
    return None


bpy.app.timers.register(setup, first_interval=1.0)
