"""The task-planning stage end to end on a tiny DQN budget: metrics, artifacts, errors."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch
import yaml

from htamp.config.scenario import parse_scenario
from htamp.config.task import (
    DQNConfig,
    MeasuredUncertaintyUnavailable,
    TaskConfig,
    UncertaintyConfig,
    UncertaintyKind,
)
from htamp.learn.dqn import QNetwork
from htamp.task.solve import run_task_planning

REPO = Path(__file__).resolve().parents[2]
METRICS = {
    "task/vi/optimal_return",
    "task/vi/expected_steps",
    "task/dqn/greedy_return",
    "task/dqn/optimality_gap",
    "task/dqn/success_rate",
    "task/heuristic/exact_return",
    "task/heuristic/optimality_gap",
    "uncertainty/p_pick",
    "uncertainty/p_collision",
}
SIMULATED = {
    f"task/{who}/{what}"
    for who in ("dqn", "heuristic")
    for what in (
        "success_rate",
        "sim_return",
        "sim_return_ci95_low",
        "sim_return_ci95_high",
        "sim_steps",
    )
} | {"task/dqn/return_over_heuristic"}


@pytest.fixture(scope="module")
def scenario():
    path = REPO / "scenarios/paper_setting_b.yaml"
    return parse_scenario(yaml.safe_load(path.read_text()), str(path))


def tiny_task() -> TaskConfig:
    return TaskConfig(
        eval_episodes=50,
        dqn=DQNConfig(total_env_steps=2_000, num_envs=8, learning_starts=500, log_interval=500),
    )


def test_stage_reports_metrics_and_writes_artifacts(scenario, tmp_path):
    calls: list[tuple[dict, int]] = []
    out = run_task_planning(
        scenario,
        tiny_task(),
        UncertaintyConfig(kind=UncertaintyKind.fixed),
        seed=0,
        out_dir=tmp_path,
        on_metrics=lambda m, s: calls.append((m, s)),
    )
    m = out["metrics"]
    assert set(m) == METRICS | SIMULATED
    assert m["uncertainty/p_pick"] == 0.9 and m["uncertainty/p_collision"] == 0.3
    gap = (m["task/vi/optimal_return"] - m["task/dqn/greedy_return"]) / abs(
        m["task/vi/optimal_return"]
    )
    assert m["task/dqn/optimality_gap"] == pytest.approx(gap)
    assert m["task/dqn/greedy_return"] <= m["task/vi/optimal_return"] + 1e-6
    assert 0.0 <= m["task/dqn/success_rate"] <= 1.0
    logged = set().union(*(c[0] for c in calls))
    assert METRICS | SIMULATED | {"task/dqn/episode_return"} == logged
    low, high = m["task/dqn/sim_return_ci95_low"], m["task/dqn/sim_return_ci95_high"]
    assert low <= m["task/dqn/sim_return"] <= high
    assert m["task/heuristic/exact_return"] <= m["task/vi/optimal_return"] + 1e-6
    assert out["info"]["states"] == 392 and out["info"]["joint_actions"] == 16

    paths = out["artifacts"]
    assert all(p.exists() and p.parent == tmp_path for p in paths.values())
    assert paths["plot"].read_bytes()[:4] == b"\x89PNG"
    text = paths["rollout"].read_text()
    assert "Greedy DQN policy" in text and "Optimal policy" in text and "quad_1: pick" in text
    assert "Heuristic planner" in text
    assert "table_1: red" in text
    saved = torch.load(paths["weights"], weights_only=True)
    q = QNetwork(saved["obs_dim"], saved["num_actions"], saved["hidden_sizes"])
    q.load_state_dict(saved["state_dict"])
    assert saved["uncertainty"]["kind"] == "fixed" and len(saved["joint_actions"]) == 16


def test_optimal_rollout_without_uncertainty_finishes_in_nine_steps(scenario, tmp_path):
    out = run_task_planning(scenario, tiny_task(), UncertaintyConfig(), seed=0, out_dir=tmp_path)
    assert out["metrics"]["task/vi/expected_steps"] == pytest.approx(9.0)
    optimal = out["artifacts"]["rollout"].read_text().split("Optimal policy")[1]
    assert "Finished after 9 steps" in optimal


def test_measured_uncertainty_is_refused_with_a_clear_message(scenario, tmp_path):
    with pytest.raises(MeasuredUncertaintyUnavailable, match="PyBullet estimates"):
        run_task_planning(
            scenario, tiny_task(), UncertaintyConfig(kind=UncertaintyKind.measured), 0, tmp_path
        )


def test_mismatched_discounts_are_refused(scenario, tmp_path):
    task = tiny_task()
    task.dqn.gamma = 0.9
    with pytest.raises(ValueError, match="task.dqn.gamma"):
        run_task_planning(scenario, task, UncertaintyConfig(), 0, tmp_path)


def test_dictconfigs_are_refused_with_the_fix(scenario, tmp_path):
    from omegaconf import OmegaConf

    with pytest.raises(TypeError, match=r"OmegaConf.to_object\(cfg.task\)"):
        run_task_planning(
            scenario, OmegaConf.structured(TaskConfig), UncertaintyConfig(), 0, tmp_path
        )


def test_an_optimum_that_never_finishes_logs_no_expected_steps(scenario, tmp_path):
    # p_pick = 0: nothing can ever be delivered, the expected number of steps is infinite.
    calls: list[dict] = []
    never = UncertaintyConfig(kind=UncertaintyKind.fixed, p_pick=0.0)
    out = run_task_planning(
        scenario, tiny_task(), never, 0, tmp_path, on_metrics=lambda m, s: calls.append(m)
    )
    assert "task/vi/expected_steps" not in out["metrics"]
    assert all("task/vi/expected_steps" not in m for m in calls)
    assert out["info"]["optimal_expected_steps"] == float("inf")
    summary = (tmp_path / "task_summary.json").read_text()
    assert '"optimal_expected_steps": null' in summary


@pytest.mark.slow
def test_a_sampled_model_trains_the_dqn_and_compares_it_with_the_heuristic(scenario, tmp_path):
    task = TaskConfig(model="sampled", eval_episodes=200)  # the budget of tests/learn/test_dqn.py
    task.dqn.total_env_steps = 60_000
    task.dqn.epsilon_decay_steps = 20_000
    out = run_task_planning(scenario, task, UncertaintyConfig(), seed=0, out_dir=tmp_path)
    m = out["metrics"]
    assert set(m) == SIMULATED | {"uncertainty/p_pick", "uncertainty/p_collision"}
    assert out["info"]["model"] == "sampled" and "states" not in out["info"]
    # the heuristic is optimal without uncertainty (9 steps); the DQN learnt the task
    assert m["task/heuristic/success_rate"] == 1.0 and m["task/heuristic/sim_steps"] == 9
    assert m["task/dqn/success_rate"] == 1.0 and m["task/dqn/sim_steps"] <= 10
    text = out["artifacts"]["rollout"].read_text()
    assert "sampled, not enumerated" in text and "Optimal policy" not in text
