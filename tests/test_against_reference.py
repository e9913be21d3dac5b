"""Random moves judged against the brute-force reference of RULES.md."""

import math

import numpy as np
import pytest
import reference
from meshes import (
    BUILT,
    REAL,
    RECAST,
    auditorium,
    loose_course,
    random_course,
    read_obj,
    wall_course,
)
from reference import Reference

import navcell
from navcell.scenes import SceneBuilder


def judge(mesh, avatar, starts, rng, length=(0.2, 4.0), tol_xy=0.01):
    cells = navcell.build(mesh, avatar)
    ref = Reference(mesh.vertices, mesh.polygons, avatar)
    walker = navcell.Walker(cells)
    wrong = []
    for x, y in starts:
        placed = walker.place(x, y)
        z, face = ref.place(x, y)
        assert placed.z == pytest.approx(z, abs=1e-3)
        angle = rng.uniform(0, 2 * math.pi)
        dist = rng.uniform(*length)
        tx, ty = x + dist * math.cos(angle), y + dist * math.sin(angle)
        got = walker.move(tx, ty, slide=False)
        want = ref.move((x, y, z, face), (tx, ty))
        if (math.hypot(got.x - want.x, got.y - want.y) > tol_xy
                or abs(got.z - want.z) > 1e-3 or got.event != want.event
                or abs(got.eye - want.eye) > 1e-3):
            wrong.append((x, y, tx, ty, got, want))
    return wrong


@pytest.mark.parametrize("seed", range(8))
def test_random_courses_radius_zero(seed):
    rng = np.random.default_rng(seed)
    mesh = random_course(rng)
    starts = rng.uniform(0.2, 11.8, (12, 2))
    wrong = judge(mesh, navcell.Avatar(radius=0), starts, rng)
    assert not wrong


@pytest.mark.parametrize("avatar", [navcell.Avatar(radius=0), navcell.Avatar()],
                         ids=["radius 0", "radius 0.25"])
@pytest.mark.parametrize("seed", range(3))
def test_loose_platforms(seed, avatar):
    """Onto, off and under small pieces that are in no cell: the point meets their outlines
    inside cells, the body finds them in the index."""
    rng = np.random.default_rng(300 + seed)
    mesh = loose_course(rng, sides=True)
    pieces = navcell.build(mesh, avatar).pieces
    assert pieces.loose.sum() >= 10
    starts = rng.uniform(0.2, 7.8, (16, 2))
    wrong = judge(mesh, avatar, starts, rng, tol_xy=0.01 if avatar.radius == 0 else 0.03)
    assert not wrong


@pytest.mark.parametrize("avatar", [navcell.Avatar(radius=0), navcell.Avatar()],
                         ids=["radius 0", "radius 0.25"])
@pytest.mark.parametrize("seed", range(4))
def test_walls_out_of_the_cells(seed, avatar):
    """Walls are in no cell: the point meets them where its move crosses their segments,
    on a slab's edge as on the edge itself, and from one cell into the next."""
    rng = np.random.default_rng(400 + seed)
    mesh = wall_course(rng)
    starts = rng.uniform(0.2, 7.8, (24, 2))
    wrong = judge(mesh, avatar, starts, rng, tol_xy=0.01 if avatar.radius == 0 else 0.03)
    assert not wrong


@pytest.mark.parametrize("seed", range(4))
def test_random_courses_with_radius(seed):
    rng = np.random.default_rng(100 + seed)
    mesh = random_course(rng)
    starts = rng.uniform(0.2, 11.8, (8, 2))
    # the reference samples the body's disk, so it finds contacts up to ~2 cm late
    wrong = judge(mesh, navcell.Avatar(), starts, rng, tol_xy=0.03)
    assert not wrong


@pytest.mark.parametrize("seed", range(3))
def test_random_courses_crouching(seed):
    # beams from 0.6 to 1.9 m: the adult crouches under some, is stopped by others
    rng = np.random.default_rng(200 + seed)
    mesh = random_course(rng)
    starts = rng.uniform(0.2, 11.8, (12, 2))
    wrong = judge(mesh, navcell.Avatar.preset("adult"), starts, rng, tol_xy=0.03)
    assert not wrong


def test_crouched_at_its_start_by_a_slope_at_the_rim_the_body_walks_away_uncrouched():
    # placed with a sloped face's low edge exactly at the rim of its radius, the
    # child is crouched there (eye 0.7); a millimetre on, nothing is within its radius,
    # so its move up onto a platform is 'stepped', not 'crouched' (it was: on its own
    # floor the body was taken to be crouched just past the start)
    mesh = random_course(np.random.default_rng(225))
    got, want = one_move(mesh, navcell.Avatar.preset("child"),
                         (1.8857814356952818, 2.9933110345507723),
                         (2.97165414845961, 4.176330435583685))
    assert got.event == want.event == "stepped"
    assert got.eye == want.eye == 1.0


@pytest.mark.parametrize("target", [1.6, 2.4], ids=["down", "up"])
def test_a_foot_reaching_more_than_a_step_up_its_own_slope_neither_steps_nor_falls(target):
    # a step of 5 mm over a foot of 5 cm on a slope of 0.3 (two faces of one plane): the
    # foot reaches 15 mm over the axis on the face it is placed on, and a move stands it
    # a step up; measured from that reach, a move down or up the slope was a fall
    mesh = SceneBuilder().ramp(0, 0, 2, 2, 0, 0.6).ramp(2, 0, 4, 2, 0.6, 1.2).mesh()
    got, want = one_move(mesh, navcell.Avatar(step_height=0.005, radius=0.05), (1.9, 1.0),
                         (target, 1.0))
    assert got.event == want.event == "moved"
    assert got.z == pytest.approx(want.z, abs=1e-3)


