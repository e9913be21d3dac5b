"""Frame-by-frame tours over an obstacle course, every frame judged by the reference."""

import math

import numpy as np
import pytest
from meshes import BUILT, REAL, RECAST, noisy_ground, read_obj
from reference import Reference

import navcell
from navcell import bench
from navcell import walker as walker_module
from navcell.scenes import SceneBuilder


def obstacle_course():
    b = SceneBuilder().floor(-2, -2, 30, 6)
    b.stairs(2, 0, 1.2, 8, 0.17, 0.28)                       # up to a landing at 1.36
    b.box(4.24, 0, 7, 1.2, 0, 1.36)
    b.wall(7, -0.5, 7, 1.7, 1.36, 2.36)                      # a balustrade at its far end
    b.box(9, -1, 9.3, 1.5, 1.5, 1.7, bottom=True)            # a low beam
    b.box(11, 0.2, 12.5, 1.0, 0.72, 0.76, bottom=True)       # a table
    b.box(14, -1, 14.4, 3, 0, 0.15)                          # a curb
    b.box(16, 1.5, 17, 3, 0, 0.5)                            # a knee-high block
    b.ramp(18, -1, 21, 1, 0, 0.6)                            # a ramp up to a terrace
    b.box(21, -1, 23, 1, 0, 0.6)
    b.wall(25, -2, 25, 0.4, 0, 3).wall(25, 1.4, 25, 6, 0, 3)  # a wall with a doorway
    b.wall(25, 0.4, 25, 1.4, 2.1, 3)
    return b.mesh()


# legs that visit each obstacle: some end early, stopped, and the next leg goes on from
# there (a body that falls off a ledge higher than a step lands inside its own radius of
# the ledge, which stops it by rule 4; the tour never jumps off one)
WAYPOINTS = [(0, 0.6), (6.5, 0.6), (7.5, 0.6), (1, 0.6), (1, 2.5), (8.5, 2.5), (9.6, 0.5),
             (8.5, 2.2), (10, 2.2), (10.5, 0.6), (11.5, 0.6), (10.5, 2.2), (15, 2.2),
             (16.5, 2.2), (15.5, 0), (22.5, 0), (19, 0), (19, 2.2), (24, 2.2), (24, 0.9),
             (27, 0.9)]


@pytest.mark.parametrize("avatar", [navcell.Avatar(radius=0), navcell.Avatar()],
                         ids=["radius 0", "radius 0.25"])
def test_tour_frame_by_frame(avatar):
    mesh = obstacle_course()
    cells = navcell.build(mesh, avatar)
    ref = Reference(mesh.vertices, mesh.polygons, avatar)
    walker = navcell.Walker(cells)
    step = walker.place(*WAYPOINTS[0])
    state = (step.x, step.y, step.z, step.face)
    stride = 1.4 / 60
    frames = blocked = 0
    tol = 0.01 if avatar.radius == 0 else 0.03
    for goal in WAYPOINTS[1:]:
        for _ in range(2000):
            x, y = state[0], state[1]
            dist = math.hypot(goal[0] - x, goal[1] - y)
            if dist < 1e-6:
                break
            d = min(stride, dist)
            target = (x + (goal[0] - x) / dist * d, y + (goal[1] - y) / dist * d)
            got = walker.move(*target, slide=False)
            want = ref.move(state, target)
            frames += 1
            where = f"frame {frames} from {state} to {target}: {got} vs {want}"
            assert math.hypot(got.x - want.x, got.y - want.y) <= tol, where
            assert got.z == pytest.approx(want.z, abs=1e-3), where
            assert got.event == want.event, where
            assert got.eye == pytest.approx(want.eye, abs=1e-3), where
            state = (got.x, got.y, got.z, got.face)
            if got.event == "blocked":
                blocked += 1
                break
    assert frames > 1500 and blocked >= 4
    assert walker.position[:2] == pytest.approx((27, 0.9))


def test_the_first_walker_on_a_structure_collects_the_builds_garbage():
    """A build leaves the garbage collector much to look at; its full pass (tens of
    milliseconds with bpy imported) is run by the first walker on the structure, so that
    it does not fall in a frame of the walk. Later walkers run none."""
    import gc

    cells = navcell.build(obstacle_course(), navcell.Avatar())
    full = []

    def note(phase, info):
        if phase == "start" and info["generation"] == 2:
            full.append(info)

    gc.callbacks.append(note)
    try:
        navcell.Walker(cells)
        first = len(full)
        navcell.Walker(cells)
    finally:
        gc.callbacks.remove(note)
    assert first >= 1 and len(full) == first


