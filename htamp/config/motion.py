"""Typed config of motion learning: the algorithm, its networks and its off-policy loop."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum


class MotionAlgo(str, Enum):
    """Motion-learning algorithm."""

    ddpg = "ddpg"
    td3 = "td3"
    ppo = "ppo"


class SimBackend(str, Enum):
    """Physics backend for batched motion learning."""

    torch = "torch"
    pybullet = "pybullet"


class NoiseKind(str, Enum):
    """Exploration noise added to the actor's action."""

    gaussian = "gaussian"
    ou = "ou"


@dataclass
class OffPolicyConfig:
    """DDPG / TD3 hyperparameters (TD3's three changes are switched by ``algo``)."""

    gamma: float = 0.99
    """Discount."""
    tau: float = 0.005
    """Polyak weight of the slow target networks."""
    actor_lr: float = 1e-3
    """Adam step size of the actor."""
    critic_lr: float = 1e-3
    """Adam step size of the critic(s)."""
    batch_size: int = 1024
    """Transitions per gradient step."""
    buffer_size: int = 1_000_000
    """Replay capacity in transitions."""
    learning_starts: int = 10_000
    """Transitions collected with the untrained actor before the first update."""
    updates_per_step: int = 1
    """Gradient steps per step of the batched environment."""
    noise: NoiseKind = NoiseKind.gaussian
    """Exploration noise: Gaussian or Ornstein-Uhlenbeck."""
    noise_sigma: float = 0.1
    """Standard deviation of the exploration noise (action units)."""
    ou_theta: float = 0.15
    """Mean reversion of the OU noise per control step."""
    policy_delay: int = 2
    """TD3: critic updates per actor update (DDPG: 1)."""
    target_noise: float = 0.2
    """TD3: std of the target-policy smoothing noise (DDPG: none)."""
    target_noise_clip: float = 0.5
    """TD3: clip of the target-policy smoothing noise."""
    max_grad_norm: float = 0.0
    """Gradient-norm clip; 0 disables it."""

    def __post_init__(self) -> None:
        for name in ("batch_size", "buffer_size", "updates_per_step", "policy_delay"):
            if getattr(self, name) < 1:
                raise ValueError(f"motion.off_policy.{name} must be >= 1, got {getattr(self, name)}")
        if not 0.0 < self.tau <= 1.0:
            raise ValueError(f"motion.off_policy.tau must be in (0, 1], got {self.tau}")
        if not 0.0 <= self.gamma < 1.0:
            raise ValueError(f"motion.off_policy.gamma must be in [0, 1), got {self.gamma}")


@dataclass
class MotionConfig:
    """Low-level motion learning (paper section IV-A)."""

    algo: MotionAlgo = MotionAlgo.ddpg
    """Learning algorithm: the paper's DDPG, TD3 (its standard fix) or PPO (rsl-rl)."""
    actor_hidden: list[int] = field(default_factory=lambda: [64, 64])
    """Hidden layer widths of the actor (paper: two layers of 64, ReLU, tanh output)."""
    critic_hidden: list[int] = field(default_factory=lambda: [64, 64])
    """Hidden layer widths of the critic (paper: two layers of 64, ReLU, linear output)."""
    backend: SimBackend = SimBackend.torch
    """Physics backend used for training; evaluation always runs in PyBullet."""
    num_envs: int = 256
    """Robots simulated in parallel while training."""
    off_policy: OffPolicyConfig = field(default_factory=OffPolicyConfig)
    """DDPG / TD3 settings."""
    pretrained: str | None = None
    """Path or MLflow run id of a trained policy to load instead of training."""
