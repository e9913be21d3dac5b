"""python -m navcell: bake scenes into cell structures, inspect, walk, map and check them.

Exit codes: 0 done, 2 bad input or usage (one line on stderr), 1 anything else.
"""

import argparse
import json
import math
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path

from .build import build
from .check import SPACING, check, report_maps
from .fileformat import load, save
from .files import write_atomically
from .picture import render_storeys, write_png
from .scene import PRESETS, Avatar
from .scenes import DEMO_TOUR, demo_building
from .walker import Walker

FRAME_HZ = 60
WALK_SPEED = 1.4
OUTPUT_SUFFIXES = (".navcell.npz", ".navcell.json")


class UsageError(Exception):
    """Bad input from the user: reported in one line, exit code 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise UsageError(f"{self.prog}: {message}")


def main(argv=None):
    try:
        args = _parser().parse_args(argv)
        return args.run(args)
    except (UsageError, ValueError, FileNotFoundError, IsADirectoryError,
            NotADirectoryError, PermissionError) as exc:
        print(f"navcell: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("navcell: interrupted", file=sys.stderr)
        return 1
    except Exception as exc:  # the promise is one line, never a traceback
        print(f"navcell: failed: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 1


def _parser():
    parser = _Parser(prog="python -m navcell", description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    bake = sub.add_parser("bake", help="bake scene files into .navcell files",
                          description="Read each input with Blender's own importer "
                          "(default axes: a Y-up OBJ comes out Z-up as File > Import gives "
                          "it), build its cell structure and write it.")
    bake.add_argument("inputs", nargs="+", metavar="INPUT",
                      help=".blend, .obj, .gltf, .glb, .fbx, .ply or .stl")
    bake.add_argument("-o", "--output", required=True,
                      help="a .navcell.npz/.navcell.json file, or a folder (one output per "
                      "input, named after it)")
    bake.add_argument("--collection", help="only the visible meshes of this collection")
    bake.add_argument("--objects", help="only these objects (comma-separated names)")
    bake.add_argument("--jobs", type=int, default=1, help="processes for many inputs")
    _avatar_flags(bake)
    bake.set_defaults(run=run_bake)

    info = sub.add_parser("info", help="print a .navcell file's statistics")
    info.add_argument("file")
    info.set_defaults(run=run_info)

    walk = sub.add_parser("walk", help="walk a .navcell file through waypoints",
                          description="Place the avatar at --from, then move straight to each "
                          "--to in turn, printing every step.")
    walk.add_argument("file")
    walk.add_argument("--from", dest="start", required=True, type=_point, metavar="X,Y[,Z]")
    walk.add_argument("--to", dest="waypoints", required=True, action="append", type=_point,
                      metavar="X,Y")
    walk.add_argument("--slide", action="store_true", help="slide along what stops a move")
    walk.set_defaults(run=run_walk)

    map_ = sub.add_parser("map", help="draw a .navcell file's cells as a PNG",
                          description="A top-down picture like Figure 5(b) of the paper: cells "
                          "shaded by the number of faces over them, one panel per storey.")
    map_.add_argument("file")
    map_.add_argument("-o", "--output", required=True, help="the .png to write")
    map_.add_argument("--width", type=int, default=900, help="pixels per panel")
    map_.set_defaults(run=run_map)

    check = sub.add_parser("check", help="what an avatar can reach, and what is in its way",
                           description="Search the floor reachable from --from by the walking "
                           "rules and report unreachable floor, headroom under --headroom, "
                           "rises over --riser and (for the wheelchair) ramps over 1:12; "
                           "writes the report as JSON and a PNG map per storey.")
    check.add_argument("file")
    check.add_argument("--from", dest="start", required=True, type=_point, metavar="X,Y,Z")
    check.add_argument("--preset", choices=sorted(PRESETS), default=None,
                       help="the avatar (default: the one the file was built for)")
    check.add_argument("--headroom", type=float, default=2.0, help="free height (2.0)")
    check.add_argument("--riser", type=float, default=0.2, help="highest rise (0.2)")
    check.add_argument("--spacing", type=float, default=SPACING,
                       help=f"grid spacing of the search ({SPACING})")
    check.add_argument("-o", "--output", default=".", help="folder for the JSON and PNGs")
    check.set_defaults(run=run_check)

    demo = sub.add_parser("demo", help="the main job: bake, export and tour a demo building",
                          description="Build the built-in demo building (two storeys, a "
                          "stair, doors, a bridge), export it, walk a scripted tour at 60 Hz "
                          "on the exported file, and write a map of the cells.")
    demo.add_argument("-o", "--output", default="out", help="folder for the results")
    demo.add_argument("--preset", choices=sorted(PRESETS), default="adult",
                      help="avatar preset (default: adult)")
    demo.set_defaults(run=run_demo)
    return parser


def _avatar_flags(parser):
    parser.add_argument("--preset", choices=sorted(PRESETS), default="adult")
    for flag in ("eye-height", "clearance", "step-height", "max-slope", "max-drop", "radius"):
        parser.add_argument(f"--{flag}", type=float, help="overrides the preset")


def _avatar(args):
    avatar = Avatar.preset(args.preset)
    changes = {name: getattr(args, name) for name in ("eye_height", "clearance",
                                                     "step_height", "max_slope", "max_drop",
                                                     "radius")
               if getattr(args, name) is not None}
    return avatar.replaced(**changes)


def _point(text):
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not X,Y or X,Y,Z") from None
    if len(values) not in (2, 3) or not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"{text!r} is not X,Y or X,Y,Z")
    return values


# ----- bake ---------------------------------------------------------------------------------
def run_bake(args):
    avatar = _avatar(args)
    inputs = [Path(p) for p in args.inputs]
    for path in inputs:
        if not path.is_file():
            raise FileNotFoundError(f"{path}: no such file")
    outputs = _outputs(inputs, Path(args.output))
    if args.jobs < 1:
        raise UsageError("--jobs must be at least 1")
    names = args.objects.split(",") if args.objects else None
    tasks = [(str(i), str(o), avatar.to_dict(), args.collection, names)
             for i, o in zip(inputs, outputs)]
    if args.jobs == 1 or len(tasks) == 1:
        for task in tasks:
            print(bake_one(*task), flush=True)
    else:
        with ProcessPoolExecutor(args.jobs, mp_context=get_context("spawn")) as pool:
            for line in pool.map(bake_one, *zip(*tasks)):
                print(line, flush=True)
    return 0


def _outputs(inputs, output):
    named = output.name.lower().endswith(OUTPUT_SUFFIXES)
    if named:
        if len(inputs) > 1:
            raise UsageError(f"-o {output} names one file, but there are {len(inputs)} "
                             "inputs: give a folder")
        if not output.parent.is_dir():
            raise FileNotFoundError(f"{output.parent}: no such folder for -o")
        return [output]
    if output.exists() and not output.is_dir():
        raise UsageError(f"-o {output} must end in .navcell.npz or .navcell.json, "
                         "or be a folder")
    targets = [output / (p.stem + ".navcell.npz") for p in inputs]
    if len(set(targets)) < len(targets):
        twice = next(t for t in targets if targets.count(t) > 1)
        raise UsageError(f"two inputs would both write {twice}: rename one")
    output.mkdir(parents=True, exist_ok=True)
    return targets


def bake_one(source, target, avatar, collection=None, names=None):
    """Bake one file (in this process); returns the line to report."""
    import bpy

    from .blender import mesh_objects, open_scene, scene_mesh

    started = time.perf_counter()
    open_scene(source)
    view_layer = bpy.context.view_layer
    objects = mesh_objects(view_layer, collection=collection, names=names)
    if not objects:
        raise ValueError(f"{source}: no visible mesh objects to bake")
    scene = scene_mesh(bpy.context.evaluated_depsgraph_get(), objects)
    print(f"baking {source}: {scene.face_count} faces from {len(objects)} objects",
          file=sys.stderr, flush=True)
    cells = build(scene, Avatar(**avatar))
    save(cells, target)
    stats = cells.stats()
    return (f"{source} -> {target}: {stats['faces']} faces, {stats['cells']} cells, "
            f"{time.perf_counter() - started:.1f} s")


# ----- info, walk, map ----------------------------------------------------------------------
def run_info(args):
    cells = load(args.file)
    print(f"{args.file}")
    _print_table(cells.stats())
    print("avatar:", ", ".join(f"{k} {v}" for k, v in cells.avatar.to_dict().items()))
    return 0


def run_walk(args):
    cells = load(args.file)
    walker = Walker(cells)
    step = walker.place(*args.start)
    print("place", _step_text(step))
    for x, y, *rest in args.waypoints:
        if rest:
            raise UsageError(f"--to takes X,Y, got {x},{y},{rest[0]}")
        print(f"to ({x}, {y})", _step_text(walker.move(x, y, slide=args.slide)))
    return 0


def _step_text(step):
    text = (f"x {step.x:.4f} y {step.y:.4f} z {step.z:.4f} face {step.face} "
            f"{step.event} crossed {step.cells_crossed}")
    return text + (f" blocked_by {step.blocked_by}" if step.blocked_by is not None else "")


def run_map(args):
    cells = load(args.file)
    target = Path(args.output)
    if not target.parent.is_dir():
        raise FileNotFoundError(f"{target.parent}: no such folder for -o")
    if args.width < 16:
        raise UsageError("--width must be at least 16 pixels")
    image, bands = render_storeys(cells, width=args.width)
    write_png(target, image)
    print(f"{target}: {len(bands)} storey panel(s), {image.shape[1]} x {image.shape[0]} px")
    return 0


# ----- check ---------------------------------------------------------------------------------
def run_check(args):
    if len(args.start) != 3:
        raise UsageError("--from takes X,Y,Z (a point on or just above the floor)")
    out = Path(args.output)
    if out.exists() and not out.is_dir():
        raise UsageError(f"-o {out} exists and is not a folder")
    cells = load(args.file)
    out.mkdir(parents=True, exist_ok=True)
    avatar = Avatar.preset(args.preset) if args.preset else cells.avatar
    report = check(cells, args.start, avatar, headroom=args.headroom, riser=args.riser,
                   spacing=args.spacing)
    write_check(report, cells, out, Path(args.file).name.split(".")[0])
    return 0


def write_check(report, cells, out, stem):
    """Print a check's report; write it as <stem>.check.json and a map per storey."""
    for line in report.lines():
        print(line)
    json_path = out / f"{stem}.check.json"
    write_atomically(json_path, json.dumps(report.to_dict(), indent=1).encode())
    maps = report_maps(report, cells)
    for k, image in enumerate(maps, 1):
        write_png(out / f"{stem}.check-storey{k}.png", image)
    print(f"wrote {json_path} and {len(maps)} storey map(s)")


