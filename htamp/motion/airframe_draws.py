"""Robots on drawn airframes: each robot's payload and its offset, aerodynamic factor,
airframe factors, motor lag, latency and noise factor drawn uniformly in
``motion.randomize``'s ranges (the torch backend), for training
(:class:`~htamp.motion.training_env.TrainingEnv`) and for the promotion checks that fly
what training flies (``motion.randomize.in_checks``)."""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any

import torch

from htamp.config.motion import RandomizationConfig
from htamp.sim.dynamics import AIRFRAME_FACTORS


class AirframeDraws:
    """The setters of every range of ``randomize`` that draws something, and one draw."""

    def __init__(
        self,
        quads: Any,
        task: Any,
        randomize: RandomizationConfig,
        generator: torch.Generator,
        skip: tuple[str, ...] = (),
    ) -> None:
        """For the robots of ``quads`` (a :class:`~htamp.sim.dynamics.TorchQuads`) flown by
        ``task`` (a :class:`~htamp.envs.motion_task.MotionTaskRunner`); ``skip`` names
        ranges left undrawn."""
        self.ranges = {k: v for k, v in randomize.drawn().items() if k not in skip}
        """Name -> (low, high) of each range drawn."""
        self._generator = generator
        setters: dict[str, Callable] = {
            "payload_kg": quads.set_payload,
            "aero_scale": quads.set_aero_scale,
            "motor_time_constant": quads.set_motor_time_constant,
            "payload_offset_m": quads.set_payload_offset,
        }
        for factor in AIRFRAME_FACTORS:
            setters[f"{factor}_scale"] = functools.partial(quads.set_airframe_factor, factor)
        if "latency_steps" in self.ranges or "noise_scale" in self.ranges:
            chain = task.airframe_chain(int(randomize.latency_steps[1]))
            setters["latency_steps"] = chain.set_latency
            setters["noise_scale"] = chain.set_noise_scale
        self._setters = {name: setters[name] for name in self.ranges}

    def draw(self, ids: torch.Tensor) -> None:
        """New draws for robots ``ids``."""
        for name, (low, high) in self.ranges.items():
            u = torch.rand(len(ids), generator=self._generator, device=ids.device)
            if name == "latency_steps":  # whole steps, both ends included
                value = (low + (high - low + 1) * u).floor().clamp(max=high)
            elif name == "payload_offset_m":  # a distance, then a direction
                turn = torch.rand(len(ids), generator=self._generator, device=ids.device)
                turn = 2.0 * torch.pi * turn
                value = (
                    torch.stack([turn.cos(), turn.sin()], -1) * (low + (high - low) * u)[:, None]
                )
            else:
                value = low + (high - low) * u
            self._setters[name](ids, value)