def walked_course(cells):
    """A new walker after the course's legs, each walked until it is blocked."""
    walker = navcell.Walker(cells)
    walker.place(*WAYPOINTS[0])
    for x, y in WAYPOINTS[1:]:
        for _ in range(400):
            if walker.move(x, y).event == "blocked":
                break
    return walker


def test_a_walks_caches_give_the_garbage_collector_nothing_to_look_at():
    """Python's full collection looks through every container object alive, and comes
    when the objects that outlived the younger collections since the last one reach a
    quarter of the rest: a walk whose near lists held facet records (or tuples of them)
    brought it every few thousand frames on a big mesh, 30 ms in one frame. The caches
    hold plain values, so a walk over ground whose facet records exist already leaves
    nothing for it (the collections untrack the caches' entries: see the next test)."""
    import gc

    cells = navcell.build(obstacle_course(), navcell.Avatar())

    def tracked():
        for _ in range(5):
            gc.collect()
        return len(gc.get_objects())

    walked_course(cells)        # the facet records of the way are made
    before = tracked()
    walker = walked_course(cells)
    grown = tracked() - before
    lists = len(walker._near_cache) + len(walker._facts)
    assert lists > 50 and grown < lists / 10, (grown, lists)


def test_a_caches_entries_are_untracked_before_they_could_bring_on_a_full_pass():
    """A young collection untracks a tuple of plain values once the tuples in it are
    untracked, a level of nesting a collection, and what is still tracked when the middle
    generation's collection passes it on to the old one counts toward the next full pass.
    A near list kept as columns of tuples of outlines took four collections: a walk's
    lists brought a full pass every 20,000 frames (30 ms in one frame). Each entry is one
    flat tuple, untracked by the first two."""
    import gc

    cells = navcell.build(obstacle_course(), navcell.Avatar())
    walked_course(cells)    # the facet records of the way are made, their tuples untracked
    gc.collect()
    gc.collect()
    gc.disable()
    try:
        walker = walked_course(cells)       # its cache entries made with no collection
        entries = [*walker._near_cache.values(), *walker._facts.values()]
        gc.collect(0)
        gc.collect(1)
        tracked = sum(map(gc.is_tracked, entries))
    finally:
        gc.enable()
    assert len(entries) > 50 and tracked == 0, (tracked, len(entries))


def test_a_thin_body_makes_a_few_near_lists_a_frame():
    """Near lists are kept per square of the walk, a fraction of the radius across, and
    never less than for a radius of LEAST_UNIT: a body 2 mm wide made 46 a frame (each an
    index query), up the obstacle course's stair and along its landing, where a frame
    now makes none (on the fast path) to three (one or two where it looks, and a wider
    one for its safe disk); its moves are the same (a wider square's list holds what a
    narrower one's would, and a few facets more)."""
    cells = navcell.build(obstacle_course(), navcell.Avatar(radius=0.001))
    walker = navcell.Walker(cells)
    walker.place(*WAYPOINTS[0])
    made = []
    for _ in range(300):
        x, y, _ = walker.position
        walker.move(x + 1.4 / 60, y)
        made.append(walker._lists_made)
    assert walker.position[0] == pytest.approx(7.0, abs=0.01)    # up to the balustrade
    assert max(made) <= 3 and sum(made) <= 1.5 * len(made)


def fast_and_full(cells, avatar=None):
    """Two walkers on ``cells``, the second without the fast path, and a list that says
    of each move of the first whether it took it."""
    fast, full = navcell.Walker(cells, avatar), navcell.Walker(cells, avatar)
    full._fast_move = lambda tx, ty: None
    took, fast_move = [], fast._fast_move

    def counted(tx, ty):
        step = fast_move(tx, ty)
        took.append(step is not None)
        return step

    fast._fast_move = counted
    return fast, full, took


def same_frame(fast, full, target, where):
    """Both walkers' move toward ``target``, which must be the same frame."""
    got, want = fast.move(*target), full.move(*target)
    where = f"{where}, to {target}: {got} vs {want}"
    assert (got.x, got.y, got.z, got.eye) == pytest.approx(
        (want.x, want.y, want.z, want.eye), abs=1e-6), where
    assert (got.event, got.face) == (want.event, want.face), where
    return got


