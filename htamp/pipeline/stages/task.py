"""The ``task`` stage: the MMDP solved exactly, the DQN trained and compared with it.

With ``uncertainty=measured`` it plans on the probabilities the uncertainty stage
measured just before it (``ctx.results.uncertainty``).
"""

from __future__ import annotations

from htamp.config.store import typed_group
from htamp.pipeline.context import StageContext
from htamp.pipeline.results import StageOutput


def run_task(ctx: StageContext) -> None:
    """Solve and learn the scenario's task level; record metrics, plot, rollout, weights."""
    from htamp.task.solve import run_task_planning

    measured = ctx.results.uncertainty
    result = run_task_planning(
        ctx.scenario,
        typed_group(ctx.cfg, "task"),
        typed_group(ctx.cfg, "uncertainty"),
        ctx.seed,
        ctx.out_dir,
        on_metrics=ctx.recorder.log_metrics,
        progress=ctx.progress,
        measured=measured.probabilities if measured is not None else None,
    )
    info = {k: v for k, v in result["info"].items() if not isinstance(v, dict)}
    ctx.recorder.log_params({"info": info})
    ctx.results.task = StageOutput(result["metrics"], result["artifacts"], result["info"])


def restore_task(ctx: StageContext) -> None:
    """Put the result of a finished task stage, read back from ``ctx.out_dir``, into
    ``ctx.results.task`` (a resume does this for a stage that finished before)."""
    from htamp.task.artifacts import ARTIFACT_FILES, SUMMARY_FILE

    summary = ctx.read_finished(SUMMARY_FILE)
    artifacts = {k: ctx.out_dir / f for k, f in ARTIFACT_FILES.items()}
    ctx.results.task = StageOutput(summary["metrics"], artifacts, summary["info"])
