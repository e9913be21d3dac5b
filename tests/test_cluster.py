"""`python -m navcell bake ... --scheduler`: one task per input on a Dask cluster that the
tests start on this machine (a LocalCluster, or its address as a remote one's)."""

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import distributed
import pytest
from ifc_models import room_with_door
from test_cli import climbs_and_stops, y_up_stair_obj

import navcell
from navcell.cluster import bake_task, input_files, summary

ROOT = Path(__file__).resolve().parent.parent


def run_cli(*args, extra_path=None):
    path = os.pathsep.join(filter(None, [extra_path, str(ROOT)]))
    return subprocess.run([sys.executable, "-m", "navcell", *map(str, args)], cwd=ROOT,
                          capture_output=True, text=True, timeout=900,
                          env=dict(os.environ, PYTHONPATH=path))


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    """A Y-up stair as OBJ and as glTF with its buffer beside it (both need Blender), the
    room with a door as IFC (needs none), and an OBJ with nothing in it."""
    folder = tmp_path_factory.mktemp("batch")
    (folder / "stair.obj").write_text(y_up_stair_obj())
    script = f"""
import bpy
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.wm.obj_import(filepath={str(folder / 'stair.obj')!r})
bpy.ops.export_scene.gltf(filepath={str(folder / 'steps.gltf')!r}, export_format='GLTF_SEPARATE')
"""
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    assert (folder / "steps.bin").exists()
    room_with_door(folder / "room.ifc")
    (folder / "empty.obj").write_text("# nothing\n")
    return folder


def rows(stdout):
    """The summary table's rows: {input: the rest of its row}."""
    lines = stdout.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("input "))
    return {line.split()[0]: line.split()[1:] for line in lines[start + 1:]
            if line and not line[0].isspace() and "input(s):" not in line}


def test_local_cluster_bakes_each_input_and_a_failure_stops_none(inputs, tmp_path):
    out = tmp_path / "baked"
    done = run_cli("bake", inputs / "stair.obj", inputs / "empty.obj", inputs / "room.ifc",
                   "-o", out, "--scheduler", "local", "--jobs", "2", "--radius", "0.2")
    assert done.returncode == 1, done.stdout + done.stderr    # one input failed
    progress = [line for line in done.stdout.splitlines() if line.startswith("[")]
    assert len(progress) == 3 and {line[:5] for line in progress} == {"[1/3]", "[2/3]",
                                                                       "[3/3]"}
    table = rows(done.stdout)
    assert table[str(inputs / "stair.obj")][0] == "ok"
    assert table[str(inputs / "room.ifc")][0] == "ok"
    assert table[str(inputs / "empty.obj")] == ["FAILED"]
    assert "3 input(s): 2 baked, 1 failed" in done.stdout
    assert f"{inputs / 'empty.obj'}: ValueError: empty.obj: no visible mesh objects" in \
        done.stdout
    assert sorted(p.name for p in out.iterdir()) == ["room.navcell.npz", "stair.navcell.npz"]
    stair = navcell.load(out / "stair.navcell.npz")
    assert stair.avatar.radius == 0.2
    top, end = climbs_and_stops(stair)
    assert top[2] == pytest.approx(0.6, abs=1e-4)
    room = navcell.load(out / "room.navcell.npz")
    assert {e["ifc_class"] for e in room.scene.objects.values()} == {"IfcSlab", "IfcWall"}


