"""python -m navcell: each subcommand, each input format, bad paths and bad flags."""

import json
import math
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from walking import frames

import navcell
from navcell.cli import main
from navcell.objfile import read_obj
from navcell.scenes import demo_building

ROOT = Path(__file__).resolve().parent.parent
FORMATS = [".obj", ".gltf", ".glb", ".fbx", ".ply", ".stl", ".blend"]

def stair_quads():
    """A floor, three steps climbing along +x and a wall at x = 4 across y in [-3, 0]."""
    quads = [[(-2, -4, 0), (6, -4, 0), (6, 2, 0), (-2, 2, 0)]]
    for i, h in enumerate((0.2, 0.4, 0.6)):
        x0 = 0.3 * i
        quads.append([(x0, -1, h), (x0 + 0.3, -1, h), (x0 + 0.3, 0, h), (x0, 0, h)])
        quads.append([(x0, -1, 0), (x0, 0, 0), (x0, 0, h), (x0, -1, h)])
    quads.append([(4, -3, 0), (4, 0, 0), (4, 0, 2.5), (4, -3, 2.5)])
    return quads


def y_up_stair_obj(y_up=True):
    """The stair as a Y-up OBJ: OBJ's (x, y, z) is Blender's (x, -z, y), so each point
    (X, Y, Z) is written as (X, Z, -Y); or as a Z-up one, as IFC converters write."""
    quads = stair_quads()
    lines = [f"v {x} {z} {-y}" if y_up else f"v {x} {y} {z}" for quad in quads
             for x, y, z in quad]
    lines += [f"f {4 * i + 1} {4 * i + 2} {4 * i + 3} {4 * i + 4}" for i in range(len(quads))]
    return "\n".join(lines) + "\n"


def run_cli(*args, env_extra=None):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    env.update(env_extra or {})
    return subprocess.run([sys.executable, "-m", "navcell", *map(str, args)], cwd=ROOT,
                          capture_output=True, text=True, env=env, timeout=600)


@pytest.fixture(scope="module")
def stair_obj(tmp_path_factory):
    path = tmp_path_factory.mktemp("obj") / "stair.obj"
    path.write_text(y_up_stair_obj())
    return path


@pytest.fixture(scope="module")
def inputs(tmp_path_factory, stair_obj):
    """The stair OBJ written again through each of Blender's exporters."""
    folder = tmp_path_factory.mktemp("inputs")
    script = f"""
import bpy
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.wm.obj_import(filepath={str(stair_obj)!r})
folder = {str(folder)!r}
bpy.ops.wm.obj_export(filepath=folder + '/stair.obj')
bpy.ops.export_scene.gltf(filepath=folder + '/stair.gltf', export_format='GLTF_SEPARATE')
bpy.ops.export_scene.gltf(filepath=folder + '/stair.glb', export_format='GLB')
bpy.ops.export_scene.fbx(filepath=folder + '/stair.fbx')
bpy.ops.wm.ply_export(filepath=folder + '/stair.ply')
bpy.ops.wm.stl_export(filepath=folder + '/stair.stl')
bpy.ops.wm.save_as_mainfile(filepath=folder + '/stair.blend')
"""
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    return folder


def climbs_and_stops(cells):
    """Where a walk up the stair ends, and where a walk into the wall ends."""
    up = navcell.Walker(cells)
    up.place(-1, -0.5)
    frames(up, (0.75, -0.5))
    across = navcell.Walker(cells)
    across.place(2, -1.5)
    frames(across, (6, -1.5), slide=False)
    return up.position, across.position


@pytest.mark.bpy
@pytest.mark.parametrize("suffix", FORMATS)
def test_bake_each_format(inputs, tmp_path, suffix):
    out = tmp_path / "stair.navcell.npz"
    done = run_cli("bake", inputs / f"stair{suffix}", "-o", out, "--radius", "0.2")
    assert done.returncode == 0, done.stderr
    assert "faces" in done.stdout and out.exists()
    cells = navcell.load(out)
    assert cells.avatar.radius == 0.2
    top, end = climbs_and_stops(cells)
    assert top[2] == pytest.approx(0.6, abs=1e-4)        # up the three steps
    # stopped a radius short of the wall at x = 4
    assert end[0] == pytest.approx(4 - 0.2, abs=3e-3) and end[2] == pytest.approx(0, abs=1e-5)


