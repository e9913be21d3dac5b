"""Degenerate but legal geometry, and bad input that must fail clearly."""

import math

import numpy as np
import pytest
from meshes import REAL, RECAST, noisy_ground, read_obj
from walking import frames, walker_on

import navcell
from navcell.bsp import MAX_CELL_LINES
from navcell.scenes import SceneBuilder
from navcell.shapes import distance_to
from navcell.traverse import faces_over


def ground(size=10):
    return SceneBuilder().floor(-size, -size, size, size)


def test_coincident_and_opposite_winding_floors():
    b = ground()
    b.face((0, -1, 0.2), (2, -1, 0.2), (2, 1, 0.2), (0, 1, 0.2))
    b.face((0, -1, 0.2), (0, 1, 0.2), (2, 1, 0.2), (2, -1, 0.2))   # reversed twin
    b.face((0, -1, 0.2), (2, -1, 0.2), (2, 1, 0.2), (0, 1, 0.2))   # exact copy
    w = walker_on(b, (-1, 0), radius=0)
    step = w.move(1, 0)
    assert step.event == "stepped" and step.z == pytest.approx(0.2)
    step = w.move(3, 0)
    assert step.event == "fell" and step.z == 0.0
    assert [f for f, _ in w.cells.surfaces_at(1, 0)] == [0, 1, 2, 3]


def test_overlapping_floors_take_the_highest_within_a_step():
    b = ground().floor(0, -1, 3, 1, 0.1).floor(1, -1, 4, 1, 0.25)
    w = walker_on(b, (-1, 0), radius=0)
    frames(w, (2, 0))
    assert w.position[2] == pytest.approx(0.25)
    frames(w, (3.5, 0))
    assert w.position[2] == pytest.approx(0.25)


def _helicoid(turns, landing):
    """A ramp winding round a column in narrow strips (1 to 2 m out, 3 m a turn), ending
    on a wide sloped landing when ``landing``: seen from above, one surface over itself."""
    steps = round(96 * turns)
    vertices, polygons = [], []
    for i in range(steps + 1):
        a = 2 * math.pi * turns * i / steps
        vertices += [(r * math.cos(a), r * math.sin(a), 3.0 * turns * i / steps)
                     for r in (1.0, 2.0)]
        if i:
            polygons.append([2 * i - 2, 2 * i - 1, 2 * i + 1, 2 * i])
    if landing:    # a plane through the ramp's top edge, 40 m wide, sloping up 0.3 over it
        z = 3.0 * turns
        vertices += [(20.0, 20.0, z + 6.0), (-20.0, 20.0, z + 6.0)]
        polygons.append([2 * steps, 2 * steps + 1, 2 * steps + 2, 2 * steps + 3])
    return navcell.SceneMesh(np.array(vertices), polygons)


@pytest.mark.parametrize("turns, landing", [(1.25, False), (1.0, True)])
def test_a_surface_winding_over_itself_keeps_both_layers(turns, landing):
    # one walkable patch (faces joined edge to edge) that overlaps itself seen from above:
    # its faces must not become one piece, whose outline would cancel where it overlaps
    cells = navcell.build(_helicoid(turns, landing))
    a = 1.5 if landing else 0.8                  # over the first half turn
    x, y = 1.2 * math.cos(a), 1.2 * math.sin(a)
    heights = [z for _, z in cells.surfaces_at(x, y)]
    upper = 3.0 + 0.3 * y if landing else 3.0 * (a + 2 * math.pi) / (2 * math.pi)
    assert heights == pytest.approx([3.0 * a / (2 * math.pi), upper], abs=0.05)


@pytest.mark.parametrize("lean", [0.5e-6, 1e-6, 2e-6, 1e-3])
def test_a_face_a_hair_off_vertical_has_its_own_heights(lean):
    # a lintel from 2 to 3 m over the path, leaning by about a grid unit (or a millimetre)
    # from bottom to top: steep, not vertical; its heights are its own, not the plane's
    # at its outline snapped to the grid (metres off at that slope)
    b = ground()
    b.face((0.1234567, -2, 2.0), (0.1234567, 2, 2.0), (0.1234567 + lean, 2, 3.0),
           (0.1234567 + lean, -2, 3.0))
    w = walker_on(b, (-1, 0.3))
    step = w.move(1, 0.3, slide=False)
    assert step.event == "moved" and step.x == pytest.approx(1.0)


