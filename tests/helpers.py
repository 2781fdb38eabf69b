"""Helpers the tests share: the ``htamp`` command as the tests run it, and a store's runs."""

from __future__ import annotations

import os
import sys
from pathlib import Path


def htamp_env(**extra: str) -> dict[str, str]:
    """The environment ``htamp`` runs in for tests: this one, less a tracking URI or full
    Hydra errors set from outside, plus ``extra``."""
    env = {
        k: v for k, v in os.environ.items() if k not in ("MLFLOW_TRACKING_URI", "HYDRA_FULL_ERROR")
    }
    return {**env, **extra}


def htamp_cmd(*args: str) -> list[str]:
    """The ``htamp`` command line with ``args``, run by this interpreter."""
    return [sys.executable, "-m", "htamp.cli", *args]


def all_runs(store: Path | str) -> list:
    """All runs of every experiment in a store: a SQLite file's path, or a tracking URI.
    Opened as htamp opens it, so a store another process is creating is read safely."""
    from htamp.tracking.runs import open_client

    client = open_client(store if isinstance(store, str) else f"sqlite:///{store}")
    return [
        r for exp in client.search_experiments() for r in client.search_runs([exp.experiment_id])
    ]
