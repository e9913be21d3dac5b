"""The architect's checks: reachability by the walking rules, and the report's findings."""

import importlib
import json

import numpy as np
import pytest

import navcell
from navcell.check import _capsule_points, _Capsules, _Grid, _point_segment
from navcell.cli import main
from navcell.picture import storeys
from navcell.scenes import SceneBuilder

check_module = importlib.import_module("navcell.check")   # navcell.check is the function
ADULT = navcell.Avatar()
WHEELCHAIR = navcell.Avatar.preset("wheelchair")


def ground(b=None, size=12):
    return (b or SceneBuilder()).floor(-2, -2, size, size)


def reach_from(builder, start, avatar=ADULT):
    cells = navcell.build(builder.mesh(), ADULT)
    return navcell.reachable(cells, start, avatar)


def test_landing_behind_a_balustrade_is_not_reached():
    # stairs up to a landing; a second platform beyond a balustrade at the landing's far end
    b = ground().stairs(0, 0, 1.2, 6, 0.17, 0.3)
    b.box(1.8, 0, 4, 1.2, 0, 1.02).box(4, 0, 6, 1.2, 0, 1.02)
    b.wall(4, -0.1, 4, 1.3, 1.02, 2.1)                    # the balustrade, no gap
    b.wall(1.8, 1.2, 6, 1.2, 1.02, 2.1).wall(1.8, 0, 6, 0, 1.02, 2.1)
    b.wall(6, 0, 6, 1.2, 1.02, 2.1)
    reach = reach_from(b, (-1, 0.6, 0))
    assert reach.contains(3, 0.6, 1.02)                   # the landing, by the stairs
    assert not reach.contains(5, 0.6, 1.02)               # behind the balustrade
    assert reach.contains(5, 3, 0)                        # the ground beside it


def test_a_bridge_with_no_way_up_is_walked_under_not_on():
    b = ground().box(3, 2, 4, 6, 2.6, 2.8, bottom=True)
    reach = reach_from(b, (0, 0, 0))
    assert reach.contains(3.5, 4, 0)
    assert not reach.contains(3.5, 4, 2.8)


def test_a_ramp_too_steep_for_a_wheelchair_but_fine_on_foot():
    b = ground().ramp(2, 0, 6, 1.5, 0, 0.5).box(6, 0, 8, 1.5, 0, 0.5)          # 1:8
    b.ramp(2, 4, 8, 5.5, 0, 0.5).box(8, 4, 10, 5.5, 0, 0.5)                    # 1:12
    cells = navcell.build(b.mesh(), ADULT)
    walking = navcell.reachable(cells, (0, 3, 0), ADULT)
    rolling = navcell.reachable(cells, (0, 3, 0), WHEELCHAIR)
    assert walking.contains(7, 0.75, 0.5) and walking.contains(9, 4.75, 0.5)
    assert not rolling.contains(7, 0.75, 0.5)
    assert rolling.contains(9, 4.75, 0.5)
    report = navcell.check(cells, (0, 3, 0), WHEELCHAIR)
    ramps = report.steep_ramps
    assert len(ramps) == 1 and abs(ramps[0].value - 1 / 8) < 1e-6
    assert 2 < ramps[0].centroid[0] < 6 and ramps[0].centroid[1] < 1.6



def test_a_structure_baked_for_the_wheelchair_checks_as_one_baked_for_walking():
    # its steeper floors are obstacles to it, not floors: the walk on foot that tells a
    # roof, and the steep ramps, are taken on the floors a walker has
    b = ground().ramp(2, 0, 6, 1.5, 0, 0.5).box(6, 0, 8, 1.5, 0, 0.5)          # 1:8
    b.box(3, 4, 4, 6, 2.6, 2.8, bottom=True)                 # a bridge with no way up
    mesh = b.mesh()
    reports = [navcell.check(navcell.build(mesh, avatar), (0, 3, 0), WHEELCHAIR)
               for avatar in (ADULT, WHEELCHAIR)]
    for report in reports:
        assert len(report.roofs) == 1 and report.roofs[0].level > 2.5
        assert len(report.steep_ramps) == 1 and abs(report.steep_ramps[0].value - 1 / 8) < 1e-6
    walking, rolling = (json.dumps(report.to_dict(), sort_keys=True) for report in reports)
    assert walking == rolling


