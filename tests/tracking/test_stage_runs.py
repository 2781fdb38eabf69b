"""Stage runs under the invocation run, with a test stage registered in the real registry."""

from __future__ import annotations

from pathlib import Path

import pytest

from htamp.pipeline import stages as registry
from htamp.pipeline.results import StageOutput
from htamp.pipeline.runner import run_invocation
from htamp.pipeline.stages import PipelineStage


@pytest.fixture
def store(tmp_path: Path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    return tmp_path / "outputs" / "mlflow.db"


def _work(ctx) -> None:
    for step in range(2500):
        ctx.recorder.log_metrics({"task/dqn/episode_return": float(step)}, step)
    (ctx.out_dir / "note.txt").write_text("written by the stage")


def ok_stage(ctx) -> None:
    """A stage that records 2500 metric values and a file."""
    _work(ctx)
    ctx.results.task = StageOutput(metrics={"task/done": 1.0})


def failing_stage(ctx) -> None:
    """A stage that records, then raises."""
    _work(ctx)
    raise RuntimeError("the stage broke")


def test_stage_child_runs_metrics_and_artifacts(
    compose_cfg, store, monkeypatch, mlflow_runs
) -> None:
    monkeypatch.setitem(registry.STAGES, "task", PipelineStage("task", ok_stage, ok_stage))
    results = run_invocation(compose_cfg("stages=[task]", "uncertainty=none")).results
    assert results.task == StageOutput(metrics={"task/done": 1.0})
    runs = {r.data.tags["htamp.stage"]: r for r in mlflow_runs(store)}
    parent, child = runs["pipeline"], runs["task"]
    assert child.data.tags["mlflow.parentRunId"] == parent.info.run_id
    assert parent.info.status == child.info.status == "FINISHED"
    assert child.data.tags["git.commit"] == parent.data.tags["git.commit"]
    from mlflow.tracking import MlflowClient

    client = MlflowClient(f"sqlite:///{store}")
    history = client.get_metric_history(child.info.run_id, "task/dqn/episode_return")
    assert len(history) == 2500 and max(m.step for m in history) == 2499
    assert [a.path for a in client.list_artifacts(child.info.run_id)] == ["note.txt"]


def test_failed_stage_marks_runs_failed(compose_cfg, store, monkeypatch, mlflow_runs) -> None:
    monkeypatch.setitem(
        registry.STAGES, "task", PipelineStage("task", failing_stage, failing_stage)
    )
    with pytest.raises(RuntimeError, match="the stage broke"):
        run_invocation(compose_cfg("stages=[task]", "uncertainty=none"))
    statuses = {r.data.tags["htamp.stage"]: r.info.status for r in mlflow_runs(store)}
    assert statuses == {"pipeline": "FAILED", "task": "FAILED"}
