"""Analytic policy gradients through the differentiable simulator (``motion.algo=apg``).

Short-horizon actor-critic (SHAC, Xu et al. 2022, "Accelerated Policy Learning with
Parallel Differentiable Simulation"): all robots fly ``horizon`` control steps of the
batched torch simulator with autograd on (:meth:`MotionVecEnv.set_differentiable`); the
actor's loss is minus the discounted reward of the window plus, where the window or an
episode ends by time, a learned value of the state reached (a crash ends the return).
Its gradient flows through the dynamics, the observations and the reward terms; it is
clipped, Adam takes one step, and the history is cut before the next window. A value
network regresses TD(lambda) targets of the window's (detached) rewards, bootstrapped
from a slow target copy that also gives the actor its tail value.

The policy is deterministic (a tanh actor, as DDPG's); exploration comes from the
starts and targets the environment draws, optionally from Gaussian action noise.
"""

from __future__ import annotations

import copy
import dataclasses
import time
from typing import Any

import torch
from torch import nn

from htamp.config.learners import APGConfig
from htamp.learn.callback import TrainingCallback
from htamp.learn.networks import (
    InputScaling,
    gradient_step,
    init_last_layer,
    scaled_mlp,
    set_learning_rates,
)
from htamp.learn.off_policy import TrainResult, episode_bar, record_episodes
from htamp.learn.policy import MotionPolicy


