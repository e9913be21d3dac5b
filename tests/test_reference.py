"""The judge itself: tests/reference.py on small scenes whose answers are worked out by hand
(RULES.md rules 4-7), and its exact test points against a dense grid."""

import math

import numpy as np
import pytest
from reference import Reference, _inside

import navcell
from navcell.scenes import SceneBuilder


def judge(builder, **avatar):
    mesh = builder.mesh()
    return Reference(mesh.vertices, mesh.polygons, navcell.Avatar(**avatar))


def walk(ref, start, target, z=None):
    z, face = ref.place(*start, z)
    return ref.move((*start, z, face), target)


def ground():
    return SceneBuilder().floor(-2, -3, 10, 3)


def test_feet_rise_when_the_foot_first_touches_the_tread():
    step = ground().box(3, -1, 5, 1, 0, 0.2)
    ref = judge(step)
    # the foot (0.05) reaches the tread at x = 2.95, not the radius (0.25) at 2.75
    got = walk(ref, (0, 0), (2.94, 0))
    assert (got.z, got.event) == (0, "moved")
    got = walk(ref, (0, 0), (2.96, 0))
    assert (got.x, got.z, got.event) == pytest.approx((2.96, 0.2, "stepped"))
    point = judge(step, radius=0)
    assert walk(point, (0, 0), (2.99, 0)).z == 0
    assert walk(point, (0, 0), (3.01, 0)).z == pytest.approx(0.2)


def test_the_foot_spans_a_crack_the_point_falls_into():
    crack = ground().box(-1, -1, 3, 1, 0, 1).box(3.02, -1, 6, 1, 0, 1)
    got = walk(judge(crack), (0, 0), (5, 0))
    assert (got.x, got.z, got.event) == pytest.approx((5, 1, "moved"))
    got = walk(judge(crack, radius=0), (0, 0), (5, 0))
    assert got.event == "blocked" and got.z == 0 and 3 < got.x < 3.02


def test_a_ledge_is_left_a_foot_past_its_edge():
    ledge = ground().box(-1, -1, 3, 1, 0, 1)
    ref = judge(ledge)
    got = walk(ref, (0, 0), (3.04, 0))
    assert (got.z, got.event) == (1, "moved")
    # it drops at 3.05 and lands inside its radius of the ledge's side: rule 4 stops it
    landed = walk(ref, (0, 0), (5, 0))
    assert landed.event == "blocked" and landed.z == 0
    assert landed.x == pytest.approx(3.05, abs=0.005)
    # rule 6: from there it walks away, but not back into the ledge
    away = ref.move(landed[:4], (5, 0))
    assert (away.x, away.z, away.event) == pytest.approx((5, 0, "moved"))
    back = ref.move(landed[:4], (2.5, 0))
    assert back.event == "blocked" and back.x == landed.x
    point = walk(judge(ledge, radius=0), (0, 0), (5, 0))
    assert (point.x, point.z, point.event) == pytest.approx((5, 0, "fell"))


def test_a_bent_side_a_little_off_vertical_has_its_corners_heights():
    """A ledge's side 0.03 degrees off vertical with one corner 1 mm out of the others'
    plane (0.25 mm from their Newell plane): that plane is 0.5 m over a top corner, so
    the face is fanned (as the walker does) and a body beside that corner walks to the
    edge and drops."""
    ledge = ground().floor(-1, -1, 4, 1, 2.0)
    ledge.face((4, -1, 2), (4.0005, -1, 0), (4.0015, 1, 0), (4, 1, 2))
    ref = judge(ledge)
    got = walk(ref, (0, 0.7), (6, 0.7))
    assert got.event == "blocked" and got.z == 0 and got.x == pytest.approx(4.05, abs=0.005)
    cells = navcell.build(ledge.mesh(), navcell.Avatar())
    walker = navcell.Walker(cells)
    walker.place(0, 0.7)
    step = walker.move(6, 0.7, slide=False)
    assert (step.event, step.z) == ("blocked", 0) and step.x == pytest.approx(got.x, abs=0.01)


def test_the_model_ends_a_foot_past_its_last_face():
    slab = SceneBuilder().floor(-2, -1, 3, 1)
    got = walk(judge(slab), (0, 0), (5, 0))
    assert got.event == "blocked" and got.blocked_by == -1
    assert got.x == pytest.approx(3.05, abs=0.005)
    got = walk(judge(slab, radius=0), (0, 0), (5, 0))
    assert got.x == pytest.approx(3.0, abs=0.005) and got.blocked_by == -1
    got = walk(judge(slab, leave_model=True), (0, 0), (5, 0))
    assert (got.x, got.face, got.event) == pytest.approx((5, -1, "outside"))


