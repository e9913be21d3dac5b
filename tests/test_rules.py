"""One small scene per rule of RULES.md, walked in 60 Hz frames like the walk operator."""

import math

import pytest
from walking import frames, rises, walker_on

import navcell
from navcell.scenes import SceneBuilder
from navcell.walker import REFINE

AVATARS = {"paper": navcell.Avatar.preset("paper"), "adult": navcell.Avatar()}


def ground(size=20):
    return SceneBuilder().floor(-size, -size, size, size)


@pytest.mark.parametrize("name", AVATARS)
def test_stairs_climb_one_step_at_a_time(name):
    b = ground().stairs(0, -0.6, 1.2, 10, 0.17, 0.28)
    b.box(2.8, -0.6, 5, 0.6, 0, 1.7)
    w = walker_on(b, (-2, 0), avatar=AVATARS[name])
    steps = frames(w, (4.5, 0))
    assert steps[-1].event != "blocked"
    assert w.position[2] == pytest.approx(1.7, abs=1e-6)
    assert max(rises(steps, 0.0)) <= 0.17 + 1e-9
    assert any(s.event == "stepped" for s in steps)
    assert w.position[0] == pytest.approx(4.5, abs=1e-6)


def test_stairs_down_fall_one_step_at_a_time():
    b = ground().stairs(0, -0.6, 1.2, 10, 0.17, 0.28)
    w = walker_on(b, (2.7, 0, 2.0))
    assert w.position[2] == pytest.approx(1.7)
    steps = frames(w, (-2, 0))
    assert w.position[2] == pytest.approx(0.0)
    assert min(rises(steps, 1.7)) >= -0.17 - 1e-9
    assert any(s.event == "fell" for s in steps)


def test_a_ledge_side_a_hair_past_its_edge_lets_the_point_drop():
    """A ledge's side 40 micrometres (10 grid units) past the floor's edge, as exports
    leave them: the point falls off the edge, and the side, met at once from down there,
    does not stop it (it is the edge's own wall, as if on the edge's line)."""
    b = ground().floor(0, -1, 3, 1, z=0.5).wall(3 + 4e-5, -1, 3 + 4e-5, 1, 0, 0.5)
    w = walker_on(b, (2, 0, 0.5), avatar=AVATARS["paper"])
    step = w.move(3.5, 0, slide=False)
    assert (step.event, step.x, step.z) == ("fell", pytest.approx(3.5), pytest.approx(0.0))


def test_riser_higher_than_step_blocks():
    b = ground().box(0, -1, 2, 1, 0, 0.4)
    w = walker_on(b, (-2, 0), radius=0)
    steps = frames(w, (1, 0))
    assert steps[-1].event == "blocked"
    assert w.position[0] == pytest.approx(0.0, abs=1e-5)
    assert steps[-1].blocked_by in (1, 2, 3, 4, 5)


def test_curb_is_stepped_onto():
    b = ground().box(0, -5, 0.5, 5, 0, 0.15)
    w = walker_on(b, (-1, 0))
    steps = frames(w, (0.25, 0))
    assert w.position[2] == pytest.approx(0.15)
    assert [s.event for s in steps].count("stepped") == 1


def test_knee_high_block_stops_the_body_by_its_radius():
    b = ground().box(0, -1, 1, 1, 0, 0.5)
    w = walker_on(b, (-2, 0))
    steps = frames(w, (0.5, 0), slide=False)
    assert steps[-1].event == "blocked"
    assert w.position[0] == pytest.approx(-0.25, abs=0.002)


@pytest.mark.parametrize("start_y, angle", [(2.05, 160), (2.1, 180), (2.2, 200)])
def test_a_wall_end_keeps_the_radius(start_y, angle):
    # walking past the end of a wall at x = 0 (y up to 2) from beyond it: no frame may
    # bring the body closer than its radius to the wall's end
    b = ground().wall(0, -2, 0, 2, 0, 2.5)
    w = walker_on(b, (0.3, start_y))
    heading = math.radians(angle)
    steps = frames(w, (0.3 + 2 * math.cos(heading), start_y + 2 * math.sin(heading)),
                   slide=False)
    closest = min(math.hypot(s.x, max(s.y - 2, 0.0)) for s in steps)
    assert closest > 0.25 - 1e-4
    assert steps[-1].event == "blocked"


