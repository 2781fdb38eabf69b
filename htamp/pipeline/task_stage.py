"""The ``task`` stage: the MMDP solved exactly, the DQN trained and compared with it."""

from __future__ import annotations

import json

from htamp.config.store import typed_group
from htamp.config.task import UncertaintyKind
from htamp.pipeline.context import StageContext, UserError


def run_task_stage(ctx: StageContext) -> None:
    """Solve and learn the scenario's task level; record metrics, plot, rollout, weights.

    With ``uncertainty=measured`` the success probabilities are first estimated by flying
    the motion policy (or the PID baseline) on this scenario's geometry.
    """
    from htamp.task.solve import run_task_planning

    task = typed_group(ctx.cfg, "task")
    uncertainty = typed_group(ctx.cfg, "uncertainty")
    if uncertainty.kind == UncertaintyKind.measured and "uncertainty" not in ctx.results:
        from htamp.mission.stage import measure_uncertainty

        ctx.results["uncertainty"] = measure_uncertainty(ctx)
    result = run_task_planning(
        ctx.scenario,
        task,
        uncertainty,
        ctx.seed,
        ctx.out_dir,
        on_metrics=ctx.recorder.log_metrics,
        progress=ctx.progress,
        measured=ctx.results.get("uncertainty"),
    )
    info = {k: v for k, v in result["info"].items() if not isinstance(v, dict)}
    ctx.recorder.log_params({"info": info})
    ctx.results["task"] = result


def restore_task_stage(ctx: StageContext) -> None:
    """Put the result of a finished task stage, read back from ``ctx.out_dir``, into
    ``ctx.results["task"]`` (a resume does this for a stage that finished before)."""
    from htamp.task.solve import PLOT_FILE, ROLLOUT_FILE, SUMMARY_FILE, WEIGHTS_FILE

    files = {"plot": PLOT_FILE, "rollout": ROLLOUT_FILE, "weights": WEIGHTS_FILE}
    try:
        summary = json.loads((ctx.out_dir / SUMMARY_FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError) as err:
        raise UserError(f"resume: the finished task stage's summary is unreadable: {err}") from err
    ctx.results["task"] = {
        "metrics": summary["metrics"],
        "info": summary["info"],
        "artifacts": {
            **{k: ctx.out_dir / f for k, f in files.items()},
            "summary": ctx.out_dir / SUMMARY_FILE,
        },
    }
