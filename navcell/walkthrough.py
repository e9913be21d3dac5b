"""Walkthrough animation: a path walked by the rules, one camera pose per frame.

Pure Python on the core, tested without Blender; the walkthrough operator only reads a
curve's points and keys the poses on a camera. The avatar walks toward the point of the
path it should have reached by each frame, at walking speed: up stairs and under beams
(crouching), never through a wall; where the path runs into one it slides along it, and
each such stretch is reported as a ``Slide``. The eye is ``step.eye`` above the feet,
eased on stairs like the walk's, looking along the walked path (optionally at a point
``look_ahead`` further on, which tilts the view up and down stairs).
"""

import math
from dataclasses import dataclass, field

from .controller import EASE_SECONDS, Pose
from .walker import Walker

CATCH_UP = 1.5        # a walker held back by a wall catches up at most this much faster
TURN_AHEAD = 0.5      # metres: the view turns toward the walk this far ahead
SETTLE_SECONDS = 1.0  # at most this long at the end for the eye to settle on a stair
STUCK_SECONDS = 3.0   # at the end, stop trying to reach the last point after this long
REACHED = 0.01        # metres: closer than this to the last point is there


@dataclass
class Slide:
    """Frames ``first`` to ``last`` where the path ran into something and the avatar slid
    along it instead; (x, y) where it began, ``face`` what stopped it (-1: the model's edge
    or a drop)."""

    first: int
    last: int
    x: float
    y: float
    face: int


@dataclass
class Walkthrough:
    poses: list                     # one eye Pose per frame
    feet: list                      # the feet (x, y, z) per frame
    slides: list = field(default_factory=list)
    short_by: float = 0.0           # how far from the path's last point the walk ended

    @property
    def frames(self):
        return len(self.poses)


def walk_path(cells, points, fps=24.0, speed=1.4, avatar=None, look_ahead=0.0, ease=True,
              metre=1.0):
    """Walk ``points`` ((x, y, z) in order) at ``speed`` scene units per second; the poses
    of ``fps`` frames a second. ``metre`` is the scene units in a metre.

    The walk starts on the highest floor at the first point that is at most half the
    body's clearance above it: a path drawn on the floor, a little under it (a house on a
    plinth, the path at z = 0) or at eye height starts where it looks as if it would.
    After that the avatar follows the floors; the other points' z is not used."""
    if not (fps > 0 and speed > 0 and look_ahead >= 0):
        raise ValueError(f"walkthrough needs fps > 0, speed > 0 and look_ahead >= 0, got "
                         f"fps {fps}, speed {speed}, look_ahead {look_ahead}")
    path = _path(points)
    walker = Walker(cells, avatar)
    body = walker.avatar
    x, y, z = path[0]
    start = walker.place(x, y, body.placed_from(z))
    if start.face < 0:
        raise ValueError(f"the path starts at ({x:.2f}, {y:.2f}) over no floor of the bake")
    eyes, feet, events = _walk(walker, path, start, speed / fps, 1.0 / fps, ease,
                               REACHED * metre)
    poses = _look(eyes, look_ahead, TURN_AHEAD * metre, path)
    last = path[-1]
    short_by = math.hypot(feet[-1][0] - last[0], feet[-1][1] - last[1])
    return Walkthrough(poses, feet, _slides(events, feet),
                       short_by if short_by > REACHED * metre else 0.0)


def _path(points):
    """The points as (x, y, z) tuples without repeats in x, y; at least two."""
    path = []
    for point in points:
        try:
            x, y, z = (float(v) for v in point)
        except (TypeError, ValueError):
            raise ValueError(f"a path point must be (x, y, z), got {point!r}") from None
        if not all(math.isfinite(v) for v in (x, y, z)):
            raise ValueError(f"path point {len(path)} is not finite: {(x, y, z)}")
        if not path or math.hypot(x - path[-1][0], y - path[-1][1]) > 1e-9:
            path.append((x, y, z))
    if len(path) < 2:
        raise ValueError("a path needs at least two points apart")
    return path


def _point_at(path, lengths, s):
    """The (x, y) at arc length ``s`` along the path (horizontally)."""
    for (ax, ay, _), (bx, by, _), lo, hi in zip(path, path[1:], lengths, lengths[1:]):
        if s <= hi:
            t = (s - lo) / (hi - lo)
            return ax + (bx - ax) * t, ay + (by - ay) * t
    return path[-1][:2]


