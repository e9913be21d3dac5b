"""With a radius, a move that does not fall ends at least a radius from every obstacle in
the body band (RULES.md rule 4), judged by the reference at the end point."""

import math

import numpy as np
import pytest
from meshes import random_course
from reference import Reference

import navcell
from navcell.scenes import SceneBuilder


@pytest.mark.parametrize("seed", range(10))
def test_moves_end_clear_of_obstacles(seed):
    avatar = navcell.Avatar()
    rng = np.random.default_rng(500 + seed)
    mesh = random_course(rng)
    cells = navcell.build(mesh, avatar)
    ref = Reference(mesh.vertices, mesh.polygons, avatar)
    # the judge at the end: a hair less radius for its sampled disk, and the 0.02 that
    # RULES.md allows either way at the step threshold
    judge = Reference(mesh.vertices, mesh.polygons,
                      avatar.replaced(radius=avatar.radius - 0.005,
                                      step_height=avatar.step_height + 0.02))
    walker = navcell.Walker(cells)
    # the same moves with drops of more than a step forbidden: tells which moves drop
    no_drops = navcell.Walker(cells, avatar.replaced(max_drop=avatar.step_height))
    checked = 0
    for _ in range(25):
        x, y = rng.uniform(0.2, 11.8, 2)
        start = walker.place(x, y)
        ref.focus(x - 1, y - 1, x + 1, y + 1)
        if ref.blocked_at(x, y, start.z) is not None:
            continue          # placed inside a radius already: RULES.md lets it not move
        angle, dist = rng.uniform(0, 2 * math.pi), rng.uniform(0.2, 4)
        target = (x + dist * math.cos(angle), y + dist * math.sin(angle))
        end = walker.move(*target, slide=False)
        no_drops.place(x, y)
        if no_drops.move(*target, slide=False).blocked_by == -1:
            continue          # a drop off a ledge lands inside the ledge's radius (rule 4)
        judge.focus(end.x - 1, end.y - 1, end.x + 1, end.y + 1)
        # rule 4 only: a stop by rule 3 stands on the very edge of what stopped it
        assert judge.blocked_at(end.x, end.y, end.z, centre=False) is None, (x, y, end)
        checked += 1
    assert checked >= 10


def test_sliding_along_a_railing_does_not_crouch():
    """An adult (who crouches) walks into a railing 1.2 m high at 45 degrees and slides
    along it, frame by frame: it stands clear of the railing's radius, and its eye stays
    up (standing on the touch, the railing's top at the rim crouched it to 1.25)."""
    b = SceneBuilder().floor(-3, -3, 3, 3)
    b.new_object().box(-3, 1.0, 3, 1.1, 0.0, 1.2)
    walker = navcell.Walker(navcell.build(b.mesh(), navcell.Avatar.preset("adult")))
    walker.place(0.0, 0.3)
    steps = []
    for _ in range(60):
        x, y, _ = walker.position
        steps.append(walker.move(x - 0.016, y + 0.016))
    assert steps[-1].event == "blocked" and walker.position[0] < -0.5
    assert 0.75 - 1e-5 < walker.position[1] < 0.75
    assert all(step.eye == 1.6 for step in steps)