@pytest.mark.parametrize("preset", ["wheelchair", "child", None])
@pytest.mark.parametrize("seed", [0, 2])
def test_a_raked_auditorium(preset, seed):
    # random moves down the aisles' ramps past the rows' edges and seats, onto the stage's
    # steps, under the balcony (where b down a slope and the band across a jump of b_r were
    # found wrong: tests further down pin those down)
    rng = np.random.default_rng(500 + seed)
    starts = np.column_stack([rng.uniform(-1.5, 17.5, 30), rng.uniform(-5.5, 8.0, 30)])
    avatar = navcell.Avatar.preset(preset) if preset else navcell.Avatar()
    assert not judge(auditorium(), avatar, starts, rng, tol_xy=0.03)


@pytest.mark.parametrize("name", ["nav_test.obj", "dungeon.obj", "undulating.obj"])
def test_recast_levels(name):
    mesh = read_obj(RECAST / name)
    rng = np.random.default_rng(7)
    avatar = navcell.Avatar(radius=0, step_height=0.5)
    cells = navcell.build(mesh, avatar)
    stats = cells.stats()
    assert stats["cells"] > 0 and stats["faces"] == mesh.face_count
    lo = mesh.vertices[:, :2].min(axis=0)
    hi = mesh.vertices[:, :2].max(axis=0)
    starts = []
    while len(starts) < 10:
        x, y = rng.uniform(lo, hi)
        if cells.surfaces_at(x, y):
            starts.append((x, y))
    wrong = judge(mesh, avatar, starts, rng, length=(0.2, 2.0))
    assert len(wrong) <= 1, wrong


def one_move(mesh, avatar, start, target, z=None):
    """(the walker's step, the reference's move) of one straight move from ``start``, both
    placed there as ``place(x, y, z)`` places them."""
    walker = navcell.Walker(navcell.build(mesh, avatar))
    ref = Reference(mesh.vertices, mesh.polygons, avatar)
    walker.place(*start, z)
    got = walker.move(*target, slide=False)
    floor, face = ref.place(*start, z)
    return got, ref.move((*start, floor, face), target)


def mesh_of(faces):
    """A mesh of ``faces`` (lists of (x, y, z))."""
    b = SceneBuilder()
    for face in faces:
        b.face(*face)
    return b.mesh()


def turned_mesh(faces, turn):
    """A mesh of ``faces`` turned by ``turn`` radians about the origin, and the turn as a
    function of (x, y)."""
    c, s = math.cos(turn), math.sin(turn)

    def turned(x, y):
        return c * x - s * y, s * x + c * y

    return mesh_of([[(*turned(x, y), z) for x, y, z in face] for face in faces]), turned


def test_a_held_part_is_judged_in_the_band_where_the_body_is():
    # on the dungeon's sloped floor, 5 cm from a steep face's part in the band, walking
    # down and away: the floor sinks, the band with it, and the face's part in it comes
    # 0.25 mm nearer in the first 4 mm (then recedes): stopped at once
    start = (18.1961, 89.8266)
    got, want = one_move(read_obj(RECAST / "dungeon.obj"), navcell.Avatar(), start,
                         (18.0328, 87.3598))
    assert (got.event, got.blocked_by) == (want.event, want.blocked_by) == ("blocked", 8973)
    assert math.hypot(got.x - start[0], got.y - start[1]) < 1e-3


def test_a_held_face_meets_the_band_a_threshold_leaving_the_radius_lowers():
    # beside a door: the body is inside its radius of a wall whose face is two triangles
    # (cut along the diagonal) and of the door's threshold, 2 cm high; walking away from
    # the wall, the threshold leaves the radius after 1.7 cm and b_r drops by its height:
    # the lower triangle's part in the band reaches 2 cm further and comes nearer. The
    # looks (6 cm apart) saw only b_r's 2 cm change, which level floor cannot make
    b = SceneBuilder()
    b.floor(0, 0, 8, 8)
    b.new_object().box(2.5, 4.9, 3.4, 5.1, 0, 0.02)
    b.new_object()
    b.face((3.4, 4.9, 0), (6, 4.9, 0), (6, 4.9, 2.6))
    b.face((3.4, 4.9, 0), (6, 4.9, 2.6), (3.4, 4.9, 2.6))
    b.face((3.4, 5.1, 0), (3.4, 4.9, 0), (3.4, 4.9, 2.6), (3.4, 5.1, 2.6))
    b.face((3.4, 4.9, 2.6), (6, 4.9, 2.6), (6, 5.1, 2.6), (3.4, 5.1, 2.6))
    got, want = one_move(b.mesh(), navcell.Avatar(), (3.6281, 4.8258), (4.2166, 2.7218))
    assert (got.event, got.blocked_by) == (want.event, want.blocked_by) == ("blocked", 6)
    assert math.hypot(got.x - want.x, got.y - want.y) < 0.01


def test_a_face_that_held_the_body_and_left_its_reach_stops_it_like_any_other():
    # beside a stair's foot: a child is inside its radius of the stringer (its lower edge
    # rising from the floor) and of the first tread, 18 cm high, which raises its band.
    # Walking away, the stringer leaves the radius (it holds the body no more), then the
    # tread does, the band drops, and the stringer's lower part is in it within the
    # radius again: stopped there, 13 cm on, as by any other face
    b = SceneBuilder()
    b.floor(-2, 5, 3, 9)
    b.new_object().box(1.17, 6.6, 1.44, 7.6, 0, 0.1765)
    b.new_object().face((1.1, 6.55, 0), (5.28, 6.55, 2.7), (5.28, 6.55, 3.05), (1.1, 6.55, 0.35))
    got, want = one_move(b.mesh(), navcell.Avatar.preset("child"), (1.1063, 6.6710),
                         (0.6866, 6.7343))
    assert (got.event, got.blocked_by) == (want.event, want.blocked_by) == ("blocked", 6)
    assert math.hypot(got.x - want.x, got.y - want.y) < 0.01


