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
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch

from htamp.envs.array_kit import ArrayKit
from htamp.sim.params import QuadParams
from htamp.sim.rotations import columns, components, math_of, quat_mul


class AirframeChain:
    """The latency queue, the sag and the noise of N robots."""

    def __init__(self, params: QuadParams, kit: ArrayKit, n: int) -> None:
        """The chain of ``params.airframe`` for N robots: hover commands queued; the noise
        drawn from a generator of its own, seeded from ``kit``'s (so turning noise on
        shifts no start or target draw)."""
        cfg = params.airframe
        self.cfg, self.kit, self.hover_rpm = cfg, kit, params.hover_rpm
        self._minutes_per_step = params.control_dt / 60.0
        shape = (n, params.num_rotors)
        self._queue = [kit.zeros(*shape) + self.hover_rpm for _ in range(cfg.latency_steps)]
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

    def command(self, rpm: Any, steps: Any) -> Any:
        """The (N, R) rotor speeds that reach the motors this step, for the commanded
        ``rpm`` and the (N,) control ``steps`` since each robot's reset (this one counted)."""
        if self._queue:
            self._queue.append(rpm)
            rpm = self._queue.pop(0)
        sag = self.cfg.battery_sag_per_min
        if sag > 0:
            if isinstance(steps, torch.Tensor):  # a long tensor times a float would be float32
                steps = steps.to(self.kit.dtype)
            minutes = (steps - 1) * self._minutes_per_step
            m = math_of(minutes)
            rpm = rpm * m.clip(1.0 - sag * minutes, 0.0, 1.0)[:, None] ** 0.5
        return rpm

    def _normal(self, std: float, *shape: int) -> Any:
        kit = self.kit
        if kit.torch:
            z = torch.randn(shape, generator=self._noise, device=kit.device, dtype=kit.dtype)
        else:
            z = self._noise.standard_normal(shape)
        return std * z

    def observed(self, parts: list) -> list:
        """The (pos, quat, vel, angvel) components as the noisy state estimate sees them."""
        if not self.cfg.noisy:
            return parts
        cfg = self.cfg
        pos, quat, vel, angvel = (columns(*p) for p in parts)
        n = len(pos)
        pos = pos + self._normal(cfg.position_noise_m, n, 3)
        vel = vel + self._normal(cfg.velocity_noise_ms, n, 3)
        angvel = angvel + self._normal(cfg.rate_noise_rads, n, 3)
        half = self._normal(cfg.attitude_noise_rad / 2.0, n, 3)  # exp of a small rotation
        turn = columns(*components(half), *components(self.kit.zeros(n, 1) + 1.0))
        quat = quat_mul(quat, turn)
        quat = quat / ((quat * quat).sum(-1, keepdims=True) ** 0.5)
        return [components(x) for x in (pos, quat, vel, angvel)]
