"""A tiny batched environment with the rsl-rl VecEnv contract, for learner tests.

N point masses on a line, pushed by an acceleration in [-1, 1]; the observation is
(target - x, -v); reward 1 / (1 + |error| / 0.1) per step; leaving |x| <= 2 ends the
episode with -10; episodes time out after ``horizon`` steps.
"""

from __future__ import annotations

import torch
from rsl_rl.env import VecEnv
from tensordict import TensorDict


class PointMassVecEnv(VecEnv):
    """N independent 1-D point masses."""

    def __init__(
        self, num_envs: int = 64, horizon: int = 50, dt: float = 0.1, seed: int = 0
    ) -> None:
        self.num_envs = num_envs
        self.num_actions = 1
        self.max_episode_length = horizon
        self.episode_length_buf = torch.zeros(num_envs, dtype=torch.long)
        self.device = "cpu"
        self.cfg = {}
        self.dt = dt
        self.gen = torch.Generator().manual_seed(seed)
        self.x = torch.zeros(num_envs)
        self.v = torch.zeros(num_envs)
        self._reset(torch.ones(num_envs, dtype=torch.bool))

    def _reset(self, ids: torch.Tensor) -> None:
        k = int(ids.sum())
        self.x[ids] = torch.rand(k, generator=self.gen) * 2 - 1
        self.v[ids] = 0.0
        self.episode_length_buf[ids] = 0

    def _obs(self) -> torch.Tensor:
        return torch.stack([-self.x, -self.v], dim=-1)

    def get_observations(self) -> TensorDict:
        return TensorDict({"policy": self._obs()}, batch_size=[self.num_envs])

    def step(self, actions: torch.Tensor):
        a = actions.reshape(self.num_envs).clamp(-1, 1)
        self.v += a * self.dt
        self.x += self.v * self.dt
        self.episode_length_buf += 1
        error = self.x.abs()
        crashed = error > 2.0
        reward = torch.where(crashed, torch.tensor(-10.0), 1.0 / (1.0 + error / 0.1))
        time_out = (self.episode_length_buf >= self.max_episode_length) & ~crashed
        done = crashed | time_out
        final = self._obs()
        self._reset(done)
        extras = {"time_outs": time_out.float(), "final_observation": final}
        return self.get_observations(), reward, done, extras


def greedy_return(env: PointMassVecEnv, act) -> float:
    """Mean return of one episode per env under the deterministic policy ``act``."""
    env._reset(torch.ones(env.num_envs, dtype=torch.bool))
    obs = env.get_observations()["policy"]
    total = torch.zeros(env.num_envs)
    alive = torch.ones(env.num_envs, dtype=torch.bool)
    for _ in range(env.max_episode_length):
        obs, reward, done, _ = env.step(act(obs))
        total += reward * alive
        alive &= ~done
        obs = obs["policy"]
    return float(total.mean())
