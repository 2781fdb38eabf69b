"""MLflow tracking: the run layout, params, metrics in batches, artifacts, sweep runs.

The only package of htamp that imports mlflow; it does so only when a run records (the
names below load on first use), so that validation and dry runs start quickly.
"""

from __future__ import annotations

from importlib import import_module
from typing import Any

from htamp.tracking.errors import StoreError

_LAZY = {
    "NullRecorder": "htamp.tracking.recorder",
    "Recorder": "htamp.tracking.recorder",
    "Tracking": "htamp.tracking.runs",
    "open_tracking": "htamp.tracking.runs",
}

__all__ = ["NullRecorder", "Recorder", "StoreError", "Tracking", "open_tracking"]


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'htamp.tracking' has no attribute {name!r}")
