"""PPO and SAC through rsl-rl-lib's runners (OnPolicyRunner, OffPolicyRunner) on the
same batched motion environment.

rsl-rl owns the loop (rollout -> returns -> update); htamp adds around it what its own
off-policy loop does itself: the fixed input scaling of the error state, per-episode
returns and episode budgets, promotion checks, and logging. rsl-rl's scalars reach the
stage's recorder through its logger plug-in (``cfg["logger"] = {"class_name": ...}``,
resolved by name and built with the remaining keys): :class:`RecorderLogWriter` forwards
every ``add_scalar`` as ``<stage>/<algo>/<tag>`` at step = iteration. Each curriculum stage
builds a fresh runner on its environment and loads the previous stage's actor, critic and
optimiser, so weights carry over as with DDPG. The deterministic policy exported is the
Gaussian mean behind the same input scaling: clipped to [-1, 1] for PPO, squashed by
tanh for SAC (its squashed Gaussian's mean action).
"""

from __future__ import annotations

import contextlib
import io
import math
import sys
import tempfile
import time
from collections.abc import Callable
from typing import Any

import torch
from rsl_rl.env import VecEnv
from rsl_rl.runners import OffPolicyRunner, OnPolicyRunner
from rsl_rl.utils.log_writer import LogWriter
from tensordict import TensorDict
from torch import nn

from htamp.config.learners import PPOConfig, SACConfig
from htamp.contracts import VecEnvWrapper
from htamp.learn.callback import TrainingCallback
from htamp.learn.networks import InputScaling
from htamp.learn.off_policy import TrainResult, record_episodes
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
        self._returns = torch.zeros(env.num_envs, device=env.device)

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
        final = TensorDict(
            {"policy": extras["final_observation"]}, batch_size=obs.batch_size, device=obs.device
        )
        extras = {**extras, "final_obs": self._scaled(final)}  # what rsl-rl's SAC bootstraps from
        self._returns += reward.float()
        ended = done.bool()
        if ended.any():
            self.on_episode(self._returns[ended])  # boolean indexing copies
            self._returns[ended] = 0.0
        self.on_step()
        return self._scaled(obs), reward, done, extras


