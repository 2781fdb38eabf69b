"""Typed config of motion learning: the algorithm, its networks, its loop, its evaluation.

Every motion default lives here or in the learners' files beside it (``off_policy.py``,
``learners.py``), once: the values the default pipeline trains with
(``htamp --cfg job`` shows them; evidence in docs/experiments/2026-12-13-default-curriculum.md).
The files under ``conf/motion/`` pick the algorithm and state only where an option differs;
a curriculum file holds its stages and no motion setting.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field, replace
from enum import Enum

from htamp.config.checks import require
from htamp.config.learners import APGConfig, PPOConfig, SACConfig
from htamp.config.motion_env import (
    HoverConfig,
    MotionEnvConfig,
    ObservationConfig,
    RewardConfig,
    TrackConfig,
)
from htamp.config.off_policy import OffPolicyConfig

DEVICE_NAME = re.compile(r"cpu|cuda(:\d+)?|mps|xpu(:\d+)?")
"""The torch devices ``motion.device`` may name."""


class MotionAlgo(str, Enum):
    """Motion-learning algorithm."""

    ddpg = "ddpg"
    td3 = "td3"
    ppo = "ppo"
    sac = "sac"
    apg = "apg"

    @property
    def actor_critic(self) -> bool:
        """DDPG or TD3: learnt by :class:`htamp.learn.actor_critic.ActorCritic`, with
        ``motion.off_policy`` and a curriculum stage's ``noise_sigma`` and ``lr_scale``
        (PPO and SAC run through rsl-rl with their own settings)."""
        return self in (MotionAlgo.ddpg, MotionAlgo.td3)


class SimBackend(str, Enum):
    """Physics backend for batched motion learning."""

    torch = "torch"
    pybullet = "pybullet"


@dataclass
class MotionEvalConfig:
    """How motion policies are evaluated (docs/architecture.md section 4), always in PyBullet."""

    hover_episodes: int = 100
    """Hover episodes (random start, random target) per evaluation."""
    hold_s: float = 1.0
    """Success: within ``success_radius`` of the target for the last this of an episode (s)."""
    success_radius: float = 0.10
    """Success radius (m)."""
    payload_kg: float = 0.005
    """Mass of the object held by suction in the payload evaluation (kg)."""
    payload_size: float = 0.03
    """Edge of the held cube (m), hanging under the robot's collision shape."""
    track_transient_s: float = 1.0
    """Start of the RMSE window on the circle (s)."""
    track_laps: float = 1.0
    """Laps of the circle inside the RMSE window."""
    track_phases: int = 8
    """Robots started evenly around the circle in a tracking evaluation (the first at
    angle 0 gives ``track/eval/rmse_m``; all together ``track/eval/rmse_phases_m``,
    since a quadrotor tracks some directions better than others). A tracking promotion
    check flies three times as many, started between these."""
    pair: bool = True
    """Also fly two robots on the circle, half a lap apart, with the same policy (figure 6)."""
    pair_speed: float | None = 2.0
    """Target speed of the two-robot flight (m/s; null: ``env.track.speed``). 2 m/s by
    default, which every shipped curriculum's policy flies (those of hover_track_2ms and
    hover_track_ramp crash at 4 m/s); the 4 m/s pair is robots 0 and ``track_phases / 2``
    of the tracking evaluation."""
    extra_track_speeds: list[float] = field(default_factory=lambda: [2.0])
    """Further target speeds (m/s) the curriculum policy is tracked at, reported as
    ``track/eval/rmse_at_<v>ms_m`` (the contract's RMSE is at ``env.track.speed``)."""
    compare_geometric: bool = True
    """Also fly the geometric tracking controller (``mission.geometric``, Lee et al. 2010)
    through the same evaluation, reported as ``baseline/geometric/<metric>``."""
    promotion_episodes: int = 256
    """Episodes of the quick torch-backend evaluation that decides curriculum promotion."""
    track_hover_floor: float = 0.95
    """A tracking check only counts while the policy still hovers: below this hover success
    rate (quick check; the lower of without and with the payload when
    ``promote_with_payload``) it scores an RMSE of +inf (one policy flies both)."""
    promote_with_payload: bool = True
    """A hover promotion check scores the lower success rate of flights without and with
    the payload (a mission needs both)."""
    seed: int = 12345
    """Seed of evaluation starts and targets (the same for every policy compared)."""

    def __post_init__(self) -> None:
        """Counts are positive, naming the key."""
        require("motion.eval", self, ">= 1", "hover_episodes", "track_phases", "promotion_episodes")


