"""Shared fixtures: real Hydra composition, the real ``htamp`` command, real MLflow stores."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest
import torch
from hydra import compose, initialize_config_dir

from htamp.cli import CONF_DIR
from tests.helpers import all_runs, htamp_cmd, htamp_env, reap_started

REPO = Path(__file__).resolve().parents[1]

# The networks here are tiny: one intra-op thread is many times faster than two on a
# loaded 2-core machine (thread contention), and results do not depend on timing.
torch.set_num_threads(1)


@pytest.fixture(autouse=True)
def _reap_htamp_processes():
    """No ``htamp`` process a test started outlives it (a failed assertion included)."""
    yield
    reap_started()


@pytest.fixture
def compose_cfg():
    """Compose the shipped config with overrides, as ``htamp`` would."""

    def _compose(*overrides: str):
        with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
            return compose(
                config_name="config", overrides=list(overrides), return_hydra_config=False
            )

    return _compose


@pytest.fixture
def htamp(tmp_path):
    """Run the ``htamp`` command in a fresh directory; returns CompletedProcess."""

    def _run(*args: str, cwd: Path | None = None, env: dict | None = None, timeout: int = 180):
        return subprocess.run(
            htamp_cmd(*args),
            cwd=cwd or tmp_path,
            env=htamp_env(**(env or {})),
            capture_output=True,
            text=True,
            timeout=timeout,
        )

    return _run


@pytest.fixture
def mlflow_runs():
    """All runs of every experiment in a store: ``mlflow_runs(db_path or uri)``."""
    return all_runs
