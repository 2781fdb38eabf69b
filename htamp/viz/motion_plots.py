"""Plots of the motion level, after the paper's figures 4 (learning curves), 5 (tracking,
curriculum vs hover-only, top view, and the distance to the target over time) and 6 (two
quadrotors on the circle).

Matplotlib's Agg canvas is used directly: no display and no pyplot state.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import NamedTuple

import numpy as np

from htamp.viz.curves import moving_average
from htamp.viz.figure import new_figure, save_figure


class ErrorTrace(NamedTuple):
    """One tracking flight of several robots, as the error-over-time figure draws it."""

    errors_m: np.ndarray
    """(T + 1, N) distance of each robot to its target at every control step (m)."""
    control_dt: float
    """Seconds between two rows."""
    rmse_m: float
    """The flight's RMSE, for the legend (m)."""
    settle_s: float
    """Its settling time, for the legend (s)."""


def _circle(center: list[float], radius: float) -> tuple[np.ndarray, np.ndarray]:
    angle = np.linspace(0.0, 2.0 * math.pi, 361)
    return center[0] + radius * np.cos(angle), center[1] + radius * np.sin(angle)


def _frame(ax, center: list[float], radius: float, margin: float = 0.8) -> None:
    # Fixed limits around the circle: a crashed robot falling away must not shrink the plot.
    ax.set_aspect("equal")
    ax.set_xlim(center[0] - radius - margin, center[0] + radius + margin)
    ax.set_ylim(center[1] - radius - margin, center[1] + radius + margin)


#: Panels per row of figure 4: the default curriculum's eight stages in two rows of four.
LEARNING_CURVE_COLUMNS = 4


