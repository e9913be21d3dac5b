"""IFC in: navcell.ifc on small authored models and on the buildingSMART duplex, the object
table in SceneMesh and in files, and `python -m navcell bake X.ifc` without Blender."""

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from ifc_models import room_with_door
from walking import frames, rises

import navcell
from navcell.fileformat import FormatError, dumps, loads
from navcell.ifc import read_ifc
from navcell.optional import MissingDependency

ROOT = Path(__file__).resolve().parent.parent
DUPLEX = ROOT / "tests" / "data" / "real" / "duplex.ifc"


@pytest.fixture(scope="module")
def rooms(tmp_path_factory):
    """The same room with a door, once in millimetres and once in metres."""
    folder = tmp_path_factory.mktemp("ifc")
    written = {}
    for unit in ("MILLIMETERS", "METERS"):
        path = folder / f"room_{unit.lower()}.ifc"
        written[unit] = (path, room_with_door(path, unit))
    return written


def object_of(scene, face):
    return scene.objects[int(scene.object_ids[face])]


def through_the_doorway(cells):
    """A straight walk from the south half of the room through the doorway to the north."""
    walker = navcell.Walker(cells)
    walker.place(5.0, 1.0)
    return walker.move(5.0, 5.0, slide=False)


# ----- small models: units, what is left out, doors -------------------------------------------
def test_millimetres_come_out_in_metres(rooms):
    (mm, _), (m, _) = rooms["MILLIMETERS"], rooms["METERS"]
    in_mm, in_m = read_ifc(mm), read_ifc(m)
    np.testing.assert_allclose(in_mm.vertices, in_m.vertices, atol=1e-9)
    np.testing.assert_allclose(in_mm.vertices.min(axis=0), [0, 0, -0.2], atol=1e-9)
    np.testing.assert_allclose(in_mm.vertices.max(axis=0), [10, 6, 2.7], atol=1e-9)
    assert in_mm.polygons == in_m.polygons


def test_scale_gives_scene_units(rooms):
    path, _ = rooms["METERS"]
    np.testing.assert_allclose(read_ifc(path, scale=100.0).vertices,
                               read_ifc(path).vertices * 100.0)


def test_products_keep_name_class_and_global_id(rooms):
    path, ids = rooms["MILLIMETERS"]
    scene = read_ifc(path)
    described = {e["name"]: e for e in scene.objects.values()}
    assert set(described) == {"Floor", "Middle wall"}     # no space, opening or door
    assert described["Floor"] == {"name": "Floor", "ifc_class": "IfcSlab",
                                  "global_id": ids["Floor"]}
    assert described["Middle wall"]["ifc_class"] == "IfcWall"
    assert set(np.unique(scene.object_ids).tolist()) == set(scene.objects)
    blocked = read_ifc(path, doors="block")
    assert {e["ifc_class"] for e in blocked.objects.values()} == {"IfcSlab", "IfcWall",
                                                                  "IfcDoor"}


def test_doors_pass_by_default_and_block_when_asked(rooms):
    path, ids = rooms["MILLIMETERS"]
    step = through_the_doorway(navcell.build(read_ifc(path)))
    assert step.event == "moved" and (step.x, step.y) == pytest.approx((5.0, 5.0))
    scene = read_ifc(path, doors="block")
    step = through_the_doorway(navcell.build(scene))
    assert step.event == "blocked"
    assert object_of(scene, step.blocked_by)["global_id"] == ids["Door"]
    # a body radius short of the door leaf at y = 2.975
    assert step.y == pytest.approx(2.975 - 0.25, abs=0.01)


def test_bad_ifc_input_says_what_and_where(rooms, tmp_path):
    with pytest.raises(FileNotFoundError, match="nowhere.ifc"):
        read_ifc(tmp_path / "nowhere.ifc")
    garbage = tmp_path / "garbage.ifc"
    garbage.write_text("this is not STEP\n")
    with pytest.raises(ValueError, match="garbage.ifc: not a readable IFC file"):
        read_ifc(garbage)
    with pytest.raises(ValueError, match="doors must be one of pass, block"):
        read_ifc(rooms["METERS"][0], doors="open")


def test_a_model_of_nothing_solid_is_an_error(tmp_path):
    import ifcopenshell
    import ifcopenshell.api as api

    model = ifcopenshell.file(schema="IFC4")
    api.run("root.create_entity", model, ifc_class="IfcProject", name="Empty")
    path = tmp_path / "empty.ifc"
    model.write(str(path))
    with pytest.raises(ValueError, match="empty.ifc: no product .* body geometry"):
        read_ifc(path)


def test_without_ifcopenshell_the_message_says_how_to_get_it(rooms, monkeypatch):
    monkeypatch.setitem(sys.modules, "ifcopenshell", None)   # import fails as if missing
    with pytest.raises(MissingDependency, match="pip install ifcopenshell"):
        read_ifc(rooms["METERS"][0])


# ----- the object table -------------------------------------------------------------------
TABLE = {3: {"name": "Slab", "ifc_class": "IfcSlab", "global_id": "0BTBFw6f90Nfh9rP1dlXr2"}}


