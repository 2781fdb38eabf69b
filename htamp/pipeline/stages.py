"""The stage registry: name -> function run with a StageContext."""

from __future__ import annotations

from collections.abc import Callable

from htamp.pipeline.context import StageContext, UserError
from htamp.pipeline.task_stage import run_task_stage

StageFn = Callable[[StageContext], None]

#: Stages known by name, in pipeline order; None marks one this version cannot run yet.
STAGES: dict[str, StageFn | None] = {
    "motion": None,
    "task": run_task_stage,
    "mission": None,
}

#: Why a stage is unavailable, for the error message.
MISSING_REASON = {
    "motion": "motion learning (DDPG with the hover -> track curriculum) is not built yet",
    "mission": "hierarchical mission execution in PyBullet is not built yet",
}


def available_stages() -> list[str]:
    """Stages this version can run."""
    return [name for name, fn in STAGES.items() if fn is not None]


def check_stages(names: list[str]) -> None:
    """Raise UserError, before any work, when a requested stage cannot run."""
    for name in names:
        if STAGES.get(name) is None:
            have = ", ".join(available_stages()) or "none"
            raise UserError(
                f"stages: '{name}' cannot run in this version of htamp: {MISSING_REASON[name]} "
                f"(runnable stages: {have}; e.g. stages=[{','.join(available_stages())}])"
            )


def check_inputs(names: list[str], uncertainty_kind: str) -> None:
    """Raise UserError, before any work, when the stages lack an input they need."""
    measuring = STAGES.get("mission") is not None
    if "task" in names and uncertainty_kind == "measured" and not measuring:
        raise UserError(
            "uncertainty: 'measured' needs success probabilities estimated by flying the motion "
            "policy in PyBullet (the mission layer), which this version cannot do yet; "
            "use uncertainty=none or uncertainty=fixed"
        )
