"""The paper's DQN (section IV-C) over a vectorised discrete-action environment.

CleanRL-style: a Q-network, then one flat loop — act epsilon-greedily in every env,
store, update from replay, refresh the target. It takes a :class:`DQNConfig` and
tensors; tracking happens in the caller through ``on_metrics``.
"""

from __future__ import annotations

import copy
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn
from tqdm.auto import tqdm

from htamp.config.task import DQNConfig, LossKind, QHead
from htamp.contracts import DiscreteVecEnv, MetricsCallback
from htamp.learn.networks import mlp
from htamp.learn.replay import ReplayBuffer


class QNetwork(nn.Module):
    """MLP with ReLU hidden layers and a linear head: one Q-value per action.

    With ``factors`` (the sizes of the parts of a joint action, e.g. each robot's action
    count, whose mixed-radix number is the action index, first part most significant)
    the head has ``sum(factors)`` outputs and a joint action's Q-value is the sum of its
    parts' outputs (:class:`htamp.config.task.QHead` ``factored``).
    """

    columns: torch.Tensor
    """Factored: (num_actions, parts) output column of each part of each joint action."""
    radix: torch.Tensor
    """Factored: (parts,) place value of each part in the joint index."""

    def __init__(
        self,
        obs_dim: int,
        num_actions: int,
        hidden_sizes: list[int],
        factors: list[int] | None = None,
    ) -> None:
        super().__init__()
        self.hidden_sizes = list(hidden_sizes)
        """Widths of the hidden layers."""
        self.factors = list(factors) if factors else None
        """Sizes of the joint action's parts (None: one output per action)."""
        if self.factors is None:
            self.net = mlp(obs_dim, list(hidden_sizes), num_actions)
            return
        if math.prod(self.factors) != num_actions:
            raise ValueError(f"factors {self.factors} do not make {num_actions} actions")
        self.net = mlp(obs_dim, list(hidden_sizes), sum(self.factors))
        parts = np.stack(np.unravel_index(np.arange(num_actions), self.factors), 1)
        offsets = np.cumsum([0, *self.factors[:-1]])
        self.register_buffer("columns", torch.as_tensor(parts + offsets), persistent=False)
        radix = np.cumprod([1, *self.factors[::-1]])[:-1][::-1].copy()  # place value of each part
        self.register_buffer("radix", torch.as_tensor(radix), persistent=False)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        """(B, obs_dim) -> (B, num_actions)."""
        out = self.net(obs)
        if self.factors is None:
            return out
        return out[:, self.columns].sum(2)

    def value_of(self, out: torch.Tensor, actions: torch.Tensor) -> torch.Tensor:
        """(B,) Q-values of ``actions`` ((B,) joint indices) from the network's raw ``out``."""
        if self.factors is None:
            return out.gather(1, actions.unsqueeze(1)).squeeze(1)
        return out.gather(1, self.columns[actions]).sum(1)

    def greedy(self, out: torch.Tensor) -> torch.Tensor:
        """(B,) greedy joint actions (ties to the lowest index) from the network's raw ``out``."""
        if self.factors is None:
            return out.argmax(1)
        picks = torch.stack([p.argmax(1) for p in out.split(self.factors, dim=1)], 1)
        return (picks * self.radix).sum(1)

    def max_value(self, out: torch.Tensor) -> torch.Tensor:
        """(B,) the greedy joint action's Q-value from the network's raw ``out``."""
        if self.factors is None:
            return out.max(1).values
        return torch.stack([p.max(1).values for p in out.split(self.factors, dim=1)], 1).sum(1)


@dataclass
class DQNResult:
    """A trained Q-network and its learning curve."""

    q_network: QNetwork
    """The online network (greedy policy: argmax over its outputs)."""
    episode_steps: np.ndarray = field(repr=False)
    """(E,) env step at which each training episode ended."""
    episode_returns: np.ndarray = field(repr=False)
    """(E,) discounted return (with ``cfg.gamma``, unscaled reward) of each training episode."""
    gradient_steps: int = 0
    """Updates done."""
    wall_s: float = 0.0
    """Training wall time (s)."""


def epsilon_at(cfg: DQNConfig, env_step: int) -> float:
    """Linear decay from ``epsilon_start`` to ``epsilon_end`` over ``epsilon_decay_steps``."""
    frac = min(1.0, env_step / max(1, cfg.epsilon_decay_steps))
    return cfg.epsilon_start + frac * (cfg.epsilon_end - cfg.epsilon_start)


