"""A filesystem that fails under a run (a full disk, a read-only or vanished directory),
told in one line: which path, what the system said.

Every file htamp writes goes through :mod:`htamp.atomic` (a temporary file renamed into
place), so a write that fails leaves the previous file, or none, never half of one; the
stores are SQLite transactions, which a full disk rolls back. What is left is to say so:
:func:`filesystem_problem` finds such a failure anywhere in an exception's chain.
"""

from __future__ import annotations

import errno
import os
import tempfile
from pathlib import Path

#: The errors of a filesystem that cannot take a write, with the words a user knows them by.
FILESYSTEM_ERRORS = {
    errno.ENOSPC: "no space left on the device",
    errno.EDQUOT: "the disk quota is exceeded",
    errno.EROFS: "the filesystem is read-only",
    errno.EACCES: "permission denied",
    errno.EIO: "an input/output error",
}
#: SQLite's words for the same failures (it reports them as OperationalError).
SQLITE_MESSAGES = {
    "database or disk is full": errno.ENOSPC,
    "attempt to write a readonly database": errno.EROFS,
    "disk I/O error": errno.EIO,
}


def unwritable(directory: Path) -> str | None:
    """Why nothing can be written under ``directory`` (its nearest existing ancestor is
    asked), or None when it can be."""
    place = directory.expanduser().absolute()
    while not place.exists() and place != place.parent:
        place = place.parent
    if os.access(place, os.W_OK):
        return None
    try:  # the system's own reason (a read-only filesystem, permissions, a full disk)
        with tempfile.TemporaryFile(dir=place):
            return None
    except OSError as err:
        reason = FILESYSTEM_ERRORS.get(err.errno or 0, os.strerror(err.errno or 0))
        return f"{place}: {reason}, so the run directory {directory} cannot be written"


def _chain(err: BaseException):
    seen: set[int] = set()
    current: BaseException | None = err
    while current is not None and id(current) not in seen:
        seen.add(id(current))
        yield current
        current = current.__cause__ or current.__context__


def filesystem_problem(
    err: BaseException, store_path: str | None = None, run_dir: str | None = None
) -> str | None:
    """One line for a filesystem failure in ``err``'s chain, naming the path (for the
    SQLite store, ``store_path``; a write that names no file, somewhere under
    ``run_dir``); None when the error is something else."""
    for link in _chain(err):
        if isinstance(link, OSError) and link.errno in FILESYSTEM_ERRORS:
            where = link.filename or f"a file under {run_dir or 'the run directory'}"
            return f"{where}: {FILESYSTEM_ERRORS[link.errno]} ({os.strerror(link.errno)})"
        text = str(link)
        for words, code in SQLITE_MESSAGES.items():
            if words in text:
                where = store_path or "the tracking store"
                return f"{where}: {FILESYSTEM_ERRORS[code]} (SQLite: {words})"
    return None
