"""Readable episodes of a task policy: one sampled rollout, written as a markdown table."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from htamp.plan.evaluation import FlagPolicy
from htamp.plan.mmdp import FLAG_NAMES, TaskMMDP, TaskState, unpack_flags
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


def rollout(
    table: TransitionTable, act: FlagPolicy, horizon: int, seed: int = 0
) -> list[RolloutStep]:
    """Sample one episode of ``act`` from the start state, truncated at ``horizon``."""
    rng = np.random.default_rng(seed)
    mmdp = table.mmdp
    state, flags, steps = table.initial, 0, []
    for _ in range(horizon):
        if table.terminal[state]:
            break
        action = int(act(np.array([state]), np.array([flags]))[0])
        rec = int(table.sample(np.array([state]), np.array([action]), rng.random(1))[0])
        nxt = int(table.next_state[rec])
        steps.append(
            RolloutStep(
                mmdp.state(table.states(np.array([state]))),
                action,
                float(table.reward[rec]),
                int(table.flags[rec]),
                mmdp.state(table.states(np.array([nxt]))),
                bool(table.done[rec]),
            )
        )
        state, flags = nxt, int(table.flags[rec])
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