def test_faces_merge_only_where_their_heights_stay_within_the_tolerance():
    # two triangles with a 0.3 mm kink (under MERGE_TOLERANCE): lying, one facet; standing
    # a hair off vertical (|n_z| ~ 1e-4), two, as one plane would put their heights
    # metres off each other's
    def facets(tilt):
        b = SceneBuilder()
        if tilt is None:
            b.face((0, 0, 0), (2, 0, 0), (2, 2, 0.0003)).face((0, 0, 0), (2, 2, 0.0003), (0, 2, 0))
        else:
            b.face((0, 0, 0), (0, 2, 0), (tilt, 2, 2)).face((0, 0, 0), (tilt, 2, 2),
                                                           (tilt + 0.0003, 0, 2))
        return navcell.build(b.mesh()).pieces.facet_count

    assert facets(None) == 1
    assert facets(2e-4) == 2


@pytest.fixture(scope="module")
def dungeon():
    return navcell.build(read_obj(RECAST / "dungeon.obj"))


def test_crossing_cell_edges_gives_the_pieces_a_fresh_locate_gives(dungeon):
    # the dungeon's outlines kink between lines that line merging moved off the vertex:
    # each outline must still close in the structure, or the pieces toggled along a walk
    # drift from those over the point
    cells = dungeon
    walker = navcell.Walker(cells)
    rng = np.random.default_rng(5)
    lo, hi = cells.scene.vertices[:, :2].min(axis=0), cells.scene.vertices[:, :2].max(axis=0)
    drifted = 0
    for _ in range(3000):
        a = rng.uniform(lo, hi)
        b = a + rng.normal(size=2) * 1.5
        ga, gb = cells.grid.to_grid(*a), cells.grid.to_grid(*b)
        walker._set_cell(*cells.faces_at(*ga))
        if walker._walk_to(*ga, *gb) is not None:
            drifted += cells.faces_at(*gb) != (walker._cell, walker._faces)
    assert drifted == 0


def test_the_cell_the_walker_is_in_holds_its_feet_after_every_move(dungeon):
    # a point stopped a hair short of a wall stood past a cell edge its move ran nearly
    # along (16 of 600 moves here): a slide along wall 9773 went on from the cell before,
    # missing the piece over the feet, and was stopped where a fresh place walks on
    cells = dungeon
    walker = navcell.Walker(cells, navcell.Avatar.preset("paper"))
    rng = np.random.default_rng(1)
    lo, hi = cells.scene.vertices[:, :2].min(axis=0), cells.scene.vertices[:, :2].max(axis=0)
    off, moves = 0, 0
    while moves < 300:
        a = rng.uniform(lo, hi)
        if walker.place(*a).face < 0:
            continue
        walker.move(*(a + rng.normal(size=2)), slide=bool(rng.integers(2)))
        moves += 1
        off += cells.faces_at(walker._gx, walker._gy) != (walker.cell, walker._faces)
    assert off == 0
    walker.place(16.11840042801646, 86.25378517740319)
    step = walker.move(16.536681810755084, 87.24265046211323)
    assert step.face == 8520 and step.z == pytest.approx(21.6472, abs=1e-3)


def test_a_body_walking_off_a_ledge_lands_on_the_floor_below_it(dungeon):
    # over the kink of such an outline: it fell through the 13.9 floor to the one at 10
    walker = navcell.Walker(dungeon)
    walker.place(-2.4633, 8.5833, 16.915)
    step = walker.move(-2.6630, 9.6140, slide=False)
    assert step.z == pytest.approx(13.92, abs=0.01) and step.face == 1493


