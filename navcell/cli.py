"""``python -m navcell``: the command line.

Exit codes: 0 done, 2 bad input or usage (one line on stderr), 1 anything else.
"""

import argparse
import math
import sys
import time
from pathlib import Path

from .build import build
from .picture import render_map, write_png
from .scene import PRESETS, Avatar
from .scenes import DEMO_TOUR, demo_building
from .walker import Walker

FRAME_HZ = 60
WALK_SPEED = 1.4


class UsageError(Exception):
    """Bad input from the user: reported in one line, exit code 2."""


def main(argv=None):
    parser = _parser()
    args = parser.parse_args(argv)
    try:
        return args.run(args)
    except (UsageError, ValueError, FileNotFoundError, IsADirectoryError,
            PermissionError) as exc:
        print(f"navcell: error: {exc}", file=sys.stderr)
        return 2


def _parser():
    parser = argparse.ArgumentParser(prog="python -m navcell", description=__doc__.split(
        "\n")[0].strip("`: "))
    sub = parser.add_subparsers(dest="command", required=True)
    demo = sub.add_parser("demo", help="build the demo building, walk a tour, draw the map",
                          description="The main job: build the built-in demo building "
                          "(two storeys, a stair, doors, a bridge), walk a scripted tour "
                          "at 60 Hz and write a top-down map of the cells.")
    demo.add_argument("-o", "--out", default="out", help="folder for the map (default: out)")
    demo.add_argument("--preset", choices=sorted(PRESETS), default="adult",
                      help="avatar preset (default: adult)")
    demo.set_defaults(run=run_demo)
    return parser


def run_demo(args):
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out {out} exists and is not a folder")
    out.mkdir(parents=True, exist_ok=True)
    avatar = Avatar.preset(args.preset)
    scene = demo_building()
    cells = build(scene, avatar)
    print(f"NavCell demo: {scene.face_count} faces, avatar {args.preset} "
          f"(eye {avatar.eye_height} m, clearance {avatar.clearance} m, "
          f"step {avatar.step_height} m, radius {avatar.radius} m)")
    _print_stats(cells.stats())
    walker = Walker(cells)
    path = walk_tour(walker, DEMO_TOUR, report=print)
    image = render_map(cells, path=path)
    target = out / "demo-map.png"
    write_png(target, image)
    print(f"map of the cells and the tour: {target}")
    return 0


def walk_tour(walker, waypoints, report):
    """Walk frame by frame through waypoints; report each leg; return the path walked."""
    x, y = waypoints[0]
    first = walker.place(x, y)
    report(f"start at ({x:.2f}, {y:.2f}) on face {first.face}, feet at {first.z:.2f} m")
    path = [(x, y)]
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
            path.append((step.x, step.y))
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


def _print_stats(stats):
    width = max(len(k) for k in stats)
    for key, value in stats.items():
        shown = f"{value:.3f}" if isinstance(value, float) else f"{value}"
        print(f"  {key:<{width}}  {shown}")
