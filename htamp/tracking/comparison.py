"""The comparison a sweep run carries: one row per job, the stages' headline metrics."""

from __future__ import annotations

from pathlib import Path

from mlflow.tracking import MlflowClient

#: Metrics compared across the jobs of a sweep, in table order.
HEADLINE = ("hover/eval/success_rate", "track/eval/rmse_m", "uncertainty/p_pick",
            "uncertainty/p_collision", "task/vi/optimal_return", "task/dqn/greedy_return",
            "task/dqn/optimality_gap", "mission/success_rate", "mission/collisions")


def _children(client: MlflowClient, run_id: str) -> list:
    """Runs nested directly under ``run_id``, in any experiment, oldest first."""
    experiments = [e.experiment_id for e in client.search_experiments()]
    found = client.search_runs(experiments, f"tags.`mlflow.parentRunId` = '{run_id}'")
    return sorted(found, key=lambda r: r.info.start_time)


def sweep_rows(client: MlflowClient, sweep_run_id: str) -> list[dict[str, object]]:
    """One dict per job of the sweep: its overrides, status and headline metrics."""
    rows = []
    for job in _children(client, sweep_run_id):
        row: dict[str, object] = {"job": job.data.tags.get("htamp.overrides", job.info.run_name),
                                  "status": job.info.status}
        for stage in _children(client, job.info.run_id):
            row.update({k: v for k, v in stage.data.metrics.items() if k in HEADLINE})
        rows.append(row)
    return rows


def _short_labels(rows: list[dict[str, object]]) -> list[str]:
    """Each job's overrides less those every job shares: what the sweep varied."""
    tokens = [str(r["job"] or "").split() for r in rows]
    shared = set.intersection(*(set(t) for t in tokens)) if len(tokens) > 1 else set()
    return [" ".join(t for t in ts if t not in shared) or "(defaults)" for ts in tokens]


def write_comparison(rows: list[dict[str, object]], out_dir: Path) -> list[Path]:
    """``sweep_comparison.md`` (a table) and, when any job has metrics, ``sweep_comparison.png``."""
    out_dir.mkdir(parents=True, exist_ok=True)
    columns = [m for m in HEADLINE if any(m in r for r in rows)]
    lines = ["| job | status | " + " | ".join(columns) + " |", "|---|---|" + "---|" * len(columns)]
    for r in rows:
        cells = [f"{r[c]:.4g}" if c in r else "" for c in columns]
        lines.append(f"| {r['job'] or '(defaults)'} | {r['status']} | " + " | ".join(cells) + " |")
    table = out_dir / "sweep_comparison.md"
    table.write_text("\n".join(lines) + "\n")
    written = [table]
    if columns:
        from htamp.viz.figure import new_figure, save_figure

        fig = new_figure((3.2 * len(columns), 3.4), dpi=110)
        for i, metric in enumerate(columns):
            ax = fig.add_subplot(1, len(columns), i + 1)
            labels = _short_labels(rows)
            ax.barh(range(len(rows)), [float(r.get(metric, float("nan"))) for r in rows])
            ax.set_yticks(range(len(rows)), labels if i == 0 else [""] * len(rows), fontsize=7)
            ax.set_title(metric, fontsize=8)
        written.append(save_figure(fig, out_dir / "sweep_comparison.png"))
    return written
