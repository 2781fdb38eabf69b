"""Fetching a file another run recorded (e.g. a trained motion policy by MLflow run id)."""

from __future__ import annotations

import tempfile
from pathlib import Path

from mlflow.exceptions import MlflowException
from mlflow.tracking import MlflowClient

from htamp.tracking.runs import open_client, resolve_uri


class ArtifactNotFound(LookupError):
    """The run, or the artifact in it, does not exist; the message says which and where."""


def _has(client: MlflowClient, run_id: str, artifact: str) -> bool:
    parent = str(Path(artifact).parent) if "/" in artifact else None
    return any(f.path == artifact for f in client.list_artifacts(run_id, parent))


def download_run_artifact(
    run_id: str,
    artifact: str,
    *,
    stage: str | None = None,
    uri: str | None = None,
    dst: Path | str | None = None,
) -> Path:
    """Download ``artifact`` (a path inside the run's artifacts) of run ``run_id``.

    When the run itself lacks it and ``stage`` is given, the run's child run tagged
    ``htamp.stage=<stage>`` is searched instead, so that the id of a whole ``htamp``
    invocation works as well as the id of its stage run.

    Args:
        run_id: the MLflow run id.
        artifact: e.g. ``policy.pt``.
        stage: htamp stage whose child run may hold the artifact (``motion``).
        uri: tracking URI (default as everywhere: ``$MLFLOW_TRACKING_URI`` or ``outputs/mlflow.db``).
        dst: directory to download into (default a fresh temporary directory).

    Raises:
        ArtifactNotFound: no such run in the store, or no such artifact in it.
    """
    client = open_client(resolve_uri(uri))
    try:
        run = client.get_run(run_id)
    except MlflowException as err:
        raise ArtifactNotFound(f"no MLflow run {run_id!r} in {client.tracking_uri}") from err
    holder = run.info.run_id
    if not _has(client, holder, artifact) and stage is not None:
        children = client.search_runs(
            [run.info.experiment_id],
            f"tags.mlflow.parentRunId = '{holder}' and tags.`htamp.stage` = '{stage}'",
        )
        holder = next(
            (c.info.run_id for c in children if _has(client, c.info.run_id, artifact)), holder
        )
    if not _has(client, holder, artifact):
        raise ArtifactNotFound(
            f"MLflow run {run_id} has no artifact {artifact!r}"
            + (f" (nor has its {stage!r} stage run)" if stage else "")
        )
    target = Path(dst) if dst is not None else Path(tempfile.mkdtemp(prefix="htamp-artifact-"))
    return Path(client.download_artifacts(holder, artifact, str(target)))
