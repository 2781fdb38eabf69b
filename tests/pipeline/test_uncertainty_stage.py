"""The uncertainty stage: its own run before the task stage, whose model it feeds, and
its result read back from its report on a resume."""

from __future__ import annotations

import json
from pathlib import Path

from htamp.config.task import TransitionProbabilities
from htamp.pipeline.context import StageContext
from htamp.pipeline.results import StageResults
from htamp.pipeline.stages.uncertainty import REPORT_FILE, restore_uncertainty
from htamp.tracking.recorder import NullRecorder
from tests.mission.helpers import load_scenario


def test_measured_uncertainty_runs_as_its_own_stage_before_the_task(
    htamp, tmp_path: Path, mlflow_runs
) -> None:
    proc = htamp(
        "stages=[task]",
        "uncertainty=measured",
        "mission.controller=pid",
        "mission.estimate.trials=1",
        "task.dqn.total_env_steps=2000",
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.index("stage uncertainty: started") < proc.stdout.index(
        "stage task: started"
    )
    runs = {r.data.tags["htamp.stage"]: r for r in mlflow_runs(tmp_path / "outputs" / "mlflow.db")}
    measured, task = runs["uncertainty"], runs["task"]
    parent = runs["pipeline"].info.run_id
    assert (
        measured.data.tags["mlflow.parentRunId"] == task.data.tags["mlflow.parentRunId"] == parent
    )
    for name in ("uncertainty/p_pick", "uncertainty/p_collision"):
        assert measured.data.metrics[name] == task.data.metrics[name]  # the task planned on them
    (report,) = (tmp_path / "outputs" / "runs").glob(f"*/*/uncertainty/{REPORT_FILE}")
    probs = json.loads(report.read_text())["probabilities"]
    assert probs["p_collision"] == measured.data.metrics["uncertainty/p_collision"]


def test_a_resume_reads_the_probabilities_back(compose_cfg, tmp_path: Path) -> None:
    probs = {"p_pick": 0.9, "p_drop": 1.0, "p_move": 0.95, "p_collision": 0.25}
    (tmp_path / REPORT_FILE).write_text(json.dumps({"probabilities": probs, "p_pick": {}}))
    ctx = StageContext(
        "uncertainty",
        compose_cfg(),
        load_scenario("paper_setting_a"),
        tmp_path,
        NullRecorder(),
        StageResults(),
    )
    restore_uncertainty(ctx)
    assert ctx.results.uncertainty is not None
    assert ctx.results.uncertainty.probabilities == TransitionProbabilities(**probs)
    assert ctx.results.metrics("uncertainty") == {
        "uncertainty/p_pick": 0.9,
        "uncertainty/p_collision": 0.25,
    }
