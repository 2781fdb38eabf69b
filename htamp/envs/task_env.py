"""The task MMDP as environments: a gymnasium env and a vectorised stepper for training.

Both sample from the enumerated :class:`~htamp.plan.transition_table.TransitionTable`
(so they follow the exact model by construction) and share :class:`TaskObservation`.

Observation (float32, all entries in [0, 1]): per robot a one-hot of its table and a
one-hot of what it holds (nothing, then each colour); per table and colour the object
count divided by the number of objects of that colour; then, when flags are observed,
per robot the paper's (isCollision, isPicked, isDropped, isFinished) of the last step.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, Protocol

import gymnasium as gym
import numpy as np
import torch

from htamp.config.scenario import Scenario, parse_scenario
from htamp.config.task import TaskConfig, UncertaintyConfig
from htamp.contracts import VecStep
from htamp.plan.mmdp import FLAG_NAMES, StateBatch, TaskMMDP, unpack_flags
from htamp.plan.transition_table import TransitionTable, build_table
from htamp.stats.rates import wilson_interval


def state_features(mmdp: TaskMMDP, batch: StateBatch) -> np.ndarray:
    """(B, F) float32 features of B states: robot table and hold one-hots, object shares."""
    rows = len(batch.loc)
    eye_loc, eye_hold = np.eye(mmdp.n_tables), np.eye(mmdp.n_colors + 1)
    parts = [
        eye_loc[batch.loc].reshape(rows, -1),
        eye_hold[batch.hold + 1].reshape(rows, -1),
        (batch.counts / np.maximum(mmdp.totals, 1)).reshape(rows, -1),
    ]
    return np.concatenate(parts, axis=1).astype(np.float32)


def observation_dim(mmdp: TaskMMDP, observe_flags: bool = True) -> int:
    """Length of the observation of :func:`observe`."""
    features = state_features(mmdp, mmdp.batch([mmdp.initial_state])).shape[1]
    return features + (4 * mmdp.n_robots if observe_flags else 0)


def observe(
    mmdp: TaskMMDP, features: np.ndarray, flags: np.ndarray, observe_flags: bool = True
) -> np.ndarray:
    """State features with the packed flags of the last step appended (when observed)."""
    if not observe_flags:
        return features
    bits = unpack_flags(flags, mmdp.n_robots).reshape(len(features), -1)
    return np.concatenate([features, bits.astype(np.float32)], axis=1)


class TaskObservation:
    """Maps (state index, packed flags) to the network's float observation."""

    def __init__(self, table: TransitionTable, observe_flags: bool = True) -> None:
        self._mmdp = table.mmdp
        self._state_features = state_features(table.mmdp, table.states())
        self.observe_flags = observe_flags
        """Whether the packed flags are part of the observation."""
        self.dim = observation_dim(table.mmdp, observe_flags)
        """Observation length."""

    def __call__(self, state: np.ndarray, flags: np.ndarray) -> np.ndarray:
        """(B, dim) observations of (B,) state indices with (B,) packed flags."""
        return observe(self._mmdp, self._state_features[state], flags, self.observe_flags)


def make_table(
    scenario: Scenario | Mapping[str, Any],
    task: TaskConfig | None = None,
    uncertainty: UncertaintyConfig | None = None,
) -> TransitionTable:
    """Build the MMDP of a scenario (parsed if given as a mapping) and enumerate it."""
    if not isinstance(scenario, Scenario):
        scenario = parse_scenario(scenario)
    task = task or TaskConfig()
    probs = (uncertainty or UncertaintyConfig()).effective()
    return build_table(TaskMMDP(scenario, probs, task.rewards), task.max_states)


