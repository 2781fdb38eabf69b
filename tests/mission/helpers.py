"""Helpers of the mission tests: shipped scenarios, exact task policies, action names."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import yaml

from htamp.config.scenario import Scenario, parse_scenario
from htamp.config.task import TransitionProbabilities
from htamp.mission.executor import MissionExecutor
from htamp.plan.mmdp import TaskMMDP
from htamp.plan.transition_table import TransitionTable, build_table
from htamp.plan.value_iteration import value_iteration

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
TEST_DATA = Path(__file__).resolve().parents[1] / "data"


def load_scenario(name: str) -> Scenario:
    """A shipped scenario (or one of ``tests/data``) by name."""
    path = SCENARIOS / f"{name}.yaml"
    path = path if path.exists() else TEST_DATA / f"{name}.yaml"
    return parse_scenario(yaml.safe_load(path.read_text()), f"{name}.yaml")


def vi_policy(scenario: Scenario, p_collision: float = 0.0) -> tuple[Callable, TransitionTable]:
    """The value-iteration optimum with every action succeeding and the given p_collision."""
    table = build_table(TaskMMDP(scenario, TransitionProbabilities(1.0, 1.0, 1.0, p_collision)))
    vi = value_iteration(table, 0.99)
    return (lambda s, f: vi.policy[s]), table


def actions(ex: MissionExecutor, *names: str) -> list[int]:
    """Robot action indices from names (``move``, ``pick``, ``drop``, ``wait``)."""
    index = ex.mmdp.robot_action_names()
    return [index.index(n) for n in names]
