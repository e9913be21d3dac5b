"""Stairs as exported houses have them, besides the duplex's own: straight and L flights,
closed and open risers, nosings, a handrail and a guard, under a slab edge lower than
the default avatar's clearance needs. The adult crouches under it and the child walks,
both to the upper floor, frame by frame as the walk operator moves them."""

import pytest
from meshes import stair_house
from walking import frames

import navcell

STAIRS = {
    # shape, rise, going, nosing, open risers
    "straight, closed": ("straight", 0.169, 0.27, 0.0, False),
    "straight, open, nosed": ("straight", 0.18, 0.297, 0.035, True),
    "L, closed, nosed": ("L", 0.176, 0.252, 0.02, False),
    "L, open": ("L", 0.159, 0.257, 0.0, True),
}


def climb(stair, avatar, slide=True):
    """The walker after walking the stair's way from the ground floor, and its steps."""
    mesh, way = stair_house(*STAIRS[stair])
    walker = navcell.Walker(navcell.build(mesh, avatar))
    walker.place(*way[0], 0.0)
    steps = []
    for waypoint in way[1:]:
        steps += frames(walker, waypoint, slide=slide)
    return walker, steps


@pytest.mark.parametrize("stair", STAIRS)
@pytest.mark.parametrize("name", ["adult", "child"])
def test_the_presets_climb_an_exported_stair_to_the_upper_floor(stair, name):
    walker, steps = climb(stair, navcell.Avatar.preset(name))
    assert walker.position[2] == pytest.approx(2.7, abs=1e-6), (stair, name)
    assert not any(step.event == "blocked" for step in steps[-30:])
    if name == "adult":
        # the slab edge over the flight is why: the adult crouches under it
        assert any(step.event == "crouched" for step in steps)


@pytest.mark.parametrize("stair", ["straight, closed", "L, closed, nosed"])
def test_without_crouching_the_slab_edge_stops_the_body_on_the_flight(stair):
    walker, steps = climb(stair, navcell.Avatar(), slide=False)
    assert steps[-1].event == "blocked"
    assert 0.3 < walker.position[2] < 2.4