@pytest.mark.parametrize("scene, start, target, z", [
    # a layer 1 m under the floor with the same outline, each split its own way
    (RECAST / "nav_test.obj", (25.20591902007879, 36.51309840419236, -2.067577311647399),
     (23.50849058283784, 35.787967028184525), -2.27),
    (REAL / "recast4j_bridge.obj", (-0.9589533883164554, 15.891677351639062, 2.1404939788672137),
     (-2.3749295955970875, 16.27593436317473), 1.96),
    (RECAST / "dungeon.obj", (10.177509961523583, 81.08293826828138, 19.379754692504182),
     (9.132270697803225, 81.35255198426223), 19.36),
])
def test_a_foot_leaving_a_floor_over_another_layer_stops_on_it(scene, start, target, z):
    # where the foot just touches the edge both layers are in it, so the floor is the
    # upper one; a disk touching one outline and not the other fell a metre or more
    walker = navcell.Walker(navcell.build(read_obj(scene)))
    walker.place(*start)
    step = walker.move(*target, slide=False)
    assert step.event == "blocked" and step.blocked_by == -1
    # (a foot leaving an edge stands on the sliver of floor it still covers: its height
    # changes fast there, hence the centimetres)
    assert step.z == pytest.approx(z, abs=0.03)


def test_collinear_walls_sharing_a_line_and_a_gap():
    b = ground().wall(0, -5, 0, -0.5, 0, 3).wall(0, 0.5, 0, 5, 0, 3).wall(0, 1, 0, 4, 0, 2)
    w = walker_on(b, (-1, 0))
    frames(w, (1, 0))
    assert w.position[0] == pytest.approx(1.0)
    w = walker_on(b, (-1, 2), radius=0)
    step = w.move(1, 2)
    assert step.event == "blocked" and step.blocked_by in (2, 3)


def test_t_junction_floor_edges():
    # three floor quads: two on the left share a vertex that lies on the right one's edge
    b = SceneBuilder()
    b.floor(0, 0, 1, 1).floor(0, 1, 1, 2).floor(1, 0, 2, 2, 0.1)
    w = walker_on(b, (0.5, 0.5), radius=0)
    assert w.move(1.5, 1.0).z == pytest.approx(0.1)
    assert w.move(0.5, 1.5).z == 0.0
    assert w.move(0.5, 0.2).z == 0.0


def test_zero_area_sliver_faces_are_ignored():
    b = ground()
    b.face((0, 0, 0.5), (1, 0, 0.5), (2, 0, 0.5))            # collinear: no area
    b.face((0, 1, 0.2), (1, 1, 0.2), (1, 1.0000001, 0.2))     # a needle
    w = walker_on(b, (-1, 0.5), radius=0)
    step = w.move(3, 0.5)
    assert step.event == "moved" and step.x == pytest.approx(3)


def test_points_exactly_on_cell_edges_and_vertices():
    b = ground().box(0, 0, 1, 1, 0, 0.2).box(1, 0, 2, 1, 0, 0.1)
    cells = navcell.build(b.mesh(), navcell.Avatar(radius=0))
    w = navcell.Walker(cells)
    for x, y in ((0, 0), (1, 1), (1, 0.5), (0.5, 0), (2, 1), (0, 0.5)):
        w.place(x, y)
        assert w.position[:2] == pytest.approx((x, y))
    w.place(-1, -1)
    # along the shared edge and through a vertex, to the box's far corner: a point exactly
    # on a face's edge is within snapping of either side, so it may end on or just off
    assert w.move(1, 1).event in ("stepped", "fell", "blocked", "moved")
    assert w.position[:2] == pytest.approx((1, 1))
    w.place(0.5, 0.5)
    step = w.move(1.5, 0.5)
    assert step.z == pytest.approx(0.1) and step.event == "fell"
    step = w.move(1.0, 0.0)
    assert step.x == pytest.approx(1.0) and step.y == pytest.approx(0.0)


LOCATED = (((0, 0), "vertex"), ((2, 2), "vertex"), ((4, 0), "vertex"), ((2, 1), "edge"),
           ((1, 0), "edge"), ((0, 0.5), "edge"), ((1, 1), "cell"), ((3, 1.5), "cell"),
           ((-3, 7), "cell"))