THIN = navcell.Avatar(radius=0.001)


@pytest.mark.parametrize("preset", ["default", "child", "wheelchair", "thin"])
def test_the_fast_path_walks_noisy_ground_as_the_full_path_does(preset):
    """On ground as a scan gives it (every triangle its own facet, one walkable patch) the
    fast path's safe disk spans the patch's facets, not one triangle: most frames take
    it (on a scanned courtyard the median frame fell from 240 to 40 us), and each is
    the frame the full path gives, the feet on the highest the foot reaches (rule 5). A
    thin body's safe disk is sized for LEAST_UNIT: one a few radii across would hold no
    frame's move (none took the fast path, and its frames took milliseconds of looks)."""
    avatar = {"default": navcell.Avatar(), "thin": THIN}.get(preset) or \
        navcell.Avatar.preset(preset)
    cells = navcell.build(noisy_ground(np.random.default_rng(5)), avatar)
    fast, full, took = fast_and_full(cells, avatar)
    goals = [(0.6, 0.6), (4.0, 0.7), (7.2, 2.0), (4.5, 4.5), (6.0, 6.2), (1.5, 6.5),
             (3.3, 6.0), (3.3, 4.0), (0.6, 4.4), (0.6, 7.4), (7.4, 7.4), (7.4, 2.5),
             (3.0, 2.0)]
    for walker in (fast, full):
        walker.place(*goals[0])
    stride = 1.4 / 60
    for goal in goals[1:]:
        for _ in range(1000):
            x, y, _ = fast.position
            dist = math.hypot(goal[0] - x, goal[1] - y)
            if dist < 1e-6:
                break
            d = min(stride, dist)
            target = (x + (goal[0] - x) / dist * d, y + (goal[1] - y) / dist * d)
            got = same_frame(fast, full, target, f"{len(took)} frames in")
            if got.event == "blocked" and math.hypot(got.x - x, got.y - y) < 1e-7:
                break
    # one triangle at a time, 4% of the frames took it; a wheelchair's knee is its 2 cm
    # step, which the ground's noise comes near
    least = {"wheelchair": 0.3, "thin": 0.45}.get(preset, 0.6)
    assert len(took) > 400 and sum(took) > least * len(took), (sum(took), len(took))


@pytest.mark.parametrize("name", ["nav_test", "dungeon", "undulating"])
def test_frame_by_frame_tours_on_the_recast_levels(name):
    """A body walked a frame at a time over a real level, turning now and then, as the
    walk operator walks it, each frame judged by the reference from where the walker
    stands (the fast path's safe disks span the levels' triangulated slopes): within the
    rules' tolerances, a stop on a slope within its precision, and the events but for a
    few small rises of a slope that the reference, at its 4 mm samples, calls steps."""
    mesh = read_obj(RECAST / f"{name}.obj")
    avatar = navcell.Avatar()
    cells = navcell.build(mesh, avatar)
    ref = Reference(mesh.vertices, mesh.polygons, avatar)
    rng = np.random.default_rng(4)
    walker = navcell.Walker(cells)
    step = walker.place(*bench.floor_start(cells, mesh, rng))
    state, heading, jitter = (step.x, step.y, step.z, step.face), rng.uniform(0, 6.3), 0
    for frame in range(600):
        if rng.random() < 0.02:
            heading += rng.normal(0, 1.0)
        target = (state[0] + 1.4 / 60 * math.cos(heading),
                  state[1] + 1.4 / 60 * math.sin(heading))
        got, want = walker.move(*target, slide=False), ref.move(state, target)
        where = f"frame {frame} from {state} to {target}: {got} vs {want}"
        stopped = got.event == want.event == "blocked"
        assert math.hypot(got.x - want.x, got.y - want.y) <= 0.01, where
        assert got.z == pytest.approx(want.z, abs=0.005 if stopped else 1e-3), where
        if got.event != want.event:
            assert {got.event, want.event} <= {"moved", "stepped", "fell"}, where
            jitter += 1
        if got.event == "blocked":
            heading += rng.uniform(1.5, 4.5)
        state = (got.x, got.y, got.z, got.face)
    assert jitter <= 12


@pytest.mark.parametrize("avatar", [navcell.Avatar(), THIN], ids=["default", "thin"])
@pytest.mark.parametrize("path", [RECAST / "dungeon.obj", REAL / "recast4j_house.obj"],
                         ids=["dungeon", "recast4j house"])
