"""The incremental build (§4.1) and scene edits give the moves of a full, fresh build."""

import math

import numpy as np
import pytest
from meshes import RECAST, random_course, read_obj
from test_tours import WAYPOINTS, obstacle_course
from walking import frames

import navcell
from navcell import paper
from navcell.scenes import SceneBuilder, demo_building, random_boxes

TOL = 1e-6


def same_step(a, b):
    return (abs(a.x - b.x) <= TOL and abs(a.y - b.y) <= TOL and abs(a.z - b.z) <= TOL
            and a.face == b.face and a.event == b.event and a.blocked_by == b.blocked_by)


def differences(mesh, avatar, rng, walks=12, steps=120, stride=0.06, other=None):
    """Walk a full build and ``other`` (default: an incremental build) side by side from
    random starts, straight and sliding; the steps where they disagree."""
    full = navcell.build(mesh, avatar)
    other = other or navcell.build(mesh, avatar, incremental=True)
    a, b = navcell.Walker(full), navcell.Walker(other)
    lo, hi = mesh.vertices[:, :2].min(axis=0), mesh.vertices[:, :2].max(axis=0)
    wrong = []
    for walk in range(walks):
        x, y = rng.uniform(lo, hi)
        first, second = a.place(x, y), b.place(x, y)
        if not same_step(first, second):
            wrong.append(("place", x, y, first, second))
        heading = rng.uniform(0, 2 * math.pi)
        slide = walk % 2 == 0
        for frame in range(steps):
            if frame % 40 == 0:
                heading = rng.uniform(0, 2 * math.pi)
            x, y, _ = a.position
            tx, ty = x + stride * math.cos(heading), y + stride * math.sin(heading)
            first, second = a.move(tx, ty, slide=slide), b.move(tx, ty, slide=slide)
            if not same_step(first, second):
                wrong.append((walk, frame, (x, y), (tx, ty), first, second))
                b.place(*a.position)
    return wrong


def degenerate_scene(offset=0.0):
    """Coincident walls, a T-junction, a sliver, collinear runs, 5 km out if asked."""
    b = SceneBuilder().floor(0, 0, 10, 10)
    b.wall(2, 2, 8, 2, 0, 2).wall(2, 2, 8, 2, 0, 2.5)        # coincident walls
    b.wall(5, 2, 5, 6, 0, 2)                                 # a T-junction
    b.box(6, 5, 6.001, 8, 0, 1)                              # a sliver
    b.box(1, 7, 3, 8, 0, 0.2).box(3, 7, 5, 8, 0, 0.4)        # collinear edges, a stair
    b.ramp(7, 7, 9, 9, 0, 0.8)
    mesh = b.mesh()
    if offset:
        mesh = navcell.SceneMesh(mesh.vertices + [offset, -offset, 0.0], mesh.polygons)
    return mesh


@pytest.mark.parametrize("avatar", [navcell.Avatar(radius=0), navcell.Avatar()],
                         ids=["radius 0", "radius 0.25"])
@pytest.mark.parametrize("seed", range(3))
def test_random_courses_walk_the_same(seed, avatar):
    rng = np.random.default_rng(300 + seed)
    assert not differences(random_course(rng), avatar, rng)


def out_of_the_bsp_scene():
    """A stair of treads too small for the BSP between two walls: no face edge to split
    the root by (every piece is found in the index)."""
    b = SceneBuilder().stairs(0, 0, 1.2, 6, 0.17, 0.3).box(0, 1.8, 1.2, 3.0, 0, 1.02)
    return b.wall(-0.1, -0.1, -0.1, 3.1, 0, 2.2).wall(1.3, -0.1, 1.3, 3.1, 0, 2.2).mesh()


@pytest.mark.parametrize("mesh", [demo_building(), degenerate_scene(),
                                  degenerate_scene(offset=5000.0), out_of_the_bsp_scene()],
                         ids=["demo building", "degenerate", "degenerate 5 km out",
                              "nothing in the BSP"])
def test_buildings_walk_the_same(mesh):
    rng = np.random.default_rng(5)
    assert not differences(mesh, navcell.Avatar(), rng, walks=16)