def test_door_with_lintel_passes_and_low_lintel_blocks():
    def door(lintel):
        b = ground()
        b.wall(0, -5, 0, -0.5, 0, 3).wall(0, 0.5, 0, 5, 0, 3).wall(0, -0.5, 0, 0.5, lintel, 3)
        return b

    w = walker_on(door(2.1), (-2, 0))
    frames(w, (2, 0))
    assert w.position[0] == pytest.approx(2.0)
    w = walker_on(door(1.5), (-2, 0), radius=0)
    steps = frames(w, (2, 0))
    assert steps[-1].event == "blocked" and w.position[0] == pytest.approx(0.0, abs=1e-5)
    w = walker_on(door(1.5), (-2, 0), avatar=navcell.Avatar.preset("child"))
    frames(w, (2, 0))
    assert w.position[0] == pytest.approx(2.0)


def test_low_beam_blocks_adult_not_child():
    b = ground().box(-0.1, -5, 0.1, 5, 1.5, 1.7, bottom=True)
    w = walker_on(b, (-2, 0), radius=0)
    steps = frames(w, (2, 0))
    assert steps[-1].event == "blocked"
    assert w.position[0] == pytest.approx(-0.1, abs=1e-5)
    w = walker_on(b, (-2, 0), avatar=navcell.Avatar.preset("child"))
    frames(w, (2, 0))
    assert w.position[0] == pytest.approx(2.0)


def test_table_top_blocks():
    b = ground().box(0, -0.5, 1.5, 0.5, 0.72, 0.76, bottom=True)
    w = walker_on(b, (-2, 0), radius=0)
    steps = frames(w, (1, 0), slide=False)
    assert steps[-1].event == "blocked" and steps[-1].blocked_by >= 1
    assert w.position[0] == pytest.approx(0.0, abs=1e-5)


def test_gentle_ramp_climbs_steep_ramp_blocks():
    gentle = ground().ramp(0, -1, 4, 1, 0, 4 * math.tan(math.radians(10)))
    w = walker_on(gentle, (-1, 0))
    frames(w, (3.9, 0))
    # rule 5: the feet stand on the highest point the foot's disk (radius 0.05) reaches
    assert w.position[2] == pytest.approx(3.95 * math.tan(math.radians(10)), abs=1e-6)
    steep = ground().ramp(0, -1, 1, 1, 0, math.tan(math.radians(60)))
    w = walker_on(steep, (-1, 0), radius=0)
    steps = frames(w, (0.9, 0))
    assert steps[-1].event == "blocked"
    # the steep face is stepped over below the knee, then blocks
    assert w.position[0] == pytest.approx(0.3 / math.tan(math.radians(60)), abs=1e-4)


def test_wheelchair_takes_1_in_12_not_1_in_8():
    for slope, passes in ((1 / 12, True), (1 / 8, False)):
        b = ground().ramp(0, -1, 4, 1, 0, 4 * slope).box(4, -1, 6, 1, 0, 4 * slope)
        w = walker_on(b, (-1, 0), avatar=navcell.Avatar.preset("wheelchair").replaced(radius=0))
        frames(w, (5, 0))
        assert (w.position[0] == pytest.approx(5.0)) == passes


def test_bridge_walked_over_and_under():
    b = ground()
    b.ramp(-4, -1, 0, 1, 0, 3).box(0, -1, 6, 1, 2.8, 3, bottom=True).ramp(6, -1, 10, 1, 3, 0)
    over = walker_on(b, (-5, 0))
    steps = frames(over, (3, 0))
    assert over.position[2] == pytest.approx(3.0)
    assert steps[-1].event != "blocked"
    under = walker_on(b, (3, -5))
    frames(under, (3, 5))
    assert under.position == pytest.approx((3, 5, 0))
    on_top = walker_on(b, (3, 0, 3))
    assert on_top.position[2] == pytest.approx(3.0)


def test_sloped_ceiling_stops_where_headroom_ends():
    # a ceiling falling from 3.0 at x=0 to 1.0 at x=4: height 1.8 at x=2.4
    b = ground().face((0, -5, 3.0), (0, 5, 3.0), (4, 5, 1.0), (4, -5, 1.0))
    w = walker_on(b, (-1, 0), radius=0)
    steps = frames(w, (4, 0))
    assert steps[-1].event == "blocked"
    assert w.position[0] == pytest.approx(2.4, abs=1e-4)


