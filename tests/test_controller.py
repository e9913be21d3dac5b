"""The walk controller, driven directly: keys and time in, a camera pose out."""

import math

import pytest

import navcell
from navcell.controller import MAX_PITCH, Inputs, WalkController, start_point
from navcell.scenes import SceneBuilder


@pytest.fixture(scope="module")
def course():
    """Floor, a stair up to a landing at 1.8 (feet) along +x, and a wall beyond it."""
    b = SceneBuilder().floor(-5, -5, 20, 5)
    b.stairs(0, -1, 2, 10, 0.18, 0.3)
    b.box(3, -1, 6, 1, 0, 1.8)
    b.wall(10, -5, 10, 5, 0, 3)
    return navcell.build(b.mesh())


def walk(controller, seconds, hz, inputs):
    poses = []
    for _ in range(int(round(seconds * hz))):
        poses.append(controller.update(inputs, 1.0 / hz))
    return poses


def test_climbs_the_stair_one_step_at_a_time_and_stops_at_the_wall(course):
    c = WalkController(course, ease=False)
    c.start(-2, 0, 1.6, yaw=0.0, pitch=0.0)
    poses = walk(c, 4.0, 60, Inputs(forward=1))
    rises = [b.z - a.z for a, b in zip(poses, poses[1:])]
    assert max(rises) <= 0.18 + 1e-9
    top = max(p.z for p in poses)
    assert top == pytest.approx(1.8 + 1.6)
    walk(c, 10.0, 60, Inputs(forward=1))
    assert c.pose().x == pytest.approx(10 - 0.25, abs=2e-3)     # a radius short of the wall
    assert c.event == "blocked"


def test_speed_does_not_depend_on_frame_rate(course):
    ends = []
    for hz in (24, 60, 144):
        c = WalkController(course)
        c.start(-4, 3, 1.6, yaw=0.0, pitch=0.0)
        walk(c, 2.0, hz, Inputs(forward=1))
        ends.append(c.pose().x)
    assert ends == pytest.approx([-4 + 2 * 1.4] * 3, abs=1e-6)


def test_run_slow_and_speed_changes(course):
    c = WalkController(course)
    c.start(-4, 3, 1.6, yaw=math.pi / 2, pitch=0.0)
    c.update(Inputs(forward=-1, run=True), 0.5)
    assert c.pose().y == pytest.approx(3 - 1.4)
    c.update(Inputs(forward=1, slow=True), 1.0)
    assert c.pose().y == pytest.approx(3 - 1.4 + 0.7)
    c.change_speed(2)
    assert c.speed == pytest.approx(1.4 * 1.25 ** 2)
    c.update(Inputs(right=1), 1.0)   # facing +y, right is +x
    assert c.pose().x == pytest.approx(-4 + 1.4 * 1.25 ** 2)


def test_mouse_look_and_pitch_clamp(course):
    c = WalkController(course, sensitivity=0.01)
    c.start(-4, 3, 1.6, yaw=0.0, pitch=0.0)
    pose = c.update(Inputs(look_x=10, look_y=1000), 0.016)
    assert pose.yaw == pytest.approx(-0.1) and pose.pitch == pytest.approx(MAX_PITCH)


def test_fly_mode_goes_up_and_lands_on_the_surface_below(course):
    c = WalkController(course, ease=False)
    c.start(4, 0, 3.4, yaw=0.0, pitch=0.0)
    assert c.floor_z == pytest.approx(1.8)
    c.toggle_fly()
    c.update(Inputs(up=1), 1.0)
    assert c.pose().z == pytest.approx(3.4 + 1.4)
    c.update(Inputs(forward=1), 3.0)           # off the landing, over the floor
    assert c.pose().z == pytest.approx(4.8)
    c.toggle_fly()
    assert c.floor_z == pytest.approx(0.0) and not c.fly


