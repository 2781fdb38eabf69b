"""Statistics over seeds: known means and intervals on synthetic values and counts."""

from __future__ import annotations

import math

import numpy as np
import pytest

from htamp.stats.rates import wilson_interval
from htamp.stats.seeds import summarize, summarize_rate


def test_continuous_summary_has_the_sample_statistics() -> None:
    values = [0.136, 0.252, 0.336, 0.2, 0.3]
    s = summarize(values)
    assert s.n == 5
    assert s.mean == pytest.approx(np.mean(values))
    assert s.std == pytest.approx(np.std(values, ddof=1))
    assert s.median == pytest.approx(0.252)
    assert s.iqr == pytest.approx(0.3 - 0.2)
    assert s.ci95_low < s.mean < s.ci95_high
    assert min(values) <= s.ci95_low and s.ci95_high <= max(
        values
    )  # a mean's interval lies inside the data
    assert s.interval == "bootstrap"
    assert summarize(values) == s  # seeded: the same interval every time


def test_bootstrap_interval_covers_the_true_mean_at_about_the_stated_rate() -> None:
    rng = np.random.default_rng(0)
    covered = 0
    for trial in range(200):
        x = rng.normal(1.0, 0.5, size=20)
        s = summarize(x, resamples=999, seed=trial)
        covered += s.ci95_low <= 1.0 <= s.ci95_high
    assert 0.88 <= covered / 200 <= 0.99


def test_interval_shrinks_with_more_seeds() -> None:
    rng = np.random.default_rng(1)
    few = summarize(rng.normal(0, 1, 5))
    many = summarize(rng.normal(0, 1, 80))
    assert (many.ci95_high - many.ci95_low) < (few.ci95_high - few.ci95_low)


def test_one_seed_has_no_interval_and_equal_seeds_a_point() -> None:
    one = summarize([0.3])
    assert one.n == 1 and one.std == 0.0 and math.isnan(one.ci95_low) and one.interval == "none"
    same = summarize([2.0, 2.0, 2.0])
    assert (same.ci95_low, same.ci95_high) == (2.0, 2.0)
    with pytest.raises(ValueError):
        summarize([float("nan")])


def test_rates_pool_their_counts_into_a_wilson_interval() -> None:
    s = summarize_rate([1.0, 0.99, 0.97], [100, 100, 100])
    assert s.mean == pytest.approx(296 / 300)
    assert (s.ci95_low, s.ci95_high) == pytest.approx(wilson_interval(296, 300))
    assert s.median == pytest.approx(0.99) and s.interval == "wilson"
    # the pooled interval is narrower than one seed's
    lo, hi = wilson_interval(99, 100)
    assert s.ci95_high - s.ci95_low < hi - lo
    metrics = s.metrics("hover/eval/success_rate")
    assert set(metrics) == {
        f"hover/eval/success_rate/{k}"
        for k in ("n", "mean", "std", "median", "iqr", "ci95_low", "ci95_high")
    }
    with pytest.raises(ValueError):
        summarize_rate([0.5], [10, 10])
