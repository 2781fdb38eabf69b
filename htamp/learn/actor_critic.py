"""DDPG and TD3: the loss math only (the loop is in :mod:`htamp.learn.off_policy`).

DDPG (Lillicrap et al.) as the paper uses it: a tanh actor, a critic Q(s, a) with a
linear output, MSE loss, Adam, Polyak-averaged target networks. TD3 (Fujimoto et al.)
is DDPG with twin critics (min of two targets), target-policy smoothing and delayed
actor updates; here both are one class with those three switches.
"""

from __future__ import annotations

import copy
from typing import cast

import torch
import torch.nn.functional as F
from torch import nn

from htamp.config.motion import MotionAlgo
from htamp.config.off_policy import OffPolicyConfig, UpdateKind
from htamp.learn.fused_update import FusedUpdate
from htamp.learn.networks import (
    InputScaling,
    gradient_step,
    init_last_layer,
    mlp,
    scaled_mlp,
    set_learning_rates,
)


class Critic(nn.Module):
    """Q(s, a): state and action concatenated into an MLP with a linear output."""

    def __init__(
        self, obs_dim: int, action_dim: int, hidden: list[int], scaling: InputScaling | None = None
    ) -> None:
        super().__init__()
        self.scaling = scaling if scaling is not None else nn.Identity()
        """The fixed input map of the state (shared with the actor)."""
        self.net = mlp(obs_dim + action_dim, hidden, 1)

    def forward(self, obs: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """(B, obs_dim), (B, action_dim) -> (B,)."""
        return self.net(torch.cat([self.scaling(obs), action], dim=-1)).squeeze(-1)


def _adam(params, lr: float) -> torch.optim.Adam:
    # The fused kernel is ~20 % faster for these tiny networks on CPU (1.7 vs 2.1 ms an update).
    try:
        return torch.optim.Adam(params, lr=lr, fused=True)
    except (RuntimeError, TypeError):
        return torch.optim.Adam(params, lr=lr)


class ActorCritic:
    """The learner of DDPG or TD3 for actions in [-1, 1]^action_dim."""

    def __init__(
        self,
        obs_dim: int,
        action_dim: int,
        actor_hidden: list[int],
        critic_hidden: list[int],
        cfg: OffPolicyConfig,
        algo: MotionAlgo = MotionAlgo.ddpg,
        obs_scale: list[float] | None = None,
        obs_clip: float = 0.0,
        device: str | torch.device = "cpu",
    ) -> None:
        """Networks, targets and optimisers, on ``device``.

        Args:
            obs_dim, action_dim: sizes of the state and the action.
            actor_hidden, critic_hidden: hidden widths (the paper: [64, 64] each).
            cfg: hyperparameters.
            algo: ``ddpg`` or ``td3``.
            obs_scale, obs_clip: a fixed :class:`InputScaling` in front of both networks
                (None: raw inputs); it is part of the policy and saved with it.
            device: where the networks live (the training env's device).
        """
        algo = MotionAlgo(algo)
        if not algo.actor_critic:
            raise ValueError(f"ActorCritic implements ddpg and td3, not {algo.value}")
        self.cfg = cfg
        """Hyperparameters."""
        self.algo = algo
        """``ddpg`` or ``td3``."""
        self.action_dim = action_dim
        """Size of the action."""
        self.twin = algo is MotionAlgo.td3
        """Two critics and the min of their targets."""
        self.device = torch.device(device)
        """Where the networks live."""
        self.policy_delay = cfg.policy_delay if self.twin else 1
        """Critic updates per actor update."""
        self.target_noise = cfg.target_noise if self.twin else 0.0
        """Std of the target-policy smoothing noise."""
        scaling = InputScaling(obs_scale, obs_clip) if obs_scale is not None else None
        self.actor = scaled_mlp(scaling, obs_dim, actor_hidden, action_dim, nn.Tanh())
        """The policy: state -> action in [-1, 1] (input scaling first, when given)."""
        self.critics = nn.ModuleList(
            Critic(obs_dim, action_dim, critic_hidden, scaling)
            for _ in range(2 if self.twin else 1)
        )
        """One critic (DDPG) or two (TD3)."""
        if cfg.final_layer_init > 0:
            init_last_layer(self.actor, cfg.final_layer_init)
        # Initialised on the CPU, then moved: a seed gives the same weights on any device.
        self.actor.to(self.device)
        self.critics.to(self.device)
        self._make_targets_and_optimisers()
        self.updates = 0
        """Critic updates done so far."""
        self._critic_loss_fn = self._critic_loss
        self._actor_loss_fn = self._actor_loss
        self._critic_step = self._autograd_critic_step
        self._actor_step = self._autograd_actor_step
        kind = UpdateKind(cfg.update)
        if kind is UpdateKind.compiled:
            # Both losses' forward and backward fused by torch.compile; the optimisers'
            # fused Adam steps stay eager.
            self._critic_loss_fn = torch.compile(self._critic_loss, dynamic=False)
            self._actor_loss_fn = torch.compile(self._actor_loss, dynamic=False)
        elif kind is UpdateKind.fused:
            fused = FusedUpdate(self)
            self._critic_step, self._actor_step = fused.critic_step, fused.actor_step

    def _make_targets_and_optimisers(self) -> None:
        """Target copies of the networks, the actor's slow average when asked, and the
        optimisers (fused Adam where the build has it)."""
        cfg = self.cfg
        self.actor_target = copy.deepcopy(self.actor).requires_grad_(False)
        self.actor_average = (
            copy.deepcopy(self.actor).requires_grad_(False) if cfg.policy_average > 0 else None
        )
        """A slow Polyak average of the actor (``cfg.policy_average``), or None."""
        self.critic_targets = copy.deepcopy(self.critics).requires_grad_(False)
        self.actor_opt = _adam(self.actor.parameters(), cfg.actor_lr)
        self.critic_opt = _adam(self.critics.parameters(), cfg.critic_lr)
        self._target_pairs: tuple[list[torch.Tensor], list[torch.Tensor]] = (
            [*self.actor_target.parameters(), *self.critic_targets.parameters()],
            [*self.actor.parameters(), *self.critics.parameters()],
        )
        self._average_pairs: tuple[list[torch.Tensor], list[torch.Tensor]] | None = (
            ([*self.actor_average.parameters()], [*self.actor.parameters()])
            if self.actor_average is not None
            else None
        )

    @torch.no_grad()
    def act(self, obs: torch.Tensor) -> torch.Tensor:
        """Deterministic action (B, action_dim) for observations (B, obs_dim)."""
        return self.actor(obs)

    def _target(
        self, batch: dict[str, torch.Tensor], noise: torch.Tensor | None = None
    ) -> torch.Tensor:
        with torch.no_grad():
            next_action = self.actor_target(batch["next_obs"])
            if noise is not None:
                next_action = (next_action + noise).clamp(-1.0, 1.0)
            q_next = (
                torch.stack([c(batch["next_obs"], next_action) for c in self.critic_targets])
                .min(0)
                .values
            )
            # n-step transitions carry their own discount gamma^k (k <= n steps to next_obs).
            discount = batch.get("discount", self.cfg.gamma)
            return batch["reward"] + discount * (1.0 - batch["terminal"]) * q_next

    def _critic_loss(
        self, batch: dict[str, torch.Tensor], noise: torch.Tensor | None
    ) -> torch.Tensor:
        target = self._target(batch, noise)
        return cast(
            torch.Tensor,
            sum(F.mse_loss(c(batch["obs"], batch["action"]), target) for c in self.critics),
        )

    def _actor_loss(self, obs: torch.Tensor) -> torch.Tensor:
        return -self.critics[0](obs, self.actor(obs)).mean()

    def _smoothing_noise(self, batch: dict[str, torch.Tensor]) -> torch.Tensor | None:
        """TD3's target-policy smoothing noise (drawn eagerly, so that a compiled update
        draws the very numbers the eager one does); None for DDPG."""
        if self.target_noise <= 0:
            return None
        clip = self.cfg.target_noise_clip
        shape = (len(batch["next_obs"]), self.action_dim)
        noise = (torch.randn(shape) * self.target_noise).clamp(-clip, clip)
        return noise.to(self.device)

    def _autograd_critic_step(
        self, batch: dict[str, torch.Tensor], noise: torch.Tensor | None
    ) -> torch.Tensor:
        loss = self._critic_loss_fn(batch, noise)
        gradient_step(self.critic_opt, loss, self.critics.parameters(), self.cfg.max_grad_norm)
        return loss.detach()

    def _autograd_actor_step(self, obs: torch.Tensor) -> torch.Tensor:
        self.critics.requires_grad_(False)
        loss = self._actor_loss_fn(obs)
        self.critics.requires_grad_(True)
        gradient_step(self.actor_opt, loss, self.actor.parameters(), self.cfg.max_grad_norm)
        return loss.detach()

    def update(self, batch: dict[str, torch.Tensor]) -> dict[str, float]:
        """One gradient step on a batch with ``obs``, ``action``, ``reward``, ``next_obs``
        and ``terminal`` (1.0 where the episode truly ended; time limits bootstrap), and
        optionally ``discount`` (the factor of the bootstrap, gamma^k for k-step returns)."""
        critic_loss = self._critic_step(batch, self._smoothing_noise(batch))
        self.updates += 1
        info = {"critic_loss": float(critic_loss) / len(self.critics)}
        if self.updates % self.policy_delay == 0:
            info["actor_loss"] = float(self._actor_step(batch["obs"]))
            self.soft_update()
        return info

    @torch.no_grad()
    def soft_update(self) -> None:
        """Move every target network a fraction ``tau`` towards its online network, and the
        actor's slow average (when kept) a fraction ``policy_average``."""
        torch._foreach_lerp_(*self._target_pairs, self.cfg.tau)
        if self._average_pairs is not None:
            torch._foreach_lerp_(*self._average_pairs, self.cfg.policy_average)

    @property
    def policy_actor(self) -> nn.Sequential:
        """The actor a policy is taken from: the slow average when there is one."""
        return self.actor_average if self.actor_average is not None else self.actor

    def set_lr_scale(self, scale: float) -> None:
        """Actor and critic learning rates: ``scale`` times the config's."""
        cfg = self.cfg
        set_learning_rates(
            [(self.actor_opt, cfg.actor_lr), (self.critic_opt, cfg.critic_lr)], scale
        )

    def state_dict(self) -> dict:
        """Weights and optimiser states, for checkpoints."""
        return {
            "actor": self.actor.state_dict(),
            "critics": self.critics.state_dict(),
            "actor_target": self.actor_target.state_dict(),
            "critic_targets": self.critic_targets.state_dict(),
            "actor_opt": self.actor_opt.state_dict(),
            "critic_opt": self.critic_opt.state_dict(),
            "updates": self.updates,
            "algo": self.algo.value,
            "actor_average": (
                self.actor_average.state_dict() if self.actor_average is not None else None
            ),
        }

    def load_state_dict(self, state: dict) -> None:
        """Restore what :meth:`state_dict` saved (e.g. a predecessor curriculum stage)."""
        self.actor.load_state_dict(state["actor"])
        self.critics.load_state_dict(state["critics"])
        self.actor_target.load_state_dict(state["actor_target"])
        self.critic_targets.load_state_dict(state["critic_targets"])
        self.actor_opt.load_state_dict(state["actor_opt"])
        self.critic_opt.load_state_dict(state["critic_opt"])
        self.updates = int(state["updates"])
        if self.actor_average is not None:
            # A state saved without an average (or before there was one) starts it afresh.
            average = state.get("actor_average")
            self.actor_average.load_state_dict(average if average is not None else state["actor"])
