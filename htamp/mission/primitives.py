"""Motion primitives: a task action becomes segments that move a reference point.

A primitive is a list of segments run in order by a :class:`PrimitiveRunner`, which moves
the reference (the point the controller chases, with its velocity) and switches the
suction gripper:

- :class:`Fly`: the reference travels in a straight line to ``goal`` at ``speed``; the
  segment ends when the robot is within the waypoint tolerance of the goal (and slower
  than the settle speed when ``settle``), or, ``until_set_down``, as soon as the object
  it holds touches down on anything (a drop's last descent: a robot that follows the
  reference a few millimetres low would otherwise set the object on the table while
  still holding it, and drag it or tip over on it).
- :class:`Grip`: the reference creeps down to ``bottom``; the gripper engages as soon as
  the target object is within suction reach. Waiting ``timeout_s`` at the bottom without
  catching it is a pick failure.
- :class:`Release`: the gripper lets go, the reference holds for ``settle_s``.
- :class:`Hold`: the reference holds for ``seconds``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from htamp.config.mission import FlightConfig
from htamp.sim.suction import SuctionGrippers


@dataclass
class Fly:
    """Move the reference in a straight line."""

    goal: np.ndarray
    """(3,) end point (m)."""
    speed: float
    """Reference speed (m/s)."""
    settle: bool = True
    """Also wait until the robot is nearly at rest there."""
    until_set_down: bool = False
    """Also end as soon as the held object touches down (the gripper lets go next)."""


@dataclass
class Grip:
    """Creep down to ``bottom`` and grip ``target`` when it is within suction reach."""

    target: str
    """Name of the object to catch."""
    bottom: np.ndarray
    """(3,) lowest reference point (m)."""
    speed: float
    """Descent speed of the reference (m/s)."""
    timeout_s: float
    """Time at the bottom before giving up (s)."""


@dataclass
class Release:
    """Switch suction off, then hold."""

    settle_s: float
    """Hold time after letting go (s)."""


@dataclass
class Hold:
    """Hold the reference where it is."""

    seconds: float
    """Duration (s)."""


Segment = Fly | Grip | Release | Hold
"""One part of a primitive."""


@dataclass
class Primitive:
    """A task action turned into segments."""

    action: str
    """The robot's task action name (``move``, ``pick``, ``drop``, ``wait``, ``retreat``)."""
    segments: list[Segment]
    """Run in order."""
    valid: bool = True
    """False when the task action could not be attempted (nothing to pick, no free slot);
    the robot then holds position."""
    target: str | None = None
    """The object a pick means to take or a drop means to put down."""


@dataclass
class PrimitiveRunner:
    """Runs one robot's primitive, one control step per :meth:`tick`."""

    primitive: Primitive
    """What it runs."""
    ref: np.ndarray
    """(3,) current reference position (m); starts where the previous primitive left it."""
    flight: FlightConfig
    """Tolerances."""
    dt: float
    """Control period (s)."""
    ref_vel: np.ndarray = field(default_factory=lambda: np.zeros(3))
    """(3,) reference velocity (m/s)."""
    index: int = 0
    """Current segment."""
    timer: float = 0.0
    """Time spent holding in the current segment (s)."""

    def __post_init__(self) -> None:
        """Own a copy of the start reference."""
        self.ref = np.array(self.ref, dtype=float)

    @property
    def done(self) -> bool:
        """All segments finished."""
        return self.index >= len(self.primitive.segments)

    def _advance(self, goal: np.ndarray, speed: float) -> bool:
        """Move the reference towards ``goal`` on a trapezoidal speed profile (accelerate at
        ``flight.accel`` up to ``speed``, brake to stop at the goal); True once it is there."""
        gap = goal - self.ref
        dist = float(np.linalg.norm(gap))
        accel = self.flight.accel
        v = min(
            float(np.linalg.norm(self.ref_vel)) + accel * self.dt,
            speed,
            (2.0 * accel * dist) ** 0.5,
        )
        step = v * self.dt
        if dist <= max(step, 1e-9):
            self.ref[:] = goal
            self.ref_vel[:] = 0.0
            return True
        self.ref += gap / dist * step
        self.ref_vel[:] = gap / dist * v
        return False

    def _next(self) -> None:
        self.index += 1
        self.timer = 0.0

    def tick(self, robot: int, pos: np.ndarray, vel: np.ndarray, suction: SuctionGrippers) -> None:
        """Update the reference (and the gripper) for robot ``robot`` at ``pos``, ``vel``."""
        if self.done:
            self.ref_vel[:] = 0.0
            return
        seg, fl = self.primitive.segments[self.index], self.flight
        if isinstance(seg, Fly):
            there = self._advance(np.asarray(seg.goal, float), seg.speed)
            close = np.linalg.norm(pos - seg.goal) < fl.waypoint_tolerance
            settled = not seg.settle or np.linalg.norm(vel) < fl.settle_speed
            if there and close and settled or seg.until_set_down and suction.set_down(robot):
                self._next()
        elif isinstance(seg, Grip):
            if self._advance(np.asarray(seg.bottom, float), seg.speed):
                self.timer += self.dt
            hit = suction.nearest(robot)
            if (
                hit is not None
                and hit[0] == seg.target
                and suction.engage(robot) == seg.target
                or self.timer >= seg.timeout_s
            ):
                self._next()
        elif isinstance(seg, Release):
            if self.timer == 0.0:
                suction.release(robot)
            self.ref_vel[:] = 0.0
            self.timer += self.dt
            if self.timer >= seg.settle_s:
                self._next()
        else:
            self.ref_vel[:] = 0.0
            self.timer += self.dt
            if self.timer >= seg.seconds:
                self._next()
        if self.done:
            self.ref_vel[:] = 0.0