class TaskVecEnv:
    """``num_envs`` task episodes stepped at once, with automatic reset.

    Steps return a :class:`~htamp.learn.dqn.VecStep` of torch tensors; ``final_obs`` is
    the true next observation (before any reset), ``obs`` the one to act on next.
    """

    def __init__(
        self,
        table: TransitionTable,
        num_envs: int,
        horizon: int,
        seed: int = 0,
        observe_flags: bool = True,
        device: str = "cpu",
    ) -> None:
        self.table = table
        """The enumerated model."""
        self.encoder = TaskObservation(table, observe_flags)
        """Observation features."""
        self.num_envs = num_envs
        """Parallel episodes."""
        self.horizon = horizon
        """Steps after which an episode is truncated."""
        self.obs_dim = self.encoder.dim
        """Observation length."""
        self.num_actions = table.n_actions
        """Joint actions."""
        self.device = torch.device(device)
        """Device of returned tensors."""
        self.rng = np.random.default_rng(seed)
        """Source of all randomness."""
        self.state = np.full(num_envs, table.initial)
        """(N,) current state index."""
        self.flags = np.zeros(num_envs, dtype=np.int64)
        """(N,) packed flags of the last step."""
        self.steps = np.zeros(num_envs, dtype=np.int64)
        """(N,) steps taken in the current episode."""
        self.final_state, self.final_flags = self.state.copy(), self.flags.copy()
        """State indices and packed flags the last step reached, before any reset."""

    def _obs(self) -> torch.Tensor:
        return torch.from_numpy(self.encoder(self.state, self.flags)).to(self.device)

    @property
    def mmdp(self) -> TaskMMDP:
        """The model's rules."""
        return self.table.mmdp

    def states(self) -> StateBatch:
        """The (N) current states."""
        return self.table.states(self.state)

    def final_states(self) -> StateBatch:
        """The (N) states the last step reached, before any reset."""
        return self.table.states(self.final_state)

    def reset(self) -> torch.Tensor:
        """Start every episode afresh; returns (N, obs_dim)."""
        self.state = np.full(self.num_envs, self.table.initial)  # the final arrays stay
        self.flags = np.zeros(self.num_envs, dtype=np.int64)
        self.steps[:] = 0
        return self._obs()

    def step(self, actions: torch.Tensor | np.ndarray) -> VecStep:
        """Apply (N,) joint actions."""
        actions = (
            actions.cpu().numpy() if isinstance(actions, torch.Tensor) else np.asarray(actions)
        )
        rec = self.table.sample(self.state, actions, self.rng.random(self.num_envs))
        self.state = self.final_state = self.table.next_state[rec]
        self.flags = self.final_flags = self.table.flags[rec]
        self.steps += 1
        terminated = self.table.done[rec]
        truncated = ~terminated & (self.steps >= self.horizon)
        final_obs = self._obs()
        ended = terminated | truncated
        if ended.any():  # new arrays: the final ones stay as the step left them
            self.state = np.where(ended, self.table.initial, self.state)
            self.flags = np.where(ended, 0, self.flags)
            self.steps[ended] = 0
        reward = torch.from_numpy(self.table.reward[rec]).to(self.device, torch.float32)
        return VecStep(
            self._obs() if ended.any() else final_obs,
            reward,
            torch.from_numpy(terminated).to(self.device),
            torch.from_numpy(truncated).to(self.device),
            final_obs,
        )


@dataclass
class SimulationStats:
    """Monte Carlo results of a policy over truncated episodes, with 95 % intervals."""

    success_rate: float
    """Fraction of episodes that put every object home within the horizon."""
    mean_return: float
    """Mean discounted return."""
    mean_steps: float
    """Mean episode length (horizon for the unfinished ones)."""
    episodes: int
    """Episodes simulated."""
    success_ci95: tuple[float, float] = (0.0, 1.0)
    """Wilson interval of the success rate."""
    return_ci95: tuple[float, float] = (-math.inf, math.inf)
    """Normal interval of the mean return."""
    steps_ci95: tuple[float, float] = (0.0, math.inf)
    """Normal interval of the mean episode length."""


def _mean_interval(values: np.ndarray) -> tuple[float, float]:
    half = 1.96 * float(values.std(ddof=1)) / math.sqrt(len(values)) if len(values) > 1 else 0.0
    return float(values.mean()) - half, float(values.mean()) + half


class SteppedTaskEnv(Protocol):
    """What :func:`simulate` and :func:`~htamp.task.rollout.rollout` step: an
    auto-resetting batch of task episodes (:class:`TaskVecEnv` or a sampled one)."""

    num_envs: int
    horizon: int
    obs_dim: int
    num_actions: int
    final_flags: np.ndarray

    @property
    def mmdp(self) -> TaskMMDP: ...

    def reset(self) -> torch.Tensor: ...

    def step(self, actions: torch.Tensor | np.ndarray) -> VecStep: ...

    def states(self) -> StateBatch: ...

    def final_states(self) -> StateBatch: ...


