"""Real servers for tests, on loopback: ``make mlflow-server`` with a SQLite backend store."""

from __future__ import annotations

import contextlib
import os
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from collections.abc import Iterator
from pathlib import Path

from htamp.tracking.store_template import copy_template


def free_port() -> int:
    """A TCP port nobody listens on at 127.0.0.1 right now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _healthy(url: str) -> bool:
    try:
        with urllib.request.urlopen(f"{url}/health", timeout=2) as reply:
            return reply.status == 200
    except OSError:
        return False


REPO = Path(__file__).resolve().parents[2]


@contextlib.contextmanager
def mlflow_server(root: Path, startup_s: float = 120.0) -> Iterator[str]:
    """Start the README's ``make mlflow-server`` (this interpreter's environment as the venv,
    its SQLite backend and proxied artifacts under ``root``); yields its URL and stops it."""
    port = free_port()
    url = f"http://127.0.0.1:{port}"
    root.mkdir(parents=True, exist_ok=True)
    copy_template(root / "server.db")  # the schema htamp's stores start from, when made
    log = (root / "server.log").open("w")
    venv = Path(sys.executable).parents[1]
    stamp = venv / ".htamp-installed"
    proc = subprocess.Popen(
        [
            "make",
            "--no-print-directory",
            "-C",
            str(REPO),
            "-o",
            str(stamp),
            "mlflow-server",
            f"VENV={venv}",
            f"STAMP={stamp}",
            f"MLFLOW_PORT={port}",
            f"MLFLOW_BACKEND=sqlite:///{root / 'server.db'}",
            f"MLFLOW_ARTIFACTS={root / 'artifacts'}",
            "MLFLOW_WORKERS=1",
        ],
        stdout=log,
        stderr=subprocess.STDOUT,
        start_new_session=True,
    )
    try:
        deadline = time.monotonic() + startup_s
        while not _healthy(url):
            if proc.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError(
                    f"mlflow server did not start: {(root / 'server.log').read_text()[-2000:]}"
                )
            time.sleep(0.5)
        yield url
    finally:
        _stop_group(proc)
        log.close()


def _stop_group(proc: subprocess.Popen, grace_s: float = 20.0) -> None:
    """SIGTERM to the process group (make, mlflow and its workers), SIGKILL after ``grace_s``."""
    with contextlib.suppress(ProcessLookupError):
        os.killpg(proc.pid, signal.SIGTERM)
    deadline = time.monotonic() + grace_s
    while time.monotonic() < deadline:
        proc.poll()
        try:
            os.killpg(proc.pid, 0)
        except ProcessLookupError:
            return
        time.sleep(0.2)
    with contextlib.suppress(ProcessLookupError):
        os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