@pytest.mark.parametrize("baked_for", [ADULT, WHEELCHAIR], ids=["adult", "wheelchair"])
def test_a_roof_over_reached_floor_is_no_steep_ramp(baked_for):
    # a pitched roof, 1:2, over the ground the wheelchair reaches: no ramp it meets
    b = ground().ramp(0, 6, 8, 10, 3.0, 7.0)
    b.ramp(2, 0, 6, 1.5, 0, 0.5).box(6, 0, 8, 1.5, 0, 0.5)          # a 1:8 ramp it does
    report = navcell.check(navcell.build(b.mesh(), baked_for), (0, 3, 0), WHEELCHAIR)
    assert [round(r.value, 6) for r in report.steep_ramps] == [0.125]

def test_a_steep_ramp_names_its_own_faces():
    # the ground in two coplanar halves, one facet: facet and face numbers differ
    b = SceneBuilder().floor(-2, -2, 5, 12).floor(5, -2, 12, 12)
    b.ramp(2, 0, 6, 1.5, 0, 0.5).box(6, 0, 8, 1.5, 0, 0.5)
    mesh = b.mesh()
    ramps = navcell.check(navcell.build(mesh, ADULT), (0, 3, 0), WHEELCHAIR).steep_ramps
    assert len(ramps) == 1 and ramps[0].faces
    for f in ramps[0].faces:
        corners = mesh.vertices[mesh.polygons[f]]
        assert corners[:, 2].min() < corners[:, 2].max()      # the ramp's top


def test_a_steep_ramp_nobody_reaches_is_no_finding():
    b = ground().box(7, 7, 9, 9, 0, 1.2, bottom=True)
    b.wall(6.5, 6.5, 9.5, 6.5, 0, 2.5).wall(6.5, 9.5, 9.5, 9.5, 0, 2.5)
    b.wall(6.5, 6.5, 6.5, 9.5, 0, 2.5).wall(9.5, 6.5, 9.5, 9.5, 0, 2.5)
    b.ramp(7.0, 6.6, 9.0, 7.0, 0, 0.05)              # 1:8, walled in with the box
    cells = navcell.build(b.mesh(), ADULT)
    report = navcell.check(cells, (0, 0, 0), WHEELCHAIR)
    assert report.steep_ramps == []
    assert report.unreachable


@pytest.mark.parametrize("door, passes", [(1.0, True), (0.9, True), (0.85, True), (0.78, False)])
def test_a_door_wide_enough_for_the_wheelchair_or_not(door, passes):
    b = ground()
    b.wall(5, -2, 5, 3 - door / 2, 0, 2.5).wall(5, 3 + door / 2, 5, 12, 0, 2.5)
    b.wall(5, 3 - door / 2, 5, 3 + door / 2, 2.1, 2.5)
    rolling = reach_from(b, (2, 3, 0), WHEELCHAIR)
    assert rolling.contains(8, 3, 0) == passes
    assert reach_from(b, (2, 3, 0)).contains(8, 3, 0)     # on foot, both doors


def test_a_low_beam_is_walked_around_and_reported():
    b = ground().box(4, -2, 4.3, 7, 1.5, 1.7, bottom=True)   # a beam, open beyond y = 7
    cells = navcell.build(b.mesh(), ADULT)
    reach = navcell.reachable(cells, (2, 0, 0), ADULT)
    assert reach.contains(6, 0, 0)                        # around the beam's end
    assert not reach.contains(4.15, 0, 0)                 # under it: no clearance
    report = navcell.check(cells, (2, 0, 0), ADULT)
    low = report.low_headroom
    assert low and min(r.value for r in low) == pytest.approx(1.5)
    assert any(4 <= r.centroid[0] <= 4.3 for r in low)
    # under the beam no body stands, so nothing on the ground is unreachable (the beam's
    # top is walkable floor that no stair reaches, and is reported as such)
    assert [r.level for r in report.unreachable] == [pytest.approx(1.7)]


