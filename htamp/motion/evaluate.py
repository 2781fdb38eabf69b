"""Motion evaluation, the contract of docs/architecture.md section 4, in PyBullet by default.

- **Hover**: ``episodes`` robots, each from a random start to a random target in the
  workspace (both drawn uniformly in the box shrunk by ``hover.start_margin`` /
  ``hover.target_margin``, level and at rest), for one ``hover.episode_s`` (5 s) episode.
  Success: never crashed (no flip beyond ``termination.max_tilt_deg``, never outside the
  workspace) and within ``success_radius`` (0.10 m) of the target at every control step
  of the last ``hold_s`` (1 s). Final error: distance to the target at the last step (at
  the crash for a crashed robot), averaged over all episodes. Optionally every robot
  carries a payload held by a suction constraint (:mod:`htamp.sim.payload`).
- **Track**: each robot starts at rest on its target, which then moves on the configured
  circle (4 m/s); RMSE of the position error over ``track_laps`` full laps after a
  ``track_transient_s`` (1 s) transient, and the settling time, after which the error
  stays within ``success_radius`` to the end (the catch-up from rest, which the RMSE
  window sees the tail of). Robots keep flying after a crash (the error grows, nothing
  is hidden). Several robots fly together, each after its own target.

All robots of one evaluation share one world (PyBullet: one DIRECT client, collisions
off), so 100 hover episodes cost one 5 s episode of 100 robots. The ``torch`` backend
runs the same equations (held to PyBullet in ``tests/sim``) for quick in-training checks.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch

from htamp.config.motion import MotionEvalConfig, RandomizationConfig
from htamp.config.motion_env import INPUT_FIELDS, MotionEnvConfig, MotionTask, ObservationConfig
from htamp.config.robot import RobotConfig
from htamp.config.sim import SimConfig
from htamp.envs.array_kit import ArrayKit
from htamp.envs.motion_task import MotionTaskRunner
from htamp.motion.airframe_draws import AirframeDraws
from htamp.sim.bullet import connect_direct, disconnect
from htamp.sim.dynamics import TorchQuads
from htamp.sim.params import QuadParams
from htamp.sim.payload import attach_payloads
from htamp.sim.pybullet_quad import PyBulletQuads

Policy = Callable[[Any], Any]
"""(N, D) observations (:attr:`ObservationConfig.dim`) -> (N, 4) actions, numpy (PyBullet)
or torch (torch backend)."""


@dataclass
class ControllerSpec:
    """A mission controller (:class:`htamp.mission.controllers.Controller`) to evaluate in
    place of a policy: it sees the robots' states and their targets, not the error state."""

    make: Callable[[int], Any]
    """Builds the controller of N robots."""
    name: str = "controller"
    """What the reports call it."""


def _actor(policy: Policy | ControllerSpec, quads: Any, task: MotionTaskRunner) -> Policy:
    """``policy`` itself, or the controller of a spec bound to the robots' states and targets."""
    if not isinstance(policy, ControllerSpec):
        return policy
    controller = policy.make(quads.num_robots)

    def act(obs: Any) -> Any:
        state = quads.state()
        action = controller.act(
            type(state)(*(_numpy(x) for x in state)),
            _numpy(task.target_pos),
            _numpy(task.target_vel),
        )
        if isinstance(obs, torch.Tensor):
            action = torch.as_tensor(action, dtype=obs.dtype)
        return action - task.action_offset()  # the controller commands the rotors whole

    return act


def _observing(env: MotionEnvConfig, policy: Any) -> MotionEnvConfig:
    """``env`` observing what a policy file's actor was trained on (the 12-D state, with
    or without the error integral and the last action); other policies and controllers
    get ``env`` as it is."""
    spec = getattr(policy, "spec", None)
    if not isinstance(spec, dict):
        return env
    seen = ObservationConfig.of_inputs(spec["obs_dim"], spec.get("obs_scale"))
    observation = dataclasses.replace(
        env.observation, **{name: getattr(seen, name) for name in INPUT_FIELDS}
    )
    return dataclasses.replace(env, observation=observation)


@dataclass
class HoverResult:
    """Outcome of a hover evaluation."""

    success_rate: float
    """Fraction of episodes that held within the radius for the last ``hold_s``, uncrashed."""
    final_error_m: float
    """Mean distance to the target at the end of the episode (m)."""
    crash_rate: float
    """Fraction of episodes that flipped or left the workspace."""
    episodes: int
    """Episodes flown."""
    payload_kg: float
    """Mass each robot carried (kg)."""


