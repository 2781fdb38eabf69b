"""Range checks of config fields that name the offending key (``group.field``)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

RULES: dict[str, Callable[[Any], bool]] = {
    "positive": lambda v: v > 0,
    ">= 0": lambda v: v >= 0,
    ">= 1": lambda v: v >= 1,
    "in [0, 1)": lambda v: 0 <= v < 1,
    "in (0, 1]": lambda v: 0 < v <= 1,
    "in (0, 1)": lambda v: 0 < v < 1,
}
"""Rule name (as the error message says it) -> test."""


def require(prefix: str, cfg: Any, rule: str, *names: str) -> None:
    """Raise ``ValueError("<prefix>.<name> must be <rule>, got <value>")`` for the first of
    ``names`` whose value on ``cfg`` breaks ``rule`` (a key of :data:`RULES`)."""
    test = RULES[rule]
    for name in names:
        value = getattr(cfg, name)
        if not test(value):
            raise ValueError(f"{prefix}.{name} must be {rule}, got {value}")
