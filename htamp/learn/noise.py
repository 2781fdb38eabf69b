"""Exploration noise for N parallel environments: Gaussian and Ornstein-Uhlenbeck."""

from __future__ import annotations

import torch


class GaussianNoise:
    """Independent N(0, sigma^2) per action component and step."""

    def __init__(
        self, num_envs: int, action_dim: int, sigma: float, generator: torch.Generator | None = None
    ) -> None:
        self.shape = (num_envs, action_dim)
        """(N, action_dim)."""
        self.sigma = sigma
        """Standard deviation."""
        self.generator = generator

    def sample(self) -> torch.Tensor:
        """(N, action_dim) noise for this step."""
        return self.sigma * torch.randn(self.shape, generator=self.generator)

    def reset(self, done: torch.Tensor) -> None:
        """Stateless: nothing to reset."""

    def state_dict(self) -> dict:
        """Stateless (its draws come from the caller's generator)."""
        return {}

    def load_state_dict(self, state: dict) -> None:
        """Stateless."""


class OUNoise:
    """Ornstein-Uhlenbeck noise x <- x - theta x + sigma eps, one process per env,
    restarted at zero where an episode ends; its stationary std is sigma/sqrt(2 theta - theta^2)."""

    def __init__(
        self,
        num_envs: int,
        action_dim: int,
        sigma: float,
        theta: float,
        generator: torch.Generator | None = None,
    ) -> None:
        if not 0.0 < theta <= 1.0:
            raise ValueError(f"OU theta must be in (0, 1], got {theta}")
        self.sigma = sigma
        """Scale of the driving noise."""
        self.theta = theta
        """Mean reversion per step."""
        self.state = torch.zeros(num_envs, action_dim)
        """(N, action_dim) current value of each process."""
        self.generator = generator

    def sample(self) -> torch.Tensor:
        """Advance every process one step and return it."""
        eps = torch.randn(self.state.shape, generator=self.generator)
        self.state = (1.0 - self.theta) * self.state + self.sigma * eps
        return self.state.clone()

    def reset(self, done: torch.Tensor) -> None:
        """Restart the processes of the envs whose episode ended (``done`` (N,) bool)."""
        self.state[done] = 0.0

    def state_dict(self) -> dict:
        """The processes' current values, for checkpoints."""
        return {"state": self.state.clone()}

    def load_state_dict(self, state: dict) -> None:
        """Restore :meth:`state_dict`."""
        self.state = state["state"].clone()