def test_sloped_ceiling_with_radius_stops_where_the_rounded_head_touches():
    b = ground().face((0, -5, 3.0), (0, 5, 3.0), (4, 5, 1.0), (4, -5, 1.0))
    w = walker_on(b, (-1, 0))
    frames(w, (4, 0), slide=False)
    # rule 4: the head is a sphere of the radius, centred at clearance - radius = 1.55;
    # it touches the ceiling z = 3 - x / 2 where (x / 2 + 1.55 - 3) / sqrt(5 / 4) = -0.25
    touch = 2 * (1.45 - 0.25 * math.sqrt(1.25))
    # short of it by at most the precision a stop is pinned to on a level floor
    assert touch - REFINE <= w.position[0] <= touch
    # a flat-topped cylinder would have stopped a radius before the ceiling's 1.8 m line
    assert w.position[0] > 2.4 - 0.25 + 0.1


def test_a_body_under_a_steep_ceiling_is_held_by_where_it_comes_down():
    """Rule 6 holds a body by the part in its band: a ceiling z = 1.8 + 1.2 (x - 5), too
    steep to walk, clears the head over the axis at x = 5.1 (1.92) but comes down into the
    rounded head about 0.2 toward -x. The body walks uphill, away from it, but not a
    millimetre downhill (by the whole face's distance, 0 over it, it walked on under it)."""
    ceiling = ground().face((3.6, -5, 0.12), (3.6, 5, 0.12), (9, 5, 6.6), (9, -5, 6.6))
    cells = navcell.build(ceiling.mesh(), navcell.Avatar())
    for target, event, x in (((5.6, 0), "moved", 5.6), ((5.099, 0), "blocked", 5.1)):
        walker = navcell.Walker(cells)
        walker.place(5.1, 0)
        step = walker.move(*target, slide=False)
        assert (step.event, step.z) == (event, 0) and step.x == pytest.approx(x, abs=1e-5)


@pytest.mark.parametrize("faces", [1, 2])
def test_a_body_inside_a_walls_radius_is_held_face_by_face(faces):
    """Rule 6 holds by face parts: 0.1 from a wall (y = 1) made of one face, a body walks
    along it; made of two (x < 2, x > 2), the second stops it where it comes within the
    radius (x = 2 - sqrt(0.25^2 - 0.1^2)). It walks away from either."""
    b = ground()
    for x0, x1 in ((0, 4),) if faces == 1 else ((0, 2), (2, 4)):
        b.face((x0, 1, 0), (x1, 1, 0), (x1, 1, 3), (x0, 1, 3))
    cells = navcell.build(b.mesh(), navcell.Avatar())
    walker = navcell.Walker(cells)
    walker.place(1, 0.9)
    along = walker.move(3.5, 0.9, slide=False)
    if faces == 1:
        assert (along.event, along.x) == ("moved", 3.5)
    else:
        assert along.event == "blocked" and along.blocked_by == 2   # the second face
        assert along.x == pytest.approx(2 - math.sqrt(0.25 ** 2 - 0.1 ** 2), abs=REFINE)
    away = walker.move(along.x, 0, slide=False)
    assert (away.event, away.y) == ("moved", 0)


@pytest.mark.parametrize("faces", [1, 2])
def test_the_point_under_a_steep_face_is_held_face_by_face(faces):
    """The point (radius 0) under a face too steep to walk, z = 0.5 + 1.2 x, reaching
    into its band: it walks on under a face of one piece, but from one face onto the next
    (x < 0.5, x > 0.5) it is stopped where it comes under the second."""
    b = ground()
    for x0, x1 in ((0, 1),) if faces == 1 else ((0, 0.5), (0.5, 1)):
        b.face((x0, -1, 0.5 + 1.2 * x0), (x1, -1, 0.5 + 1.2 * x1), (x1, 1, 0.5 + 1.2 * x1),
               (x0, 1, 0.5 + 1.2 * x0))
    cells = navcell.build(b.mesh(), navcell.Avatar(radius=0))
    walker = navcell.Walker(cells)
    walker.place(0.2, 0)
    along = walker.move(0.9, 0, slide=False)
    if faces == 1:
        assert (along.event, along.x) == ("moved", pytest.approx(0.9))
    else:
        assert (along.event, along.blocked_by) == ("blocked", 2)
        assert along.x == pytest.approx(0.5, abs=1e-5)
    away = walker.move(-0.5, 0, slide=False)
    assert (away.event, away.x) == ("moved", pytest.approx(-0.5))