def test_locate_tells_vertices_edges_and_cells():
    # blocks bigger than pieces.LOOSE_SIZE: their tops are in the cells
    b = ground().box(0, 0, 2, 2, 0, 0.2).box(2, 0, 4, 2, 0, 0.1)
    full = navcell.build(b.mesh(), navcell.Avatar(radius=0))
    lazy = navcell.build(b.mesh(), navcell.Avatar(radius=0), incremental=True)

    def to_grid(x, y):      # where the build snapped the scene's points to
        return tuple(float(round(v)) for v in full.grid.to_grid(x, y))

    for point, kind in LOCATED:
        gx, gy = to_grid(*point)
        where = full.locate(gx, gy)
        assert where.kind == kind, (point, where)
        rec = full.record(where.cell)
        if kind == "vertex":
            assert (rec.xs[where.corner], rec.ys[where.corner]) == (gx, gy)
            assert rec.edges[where.corner] == where.edge
        if kind == "edge":
            assert where.edge in [edge for entries in rec.crossings for _, _, edge, _ in entries]
        # an incremental structure knows the corners of its finished cells only: where a
        # neighbour's corner lies on a cell's side, the point is on that side's edge
        lazy_kind = lazy.locate(gx, gy).kind
        assert lazy_kind == kind or (kind, lazy_kind) == ("vertex", "edge"), point
    # a hair off an edge is inside a cell: the predicate is exact, not within a tolerance
    gx, gy = to_grid(1, 0.5)
    assert full.locate(math.nextafter(gx, math.inf), gy).kind == "cell"


@pytest.mark.parametrize("offset", [0.0, 5000.0, -12000.0])
def test_far_from_the_origin(offset):
    b = SceneBuilder().floor(offset - 10, offset - 10, offset + 10, offset + 10)
    b.stairs(offset, offset - 0.6, 1.2, 10, 0.17, 0.28)
    b.box(offset + 2.8, offset - 0.6, offset + 5, offset + 0.6, 0, 1.7)
    b.wall(offset + 5, offset - 3, offset + 5, offset + 3, 0, 4)
    w = walker_on(b, (offset - 2, offset))
    frames(w, (offset + 6, offset), slide=False)
    x, y, z = w.position
    assert z == pytest.approx(1.7, abs=1e-6)
    assert x == pytest.approx(offset + 5 - 0.25, abs=2e-3)


def test_candidate_sets_match_point_in_polygon(tmp_path):
    """The exclusive-or traversal gives exactly the pieces in the cells over each cell, and
    surfaces_at the loose ones too."""
    rng = np.random.default_rng(3)
    b = ground(6)
    for _ in range(25):
        x, y = rng.uniform(-5, 4, 2)
        b.box(x, y, x + rng.uniform(0.2, 2), y + rng.uniform(0.2, 2), 0, rng.uniform(0.1, 2))
        b.ramp(y, x, y + 1, x + 1.5, 0.3, 1.2)
    mesh = b.mesh()
    cells = navcell.build(mesh, navcell.Avatar(radius=0))
    topo = cells.topology
    pieces = cells.pieces
    assert pieces.loose.any() and pieces.in_cells.any()
    met_loose = False
    for cell in range(0, topo.cell_count, 7):
        rec = cells.record(cell)
        cx, cy = sum(rec.xs) / len(rec.xs), sum(rec.ys) / len(rec.ys)
        found_cell, faces = faces_over(cells, cx, cy)
        assert found_cell == cell
        # the walkable pieces over the point, by point in polygon on their own facets
        over = {p for p in range(len(pieces)) if pieces.walkable[p]
                and any(_inside(f.segments, cx, cy) for f in cells.piece(p).facets)}
        assert set(faces) == {p for p in over if pieces.in_cells[p]}
        x, y = cells.grid.to_world(cx, cy)
        assert {face for face, _ in cells.surfaces_at(x, y)} == \
            {int(f) for p in over for f in pieces.faces_of(p)}
        met_loose |= any(pieces.loose[p] for p in over)
    assert met_loose


def _inside(segments, x, y):
    inside = False
    for xa, ya, xb, yb in segments:
        if (ya > y) != (yb > y) and x < xa + (y - ya) * (xb - xa) / (yb - ya):
            inside = not inside
    return inside


