"""How large a scenario's task model is, before it is enumerated.

The bound counts every combination of robot locations, what each robot holds, and the
ways each colour's objects can lie on the tables or in hands; the states reachable from
the start are a subset (the paper's setting A: bound 2,916, reachable 392; the
three-table test scenario: 144,000 and 11,204). Table capacities, which only shrink the set, are left out, so the bound never undercounts.
"""

from __future__ import annotations

from dataclasses import dataclass
from math import comb, prod

from htamp.config.scenario import Scenario


@dataclass(frozen=True)
class ModelSize:
    """The size of a scenario's task model."""

    states_bound: int
    """Upper bound on the reachable task states."""
    joint_actions: int
    """Joint actions (the DQN's outputs); enumeration visits states x joint actions."""


def model_size(scenario: Scenario) -> ModelSize:
    """The bound on reachable states and the joint-action count of ``scenario``."""
    n, k, colors = len(scenario.robots), len(scenario.tables), scenario.colors
    per_color = [sum(1 for o in scenario.objects if o.color == c) for c in colors]
    robots = (k * (1 + len(colors))) ** n
    # a colour's m objects: h of them in hands (at most one per robot), the rest over k tables
    objects = prod(sum(comb(m - h + k - 1, k - 1) for h in range(min(n, m) + 1)) for m in per_color)
    moves = 1 if k == 2 else k
    return ModelSize(robots * objects, (moves + 3) ** n)