def test_a_floor_the_foot_reaches_only_between_two_looks_is_stood_on():
    # where a stair's winders meet: the body is on the last straight tread, 7 cm from the
    # winders' corner, its foot over the first winder (a step up), and from there within
    # a step of the second, which it reaches for the first 3.6 cm of its way. Up there
    # the fourth winder is under the knee (it held the body no more); back on the first,
    # the fourth is in the band within the radius again, and stops the body 4 cm on
    rise = 3.0 / 16
    b = SceneBuilder()
    b.floor(-3, -3, 4, 3)
    b.new_object().box(0, -0.03, 1.0, 0.26, 12 * rise - 0.04, 12 * rise, bottom=True)
    for k in range(4):
        a0, a1 = -math.pi / 2 * k / 4, -math.pi / 2 * (k + 1) / 4
        corner = [(0, 0), (math.cos(a0), math.sin(a0)), (math.cos(a1), math.sin(a1))]
        b.new_object()
        b.face(*[(x, y, (13 + k) * rise) for x, y in corner])
        b.face(*[(x, y, (13 + k) * rise - 0.04) for x, y in reversed(corner)])
    got, want = one_move(b.mesh(), navcell.Avatar(), (0.0706, 0.0072), (2.4306, 0.167))
    assert (got.event, got.blocked_by) == (want.event, want.blocked_by) == ("blocked", 13)
    assert math.hypot(got.x - want.x, got.y - want.y) < 0.01


@pytest.mark.parametrize("preset", ["default", "adult"])
@pytest.mark.parametrize("turn", [0.0, 0.7312])
@pytest.mark.parametrize("target", [(1.45, 0.33), (1.4, 0.6), (1.3, 2.2)])
def test_up_a_slope_the_foot_steps_onto_what_is_within_a_step_of_the_floor_under_it(
        turn, target, preset):
    # a roof 44 degrees steep and 0.38 thick (the recast4j house's): placed on its
    # underside, under the axis, the body stands there; walking up, the floor just before
    # each point is what the foot reaches of the underside there (4.8 cm higher up the
    # slope), and the top is within a step of that at once. A long move once reckoned the
    # step from the floor at the look before, a quarter radius back and 6 cm lower, and
    # walked the whole way on the underside. The adult, crouched under the top where it
    # was placed, is up on it at once: the move steps, it is not crouched
    def height(x, y, lift=0.0):
        return 0.96 * y + 1.0 + lift

    underside, top = ((0, 0), (0, 3), (3, 3), (3, 0)), ((0, 0), (3, 0), (3, 3), (0, 3))
    mesh, turned = turned_mesh([[(x, y, 0) for x, y in ((-2, -2), (5, -2), (5, 5), (-2, 5))],
                                [(x, y, height(x, y)) for x, y in underside],
                                [(x, y, height(x, y, 0.38)) for x, y in top]], turn)
    avatar = navcell.Avatar() if preset == "default" else navcell.Avatar.preset(preset)
    got, want = one_move(mesh, avatar, turned(1.5, 0.3), turned(*target), height(1.5, 0.3))
    assert (got.event, got.face) == (want.event, want.face) == ("stepped", 2)
    assert (got.x, got.y) == pytest.approx(turned(*target))
    assert got.z == pytest.approx(want.z, abs=1e-3)


@pytest.mark.parametrize("turn", [0.0, 0.7312])
@pytest.mark.parametrize("gap", [5e-6, 2e-4])
def test_off_a_slab_s_side_the_body_falls_past_an_underside_a_hair_wider(gap, turn):
    # nav_test's ramps are slabs whose underside's edge is a few micrometres past the
    # top's, under a side wall between them: walking off the side, the foot is over the
    # underside alone for a few micrometres of the way. Stood on there, the wall is in
    # the band and stops the body inside the slab; it falls past to the ground
    e = 2.0 + gap
    mesh, turned = turned_mesh([[(x, y, 0) for x, y in ((-3, -3), (6, -3), (6, 6), (-3, 6))],
                                [(x, y, 3.0) for x, y in ((0, 0), (2, 0), (2, 3), (0, 3))],
                                [(x, y, 2.0) for x, y in ((0, 0), (0, 3), (e, 3), (e, 0))],
                                [(2, 0, 3.0), (2, 3, 3.0), (e, 3, 2.0), (e, 0, 2.0)]], turn)
    got, want = one_move(mesh, navcell.Avatar.preset("child"), turned(1.5, 1.2),
                         turned(3.0, 1.9), 3.0)
    assert (got.event, got.face) == (want.event, want.face) == ("fell", 0)
    assert (got.x, got.y) == pytest.approx(turned(3.0, 1.9))


@pytest.mark.parametrize("top", [0.0, 0.006, 0.012, 0.02, 0.026, 0.034, 0.044])
def test_down_a_ramp_the_band_starts_from_the_floor_where_the_body_is(top):
    # a wheelchair (a 2 cm step, radius 0.4) rolling down a 1:12 ramp past a block whose
    # level top is ``top`` over the ramp where the block begins: going down, the top is
    # ever higher over the floor, and it stops the body where it is over b_r's knee. The
    # floor just before each point is the floor there: the look a quarter radius back is
    # 8 mm higher, and taken as the band's base it let the body on by up to 10 cm
    b = SceneBuilder().ramp(0, -2, 6, 2, 0.5, 0.0)
    b.new_object().box(3.0, 0.3, 4.5, 0.6, -0.1, 0.25 + top)
    got, want = one_move(b.mesh(), navcell.Avatar.preset("wheelchair"), (0.5, 0.0), (5.5, 0.0))
    assert (got.event, got.blocked_by) == (want.event, want.blocked_by) == ("blocked", 1)
    assert abs(got.x - want.x) < 0.005