# ----- the demo -----------------------------------------------------------------------------
def run_demo(args):
    out = Path(args.output)
    if out.exists() and not out.is_dir():
        raise UsageError(f"-o {out} exists and is not a folder")
    out.mkdir(parents=True, exist_ok=True)
    avatar = Avatar.preset(args.preset)
    scene = demo_building()
    print(f"NavCell demo: {scene.face_count} faces, avatar {args.preset} "
          f"(eye {avatar.eye_height} m, clearance {avatar.clearance} m, "
          f"step {avatar.step_height} m, radius {avatar.radius} m)")
    cells = build(scene, avatar)
    _print_table(cells.stats())
    exported = out / "demo.navcell.npz"
    save(cells, exported)
    loaded = load(exported)
    print(f"exported to {exported} and loaded back; the tour walks on the loaded file:")
    path = walk_tour(Walker(loaded), DEMO_TOUR, report=print)
    same = walk_tour(Walker(cells), DEMO_TOUR, report=lambda line: None)
    print("the structure before export walks the same tour:", "yes" if same == path else "NO")
    image, bands = render_storeys(loaded, path=path)
    target = out / "demo-map.png"
    write_png(target, image)
    levels = ", ".join(f"from {lo:.1f} m" if math.isfinite(lo) else "ground" for lo, _ in bands)
    print(f"map of the cells and the tour ({len(bands)} storeys: {levels}): {target}")
    start = (*DEMO_TOUR[0], 0.0)
    print(f"architect's check from the tour's start, for the {args.preset} avatar:")
    write_check(check(loaded, start, avatar), loaded, out, "demo")
    try:
        from .blender import write_demo_files

        blend, glb = write_demo_files(scene, avatar, args.preset, DEMO_TOUR[0], out)
        print(f"the demo building baked, with a camera at the start: {blend}; as glTF: {glb}")
    except ImportError:
        print("no demo.blend or demo.glb: Blender's bpy module is not installed")
    return 0 if same == path else 1


