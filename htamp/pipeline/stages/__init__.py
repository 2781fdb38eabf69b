"""The pipeline's stages, in order, each a ``run`` and a ``restore`` on a StageContext.

One thin adapter per stage (:mod:`.motion`, :mod:`.uncertainty`, :mod:`.task`,
:mod:`.mission`, :mod:`.export`) reads its config groups, calls the layer that does the work
(:mod:`htamp.motion`, :mod:`htamp.mission`, :mod:`htamp.task`) and records what it
returns; those layers hold no pipeline code. Heavy imports (torch, PyBullet,
matplotlib) happen inside the adapters' functions, so that validation, dry runs and
``--help`` stay fast.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from htamp.pipeline.context import StageContext
from htamp.pipeline.stages.export import restore_export, run_export
from htamp.pipeline.stages.mission import restore_mission, run_mission
from htamp.pipeline.stages.motion import restore_motion, run_motion
from htamp.pipeline.stages.robustness import restore_robustness, run_robustness
from htamp.pipeline.stages.task import restore_task, run_task
from htamp.pipeline.stages.uncertainty import restore_uncertainty, run_uncertainty

StageFn = Callable[[StageContext], None]


@dataclass(frozen=True)
class PipelineStage:
    """One stage of the pipeline."""

    name: str
    """Its name in ``stages``, its run directory and its MLflow run's ``htamp.stage`` tag."""
    run: StageFn
    """Runs it, leaving its output in ``ctx.results``."""
    restore: StageFn
    """Puts the output of a finished run of it, read back from its directory, into
    ``ctx.results`` (a resume does this for the stages that finished before)."""


#: Every stage, by name, in pipeline order.
STAGES: dict[str, PipelineStage] = {
    s.name: s
    for s in (
        PipelineStage("motion", run_motion, restore_motion),
        PipelineStage("uncertainty", run_uncertainty, restore_uncertainty),
        PipelineStage("task", run_task, restore_task),
        PipelineStage("mission", run_mission, restore_mission),
        PipelineStage("export", run_export, restore_export),
        PipelineStage("robustness", run_robustness, restore_robustness),
    )
}


def stage_names(cfg) -> list[str]:
    """The invocation's stages, in order: ``stages`` as given, with the uncertainty stage
    just before the task stage when ``uncertainty=measured`` and it is not listed."""
    names = [str(getattr(s, "value", s)) for s in cfg.stages]
    kind = str(getattr(cfg.uncertainty.kind, "value", cfg.uncertainty.kind))
    if "task" in names and kind == "measured" and "uncertainty" not in names:
        names.insert(names.index("task"), "uncertainty")
    return names