@pytest.mark.bpy
def test_bake_y_up_obj_is_what_blender_imports(stair_obj, tmp_path):
    out = tmp_path / "stair.navcell.json"
    done = run_cli("bake", stair_obj, "-o", out, "--radius", "0")
    assert done.returncode == 0, done.stderr
    baked = navcell.load(out)
    direct = navcell.build(read_obj(stair_obj), navcell.Avatar(radius=0))
    for x, y in ((0.15, -0.5), (0.75, -0.5), (2.0, -2.0), (5.0, -1.0)):
        got, want = baked.surfaces_at(x, y), direct.surfaces_at(x, y)
        assert [f for f, _ in got] == [f for f, _ in want]
        assert [z for _, z in got] == pytest.approx([z for _, z in want], abs=1e-6)
    walks = []
    for cells in (baked, direct):
        w = navcell.Walker(cells)
        w.place(-1, -0.5)
        walks.append([(s.x, s.y, s.z, s.event) for s in
                      (w.move(0.2 * i - 1, -0.5, slide=False) for i in range(30))])
    assert [w[3] for w in walks[0]] == [w[3] for w in walks[1]]
    np.testing.assert_allclose([w[:3] for w in walks[0]], [w[:3] for w in walks[1]],
                               atol=1e-6)


@pytest.mark.bpy
def test_bake_a_z_up_obj_with_its_axes(tmp_path):
    z_up = tmp_path / "z_up.obj"
    z_up.write_text(y_up_stair_obj(y_up=False))
    out = tmp_path / "stair.navcell.npz"
    done = run_cli("bake", z_up, "-o", out, "--up-axis", "Z", "--forward-axis", "Y")
    assert done.returncode == 0, done.stderr
    quads = stair_quads()
    vertices = [p for quad in quads for p in quad]
    direct = navcell.build(navcell.SceneMesh(vertices, [[4 * i + k for k in range(4)]
                                                        for i in range(len(quads))]))
    for x, y in ((0.15, -0.5), (0.75, -0.5), (2.0, -2.0), (5.0, -1.0)):
        got, want = navcell.load(out).surfaces_at(x, y), direct.surfaces_at(x, y)
        assert [z for _, z in got] == pytest.approx([z for _, z in want], abs=1e-6)
    lying = run_cli("bake", z_up, "-o", out)            # Blender's default: Y up
    assert lying.returncode == 0, lying.stderr
    assert navcell.load(out).surfaces_at(0.75, -0.5) != direct.surfaces_at(0.75, -0.5)
    done = run_cli("bake", z_up, "-o", out, "--up-axis", "Z", "--forward-axis", "NEGATIVE_Z")
    assert done.returncode == 2 and "the up and forward axes must differ" in done.stderr
    done = run_cli("bake", z_up, "-o", out, "--up-axis", "W")
    assert done.returncode == 2 and "invalid choice: 'W'" in done.stderr


@pytest.mark.bpy
def test_axes_are_refused_where_the_file_says_its_own(inputs, tmp_path):
    for suffix in (".glb", ".blend"):
        done = run_cli("bake", inputs / f"stair{suffix}", "-o", tmp_path, "--up-axis", "Z")
        assert done.returncode == 2, done.stderr
        assert f"a {suffix} file says its own axes" in done.stderr


@pytest.mark.bpy
def test_bake_several_inputs_with_jobs(inputs, tmp_path):
    done = run_cli("bake", inputs / "stair.obj", inputs / "stair.ply", "-o", tmp_path / "all")
    assert done.returncode == 2 and "both write" in done.stderr
    other = tmp_path / "other.ply"
    other.write_bytes((inputs / "stair.ply").read_bytes())
    done = run_cli("bake", inputs / "stair.obj", other, "-o", tmp_path / "all",
                   "--jobs", "2", "--preset", "child")
    assert done.returncode == 0, done.stderr
    names = sorted(p.name for p in (tmp_path / "all").iterdir())
    assert names == ["other.navcell.npz", "stair.navcell.npz"]
    assert navcell.load(tmp_path / "all" / "other.navcell.npz").avatar == \
        navcell.Avatar.preset("child")


@pytest.mark.bpy
def test_bake_options_pick_objects(inputs, tmp_path):
    out = tmp_path / "one.navcell.npz"
    done = run_cli("bake", inputs / "stair.blend", "-o", out, "--objects", "no-such-object")
    assert done.returncode == 2 and "no object named 'no-such-object'" in done.stderr
    done = run_cli("bake", inputs / "stair.blend", "-o", out, "--collection", "nope")
    assert done.returncode == 2 and "no collection named 'nope'" in done.stderr
    assert not out.exists()


