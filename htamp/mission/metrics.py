"""Mission results as docs/architecture.md section 8's ``mission/*`` metrics, and a JSON-ready
summary."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from htamp.mission.executor import MissionResult, StepRecord
from htamp.plan.mmdp import FLAG_NAMES, TaskMMDP


def mission_metrics(results: Sequence[MissionResult]) -> dict[str, float]:
    """``mission/success_rate`` and the per-mission means of steps, collisions, pick failures
    and wall-clock seconds (``mission/wall_s``)."""
    if not results:
        raise ValueError("mission_metrics needs at least one mission result")
    return {
        "mission/success_rate": float(np.mean([r.success for r in results])),
        "mission/steps": float(np.mean([r.steps for r in results])),
        "mission/collisions": float(np.mean([r.collisions for r in results])),
        "mission/pick_failures": float(np.mean([r.pick_failures for r in results])),
        "mission/wall_s": float(np.mean([r.wall_s for r in results])),
    }


def step_row(mmdp: TaskMMDP, step: StepRecord) -> dict[str, Any]:
    """One step as plain data: times, actions, flags by name, events, the state read back."""
    names = [r.name for r in mmdp.scenario.robots]
    return {
        "index": step.index,
        "t_start": round(step.t_start, 3),
        "t_end": round(step.t_end, 3),
        "actions": dict(zip(names, step.actions, strict=True)),
        "flags": {
            names[i]: [f for f, on in zip(FLAG_NAMES, step.flags[i], strict=True) if on]
            for i in range(len(names))
        },
        "collisions": [[names[i], names[j]] for i, j in step.collisions],
        "pick_failures": [names[i] for i in step.pick_failures],
        "invalid": [names[i] for i in step.invalid],
        "timed_out": [names[i] for i in step.timed_out],
        "state": None
        if step.state is None
        else {
            "loc": list(step.state.loc),
            "hold": list(step.state.hold),
            "counts": [list(c) for c in step.state.counts],
        },
    }


def mission_summary(
    mmdp: TaskMMDP, results: Sequence[MissionResult], timelines: int = 1
) -> dict[str, Any]:
    """Metrics, one row per mission (with the robot actions that ran past the step time
    limit, ``timed_out``, and those that could not be attempted, ``invalid``), the
    step-by-step timeline of the first ``timelines`` missions, and that of every failed
    mission under ``failed_timelines`` (mission index -> steps)."""
    rows = [
        {
            "mission": k,
            "success": r.success,
            "reason": r.reason,
            "steps": r.steps,
            "collisions": r.collisions,
            "pick_failures": r.pick_failures,
            "timed_out": r.timed_out,
            "invalid": r.invalid,
            "sim_time_s": round(r.sim_time_s, 3),
            "wall_s": round(r.wall_s, 3),
        }
        for k, r in enumerate(results)
    ]
    return {
        "metrics": mission_metrics(results),
        "missions": rows,
        "wall_s_total": round(float(sum(r.wall_s for r in results)), 3),
        "timelines": [[step_row(mmdp, s) for s in r.timeline] for r in results[:timelines]],
        "failed_timelines": {
            str(k): [step_row(mmdp, s) for s in r.timeline]
            for k, r in enumerate(results)
            if not r.success
        },
    }