def _td_loss(
    cfg: DQNConfig, q: QNetwork, target: QNetwork, batch: dict[str, torch.Tensor]
) -> torch.Tensor:
    """The TD loss of one replay batch (Double DQN picks a' with the online network)."""
    obs, next_obs = batch["obs"], batch["next_obs"]
    with torch.no_grad():
        next_target = target.net(next_obs)
    if cfg.double_dqn:  # one online pass over obs and next_obs: these nets are overhead-bound
        both = q.net(torch.cat([obs, next_obs]))
        pred_all = both[: len(obs)]
        next_value = target.value_of(next_target, q.greedy(both[len(obs) :].detach()))
    else:
        pred_all, next_value = q.net(obs), target.max_value(next_target)
    y = batch["reward"] + cfg.gamma * (1.0 - batch["done"]) * next_value
    pred = q.value_of(pred_all, batch["action"])
    return (
        F.smooth_l1_loss(pred, y) if LossKind(cfg.loss) is LossKind.huber else F.mse_loss(pred, y)
    )


@torch.no_grad()
def _update_target(q: QNetwork, target: QNetwork, tau: float) -> None:
    for p, tp in zip(q.parameters(), target.parameters(), strict=True):
        tp.lerp_(p, tau)


class _Returns:
    """Discounted, unscaled return of every env's running episode, and of the finished ones."""

    def __init__(self, n: int, gamma: float) -> None:
        self.gamma = gamma
        self.running, self.discount = torch.zeros(n), torch.ones(n)
        self.steps: list[np.ndarray] = []
        self.returns: list[np.ndarray] = []
        self.unreported: list[np.ndarray] = []

    def add(self, reward: torch.Tensor, ended: torch.Tensor, env_step: int) -> None:
        self.running += self.discount * reward
        self.discount *= self.gamma
        if ended.any():
            self.steps.append(np.full(int(ended.sum()), env_step))
            self.returns.append(self.running[ended].numpy().copy())
            self.unreported.append(self.returns[-1])
            self.running[ended], self.discount[ended] = 0.0, 1.0

    def take_mean(self) -> float | None:
        """Mean over the episodes finished since the last call, None if there were none."""
        if not self.unreported:
            return None
        mean = float(np.concatenate(self.unreported).mean())
        self.unreported = []
        return mean


def train_dqn(
    env: DiscreteVecEnv,
    cfg: DQNConfig,
    seed: int = 0,
    on_metrics: MetricsCallback | None = None,
    progress: bool = False,
    guide: Callable[[], torch.Tensor] | None = None,
    check: Callable[[QNetwork], float] | None = None,
    action_factors: list[int] | None = None,
) -> DQNResult:
    """Train a DQN on ``env`` for ``cfg.total_env_steps`` transitions.

    ``guide`` (with ``cfg.guided_exploration`` > 0) returns a planner's (N,) actions in
    the env's current states: that share of the exploratory actions follows it instead
    of a uniform draw, so a large joint-action space is explored along sensible paths.
    ``check`` (with ``cfg.checks`` > 0) scores the greedy network on held-out episodes
    ``cfg.checks`` times over the second half of the run and at its end; the best
    scoring network is returned (checkpoint selection, never on the reported episodes).
    ``action_factors`` are the sizes of a joint action's parts, for ``cfg.head=factored``.

    Reports ``task/dqn/episode_return`` (mean discounted return of the training
    episodes that ended in the last ``cfg.log_interval`` env steps) through
    ``on_metrics(metrics, env_step)``. Torch's thread count is the caller's (the pipeline
    sets the top-level ``torch_threads``; one thread is fastest for networks this small).
    """
    t0 = time.perf_counter()
    torch.manual_seed(seed)
    learner = _DQNLearner(env, cfg, seed, action_factors)
    q, n = learner.q, env.num_envs
    stats = _Returns(n, cfg.gamma)
    obs = env.reset().to(learner.device)
    next_log = cfg.log_interval
    iterations = math.ceil(cfg.total_env_steps / n)
    checks = sorted(
        {iterations - 1 - round(k * iterations / (2 * cfg.checks)) for k in range(cfg.checks)}
        if check is not None and cfg.checks > 0
        else set()
    )
    best: tuple[float, dict] | None = None
    bar = tqdm(
        total=iterations * n, desc="task DQN", unit="step", disable=not progress, dynamic_ncols=True
    )
    for it in range(iterations):
        env_step = (it + 1) * n
        obs = learner.collect(obs, it, guide, stats, env_step)
        if env_step >= cfg.learning_starts and it % cfg.train_frequency == 0:
            learner.learn(it / max(1, iterations - 1))
        if checks and it == checks[0]:
            assert check is not None  # checks are scheduled only with a check
            checks.pop(0)
            score = check(q)
            if best is None or score > best[0]:
                best = (score, copy.deepcopy(q.state_dict()))
        if env_step >= next_log:  # report
            next_log += cfg.log_interval
            mean = stats.take_mean()
            if mean is not None and on_metrics is not None:
                on_metrics({"task/dqn/episode_return": mean}, env_step)
            bar.set_postfix(
                eps=f"{epsilon_at(cfg, env_step):.2f}", ret="-" if mean is None else f"{mean:.1f}"
            )
        bar.update(n)
    bar.close()
    if best is not None:
        q.load_state_dict(best[1])
    empty = np.zeros(0)
    return DQNResult(
        q,
        np.concatenate(stats.steps) if stats.steps else empty.astype(np.int64),
        np.concatenate(stats.returns) if stats.returns else empty,
        learner.updates,
        time.perf_counter() - t0,
    )