def test_the_fast_path_gives_the_full_paths_frames_on_real_meshes(path, avatar):
    """Frame-by-frame tours of a real level with and without the fast path: the same
    frames (the dungeon's and the house's floors are triangulated patches, slopes and
    roofs), and over a third of them on the fast path, a thin body's too."""
    mesh = read_obj(path)
    cells = navcell.build(mesh, avatar)
    rng = np.random.default_rng(1)
    fast, full, took = fast_and_full(cells, avatar)
    start = bench.floor_start(cells, mesh, rng)
    fast.place(*start)
    full.place(*start)
    heading = rng.uniform(0, 6.3)
    for frame in range(1200):
        if rng.random() < 0.02:
            heading += rng.normal(0, 1.0)
        x, y, _ = fast.position
        target = (x + 1.4 / 60 * math.cos(heading), y + 1.4 / 60 * math.sin(heading))
        if same_frame(fast, full, target, f"frame {frame}").event == "blocked":
            heading += rng.uniform(1.5, 4.5)
    assert sum(took) > 0.35 * len(took), (sum(took), len(took))


def triangulated_box(b, x0, y0, x1, y1, z0, z1):
    """A box of two triangles a side (as exports give them): each side a facet of two
    faces, which rule 6 holds the body by one at a time."""
    c = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
    b.face(*[(x, y, z1) for x, y in c][:3]).face(*[(x, y, z1) for x, y in (c[0], c[2], c[3])])
    for (ax, ay), (bx, by) in zip(c, c[1:] + c[:1]):
        b.face((ax, ay, z0), (bx, by, z0), (bx, by, z1)).face((ax, ay, z0), (bx, by, z1),
                                                              (ax, ay, z1))
    return b


class _Forgetful(dict):
    """A walker's kept distances that keep nothing."""

    def get(self, key, default=None):
        return default

    def __setitem__(self, key, value):
        pass


def slot_cells():
    """A 12 cm slot between two slabs, 0.9 m deep: a body fallen in has both slabs' sides
    and tops within its radius (rule 6 holds it by each face)."""
    b = SceneBuilder()
    triangulated_box(b, -4, 0, 8, 4, -0.3, 0.0)
    triangulated_box(b, -4, 4.12, 8, 8, -0.3, 0.0)
    triangulated_box(b, -4, 4.0, 8, 4.12, -1.0, -0.9)           # the slot's bottom
    return navcell.build(b.mesh(), navcell.Avatar())


def pushing_frames(walker, frames, seed, each=None):
    """Frames toward random headings, a new one each time the walker is blocked; ``each``
    (target, frame number) gives the frame's step (default: the walker's move). The count
    of blocked frames."""
    rng = np.random.default_rng(seed)
    heading, blocked = rng.uniform(0, 6.3), 0
    for frame in range(frames):
        x, y, _ = walker.position
        target = (x + 1.4 / 60 * math.cos(heading), y + 1.4 / 60 * math.sin(heading))
        step = each(target, frame) if each else walker.move(*target)
        if step.event == "blocked":
            blocked += 1
            heading = rng.uniform(0, 6.3)
    return blocked


def test_a_body_held_in_a_slot_walks_the_same_with_its_distances_kept():
    """Pushing against the slot's sides, a held body looks at the same points frame after
    frame, and the distances it keeps give the frames that working them out again
    gives."""
    cells = slot_cells()
    kept, again = navcell.Walker(cells), navcell.Walker(cells)
    again._distances = _Forgetful()
    hits = []

    class Counting(dict):
        def get(self, key, default=None):
            found = super().get(key, default)
            hits.append(found is not None)
            return found

    kept._distances = Counting()
    for walker in (kept, again):
        assert walker.place(2.0, 4.06).z == pytest.approx(-0.9)
    blocked = pushing_frames(kept, 300, 7,
                             lambda target, k: same_frame(kept, again, target, f"frame {k}"))
    assert blocked > 100 and sum(hits) > 100, (blocked, sum(hits), len(hits))
    assert kept.position[2] == pytest.approx(-0.9)


class _Unpressed(navcell.Walker):
    """A walker that never knows it was stopped where it stands."""

    _stuck = property(lambda self: None, lambda self, where: None)

    def _nowhere(self, stop, start):
        return False


