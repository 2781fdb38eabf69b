"""The motion MDP (paper section V-A/B): observation, reward, termination, episodes.

The formulas these fields enter are written out in :mod:`htamp.envs.motion_terms`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

from htamp.config.checks import require

ACTIONS = 4
"""A motion policy's outputs: one command per rotor."""


class MotionTask(Enum):
    """Which motion behaviour an environment trains."""

    HOVER = "hover"
    """Reach and hold a fixed target anywhere in the workspace."""
    TRACK = "track"
    """Follow a target moving on a horizontal circle at constant speed."""


@dataclass
class ObservationConfig:
    """The 12-D error state of paper eq. (5), target minus robot, world frame, raw (its
    scaling, ``motion.obs_scale`` and ``motion.obs_clip``, is the policy's input layer)."""

    min_cos_pitch: float = 0.05
    """Floor on |cos(pitch)| in the Euler-rate formula, which is singular at a pitch of
    +-90 deg (a flip ends the episode there anyway)."""
    integral_limit: float = 0.0
    """0: the paper's 12-D state. > 0: three more inputs, the time integral of the
    position error ``p* - p`` since the episode began (m s), each component clipped to
    +-this (anti-windup): what a robot needs to find the thrust of a mass it was not
    trained at, which the 12-D state cannot show (a steady offset looks like a target)."""
    last_action: bool = False
    """True: four more inputs (after the integral's), the actions of the previous control
    step (zeros after a reset): what a robot needs to fly with a control latency, where
    the commands still on their way act on it and the error state cannot show them."""

    def __post_init__(self) -> None:
        """Check the integral limit, naming the key."""
        if not 0.0 <= self.integral_limit < math.inf:
            raise ValueError(
                f"observation.integral_limit must be a finite number >= 0, got {self.integral_limit}"
            )

    @property
    def dim(self) -> int:
        """Inputs of the observation: 12, 3 more with the integral, 4 more with the last
        action."""
        return 12 + (3 if self.integral_limit > 0 else 0) + (ACTIONS if self.last_action else 0)

    def input_scale(self, error_scale: list[float]) -> list[float]:
        """A network's input factors: ``error_scale`` for the 12-D error state, 1/L for each
        of the error integral's three inputs (limit L), 1 for each of the last action's
        four (already in [-1, 1]); :meth:`of_inputs` reads them back."""
        limit = self.integral_limit
        integral = [1.0 / limit] * 3 if limit > 0 else []
        return [*error_scale, *integral, *([1.0] * ACTIONS if self.last_action else [])]

    @staticmethod
    def of_inputs(obs_dim: int, obs_scale: list[float] | None, **fields: Any) -> ObservationConfig:
        """The observation a policy was trained on, read off its input layer (``fields``
        set the rest): 12 inputs, the 12-D state; 3 more, the error integral, whose limit
        is the inverse of its input factor (the scaling maps the clipped integral to
        [-1, 1]); 4 more, the last action.

        Raises:
            ValueError: an input size that is none of these.
        """
        last_action = obs_dim in (12 + ACTIONS, 15 + ACTIONS)
        integral = obs_dim - (ACTIONS if last_action else 0) == 15
        if obs_dim == 12 or last_action and not integral:
            return ObservationConfig(**fields, integral_limit=0.0, last_action=last_action)
        if integral and obs_scale is not None and len(obs_scale) == obs_dim and obs_scale[12] > 0:
            limit = 1.0 / float(obs_scale[12])
            return ObservationConfig(**fields, integral_limit=limit, last_action=last_action)
        raise ValueError(
            f"a motion policy observes the 12-D error state, with the error integral behind "
            f"its input scaling (15) and the last action (16 or 19); this one has {obs_dim} inputs"
        )


INPUT_FIELDS = frozenset({"integral_limit", "last_action"})
"""The :class:`ObservationConfig` fields a policy's input layer shows (its other fields
come from the config a policy file records)."""


