"""The sweep's closing summary: one line per metric over seeds, short group labels."""

from __future__ import annotations

from pathlib import Path

from htamp.stats.seeds import SeedSummary
from htamp.tracking.comparison import GroupStat, JobRow
from htamp.tracking.sweep import sweep_summary


def _stat(group: str, n: int, median: float) -> GroupStat:
    summary = SeedSummary(
        n, median, 0.1, median, median - 0.1, median + 0.1, median - 0.2, median + 0.2, "bootstrap"
    )
    return GroupStat(group, "task/dqn/optimality_gap", summary, 0)


def test_groups_are_named_by_what_they_vary_and_one_seed_is_said_plainly() -> None:
    rows = [JobRow(["scenario=a", "stages=[task]"], "FINISHED"), JobRow(["scenario=b"], "FAILED")]
    stats = [_stat("scenario=a stages=[task]", 5, 0.25), _stat("scenario=b stages=[task]", 1, 0.5)]
    text = sweep_summary(rows, stats, Path("/x/sweep_comparison.md"), "http://h:5000", "2", "r1")
    lines = text.splitlines()
    assert lines[0] == "htamp sweep: 2 jobs, 1 finished, 1 not"
    assert lines[1] == (
        "  scenario=a: task/dqn/optimality_gap  median 0.25 (IQR 0.15-0.35), "
        "95 % CI [0.05, 0.45] over 5 seeds"
    )
    assert lines[2] == "  scenario=b: task/dqn/optimality_gap  0.5 (1 seed)"
    assert lines[-1] == "  to look     open http://h:5000/#/experiments/2/runs/r1"
