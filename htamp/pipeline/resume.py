"""Resuming an invocation: its run record, and ``htamp resume=<run id or directory>``.

Every invocation keeps ``htamp_run.json`` in its run directory: its MLflow run, the store,
the directory it started from, and each stage's run and status, rewritten whole after
every change. ``htamp resume=...`` reads it back and re-runs the invocation with the
overrides it was started with, in the same run directory, so that the stages that
finished are restored from their files and the others continue from what they left in
``<run dir>/resume/`` (the motion curriculum's checkpoint).
"""

from __future__ import annotations

import json
import os
from dataclasses import asdict, dataclass, field
from pathlib import Path

import yaml

from htamp import atomic
from htamp.pipeline.context import UserError

RUN_FILE = "htamp_run.json"
"""The run record, in the run directory."""
STATE_DIR = "resume"
"""Where stages keep what a resume needs, in the run directory (not an artifact)."""
LOCK_FILE = ".htamp.lock"
"""Held by the process running the invocation (a second one refuses to start)."""
FINISHED = "FINISHED"


@dataclass
class RunRecord:
    """What ``htamp_run.json`` holds."""

    run_id: str | None = None
    """The invocation's MLflow run (None without tracking)."""
    tracking_uri: str | None = None
    """The store it records into."""
    cwd: str = ""
    """The directory the invocation was started from (relative paths resolve against it)."""
    status: str = "RUNNING"
    """The invocation's status: RUNNING, FINISHED, FAILED or KILLED."""
    stages: dict[str, dict[str, str | None]] = field(default_factory=dict)
    """Stage name -> ``{"run_id": ..., "status": ...}``."""

    def stage_status(self, name: str) -> str | None:
        """The status of stage ``name`` (None: it never started)."""
        entry = self.stages.get(name)
        return entry["status"] if entry else None

    def write(self, run_dir: Path) -> None:
        """Rewrite the record whole."""
        atomic.write_json(run_dir / RUN_FILE, asdict(self))

    @classmethod
    def read(cls, run_dir: Path) -> RunRecord:
        """The record of ``run_dir``.

        Raises:
            UserError: there is none, or it is not readable.
        """
        path = run_dir / RUN_FILE
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
            return cls(**data)
        except FileNotFoundError as err:
            raise UserError(
                f"resume: {run_dir} holds no {RUN_FILE}: not the run directory of an htamp invocation"
            ) from err
        except (OSError, ValueError, TypeError) as err:
            raise UserError(f"resume: {path} is not readable ({err})") from err


def _run_dir_of(value: str, uri: str | None) -> Path:
    """The run directory ``value`` names: itself, or the directory of MLflow run ``value``."""
    path = Path(os.path.expanduser(value))
    if path.is_dir():
        return path.resolve()
    if path.name == RUN_FILE and path.is_file():
        return path.parent.resolve()
    if "/" in value or not value.isalnum():
        raise UserError(f"resume: {value} is neither a run directory nor an MLflow run id")
    from mlflow.exceptions import MlflowException

    from htamp.tracking.runs import open_client, resolve_uri

    client = open_client(resolve_uri(uri))
    try:
        run = client.get_run(value)
    except MlflowException as err:
        raise UserError(
            f"resume: no MLflow run {value} in {client.tracking_uri} (give its run directory, "
            "or the store with tracking.uri=...)"
        ) from err
    tags = run.data.tags
    if tags.get("htamp.stage") not in (None, "pipeline"):
        parent = tags.get("mlflow.parentRunId", "?")
        raise UserError(
            f"resume: run {value} is the {tags['htamp.stage']!r} run of an invocation; "
            f"resume the invocation: resume={parent}"
        )
    if "htamp.output_dir" not in tags:
        raise UserError(f"resume: run {value} was not recorded by htamp (no htamp.output_dir)")
    return Path(tags["htamp.output_dir"])


def _quote(value: str) -> str:
    """``value`` as a quoted Hydra override value."""
    return "'" + value.replace("\\", "\\\\").replace("'", "\\'") + "'"


def resume_arguments(value: str, others: list[str]) -> tuple[list[str], Path]:
    """The command line that continues the invocation ``value`` names, and the directory to
    start it from.

    Args:
        value: a run directory, its ``htamp_run.json``, or the invocation's MLflow run id.
        others: the other command-line arguments; only ``tracking.uri=...`` (where to look
            the run id up) is allowed, since a resume runs the config it was started with.

    Raises:
        UserError: nothing to resume there, or other overrides given.
    """
    uri = None
    for arg in others:
        if arg.startswith("tracking.uri="):
            uri = arg.split("=", 1)[1]
        else:
            raise UserError(
                f"resume: continues an invocation with the config it started with; "
                f"it takes no other overrides (got '{arg}')"
            )
    run_dir = _run_dir_of(value, uri)
    record = RunRecord.read(run_dir)
    saved = run_dir / ".hydra" / "overrides.yaml"
    try:
        overrides = yaml.safe_load(saved.read_text(encoding="utf-8")) or []
    except (OSError, yaml.YAMLError) as err:
        raise UserError(f"resume: cannot read the invocation's overrides {saved} ({err})") from err
    if not isinstance(overrides, list) or not all(isinstance(o, str) for o in overrides):
        raise UserError(f"resume: {saved} is not a list of overrides")
    kept = [o for o in overrides if not o.startswith("resume=")]
    args = [*kept, f"hydra.run.dir={_quote(str(run_dir))}", f"resume={_quote(str(run_dir))}"]
    return args, Path(record.cwd or run_dir)