def walk_tour(walker, waypoints, report):
    """Walk frame by frame through waypoints; report each leg; return the (x, y, z) path."""
    x, y = waypoints[0]
    first = walker.place(x, y)
    report(f"start at ({x:.2f}, {y:.2f}) on face {first.face}, feet at {first.z:.2f} m")
    path = [(first.x, first.y, first.z)]
    frames = crossings = 0
    started = time.perf_counter()
    for leg, (gx, gy) in enumerate(waypoints[1:], 1):
        events = {}
        blocker = None
        for _ in range(100000):
            x, y, _ = walker.position
            dist = math.hypot(gx - x, gy - y)
            if dist < 1e-6:
                break
            stride = min(WALK_SPEED / FRAME_HZ, dist)
            step = walker.move(x + (gx - x) / dist * stride, y + (gy - y) / dist * stride)
            frames += 1
            crossings += step.cells_crossed
            events[step.event] = events.get(step.event, 0) + 1
            path.append((step.x, step.y, step.z))
            if step.event == "blocked":
                blocker = step.blocked_by
                if math.hypot(step.x - x, step.y - y) < 1e-6:
                    break
        x, y, z = walker.position
        seen = ", ".join(f"{k} {v}" for k, v in sorted(events.items()) if k != "moved")
        stop = "" if blocker is None else f", stopped by face {blocker}"
        report(f"leg {leg:2d} to ({gx:5.2f}, {gy:5.2f}): at ({x:5.2f}, {y:5.2f}) feet "
               f"{z:4.2f} m{stop}{' (' + seen + ')' if seen else ''}")
    seconds = time.perf_counter() - started
    report(f"{frames} frames ({frames / FRAME_HZ:.1f} s walked), {crossings} cell crossings, "
           f"{seconds / max(frames, 1) * 1e6:.1f} us per frame on average")
    return path


def _print_table(stats):
    width = max(len(k) for k in stats)
    for key, value in stats.items():
        shown = f"{value:.3f}" if isinstance(value, float) else f"{value}"
        print(f"  {key:<{width}}  {shown}")