def test_collision_off_walks_through_walls_but_follows_floors(course):
    c = WalkController(course, ease=False)
    c.start(8, 3, 1.6, yaw=0.0, pitch=0.0)
    c.toggle_collision()
    walk(c, 2.0, 60, Inputs(forward=1))
    assert c.pose().x == pytest.approx(8 + 2.8) and c.pose().z == pytest.approx(1.6)
    assert "collision off" in c.status()


def test_eye_eases_over_a_fall(course):
    c = WalkController(course)
    c.start(5.5, 0, 3.4, yaw=0.0, pitch=0.0)
    walk(c, 1.0, 60, Inputs(forward=1))        # off the landing's far edge: a 1.8 m fall
    assert c.floor_z == pytest.approx(0.0)
    # the eye follows smoothly, then settles exactly
    walk(c, 1.0, 60, Inputs())
    assert c.pose().z == pytest.approx(1.6)


def test_teleport_onto_a_floor(course):
    c = WalkController(course)
    c.start(-4, 3, 1.6, yaw=0.0, pitch=0.0)
    pose = c.teleport(4.5, 0.0, 1.8)
    assert (pose.x, pose.y, pose.z) == pytest.approx((4.5, 0.0, 3.4))
    assert c.event == "teleported" and "Walk" in c.status()


def test_walks_on_after_dropping_off_a_ledge(course):
    """By RULES.md a body that drops off a ledge higher than a step ends inside its radius
    of the ledge and cannot move; the controller lets it walk away, never closer."""
    c = WalkController(course, ease=False)
    c.start(5.5, 0, 3.4, yaw=0.0, pitch=0.0)
    walk(c, 2.0, 60, Inputs(forward=1))
    assert c.floor_z == 0.0 and c.pose().x > 7.0
    back = WalkController(course, ease=False)
    back.start(5.5, 0, 3.4, yaw=0.0, pitch=0.0)
    walk(back, 0.5, 60, Inputs(forward=1))
    x = back.pose().x
    walk(back, 1.0, 60, Inputs(forward=-1))          # toward the ledge: held where it is
    assert back.pose().x == pytest.approx(x, abs=1e-6)


def test_walk_starts_under_the_eye_the_view_centre_or_the_cursor(course):
    avatar = course.avatar
    # a view at standing height inside the model: under the eye
    assert start_point(course, avatar, (-4, 3, 1.6), (9, 0, 1), (2, 2, 0)) == \
        ((-4, 3, 0.0), "eye")
    # an orbit view 14 m up: under the view's centre, on a floor or a little under it
    lift = avatar.clearance / 2 - avatar.step_height
    assert start_point(course, avatar, (-4, 3, 14), (-3, 0, 1), (2, 2, 0)) == \
        ((-3, 0, 1 + lift), "centre")
    # the view's centre off the model: under the 3D cursor
    assert start_point(course, avatar, (-4, 3, 14), (40, 0, 1), (2, 2, 0)) == \
        ((2, 2, lift), "cursor")
    # nothing under any of them: the eye after all (the walker is then outside)
    assert start_point(course, avatar, (50, 3, 14), (40, 0, 1), (60, 2, 0))[1] == "eye"
    c = WalkController(course, ease=False)
    c.start_on(-3, 0, 1, yaw=0.0, pitch=0.0)
    assert (c.pose().x, c.pose().z) == pytest.approx((-3, 1.6))


def test_a_walk_from_the_cursor_under_a_house_on_a_plinth_starts_on_its_floor():
    # the cursor where Blender starts it, at z = 0, and the house's floor more than a step
    # up: placed from the cursor itself the feet would go on the ground under the plinth
    b = SceneBuilder().floor(-5, -5, 15, 15).box(0, 0, 10, 8, 0, 0.45, bottom=True)
    cells = navcell.build(b.mesh())
    point, what = start_point(cells, cells.avatar, (5, 4, 30), (40, 40, 0), (5, 4, 0))
    c = WalkController(cells, ease=False)
    c.start_on(*point, yaw=0.0, pitch=0.0)
    assert what == "cursor" and c.floor_z == pytest.approx(0.45)
    report = navcell.check(cells, point)
    assert report.reach.on_floor and report.reachable_area > 70
    assert not navcell.check(cells, (40, 40, 0)).reach.on_floor