def test_a_stop_across_a_jump_of_b_r_comes_before_the_stop_the_next_look_finds():
    # a child on a seating row 0.45 high beside an aisle ramping up 1:8 (its edge 0.2 to
    # 0.25 over the row here), walking onto the aisle under a handrail: the ramp's edge
    # comes within the radius 2 mm over a step up, in the band for the 1.3 mm before its
    # part within a step does (b_r jumps to it), and the next look is stopped by the
    # handrail over the head. The body stops at the ramp's edge, not under the handrail
    b = SceneBuilder()
    b.box(4.2, 0.0, 11.8, 4.5, -0.1, 0.45)
    b.new_object().face((11.8, -3, 0.0), (13.0, -3, 0.0), (13.0, 9, 1.5), (11.8, 9, 1.5))
    b.new_object()
    b.face((11.82, 0.0, 0.9), (11.87, 0.0, 0.9), (11.87, 9.0, 2.4))
    b.face((11.82, 0.0, 0.9), (11.87, 9.0, 2.4), (11.82, 9.0, 2.4))
    got, want = one_move(b.mesh(), navcell.Avatar.preset("child"), (11.539, 2.1331),
                         (12.8682, 3.9481))
    assert (got.event, got.blocked_by) == (want.event, want.blocked_by) == ("blocked", 5)
    assert math.hypot(got.x - want.x, got.y - want.y) < 0.005


@pytest.mark.parametrize("x", [1.0, 2.0, 3.0])
def test_off_a_roof_the_body_falls_before_a_beam_over_the_ground_comes_near(x):
    # walking off a roof 5 m up, its edge 31 cm before a beam 5.75 m over the ground: the
    # foot leaves the roof 1 cm before the beam comes within the radius, so the body is
    # down on the ground by then, and the beam is far over its head. The first look past
    # the edge is past both: with the roof's band there, the beam stopped the body at the
    # edge (found on a loft's eave)
    b = SceneBuilder()
    b.floor(-3, -3, 6, 9)
    b.new_object().box(0, 5.31, 4, 8, 4.9, 5.0)
    b.new_object().box(-1, 4.9, 5, 5.0, 5.75, 6.0, bottom=True)
    got, want = one_move(b.mesh(), navcell.Avatar(), (x, 5.6), (x + 0.3, 4.2))
    assert got.event == want.event == "fell"
    assert math.hypot(got.x - want.x, got.y - want.y) < 1e-6 and got.z == want.z == 0.0


def test_stopped_at_a_railing_the_body_stands_short_of_it_not_crouched():
    # an adult (who crouches) walks obliquely into a railing 1.2 m high: stopped where its
    # circle touches the railing, it stands a hair short of it, where nothing is within
    # the radius. On the touch itself the railing's top, at the rim, left 1.45 m under the
    # rounded head and crouched the eye to 1.25
    b = SceneBuilder().floor(-3, -3, 3, 3)
    b.new_object().box(-3, 1.0, 3, 1.1, 0.0, 1.2)
    got, want = one_move(b.mesh(), navcell.Avatar.preset("adult"), (-0.2572, 0.3707),
                         (-2.4116, 2.6112))
    assert (got.event, got.blocked_by) == (want.event, want.blocked_by) == ("blocked", 2)
    assert got.eye == want.eye == 1.6
    assert 1.0 - 0.25 - 1e-5 < got.y < 1.0 - 0.25


@pytest.mark.parametrize("placed", [0.0, 0.16])
def test_a_point_placed_in_a_box_set_on_a_box_steps_up_onto_the_highest_at_once(placed):
    # steps as overlapping boxes (each from its nosing back to the wall): placed on a top
    # inside the boxes above it, rule 1 at the move's first point takes the top within a
    # step, and from it the next (the paper avatar's point; the body's foot did already)
    b = SceneBuilder().floor(-1, -1, 5, 5)
    for k in range(3):
        b.new_object().box(0, k * 1.0, 4, 4, 0, 0.16 * (k + 1))
    got, want = one_move(b.mesh(), navcell.Avatar.preset("paper"), (1.0, 3.0), (3.0, 3.2),
                         placed)
    assert (got.event, got.z) == (want.event, pytest.approx(want.z)) == ("stepped", 0.48)


RAIL_STAIR = [  # an open-riser stair's two treads, a stringer, a handrail's face, ground
    [(5.0, 0.0, 0.0), (6.0, 1.0, 0.0), (5.0, 1.0, 0.0)],
    [(5.0, 1.0, 0.0), (6.0, 2.0, 0.0), (5.0, 2.0, 0.0)],
    [(4.35, 0.5, 2.4706), (4.64, 1.5, 2.4706), (4.35, 1.5, 2.4706)],
    [(4.61, 0.5, 2.6471), (4.9, 1.5, 2.6471), (4.61, 1.5, 2.6471)],
    [(4.61, 1.5, 2.6071), (4.9, 1.5, 2.6071), (4.9, 0.5, 2.6071)],
    [(4.61, 1.5, 2.6071), (4.9, 0.5, 2.6071), (4.61, 0.5, 2.6071)],
    [(0.8, 1.5, 0.25), (5.16, 1.54, 3.1), (0.8, 1.54, 0.25)],
    [(0.986, 1.52, 1.0972), (5.1478, 1.5075, 3.9179), (5.146, 1.52, 3.9207)]]


@pytest.mark.parametrize("turn", [0.0, 0.7312])
def test_a_rail_that_held_the_body_and_left_its_reach_stops_it_at_the_next_tread(turn):
    # a child on a tread with the handrail over its shoulder walks off across the stair:
    # the rail leaves its reach (rule 6: from there it is like anything else), then the
    # foot reaches the next tread, whose rise lifts the band into the rail: stopped on
    # the tread before, wherever the looks of the long move fall (the scene turned too)
    mesh, turned = turned_mesh(RAIL_STAIR, turn)
    start, target = turned(4.5296, 1.3692), turned(6.2204, 0.104)
    got, want = one_move(mesh, navcell.Avatar.preset("child"), start, target)
    assert (got.event, got.blocked_by) == (want.event, want.blocked_by) == ("blocked", 7)
    assert got.z == pytest.approx(want.z, abs=1e-3) and want.z == pytest.approx(2.4706)
    assert math.hypot(got.x - want.x, got.y - want.y) < 0.01