def test_a_body_stuck_where_it_stands_looks_there_first():
    """A body fallen into a shaft 30 cm across has its sides within its radius all round:
    every way nears one (rule 6), so every move ends where it began. Pushing on, it looks
    a stop's precision on first, and its frames are those of a walker that looks at the
    way's end first, in fewer looks (on the dungeon, fallen into such a shaft, frames of
    2-16 ms fell to 0.8)."""
    b = SceneBuilder()
    for x0, y0, x1, y1 in ((-4, -4, 4, 0), (-4, 0.3, 4, 4), (-4, 0, 0, 0.3), (0.3, 0, 4, 0.3)):
        triangulated_box(b, x0, y0, x1, y1, -0.3, 0.0)
    triangulated_box(b, 0, 0, 0.3, 0.3, -1.0, -0.9)             # the shaft's bottom
    cells = navcell.build(b.mesh(), navcell.Avatar())
    (pressed, fewer), (unpressed, more) = (counting_looks(w(cells)) for w in
                                           (navcell.Walker, _Unpressed))
    for walker in (pressed, unpressed):
        assert walker.place(0.15, 0.15).z == pytest.approx(-0.9)
    blocked = pushing_frames(pressed, 100, 7, lambda target, k: same_frame(
        pressed, unpressed, target, f"frame {k}"))
    assert blocked == 100 and pressed.position[:2] == pytest.approx((0.15, 0.15))
    assert len(fewer) < 0.75 * len(more), (len(fewer), len(more))


def counting_looks(walker):
    """The walker, and a list that gets an item at each of its looks at the body."""
    sample, looks = walker._body_sample, []

    def counted(*args, **kwargs):
        looks.append(1)
        return sample(*args, **kwargs)

    walker._body_sample = counted
    return walker, looks


@pytest.mark.parametrize("angle", [10, 85])
def test_a_body_sliding_along_a_wall_looks_where_it_stands_first(angle):
    """Walking into a wall aslant, each move's first leg stops where it begins and the
    body slides: the next move looks a stop's precision on first, and gives the frames
    of a walker that looks at the way's end first, in fewer looks."""
    cells = navcell.build(SceneBuilder().floor(-1, -1, 40, 4).wall(-1, 2, 40, 2, 0, 3).mesh(),
                          navcell.Avatar())
    (pressed, fewer), (unpressed, more) = (counting_looks(w(cells)) for w in
                                           (navcell.Walker, _Unpressed))
    heading, stride = math.radians(angle), 1.4 / 60
    for walker in (pressed, unpressed):
        walker.place(0, 1.7)
    for frame in range(120):
        x, y, _ = pressed.position
        target = (x + stride * math.cos(heading), y + stride * math.sin(heading))
        same_frame(pressed, unpressed, target, f"frame {frame}")
    assert pressed.position[1] == pytest.approx(2 - 0.25, abs=1e-3)
    assert len(fewer) < 0.75 * len(more), (len(fewer), len(more))


# frames of a child's tour of the dungeon, crouched in a crevice of steep rock faces:
# (where it stands, where the frame's move goes)
CREVICE = [((-9.17516163302816, 22.478270604037917, 13.9017),
            (-9.154577291511838, 22.489258293912673)),
           ((-10.939401582844681, 22.343131771579674, 13.9577),
            (-10.961431815042364, 22.33544325327244)),
           ((5.7764373711925, 35.239084185050075, 14.008),
            (5.799664617558817, 35.241306677048456))]


def test_a_crouched_body_in_a_crevice_pins_its_stops_in_a_few_looks(monkeypatch):
    """In a crevice every way soon meets a rock face within the radius. When the stop
    pinned by what stopped the body turns out to be another face's, that face alone is
    narrowed on next (not everything within the radius); a slide the same way as the one
    that went nowhere, but for a hair (the face met at another point), is not tried
    again; and a stop within a millimetre of the start, which leaves the body where it
    stood, is not narrowed on for the eye. These frames took 31-39 looks (up to 7 ms on
    the tour) and now take at most 27, with the same results as the first two ways."""
    cells = navcell.build(read_obj(RECAST / "dungeon.obj"), navcell.Avatar.preset("child"))
    counts = {}
    for way, rounds, same in (("now", walker_module.BLOCKER_ROUNDS, walker_module.SAME_LEG),
                              ("before", 2, -1.0)):
        monkeypatch.setattr(walker_module, "BLOCKER_ROUNDS", rounds)
        monkeypatch.setattr(walker_module, "SAME_LEG", same)
        walker, looks = counting_looks(navcell.Walker(cells))
        counts[way] = []
        for start, target in CREVICE:
            walker.place(*start)
            del looks[:]
            step = walker.move(*target)
            counts[way].append((len(looks), step))
    for (looks, got), (looked, want) in zip(counts["now"], counts["before"]):
        assert got.event == want.event == "blocked" and got.blocked_by == want.blocked_by
        assert (got.x, got.y, got.eye) == pytest.approx((want.x, want.y, want.eye), abs=1e-3)
        assert looks <= 27 and looks <= looked, (looks, looked)
    assert sum(c for c, _ in counts["now"]) < sum(c for c, _ in counts["before"])