def test_obstacle_course_tour_is_the_same():
    mesh = obstacle_course()
    runs = []
    for incremental in (False, True):
        walker = navcell.Walker(navcell.build(mesh, incremental=incremental))
        walker.place(*WAYPOINTS[0])
        runs.append([s for goal in WAYPOINTS[1:] for s in frames(walker, goal)])
    assert len(runs[0]) == len(runs[1])
    assert all(same_step(a, b) for a, b in zip(*runs))


def test_recast_level_walks_the_same():
    mesh = read_obj(RECAST / "nav_test.obj")
    rng = np.random.default_rng(9)
    avatar = navcell.Avatar(step_height=0.5)
    assert not differences(mesh, avatar, rng, walks=6, steps=150)


def test_surfaces_are_the_same():
    mesh = demo_building()
    full, inc = navcell.build(mesh), navcell.build(mesh, incremental=True)
    rng = np.random.default_rng(2)
    for x, y in rng.uniform(-1, 16, (200, 2)):
        a, b = full.surfaces_at(x, y), inc.surfaces_at(x, y)
        assert [f for f, _ in a] == [f for f, _ in b]
        assert [z for _, z in a] == pytest.approx([z for _, z in b])


def test_inserts_only_what_the_walk_needs():
    mesh = random_boxes(5000, seed=4)
    cells = navcell.build(mesh, incremental=True)
    stats = cells.stats()
    assert stats["face_edges_inserted"] == 0 and stats["cells"] == 1
    walker = navcell.Walker(cells)
    lo = mesh.vertices[:, :2].min(axis=0)
    walker.place(*(lo + 5.0))
    for _ in range(100):
        x, y, _ = walker.position
        walker.move(x + 0.02, y + 0.01)
    stats = cells.stats()
    assert 0 < stats["face_edges_inserted"] < 0.2 * stats["face_edges"]


def test_build_ahead_finishes_and_completes_to_a_full_structure(tmp_path):
    mesh = random_course(np.random.default_rng(8))
    cells = navcell.build(mesh, incremental=True)
    walker = navcell.Walker(cells)
    walker.place(6, 6)
    assert cells.build_ahead(0.0) is False
    while not cells.build_ahead(0.01):
        pass
    stats = cells.stats()
    assert stats["face_edges_inserted"] == stats["face_edges"]
    path = tmp_path / "course.navcell.npz"
    navcell.save(cells, path)
    rng = np.random.default_rng(1)
    assert not differences(mesh, navcell.Avatar(), rng, walks=4, other=navcell.load(path))
    # the walker kept going on the same structure the whole time
    assert walker.move(6.1, 6.0).face >= 0


# ----- editing ----------------------------------------------------------------------------
def building_with_objects():
    """A floor (object 0), then furniture and walls, one object each."""
    b = SceneBuilder().floor(0, 0, 12, 8)
    b.new_object().box(2, 2, 4, 3, 0, 0.75)
    b.new_object().wall(6, 0, 6, 5, 0, 2.5)
    b.new_object().stairs(8, 1, 1.0, 6, 0.15, 0.3).box(8, 2.8, 9, 4, 0, 0.9)
    b.new_object().box(3, 5, 5, 7, 1.6, 1.7, bottom=True)
    return b.mesh()


def object_parts(mesh, object_id):
    """(vertices, polygons) of one object, its polygons indexing its own vertices."""
    polys = [p for p, o in zip(mesh.polygons, mesh.object_ids.tolist()) if o == object_id]
    used = sorted({v for p in polys for v in p})
    index = {v: i for i, v in enumerate(used)}
    return mesh.vertices[used], [[index[v] for v in p] for p in polys]


def without(mesh, object_id):
    keep = [(p, o) for p, o in zip(mesh.polygons, mesh.object_ids.tolist()) if o != object_id]
    return navcell.SceneMesh(mesh.vertices, [p for p, _ in keep], [o for _, o in keep])