def test_balustrade_keeps_the_walker_on_the_landing():
    b = ground().box(0, 0, 4, 4, 0, 1.0).wall(4, 0, 4, 4, 1.0, 2.0)
    w = walker_on(b, (2, 2, 1.0))
    steps = frames(w, (6, 2), slide=False)
    assert steps[-1].event == "blocked"
    assert w.position == pytest.approx((3.75, 2, 1.0), abs=2e-3)


def test_drop_falls_unless_max_drop():
    b = ground().box(0, -2, 4, 2, 0, 2.0)
    w = walker_on(b, (2, 0, 2.0), radius=0)
    steps = frames(w, (6, 0))
    assert "fell" in [s.event for s in steps]
    assert w.position[2] == pytest.approx(0.0)
    w = walker_on(b, (2, 0, 2.0), radius=0, max_drop=1.0)
    steps = frames(w, (6, 0))
    assert steps[-1].event == "blocked" and steps[-1].blocked_by == -1
    assert w.position == pytest.approx((4, 0, 2.0), abs=1e-5)


def test_model_edge_blocks_unless_leave_model():
    b = SceneBuilder().floor(0, 0, 4, 4)
    w = walker_on(b, (2, 2), radius=0)
    steps = frames(w, (6, 2))
    assert steps[-1].event == "blocked" and steps[-1].blocked_by == -1
    assert w.position[0] == pytest.approx(4.0, abs=1e-5)
    w = walker_on(b, (2, 2), radius=0, leave_model=True)
    step = w.move(6, 2, slide=False)
    assert step.event == "outside" and step.face == -1 and step.z == 0.0
    step = w.move(3, 2, slide=False)
    assert step.event == "stepped" or step.event == "moved"
    assert step.face == 0


def test_leave_model_teleports_onto_a_face_above():
    b = SceneBuilder().floor(0, 0, 4, 4).box(5, 0, 9, 4, 0, 2.0)
    w = walker_on(b, (2, 2), radius=0, leave_model=True)
    step = w.move(7, 2, slide=False)
    assert step.event == "teleported" and step.z == pytest.approx(2.0)


def test_several_cells_crossed_in_one_move_one_event():
    b = ground()
    for i in range(6):
        b.box(i, -1, i + 0.5, 1, 0, 0.1 * (i % 2 + 1))
    w = walker_on(b, (-1, 0), radius=0)
    step = w.move(6.2, 0)
    assert step.cells_crossed >= 12
    assert step.event == "fell"  # fell takes precedence over stepped
    assert step.z == 0.0


def test_sliding_along_a_wall():
    b = ground().wall(0, -5, 0, 5, 0, 3)
    w = walker_on(b, (-1, 0))
    step = w.move(1, 1)
    assert step.event == "blocked"
    assert step.x == pytest.approx(-0.25, abs=2e-3) and step.y > 0.5
    w = walker_on(b, (-1, 0))
    step = w.move(1, 1, slide=False)
    assert step.y == pytest.approx(0.375, abs=3e-3)


def test_a_slide_keeps_out_of_every_obstacle_of_the_move():
    from navcell.walker import _slide
    # pressed east into a wall (normal west), then stopped by a second wall whose
    # boundary runs a little back into the first: the body slides along the first
    into_first = 1.0 * -1.0                      # the move (1, 1) against normal (-1, 0)
    second = (-0.02, -1.0)                       # a wall ahead, turned a hair
    sx, sy = _slide(0.5, 0.5, [(-1.0, 0.0, into_first), (*second, 0.5 * -0.02 + 0.5 * -1.0)])
    assert sx == pytest.approx(0.0) and sy != 0.0
    # between two walls facing each other nearly parallel (a narrowing corridor) there is
    # no way along either that keeps out of the other: a corner
    # (the first stopped the move (0.1, 1), the second the slide (0, 1) along the first)
    assert _slide(0.1, 1.0, [(-1.0, 0.0, -0.1), (1.0, -0.01, -0.01)]) is None


