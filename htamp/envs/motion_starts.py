"""Where a motion episode begins: the robot's start and its target (hover: anywhere in
the workspace, tilted and moving as configured; track: on the circle, at a drawn phase)."""

from __future__ import annotations

import math
from typing import Any, NamedTuple

from htamp.config.motion_env import MotionEnvConfig, MotionTask
from htamp.envs.array_kit import ArrayKit
from htamp.envs.motion_terms import workspace_bounds
from htamp.sim.rotations import Array, array_module, euler_to_quat


class Start(NamedTuple):
    """The first state and target of k robots."""

    pos: Array
    """(k, 3) positions (m)."""
    quat: Array
    """(k, 4) attitudes (x, y, z, w)."""
    vel: Array
    """(k, 3) velocities (m/s)."""
    target: Array
    """(k, 3) the targets' first positions (m)."""
    phase: Array | None
    """(k,) track: the target's angle on the circle (rad); hover: None."""


def draw_start(cfg: MotionEnvConfig, kit: ArrayKit, k: int, options: dict[str, Any]) -> Start:
    """Draw the starts of ``k`` robots with ``kit``'s generator. ``options`` may fix them
    exactly: ``position`` and ``target`` ((3,) or (k, 3) lists, m) and, for ``track``,
    ``phase`` (rad)."""
    zeros = kit.zeros(k, 3)
    quat = kit.zeros(k, 4)
    quat[:, 3] = 1.0
    vel, phase = zeros, None
    if cfg.task is MotionTask.HOVER:
        h = cfg.hover
        target = _uniform_in_workspace(cfg, kit, h.target_margin, k)
        pos = _uniform_in_workspace(cfg, kit, h.start_margin, k)
        if h.start_tilt_deg or h.start_yaw_deg:
            tilt, yaw = math.radians(h.start_tilt_deg), math.radians(h.start_yaw_deg)
            quat = euler_to_quat(kit.uniform([-tilt, -tilt, -yaw], [tilt, tilt, yaw], k, 3))
        if h.start_speed:
            vel = kit.uniform(-h.start_speed, h.start_speed, k, 3)
    else:
        t = cfg.track
        phase = kit.uniform(0.0, 2.0 * math.pi, k) if t.random_phase else kit.zeros(k)
        if "phase" in options:
            phase = phase * 0.0 + kit.array(options["phase"])
        center = kit.zeros(k, 3) + kit.array(t.center)
        target = center + circle_offset(phase, t.radius)
        pos = target + (
            kit.uniform(-t.start_jitter, t.start_jitter, k, 3) if t.start_jitter else zeros
        )
    if "target" in options:
        target = zeros + kit.array(options["target"])
    if "position" in options:
        pos = zeros + kit.array(options["position"])
    return Start(pos, quat, vel, target, phase)


def circle_offset(phase: Array, radius: float) -> Array:
    """(k, 3) offsets from the circle's centre at angles ``phase`` (rad)."""
    xp: Any = array_module(phase)
    return xp.stack([radius * xp.cos(phase), radius * xp.sin(phase), phase * 0.0], -1)


def _uniform_in_workspace(cfg: MotionEnvConfig, kit: ArrayKit, margin: float, k: int) -> Array:
    low = [v + margin for v in workspace_bounds(cfg.termination)[0]]
    high = [v - margin for v in workspace_bounds(cfg.termination)[1]]
    if any(lo >= hi for lo, hi in zip(low, high, strict=True)):
        raise ValueError(
            f"motion margin {margin} m leaves no room in the workspace "
            f"{cfg.termination.workspace_size}"
        )
    return kit.uniform(low, high, k, 3)
