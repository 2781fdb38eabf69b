"""Value iteration against the reference figures and against reasoning about the plans."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from htamp.config.scenario import parse_scenario
from htamp.config.task import UncertaintyConfig, UncertaintyKind
from htamp.plan.evaluation import evaluate_markov_policy, evaluate_policy, expected_steps
from htamp.plan.mmdp import TaskMMDP
from htamp.plan.transition_table import build_table
from htamp.plan.value_iteration import value_iteration

REPO = Path(__file__).resolve().parents[2]
GAMMA = 0.99


def table_for(path: Path, kind: str = "none"):
    scenario = parse_scenario(yaml.safe_load(path.read_text()), str(path))
    return build_table(
        TaskMMDP(scenario, UncertaintyConfig(kind=UncertaintyKind(kind)).effective())
    )


@pytest.fixture(scope="module", params=["paper_setting_a", "paper_setting_b"])
def paper_none(request):
    return table_for(REPO / "scenarios" / f"{request.param}.yaml")


def test_paper_reference_figures(paper_none):
    """docs/architecture.md section 5: 392 reachable states, 16 joint actions, an optimum of 9
    steps."""
    assert paper_none.n_states == 392
    assert paper_none.n_actions == 16
    vi = value_iteration(paper_none, GAMMA)
    assert evaluate_markov_policy(paper_none, vi.policy, GAMMA).expected_steps == pytest.approx(9.0)
    assert vi.seconds < 1.0


def test_optimum_matches_the_hand_computed_plan(paper_none):
    """Each robot must deliver three objects (pick, move, drop each), so both drop at
    steps 3, 6 and 9 (discount exponents 2, 5, 8), the last adding the finish bonus."""
    g = GAMMA
    plan = -sum(g**t for t in range(9)) + 20 * (g**2 + g**5 + g**8) + 100 * g**8
    vi = value_iteration(paper_none, GAMMA)
    assert vi.start_value(paper_none) == pytest.approx(plan, abs=1e-6)


def test_bellman_optimality_and_exact_policy_value(paper_none):
    vi = value_iteration(paper_none, GAMMA, tolerance=1e-10)
    np.testing.assert_allclose(vi.values, vi.q_values.max(1), atol=1e-8)
    assert (vi.values[paper_none.terminal] == 0).all()
    np.testing.assert_allclose(evaluate_policy(paper_none, vi.policy, GAMMA), vi.values, atol=1e-6)
    # any other deterministic policy is no better anywhere
    rng = np.random.default_rng(0)
    other = np.where(
        rng.random(paper_none.n_states) < 0.3,
        rng.integers(0, paper_none.n_actions, paper_none.n_states),
        vi.policy,
    )
    assert (evaluate_policy(paper_none, other, GAMMA) <= vi.values + 1e-6).all()


def test_fixed_uncertainty_costs_return_and_steps():
    none = table_for(REPO / "scenarios/paper_setting_a.yaml", "none")
    fixed = table_for(REPO / "scenarios/paper_setting_a.yaml", "fixed")
    assert fixed.n_states == none.n_states  # same reachable set; failures add outcomes only
    assert len(fixed.prob) > len(none.prob)
    v_none, v_fixed = value_iteration(none, GAMMA), value_iteration(fixed, GAMMA)
    assert v_fixed.start_value(fixed) < v_none.start_value(none)
    steps = expected_steps(fixed, v_fixed.policy)[fixed.initial]
    assert 9.0 < steps < 60.0
    assert v_fixed.seconds < 1.0


def test_three_robots_finish_in_six_steps():
    """Two robots at table_1 and one at table_2: each carries one object per 3 steps,
    six objects, so two rounds of pick, move, drop."""
    table = table_for(REPO / "tests/data/three_robots.yaml")
    assert table.n_actions == 64
    vi = value_iteration(table, GAMMA)
    assert evaluate_markov_policy(table, vi.policy, GAMMA).expected_steps == pytest.approx(6.0)


def test_three_tables_solve_and_their_policy_evaluates_to_the_optimum():
    table = table_for(REPO / "tests/data/three_tables.yaml")
    assert table.n_actions == 36
    vi = value_iteration(table, GAMMA)
    ev = evaluate_markov_policy(table, vi.policy, GAMMA)
    assert ev.value == pytest.approx(vi.start_value(table), abs=1e-6)
    # six deliveries by two robots, each delivery a pick, a move and a drop
    assert 9.0 <= ev.expected_steps < 60.0 and ev.success_probability == pytest.approx(1.0)


def test_value_iteration_reports_non_convergence(paper_none):
    with pytest.raises(RuntimeError, match="vi_max_iterations"):
        value_iteration(paper_none, GAMMA, tolerance=1e-12, max_iterations=2)
