"""Every run ends in a final state: SIGTERM, Ctrl-C and SIGKILL of single runs and of a
joblib sweep, and a corrupt store, with the real ``htamp`` command and a real store."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from htamp.tracking.runs import Tracking
from tests.helpers import all_runs

#: A task stage of about 20 s: long enough to be interrupted in the middle.
TASK = ("stages=[task]", "uncertainty=none")


def _runs(tmp_path: Path) -> list:
    db = tmp_path / "outputs" / "mlflow.db"
    return all_runs(db) if db.exists() else []


def _wait_for_running(tmp_path: Path, stage: str, count: int = 1, timeout_s: float = 120) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        running = [
            r
            for r in _runs(tmp_path)
            if r.data.tags.get("htamp.stage") == stage and r.info.status == "RUNNING"
        ]
        if len(running) >= count:
            time.sleep(1.0)  # into the stage's work
            return
        time.sleep(0.5)
    raise AssertionError(f"no {count} RUNNING {stage} run(s) within {timeout_s} s")


def _statuses(tmp_path: Path) -> list[tuple[str, str]]:
    return sorted((r.data.tags["htamp.stage"], r.info.status) for r in _runs(tmp_path))


def test_sigterm_marks_a_single_run_killed(tmp_path: Path, htamp_start) -> None:
    proc = htamp_start(tmp_path, *TASK)
    _wait_for_running(tmp_path, "task")
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 128 + signal.SIGTERM
    assert "terminated" in err and "Traceback" not in err
    assert _statuses(tmp_path) == [("pipeline", "KILLED"), ("task", "KILLED")]


def test_a_sigkilled_run_is_reconciled_by_the_next_invocation(tmp_path: Path, htamp_start) -> None:
    proc = htamp_start(tmp_path, *TASK)
    _wait_for_running(tmp_path, "task")
    proc.kill()
    proc.wait(timeout=60)
    assert ("task", "RUNNING") in _statuses(tmp_path)
    after = htamp_start(tmp_path, "stages=[]")
    after.communicate(timeout=180)
    assert after.returncode == 0
    runs = _runs(tmp_path)
    dead = [r for r in runs if r.data.tags["htamp.pid"] == str(proc.pid)]
    assert len(dead) == 2 and {r.info.status for r in dead} == {"FAILED"}
    assert all(f"owner process {proc.pid}" in r.data.tags["htamp.end_reason"] for r in dead)
    assert not [r for r in runs if r.info.status == "RUNNING"]


@pytest.mark.parametrize("how", ["sigint_group", "sigterm_launcher"])
def test_an_interrupted_joblib_sweep_leaves_nothing_running(
    tmp_path: Path, how: str, htamp_start
) -> None:
    proc = htamp_start(
        tmp_path, "-m", "hydra/launcher=joblib", "hydra.launcher.n_jobs=2", "seed=0,1,2", *TASK
    )
    _wait_for_running(tmp_path, "task", count=2)
    if how == "sigint_group":  # Ctrl-C in a terminal: every process of the group
        os.killpg(proc.pid, signal.SIGINT)
    else:  # timeout, systemd, a scheduler: the launching process only
        proc.send_signal(signal.SIGTERM)
    proc.communicate(timeout=180)
    assert proc.returncode != 0
    time.sleep(3.0)
    statuses = _statuses(tmp_path)
    assert ("sweep", "KILLED") in statuses
    assert not [s for s in statuses if s[1] == "RUNNING"], statuses
    assert {s for _, s in statuses} <= {"KILLED", "FAILED", "FINISHED"}


def test_a_corrupt_store_is_one_line(tmp_path: Path, htamp_start) -> None:
    db = tmp_path / "outputs" / "mlflow.db"
    db.parent.mkdir()
    db.write_bytes(b"SQLite format 3\x00" + os.urandom(4096))
    proc = htamp_start(tmp_path, "stages=[]")
    _, err = proc.communicate(timeout=180)
    assert proc.returncode == 2
    (line,) = [x for x in err.splitlines() if x.strip()]
    assert "mlflow.db" in line and "tracking.uri" in line and "Traceback" not in err


def test_a_run_its_dead_owner_finished_after_it_was_seen_running_stays_finished(
    tmp_path: Path,
) -> None:
    """Two invocations on one store: one reads the other's run RUNNING, the other finishes
    it and exits, then the first finds the owner gone. The run must stay FINISHED."""
    owner = subprocess.Popen([sys.executable, "-c", "pass"])  # a process that has ended
    owner.wait()
    tracking = Tracking(base=tmp_path)
    tags = {"htamp.host": socket.gethostname(), "htamp.pid": str(owner.pid)}
    finished = tracking.start_run("e", "finished", tags).run_id
    orphan = tracking.start_run("e", "orphan", tags).run_id
    experiment = tracking.experiment_id("e")
    seen = tracking.client.search_runs([experiment], "attributes.status = 'RUNNING'")
    assert len(seen) == 2
    tracking.client.set_terminated(finished, "FINISHED")  # the owner's last write
    assert sorted(tracking.end_orphan(run) for run in seen) == [False, True]
    assert tracking.status(finished) == "FINISHED"
    assert tracking.status(orphan) == "FAILED"
