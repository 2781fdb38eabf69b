"""``htamp sync <run dir> [tracking uri]``: send what a run directory's journal holds to a
tracking store, idempotently.

Each run of the journal is found in the store by its tag ``htamp.journal_key`` or created
(nested under its synced parent); then only what the store lacks is sent: params it
does not have, tags that differ, metric points (step, time, value) not in its history,
artifacts whose path or size it does not have; last, the run's final status. Syncing
twice sends nothing the second time; syncing into the store the run was recorded in
sends only what the lost server missed.
"""

from __future__ import annotations

import math
import os
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from mlflow.entities import Metric, Param, RunTag
from mlflow.utils.mlflow_tags import MLFLOW_PARENT_RUN_ID

from htamp.config.schema import TrackingConfig
from htamp.tracking.errors import StoreError
from htamp.tracking.journal import DIRECTORY, KEY_TAG, read_journal
from htamp.tracking.runs import Tracking
from htamp.tracking.store_check import checked_store

#: The final status of a run whose journal has no end (its process was killed outright).
UNENDED = "FAILED"


@dataclass
class _Run:
    """What the journal says of one run."""

    start: dict[str, Any] | None = None
    reopened_id: str | None = None
    params: dict[str, str] = field(default_factory=dict)
    tags: dict[str, str] = field(default_factory=dict)
    metrics: list[tuple[str, float, int, int]] = field(default_factory=list)
    artifacts: dict[str, Path] = field(default_factory=dict)  # artifact path -> local file
    status: str | None = None
    end_time: int | None = None


@dataclass
class Synced:
    """What one run's sync did."""

    name: str
    run_id: str
    created: bool
    sent: dict[str, int]
    status: str

    def line(self) -> str:
        """One line for the console."""
        how = "created" if self.created else "found"
        counts = ", ".join(f"{n} {what}" for what, n in self.sent.items())
        return f"run '{self.name}': {how} as {self.run_id}; sent {counts}; {self.status}"


def _collect(run_dir: Path) -> tuple[str, dict[str, _Run]]:
    ops = read_journal(run_dir)
    root = Path(run_dir) / DIRECTORY
    uri = next((op["uri"] for op in ops if op["op"] == "journal"), "")
    runs: dict[str, _Run] = defaultdict(_Run)
    for op in ops:
        kind, key = op["op"], op.get("key")
        if key is None:
            continue
        run = runs[key]
        if kind == "start":
            run.start = op
            run.tags.update(op["tags"])
        elif kind == "reopen":
            run.reopened_id, run.status = op["run_id"], None
        elif kind == "params":
            run.params.update({k: str(v) for k, v in op["params"].items()})
        elif kind == "tags":
            run.tags.update(op["tags"])
        elif kind == "delete_tag":
            run.tags.pop(op["tag"], None)
        elif kind == "metrics":
            for name, value in op["values"].items():
                run.metrics.append((name, float(value), int(op["time"]), int(op["step"])))
        elif kind == "artifacts":
            kept, prefix = root / op["kept"], op.get("artifact_path") or ""
            files = sorted(p for p in kept.rglob("*") if p.is_file()) if op["dir"] else [kept]
            for f in files:
                rel = f.relative_to(kept).as_posix() if op["dir"] else f.name
                run.artifacts["/".join(x for x in (prefix, rel) if x)] = f
        elif kind == "end":
            run.status, run.end_time = op["status"], int(op["time"])
    return uri, dict(runs)


def _point(name: str, value: float, time: int, step: int) -> tuple:
    return (name, "nan" if math.isnan(value) else value, time, step)


def stored_artifacts(client: Any, run_id: str, path: str | None = None) -> dict[str, int]:
    """Every artifact file of run ``run_id`` under ``path``: its path -> its size (bytes)."""
    out: dict[str, int] = {}
    for info in client.list_artifacts(run_id, path):
        if info.is_dir:
            out.update(stored_artifacts(client, run_id, info.path))
        else:
            out[info.path] = int(info.file_size or 0)
    return out


