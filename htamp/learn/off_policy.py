"""The off-policy loop of DDPG / TD3 over an rsl-rl VecEnv: act -> step -> store -> update.

Throughput comes from many robots per environment step and a few updates per step
(one small update costs ~2 ms in eager torch on a laptop CPU, one step of 256 robots
~1 ms), not from many tiny environment steps. Robots whose episode hit its time limit
bootstrap from the final observation (``extras["final_observation"]``); only true
terminations stop the return.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field

import torch
from tqdm import tqdm

from htamp.config.off_policy import NoiseKind, OffPolicyConfig, WarmupKind
from htamp.learn.actor_critic import ActorCritic
from htamp.learn.callback import TrainingCallback
from htamp.learn.noise import GaussianNoise, OUNoise
from htamp.learn.nstep import NStepAccumulator
from htamp.learn.policy import MotionPolicy
from htamp.learn.replay import ReplayBuffer


@dataclass
class TrainResult:
    """What one training run (a curriculum stage) did."""

    episode_returns: list[float] = field(default_factory=list)
    """Return of every finished episode, in order of completion."""
    env_steps: int = 0
    """Robot control steps simulated (transitions collected)."""
    updates: int = 0
    """Gradient steps."""
    dropped_updates: int = 0
    """APG: actor steps dropped because their gradient was not finite (a robot's physics
    diverged inside the window)."""
    wall_s: float = 0.0
    """Wall-clock seconds."""
    stopped_by: str = "budget"
    """``budget`` or ``threshold`` (the callback's ``should_stop`` said so)."""


def episode_bar(result: TrainResult, total: int, prefix: str, progress: bool) -> tqdm:
    """The progress bar of a training loop, counting finished episodes towards ``total``."""
    return tqdm(
        initial=len(result.episode_returns),
        total=total,
        desc=f"{prefix} episodes",
        unit="ep",
        disable=not progress,
        dynamic_ncols=True,
    )


def record_episodes(
    result: TrainResult,
    returns: list[float],
    prefix: str,
    callback: TrainingCallback,
    bar: tqdm | None = None,
) -> None:
    """Append finished episodes' ``returns`` to ``result``, report each to ``callback``
    as ``<prefix>/train/episode_return`` (step = episode index), and advance ``bar``."""
    first = len(result.episode_returns)
    result.episode_returns.extend(returns)
    for i, ret in enumerate(returns):
        callback.on_metrics({f"{prefix}/train/episode_return": ret}, first + i)
    if bar is not None and returns:
        bar.update(len(returns))
        bar.set_postfix(ret=f"{sum(returns) / len(returns):.1f}", refresh=False)


def make_noise(cfg: OffPolicyConfig, num_envs: int, action_dim: int, generator: torch.Generator):
    """The exploration noise ``cfg.noise`` names."""
    if NoiseKind(cfg.noise) is NoiseKind.ou:
        return OUNoise(num_envs, action_dim, cfg.noise_sigma, cfg.ou_theta, generator)
    return GaussianNoise(num_envs, action_dim, cfg.noise_sigma, generator)


def make_buffer(
    cfg: OffPolicyConfig, obs_dim: int, action_dim: int, device: str | torch.device = "cpu"
) -> ReplayBuffer:
    """A replay buffer on ``device`` for transitions of this config (with ``discount``
    when n > 1)."""
    f32 = torch.float32
    fields = {
        "obs": ((obs_dim,), f32),
        "action": ((action_dim,), f32),
        "reward": ((), f32),
        "next_obs": ((obs_dim,), f32),
        "terminal": ((), f32),
    }
    if cfg.n_step > 1:
        fields["discount"] = ((), f32)
    return ReplayBuffer(cfg.buffer_size, fields, device)


def train_off_policy(
    env,
    agent: ActorCritic,
    cfg: OffPolicyConfig,
    *,
    max_episodes: int,
    metric_prefix: str = "motion",
    callback: TrainingCallback | None = None,
    check_every: int = 100,
    progress: bool = False,
    seed: int = 0,
    buffer: ReplayBuffer | None = None,
    resume: dict | None = None,
) -> TrainResult:
    """Train ``agent`` on ``env`` until ``max_episodes`` episodes have finished (over all
    robots) or ``callback.should_stop(episodes)``, asked every ``check_every`` steps of
    the batched env, is true. (Counting steps, not episodes, keeps the checks evenly
    spaced in time: early on, robots crash within a second and episodes pour in.)

    Reports ``<metric_prefix>/train/episode_return`` for every finished episode (step =
    episode index) to ``callback.on_metrics``. ``buffer`` may carry experience over from
    an earlier call (it must match ``cfg.n_step``).

    ``callback.on_checkpoint`` is called after every batched step with a function that
    returns the loop's state (episodes, counters, generator, replay buffer, the open
    n-step windows, exploration noise, running returns and, for an env with
    ``state_dict``/``load_state_dict``, the env's own state, observations included).
    ``resume`` is such a state: the loop continues from it, and with the env's state
    restored it takes exactly the steps and updates the uninterrupted loop would have
    taken (an env without one starts new episodes instead).
    """
    callback = callback or TrainingCallback()
    loop = _OffPolicyLoop(env, agent, cfg, seed, buffer, resume)
    result = loop.result
    bar = episode_bar(result, max_episodes, metric_prefix, progress)
    while len(result.episode_returns) < max_episodes:
        finished = loop.step()
        if finished:
            record_episodes(result, finished, metric_prefix, callback, bar)
        if loop.steps % check_every == 0 and callback.should_stop(len(result.episode_returns)):
            result.stopped_by = "threshold"
            break
        callback.on_checkpoint(loop.state)
    bar.close()
    result.wall_s = time.perf_counter() - loop.start
    return result


class _OffPolicyLoop:
    """What one :func:`train_off_policy` call carries from step to step, and its state."""

    def __init__(
        self,
        env,
        agent: ActorCritic,
        cfg: OffPolicyConfig,
        seed: int,
        buffer: ReplayBuffer | None,
        resume: dict | None,
    ) -> None:
        """A fresh loop on ``env``'s current observations, or the one ``resume`` saved."""
        self.env, self.agent, self.cfg = env, agent, cfg
        self.gen = torch.Generator().manual_seed(seed)
        self.obs = env.get_observations()["policy"].clone()
        n, obs_dim, action_dim = self.obs.shape[0], self.obs.shape[1], env.num_actions
        device = self.obs.device  # the env's, which the agent shares; draws: the CPU generator
        self.n, self.action_dim, self.device = n, action_dim, device
        self.buffer = (
            buffer if buffer is not None else make_buffer(cfg, obs_dim, action_dim, device)
        )
        self.nstep = NStepAccumulator(cfg.n_step, cfg.gamma, n, obs_dim, action_dim, device)
        self.keep_discount = "discount" in self.buffer.storage  # n-step targets
        self.noise = make_noise(cfg, n, action_dim, self.gen)
        self.running = torch.zeros(n, device=device)
        self.result = TrainResult()
        self.steps = 0
        if resume is not None:
            saved = resume["result"]
            self.result = TrainResult(
                **{**saved, "episode_returns": list(saved["episode_returns"])}
            )
            self.steps = int(resume["steps"])
            self.gen.set_state(resume["generator"])
            self.buffer.load_state_dict(resume["buffer"])
            self.nstep.load_state_dict(resume["nstep"])
            self.noise.load_state_dict(resume["noise"])
            self.running = resume["running"].to(device)
            if resume.get("env") is not None and hasattr(env, "load_state_dict"):
                env.load_state_dict(resume["env"])
                self.obs = env.get_observations()["policy"].clone()
        self.start = time.perf_counter() - self.result.wall_s

    def state(self) -> dict:
        """Everything a resume continues from (see :func:`train_off_policy`)."""
        done = dataclasses.replace(self.result, wall_s=time.perf_counter() - self.start)
        env = self.env
        return {
            "result": dataclasses.asdict(done),
            "steps": self.steps,
            "generator": self.gen.get_state(),
            "buffer": self.buffer.state_dict(),
            "nstep": self.nstep.state_dict(),
            "noise": self.noise.state_dict(),
            "running": self.running.clone(),
            "env": env.state_dict() if hasattr(env, "state_dict") else None,
        }

    def step(self) -> list[float]:
        """One batched step of exploration, its transitions stored, then the updates; the
        returns of the episodes that ended."""
        cfg, n, device, result, buffer = self.cfg, self.n, self.device, self.result, self.buffer
        if len(buffer) < cfg.learning_starts and WarmupKind(cfg.warmup) is WarmupKind.uniform:
            action = (torch.rand((n, self.action_dim), generator=self.gen) * 2 - 1).to(device)
        else:
            action = (self.agent.act(self.obs) + self.noise.sample().to(device)).clamp(-1.0, 1.0)
        next_obs, reward, done, extras = self.env.step(action)
        reward, done = reward.float().clone(), done.bool().clone()
        time_out = extras.get("time_outs", torch.zeros(n, device=device)).bool()
        final = extras.get("final_observation", next_obs["policy"])
        ready = self.nstep.push(self.obs, action, reward, final, done & ~time_out, done)
        if ready:
            if not self.keep_discount:
                ready.pop("discount")
            buffer.add(**ready)
        result.env_steps += n
        self.running += reward
        finished: list[float] = []
        if done.any():
            finished = self.running[done].tolist()
            self.running[done] = 0.0
            self.noise.reset(done.cpu())
        self.obs = next_obs["policy"].clone()
        self.steps += 1
        if len(buffer) >= cfg.learning_starts:
            for _ in range(cfg.updates_per_step):
                self.agent.update(buffer.sample(cfg.batch_size, self.gen))
                result.updates += 1
        return finished


class OffPolicyLearner:
    """DDPG / TD3 as a curriculum learner: one agent trained stage after stage (each stage
    starts from the weights the previous one left; each gets a fresh replay buffer)."""

    resumes_within_stage = True
    """:meth:`train` takes ``resume`` and calls ``callback.on_checkpoint`` (a stage
    continues where it stopped)."""

    def __init__(self, agent: ActorCritic) -> None:
        """Wrap ``agent``."""
        self.agent = agent
        """The learner (its ``cfg`` holds the hyperparameters)."""
        self.algo = agent.algo.value
        """``ddpg`` or ``td3``."""

    def train(
        self, env, noise_sigma: float | None = None, lr_scale: float = 1.0, **kwargs
    ) -> TrainResult:
        """:func:`train_off_policy` on ``env`` (keyword arguments as there), with the
        exploration noise ``noise_sigma`` instead of the config's when given, and the
        learning rates ``lr_scale`` times the config's (set for every call, so a stage
        never inherits its predecessor's)."""
        cfg = self.agent.cfg
        if noise_sigma is not None:
            cfg = dataclasses.replace(cfg, noise_sigma=noise_sigma)
        self.agent.set_lr_scale(lr_scale)
        return train_off_policy(env, self.agent, cfg, **kwargs)

    def policy(self, meta: dict | None = None) -> MotionPolicy:
        """A frozen copy of the current actor (its slow average when the config keeps one)."""
        return MotionPolicy.from_actor(self.agent.policy_actor, self.algo, meta)

    def state_dict(self) -> dict:
        """Everything needed to resume (weights and optimiser states)."""
        return self.agent.state_dict()

    def load_state_dict(self, state: dict) -> None:
        """Resume from :meth:`state_dict`."""
        self.agent.load_state_dict(state)