WALL_TOP_OVER_FLOOR = [  # 4 faces of a theatre turned by 0.7312 rad and moved 5 km
    [(5011.165604336741, -4989.983549541113, 0.0), (5011.314479061231, -4989.849996868327, 0.0),
     (5009.311188969454, -4987.61687600098, 0.0)],                      # a floor triangle
    [(4993.631056386002, -4992.900368775465, 4.643776413),              # a handrail's facet
     (5004.062604611864, -4983.563182885688, 4.643776413),
     (5004.052287100293, -4983.551681680503, 4.643776413)],
    [(5014.65329588086, -4993.571864980575, 6.0), (5014.8021706053505, -4993.43831230779, 6.0),
     (5000.31170560816, -4977.285404700637, 6.0)],                     # a wall's top
    [(5014.65329588086, -4993.571864980575, 6.0), (5000.31170560816, -4977.285404700637, 6.0),
     (5000.16283088367, -4977.418957373422, 6.0)]]


def test_the_point_walks_off_a_wall_top_onto_the_floor_whose_edge_is_on_its_edge():
    # the floor triangle's edge lies on the wall top's inner edge (1e-12 apart); snapped to
    # the grid (the handrail's facet 9 m away sets it), the two lie a third of a grid unit
    # apart and make a cell over nothing between them: the point walks across it and
    # falls to the floor (rule 1), as the reference does
    got, want = one_move(mesh_of(WALL_TOP_OVER_FLOOR), navcell.Avatar.preset("paper"),
                         (5011.1698, -4989.5696), (5009.0456, -4988.6920))
    assert got.z == want.z == 0.0
    assert math.hypot(got.x - want.x, got.y - want.y) < 0.01


@pytest.mark.parametrize("preset", ["default", "adult", "child"])
def test_stopped_at_a_drop_a_step_down_onto_a_strip_of_roof_before_it(preset):
    # on the house's roof, 0.18 m down from where the body walks lies a strip 2.2 mm wide
    # before the drop: the body steps down onto it and is stopped at its edge, as the
    # reference is. It stood on the upper roof, 0.18 m too high: the foot's circle left
    # the upper roof's outline, and the look a stop's precision (3 mm) past it was
    # stopped already
    avatar = navcell.Avatar() if preset == "default" else navcell.Avatar.preset(preset)
    got, want = one_move(read_obj(REAL / "recast4j_house.obj"), avatar,
                         (-9.33285146126701, 3.015247391311723), (-10.154562505502977,
                                                                  2.5887399371947506),
                         9.784853651730131)
    assert (got.event, got.blocked_by) == (want.event, want.blocked_by) == ("blocked", -1)
    assert got.z == pytest.approx(want.z, abs=1e-3)
    assert math.hypot(got.x - want.x, got.y - want.y) < 0.01


LEVEL_MOVES = [  # level, preset, start (x, y, z), target, event
    # two walkable triangles of one piece meet at a corner alone, the second 2.4 cm above
    # the first where the foot comes onto it (any change within a piece was a crease)
    ("dungeon", None, (19.73871668725589, 74.13306922011101, 23.494948248008996),
     (19.991012357171513, 72.75527972483327), "stepped"),
    # up a ramp, a landing comes under the foot 14 mm above the ramp and the ramp
    # overtakes it 33 mm on, between two looks (the walker saw the ramp at both)
    ("dungeon", None, (-12.576495586307145, 5.403681017904532, 1.404380386043018),
     (-13.506962847890028, 4.9090390961655155), "stepped"),
    # down the steep facets of one piece, over their outlines: the floor goes on (the
    # old facet's height taken at its outline's nearest point, not where the foot reaches
    # highest, made a 38 mm step)
    ("dungeon", None, (7.513768040027717, 5.071808080074854, 15.733072530837076),
     (6.621056882639824, 6.243647360271637), "moved"),
    # placed on one triangle of a fanned quad, the foot reaches higher on its other one:
    # the same face, no step (it was one of 5-7 mm)
    ("nav_test", None, (35.06540266498922, 39.69162871455751, 0.11288010475043424),
     (34.815255714184566, 39.943879734595555), "moved"),
    ("nav_test", None, (36.94126921888153, 2.357428515981365, -0.417295819696707),
     (38.26694457674118, 2.33182485580599), "moved"),
    # the child walks off a ledge 2.8 m high and lands with its side within the radius,
    # the free height 1.187 under its clearance for 4 cm (the looks that found where it
    # lands saw it, the next look was past it, and the move was 'fell')
    ("dungeon", "child", (29.207439435534642, 78.4264253377956, 22.14509885885587),
     (29.538775348451026, 78.51024226360533), "crouched"),
    # placed on a triangle of a sloped facet, the foot reaches higher on the next
    # triangle of the plane: the following face changes with the height (the walker
    # looked at facets, not faces)
    ("dungeon", "adult", (2.2152027114952553, 23.508746702329642, 16.92799657357471),
     (1.4677499057267709, 24.215403025291746), "stepped"),
    ("dungeon", "adult", (24.292869480719087, 2.173883059472317, 16.96149792817148),
     (24.42397770499486, 1.9441241156665376), "stepped"),
    # the point walks off a slab's edge past its side, a wall 5e-7 off vertical hanging
    # under the edge: judged from the slab, as a wall crossed at a floor's change is, it
    # is no wall the point falls against
    ("dungeon", "paper", (16.89941186912677, 42.67429309526679, 17.226534452596653),
     (16.57232396540922, 41.793356310039094), "fell"),
    # a parapet 6.6e-6 off vertical rises from the floor's edge, 11 m over the ground: a
    # wall, it stops the point (as a plane, crossed where the floor ends, it let it fall)
    ("nav_test", "paper", (6.680394296940811, 3.986645862663213, 8.360461636581324),
     (7.196054124445185, 3.1017285565987005), "blocked"),
]


