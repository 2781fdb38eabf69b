"""Shared fixtures: real Hydra composition, the real ``htamp`` command, real MLflow stores."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
import torch
from hydra import compose, initialize_config_dir

from htamp.cli import CONF_DIR

REPO = Path(__file__).resolve().parents[1]

# The networks here are tiny: one intra-op thread is many times faster than two on a
# loaded 2-core machine (thread contention), and results do not depend on timing.
torch.set_num_threads(1)


@pytest.fixture
def compose_cfg():
    """Compose the shipped config with overrides, as ``htamp`` would."""

    def _compose(*overrides: str):
        with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
            return compose(config_name="config", overrides=list(overrides), return_hydra_config=False)

    return _compose


@pytest.fixture
def htamp(tmp_path):
    """Run the ``htamp`` command in a fresh directory; returns CompletedProcess."""

    def _run(*args: str, cwd: Path | None = None, env: dict | None = None, timeout: int = 180):
        full_env = {k: v for k, v in os.environ.items() if k not in ("MLFLOW_TRACKING_URI", "HYDRA_FULL_ERROR")}
        full_env.update(env or {})
        return subprocess.run([sys.executable, "-m", "htamp.cli", *args], cwd=cwd or tmp_path,
                              env=full_env, capture_output=True, text=True, timeout=timeout)

    return _run


@pytest.fixture
def mlflow_runs():
    """All runs of every experiment in a SQLite store: ``mlflow_runs(db_path)``."""
    from mlflow.tracking import MlflowClient

    def _runs(db: Path) -> list:
        client = MlflowClient(f"sqlite:///{db}")
        runs = []
        for exp in client.search_experiments():
            runs.extend(client.search_runs([exp.experiment_id]))
        return runs

    return _runs
