"""A handle on one MLflow run: buffered metrics, params in batches, tags, artifacts."""

from __future__ import annotations

import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from mlflow.entities import Metric, Param, RunTag

from htamp.tracking.params import batches, flatten


class Recorder:
    """Records into one run. Metrics are buffered and sent with ``log_batch``, since one
    call per value into a SQLite store costs milliseconds each."""

    def __init__(self, client: Any, run_id: str, flush_every: int = 1000) -> None:
        self.client = client
        """The MLflow client of the store (an ``MlflowClient``, or a retrying wrapper of one)."""
        self.run_id = run_id
        """The run recorded into."""
        self.flush_every = min(flush_every, 1000)
        """Buffered metric values per batch (MLflow accepts at most 1000)."""
        self._metrics: list[Metric] = []
        self.latest: dict[str, float] = {}
        """The last value logged of every metric (the run's result: summaries, objectives)."""

    def log_metrics(self, metrics: Mapping[str, float], step: int = 0) -> None:
        """Buffer metric values at ``step``; sent in batches."""
        now = int(time.time() * 1000)
        values = {k: float(v) for k, v in metrics.items()}
        self.latest.update(values)
        self._metrics.extend(Metric(k, v, now, int(step)) for k, v in values.items())
        if len(self._metrics) >= self.flush_every:
            self.flush()

    def flush(self) -> None:
        """Send buffered metrics."""
        while self._metrics:
            chunk, self._metrics = (
                self._metrics[: self.flush_every],
                self._metrics[self.flush_every :],
            )
            self.client.log_batch(self.run_id, metrics=chunk)

    def log_params(self, params: Mapping[str, object]) -> None:
        """Log (nested) params, flattened to dotted keys, 100 per call."""
        for chunk in batches(flatten(dict(params))):
            self.client.log_batch(self.run_id, params=[Param(k, v) for k, v in chunk.items()])

    def set_tags(self, tags: Mapping[str, object]) -> None:
        """Set string tags."""
        items = [RunTag(k, str(v)) for k, v in tags.items()]
        for i in range(0, len(items), 100):
            self.client.log_batch(self.run_id, tags=items[i : i + 100])

    def log_artifact(self, path: Path | str, artifact_path: str | None = None) -> None:
        """Copy one file into the run's artifacts."""
        self.client.log_artifact(self.run_id, str(path), artifact_path)

    def log_artifacts(self, directory: Path | str, artifact_path: str | None = None) -> None:
        """Copy a directory's files into the run's artifacts."""
        if Path(directory).is_dir() and any(Path(directory).iterdir()):
            self.client.log_artifacts(self.run_id, str(directory), artifact_path)

    def end(self, status: str = "FINISHED") -> None:
        """Flush and mark the run ``FINISHED``, ``FAILED`` or ``KILLED``."""
        try:
            self.flush()
        finally:
            self.client.set_terminated(self.run_id, status)


class NullRecorder:
    """Records nothing (``tracking=none``); artifacts stay in the run directory."""

    run_id: str | None = None

    def __init__(self) -> None:
        self.latest: dict[str, float] = {}
        """The last value logged of every metric, as :attr:`Recorder.latest`."""

    def log_metrics(self, metrics: Mapping[str, float], step: int = 0) -> None:
        """Keep only the last values."""
        self.latest.update({k: float(v) for k, v in metrics.items()})

    def flush(self) -> None:
        """Nothing buffered."""

    def log_params(self, params: Mapping[str, object]) -> None:
        """Discard."""

    def set_tags(self, tags: Mapping[str, object]) -> None:
        """Discard."""

    def log_artifact(self, path: Path | str, artifact_path: str | None = None) -> None:
        """Discard."""

    def log_artifacts(self, directory: Path | str, artifact_path: str | None = None) -> None:
        """Discard."""

    def end(self, status: str = "FINISHED") -> None:
        """Nothing to end."""