def simulate(
    env: SteppedTaskEnv, act: Callable[[torch.Tensor], torch.Tensor], gamma: float
) -> SimulationStats:
    """One episode of ``act`` (observations -> joint actions) in each of ``env``'s
    ``num_envs`` slots, all in parallel, truncated at the env's horizon."""
    episodes = env.num_envs
    obs = env.reset()
    ret, steps = np.zeros(episodes), np.zeros(episodes, dtype=np.int64)
    success, live = np.zeros(episodes, dtype=bool), np.ones(episodes, dtype=bool)
    for t in range(env.horizon):
        out = env.step(act(obs))
        ret[live] += gamma**t * out.reward.numpy()[live]
        steps[live] += 1
        success |= live & out.terminated.numpy()
        live &= ~(out.terminated | out.truncated).numpy()
        obs = out.obs
        if not live.any():
            break
    return SimulationStats(
        float(success.mean()),
        float(ret.mean()),
        float(steps.mean()),
        episodes,
        wilson_interval(int(success.sum()), episodes),
        _mean_interval(ret),
        _mean_interval(steps.astype(np.float64)),
    )


class TaskEnv(gym.Env):
    """One task episode as a gymnasium env (id ``htamp/Task-v0``)."""

    metadata = {"render_modes": ["ansi"]}

    def __init__(
        self,
        scenario: Scenario | Mapping[str, Any] | None = None,
        task: TaskConfig | None = None,
        uncertainty: UncertaintyConfig | None = None,
        table: TransitionTable | None = None,
        render_mode: str | None = None,
    ) -> None:
        if table is None:
            if scenario is None:
                raise ValueError("TaskEnv needs a scenario (or a prebuilt transition table)")
            table = make_table(scenario, task, uncertainty)
        task = task or TaskConfig()
        self.table = table
        """The enumerated model."""
        self.mmdp: TaskMMDP = table.mmdp
        """The model's rules and names."""
        self.encoder = TaskObservation(table, task.observe_flags)
        """Observation features."""
        self.horizon = task.horizon
        """Truncation step."""
        self.render_mode = render_mode
        self.observation_space = gym.spaces.Box(0.0, 1.0, (self.encoder.dim,), np.float32)
        self.action_space = gym.spaces.Discrete(table.n_actions)
        self._state, self._flags, self._steps = table.initial, 0, 0

    def _obs(self) -> np.ndarray:
        return self.encoder(np.array([self._state]), np.array([self._flags]))[0]

    def _info(self) -> dict[str, Any]:
        bits = unpack_flags(self._flags, self.mmdp.n_robots)
        flags = {
            f"{r.name}.{name}": bool(bits[i, f])
            for i, r in enumerate(self.mmdp.scenario.robots)
            for f, name in enumerate(FLAG_NAMES)
        }
        return {
            "state": self.mmdp.state(self.table.states(np.array([self._state]))),
            "flags": flags,
        }

    def reset(
        self, *, seed: int | None = None, options: dict | None = None
    ) -> tuple[np.ndarray, dict]:
        """Back to the scenario's start state with all flags clear."""
        super().reset(seed=seed)
        self._state, self._flags, self._steps = self.table.initial, 0, 0
        return self._obs(), self._info()

    def step(self, action: int) -> tuple[np.ndarray, float, bool, bool, dict]:
        """One joint action, sampled from the exact model."""
        if self.table.terminal[self._state]:
            raise RuntimeError("the episode has terminated; call reset() first")
        rec = int(
            self.table.sample(
                np.array([self._state]), np.array([int(action)]), self.np_random.random(1)
            )[0]
        )
        self._state, self._flags = int(self.table.next_state[rec]), int(self.table.flags[rec])
        self._steps += 1
        terminated = bool(self.table.done[rec])
        truncated = not terminated and self._steps >= self.horizon
        return self._obs(), float(self.table.reward[rec]), terminated, truncated, self._info()

    def render(self) -> str | None:
        """ANSI text: where each robot is, what it holds, what stands on each table."""
        if self.render_mode != "ansi":
            return None
        from htamp.plan.describe import describe_state

        return describe_state(self.mmdp, self._info()["state"])
