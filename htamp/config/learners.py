"""Typed config of the motion learners run through other loops than DDPG/TD3's: rsl-rl's
PPO and SAC, and analytic policy gradients (``motion.ppo``, ``motion.sac``, ``motion.apg``)."""

from __future__ import annotations

from dataclasses import dataclass

from htamp.config.checks import require


@dataclass
class PPOConfig:
    """PPO through rsl-rl-lib's OnPolicyRunner (``motion.algo=ppo``)."""

    num_steps_per_env: int = 24
    """Rollout length per robot between updates (control steps)."""
    num_learning_epochs: int = 5
    """Passes over each rollout."""
    num_mini_batches: int = 4
    """Mini-batches per pass."""
    learning_rate: float = 1e-3
    """Adam step size (adapted to ``desired_kl``)."""
    gamma: float = 0.99
    """Discount."""
    lam: float = 0.95
    """GAE lambda."""
    clip_param: float = 0.2
    """PPO ratio clip."""
    entropy_coef: float = 0.0
    """Entropy bonus."""
    desired_kl: float = 0.01
    """Target KL of the adaptive learning-rate schedule."""
    max_grad_norm: float = 1.0
    """Gradient-norm clip."""
    init_noise_std: float = 0.2
    """Initial std of the Gaussian policy (action units)."""


@dataclass
class SACConfig:
    """SAC through rsl-rl-lib 6's OffPolicyRunner (``motion.algo=sac``), sized for a CPU:
    the library's defaults (16 updates of batch 2048 per iteration, 100,000 warm-up
    transitions, a 101-bin categorical critic) are made for a GPU."""

    num_steps_per_env: int = 1
    """Batched environment steps per iteration (then ``num_updates`` gradient steps)."""
    num_updates: int = 4
    """Critic updates per iteration."""
    batch_size: int = 256
    """Transitions per gradient step."""
    n_step: int = 3
    """Steps summed into each TD target."""
    gamma: float = 0.97
    """Discount (as DDPG's)."""
    tau: float = 0.01
    """Polyak weight of the target critics."""
    actor_update_interval: int = 2
    """Critic updates per actor update."""
    learning_starts: int = 10_000
    """Uniform-random transitions collected before the first update (a stage that starts
    from a previous stage's actor skips them)."""
    actor_lr: float = 3e-4
    """Adam step size of the actor."""
    critic_lr: float = 1e-3
    """Adam step size of the critics."""
    alpha_lr: float = 3e-4
    """Adam step size of the entropy temperature."""
    init_alpha: float = 0.01
    """Initial entropy temperature."""
    init_std: float = 0.05
    """Initial std of the actor's Gaussian before the tanh (action units near 0)."""
    critic_loss: str = "mse"
    """``mse`` or rsl-rl's ``categorical`` critic."""
    reward_normalization: bool = False
    """rsl-rl's return-based reward scaling."""
    exploration: str = "gaussian"
    """``gaussian`` or rsl-rl's ``held`` (noise repeated over several steps)."""
    buffer_size: int = 1_000_000
    """Replay capacity in transitions."""

    def __post_init__(self) -> None:
        """Reject values rsl-rl's SAC cannot use, naming the key."""
        require(
            "motion.sac",
            self,
            ">= 1",
            "num_steps_per_env",
            "num_updates",
            "batch_size",
            "n_step",
            "actor_update_interval",
            "buffer_size",
        )
        if self.critic_loss not in ("mse", "categorical"):
            raise ValueError(
                f"motion.sac.critic_loss must be mse or categorical, got {self.critic_loss!r}"
            )
        if self.exploration not in ("gaussian", "held"):
            raise ValueError(
                f"motion.sac.exploration must be gaussian or held, got {self.exploration!r}"
            )


@dataclass
class APGConfig:
    """Analytic policy gradients (``motion.algo=apg``): the actor learns by
    back-propagating the return through short windows of the differentiable torch
    simulator, with a learned value for the rest of the return at each window's end
    (SHAC, Xu et al. 2022)."""

    horizon: int = 32
    """Control steps per back-propagated window (0.67 s at 48 Hz)."""
    gamma: float = 0.99
    """Discount of the return and the value."""
    lam: float = 0.95
    """TD(lambda) weight of the value targets."""
    actor_lr: float = 1e-2
    """Adam step size of the actor (one step per window)."""
    critic_lr: float = 1e-3
    """Adam step size of the value."""
    critic_iterations: int = 4
    """Passes of the value over each window's states."""
    critic_batch: int = 4096
    """States per value step."""
    target_tau: float = 0.2
    """Polyak weight of the target value that bootstraps the actor and the targets."""
    max_grad_norm: float = 1.0
    """Clip of the actor's gradient norm (a window through unstable flight can explode)."""
    noise_sigma: float = 0.0
    """Std of Gaussian noise added to the actions while training (0: the gradient alone)."""

    def __post_init__(self) -> None:
        """Reject values the loop cannot use, naming the key."""
        require("motion.apg", self, ">= 1", "horizon", "critic_iterations", "critic_batch")
        require("motion.apg", self, "in (0, 1]", "target_tau")
        require("motion.apg", self, "in [0, 1)", "gamma")
        require("motion.apg", self, ">= 0", "max_grad_norm", "noise_sigma")