def test_the_head_is_rounded():
    # a beam whose underside (1.7) is between clearance - radius (1.55) and clearance
    beam = ground().box(2, 0.21, 4, 1.5, 1.7, 1.9, bottom=True)
    ref = judge(beam)
    # its edge 0.21 beside the axis: the head there is 1.55 + sqrt(0.25^2 - 0.21^2) = 1.686
    got = walk(ref, (0, 0), (5, 0))
    assert (got.x, got.event) == (5, "moved")
    # 0.11 beside the axis: stopped where the beam's corner is 0.2 away (the head's
    # height there is 1.7), at x = 2 - sqrt(0.2^2 - 0.11^2); a flat-topped cylinder
    # would stop at 2 - sqrt(0.25^2 - 0.11^2) = 1.776
    got = walk(ref, (0, 0.1), (5, 0.1))
    assert got.event == "blocked" and got.blocked_by >= 0
    assert got.x == pytest.approx(2 - math.sqrt(0.2 ** 2 - 0.11 ** 2), abs=0.005)


@pytest.mark.parametrize("obstacle", ["wall", "table"])
def test_a_body_inside_its_radius_walks_away_and_along_but_not_into_it(obstacle):
    scene = SceneBuilder().floor(-3, -5, 5, 5)
    if obstacle == "wall":
        scene.wall(0, -4, 0, 4, 0, 3)
    else:
        scene.box(-2, -4, 0, 4, 0.72, 0.76, bottom=True)
    ref = judge(scene)
    for target in [(1, 0), (0.1, 2), (0.15, -2)]:
        got = walk(ref, (0.1, 0), target)
        assert (got.x, got.y, got.event) == pytest.approx((*target, "moved")), target
    for target in [(-0.5, 0), (0.05, 2)]:
        got = walk(ref, (0.1, 0), target)
        assert (got.x, got.y, got.event) == pytest.approx((0.1, 0, "blocked")), target
    # a body outside its radius stops at it
    got = walk(ref, (1, 0), (-1, 0))
    assert got.event == "blocked" and got.x == pytest.approx(0.25, abs=0.005)


def test_a_point_under_a_table_walks_out_and_is_stopped_by_it_again():
    # one U-shaped table top: under its left arm, out through the gap, into its right arm
    table = ground().face((2, -2, 0.75), (5, -2, 0.75), (5, 1, 0.75), (4, 1, 0.75),
                          (4, -1, 0.75), (3, -1, 0.75), (3, 1, 0.75), (2, 1, 0.75))
    ref = judge(table, radius=0)
    got = walk(ref, (2.5, 0), (4.5, 0), z=0)
    assert got.event == "blocked" and got.x == pytest.approx(4, abs=0.005)
    got = walk(ref, (2.5, 0), (2.5, 2), z=0)
    assert (got.y, got.event) == pytest.approx((2, "moved"))


def test_auto_crouch_under_a_beam():
    low = ground().box(2, -1, 3, 1, 1.5, 1.7, bottom=True)
    adult = judge(low, crouch_clearance=1.2)
    got = walk(adult, (0, 0), (2.5, 0))
    assert (got.x, got.event) == (2.5, "crouched")
    assert got.eye == pytest.approx(1.6 - (1.8 - 1.5), abs=1e-3)
    got = walk(adult, (0, 0), (5, 0))
    assert (got.x, got.event, got.eye) == (5, "crouched", 1.6)
    # approaching it the rounded head sees the beam 0.1 away at 1.5 + 0.25 - sqrt(0.25^2 -
    # 0.1^2) = 1.521 over the feet
    got = walk(adult, (0, 0), (1.9, 0))
    assert got.event == "crouched"
    assert got.eye == pytest.approx(1.6 - (1.8 - 1.75 + math.sqrt(0.25 ** 2 - 0.1 ** 2)),
                                    abs=1e-3)
    got = walk(adult, (0, 0), (1.7, 0))
    assert (got.event, got.eye) == ("moved", 1.6)
    # without auto-crouch it stops a radius short
    got = walk(judge(low), (0, 0), (5, 0))
    assert got.event == "blocked" and got.x == pytest.approx(1.75, abs=0.005)
    assert got.eye == 1.6


def test_a_beam_under_the_crouch_clearance_blocks():
    lower = ground().box(2, -1, 3, 1, 1.1, 1.3, bottom=True)
    got = walk(judge(lower, crouch_clearance=1.2), (0, 0), (5, 0))
    # 1.1 + 0.25 - sqrt(0.25^2 - d^2) < 1.2 once the beam is nearer than d = 0.2
    assert got.event == "blocked" and got.x == pytest.approx(1.8, abs=0.005)
    assert got.eye == pytest.approx(1.0, abs=0.005)


@pytest.mark.parametrize("radius, feet", [(0.25, 0.725), (0.03, 0.715), (0, 0.7)])
def test_a_sloped_floor_holds_the_feet_at_the_plane_plus_gradient_times_foot(radius, feet):
    # z = 0.3 x + 0.4 y: |gradient| 0.5; at (1, 1) the plane is at 0.7
    ramp = SceneBuilder().face(*[(x, y, 0.3 * x + 0.4 * y)
                                 for x, y in ((-3, -3), (3, -3), (3, 3), (-3, 3))])
    got = walk(judge(ramp, radius=radius), (0, 0), (1, 1))
    assert (got.x, got.y, got.event) == (1, 1, "moved")
    assert got.z == pytest.approx(feet, abs=1e-6)


# ----- the exact test points against a dense grid ---------------------------------------
GRID = 0.002