def balusters(count, spacing=0.12, radius=0.015, height=0.9, sides=16):
    """A floor and a row of round balusters along y = 0, each its sides of two triangles
    and a fan on top, as an IFC export gives them."""
    b = SceneBuilder().floor(-1, -1, count * spacing + 1, 1)
    for k in range(count):
        x = (k + 0.5) * spacing
        ring = [(x + radius * math.cos(2 * math.pi * i / sides),
                 radius * math.sin(2 * math.pi * i / sides)) for i in range(sides)]
        b.new_object()
        for (ax, ay), (bx, by) in zip(ring, ring[1:] + ring[:1]):
            b.face((ax, ay, 0), (bx, by, 0), (bx, by, height))
            b.face((ax, ay, 0), (bx, by, height), (ax, ay, height))
        for i in range(1, sides - 1):
            b.face((*ring[0], height), (*ring[i], height), (*ring[i + 1], height))
    return b.mesh()


def test_a_body_held_by_a_guard_slides_where_it_stands_first():
    """Placed 10 cm from a guard's balusters (held by a few hundred of their faces), a
    body walking aslant into them or along them is stopped where it stands, and so is
    each slide: from the second slide on, a slide from where the last went nowhere looks
    a stop's precision on first. The same frames as a walker that never knows a leg went
    nowhere, in fewer looks (on a test landing beside such a guard the worst frames
    fell from 32-86 ms to 21-33)."""
    cells = navcell.build(balusters(12), navcell.Avatar())
    fewer = more = 0
    for heading in (20, 140, 300):
        (knowing, looked), (unknowing, unlooked) = (counting_looks(w(cells)) for w in
                                                    (navcell.Walker, _Unpressed))
        for walker in (knowing, unknowing):
            walker.place(0.7, 0.1)
        angle = math.radians(heading)
        got = same_frame(knowing, unknowing, (0.7 + 0.023 * math.cos(angle),
                                              0.1 + 0.023 * math.sin(angle)), f"{heading}")
        assert got.event == "blocked" and (got.x, got.y) == pytest.approx((0.7, 0.1))
        fewer, more = fewer + len(looked), more + len(unlooked)
    assert fewer < 0.7 * more, (fewer, more)


class _Measuring(navcell.Walker):
    """A walker that measures every face holding the body at every look (rule 6)."""

    def _recedes(self, key, f, start, qx, qy, base, base_r):
        return False


def counting_measures(walker):
    """The walker, and a list that gets an item at each rule 6 measure it takes."""
    measures = []
    for name in ("_band_distance", "_nearer"):
        method = getattr(walker, name)

        def counted(*args, _method=method, **kwargs):
            measures.append(1)
            return _method(*args, **kwargs)

        setattr(walker, name, counted)
    return walker, measures


def test_a_held_body_measures_a_face_that_recedes_once_a_leg():
    """Placed 10 cm from a guard's balusters, held by their faces, a body walking away,
    along or aslant: a convex face under the head's rim whose part in the band is no
    nearer a probe's distance on is no nearer anywhere on the leg (its distance is a
    convex function of the way), and is not measured again at the leg's later looks. The
    same frames as a walker that measures every face at every look, with fewer measures,
    a third fewer walking away (a frame held by 300 faces beside a landing's guard: 120
    to 60 ms profiled)."""
    cells = navcell.build(balusters(12), navcell.Avatar())
    counts = {}
    for heading in (90, 60, 0, 180, 250):
        (once, measured), (every, all_measured) = (counting_measures(w(cells)) for w in
                                                   (navcell.Walker, _Measuring))
        for walker in (once, every):
            walker.place(0.7, 0.1)
        angle = math.radians(heading)
        for k in range(12):
            x, y, _ = every.position
            same_frame(once, every, (x + 0.023 * math.cos(angle),
                                     y + 0.023 * math.sin(angle)), f"{heading}, frame {k}")
        counts[heading] = len(measured), len(all_measured)
    assert sum(a for a, _ in counts.values()) < sum(b for _, b in counts.values()), counts
    assert counts[90][0] < 0.75 * counts[90][1], counts


