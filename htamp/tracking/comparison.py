"""What a sweep run carries: one row per job with the stages' headline metrics, and the
statistics over seeds of every group of jobs that differ only in ``seed``."""

from __future__ import annotations

import json
import math
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from mlflow.tracking import MlflowClient

from htamp import atomic
from htamp.stats.seeds import SeedSummary, summarize, summarize_rate

#: Metrics compared across the jobs of a sweep, in table order.
HEADLINE = (
    "hover/eval/success_rate",
    "hover/eval/final_error_m",
    "hover/eval/payload_success_rate",
    "hover/eval/payload_final_error_m",
    "track/eval/rmse_m",
    "track/eval/rmse_phases_m",
    "hover/train/wall_s",
    "motion/train/wall_s",
    "motion/peak_rss_mb",
    "uncertainty/p_pick",
    "uncertainty/p_collision",
    "task/vi/optimal_return",
    "task/dqn/greedy_return",
    "task/dqn/optimality_gap",
    "task/dqn/success_rate",
    "mission/success_rate",
    "mission/steps",
    "mission/collisions",
)

#: Success rates counted over trials, and the param that says how many trials each job flew:
#: their interval over seeds is Wilson's over the pooled counts.
RATE_TRIALS = {
    "hover/eval/success_rate": "motion.eval.hover_episodes",
    "hover/eval/payload_success_rate": "motion.eval.hover_episodes",
    "mission/success_rate": "mission.missions",
}


@dataclass
class JobRow:
    """One job of a sweep."""

    overrides: list[str]
    """The job's command-line overrides (``seed=1``, ``stages=[task]``, ...)."""
    status: str
    """The job run's final status."""
    metrics: dict[str, float] = field(default_factory=dict)
    """Headline metrics of its stage runs (last value)."""
    trials: dict[str, int] = field(default_factory=dict)
    """Trials behind each success rate in ``metrics`` (see :data:`RATE_TRIALS`)."""
    run_id: str = ""
    """The job's MLflow run id."""

    @property
    def label(self) -> str:
        """The overrides, space-separated (``(defaults)`` for none)."""
        return " ".join(self.overrides) or "(defaults)"

    @property
    def group(self) -> str:
        """The overrides less ``seed``: jobs with the same group differ only in their seed."""
        return " ".join(o for o in self.overrides if not re.match(r"^\+*seed=", o)) or "(defaults)"


@dataclass(frozen=True)
class GroupStat:
    """One metric over the seeds of one group."""

    group: str
    """The group's overrides (less ``seed``)."""
    metric: str
    """Metric name."""
    summary: SeedSummary
    """Its statistics over the group's finished jobs."""
    failed: int
    """Jobs of the group that did not finish (not in the summary)."""


def _children(client: MlflowClient, run_id: str) -> list:
    """Runs nested directly under ``run_id``, in any experiment, oldest first."""
    experiments = [e.experiment_id for e in client.search_experiments()]
    found = client.search_runs(experiments, f"tags.`mlflow.parentRunId` = '{run_id}'")
    return sorted(found, key=lambda r: r.info.start_time)


def _overrides(job) -> list[str]:
    raw = job.data.tags.get("htamp.overrides_json")
    if raw:
        return list(json.loads(raw))
    return (job.data.tags.get("htamp.overrides") or "").split()


def sweep_rows(client: MlflowClient, sweep_run_id: str, extra: Sequence[str] = ()) -> list[JobRow]:
    """One row per job of the sweep: its overrides, status, and the headline metrics and
    ``extra`` ones its stages logged."""
    wanted = set(HEADLINE) | set(extra)
    rows = []
    for job in _children(client, sweep_run_id):
        row = JobRow(_overrides(job), job.info.status, run_id=job.info.run_id)
        for stage in _children(client, job.info.run_id):
            row.metrics.update({k: v for k, v in stage.data.metrics.items() if k in wanted})
        for metric, param in RATE_TRIALS.items():
            if metric in row.metrics and param in job.data.params:
                row.trials[metric] = int(job.data.params[param])
        rows.append(row)
    return rows


def _columns(rows: list[JobRow]) -> list[str]:
    """The metrics any row has: the headline ones in their order, then the others by name."""
    present = {m for r in rows for m in r.metrics}
    return [m for m in HEADLINE if m in present] + sorted(present - set(HEADLINE))


def seed_statistics(rows: list[JobRow]) -> list[GroupStat]:
    """Each headline metric over the finished jobs of each group (jobs equal but for ``seed``)."""
    groups: dict[str, list[JobRow]] = {}
    for row in rows:
        groups.setdefault(row.group, []).append(row)
    out = []
    for group, members in groups.items():
        done = [r for r in members if r.status == "FINISHED"]
        for metric in _columns(rows):
            have = [r for r in done if metric in r.metrics and not math.isnan(r.metrics[metric])]
            if not have:
                continue
            values = [r.metrics[metric] for r in have]
            if metric in RATE_TRIALS and all(metric in r.trials for r in have):
                summary = summarize_rate(values, [r.trials[metric] for r in have])
            else:
                summary = summarize(values)
            out.append(GroupStat(group, metric, summary, len(members) - len(done)))
    return out