@pytest.mark.parametrize("level, preset, start, target, event", LEVEL_MOVES)
def test_the_events_of_moves_on_the_recast_levels(level, preset, start, target, event):
    avatar = navcell.Avatar.preset(preset) if preset else navcell.Avatar()
    got, want = one_move(read_obj(RECAST / f"{level}.obj"), avatar, start[:2], target,
                         start[2])
    assert got.event == want.event == event
    assert got.z == pytest.approx(want.z, abs=1e-3)


def test_placed_in_a_roof_s_valley_the_child_climbs_the_floors_under_its_foot_at_once():
    # placed on a roof face, crouched under the face 27 cm up: the foot reaches one face
    # 9 cm up and from there another 17 cm more, a chain the body is on the top of as soon
    # as it moves (the reference stopped it at the start; the walker said 'crouched')
    start, toward = (6.036716769913578, 7.360392239619001), (6.279763096480473, 7.05734914323627)
    target = tuple(a + 0.02 * (b - a) for a, b in zip(start, toward))
    got, want = one_move(read_obj(REAL / "recast4j_house.obj"), navcell.Avatar.preset("child"),
                         start, target, 6.389356115374812)
    assert (got.event, got.face) == (want.event, want.face) == ("stepped", 2801)
    assert got.z == pytest.approx(want.z, abs=1e-3)
    assert got.eye == want.eye == 1.0


@pytest.mark.parametrize("start, target, face", [
    ((-0.27830780914403963, 17.049181774650894, 1.0756383604922288),
     (0.3672636152520401, 17.983965082851057), 36),
    ((1.5869685428483398, 17.71304768586594, 0.7441904830431494),
     (1.4177373477108384, 18.03548258492908), 38)])
def test_the_point_steps_onto_a_deck_coming_down_to_a_step_over_the_ramp_under_it(
        start, target, face):
    # on the bridge, the point walks down a ramp inside the band of the deck over it (held
    # there from the start); downhill the deck comes nearer, and where it is a step over
    # the ramp rule 1 stands the point on it (the walker stayed on the ramp, 28 cm lower)
    got, want = one_move(read_obj(REAL / "recast4j_bridge.obj"), navcell.Avatar.preset("paper"),
                         start[:2], target, start[2])
    assert (got.event, got.face) == (want.event, want.face) == ("stepped", face)
    assert got.z == pytest.approx(want.z, abs=1e-3)


HOUSE_STOPS = [  # preset, start (x, y, z), target, the faces that may stop the body
    # in a roof's valley, inside one roof face from the start, the axis passes for 12 mm
    # under the next (rule 3's band; rule 4's is a step higher, the roof within the radius
    # under the foot): the body walked on, and stepped up onto the other slope
    (None, (7.123000138070756, 7.239635875326876, 6.458436460189789),
     (7.123027807759859, 8.042110655018156), {2806}),
    # walls a hair off vertical (a gable's triangles, a window frame's), crossed by the
    # point through their projections in less than a grid unit (the frame's three within
    # a micrometre: which is met first is no matter): it walked through them
    ("paper", (5.805183286953286, -4.9956852839865995, 7.90178392712309),
     (5.264559201704661, -3.9764917646033706), {3332}),
    ("paper", (5.959008848852379, 2.6141266891538333, 6.278064773691099),
     (5.464508475190789, 2.8387400327581123), {3332, 3333}),
    ("paper", (-0.8133212525079347, 6.4578483343994915, 0.3006899501657217),
     (-0.8940239081464133, 7.86268803673622), {602, 603, 604})]


@pytest.mark.parametrize("preset, start, target, faces", HOUSE_STOPS)
def test_a_roof_face_over_the_axis_and_walls_a_hair_off_vertical_stop_the_body_in_the_house(
        preset, start, target, faces, monkeypatch):
    monkeypatch.setattr(reference, "SPACING", 5e-4)     # the stops are on the roof's slope
    avatar = navcell.Avatar.preset(preset) if preset else navcell.Avatar()
    got, want = one_move(read_obj(REAL / "recast4j_house.obj"), avatar, start[:2], target,
                         start[2])
    assert got.event == want.event == "blocked"
    assert {got.blocked_by, want.blocked_by} <= faces
    assert math.hypot(got.x - want.x, got.y - want.y) < 0.01
    assert got.z == pytest.approx(want.z, abs=1e-3)


def test_a_wheelchair_rolls_up_onto_a_level_top_exactly_a_step_over_its_floor():
    # 0.08 + 0.02 is 0.1 exactly, and the top is there, not at its corners' mean
    # (0.10000000000000002): on the knee, out of the open band; the body rolled up to its
    # radius of the top and stopped (an IFC duplex's sill beside a floor 2 cm lower)
    low, high = 0.08, 0.1
    faces = [[(0, 0, low), (4, 0, low), (4, 4, low), (0, 4, low)],
             [(2, 1, high), (3, 1, high), (3, 3, high)],
             [(2, 1, high), (3, 3, high), (2, 3, high)],
             [(2, 1, low), (2, 3, low), (2, 3, high), (2, 1, high)]]
    got, want = one_move(mesh_of(faces), navcell.Avatar.preset("wheelchair"), (0.5, 2.0),
                         (2.4, 2.0), low)
    assert (got.event, got.x, got.z) == (want.event, want.x, want.z) == ("stepped", 2.4, high)


