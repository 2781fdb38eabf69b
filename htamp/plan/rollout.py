"""Readable episodes of a task policy: one sampled rollout, written as a markdown table."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import torch

from htamp.plan.mmdp import FLAG_NAMES, TaskMMDP, TaskState, unpack_flags

if TYPE_CHECKING:
    from htamp.envs.task_env import SteppedTaskEnv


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


def describe_tables(mmdp: TaskMMDP, state: TaskState) -> str:
    """``table_1: red 3, yellow 0; table_2: ...``."""
    colors = mmdp.scenario.colors
    return "; ".join(
        f"{t.name}: " + ", ".join(f"{c} {n}" for c, n in zip(colors, state.counts[k], strict=True))
        for k, t in enumerate(mmdp.scenario.tables)
    )


def describe_robots(mmdp: TaskMMDP, state: TaskState) -> str:
    """``quad_1 at table_1 holding red; quad_2 at table_2 empty``."""
    sc = mmdp.scenario
    return "; ".join(
        f"{r.name} at {sc.tables[loc].name} " + (f"holding {sc.colors[h]}" if h >= 0 else "empty")
        for r, loc, h in zip(sc.robots, state.loc, state.hold, strict=True)
    )


def describe_state(mmdp: TaskMMDP, state: TaskState) -> str:
    """Two lines: the robots, then the tables."""
    return describe_robots(mmdp, state) + "\n" + describe_tables(mmdp, state)


def describe_flags(mmdp: TaskMMDP, flags: int) -> str:
    """Set flags by robot, e.g. ``quad_1 isPicked``; ``-`` when none is set."""
    bits = unpack_flags(flags, mmdp.n_robots)
    out = [
        f"{r.name} {name}"
        for i, r in enumerate(mmdp.scenario.robots)
        for f, name in enumerate(FLAG_NAMES)
        if bits[i, f] and name != "isFinished"
    ]
    if bits[0, 3]:
        out.append("all isFinished")
    return ", ".join(out) or "-"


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
