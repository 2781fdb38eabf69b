"""PPO through rsl-rl-lib's OnPolicyRunner on the same batched motion environment.

rsl-rl owns the loop (rollout -> returns -> update); htamp adds around it what the
off-policy loop does itself: the fixed input scaling of the error state, per-episode
returns and episode budgets, promotion checks, and logging. rsl-rl's scalars reach the
stage's recorder through its logger plug-in (``cfg["logger"] = {"class_name": ...}``,
resolved by name and built with the remaining keys): :class:`RecorderLogWriter` forwards
every ``add_scalar`` as ``<stage>/ppo/<tag>`` at step = iteration. Each curriculum stage
builds a fresh runner on its environment and loads the previous stage's actor, critic and
optimiser, so weights carry over as with DDPG. The deterministic policy exported is the
Gaussian mean, clipped to [-1, 1], behind the same input scaling.
"""

from __future__ import annotations

import contextlib
import io
import math
import tempfile
import time
from collections.abc import Callable
from typing import Any

import torch
from rsl_rl.env import VecEnv
from rsl_rl.runners import OnPolicyRunner
from rsl_rl.utils.log_writer import LogWriter
from tensordict import TensorDict
from torch import nn

from htamp.config.motion import PPOConfig
from htamp.envs.wrapper import VecEnvWrapper
from htamp.learn.networks import InputScaling
from htamp.learn.off_policy import MetricsCallback, TrainResult
from htamp.learn.policy import MotionPolicy, build_actor


class RecorderLogWriter(LogWriter):
    """An rsl-rl log writer that hands every scalar to a callback (the stage's recorder)."""

    def __init__(
        self,
        log_dir: str | None = None,
        sink: Callable[[str, float, int], None] | None = None,
        prefix: str = "ppo",
    ) -> None:
        """``sink(tag, value, iteration)`` receives ``<prefix>/<tag>``; rsl-rl passes ``log_dir``."""
        self.sink = sink
        """Where scalars go (None: dropped)."""
        self.prefix = prefix
        """Prepended to every tag."""

    def add_scalar(self, tag: str, scalar_value: float, global_step: int) -> None:
        """Forward one scalar (``//`` collapsed: MLflow refuses names that are not clean paths,
        and the env's log keys start with ``/``)."""
        if self.sink is not None:
            name = "/".join(part for part in f"{self.prefix}/{tag}".split("/") if part)
            self.sink(name, float(scalar_value), int(global_step))


class _Stop(Exception):
    """Raised inside rsl-rl's loop to end a stage (promotion check passed or budget spent)."""


class _EpisodeEnv(VecEnvWrapper):
    """The stage env as rsl-rl sees it: scaled observations, and episode bookkeeping."""

    def __init__(
        self,
        env: VecEnv,
        scaling: InputScaling | None,
        on_episode: Callable[[torch.Tensor], None],
        on_step: Callable[[], None],
    ) -> None:
        super().__init__(env)
        self.scaling, self.on_episode, self.on_step = scaling, on_episode, on_step
        self._returns = torch.zeros(env.num_envs)

    def _scaled(self, obs: TensorDict) -> TensorDict:
        if self.scaling is None:
            return obs
        return TensorDict(
            {"policy": self.scaling(obs["policy"])}, batch_size=obs.batch_size, device=obs.device
        )

    def get_observations(self) -> TensorDict:
        return self._scaled(self.env.get_observations())

    def step(self, actions: torch.Tensor):
        obs, reward, done, extras = self.env.step(actions)
        self._returns += reward.float()
        ended = done.bool()
        if ended.any():
            self.on_episode(self._returns[ended])  # boolean indexing copies
            self._returns[ended] = 0.0
        self.on_step()
        return self._scaled(obs), reward, done, extras