def test_the_header_before_the_first_step_says_standing_at_the_floor_height():
    # a floor a hair under zero is at 0.00, not -0.00
    cells = navcell.build(SceneBuilder().floor(-5, -5, 5, 5, z=-0.001).mesh())
    c = WalkController(cells, ease=False)
    c.start_on(0, 0, 0, yaw=0.0, pitch=0.0)
    assert c.event == "standing" and c.status().endswith("floor 0.00 m, standing")
    # in a scene of 100 units to the metre (centimetres) the header still speaks metres
    c.speed = 140.0
    assert c.status(metre=100.0).startswith("NavCell Walk: speed 1.40 m/s, floor 0.00 m")

def test_a_slow_frame_walks_as_far_as_fast_ones_and_still_climbs(course):
    slow, fast = WalkController(course, ease=False), WalkController(course, ease=False)
    for c, hz in ((slow, 2), (fast, 60)):
        c.start(-4, 3, 1.6, yaw=0.0, pitch=0.0)
        walk(c, 2.0, hz, Inputs(forward=1))
    assert slow.pose().x == pytest.approx(fast.pose().x) == pytest.approx(-4 + 2.8)
    c = WalkController(course, ease=False)
    c.start(-2, 0, 1.6, yaw=0.0, pitch=0.0)
    walk(c, 4.0, 2, Inputs(forward=1))           # up the whole stair at 2 frames a second
    assert c.floor_z == pytest.approx(1.8)


def test_landing_from_fly_picks_the_floor_below_the_feet():
    b = SceneBuilder().floor(-5, -5, 5, 5).box(-5, -5, 5, 0, 3.0, 3.3, bottom=True)
    c = WalkController(navcell.build(b.mesh()), ease=False)
    c.start(0, 2, 1.6, yaw=-math.pi / 2, pitch=0.0)
    c.toggle_fly()
    c.update(Inputs(up=1), 1.6 / 1.4)                # the eye at 3.2: in the slab
    c.update(Inputs(forward=1), 3.0 / 1.4)           # over the slab, not on it
    assert c.pose().z == pytest.approx(3.2)
    c.toggle_fly()
    assert c.floor_z == pytest.approx(0.0)           # not the slab's underside at 3.0


def test_the_header_says_what_stopped_the_walker():
    def header(b, avatar=None, eye=1.6):
        c = WalkController(navcell.build(b.mesh(), avatar), avatar=avatar,
                           object_names={0: "Floor", 1: "Obstacle"})
        c.start(0, 0, eye, yaw=0.0, pitch=0.0)
        walk(c, 3.0, 60, Inputs(forward=1))
        return c

    wall = SceneBuilder().floor(-5, -5, 15, 5)
    wall.new_object().wall(3, -5, 3, 5, 0, 3)
    c = header(wall)
    assert c.event == "blocked" and c.status().endswith("stopped by Obstacle (wall)")
    step = SceneBuilder().floor(-5, -5, 15, 5)
    step.new_object().box(3, -5, 4, 5, 0, 0.34)
    assert header(step).status().endswith("stopped by Obstacle (step 0.34 m)")
    beam = SceneBuilder().floor(-5, -5, 15, 5)
    beam.new_object().box(3, -5, 4, 5, 1.79, 2.0, bottom=True)
    assert header(beam).status().endswith("stopped by Obstacle (headroom 1.79 m)")
    ledge = SceneBuilder().box(-5, -5, 2, 5, 0, 1)
    ledge.new_object().floor(-5, -5, 15, 5)
    c = header(ledge, navcell.Avatar(max_drop=0.5), eye=2.6)
    assert c.status().endswith("stopped: drop")
    low = SceneBuilder().floor(-5, -5, 15, 5)
    low.new_object().box(2, -5, 9, 5, 1.5, 2.0, bottom=True)
    c = header(low, navcell.Avatar(crouch_clearance=1.2))
    assert c.status().endswith("crouching (eye 1.30 m)") and c.eye == pytest.approx(1.3)


