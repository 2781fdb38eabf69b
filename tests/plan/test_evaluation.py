"""Exact policy evaluation against Monte Carlo on the same model."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from htamp.config.scenario import parse_scenario
from htamp.config.task import UncertaintyConfig, UncertaintyKind
from htamp.envs.task_env import TaskVecEnv
from htamp.plan.evaluation import evaluate_flag_policy, evaluate_markov_policy, expected_steps
from htamp.plan.mmdp import TaskMMDP
from htamp.plan.transition_table import build_table
from htamp.plan.value_iteration import value_iteration

REPO = Path(__file__).resolve().parents[2]
GAMMA = 0.99
EPISODES = 4000
HORIZON = 400  # long enough that truncation is negligible next to the Monte Carlo error


@pytest.fixture(scope="module")
def fixed_table():
    path = REPO / "scenarios/paper_setting_a.yaml"
    scenario = parse_scenario(yaml.safe_load(path.read_text()), str(path))
    return build_table(
        TaskMMDP(scenario, UncertaintyConfig(kind=UncertaintyKind.fixed).effective())
    )


def monte_carlo(table, act, episodes=EPISODES, horizon=HORIZON, seed=1):
    """Discounted returns and lengths of sampled episodes, reading the env's true state."""
    env = TaskVecEnv(table, episodes, horizon, seed)
    env.reset()
    ret, steps = np.zeros(episodes), np.zeros(episodes)
    live, done = np.ones(episodes, dtype=bool), np.zeros(episodes, dtype=bool)
    for t in range(horizon):
        out = env.step(act(env.state, env.flags))
        ret[live] += GAMMA**t * out.reward.numpy()[live]
        steps[live] += 1
        done |= live & out.terminated.numpy()
        live &= ~(out.terminated | out.truncated).numpy()
        if not live.any():
            break
    return ret, steps, done


def within(sample: np.ndarray, exact: float, slack: float = 0.0) -> bool:
    """Mean within 4 standard errors (plus ``slack``) of the exact value."""
    return abs(sample.mean() - exact) <= 4 * sample.std() / np.sqrt(len(sample)) + slack + 1e-9


def test_optimal_policy_value_and_steps_match_monte_carlo(fixed_table):
    vi = value_iteration(fixed_table, GAMMA)
    ev = evaluate_markov_policy(fixed_table, vi.policy, GAMMA)
    ret, steps, done = monte_carlo(fixed_table, lambda s, f: vi.policy[s])
    assert done.all()  # the optimum finishes long before the horizon
    assert within(ret, ev.value)
    assert within(steps, ev.expected_steps)
    assert ev.value == pytest.approx(vi.start_value(fixed_table), abs=1e-6)


def test_flag_dependent_policy_matches_monte_carlo(fixed_table):
    """The no-uncertainty optimum (it flies head-on) that waits one step after any
    collision: a policy of the flags, not only of the state."""
    none = build_table(TaskMMDP(fixed_table.mmdp.scenario, UncertaintyConfig().effective()))
    bold = value_iteration(none, GAMMA).policy[np.searchsorted(none.codes, fixed_table.codes)]
    wait_all = fixed_table.mmdp.joint_index((3, 3))
    collided = sum(1 << (4 * i) for i in range(2))  # isCollision bits of both robots

    def act(state, flags):
        return np.where(flags & collided, wait_all, bold[state])

    ev = evaluate_flag_policy(fixed_table, act, GAMMA)
    plain = evaluate_markov_policy(fixed_table, bold, GAMMA)
    assert ev.value != pytest.approx(plain.value)  # the flags change what it does
    ret, steps, _ = monte_carlo(fixed_table, act)
    assert within(ret, ev.value)
    assert within(steps, ev.expected_steps)
    vi = value_iteration(fixed_table, GAMMA)
    markov = evaluate_flag_policy(fixed_table, lambda s, f: vi.policy[s], GAMMA)
    assert markov.value == pytest.approx(vi.start_value(fixed_table), abs=1e-6)


def test_random_deterministic_policy_matches_monte_carlo(fixed_table):
    """A policy that may never finish: values stay finite, steps are infinite."""
    rng = np.random.default_rng(3)
    policy = rng.integers(0, fixed_table.n_actions, fixed_table.n_states)
    ev = evaluate_markov_policy(fixed_table, policy, GAMMA)
    horizon = 1500
    ret, _, done = monte_carlo(fixed_table, lambda s, f: policy[s], horizon=horizon)
    tail = GAMMA**horizon * 25 / (1 - GAMMA)  # an unfinished episode loses at most 25 a step
    assert within(ret, ev.value, slack=tail)
    assert ev.success_probability == pytest.approx(
        done.mean(), abs=4 * np.sqrt(0.25 / EPISODES) + 0.01
    )


def test_a_policy_that_always_waits_never_finishes(fixed_table):
    wait = np.full(fixed_table.n_states, fixed_table.mmdp.joint_index((3, 3)))
    ev = evaluate_markov_policy(fixed_table, wait, GAMMA)
    assert ev.value == pytest.approx(-1 / (1 - GAMMA))
    assert ev.expected_steps == np.inf and ev.success_probability == 0.0
    steps = expected_steps(fixed_table, wait)
    assert (steps[fixed_table.terminal] == 0).all() and np.isinf(steps[~fixed_table.terminal]).all()