def _sync_run(tracking: Tracking, key: str, run: _Run, synced: dict[str, str]) -> Synced | None:
    client = tracking.client
    start = run.start
    if (
        start is None
    ):  # reopened here, started before the journal existed: only its own store has it
        if run.reopened_id is None:
            return None
        found_run = client.get_run(run.reopened_id)
        experiment_id, name = found_run.info.experiment_id, found_run.info.run_name
    else:
        experiment_id, name = tracking.experiment_id(start["experiment"]), start["run_name"]
    found = client.search_runs([experiment_id], f"tags.`{KEY_TAG}` = '{key}'", max_results=1) or (
        [found_run] if start is None else []
    )
    tags = dict(run.tags)
    if start is not None:
        parent = synced.get(start.get("parent_key") or "") or start.get("parent_run_id")
        if parent:
            tags[MLFLOW_PARENT_RUN_ID] = parent
    if found:
        run_id, stored = found[0].info.run_id, found[0].data
        params, have_tags = stored.params, stored.tags
    else:
        start_time = start["time"] if start is not None else None
        created = client.create_run(experiment_id, start_time=start_time, tags=tags, run_name=name)
        run_id, params, have_tags = created.info.run_id, {}, dict(tags)
    synced[key] = run_id
    sent = {"params": 0, "tags": 0, "metric points": 0, "artifacts": 0}
    new_params = [Param(k, v) for k, v in run.params.items() if k not in params]
    for i in range(0, len(new_params), 100):
        client.log_batch(run_id, params=new_params[i : i + 100])
    new_tags = [RunTag(k, v) for k, v in tags.items() if have_tags.get(k) != v]
    for i in range(0, len(new_tags), 100):
        client.log_batch(run_id, tags=new_tags[i : i + 100])
    sent["params"], sent["tags"] = len(new_params), len(new_tags) if found else len(tags)
    have: set[tuple] = set()
    if found:
        for metric in {m[0] for m in run.metrics}:
            have.update(
                _point(m.key, m.value, m.timestamp, m.step)
                for m in client.get_metric_history(run_id, metric)
            )
    points = [Metric(*m) for m in dict.fromkeys(run.metrics) if _point(*m) not in have]
    for i in range(0, len(points), 1000):
        client.log_batch(run_id, metrics=points[i : i + 1000])
    sent["metric points"] = len(points)
    stored_files = stored_artifacts(client, run_id) if found else {}
    for path, local in sorted(run.artifacts.items()):
        if stored_files.get(path) != os.path.getsize(local):
            folder = path.rsplit("/", 1)[0] if "/" in path else None
            client.log_artifact(run_id, str(local), folder)
            sent["artifacts"] += 1
    status = run.status or UNENDED
    current = client.get_run(run_id).info
    if current.status != status or (run.end_time and current.end_time != run.end_time):
        client.set_terminated(run_id, status, run.end_time)
    return Synced(name, run_id, not found, sent, status)


def sync_run_dir(run_dir: Path | str, uri: str | None = None) -> list[Synced]:
    """Send the journal of ``run_dir`` to the store ``uri`` (default: the store it was
    recorded for); one :class:`Synced` per run, parents first.

    Raises:
        FileNotFoundError: no journal in ``run_dir``.
        ValueError: a damaged journal.
        StoreError: the store is a server that does not answer as MLflow does.
    """
    recorded_uri, runs = _collect(Path(run_dir))
    target = uri or recorded_uri or None
    problem = checked_store(target, TrackingConfig.timeout_s)  # a run's default bound
    if problem:
        raise StoreError(problem)
    tracking = Tracking(target, base=Path(run_dir).resolve().parent)
    synced: dict[str, str] = {}
    done = [_sync_run(tracking, key, run, synced) for key, run in runs.items()]
    return [d for d in done if d is not None]
