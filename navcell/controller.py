"""The walk controller: held keys, mouse motion and elapsed time in; a camera pose out.

Pure Python on the core, so tests drive it directly; the modal walk operator only turns
Blender's events into ``Inputs`` and applies the ``Pose``. Movement is time-based, so
the distance walked does not depend on the frame rate: a long frame is walked as several
moves of at most a stride each, never cut short.
"""

import math
from dataclasses import dataclass

from .geometry import decimals
from .walker import Walker

MAX_PITCH = math.radians(89.0)
EASE_SECONDS = 0.12      # time constant of the eye following a step or a fall
SPEED_STEP = 1.25        # one wheel notch or +/- changes the speed by this factor
RUN, SLOW = 2.0, 0.5
MAX_MOVES = 40           # moves a frame is split into at most (then strides lengthen)
# of several moves in one frame, the one the frame reports (RULES.md's order, blocked first)
PRECEDENCE = ("blocked", "crouched", "teleported", "fell", "stepped", "moved")
RULES = {"wall": "wall", "step": "step {:.2f}", "headroom": "headroom {:.2f}",
         "drop": "drop", "edge": "edge of the model"}


def _rank(step):
    return PRECEDENCE.index(step.event) if step.event in PRECEDENCE else len(PRECEDENCE)


def start_point(cells, avatar, eye, centre=None, cursor=None):
    """Where a walk begins: (x, y, z) to place the feet from (``Walker.place``: the floor
    under (x, y) within a step of z) and what it is, 'eye', 'centre' or 'cursor'.

    Under the eye when the eye is at about standing height over a floor there (a view
    already inside the model); else under the view's centre; else under the 3D cursor
    (when the view's centre is outside the model), those two on a floor or a little
    under it (``Avatar.placed_from``: the cursor at z = 0 under a house on a plinth);
    else under the eye after all (the walker is then outside).
    """
    x, y, z = eye
    standing = avatar.eye_height + avatar.clearance
    if any(0 <= z - h <= standing for _, h in cells.surfaces_at(x, y)):
        return (x, y, z - avatar.eye_height), "eye"
    for point, what in ((centre, "centre"), (cursor, "cursor")):
        if point is not None and cells.surfaces_at(point[0], point[1]):
            return (point[0], point[1], avatar.placed_from(point[2])), what
    return (x, y, z - avatar.eye_height), "eye"


@dataclass
class Inputs:
    """What the user is doing this frame: held movement keys as -1, 0 or 1, mouse motion
    in pixels since the last frame."""

    forward: float = 0.0     # W / S, arrows up / down
    right: float = 0.0       # D / A, arrows right / left
    up: float = 0.0          # E / Q, fly mode only
    run: bool = False        # Shift
    slow: bool = False       # Alt
    look_x: float = 0.0      # mouse motion, pixels
    look_y: float = 0.0


@dataclass
class Pose:
    """The eye (x, y, z) and where it looks: yaw about +Z from +X, pitch up from level."""

    x: float
    y: float
    z: float
    yaw: float
    pitch: float


