"""The task-planning stage: exact optimum, DQN training, exact comparison, artifacts.

:func:`run_task_planning` is what the CLI's ``task`` stage calls. It logs nothing
itself: metrics go to ``on_metrics(metrics, step)`` and come back in the result, files
are written into ``out_dir``; the caller records both.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import asdict
from enum import Enum
from pathlib import Path
from typing import Any

import numpy as np
import torch

from htamp import atomic
from htamp.config.scenario import Scenario
from htamp.config.task import TaskConfig, TransitionProbabilities, UncertaintyConfig
from htamp.envs.task_env import TaskObservation, TaskVecEnv, simulate
from htamp.learn.dqn import MetricsCallback, QNetwork, greedy_actions, train_dqn
from htamp.plan.evaluation import FlagPolicy, evaluate_flag_policy, expected_steps
from htamp.plan.mmdp import TaskMMDP
from htamp.plan.rollout import rollout, rollout_markdown
from htamp.plan.transition_table import TransitionTable, build_table
from htamp.plan.value_iteration import value_iteration
from htamp.viz.task_plots import plot_learning_curve

#: Files written into ``out_dir``.
PLOT_FILE, ROLLOUT_FILE, WEIGHTS_FILE, SUMMARY_FILE = (
    "task_learning_curve.png",
    "task_rollout.md",
    "task_dqn.pt",
    "task_summary.json",
)


def plain(value: Any) -> Any:
    """A config dataclass (or part of one) as plain Python: dicts, lists, str enums."""
    if hasattr(value, "__dataclass_fields__"):
        value = asdict(value)
    if isinstance(value, dict):
        return {k: plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [plain(v) for v in value]
    return value.value if isinstance(value, Enum) else value


def _finite(value: Any) -> Any:
    """JSON-safe copy: numpy scalars to Python, inf and nan to None (strict JSON has neither)."""
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, np.generic):
        value = value.item()
    return None if isinstance(value, float) and not np.isfinite(value) else value


def network_policy(q: QNetwork, encoder: TaskObservation) -> FlagPolicy:
    """The greedy policy of ``q`` as a function of (state index, packed flags)."""

    def act(state: np.ndarray, flags: np.ndarray) -> np.ndarray:
        return greedy_actions(q, torch.from_numpy(encoder(state, flags))).numpy()

    return act


def optimality_gap(optimal: float, achieved: float) -> float:
    """(V* - achieved) / |V*|; a start state that is already home has V* = 0, then the plain difference."""
    return (optimal - achieved) / (abs(optimal) or 1.0)


def run_task_planning(
    scenario: Scenario,
    task_cfg: TaskConfig,
    uncertainty_cfg: UncertaintyConfig,
    seed: int,
    out_dir: Path,
    on_metrics: MetricsCallback | None = None,
    progress: bool = False,
    measured: TransitionProbabilities | None = None,
) -> dict[str, Any]:
    """Solve the scenario's task MMDP exactly, train the DQN, and compare them.

    Args:
        scenario: the validated warehouse.
        task_cfg: MMDP, evaluation and DQN settings (a dataclass, e.g. ``OmegaConf.to_object(cfg.task)``).
        uncertainty_cfg: where the success probabilities come from.
        seed: seeds the DQN, the environments and the sampled rollout.
        out_dir: directory for the plot, the rollout, the weights and a JSON summary.
        on_metrics: receives ``(metrics, env_step)`` during training and the final metrics.
        progress: show a tqdm bar while training.
        measured: PyBullet estimates, needed when ``uncertainty_cfg.kind`` is ``measured``.

    Returns:
        ``{"metrics": {name: value}, "artifacts": {name: Path}, "info": {...}}``; metric names are
        DESIGN section 8's ``task/vi/*``, ``task/dqn/*`` and ``uncertainty/*``.

    Raises:
        TypeError: a config is not the dataclass (e.g. a ``DictConfig``).
        ValueError: ``task.dqn.gamma`` differs from ``task.gamma``, or a probability is invalid.
        MeasuredUncertaintyUnavailable: ``measured`` asked for without estimates.
    """
    for cfg, kind, group in (
        (task_cfg, TaskConfig, "task"),
        (uncertainty_cfg, UncertaintyConfig, "uncertainty"),
    ):
        if not isinstance(cfg, kind):
            raise TypeError(
                f"run_task_planning needs a {kind.__name__}, got {type(cfg).__name__}; "
                f"pass OmegaConf.to_object(cfg.{group})"
            )
    if task_cfg.dqn.gamma != task_cfg.gamma:
        raise ValueError(
            f"task.dqn.gamma ({task_cfg.dqn.gamma}) must equal task.gamma ({task_cfg.gamma}) so the "
            "DQN optimises the return it is compared on; set task.dqn.gamma=${task.gamma}"
        )
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    emit: Callable[[dict[str, float], int], None] = on_metrics or (lambda m, s: None)
    probs = uncertainty_cfg.effective(measured)
    t0 = time.perf_counter()
    table = build_table(TaskMMDP(scenario, probs, task_cfg.rewards), task_cfg.max_states, progress)
    build_s = time.perf_counter() - t0
    vi = value_iteration(table, task_cfg.gamma, task_cfg.vi_tolerance, task_cfg.vi_max_iterations)
    optimal_steps = float(
        expected_steps(table, vi.policy)[table.initial]
    )  # V* itself comes from VI
    metrics: dict[str, float] = {
        "uncertainty/p_pick": probs.p_pick,
        "uncertainty/p_collision": probs.p_collision,
        "task/vi/optimal_return": vi.start_value(table),
    }
    if np.isfinite(optimal_steps):  # infinite when the optimum may never finish (p_pick = 0):
        metrics["task/vi/expected_steps"] = optimal_steps  # not logged (MLflow would store 1.8e308)
    emit(dict(metrics), 0)

    dqn_cfg = task_cfg.dqn
    env = TaskVecEnv(
        table, dqn_cfg.num_envs, task_cfg.horizon, seed, task_cfg.observe_flags, dqn_cfg.device
    )
    result = train_dqn(env, dqn_cfg, seed, on_metrics, progress)
    q = result.q_network.cpu().eval()
    policy = network_policy(q, env.encoder)
    greedy = evaluate_flag_policy(table, policy, task_cfg.gamma)
    sim = simulate(
        table,
        lambda obs: greedy_actions(q, obs),
        task_cfg.eval_episodes,
        task_cfg.horizon,
        task_cfg.gamma,
        seed + 1,
        task_cfg.observe_flags,
    )
    final = {
        "task/dqn/greedy_return": greedy.value,
        "task/dqn/optimality_gap": optimality_gap(metrics["task/vi/optimal_return"], greedy.value),
        "task/dqn/success_rate": sim.success_rate,
    }
    metrics.update(final)
    emit(
        final,
        int(result.episode_steps[-1]) if len(result.episode_steps) else dqn_cfg.total_env_steps,
    )

    info = {
        "states": table.n_states,
        "optimal_expected_steps": optimal_steps,
        "joint_actions": table.n_actions,
        "outcomes": len(table.prob),
        "build_s": build_s,
        "vi_s": vi.seconds,
        "vi_iterations": vi.iterations,
        "dqn_wall_s": result.wall_s,
        "dqn_gradient_steps": result.gradient_steps,
        "greedy_expected_steps": greedy.expected_steps,
        "greedy_success_probability": greedy.success_probability,
        "sim_mean_steps": sim.mean_steps,
        "probabilities": asdict(probs),
    }
    artifacts = _write_artifacts(
        out_dir, table, vi.policy, policy, q, result, metrics, info, task_cfg, uncertainty_cfg, seed
    )
    return {"metrics": metrics, "artifacts": artifacts, "info": info}


def _write_artifacts(
    out_dir: Path,
    table: TransitionTable,
    optimal: np.ndarray,
    policy: FlagPolicy,
    q: QNetwork,
    result: Any,
    metrics: dict[str, float],
    info: dict[str, Any],
    task_cfg: TaskConfig,
    uncertainty_cfg: UncertaintyConfig,
    seed: int,
) -> dict[str, Path]:
    """Plot, rollout markdown, weights and summary; returns their paths by name."""
    mmdp = table.mmdp
    plot = plot_learning_curve(
        result.episode_steps,
        result.episode_returns,
        metrics["task/vi/optimal_return"],
        out_dir / PLOT_FILE,
        metrics["task/dqn/greedy_return"],
        f"Task DQN on {mmdp.scenario.name}",
    )
    gamma = task_cfg.gamma
    text = [
        f"# Task rollouts: {mmdp.scenario.name}",
        "",
        f"One sampled episode per policy (seed {seed}); V* = {metrics['task/vi/optimal_return']:.3f}, "
        f"greedy DQN = {metrics['task/dqn/greedy_return']:.3f} (exact, discounted).",
        "",
        rollout_markdown(
            mmdp, rollout(table, policy, task_cfg.horizon, seed), "Greedy DQN policy", gamma
        ),
        rollout_markdown(
            mmdp,
            rollout(table, lambda s, f: optimal[s], task_cfg.horizon, seed),
            "Optimal policy (value iteration)",
            gamma,
        ),
    ]
    rollout_path = out_dir / ROLLOUT_FILE
    atomic.write_text(rollout_path, "\n".join(text))
    weights = out_dir / WEIGHTS_FILE
    atomic.torch_save(
        {
            "state_dict": q.state_dict(),
            "obs_dim": q.net[0].in_features,
            "num_actions": table.n_actions,
            "joint_actions": [mmdp.joint_name(a) for a in range(table.n_actions)],
            "task": plain(task_cfg),
            "uncertainty": plain(uncertainty_cfg),
            "seed": seed,
        },
        weights,
    )
    summary = out_dir / SUMMARY_FILE
    atomic.write_json(summary, _finite({"metrics": metrics, "info": info}))
    return {"plot": plot, "rollout": rollout_path, "weights": weights, "summary": summary}
