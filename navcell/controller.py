"""The walk controller: held keys, mouse motion and elapsed time in; a camera pose out.

Pure Python on the core, so tests drive it directly; the modal walk operator only turns
Blender's events into ``Inputs`` and applies the ``Pose``. Movement is time-based, so
the distance walked does not depend on the frame rate.
"""

import math
from dataclasses import dataclass

from .walker import Walker

MAX_PITCH = math.radians(89.0)
EASE_SECONDS = 0.12      # time constant of the eye following a step or a fall
SPEED_STEP = 1.25        # one wheel notch or +/- changes the speed by this factor
RUN, SLOW = 2.0, 0.5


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
    def __init__(self, cells, avatar=None, speed=1.4, sensitivity=0.002, ease=True):
        self.walker = Walker(cells, avatar)
        self.avatar = self.walker.avatar
        self.speed = speed                  # scene units per second
        self.sensitivity = sensitivity      # radians per pixel of mouse motion
        self.ease = ease
        self.fly = False
        self.collision = True
        self.event = "moved"
        self.yaw = self.pitch = 0.0
        self.eye_z = 0.0
        self._fly_xy = (0.0, 0.0)   # where a flight is: the walker stays where it took off

    # ----- state --------------------------------------------------------------------------
    def start(self, eye_x, eye_y, eye_z, yaw, pitch):
        """Begin at an eye position: the feet go on the surface under the eye."""
        self.yaw = yaw
        self.pitch = max(-MAX_PITCH, min(MAX_PITCH, pitch))
        step = self.walker.place(eye_x, eye_y, eye_z - self.avatar.step_height)
        self.event = step.event
        self.eye_z = self._target_eye()
        return self.pose()

    def toggle_fly(self):
        """Tab / G: walk <-> fly. Landing puts the feet on the surface under the eye."""
        self.fly = not self.fly
        if self.fly:
            self._fly_xy = self.walker.position[:2]
        else:
            x, y = self._fly_xy
            self.event = self.walker.place(x, y, self.eye_z - self.avatar.step_height).event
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
        self.event = "teleported" if step.face >= 0 else step.event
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
        x, y, z = self.walker.position
        tx, ty = x + dx * speed * dt, y + dy * speed * dt
        if (tx, ty) != (x, y):
            if self.collision and not self.walker.outside:
                self.event = self._walk(x, y, tx, ty)
            else:
                # walls ignored (or nothing underfoot yet, as when the walk starts off the
                # model): stand on what is under the new point
                self.event = self.walker.place(tx, ty, z).event
        self._ease_eye(dt)
        return self.pose()

    def _walk(self, x, y, tx, ty):
        return self.walker.move(tx, ty).event

    def _target_eye(self):
        # rule 7: the eye is lower while the body crouches
        return self.walker.position[2] + self.walker.eye

    def _ease_eye(self, dt):
        target = self._target_eye()
        if not self.ease:
            self.eye_z = target
            return
        # exponential approach, frame-rate independent
        self.eye_z = target + (self.eye_z - target) * math.exp(-dt / EASE_SECONDS)
        if abs(self.eye_z - target) < 1e-4:
            self.eye_z = target

    def status(self, unit="m"):
        """The header text: mode, speed, floor height and the last event."""
        mode = "Fly" if self.fly else "Walk"
        collide = "" if self.collision or self.fly else ", collision off"
        return (f"NavCell {mode}{collide}: speed {self.speed:.2f} {unit}/s, floor "
                f"{self.floor_z:.2f} {unit}, {self.event}")
