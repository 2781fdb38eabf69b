"""Typed config of the DDPG/TD3 learners (``motion.off_policy``): their hyperparameters and
the kinds of exploration noise, warm-up and update they choose between."""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

from htamp.config.checks import require


class NoiseKind(str, Enum):
    """Exploration noise added to the actor's action."""

    gaussian = "gaussian"
    ou = "ou"


class UpdateKind(str, Enum):
    """How a DDPG/TD3 update computes its gradients (``motion.off_policy.update``); all
    three give the same weights to float round-off (bench/bench_update.py times them)."""

    fused = "fused"
    """By hand (:mod:`htamp.learn.fused_update`): the networks' matrix products forward and
    backward without autograd, Adam's fused kernel called directly; the fastest on CPU."""
    eager = "eager"
    """Autograd, operation by operation."""
    compiled = "compiled"
    """Autograd, both losses' forward and backward through ``torch.compile``."""


class WarmupKind(str, Enum):
    """How the first ``learning_starts`` transitions are collected."""

    policy = "policy"
    """The untrained actor plus exploration noise (near hover with a near-zero last layer)."""
    uniform = "uniform"
    """Uniform random actions in [-1, 1] (flip a quadrotor within a few steps)."""


@dataclass
class OffPolicyConfig:
    """DDPG / TD3 hyperparameters (TD3's three changes are switched by ``algo``)."""

    gamma: float = 0.97
    """Discount: a horizon of ~0.7 s at 48 Hz, long enough to see a tilt become a move."""
    tau: float = 0.01
    """Polyak weight of the slow target networks."""
    actor_lr: float = 3e-4
    """Adam step size of the actor."""
    critic_lr: float = 1e-3
    """Adam step size of the critic(s)."""
    batch_size: int = 256
    """Transitions per gradient step."""
    buffer_size: int = 1_000_000
    """Replay capacity in transitions."""
    learning_starts: int = 10_000
    """Transitions collected before the first update (see ``warmup``)."""
    warmup: WarmupKind = WarmupKind.policy
    """What collects the first ``learning_starts`` transitions."""
    updates_per_step: int = 4
    """Gradient steps per step of the batched environment (all robots at once)."""
    n_step: int = 3
    """Steps summed into each TD target (1 = the paper's one-step DDPG); a few steps carry
    a rotor command's effect on position back faster than one."""
    noise: NoiseKind = NoiseKind.gaussian
    """Exploration noise: Gaussian or Ornstein-Uhlenbeck."""
    noise_sigma: float = 0.05
    """Standard deviation of the exploration noise (action units). Small: a rotor-speed
    difference of 0.1 spins a cf2x at ~50 rad/s^2."""
    ou_theta: float = 0.15
    """Mean reversion of the OU noise per control step."""
    policy_delay: int = 2
    """TD3: critic updates per actor update (DDPG: 1)."""
    target_noise: float = 0.05
    """TD3: std of the target-policy smoothing noise (DDPG: none)."""
    target_noise_clip: float = 0.1
    """TD3: clip of the target-policy smoothing noise."""
    max_grad_norm: float = 0.0
    """Gradient-norm clip; 0 disables it."""
    final_layer_init: float = 3e-3
    """The actor's last layer starts uniform in +-this (DDPG paper); 0 keeps torch's init."""
    update: UpdateKind = UpdateKind.fused
    """How an update computes its gradients (see :class:`UpdateKind`)."""
    policy_average: float = 0.001
    """Polyak weight of a slow average of the actor that the promotion checks judge and
    the stages hand on (0: the online actor itself); 0.001 averages about a thousand
    updates, since the online actor's tracking swings widely from one check to the next."""

    def __post_init__(self) -> None:
        """Reject values the loop cannot use, naming the key."""
        require(
            "motion.off_policy",
            self,
            ">= 1",
            "batch_size",
            "buffer_size",
            "updates_per_step",
            "policy_delay",
            "n_step",
        )
        require("motion.off_policy", self, "in (0, 1]", "tau")
        require("motion.off_policy", self, "in [0, 1)", "gamma", "policy_average")
