"""The task model's size bound: never below the enumerated count, and a refusal before work."""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from htamp.config.scenario_file import load_scenario_file, resolve_scenario
from htamp.config.task import CERTAIN
from htamp.plan.mmdp import TaskMMDP
from htamp.plan.size import model_size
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
    lines = ["name: big_3x3", "workspace: {size: [3.0, 3.0, 3.0]}", "tables:"]
    spots = [(-0.9, -0.6), (0.9, -0.6), (0.0, 0.8)]
    lines += [
        f"  - {{name: t{i}, position: [{x}, {y}], size: [0.5, 1.0, 0.4], slots: 8}}"
        for i, (x, y) in enumerate(spots)
    ]
    lines.append("objects:")
    lines += [
        f"  - {{name: o{c}{j}, color: c{c}, table: t{(c + 1) % 3}, slot: {j + 4 * (c == 2)}}}"
        for c in range(3)
        for j in range(4)
    ]
    lines.append("goals: {c0: t0, c1: t1, c2: t2}")
    lines += ["robots:"] + [f"  - {{name: q{r}, start_table: t{r}}}" for r in range(3)]
    path = tmp_path / "big.yaml"
    path.write_text("\n".join(lines) + "\n")
    return path


def test_a_model_too_large_is_refused_before_any_work(htamp, tmp_path: Path) -> None:
    path = _big(tmp_path)
    start = time.perf_counter()
    proc = htamp(f"scenario={path}", "stages=[task]", "uncertainty=none")
    assert proc.returncode == 2 and time.perf_counter() - start < 30
    (line,) = [x for x in proc.stderr.splitlines() if x.strip()]
    assert line.startswith("htamp: error: task.max_states:") and "67,917,312 states" in line
    assert not (tmp_path / "outputs" / "mlflow.db").exists()
    plan = htamp(f"scenario={path}", "stages=[]", "dry_run=true")
    assert plan.returncode == 0 and "at most 67,917,312 states" in plan.stdout
