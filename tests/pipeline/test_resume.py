"""Resume: ``htamp resume=<run id or directory>`` continues a killed invocation in the same
MLflow runs, restoring the stages that finished and continuing the motion curriculum from
its checkpoint; with the real ``htamp`` command, a real store and real training."""

from __future__ import annotations

import json
import signal
import time
from pathlib import Path

import torch

from tests.helpers import all_runs, wait_until

#: A quick PyBullet evaluation: a few hover episodes, two start angles, no pair flight.
QUICK_EVAL = (
    "motion.eval.hover_episodes=8",
    "motion.eval.track_phases=2",
    "motion.eval.pair=false",
    "motion.eval.extra_track_speeds=[]",
)
#: A toy motion stage whose track stage runs long enough (a 1500-episode budget with 32
#: robots, ~11 s here) to be killed in the middle, with a checkpoint every second.
MOTION = (
    "stages=[motion]",
    "curriculum=hover_track_4ms",
    "motion.num_envs=32",
    "curriculum.budgets.hover=400",
    "curriculum.budgets.track=1500",
    "motion.off_policy.learning_starts=256",
    "motion.off_policy.batch_size=64",
    "motion.off_policy.updates_per_step=1",
    "motion.eval.promotion_episodes=8",
    "motion.checkpoint_every_s=1",
    *QUICK_EVAL,
)
TRACK_BUDGET = 1500


def _run_dir(cwd: Path) -> Path:
    (run_dir,) = (cwd / "outputs" / "runs").glob("*/*")
    return run_dir


def _record(cwd: Path) -> dict:
    """The invocation's run record ({} before it is written)."""
    try:
        return json.loads((_run_dir(cwd) / "htamp_run.json").read_text())
    except (ValueError, OSError):
        return {}


def _track_checkpoint(cwd: Path) -> dict | None:
    """The motion checkpoint once it was written inside the track stage."""
    try:
        path = _run_dir(cwd) / "resume" / "motion" / "motion.pt"
        state = torch.load(path, weights_only=True)
    except (ValueError, OSError, RuntimeError, EOFError):
        return None
    current = state["current"]
    if len(state["completed"]) == 1 and current and current["loop"]["result"]["episode_returns"]:
        return state
    return None


def _finish(proc, timeout: int = 240) -> str:
    _, err = proc.communicate(timeout=timeout)
    assert proc.returncode == 0, err[-3000:]
    return err


def _refused(cwd: Path, htamp_start, checkpoint: Path, content: bytes, expected: str) -> None:
    """A resume from ``content`` in place of the checkpoint fails in one line naming it."""
    checkpoint.write_bytes(content)
    _, err = htamp_start(cwd, f"resume={_run_dir(cwd)}").communicate(timeout=180)
    lines = [x for x in err.splitlines() if x.startswith("htamp: error:")]
    assert len(lines) == 1, err[-3000:]
    line = lines[0]
    assert expected in line and str(checkpoint) in line and "Traceback" not in err
    assert "delete it to train this stage from the start" in line


