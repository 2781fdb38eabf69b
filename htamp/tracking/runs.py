"""The store, experiments and the run layout: sweep run -> invocation run -> stage runs."""

from __future__ import annotations

import logging
import os
from collections.abc import Mapping
from pathlib import Path

from mlflow.exceptions import MlflowException
from mlflow.tracking import MlflowClient
from mlflow.utils.mlflow_tags import MLFLOW_PARENT_RUN_ID, MLFLOW_RUN_NAME

from htamp.tracking.recorder import Recorder

#: Store used when neither ``tracking.uri`` nor ``MLFLOW_TRACKING_URI`` is set.
DEFAULT_DB = Path("outputs") / "mlflow.db"
DEFAULT_ARTIFACTS = Path("outputs") / "artifacts"

# Alembic logs every schema migration at INFO when a new SQLite store is created.
# MLflow logs its own table creation at INFO; neither is news to an htamp user.
for _name in ("alembic", "mlflow.store.db.utils"):
    logging.getLogger(_name).setLevel(logging.WARNING)


def resolve_uri(uri: str | None, base: Path | None = None) -> str:
    """``uri``, else ``$MLFLOW_TRACKING_URI``, else SQLite under ``<base>/outputs``."""
    if uri:
        return uri
    if os.environ.get("MLFLOW_TRACKING_URI"):
        return os.environ["MLFLOW_TRACKING_URI"]
    db = (base or Path.cwd()).resolve() / DEFAULT_DB
    db.parent.mkdir(parents=True, exist_ok=True)
    return f"sqlite:///{db}"


class Tracking:
    """An MLflow store and the runs htamp creates in it."""

    def __init__(self, uri: str | None = None, artifact_root: str | None = None,
                 flush_every: int = 1000, base: Path | None = None) -> None:
        base = (base or Path.cwd()).resolve()
        self.uri = resolve_uri(uri, base)
        """Tracking URI in use."""
        local = self.uri.startswith("sqlite:") and not uri and "MLFLOW_TRACKING_URI" not in os.environ
        root = artifact_root or (str(base / DEFAULT_ARTIFACTS) if local else None)
        self.artifact_root = Path(root).resolve().as_uri() if root and "://" not in root else root
        """Artifact location given to new experiments (None: the store's default)."""
        self.flush_every = flush_every
        """Metric values per batch."""
        self.client = MlflowClient(tracking_uri=self.uri)
        """The MLflow client."""

    def experiment_id(self, name: str) -> str:
        """Get or create the experiment ``name``; safe when parallel jobs race to create it."""
        found = self.client.get_experiment_by_name(name)
        if found is not None:
            return found.experiment_id
        location = f"{self.artifact_root}/{name}" if self.artifact_root else None
        try:
            return self.client.create_experiment(name, artifact_location=location)
        except MlflowException:
            found = self.client.get_experiment_by_name(name)
            if found is None:
                raise
            return found.experiment_id

    def start_run(self, experiment: str, run_name: str, tags: Mapping[str, object] | None = None,
                  parent_run_id: str | None = None) -> Recorder:
        """Create a RUNNING run, nested under ``parent_run_id`` when given."""
        all_tags = {MLFLOW_RUN_NAME: run_name, **{k: str(v) for k, v in (tags or {}).items()}}
        if parent_run_id:
            all_tags[MLFLOW_PARENT_RUN_ID] = parent_run_id
        run = self.client.create_run(self.experiment_id(experiment), tags=all_tags, run_name=run_name)
        return Recorder(self.client, run.info.run_id, self.flush_every)

    def status(self, run_id: str) -> str:
        """Current status of a run (``RUNNING``, ``FINISHED``, ``FAILED``, ``KILLED``)."""
        return self.client.get_run(run_id).info.status


def open_tracking(enabled: bool, uri: str | None = None, artifact_root: str | None = None,
                  flush_every: int = 1000) -> Tracking | None:
    """The store of a run's ``tracking`` config, or None when tracking is off."""
    return Tracking(uri, artifact_root, flush_every) if enabled else None
