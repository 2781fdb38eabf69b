"""How large a scenario's task model is, before it is enumerated.

The bound counts every combination of robot locations, what each robot holds, and the
ways each colour's objects can lie on the tables or in hands; the states reachable from
the start are a subset (the paper's setting A: bound 2,916, reachable 392; the
three-table test scenario: 144,000 and 11,204). Table capacities, which only shrink the set, are left out, so the bound never undercounts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from math import comb, prod

from htamp.config.scenario import Scenario
from htamp.config.task import DQNConfig, QHead, TaskConfig, TaskModelKind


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


def enumerates(task: TaskConfig, scenario: Scenario) -> bool:
    """Whether the task stage enumerates ``scenario``'s model under ``task.model``."""
    kind = TaskModelKind(task.model)
    if kind is TaskModelKind.auto:
        return model_size(scenario).states_bound <= task.max_states
    return kind is TaskModelKind.exact


#: The paper's settings' size, the one the DQN defaults are tuned for (2 robots, 2 tables).
PAPER_JOINT_ACTIONS, PAPER_OBJECTS = 16, 6


#: Joint actions above which the Q-network's output layer dominates an update's cost
#: (one update at batch 256: 8 ms with 16 outputs, 14 ms with 216, 64 ms with 2401 at
#: width 128 on the 2-core machine), so the rule trades updates for parallel episodes.
WIDE_OUTPUT = 256

#: Widest hidden layer the rule picks (256 would cost 1.7x per update at 2401 outputs).
MAX_WIDTH = 128


def dqn_for_model(cfg: DQNConfig, joint_actions: int, objects: int) -> DQNConfig:
    """The DQN settings for a model of this size, from ``cfg``'s values for the paper's.

    One rule (docs/task_planning.md; a model no larger than the paper's keeps ``cfg``):

    - hidden widths at least the next power of two of ``4 * sqrt(joint_actions)``, at
      most :data:`MAX_WIDTH` (16 for the paper's 16 joint actions, 32 for 36-64, 64 for
      216, 128 beyond);
    - the step budget, the exploration decay, the replay buffer and the parallel
      episodes grow with the objects to deliver (x objects / 6), so the number of
      gradient steps stays the paper's; above :data:`WIDE_OUTPUT` joint actions the
      gradient steps per vector step halve and the parallel episodes grow 1.5 times
      more (a third of the paper's updates: at 171 episodes, a quarter, the 4-robot,
      4-table, 16-object warehouse was not learnt), and the greedy network is checked
      8 times on held-out episodes over the second half, the best one kept;
    - above :data:`WIDE_OUTPUT` joint actions the Q-network is factored, one head per
      robot summed (``task.dqn.head=factored``): with one output per joint action the
      4-robot, 4-table, 16-object warehouse (2,401 joint actions) was learnt in one run
      of four, factored it is learnt with every seed tried, at a fifth of the cost per
      update (docs/experiments/2026-12-16-task-scaling.md);
    - with more joint actions than the paper's 16, half of the exploratory actions
      follow the heuristic planner (at least): uniform draws left a 1-3 % gap on the
      3-robot and 3-table test scenarios and never completed an episode of a 3-robot,
      3-table, 12-object warehouse (docs/experiments/2026-12-16-task-scaling.md).
    """
    if joint_actions <= PAPER_JOINT_ACTIONS and objects <= PAPER_OBJECTS:
        return cfg
    width = min(MAX_WIDTH, 2 ** math.ceil(math.log2(4 * math.sqrt(joint_actions))))
    grow = max(1.0, objects / PAPER_OBJECTS)
    envs, grad_steps = cfg.num_envs * grow, cfg.gradient_steps
    guided, checks, head = cfg.guided_exploration, cfg.checks, QHead(cfg.head)
    if joint_actions > PAPER_JOINT_ACTIONS:
        guided = max(guided, 0.5)
    if joint_actions > WIDE_OUTPUT:
        envs, grad_steps = envs * 1.5, max(1, grad_steps // 2)
        checks, head = max(checks, 8), QHead.factored
    return replace(
        cfg,
        head=head,
        checks=checks,
        guided_exploration=guided,
        hidden_sizes=[max(h, width) for h in cfg.hidden_sizes],
        total_env_steps=round(cfg.total_env_steps * grow),
        epsilon_decay_steps=round(cfg.epsilon_decay_steps * grow),
        buffer_size=round(cfg.buffer_size * grow),
        num_envs=round(envs),
        gradient_steps=grad_steps,
    )