def test_paper_spiral_staircase_climbs_round():
    b = ground().spiral(0, 0, 0.3, 1.5, 16, 0.18)
    w = walker_on(b, (1.0, -0.4))
    for i in range(1, 16):
        a = 2 * math.pi * (i + 0.5) / 16
        frames(w, (0.95 * math.cos(a), 0.95 * math.sin(a)))
    assert w.position[2] == pytest.approx(16 * 0.18, abs=1e-6)


def test_paper_arch_over_and_under():
    b = ground().arch(0, -1, 2, 3, 2.5, 0.4)
    over = walker_on(b, (0.2, 0, 2.6))
    frames(over, (3.6, 0))
    assert over.position[0] == pytest.approx(3.6)
    assert over.position[2] == pytest.approx(2.5, abs=1e-6)
    under = walker_on(b, (2, -3))
    frames(under, (2, 3))
    assert under.position == pytest.approx((2, 3, 0))


def test_paper_stepped_pyramid_climbs_to_the_top():
    b = ground().pyramid(0, 0, 8, 5, 0.25)
    w = walker_on(b, (-6, 0))
    frames(w, (0, 0))
    assert w.position[2] == pytest.approx(1.25)


def test_start_inside_the_radius_of_a_wall_cannot_move_closer():
    b = ground().wall(0, -5, 0, 5, 0, 3)
    w = walker_on(b, (-0.1, 0))
    step = w.move(0.5, 0, slide=False)
    assert step.event == "blocked" and step.x == pytest.approx(-0.1)


@pytest.mark.parametrize("gap", [0.01, 0.001])
def test_a_body_placed_millimetres_from_a_wall_does_not_pass_through_it(gap):
    # the body is looked at every quarter radius: the first look is already on the far
    # side of the wall, farther from it than the body started
    b = ground().wall(0, -5, 0, 5, 0, 3)
    w = walker_on(b, (-gap, 0))
    step = w.move(0.5, 0.1, slide=False)
    assert step.event == "blocked" and step.x == pytest.approx(-gap)
    step = w.move(0.5, 0.1)
    assert step.x <= -gap + 1e-9


# The body is looked at every quarter radius of a move; where rule 4's b_r jumps between
# two looks (a higher floor comes within the radius, the body lands below), what stops it
# on one side of the jump may do so for a shorter stretch, and the move stops there.
def test_a_low_sill_stops_the_body_beside_where_it_lands():
    # from a slab 2.5 m up (no sides) onto the floor, beside a sill 0.5-0.9 m high that
    # is within the radius only for the first 5 cm after landing; the looks are at 4.5
    # cm (on the slab) and 10.75 cm past its edge (the sill out of reach)
    b = SceneBuilder().floor(-5, -5, 1, 5, 0.0).floor(0, -2, 4, 2, 2.5)
    b.wall(-0.07, 0.248, -0.06, 0.248, 0.5, 0.9)
    w = walker_on(b, (2.0175, 0, 2.5))
    step = w.move(-0.9825, 0, slide=False)
    assert step.event == "blocked" and step.blocked_by == 2
    assert step.x == pytest.approx(-0.05, abs=0.01) and step.z == pytest.approx(0.0)


def test_an_obstacle_the_next_floor_lifts_the_band_over_stops_the_body_before():
    # a ledge 0.35-0.45 m high beside the path is above the knee until the radius reaches
    # the curb 0.25 m up at x = 1, which lifts b_r over it: it stops the body for the
    # last 6 cm before that, between two looks
    b = SceneBuilder().floor(-5, -5, 1, 5, 0.0).floor(1, -5, 5, 5, 0.25)
    b.wall(1, -5, 1, 5, 0, 0.25).wall(0.74, 0.245, 0.80, 0.245, 0.35, 0.45)
    w = walker_on(b, (-1.81, 0))
    step = w.move(1.19, 0, slide=False)
    assert step.event == "blocked" and step.blocked_by == 3
    assert step.x == pytest.approx(0.69, abs=0.01) and step.z == pytest.approx(0.0)


