"""What a step did, in the task level's terms: collisions, crashes and the paper's four flags.

Collisions come from the physics, checked every control step: two robots whose centres
are closer than ``safety.safety_distance``, or whose collision shapes touch, collide. A
crash (a flip, leaving the workspace, touching the floor or a table) ends the mission.
The flags (isCollision, isPicked, isDropped, isFinished) compare the task state read from
the world before and after the step, so they report what happened, not what was meant.
"""

from __future__ import annotations

import math
from itertools import combinations

import numpy as np

from htamp.config.mission import SafetyConfig
from htamp.plan.mmdp import FLAG_NAMES, TaskState
from htamp.sim.rotations import cos_tilt
from htamp.sim.warehouse import Warehouse

_COLLISION, _PICKED, _DROPPED, _FINISHED = (
    FLAG_NAMES.index(n) for n in ("isCollision", "isPicked", "isDropped", "isFinished")
)


class RobotCrash(RuntimeError):
    """A robot crashed; the message names it, the cause and the time."""


class SafetyMonitor:
    """Per-control-step collision and crash checks of one warehouse."""

    def __init__(self, w: Warehouse, cfg: SafetyConfig) -> None:
        """Monitor ``w`` with the thresholds of ``cfg``."""
        self.w = w
        self.cfg = cfg
        self.pairs = list(combinations(range(len(w.scenario.robots)), 2))
        """Robot pairs (i < j)."""
        self._min_cos = math.cos(math.radians(cfg.crash_tilt_deg))
        self._low = np.array(w.scenario.workspace.low)
        self._high = np.array(w.scenario.workspace.high)
        self._solid = {"floor", *(t.name for t in w.scenario.tables)}

    def check(self, time_s: float) -> list[tuple[int, int]]:
        """The pairs closer than the safety distance or in contact right now, after raising
        :class:`RobotCrash` when a robot flipped, left the workspace or hit something solid
        (the world's state and contacts are read once)."""
        sc, state, contacts = self.w.scenario, self.w.state(), self.w.contacts()
        cos_t = cos_tilt(np.asarray(state.quat))
        for i, robot in enumerate(sc.robots):
            where = f"robot {robot.name} crashed at t = {time_s:.2f} s"
            if not np.isfinite(state.pos[i]).all():
                raise RobotCrash(f"{where}: its state is not finite")
            if cos_t[i] < self._min_cos:
                tilt = math.degrees(math.acos(float(np.clip(cos_t[i], -1.0, 1.0))))
                raise RobotCrash(
                    f"{where}: tilted {tilt:.0f} deg (limit {self.cfg.crash_tilt_deg:g})"
                )
            if (state.pos[i] < self._low).any() or (state.pos[i] > self._high).any():
                raise RobotCrash(
                    f"{where}: left the workspace at {np.round(state.pos[i], 2).tolist()} m"
                )
        for i, name in contacts.robot_world:
            if name in self._solid:
                raise RobotCrash(
                    f"robot {sc.robots[i].name} crashed at t = {time_s:.2f} s: hit the {name}"
                )
        touching = set(contacts.robot_robot)
        pos = state.pos
        return [
            (i, j)
            for i, j in self.pairs
            if (i, j) in touching or np.linalg.norm(pos[i] - pos[j]) < self.cfg.safety_distance
        ]


def step_flags(
    before: TaskState, after: TaskState, collided: set[int], terminal: bool
) -> np.ndarray:
    """(n, 4) bool flags of a step, columns :data:`~htamp.plan.mmdp.FLAG_NAMES`."""
    n = len(before.loc)
    flags = np.zeros((n, 4), dtype=bool)
    for i in range(n):
        flags[i, _COLLISION] = i in collided
        flags[i, _PICKED] = before.hold[i] < 0 <= after.hold[i]
        flags[i, _DROPPED] = after.hold[i] < 0 <= before.hold[i]
        flags[i, _FINISHED] = terminal
    return flags
