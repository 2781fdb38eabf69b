"""A generic replay buffer of named tensor fields with wrap-around (DQN, DDPG, TD3)."""

from __future__ import annotations

from collections.abc import Mapping

import torch


class ReplayBuffer:
    """A ring buffer of transitions, one preallocated tensor per named field.

    Example::

        buf = ReplayBuffer(10_000, {"obs": ((12,), torch.float32), "action": ((), torch.int64)})
        buf.add(obs=torch.zeros(4, 12), action=torch.zeros(4, dtype=torch.int64))
        batch = buf.sample(256)  # {"obs": (256, 12), "action": (256,)}
    """

    def __init__(
        self,
        capacity: int,
        fields: Mapping[str, tuple[tuple[int, ...], torch.dtype]],
        device: str | torch.device = "cpu",
    ) -> None:
        if capacity < 1:
            raise ValueError(f"replay capacity must be >= 1, got {capacity}")
        if not fields:
            raise ValueError("a replay buffer needs at least one field")
        self.capacity = capacity
        """Transitions held at most; the oldest are overwritten first."""
        self.device = torch.device(device)
        """Where the storage lives."""
        self.storage = {
            name: torch.zeros((capacity, *shape), dtype=dtype, device=self.device)
            for name, (shape, dtype) in fields.items()
        }
        """Field name -> (capacity, *shape) tensor."""
        self.position = 0
        """Row the next transition is written to."""
        self.size = 0
        """Rows that hold data."""

    def __len__(self) -> int:
        return self.size

    def add(self, **batch: torch.Tensor) -> None:
        """Append B transitions (every field, leading dimension B), wrapping around.

        If B exceeds the capacity only the last ``capacity`` transitions are kept.
        """
        if set(batch) != set(self.storage):
            raise KeyError(
                f"add() needs exactly the fields {sorted(self.storage)}, got {sorted(batch)}"
            )
        sizes = {len(v) for v in batch.values()}
        if len(sizes) != 1:
            raise ValueError(f"all fields must have the same leading dimension, got {sizes}")
        n = sizes.pop()
        skip = max(0, n - self.capacity)
        first = (self.position + skip) % self.capacity
        head = min(n - skip, self.capacity - first)  # rows before the end of the ring
        for name, value in batch.items():
            value = value[skip:].to(self.device, self.storage[name].dtype)
            self.storage[name][first : first + head] = value[:head]
            self.storage[name][: len(value) - head] = value[head:]
        self.position = (self.position + n) % self.capacity
        self.size = min(self.size + n, self.capacity)

    def sample(
        self, batch_size: int, generator: torch.Generator | None = None
    ) -> dict[str, torch.Tensor]:
        """``batch_size`` transitions drawn uniformly with replacement."""
        if self.size == 0:
            raise RuntimeError("cannot sample from an empty replay buffer")
        rows = torch.randint(0, self.size, (batch_size,), generator=generator).to(self.device)
        return {name: value.index_select(0, rows) for name, value in self.storage.items()}

    def state_dict(self) -> dict:
        """The stored transitions (only the filled rows) and the ring position, for checkpoints."""
        return {
            "capacity": self.capacity,
            "position": self.position,
            "size": self.size,
            "storage": {name: value[: self.size].clone() for name, value in self.storage.items()},
        }

    def load_state_dict(self, state: dict) -> None:
        """Restore what :meth:`state_dict` saved (same capacity and fields)."""
        if state["capacity"] != self.capacity or set(state["storage"]) != set(self.storage):
            raise ValueError(
                f"replay state of capacity {state['capacity']} with fields "
                f"{sorted(state['storage'])} does not fit this buffer "
                f"(capacity {self.capacity}, fields {sorted(self.storage)})"
            )
        self.size, self.position = int(state["size"]), int(state["position"])
        for name, value in state["storage"].items():
            self.storage[name][: self.size] = value
