"""The sampled task simulator follows the enumerated model: same observations, same
next-state, reward and flag distribution."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from htamp.config.scenario_file import load_scenario_file
from htamp.config.task import TransitionProbabilities
from htamp.envs.task_env import TaskVecEnv
from htamp.envs.task_sampled import SampledTaskVecEnv
from htamp.plan.mmdp import StateBatch, TaskMMDP
from htamp.plan.transition_table import build_table

REPO = Path(__file__).resolve().parents[2]
FIXED = TransitionProbabilities(0.9, 0.95, 0.8, 0.3)


@pytest.mark.parametrize(
    "scenario",
    [
        "scenarios/paper_setting_a.yaml",
        "tests/data/three_robots.yaml",
        "tests/data/three_tables.yaml",
    ],
)
def test_the_sampled_step_draws_the_enumerated_distribution(scenario: str) -> None:
    mmdp = TaskMMDP(load_scenario_file(REPO / scenario).scenario, FIXED)
    table = build_table(mmdp)
    rng = np.random.default_rng(0)
    live = np.nonzero(~table.terminal)[0]
    pairs, draws = 40, 4000
    states = rng.choice(live, pairs, replace=False)
    actions = rng.integers(0, mmdp.n_joint_actions, pairs)
    env = SampledTaskVecEnv(mmdp, pairs * draws, horizon=10**6, seed=1)
    env.reset()
    start = table.states(np.repeat(states, draws))
    env.state = StateBatch(*(a.copy() for a in start))
    out = env.step(np.repeat(actions, draws))
    reached = table.index_of(env.final_states())  # KeyError if a state were unreachable
    reward, flags = out.reward.numpy().astype(np.float64), env.final_flags
    checked = 0
    for k in range(pairs):
        rows = slice(k * draws, (k + 1) * draws)
        pair = states[k] * mmdp.n_joint_actions + actions[k]
        recs = np.arange(table.pair_start[pair], table.pair_start[pair + 1])
        drawn = {}
        for key in zip(reached[rows], reward[rows], flags[rows], strict=True):
            drawn[key] = drawn.get(key, 0) + 1
        exact = {
            (table.next_state[r], float(np.float32(table.reward[r])), table.flags[r]): table.prob[r]
            for r in recs
        }
        assert set(drawn) <= set(exact), "an outcome the exact model does not have"
        for key, p in exact.items():
            freq = drawn.get(key, 0) / draws
            assert abs(freq - p) <= 5 * np.sqrt(p * (1 - p) / draws) + 1e-9, (k, key, freq, p)
        checked += len(exact) > 1
    assert checked >= pairs // 2  # most pairs are random, not deterministic


def test_sampled_and_enumerated_envs_observe_and_end_alike() -> None:
    mmdp = TaskMMDP(load_scenario_file(REPO / "tests/data/three_tables.yaml").scenario, FIXED)
    table = build_table(mmdp)
    sampled, exact = SampledTaskVecEnv(mmdp, 64, 12, seed=3), TaskVecEnv(table, 64, 12, seed=3)
    np.testing.assert_array_equal(sampled.reset().numpy(), exact.reset().numpy())
    assert sampled.obs_dim == exact.obs_dim and sampled.num_actions == exact.num_actions
    rng = np.random.default_rng(0)
    ends = 0
    for _ in range(30):
        out = sampled.step(rng.integers(0, mmdp.n_joint_actions, 64))
        obs = TaskVecEnv(table, 64, 12)  # the features of the sampled states, read off the table
        obs.state, obs.flags = table.index_of(sampled.states()), sampled.flags
        np.testing.assert_array_equal(out.obs.numpy(), obs._obs().numpy())
        assert not (out.terminated & out.truncated).any()
        ends += int(out.truncated.sum())
    assert ends >= 64 * 2  # every episode was truncated at 12 steps and restarted