def test_half_edge_invariants():
    rng = np.random.default_rng(5)
    b = ground(8)
    for _ in range(40):
        x, y = rng.uniform(-7, 6, 2)
        b.box(x, y, x + rng.uniform(0.1, 2), y + rng.uniform(0.1, 2), 0, 1)
    cells = navcell.build(b.mesh())
    t = cells.topology
    he = np.arange(len(t.twin))
    inner = t.twin >= 0
    assert (t.twin[t.twin[inner]] == he[inner]).all()
    assert (t.prev[t.next] == he).all()
    assert (t.cell[t.next] == t.cell).all()
    # a half-edge ends where its twin starts
    assert (t.target[inner] == t.origin[t.twin[inner]]).all()
    # cells are convex and counter-clockwise
    for c in range(t.cell_count):
        rec = cells.record(c)
        n = len(rec.xs)
        for i in range(n):
            ax, ay = rec.xs[i - 1], rec.ys[i - 1]
            bx, by = rec.xs[i], rec.ys[i]
            cx, cy = rec.xs[(i + 1) % n], rec.ys[(i + 1) % n]
            assert (bx - ax) * (cy - by) - (by - ay) * (cx - bx) >= -1e-3 * math.hypot(
                bx - ax, by - ay) * math.hypot(cx - bx, cy - by) - 1e-6
        assert len({ln[:3] for ln in rec.lines}) <= MAX_CELL_LINES


@pytest.mark.parametrize("vertices, polygons, match", [
    ([(0, 0, 0), (1, 0, float("nan")), (0, 1, 0)], [(0, 1, 2)], "vertex 1"),
    ([(0, 0, 0), (1, 0, float("inf")), (0, 1, 0)], [(0, 1, 2)], "vertex 1"),
    ([(0, 0, 0), (1, 0, 0), (0, 1, 0)], [(0, 1, 3)], "polygon 0 uses vertex index 3"),
    ([(0, 0, 0), (1, 0, 0), (0, 1, 0)], [(0, 1, -1)], "polygon 0 uses vertex index -1"),
    ([(0, 0, 0), (1, 0, 0), (0, 1, 0)], [(0, 1, 2), (0, 1, 1, 2)], "polygon 1 repeats"),
    ([(0, 0, 0), (1, 0, 0), (0, 1, 0)], [(0, 1)], "polygon 0 has fewer than three"),
    ([(0, 0), (1, 0), (0, 1)], [(0, 1, 2)], r"\(V, 3\)"),
    ([(0, 0, 0), (1, 0, 0), (0, 1, 0)], [(0, 1.5, 2)], "polygon 0 is not a sequence of "
                                                       "integer vertex indices"),
    ([(0, 0, 0), (1, 0, 0), ("a", 1, 0)], [(0, 1, 2)], "array of numbers"),
    ([(0, 0, 0), (1, 0, 0), (0, 1, 0)], [5], "polygon 0 is not a sequence"),
])
def test_bad_scene_input_names_what_and_where(vertices, polygons, match):
    with pytest.raises(ValueError, match=match):
        navcell.SceneMesh(vertices, polygons)


def test_bad_object_ids():
    with pytest.raises(ValueError, match="object_ids"):
        navcell.SceneMesh([(0, 0, 0), (1, 0, 0), (0, 1, 0)], [(0, 1, 2)], object_ids=[1, 2])


@pytest.mark.parametrize("changes, name", [
    (dict(eye_height=2.0), "eye_height"), (dict(step_height=-0.1), "step_height"),
    (dict(step_height=1.8), "step_height"), (dict(max_slope=0), "max_slope"),
    (dict(max_slope=90), "max_slope"), (dict(radius=-1), "radius"),
    (dict(max_drop=-1), "max_drop"), (dict(clearance=float("nan")), "clearance"),
    (dict(leave_model="yes"), "leave_model"), (dict(radius=1e-6), "radius"),
    (dict(radius=0.9), "radius"), (dict(crouch_clearance=0.1), "crouch_clearance"),
    (dict(crouch_clearance=2.0), "crouch_clearance"),
])
def test_bad_avatar_names_the_parameter(changes, name):
    with pytest.raises(ValueError, match=name):
        navcell.Avatar(**changes)


