"""Stairs as exported houses have them, besides the duplex's own: straight, L and U
flights, winders, closed and open risers, nosings, handrails and guards, under a slab
edge lower than the default avatar's clearance needs. The adult crouches under it and
the child walks, both to the upper floor, frame by frame as the walk operator moves
them."""

import pytest
from meshes import stair_house, u_stair_house
from walking import frames

import navcell

STAIRS = {
    # shape, rise, going, nosing, open risers
    "straight, closed": (stair_house, ("straight", 0.169, 0.27, 0.0, False)),
    "straight, open, nosed": (stair_house, ("straight", 0.18, 0.297, 0.035, True)),
    "L, closed, nosed": (stair_house, ("L", 0.176, 0.252, 0.02, False)),
    "L, open": (stair_house, ("L", 0.159, 0.257, 0.0, True)),
    # rise, going, treads of the first flight, winders, nosing, open risers
    "U, six winders, closed": (u_stair_house, (0.18, 0.26, 6, 6)),
    "U, four winders, open, nosed": (u_stair_house, (0.19, 0.25, 7, 4, 0.03, True)),
}


def climb(stair, avatar, slide=True, legs=None):
    """The walker after walking the stair's way from the ground floor (its first ``legs``
    legs, or all), and its steps."""
    make, args = STAIRS[stair]
    mesh, way = make(*args)
    walker = navcell.Walker(navcell.build(mesh, avatar))
    walker.place(*way[0], 0.0)
    steps = []
    for waypoint in way[1:][:legs]:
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


@pytest.mark.parametrize("stair", ["straight, closed", "L, closed, nosed",
                                   "U, six winders, closed"])
def test_without_crouching_the_slab_edge_stops_the_body_on_the_flight(stair):
    walker, steps = climb(stair, navcell.Avatar(), slide=False, legs=1)
    assert steps[-1].event == "blocked"
    assert 0.3 < walker.position[2] < 2.4