def test_a_storey_reached_only_by_stairs():
    b = ground().stairs(0, 0, 1.2, 10, 0.18, 0.28)
    b.floor(2.8, -2, 12, 12, z=1.8)
    cells = navcell.build(b.mesh(), ADULT)
    assert navcell.reachable(cells, (-1, 0.6, 0), ADULT).contains(8, 8, 1.8)
    rolling = navcell.reachable(cells, (-1, 0.6, 0), WHEELCHAIR)
    assert not rolling.contains(8, 8, 1.8) and rolling.contains(-1.5, 5, 0)
    report = navcell.check(cells, (-1, 0.6, 0), WHEELCHAIR)
    upstairs = [r for r in report.unreachable if r.level > 1.7]
    assert upstairs and upstairs[0].area > 50
    assert not navcell.check(cells, (-1, 0.6, 0), ADULT, riser=0.2).high_risers
    risers = navcell.check(cells, (-1, 0.6, 0), ADULT, riser=0.15).high_risers
    assert risers and risers[0].value == pytest.approx(0.18, abs=1e-6)


def test_area_faces_and_regions():
    b = ground(size=8).box(2, 2, 4, 4, 0, 3)              # a pillar in a 10 x 10 floor
    reach = reach_from(b, (0, 0, 0))
    expected = 100 - (2 + 0.5) ** 2                       # less the pillar and the radius
    assert reach.area == pytest.approx(expected, rel=0.08)
    assert reach.faces == [0]
    assert len(reach.regions) == 1 and reach.regions[0].level == 0


def test_a_start_off_the_model_reaches_nothing_and_says_so():
    reach = reach_from(ground(), (50, 50, 0))
    assert reach.area == 0 and not reach.contains(0, 0, 0) and not reach.on_floor
    report = navcell.check(navcell.build(ground().mesh()), (50, 50, 0))
    assert "over no floor" in report.lines()[0] and not report.to_dict()["start_on_floor"]
    assert reach_from(ground(), (1, 1, 0)).on_floor


@pytest.mark.parametrize("avatar", [ADULT, WHEELCHAIR])
def test_a_scene_with_no_floor_reaches_nothing_and_says_so(avatar, tmp_path):
    walls = SceneBuilder().wall(0, 0, 5, 0, 0, 2).wall(0, 0, 0, 5, 0, 2)
    cells = navcell.build(walls.mesh())
    reach = navcell.reachable(cells, (1, 1, 0), avatar)
    assert reach.area == 0 and reach.faces == [] and reach.regions == []
    assert not reach.contains(1, 1, 0)
    report = navcell.check(cells, (1, 1, 0), avatar)
    assert report.lines()[-1] == "no findings" and not report.findings()
    path = tmp_path / "walls.navcell.npz"
    navcell.save(cells, path)
    assert main(["check", str(path), "--from", "1,1,0", "-o", str(tmp_path / "out")]) == 0


def test_check_command_prints_and_writes_json_and_maps(tmp_path):
    b = ground().box(3, 2, 4, 6, 2.6, 2.8, bottom=True)         # a bridge with no way up
    b.box(-2, -2, 12, 12, 5, 5.2, bottom=True)                   # under a roof
    path = tmp_path / "bridge.navcell.npz"
    navcell.save(navcell.build(b.mesh()), path)
    out = tmp_path / "report"
    assert main(["check", str(path), "--from", "0,0,0", "-o", str(out)]) == 0
    data = json.loads((out / "bridge.check.json").read_text())
    assert data["unreachable"] and data["unreachable"][0]["level"] == pytest.approx(2.8)
    assert data["roofs"][0]["level"] == pytest.approx(5.2)
    maps = sorted(out.glob("bridge.check-storey*.png"))
    assert len(maps) == len(storeys(navcell.load(path)))
    assert all(m.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for m in maps)
    assert main(["check", str(path), "--from", "0,0"]) == 2