def varying(labels: Sequence[str]) -> dict[str, str]:
    """Each label (space-separated overrides) -> its overrides less those all labels share."""
    tokens = {label: label.split() for label in dict.fromkeys(labels)}
    shared = set.intersection(*(set(t) for t in tokens.values())) if len(tokens) > 1 else set()
    return {
        label: " ".join(t for t in ts if t not in shared) or "(defaults)"
        for label, ts in tokens.items()
    }


def _metric_prefix(label: str) -> str:
    """A label as an MLflow metric-name prefix (letters, digits, ``_ - . :``; ``=`` -> ``:``)."""
    return re.sub(r"[^\w.\-:]+", "_", label.replace("=", ":")).strip("_")


def statistics_metrics(stats: list[GroupStat]) -> dict[str, float]:
    """The sweep run's metrics: ``<metric>/mean`` ... for one group; when the sweep has
    several, ``<what the group varies>/<metric>/mean`` (``scenario:paper_setting_b/...``)."""
    short = varying([s.group for s in stats])
    several = len(short) > 1
    out: dict[str, float] = {}
    for s in stats:
        name = f"{_metric_prefix(short[s.group])}/{s.metric}" if several else s.metric
        out.update(s.summary.metrics(name))
    return out


def _fmt(value: float) -> str:
    return "-" if math.isnan(value) else f"{value:.4g}"


def comparison_markdown(rows: list[JobRow], stats: list[GroupStat]) -> str:
    """``sweep_comparison.md``: the jobs' table, then the statistics over seeds."""
    columns = _columns(rows)
    lines = ["| job | status | " + " | ".join(columns) + " |", "|---|---|" + "---|" * len(columns)]
    for r in rows:
        cells = [_fmt(r.metrics[c]) if c in r.metrics else "" for c in columns]
        lines.append(f"| {r.label} | {r.status} | " + " | ".join(cells) + " |")
    if stats:
        lines += [
            "",
            "## Over seeds",
            "",
            "Finished jobs of each group (jobs equal but for `seed`); 95 % intervals: bootstrap "
            "of the mean, or Wilson over the pooled counts for success rates.",
            "",
            "| group | metric | n | mean | std | median | IQR | 95 % CI | interval | not finished |",
            "|---|---|---:|---:|---:|---:|---:|---|---|---:|",
        ]
        for s in stats:
            m = s.summary
            lines.append(
                f"| {s.group} | {s.metric} | {m.n} | {_fmt(m.mean)} | {_fmt(m.std)} | "
                f"{_fmt(m.median)} | {_fmt(m.iqr)} | [{_fmt(m.ci95_low)}, {_fmt(m.ci95_high)}] | "
                f"{m.interval} | {s.failed} |"
            )
    return "\n".join(lines) + "\n"


def write_comparison(rows: list[JobRow], stats: list[GroupStat], out_dir: Path) -> list[Path]:
    """``sweep_comparison.md`` and ``sweep_statistics.json``; with metrics, the plots
    ``sweep_comparison.png`` (per job) and ``sweep_seeds.png`` (over seeds, with intervals)."""
    from htamp.viz.sweep_plots import plot_jobs, plot_seed_statistics

    out_dir.mkdir(parents=True, exist_ok=True)
    table = out_dir / "sweep_comparison.md"
    atomic.write_text(table, comparison_markdown(rows, stats))
    data = out_dir / "sweep_statistics.json"
    entries = [
        {"group": s.group, "metric": s.metric, "not_finished": s.failed, **s.summary.as_dict()}
        for s in stats
    ]
    plain = [
        {k: None if isinstance(v, float) and math.isnan(v) else v for k, v in e.items()}
        for e in entries
    ]
    atomic.write_json(data, plain)
    written = [table, data]
    columns = _columns(rows)
    if columns:
        short = varying([r.label for r in rows])
        written.append(
            plot_jobs(
                [short[r.label] for r in rows],
                [r.metrics for r in rows],
                columns,
                out_dir / "sweep_comparison.png",
            )
        )
    if stats:
        short = varying([s.group for s in stats])
        points = [
            (short[r.group], r.metrics) for r in rows if r.status == "FINISHED" and r.group in short
        ]
        written.append(
            plot_seed_statistics(
                [(short[s.group], s.metric, s.summary) for s in stats],
                points,
                out_dir / "sweep_seeds.png",
            )
        )
    return written
