"""The sweep run's statistics over seeds, from synthetic job rows with known values."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from htamp.stats.rates import wilson_interval
from htamp.tracking.comparison import JobRow, seed_statistics, statistics_metrics, write_comparison
from htamp.tracking.sweep import best_job


def _rows() -> list[JobRow]:
    rows = []
    for scenario, offset in (("paper_setting_a", 0.0), ("paper_setting_b", 1.0)):
        for seed, (rmse, hover) in enumerate([(0.1, 1.0), (0.2, 0.98), (0.3, 0.96)]):
            rows.append(
                JobRow(
                    [f"scenario={scenario}", f"seed={seed}", "stages=[motion]"],
                    "FINISHED",
                    {"track/eval/rmse_m": rmse + offset, "hover/eval/success_rate": hover},
                    {"hover/eval/success_rate": 100},
                    run_id=f"{scenario}-{seed}",
                )
            )
    rows.append(
        JobRow(
            ["scenario=paper_setting_b", "seed=3", "stages=[motion]"],
            "FAILED",
            {"track/eval/rmse_m": 99.0},
        )
    )
    return rows


def test_groups_are_jobs_equal_but_for_the_seed() -> None:
    stats = {(s.group, s.metric): s for s in seed_statistics(_rows())}
    a = stats[("scenario=paper_setting_a stages=[motion]", "track/eval/rmse_m")]
    b = stats[("scenario=paper_setting_b stages=[motion]", "track/eval/rmse_m")]
    assert a.summary.n == b.summary.n == 3  # the failed job is left out, and counted
    assert (a.failed, b.failed) == (0, 1)
    assert a.summary.mean == pytest.approx(0.2) and b.summary.mean == pytest.approx(1.2)
    assert a.summary.median == pytest.approx(0.2) and a.summary.std == pytest.approx(0.1)
    assert a.summary.ci95_low < 0.2 < a.summary.ci95_high
    rate = stats[("scenario=paper_setting_a stages=[motion]", "hover/eval/success_rate")].summary
    assert rate.interval == "wilson" and rate.mean == pytest.approx(294 / 300)
    assert (rate.ci95_low, rate.ci95_high) == pytest.approx(wilson_interval(294, 300))


def test_metric_names_for_one_group_and_for_several() -> None:
    one = [r for r in _rows() if "scenario=paper_setting_a" in r.overrides]
    metrics = statistics_metrics(seed_statistics(one))
    assert metrics["track/eval/rmse_m/mean"] == pytest.approx(0.2)
    assert metrics["track/eval/rmse_m/n"] == 3
    assert {
        "track/eval/rmse_m/ci95_low",
        "track/eval/rmse_m/ci95_high",
        "track/eval/rmse_m/median",
        "hover/eval/success_rate/ci95_low",
    } <= set(metrics)
    several = statistics_metrics(seed_statistics(_rows()))
    assert several["scenario:paper_setting_b/track/eval/rmse_m/mean"] == pytest.approx(1.2)


def test_written_table_json_and_plots(tmp_path: Path) -> None:
    rows = _rows()
    paths = write_comparison(rows, seed_statistics(rows), tmp_path)
    assert {p.name for p in paths} == {
        "sweep_comparison.md",
        "sweep_statistics.json",
        "sweep_comparison.png",
        "sweep_seeds.png",
    }
    table = (tmp_path / "sweep_comparison.md").read_text()
    assert (
        "## Over seeds" in table
        and "| scenario=paper_setting_a stages=[motion] | track/eval/rmse_m | 3 | 0.2 |" in table
    )
    data = json.loads((tmp_path / "sweep_statistics.json").read_text())
    assert len(data) == 4 and all(d["n"] == 3 for d in data)


def test_best_job_follows_the_objective_direction() -> None:
    rows = _rows()
    assert best_job(rows, "track/eval/rmse_m", "minimize").run_id == "paper_setting_a-0"
    assert (
        best_job(rows, "track/eval/rmse_m", "maximize").run_id == "paper_setting_b-2"
    )  # not the failed 99
    assert best_job(rows, None, "minimize") is None
    assert best_job(rows, "no/such/metric", "minimize") is None


def test_one_table_of_learners_has_their_hover_time_memory_and_payload_rates() -> None:
    """A sweep over ``motion=...`` compares what bench/bench_motion.py's rows do: the time
    to pass the hover stage, the curriculum's, the peak memory, and the payload hover
    success as a rate (Wilson over the pooled episodes)."""
    rows = [
        JobRow(
            [f"motion={algo}", f"seed={seed}"],
            "FINISHED",
            {
                "hover/train/wall_s": 60.0 + 10 * seed + (40 if algo == "ddpg" else 0),
                "motion/train/wall_s": 400.0 + seed,
                "motion/peak_rss_mb": 800.0,
                "hover/eval/payload_success_rate": 0.99,
                "hover/eval/success_rate": 1.0,
            },
            {"hover/eval/success_rate": 100, "hover/eval/payload_success_rate": 100},
        )
        for algo in ("ddpg", "apg")
        for seed in range(3)
    ]
    stats = {(s.group, s.metric): s.summary for s in seed_statistics(rows)}
    assert stats[("motion=ddpg", "hover/train/wall_s")].median == pytest.approx(110.0)
    assert stats[("motion=apg", "hover/train/wall_s")].median == pytest.approx(70.0)
    payload = stats[("motion=apg", "hover/eval/payload_success_rate")]
    assert payload.interval == "wilson"
    assert (payload.ci95_low, payload.ci95_high) == pytest.approx(wilson_interval(297, 300))
    metrics = [m for (group, m) in stats if group == "motion=apg"]
    assert metrics == [
        "hover/eval/success_rate",
        "hover/eval/payload_success_rate",
        "hover/train/wall_s",
        "motion/train/wall_s",
        "motion/peak_rss_mb",
    ]