@pytest.mark.parametrize("args, message", [
    (["bake", "missing.obj", "-o", "x.navcell.npz"], "missing.obj: no such file"),
    pytest.param(["bake", "README.md", "-o", "x.navcell.npz"], "cannot read .md",
                 marks=pytest.mark.bpy),
    (["bake", "README.md", "-o", "x.navcell.npz", "--radius", "wide"], "invalid float"),
    (["bake", "README.md", "README.md", "-o", "x.navcell.npz"], "names one file"),
    (["bake", "README.md", "-o", "x.navcell.npz", "--radius", "-1"], "radius"),
    (["info", "missing.navcell.npz"], "No such file"),
    (["info", "README.md"], "ends in .navcell.json or .navcell.npz"),
    (["walk", "x.navcell.npz", "--from", "1", "--to", "2,3"], "is not X,Y"),
    (["frobnicate"], "invalid choice"),
])
def test_bad_input_exits_2_with_one_line(args, message):
    done = run_cli(*args)
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], done.stderr
    assert "Traceback" not in done.stderr


def test_corrupt_file_exits_2(tmp_path):
    bad = tmp_path / "bad.navcell.npz"
    bad.write_bytes(b"not a zip")
    done = run_cli("info", bad)
    assert done.returncode == 2 and "not a readable .navcell.npz" in done.stderr


@pytest.fixture(scope="module")
def demo_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("demo") / "demo.navcell.npz"
    navcell.save(navcell.build(demo_building()), path)
    return path


def test_info(demo_file, capsys):
    assert main(["info", str(demo_file)]) == 0
    out = capsys.readouterr().out
    assert "cells" in out and "eye_height 1.6" in out