class APGLearner:
    """The actor, its value and their optimisers, trained stage after stage."""

    resumes_within_stage = True
    """:meth:`train` takes ``resume`` and calls ``callback.on_checkpoint`` (a stage
    continues where it stopped)."""
    algo = "apg"
    """Algorithm name, for policy files."""

    def __init__(
        self,
        cfg: APGConfig,
        obs_dim: int,
        actor_hidden: list[int],
        critic_hidden: list[int],
        obs_scale: list[float],
        obs_clip: float,
        final_layer_init: float = 3e-3,
        device: str | torch.device = "cpu",
    ) -> None:
        """Networks behind one fixed input scaling on ``device`` (initialised on the CPU,
        so a seed gives the same weights anywhere); the actor's last layer starts near
        zero (hover speed), as DDPG's."""
        self.cfg = cfg
        """Hyperparameters."""
        scaling = InputScaling(obs_scale, obs_clip)
        self.actor = scaled_mlp(scaling, obs_dim, actor_hidden, 4, nn.Tanh())
        """The policy: error state -> actions in [-1, 1]."""
        init_last_layer(self.actor, final_layer_init)
        self.value = scaled_mlp(scaling, obs_dim, critic_hidden, 1)
        """V(s): the discounted return from s."""
        self.actor.to(device)
        self.value.to(device)
        self.value_target = copy.deepcopy(self.value).requires_grad_(False)
        self.actor_opt = torch.optim.Adam(self.actor.parameters(), lr=cfg.actor_lr)
        self.value_opt = torch.optim.Adam(self.value.parameters(), lr=cfg.critic_lr)
        self.updates = 0
        """Actor steps so far (one per window)."""

    def train(
        self,
        env: Any,
        *,
        max_episodes: int,
        metric_prefix: str = "motion",
        callback: TrainingCallback | None = None,
        check_every: int = 100,
        progress: bool = False,
        seed: int = 0,
        resume: dict | None = None,
        lr_scale: float = 1.0,
    ) -> TrainResult:
        """Train on ``env`` (a torch-backend motion VecEnv) until ``max_episodes`` episodes
        have finished or ``callback.should_stop(episodes)``, asked once a window ends in
        which the batched env's step count passed a multiple of ``check_every``, is true.
        ``lr_scale`` times the config's learning rates, set for every call (a stage never
        inherits its predecessor's). The other arguments are those of
        :func:`htamp.learn.off_policy.train_off_policy`."""
        cfg = self.cfg
        set_learning_rates(
            [(self.actor_opt, cfg.actor_lr), (self.value_opt, cfg.critic_lr)], lr_scale
        )
        callback = callback or TrainingCallback()
        loop = _Loop(self, env, seed, resume)
        bar = episode_bar(loop.result, max_episodes, metric_prefix, progress)
        env.set_differentiable(True)
        try:
            while len(loop.result.episode_returns) < max_episodes:
                before = loop.steps
                record_episodes(loop.result, loop.window(), metric_prefix, callback, bar)
                crossed = loop.steps // check_every > before // check_every
                if crossed and callback.should_stop(len(loop.result.episode_returns)):
                    loop.result.stopped_by = "threshold"
                    break
                callback.on_checkpoint(loop.state)
        finally:
            env.set_differentiable(False)
            bar.close()
        loop.result.wall_s = time.perf_counter() - loop.start
        return loop.result

    def actor_step(self, loss: torch.Tensor) -> bool:
        """One clipped Adam step of the actor on ``loss``; returns whether it was taken (a
        gradient that is not finite is dropped)."""
        stepped = gradient_step(
            self.actor_opt, loss, self.actor.parameters(), self.cfg.max_grad_norm, True
        )
        self.updates += stepped
        return stepped

    def value_steps(self, obs: torch.Tensor, target: torch.Tensor, gen: torch.Generator) -> None:
        """Regress V on the window's states ``obs`` (M, D) and their targets (M,)."""
        cfg = self.cfg
        for _ in range(cfg.critic_iterations):
            order = torch.randperm(len(obs), generator=gen).to(obs.device)
            for batch in order.split(cfg.critic_batch):
                loss = (self.value(obs[batch]).squeeze(-1) - target[batch]).pow(2).mean()
                gradient_step(self.value_opt, loss, self.value.parameters(), finite_only=True)
        with torch.no_grad():
            targets: list[torch.Tensor] = [*self.value_target.parameters()]
            online: list[torch.Tensor] = [*self.value.parameters()]
            torch._foreach_lerp_(targets, online, cfg.target_tau)

    def policy(self, meta: dict | None = None) -> MotionPolicy:
        """A frozen copy of the current actor."""
        return MotionPolicy.from_actor(self.actor, self.algo, meta)

    def state_dict(self) -> dict:
        """Weights and optimiser states, for checkpoints and the next stage."""
        return {
            "actor": self.actor.state_dict(),
            "value": self.value.state_dict(),
            "value_target": self.value_target.state_dict(),
            "actor_opt": self.actor_opt.state_dict(),
            "value_opt": self.value_opt.state_dict(),
            "updates": self.updates,
            "algo": self.algo,
        }

    def load_state_dict(self, state: dict) -> None:
        """Restore :meth:`state_dict`."""
        self.actor.load_state_dict(state["actor"])
        self.value.load_state_dict(state["value"])
        self.value_target.load_state_dict(state["value_target"])
        self.actor_opt.load_state_dict(state["actor_opt"])
        self.value_opt.load_state_dict(state["value_opt"])
        self.updates = int(state["updates"])