def triangle_scene(objects=TABLE):
    return navcell.SceneMesh([[0, 0, 0], [4, 0, 0], [0, 4, 0]], [[0, 1, 2]], [3],
                             objects=objects)


@pytest.mark.parametrize("kind", ["npz", "json"])
def test_the_object_table_is_saved_and_read_back(kind):
    cells = navcell.build(triangle_scene())
    assert loads(dumps(cells, kind), kind).scene.objects == TABLE
    assert loads(dumps(navcell.build(triangle_scene(None)), kind), kind).scene.objects == {}


def test_the_object_table_follows_edits():
    scene = triangle_scene()
    grown = scene.with_object(5, [[5, 5, 0], [6, 5, 0], [5, 6, 0]], [[0, 1, 2]])
    assert grown.objects == TABLE
    assert grown.without_object(3).objects == {}


@pytest.mark.parametrize("bad, message", [
    ({"three": {"name": "x"}}, "key 'three' is not an integer"),
    ({3: {"name": 7}}, "object 3 must be described by text fields"),
    ({3: "Slab"}, "object 3 must be described by text fields"),
    ([("Slab",)], "objects must map object ids"),
])
def test_a_bad_object_table_is_an_error(bad, message):
    with pytest.raises(ValueError, match=message):
        triangle_scene(bad)


def test_a_file_with_a_bad_object_table_names_the_field():
    record = json.loads(dumps(navcell.build(triangle_scene()), "json"))
    record["objects"]["x3"] = record["objects"].pop("3")
    with pytest.raises(FormatError, match="field 'objects' has key 'x3'"):
        loads(json.dumps(record).encode(), "json", name="bad.navcell.json")
    record["objects"] = {"3": {"name": ["Slab"]}}
    with pytest.raises(FormatError, match="field 'objects.3' must map text fields to text"):
        loads(json.dumps(record).encode(), "json", name="bad.navcell.json")


# ----- the command line -------------------------------------------------------------------
def bake_without_blender(*args, extra_path=None):
    """`python -m navcell bake ...` in a fresh process that must never import bpy."""
    script = ("import sys; from navcell.cli import main; code = main(sys.argv[1:]); "
              "assert 'bpy' not in sys.modules, 'bpy was imported'; sys.exit(code)")
    path = os.pathsep.join(filter(None, [extra_path, str(ROOT)]))
    return subprocess.run([sys.executable, "-c", script, "bake", *map(str, args)],
                          capture_output=True, text=True, timeout=900, cwd=ROOT,
                          env=dict(os.environ, PYTHONPATH=path))


def test_cli_bakes_ifc_without_blender(rooms, tmp_path):
    path, ids = rooms["MILLIMETERS"]
    out = tmp_path / "room.navcell.json"
    done = bake_without_blender(path, "-o", out, "--doors", "block", "--progress")
    assert done.returncode == 0, done.stderr
    assert f"-> {out}" in done.stdout and "from 3 objects" in done.stderr
    cells = navcell.load(out)
    assert {e["global_id"] for e in cells.scene.objects.values()} == \
        {ids["Floor"], ids["Middle wall"], ids["Door"]}
    assert through_the_doorway(cells).event == "blocked"
    done = bake_without_blender(path, "-o", out)
    assert done.returncode == 0, done.stderr
    assert through_the_doorway(navcell.load(out)).event == "moved"


def test_cli_ifc_errors_are_one_line(rooms, tmp_path):
    path, _ = rooms["METERS"]
    done = bake_without_blender(path, "-o", tmp_path / "x.navcell.npz", "--objects", "Wall")
    assert done.returncode == 2
    assert "--collection and --objects choose Blender objects" in done.stderr
    # ifcopenshell that cannot be imported: the message says how to install it
    fake = tmp_path / "fake"
    (fake / "ifcopenshell").mkdir(parents=True)
    (fake / "ifcopenshell" / "__init__.py").write_text("raise ImportError('not here')\n")
    done = bake_without_blender(path, "-o", tmp_path / "x.navcell.npz", extra_path=str(fake))
    assert done.returncode == 2, done.stderr
    assert done.stderr.count("\n") == 1 and "pip install ifcopenshell" in done.stderr
    assert not (tmp_path / "x.navcell.npz").exists()


# ----- the duplex ---------------------------------------------------------------------------
LEFT_OUT = {"IfcSpace", "IfcOpeningElement", "IfcAnnotation", "IfcDoor"}
# unit A (the one at the south): its living room, the glass door to the terrace, back in, the
# opening to the foyer, the foot of the stair, up the flight (0 -> 3.05 m along +y) and on
# into the upper hallway, whose floor finish is at 3.12 m
LIVING_ROOM = (4.5, -15.5, 0.0)
TO_THE_TERRACE = [(5.77, -16.9), (5.77, -18.3)]
UP_THE_STAIR = [(5.77, -16.5), (5.8, -13.2), (7.0, -13.2), (7.88, -12.5), (7.88, -8.6),
                (7.88, -7.2)]


@pytest.fixture(scope="module")
def duplex():
    return read_ifc(DUPLEX)


