"""Arrays of one kind, numpy or torch, made and drawn alike for the motion task."""

from __future__ import annotations

from typing import Any

import numpy as np
import torch

from htamp.sim.rotations import Array


class ArrayKit:
    """Creates arrays of one kind (numpy or torch) and draws uniform numbers."""

    def __init__(
        self,
        rng: np.random.Generator | torch.Generator | None = None,
        device: str | torch.device | None = None,
        dtype: Any = None,
    ) -> None:
        """numpy when ``device`` is None (``rng`` a numpy Generator), else torch."""
        self.torch = device is not None
        """Whether arrays are torch tensors."""
        self.rng: Any = rng
        """The random generator (replaceable, e.g. on a gymnasium reseed)."""
        self.device = device
        self.dtype: Any = dtype or (torch.float32 if self.torch else np.float64)

    def array(self, values: Any) -> Array:
        """An array of floats from nested lists or arrays."""
        if self.torch:
            return torch.as_tensor(values, device=self.device, dtype=self.dtype)
        return np.asarray(values, dtype=self.dtype)

    def zeros(self, *shape: int) -> Array:
        """Float zeros."""
        if self.torch:
            return torch.zeros(shape, device=self.device, dtype=self.dtype)
        return np.zeros(shape, dtype=self.dtype)

    def counters(self, n: int) -> Array:
        """Integer zeros, for step counters."""
        if self.torch:
            return torch.zeros(n, device=self.device, dtype=torch.long)
        return np.zeros(n, dtype=np.int64)

    def draws(self) -> Any:
        """The generator's state: :meth:`set_draws` makes it draw the same numbers again."""
        return self.rng.get_state() if self.torch else self.rng.bit_generator.state

    def set_draws(self, state: Any) -> None:
        """Restore a state of :meth:`draws`."""
        if self.torch:
            self.rng.set_state(state)
        else:
            self.rng.bit_generator.state = state

    def uniform(self, low: Any, high: Any, *shape: int) -> Array:
        """Uniform draws in [low, high), broadcast to ``shape``."""
        if self.torch:
            u = torch.rand(shape, generator=self.rng, device=self.device, dtype=self.dtype)
        else:
            u = self.rng.random(shape)
        return self.array(low) + (self.array(high) - self.array(low)) * u
