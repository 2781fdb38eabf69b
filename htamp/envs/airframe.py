"""What lies between a motion controller and the robot it flies (``sim.airframe``): the
control latency, the battery's sag and the state estimate's noise.

:class:`AirframeChain` is applied by :class:`~htamp.envs.motion_task.MotionTaskRunner`
to every robot of either simulator alike, so the torch and PyBullet backends stay equal
with it on (the noise aside, which each kit draws from its own generator):

- latency: the rotor command computed at control step t reaches the motors at step
  t + ``latency_steps`` (hover speed until the first does);
- battery sag: the motors reach ``sqrt(1 - s t)`` of the commanded speed, t the minutes
  since the robot's episode began, so its thrust falls by ``s`` a minute;
- noise: the observation is computed from the position, velocity and body rates plus
  independent Gaussian noise per axis, and from the attitude rotated by a small random
  rotation (a Gaussian angle per axis); rewards, terminations and the error integral's
  reference stay those of the true state.

Domain randomisation (torch) gives each robot its own latency (:meth:`AirframeChain.set_latency`,
up to the queue's length) and a factor on the noise (:meth:`AirframeChain.set_noise_scale`).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch

from htamp.envs.array_kit import ArrayKit
from htamp.sim.dynamics import put_rows
from htamp.sim.params import QuadParams
from htamp.sim.rotations import columns, components, math_of, quat_mul


class AirframeChain:
    """The latency queue, the sag and the noise of N robots."""

    def __init__(self, params: QuadParams, kit: ArrayKit, n: int, max_latency: int = 0) -> None:
        """The chain of ``params.airframe`` for N robots: hover commands queued (as many as
        the larger of its latency and ``max_latency``, the most :meth:`set_latency` may
        give); the noise drawn from a generator of its own, seeded from ``kit``'s (so
        turning noise on shifts no start or target draw)."""
        cfg = params.airframe
        self.cfg, self.kit, self.hover_rpm, self.n = cfg, kit, params.hover_rpm, n
        self._minutes_per_step = params.control_dt / 60.0
        shape = (n, params.num_rotors)
        self.max_latency = max(cfg.latency_steps, max_latency)
        """The longest latency the queue holds (control steps)."""
        self._queue = [kit.zeros(*shape) + self.hover_rpm for _ in range(self.max_latency)]
        self.latency: Any = None
        """(N,) each robot's latency (torch, after :meth:`set_latency`), or None: the configured one."""
        self.noise_scale: Any = None
        """(N, 1) each robot's factor on the noise (after :meth:`set_noise_scale`), or None."""
        if kit.torch:
            seed = int(torch.randint(0, 2**31 - 1, (1,), generator=kit.rng, device=kit.device))
            self._noise: Any = torch.Generator(kit.device).manual_seed(seed)
        else:
            self._noise = np.random.default_rng(int(kit.rng.integers(2**31 - 1)))

    def reset(self, ids: Any) -> None:
        """Robots ``ids`` begin an episode: their queued commands are hover again."""
        for k, queued in enumerate(self._queue):
            if isinstance(queued, torch.Tensor):  # out of place: it may be in a rollout's graph
                self._queue[k] = queued.index_fill(0, torch.as_tensor(ids), self.hover_rpm)
            else:
                queued[ids] = self.hover_rpm

    def cut_graph(self) -> None:
        """Detach the queued commands from the autograd history of the actions that made
        them (a differentiable rollout back-propagates through one window)."""
        self._queue = [q.detach() if isinstance(q, torch.Tensor) else q for q in self._queue]

    def set_latency(self, ids: torch.Tensor, steps: torch.Tensor) -> None:
        """Give robots ``ids`` a latency of ``steps`` control steps (at most :attr:`max_latency`)."""
        if self.latency is None:
            self.latency = torch.full(
                (self.n,), self.cfg.latency_steps, dtype=torch.long, device=self.kit.device
            )
        self.latency[ids] = steps.to(torch.long).clamp(0, self.max_latency)

    def set_noise_scale(self, ids: torch.Tensor, factor: torch.Tensor) -> None:
        """Scale robots ``ids``' observation noise by ``factor``."""
        if self.noise_scale is None:
            self.noise_scale = self.kit.zeros(self.n, 1) + 1.0
        self.noise_scale = put_rows(self.noise_scale, ids, factor[:, None])

    def state_dict(self) -> dict:
        """Each robot's drawn latency and noise factor (None where nothing was drawn)."""
        return {
            "max_latency": self.max_latency,
            "latency": None if self.latency is None else self.latency.clone(),
            "noise_scale": None if self.noise_scale is None else self.noise_scale.clone(),
        }

    def load_state_dict(self, state: dict) -> None:
        """Restore :meth:`state_dict` (the queue starts at hover, as after a reset)."""
        self.latency = None if state["latency"] is None else state["latency"].clone()
        self.noise_scale = None if state["noise_scale"] is None else state["noise_scale"].clone()

    def command(self, rpm: Any, steps: Any) -> Any:
        """The (N, R) rotor speeds that reach the motors this step, for the commanded
        ``rpm`` and the (N,) control ``steps`` since each robot's reset (this one counted)."""
        if self._queue:
            self._queue.append(rpm)
            if self.latency is None:
                rpm = self._queue[self.max_latency - self.cfg.latency_steps]
            else:  # robot i's command of latency[i] steps ago
                rows = torch.arange(len(rpm), device=rpm.device)
                rpm = torch.stack(self._queue)[self.max_latency - self.latency, rows]
            self._queue.pop(0)
        sag = self.cfg.battery_sag_per_min
        if sag > 0:
            if isinstance(steps, torch.Tensor):  # a long tensor times a float would be float32
                steps = steps.to(self.kit.dtype)
            minutes = (steps - 1) * self._minutes_per_step
            m = math_of(minutes)
            rpm = rpm * m.clip(1.0 - sag * minutes, 0.0, 1.0)[:, None] ** 0.5
        return rpm

    def _normal(self, std: float, scale: Any, *shape: int) -> Any:
        kit = self.kit
        if kit.torch:
            z = torch.randn(shape, generator=self._noise, device=kit.device, dtype=kit.dtype)
        else:
            z = self._noise.standard_normal(shape)
        return std * z if scale is None else std * z * scale

    def observed(self, parts: list, ids: Any = None) -> list:
        """The (pos, quat, vel, angvel) components of every robot, or of robots ``ids``,
        as the noisy state estimate sees them."""
        if not self.cfg.noisy:
            return parts
        cfg, scale = self.cfg, self.noise_scale
        if scale is not None and ids is not None:
            scale = scale[ids]
        pos, quat, vel, angvel = (columns(*p) for p in parts)
        n = len(pos)
        pos = pos + self._normal(cfg.position_noise_m, scale, n, 3)
        vel = vel + self._normal(cfg.velocity_noise_ms, scale, n, 3)
        angvel = angvel + self._normal(cfg.rate_noise_rads, scale, n, 3)
        half = self._normal(cfg.attitude_noise_rad / 2.0, scale, n, 3)  # exp of a small rotation
        turn = columns(*components(half), *components(self.kit.zeros(n, 1) + 1.0))
        quat = quat_mul(quat, turn)
        quat = quat / ((quat * quat).sum(-1, keepdims=True) ** 0.5)
        return [components(x) for x in (pos, quat, vel, angvel)]
