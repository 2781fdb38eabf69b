"""The DDPG/TD3 update written out by hand (``motion.off_policy.update=fused``).

For the small networks of motion learning (2 x 128 at batch 256) an eager update spends
most of its time in per-operation overhead, not arithmetic: autograd records and replays
a graph, and ``torch.optim.Adam.step`` spends ~0.1 ms in Python before its fused kernel
runs. Here the MLPs' forward and backward passes are the matrix products themselves,
under ``no_grad`` (nothing recorded), each gradient written straight into ``.grad``, and
Adam's step is the optimiser's own fused kernel called on the optimiser's own state, so
checkpoints, learning-rate scales and resumes see the same ``torch.optim.Adam``. The
losses are :mod:`htamp.learn.actor_critic`'s, to float round-off (tests/learn/test_ddpg.py;
``bench/bench_update.py`` measures the speed).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import torch
from torch import nn

from htamp.learn.networks import InputScaling, clip_gradients

if TYPE_CHECKING:
    from htamp.learn.actor_critic import ActorCritic

_threshold_backward = torch.ops.aten.threshold_backward


@dataclass
class Dense:
    """An MLP of :func:`htamp.learn.networks.mlp` seen as its weights: linear layers with
    ReLU between them and a linear output (an output activation is the caller's)."""

    layers: list[tuple[torch.Tensor, torch.Tensor]]
    """(weight, bias) of each linear layer, the module's own parameters."""

    @classmethod
    def of(cls, net: nn.Module) -> Dense:
        """The linear layers of ``net``, checked to alternate with ReLU as ``mlp`` builds
        them (an :class:`InputScaling` or identity in front and a Tanh at the end are
        allowed): a :class:`htamp.learn.actor_critic.Critic` or an actor."""
        leaves = [m for m in net.modules() if next(m.children(), None) is None]
        modules = [m for m in leaves if not isinstance(m, InputScaling | nn.Tanh | nn.Identity)]
        linears = modules[::2]
        if not all(isinstance(m, nn.Linear) for m in linears) or not all(
            isinstance(m, nn.ReLU) for m in modules[1::2]
        ):
            raise ValueError(f"not a Linear/ReLU MLP: {net}")
        return cls([(m.weight, m.bias) for m in linears if isinstance(m, nn.Linear)])

    def forward(self, x: torch.Tensor) -> tuple[torch.Tensor, list[torch.Tensor]]:
        """The output (B, out) for inputs (B, in), and each layer's input (for
        :meth:`backward`)."""
        inputs = []
        last = len(self.layers) - 1
        for i, (weight, bias) in enumerate(self.layers):
            inputs.append(x)
            x = torch.addmm(bias, x, weight.t())
            if i < last:
                x = torch.relu(x)
        return x, inputs

    def backward(
        self,
        inputs: list[torch.Tensor],
        grad: torch.Tensor,
        weights: bool = True,
        to_input: bool = False,
    ) -> torch.Tensor | None:
        """Back-propagate ``grad`` (dLoss/dOutput, (B, out)) through the layers whose
        ``inputs`` :meth:`forward` returned: with ``weights`` each layer's gradient is
        written into its parameters' ``.grad``; returns dLoss/dInput when ``to_input``."""
        for i in range(len(self.layers) - 1, -1, -1):
            weight, bias = self.layers[i]
            if weights:
                weight.grad = grad.t().mm(inputs[i])
                bias.grad = grad.sum(0)
            if i > 0 or to_input:
                grad = grad.mm(weight)
                if i > 0:  # through the ReLU whose output was this layer's input
                    grad = _threshold_backward(grad, inputs[i], 0)
        return grad if to_input else None


def adam_step(optimizer: torch.optim.Optimizer) -> None:
    """``optimizer.step()`` for a fused ``torch.optim.Adam``, without its Python overhead:
    the same kernel on the same state. Falls back to ``step()`` where that is not
    certain to be the same (the first step, which creates the state; more than one
    parameter group; options the direct call does not pass; a build without the kernel)."""
    groups = optimizer.param_groups
    group = groups[0]
    plain = (
        len(groups) == 1
        and group.get("fused")
        and not group["amsgrad"]
        and not group["maximize"]
        and not group.get("decoupled_weight_decay", False)
        and not group.get("capturable", False)
        and not group.get("differentiable", False)
        and hasattr(torch, "_fused_adam_")
    )
    params = [p for p in group["params"] if p.grad is not None]
    states = [optimizer.state.get(p) for p in params]
    if not plain or not all(states):
        optimizer.step()
        return
    steps = [s["step"] for s in states]  # type: ignore[index]
    torch._foreach_add_(steps, 1)
    beta1, beta2 = group["betas"]
    torch._fused_adam_(
        params,
        [p.grad for p in params],
        [s["exp_avg"] for s in states],  # type: ignore[index]
        [s["exp_avg_sq"] for s in states],  # type: ignore[index]
        [],
        steps,
        amsgrad=False,
        lr=group["lr"],
        beta1=beta1,
        beta2=beta2,
        weight_decay=group["weight_decay"],
        eps=group["eps"],
        maximize=False,
    )


class FusedUpdate:
    """The critic and actor steps of an :class:`htamp.learn.actor_critic.ActorCritic`
    (DDPG or TD3) by hand, on the learner's own networks and optimisers."""

    def __init__(self, learner: ActorCritic) -> None:
        self.learner = learner
        """Whose networks, targets, optimisers and settings these steps use."""
        head = learner.actor[0]
        self.scaling = head if isinstance(head, InputScaling) else None
        """The fixed input map in front of every network (None: raw inputs)."""
        self.actor = Dense.of(learner.actor)
        self.actor_target = Dense.of(learner.actor_target)
        self.critics = [Dense.of(c) for c in learner.critics]
        self.critic_targets = [Dense.of(c) for c in learner.critic_targets]
        self.actor_params = list(learner.actor.parameters())
        """The actor's parameters, listed once (a module's listing walks its tree)."""
        self.critic_params = list(learner.critics.parameters())
        """The critics' parameters, listed once."""

    def _scaled(self, obs: torch.Tensor) -> torch.Tensor:
        return self.scaling(obs) if self.scaling is not None else obs

    @torch.no_grad()
    def critic_step(
        self, batch: dict[str, torch.Tensor], noise: torch.Tensor | None
    ) -> torch.Tensor:
        """One Adam step of the critic(s) on the TD loss of ``batch``; returns the loss (the
        sum over critics, as the autograd update's)."""
        learner = self.learner
        next_x = self._scaled(batch["next_obs"])
        next_action = torch.tanh(self.actor_target.forward(next_x)[0])
        if noise is not None:
            next_action = (next_action + noise).clamp(-1.0, 1.0)
        next_in = torch.cat([next_x, next_action], dim=-1)
        q_next = self.critic_targets[0].forward(next_in)[0]
        for other in self.critic_targets[1:]:
            q_next = torch.minimum(q_next, other.forward(next_in)[0])
        discount = batch.get("discount", learner.cfg.gamma)
        target = batch["reward"] + discount * (1.0 - batch["terminal"]) * q_next.squeeze(-1)
        x = torch.cat([self._scaled(batch["obs"]), batch["action"]], dim=-1)
        loss = torch.zeros((), device=x.device)
        for critic in self.critics:
            q, inputs = critic.forward(x)
            error = q.squeeze(-1) - target
            loss = loss + error.square().mean()
            critic.backward(inputs, (error * (2.0 / len(error))).unsqueeze(-1))
        clip_gradients(self.critic_params, learner.cfg.max_grad_norm)
        adam_step(learner.critic_opt)
        return loss

    @torch.no_grad()
    def actor_step(self, obs: torch.Tensor) -> torch.Tensor:
        """One Adam step of the actor on -Q(s, actor(s)) of the first critic; returns it."""
        learner = self.learner
        x = self._scaled(obs)
        pre, actor_inputs = self.actor.forward(x)
        action = torch.tanh(pre)
        q, critic_inputs = self.critics[0].forward(torch.cat([x, action], dim=-1))
        grad_in = self.critics[0].backward(
            critic_inputs, torch.full_like(q, -1.0 / len(q)), weights=False, to_input=True
        )
        assert grad_in is not None
        grad_action = grad_in[:, x.shape[1] :] * (1.0 - action * action)
        self.actor.backward(actor_inputs, grad_action)
        clip_gradients(self.actor_params, learner.cfg.max_grad_norm)
        adam_step(learner.actor_opt)
        return -q.mean()
