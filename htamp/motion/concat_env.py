"""Several batched environments stepped as one rsl-rl VecEnv (robots concatenated).

Used for rehearsal in the curriculum: while a stage trains on its own task, a fraction
of the robots keeps flying the previous stage's task, so that tracking does not erase
hovering (one policy flies both in a mission).
"""

from __future__ import annotations

import torch
from rsl_rl.env import VecEnv
from tensordict import TensorDict


class ConcatEnv(VecEnv):
    """Robots of ``envs`` in order: rows [0, n_0) are the first env's, and so on.

    Extras concatenated: ``time_outs``, ``final_observation``, ``terminated`` (what the
    learners read); other extras are dropped.
    """

    def __init__(self, envs: list[VecEnv]) -> None:
        """Join ``envs`` (same observation and action sizes, same device)."""
        if not envs:
            raise ValueError("ConcatEnv needs at least one environment")
        if len({e.num_actions for e in envs}) != 1:
            raise ValueError("ConcatEnv: the environments must have the same action size")
        self.envs = list(envs)
        """The parts."""
        self.sizes = [e.num_envs for e in envs]
        """Robots per part."""
        self.num_envs = sum(self.sizes)
        self.num_actions = envs[0].num_actions
        self.max_episode_length = max(e.max_episode_length for e in envs)
        self.device = envs[0].device
        self.cfg = [getattr(e, "cfg", None) for e in envs]

    @property
    def episode_length_buf(self) -> torch.Tensor:
        """(N,) control steps since each robot's reset."""
        return torch.cat([e.episode_length_buf for e in self.envs])

    @episode_length_buf.setter
    def episode_length_buf(self, value: torch.Tensor) -> None:
        for env, part in zip(self.envs, value.split(self.sizes), strict=True):
            env.episode_length_buf = part.clamp(max=env.max_episode_length - 1)

    def get_observations(self) -> TensorDict:
        """Every part's observations, concatenated."""
        obs = torch.cat([e.get_observations()["policy"] for e in self.envs])
        return TensorDict({"policy": obs}, batch_size=[self.num_envs], device=self.device)

    def reset(self, options=None) -> TensorDict:
        """Reset every part."""
        for env in self.envs:
            env.reset(options)
        return self.get_observations()

    def step(self, actions: torch.Tensor):
        """Step every part with its rows of ``actions``."""
        outs = [env.step(a) for env, a in zip(self.envs, actions.split(self.sizes), strict=True)]
        obs = torch.cat([o[0]["policy"] for o in outs])
        reward = torch.cat([o[1] for o in outs])
        done = torch.cat([o[2] for o in outs])
        extras = {
            key: torch.cat([o[3][key] for o in outs])
            for key in ("time_outs", "final_observation", "terminated")
        }
        return (
            TensorDict({"policy": obs}, batch_size=[self.num_envs], device=self.device),
            reward,
            done,
            extras,
        )

    def set_differentiable(self, on: bool = True) -> None:
        """Let gradients through every part's steps, or stop them."""
        for env in self.envs:
            env.set_differentiable(on)

    def cut_graph(self) -> None:
        """End the autograd history every part carries to its next step."""
        for env in self.envs:
            env.cut_graph()

    def state_dict(self) -> dict:
        """Every part's state, for checkpoints."""
        return {"parts": [env.state_dict() for env in self.envs]}

    def load_state_dict(self, state: dict) -> None:
        """Restore :meth:`state_dict` (the same parts)."""
        if len(state["parts"]) != len(self.envs):
            raise ValueError(
                f"env state of {len(state['parts'])} parts, this env has {len(self.envs)}"
            )
        for env, part in zip(self.envs, state["parts"], strict=True):
            env.load_state_dict(part)

    def close(self) -> None:
        """Close every part."""
        for env in self.envs:
            if hasattr(env, "close"):
                env.close()