@pytest.mark.parametrize("incremental", [False, True], ids=["full", "incremental"])
def test_edits_walk_like_a_fresh_build(incremental):
    mesh = building_with_objects()
    cells = navcell.build(mesh, incremental=incremental)
    walker = navcell.Walker(cells)
    walker.place(1, 1)
    rng = np.random.default_rng(3)
    expected = mesh
    for object_id in (2, 1, 3):
        vertices, polygons = object_parts(mesh, object_id)
        cells.remove_object(object_id)
        expected = without(expected, object_id)
        assert cells.stats()["faces"] == expected.face_count
        assert not differences(expected, navcell.Avatar(), rng, walks=6, other=cells)
        cells.add_object(object_id, vertices, polygons)
        removed_vertices, removed_polygons = object_parts(mesh, object_id)
        expected = expected.with_object(object_id, removed_vertices, removed_polygons)
        assert not differences(expected, navcell.Avatar(), rng, walks=6, other=cells)
    # a walker placed before the edits stands again and walks on
    assert walker.move(1.5, 1).face >= 0


def test_added_faces_continue_the_face_indices():
    mesh = building_with_objects()
    cells = navcell.build(mesh)
    b = SceneBuilder().box(10, 6, 11, 7, 0, 0.4)
    extra = b.mesh()
    cells.add_object(9, extra.vertices, extra.polygons)
    walker = navcell.Walker(cells)
    walker.place(10.5, 6.5)
    assert walker.position[2] == pytest.approx(0.4)
    assert walker.move(10.6, 6.5).face >= mesh.face_count


def test_adding_far_outside_the_scene_rebuilds_the_grid():
    cells = navcell.build(building_with_objects())
    far = SceneBuilder().floor(400, 400, 404, 404, z=1.0).mesh()
    cells.add_object(7, far.vertices, far.polygons)
    walker = navcell.Walker(cells)
    assert walker.place(402, 402).z == pytest.approx(1.0)
    assert walker.place(1, 1).face >= 0


@pytest.mark.parametrize("incremental", [False, True], ids=["full", "incremental"])
def test_a_walker_kept_across_an_edit_places_as_a_fresh_one(incremental):
    # an edit out of a full structure's grid, or any edit of an incremental one, gives
    # the structure a new grid: a walker made before it places by the new one
    cells = navcell.build(building_with_objects(), incremental=incremental)
    walker = navcell.Walker(cells)
    walker.place(1, 1)
    far = SceneBuilder().floor(400, 400, 404, 404, z=1.0).mesh()
    cells.add_object(7, far.vertices, far.polygons)
    fresh = navcell.Walker(cells)
    for x, y in ((402, 402), (1, 1)):
        assert same_step(walker.place(x, y), fresh.place(x, y))
        assert same_step(walker.move(x + 0.5, y), fresh.move(x + 0.5, y))


def test_remove_add_cycles_do_not_grow():
    mesh = random_boxes(2000, seed=2)
    ids = np.arange(mesh.face_count) // 50           # boxes in groups: 40 objects
    mesh = navcell.SceneMesh(mesh.vertices, mesh.polygons, ids)
    cells = navcell.build(mesh)
    fresh = cells.stats()["cells"]
    vertices, polygons = object_parts(mesh, 17)
    for _ in range(100):
        cells.remove_object(17)
        cells.add_object(17, vertices, polygons)
    assert abs(cells.stats()["cells"] - fresh) <= 0.1 * fresh


def test_bad_edits_say_what():
    cells = navcell.build(building_with_objects())
    with pytest.raises(ValueError, match="no faces belong to object 42"):
        cells.remove_object(42)
    with pytest.raises(ValueError, match="polygon 0 uses vertex index 5"):
        cells.add_object(5, [[0, 0, 0], [1, 0, 0], [1, 1, 0]], [[0, 1, 5]])
    assert cells.stats()["faces"] == building_with_objects().face_count


def test_a_walk_up_the_paper_spiral_inserts_under_half_its_lines():
    counts, lines, end = paper.spiral_walk()
    assert end[2] == pytest.approx(paper.SPIRAL_STEPS * paper.SPIRAL_TURNS * paper.SPIRAL_RISE)
    assert counts == sorted(counts) and counts[-1] <= 0.5 * lines
