"""What an invocation tells its user at the end: headline numbers, runs, where to look.

Logged through the ``htamp`` logger, so it reaches the terminal (or the file stdout is
piped to) and Hydra's ``htamp.log`` in the run directory alike.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from htamp.tracking.locations import where_to_look

#: The few metrics a stage is summed up by (docs/architecture.md section 8's names), in this order.
HEADLINES: dict[str, tuple[str, ...]] = {
    "motion": ("hover/eval/success_rate", "hover/eval/final_error_m", "track/eval/rmse_m"),
    "uncertainty": ("uncertainty/p_pick", "uncertainty/p_collision"),
    "task": (
        "task/vi/optimal_return",
        "task/dqn/greedy_return",
        "task/dqn/optimality_gap",
        "task/dqn/success_rate",
    ),
    "mission": ("mission/success_rate", "mission/steps", "mission/collisions"),
    "export": (
        "export/onnx_max_abs_error",
        "export/c_max_abs_error",
        "export/mlflow_max_abs_error",
        "export/c_forward_us",
    ),
    "robustness": (
        "robustness/nominal/hover_success_rate",
        "robustness/all/hover_success_rate",
        "robustness/all/track_rmse_m",
    ),
}


@dataclass
class StageLine:
    """One stage in the summary."""

    name: str
    status: str
    """FINISHED (run now or restored by a resume), FAILED or KILLED."""
    metrics: dict[str, float] = field(default_factory=dict)
    run_id: str | None = None
    wall_s: float | None = None
    """Seconds it ran in this process (None: restored from an earlier one)."""


def duration(seconds: float) -> str:
    """``4 min 25 s``, ``38 s``, ``1 h 2 min``."""
    s = int(round(seconds))
    if s < 60:
        return f"{seconds:.1f} s" if seconds < 10 else f"{s} s"
    if s < 3600:
        return f"{s // 60} min {s % 60} s"
    return f"{s // 3600} h {s % 3600 // 60} min"


def headline(name: str, metrics: dict[str, float]) -> str:
    """``hover/eval/success_rate 1, track/eval/rmse_m 0.136``: the stage's headline metrics."""
    shown = [(k, metrics[k]) for k in HEADLINES.get(name, ()) if k in metrics]
    return ", ".join(f"{k} {v:.4g}" for k, v in shown) or "no headline metrics"


def closing_summary(
    title: str,
    status: str,
    wall_s: float,
    stages: list[StageLine],
    run_dir: Path,
    tracking: tuple[str, str, str] | None,
) -> str:
    """The lines printed when an invocation ends.

    Args:
        title: what ran (scenario and seed).
        status: the invocation's status.
        wall_s: its wall time in this process.
        stages: one line per stage, in order.
        run_dir: the run directory.
        tracking: (store URI, experiment id, invocation run id); None without tracking.
    """
    lines = [f"{title}: {status} in {duration(wall_s)}"]
    width = max((len(s.name) for s in stages), default=0)
    for s in stages:
        took = f" in {duration(s.wall_s)}" if s.wall_s is not None else " (restored)"
        run = f"; run {s.run_id}" if s.run_id else ""
        lines.append(
            f"  {s.name:<{width}}  {s.status.lower()}{took}: {headline(s.name, s.metrics)}{run}"
        )
    lines.append(f"  run directory  {run_dir}")
    if tracking is None:
        lines.append("  tracking       off (tracking=none)")
        return "\n".join(lines)
    uri, experiment_id, run_id = tracking
    lines.append(f"  MLflow         invocation run {run_id} in {uri}")
    lines.append(f"  to look        {where_to_look(uri, experiment_id, run_id)}")
    return "\n".join(lines)