class _DQNLearner:
    """The Q-network, its target, optimiser and replay buffer, and the draws of one run."""

    def __init__(
        self, env: DiscreteVecEnv, cfg: DQNConfig, seed: int, action_factors: list[int] | None
    ) -> None:
        if QHead(cfg.head) is QHead.factored and not action_factors:
            raise ValueError("task.dqn.head=factored needs the sizes of the joint action's parts")
        self.env, self.cfg, self.device = env, cfg, torch.device(cfg.device)
        self.gen = torch.Generator().manual_seed(seed)
        factors = action_factors if QHead(cfg.head) is QHead.factored else None
        self.q = QNetwork(env.obs_dim, env.num_actions, list(cfg.hidden_sizes), factors)
        self.q = self.q.to(self.device)
        self.target = copy.deepcopy(self.q)
        self.optim = torch.optim.Adam(self.q.parameters(), lr=cfg.learning_rate, fused=True)
        f32 = torch.float32
        fields = {
            "obs": ((env.obs_dim,), f32),
            "action": ((), torch.int64),
            "reward": ((), f32),
            "next_obs": ((env.obs_dim,), f32),
            "done": ((), f32),
        }
        self.buffer = ReplayBuffer(cfg.buffer_size, fields, self.device)
        self.updates = 0

    def collect(
        self,
        obs: torch.Tensor,
        it: int,
        guide: Callable[[], torch.Tensor] | None,
        stats: _Returns,
        env_step: int,
    ) -> torch.Tensor:
        """Act epsilon-greedily in every env (a share of the exploration after ``guide``),
        store the transitions; the next observations."""
        cfg, env, gen, device, n = self.cfg, self.env, self.gen, self.device, self.env.num_envs
        actions = greedy_actions(self.q, obs)
        explore = (torch.rand(n, generator=gen) < epsilon_at(cfg, it * n)).to(device)
        random = torch.randint(0, env.num_actions, (n,), generator=gen).to(device)
        if guide is not None and cfg.guided_exploration > 0:
            guided = torch.rand(n, generator=gen) < cfg.guided_exploration
            if (guided & explore.cpu()).any():  # the planner only where it is followed
                random = torch.where(guided.to(device), guide().to(device), random)
        actions = torch.where(explore, random, actions)
        out = env.step(actions)
        self.buffer.add(
            obs=obs,
            action=actions,
            reward=out.reward * cfg.reward_scale,
            next_obs=out.final_obs,
            done=out.terminated.float(),
        )
        stats.add(out.reward.cpu(), (out.terminated | out.truncated).cpu(), env_step)
        return out.obs.to(device)

    def learn(self, progress: float) -> None:
        """``cfg.gradient_steps`` TD steps, the learning rate ``progress`` (0-1) of the way
        from its start to its end value; the target follows every ``target_update_period``."""
        cfg, q = self.cfg, self.q
        lr = cfg.learning_rate + progress * (cfg.learning_rate_end - cfg.learning_rate)
        for group in self.optim.param_groups:
            group["lr"] = lr
        for _ in range(cfg.gradient_steps):
            loss = _td_loss(cfg, q, self.target, self.buffer.sample(cfg.batch_size, self.gen))
            self.optim.zero_grad(set_to_none=True)
            loss.backward()
            if cfg.max_grad_norm > 0:
                nn.utils.clip_grad_norm_(q.parameters(), cfg.max_grad_norm)
            self.optim.step()
            self.updates += 1
            if self.updates % cfg.target_update_period == 0:
                _update_target(q, self.target, cfg.tau)


def greedy_actions(q: QNetwork, obs: torch.Tensor) -> torch.Tensor:
    """(B,) argmax joint action of each observation (ties to the lowest index)."""
    with torch.no_grad():
        return q.greedy(q.net(obs))
