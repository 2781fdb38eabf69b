"""A sweep's plots: the headline metrics per job, and per group over seeds with intervals."""

from __future__ import annotations

import math
import textwrap
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from htamp.viz.figure import new_figure, save_figure


def plot_jobs(
    labels: Sequence[str],
    metrics: Sequence[Mapping[str, float]],
    columns: Sequence[str],
    path: Path,
) -> Path:
    """One horizontal bar per job (``labels``: what each job varies) for each metric in ``columns``."""
    fig = new_figure((3.2 * len(columns), 0.6 + 0.3 * max(4, len(labels))), dpi=110)
    short = [textwrap.fill(label, 28) for label in labels]
    for i, metric in enumerate(columns):
        ax = fig.add_subplot(1, len(columns), i + 1)
        ax.barh(range(len(labels)), [float(m.get(metric, float("nan"))) for m in metrics])
        ax.set_yticks(range(len(labels)), short if i == 0 else [""] * len(labels), fontsize=7)
        ax.set_title(metric, fontsize=8)
    return save_figure(fig, path)


def plot_seed_statistics(
    stats: Sequence[tuple[str, str, Any]],
    jobs: Sequence[tuple[str, Mapping[str, float]]],
    path: Path,
) -> Path:
    """Per metric, each group's seeds as dots, its mean with the 95 % interval as an error
    bar and its median as a tick.

    Args:
        stats: (group label, metric, :class:`htamp.stats.seeds.SeedSummary`) items.
        jobs: (group label, metrics) of every finished job, for the dots.
        path: the PNG to write.
    """
    metrics = list(dict.fromkeys(metric for _, metric, _ in stats))
    groups = list(dict.fromkeys(group for group, _, _ in stats))
    short = [textwrap.fill(g, 28) for g in groups]
    cols = min(4, len(metrics))
    rows = -(-len(metrics) // cols)
    fig = new_figure((2.2 + 2.8 * cols, rows * (0.9 + 0.45 * max(2, len(groups)))), dpi=110)
    for i, metric in enumerate(metrics):
        ax = fig.add_subplot(rows, cols, i + 1)
        for group, _, m in (s for s in stats if s[1] == metric):
            y = groups.index(group)
            dots = [v[metric] for g, v in jobs if g == group and metric in v]
            ax.plot(dots, [y] * len(dots), "o", color="0.6", markersize=3)
            if not (math.isnan(m.ci95_low) or math.isnan(m.ci95_high)):
                ax.errorbar(
                    [m.mean],
                    [y],
                    xerr=[[m.mean - m.ci95_low], [m.ci95_high - m.mean]],
                    fmt="s",
                    color="C0",
                    capsize=4,
                    markersize=5,
                )
            else:
                ax.plot([m.mean], [y], "s", color="C0", markersize=5)
            ax.plot([m.median], [y], "|", color="C3", markersize=12)
        ax.set_yticks(
            range(len(groups)), short if i % cols == 0 else [""] * len(groups), fontsize=7
        )
        ax.set_ylim(-0.6, len(groups) - 0.4)
        ax.set_title(metric, fontsize=8)
        ax.tick_params(axis="x", labelsize=7)
    fig.suptitle(
        "over seeds: seeds (dots), mean and 95 % CI (square, bar), median (red tick)", fontsize=8
    )
    return save_figure(fig, path)
