"""A Hydra callback that puts one MLflow sweep run above the jobs of a multirun.

The run is created once in the launching process before any job starts (which also
creates the store, so parallel jobs do not race on a schema migration), and its id is
written into the sweep directory, where every job, in whatever process or host,
finds it. Jobs mark it FAILED when they fail; the end of the multirun finishes it, with
the comparison of its jobs, the statistics over seeds of every group of jobs that differ
only in ``seed``, and the best job by ``objective.metric`` when one is set.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.experimental.callback import Callback
from omegaconf import DictConfig

from htamp import atomic
from htamp.tracking.provenance import git_tags, owner_tags

if TYPE_CHECKING:
    from htamp.tracking.comparison import GroupStat, JobRow

# mlflow (seconds to import) loads only when a sweep records: Hydra builds this callback
# for every invocation, dry runs and refused inputs included.

SWEEP_ID_FILE = "mlflow_sweep_run_id"
#: The sweep's closing summary, beside its comparison.
SUMMARY_FILE = "sweep_summary.txt"
#: Experiment for sweeps whose jobs span several scenarios.
MIXED_EXPERIMENT = "htamp-sweeps"


def sweep_experiment(config: DictConfig) -> str:
    """The sweep run's experiment: the scenario's, unless the sweep varies the scenario."""
    overrides = OverridesParser.create().parse_overrides(list(config.hydra.overrides.task))
    if any(o.key_or_group == "scenario" and o.is_sweep_override() for o in overrides):
        return MIXED_EXPERIMENT
    return str(config.scenario.name)


def read_sweep_run_id(sweep_dir: str | Path) -> str | None:
    """The sweep run id a multirun's callback left in ``sweep_dir``, if any."""
    path = Path(sweep_dir) / SWEEP_ID_FILE
    return path.read_text().strip() if path.is_file() else None


#: The sweep run this process leads, while its multirun runs: (tracking, recorder).
_ACTIVE: list = []


def end_active_sweep(status: str = "KILLED", grace_s: float = 3.0) -> None:
    """End the sweep run this process leads (the multirun was interrupted): mark it
    ``status``; after ``grace_s`` for jobs that end themselves, runs whose process died
    with the sweep are reconciled (FAILED, with the reason)."""
    import time

    while _ACTIVE:
        tracking, run = _ACTIVE.pop()
        tracking.client.set_terminated(run.run_id, status)
        time.sleep(grace_s)
        tracking.reconcile()


class SweepRunCallback(Callback):
    """Creates and ends the sweep run of a multirun."""

    def __init__(self) -> None:
        self.run: Any = None
        self.tracking: Any = None

    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        if not config.tracking.enabled or config.get("dry_run"):
            return
        from htamp.tracking.runs import open_tracking

        self.tracking = open_tracking(True, config.tracking.uri, config.tracking.artifact_root)
        self.tracking.reconcile()
        sweep_dir = Path(config.hydra.sweep.dir)
        overrides = list(config.hydra.overrides.task)
        self.run = self.tracking.start_run(
            sweep_experiment(config),
            f"sweep {sweep_dir.name}",
            tags={
                "htamp.stage": "sweep",
                "htamp.scenario": config.scenario.name,
                "htamp.sweep": " ".join(overrides),
                **owner_tags(),
                **git_tags(),
            },
        )
        _ACTIVE.append((self.tracking, self.run))
        self.run.log_params({"sweep.overrides": " ".join(overrides), "sweep.dir": str(sweep_dir)})
        sweep_dir.mkdir(parents=True, exist_ok=True)
        atomic.write_text(sweep_dir / SWEEP_ID_FILE, self.run.run_id)

    def on_multirun_end(self, config: DictConfig, **kwargs: Any) -> None:
        if self.run is None:
            return
        final = "FAILED"  # unless the summary below is recorded in full
        try:
            summary = self._summarise(config)
            status = self.tracking.status(self.run.run_id)
            final = "FINISHED" if status == "RUNNING" else status
        finally:
            self.run.end(final)
            _ACTIVE.clear()
        print(summary, flush=True)

    def _summarise(self, config: DictConfig) -> str:
        """Log the sweep's files, its statistics over seeds and its best job; returns the
        closing summary (also logged as ``sweep_summary.txt``)."""
        from htamp.tracking.comparison import (
            seed_statistics,
            statistics_metrics,
            sweep_rows,
            write_comparison,
        )

        sweep_dir = Path(config.hydra.sweep.dir)
        multirun_yaml = sweep_dir / "multirun.yaml"
        if multirun_yaml.is_file():
            self.run.log_artifact(multirun_yaml, ".hydra")
        for extra in ("optimization_results.yaml",):  # Optuna's record of the best trial
            if (sweep_dir / extra).is_file():
                self.run.log_artifact(sweep_dir / extra)
        objective = config.get("objective", {}) or {}
        wanted = [objective["metric"]] if objective.get("metric") else []
        rows = sweep_rows(self.tracking.client, self.run.run_id, wanted)
        stats = seed_statistics(rows)
        self.run.log_metrics(statistics_metrics(stats))
        best = best_job(rows, objective.get("metric"), str(objective.get("direction", "minimize")))
        if best is not None:
            self.run.set_tags({"htamp.best_job": best.label, "htamp.best_run_id": best.run_id})
            self.run.log_metrics({"objective/best_value": best.metrics[objective["metric"]]})
        files = write_comparison(rows, stats, sweep_dir / "comparison")
        for path in files:
            self.run.log_artifact(path)
        experiment = self.tracking.experiment_id(sweep_experiment(config))
        summary = sweep_summary(
            rows, stats, files[0], self.tracking.uri, experiment, self.run.run_id
        )
        atomic.write_text(sweep_dir / "comparison" / SUMMARY_FILE, summary + "\n")
        self.run.log_artifact(sweep_dir / "comparison" / SUMMARY_FILE)
        return summary


