"""Fixtures for the mission tests: the paper's warehouses flown by the PID baseline."""

from __future__ import annotations

from collections.abc import Callable, Iterator

import numpy as np
import pytest

from htamp.config.schema import MissionConfig
from htamp.config.task import TransitionProbabilities
from htamp.mission.controllers import PidController
from htamp.mission.executor import MissionExecutor
from htamp.plan.mmdp import TaskMMDP
from htamp.sim.warehouse import Warehouse
from tests.mission.helpers import load_scenario


@pytest.fixture
def make_executor() -> Iterator[Callable[..., MissionExecutor]]:
    """``make_executor(name, **mission_fields)``: a fresh warehouse and a PID-flown executor."""
    made: list[Warehouse] = []

    def _make(name: str = "paper_setting_a", **fields) -> MissionExecutor:
        scenario = load_scenario(name)
        cfg = MissionConfig(**fields)
        w = Warehouse(scenario)
        made.append(w)
        mmdp = TaskMMDP(scenario, TransitionProbabilities(1.0, 1.0, 1.0, 0.0))
        ex = MissionExecutor(w, PidController(w.params, cfg.pid, len(scenario.robots)), cfg, mmdp)
        ex.reset()
        return ex

    yield _make
    for w in made:
        w.close()


@pytest.fixture
def rng() -> np.random.Generator:
    """A seeded generator (mission start jitter)."""
    return np.random.default_rng(0)
