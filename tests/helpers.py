"""Helpers the tests share: the ``htamp`` command as the tests run it, and a store's runs."""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from htamp.config.motion import RandomizationConfig

if TYPE_CHECKING:
    from tests.forked import Forked

#: Every airframe range drawn (the payload not), wide enough to see each act.
EVERY_RANGE = RandomizationConfig(
    payload_kg=[0.0, 0.0],
    mass_scale=[0.8, 1.2],
    inertia_scale=[0.8, 1.2],
    arm_scale=[0.9, 1.1],
    thrust_scale=[0.9, 1.1],
    torque_scale=[0.9, 1.1],
    motor_time_constant=[0.0, 0.05],
    latency_steps=[0, 2],
    noise_scale=[0.0, 3.0],
)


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


#: Processes :func:`start_htamp` started (the conftest kills those a failed test left running).
STARTED: list[Forked] = []


def wait_until(holds: Callable[[], bool], what: str, timeout_s: float) -> None:
    """Return once ``holds()`` is true (asked every 0.1 s); fail naming ``what`` (what was
    awaited) after ``timeout_s`` seconds."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if holds():
            return
        time.sleep(0.1)
    raise AssertionError(f"not within {timeout_s} s: {what}")


def wait_for_stage(run_dir: Path, name: str, timeout_s: float = 120.0) -> None:
    """Return once the invocation in ``run_dir`` has started its stage ``name`` (its run
    is in the run directory's tracking journal)."""
    from htamp.tracking.journal import journal_path

    journal = journal_path(run_dir)
    wait_until(
        lambda: journal.is_file() and f'"run_name": "{name}"' in journal.read_text(),
        f"stage {name} started in {run_dir}",
        timeout_s,
    )


def start_htamp(cwd: Path, *args: str) -> Forked:
    """``htamp args`` started in ``cwd`` in its own session, as from a terminal (SIGINT
    raises KeyboardInterrupt even where the test runner ignores it), forked from the warm
    interpreter of :mod:`tests.forked`; its output is read with ``communicate``."""
    from tests.forked import Forked

    proc = Forked(list(args), cwd, htamp_env(), new_session=True)
    STARTED.append(proc)
    return proc


def reap_started() -> None:
    """Kill the process groups of :func:`start_htamp`'s processes that still run."""
    while STARTED:
        proc = STARTED.pop()
        if proc.poll() is None:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout=30)
