"""The motion task over N robots on any :class:`~htamp.sim.backend.QuadBackend`.

One class drives both the gymnasium envs (N = 1, numpy, PyBullet) and the rsl-rl VecEnv
(N robots, numpy/PyBullet or torch): start and target sampling, the moving target of
stage ``track``, and the step -> observation/reward/termination of
:mod:`htamp.envs.motion_terms`. Arrays are those of the backend (an :class:`ArrayKit`
makes and draws them).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import torch

from htamp.config.motion_env import ACTIONS, MotionEnvConfig, MotionTask
from htamp.envs.airframe import AirframeChain
from htamp.envs.array_kit import ArrayKit
from htamp.envs.motion_starts import circle_offset, draw_start
from htamp.envs.motion_terms import (
    StepOutcome,
    error_components,
    integrate_components,
    outcome_components,
)
from htamp.sim.backend import QuadBackend
from htamp.sim.rotations import (
    Array,
    Components,
    body_z_components,
    columns,
    components,
    math_of,
)


class MotionTaskRunner:
    """Batched motion task: N robots, each chasing its own target."""

    def __init__(self, cfg: MotionEnvConfig, backend: QuadBackend, kit: ArrayKit) -> None:
        """Set up the task for ``backend.num_robots`` robots; call :meth:`reset` before use."""
        self.cfg, self.backend, self.kit = cfg, backend, kit
        self.params = backend.params
        n = backend.num_robots
        self.num_envs = n
        """N."""
        stage = cfg.hover if cfg.task is MotionTask.HOVER else cfg.track
        self.max_steps = max(1, round(stage.episode_s / self.params.control_dt))
        """Episode length in control steps."""
        between = self.params.airframe.between
        self._chain: AirframeChain | None = AirframeChain(self.params, kit, n) if between else None
        self._one_numpy_robot = n == 1 and not kit.torch and self._chain is None
        self._split = _floats if self._one_numpy_robot else components  # arrays -> components
        self._moving = cfg.task is MotionTask.TRACK  # whether targets move with the steps
        self._min_cos_pitch = cfg.observation.min_cos_pitch
        self._target_floats: tuple = ()  # one numpy robot: _targets(_floats), kept current
        self.steps = kit.counters(n)
        """(N,) control steps since each robot's reset."""
        self.anchor = kit.zeros(n, 3)
        """(N, 3) hover: the target; track: the circle's centre."""
        self.phase = kit.zeros(n)
        """(N,) track: the target's angle on the circle at step 0 (rad)."""
        self.target_pos = kit.zeros(n, 3)
        """(N, 3) current target position (m)."""
        self.target_vel = kit.zeros(n, 3)
        """(N, 3) current target velocity (m/s)."""
        reference = cfg.task is MotionTask.TRACK and cfg.track.attitude_reference
        self.target_att: Array | None = kit.zeros(n, 3) if reference else None
        """(N, 3) track with ``attitude_reference``: the target's roll, pitch, yaw (rad); else None (level)."""
        self.target_att_rate: Array | None = kit.zeros(n, 3) if reference else None
        """(N, 3) their rates (rad/s)."""
        self.integral: Array | None = kit.zeros(n, 3) if cfg.observation.integral_limit else None
        """(N, 3) with ``observation.integral_limit``: the position-error integral (m s)."""
        seen = cfg.observation
        self.last_action: Array | None = kit.zeros(n, ACTIONS) if seen.last_action else None
        """(N, 4) with ``observation.last_action``: the previous step's actions."""
        track = cfg.track
        self._omega = (-1.0 if track.clockwise else 1.0) * track.speed / track.radius
        self._acc = track.radius * self._omega * self._omega  # centripetal acceleration (m/s^2)
        feedforward = cfg.task is MotionTask.TRACK and track.thrust_feedforward
        g = self.params.gravity
        self._thrust_ratio = math.hypot(self._acc, g) / g if feedforward else 0.0  # thrust / weight
        self._thrust_dir = kit.zeros(n, 3) if feedforward else None  # unit a* + g z

    # ---------------------------------------------------------------- checkpoints
    _STATE = ("steps", "anchor", "phase", "integral", "last_action")

    def state_dict(self) -> dict:
        """Episode clocks, the targets' anchors and phases, the error integral and the last
        action, the draw generator and each robot's drawn latency and noise factor (torch
        tensors, copies), so that a restored runner has the same targets and draws the same
        next starts."""
        arrays = {
            name: torch.as_tensor(getattr(self, name)).clone()
            for name in self._STATE
            if getattr(self, name) is not None
        }
        chain = None if self._chain is None else self._chain.state_dict()
        return {"arrays": arrays, "rng": self.kit.draws(), "chain": chain}

    def load_state_dict(self, state: dict) -> None:
        """Restore :meth:`state_dict` (same config and N)."""
        for name, value in state["arrays"].items():
            old = getattr(self, name)  # replaced, not written into: it may be an inference tensor
            if self.kit.torch:
                setattr(self, name, value.to(old.device, old.dtype).clone())
            else:
                setattr(self, name, value.numpy().astype(old.dtype))
        self.kit.set_draws(state["rng"])
        if state.get("chain") is not None:  # checkpoints before per-robot draws have none
            self.airframe_chain(state["chain"]["max_latency"]).load_state_dict(state["chain"])
        self._update_targets()

    # ------------------------------------------------------------------ targets
    def _update_targets(self) -> None:
        self._move_targets()
        if self._one_numpy_robot:
            self._target_floats = self._targets(_floats)

    def _targets(self, split: Any) -> tuple:
        """The targets (pos, vel, att or None, att rate or None), taken apart by ``split``."""
        return (
            split(self.target_pos),
            split(self.target_vel),
            None if self.target_att is None else split(self.target_att),
            None if self.target_att_rate is None else split(self.target_att_rate),
        )

    def _move_targets(self) -> None:
        """Hover: the targets are the anchors. Track: each on its circle at the current
        step, over components (Python floats for one robot on numpy, else columns)."""
        if not self._moving:
            self.target_pos[:] = self.anchor
            return
        one, split = self._one_numpy_robot, self._split
        phase, steps = (self.phase.item(), self.steps.item()) if one else (self.phase, self.steps)
        r, w = self.cfg.track.radius, self._omega
        angle = phase + w * self.params.control_dt * steps
        m = math_of(angle)
        c, s = m.cos(angle), m.sin(angle)
        ax, ay, az = split(self.anchor)
        self._put("target_pos", (ax + r * c, ay + r * s, az))
        self._put("target_vel", (-r * w * s, r * w * c))
        if self._thrust_dir is None and self.target_att is None:
            return
        g = self.params.gravity
        fx, fy = -self._acc * c, -self._acc * s  # the thrust the circle needs: (fx, fy, g) per kg
        if self._thrust_dir is not None:
            norm = math.hypot(self._acc, g)
            self._put("_thrust_dir", (fx / norm, fy / norm, g / norm))
        if self.target_att is not None:
            self._update_attitude_reference(fx, fy, c, s)

    def _put(self, name: str, parts: tuple) -> None:
        """Write components into the first ``len(parts)`` columns of the array attribute
        ``name``; during a differentiable rollout the array is replaced by an updated copy
        instead, since the rollout may hold the old values for its backward pass."""
        array = getattr(self, name)
        if self._one_numpy_robot:
            array[0, : len(parts)] = parts
            return
        if self.backend.differentiable:
            array = array.clone()
            setattr(self, name, array)
        for k, part in enumerate(parts):
            array[:, k] = part

    def _update_attitude_reference(self, fx: Any, fy: Any, c: Any, s: Any) -> None:
        """Roll and pitch pointing body z along ``(fx, fy, g)`` (yaw 0, Z-Y-X Euler angles),
        with their exact rates, for the target at angle cos = ``c``, sin = ``s``
        (components: floats or columns)."""
        assert self.target_att is not None and self.target_att_rate is not None
        m = math_of(fx)
        w, g, acc = self._omega, self.params.gravity, self._acc
        dfx, dfy = acc * w * s, -acc * w * c
        h2 = fx * fx + g * g
        h = h2**0.5
        self._put("target_att", (m.atan2(-fy, h), m.atan2(fx, fx * 0.0 + g)))  # roll, pitch
        roll_rate = (h * -dfy - (-fy) * (fx * dfx / h)) / (fy * fy + h2)
        self._put("target_att_rate", (roll_rate, g * dfx / h2))

    # ------------------------------------------------------------------ reset
    def reset(self, ids: Array, options: dict[str, Any] | None = None) -> None:
        """Draw new starts and targets for robots ``ids`` (an integer index array).

        ``options`` may fix them exactly: ``position`` and ``target`` ((3,) or (k, 3)
        lists, m) and, for ``track``, ``phase`` (rad): the target starts at ``target``
        and moves on a circle of the configured radius through it.
        """
        start = draw_start(self.cfg, self.kit, len(ids), options or {})
        target, phase = start.target, start.phase
        if self.cfg.task is MotionTask.HOVER:
            self.anchor[ids] = target
        else:
            self.phase[ids] = phase
            self.anchor[ids] = target - circle_offset(phase, self.cfg.track.radius)
        self.steps[ids] = 0
        if self.integral is not None:
            self.integral[ids] = 0.0
        if self.last_action is not None:
            self.last_action[ids] = 0.0
        if self._chain is not None:
            self._chain.reset(ids)
        self.backend.reset(ids, start.pos, start.quat, start.vel, self.kit.zeros(len(ids), 3))
        self._update_targets()

    def airframe_chain(self, max_latency: int) -> AirframeChain:
        """What lies between controller and robots, made (or remade) to queue ``max_latency``."""
        if self._chain is None or self._chain.max_latency < max_latency:
            self._chain = AirframeChain(self.params, self.kit, self.num_envs, max_latency)
        return self._chain

    def cut_graph(self) -> None:
        """Detach what a differentiable rollout carries between steps (the robots' state,
        the error integral, the last action and the commands a latency still holds) from
        the autograd history behind it."""
        self.backend.cut_graph()
        if self._chain is not None:
            self._chain.cut_graph()
        for name in ("integral", "last_action"):
            value = getattr(self, name)
            if isinstance(value, torch.Tensor):
                setattr(self, name, value.detach())

    def set_steps(self, steps: Array) -> None:
        """Overwrite the step counters (rsl-rl randomises them at the start of training);
        track targets stay where they are (their phase absorbs the jump in time)."""
        if self.cfg.task is MotionTask.TRACK:
            self.phase -= self._omega * self.params.control_dt * (steps - self.steps)
        self.steps[:] = steps
        self._update_targets()

    # ------------------------------------------------------------------ step
    def observe(self, ids: Array | None = None) -> Array:
        """(N, D) current observations (D = ``cfg.observation.dim``), or (k, D) for robots ``ids``."""
        if self._one_numpy_robot and ids is None:
            own = [None if a is None else _floats(a) for a in (self.integral, self.last_action)]
            return self._join(self._error_terms(self._state_parts(), self._target_floats, *own))

        def split(a: Array) -> tuple:
            return components(a if ids is None else a[ids])

        seen = [None if a is None else split(a) for a in (self.integral, self.last_action)]
        parts = [split(x) for x in self.backend.state()[:4]]
        if self._chain is not None:
            parts = self._chain.observed(parts, ids)
        return columns(*self._error_terms(parts, self._targets(split), *seen))

    def _error_terms(
        self,
        parts: Any,
        targets: tuple,
        integral: Components | None,
        last_action: Components | None = None,
    ) -> tuple:
        """The observation components of a state's (pos, quat, vel, angvel) ``parts``
        against the :meth:`_targets`, taken apart as the parts were (columns, rows of
        them, or floats), then the error integral's and the last action's, where given."""
        pos, quat, vel, angvel = parts
        target_pos, target_vel, att, att_rate = targets
        terms = error_components(
            pos,
            quat,
            vel,
            angvel,
            target_pos,
            target_vel,
            self._min_cos_pitch,
            att,
            att_rate,
            integral,
        )
        return terms if last_action is None else (*terms, *last_action)

    def action_offset(self) -> Array | float:
        """Track with ``thrust_feedforward``: (N, 1) actions added to every rotor command,
        giving the part of the circle's thrust ``|a* + g z|`` that lies along the robot's
        body z axis, never less than its weight (a robot on the reference tilt gets all
        of it; a level one about its weight, so it is not thrown upwards); else 0."""
        if self._thrust_dir is None:
            return 0.0
        return self._offset(components(self.backend.state().quat), components)[:, None]

    def _offset(self, quat: Components, split: Any) -> Any:
        """:meth:`action_offset` per robot from the quaternion's components, with the
        thrust direction taken apart by ``split`` as they were."""
        axis, want = body_z_components(quat), split(self._thrust_dir)
        along = axis[0] * want[0] + axis[1] * want[1] + axis[2] * want[2]
        ratio = math_of(along).clip(self._thrust_ratio * along, 1.0, None)
        return (ratio**0.5 - 1.0) / self.params.action_range

    def step(self, action: Array) -> tuple[Array, StepOutcome, Array]:
        """Apply (N, R) actions in [-1, 1] for one control step.

        Returns:
            (obs, outcome, truncated): observations after the step (before any reset),
            reward/termination, and (N,) bool time-outs (episode length reached and
            not terminated).
        """
        if self._one_numpy_robot:
            obs, result, ended = self.step_one(action[0].tolist())
            return np.array([obs]), StepOutcome(*(np.array([v]) for v in result)), np.array([ended])
        command = action
        if self._thrust_dir is not None:
            command = action + self._offset(self._state_parts()[1], components)[:, None]
        self.steps += 1
        rpm = self.params.action_to_rpm(command)
        if self._chain is not None:
            rpm = self._chain.command(rpm, self.steps)
        obs, result = self._advance(components(action), rpm)
        return columns(*obs), result, (self.steps >= self.max_steps) & ~result.terminated

    def step_one(self, action: list[float]) -> tuple[tuple, StepOutcome, bool]:
        """:meth:`step` of one robot on numpy, over Python floats: its R actions in; the
        observation's components, the outcome in floats and whether it timed out.

        Python floats cost a tenth of numpy's per-call overhead on one-row arrays; the
        formulas are the same (:mod:`htamp.sim.rotations` components)."""
        if not self._one_numpy_robot:
            raise ValueError("step_one is for one robot on numpy; use step")
        command = action
        if self._thrust_dir is not None:
            offset = self._offset(self._state_parts()[1], _floats)
            command = [a + offset for a in action]
        self.steps[0] += 1
        obs, result = self._advance(action, [self.params.action_to_rpm(command)])
        return obs, result, self.steps.item() >= self.max_steps and not result.terminated

    def _advance(self, action: Components, rpm_cmd: Any) -> tuple[tuple, StepOutcome]:
        """Step the robots with ``rpm_cmd`` (the step counters already advanced) and
        return the observation's components and the outcome of the ``action``
        (components)."""
        split = self._split
        self.backend.step(rpm_cmd)
        if self._moving:  # hover targets stay where reset put them
            self._update_targets()
        parts = self._state_parts()
        pos, quat, _, angvel = parts
        seen = parts if self._chain is None else self._chain.observed(parts)
        targets = self._target_floats if self._one_numpy_robot else self._targets(split)
        target_pos = targets[0]
        integral = None
        if self.integral is not None:
            integral = integrate_components(
                split(self.integral),
                target_pos,
                seen[0],
                self.params.control_dt,
                self.cfg.observation.integral_limit,
            )
            self.integral = self._join(integral)  # a new array (see _put)
        last = None
        if self.last_action is not None:
            last = tuple(action)
            self.last_action = self._join(last)  # a new array, as the integral
        obs = self._error_terms(seen, targets, integral, last)
        result = outcome_components(
            pos, quat, angvel, action, target_pos, self.cfg.reward, self.cfg.termination
        )
        return obs, result

    def _state_parts(self) -> Any:
        """The backend's (pos, quat, vel, angvel) as components: one numpy robot's Python
        floats (:meth:`QuadBackend.state_rows`), else array columns."""
        if self._one_numpy_robot:
            return self.backend.state_rows()[0]
        return [components(x) for x in self.backend.state()[:4]]

    def _join(self, parts: tuple) -> Array:
        """Components back to an (N, k) array."""
        return np.array([parts]) if self._one_numpy_robot else columns(*parts)


def _floats(a: np.ndarray) -> list:
    """The one row of a (1, k) array as Python floats."""
    return a[0].tolist()