def test_placed_beside_a_curb_the_foot_is_on_it_as_soon_as_the_body_moves():
    # placed 3 cm from a 15 cm curb, the feet are on the floor under the axis; the foot
    # (5 cm) reaches the curb, so the body is up on it at once and comes down again
    # where the foot no longer reaches it: a fall, in a move of one look
    b = ground().box(-2, 0, 2, 2, 0, 0.15)
    w = walker_on(b, (0, -0.03))
    assert w.position[2] == pytest.approx(0.0)
    placed = w.snapshot()
    step = w.move(0.02, -0.06, slide=False)
    assert step.event == "fell" and step.z == pytest.approx(0.0)
    w.restore(placed)           # the same move from the same state: the same answer
    assert w.move(0.02, -0.06, slide=False).event == "fell"


def test_a_stop_on_one_side_of_a_jump_of_b_r_is_found_from_a_restored_state():
    # a platform a step up ahead, and a sill 1 cm thick just before its edge, 0.25-0.35
    # high: the sill comes within the radius 1.5 cm before the platform does, and is in
    # the band only until the platform lifts b_r (and the knee) over it. A move across
    # that stretch is stopped where the sill comes within the radius, also after a
    # restore, where the walker has not kept b_r where it stands (nor after moves inside
    # a safe disk): it looks for the jump on the first leg as on any other
    b = SceneBuilder().floor(-1, -1, 3, 1).box(1.0, -1, 3, 1, 0, 0.2)
    b.box(0.985, -1, 0.995, 1, 0.25, 0.35)
    w = walker_on(b, (0.5, 0))
    w.move(0.73, 0)
    here = w.snapshot()
    first = w.move(0.753, 0, slide=False)
    w.restore(here)
    again = w.move(0.753, 0, slide=False)
    for step in (first, again):
        assert (step.event, step.blocked_by) == ("blocked", 6)
        assert step.x == pytest.approx(0.735, abs=2e-3)


def test_placed_beside_a_crease_the_foot_steps_up_the_slope_as_soon_as_the_body_moves():
    # placed 3 cm short of where a floor goes on up a 1:2 ramp, the feet are on the floor
    # under the axis; the foot (5 cm) reaches 2 cm up the ramp, 1 cm higher, so the body
    # steps up as it moves, as beside a curb, though floor and ramp are one surface
    b = SceneBuilder().floor(-5, -2, 0, 2)
    b.face((0, -2, 0), (2, -2, 1), (2, 2, 1), (0, 2, 0))
    w = walker_on(b, (-0.03, 0))
    assert w.position[2] == pytest.approx(0.0)
    step = w.move(-0.03, 0.02, slide=False)
    assert step.event == "stepped" and step.z == pytest.approx(0.01, abs=1e-4)


def test_a_move_out_from_under_a_beam_edge_is_crouched_from_its_start():
    # 15 cm from the edge of a beam 1.7 m up the adult's rounded head is under it, 5 cm
    # lower than its clearance (rule 7): a move out crouches on its first 5 cm, before
    # the body is looked at again, and ends upright
    b = ground().box(-1, -1, 0, 1, 1.7, 1.9, bottom=True)
    w = walker_on(b, (0.15, 0), avatar=navcell.Avatar.preset("adult"))
    assert w.place(0.15, 0).eye == pytest.approx(1.6 - 0.05, abs=1e-6)
    step = w.move(0.27, 0, slide=False)
    assert step.event == "crouched" and step.eye == 1.6


def test_a_wall_a_degree_off_vertical_blocks_only_where_it_is_in_the_band():
    # a triangle leaning 1 degree, rising from the ground at y = -1 to 4 m at y = 1, beside
    # a slab 1 m up: within the radius of the walk from y = -0.9 to -0.7 it stays under the
    # knee (its plane, run on past the triangle, crosses the knee beside the body: no stop)
    b = SceneBuilder().floor(0, -5, 5, 5, 1.0)
    b.face((0, -1, 0), (0, 1, 0), (-4 / 56.8, 1, 4.0))
    w = walker_on(b, (0.018, -0.9, 1.0))
    step = w.move(0.018, -0.7, slide=False)
    assert step.event == "moved" and step.y == pytest.approx(-0.7)
    step = w.move(0.018, -0.3, slide=False)     # where it rises into the band it stops
    assert step.event == "blocked" and step.blocked_by == 1