def random_polygon(rng):
    """A star-shaped polygon around a random centre near the origin, as (u, v) arrays."""
    n = int(rng.integers(3, 8))
    angle = np.sort(rng.uniform(0, 2 * np.pi, n))
    size = rng.uniform(0.05, 0.6, n)
    cu, cv = rng.uniform(-0.3, 0.3, 2)
    return cu + size * np.cos(angle), cv + size * np.sin(angle)


def in_polygon(u, v, pu, pv):
    poly = np.stack([pu, pv], axis=1)[None]
    return _inside(u[None], v[None], poly, np.roll(poly, -1, axis=1))[0]


def grid(pu, pv, u_range, v_range):
    """Grid points over a polygon's box within the ranges."""
    u = np.arange(max(u_range[0], pu.min()), min(u_range[1], pu.max()), GRID)
    v = np.arange(max(v_range[0], pv.min()), min(v_range[1], pv.max()), GRID)
    u, v = np.meshgrid(u, v)
    return u.ravel(), v.ravel()


def band_nearest(ref, vertical, rng):
    """(judge's distance, dense grid's distance) to a random face's nearest point in the
    band of a body at the origin."""
    r, k = ref.r, ref.k
    b = rng.uniform(0, 0.3)
    br = b + rng.choice([0, rng.uniform(0, 0.3)])
    top = float(rng.choice([1.2, 1.8]))
    pu, pv = random_polygon(rng)
    # the face's height near the knee or the head, where the band's edges are
    level = float(rng.choice([br + k, br + top - r, br + top])) + rng.uniform(-0.3, 0.3)
    if vertical:
        # a wall along a random direction, off the origin by up to the radius; the grid
        # is in its plane: u along it, v up
        angle, off = rng.uniform(0, np.pi), rng.uniform(-r * 1.05, r * 1.05)
        pv = level + pv
        pts = np.stack([pu * math.cos(angle) + off * math.sin(angle),
                        pu * math.sin(angle) - off * math.cos(angle), pv], axis=1)
        u, v = grid(pu, pv, (-r, r), (br + k, br + top))
        d, h = np.hypot(u, off), v
    else:
        slope, aspect = float(rng.choice([0, 0.3, 1, 3, 8])), rng.uniform(0, 2 * np.pi)
        pts = np.stack([pu, pv, level + slope * (math.cos(aspect) * pu
                                                 + math.sin(aspect) * pv)], axis=1)
        u, v = grid(pu, pv, (-r, r), (-r, r))
        d = np.hypot(u, v)
    face = Reference(pts, [list(range(len(pts)))], ref.av)
    if not vertical:
        h = face.f.height(0, u, v)
    one = np.ones(1)
    got = face.nearest(0 * one, 0 * one, np.array([0]), b * one, br * one, top)[0]
    band = (d <= r) & (h > br + k) & (h < br + top - r + np.sqrt(np.maximum(r * r - d * d, 0)))
    breaks = np.flatnonzero(band)[in_polygon(u[band], v[band], pu, pv)]
    want = d[breaks].min() if len(breaks) else math.inf
    if not vertical and in_polygon(np.zeros(1), np.zeros(1), pu, pv)[0]:
        h0 = face.f.height(0, 0.0, 0.0)
        if b + k < h0 < b + top:
            want = 0.0
    return got, want


@pytest.mark.parametrize("vertical", [False, True], ids=["sloped", "vertical"])
def test_exact_points_agree_with_a_dense_grid(vertical):
    rng = np.random.default_rng(11 + vertical)
    ref = judge(ground(), crouch_clearance=1.2)
    close = found = 0
    for case in range(100):
        got, want = band_nearest(ref, vertical, rng)
        # the judge's distance is the least: every grid point in the band is at least as far
        # (but for the judge's nudge into the band)
        assert got <= want + 1e-6, case
        if math.isfinite(want):
            found += 1
            close += want - got < 3 * GRID
    # the grid misses only slivers and spikes thinner than it is
    assert found >= 40 and close >= 0.9 * found


def test_the_judge_speaks_scene_faces_both_ways():
    """place gives, and move takes and gives, the scene's face numbers, also where a
    polygon that is not planar comes first (the judge fans it into triangles, and its
    rows of faces are then numbered apart from the scene's): a frame-by-frame walk
    hands each move the face the walker reports, and a row number there had the judge
    follow another face (on nav_test's warped quads a body on a ramp at 3.5 was sent
    to the floor 3.2 m under it)."""
    b = SceneBuilder().face((20, 0, 0), (21, 0, 0), (21, 1, 0.3), (20, 1, 0))  # warped
    b.floor(-2, -3, 10, 3).ramp(1, -3, 5, 3, 0, 1.6)
    ref = judge(b)
    z, face = ref.place(4, 0)
    assert (face, z) == (2, pytest.approx(1.2))
    for target in ((4, 0.5), (4, -0.5)):
        move = ref.move((4, 0, z, face), target)
        # the feet on the highest the foot reaches (rule 5): 0.4 x 0.05 above the axis
        assert (move.face, move.event, move.z) == (2, "moved", pytest.approx(1.22))
