"""Where a run came from: the git commit of the htamp checkout, and the process that owns it
(and the most memory it has held)."""

from __future__ import annotations

import os
import resource
import socket
import subprocess
from functools import lru_cache
from pathlib import Path

PROJECT_ROOT = Path(__file__).resolve().parents[2]


def _git(*args: str) -> str | None:
    try:
        out = subprocess.run(
            ["git", "-C", str(PROJECT_ROOT), *args],
            capture_output=True,
            text=True,
            timeout=10,
            check=True,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip()


@lru_cache(maxsize=1)
def git_tags() -> dict[str, str]:
    """``git.commit`` (``unknown`` outside a checkout) and ``git.dirty``."""
    commit = _git("rev-parse", "HEAD") or "unknown"
    status = _git("status", "--porcelain", "--untracked-files=no")
    return {"git.commit": commit, "git.dirty": str(bool(status)).lower()}


def process_start(pid: int) -> str | None:
    """When process ``pid`` started, in clock ticks since boot (Linux ``/proc``), or None
    when no such process exists; with the pid it names one process even after pid reuse."""
    try:
        stat = open(f"/proc/{pid}/stat").read()  # noqa: SIM115 - one read
    except OSError:
        return None
    return stat.rsplit(")", 1)[1].split()[19]


def owner_tags() -> dict[str, str]:
    """``htamp.host``, ``htamp.pid`` and ``htamp.pid_start`` of this process: who owns a run
    while it is RUNNING (see :func:`htamp.tracking.runs.Tracking.reconcile`)."""
    pid = os.getpid()
    return {
        "htamp.host": socket.gethostname(),
        "htamp.pid": str(pid),
        "htamp.pid_start": process_start(pid) or "",
    }


def owner_alive(tags: dict[str, str]) -> bool | None:
    """Whether the process a run's owner tags name still runs: None when it is on another
    host (or the tags are missing), so that only this host's dead owners are judged."""
    if tags.get("htamp.host") != socket.gethostname() or not tags.get("htamp.pid", "").isdigit():
        return None
    started = process_start(int(tags["htamp.pid"]))
    return started is not None and started == tags.get("htamp.pid_start", started)


def peak_rss_mb() -> float:
    """This process's peak resident memory so far (MB; Linux reports ``ru_maxrss`` in KiB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
