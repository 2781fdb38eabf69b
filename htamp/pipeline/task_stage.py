"""The ``task`` stage: the MMDP solved exactly, the DQN trained and compared with it."""

from __future__ import annotations

from htamp.config.store import typed_group
from htamp.pipeline.context import StageContext


def run_task_stage(ctx: StageContext) -> None:
    """Solve and learn the scenario's task level; record metrics, plot, rollout, weights.

    Uses the motion level's measured probabilities when an earlier stage left them in
    ``ctx.results["uncertainty"]``.
    """
    from htamp.plan.task_stage import run_task_planning

    task = typed_group(ctx.cfg, "task")
    uncertainty = typed_group(ctx.cfg, "uncertainty")
    result = run_task_planning(
        ctx.scenario, task, uncertainty, ctx.seed, ctx.out_dir,
        on_metrics=ctx.recorder.log_metrics, progress=ctx.progress,
        measured=ctx.results.get("uncertainty"),
    )
    info = {k: v for k, v in result["info"].items() if not isinstance(v, dict)}
    ctx.recorder.log_params({"info": info})
    ctx.results["task"] = result
