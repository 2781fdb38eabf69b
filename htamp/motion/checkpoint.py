"""The motion curriculum's resume file: written whole at an interval, read back by a resume."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

import torch

from htamp import atomic


class FileCheckpointer:
    """Saves the curriculum's state to one file, at most every ``every_s`` seconds within a
    stage (0: only at stage ends); each write replaces the last whole (see :mod:`htamp.atomic`)."""

    def __init__(
        self, path: Path, every_s: float, clock: Callable[[], float] = time.monotonic
    ) -> None:
        self.path = Path(path)
        """The resume file."""
        self.every_s = every_s
        """Seconds between checkpoints within a stage."""
        self.saves = 0
        """Checkpoints written so far."""
        self._clock = clock
        self._last = clock()

    def due(self) -> bool:
        """Whether ``every_s`` seconds have passed since the last save (or the start)."""
        return self.every_s > 0 and self._clock() - self._last >= self.every_s

    def save(self, state: dict) -> None:
        """Write ``state`` atomically."""
        atomic.torch_save(state, self.path)
        self.saves += 1
        self._last = self._clock()


def load_checkpoint(path: Path) -> dict | None:
    """The state saved at ``path`` (None when there is none). Loaded with ``weights_only``:
    tensors and plain data only, nothing in the file can run code.

    Raises:
        ValueError: the file exists but is not a readable checkpoint.
    """
    if not path.is_file():
        return None
    try:
        state = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as err:  # noqa: BLE001 - torch raises several types for a bad file
        raise ValueError(f"{path}: not a readable motion checkpoint ({err})") from err
    if not isinstance(state, dict):
        raise ValueError(f"{path}: not a motion checkpoint")
    return state
