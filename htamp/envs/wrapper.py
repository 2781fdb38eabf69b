"""A base for rsl-rl VecEnv wrappers: the contract's attributes delegated to the wrapped env."""

from __future__ import annotations

import torch
from rsl_rl.env import VecEnv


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
