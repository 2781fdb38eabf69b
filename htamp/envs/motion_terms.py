"""Observation, reward and termination of the motion MDP (paper section V-A/B).

Pure functions over batches (numpy arrays or torch tensors, N robots in the first axis),
shared by the gymnasium envs and the rsl-rl VecEnv so there is one definition of each.

Observation (paper eq. 5), world frame, target minus robot::

    e     = (p* - p,  wrap(rpy* - rpy))             rpy* = 0 (level, yaw 0), or on a circle
    e_dot = (v* - v,  d(rpy*)/dt - d(rpy)/dt)        the tilt its acceleration needs
                                                     d(rpy)/dt from the angular velocity
    obs   = (e, e_dot)                               raw: the policy's input layer scales it

With ``observation.integral_limit`` L > 0 the observation has three more inputs, the
integral of the position error since the episode began, clipped per component and
step (``I <- clip(I + (p* - p) dt, -L, L)``, raw m s; the networks' input scaling
divides it by L). Off by default: the paper's 12-D state.

Reward per control step, with d = |p* - p| (m), tilt the angle between body z and world z
(rad), omega the angular velocity (rad/s) and a the action::

    r = distance_weight / (1 + d / distance_scale) + precision_weight / (1 + d / precision_scale)
        - tilt_weight * tilt^2 - spin_weight * |omega|^2 - action_weight * |a|^2
    r = crash_reward                                 on a crash (replaces the above)

A crash ends the episode (``terminated``): a flip, ``tilt > max_tilt_deg``, or leaving the
workspace, the body centre outside ``[-sx/2, sx/2] x [-sy/2, sy/2] x [0, sz]``.
With the default weights (penalties 0, precision term off) the reward lies in
(0, distance_weight + precision_weight] and
grows as the distance shrinks, as in the paper.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from htamp.config.motion_env import ObservationConfig, RewardConfig, TerminationConfig
from htamp.sim.backend import QuadState
from htamp.sim.rotations import (
    Array,
    array_module,
    cos_tilt,
    euler_rates,
    quat_to_euler,
    wrap_angle,
)


class StepOutcome(NamedTuple):
    """Reward and termination of one step for N robots."""

    reward: Array
    """(N,) rewards."""
    terminated: Array
    """(N,) bool: flipped or out of the workspace."""
    flipped: Array
    """(N,) bool: tilt beyond the limit."""
    out_of_bounds: Array
    """(N,) bool: body centre outside the workspace."""
    distance: Array
    """(N,) distance to the target (m)."""


def workspace_bounds(cfg: TerminationConfig) -> tuple[list[float], list[float]]:
    """Lower and upper corners of the workspace box (m)."""
    sx, sy, sz = cfg.workspace_size
    return [-sx / 2, -sy / 2, 0.0], [sx / 2, sy / 2, sz]


def error_state(
    state: QuadState,
    target_pos: Array,
    target_vel: Array,
    cfg: ObservationConfig,
    target_att: Array | None = None,
    target_att_rate: Array | None = None,
    integral: Array | None = None,
) -> Array:
    """(N, 12) observation of paper eq. (5); ``target_att`` / ``target_att_rate``: the target's (N, 3) roll, pitch, yaw and their
    rates (None: level and still); with the (N, 3) position-error ``integral`` appended,
    (N, 15)."""
    xp = array_module(state.pos)
    rpy = quat_to_euler(state.quat)
    rates = euler_rates(rpy, state.angvel, cfg.min_cos_pitch)
    att_err = wrap_angle(-rpy) if target_att is None else wrap_angle(target_att - rpy)
    rate_err = -rates if target_att_rate is None else target_att_rate - rates
    obs = xp.concatenate([target_pos - state.pos, att_err, target_vel - state.vel, rate_err], -1)
    return obs if integral is None else xp.concatenate([obs, integral], -1)


def integrate_error(
    integral: Array, target_pos: Array, pos: Array, dt: float, limit: float
) -> Array:
    """The position-error integral after one control step of ``dt`` seconds (module
    docstring), clipped to ``+-limit`` per component."""
    return (integral + (target_pos - pos) * dt).clip(-limit, limit)


def outcome(
    state: QuadState,
    target_pos: Array,
    action: Array,
    reward_cfg: RewardConfig,
    term_cfg: TerminationConfig,
    low: Array,
    high: Array,
) -> StepOutcome:
    """Reward and termination after a step (``low``/``high``: workspace corners as arrays)."""
    xp = array_module(state.pos)
    err = target_pos - state.pos
    distance = (err * err).sum(-1) ** 0.5
    cos_t = cos_tilt(state.quat)
    flipped = cos_t < math.cos(math.radians(term_cfg.max_tilt_deg))
    out = ((state.pos < low) | (state.pos > high)).any(-1)
    reward = reward_cfg.distance_weight / (1.0 + distance / reward_cfg.distance_scale)
    if reward_cfg.precision_weight:
        reward = reward + reward_cfg.precision_weight / (
            1.0 + distance / reward_cfg.precision_scale
        )
    if reward_cfg.tilt_weight:
        reward = reward - reward_cfg.tilt_weight * xp.arccos(cos_t.clip(-1.0, 1.0)) ** 2
    if reward_cfg.spin_weight:
        reward = reward - reward_cfg.spin_weight * (state.angvel * state.angvel).sum(-1)
    if reward_cfg.action_weight:
        reward = reward - reward_cfg.action_weight * (action * action).sum(-1)
    terminated = flipped | out
    reward = xp.where(terminated, reward_cfg.crash_reward, reward)
    return StepOutcome(reward, terminated, flipped, out, distance)