@dataclass
class RandomizationConfig:
    """Domain randomisation while training (torch backend): each range is drawn uniformly
    per robot and episode, from the training environment's seeded generator; a range at
    its ``NEUTRAL`` value draws nothing. The airframe factors act on top of ``sim.airframe``."""

    payload_kg: list[float] = field(default_factory=lambda: [0.0, 0.006])
    """Range of the payload mass drawn per training episode (kg), so that the policy
    also holds position carrying a 5 g object."""
    aero_scale: list[float] = field(default_factory=lambda: [1.0, 1.0])
    """Range of the factor drawn per robot and episode on every aerodynamic coefficient
    (``robot.aero``; acts only on the effects ``sim`` turns on). [1, 1]: none drawn."""
    mass_scale: list[float] = field(default_factory=lambda: [1.0, 1.0])
    """Range of the factor on the flown mass (the controller's model stays ``robot.mass``)."""
    inertia_scale: list[float] = field(default_factory=lambda: [1.0, 1.0])
    """Range of the factor on every principal moment of inertia."""
    arm_scale: list[float] = field(default_factory=lambda: [1.0, 1.0])
    """Range of the factor on the arm length, so on the roll and pitch torques."""
    thrust_scale: list[float] = field(default_factory=lambda: [1.0, 1.0])
    """Range of the factor on the thrust coefficient ``kf``."""
    torque_scale: list[float] = field(default_factory=lambda: [1.0, 1.0])
    """Range of the factor on the yaw coefficient ``km``."""
    motor_time_constant: list[float] = field(default_factory=lambda: [0.0, 0.0])
    """Range of the rotor time constant (s); [0, 0]: none drawn (``robot.motor_time_constant``)."""
    latency_steps: list[int] = field(default_factory=lambda: [0, 0])
    """Range of the control latency in whole steps, both ends included; [0, 0]: none
    drawn (``sim.airframe.latency_steps``)."""
    noise_scale: list[float] = field(default_factory=lambda: [1.0, 1.0])
    """Range of the factor on every standard deviation of ``sim.airframe``'s observation
    noise (which must be on for it to act)."""
    payload_offset_m: list[float] = field(default_factory=lambda: [0.0, 0.0])
    """Range of the payload's horizontal distance from the body centre (m), in a direction
    drawn uniformly: its weight then twists the body, as an object gripped off-centre in a
    mission does (a 5 g object 2 cm off needs 1 mN m). [0, 0]: every payload at the centre."""
    in_checks: bool = False
    """Whether the promotion checks' hovers fly robots drawn as training's are (the payload
    and its offset aside), so that a stage hands on a policy that holds on the airframes it
    trained on."""

    NEUTRAL = {
        name: [1.0, 1.0] if name.endswith("_scale") else [0.0, 0.0]
        for name in ("payload_kg", "aero_scale", "mass_scale", "inertia_scale", "arm_scale")
        + ("thrust_scale", "torque_scale", "motor_time_constant", "latency_steps", "noise_scale")
        + ("payload_offset_m",)
    }
    """The value of each range that draws nothing (every robot as configured)."""

    def drawn(self) -> dict[str, tuple[float, float]]:
        """The ranges that draw something, name -> (low, high), in draw order."""
        ranges = {name: tuple(float(v) for v in getattr(self, name)) for name in self.NEUTRAL}
        return {
            name: (low, high)
            for name, (low, high) in ranges.items()
            if [low, high] != self.NEUTRAL[name]
        }

    def __post_init__(self) -> None:
        """A range is two ordered non-negative numbers (factors positive, steps whole)."""
        for name in self.NEUTRAL:
            value = getattr(self, name)
            lo, hi = value if len(value) == 2 else (-1.0, -1.0)
            positive = name.endswith("_scale") and name not in ("aero_scale", "noise_scale")
            if (lo <= 0.0 if positive else lo < 0.0) or lo > hi:
                bound = "0 < low" if positive else "0 <= low"
                raise ValueError(
                    f"motion.randomize.{name} must be [low, high] with {bound} <= high, got {value}"
                )
            if name == "latency_steps" and any(v != int(v) for v in value):
                raise ValueError(f"motion.randomize.latency_steps must be whole steps, got {value}")


