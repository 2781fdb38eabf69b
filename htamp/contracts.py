"""The contracts between the environments and the learners, below both.

:mod:`htamp.envs` implements them and :mod:`htamp.learn` trains on them, so neither
package imports the other: :class:`VecStep` and :class:`DiscreteVecEnv` for the task
level's DQN, :class:`VecEnvWrapper` for rsl-rl's ``VecEnv`` of the motion level, and
:data:`MetricsCallback`, through which every learner reports.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple, Protocol

import torch
from rsl_rl.env import VecEnv

#: Receives ``(metrics, step)``: metric name -> value, and the step they belong to.
MetricsCallback = Callable[[dict[str, float], int], None]


class VecStep(NamedTuple):
    """What a vectorised env returns from ``step`` (N envs, auto-reset)."""

    obs: torch.Tensor
    """(N, obs_dim) observation to act on next (after reset where an episode ended)."""
    reward: torch.Tensor
    """(N,) float reward."""
    terminated: torch.Tensor
    """(N,) bool, the episode reached a terminal state (no bootstrap)."""
    truncated: torch.Tensor
    """(N,) bool, the episode hit its time limit (bootstrap from ``final_obs``)."""
    final_obs: torch.Tensor
    """(N, obs_dim) the true next observation, before any reset."""


class DiscreteVecEnv(Protocol):
    """The environment contract of :func:`train_dqn`."""

    num_envs: int
    """Parallel envs N."""
    obs_dim: int
    """Observation length."""
    num_actions: int
    """Discrete actions."""

    def reset(self) -> torch.Tensor:
        """(N, obs_dim) first observations."""
        ...

    def step(self, actions: torch.Tensor) -> VecStep:
        """Apply (N,) int64 actions."""
        ...


class VecEnvWrapper(VecEnv):
    """Wraps ``env``; subclasses override ``get_observations`` / ``step`` as they need."""

    def __init__(self, env: VecEnv) -> None:
        self.env = env
        """The wrapped environment."""
        self.num_envs, self.num_actions = env.num_envs, env.num_actions
        self.max_episode_length, self.device, self.cfg = env.max_episode_length, env.device, env.cfg

    @property
    def episode_length_buf(self) -> torch.Tensor:
        """(N,) control steps since each robot's reset (the wrapped env's)."""
        return self.env.episode_length_buf

    @episode_length_buf.setter
    def episode_length_buf(self, value: torch.Tensor) -> None:
        self.env.episode_length_buf = value

    def set_differentiable(self, on: bool = True) -> None:
        """Let gradients through the wrapped env's steps (see MotionVecEnv), or stop them."""
        self.env.set_differentiable(on)

    def cut_graph(self) -> None:
        """End the autograd history the wrapped env carries to its next step."""
        self.env.cut_graph()
