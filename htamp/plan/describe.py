"""Task states and flags in words, for rollouts and error messages."""

from __future__ import annotations

from htamp.plan.mmdp import FLAG_NAMES, TaskMMDP, TaskState, unpack_flags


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
