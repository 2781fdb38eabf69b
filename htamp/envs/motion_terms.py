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
workspace, the body centre outside ``[-sx/2, sx/2] x [-sy/2, sy/2] x [0, sz]`` (a state
that is no longer finite counts as outside).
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
    Components,
    columns,
    components,
    euler_angle_rates,
    euler_angles,
    math_of,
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


def error_components(
    pos: Components,
    quat: Components,
    vel: Components,
    angvel: Components,
    target_pos: Components,
    target_vel: Components,
    min_cos_pitch: float,
    target_att: Components | None = None,
    target_att_rate: Components | None = None,
    integral: Components | None = None,
) -> tuple:
    """The 12 (15 with the ``integral``) observation components of paper eq. (5) from the
    state's components (:mod:`htamp.sim.rotations`: array columns or floats);
    ``target_att`` / ``target_att_rate``: the target's roll, pitch, yaw and their rates
    (None: level and still)."""
    rpy = euler_angles(quat)
    rates = euler_angle_rates(rpy, angvel, min_cos_pitch)
    # written out rather than looped: this runs once per step of the single-robot env
    if target_att is None:
        att_err = (wrap_angle(-rpy[0]), wrap_angle(-rpy[1]), wrap_angle(-rpy[2]))
    else:
        att_err = (
            wrap_angle(target_att[0] - rpy[0]),
            wrap_angle(target_att[1] - rpy[1]),
            wrap_angle(target_att[2] - rpy[2]),
        )
    if target_att_rate is None:
        rate_err = (-rates[0], -rates[1], -rates[2])
    else:
        rate_err = (
            target_att_rate[0] - rates[0],
            target_att_rate[1] - rates[1],
            target_att_rate[2] - rates[2],
        )
    tp, tv = target_pos, target_vel
    obs = (
        tp[0] - pos[0],
        tp[1] - pos[1],
        tp[2] - pos[2],
        *att_err,
        tv[0] - vel[0],
        tv[1] - vel[1],
        tv[2] - vel[2],
        *rate_err,
    )
    return obs if integral is None else (*obs, *integral)


def error_state(
    state: QuadState,
    target_pos: Array,
    target_vel: Array,
    cfg: ObservationConfig,
    target_att: Array | None = None,
    target_att_rate: Array | None = None,
    integral: Array | None = None,
) -> Array:
    """(N, 12) observation of paper eq. (5) (:func:`error_components` of arrays);
    ``target_att`` / ``target_att_rate``: the target's (N, 3) roll, pitch, yaw and their
    rates (None: level and still); with the (N, 3) position-error ``integral`` appended,
    (N, 15)."""
    c = components
    return columns(
        *error_components(
            c(state.pos),
            c(state.quat),
            c(state.vel),
            c(state.angvel),
            c(target_pos),
            c(target_vel),
            cfg.min_cos_pitch,
            None if target_att is None else c(target_att),
            None if target_att_rate is None else c(target_att_rate),
            None if integral is None else c(integral),
        )
    )


def integrate_components(
    integral: Components, target_pos: Components, pos: Components, dt: float, limit: float
) -> tuple:
    """The position-error integral after one control step of ``dt`` seconds (module
    docstring), clipped to ``+-limit`` per component."""
    m = math_of(pos[0])
    return tuple(
        m.clip(i + (t - p) * dt, -limit, limit)
        for i, t, p in zip(integral, target_pos, pos, strict=True)
    )


def integrate_error(
    integral: Array, target_pos: Array, pos: Array, dt: float, limit: float
) -> Array:
    """:func:`integrate_components` of (N, 3) arrays."""
    c = components
    return columns(*integrate_components(c(integral), c(target_pos), c(pos), dt, limit))


def outcome_components(
    pos: Components,
    quat: Components,
    angvel: Components,
    action: Components,
    target_pos: Components,
    reward_cfg: RewardConfig,
    term_cfg: TerminationConfig,
) -> StepOutcome:
    """Reward and termination after a step, from components (array columns or floats)."""
    m = math_of(pos[0])
    ex, ey, ez = target_pos[0] - pos[0], target_pos[1] - pos[1], target_pos[2] - pos[2]
    distance = (ex * ex + ey * ey + ez * ez) ** 0.5
    cos_t = 1.0 - 2.0 * (quat[0] ** 2 + quat[1] ** 2)
    flipped = cos_t < math.cos(math.radians(term_cfg.max_tilt_deg))
    (lx, ly, lz), (hx, hy, hz) = workspace_bounds(term_cfg)
    x, y, z = pos
    out = (x < lx) | (x > hx) | (y < ly) | (y > hy) | (z < lz) | (z > hz)
    # A diverged state (not finite) has left the workspace too: NaN compares false above.
    out = out | (distance != distance) | (distance == math.inf)
    reward = reward_cfg.distance_weight / (1.0 + distance / reward_cfg.distance_scale)
    if reward_cfg.precision_weight:
        reward = reward + reward_cfg.precision_weight / (
            1.0 + distance / reward_cfg.precision_scale
        )
    if reward_cfg.tilt_weight:
        reward = reward - reward_cfg.tilt_weight * m.acos(m.clip(cos_t, -1.0, 1.0)) ** 2
    if reward_cfg.spin_weight:
        wx, wy, wz = angvel
        reward = reward - reward_cfg.spin_weight * (wx * wx + wy * wy + wz * wz)
    if reward_cfg.action_weight:
        squares = action[0] * action[0]
        for a in action[1:]:
            squares = squares + a * a
        reward = reward - reward_cfg.action_weight * squares
    terminated = flipped | out
    reward = m.where(terminated, reward_cfg.crash_reward, reward)
    return StepOutcome(reward, terminated, flipped, out, distance)
