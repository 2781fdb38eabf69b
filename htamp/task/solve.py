"""The task-planning stage: exact optimum, DQN training, comparison, artifacts.

A model small enough to enumerate (``task.model``, :func:`htamp.plan.size.enumerates`)
is solved by value iteration, and the greedy DQN and the heuristic planner are
evaluated exactly against V*; a larger one is sampled (:mod:`htamp.envs.task_sampled`):
the DQN trains on the sampled simulator and both policies are compared by simulation.
Both ways, both policies are also simulated over ``task.eval_episodes`` episodes
(success rate, return and steps with 95 % intervals).

:func:`run_task_planning` is what the CLI's ``task`` stage calls. It logs nothing
itself: metrics go to ``on_metrics(metrics, step)`` and come back in the result, files
are written into ``out_dir``; the caller records both.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch

from htamp import atomic
from htamp.config.scenario import Scenario
from htamp.config.task import TaskConfig, TransitionProbabilities, UncertaintyConfig
from htamp.contracts import MetricsCallback
from htamp.envs.task_env import SteppedTaskEnv, TaskObservation, TaskVecEnv, simulate
from htamp.envs.task_sampled import SampledTaskVecEnv
from htamp.learn.dqn import QNetwork, greedy_actions, train_dqn
from htamp.plan.evaluation import FlagPolicy, evaluate_flag_policy, expected_steps
from htamp.plan.heuristic import heuristic_policy
from htamp.plan.mmdp import TaskMMDP
from htamp.plan.size import dqn_for_model, enumerates
from htamp.plan.transition_table import TransitionTable, build_table
from htamp.plan.value_iteration import value_iteration
from htamp.task.artifacts import SUMMARY_FILE, finite, plain, plot, write_rollouts, write_weights
from htamp.task.rollout import heuristic_act, planner_rollouts

#: The DQN settings :func:`dqn_for_model` derives, recorded in the summary.
_SCALED = (
    "head",
    "hidden_sizes",
    "total_env_steps",
    "epsilon_decay_steps",
    "buffer_size",
    "guided_exploration",
    "num_envs",
    "gradient_steps",
    "checks",
)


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
    """Solve the scenario's task MMDP (exactly when it is enumerated), train the DQN, and
    compare it with the optimum and the heuristic planner.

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
        docs/architecture.md section 8's ``task/vi/*``, ``task/dqn/*`` (``task/vi/*``,
        ``greedy_return`` and ``optimality_gap`` only when enumerated), ``task/heuristic/*``
        and ``uncertainty/*``.

    Raises:
        TypeError: a config is not the dataclass (e.g. a ``DictConfig``).
        ValueError: ``task.dqn.gamma`` differs from ``task.gamma``, or a probability is invalid.
        MeasuredUncertaintyUnavailable: ``measured`` asked for without estimates.
    """
    _check_configs(task_cfg, uncertainty_cfg)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    emit: Callable[[dict[str, float], int], None] = on_metrics or (lambda m, s: None)
    probs = uncertainty_cfg.effective(measured)
    mmdp = TaskMMDP(scenario, probs, task_cfg.rewards)
    metrics: dict[str, float] = {
        "uncertainty/p_pick": probs.p_pick,
        "uncertainty/p_collision": probs.p_collision,
    }
    info: dict[str, Any] = {"joint_actions": mmdp.n_joint_actions, "model": "sampled"}
    table, optimal = None, None
    if enumerates(task_cfg, scenario):
        table, optimal = _solve_exactly(mmdp, task_cfg, progress, metrics, info)
    emit(dict(metrics), 0)
    model = _Model(mmdp, task_cfg, table)
    result = _train(model, seed, on_metrics, progress, info)
    q = result.q_network.cpu().eval()
    final = _evaluate(model, q, seed, metrics, info)
    metrics.update(final)
    steps = result.episode_steps
    emit(final, int(steps[-1]) if len(steps) else info["dqn"]["total_env_steps"])
    info.update(
        dqn_wall_s=result.wall_s,
        dqn_gradient_steps=result.gradient_steps,
        probabilities=asdict(probs),
    )
    rollouts = planner_rollouts(lambda: model.env(1, seed), q, table, optimal)
    artifacts = {
        "plot": plot(out_dir, model.mmdp, result, metrics),
        "rollout": write_rollouts(out_dir, model.mmdp, model.task_cfg, rollouts, metrics, seed),
        "weights": write_weights(out_dir, model.mmdp, model.task_cfg, q, uncertainty_cfg, seed),
        "summary": out_dir / SUMMARY_FILE,
    }
    atomic.write_json(artifacts["summary"], finite({"metrics": metrics, "info": info}))
    return {"metrics": metrics, "artifacts": artifacts, "info": info}


@dataclass(frozen=True)
class _Model:
    """The task model the environments are made of: the enumerated table when there is one,
    else the MMDP sampled."""

    mmdp: TaskMMDP
    task_cfg: TaskConfig
    table: TransitionTable | None

    def env(self, episodes: int, env_seed: int, device: str = "cpu") -> SteppedTaskEnv:
        """``episodes`` parallel episodes of the task, seeded by ``env_seed``."""
        cfg = self.task_cfg
        if self.table is not None:
            return TaskVecEnv(
                self.table, episodes, cfg.horizon, env_seed, cfg.observe_flags, device
            )
        return SampledTaskVecEnv(
            self.mmdp, episodes, cfg.horizon, env_seed, cfg.observe_flags, device
        )


def _train(
    model: _Model, seed: int, on_metrics: MetricsCallback | None, progress: bool, info: dict
) -> Any:
    """The DQN trained on ``model`` (its settings scaled to the model when asked, and
    recorded in ``info["dqn"]``), checked on held-out episodes."""
    task_cfg, mmdp = model.task_cfg, model.mmdp
    dqn_cfg = task_cfg.dqn
    if dqn_cfg.scale_to_model:
        dqn_cfg = dqn_for_model(dqn_cfg, mmdp.n_joint_actions, len(mmdp.scenario.objects))
    info["dqn"] = {k: plain(getattr(dqn_cfg, k)) for k in _SCALED}
    env = model.env(dqn_cfg.num_envs, seed, dqn_cfg.device)
    held_out = model.env(max(1, task_cfg.eval_episodes // 4), seed + 2)

    def check(net: QNetwork) -> float:
        device = next(net.parameters()).device
        act = lambda obs: greedy_actions(net, obs.to(device))  # noqa: E731
        return simulate(held_out, act, task_cfg.gamma).mean_return

    return train_dqn(
        env,
        dqn_cfg,
        seed,
        on_metrics,
        progress,
        guide=lambda: heuristic_act(env, None),
        check=check,
        action_factors=[mmdp.n_robot_actions] * mmdp.n_robots,
    )


def _evaluate(
    model: _Model, q: QNetwork, seed: int, metrics: dict[str, float], info: dict
) -> dict[str, float]:
    """The greedy DQN and the heuristic simulated over ``task.eval_episodes`` episodes, and
    on an enumerated model evaluated exactly against V* (``metrics`` holds it)."""
    task_cfg = model.task_cfg
    greedy = model.env(task_cfg.eval_episodes, seed + 1)
    sims = {
        "dqn": simulate(greedy, lambda obs: greedy_actions(q, obs), task_cfg.gamma),
        "heuristic": simulate(
            *_heuristic_on(model.env(task_cfg.eval_episodes, seed + 1)), task_cfg.gamma
        ),
    }
    final = _simulated_metrics(sims, info)
    if model.table is not None:
        v_star = metrics["task/vi/optimal_return"]
        final.update(_exact_metrics(model.table, q, task_cfg, v_star, info))
    return final


def _check_configs(task_cfg: TaskConfig, uncertainty_cfg: UncertaintyConfig) -> None:
    """Both configs are the dataclasses, and the DQN discounts as the comparison does."""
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


def _solve_exactly(
    mmdp: TaskMMDP, task_cfg: TaskConfig, progress: bool, metrics: dict, info: dict
) -> tuple[TransitionTable, np.ndarray]:
    """The enumerated model and its optimal policy by value iteration; V* and the
    optimum's expected steps go into ``metrics``, the solve's sizes and times into ``info``."""
    t0 = time.perf_counter()
    table = build_table(mmdp, task_cfg.max_states, progress)
    info["build_s"] = time.perf_counter() - t0
    vi = value_iteration(table, task_cfg.gamma, task_cfg.vi_tolerance, task_cfg.vi_max_iterations)
    optimal_steps = float(expected_steps(table, vi.policy)[table.initial])
    metrics["task/vi/optimal_return"] = vi.start_value(table)
    if np.isfinite(optimal_steps):  # infinite when the optimum may never finish (p_pick = 0):
        metrics["task/vi/expected_steps"] = optimal_steps  # not logged (MLflow: 1.8e308)
    info.update(
        model="exact",
        states=table.n_states,
        optimal_expected_steps=optimal_steps,
        outcomes=len(table.prob),
        vi_s=vi.seconds,
        vi_iterations=vi.iterations,
    )
    return table, vi.policy


def _simulated_metrics(sims: dict[str, Any], info: dict) -> dict[str, float]:
    """``task/<planner>/success_rate``, ``sim_return`` (with its interval) and
    ``sim_steps`` of each simulated planner, and the DQN's return over the heuristic's."""
    final: dict[str, float] = {}
    for name, sim in sims.items():
        final[f"task/{name}/success_rate"] = sim.success_rate
        final[f"task/{name}/sim_return"] = sim.mean_return
        final[f"task/{name}/sim_return_ci95_low"] = sim.return_ci95[0]
        final[f"task/{name}/sim_return_ci95_high"] = sim.return_ci95[1]
        final[f"task/{name}/sim_steps"] = sim.mean_steps
        info[f"{name}_success_ci95"] = list(sim.success_ci95)
        info[f"{name}_steps_ci95"] = list(sim.steps_ci95)
    final["task/dqn/return_over_heuristic"] = (
        sims["dqn"].mean_return - sims["heuristic"].mean_return
    )
    return final


def _exact_metrics(
    table: TransitionTable, q: QNetwork, task_cfg: TaskConfig, v_star: float, info: dict
) -> dict[str, float]:
    """The greedy DQN's and the heuristic's exact returns on the enumerated model and
    their gaps to ``v_star``."""
    final: dict[str, float] = {}
    policy = network_policy(q, TaskObservation(table, task_cfg.observe_flags))
    for name, act in (("dqn", policy), ("heuristic", heuristic_policy(table))):
        exact = evaluate_flag_policy(table, act, task_cfg.gamma)
        prefix = "task/dqn/greedy" if name == "dqn" else "task/heuristic/exact"
        final[f"{prefix}_return"] = exact.value
        gap = "task/dqn/optimality_gap" if name == "dqn" else "task/heuristic/optimality_gap"
        final[gap] = optimality_gap(v_star, exact.value)
        info[f"{name}_expected_steps"] = exact.expected_steps
        info[f"{name}_success_probability"] = exact.success_probability
    return final


def _heuristic_on(
    env: SteppedTaskEnv,
) -> tuple[SteppedTaskEnv, Callable[[torch.Tensor], torch.Tensor]]:
    """``env`` and the heuristic acting in it, as :func:`simulate` takes them."""
    return env, lambda obs: heuristic_act(env, obs)