@pytest.mark.parametrize("part", [0.25, 0.3, 1.0])
def test_a_sliver_the_axis_passes_under_between_two_looks_stops_the_body(part):
    # on the bridge, crouched between a ramp and the deck 0.43 m over it (held by the deck),
    # the axis passes for 3 mm under the sliver face joining the two: in rule 3's band,
    # under rule 4's (the deck is within the radius and a step up, so b_r is): the walker
    # stopped there only when a look fell on it (0.25), else walked on to the next face
    start, toward = (-2.337442020162868, -15.889201884557187), (-2.7404865252662693,
                                                                -15.556178052902613)
    target = tuple(a + part * (b - a) for a, b in zip(start, toward))
    got, want = one_move(read_obj(REAL / "recast4j_bridge.obj"), navcell.Avatar.preset("adult"),
                         start, target, 1.0676234356790317)
    assert (got.event, got.blocked_by) == (want.event, want.blocked_by) == ("blocked", 26)
    assert math.hypot(got.x - want.x, got.y - want.y) < 0.01
    assert got.z == pytest.approx(want.z, abs=1e-3)


@pytest.mark.parametrize("start, target", [
    # a floor's edge and that of a floor 10 m below are 3.8 micrometres apart, half its
    # grid unit: snapped, they make a cell over the lower floor alone
    ((9.940986048079989, 81.43716284459535, 24.98), (9.814804055113727, 82.15791847449994)),
    # a slab's underside, 0.35 m down, reaches 0.27 mm past its top's edge, a cell of its
    # own (SLIVER_FLOOR passes it over)
    ((7.521234548022544, 43.58003839926438, 15.853317995591725),
     (6.344588572350177, 44.17975963761985))])
def test_the_point_does_not_drop_into_a_sliver_between_a_floor_edge_and_one_below(
        start, target, monkeypatch):
    # on the dungeon, the point walking off the upper floor's edge fell into the sliver
    # and stopped at the lower floor's edge; it stops at the upper one's, as the
    # reference does (sampling every half millimetre: the upper floor slopes)
    monkeypatch.setattr(reference, "SPACING", 5e-4)
    got, want = one_move(read_obj(RECAST / "dungeon.obj"), navcell.Avatar.preset("paper"),
                         start[:2], target, start[2])
    assert (got.event, got.blocked_by) == (want.event, want.blocked_by) == ("blocked", -1)
    assert got.z == pytest.approx(want.z, abs=1e-3)
    assert math.hypot(got.x - want.x, got.y - want.y) < 0.01


@pytest.mark.parametrize("heading", [(-1.0, 0.0), (-1.5, -1.2)])
def test_a_child_walking_at_a_wall_leaning_in_stops_crouched_as_low_as_it_goes(heading):
    # a wall leaning 0.5 degrees into the room (from x = 0.1 at the floor to 0.1218 at
    # 2.5 m): the child's crouched band (to 0.9 - r = 0.7 at the rim) meets its face where
    # the face at 0.7 is r away, at x = 0.3061; the free height there is the crouch
    # clearance, and the eye the lowest, 0.7 (rule 7), rising 0.115 a millimetre back
    b = SceneBuilder().floor(-1, -2, 2, 2)
    b.face((0.1, -2, 0), (0.1, 2, 0), (0.1218, 2, 2.5), (0.1218, -2, 2.5))
    start = (1.0, 0.3)
    target = (start[0] + heading[0], start[1] + heading[1])
    got, want = one_move(b.mesh(), navcell.Avatar.preset("child"), start, target)
    assert got.event == want.event == "blocked"
    assert got.x == pytest.approx(0.1 + 0.0218 * 0.7 / 2.5 + 0.2, abs=1e-4)
    assert got.eye == pytest.approx(0.7, abs=1e-3)


POST_BESIDE_A_SPIRAL_STAIR = [  # treads, a handrail's facet, a post's top and side; turned
    [(4999.929644353941, -4999.902788462764, 0.75),
     (4999.413702944549, -4999.189903856335, 0.75),
     (4999.332236636074, -4999.2556263775505, 0.75)],
    [(4999.904932049232, -4999.926773742715, 0.8875),
     (4999.275892245989, -4999.310313142683, 0.8875),
     (4999.91310706996, -4999.917237576834, 0.8875)],
    [(4999.904932049232, -4999.926773742715, 0.9375),
     (4999.207767077154, -4999.389781189541, 0.9375),
     (4999.148321777169, -4999.475934922766, 0.9375)],
    [(4999.888049591906, -4999.95678997626, 1.125),
     (4999.067079933211, -4999.639916469574, 1.125),
     (4999.034551588877, -4999.739405745393, 1.125)],
    [(4999.27585427512, -4999.386007327506, 1.886817848),
     (4999.207465903549, -4999.485200478402, 1.9625),
     (4999.199750850565, -4999.487532341973, 1.949317848)],
    [(4999.223085906874, -4999.432318742969, 1.8375),
     (4999.2246181120445, -4999.404076003242, 1.8375),
     (4999.209730639595, -4999.41743127052, 1.8375)],
    [(4999.223085906874, -4999.432318742969, 0.9375),
     (4999.237973379322, -4999.41896347569, 1.8375),
     (4999.223085906874, -4999.432318742969, 1.8375)],
    [(4999.0023379815, -4999.813196639065, 2.66),
     (4995.663705332447, -4999.18806729901, 2.66),
     (4996.158653136836, -4998.744059074029, 2.66)],
    [(5000.957402333122, -4999.6629454469785, 2.66),
     (5003.573395924647, -4998.741982000652, 2.66),
     (5003.954674431175, -4999.167003315683, 2.66)],
]