class _Bisecting(navcell.Walker):
    """A walker that never knows where rule 4's b_r may jump: it halves every span whose
    b_r changes faster than a slope."""

    def _jump_times(self, leg, sample):
        return None


@pytest.mark.parametrize("avatar", [navcell.Avatar.preset("adult"), navcell.Avatar()],
                         ids=["adult", "default"])
def test_b_r_swept_along_a_handrail_is_looked_at_only_where_it_may_jump(avatar):
    """On a spiral stair's landing beside its guard, held by the guard's rail and
    balusters (57 facets), a 2.3 cm move away from the guard sweeps the rim of the radius
    along the sloped top of the stair's handrail below the landing's edge: b_r falls
    3.4 cm per cm, faster than any slope, without a jump, until the handrail leaves the
    radius. The walker looks either side of where the radius's circle leaves it (and at
    no touch where the next triangle of the handrail's top comes no higher), and makes
    the move of a walker that halves every span, and of the reference, in a quarter of
    the looks or fewer (6 and 4 to its 28 and 26; the move took 0.1-0.5 s)."""
    mesh = read_obj(BUILT / "guard_landing.obj", y_up=False)
    cells = navcell.build(mesh, avatar)
    start, target = (-0.6944, -0.9987, 3.0), (-0.7078, -1.0174)
    (knowing, fewer), (bisecting, more) = (counting_looks(w(cells)) for w in
                                           (navcell.Walker, _Bisecting))
    for walker in (knowing, bisecting):
        walker.place(*start)
    got = same_frame(knowing, bisecting, target, "the move")
    assert len(fewer) * 4 <= len(more), (len(fewer), len(more))
    ref = Reference(mesh.vertices, mesh.polygons, avatar)
    floor, face = ref.place(*start)
    want = ref.move((*start[:2], floor, face), target)
    assert (got.x, got.y, got.z, got.eye, got.event) == \
        (pytest.approx(want.x, abs=0.01), pytest.approx(want.y, abs=0.01),
         pytest.approx(want.z, abs=1e-3), pytest.approx(want.eye, abs=1e-3), want.event)


def test_a_body_held_under_a_ceiling_of_many_triangles_walks_by_the_rules():
    """A sloped ceiling triangulated on a half-metre grid is one facet of more faces than
    are looked through one by one (cells.FEW_FACES): a body with it over its head is held
    by it face by face (rule 6) and walks where the reference does."""
    slope = math.tan(math.radians(48))
    b = SceneBuilder().floor(0, 0, 3, 3).new_object()
    for i in range(4):
        for j in range(4):
            c = [(i * 0.5, j * 0.5), ((i + 1) * 0.5, j * 0.5), ((i + 1) * 0.5, (j + 1) * 0.5),
                 (i * 0.5, (j + 1) * 0.5)]
            ring = [(x, y, 1.0 + y * slope) for x, y in reversed(c)]
            b.face(*ring[:3]).face(ring[0], ring[2], ring[3])
    mesh, avatar = b.mesh(), navcell.Avatar()
    cells = navcell.build(mesh, avatar)
    assert np.diff(cells.pieces.face_start).max() > navcell.cells.FEW_FACES
    ref, walker = Reference(mesh.vertices, mesh.polygons, avatar), navcell.Walker(cells)
    rng = np.random.default_rng(11)
    for _ in range(12):
        x, y = rng.uniform(0.3, 1.7), rng.uniform(0.2, 0.5)    # the ceiling 1.2-1.6 m up
        z, face = ref.place(x, y)
        walker.place(x, y)
        angle = rng.uniform(0, 2 * math.pi)
        tx, ty = x + 0.3 * math.cos(angle), y + 0.3 * math.sin(angle)
        got, want = walker.move(tx, ty, slide=False), ref.move((x, y, z, face), (tx, ty))
        assert math.hypot(got.x - want.x, got.y - want.y) < 0.03 and got.event == want.event
