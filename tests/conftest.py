"""Shared fixtures: real Hydra composition, the real ``htamp`` command, real MLflow stores.

Test tiers: a test that takes one of :data:`INTEGRATION_FIXTURES` (the ``htamp`` command,
another Python interpreter or a server, each in a subprocess) is marked ``integration``
here, so ``pytest`` alone (``make test-fast``) leaves it out; ``make test`` runs every
tier. A test outside the integration tier that starts the ``htamp`` command anyway
fails, naming the fixtures to use.
"""

from __future__ import annotations

import os
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pytest
import torch
from hydra import compose, initialize_config_dir

from bench.hostile_corpus import run_measured
from htamp.cli import CONF_DIR
from tests import forked
from tests.helpers import all_runs, htamp_cmd, htamp_env, reap_started, start_htamp
from tests.tracking.servers import mlflow_server

REPO = Path(__file__).resolve().parents[1]

# The networks here are tiny: one intra-op thread is many times faster than two on a
# loaded 2-core machine (thread contention), and results do not depend on timing.
torch.set_num_threads(1)
# torch.compile's tests compile in their own process, not in a pool of compile workers
# that each import torch: 48 against 65 core-seconds with an empty inductor cache.
os.environ.setdefault("TORCHINDUCTOR_COMPILE_THREADS", "1")


#: Fixtures that start a subprocess: a test taking any of them is in the integration tier.
INTEGRATION_FIXTURES = frozenset(
    {"htamp", "htamp_start", "htamp_measured", "htamp_command", "python_run", "tracking_server"}
)


def _tier(item) -> int:
    """0 for slow tests, 1 for the rest of the integration tier, 2 for the fast tier."""
    if item.get_closest_marker("slow"):
        return 0
    return 1 if item.get_closest_marker("integration") else 2


def pytest_collection_modifyitems(config, items) -> None:
    """Mark the tests that use a subprocess fixture ``integration``, and run the slow tier
    first, then the integration tier: handed out one at a time (``make test``'s
    ``--dist load --maxschedchunk 1``), the longest tests start first and the suite ends
    on short ones, keeping every worker busy to the end."""
    for item in items:
        if INTEGRATION_FIXTURES.intersection(getattr(item, "fixturenames", ())):
            item.add_marker(pytest.mark.integration)
    items.sort(key=_tier)


@pytest.fixture(autouse=True)
def _fast_tier_starts_no_cli(request, monkeypatch):
    """Outside the integration tier, starting the ``htamp`` command is an error."""
    if request.node.get_closest_marker("integration") is None:
        real = subprocess.Popen.__init__

        def refuse(argv: list[str]) -> None:
            raise RuntimeError(
                f"{request.node.nodeid} starts {argv[:3]} in a subprocess: take one of "
                f"the fixtures {sorted(INTEGRATION_FIXTURES)} so it is marked integration"
            )

        def guarded(self, args, *rest, **kwargs):
            argv = [args] if isinstance(args, (str, bytes)) else [str(a) for a in args]
            if "htamp.cli" in argv or any(a.endswith("/htamp") for a in argv[:1]):
                refuse(argv)
            real(self, args, *rest, **kwargs)

        monkeypatch.setattr(subprocess.Popen, "__init__", guarded)
        monkeypatch.setattr(forked, "Forked", lambda args, *_, **__: refuse(["htamp", *args]))
    yield


@pytest.fixture(autouse=True)
def _reap_htamp_processes():
    """No ``htamp`` process a test started outlives it (a failed assertion included)."""
    yield
    reap_started()


#: Torch devices the device-parameterised tests run on: the CPU always, CUDA where present.
DEVICES = [
    "cpu",
    pytest.param(
        "cuda",
        marks=pytest.mark.skipif(not torch.cuda.is_available(), reason="no CUDA device here"),
    ),
]


@pytest.fixture(params=DEVICES)
def device(request) -> str:
    """A torch device for ``motion.device`` (parameterised: each test runs on each)."""
    return request.param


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
    """Run the ``htamp`` command (forked warm, :mod:`tests.forked`) in a fresh directory;
    returns a CompletedProcess."""

    def _run(*args: str, cwd: Path | None = None, env: dict | None = None, timeout: int = 180):
        return forked.run(list(args), cwd or tmp_path, htamp_env(**(env or {})), timeout)

    return _run


@pytest.fixture
def mlflow_runs():
    """All runs of every experiment in a store: ``mlflow_runs(db_path or uri)``."""
    return all_runs


@pytest.fixture
def htamp_start() -> Callable[..., subprocess.Popen]:
    """``htamp_start(cwd, *args)``: the ``htamp`` command started in the background (see
    :func:`tests.helpers.start_htamp`; the test's end kills what still runs)."""
    return start_htamp


@pytest.fixture
def htamp_measured() -> Callable[..., tuple[int, str, float, float]]:
    """``htamp_measured(cwd, *args)``: (exit code, stderr, wall s, peak MB) of one run."""
    return run_measured


@pytest.fixture
def htamp_command() -> Callable[..., list[str]]:
    """``htamp_command(*args)``: the command line, for tests that start it themselves."""
    return htamp_cmd


@pytest.fixture
def python_run() -> Callable[[str], subprocess.CompletedProcess]:
    """``python_run(code)``: ``code`` run by this interpreter in a fresh process."""

    def _run(code: str) -> subprocess.CompletedProcess:
        return subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, timeout=120
        )

    return _run


@pytest.fixture
def tracking_server():
    """``with tracking_server(root) as url``: a real ``make mlflow-server`` on loopback."""
    return mlflow_server
