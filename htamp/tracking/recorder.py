"""A handle on one MLflow run: buffered metrics, params in batches, tags, artifacts."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from mlflow.entities import Metric, Param, RunTag

from htamp.tracking.journal import Journal, now_ms
from htamp.tracking.link import StoreLink
from htamp.tracking.params import batches, flatten


class Recorder:
    """Records into one run. Metrics are buffered and sent with ``log_batch``, since one
    call per value into a SQLite store costs milliseconds each. With a ``journal`` every
    call is written there first, under the run's ``key``; with a ``link`` the calls go
    through it, so that a lost store is noticed once and then skipped or fatal
    (``tracking.on_lost``)."""

    def __init__(
        self,
        client: Any,
        run_id: str,
        flush_every: int = 1000,
        journal: Journal | None = None,
        key: str | None = None,
        link: StoreLink | None = None,
    ) -> None:
        self.client = client
        """The MLflow client of the store (an ``MlflowClient``, or a retrying wrapper of one)."""
        self.run_id = run_id
        """The run recorded into."""
        self.flush_every = min(flush_every, 1000)
        """Buffered metric values per batch (MLflow accepts at most 1000)."""
        self.journal = journal
        """Where every call is kept (None: nowhere)."""
        self.key = key or run_id
        """The run's journal key."""
        self.link = link or StoreLink("", "stop")
        """The store's state, shared by the recorders of one invocation."""
        self._metrics: list[Metric] = []
        self.latest: dict[str, float] = {}
        """The last value logged of every metric (the run's result: summaries, objectives)."""

    def _keep(self, op: str, **data: Any) -> None:
        if self.journal is not None:
            self.journal.write(op, self.key, **data)

    def log_metrics(self, metrics: Mapping[str, float], step: int = 0) -> None:
        """Buffer metric values at ``step``; sent in batches."""
        now = now_ms()
        values = {k: float(v) for k, v in metrics.items()}
        self._keep("metrics", step=int(step), time=now, values=values)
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
            self.link.call(self.client.log_batch, self.run_id, metrics=chunk)

    def log_params(self, params: Mapping[str, object]) -> None:
        """Log (nested) params, flattened to dotted keys, 100 per call."""
        flat = flatten(dict(params))
        self._keep("params", params=flat)
        for chunk in batches(flat):
            params_list = [Param(k, v) for k, v in chunk.items()]
            self.link.call(self.client.log_batch, self.run_id, params=params_list)

    def set_tags(self, tags: Mapping[str, object]) -> None:
        """Set string tags."""
        strings = {k: str(v) for k, v in tags.items()}
        self._keep("tags", tags=strings)
        items = [RunTag(k, v) for k, v in strings.items()]
        for i in range(0, len(items), 100):
            self.link.call(self.client.log_batch, self.run_id, tags=items[i : i + 100])

    def log_artifact(self, path: Path | str, artifact_path: str | None = None) -> None:
        """Copy one file into the run's artifacts."""
        if self.journal is not None:
            self.journal.keep(self.key, path, artifact_path)
        self.link.call(self.client.log_artifact, self.run_id, str(path), artifact_path)

    def log_artifacts(self, directory: Path | str, artifact_path: str | None = None) -> None:
        """Copy a directory's files into the run's artifacts."""
        if Path(directory).is_dir() and any(Path(directory).iterdir()):
            if self.journal is not None:
                self.journal.keep(self.key, directory, artifact_path)
            self.link.call(self.client.log_artifacts, self.run_id, str(directory), artifact_path)

    def end(self, status: str = "FINISHED") -> None:
        """Flush and mark the run ``FINISHED``, ``FAILED`` or ``KILLED`` (also when the
        journal cannot take the line: the store still learns how the run ended)."""
        try:
            self._keep("end", status=status, time=now_ms())
        finally:
            try:
                self.flush()
            finally:
                self.link.call(self.client.set_terminated, self.run_id, status)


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