def test_a_sigkilled_motion_stage_resumes_from_its_checkpoint_and_only_from_a_good_one(
    tmp_path: Path, htamp_start
) -> None:
    proc = htamp_start(tmp_path, *MOTION)
    wait_until(lambda: _track_checkpoint(tmp_path), "a checkpoint inside the track stage", 180.0)
    time.sleep(1.5)  # past that checkpoint
    proc.kill()
    proc.wait(timeout=60)
    killed_at_ms = time.time() * 1000
    checkpoint = _run_dir(tmp_path) / "resume" / "motion" / "motion.pt"
    saved = torch.load(checkpoint, weights_only=True)  # the last checkpoint before the kill
    done = len(saved["current"]["loop"]["result"]["episode_returns"])
    (parent_id,) = [
        r.info.run_id
        for r in all_runs(tmp_path / "outputs" / "mlflow.db")
        if r.data.tags["htamp.stage"] == "pipeline"
    ]

    # A damaged or foreign checkpoint is refused, naming it; nothing of the run changes.
    good = checkpoint.read_bytes()
    _refused(tmp_path, htamp_start, checkpoint, good[: len(good) // 2], "not a readable motion")
    foreign = tmp_path / "foreign.pt"
    torch.save({"completed": [], "learner": {}, "stages": ["hover", "elsewhere"]}, foreign)
    _refused(tmp_path, htamp_start, checkpoint, foreign.read_bytes(), "resume:")
    checkpoint.write_bytes(good)

    # The good checkpoint back: a resume by run id from elsewhere runs, and a second resume
    # at the same time is refused.
    first = htamp_start(
        tmp_path.parent,
        f"resume={parent_id}",
        f"tracking.uri=sqlite:///{tmp_path}/outputs/mlflow.db",
    )
    wait_until(lambda: _record(tmp_path).get("status") == "RUNNING", "the first resume", 180.0)
    _, err = htamp_start(tmp_path, f"resume={_run_dir(tmp_path)}").communicate(timeout=120)
    assert "is running in another process" in err and "Traceback" not in err
    assert "FINISHED" not in err
    _finish(first)

    runs = {r.data.tags["htamp.stage"]: r for r in all_runs(tmp_path / "outputs" / "mlflow.db")}
    assert sorted(runs) == ["motion", "pipeline"]  # the same two runs, reopened
    assert runs["pipeline"].info.run_id == parent_id
    assert {r.info.status for r in runs.values()} == {"FINISHED"}
    assert runs["pipeline"].data.tags["htamp.resumed"] == "true"
    assert "htamp.end_reason" not in runs["motion"].data.tags
    motion = runs["motion"]
    assert (
        "track/eval/rmse_m" in motion.data.metrics
        and "hover/eval/success_rate" in motion.data.metrics
    )
    from mlflow.tracking import MlflowClient

    client = MlflowClient(f"sqlite:///{tmp_path}/outputs/mlflow.db")
    history = client.get_metric_history(motion.info.run_id, "track/train/episode_return")
    after = [m.step for m in history if m.timestamp > killed_at_ms]
    # the resumed process went on from the checkpoint's episode count, not from episode 0,
    # and the stage's budget counts the episodes before the kill
    assert after and min(after) == done
    assert TRACK_BUDGET - 1 <= max(after) < TRACK_BUDGET + 32
    hover = client.get_metric_history(motion.info.run_id, "hover/train/episode_return")
    assert all(m.timestamp < killed_at_ms for m in hover)  # hover was not trained again
    run_dir = _run_dir(tmp_path)
    assert not (run_dir / "resume").exists()  # cleared once the stage finished
    record = json.loads((run_dir / "htamp_run.json").read_text())
    assert record["status"] == "FINISHED" and record["stages"]["motion"]["status"] == "FINISHED"
    assert (run_dir / "motion" / "policy.pt").is_file()

    # resuming a finished invocation does nothing
    again = htamp_start(tmp_path, f"resume={run_dir}")
    assert "nothing to do" in _finish(again)
    assert len(all_runs(tmp_path / "outputs" / "mlflow.db")) == 2


def test_a_resume_restores_finished_stages_and_redoes_the_killed_one(
    tmp_path: Path, htamp_start
) -> None:
    args = (
        "stages=[motion,task]",
        "motion=pretrained",  # the motion stage evaluates the shipped policy: seconds
        *QUICK_EVAL,
        "uncertainty=none",
        "task.dqn.total_env_steps=15000",
        "task.dqn.learning_starts=500",
    )
    proc = htamp_start(tmp_path, *args)
    wait_until(
        lambda: "task" in _record(tmp_path).get("stages", {}), "the task stage started", 180.0
    )
    time.sleep(2.0)
    proc.send_signal(signal.SIGTERM)
    proc.communicate(timeout=120)
    assert proc.returncode == 128 + signal.SIGTERM
    run_dir = _run_dir(tmp_path)
    policy = run_dir / "motion" / "policy.pt"
    stamp = policy.stat().st_mtime_ns
    statuses = {
        r.data.tags["htamp.stage"]: r.info.status
        for r in all_runs(tmp_path / "outputs" / "mlflow.db")
    }
    assert statuses == {"pipeline": "KILLED", "motion": "FINISHED", "task": "KILLED"}

    _finish(htamp_start(tmp_path, f"resume={run_dir}"))

    runs = {r.data.tags["htamp.stage"]: r for r in all_runs(tmp_path / "outputs" / "mlflow.db")}
    assert {k: r.info.status for k, r in runs.items()} == {
        "pipeline": "FINISHED",
        "motion": "FINISHED",
        "task": "FINISHED",
    }
    assert policy.stat().st_mtime_ns == stamp  # the motion stage was restored, not redone
    assert "task/dqn/greedy_return" in runs["task"].data.metrics
    assert (run_dir / "task" / "task_dqn.pt").is_file()


def test_resume_refuses_other_overrides_and_unknown_runs(tmp_path: Path, htamp_start) -> None:
    proc = htamp_start(tmp_path, "resume=0123456789abcdef0123456789abcdef")
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 2 and "Traceback" not in err
    assert "no MLflow run 0123456789abcdef0123456789abcdef" in err
    proc = htamp_start(tmp_path, f"resume={tmp_path}", "seed=3")
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 2 and "takes no other overrides (got 'seed=3')" in err
    proc = htamp_start(tmp_path, f"resume={tmp_path}")
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 2 and "holds no htamp_run.json" in err