def test_a_crouched_child_stopped_by_a_posts_side_stands_a_hair_from_its_snapped_top(
        monkeypatch):
    # the child walks until its radius touches the post's vertical edge; narrowed on for
    # its eye (crouched under the handrail), it stood at the touch, where the post's top,
    # snapped to the grid, lies within the radius: its eye 9 mm low (the reference looks
    # every 20 um: the eye changes fast there)
    monkeypatch.setattr(reference, "SPACING", 2e-5)
    start, target = (4999.6513926430625, -4999.572633366275), (4999.22730745267, -4999.590847469384)
    got, want = one_move(mesh_of(POST_BESIDE_A_SPIRAL_STAIR), navcell.Avatar.preset("child"),
                         start, target, 0.75)
    assert got.event == want.event == "blocked"
    assert math.hypot(got.x - want.x, got.y - want.y) < 1e-4
    assert got.eye == pytest.approx(want.eye, abs=1e-3)


@pytest.mark.parametrize("length", [0.36, 0.44, 0.5, 0.64, 0.9068])
def test_a_rail_a_millimetre_before_the_foot_leaves_a_plank_stops_the_body(length):
    # across a catwalk's 12 cm gap toward a round rail: the rail comes within the radius
    # at x = 12.839 (rule 4: stop), the foot leaves the plank at 12.84 (rule 5: a fall of
    # 2.96 m): stopped at the rail however far the target lies on the line
    b = SceneBuilder()
    b.face((12.0, 6.0, 0.0), (13.0, 6.0, 0.0), (13.0, 7.0, 0.0))
    b.face((12.42, 7.3, 2.96), (12.57, 7.3, 2.96), (12.57, 6.5, 2.96))
    b.face((12.64, 7.3, 2.96), (12.79, 7.3, 2.96), (12.79, 6.5, 2.96))
    b.face((12.64, 7.3, 2.96), (12.79, 6.5, 2.96), (12.64, 6.5, 2.96))
    b.face((1.0, 6.505, 4.0), (14.5, 6.5017, 4.0125), (14.5, 6.505, 4.0))
    start, heading = (12.527705775745524, 6.897497359543205), (0.909336, -0.416074)
    target = (start[0] + length * heading[0], start[1] + length * heading[1])
    got, want = one_move(b.mesh(), navcell.Avatar(), start, target)
    assert (got.event, got.blocked_by, want.event, want.blocked_by) == ("blocked", 4) * 2
    assert math.hypot(got.x - want.x, got.y - want.y) < 0.01 and got.z == pytest.approx(2.96)


PEW = [  # the ground, a pew back's 3 cm top (two triangles) and its tilted back, a wall
    [(7.0, 13.0, 0.0), (8.0, 13.0, 0.0), (8.0, 14.0, 0.0)],
    [(6.7, 12.98, 0.46), (9.8, 13.0664, 0.95), (6.7, 13.0664, 0.95)],
    [(9.8, 13.0364, 0.95), (6.7, 13.0364, 0.95), (6.7, 13.0664, 0.95)],
    [(9.8, 13.0364, 0.95), (6.7, 13.0664, 0.95), (9.8, 13.0664, 0.95)],
    [(0.0, 24.0, 0.0), (0.0, 0.0, 6.0), (0.0, 24.0, 6.0)]]


@pytest.mark.parametrize("turn", [0.0, 0.7312])
def test_a_point_off_a_top_whose_edge_a_tilted_face_shares_falls_and_walks_on(turn):
    # the paper avatar's point walks off a pew back's top at a slant: the back's tilted
    # face meets the top at its edge, its outline not snapped to the grid as the top's
    # is, so the two lie apart by up to a grid unit, more along the move: nothing stops
    # the point there (the face is over no point past the edge), however it is turned
    mesh, turned = turned_mesh(PEW, turn)
    start, target = turned(7.4816, 13.0535), turned(10.3185, 13.7004)
    got, want = one_move(mesh, navcell.Avatar.preset("paper"), start, target, 0.95)
    assert (got.event, got.blocked_by) == (want.event, want.blocked_by) == ("blocked", -1)
    assert math.hypot(got.x - want.x, got.y - want.y) < 0.01 and got.z == want.z == 0.0


def test_stopped_aslant_at_a_block_s_corner_the_body_stands_clear_of_it_not_crouched():
    # an adult walks past the vertical edge of a block 1.44 m high at a slant: stopped
    # where its circle reaches the edge (rule 4), it stands a hair away from it (not a hair
    # back along its way, which aslant is a tenth of that away): nothing is within its
    # radius, so nothing crouches it (rule 7)
    b = SceneBuilder().floor(6, 1, 11, 6).new_object().box(8, 2.12, 9, 3.12, 0, 1.44)
    got, want = one_move(b.mesh(), navcell.Avatar.preset("adult"), (7.7952, 3.2847),
                         (10.975, 5.2835))
    assert (got.event, want.event) == ("blocked", "blocked")
    assert got.eye == want.eye == 1.6
    assert math.hypot(got.x - 8, got.y - 3.12) > 0.25 + 1e-6


def test_stopped_at_a_seat_s_side_the_body_is_not_crouched_by_its_snapped_top():
    # a child walks into a pew's seat 0.73 m high (in its band: rule 4 stops the body at
    # the seat's side): the seat's top is walkable, its outline snapped to the grid, here
    # a unit nearer than the side's; stood a micrometre from the side, the body had the
    # top within its radius, at its rim, and crouched (rule 7), though nothing is
    mesh = read_obj(BUILT / "pews_turned.obj", y_up=False)
    start, target = (4990.975522095898, -4985.022079961798), (4993.209686687859, -4984.66475515377)
    avatar = navcell.Avatar.preset("child")
    got, want = one_move(mesh, avatar, start, target, 0.0)
    assert (got.event, want.event) == ("blocked", "blocked")
    assert math.hypot(got.x - want.x, got.y - want.y) < 0.01
    assert got.eye == want.eye == avatar.eye_height