@pytest.mark.parametrize("rise", [0.4, 0.8, 1.2])
def test_walking_from_the_floor_onto_a_ramp_is_no_step(rise):
    # the floor goes on at another slope: the foot's floor has no jump (rule 1), however
    # far apart the looks at the body on either side of the crease
    b = ground().ramp(0, -1, 4, 1, 0.0, rise)
    w = walker_on(b, (-1, 0))
    step = w.move(2, 0, slide=False)
    assert step.event == "moved" and step.z == pytest.approx(rise / 2 + rise / 4 * 0.05, abs=1e-4)
    w = walker_on(b, (-1, 0))
    assert {s.event for s in frames(w, (2, 0))} == {"moved"}


def test_a_move_stopped_where_it_starts_leaves_the_feet_where_they_were():
    # on a ramp the foot reaches 5 cm uphill, higher than the floor under the axis: a
    # move that cannot start must not lift the feet to it
    b = SceneBuilder().ramp(-5, -5, 5, 5, 0.0, 2.0).wall(0, -5, 0, 5, 0, 3)
    w = walker_on(b, (-0.1, 0))
    placed = w.position
    step = w.move(0.5, 0, slide=False)
    assert step.event == "blocked" and (step.x, step.y, step.z) == pytest.approx(placed)
    moved = w.move(-0.5, 0, slide=False)
    assert moved.event == "moved" and moved.z == pytest.approx(0.9 + 0.2 * 0.05)


def test_a_walker_with_another_avatar_uses_its_own_limits():
    """A structure built for adults, walked by a wheelchair user and by a child."""
    b = ground().ramp(0, -1, 4, 1, 0, 0.5).box(4, -1, 6, 1, 0, 0.5)   # 1:8, 7.1 degrees
    b.box(-3, 2, 3, 2.3, 1.3, 1.5, bottom=True)                          # a beam at 1.3 m
    cells = navcell.build(b.mesh(), navcell.Avatar(radius=0))
    chair = navcell.Walker(cells, navcell.Avatar.preset("wheelchair").replaced(radius=0))
    chair.place(-1, 0)
    frames(chair, (5, 0))
    # too steep to roll up: stepped over below the 0.02 m knee, then it blocks
    assert chair.position[0] == pytest.approx(0.02 / 0.125, abs=1e-5)
    adult = navcell.Walker(cells)
    adult.place(-1, 0)
    frames(adult, (5, 0))
    assert adult.position == pytest.approx((5, 0, 0.5))
    child = navcell.Walker(cells, navcell.Avatar.preset("child"))
    child.place(0, 4)
    frames(child, (0, 0))
    assert child.position[1] == pytest.approx(0.0)   # under the beam: 1.3 > 1.2


@pytest.mark.parametrize("gap, falls", [(0.09, False), (0.11, True), (0.12, True)])
def test_a_gap_a_little_wider_than_two_feet_is_fallen_into_wherever_the_looks_fall(gap, falls):
    # rule 5: the foot (5 cm) spans a gap under 10 cm, not one of 11 or 12, where nothing
    # is under it for only 1 or 2 cm of the way: less than the body's looks apart (a
    # quarter of its radius), so from some starts no look fell in it
    b = ground().box(-1, -1, 3, 1, 0, 1).box(3 + gap, -1, 6, 1, 0, 1)
    for x0 in (0.0, 0.013, 0.031, 0.047):
        w = walker_on(b, (x0, 0, 1))
        step = w.move(5, 0, slide=False)
        if falls:
            # it drops where its foot has passed the edge, within its radius of the side
            assert step.z == 0 and step.event == "blocked"
            assert step.x == pytest.approx(3.05, abs=0.005)
        else:
            assert (step.x, step.z, step.event) == pytest.approx((5, 1, "moved"))


