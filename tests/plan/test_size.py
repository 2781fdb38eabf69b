"""The task model's size bound: never below the enumerated count, and a refusal before work."""

from __future__ import annotations

import time
from pathlib import Path

import pytest
import yaml

from htamp.config.scenario_file import load_scenario_file, resolve_scenario
from htamp.config.scenario_grid import ring_scenario
from htamp.config.task import CERTAIN, DQNConfig
from htamp.plan.mmdp import TaskMMDP
from htamp.plan.size import dqn_for_model, model_size
from htamp.plan.transition_table import build_table

DATA = Path(__file__).resolve().parents[1] / "data"


@pytest.mark.parametrize(
    "name", ["paper_setting_a", str(DATA / "three_robots.yaml"), str(DATA / "three_tables.yaml")]
)
def test_bound_is_never_below_the_reachable_states(name: str) -> None:
    scenario = load_scenario_file(resolve_scenario(name)).scenario
    mmdp = TaskMMDP(scenario, CERTAIN)
    size = model_size(scenario)
    reachable = build_table(mmdp).n_states
    assert reachable <= size.states_bound <= 20 * reachable
    assert size.joint_actions == mmdp.n_joint_actions


def test_paper_setting_a_bound_by_hand() -> None:
    size = model_size(load_scenario_file(resolve_scenario("paper_setting_a")).scenario)
    # robots: (2 tables x (nothing, red, yellow))^2 = 36; each colour's 3 objects: 0, 1 or 2 in hand,
    # the rest over 2 tables: 4 + 3 + 2 = 9 ways; 36 * 9 * 9
    assert size.states_bound == 36 * 81 and size.joint_actions == 16


def test_enumeration_stops_at_the_cap() -> None:
    scenario = load_scenario_file(resolve_scenario(str(DATA / "three_tables.yaml"))).scenario
    with pytest.raises(ValueError, match="task.max_states"):
        build_table(TaskMMDP(scenario, CERTAIN), max_states=1000)


def _big(tmp_path: Path) -> Path:
    path = tmp_path / "big.yaml"
    path.write_text(yaml.safe_dump(ring_scenario(3, 3, 12)))
    return path


def test_a_model_too_large_to_enumerate_is_refused_before_any_work(htamp, tmp_path: Path) -> None:
    path = _big(tmp_path)
    start = time.perf_counter()
    proc = htamp(f"scenario={path}", "stages=[task]", "uncertainty=none", "task.model=exact")
    assert proc.returncode == 2 and time.perf_counter() - start < 30
    (line,) = [x for x in proc.stderr.splitlines() if x.strip()]
    assert line.startswith("htamp: error: task.max_states:") and "67,917,312 states" in line
    assert not (tmp_path / "outputs" / "mlflow.db").exists()
    plan = htamp(f"scenario={path}", "stages=[]", "dry_run=true")
    assert plan.returncode == 0 and "at most 67,917,312 states" in plan.stdout
    assert "sampled (task.model=auto)" in plan.stdout
    mission = htamp(
        f"scenario={path}", "stages=[task,mission]", "uncertainty=none", "motion=pretrained"
    )
    assert mission.returncode == 2 and "the mission stage follows" in mission.stderr


def test_a_model_too_large_to_enumerate_is_sampled(htamp, tmp_path: Path, mlflow_runs) -> None:
    path = _big(tmp_path)
    proc = htamp(
        f"scenario={path}",
        "stages=[task]",
        "uncertainty=none",
        "task.dqn.total_env_steps=3000",
        "task.dqn.learning_starts=500",
        "task.eval_episodes=50",
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    (run,) = [
        r
        for r in mlflow_runs(tmp_path / "outputs" / "mlflow.db")
        if r.data.tags.get("htamp.stage") == "task"
    ]
    m = run.data.metrics
    assert "task/vi/optimal_return" not in m and "task/dqn/optimality_gap" not in m
    assert m["task/heuristic/success_rate"] == 1.0  # the baseline finishes the ring warehouse
    assert 0.0 <= m["task/dqn/success_rate"] <= 1.0 and "task/dqn/return_over_heuristic" in m


def test_the_dqn_settings_grow_with_the_model_and_keep_the_papers() -> None:
    base = DQNConfig()
    assert dqn_for_model(base, 16, 6) == base  # the paper's size: the paper's 3 x 16 network
    three_tables = dqn_for_model(base, 36, 6)
    assert (
        three_tables.hidden_sizes == [32, 32, 32]
        and three_tables.total_env_steps == base.total_env_steps
    )
    big = dqn_for_model(base, 216, 12)
    assert big.hidden_sizes == [64, 64, 64] and big.guided_exploration == 0.5
    assert big.total_env_steps == 2 * base.total_env_steps
    assert big.epsilon_decay_steps == 2 * base.epsilon_decay_steps
    assert big.num_envs == 2 * base.num_envs and big.gradient_steps == base.gradient_steps
    huge = dqn_for_model(base, 2401, 16)  # 4 robots, 4 tables: wide outputs, fewer updates
    assert huge.hidden_sizes == [128, 128, 128] and huge.gradient_steps == base.gradient_steps // 2
    assert huge.num_envs == round(base.num_envs * 16 / 6 * 1.5) and huge.checks == 8
    assert huge.head == "factored" and big.head == three_tables.head == "joint"