def test_bad_check_arguments_say_what():
    cells = navcell.build(ground().mesh())
    with pytest.raises(ValueError, match="spacing must be a positive number, got 0"):
        navcell.reachable(cells, (0, 0, 0), spacing=0)
    with pytest.raises(ValueError, match="headroom must be a positive number, got -1"):
        navcell.check(cells, (0, 0, 0), headroom=-1)


def test_the_next_tread_within_the_radius_lifts_the_band_into_a_low_slab():
    # a slab 1.75 m over tread 5 reaches down over tread 4: a body on tread 4 within its
    # radius of tread 5 has its band from there (rule 4's b_r), and its head in the slab,
    # though tread 5 is in the band of a body on the ground (a part both in the way of
    # some samples and lifting the band of others): the flight is closed above tread 4
    b = ground().stairs(0, -0.6, 1.2, 10, 0.17, 0.28)
    b.box(0.84, -1, 1.12, 1, 0.85 + 1.75, 2.8, bottom=True)
    cells = navcell.build(b.mesh())
    walker = navcell.Walker(cells)
    walker.place(-1, 0, 0)
    assert walker.move(2.7, 0, slide=False).event == "blocked"
    assert walker.position[2] == pytest.approx(0.68)
    reach = navcell.reachable(cells, (-1, 0, 0), ADULT, spacing=0.05)
    x, _, z = reach.positions().T
    on_tread_4 = np.abs(z - 0.68) < 1e-6
    assert on_tread_4.any() and x[on_tread_4].max() <= 1.12 - ADULT.radius + 1e-6
    assert not (z > 0.7).any()


def courtyard(roof=False):
    """Rooms round a courtyard, and galleries over its edge that no stair reaches; if
    asked, all of it under a roof."""
    b = SceneBuilder().floor(-2, -2, 26, 26)
    if roof:
        b.box(0, 0, 24, 24, 7, 7.2, bottom=True)
    for x0, y0, x1, y1 in ((0, 0, 11, 0), (13, 0, 24, 0), (24, 0, 24, 24), (24, 24, 0, 24),
                           (0, 24, 0, 0)):
        b.wall(x0, y0, x1, y1, 0, 7)
    for x0, y0, x1, y1 in ((8, 8, 11, 8), (13, 8, 16, 8), (16, 8, 16, 16), (16, 16, 8, 16),
                           (8, 16, 8, 8)):
        b.wall(x0, y0, x1, y1, 0, 3.2)
    for x0, y0, x1, y1 in ((6, 6, 18, 8), (6, 16, 18, 18), (6, 8, 8, 16), (16, 8, 18, 16)):
        b.box(x0, y0, x1, y1, 3.2, 3.4, bottom=True)
    b.wall(6, 0, 6, 2.5, 0, 3.2).wall(6, 3.4, 6, 6, 0, 3.2)        # a room, a 0.9 door
    return b.mesh()


@pytest.mark.parametrize("avatar", [ADULT, WHEELCHAIR], ids=["adult", "wheelchair"])
def test_a_courtyard_with_galleries_no_stair_reaches(avatar):
    cells = navcell.build(courtyard())
    reach = navcell.reachable(cells, (12, -1, 0), avatar)
    assert reach.contains(12, 12, 0)                      # the courtyard, through the door
    assert reach.contains(3, 3, 0)                        # the room beyond the 0.9 door
    assert reach.contains(12, 7, 0)                       # under the gallery
    assert not reach.contains(12, 7, 3.4) and not reach.contains(17, 12, 3.4)
    assert not reach.contains(30, 30, 0)                  # off the model
    report = navcell.check(cells, (12, -1, 0), avatar)
    # open to the sky and reached by nobody, the galleries are a roof; under a roof they
    # are a storey not reached
    assert not [r for r in report.unreachable if r.level > 3]
    assert report.roofs[0].area > 0.8 * (4 * 12 * 2 - 4 * 4)
    covered = navcell.build(courtyard(roof=True))
    report = navcell.check(covered, (12, -1, 0), avatar)
    galleries = [r for r in report.unreachable if 3 < r.level < 4]
    assert sum(r.area for r in galleries) > 0.8 * (4 * 12 * 2 - 4 * 4)



