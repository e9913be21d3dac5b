"""python -m navcell: bake scenes into cell structures, inspect, walk, map and check them.

Exit codes: 0 done, 2 bad input or usage (one line on stderr), 1 anything else. Progress
goes to stderr on a terminal, or with --progress; stdout has the results only.
"""

import argparse
import json
import math
import re
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path

import numpy as np

from .blender import AXES, write_demo_files
from .build import build
from .check import MAX_SAMPLES, SPACING, check, report_maps, walkable_area
from .cluster import bake_on_cluster
from .fileformat import SUFFIXES, load, save
from .files import check_target, write_atomically
from .ifc import DOORS
from .inputs import READABLE, bake_cells, one_line
from .optional import MissingDependency
from .picture import map_size, render_storeys, write_png
from .scene import PRESETS, Avatar
from .scenes import DEMO_TOUR, demo_building
from .walker import Walker

FRAME_HZ = 60
WALK_SPEED = 1.4
FILE_SUFFIXES = (".npz", ".json", ".png")    # an -o ending so names a file, not a folder
POINT_OPTIONS = ("--from", "--to")
MAX_MAP_PIXELS = 1 << 25     # 32 M pixels: 100 MB of image, a few times that to draw it


class UsageError(Exception):
    """Bad input from the user: reported in one line, exit code 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise UsageError(f"{self.prog}: {message}")


def main(argv=None):
    try:
        args = _parser().parse_args(_points_glued(sys.argv[1:] if argv is None else argv))
        return args.run(args)
    except (UsageError, ValueError, FileNotFoundError, FileExistsError, IsADirectoryError,
            NotADirectoryError, PermissionError, MissingDependency) as exc:
        print(f"navcell: error: {one_line(exc)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("navcell: interrupted", file=sys.stderr)
        return 1
    except Exception as exc:  # the promise is one line, never a traceback
        print(f"navcell: failed: {type(exc).__name__}: {one_line(exc)}", file=sys.stderr)
        return 1


def _points_glued(argv):
    """``argv`` with each point option and a value of it that starts with a minus as one
    word (--from=-1.5,2,0): argparse takes that value, no plain number, for an option."""
    glued = []
    for arg in map(str, argv):
        if glued and glued[-1] in POINT_OPTIONS and re.match(r"-[\d.]", arg):
            glued[-1] += "=" + arg
        else:
            glued.append(arg)
    return glued


def _parser():
    parser = _Parser(prog="python -m navcell", description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    bake = sub.add_parser("bake", help="bake scene files into .navcell files",
                          description="Read each input with Blender's own importer "
                          "(default axes: a Y-up OBJ comes out Z-up as File > Import gives "
                          "it), or an IFC file with ifcopenshell, build its cell structure "
                          "and write it.")
    bake.add_argument("inputs", nargs="+", metavar="INPUT",
                      help=".blend, .obj, .gltf, .glb, .fbx, .ply, .stl or .ifc")
    bake.add_argument("-o", "--output", required=True,
                      help="a .navcell.npz/.navcell.json file, or a folder (one output per "
                      "input, named after it)")
    bake.add_argument("--collection", help="only the visible meshes of this collection")
    bake.add_argument("--objects", help="only these objects (comma-separated names)")
    for axis in ("up", "forward"):
        bake.add_argument(f"--{axis}-axis", choices=AXES, help=f"the {axis} axis of .obj, "
                          ".fbx, .ply and .stl inputs (default: the importer's own, as File > "
                          "Import: Y up, -Z forward for .obj and .fbx; Z up for .ply, .stl)")
    bake.add_argument("--jobs", type=int, help="processes for many inputs (with --scheduler "
                      "local: worker processes, default one per core)")
    bake.add_argument("--doors", choices=DOORS, default="pass",
                      help="IFC inputs: walk through doors (pass, the default: IfcDoor "
                      "products are left out) or keep them closed (block)")
    bake.add_argument("--scheduler", metavar="ADDRESS",
                      help="one task per input on a Dask cluster: its scheduler's address "
                      "(tcp://host:8786), or 'local' for a cluster of processes here")
    _progress_flag(bake)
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
    _progress_flag(check)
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


def _progress_flag(parser):
    parser.add_argument("--progress", action="store_true",
                        help="report progress on stderr (the default on a terminal)")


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
    if args.jobs is not None and args.jobs < 1:
        raise UsageError("--jobs must be at least 1")
    inputs = [Path(p) for p in args.inputs]
    for path in inputs:
        if not path.is_file():
            raise FileNotFoundError(f"{path}: no such file" if not path.exists() else
                                    f"{path}: not a file")
    outputs = _outputs(inputs, Path(args.output))
    for path in inputs:
        if path.suffix.lower() not in READABLE:
            raise UsageError(f"{path}: cannot read {path.suffix or 'files without an ending'}"
                             f"; supported: {', '.join(READABLE)}")
    outputs[0].parent.mkdir(parents=True, exist_ok=True)
    names = args.objects.split(",") if args.objects else None
    progress = _progress_style(args, parallel=(args.jobs or 1) > 1 and len(inputs) > 1)
    axes = (args.up_axis, args.forward_axis)
    tasks = [(str(i), str(o), avatar.to_dict(), args.collection, names, args.doors, axes,
              progress)
             for i, o in zip(inputs, outputs)]
    if args.scheduler is not None:
        return bake_on_cluster(tasks, args.scheduler, args.jobs)
    if args.jobs in (None, 1) or len(tasks) == 1:
        for task in tasks:
            print(bake_one(*task), flush=True)
    else:
        with ProcessPoolExecutor(args.jobs, mp_context=get_context("spawn")) as pool:
            for line in pool.map(bake_one, *zip(*tasks)):
                print(line, flush=True)
    return 0


def _outputs(inputs, output):
    if output.name.lower().endswith(FILE_SUFFIXES):     # a file, never a folder
        if not output.name.lower().endswith(tuple(SUFFIXES)):
            raise UsageError(f"-o {output}: a navcell file name ends in .navcell.npz or "
                             ".navcell.json")
        if len(inputs) > 1:
            raise UsageError(f"-o {output} names one file, but there are {len(inputs)} "
                             "inputs: give a folder")
        _check_output_file(output)
        return [output]
    if output.exists() and not output.is_dir():
        raise UsageError(f"-o {output} must end in .navcell.npz or .navcell.json, "
                         "or be a folder")
    targets = [output / (p.stem + ".navcell.npz") for p in inputs]
    if len(set(targets)) < len(targets):
        twice = next(t for t in targets if targets.count(t) > 1)
        raise UsageError(f"two inputs would both write {twice}: rename one")
    for target in targets:
        check_target(target)
    return targets


def _check_output_file(output):
    """Before any work: the folder of ``output`` exists, and ``output`` is not something
    a write would refuse to replace."""
    if not output.parent.is_dir():
        raise FileNotFoundError(f"{output.parent}: no such folder for -o")
    check_target(output)


def bake_one(source, target, avatar, collection=None, names=None, doors="pass",
             axes=(None, None), progress=None):
    """Bake one file (in this process); returns the line to report. ``progress``: None,
    or the style of ``_Progress`` to report with."""
    started = time.perf_counter()
    report = _Progress(f"baking {source}", progress) if progress else None
    cells = bake_cells(source, avatar, collection, names, doors, axes, report)
    save(cells, target)
    stats = cells.stats()
    ignored = cells.scene.face_count - len(np.unique(cells.pieces.face))
    note = f", {ignored} without area on the grid ignored" if ignored else ""
    return (f"{source} -> {target}: {stats['faces']} faces{note}, {stats['cells']} cells, "
            f"{time.perf_counter() - started:.1f} s")


class _Progress:
    """A progress callback for build and check, reporting on stderr: 'terminal' rewrites
    one line in place, 'lines' prints a line every tenth of the way."""

    def __init__(self, label, style):
        self.label, self.style, self.shown = label, style, -1

    def note(self, text):
        print(f"{self.label}: {text}", file=sys.stderr, flush=True)

    def __call__(self, fraction):
        percent = int(100 * min(max(fraction, 0.0), 1.0))
        step = 1 if self.style == "terminal" else 10
        if percent // step > self.shown // step:
            self.shown = percent
            end = "\r" if self.style == "terminal" else "\n"
            print(f"{self.label}: {percent:3d}%", end=end, file=sys.stderr, flush=True)

    def done(self):
        self(1.0)
        if self.style == "terminal":
            print(file=sys.stderr, flush=True)


def _progress_style(args, parallel=False):
    """None (no progress), 'terminal' or 'lines' (several processes, or not a terminal)."""
    terminal = sys.stderr.isatty()
    if not (args.progress or terminal):
        return None
    return "terminal" if terminal and not parallel else "lines"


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
    target = Path(args.output)
    if target.suffix.lower() != ".png":
        raise UsageError(f"-o {target}: the map is a PNG: name it .png")
    if args.width < 16:
        raise UsageError("--width must be at least 16 pixels")
    _check_output_file(target)
    cells = load(args.file)
    width, height = map_size(cells, args.width)
    if width * height > MAX_MAP_PIXELS:
        most = int(args.width * math.sqrt(MAX_MAP_PIXELS / (width * height)))
        raise UsageError(f"--width {args.width} would draw {width} x {height} pixels, more "
                         f"than {MAX_MAP_PIXELS} (the most); use --width {most} or less")
    image, bands = render_storeys(cells, width=args.width)
    write_png(target, image)
    print(f"{target}: {len(bands)} storey panel(s), {image.shape[1]} x {image.shape[0]} px")
    return 0


# ----- check ---------------------------------------------------------------------------------
def run_check(args):
    if len(args.start) != 3:
        raise UsageError("--from takes X,Y,Z (a point on or just above the floor)")
    for flag in ("headroom", "riser", "spacing"):
        value = getattr(args, flag)
        if not (math.isfinite(value) and value > 0):
            raise UsageError(f"--{flag} must be a positive number, got {value}")
    out = Path(args.output)
    if out.name.lower().endswith(FILE_SUFFIXES):
        raise UsageError(f"-o {out}: check writes a JSON report and maps: give a folder")
    if out.exists() and not out.is_dir():
        raise UsageError(f"-o {out} exists and is not a folder")
    cells = load(args.file)
    _check_search_size(cells, args.spacing)
    stem = Path(args.file).name.split(".")[0]
    out.mkdir(parents=True, exist_ok=True)
    check_target(out / f"{stem}.check.json")
    avatar = Avatar.preset(args.preset) if args.preset else cells.avatar
    style = _progress_style(args)
    report = _Progress(f"checking {args.file}", style) if style else None
    found = check(cells, args.start, avatar, headroom=args.headroom, riser=args.riser,
                  spacing=args.spacing, progress=report)
    if report:
        report.done()
    write_check(found, cells, out, stem)
    return 0


def _check_search_size(cells, spacing):
    """Refuse, before searching, a spacing that would sample more floor than a search
    may (the walkable faces' area bounds what it could reach)."""
    samples = walkable_area(cells) / spacing ** 2
    if samples > MAX_SAMPLES:
        least = math.sqrt(walkable_area(cells) / MAX_SAMPLES)
        raise UsageError(f"--spacing {spacing} would search up to {samples:.3g} floor "
                         f"samples, more than {MAX_SAMPLES}; use --spacing {least:.3g} or "
                         "more")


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
