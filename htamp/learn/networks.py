"""Small fully connected networks shared by the learners."""

from __future__ import annotations

from torch import nn


def mlp(in_dim: int, hidden: list[int], out_dim: int, out_activation: nn.Module | None = None) -> nn.Sequential:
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