def test_presets():
    # the core never crouches unless asked; the adult preset does (RULES.md rule 7)
    assert navcell.Avatar.preset("adult") == navcell.Avatar(crouch_clearance=1.2)
    assert navcell.Avatar().crouch_clearance is None
    assert navcell.Avatar.preset("child").crouch_clearance == 0.9
    assert navcell.Avatar.preset("wheelchair").crouch_clearance is None
    paper = navcell.Avatar.preset("paper")
    assert (paper.eye_height, paper.clearance, paper.step_height, paper.radius) == \
        (1.4, 1.4, 0.3, 0.0)
    child = navcell.Avatar.preset("child")
    assert (child.eye_height, child.clearance, child.step_height, child.radius) == \
        (1.0, 1.2, 0.2, 0.2)
    chair = navcell.Avatar.preset("wheelchair")
    assert (chair.eye_height, chair.clearance, chair.step_height, chair.radius) == \
        (1.2, 1.5, 0.02, 0.4)
    assert chair.max_slope == pytest.approx(4.8)
    with pytest.raises(ValueError, match="unknown avatar preset 'giant'"):
        navcell.Avatar.preset("giant")


def test_empty_scene_builds_and_places_outside():
    cells = navcell.build(navcell.SceneMesh(np.zeros((0, 3)), []))
    step = navcell.Walker(cells).place(1, 2)
    assert step.event == "outside" and step.face == -1
    assert cells.surfaces_at(0, 0) == []


def test_non_planar_quad_is_split_and_walkable():
    b = ground().face((0, 0, 0), (2, 0, 0.1), (2, 2, 0.0), (0, 2, 0.2))
    cells = navcell.build(b.mesh(), navcell.Avatar(radius=0))
    assert cells.stats()["faces"] == 2
    surfaces = cells.surfaces_at(1.0, 0.5)
    assert [f for f, _ in surfaces] == [0, 1]


def architectural_course():
    """Shapes as architectural exporters write them: a wall n-gon with a door cut out, an
    L-shaped floor n-gon, and a floor with a hole joined by a keyhole bridge."""
    b = SceneBuilder().floor(-10, -10, 10, 10)
    # a U-shaped vertical wall on x = 0: a door 1 m wide and 2.1 m high at y in [-0.5, 0.5]
    b.face((0, -4, 0), (0, -0.5, 0), (0, -0.5, 2.1), (0, 0.5, 2.1), (0, 0.5, 0), (0, 4, 0),
           (0, 4, 3), (0, -4, 3))
    # an L-shaped landing at 0.2
    b.face((2, -4, 0.2), (6, -4, 0.2), (6, -2, 0.2), (4, -2, 0.2), (4, 2, 0.2), (2, 2, 0.2))
    # a 4 x 4 platform at 0.25 with a 1 x 1 hole, as one keyhole polygon
    b.face((2, 4, 0.25), (6, 4, 0.25), (6, 8, 0.25), (2, 8, 0.25), (2, 6, 0.25),
           (3.5, 6, 0.25), (3.5, 6.5, 0.25), (4.5, 6.5, 0.25), (4.5, 5.5, 0.25),
           (3.5, 5.5, 0.25), (3.5, 6, 0.25), (2, 6, 0.25))
    return b.mesh()


