"""navcell.walkthrough without Blender: a path walked by the rules into one pose a frame."""

import math

import numpy as np
import pytest

import navcell
from navcell.controller import Pose
from navcell.scenes import SceneBuilder, demo_building
from navcell.walkthrough import CATCH_UP, camera_euler, resample, walk_path

FPS, SPEED = 24.0, 1.4
# the demo building: in at the south door (x 2..3.2, lintel at 2.1), round the low beam,
# through the inner door (y 5..6 at x = 8), along the hall and up both flights of the
# stair to the gallery at 3.4 m
THROUGH_THE_HOUSE = [(2.6, -1.5, 0.0), (2.6, 1.0, 0.0), (7.0, 3.0, 0.0), (7.0, 5.5, 0.0),
                     (9.0, 5.5, 0.0), (9.5, 0.8, 0.0), (17.5, 0.8, 0.0), (18.5, 1.0, 0.0)]


@pytest.fixture(scope="module")
def house():
    return navcell.build(demo_building(), navcell.Avatar.preset("adult"))


@pytest.fixture(scope="module")
def walk(house):
    return walk_path(house, THROUGH_THE_HOUSE, fps=FPS, speed=SPEED)


def horizontal_length(points):
    return sum(math.dist(a[:2], b[:2]) for a, b in zip(points, points[1:]))


def test_the_walk_ends_at_eye_height_on_the_gallery(walk, house):
    last = walk.poses[-1]
    assert (last.x, last.y) == pytest.approx(THROUGH_THE_HOUSE[-1][:2], abs=0.01)
    assert walk.feet[-1][2] == pytest.approx(3.4, abs=1e-3)
    assert last.z == pytest.approx(3.4 + house.avatar.eye_height, abs=1e-3)
    assert walk.slides == [] and walk.short_by == 0.0


def test_one_pose_a_frame_at_walking_speed(walk):
    seconds = horizontal_length(THROUGH_THE_HOUSE) / SPEED
    # the path's own length, plus at most a second for the eye to settle at the end
    assert seconds * FPS <= walk.frames <= (seconds + 1.0) * FPS + 2
    strides = [math.dist(a[:2], b[:2]) for a, b in zip(walk.feet, walk.feet[1:])]
    assert max(strides) <= CATCH_UP * SPEED / FPS + 1e-9
    assert len(walk.poses) == len(walk.feet) == walk.frames


def test_the_eye_is_eased_on_the_stair(walk, house):
    rises = [b.z - a.z for a, b in zip(walk.poses, walk.poses[1:])]
    assert max(rises) < 0.17 - 0.01         # each step of 0.17 spread over frames
    eyes = np.array([p.z for p in walk.poses])
    feet = np.array([f[2] for f in walk.feet])
    assert np.all(eyes <= feet + house.avatar.eye_height + 1e-9)   # lags behind, never ahead
    assert np.all(feet[1:] - feet[:-1] <= house.avatar.step_height + 1e-9)


def test_looking_along_the_path(walk):
    assert walk.poses[0].yaw == pytest.approx(math.pi / 2, abs=1e-6)   # north, into the door
    assert all(p.pitch == 0 for p in walk.poses)                         # no look-ahead: level
    on_the_hall = [p for p, f in zip(walk.poses, walk.feet) if f[1] == pytest.approx(0.8)
                   and 10 < f[0] < 12]
    assert on_the_hall and all(abs(p.yaw % (2 * math.pi)) < 1e-3 or
                               abs(p.yaw % (2 * math.pi) - 2 * math.pi) < 1e-3
                               for p in on_the_hall)                      # east, up the stair
    turns = [abs(b.yaw - a.yaw) for a, b in zip(walk.poses, walk.poses[1:])]
    assert max(turns) < math.radians(45)      # the view turns over frames: no snap at corners


def test_look_ahead_tilts_the_view_up_the_stair(house):
    walk = walk_path(house, THROUGH_THE_HOUSE, fps=FPS, speed=SPEED, look_ahead=1.5)
    climbing = [p.pitch for p, f in zip(walk.poses, walk.feet) if 10.5 < f[0] < 12.5
                and f[1] == pytest.approx(0.8)]
    # the flight rises 0.17 in 0.28: about 31 degrees
    assert climbing and math.radians(15) < np.median(climbing) < math.radians(40)
    assert walk.poses[-1].pitch == pytest.approx(0.0, abs=math.radians(3))


def test_a_path_into_a_wall_slides_and_says_so(house):
    # the inner wall at x = 8 has its door at y 5..6; this path meets it at y = 2, aslant
    walk = walk_path(house, [(5.0, 1.0, 0.0), (11.0, 4.0, 0.0)], fps=FPS, speed=SPEED)
    assert walk.slides, "the walk did not report running into the wall"
    slide = walk.slides[0]
    assert slide.x == pytest.approx(8 - house.avatar.radius, abs=0.01)
    wall = house.scene.vertices[house.scene.polygons[slide.face]]
    assert np.all(wall[:, 0] == 8.0)           # what stopped it is the inner wall
    assert max(f[0] for f in walk.feet) <= 8 - house.avatar.radius + 0.01   # never through
    ys = [f[1] for f in walk.feet[slide.first:slide.last + 1]]
    assert ys[-1] > ys[0] + 0.5                # it slid along the wall, toward the path
    assert walk.short_by > 2.0


