"""The ``uncertainty`` stage: the task model's probabilities measured by flying.

It runs before the task stage when ``uncertainty=measured`` (or when listed in
``stages``): the controller of ``mission.controller`` flies this scenario's deliveries
in PyBullet (budget ``mission.estimate``, :mod:`htamp.mission.estimate`). The report goes
to ``uncertainty_measured.json`` in the stage's directory; the probabilities go to
``ctx.results.uncertainty``, where the task stage finds them.
"""

from __future__ import annotations

import json

from htamp import atomic
from htamp.config.task import TransitionProbabilities
from htamp.pipeline.context import StageContext, UserError
from htamp.pipeline.results import UncertaintyOutput
from htamp.pipeline.stages.world import warehouse_and_controller

REPORT_FILE = "uncertainty_measured.json"
"""The measured-uncertainty report, in the stage's directory."""


def _output(ctx: StageContext, probs: TransitionProbabilities) -> UncertaintyOutput:
    metrics = {"uncertainty/p_pick": probs.p_pick, "uncertainty/p_collision": probs.p_collision}
    return UncertaintyOutput(metrics, {"report": ctx.out_dir / REPORT_FILE}, probabilities=probs)


def run_uncertainty(ctx: StageContext) -> None:
    """Estimate p_pick, p_drop, p_move and p_collision by flying the controller.

    Raises:
        UserError: ``mission.controller=policy`` and no motion policy is available.
    """
    from htamp.mission.estimate import estimate_uncertainty

    w, controller, cfg = warehouse_and_controller(ctx)
    try:
        probs, report = estimate_uncertainty(w, controller, cfg, seed=ctx.seed)
    finally:
        w.close()
    ctx.out_dir.mkdir(parents=True, exist_ok=True)
    atomic.write_json(ctx.out_dir / REPORT_FILE, report)
    ctx.results.uncertainty = _output(ctx, probs)
    ctx.recorder.log_metrics(ctx.results.uncertainty.metrics, 0)


def restore_uncertainty(ctx: StageContext) -> None:
    """Put the probabilities of a finished uncertainty stage, read back from its report,
    into ``ctx.results.uncertainty`` (a resume does this for a stage that finished before)."""
    try:
        report = json.loads((ctx.out_dir / REPORT_FILE).read_text(encoding="utf-8"))
        probs = TransitionProbabilities(**report["probabilities"])
    except (OSError, ValueError, KeyError, TypeError) as err:
        raise UserError(
            f"resume: the finished uncertainty stage's report is unreadable: {err}"
        ) from err
    ctx.results.uncertainty = _output(ctx, probs)
