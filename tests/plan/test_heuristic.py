"""The heuristic task planner: optimal where nothing fails, close to V* under
uncertainty, and it keeps its promise to avoid collisions."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch

from htamp.config.scenario import parse_scenario
from htamp.config.scenario_file import load_scenario_file
from htamp.config.scenario_grid import ring_scenario
from htamp.config.task import CERTAIN, TransitionProbabilities
from htamp.envs.task_env import simulate
from htamp.envs.task_sampled import SampledTaskVecEnv
from htamp.plan.evaluation import evaluate_flag_policy
from htamp.plan.heuristic import heuristic_actions, heuristic_policy
from htamp.plan.mmdp import TaskMMDP
from htamp.plan.transition_table import build_table
from htamp.plan.value_iteration import value_iteration

REPO = Path(__file__).resolve().parents[2]
FIXED = TransitionProbabilities(0.9, 0.95, 0.95, 0.3)
SCENARIOS = [
    "scenarios/paper_setting_a.yaml",
    "tests/data/three_robots.yaml",
    "tests/data/three_tables.yaml",
]


@pytest.mark.parametrize("scenario", SCENARIOS)
@pytest.mark.parametrize(("probs", "gap"), [(CERTAIN, 1e-9), (FIXED, 0.005)])
def test_the_heuristic_is_close_to_the_optimum(scenario, probs, gap) -> None:
    table = build_table(TaskMMDP(load_scenario_file(REPO / scenario).scenario, probs))
    v_star = value_iteration(table, 0.99).start_value(table)
    result = evaluate_flag_policy(table, heuristic_policy(table), 0.99)
    assert result.success_probability == pytest.approx(1.0)
    assert v_star - gap * abs(v_star) <= result.value <= v_star + 1e-9


def _big(robots: int, tables: int, objects: int) -> TaskMMDP:
    scenario = parse_scenario(ring_scenario(robots, tables, objects), "ring")
    return TaskMMDP(scenario, FIXED)


def _risks(mmdp: TaskMMDP, avoid: bool) -> tuple[float, int]:
    """Success rate of 200 simulated episodes and the at-risk pairs the heuristic chose."""
    env = SampledTaskVecEnv(mmdp, 200, 60, seed=0)
    risks = []

    def act(obs: torch.Tensor) -> torch.Tensor:
        actions = heuristic_actions(mmdp, env.states(), avoid_collisions=avoid)
        risks.append(int(mmdp.at_risk(env.states(), mmdp.joint_actions[actions]).sum()))
        return torch.from_numpy(actions)

    stats = simulate(env, act, 0.99)
    return stats.success_rate, sum(risks)


def test_the_heuristic_finishes_large_warehouses_without_collision_risk() -> None:
    mmdp = _big(4, 4, 16)
    success, risks = _risks(mmdp, avoid=True)
    assert success == 1.0 and risks == 0
    success, risks = _risks(mmdp, avoid=False)
    assert risks > 0  # without the rule, the same planner does take risks


def _upper_bound(mmdp: TaskMMDP, gamma: float) -> float:
    """The best return any policy can reach on a ring warehouse without uncertainty: every
    object starts one table from its goal, so each delivery takes one robot a pick, a move
    and a drop in three steps; robot k's j-th drop comes at step 3j - 1 at the earliest,
    and the last at step 3 * ceil(objects / robots) - 1 ends the episode."""
    r = mmdp.rewards
    n, objects = mmdp.n_robots, int(mmdp.totals.sum())
    drops = [3 * (k // n) + 2 for k in range(objects)]  # the earliest step of each drop
    end = max(drops)
    return (
        sum(r.step * gamma**t for t in range(end + 1))
        + sum(r.delivery * gamma**t for t in drops)
        + r.finish * gamma**end
    )


@pytest.mark.parametrize("size", [(3, 3, 12), (4, 4, 16)])
def test_without_uncertainty_the_heuristic_is_optimal_on_ring_warehouses(size) -> None:
    # It meets the upper bound above, so no planner (the DQN included) can beat it there.
    scenario = parse_scenario(ring_scenario(*size), "ring")
    mmdp = TaskMMDP(scenario, CERTAIN)
    env = SampledTaskVecEnv(mmdp, 4, 60, seed=0)
    stats = simulate(env, lambda obs: torch.from_numpy(heuristic_actions(mmdp, env.states())), 0.99)
    assert stats.success_rate == 1.0
    assert stats.mean_return == pytest.approx(_upper_bound(mmdp, 0.99), abs=1e-5)  # float32 sums
