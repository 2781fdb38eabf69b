"""The metrics callback every learner reports through (the caller decides where it goes)."""

from __future__ import annotations

from collections.abc import Callable

#: Receives ``(metrics, step)``: metric name -> value, and the step they belong to.
MetricsCallback = Callable[[dict[str, float], int], None]