@dataclass
class ShapingConfig:
    """Training-only penalties on the error state the step reached (raw, world frame) and
    the action, subtracted from the environment's reward except on a crash step::

        r_train = r_env - angle_weight * |e_rpy|^2 - rate_weight * min(|de_rpy|^2, rate_cap^2)
                        - velocity_weight * min(|de_xyz|^2, velocity_cap^2) - action_weight * |a|^2

    They keep the attitude calm and the approach slow enough to stop (a spinning robot
    cannot be steered; the environment's tilt term does not see yaw, nor its reward the
    velocity); capped, so that no state is worth crashing to escape it. All zero: the
    environment's reward unchanged. Evaluation never sees them.
    """

    angle_weight: float = 0.2
    """Per rad^2 of Euler-angle error (roll, pitch and yaw)."""
    rate_weight: float = 0.005
    """Per (rad/s)^2 of Euler-rate error."""
    rate_cap: float = 10.0
    """Euler-rate error beyond which the penalty stops growing (rad/s)."""
    velocity_weight: float = 0.02
    """Per (m/s)^2 of velocity error (target velocity minus robot velocity)."""
    velocity_cap: float = 5.0
    """Velocity error beyond which the penalty stops growing (m/s)."""
    action_weight: float = 0.05
    """Per unit of squared action norm (0 = hover speed)."""


def _tuned_env() -> MotionEnvConfig:
    # The paper's reward (positive, growing as the distance shrinks; distance_scale 0.3 m
    # still pulls from 2 m away) plus a precision term; starts tilted up to 30 deg, so the
    # critic sees levelling off from the first minute. The error integral (3 inputs beyond
    # the 12-D error state) lets the policy itself remove a steady offset; track episodes of
    # 2.5 s repeat the catch-up after the start, where most tracking error lies; the 1.25 m
    # circle with its thrust fed forward keeps 4 m/s within the cf2x's thrust.
    return MotionEnvConfig(
        observation=ObservationConfig(integral_limit=0.03),
        reward=RewardConfig(distance_scale=0.3, crash_reward=-10.0, precision_weight=1.0),
        hover=HoverConfig(start_tilt_deg=30.0),
        track=TrackConfig(radius=1.25, thrust_feedforward=True, episode_s=2.5),
    )