def test_an_edge_two_steep_facets_share_is_one_part():
    # a rock face of triangles, each steeper than walkable and none coplanar: an edge
    # two of them share stands in the way once
    b = ground()
    top = [(0.5, 3.6, 1.6), (1.5, 3.8, 1.3), (2.5, 3.5, 1.7), (3.5, 3.7, 1.4)]
    for k, (tx, ty, tz) in enumerate(top):
        b.face((k, 3, 0), (k + 1, 3, 0), (tx, ty, tz))
        if k + 1 < len(top):
            b.face((k + 1, 3, 0), top[k + 1], (tx, ty, tz))
    cells = navcell.build(b.mesh(), ADULT)
    grid = _Grid((0.0764, 0.1236), 0.2)
    samples = check_module._floor_samples(cells, ADULT, grid)
    parts = check_module._parts(cells, grid, samples)
    outline = np.arange(len(parts.i), len(parts.x))
    steep = outline[np.abs(cells.pieces.plane[parts.facet[outline], 2]) < ADULT.min_walkable_nz]
    ends = np.round(np.column_stack(parts.ends(steep)), 9)
    backward = (ends[:, 0] > ends[:, 2]) | ((ends[:, 0] == ends[:, 2]) & (ends[:, 1] > ends[:, 3]))
    ends[backward] = ends[backward][:, [2, 3, 0, 1]]
    assert len(steep) > 20 and len(np.unique(ends, axis=0)) == len(steep)

def test_the_grid_points_paired_with_a_segment_hold_every_one_within_reach():
    rng = np.random.default_rng(5)
    grid = _Grid((0.3819, -0.618), 0.2)
    reach = 0.39
    ends = rng.uniform(-2, 2, (300, 4))
    ends[:40, 2:] = ends[:40, :2]                       # points
    ends[40:80, 2] = ends[40:80, 0]                     # along y
    ends[80:120, 3] = ends[80:120, 1]                   # along x
    x0, y0, x1, y1 = ends.T
    i0 = np.floor((np.minimum(x0, x1) - reach - grid.x0) / grid.s).astype(np.int64)
    i1 = np.ceil((np.maximum(x0, x1) + reach - grid.x0) / grid.s).astype(np.int64)
    j0 = np.floor((np.minimum(y0, y1) - reach - grid.y0) / grid.s).astype(np.int64)
    j1 = np.ceil((np.maximum(y0, y1) + reach - grid.y0) / grid.s).astype(np.int64)
    part, i, j = _capsule_points(np.arange(300), i0, i1 - i0 + 1, j0, j1,
                                 _Capsules(x0, y0, x1, y1, reach), grid)
    found = set(zip(part.tolist(), i.tolist(), j.tolist()))
    box_fraction = len(found) / int(((i1 - i0 + 1) * (j1 - j0 + 1)).sum())
    for k in range(300):
        ii, jj = np.meshgrid(np.arange(i0[k], i1[k] + 1), np.arange(j0[k], j1[k] + 1))
        d = _point_segment(grid.x(ii), grid.y(jj), x0[k], y0[k], x1[k], y1[k])
        within = set(zip(ii[d <= reach].tolist(), jj[d <= reach].tolist()))
        assert within <= {(a, b) for p, a, b in found if p == k}
    assert box_fraction < 0.8        # fewer than the boxes' points


class _NoPatches(check_module._OpenFloor):
    def _find(self, samples, avatar, grid):
        pass


