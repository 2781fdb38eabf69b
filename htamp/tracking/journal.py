"""Everything an invocation sends to the tracking store, kept in its run directory as it
happens, so that what a lost store missed can be sent later (``htamp sync <run dir>``).

Layout, under the run directory::

    tracking/journal.jsonl        one JSON object a line, appended and flushed per call
    tracking/artifacts/<key>/...  every artifact as it was logged (hard links where the
                                  filesystem allows, else copies)

Each line has ``op`` and, but for the header, ``key``: the run's journal key, a random
hex id also set on the run as the tag ``htamp.journal_key`` (how a sync finds a run it
sent before). Operations: ``journal`` (header: format, store URI), ``start``
(experiment, run name, tags, ``parent_key`` or ``parent_run_id``, start time),
``reopen``, ``params``, ``tags``, ``delete_tag``, ``metrics`` (step, time in ms,
values), ``artifacts`` (a kept file or directory and its artifact path) and ``end``
(status, time).
"""

from __future__ import annotations

import json
import os
import shutil
import threading
import time
from pathlib import Path
from typing import Any

FORMAT = 1
"""Version of the journal's line format."""
DIRECTORY = "tracking"
"""The journal's directory inside a run directory."""
FILE = "journal.jsonl"
"""The journal's file inside :data:`DIRECTORY`."""
KEY_TAG = "htamp.journal_key"
"""The tag that names a run's journal key in the store."""


def journal_path(run_dir: Path | str) -> Path:
    """Where the journal of the invocation in ``run_dir`` lies."""
    return Path(run_dir) / DIRECTORY / FILE


def now_ms() -> int:
    """Wall-clock time in milliseconds, as MLflow stamps runs and metrics."""
    return int(time.time() * 1000)


def _link_or_copy(src: str, dst: str) -> None:
    """``dst`` becomes the file ``src`` is now (a kept artifact logged again is replaced)."""
    if os.path.lexists(dst):
        os.unlink(dst)
    try:
        os.link(src, dst)
    except OSError:  # another filesystem, or one without hard links
        shutil.copy2(src, dst)


class Journal:
    """The append-only record of one run directory's tracking calls."""

    def __init__(self, run_dir: Path | str, uri: str) -> None:
        """Open (or continue, on a resume) the journal of ``run_dir`` for the store ``uri``."""
        self.root = Path(run_dir) / DIRECTORY
        """The journal's directory."""
        self.root.mkdir(parents=True, exist_ok=True)
        self.path = self.root / FILE
        """The JSON-lines file."""
        self._lock = threading.Lock()
        # Line-buffered: each operation reaches the file as it is written (a motion stage
        # writes one per finished episode, so the file stays open).
        self._out = self.path.open("a", encoding="utf-8", buffering=1)
        self.write("journal", None, format=FORMAT, uri=uri, time=now_ms())

    def write(self, op: str, key: str | None, **data: Any) -> None:
        """Append one operation and flush it to the file."""
        line = json.dumps({"op": op, **({"key": key} if key else {}), **data}, default=str)
        with self._lock:
            try:
                self._out.write(line + "\n")
            except OSError as err:  # a full disk: name the file the line was for
                raise OSError(err.errno, err.strerror, str(self.path)) from err

    def keep(self, key: str, path: Path | str, artifact_path: str | None) -> None:
        """Keep the file or directory ``path`` as it is now, logged under ``artifact_path``."""
        src = Path(path)
        where = self.root / "artifacts" / key / (artifact_path or "")
        try:
            kept = self._copy(src, where)
        except OSError as err:  # a copy's write into an open file names none
            if err.filename is None:
                raise OSError(err.errno, err.strerror, str(where)) from err
            raise
        self.write(
            "artifacts",
            key,
            kept=str(kept.relative_to(self.root)),
            dir=src.is_dir(),
            artifact_path=artifact_path,
        )

    @staticmethod
    def _copy(src: Path, where: Path) -> Path:
        """``src`` (a file or a directory) linked or copied under ``where``; the kept path."""
        if src.is_dir():
            shutil.copytree(src, where, copy_function=_link_or_copy, dirs_exist_ok=True)
            kept = where
        else:
            where.mkdir(parents=True, exist_ok=True)
            kept = where / src.name
            _link_or_copy(str(src), str(kept))
        return kept


def read_journal(run_dir: Path | str) -> list[dict[str, Any]]:
    """The operations of the journal in ``run_dir``, in order; a last line cut short (a
    process killed while writing it) is left out.

    Raises:
        FileNotFoundError: no journal there.
        ValueError: a line before the last is not an operation.
    """
    path = journal_path(run_dir)
    if not path.is_file():
        raise FileNotFoundError(f"{run_dir} holds no tracking journal ({path} does not exist)")
    lines = path.read_text(encoding="utf-8").splitlines()
    ops = []
    for number, line in enumerate(lines, 1):
        try:
            op = json.loads(line)
        except ValueError:
            if number == len(lines):
                break
            raise ValueError(f"{path}: line {number} is not a journal operation") from None
        if not isinstance(op, dict) or "op" not in op:
            raise ValueError(f"{path}: line {number} is not a journal operation")
        ops.append(op)
    return ops