@dataclass
class MotionConfig:
    """Low-level motion learning (paper section IV-A)."""

    algo: MotionAlgo = MotionAlgo.ddpg
    """Learning algorithm: the paper's DDPG, TD3 (its standard fix), or rsl-rl's PPO or SAC."""
    actor_hidden: list[int] = field(default_factory=lambda: [128, 128])
    """Hidden layer widths of the actor (ReLU, tanh output); the paper's two layers of 64
    track 4 m/s about half as precisely."""
    critic_hidden: list[int] = field(default_factory=lambda: [128, 128])
    """Hidden layer widths of the critic (ReLU, linear output; the paper's: two of 64)."""
    obs_scale: list[float] = field(default_factory=lambda: [1.0] * 3 + [0.5] * 3 + [0.2] * 6)
    """Fixed factor per input of the 12-D error state (e_xyz m, e_rpy rad, de_xyz m/s,
    de_rpy rad/s) in front of both networks, saved with the policy; with the clip at 1,
    attitude inputs stop growing at 115 deg and velocities at 5 m/s."""
    obs_clip: float = 1.0
    """Scaled inputs are clipped to +-this (0 = no clip): a far target reads as 1 m away."""
    backend: SimBackend = SimBackend.torch
    """Physics backend used for training; evaluation always runs in PyBullet."""
    device: str = "cpu"
    """Torch device of the training simulator, the learner's networks and its buffers
    (``cpu``, ``cuda``, ``cuda:1``, ``mps``); checks, evaluations and policy files stay on
    the CPU, so only training moves."""
    compile_physics: bool = False
    """Run the training simulator's step through ``torch.compile`` (torch backend): its
    elementwise operations fused, forward and backward, which pays where a step is
    differentiated (``algo=apg``); compiling takes seconds to a minute once per process
    and environment size (inductor caches it on disk)."""
    num_envs: int = 1024
    """Robots simulated in parallel while training (1024: one batched step costs about the
    same as 256, and the wider spread of data reached 95 % hover success sooner)."""
    env: MotionEnvConfig = field(default_factory=_tuned_env)
    """The motion MDP (reward, termination, hover and track settings); its workspace is
    replaced by the scenario's."""
    shaping: ShapingConfig = field(default_factory=ShapingConfig)
    """Training-only reward penalties (see the class)."""
    randomize: RandomizationConfig = field(default_factory=RandomizationConfig)
    """Domain randomisation while training."""
    off_policy: OffPolicyConfig = field(default_factory=OffPolicyConfig)
    """DDPG / TD3 settings."""
    ppo: PPOConfig = field(default_factory=PPOConfig)
    """PPO settings."""
    sac: SACConfig = field(default_factory=SACConfig)
    """SAC settings."""
    apg: APGConfig = field(default_factory=APGConfig)
    """Analytic policy gradient settings."""
    eval: MotionEvalConfig = field(default_factory=MotionEvalConfig)
    """Evaluation protocol."""
    progress: bool = True
    """Show a tqdm progress bar while training."""
    checkpoint_every_s: float = 30.0
    """Seconds between the checkpoints a resume continues from (``htamp resume=<run>``),
    written beside the run directory's stages; 0 writes them only when a curriculum stage
    ends. With DDPG/TD3 the checkpoint holds the replay buffer (up to ~120 MB)."""
    pretrained: str | None = None
    """A trained policy to load instead of training: a path to a ``.pt`` file, an MLflow
    run id (its ``motion/policy.pt`` artifact), or ``package`` (the policy shipped in
    ``htamp/assets``)."""

    def input_scale(self) -> list[float]:
        """The networks' input scaling (:meth:`ObservationConfig.input_scale` of ``obs_scale``)."""
        return self.env.observation.input_scale(self.obs_scale)

    def __post_init__(self) -> None:
        """Check sizes, naming the key."""
        if len(self.obs_scale) != 12:
            raise ValueError(f"motion.obs_scale needs 12 numbers, got {len(self.obs_scale)}")
        require("motion", self, ">= 1", "num_envs")
        if not DEVICE_NAME.fullmatch(self.device):
            raise ValueError(
                f"motion.device must be cpu, cuda, cuda:<index>, mps or xpu[:<index>], "
                f"got {self.device!r}"
            )
        require("motion", self, ">= 0", "checkpoint_every_s")


def paper_motion(**fields: object) -> MotionConfig:
    """The paper's networks, state, reward and circle in place of htamp's (docs/motion.md,
    "Defaults beyond the paper"): 2x64 networks, the 12-D error state, the distance reward
    alone, the 1 m circle of 5 s episodes without thrust fed forward, the online actor
    handed on; 3-step targets, tilted starts and the 0.3 m distance scale stay. ``fields``
    set further :class:`MotionConfig` fields."""
    env = _tuned_env()
    env = replace(
        env,
        observation=replace(env.observation, integral_limit=0.0),
        reward=replace(env.reward, precision_weight=0.0),
        track=replace(env.track, radius=1.0, thrust_feedforward=False, episode_s=5.0),
    )
    paper: dict[str, object] = {
        "actor_hidden": [64, 64],
        "critic_hidden": [64, 64],
        "obs_scale": [1.0] * 6 + [0.5] * 3 + [0.2] * 3,
        "env": env,
        "off_policy": OffPolicyConfig(policy_average=0.0),
    }
    return MotionConfig(**{**paper, **fields})  # type: ignore[arg-type]
