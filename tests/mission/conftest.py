"""Fixtures for the mission tests: the paper's warehouses flown by the PID baseline or the shipped policy."""

from __future__ import annotations

from collections.abc import Callable, Iterator

import numpy as np
import pytest

from htamp.config.mission import ControllerKind, MissionConfig
from htamp.config.task import TransitionProbabilities
from htamp.learn.policy import load_policy
from htamp.mission.executor import MissionExecutor
from htamp.mission.policies import make_controller
from htamp.motion.pretrained import PACKAGED_POLICY
from htamp.plan.mmdp import TaskMMDP
from htamp.sim.warehouse import Warehouse
from tests.mission.helpers import load_scenario


@pytest.fixture
def make_executor() -> Iterator[Callable[..., MissionExecutor]]:
    """``make_executor(name, controller="pid", sim=None, **mission_fields)``: a fresh
    warehouse (of ``sim``, a SimConfig) and an executor flown by the PID baseline or
    (``controller="policy"``) the shipped motion policy."""
    made: list[Warehouse] = []

    def _make(
        name: str = "paper_setting_a", controller: str = "pid", sim=None, **fields
    ) -> MissionExecutor:
        scenario = load_scenario(name)
        cfg = MissionConfig(controller=ControllerKind(controller), **fields)
        w = Warehouse(scenario, sim=sim)
        made.append(w)
        mmdp = TaskMMDP(scenario, TransitionProbabilities(1.0, 1.0, 1.0, 0.0))
        ctrl = make_controller(cfg, w.params, len(scenario.robots), load_policy(PACKAGED_POLICY))
        ex = MissionExecutor(w, ctrl, cfg, mmdp)
        ex.reset()
        return ex

    yield _make
    for w in made:
        w.close()


@pytest.fixture
def rng() -> np.random.Generator:
    """A seeded generator (mission start jitter)."""
    return np.random.default_rng(0)