def test_walk(demo_file, capsys):
    assert main(["walk", str(demo_file), "--from", "9.5,0.8", "--to", "12.5,0.8",
                 "--to", "12.5,0.8", "--to", "12.5,-1"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("place x 9.5000 y 0.8000 z 0.0000")
    # at x = 12.5 the last tread begins 2 cm ahead: the foot (rule 5) is already on it
    assert "stepped" in lines[1] and "z 1.7000" in lines[1]
    assert "blocked blocked_by" not in lines[2] and "moved" in lines[2]
    assert "blocked" in lines[3] and "blocked_by" in lines[3]



def test_a_point_may_start_with_a_minus(demo_file, capsys):
    # argparse takes a word that starts with a minus, and is no plain number, for an
    # option: "--from -1,2" would be refused
    assert main(["walk", str(demo_file), "--from", "9.5,-0.8", "--to", "-0.001,-1",
                 "--to", "-.5,-1"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[1].startswith("to (-0.001, -1.0)") and lines[2].startswith("to (-0.5, -1.0)")
    assert main(["check", str(demo_file), "--from", "-1,0.8,0", "-o", str(demo_file.parent)]) == 0
    assert "reachable from (-1.00, 0.80, 0.00)" in capsys.readouterr().out

def test_map(demo_file, tmp_path, capsys):
    out = tmp_path / "map.png"
    assert main(["map", str(demo_file), "-o", str(out), "--width", "300"]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "2 storey panel(s)" in capsys.readouterr().out


def test_demo_is_the_main_job(tmp_path):
    done = run_cli("demo", "-o", tmp_path)
    assert done.returncode == 0, done.stderr
    assert "the structure before export walks the same tour: yes" in done.stdout
    assert "stepped 20" in done.stdout and "feet 3.40 m" in done.stdout
    assert (tmp_path / "demo-map.png").exists() and (tmp_path / "demo.navcell.npz").exists()
    report = json.loads((tmp_path / "demo.check.json").read_text())
    assert report["reachable_area"] > 400 and report["low_headroom"]
    assert (tmp_path / "demo.check-storey2.png").exists()
    assert math.isclose(navcell.load(tmp_path / "demo.navcell.npz").avatar.radius, 0.25)


# ----- hardening: bad inputs, outputs that must not be replaced, limits, progress ------------
def one_line_error(done, message):
    lines = done.stderr.strip().splitlines()
    assert done.returncode == 2, done.stderr
    assert len(lines) == 1 and message in lines[0] and "Traceback" not in done.stderr, \
        done.stderr
    return lines[0]


@pytest.mark.parametrize("suffix", FORMATS)
def test_corrupt_inputs_exit_2_with_one_line(tmp_path, suffix):
    bad = tmp_path / f"bad{suffix}"
    bad.write_bytes(np.random.default_rng(len(suffix)).integers(0, 256, 3000, np.uint8)
                    .tobytes())
    out = tmp_path / "bad.navcell.npz"
    done = run_cli("bake", bad, "-o", out)
    one_line_error(done, str(bad))
    assert done.stdout == "" and not out.exists()


NONFINITE = {
    "nan.obj": "v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n",
    "inf.obj": "v 0 0 0\nv 1 0 1e999\nv 0 1 0\nf 1 2 3\n",
    "nan.stl": "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 nan\nvertex 1 0 0\n"
               "vertex 0 1 0\nendloop\nendfacet\nendsolid x\n",
    "inf.ply": "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
               "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
               "end_header\n0 0 0\n1 0 inf\n0 1 0\n3 0 1 2\n",
}


@pytest.mark.parametrize("name", NONFINITE)
def test_nonfinite_coordinates_are_refused_not_zeroed(tmp_path, name):
    source = tmp_path / name
    source.write_text(NONFINITE[name])
    done = run_cli("bake", source, "-o", tmp_path / "x.navcell.npz")
    one_line_error(done, "not a finite number")


@pytest.mark.parametrize("text, message", [
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\n", "no faces to bake"),
    ("v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n", "has an area on the snapping grid"),
])
def test_empty_imports_are_errors(tmp_path, text, message):
    source = tmp_path / "empty.obj"
    source.write_text(text)
    done = run_cli("bake", source, "-o", tmp_path / "x.navcell.npz")
    one_line_error(done, message)


def test_outputs_never_replace_links_pipes_or_folders(demo_file, tmp_path, stair_obj):
    (tmp_path / "kept.png").write_bytes(b"keep")
    (tmp_path / "link.png").symlink_to(tmp_path / "kept.png")
    os.mkfifo(tmp_path / "pipe.png")
    (tmp_path / "folder.png").mkdir()
    for name, kind in (("link.png", "a symbolic link"), ("pipe.png", "a named pipe"),
                       ("folder.png", "a folder")):
        done = run_cli("map", demo_file, "-o", tmp_path / name)
        one_line_error(done, f"is {kind}, not a regular file: not replaced")
    assert (tmp_path / "link.png").is_symlink() and (tmp_path / "kept.png").read_bytes() == \
        b"keep"
    (tmp_path / "link.navcell.npz").symlink_to(tmp_path / "kept.png")
    started = time.perf_counter()
    one_line_error(run_cli("bake", stair_obj, "-o", tmp_path / "link.navcell.npz"),
                   "a symbolic link")
    assert time.perf_counter() - started < 60     # refused before importing and baking
    report = tmp_path / "report"
    report.mkdir()
    (report / "demo.check.json").symlink_to(tmp_path / "kept.png")
    one_line_error(run_cli("check", demo_file, "--from", "1,1,0", "-o", report),
                   "a symbolic link")
    assert (tmp_path / "kept.png").read_bytes() == b"keep"


def test_a_device_is_never_replaced(demo_file, tmp_path):
    if not os.path.exists("/dev/null"):
        pytest.skip("no /dev/null here")
    (tmp_path / "null.png").symlink_to("/dev/null")
    one_line_error(run_cli("map", demo_file, "-o", tmp_path / "null.png"), "symbolic link")
    assert main(["map", str(demo_file), "-o", "/dev/null"]) == 2


def test_an_npz_or_json_output_is_a_file_never_a_folder(stair_obj, tmp_path):
    one_line_error(run_cli("bake", stair_obj, "-o", tmp_path / "out" / "x.npz"),
                   "ends in .navcell.npz or .navcell.json")
    one_line_error(run_cli("bake", stair_obj, "-o", tmp_path / "out" / "x.json"),
                   "ends in .navcell.npz or .navcell.json")
    one_line_error(run_cli("bake", stair_obj, "-o", tmp_path / "out" / "x.navcell.npz"),
                   "no such folder")
    assert not (tmp_path / "out").exists()
    (tmp_path / "x.navcell.json").mkdir()
    one_line_error(run_cli("bake", stair_obj, "-o", tmp_path / "x.navcell.json"), "a folder")
    one_line_error(run_cli("check", tmp_path / "none.navcell.npz", "--from", "1,1,0", "-o",
                           tmp_path / "report.json"), "give a folder")


def test_limits_are_checked_before_the_work(demo_file):
    started = time.perf_counter()
    line = one_line_error(run_cli("map", demo_file, "-o", "big.png", "--width", "100000"),
                          "--width 100000 would draw")
    assert "use --width" in line
    line = one_line_error(run_cli("check", demo_file, "--from", "9.5,0.8,0", "--spacing",
                                  "1e-4"), "--spacing 0.0001 would search up to")
    assert time.perf_counter() - started < 60 and "use --spacing" in line
    assert not (ROOT / "big.png").exists()
    one_line_error(run_cli("check", demo_file, "--from", "9.5,0.8,0", "--spacing", "nan"),
                   "--spacing must be a positive number")


def test_progress_only_on_a_terminal_or_when_asked(stair_obj, tmp_path):
    out = tmp_path / "stair.navcell.npz"
    done = run_cli("bake", stair_obj, "-o", out)
    assert done.returncode == 0 and done.stderr == "", done.stderr
    assert done.stdout.count("\n") == 1 and "faces" in done.stdout
    done = run_cli("bake", stair_obj, "-o", out, "--progress")
    assert done.returncode == 0 and "baking" in done.stderr and "100%" in done.stderr
    assert done.stdout.count("\n") == 1