def _walk(walker, path, start, stride, dt, ease, reached):
    """Frame by frame toward where the path says the avatar should be: the eye points,
    the feet and each frame's event."""
    lengths = [0.0]
    for (ax, ay, _), (bx, by, _) in zip(path, path[1:]):
        lengths.append(lengths[-1] + math.hypot(bx - ax, by - ay))
    total = lengths[-1]
    eye = start.z + start.eye
    eyes, feet, events = [(start.x, start.y, eye)], [(start.x, start.y, start.z)], [None]
    s, extra, still = 0.0, 0, 0
    fps = 1.0 / dt
    while True:
        s = min(s + stride, total)
        if s >= total:
            extra += 1
        tx, ty = _point_at(path, lengths, s)
        x, y, _ = walker.position
        step = _stride_toward(walker, x, y, tx, ty, CATCH_UP * stride)
        target = step.z + step.eye
        eye = target + (eye - target) * math.exp(-dt / EASE_SECONDS) if ease else target
        if abs(eye - target) < 1e-4:
            eye = target
        eyes.append((step.x, step.y, eye))
        feet.append((step.x, step.y, step.z))
        events.append(step.blocked_by if step.event == "blocked" else None)
        moved = math.hypot(step.x - x, step.y - y) > 1e-6
        still = 0 if moved else still + 1
        there = math.hypot(path[-1][0] - step.x, path[-1][1] - step.y) <= reached
        if s >= total and eye == target and (there or still > fps * 0.5) or \
                extra > fps * (STUCK_SECONDS + SETTLE_SECONDS):
            return eyes, feet, events


def _stride_toward(walker, x, y, tx, ty, most):
    """One frame's move toward (tx, ty), at most ``most`` long."""
    dx, dy = tx - x, ty - y
    length = math.hypot(dx, dy)
    if length > most:
        dx, dy = dx * most / length, dy * most / length
    if length < 1e-9:
        return walker.move(x, y)
    return walker.move(x + dx, y + dy)


def _look(eyes, look_ahead, turn_ahead, path):
    """A pose per eye point: turned toward the walk ``turn_ahead`` (or ``look_ahead``)
    ahead, level, or tilted toward the eye ``look_ahead`` ahead when that is set."""
    walked = [0.0]
    for (ax, ay, _), (bx, by, _) in zip(eyes, eyes[1:]):
        walked.append(walked[-1] + math.hypot(bx - ax, by - ay))
    (x0, y0, _), (x1, y1, _) = path[0], path[1]
    yaw = math.atan2(y1 - y0, x1 - x0)
    poses = []
    ahead = 0
    for i, (x, y, z) in enumerate(eyes):
        ahead = max(ahead, i)
        reach = walked[i] + max(look_ahead, turn_ahead)
        while ahead + 1 < len(eyes) and walked[ahead] < reach:
            ahead += 1
        ax, ay, az = eyes[ahead]
        flat = math.hypot(ax - x, ay - y)
        if flat > turn_ahead / 5:   # nearer the end of the walk the direction is noise
            turn = math.atan2(ay - y, ax - x) - yaw
            yaw += (turn + math.pi) % (2 * math.pi) - math.pi   # unwrapped: no spins
        # toward the eye ahead, levelling out as the walk ends
        pitch = math.atan2(az - z, max(flat, look_ahead)) if look_ahead > 0 else 0.0
        poses.append(Pose(x, y, z, yaw, pitch))
    return poses


def _slides(blocked_by, feet):
    """The blocked frames (``blocked_by`` is None on the others), as stretches of
    consecutive frames."""
    slides = []
    for frame, face in enumerate(blocked_by):
        if face is None:
            continue
        if slides and slides[-1].last == frame - 1:
            slides[-1].last = frame
        else:
            slides.append(Slide(frame, frame, *feet[frame][:2], face))
    return slides


def camera_euler(yaw, pitch):
    """Blender's XYZ Euler rotation of a camera (it looks down its -Z, +Y up) looking along
    ``yaw`` about +Z from +X and ``pitch`` up from level, its horizon level."""
    return (math.pi / 2 + pitch, 0.0, yaw - math.pi / 2)


def resample(samples, fps):
    """Poses at 1/fps steps from time-stamped ones [(seconds, Pose), ...] (a recorded
    walk: its timer ticks unevenly), interpolated linearly, yaw unwrapped."""
    if not samples:
        return []
    times = [t - samples[0][0] for t, _ in samples]
    unwrapped = [samples[0][1].yaw]
    for _, pose in samples[1:]:
        turn = pose.yaw - unwrapped[-1]
        unwrapped.append(unwrapped[-1] + (turn + math.pi) % (2 * math.pi) - math.pi)
    poses = []
    k = 0
    for frame in range(int(times[-1] * fps + 1e-9) + 1):
        t = frame / fps
        while k + 2 < len(times) and times[k + 1] < t:
            k += 1
        a, b = samples[k][1], samples[min(k + 1, len(samples) - 1)][1]
        span = times[min(k + 1, len(times) - 1)] - times[k]
        u = min(max((t - times[k]) / span, 0.0), 1.0) if span > 0 else 0.0
        ya, yb = unwrapped[k], unwrapped[min(k + 1, len(samples) - 1)]
        poses.append(Pose(*(p + (q - p) * u for p, q in (
            (a.x, b.x), (a.y, b.y), (a.z, b.z), (ya, yb), (a.pitch, b.pitch)))))
    return poses