def sweep_summary(
    rows: list[JobRow],
    stats: list[GroupStat],
    table: Path,
    uri: str,
    experiment_id: str,
    run_id: str,
    max_lines: int = 12,
) -> str:
    """What the end of a sweep prints: its jobs, each metric over seeds (median, IQR, 95 %
    interval; the first ``max_lines``, the comparison table has all), where to look."""
    from htamp.tracking.comparison import varying
    from htamp.tracking.locations import where_to_look

    done = sum(r.status == "FINISHED" for r in rows)
    lines = [f"htamp sweep: {len(rows)} jobs, {done} finished, {len(rows) - done} not"]
    short = varying([s.group for s in stats]) if len({s.group for s in stats}) > 1 else {}
    for s in stats[:max_lines]:
        m = s.summary
        where = f"{short[s.group]}: " if short else ""
        if m.n == 1:
            lines.append(f"  {where}{s.metric}  {m.median:.4g} (1 seed)")
            continue
        lines.append(
            f"  {where}{s.metric}  median {m.median:.4g} (IQR {m.q25:.4g}-{m.q75:.4g}), "
            f"95 % CI [{m.ci95_low:.4g}, {m.ci95_high:.4g}] over {m.n} seeds"
        )
    if len(stats) > max_lines:
        lines.append(f"  ... {len(stats) - max_lines} more in the comparison")
    lines.append(f"  comparison  {table}")
    lines.append(f"  MLflow      sweep run {run_id} in {uri}")
    lines.append(f"  to look     {where_to_look(uri, experiment_id, run_id)}")
    return "\n".join(lines)


def best_job(rows: list[JobRow], metric: str | None, direction: str) -> JobRow | None:
    """The finished job with the best value of ``metric`` (None without one)."""
    if not metric:
        return None
    have = [
        r
        for r in rows
        if r.status == "FINISHED" and metric in r.metrics and not math.isnan(r.metrics[metric])
    ]
    if not have:
        return None
    sign = -1.0 if str(direction).endswith("maximize") else 1.0
    return min(have, key=lambda r: sign * r.metrics[metric])


def fail_sweep(config: DictConfig) -> None:
    """Mark the current multirun's sweep run FAILED (a job hit an error)."""
    from hydra.core.hydra_config import HydraConfig
    from hydra.types import RunMode

    if not HydraConfig.initialized() or not config.tracking.enabled:
        return
    hc = HydraConfig.get()
    run_id = read_sweep_run_id(hc.sweep.dir) if hc.mode == RunMode.MULTIRUN else None
    if run_id:
        from htamp.tracking.runs import open_tracking

        tracking = open_tracking(
            True, config.tracking.uri, config.tracking.artifact_root, base=Path(hc.runtime.cwd)
        )
        assert tracking is not None  # enabled
        tracking.client.set_terminated(run_id, "FAILED")
