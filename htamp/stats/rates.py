"""Success counts with Wilson score intervals (measured task-level probabilities, pooled seed rates)."""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass
from statistics import NormalDist
from typing import Any


def wilson_interval(successes: int, trials: int, confidence: float = 0.95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion (well-behaved at 0 and 1 successes).

    Returns (0, 1) when there are no trials.
    """
    if trials <= 0:
        return 0.0, 1.0
    z = NormalDist().inv_cdf(0.5 + confidence / 2)
    p = successes / trials
    denom = 1 + z * z / trials
    centre = (p + z * z / (2 * trials)) / denom
    half = z * math.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials)) / denom
    return max(0.0, centre - half), min(1.0, centre + half)


@dataclass
class Rate:
    """Successes out of trials of one measured event."""

    successes: int = 0
    """Trials in which the event happened."""
    trials: int = 0
    """Trials flown."""

    def add(self, hit: bool) -> None:
        """Count one trial."""
        self.trials += 1
        self.successes += int(hit)

    @property
    def value(self) -> float:
        """Observed frequency (0 without trials)."""
        return self.successes / self.trials if self.trials else 0.0

    def report(self, confidence: float) -> dict[str, Any]:
        """Plain data: value, counts and the Wilson interval."""
        lo, hi = wilson_interval(self.successes, self.trials, confidence)
        return {
            "value": self.value,
            "successes": self.successes,
            "trials": self.trials,
            "ci": [round(lo, 4), round(hi, 4)],
        }


def pooled(rates: Iterable[Rate]) -> Rate:
    """All trials of several rates together."""
    out = Rate()
    for r in rates:
        out.successes += r.successes
        out.trials += r.trials
    return out