@dataclass
class TrackResult:
    """Outcome of a tracking evaluation of one or more robots flying together."""

    rmse_m: list[float]
    """Per robot: RMSE of the position error inside the window (m)."""
    crashed: list[bool]
    """Per robot: whether it flipped or left the workspace at some point."""
    positions: np.ndarray
    """(T + 1, N, 3) robot positions from the start (m)."""
    targets: np.ndarray
    """(T + 1, N, 3) target positions (m)."""
    window: tuple[int, int]
    """First and one-past-last index into ``positions`` of the RMSE window."""
    control_dt: float
    """Seconds between two rows of ``positions`` (one control step)."""

    @property
    def errors_m(self) -> np.ndarray:
        """(T + 1, N) distance of each robot from its target at every control step (m)."""
        return np.linalg.norm(self.positions - self.targets, axis=-1)

    def settle_s(self, radius: float) -> list[float]:
        """Per robot: the time from the start after which its error stays within ``radius``
        to the end of the flight (s); the flight's whole length if it never settles (a
        crashed robot never does)."""
        inside = self.errors_m <= radius  # (T + 1, N); NaN (diverged) is outside
        flight = (len(inside) - 1) * self.control_dt
        out = []
        for robot, crashed in enumerate(self.crashed):
            outside = np.flatnonzero(~inside[:, robot])
            settled = (outside[-1] + 1) * self.control_dt if outside.size else 0.0
            out.append(flight if crashed else float(min(settled, flight)))
        return out

    def median_settle_s(self, radius: float) -> float:
        """The median of :meth:`settle_s` over the robots (s)."""
        return float(np.median(self.settle_s(radius)))

    @property
    def mean_rmse_m(self) -> float:
        """RMSE over all robots' windows together."""
        return float(np.sqrt(np.mean(np.square(self.rmse_m))))


@contextmanager
def _world(backend: str, n: int, robot: RobotConfig, sim: SimConfig, seed: int) -> Iterator[tuple]:
    """(quads, kit) of ``n`` robots on ``backend``; a PyBullet client is closed afterwards."""
    params = QuadParams.from_config(robot, sim)
    if backend == "torch":
        dtype = torch.float64 if sim.torch_dtype == "float64" else torch.float32
        yield (
            TorchQuads(params, n, "cpu", dtype),
            ArrayKit(torch.Generator().manual_seed(seed), "cpu", dtype),
        )
        return
    if backend != "pybullet":
        raise ValueError(f"evaluation backend must be 'pybullet' or 'torch', got {backend!r}")
    client = connect_direct(sim)
    try:
        yield PyBulletQuads(params, robot, client, n), ArrayKit(np.random.default_rng(seed))
    finally:
        disconnect(client)


def _numpy(x: Any) -> np.ndarray:
    return x.detach().cpu().numpy() if isinstance(x, torch.Tensor) else np.asarray(x)


def evaluate_hover(
    policy: Policy | ControllerSpec,
    env: MotionEnvConfig,
    robot: RobotConfig,
    sim: SimConfig,
    cfg: MotionEvalConfig,
    *,
    payload_kg: float = 0.0,
    episodes: int | None = None,
    backend: str = "pybullet",
    seed: int | None = None,
) -> HoverResult:
    """Hover success rate and final error (module docstring), ``episodes`` robots at once."""
    (result,) = evaluate_hovers(
        policy, env, robot, sim, cfg, [payload_kg], episodes=episodes, backend=backend, seed=seed
    )
    return result


def evaluate_hovers(
    policy: Policy | ControllerSpec,
    env: MotionEnvConfig,
    robot: RobotConfig,
    sim: SimConfig,
    cfg: MotionEvalConfig,
    payloads: list[float],
    *,
    episodes: int | None = None,
    backend: str = "pybullet",
    seed: int | None = None,
    randomize: RandomizationConfig | None = None,
) -> list[HoverResult]:
    """:func:`evaluate_hover` once per payload, each group of ``episodes`` robots from the
    starts a world of its own would draw; the torch backend flies every group in one batch
    (a step of 2N robots costs about one of N) and, given ``randomize``, each robot on an
    airframe drawn in its ranges from ``seed`` (the payload's mass aside; its offset too).
    A PyBullet world carries one payload, so there each payload flies in a world of its own."""
    if backend == "pybullet" and randomize is not None:
        raise ValueError("drawn airframes fly on the torch backend only")
    worlds = [payloads] if backend == "torch" else [[kg] for kg in payloads]
    n = episodes or cfg.hover_episodes
    seed = cfg.seed if seed is None else seed
    env = dataclasses.replace(_observing(env, policy), task=MotionTask.HOVER)
    args = (policy, env, robot, sim, cfg, n, backend, seed, randomize)
    return [result for world in worlds for result in _fly_hovers(*args, world)]


