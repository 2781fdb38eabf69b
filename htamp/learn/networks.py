"""Small fully connected networks shared by the learners."""

from __future__ import annotations

import math

import torch
from torch import nn


def mlp(
    in_dim: int, hidden: list[int], out_dim: int, out_activation: nn.Module | None = None
) -> nn.Sequential:
    """Linear layers of widths ``hidden`` with ReLU between them, a linear head of
    ``out_dim`` and an optional output activation (tanh for the paper's actor)."""
    layers: list[nn.Module] = []
    width = in_dim
    for h in hidden:
        layers += [nn.Linear(width, h), nn.ReLU()]
        width = h
    layers.append(nn.Linear(width, out_dim))
    if out_activation is not None:
        layers.append(out_activation)
    return nn.Sequential(*layers)


class InputScaling(nn.Module):
    """A fixed (not learned) input map ``clip(scale * x, -clip, clip)``.

    It puts the error state's mixed units (m, rad, m/s, rad/s) on one order of magnitude
    and saturates far targets, so that a target 3 m away looks like one 1 m away in the
    same direction. It has no parameters, so the networks behind it stay the paper's.
    """

    scale: torch.Tensor
    """(D,) the factors, a buffer (moves with the module)."""

    def __init__(self, scale: list[float], clip: float = 0.0) -> None:
        """``scale``: one factor per input; ``clip`` <= 0 disables clipping."""
        super().__init__()
        self.factors = [float(v) for v in scale]
        """The scale as given (the buffer holds it in float32), for policy files."""
        self.register_buffer("scale", torch.as_tensor(self.factors, dtype=torch.float32))
        self.clip = float(clip)
        """Bound on every scaled input; 0 = none."""

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """(B, D) -> (B, D)."""
        x = x * self.scale
        return x.clamp(-self.clip, self.clip) if self.clip > 0 else x

    def extra_repr(self) -> str:
        return f"dim={len(self.scale)}, clip={self.clip}"


def scaled_mlp(
    scaling: InputScaling | None,
    in_dim: int,
    hidden: list[int],
    out_dim: int,
    out_activation: nn.Module | None = None,
) -> nn.Sequential:
    """:func:`mlp` behind an optional :class:`InputScaling` (its first module)."""
    net = mlp(in_dim, hidden, out_dim, out_activation)
    return nn.Sequential(scaling, *net) if scaling is not None else net


def init_last_layer(net: nn.Sequential, scale: float) -> None:
    """DDPG's init (Lillicrap et al.): the last linear layer uniform in +-``scale``, bias 0,
    so that an untrained actor outputs ~0 = hover speed and early data is flight, not
    instant flips."""
    head = [m for m in net if isinstance(m, nn.Linear)][-1]
    nn.init.uniform_(head.weight, -scale, scale)
    nn.init.zeros_(head.bias)


def gradient_step(
    optimizer: torch.optim.Optimizer,
    loss: torch.Tensor,
    params,
    max_grad_norm: float = 0.0,
    finite_only: bool = False,
) -> bool:
    """One optimiser step on ``loss``, its gradient norm clipped at ``max_grad_norm`` (0:
    not clipped); returns whether it stepped. With ``finite_only`` a gradient that is not
    finite everywhere is dropped and the parameters kept (one diverged robot's NaN state
    in a differentiable rollout reaches every weight through the backward pass)."""
    optimizer.zero_grad(set_to_none=True)
    loss.backward()
    if not clip_gradients(params, max_grad_norm, finite_only):
        optimizer.zero_grad(set_to_none=True)
        return False
    optimizer.step()
    return True


def clip_gradients(params, max_grad_norm: float = 0.0, finite_only: bool = False) -> bool:
    """Scale the gradients of ``params`` to a total norm of at most ``max_grad_norm`` (0: not
    clipped); with ``finite_only``, return False where the gradient is not finite
    everywhere (True otherwise)."""
    if max_grad_norm > 0 or finite_only:
        norm = nn.utils.clip_grad_norm_(params, max_grad_norm if max_grad_norm > 0 else math.inf)
        if finite_only and not bool(torch.isfinite(norm)):
            return False
    return True


def set_learning_rates(rates: list[tuple[torch.optim.Optimizer, float]], scale: float) -> None:
    """Give each optimiser ``scale`` times its base learning rate, as (optimiser, rate) pairs
    (a curriculum stage's ``lr_scale``)."""
    for optimizer, rate in rates:
        for group in optimizer.param_groups:
            group["lr"] = rate * scale
