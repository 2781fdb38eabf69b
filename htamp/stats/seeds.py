"""A learning result over seeds: n, mean, std, median, IQR and a 95 % confidence interval.

Continuous metrics get a bootstrap interval of the mean (``scipy.stats.bootstrap``, BCa,
falling back to the percentile interval where BCa is undefined); success rates get the
Wilson interval over the pooled counts of all seeds, which is exact in the number of
trials rather than in the (few) seeds.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass

import numpy as np

from htamp.stats.rates import wilson_interval

#: Confidence level of every interval reported over seeds.
CONFIDENCE = 0.95


@dataclass(frozen=True)
class SeedSummary:
    """One metric over the seeds of one group of jobs."""

    n: int
    """Seeds (jobs) with a value."""
    mean: float
    """Mean over seeds (for rates: the pooled rate, successes / trials)."""
    std: float
    """Sample standard deviation over seeds (0 for one seed)."""
    median: float
    """Median over seeds."""
    q25: float
    """First quartile over seeds."""
    q75: float
    """Third quartile over seeds."""
    ci95_low: float
    """Lower end of the 95 % interval (NaN where undefined: one seed of a continuous metric)."""
    ci95_high: float
    """Upper end of the 95 % interval."""
    interval: str
    """How the interval was made: ``bootstrap``, ``wilson`` or ``none``."""

    @property
    def iqr(self) -> float:
        """Interquartile range."""
        return self.q75 - self.q25

    def metrics(self, name: str) -> dict[str, float]:
        """MLflow metrics ``<name>/n``, ``/mean``, ``/std``, ``/median``, ``/iqr``, ``/ci95_low``, ``/ci95_high``."""
        values = {
            "n": self.n,
            "mean": self.mean,
            "std": self.std,
            "median": self.median,
            "iqr": self.iqr,
            "ci95_low": self.ci95_low,
            "ci95_high": self.ci95_high,
        }
        return {f"{name}/{k}": float(v) for k, v in values.items()}

    def as_dict(self) -> dict[str, object]:
        """Plain data (JSON)."""
        return {**asdict(self), "iqr": self.iqr}


def _spread(values: np.ndarray) -> tuple[float, float, float, float]:
    std = float(values.std(ddof=1)) if len(values) > 1 else 0.0
    q25, median, q75 = (float(q) for q in np.percentile(values, [25, 50, 75]))
    return std, median, q25, q75


def summarize(values: Sequence[float], *, resamples: int = 9999, seed: int = 0) -> SeedSummary:
    """Summary of a continuous metric over seeds, with a bootstrap interval of the mean.

    Args:
        values: one value per seed; NaNs are dropped.
        resamples: bootstrap resamples.
        seed: the bootstrap's random seed (the summary is reproducible).
    """
    from scipy import stats

    x = np.asarray([v for v in values if not math.isnan(v)], dtype=float)
    if len(x) == 0:
        raise ValueError("no values to summarise")
    std, median, q25, q75 = _spread(x)
    mean = float(x.mean())
    if len(x) < 2:
        return SeedSummary(1, mean, std, median, q25, q75, math.nan, math.nan, "none")
    if np.ptp(x) == 0.0:
        return SeedSummary(len(x), mean, std, median, q25, q75, mean, mean, "bootstrap")
    low = high = math.nan
    for method in ("BCa", "percentile"):
        ci = stats.bootstrap(
            (x,),
            np.mean,
            confidence_level=CONFIDENCE,
            n_resamples=resamples,
            method=method,
            rng=np.random.default_rng(seed),
        ).confidence_interval
        low, high = float(ci.low), float(ci.high)
        if math.isfinite(low) and math.isfinite(high):
            break
    return SeedSummary(len(x), mean, std, median, q25, q75, low, high, "bootstrap")


def summarize_rate(rates: Sequence[float], trials: Sequence[int]) -> SeedSummary:
    """Summary of a success rate over seeds: the pooled rate and its Wilson interval.

    Args:
        rates: each seed's success rate, in [0, 1].
        trials: each seed's number of trials (episodes, missions).
    """
    if len(rates) != len(trials) or not rates:
        raise ValueError("one trial count per rate, at least one rate")
    successes = [round(r * t) for r, t in zip(rates, trials, strict=True)]
    total = int(sum(trials))
    std, median, q25, q75 = _spread(np.asarray(rates, dtype=float))
    low, high = wilson_interval(int(sum(successes)), total, CONFIDENCE)
    return SeedSummary(
        len(rates), sum(successes) / total, std, median, q25, q75, low, high, "wilson"
    )