class PPOLearner:
    """PPO as a curriculum learner (the same interface as the off-policy one)."""

    algo = "ppo"
    resumes_within_stage = False
    """A resumed curriculum restarts a PPO stage from its start (rsl-rl's runner keeps its
    rollout state to itself)."""

    def __init__(
        self,
        cfg: PPOConfig,
        actor_hidden: list[int],
        critic_hidden: list[int],
        obs_scale: list[float] | None,
        obs_clip: float,
        scalar_sink: Callable[[str, float, int], None] | None = None,
    ) -> None:
        """Settings; the runner is built per stage, on that stage's environment."""
        self.cfg = cfg
        """PPO hyperparameters."""
        self.actor_hidden, self.critic_hidden = list(actor_hidden), list(critic_hidden)
        self.obs_scale, self.obs_clip = obs_scale, obs_clip
        self.scalar_sink = scalar_sink
        """Receives rsl-rl's scalars (``<stage>/ppo/<tag>``, iteration)."""
        self._state: dict[str, Any] | None = None  # rsl-rl's alg.save() after the last stage
        self._mlp: nn.Module | None = None
        self._dims = (12, 4)  # state and action sizes, taken from the first env trained on

    def _train_cfg(self, prefix: str) -> dict[str, Any]:
        c = self.cfg
        sink = self.scalar_sink
        # A plain closure: rsl-rl deep-copies this dict, and a closure survives that intact.
        forward = (lambda tag, value, step: sink(tag, value, step)) if sink is not None else None
        return {
            "num_steps_per_env": c.num_steps_per_env,
            "save_interval": 10**9,
            "obs_groups": {"actor": ["policy"], "critic": ["policy"]},
            "algorithm": {
                "class_name": "PPO",
                "num_learning_epochs": c.num_learning_epochs,
                "num_mini_batches": c.num_mini_batches,
                "clip_param": c.clip_param,
                "gamma": c.gamma,
                "lam": c.lam,
                "entropy_coef": c.entropy_coef,
                "learning_rate": c.learning_rate,
                "max_grad_norm": c.max_grad_norm,
                "desired_kl": c.desired_kl,
                "schedule": "adaptive",
            },
            "actor": {
                "class_name": "MLPModel",
                "hidden_dims": self.actor_hidden,
                "activation": "relu",
                "distribution_cfg": {
                    "class_name": "GaussianDistribution",
                    "init_std": c.init_noise_std,
                },
            },
            "critic": {
                "class_name": "MLPModel",
                "hidden_dims": self.critic_hidden,
                "activation": "relu",
            },
            "logger": {
                "class_name": "htamp.learn.ppo:RecorderLogWriter",
                "sink": forward,
                "prefix": f"{prefix}/ppo",
            },
        }

    def train(
        self,
        env: VecEnv,
        *,
        max_episodes: int,
        metric_prefix: str = "motion",
        on_metrics: MetricsCallback | None = None,
        should_stop: Callable[[int], bool] | None = None,
        check_every: int = 100,
        progress: bool = False,
        seed: int = 0,
    ) -> TrainResult:
        """Run rsl-rl's PPO on ``env`` until ``max_episodes`` episodes or ``should_stop``."""
        torch.manual_seed(seed)
        self._dims = (env.get_observations()["policy"].shape[-1], env.num_actions)
        result = TrainResult()
        state = {"steps": 0}
        key = f"{metric_prefix}/train/episode_return"

        def on_episode(returns: torch.Tensor) -> None:
            first = len(result.episode_returns)
            result.episode_returns.extend(returns.tolist())
            if on_metrics is not None:
                for i, ret in enumerate(returns.tolist()):
                    on_metrics({key: ret}, first + i)

        def on_step() -> None:
            state["steps"] += 1
            result.env_steps += env.num_envs
            if (
                should_stop is not None
                and state["steps"] % check_every == 0
                and should_stop(len(result.episode_returns))
            ):
                result.stopped_by = "threshold"
                raise _Stop
            if len(result.episode_returns) >= max_episodes:
                raise _Stop

        scaling = (
            InputScaling(self.obs_scale, self.obs_clip) if self.obs_scale is not None else None
        )
        wrapped = _EpisodeEnv(env, scaling, on_episode, on_step)
        log_dir = tempfile.mkdtemp(prefix="htamp-ppo-")
        console = io.StringIO()  # rsl-rl prints a block per iteration; keep the console to tqdm
        with contextlib.redirect_stdout(console):
            runner = OnPolicyRunner(
                wrapped, self._train_cfg(metric_prefix), log_dir=log_dir, device="cpu"
            )
            if self._state is not None:
                runner.alg.load(self._state, None, strict=True)
            self._mlp = runner.alg.get_policy().mlp
            per_iteration = env.num_envs * self.cfg.num_steps_per_env / env.max_episode_length
            iterations = max(1, math.ceil(max_episodes / max(per_iteration, 1e-9)) * 4)
            start = time.perf_counter()
            with contextlib.suppress(_Stop):
                runner.learn(iterations, init_at_random_ep_len=True)
        result.wall_s = time.perf_counter() - start
        result.updates = runner.current_learning_iteration
        self._state = runner.alg.save()
        return result

    def policy(self, meta: dict | None = None) -> MotionPolicy:
        """The deterministic policy (the Gaussian mean, clipped) behind the input scaling."""
        actor = build_actor(*self._dims, self.actor_hidden, self.obs_scale, self.obs_clip, "clip")
        if self._mlp is not None:
            ours = [m for m in actor if isinstance(m, nn.Linear)]
            theirs = [m for m in self._mlp if isinstance(m, nn.Linear)]
            for a, b in zip(ours, theirs, strict=True):
                a.load_state_dict(b.state_dict())
        return MotionPolicy.from_actor(actor, "ppo", meta)

    def state_dict(self) -> dict:
        """rsl-rl's saved state (actor, critic, optimiser) after the last stage."""
        return dict(self._state or {})

    def load_state_dict(self, state: dict) -> None:
        """Resume from :meth:`state_dict`."""
        self._state = dict(state)