@pytest.fixture
def running_cluster(tmp_path):
    """A scheduler and one worker started the way README says, as their own processes (not
    in this one, which has imported bpy): the worker has two threads, so two Blender
    inputs share one bpy and must take turns. Yields the scheduler's address."""
    dask = Path(sys.executable).with_name("dask")
    ticket = tmp_path / "scheduler.json"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    common = dict(cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    scheduler = subprocess.Popen([str(dask), "scheduler", "--port", "0", "--no-dashboard",
                                  "--scheduler-file", str(ticket)], **common)
    worker = subprocess.Popen([str(dask), "worker", "--scheduler-file", str(ticket),
                               "--nthreads", "2", "--nworkers", "1", "--no-dashboard"],
                              **common)
    try:
        for _ in range(600):
            if ticket.exists() and ticket.read_text().strip():
                break
            time.sleep(0.1)
        address = json.loads(ticket.read_text())["address"]
        with distributed.Client(address, timeout="60s") as client:
            client.wait_for_workers(1, timeout=120)
        yield address
    finally:
        for process in (worker, scheduler):
            process.terminate()
            process.wait(timeout=60)


def test_a_running_scheduler_by_its_address(inputs, tmp_path, running_cluster):
    out = tmp_path / "baked"
    done = run_cli("bake", inputs / "stair.obj", inputs / "steps.gltf", "-o", out,
                   "--scheduler", running_cluster)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "2 input(s): 2 baked, 0 failed" in done.stdout
    assert "FAILED" not in done.stdout
    for name in ("stair", "steps"):       # the glTF is the same stair, in triangles
        top, _ = climbs_and_stops(navcell.load(out / f"{name}.navcell.npz"))
        assert top[2] == pytest.approx(0.6, abs=1e-4)


def test_cluster_usage_errors_are_one_line(inputs, tmp_path):
    done = run_cli("bake", inputs / "stair.obj", "-o", tmp_path, "--scheduler",
                   "tcp://127.0.0.1:9", "--jobs", "2")
    assert done.returncode == 2 and "--jobs sets the processes of --scheduler local" in \
        done.stderr
    done = run_cli("bake", inputs / "stair.obj", "-o", tmp_path, "--scheduler",
                   "tcp://127.0.0.1:9")
    assert done.returncode == 2, done.stderr
    assert "cannot reach the Dask scheduler at tcp://127.0.0.1:9" in done.stderr
    assert done.stderr.startswith("navcell: error:") and done.stderr.count("\n") == 1


def test_without_dask_the_message_says_how_to_get_it(inputs, tmp_path):
    fake = tmp_path / "fake"
    (fake / "distributed").mkdir(parents=True)
    (fake / "distributed" / "__init__.py").write_text("raise ImportError('not here')\n")
    done = run_cli("bake", inputs / "room.ifc", "-o", tmp_path, "--scheduler", "local",
                   extra_path=str(fake))
    assert done.returncode == 2, done.stderr
    assert 'pip install "dask[distributed]"' in done.stderr


def test_a_gltf_travels_with_its_buffer(inputs):
    files = input_files(inputs / "steps.gltf")
    assert set(files) == {"steps.gltf", "steps.bin"}
    assert files["steps.bin"] == (inputs / "steps.bin").read_bytes()
    assert set(input_files(inputs / "stair.obj")) == {"stair.obj"}


def test_a_gltf_cannot_carry_files_from_outside_its_folder(tmp_path):
    (tmp_path / "secret.txt").write_text("private")
    (tmp_path / "models" / "parts").mkdir(parents=True)
    (tmp_path / "models" / "parts" / "mesh bin.bin").write_bytes(b"\x00\x01")
    gltf = tmp_path / "models" / "evil.gltf"
    gltf.write_text(json.dumps({"buffers": [{"uri": "../secret.txt"},
                                            {"uri": str(tmp_path / "secret.txt")},
                                            {"uri": "parts/mesh%20bin.bin"}]}))
    assert set(input_files(gltf)) == {"evil.gltf", "parts/mesh bin.bin"}
    # and a worker writes nothing outside its folder, whatever it is sent
    result = bake_task("x.obj", {"x.obj": b"", "../escaped.txt": b"oops"}, {}, None, None,
                       "pass", (None, None))
    assert "refusing to write '../escaped.txt'" in result["error"]


def test_summary_table():
    lines = summary([("a.obj", {"faces": 1234, "cells": 56, "seconds": 1.25}),
                     ("long/name.ifc", {"error": "ValueError: broken"})])
    assert lines[0].split() == ["input", "result", "faces", "cells", "seconds"]
    assert lines[1].split() == ["a.obj", "ok", "1,234", "56", "1.2"]
    assert lines[2].split() == ["long/name.ifc", "FAILED"]
    assert lines[3] == "2 input(s): 1 baked, 1 failed"
    assert lines[4] == "  long/name.ifc: ValueError: broken"
