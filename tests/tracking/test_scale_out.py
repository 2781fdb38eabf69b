"""Beyond one process: concurrent starts on one SQLite store, a submitit sweep into a real
``mlflow server``, an Optuna search, and (slow) a Ray sweep on a local head."""

from __future__ import annotations

import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml
from mlflow.tracking import MlflowClient

from tests.helpers import all_runs, htamp_env
from tests.tracking.servers import free_port

#: A task stage of a few seconds (the DQN far from converged: these tests are about runs).
TINY_TASK = (
    "stages=[task]",
    "uncertainty=none",
    "task.dqn.total_env_steps=3000",
    "task.dqn.learning_starts=500",
)


def test_concurrent_starts_on_a_new_sqlite_store_are_all_recorded(
    tmp_path: Path, htamp_start
) -> None:
    procs = [htamp_start(tmp_path, "stages=[]", f"seed={i}") for i in range(5)]
    outs = [p.communicate(timeout=300) for p in procs]
    assert [p.returncode for p in procs] == [0] * 5, [err[-800:] for _, err in outs]
    runs = all_runs(tmp_path / "outputs" / "mlflow.db")
    assert sorted(r.data.params["seed"] for r in runs) == ["0", "1", "2", "3", "4"]
    assert {r.info.status for r in runs} == {"FINISHED"}
    dirs = {r.data.tags["htamp.output_dir"] for r in runs}
    assert len(dirs) == 5  # each its own run directory, with its own overrides
    for run in runs:
        overrides = yaml.safe_load(
            (Path(run.data.tags["htamp.output_dir"]) / ".hydra" / "overrides.yaml").read_text()
        )
        assert f"seed={run.data.params['seed']}" in overrides
        assert run.data.tags["htamp.pid"] != "" and run.data.tags["htamp.host"]


def test_submitit_sweep_records_into_a_tracking_server(
    tmp_path: Path, htamp, tracking_server
) -> None:
    with tracking_server(tmp_path / "server") as url:
        proc = htamp(
            "-m",
            "hydra/launcher=submitit_local",
            "seed=0,1",
            *TINY_TASK,
            f"tracking.uri={url}",
            timeout=600,
        )
        assert proc.returncode == 0, proc.stderr[-3000:]
        client = MlflowClient(url)
        runs = all_runs(url)
        by_stage: dict[str, list] = {}
        for r in runs:
            by_stage.setdefault(r.data.tags["htamp.stage"], []).append(r)
        (sweep,) = by_stage["sweep"]
        jobs, tasks = by_stage["pipeline"], by_stage["task"]
        assert len(jobs) == len(tasks) == 2
        assert {r.info.status for r in [sweep, *jobs, *tasks]} == {"FINISHED"}
        assert {j.data.tags["mlflow.parentRunId"] for j in jobs} == {sweep.info.run_id}
        assert sorted(j.data.params["seed"] for j in jobs) == ["0", "1"]
        # the jobs ran in submitit's own processes, not the launching one
        assert len({j.data.tags["htamp.pid"] for j in jobs}) == 2
        metrics = sweep.data.metrics
        values = [t.data.metrics["task/dqn/greedy_return"] for t in tasks]
        assert metrics["task/dqn/greedy_return/n"] == 2
        assert metrics["task/dqn/greedy_return/mean"] == pytest.approx(sum(values) / 2)
        assert metrics["task/dqn/greedy_return/ci95_low"] <= metrics["task/dqn/greedy_return/mean"]
        assert metrics["task/dqn/greedy_return/ci95_high"] >= metrics["task/dqn/greedy_return/mean"]
        # artifacts land through the server as with the local store
        assert {a.path for a in client.list_artifacts(sweep.info.run_id)} >= {
            "sweep_comparison.md",
            "sweep_seeds.png",
        }
        assert ".hydra/overrides.yaml" in {
            a.path for a in client.list_artifacts(jobs[0].info.run_id, ".hydra")
        }
        assert "task_summary.json" in {a.path for a in client.list_artifacts(tasks[0].info.run_id)}
        assert jobs[0].data.params["task.dqn.total_env_steps"] == "3000"
        assert not (tmp_path / "outputs" / "mlflow.db").exists()


def test_optuna_search_ranks_trials_and_records_the_best(tmp_path: Path, htamp) -> None:
    proc = htamp("-m", "search=task_dqn", "hydra.sweeper.n_trials=3", *TINY_TASK[1:], timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    client = MlflowClient(f"sqlite:///{tmp_path / 'outputs' / 'mlflow.db'}")
    runs = all_runs(tmp_path / "outputs" / "mlflow.db")
    (sweep,) = [r for r in runs if r.data.tags["htamp.stage"] == "sweep"]
    tasks = [r for r in runs if r.data.tags["htamp.stage"] == "task"]
    assert len(tasks) == 3 and {r.info.status for r in runs} == {"FINISHED"}
    gaps = [t.data.metrics["task/dqn/optimality_gap"] for t in tasks]
    assert (
        len({t.data.params["task.dqn.learning_rate"] for t in tasks}) == 3
    )  # the sampler proposed three
    assert sweep.data.metrics["objective/best_value"] == pytest.approx(min(gaps))
    best = client.get_run(sweep.data.tags["htamp.best_run_id"])
    assert best.data.tags["htamp.overrides"] == sweep.data.tags["htamp.best_job"]
    (results,) = (tmp_path / "outputs" / "multirun").rglob("optimization_results.yaml")
    assert yaml.safe_load(results.read_text())["best_value"] == pytest.approx(min(gaps))
    assert "optimization_results.yaml" in {a.path for a in client.list_artifacts(sweep.info.run_id)}


RAY_HEAD = Path(__file__).resolve().parent / "ray_local_head.sh"


def _netns_ok() -> bool:
    """Whether this process may make a network namespace (root, unshare present)."""
    if shutil.which("unshare") is None or shutil.which("ip") is None:
        return False
    return subprocess.run(["unshare", "--net", "true"], capture_output=True).returncode == 0


@pytest.mark.slow
@pytest.mark.skipif(not _netns_ok(), reason="needs unshare --net (root) to keep Ray on loopback")
def test_ray_sweep_on_a_local_head(tmp_path: Path, htamp_command) -> None:
    port = free_port()
    env = htamp_env(RAY=str(Path(sys.executable).parent / "ray"))
    start = time.perf_counter()
    proc = subprocess.run(
        [
            "unshare",
            "--net",
            str(RAY_HEAD),
            str(port),
            *htamp_command(
                "-m",
                "hydra/launcher=ray",
                f"hydra.launcher.ray.init.address=127.0.0.1:{port}",
                "seed=0,1",
                *TINY_TASK,
            ),
        ],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=900,
    )
    wall = time.perf_counter() - start
    assert proc.returncode == 0, proc.stderr[-3000:]
    runs = all_runs(tmp_path / "outputs" / "mlflow.db")
    jobs = [r for r in runs if r.data.tags["htamp.stage"] == "pipeline"]
    (sweep,) = [r for r in runs if r.data.tags["htamp.stage"] == "sweep"]
    assert len(jobs) == 2 and {r.info.status for r in runs} == {"FINISHED"}
    assert {j.data.tags["mlflow.parentRunId"] for j in jobs} == {sweep.info.run_id}
    # two Ray workers (two CPUs), not the launching process
    assert len({j.data.tags["htamp.pid"] for j in jobs}) == 2
    assert sweep.data.metrics["task/dqn/greedy_return/n"] == 2
    print(f"ray: 2 jobs in {wall:.1f} s (head start included)")
