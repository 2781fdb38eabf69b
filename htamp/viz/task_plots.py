"""Plots of the task level: the DQN's learning curve against the optimum and the baselines."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from htamp.viz.curves import moving_average
from htamp.viz.figure import new_figure, save_figure


def plot_learning_curve(
    episode_steps: np.ndarray,
    episode_returns: np.ndarray,
    references: dict[str, float],
    path: Path,
    title: str = "Task DQN",
) -> Path:
    """Save the training episodes' discounted returns, their moving average and reference
    returns (``{"V*": ..., "greedy DQN": ..., "heuristic": ...}``) as lines, as a PNG.

    Uses matplotlib's Agg canvas directly, so no display or pyplot state is involved.
    """
    fig = new_figure((7.0, 4.0))
    ax = fig.add_subplot()
    steps = np.asarray(episode_steps)
    if len(steps):
        ax.scatter(
            steps, episode_returns, s=2, alpha=0.15, color="tab:blue", linewidths=0, label="episode"
        )
        window = max(10, len(steps) // 50)
        ax.plot(
            steps,
            moving_average(episode_returns, window),
            color="tab:blue",
            lw=1.5,
            label=f"mean of {window} episodes",
        )
    styles = (("black", "--"), ("tab:green", ":"), ("tab:orange", "-."), ("tab:red", ":"))
    for (label, value), (color, ls) in zip(references.items(), styles, strict=False):
        ax.axhline(value, color=color, ls=ls, lw=1.2, label=f"{label} = {value:.2f}")
    ax.set_xlabel("environment steps")
    ax.set_ylabel("discounted episode return")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    return save_figure(fig, path)
