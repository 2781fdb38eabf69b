"""Plots of a mission: each robot's actions over time, and start / middle / end snapshots."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any, Protocol

import numpy as np
from matplotlib.patches import Patch

from htamp.viz.figure import new_figure, save_figure


class TimelineStep(Protocol):
    """One task step of a mission, as the timeline draws it
    (:class:`htamp.mission.executor.StepRecord`)."""

    @property
    def t_start(self) -> float: ...

    @property
    def t_end(self) -> float: ...

    @property
    def actions(self) -> Sequence[str]: ...

    @property
    def invalid(self) -> Sequence[int]: ...

    @property
    def timed_out(self) -> Sequence[int]: ...

    @property
    def collisions(self) -> Sequence[tuple[int, int]]: ...

    @property
    def collision_times(self) -> Sequence[float]: ...

    @property
    def pick_failures(self) -> Sequence[int]: ...


class MissionTimeline(Protocol):
    """A flown mission, as the timeline draws it (:class:`htamp.mission.executor.MissionResult`)."""

    @property
    def timeline(self) -> Sequence[TimelineStep]: ...

    @property
    def success(self) -> bool: ...

    @property
    def reason(self) -> str: ...

    @property
    def steps(self) -> int: ...

    @property
    def collisions(self) -> int: ...

    @property
    def pick_failures(self) -> int: ...


#: Bar colour of each primitive kind; ``move_<table>`` actions use ``move``'s.
ACTION_COLORS = {"move": "tab:blue", "pick": "tab:green", "drop": "tab:orange", "wait": "0.75"}


def _color(action: str) -> str:
    return ACTION_COLORS.get(action.split("_")[0], "tab:purple")


def plot_timeline(
    result: MissionTimeline, robot_names: Sequence[str], path: Path, title: str = "Mission"
) -> Path:
    """Save a Gantt chart of every robot's task actions against simulated time as a PNG.

    Bars are coloured by action; hatched bars could not be attempted (nothing to pick,
    nothing held, no free slot) or ran out of time; red crosses mark collisions and black
    ticks pick failures.
    """
    n = len(robot_names)
    fig = new_figure((9.0, 1.2 + 0.7 * n))
    ax = fig.add_subplot()
    for step in result.timeline:
        for i, action in enumerate(step.actions):
            failed = i in step.invalid or i in step.timed_out
            ax.broken_barh(
                [(step.t_start, step.t_end - step.t_start)],
                (i - 0.35, 0.7),
                facecolors=_color(action),
                edgecolors="white",
                hatch="//" if failed else None,
            )
        for (i, j), t in zip(step.collisions, step.collision_times, strict=True):
            ax.plot([t, t], [i, j], "x-", color="red", ms=8, lw=1)
        for i in step.pick_failures:
            ax.plot(step.t_end, i, marker="|", color="black", ms=14, mew=2)
    ax.set_yticks(np.arange(n), list(robot_names))
    ax.set_ylim(-0.6, n - 0.4)
    ax.invert_yaxis()
    ax.set_xlabel("simulated time (s)")
    outcome = "success" if result.success else f"failed: {result.reason}"
    ax.set_title(
        f"{title}: {result.steps} steps, {result.collisions} collisions, "
        f"{result.pick_failures} pick failures ({outcome})",
        fontsize=9,
    )
    handles: list[Any] = [Patch(color=c, label=a) for a, c in ACTION_COLORS.items()]
    handles += [
        ax.plot([], [], "x", color="red", label="collision")[0],
        ax.plot([], [], "|", color="black", mew=2, label="pick failure")[0],
    ]
    ax.legend(
        handles=handles,
        loc="upper center",
        bbox_to_anchor=(0.5, -0.25),
        ncol=6,
        fontsize=8,
        frameon=False,
    )
    return save_figure(fig, path)


def plot_snapshots(
    frames: Sequence[tuple[float, np.ndarray]], path: Path, title: str = "Mission"
) -> Path:
    """Save frames (time, RGB image) side by side, labelled start / middle / end, as a PNG."""
    labels = (
        ["start", "middle", "end"]
        if len(frames) == 3
        else [f"frame {k}" for k in range(len(frames))]
    )
    fig = new_figure((3.2 * max(1, len(frames)), 2.9))
    for k, ((t, image), label) in enumerate(zip(frames, labels, strict=True)):
        ax = fig.add_subplot(1, len(frames), k + 1)
        ax.imshow(image)
        ax.set_title(f"{label}, t = {t:.1f} s", fontsize=9)
        ax.axis("off")
    fig.suptitle(title, fontsize=10)
    return save_figure(fig, path)
