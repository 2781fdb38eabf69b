"""Readable episodes of a task policy: one sampled rollout, written as a markdown table."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import torch

from htamp.envs.task_env import SteppedTaskEnv
from htamp.learn.dqn import QNetwork, greedy_actions
from htamp.plan.describe import describe_flags, describe_robots, describe_tables
from htamp.plan.heuristic import heuristic_actions
from htamp.plan.mmdp import TaskMMDP, TaskState
from htamp.plan.transition_table import TransitionTable


@dataclass
class RolloutStep:
    """One step of a sampled episode."""

    state: TaskState
    """State the action was taken in."""
    action: int
    """Flat joint action."""
    reward: float
    """Shared reward."""
    flags: int
    """Packed flags of the outcome."""
    next_state: TaskState
    """Resulting state."""
    terminal: bool
    """Every object is home."""


def rollout(env: SteppedTaskEnv, act: Callable[[torch.Tensor], torch.Tensor]) -> list[RolloutStep]:
    """One episode of ``act`` (observations -> joint actions) in a one-episode ``env``
    (enumerated or sampled), from the start state to the end or the env's horizon."""
    mmdp = env.mmdp
    obs, steps = env.reset(), []
    for _ in range(env.horizon):
        state = mmdp.state(env.states())
        action = int(act(obs)[0])
        out = env.step(torch.tensor([action]))
        terminal = bool(out.terminated[0])
        steps.append(
            RolloutStep(
                state,
                action,
                float(out.reward[0]),
                int(env.final_flags[0]),
                mmdp.state(env.final_states()),
                terminal,
            )
        )
        if terminal or bool(out.truncated[0]):
            break
        obs = out.obs
    return steps


def rollout_markdown(mmdp: TaskMMDP, steps: list[RolloutStep], title: str, gamma: float) -> str:
    """A markdown section: one row per step, then the outcome."""
    lines = [
        f"## {title}",
        "",
        f"Start: {describe_robots(mmdp, steps[0].state) if steps else '-'}; "
        f"{describe_tables(mmdp, steps[0].state) if steps else ''}",
        "",
        "| step | joint action | flags | reward | robots after | objects after |",
        "| ---: | --- | --- | ---: | --- | --- |",
    ]
    ret = 0.0
    for t, s in enumerate(steps):
        ret += gamma**t * s.reward
        lines.append(
            f"| {t + 1} | {mmdp.joint_name(s.action)} | {describe_flags(mmdp, s.flags)} | {s.reward:g} | "
            f"{describe_robots(mmdp, s.next_state)} | {describe_tables(mmdp, s.next_state)} |"
        )
    done = bool(steps) and steps[-1].terminal
    lines += [
        "",
        f"{'Finished' if done else 'Not finished'} after {len(steps)} steps; "
        f"discounted return {ret:.3f} (gamma {gamma:g}).",
        "",
    ]
    return "\n".join(lines)


def planner_rollouts(
    one: Callable[[], SteppedTaskEnv],
    q: QNetwork,
    table: TransitionTable | None,
    optimal: np.ndarray | None,
) -> dict[str, list[RolloutStep]]:
    """One episode of each planner, each in a fresh env from ``one``: the greedy DQN, the
    heuristic and, on an enumerated model, the optimum."""
    rollouts = {
        "Greedy DQN policy": _rollout(one(), lambda env, obs: greedy_actions(q, obs)),
        "Heuristic planner": _rollout(one(), heuristic_act),
    }
    if table is not None and optimal is not None:
        rollouts["Optimal policy (value iteration)"] = _rollout(
            one(), lambda env, obs: torch.from_numpy(optimal[table.index_of(env.states())])
        )
    return rollouts


def heuristic_act(env: SteppedTaskEnv, obs: torch.Tensor | None) -> torch.Tensor:
    """The heuristic planner's joint actions in ``env``'s current states."""
    return torch.from_numpy(heuristic_actions(env.mmdp, env.states()))


def _rollout(
    env: SteppedTaskEnv, act: Callable[[SteppedTaskEnv, torch.Tensor], torch.Tensor]
) -> list[RolloutStep]:
    """One sampled episode of a policy that may read the env's states."""
    return rollout(env, lambda obs: act(env, obs))