class RunnerLearner:
    """An rsl-rl algorithm as a curriculum learner (the interface of the off-policy one);
    subclasses give the algorithm's config and how its actor becomes a policy file."""

    algo = ""
    """Algorithm name, for policy files."""
    resumes_within_stage = False
    """A resumed curriculum restarts an rsl-rl stage from its start (rsl-rl's runner keeps
    its rollout state to itself)."""
    runner_class: type = OnPolicyRunner
    """The rsl-rl runner that owns the loop."""
    output = "clip"
    """How the exported actor bounds its mean action (see :func:`build_actor`)."""

    def __init__(
        self,
        cfg: Any,
        actor_hidden: list[int],
        critic_hidden: list[int],
        obs_scale: list[float] | None,
        obs_clip: float,
    ) -> None:
        """Settings; the runner is built per stage, on that stage's environment."""
        self.cfg = cfg
        """The algorithm's hyperparameters."""
        self.actor_hidden, self.critic_hidden = list(actor_hidden), list(critic_hidden)
        self.obs_scale, self.obs_clip = obs_scale, obs_clip
        self._state: dict[str, Any] | None = None  # rsl-rl's alg.save() after the last stage
        self._mlp: nn.Sequential | None = None
        # state and action sizes, until the first env trained on gives them
        self._dims = (len(obs_scale) if obs_scale is not None else 12, 4)

    def _algorithm_cfg(self) -> dict[str, Any]:
        """rsl-rl's ``algorithm``, ``actor`` and ``critic`` entries."""
        raise NotImplementedError

    def _updates(self, runner: Any) -> int:
        """Gradient steps (or, for PPO, learning iterations) the runner has made."""
        return int(runner.current_learning_iteration or 0)

    def _train_cfg(self, prefix: str, callback: TrainingCallback) -> dict[str, Any]:
        """rsl-rl's train config; its scalars (``<stage>/<algo>/<tag>``, iteration) go to
        ``callback.on_metrics``."""

        # A plain closure: rsl-rl deep-copies this dict, and a closure survives that intact.
        def forward(tag: str, value: float, step: int) -> None:
            callback.on_metrics({tag: value}, step)

        return {
            "num_steps_per_env": self.cfg.num_steps_per_env,
            "save_interval": 10**9,
            "obs_groups": {"actor": ["policy"], "critic": ["policy"]},
            **self._algorithm_cfg(),
            "logger": {
                "class_name": "htamp.learn.rsl_runner:RecorderLogWriter",
                "sink": forward,
                "prefix": f"{prefix}/{self.algo}",
            },
        }

    def train(
        self,
        env: VecEnv,
        *,
        max_episodes: int,
        metric_prefix: str = "motion",
        callback: TrainingCallback | None = None,
        check_every: int = 100,
        progress: bool = False,
        seed: int = 0,
    ) -> TrainResult:
        """Run the rsl-rl algorithm on ``env`` until ``max_episodes`` episodes or
        ``callback.should_stop``."""
        callback = callback or TrainingCallback()
        torch.manual_seed(seed)
        self._dims = (env.get_observations()["policy"].shape[-1], env.num_actions)
        result = TrainResult()
        state = {"steps": 0}

        def on_episode(returns: torch.Tensor) -> None:
            record_episodes(result, returns.tolist(), metric_prefix, callback)

        caller_stdout = sys.stdout  # rsl-rl's prints are kept from it; the check's are not

        def on_step() -> None:
            state["steps"] += 1
            result.env_steps += env.num_envs
            if state["steps"] % check_every == 0:
                with contextlib.redirect_stdout(caller_stdout):
                    stop = callback.should_stop(len(result.episode_returns))
                if stop:
                    result.stopped_by = "threshold"
                    raise _Stop
            if len(result.episode_returns) >= max_episodes:
                raise _Stop

        scaling = (
            InputScaling(self.obs_scale, self.obs_clip) if self.obs_scale is not None else None
        )
        wrapped = _EpisodeEnv(env, scaling, on_episode, on_step)
        console = io.StringIO()  # rsl-rl prints a block per iteration; keep the console to tqdm
        # rsl-rl writes its git-state files into log_dir; htamp records into MLflow instead.
        with (
            tempfile.TemporaryDirectory(prefix="htamp-ppo-") as log_dir,
            contextlib.redirect_stdout(console),
        ):
            runner = self.runner_class(
                wrapped,
                self._train_cfg(metric_prefix, callback),
                log_dir=log_dir,
                device=str(env.device),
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
        result.updates = self._updates(runner)
        self._state = runner.alg.save()
        return result

    def policy(self, meta: dict | None = None) -> MotionPolicy:
        """The deterministic policy (the mean action) behind the input scaling."""
        actor = build_actor(
            *self._dims, self.actor_hidden, self.obs_scale, self.obs_clip, self.output
        )
        if self._mlp is not None:
            ours = [m for m in actor if isinstance(m, nn.Linear)]
            theirs = [m for m in self._mlp if isinstance(m, nn.Linear)]
            for a, b in zip(ours, theirs, strict=True):
                rows = a.out_features  # a squashed Gaussian's head: the mean's rows come first
                a.load_state_dict({"weight": b.weight[:rows], "bias": b.bias[:rows]})
        return MotionPolicy.from_actor(actor, self.algo, meta)

    def state_dict(self) -> dict:
        """rsl-rl's saved state (actor, critic, optimiser) after the last stage."""
        return dict(self._state or {})

    def load_state_dict(self, state: dict) -> None:
        """Resume from :meth:`state_dict`."""
        self._state = dict(state)


class PPOLearner(RunnerLearner):
    """PPO through rsl-rl's OnPolicyRunner (``motion.algo=ppo``)."""

    algo = "ppo"

    def __init__(self, cfg: PPOConfig, *args: Any, **kwargs: Any) -> None:
        """``cfg``, then :class:`RunnerLearner`'s arguments."""
        super().__init__(cfg, *args, **kwargs)

    def _algorithm_cfg(self) -> dict[str, Any]:
        c = self.cfg
        return {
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
        }


class SACLearner(RunnerLearner):
    """SAC through rsl-rl-lib 6's OffPolicyRunner (``motion.algo=sac``): the library's
    algorithm and replay, plain MLPs of the configured widths, a squashed Gaussian actor."""

    algo = "sac"
    runner_class = OffPolicyRunner
    output = "tanh"

    def __init__(self, cfg: SACConfig, *args: Any, **kwargs: Any) -> None:
        """``cfg``, then :class:`RunnerLearner`'s arguments."""
        super().__init__(cfg, *args, **kwargs)

    def _algorithm_cfg(self) -> dict[str, Any]:
        c = self.cfg
        return {
            "algorithm": {
                "class_name": "SAC",
                "num_updates": c.num_updates,
                "batch_size": c.batch_size,
                "num_return_steps": c.n_step,
                "gamma": c.gamma,
                "tau": c.tau,
                "actor_update_interval": c.actor_update_interval,
                "num_warmup_transitions": c.learning_starts,
                "actor_learning_rate": c.actor_lr,
                "critic_learning_rate": c.critic_lr,
                "alpha_learning_rate": c.alpha_lr,
                "init_alpha": c.init_alpha,
                "critic_loss_type": c.critic_loss,
                "reward_normalization": c.reward_normalization,
                "exploration_type": c.exploration,
                "replay_buffer_capacity": c.buffer_size,
            },
            "actor": {
                "class_name": "MLPModel",
                "hidden_dims": self.actor_hidden,
                "activation": "relu",
                "distribution_cfg": {
                    "class_name": "SquashedGaussianDistribution",
                    "init_std": c.init_std,
                },
            },
            "critic": {
                "class_name": "QMLPModel",
                "hidden_dims": self.critic_hidden,
                "activation": "relu",
            },
        }

    def _updates(self, runner: Any) -> int:
        return int(runner.alg.num_critic_updates)
