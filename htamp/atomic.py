"""Files written whole or not at all: into a temporary file beside the target, then renamed.

A full disk, a crash or a kill mid-write leaves the previous file (or none), never a
truncated one to be read back by a resume or logged as an artifact. ``os.replace`` is
atomic within one file system, which the temporary file beside the target guarantees.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any


def temporary_beside(path: Path) -> Path:
    """A hidden temporary name beside ``path``, keeping its suffix (writers that pick the
    format from the name, such as imageio's, still pick the right one)."""
    return path.with_name(f".{path.stem}.{os.getpid()}.tmp{path.suffix}")


@contextmanager
def atomic_path(path: Path | str) -> Iterator[Path]:
    """Yield a temporary path to write; on success it replaces ``path`` (parents made),
    on any error it is removed and ``path`` is left as it was (an OSError that names no
    file, as a full disk's write into an open file, is raised again naming ``path``)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = temporary_beside(path)
    try:
        yield tmp
        os.replace(tmp, path)
    except OSError as err:
        if err.filename is None:  # a write into an open file names none: name the one meant
            raise OSError(err.errno, err.strerror, str(path)) from err
        raise
    finally:
        tmp.unlink(missing_ok=True)


def write_text(path: Path | str, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically; returns the path."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)


def write_bytes(path: Path | str, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically; returns the path."""
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)
    return Path(path)


def write_json(path: Path | str, data: Any, indent: int = 2) -> Path:
    """Write ``data`` as JSON to ``path`` atomically; returns the path."""
    return write_text(path, json.dumps(data, indent=indent))


def torch_save(obj: Any, path: Path | str) -> Path:
    """``torch.save(obj)`` to ``path`` atomically; returns the path. Serialised in memory
    first: torch's own file writer reports a full disk as a RuntimeError without the
    system's reason, a plain write as the OSError it is."""
    import io

    import torch

    buffer = io.BytesIO()
    torch.save(obj, buffer)
    return write_bytes(path, buffer.getvalue())