class _KeptPatches(check_module._OpenFloor):
    made = []

    def _find(self, samples, avatar, grid):
        super()._find(samples, avatar, grid)
        self.made.append((self, samples))


@pytest.mark.parametrize("avatar", [ADULT, WHEELCHAIR, navcell.Avatar.preset("paper"),
                                    navcell.Avatar(max_drop=0.1)],
                         ids=["adult", "wheelchair", "paper", "max_drop"])
def test_open_floor_reached_as_patches_is_what_the_links_reach(avatar, monkeypatch):
    # a patch of open floor stands for its interior samples' links: the same floor is
    # reached without it, on a floor with stairs of separate treads, a ramp, a box, a wall
    # and a slab over it on posts (floor under floor), and on a courtyard with a door and
    # galleries
    b = ground(size=22).stairs(15, 2, 1.2, 8, 0.17, 0.3).ramp(0, 15, 6, 16.2, 0, 0.6)
    b.box(5, 5, 6, 6, 0, 1).wall(10, 0, 10, 8, 0, 3)
    b.box(0, 8, 8, 14, 2.6, 2.8, bottom=True)
    for x, y in ((0, 8), (7.8, 8), (0, 13.8), (7.8, 13.8)):
        b.box(x, y, x + 0.2, y + 0.2, 0, 2.6)
    for mesh, stairs in ((b.mesh(), True), (courtyard(), False)):
        scene, start = navcell.build(mesh, ADULT), (12, -1, 0)
        _KeptPatches.made.clear()
        with monkeypatch.context() as m:
            m.setattr(check_module, "_OpenFloor", _KeptPatches)
            patched = navcell.reachable(scene, start, avatar)
        assert patched.reached_mask.sum() > 1000
        with monkeypatch.context() as m:
            m.setattr(check_module, "_OpenFloor", _NoPatches)
            linked = navcell.reachable(scene, start, avatar)
        assert np.array_equal(patched.reached_mask, linked.reached_mask)
        assert [r.tolist() for r in patched.rises] == [r.tolist() for r in linked.rises]
        # patches over floor under floor, and across pieces a step apart, were used
        (patches, samples), = _KeptPatches.made
        interior = np.flatnonzero(patches.interior)
        _, count = samples.at(samples.i[interior], samples.j[interior])
        assert (count > 1).any()
        if stairs and avatar.step_height > 0.17:      # the treads are steps up for it
            assert len(patches.rises[0]) and patched.reached_mask[patches.rises[0]].any()


def test_samples_sort_by_point_then_height_as_a_lexsort_does():
    # runs of keys as a raster gives them, points shared by several rows (up to the most
    # sorted by swaps, and more), equal heights
    rng = np.random.default_rng(3)
    most = check_module.SWAPPED_ROWS
    for n, points in ((0, 1), (1, 1), (2, 1), (50, 64), (5000, 5000 // most), (5000, 64)):
        point = np.sort(rng.integers(0, points, n)) if n < 5000 or points == 64 else \
            np.repeat(np.arange(points), most)[:n]
        rng.shuffle(point)
        i, j = point // 8 - 4, point % 8 - 4
        z = rng.integers(0, 3, n).astype(float)
        key = check_module._point_key(i, j)
        want = np.lexsort((z, j, i))
        assert np.array_equal(check_module._by_point_then_height(key, z), want)


def test_a_start_on_a_floor_no_grid_point_falls_on_reaches_nothing():
    # a strip 2 cm wide, the only floor a wheelchair may stand on, with a 1:8 ramp beside
    # it: no sample at all, and the search for steep ramps met the empty table
    mesh = SceneBuilder().box(0, 0, 0.02, 1.0, 0, 0.1).ramp(0.5, 0, 2.5, 1, 0, 0.25).mesh()
    cells = navcell.build(mesh, WHEELCHAIR)
    report = navcell.check(cells, (0.01, 0.5, 0.1))
    assert report.reachable_area == 0 and not report.reach.on_floor
    assert report.steep_ramps == [] and report.findings() == []