class WalkController:
    def __init__(self, cells, avatar=None, speed=1.4, sensitivity=0.002, ease=True,
                 object_names=None):
        self.walker = Walker(cells, avatar)
        self.avatar = self.walker.avatar
        self.speed = speed                  # scene units per second
        self.sensitivity = sensitivity      # radians per pixel of mouse motion
        self.ease = ease
        self.object_names = object_names or {}   # object id -> name, for what stopped us
        self.fly = False
        self.collision = True
        self.event = "moved"
        self.stop = None                    # the last blocked move's navcell.Stop
        self.blocker = None                 # the name of the object that stopped it
        self.yaw = self.pitch = 0.0
        self.eye = self.avatar.eye_height   # eye above the feet (lower when crouched)
        self.eye_z = 0.0
        self._fly_xy = (0.0, 0.0)   # where a flight is: the walker stays where it took off
        # the longest single move: a tread or a body radius, so steps and slides stay fine
        self._stride = max(self.avatar.radius, self.avatar.step_height) or \
            self.avatar.clearance / 10

    # ----- state --------------------------------------------------------------------------
    def start(self, eye_x, eye_y, eye_z, yaw, pitch):
        """Begin at an eye position: the feet go on the surface under the eye."""
        return self.start_on(eye_x, eye_y, eye_z - self.avatar.eye_height, yaw, pitch)

    def start_on(self, x, y, z, yaw, pitch):
        """Begin standing on the floor under (x, y) within a step of ``z``."""
        self.yaw = yaw
        self.pitch = max(-MAX_PITCH, min(MAX_PITCH, pitch))
        self._took(self.walker.place(x, y, z))
        if self.event == "moved":       # placed where asked: nothing has happened yet
            self.event = "standing"
        self.eye_z = self._target_eye()
        return self.pose()

    def toggle_fly(self):
        """Tab / G: walk <-> fly. Landing puts the feet on the floor below them."""
        self.fly = not self.fly
        if self.fly:
            self._fly_xy = self.walker.position[:2]
        else:
            x, y = self._fly_xy
            self._took(self.walker.place(x, y, self.eye_z - self.eye))
        return self.fly

    def toggle_collision(self):
        """C: walls stop the walker, or not (floors are still followed)."""
        self.collision = not self.collision
        return self.collision

    def change_speed(self, notches):
        """Wheel or +/-: faster or slower by SPEED_STEP per notch."""
        self.speed *= SPEED_STEP ** notches
        return self.speed

    def teleport(self, x, y, z):
        """Space or middle mouse: onto the floor at a point (where the crosshair hit)."""
        self.fly = False
        step = self.walker.place(x, y, z)
        self._took(step)
        if step.face >= 0:
            self.event = "teleported"
        self.eye_z = self._target_eye()
        return self.pose()

    @property
    def floor_z(self):
        return self.walker.position[2]

    def pose(self):
        x, y = self._fly_xy if self.fly else self.walker.position[:2]
        return Pose(x, y, self.eye_z, self.yaw, self.pitch)

    # ----- a frame ----------------------------------------------------------------------------
    def update(self, inputs, dt):
        """Advance by ``dt`` seconds of ``inputs``; the new pose."""
        self.yaw -= inputs.look_x * self.sensitivity
        self.pitch = max(-MAX_PITCH, min(MAX_PITCH,
                                         self.pitch + inputs.look_y * self.sensitivity))
        speed = self.speed * (RUN if inputs.run else 1.0) * (SLOW if inputs.slow else 1.0)
        fx, fy = math.cos(self.yaw), math.sin(self.yaw)
        dx = (fx * inputs.forward + fy * inputs.right)
        dy = (fy * inputs.forward - fx * inputs.right)
        length = math.hypot(dx, dy)
        if length > 1.0:
            dx, dy = dx / length, dy / length
        if self.fly:
            x, y = self._fly_xy
            self._fly_xy = (x + dx * speed * dt, y + dy * speed * dt)
            self.eye_z += inputs.up * speed * dt
            self.event = "flying"
            return self.pose()
        distance = math.hypot(dx, dy) * speed * dt
        if distance > 0:
            moves = min(MAX_MOVES, math.ceil(distance / self._stride))
            steps = [self._move(dx * speed * dt / moves, dy * speed * dt / moves)
                     for _ in range(moves)]
            # the frame says the first of what mattered most (a block, then a crouch ...),
            # and the eye as the last move left it
            self._took(min(steps, key=_rank))
            self.eye = steps[-1].eye
            if steps[-1].event == "outside":
                self.event = "outside"
        self._ease_eye(dt)
        return self.pose()

    def _move(self, dx, dy):
        """One move by (dx, dy): by the rules, or, with collision off (or over nothing yet,
        as when the walk starts off the model), onto what is under the new point."""
        walker = self.walker
        x, y, z = walker.position
        tx, ty = x + dx, y + dy
        if not self.collision or walker.outside:
            return walker.place(tx, ty, z)
        return walker.move(tx, ty)

    def _took(self, step):
        """Keep what a step says: its event, its eye height, what stopped it."""
        self.event = step.event
        self.eye = step.eye
        self.stop = step.stop
        self.blocker = None
        if step.stop is not None and step.blocked_by is not None and step.blocked_by >= 0:
            object_id = int(self.walker.cells.scene.object_ids[step.blocked_by])
            self.blocker = self.object_names.get(object_id, f"object {object_id}")

    def _target_eye(self):
        return self.walker.position[2] + self.eye

    def _ease_eye(self, dt):
        target = self._target_eye()
        if not self.ease:
            self.eye_z = target
            return
        # exponential approach, frame-rate independent
        self.eye_z = target + (self.eye_z - target) * math.exp(-dt / EASE_SECONDS)
        if abs(self.eye_z - target) < 1e-4:
            self.eye_z = target

    def status(self, metre=1.0):
        """The header text: mode, speed, floor height, and what happened last: what
        stopped the walker (the object and the rule), crouching, a step, a fall. Lengths
        in metres, the scene having ``metre`` units to the metre."""
        mode = "Fly" if self.fly else "Walk"
        collide = "" if self.collision or self.fly else ", collision off"
        return (f"NavCell {mode}{collide}: speed {self.speed / metre:.2f} m/s, floor "
                f"{decimals(self.floor_z / metre)} m, {self.happened(metre)}")

    def happened(self, metre=1.0):
        if self.event == "crouched":
            return f"crouching (eye {self.eye / metre:.2f} m)"
        if self.event != "blocked" or self.stop is None:
            return self.event
        rule = RULES.get(self.stop.rule, self.stop.rule)
        if self.stop.height is not None:
            rule = rule.format(self.stop.height / metre) + " m"
        if self.blocker is None:
            return f"stopped: {rule}"
        return f"stopped by {self.blocker} ({rule})"