@dataclass
class RewardConfig:
    """Per-step reward ``distance_weight / (1 + d / distance_scale)`` (plus the optional
    precision term) minus penalties."""

    distance_weight: float = 1.0
    """Reward at zero distance to the target."""
    distance_scale: float = 0.1
    """Distance at which the distance reward has halved (m)."""
    precision_weight: float = 0.0
    """Weight of a second, sharper distance term ``precision_weight / (1 + d / precision_scale)``
    (positive, growing as the distance shrinks): it pays for the last centimetres, which the
    broad term above barely sees (tracking a fast circle needs a small error). 0 = off."""
    precision_scale: float = 0.05
    """Distance at which the precision term has halved (m)."""
    tilt_weight: float = 0.0
    """Penalty per rad^2 of tilt (angle between body z and world z)."""
    spin_weight: float = 0.0
    """Penalty per (rad/s)^2 of angular speed."""
    action_weight: float = 0.0
    """Penalty per unit of squared action norm."""
    crash_reward: float = -10.0
    """Reward of the step that flips or leaves the workspace (replaces the terms above)."""


@dataclass
class TerminationConfig:
    """When an episode ends early (the step gets :attr:`RewardConfig.crash_reward`)."""

    max_tilt_deg: float = 90.0
    """A flip: tilt beyond this angle (deg)."""
    workspace_size: list[float] = field(default_factory=lambda: [3.0, 3.0, 3.0])
    """Box (x, y, z) centred on the origin in x, y, standing on z = 0, that the body
    centre must stay inside (m); the paper's 3 m cube."""


@dataclass
class HoverConfig:
    """Stage ``hover``: random start, random fixed target."""

    episode_s: float = 5.0
    """Episode length (s)."""
    start_margin: float = 0.3
    """Starts are drawn uniformly in the workspace shrunk by this on every side (m)."""
    target_margin: float = 0.3
    """Targets are drawn uniformly in the workspace shrunk by this on every side (m)."""
    start_tilt_deg: float = 0.0
    """Initial roll and pitch are drawn uniformly in +-this (deg)."""
    start_yaw_deg: float = 0.0
    """Initial yaw is drawn uniformly in +-this (deg)."""
    start_speed: float = 0.0
    """Initial velocity components are drawn uniformly in +-this (m/s)."""


@dataclass
class TrackConfig:
    """Stage ``track``: a target on a horizontal circle at constant speed."""

    episode_s: float = 5.0
    """Episode length (s)."""
    radius: float = 1.0
    """Circle radius (m)."""
    speed: float = 4.0
    """Target speed along the circle (m/s)."""
    center: list[float] = field(default_factory=lambda: [0.0, 0.0, 1.5])
    """Circle centre (m)."""
    clockwise: bool = False
    """Direction of travel seen from above."""
    random_phase: bool = True
    """Start the target at a random angle on the circle (else at angle 0, on +x)."""
    start_jitter: float = 0.0
    """The robot starts at the target's first position plus a uniform offset in +-this
    per axis (m)."""
    thrust_feedforward: bool = False
    """Feed the thrust the circle needs, ``|a* + g z|`` (1.64 times the weight at 4 m/s on
    a 1.25 m circle), forward to the rotors: every rotor command gets the action that
    adds its part along the robot's body z axis, never less than the weight. On the
    reference tilt, action 0 then holds the target's motion as it holds a hover; a level
    robot gets about its weight. The error state cannot tell a robot tilted on the circle
    from a level one, so without this the policy must keep an error to find the thrust."""
    attitude_reference: bool = True
    """Give the target the attitude its motion needs: roll and pitch that point the thrust
    along ``a* + g z`` (a* the centripetal acceleration), yaw 0, with their rates, so the
    Euler-angle error and its rate are measured against it (false: a level target). With
    a level target the tilt the robot must hold on the circle looks like an error that a
    hovering robot would level off, and the policy must carry a position error to keep it:
    the earlier shipped policy tracks 2 m/s at 0.40 m RMSE against a level target, 0.10 m
    against this one."""

    def __post_init__(self) -> None:
        """A circle needs a positive radius."""
        require("track", self, "positive", "radius")


@dataclass
class MotionEnvConfig:
    """Everything a motion environment needs besides the robot and the simulator."""

    task: MotionTask = MotionTask.HOVER
    """Behaviour trained (the gymnasium ids fix it: QuadHover-v0 / QuadTrack-v0)."""
    observation: ObservationConfig = field(default_factory=ObservationConfig)
    """Error-state scaling."""
    reward: RewardConfig = field(default_factory=RewardConfig)
    """Reward weights."""
    termination: TerminationConfig = field(default_factory=TerminationConfig)
    """Flip and workspace limits."""
    hover: HoverConfig = field(default_factory=HoverConfig)
    """Hover stage settings."""
    track: TrackConfig = field(default_factory=TrackConfig)
    """Track stage settings."""