def test_architectural_shapes_match_the_reference():
    from reference import Reference

    mesh = architectural_course()
    avatar = navcell.Avatar(radius=0)
    cells = navcell.build(mesh, avatar)
    ref = Reference(mesh.vertices, mesh.polygons, avatar)
    walker = navcell.Walker(cells)
    moves = [((-2, 0), (2.5, 0)), ((-2, 2), (2, 2)), ((-2, -0.45), (1, 0.3)),
             ((1, -3), (5, -3)), ((5, -3), (5, 0)), ((3, 0), (5, 1)),
             ((1, 6), (4, 6)), ((3, 7), (3.8, 4)), ((4, 7.5), (4, 6))]
    for start, target in moves:
        placed = walker.place(*start)
        z, face = ref.place(*start)
        assert placed.z == pytest.approx(z)
        got = walker.move(*target, slide=False)
        want = ref.move((*start, z, face), target)
        assert (got.x, got.y) == pytest.approx(want[:2], abs=0.01), (start, target)
        assert got.z == pytest.approx(want[2], abs=1e-3), (start, target)
        assert got.event == want[4], (start, target, got, want)
    # inside the hole the floor is the ground
    assert [f for f, _ in cells.surfaces_at(4, 6)] == [0]
    assert [f for f, _ in cells.surfaces_at(3, 7)] == [0, 3]


def test_walker_input_is_checked():
    cells = navcell.build(ground().mesh())
    walker = navcell.Walker(cells)
    with pytest.raises(RuntimeError, match="place the walker first"):
        walker.move(1, 1)
    with pytest.raises(ValueError, match="finite"):
        walker.place(float("nan"), 0)
    walker.place(0, 0)
    with pytest.raises(ValueError, match="finite"):
        walker.move(float("inf"), 0)
    with pytest.raises(TypeError, match="numbers"):
        walker.place("a", 0)
    assert walker.position == (0.0, 0.0, 0.0)


TRIANGLE = [(0, 0, 0), (1, 0, 0), (0, 1, 0)]


@pytest.fixture(scope="module")
def placed():
    walker = navcell.Walker(navcell.build(ground().mesh()))
    walker.place(0, 0)
    return walker


@pytest.mark.parametrize("call, kind, match", [
    (lambda w: w.move("2", 1), TypeError, "Walker.move: x must be a number"),
    (lambda w: w.move(1, None), TypeError, "Walker.move: y must be a number"),
    (lambda w: w.move(True, 0), TypeError, "x must be a number"),
    (lambda w: w.move(1 + 2j, 0), TypeError, "x must be a number"),
    (lambda w: w.move(1.7e308, 0), ValueError, "beyond what this structure's grid can "
                                               "represent"),
    (lambda w: w.move(-1e300, 1e300), ValueError, "beyond what this structure's grid"),
    (lambda w: w.move(float("nan"), 0), ValueError, "finite"),
    (lambda w: w.move(1, 1, slide="no"), TypeError, "slide must be True or False"),
    (lambda w: w.place(10 ** 400, 0), ValueError, "x = 1000.* is too large"),
    (lambda w: w.place(0, 0, 1e300), ValueError, "z must be a finite coordinate"),
    (lambda w: w.place(0, 0, "up"), TypeError, "z must be a number"),
])
def test_bad_walker_arguments_name_the_argument(placed, call, kind, match):
    before = placed.position
    with pytest.raises(kind, match=match) as info:
        call(placed)
    assert isinstance(info.value, ValueError)   # the API's promise, whatever the kind
    assert placed.position == before


def test_good_walker_arguments_of_other_number_types(placed):
    step = placed.move(np.float32(1.5), np.int64(1))
    assert (step.x, step.y) == pytest.approx((1.5, 1))
    assert placed.move(0, 0, slide=np.bool_(False)).x == 0


