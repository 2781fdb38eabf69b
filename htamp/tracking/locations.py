"""Where the tracking store is: the URI in use and a SQLite store's file (no mlflow needed)."""

from __future__ import annotations

import os
from pathlib import Path
from urllib.parse import urlparse

#: Store used when neither ``tracking.uri`` nor ``MLFLOW_TRACKING_URI`` is set.
DEFAULT_DB = Path("outputs") / "mlflow.db"
DEFAULT_ARTIFACTS = Path("outputs") / "artifacts"
#: Where ``mlflow ui`` serves by default.
LOCAL_UI = "http://127.0.0.1:5000"


def configured_uri(uri: str | None) -> str | None:
    """``uri``, else ``$MLFLOW_TRACKING_URI``, else None (the default store)."""
    return uri or os.environ.get("MLFLOW_TRACKING_URI") or None


def resolve_uri(uri: str | None, base: Path | None = None) -> str:
    """``uri``, else ``$MLFLOW_TRACKING_URI``, else SQLite under ``<base>/outputs``."""
    chosen = configured_uri(uri)
    if chosen:
        return chosen
    db = (base or Path.cwd()).resolve() / DEFAULT_DB
    db.parent.mkdir(parents=True, exist_ok=True)
    return f"sqlite:///{db}"


def sqlite_path(uri: str) -> Path | None:
    """The database file of a ``sqlite:`` URI, read as SQLAlchemy reads it: three slashes
    then a path relative to the working directory (``sqlite:///mlflow.db``), four for an
    absolute one (``sqlite:////tmp/mlflow.db``); None for memory or any other store."""
    if not uri.startswith("sqlite:"):
        return None
    path = urlparse(uri).path
    path = path[1:] if path.startswith("/") else path
    return Path(path) if path and path != ":memory:" else None


def run_url(uri: str, experiment_id: str, run_id: str) -> str:
    """The URL of run ``run_id`` in the MLflow UI: on the tracking server itself, or on
    the ``mlflow ui`` of a local store."""
    base = uri.rstrip("/") if uri.startswith(("http://", "https://")) else LOCAL_UI
    return f"{base}/#/experiments/{experiment_id}/runs/{run_id}"


def where_to_look(uri: str, experiment_id: str, run_id: str) -> str:
    """What to do to see run ``run_id``: open its URL on a tracking server, or serve the
    local store with ``mlflow ui`` first."""
    url = run_url(uri, experiment_id, run_id)
    if uri.startswith(("http://", "https://")):
        return f"open {url}"
    return f"mlflow ui --backend-store-uri {uri}   then open {url}"
