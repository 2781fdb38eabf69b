"""The task MMDP sampled step by step, for models too large to enumerate.

:class:`SampledTaskVecEnv` keeps ``num_envs`` task states as arrays and steps them with
:meth:`TaskMMDP.resolve`, drawing each pair's collision bit and each robot's success bit
from their probabilities (:meth:`TaskMMDP.at_risk`, :meth:`TaskMMDP.success_probability`).
The enumerated table (:mod:`htamp.plan.transition_table`) merges exactly these draws into
its outcome distribution, so both environments follow one model: same observations, same
next-state distribution, same rewards and flags (``tests/envs/test_task_sampled.py``).
Memory and time per step are independent of the number of reachable states.
"""

from __future__ import annotations

import numpy as np
import torch

from htamp.contracts import VecStep
from htamp.envs.task_env import observation_dim, observe, state_features
from htamp.plan.mmdp import StateBatch, TaskMMDP, pack_flags


class SampledTaskVecEnv:
    """``num_envs`` task episodes of ``mmdp`` stepped at once by sampling, with automatic
    reset; the interface of :class:`~htamp.envs.task_env.TaskVecEnv`."""

    def __init__(
        self,
        mmdp: TaskMMDP,
        num_envs: int,
        horizon: int,
        seed: int = 0,
        observe_flags: bool = True,
        device: str = "cpu",
    ) -> None:
        self.mmdp = mmdp
        """The model's rules."""
        self.num_envs = num_envs
        """Parallel episodes."""
        self.horizon = horizon
        """Steps after which an episode is truncated."""
        self.observe_flags = observe_flags
        """Whether the packed flags of the last step are observed."""
        self.obs_dim = observation_dim(mmdp, observe_flags)
        """Observation length."""
        self.num_actions = mmdp.n_joint_actions
        """Joint actions."""
        self.device = torch.device(device)
        """Device of returned tensors."""
        self.rng = np.random.default_rng(seed)
        """Source of all randomness."""
        self._start = mmdp.batch([mmdp.initial_state])
        self.state = StateBatch(*(np.repeat(a, num_envs, axis=0) for a in self._start))
        """(N) current states."""
        self.flags = np.zeros(num_envs, dtype=np.int64)
        """(N,) packed flags of the last step."""
        self.steps = np.zeros(num_envs, dtype=np.int64)
        """(N,) steps taken in the current episode."""
        self.final_state, self.final_flags = self.state, self.flags
        """States and packed flags the last step reached, before any reset."""

    def states(self) -> StateBatch:
        """The (N) current states."""
        return self.state

    def final_states(self) -> StateBatch:
        """The (N) states the last step reached, before any reset."""
        return self.final_state

    def _obs(self, state: StateBatch, flags: np.ndarray) -> torch.Tensor:
        obs = observe(self.mmdp, state_features(self.mmdp, state), flags, self.observe_flags)
        return torch.from_numpy(obs).to(self.device)

    def reset(self) -> torch.Tensor:
        """Start every episode afresh; returns (N, obs_dim)."""
        self.state = StateBatch(*(np.repeat(a, self.num_envs, axis=0) for a in self._start))
        self.flags = np.zeros(self.num_envs, dtype=np.int64)
        self.steps[:] = 0
        return self._obs(self.state, self.flags)

    def step(self, actions: torch.Tensor | np.ndarray) -> VecStep:
        """Apply (N,) joint actions."""
        actions = (
            actions.cpu().numpy() if isinstance(actions, torch.Tensor) else np.asarray(actions)
        )
        m = self.mmdp
        robot_actions = m.joint_actions[actions]
        collide = self.rng.random((self.num_envs, len(m.pairs))) < m.probs.p_collision
        success = self.rng.random(robot_actions.shape) < m.success_probability(
            self.state, robot_actions
        )
        res = m.resolve(self.state, robot_actions, collide, success)
        self.flags = pack_flags(res.flags)
        self.steps += 1
        terminated = res.terminal
        truncated = ~terminated & (self.steps >= self.horizon)
        final_obs = self._obs(res.states, self.flags)
        ended = terminated | truncated
        self.state = self.final_state = res.states
        self.final_flags = self.flags
        if ended.any():  # new arrays: the final ones stay as the step left them
            self.state = StateBatch(
                *(
                    np.where(ended.reshape(-1, *[1] * (now.ndim - 1)), start, now)
                    for now, start in zip(res.states, self._start, strict=True)
                )
            )
            self.flags = np.where(ended, 0, self.flags)
            self.steps[ended] = 0
        return VecStep(
            self._obs(self.state, self.flags) if ended.any() else final_obs,
            torch.from_numpy(res.reward).to(self.device, torch.float32),
            torch.from_numpy(terminated).to(self.device),
            torch.from_numpy(truncated).to(self.device),
            final_obs,
        )