class _Loop:
    """The state of one stage's training: counters, generator, running returns, env."""

    def __init__(self, learner: APGLearner, env, seed: int, resume: dict | None) -> None:
        self.learner, self.env = learner, env
        self.gen = torch.Generator().manual_seed(seed)
        self.result = TrainResult()
        self.steps = 0
        self.device = env.device
        self.running = torch.zeros(env.num_envs, device=self.device)
        if resume is not None:
            saved = resume["result"]
            self.result = TrainResult(
                **{**saved, "episode_returns": list(saved["episode_returns"])}
            )
            self.steps = int(resume["steps"])
            self.gen.set_state(resume["generator"])
            self.running = resume["running"].to(self.device)
            env.load_state_dict(resume["env"])
        self.start = time.perf_counter() - self.result.wall_s

    def state(self) -> dict:
        """What a resume needs (taken between windows, when no graph is open)."""
        done = dataclasses.replace(self.result, wall_s=time.perf_counter() - self.start)
        return {
            "result": dataclasses.asdict(done),
            "steps": self.steps,
            "generator": self.gen.get_state(),
            "running": self.running.clone(),
            "env": self.env.state_dict(),
        }

    def window(self) -> list[float]:
        """Fly one window, step the actor and the value; the returns of the episodes that
        finished in it."""
        learner, env, cfg = self.learner, self.env, self.learner.cfg
        n, gamma, device = env.num_envs, cfg.gamma, self.device
        obs = env.get_observations()["policy"]
        discount = torch.ones(n, device=device)  # gamma^k since the window or the episode began
        returns = torch.zeros(n, device=device)  # discounted reward so far of each open part
        loss = torch.zeros((), device=device)
        states, rewards, ends, finals = [], [], [], []
        finished: list[float] = []
        for t in range(cfg.horizon):
            action = learner.actor(obs)
            if cfg.noise_sigma > 0:
                noise = torch.randn(action.shape, generator=self.gen).to(device) * cfg.noise_sigma
                action = (action + noise).clamp(-1.0, 1.0)
            next_td, reward, done, extras = env.step(action)
            next_obs = next_td["policy"]
            done = done.bool()
            time_out = extras["time_outs"].bool()
            final = extras["final_observation"]
            returns = returns + discount * reward
            # The value where the return goes on: the state reached by a time-out (a crash
            # ends it), and every open return at the window's end; differentiable in both.
            tail = torch.zeros(n, device=device)
            if time_out.any():  # V of the timed-out rows alone (a few a step)
                tail = tail.masked_scatter(
                    time_out, learner.value_target(final[time_out]).squeeze(-1)
                )
            ended = done
            if t == cfg.horizon - 1:
                ended = torch.ones_like(done)
                tail = torch.where(done, tail, learner.value_target(next_obs).squeeze(-1))
            loss = loss - torch.where(ended, returns + discount * gamma * tail, 0.0).sum()
            states.append(obs.detach())
            rewards.append(reward.detach())
            ends.append((done & ~time_out, time_out))
            finals.append(final.detach())
            discount = torch.where(done, torch.ones_like(discount), discount * gamma)
            returns = torch.where(done, torch.zeros_like(returns), returns)
            self.running += reward.detach()
            if done.any():
                finished += self.running[done].tolist()
                self.running[done] = 0.0
            obs = next_obs
        if learner.actor_step(loss / (n * cfg.horizon)):
            self.result.updates += 1
        else:  # reported with the stage's end (htamp.motion.curriculum)
            self.result.dropped_updates += 1
        env.cut_graph()
        self.steps += cfg.horizon
        self.result.env_steps += n * cfg.horizon
        states.append(env.get_observations()["policy"])  # the state after the last step
        target = self._targets(torch.stack(states), rewards, ends, torch.stack(finals))
        learner.value_steps(torch.cat(states[:-1]), target, self.gen)
        return finished

    def _targets(
        self, states: torch.Tensor, rewards: list, ends: list, finals: torch.Tensor
    ) -> torch.Tensor:
        """TD(lambda) targets of the window's states (flattened in step order), from the
        (H + 1, N, D) states (the last: after the window) and (H, N, D) final states."""
        cfg, value = self.learner.cfg, self.learner.value_target
        with torch.no_grad():
            v_next = value(states[1:]).squeeze(-1)  # (H, N): V of each step's next state
            # V of the states time-outs reached (few: one step in an episode's length)
            timed_out = torch.stack([time_out for _, time_out in ends])
            v_final = torch.zeros_like(v_next)
            v_final[timed_out] = value(finals[timed_out]).squeeze(-1)
            lam_return = v_next[-1]
            out = []
            for t in reversed(range(len(rewards))):
                terminated, time_out = ends[t]
                blend = (1.0 - cfg.lam) * v_next[t] + cfg.lam * lam_return
                g = rewards[t] + cfg.gamma * blend
                g = torch.where(time_out, rewards[t] + cfg.gamma * v_final[t], g)
                g = torch.where(terminated, rewards[t], g)
                out.append(g)
                lam_return = g
            return torch.cat(out[::-1])