def plot_learning_curves(
    curves: dict[str, dict], path: Path, title: str = "Motion curriculum"
) -> Path:
    """Figure 4: every stage's training episode returns (one panel per stage, in rows of
    :data:`LEARNING_CURVE_COLUMNS`), raw and smoothed over 1 % of the points. ``curves``:
    stage -> ``{"episodes": total episodes, "returns": [...]}`` (the returns may be bin
    means of consecutive episodes). Episodes are counted over all parallel robots."""
    cols = min(LEARNING_CURVE_COLUMNS, max(1, len(curves)))
    rows = math.ceil(max(1, len(curves)) / cols)
    fig = new_figure((5.0 * cols, 3.8 * rows))
    for k, (name, curve) in enumerate(curves.items()):
        curve = (
            curve if isinstance(curve, dict) else {"returns": curve}
        )  # a bare list: one point per episode
        ax = fig.add_subplot(rows, cols, k + 1)
        values = np.asarray(curve["returns"], dtype=np.float64)
        episodes = np.linspace(0, curve.get("episodes", len(values)), len(values), endpoint=False)
        ax.plot(episodes, values, color="tab:blue", alpha=0.15, linewidth=0.5, label="episode")
        window = max(1, len(values) // 100)
        ax.plot(
            episodes,
            moving_average(values, window),
            color="tab:blue",
            linewidth=1.6,
            label=f"mean of {window}",
        )
        ax.set_title(f"{name}")
        ax.set_xlabel("episode (all robots)")
        ax.set_ylabel("cumulative reward")
        ax.grid(alpha=0.3)
        ax.legend(loc="lower right", fontsize=8)
    fig.suptitle(title)
    return save_figure(fig, path)


def plot_tracking(
    reference: tuple[list[float], float],
    paths: dict[str, tuple[np.ndarray, float]],
    path: Path,
    window: tuple[int, int] | None = None,
    title: str = "Tracking at 4 m/s",
) -> Path:
    """Figure 5: top view of the reference circle and each policy's path (label -> (T, 3)
    positions and its RMSE); the RMSE window is drawn solid, the transient dotted."""
    center, radius = reference
    fig = new_figure((5.6, 5.2))
    ax = fig.add_subplot(1, 1, 1)
    ax.plot(*_circle(center, radius), color="tab:blue", linewidth=2.0, label="reference")
    colors = ["tab:orange", "tab:green", "tab:red", "tab:purple"]
    for (label, (xyz, rmse)), color in zip(paths.items(), colors, strict=False):
        lo, hi = window if window is not None else (0, len(xyz))
        ax.plot(xyz[: lo + 1, 0], xyz[: lo + 1, 1], color=color, linestyle=":", linewidth=1.0)
        ax.plot(
            xyz[lo:hi, 0],
            xyz[lo:hi, 1],
            color=color,
            linewidth=1.5,
            label=f"{label} (RMSE {rmse:.3f} m)",
        )
    _frame(ax, center, radius)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(loc="upper right", fontsize=8)
    return save_figure(fig, path)


def plot_pair(
    reference: tuple[list[float], float],
    positions: np.ndarray,
    targets: np.ndarray,
    rmse: list[float],
    path: Path,
    title: str = "Two quadrotors, one policy",
) -> Path:
    """Figure 6: top view and height over time of several robots chasing their own
    targets on the circle. ``positions``/``targets``: (T, N, 3)."""
    center, radius = reference
    fig = new_figure((10.0, 4.4))
    top, side = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    top.plot(
        *_circle(center, radius), color="tab:blue", linewidth=1.0, alpha=0.5, label="reference"
    )
    colors = ["tab:orange", "tab:green", "tab:red", "tab:purple"]
    time = np.arange(positions.shape[0])
    for i in range(positions.shape[1]):
        color = colors[i % len(colors)]
        top.plot(
            positions[:, i, 0],
            positions[:, i, 1],
            color=color,
            linewidth=1.5,
            label=f"robot {i + 1} (RMSE {rmse[i]:.3f} m)",
        )
        top.plot(*positions[0, i, :2], marker="o", color=color)
        side.plot(time, positions[:, i, 2], color=color, label=f"robot {i + 1}")
        side.plot(time, targets[:, i, 2], color=color, linestyle="--", linewidth=0.8)
    _frame(top, center, radius)
    side.set_ylim(0.0, 3.0)
    top.set_xlabel("x (m)")
    top.set_ylabel("y (m)")
    top.legend(loc="upper right", fontsize=8)
    top.grid(alpha=0.3)
    side.set_xlabel("control step")
    side.set_ylabel("z (m), target dashed")
    side.grid(alpha=0.3)
    fig.suptitle(title)
    return save_figure(fig, path)


def plot_tracking_error(
    flights: dict[str, ErrorTrace],
    radius: float,
    window_start_s: float,
    path: Path,
    title: str = "Distance to the target",
) -> Path:
    """Figure 5's error over time: per flight (label -> its robots started around the
    circle) the median distance to the target over the robots and their range, on a log
    scale, with the settled radius and the start of the RMSE window."""
    fig = new_figure((7.0, 4.2))
    ax = fig.add_subplot(1, 1, 1)
    colors = ["tab:orange", "tab:green", "tab:gray", "tab:purple"]
    for (label, trace), color in zip(flights.items(), colors, strict=False):
        err = np.maximum(trace.errors_m, 1e-3)  # the start is on the target: 0 on a log axis
        time = np.arange(len(err)) * trace.control_dt
        ax.fill_between(time, err.min(axis=1), err.max(axis=1), color=color, alpha=0.2)
        ax.plot(
            time,
            np.median(err, axis=1),
            color=color,
            linewidth=1.5,
            label=f"{label} (RMSE {trace.rmse_m:.3f} m, settled {trace.settle_s:.2f} s)",
        )
    ax.axvline(window_start_s, color="black", linestyle=":", linewidth=1.0)
    ax.axhline(radius, color="black", linestyle="--", linewidth=0.8, label=f"{radius:g} m")
    ax.set_yscale("log")
    ax.set_ylim(top=min(ax.get_ylim()[1], 10.0))  # a crashed robot's distance grows on
    ax.set_xlabel("time from rest (s); dotted: the RMSE window begins")
    ax.set_ylabel("distance to target (m)")
    ax.set_title(title)
    ax.grid(alpha=0.3, which="both")
    ax.legend(loc="upper right", fontsize=8)
    return save_figure(fig, path)
