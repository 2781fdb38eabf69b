"""The batched environment a curriculum stage trains on.

A stage names its environment by gymnasium id (``htamp/QuadHover-v0``,
``htamp/QuadTrack-v0``); training runs the same MDP as an rsl-rl
:class:`~htamp.envs.vec_env.MotionVecEnv` of ``motion.num_envs`` robots on
``motion.backend``, in the scenario's workspace, through :class:`TrainingEnv`: the
training-only reward penalties and the domain randomisation of ``motion.randomize``,
redrawn every episode.
"""

from __future__ import annotations

import dataclasses

import torch
from rsl_rl.env import VecEnv
from tensordict import TensorDict

from htamp.config.motion import MotionConfig, RandomizationConfig, ShapingConfig, SimBackend
from htamp.config.motion_env import MotionEnvConfig, MotionTask
from htamp.config.robot import RobotConfig
from htamp.config.sim import SimConfig
from htamp.contracts import VecEnvWrapper
from htamp.envs.vec_env import MotionVecEnv
from htamp.motion.airframe_draws import AirframeDraws
from htamp.motion.concat_env import ConcatEnv

#: Gymnasium ids of the motion environments and the task each trains.
ENV_TASKS = {"htamp/QuadHover-v0": MotionTask.HOVER, "htamp/QuadTrack-v0": MotionTask.TRACK}


def stage_env_config(base: MotionEnvConfig, env_id: str) -> MotionEnvConfig:
    """``base`` with the task of gymnasium id ``env_id``.

    Raises:
        ValueError: for an id that is not a motion environment.
    """
    if env_id not in ENV_TASKS:
        raise ValueError(
            f"curriculum stage env {env_id!r} is not a motion environment "
            f"(known: {', '.join(ENV_TASKS)})"
        )
    return dataclasses.replace(base, task=ENV_TASKS[env_id])


def shaping_penalty(cfg: ShapingConfig, obs: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
    """(N,) penalty of :class:`~htamp.config.motion.ShapingConfig` for raw error states
    (N, 12) reached by actions (N, 4)."""
    angle, vel, rate = obs[:, 3:6], obs[:, 6:9], obs[:, 9:12]
    return (
        cfg.angle_weight * (angle * angle).sum(-1)
        + cfg.rate_weight * (rate * rate).sum(-1).clamp(max=cfg.rate_cap**2)
        + cfg.velocity_weight * (vel * vel).sum(-1).clamp(max=cfg.velocity_cap**2)
        + cfg.action_weight * (action * action).sum(-1)
    )


def randomisation_problem(randomize: RandomizationConfig, backend: str) -> str | None:
    """Why ``randomize`` cannot be drawn on ``backend`` (only the torch backend draws),
    or None."""
    for name in randomize.drawn():
        if backend != "torch":
            neutral = ",".join(f"{v:g}" for v in randomize.NEUTRAL[name])
            return (
                f"motion.randomize.{name}: drawing it needs motion.backend=torch; "
                f"with the {backend} backend set motion.randomize.{name}=[{neutral}]"
            )
    return None


class TrainingEnv(VecEnvWrapper):
    """A MotionVecEnv as training sees it: the :class:`~htamp.config.motion.ShapingConfig`
    penalties subtracted from the reward (not on crash steps), and, on the torch backend,
    every robot flying the payload (and its offset), aerodynamic factor, airframe factors,
    motor lag, latency and noise factor drawn in ``randomize``'s ranges, redrawn whenever its
    episode ends (after its reset)."""

    def __init__(
        self,
        env: MotionVecEnv,
        shaping: ShapingConfig,
        randomize: RandomizationConfig,
        seed: int = 0,
    ) -> None:
        """Wrap ``env`` and draw every robot's first payload and aerodynamic factor."""
        problem = randomisation_problem(randomize, env.backend)
        if problem:
            raise ValueError(problem)
        super().__init__(env)
        self.shaping = shaping
        """The training-only penalties."""
        self._gen = torch.Generator(env.device).manual_seed(seed + 7919)
        self._draws = AirframeDraws(env.quads, env.task, randomize, self._gen)
        self._draws.draw(torch.arange(self.num_envs, device=env.device))

    def get_observations(self) -> TensorDict:
        """As the wrapped env."""
        return self.env.get_observations()

    def reset(self, options=None) -> TensorDict:
        """Reset every robot and redraw every payload."""
        obs = self.env.reset(options)
        self._draws.draw(torch.arange(self.num_envs, device=self.env.device))
        return obs

    def step(self, actions: torch.Tensor):
        """Step; shape the reward; robots whose episode ended get a new payload."""
        obs, reward, done, extras = self.env.step(actions)
        penalty = shaping_penalty(
            self.shaping, extras["final_observation"], actions.to(reward.dtype)
        )
        reward = torch.where(extras["terminated"], reward, reward - penalty)
        ids = done.nonzero().squeeze(-1)
        if len(ids):
            self._draws.draw(ids)
        return obs, reward, done, extras

    def state_dict(self) -> dict:
        """The wrapped env's state (every robot's draws included) and the draw generator,
        for checkpoints."""
        return {"env": self.env.state_dict(), "generator": self._gen.get_state()}

    def load_state_dict(self, state: dict) -> None:
        """Restore :meth:`state_dict`."""
        self.env.load_state_dict(state["env"])
        self._gen.set_state(state["generator"])

    def close(self) -> None:
        """Close the wrapped env."""
        self.env.close()


def make_training_env(
    motion: MotionConfig,
    env_cfg: MotionEnvConfig,
    robot: RobotConfig,
    sim: SimConfig,
    seed: int = 0,
    *,
    shaping: ShapingConfig | None = None,
    rehearse: MotionEnvConfig | None = None,
    rehearsal: float = 0.0,
    speeds: list[float] | None = None,
) -> VecEnv:
    """The VecEnv of one curriculum stage (``env_cfg`` from :func:`stage_env_config`).

    With ``rehearse`` and ``rehearsal`` > 0, that fraction of the ``motion.num_envs``
    robots flies ``rehearse`` (the previous stage's task) instead; with ``speeds`` the
    others are split evenly over those target speeds; the parts run as one
    :class:`~htamp.motion.concat_env.ConcatEnv`.
    """
    shaping = shaping or motion.shaping
    backend = SimBackend(motion.backend).value
    n_old = round(motion.num_envs * rehearsal) if rehearse is not None else 0
    n_new = motion.num_envs - n_old
    variants = (
        [
            dataclasses.replace(env_cfg, track=dataclasses.replace(env_cfg.track, speed=float(v)))
            for v in speeds
        ]
        if speeds
        else [env_cfg]
    )
    counts = [n_new // len(variants) + (k < n_new % len(variants)) for k in range(len(variants))]
    parts = [(cfg, n) for cfg, n in zip(variants, counts, strict=True) if n > 0]
    parts += [(rehearse, n_old)] if rehearse is not None and n_old > 0 else []
    envs = [
        TrainingEnv(
            MotionVecEnv(
                n,
                cfg,
                robot,
                sim,
                backend=backend,
                device=motion.device,
                seed=seed + 101 * k,
                compile_physics=motion.compile_physics,
            ),
            shaping,
            motion.randomize,
            seed + k,
        )
        for k, (cfg, n) in enumerate(parts)
    ]
    return envs[0] if len(envs) == 1 else ConcatEnv(envs)
