"""The store, experiments and the run layout: sweep run -> invocation run -> stage runs."""

from __future__ import annotations

import functools
import logging
import os
import random
import time
import uuid
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from filelock import FileLock
from mlflow.entities import Run
from mlflow.exceptions import MlflowException
from mlflow.tracking import MlflowClient
from mlflow.utils.mlflow_tags import MLFLOW_PARENT_RUN_ID, MLFLOW_RUN_NAME

from htamp.tracking import store_template
from htamp.tracking.errors import StoreError
from htamp.tracking.journal import KEY_TAG, Journal, now_ms
from htamp.tracking.link import StoreLink
from htamp.tracking.locations import DEFAULT_ARTIFACTS, resolve_uri, sqlite_path
from htamp.tracking.provenance import owner_alive
from htamp.tracking.recorder import Recorder

log = logging.getLogger(__name__)

# Alembic logs every schema migration at INFO when a new SQLite store is created.
# MLflow logs its own table creation at INFO; neither is news to an htamp user.
logging.getLogger("alembic").setLevel(logging.WARNING)
# It also logs every failed transaction with its traceback before raising it; the error
# reaches the caller (a full disk, for one, is then told in one line by htamp.cli).
logging.getLogger("mlflow.store.db.utils").setLevel(logging.CRITICAL)

#: Tries of one store call while SQLite answers "database is locked" (a writer held the file
#: past MLflow's 20 s busy timeout), with jittered exponential waits from 0.2 s.
LOCKED_TRIES = 8


class RetryingClient:
    """An MlflowClient whose calls are retried while SQLite says "database is locked".

    A store call is one transaction, so a call that failed on the lock changed nothing
    and can be repeated as it is.
    """

    def __init__(
        self, client: MlflowClient, tries: int = LOCKED_TRIES, first_wait_s: float = 0.2
    ) -> None:
        self._client, self._tries, self._wait = client, tries, first_wait_s

    def __getattr__(self, name: str) -> Any:
        if name.startswith("__") or name in ("_client", "_tries", "_wait"):
            raise AttributeError(name)  # while unpickling, before __init__'s attributes exist
        attr = getattr(self._client, name)
        if not callable(attr):
            return attr

        @functools.wraps(attr)
        def call(*args: Any, **kwargs: Any) -> Any:
            return retry_locked(lambda: attr(*args, **kwargs), self._tries, self._wait)

        return call


def retry_locked(
    fn: Callable[[], Any], tries: int = LOCKED_TRIES, first_wait_s: float = 0.2
) -> Any:
    """``fn()``, repeated while it fails with SQLite's "database is locked"."""
    for attempt in range(tries):
        try:
            return fn()
        except Exception as err:  # noqa: BLE001 - MLflow wraps the driver's error in several types
            if "database is locked" not in str(err) or attempt == tries - 1:
                raise
            time.sleep(first_wait_s * 2**attempt * (0.5 + random.random()))
    raise AssertionError("unreachable")


def open_client(uri: str) -> MlflowClient:
    """An MlflowClient of ``uri``. A SQLite store's schema is created or migrated (which
    MLflow does when the client is made) under a file lock beside the database, so that any
    number of processes may open a new or old store at once: MLflow's migration is not safe
    against a second process doing the same."""
    path = sqlite_path(uri)
    if path is None:
        return MlflowClient(tracking_uri=uri)
    path.parent.mkdir(parents=True, exist_ok=True)
    with FileLock(f"{path}.lock", timeout=600):
        new = not path.exists()
        copied = new and store_template.copy_template(path)
        client = _opened(uri, path)
        if new and not copied:
            store_template.keep_as_template(path)
    return client


def _opened(uri: str, path: Path) -> MlflowClient:
    """An MlflowClient of the SQLite store at ``path``, its schema made or migrated."""
    try:
        client = retry_locked(lambda: MlflowClient(tracking_uri=uri))
        retry_locked(lambda: client.search_experiments(max_results=1))
    except Exception as err:  # noqa: BLE001 - SQLAlchemy, alembic and MLflow each raise their own
        cause = str(getattr(err, "orig", None) or err).strip().splitlines()
        raise StoreError(
            f"tracking store {path}: cannot be opened as an MLflow store "
            f"({cause[0] if cause else type(err).__name__}); move the file away to start a "
            "new store, or choose another with tracking.uri=..."
        ) from err
    return client


