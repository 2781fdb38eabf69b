"""The journal and ``htamp sync``: a run recorded live and the same run synced into an
empty store are the same runs, metrics and artifacts; syncing again adds nothing; a
server killed mid-run costs a bounded time, and a sync brings the run to a new server."""

from __future__ import annotations

import json
import re
import time
from pathlib import Path

from mlflow.utils.mlflow_tags import MLFLOW_PARENT_RUN_ID

from htamp.tracking.runs import open_client
from htamp.tracking.store_check import server_problem
from htamp.tracking.sync import stored_artifacts, sync_run_dir
from tests.helpers import all_runs, wait_for_stage
from tests.tracking.servers import free_port

TASK = ("stages=[task]", "uncertainty=none", "task.dqn.total_env_steps=2000")


def _record(uri: str) -> dict[str, dict]:
    """Every run of a store by name: status, params, tags (without ids), metric points,
    artifacts with their sizes, and the parent's name."""
    client = open_client(uri)
    runs = all_runs(uri)
    names = {r.info.run_id: r.info.run_name for r in runs}

    record = {}
    for run in runs:
        rid, tags = run.info.run_id, dict(run.data.tags)
        parent = names.get(tags.pop(MLFLOW_PARENT_RUN_ID, ""))
        record[run.info.run_name] = {
            "status": run.info.status,
            "parent": parent,
            "params": run.data.params,
            "tags": tags,
            "metrics": sorted(
                (m.key, m.step, m.timestamp, m.value)
                for key in run.data.metrics
                for m in client.get_metric_history(rid, key)
            ),
            "artifacts": stored_artifacts(client, rid),
        }
    return record


def test_a_synced_run_is_the_run_recorded_live_and_a_second_sync_adds_nothing(
    htamp, tmp_path: Path
) -> None:
    proc = htamp(*TASK, "hydra.run.dir=run")
    assert proc.returncode == 0, proc.stderr
    live = f"sqlite:///{tmp_path / 'outputs' / 'mlflow.db'}"
    fresh = f"sqlite:///{tmp_path / 'fresh.db'}"
    first = sync_run_dir(tmp_path / "run", fresh)
    assert [s.created for s in first] == [True, True]
    assert sum(s.sent["metric points"] for s in first) > 0
    assert _record(fresh) == _record(live)
    again = sync_run_dir(tmp_path / "run", fresh)
    assert all(not s.created and not any(s.sent.values()) for s in again)
    into_live = sync_run_dir(tmp_path / "run", live)  # the store it was recorded in lacks nothing
    assert all(not s.created and not any(s.sent.values()) for s in into_live)
    # and the command says so, one line per run
    proc = htamp("sync", "run", fresh)
    assert proc.returncode == 0 and proc.stdout.count("sent 0 params, 0 tags, 0 metric") == 2


def test_sync_refuses_what_it_cannot_send(htamp, tmp_path: Path) -> None:
    proc = htamp("sync", "nowhere")
    assert proc.returncode == 2 and "holds no tracking journal" in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1
    proc = htamp("sync")
    assert proc.returncode == 2 and "usage: htamp sync" in proc.stderr
    # a journal recorded for a server that is gone now: refused at once, not after retries
    dead = f"http://127.0.0.1:{free_port()}"
    journal = tmp_path / "run" / "tracking" / "journal.jsonl"
    journal.parent.mkdir(parents=True)
    journal.write_text(json.dumps({"op": "journal", "format": 1, "uri": dead, "time": 0}) + "\n")
    start = time.monotonic()
    proc = htamp("sync", str(tmp_path / "run"))
    assert proc.returncode == 2 and time.monotonic() - start < 30
    (line,) = proc.stderr.strip().splitlines()
    assert f"sync: nothing answers at {dead}" in line


def _journal_points(run_dir: Path) -> int:
    lines = (run_dir / "tracking" / "journal.jsonl").read_text().splitlines()
    return sum(len(op["values"]) for op in map(json.loads, lines) if op["op"] == "metrics")


def test_a_server_killed_mid_run_costs_a_bounded_time_and_sync_brings_the_run_back(
    tracking_server, htamp_start, tmp_path: Path
) -> None:
    run_dir = tmp_path / "run"
    steps = "task.dqn.total_env_steps=6000"
    with tracking_server(tmp_path / "server") as url:
        proc = htamp_start(
            tmp_path,
            *TASK[:2],
            steps,
            f"tracking.uri={url}",
            "tracking.timeout_s=10",
            f"hydra.run.dir={run_dir}",
        )
        wait_for_stage(run_dir, "task")
    killed = time.monotonic()
    out, err = proc.communicate(timeout=300)
    after_kill = time.monotonic() - killed
    assert proc.returncode == 0, err
    (lost,) = [line for line in err.splitlines() if "stopped answering" in line]
    assert url in lost and f"htamp sync {run_dir}" in lost and "Traceback" not in err
    waited = float(re.search(r"gave up after ([0-9.]+) s", lost).group(1))
    assert waited <= 10.0  # tracking.timeout_s: the one call that found the server gone
    assert after_kill < 120, after_kill  # and no later call waits: the work left, then exit
    with tracking_server(tmp_path / "server2") as url2:
        assert server_problem(url2) is None  # a live server passes htamp's check
        synced = sync_run_dir(run_dir, url2)
        assert [s.status for s in synced] == ["FINISHED", "FINISHED"]
        record = _record(url2)
    assert sum(len(r["metrics"]) for r in record.values()) == _journal_points(run_dir)
    task = record["task"]
    assert task["parent"] is not None
    assert task["artifacts"] == {f.name: f.stat().st_size for f in (run_dir / "task").iterdir()}


def test_a_server_lost_with_on_lost_stop_ends_the_run_in_one_line(
    tracking_server, htamp_start, tmp_path: Path
) -> None:
    run_dir = tmp_path / "run"
    with tracking_server(tmp_path / "server") as url:
        proc = htamp_start(
            tmp_path,
            *TASK[:2],
            "task.dqn.total_env_steps=6000",
            f"tracking.uri={url}",
            "tracking.timeout_s=10",
            "tracking.on_lost=stop",
            f"hydra.run.dir={run_dir}",
        )
        wait_for_stage(run_dir, "task")
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 2
    (line,) = [x for x in err.splitlines() if x.startswith("htamp: error:")]
    assert "stopped answering" in line and "tracking.on_lost=stop" in line
    assert "Traceback" not in err
