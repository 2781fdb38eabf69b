"""Gymnasium motion environments: one quadrotor in PyBullet, hover or track a target.

``QuadHover`` (``htamp/QuadHover-v0``) and ``QuadTrack`` (``htamp/QuadTrack-v0``): the
observation is the 12-D error state of paper eq. (5) and the action the R = 4 normalised
rotor speeds in [-1, 1]; reward and termination are written out in
:mod:`htamp.envs.motion_terms`. The world is collision-free (no floor: dropping below
z = 0 leaves the workspace), as in the paper's motion training.

``reset(seed=..., options={"position": [x, y, z], "target": [x, y, z]})`` places the robot
(level, at rest) and the target exactly; for QuadTrack the target then moves on the
configured circle through that point (``options["phase"]`` picks where on it, rad).
``info`` holds ``position``, ``target``, ``rpm``, ``collision`` (always False here),
``distance``, ``flipped`` and ``out_of_bounds``.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import gymnasium as gym
import numpy as np

from htamp.config.motion_env import MotionEnvConfig, MotionTask
from htamp.config.robot import RobotConfig
from htamp.config.sim import RenderConfig, SimConfig
from htamp.envs.array_kit import ArrayKit
from htamp.envs.motion_task import MotionTaskRunner
from htamp.envs.motion_terms import StepOutcome
from htamp.sim.bullet import connect_direct, disconnect, place_body
from htamp.sim.params import QuadParams
from htamp.sim.pybullet_quad import PyBulletQuads
from htamp.sim.render import marker, render_rgb


class QuadMotionEnv(gym.Env):
    """One quadrotor in a PyBullet DIRECT world; the task comes from ``cfg.task``."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 48}

    def __init__(
        self,
        cfg: MotionEnvConfig | None = None,
        robot: RobotConfig | None = None,
        sim: SimConfig | None = None,
        render_mode: str | None = None,
        render: RenderConfig | None = None,
    ) -> None:
        """Build the world.

        Args:
            cfg: the motion MDP (default :class:`MotionEnvConfig`).
            robot: the quadrotor (default cf2x).
            sim: time steps and gravity (default 240 / 48 Hz).
            render_mode: None or ``"rgb_array"``.
            render: the camera for ``render()``; its ``target`` is replaced by the
                robot's position (the camera follows the robot).
        """
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.cfg = cfg or MotionEnvConfig()
        self.robot = robot or RobotConfig()
        self.sim = sim or SimConfig()
        self.render_mode = render_mode
        self.render_cfg = render or RenderConfig()
        self.params = QuadParams.from_config(self.robot, self.sim)
        self.metadata = {**self.metadata, "render_fps": self.sim.control_hz}
        self._client = connect_direct(self.sim)
        self._quads = PyBulletQuads(
            self.params, self.robot, self._client, 1, visual=render_mode is not None
        )
        self._task = MotionTaskRunner(self.cfg, self._quads, ArrayKit(np.random.default_rng()))
        self._ids = np.zeros(1, dtype=np.int64)
        self._marker = (
            marker(self._client, self.render_cfg.marker_radius, self.render_cfg.marker_color)
            if render_mode
            else None
        )
        dim = self.cfg.observation.dim
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (dim,), np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (self.params.num_rotors,), np.float32)

    @property
    def max_episode_steps(self) -> int:
        """Episode length in control steps (the env truncates there itself)."""
        return self._task.max_steps

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict]:
        """Start an episode; see the module docstring for ``options``."""
        super().reset(seed=seed)
        self._task.kit.rng = self.np_random
        self._task.reset(self._ids, options)
        return self._task.observe()[0].astype(np.float32), self._info(None)

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        """Hold the rotor command for one control step (5 physics steps by default)."""
        obs, out, truncated = self._task.step_one(np.asarray(action).ravel().tolist())
        return (
            np.array(obs, dtype=np.float32),
            float(out.reward),
            bool(out.terminated),
            truncated,
            self._info(out),
        )

    def _info(self, out: StepOutcome | None) -> dict[str, Any]:
        """The step's info; ``out``: the outcome in floats (None after a reset)."""
        info = {
            "position": np.array(self._quads.state_rows()[0][0]),
            "target": self._task.target_pos[0].copy(),
            "rpm": self._quads.rpm[0].copy(),
            "collision": False,
        }
        if out is not None:
            info["distance"] = float(out.distance)
            info["flipped"] = bool(out.flipped)
            info["out_of_bounds"] = bool(out.out_of_bounds)
        return info

    def render(self) -> np.ndarray | None:
        """An RGB frame when ``render_mode == "rgb_array"``, else None."""
        if self.render_mode is None or self._marker is None:
            return None
        place_body(self._client, self._marker, self._task.target_pos[0].tolist())
        cfg = dataclasses.replace(self.render_cfg, target=self._quads.state().pos[0].tolist())
        return render_rgb(self._client, cfg)

    def close(self) -> None:
        """Disconnect the PyBullet client."""
        disconnect(self._client)


def _with_task(cfg: MotionEnvConfig | None, task: MotionTask) -> MotionEnvConfig:
    return dataclasses.replace(cfg or MotionEnvConfig(), task=task)


class QuadHover(QuadMotionEnv):
    """Stage ``hover``: reach and hold a random fixed target (``cfg.hover``)."""

    def __init__(self, cfg: MotionEnvConfig | None = None, **kwargs: Any) -> None:
        """As :class:`QuadMotionEnv`, with ``cfg.task`` forced to HOVER."""
        super().__init__(_with_task(cfg, MotionTask.HOVER), **kwargs)


class QuadTrack(QuadMotionEnv):
    """Stage ``track``: follow a target on a circle at ``cfg.track.speed`` (4 m/s)."""

    def __init__(self, cfg: MotionEnvConfig | None = None, **kwargs: Any) -> None:
        """As :class:`QuadMotionEnv`, with ``cfg.task`` forced to TRACK."""
        super().__init__(_with_task(cfg, MotionTask.TRACK), **kwargs)