@pytest.mark.parametrize("call, kind, match", [
    (lambda: navcell.build(None), TypeError, "build: scene must be a navcell.SceneMesh"),
    (lambda: navcell.build("scene.obj"), TypeError, "scene must be a navcell.SceneMesh"),
    (lambda: navcell.build(ground().mesh(), "adult"), TypeError, "avatar must be"),
    (lambda: navcell.build(ground().mesh(), incremental="yes"), TypeError, "incremental"),
    (lambda: navcell.build(ground().mesh(), progress=5), TypeError, "progress"),
    (lambda: navcell.SceneMesh(np.array(TRIANGLE) + 1j, [(0, 1, 2)]), TypeError,
     "complex"),
    (lambda: navcell.SceneMesh([[True, False, True]] * 3, [(0, 1, 2)]), TypeError,
     "True/False"),
    (lambda: navcell.SceneMesh(None, []), TypeError, "vertices must be"),
    (lambda: navcell.SceneMesh(TRIANGLE, [[True, False, 2]]), TypeError, "polygon 0"),
    (lambda: navcell.SceneMesh(TRIANGLE, 5), TypeError, "polygons must be a sequence"),
    (lambda: navcell.SceneMesh(TRIANGLE, [(0, 1, 2)], np.array([2 ** 64 - 1], np.uint64)),
     ValueError, r"object_ids\[0\] = 18446744073709551615 does not fit int64"),
    (lambda: navcell.SceneMesh(TRIANGLE, [(0, 1, 2)], [2 ** 70]), ValueError,
     r"object_ids\[0\]"),
    (lambda: navcell.SceneMesh(TRIANGLE, [(0, 1, 2)], [1.5]), TypeError, "object_ids must "
                                                                         "be integers"),
    (lambda: navcell.SceneMesh([(-1e308, 0, 0), (1e308, 0, 0), (0, 1, 0)], [(0, 1, 2)]),
     ValueError, "vertex 0 .* beyond"),
    (lambda: navcell.SceneMesh([(1e12, 0, 0), (1e12 + 1, 0, 0), (1e12, 1, 0)], [(0, 1, 2)]),
     ValueError, "coarser than the snapping grid's unit"),
])
def test_bad_build_and_scene_arguments_name_the_argument(call, kind, match):
    with pytest.raises(kind, match=match) as info:
        call()
    assert isinstance(info.value, ValueError)


def test_uint64_ids_that_fit_are_kept():
    scene = navcell.SceneMesh(TRIANGLE, [(0, 1, 2)], np.array([7], np.uint64))
    assert scene.object_ids.tolist() == [7] and scene.object_ids.dtype == np.int64


def test_faces_smaller_than_the_grid_are_ignored_and_counted():
    """A face a fraction of a grid unit across has no area on the grid: it is not a piece
    (docs/FORMAT.md), and the CLI's bake line counts such faces."""
    b = ground()
    b.face((0, 0, 0.1), (1e-7, 0, 0.1), (0, 1e-7, 0.1))     # the grid unit is ~1.2e-6
    cells = navcell.build(b.mesh())
    assert cells.scene.face_count == 2
    assert sorted(set(cells.pieces.face.tolist())) == [0]


def test_a_patch_finds_the_facet_over_a_point_as_a_search_of_all_of_them_does():
    """A walkable patch of many facets (scanned ground) finds the facet over a point
    through squares of its facets' boxes, records made as they are met: the same facet
    as a search of all of them, small facets first (a point of the patch is in the
    biggest, last, if in no other), and off the patch the nearest."""
    cells = navcell.build(noisy_ground(np.random.default_rng(2), size=4.0),
                          navcell.Avatar())
    counts = np.diff(cells.pieces.piece_start)
    patch = cells.piece(int(np.argmax(counts)))
    assert patch.facet_count == counts.max() > 300
    rng = np.random.default_rng(7)
    x0, y0, x1, y1 = patch.box
    unit = cells.grid.scale
    # a metre square of the patch first, then anywhere, off it too (by up to 2 cm)
    near = rng.uniform((x0 + unit, y0 + unit), (x0 + 2 * unit, y0 + 2 * unit), (200, 2))
    made = len(cells._facet_objects)
    found = [patch.facet_at(x, y) for x, y in near.tolist()]
    assert len(cells._facet_objects) - made < patch.facet_count / 4
    anywhere = rng.uniform((x0 - 0.02 * unit, y0 - 0.02 * unit),
                           (x1 + 0.02 * unit, y1 + 0.02 * unit), (400, 2))
    found += [patch.facet_at(x, y) for x, y in anywhere.tolist()]
    points = np.concatenate([near, anywhere])
    facets = patch.facets
    for (x, y), got in zip(points.tolist(), found):
        over = [f for f in facets[:-1] if _inside(f.segments, x, y)]
        if over:
            want = over[0]
        elif _inside(facets[-1].segments, x, y):
            want = facets[-1]
        else:
            want = min(facets, key=lambda f: distance_to(f.segments, x, y))
        assert got is want, (x, y)
