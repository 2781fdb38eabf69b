"""What an invocation tells its user: stage messages and a closing summary, on stdout
(also when piped) and in the run directory's htamp.log."""

from __future__ import annotations

from pathlib import Path

from htamp.pipeline.summary import duration
from htamp.tracking.locations import where_to_look


def test_a_piped_run_says_what_ran_and_where_to_look(htamp, tmp_path: Path, mlflow_runs) -> None:
    proc = htamp("stages=[task]", "uncertainty=none", "task.dqn.total_env_steps=2000")
    assert proc.returncode == 0, proc.stderr
    runs = {r.data.tags["htamp.stage"]: r for r in mlflow_runs(tmp_path / "outputs" / "mlflow.db")}
    parent, task = runs["pipeline"], runs["task"]
    out = proc.stdout
    assert "stage task: started" in out and "stage task: finished in" in out
    assert "paper_setting_a, seed 0: FINISHED in" in out
    assert f"task/vi/optimal_return {task.data.metrics['task/vi/optimal_return']:.4g}" in out
    assert f"run {task.info.run_id}" in out
    url = (
        f"http://127.0.0.1:5000/#/experiments/{parent.info.experiment_id}/runs/{parent.info.run_id}"
    )
    assert (
        f"mlflow ui --backend-store-uri sqlite:///{tmp_path}/outputs/mlflow.db   then open {url}"
        in out
    )
    (log,) = (tmp_path / "outputs" / "runs").glob("*/*/htamp.log")
    text = log.read_text()
    assert "stage task: started" in text and url in text
    assert "Traceback" not in proc.stderr


def test_where_to_look_on_a_server_and_on_a_local_store() -> None:
    assert (
        where_to_look("http://host:5000/", "3", "abc")
        == "open http://host:5000/#/experiments/3/runs/abc"
    )
    local = where_to_look("sqlite:////x/mlflow.db", "1", "abc")
    assert local == (
        "mlflow ui --backend-store-uri sqlite:////x/mlflow.db   "
        "then open http://127.0.0.1:5000/#/experiments/1/runs/abc"
    )


def test_durations_read_as_people_write_them() -> None:
    assert [duration(s) for s in (3.24, 38.4, 265, 3725)] == [
        "3.2 s",
        "38 s",
        "4 min 25 s",
        "1 h 2 min",
    ]
