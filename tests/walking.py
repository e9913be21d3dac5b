"""Walking the way the walk operator does: small time steps toward a goal."""

import math

import navcell


def frames(walker, goal, speed=1.4, hz=60, limit=20000, slide=True):
    """Steps of a frame-by-frame walk toward ``goal`` until it is reached or blocked."""
    steps = []
    gx, gy = goal
    for _ in range(limit):
        x, y, _ = walker.position
        dx, dy = gx - x, gy - y
        dist = math.hypot(dx, dy)
        if dist < 1e-9:
            break
        stride = min(speed / hz, dist)
        step = walker.move(x + dx / dist * stride, y + dy / dist * stride, slide=slide)
        steps.append(step)
        if step.event == "blocked" and math.hypot(step.x - x, step.y - y) < 1e-7:
            break
    return steps


def walker_on(builder, start, avatar=None, **avatar_changes):
    avatar = avatar or navcell.Avatar(**avatar_changes)
    cells = navcell.build(builder.mesh(), avatar)
    walker = navcell.Walker(cells)
    walker.place(*start)
    return walker


def rises(steps, start_z):
    zs = [start_z] + [s.z for s in steps]
    return [b - a for a, b in zip(zs, zs[1:])]