class Tracking:
    """An MLflow store and the runs htamp creates in it."""

    def __init__(
        self,
        uri: str | None = None,
        artifact_root: str | None = None,
        flush_every: int = 1000,
        base: Path | None = None,
        journal_dir: Path | None = None,
        on_lost: str = "stop",
    ) -> None:
        """The store at ``uri`` (see :func:`resolve_uri`); with ``journal_dir`` (a run
        directory) every call is also kept in its journal, and ``on_lost`` says what a
        lost server does to the run (:class:`~htamp.tracking.link.StoreLink`)."""
        base = (base or Path.cwd()).resolve()
        self.uri = resolve_uri(uri, base)
        """Tracking URI in use."""
        local = (
            self.uri.startswith("sqlite:") and not uri and "MLFLOW_TRACKING_URI" not in os.environ
        )
        root = artifact_root or (str(base / DEFAULT_ARTIFACTS) if local else None)
        self.artifact_root = Path(root).resolve().as_uri() if root and "://" not in root else root
        """Artifact location given to new experiments (None: the store's default)."""
        self.flush_every = flush_every
        """Metric values per batch."""
        self.client = RetryingClient(open_client(self.uri))
        """The MLflow client (calls retried while SQLite is locked)."""
        self.journal = Journal(journal_dir, self.uri) if journal_dir is not None else None
        """Where every run's calls are kept (None: nowhere)."""
        hint = (
            f"`htamp sync {journal_dir}` sends what it missed"
            if journal_dir is not None
            else "what it missed is not kept"
        )
        self.link = StoreLink(self.uri, on_lost, hint)
        """Whether the server still answers (shared by this store's recorders)."""
        self._keys: dict[str, str] = {}  # run id -> journal key, for the runs opened here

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

    def start_run(
        self,
        experiment: str,
        run_name: str,
        tags: Mapping[str, object] | None = None,
        parent_run_id: str | None = None,
    ) -> Recorder:
        """Create a RUNNING run, nested under ``parent_run_id`` when given."""
        key = uuid.uuid4().hex
        all_tags = {MLFLOW_RUN_NAME: run_name, **{k: str(v) for k, v in (tags or {}).items()}}
        if self.journal is not None:
            all_tags[KEY_TAG] = key
            parent_key = self._keys.get(parent_run_id or "")
            self.journal.write(
                "start",
                key,
                experiment=experiment,
                run_name=run_name,
                tags=all_tags,
                parent_key=parent_key,
                parent_run_id=None if parent_key else parent_run_id,
                time=now_ms(),
            )
        if parent_run_id:
            all_tags[MLFLOW_PARENT_RUN_ID] = parent_run_id
        run = self.link.call(
            lambda: self.client.create_run(
                self.experiment_id(experiment), tags=all_tags, run_name=run_name
            )
        )
        run_id = run.info.run_id if run is not None else f"offline-{key}"
        self._keys[run_id] = key
        return Recorder(self.client, run_id, self.flush_every, self.journal, key, self.link)

    def reopen_run(self, run_id: str, tags: Mapping[str, object] | None = None) -> Recorder:
        """Set an ended run RUNNING again (a resume records into the same run), with ``tags``
        (the new owner's) and without the reason it ended."""
        self.client.update_run(run_id, status="RUNNING")
        stored = self.client.get_run(run_id).data.tags
        if "htamp.end_reason" in stored:
            self.client.delete_tag(run_id, "htamp.end_reason")
        key = stored.get(KEY_TAG) or uuid.uuid4().hex  # runs recorded before journals had none
        self._keys[run_id] = key
        recorder = Recorder(self.client, run_id, self.flush_every, self.journal, key, self.link)
        if self.journal is not None:
            self.journal.write("reopen", key, run_id=run_id, time=now_ms())
            self.journal.write("delete_tag", key, tag="htamp.end_reason")
            tags = {**(tags or {}), KEY_TAG: key}
        recorder.set_tags(tags or {})
        return recorder

    def reconcile(self) -> list[str]:
        """Mark FAILED every RUNNING run whose owning process on this host is gone (SIGKILL,
        power loss), with the tag ``htamp.end_reason``; returns their ids."""
        experiments = [e.experiment_id for e in self.client.search_experiments()]
        if not experiments:
            return []
        found = self.client.search_runs(
            experiments, "attributes.status = 'RUNNING'", max_results=5000
        )
        ended = [run.info.run_id for run in found if self.end_orphan(run)]
        if ended:
            log.warning(
                "marked %d run(s) FAILED whose process had died: %s", len(ended), ", ".join(ended)
            )
        return ended

    def end_orphan(self, seen: Run) -> bool:
        """Mark FAILED a run ``seen`` RUNNING if its owner on this host has died and the store
        still says RUNNING; returns whether it did. The status is read again once the owner
        is known dead: an owner that ended its run and exited after ``seen`` was read must
        keep its FINISHED (a dead owner writes nothing more, so the second read is final)."""
        tags = seen.data.tags
        if owner_alive(tags) is not False:
            return False
        if self.status(seen.info.run_id) != "RUNNING":
            return False
        reason = f"owner process {tags['htamp.pid']} on {tags['htamp.host']} ended without ending the run"
        self.client.set_tag(seen.info.run_id, "htamp.end_reason", reason)
        self.client.set_terminated(seen.info.run_id, "FAILED")
        return True

    def status(self, run_id: str) -> str:
        """Current status of a run (``RUNNING``, ``FINISHED``, ``FAILED``, ``KILLED``)."""
        return self.client.get_run(run_id).info.status


def open_tracking(
    enabled: bool,
    uri: str | None = None,
    artifact_root: str | None = None,
    flush_every: int = 1000,
    base: Path | None = None,
    journal_dir: Path | None = None,
    on_lost: str = "stop",
) -> Tracking | None:
    """The store of a run's ``tracking`` config, or None when tracking is off; the default
    store lies under ``base`` (default: the working directory); ``journal_dir`` and
    ``on_lost`` as :class:`Tracking` takes them."""
    if not enabled:
        return None
    return Tracking(uri, artifact_root, flush_every, base, journal_dir, on_lost)
