"""What the task-planning stage writes into its run directory: the learning curve, one
sampled rollout per planner, the Q-network's weights and a JSON summary
(:func:`htamp.task.solve.run_task_planning` calls these)."""

from __future__ import annotations

from dataclasses import asdict
from enum import Enum
from pathlib import Path
from typing import Any

import numpy as np

from htamp import atomic
from htamp.config.task import TaskConfig, UncertaintyConfig
from htamp.learn.dqn import QNetwork
from htamp.plan.mmdp import TaskMMDP
from htamp.task.rollout import RolloutStep, rollout_markdown
from htamp.viz.task_plots import plot_learning_curve

#: Files written into ``out_dir``.
PLOT_FILE, ROLLOUT_FILE, WEIGHTS_FILE, SUMMARY_FILE = (
    "task_learning_curve.png",
    "task_rollout.md",
    "task_dqn.pt",
    "task_summary.json",
)
#: The artifacts of :func:`run_task_planning`'s result, by name.
ARTIFACT_FILES = {
    "plot": PLOT_FILE,
    "rollout": ROLLOUT_FILE,
    "weights": WEIGHTS_FILE,
    "summary": SUMMARY_FILE,
}


def plain(value: Any) -> Any:
    """A config dataclass (or part of one) as plain Python: dicts, lists, str enums."""
    if hasattr(value, "__dataclass_fields__"):
        value = asdict(value)
    if isinstance(value, dict):
        return {k: plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [plain(v) for v in value]
    return value.value if isinstance(value, Enum) else value


def finite(value: Any) -> Any:
    """JSON-safe copy: numpy scalars to Python, inf and nan to None (strict JSON has neither)."""
    if isinstance(value, dict):
        return {k: finite(v) for k, v in value.items()}
    if isinstance(value, np.generic):
        value = value.item()
    return None if isinstance(value, float) and not np.isfinite(value) else value


def plot(out_dir: Path, mmdp: TaskMMDP, result: Any, metrics: dict[str, float]) -> Path:
    """The DQN's learning curve against the optimum and the heuristic (exact returns on an
    enumerated model, simulated ones on a sampled one)."""
    exact = "task/vi/optimal_return" in metrics
    lines = (
        (("V*", "task/vi/optimal_return"), ("greedy DQN", "task/dqn/greedy_return"))
        + (("heuristic", "task/heuristic/exact_return"),)
        if exact
        else (
            ("greedy DQN, simulated", "task/dqn/sim_return"),
            ("heuristic, simulated", "task/heuristic/sim_return"),
        )
    )
    return plot_learning_curve(
        result.episode_steps,
        result.episode_returns,
        {label: metrics[key] for label, key in lines},
        out_dir / PLOT_FILE,
        f"Task DQN on {mmdp.scenario.name}",
    )


def write_rollouts(
    out_dir: Path,
    mmdp: TaskMMDP,
    task_cfg: TaskConfig,
    rollouts: dict[str, list[RolloutStep]],
    metrics: dict[str, float],
    seed: int,
) -> Path:
    """One sampled episode per planner as markdown, headed by what they are compared on."""
    if "task/vi/optimal_return" in metrics:
        against = (
            f"V* = {metrics['task/vi/optimal_return']:.3f}, greedy DQN = "
            f"{metrics['task/dqn/greedy_return']:.3f} (exact, discounted)"
        )
    else:
        against = (
            f"the model is sampled, not enumerated: greedy DQN {metrics['task/dqn/sim_return']:.3f}, "
            f"heuristic {metrics['task/heuristic/sim_return']:.3f} (mean discounted return over "
            f"{task_cfg.eval_episodes} simulated episodes)"
        )
    text = [
        f"# Task rollouts: {mmdp.scenario.name}",
        "",
        f"One sampled episode per policy (seed {seed}); {against}.",
        "",
        *(
            rollout_markdown(mmdp, steps, title, task_cfg.gamma)
            for title, steps in rollouts.items()
        ),
    ]
    path = out_dir / ROLLOUT_FILE
    atomic.write_text(path, "\n".join(text))
    return path


def write_weights(
    out_dir: Path,
    mmdp: TaskMMDP,
    task_cfg: TaskConfig,
    q: QNetwork,
    uncertainty_cfg: UncertaintyConfig,
    seed: int,
) -> Path:
    """The Q-network with what it was trained on: its shape, the joint actions' names, the
    task and uncertainty settings and the seed."""
    path = out_dir / WEIGHTS_FILE
    atomic.torch_save(
        {
            "state_dict": q.state_dict(),
            "obs_dim": q.net[0].in_features,
            "hidden_sizes": q.hidden_sizes,
            "factors": q.factors,
            "num_actions": mmdp.n_joint_actions,
            "joint_actions": [mmdp.joint_name(a) for a in range(mmdp.n_joint_actions)],
            "task": plain(task_cfg),
            "uncertainty": plain(uncertainty_cfg),
            "seed": seed,
        },
        path,
    )
    return path