@pytest.fixture(scope="module")
def duplex_cells(duplex):
    return navcell.build(duplex, navcell.Avatar.preset("adult"))


def test_duplex_products(duplex):
    classes = {e["ifc_class"] for e in duplex.objects.values()}
    assert not classes & LEFT_OUT
    assert {"IfcWallStandardCase", "IfcSlab", "IfcStairFlight", "IfcRailing",
            "IfcFurnishingElement", "IfcWindow"} <= classes
    assert len(duplex.objects) == 201
    assert all(len(e["global_id"]) == 22 for e in duplex.objects.values())
    # metres: the storeys are at -1.25 / 0 / 3.1 / 6 m and the roof a little above
    lo, hi = duplex.vertices.min(axis=0), duplex.vertices.max(axis=0)
    assert -2 < lo[2] < -1 and 6 < hi[2] < 7 and hi[0] - lo[0] < 10


def walk_legs(walker, legs):
    """Frame by frame (20 Hz: 7 cm a move) through each leg; the steps of all of them."""
    steps = []
    for goal in legs:
        steps += frames(walker, goal, hz=20)
    return steps


def test_duplex_from_the_living_room_through_its_door_and_up_its_stair(duplex_cells):
    walker = navcell.Walker(duplex_cells)
    assert walker.place(*LIVING_ROOM).face >= 0
    walk_legs(walker, TO_THE_TERRACE)
    x, y, z = walker.position
    assert (x, y) == pytest.approx(TO_THE_TERRACE[-1], abs=0.01)   # through the glass door
    assert abs(z) < 0.05                                            # on the terrace
    steps = walk_legs(walker, UP_THE_STAIR)
    x, y, z = walker.position
    assert (x, y) == pytest.approx(UP_THE_STAIR[-1], abs=0.01)
    assert z == pytest.approx(3.12, abs=0.01)                       # on the upper floor
    assert max(rises(steps, 0.0)) <= duplex_cells.avatar.step_height + 0.02


def test_duplex_doors_block_when_asked():
    scene = read_ifc(DUPLEX, doors="block")
    walker = navcell.Walker(navcell.build(scene, navcell.Avatar.preset("adult")))
    walker.place(*LIVING_ROOM)
    steps = walk_legs(walker, TO_THE_TERRACE)
    assert steps[-1].event == "blocked"
    assert object_of(scene, steps[-1].blocked_by)["ifc_class"] == "IfcDoor"
    assert walker.position[1] > -17.83        # short of the door's outer face


def test_cli_bakes_the_duplex_and_the_file_walks_through_its_door(duplex, tmp_path):
    out = tmp_path / "duplex.navcell.npz"
    done = bake_without_blender(DUPLEX, "-o", out)
    assert done.returncode == 0, done.stderr
    cells = navcell.load(out)
    assert cells.scene.objects == duplex.objects
    walker = navcell.Walker(cells)
    walker.place(*LIVING_ROOM)
    walk_legs(walker, TO_THE_TERRACE)
    assert math.dist(walker.position[:2], TO_THE_TERRACE[-1]) < 0.01


def test_the_paper_point_crosses_the_roof_parapet_chamfer_without_a_false_stop(duplex):
    # the roof parapet's top has a chamfer 5 mm wide, cut into facets whose outlines the
    # point's spans end on: a span of no length there took a facet not under it, and
    # its plane, far off there, stopped the point for a "step" of 0.43 m over the roof
    walker = navcell.Walker(navcell.build(duplex, navcell.Avatar.preset("paper")))
    (x0, y0), (x1, y1) = (5.8963, -5.3946), (6.9932, -7.5851)
    for t in (0.85, 0.9):
        walker.place(x0, y0, 6.457)
        target = (x0 + t * (x1 - x0), y0 + t * (y1 - y0))
        step = walker.move(*target, slide=False)
        assert step.event == "fell" and (step.x, step.y) == pytest.approx(target, abs=1e-6)


def test_a_walker_placed_again_keeps_no_press_from_its_last_move(tmp_path):
    # the duplex as the OBJ an architect imports: a move into the foundation's edge, then
    # one from where it stopped (nowhere: pressed against the edge), then the first again
    # from a fresh place. The press carried over into the new place, and the move was
    # stopped at its start by the footing beside it
    from ifc_house import house_obj

    from navcell.objfile import read_obj
    cells = navcell.build(read_obj(house_obj(tmp_path)))
    start, target = (4.667741575123878, 1.5499579317896863, -8.25), (3.598469433562766,
                                                                     2.135285505151237)
    walker = navcell.Walker(cells)
    walker.place(*start)
    first = walker.move(*target, slide=False)
    assert walker.move(*target, slide=False).cells_crossed == 0
    walker.place(*start)
    again = walker.move(*target, slide=False)
    assert (again.event, again.blocked_by) == (first.event, first.blocked_by) == ("blocked", -1)
    assert math.hypot(again.x - first.x, again.y - first.y) < 1e-6
    assert math.hypot(first.x - start[0], first.y - start[1]) > 0.1
