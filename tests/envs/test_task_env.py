"""The gymnasium task env and the vectorised stepper against the exact model."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch
import yaml
from gymnasium.utils.env_checker import check_env

import htamp.envs  # noqa: F401  (registers htamp/Task-v0)
from htamp.config.scenario import parse_scenario
from htamp.config.task import TaskConfig, UncertaintyConfig, UncertaintyKind
from htamp.envs.task_env import TaskEnv, TaskVecEnv, make_table, simulate
from htamp.plan.mmdp import TaskState
from htamp.plan.value_iteration import value_iteration

REPO = Path(__file__).resolve().parents[2]
SCENARIO = yaml.safe_load((REPO / "scenarios/paper_setting_a.yaml").read_text())


@pytest.fixture(scope="module")
def tables():
    scenario = parse_scenario(SCENARIO, "paper_setting_a")
    return {
        k: make_table(scenario, TaskConfig(), UncertaintyConfig(kind=UncertaintyKind(k)))
        for k in ("none", "fixed")
    }


def test_gym_env_spaces_and_registration():
    env = gym.make("htamp/Task-v0", scenario=SCENARIO)
    obs, info = env.reset(seed=0)
    # 2 robots x (2 tables + nothing/red/yellow) + 2 tables x 2 colours + 2 robots x 4 flags
    assert env.observation_space.shape == (2 * 5 + 4 + 8,)
    assert env.action_space.n == 16
    assert env.observation_space.contains(obs)
    assert info["state"].loc == (0, 1) and not any(info["flags"].values())
    check_env(env.unwrapped, skip_render_check=True)


def test_optimal_plan_terminates_after_nine_steps_with_its_reward(tables):
    table = tables["none"]
    policy = value_iteration(table, 0.99).policy
    env = TaskEnv(table=table)
    env.reset(seed=0)
    rewards, terminated, steps = [], False, 0
    while not terminated:
        _, r, terminated, truncated, info = env.step(int(policy[env._state]))
        rewards.append(r)
        steps += 1
        assert not truncated
    assert steps == 9
    assert sum(rewards) == -9 + 6 * 10 + 100
    assert all(v for k, v in info["flags"].items() if k.endswith("isFinished"))
    with pytest.raises(RuntimeError, match="reset"):
        env.step(0)


def test_episodes_are_truncated_at_the_horizon(tables):
    env = TaskEnv(table=tables["fixed"], task=TaskConfig(horizon=5))
    env.reset(seed=1)
    wait = tables["fixed"].mmdp.joint_index((3, 3))
    for t in range(5):
        _, r, terminated, truncated, _ = env.step(wait)
        assert r == -1 and not terminated and truncated == (t == 4)


def test_vectorised_stepper_samples_the_exact_distribution(tables):
    """Both robots over table_1, one picking and one dropping: a collision risk, a pick
    that may fail and a drop that may fail, five outcomes in all."""
    table = tables["fixed"]
    m = table.mmdp
    s = TaskState(loc=(0, 0), hold=(-1, 1), counts=((2, 0), (1, 2)))
    action = m.joint_index((1, 2))  # quad_1 picks a red, quad_2 drops its yellow at home
    exact = {(m.encode(m.batch([o.state]))[0], o.reward): o.prob for o in m.transition(s, action)}
    assert len(exact) == 5
    n = 40_000
    env = TaskVecEnv(table, n, horizon=60, seed=5)
    env.reset()
    env.state[:] = table.index_of(m.batch([s]))[0]
    out = env.step(torch.full((n,), action))
    got: dict = {}
    for code, r in zip(table.codes[env.state], out.reward.numpy(), strict=True):
        got[(code, float(r))] = got.get((code, float(r)), 0) + 1
    assert set(got) == set(exact)
    for key, p in exact.items():
        assert abs(got[key] / n - p) <= 4 * np.sqrt(p * (1 - p) / n), (key, got[key] / n, p)


def test_auto_reset_returns_the_true_final_observation(tables):
    table = tables["none"]
    policy = value_iteration(table, 0.99).policy
    env = TaskVecEnv(table, 3, horizon=60, seed=0)
    first = env.reset()
    for _ in range(9):
        out = env.step(torch.from_numpy(policy[env.state]))
    assert out.terminated.all() and not out.truncated.any()
    assert torch.equal(out.obs, first)  # reset to the start
    assert not torch.equal(out.final_obs, first)
    assert (out.final_obs[:, -8:].reshape(3, 2, 4)[:, :, 3] == 1).all()  # isFinished observed
    assert (env.steps == 0).all()


def test_gym_and_vectorised_envs_share_observations(tables):
    table = tables["fixed"]
    gym_env = TaskEnv(table=table)
    obs, _ = gym_env.reset(seed=0)
    vec = TaskVecEnv(table, 1, 60)
    np.testing.assert_array_equal(vec.reset()[0].numpy(), obs)


def test_simulate_counts_successes(tables):
    table = tables["none"]
    policy = value_iteration(table, 0.99).policy
    env = TaskVecEnv(table, 1, 60)  # to read states back from observations
    lookup = {
        tuple(env.encoder(np.array([s]), np.array([0]))[0, :14]): s for s in range(table.n_states)
    }

    def act(obs):
        return torch.tensor([policy[lookup[tuple(o[:14].tolist())]] for o in obs.numpy()])

    stats = simulate(TaskVecEnv(table, 20, 60), act, gamma=0.99)
    assert stats.success_rate == 1.0 and stats.mean_steps == 9
    assert stats.steps_ci95 == (9.0, 9.0) and stats.success_ci95[0] > 0.8
    wait = simulate(TaskVecEnv(table, 5, 60), lambda obs: torch.full((len(obs),), 15), gamma=0.99)
    assert wait.success_rate == 0.0 and wait.mean_steps == 60