def test_auto_crouch_under_a_beam_lowers_the_eye():
    """RULES.md rule 7: with crouch_clearance the body passes under a beam 1.5 m up that is
    lower than its clearance (1.8), its eye lowered by the shortfall."""
    b = SceneBuilder().floor(-2, -2, 12, 2)
    b.new_object().box(4, -2, 5, 2, 1.5, 1.7, bottom=True)
    adult = navcell.Avatar.preset("adult")
    cells = navcell.build(b.mesh(), adult)
    walk = walk_path(cells, [(0.0, 0.0, 0.0), (9.0, 0.0, 0.0)], fps=FPS, speed=SPEED,
                     ease=False)
    assert walk.slides == [] and walk.poses[-1].x == pytest.approx(9.0, abs=0.01)
    under = [p.z for p in walk.poses if 4.3 < p.x < 4.7]
    assert under and max(under) == pytest.approx(1.5 - (adult.clearance - adult.eye_height),
                                                 abs=0.01)
    assert walk.poses[-1].z == pytest.approx(adult.eye_height, abs=1e-3)


def test_scene_units_other_than_metres():
    """A centimetre scene: speed and look-ahead in its units, ``metre`` 100 units."""
    b = SceneBuilder().floor(-200, -200, 1200, 200)
    cells = navcell.build(b.mesh(), navcell.Avatar(eye_height=160, clearance=180,
                                                   step_height=30, radius=25))
    walk = walk_path(cells, [(0, 0, 0), (700, 0, 0)], fps=FPS, speed=140, metre=100)
    assert walk.frames == pytest.approx(5 * FPS, abs=3)
    assert walk.poses[-1].x == pytest.approx(700, abs=0.5) and walk.poses[-1].z == 160


def test_the_path_starts_on_the_floor_it_is_drawn_on_under_or_over():
    """A floor on a plinth 0.3 up (its underside walkable too, as a box's is) and a slab
    3 m up: a path at z = 0, at the floor and at eye height all start on the plinth."""
    b = SceneBuilder().box(-2, -2, 12, 2, 0.0, 0.3, bottom=True)
    b.new_object().box(-2, -2, 12, 2, 3.0, 3.2, bottom=True)
    cells = navcell.build(b.mesh(), navcell.Avatar.preset("adult"))
    for z in (0.0, 0.3, 1.9):
        walk = walk_path(cells, [(0.0, 0.0, z), (5.0, 0.0, z)], fps=FPS, speed=SPEED)
        assert walk.feet[0][2] == pytest.approx(0.3) and walk.feet[-1][0] == \
            pytest.approx(5.0, abs=0.01), z


def test_bad_paths(house):
    with pytest.raises(ValueError, match="at least two points"):
        walk_path(house, [(1, 1, 0), (1, 1, 0)])
    with pytest.raises(ValueError, match="over no floor"):
        walk_path(house, [(500, 500, 0), (501, 500, 0)])
    with pytest.raises(ValueError, match="not finite"):
        walk_path(house, [(1, 1, 0), (math.nan, 1, 0)])
    with pytest.raises(ValueError, match="fps > 0"):
        walk_path(house, THROUGH_THE_HOUSE, fps=0)


def test_camera_euler_looks_along_yaw_and_pitch():
    for yaw, pitch in ((0.0, 0.0), (1.0, 0.3), (-2.5, -0.4)):
        rx, ry, rz = camera_euler(yaw, pitch)
        assert ry == 0.0
        # Blender's XYZ Euler: R = Rz @ Ry @ Rx; a camera looks down its -Z, +Y up
        cx, sx, cz, sz = math.cos(rx), math.sin(rx), math.cos(rz), math.sin(rz)
        rot = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]]) @ \
            np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
        forward = rot @ [0, 0, -1]
        want = [math.cos(pitch) * math.cos(yaw), math.cos(pitch) * math.sin(yaw),
                math.sin(pitch)]
        np.testing.assert_allclose(forward, want, atol=1e-12)
        assert (rot @ [1, 0, 0])[2] == pytest.approx(0.0, abs=1e-12)     # level horizon


def test_resample_makes_one_pose_a_frame():
    samples = [(10.0, Pose(0, 0, 1.6, 3.0, 0.0)), (10.05, Pose(1, 0, 1.6, -3.0, 0.2)),
               (10.5, Pose(1, 2, 1.6, -3.0, 0.2))]
    poses = resample(samples, fps=10)
    assert len(poses) == 6                   # 0.5 s at 10 frames a second, both ends
    assert (poses[0].x, poses[0].yaw) == (0, 3.0)
    # yaw unwrapped across +-pi: 3.0 -> -3.0 is a turn of 0.28, not of 6
    assert poses[1].yaw == pytest.approx(-3.0 + 2 * math.pi)
    assert poses[1].y == pytest.approx(2 * 0.05 / 0.45)
    assert poses[-1].y == pytest.approx(2.0) and resample([], 10) == []
