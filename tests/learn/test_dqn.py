"""The paper's DQN: network shape, schedule, TD targets, metrics and a learning test."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch
import yaml

from htamp.config.scenario import parse_scenario
from htamp.config.task import DQNConfig, LossKind, TaskConfig, UncertaintyConfig, UncertaintyKind
from htamp.envs.task_env import TaskObservation, TaskVecEnv, make_table
from htamp.learn.dqn import QNetwork, _td_loss, epsilon_at, train_dqn
from htamp.plan.evaluation import evaluate_flag_policy
from htamp.plan.value_iteration import value_iteration
from htamp.task.solve import network_policy

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def table():
    path = REPO / "scenarios/paper_setting_a.yaml"
    return make_table(
        parse_scenario(yaml.safe_load(path.read_text()), str(path)),
        TaskConfig(),
        UncertaintyConfig(),
    )


def test_network_is_three_relu_layers_of_sixteen_with_a_linear_head():
    q = QNetwork(22, 16, DQNConfig().hidden_sizes)
    linears = [m for m in q.net if isinstance(m, torch.nn.Linear)]
    assert [(m.in_features, m.out_features) for m in linears] == [
        (22, 16),
        (16, 16),
        (16, 16),
        (16, 16),
    ]
    assert sum(isinstance(m, torch.nn.ReLU) for m in q.net) == 3
    assert not isinstance(q.net[-1], torch.nn.ReLU)
    assert q(torch.zeros(5, 22)).shape == (5, 16)


def test_a_factored_head_sums_one_output_per_robot_action():
    torch.manual_seed(0)
    q = QNetwork(22, 7**3, [16], factors=[7, 7, 7])
    assert q.net[-1].out_features == 21
    obs = torch.randn(4, 22)
    parts, joint = q.net(obs), q(obs)
    # joint action (a0, a1, a2) has index a0 * 49 + a1 * 7 + a2 (mmdp.joint_actions)
    a = (3, 0, 6)
    expected = parts[:, a[0]] + parts[:, 7 + a[1]] + parts[:, 14 + a[2]]
    assert torch.allclose(joint[:, a[0] * 49 + a[1] * 7 + a[2]], expected)
    # greedy over joint actions is greedy per robot
    best = joint.argmax(1)
    per_robot = [parts[:, 7 * k : 7 * (k + 1)].argmax(1) for k in range(3)]
    assert torch.equal(best, per_robot[0] * 49 + per_robot[1] * 7 + per_robot[2])
    out = q.net(obs)
    actions = torch.tensor([0, 5, 100, 342])
    assert torch.allclose(q.value_of(out, actions), joint.gather(1, actions[:, None])[:, 0])
    assert torch.equal(q.greedy(out), best)
    assert torch.allclose(q.max_value(out), joint.max(1).values)
    with pytest.raises(ValueError, match="do not make"):
        QNetwork(22, 48, [16], factors=[7, 7])


def test_epsilon_decays_linearly_then_stays():
    cfg = DQNConfig(epsilon_start=1.0, epsilon_end=0.1, epsilon_decay_steps=100)
    assert epsilon_at(cfg, 0) == 1.0
    assert epsilon_at(cfg, 50) == pytest.approx(0.55)
    assert epsilon_at(cfg, 100) == epsilon_at(cfg, 10_000) == pytest.approx(0.1)


@pytest.mark.parametrize("double", [False, True])
def test_td_target_uses_the_right_network_and_stops_at_terminals(double):
    """Online net prefers action 0 next, target net values action 1 higher: Double DQN
    bootstraps from target[0], plain DQN from max(target)."""
    q, target = QNetwork(1, 2, [1]), QNetwork(1, 2, [1])
    with torch.no_grad():
        for net, head_bias in ((q, [5.0, 0.0]), (target, [1.0, 3.0])):
            for p in net.parameters():
                p.zero_()
            net.net[-1].bias.copy_(torch.tensor(head_bias))
    batch = {
        "obs": torch.zeros(2, 1),
        "next_obs": torch.zeros(2, 1),
        "action": torch.tensor([0, 0]),
        "reward": torch.tensor([1.0, 1.0]),
        "done": torch.tensor([0.0, 1.0]),
    }
    cfg = DQNConfig(double_dqn=double, gamma=0.5, loss=LossKind.mse)
    boot = 1.0 if double else 3.0
    expected = ((5.0 - (1.0 + 0.5 * boot)) ** 2 + (5.0 - 1.0) ** 2) / 2
    assert _td_loss(cfg, q, target, batch).item() == pytest.approx(expected)


def test_reports_only_the_episode_return_metric(table):
    seen: list[tuple[dict, int]] = []
    cfg = DQNConfig(total_env_steps=3_000, num_envs=8, learning_starts=500, log_interval=1_000)
    result = train_dqn(
        TaskVecEnv(table, cfg.num_envs, 60, 0),
        cfg,
        seed=0,
        on_metrics=lambda m, s: seen.append((m, s)),
    )
    assert seen and all(set(m) == {"task/dqn/episode_return"} for m, _ in seen)
    assert [s for _, s in seen] == sorted(s for _, s in seen)
    assert len(result.episode_returns) == len(result.episode_steps) > 0
    assert result.gradient_steps > 0


def test_held_out_checks_keep_the_best_network(table):
    cfg = DQNConfig(total_env_steps=4_000, num_envs=8, learning_starts=500, checks=3)
    seen: list[dict] = []

    def check(q) -> float:  # the first check scores best
        seen.append({k: v.clone() for k, v in q.state_dict().items()})
        return -float(len(seen))

    result = train_dqn(TaskVecEnv(table, 8, 60, 0), cfg, seed=0, check=check)
    assert len(seen) == 3
    kept = result.q_network.state_dict()
    assert all(torch.equal(kept[k], seen[0][k]) for k in kept)
    assert not all(torch.equal(kept[k], seen[-1][k]) for k in kept)


def test_training_is_reproducible(table):
    cfg = DQNConfig(total_env_steps=2_000, num_envs=8, learning_starts=500)
    a = train_dqn(TaskVecEnv(table, 8, 60, 1), cfg, seed=1)
    b = train_dqn(TaskVecEnv(table, 8, 60, 1), cfg, seed=1)
    np.testing.assert_array_equal(a.episode_returns, b.episode_returns)
    for pa, pb in zip(a.q_network.parameters(), b.q_network.parameters(), strict=True):
        assert torch.equal(pa, pb)


def greedy_value(table, cfg: DQNConfig, seed: int) -> tuple[float, float]:
    """Train with ``cfg``; the greedy policy's exact value and expected steps."""
    result = train_dqn(TaskVecEnv(table, cfg.num_envs, 60, seed), cfg, seed=seed)
    ev = evaluate_flag_policy(table, network_policy(result.q_network, TaskObservation(table)), 0.99)
    return ev.value, ev.expected_steps


@pytest.mark.slow
def test_dqn_learns_the_optimum_of_setting_a_without_uncertainty(table):
    """A fixed seed on 40 % of the default budget; the greedy policy is evaluated exactly."""
    value, steps = greedy_value(
        table, DQNConfig(total_env_steps=60_000, epsilon_decay_steps=20_000), seed=0
    )
    assert value == pytest.approx(value_iteration(table, 0.99).start_value(table), abs=1e-6)
    assert steps == pytest.approx(9.0)


@pytest.mark.slow
@pytest.mark.parametrize(("kind", "seed"), [("fixed", 1)])
def test_default_dqn_is_within_one_percent_of_the_optimum(kind, seed):
    """The shipped defaults on setting A with uncertainty, on a seed the test above does not
    fly (bench/bench_task.py measures every setting over seeds 0-2)."""
    path = REPO / "scenarios/paper_setting_a.yaml"
    scenario = parse_scenario(yaml.safe_load(path.read_text()), str(path))
    table = make_table(scenario, TaskConfig(), UncertaintyConfig(kind=UncertaintyKind(kind)))
    optimum = value_iteration(table, 0.99).start_value(table)
    value, _ = greedy_value(table, DQNConfig(), seed)
    assert (optimum - value) / optimum <= 0.01