def _fly_hovers(
    policy: Policy | ControllerSpec,
    env: MotionEnvConfig,
    robot: RobotConfig,
    sim: SimConfig,
    cfg: MotionEvalConfig,
    n: int,
    backend: str,
    seed: int,
    randomize: RandomizationConfig | None,
    payloads: list[float],
) -> list[HoverResult]:
    """One world of ``n`` robots for each of ``payloads``, every group reset from the same
    generator state, flown for one hover episode."""
    total = n * len(payloads)
    with _world(backend, total, robot, sim, seed) as (quads, kit):
        task = MotionTaskRunner(env, quads, kit)
        draws = kit.draws()
        for group, kg in enumerate(payloads):
            kit.set_draws(draws)
            span = np.arange(group * n, (group + 1) * n)
            ids: Any = span if backend == "pybullet" else torch.as_tensor(span)
            task.reset(ids)
            if kg > 0 and backend == "pybullet":
                attach_payloads(quads, robot, kg, cfg.payload_size)
            elif kg > 0:
                quads.set_payload(ids, kg)
        if randomize is not None:
            generator = torch.Generator().manual_seed(seed)
            AirframeDraws(quads, task, randomize, generator, skip=("payload_kg",)).draw(
                torch.arange(total)
            )
        act = _actor(policy, quads, task)
        hold = max(1, round(cfg.hold_s / quads.params.control_dt))
        alive = np.ones(total, dtype=bool)
        inside = np.ones(total, dtype=bool)
        final = np.zeros(total)
        obs = task.observe()
        for t in range(task.max_steps):
            obs, out, _ = task.step(act(obs))
            distance, crashed = _numpy(out.distance), _numpy(out.terminated)
            final = np.where(alive, distance, final)
            alive &= ~crashed
            if t >= task.max_steps - hold:
                inside &= distance <= cfg.success_radius
    final = _finite(final, env)  # a diverged robot's NaN distance compares false above
    groups = [slice(i * n, (i + 1) * n) for i in range(len(payloads))]
    return [
        HoverResult(
            float(np.mean((alive & inside)[g])),
            float(np.mean(final[g])),
            float(np.mean(~alive[g])),
            n,
            kg,
        )
        for g, kg in zip(groups, payloads, strict=True)
    ]


def _finite(distance: np.ndarray, env: MotionEnvConfig) -> np.ndarray:
    """Distances with those of diverged robots (not finite) replaced by the workspace's
    diagonal: such a robot counts as a failure with a finite error."""
    diagonal = float(np.linalg.norm(env.termination.workspace_size))
    return np.where(np.isfinite(distance), distance, diagonal)


def circle_phases(n: int, offset: float = 0.0) -> list[float]:
    """``n`` start angles evenly around the circle, the first at ``offset`` steps of
    ``2 pi / n`` (rad)."""
    return [2.0 * math.pi * (k + offset) / n for k in range(n)]


def track_steps(env: MotionEnvConfig, cfg: MotionEvalConfig, control_dt: float) -> tuple[int, int]:
    """First step and length of the RMSE window (control steps)."""
    lap_s = 2.0 * math.pi * env.track.radius / env.track.speed
    return round(cfg.track_transient_s / control_dt), max(
        1, round(cfg.track_laps * lap_s / control_dt)
    )


def evaluate_track(
    policy: Policy | ControllerSpec,
    env: MotionEnvConfig,
    robot: RobotConfig,
    sim: SimConfig,
    cfg: MotionEvalConfig,
    *,
    phases: list[float] | None = None,
    backend: str = "pybullet",
) -> TrackResult:
    """Fly one robot per phase (rad, where its target starts on the circle) for the
    transient plus the laps; the RMSE of each over the window (module docstring)."""
    phases = [0.0] if phases is None else list(phases)
    n = len(phases)
    params = QuadParams.from_config(robot, sim)
    first, length = track_steps(env, cfg, params.control_dt)
    steps = first + length
    track = dataclasses.replace(
        env.track, random_phase=False, start_jitter=0.0, episode_s=(steps + 1) * params.control_dt
    )
    env = dataclasses.replace(_observing(env, policy), task=MotionTask.TRACK, track=track)
    with _world(backend, n, robot, sim, cfg.seed) as (quads, kit):
        task = MotionTaskRunner(env, quads, kit)
        ids = np.arange(n) if backend == "pybullet" else torch.arange(n)
        task.reset(ids, {"phase": phases})
        positions = [_numpy(quads.state().pos).copy()]
        targets = [_numpy(task.target_pos).copy()]
        crashed = np.zeros(n, dtype=bool)
        act = _actor(policy, quads, task)
        obs = task.observe()
        for _ in range(steps):
            obs, out, _ = task.step(act(obs))
            crashed |= _numpy(out.terminated)
            positions.append(_numpy(quads.state().pos).copy())
            targets.append(_numpy(task.target_pos).copy())
    pos, tgt = np.stack(positions), np.stack(targets)
    window = (first + 1, first + 1 + length)  # index 0 is the start, before any step
    err = _finite(
        np.linalg.norm(pos[window[0] : window[1]] - tgt[window[0] : window[1]], axis=-1), env
    )
    rmse = np.sqrt(np.mean(err**2, axis=0))
    return TrackResult(
        [float(r) for r in rmse], [bool(c) for c in crashed], pos, tgt, window, params.control_dt
    )