def test_cutting_across_a_stairwells_corner_the_foot_drops_into_it():
    # a slab with an opening (x > 0, y > 0 here): a walk from the slab to the slab across
    # the opening's corner comes 5.5 cm from both its sides, with nothing under the foot
    # for 1.4 cm of the way: it falls there; 4.5 cm from them it walks on
    b = ground(4)
    b.box(-2, -2, 2, 0, 1, 1.2).box(-2, 0, 0, 2, 1, 1.2)
    for deepest, falls in ((0.045, False), (0.055, True)):
        for shift in (0.0, 0.01, 0.02, 0.03, 0.04, 0.05):
            w = walker_on(b, (2 * deepest + 0.5 + shift, -0.5 - shift, 1.2))
            step = w.move(-0.5, 2 * deepest + 0.5, slide=False)
            if falls:
                assert step.z == 0
                assert math.hypot(step.x - deepest, step.y - deepest) < 0.02
            else:
                assert (step.x, step.y, step.z) == pytest.approx((-0.5, 2 * deepest + 0.5, 1.2))


@pytest.mark.parametrize("inward, stopped", [(3, True), (-3, False)])
def test_a_face_the_body_starts_inside_may_not_come_nearer_before_it_leaves_the_radius(
        inward, stopped):
    # rule 6: placed 4 mm inside its radius of a box's corner, the body moves nearly along
    # the circle round it, 3 degrees in: the corner comes 0.3 mm nearer, then leaves the
    # radius before the move's first look (6 cm on): stopped at once. 3 degrees out it
    # only recedes, and walks on
    b = ground().box(0, -1, 1, 0, 0, 2)
    a, d = math.radians(30), 0.246
    start = (1 + d * math.cos(a), d * math.sin(a))
    turn = math.radians(90 + inward) + a
    target = (start[0] + 0.5 * math.cos(turn), start[1] + 0.5 * math.sin(turn))
    w = walker_on(b, start)
    step = w.move(*target, slide=False)
    if stopped:
        assert step.event == "blocked" and step.blocked_by >= 1
        assert math.hypot(step.x - start[0], step.y - start[1]) < 1e-3
    else:
        assert (step.x, step.y, step.event) == pytest.approx((*target, "moved"))


@pytest.mark.parametrize("width", [1.0, 2.0])     # a loose plate, and one in the cells
def test_a_gap_before_a_floor_the_body_would_be_stopped_on_is_fallen_into(width):
    # rule 5: off a slab's edge (top 3.0), a plate (top 2.0) begins 12 cm on: the foot
    # reaches neither for 2 cm, and the body drops to the ground there, then walks on
    # under the plate. On the plate the slab's edge would have stopped it (in its band
    # within the radius): the look past the gap, stopped, must not hide the gap
    b = ground(4).box(-3, -1, 0, 1, 2.8, 3.0, bottom=True)
    b.box(0.12, -width / 2, 1.5, width / 2, 1.95, 2.0, bottom=True)
    for x0 in (-0.5, -0.513, -0.531, -0.547):
        w = walker_on(b, (x0, 0, 3.0))
        step = w.move(1.0, 0, slide=False)
        assert (step.x, step.y, step.z, step.event) == pytest.approx((1.0, 0, 0, "fell"))


@pytest.mark.parametrize("inside, stopped", [(0.0003, True), (-0.0001, False)])
def test_a_corner_passed_just_inside_the_radius_stops_the_body_wherever_the_looks_fall(
        inside, stopped):
    # rules 3 and 4: a box's corner the way passes 0.3 mm inside the radius comes within
    # it for 2.4 cm, less than the body's looks apart (a quarter radius): between two
    # looks, out of the radius of both, the way still stops at it; 0.1 mm outside it
    # walks by
    b = ground().box(-2, -2, 0, 0, 0, 2)
    r = navcell.Avatar().radius
    for angle in (10, 45, 77):
        a = math.radians(angle)
        ux, uy = -math.sin(a), math.cos(a)
        cx, cy = (r - inside) * math.cos(a), (r - inside) * math.sin(a)
        for back in (1.0, 1.013, 1.031, 1.047):
            w = walker_on(b, (cx - back * ux, cy - back * uy))
            step = w.move(cx + ux, cy + uy, slide=False)
            if stopped:
                assert step.event == "blocked"
                assert math.hypot(step.x - cx, step.y - cy) < 0.03
            else:
                assert (step.x, step.y, step.event) == pytest.approx((cx + ux, cy + uy, "moved"))
