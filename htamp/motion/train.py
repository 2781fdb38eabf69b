"""Training a motion policy through the curriculum: learner, environments, promotion checks.

The learner (DDPG/TD3: :class:`~htamp.learn.off_policy.OffPolicyLearner`; PPO and SAC:
:class:`~htamp.learn.rsl_runner.RunnerLearner`) is built once and trained stage after stage, so
each stage starts from its predecessor's weights. Promotion checks run the evaluation
of docs/architecture.md section 4 on the torch backend (same equations as PyBullet, ~10x
faster); the reported evaluation afterwards runs in PyBullet.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import torch

from htamp import atomic
from htamp.config.curriculum import (
    LEARNER_SETTINGS,
    CurriculumConfig,
    CurriculumStage,
    PromotionMetric,
)
from htamp.config.motion import MotionAlgo, MotionConfig, RandomizationConfig
from htamp.config.motion_env import MotionEnvConfig
from htamp.config.robot import RobotConfig
from htamp.config.sim import SimConfig
from htamp.learn.actor_critic import ActorCritic
from htamp.learn.callback import CurriculumCallback
from htamp.learn.off_policy import OffPolicyLearner
from htamp.learn.policy import MotionPolicy
from htamp.motion.curriculum import (
    Checkpointer,
    CurriculumOutcome,
    Learner,
    run_curriculum,
    stage_metric,
)
from htamp.motion.evaluate import circle_phases, evaluate_hovers, evaluate_track
from htamp.motion.training_env import make_training_env, stage_env_config


def build_learner(motion: MotionConfig, seed: int = 0) -> Learner:
    """The learner ``motion.algo`` names, with the sizes ``motion`` configures."""
    torch.manual_seed(seed)
    algo = MotionAlgo(motion.algo)
    if algo is MotionAlgo.apg:
        from htamp.learn.apg import APGLearner

        apg: Any = APGLearner  # train() names its keywords, as the rsl-rl learners' do
        return apg(
            motion.apg,
            motion.env.observation.dim,
            motion.actor_hidden,
            motion.critic_hidden,
            motion.input_scale(),
            motion.obs_clip,
            motion.off_policy.final_layer_init,
            motion.device,
        )
    if not algo.actor_critic:
        from htamp.learn.rsl_runner import PPOLearner, SACLearner

        make: Any
        cfg: Any
        make, cfg = (PPOLearner, motion.ppo) if algo is MotionAlgo.ppo else (SACLearner, motion.sac)
        return make(
            cfg,
            motion.actor_hidden,
            motion.critic_hidden,
            motion.input_scale(),
            motion.obs_clip,
        )
    agent = ActorCritic(
        motion.env.observation.dim,
        4,
        motion.actor_hidden,
        motion.critic_hidden,
        motion.off_policy,
        motion.algo,
        motion.input_scale(),
        motion.obs_clip,
        motion.device,
    )
    return OffPolicyLearner(agent)


def hover_score(
    policy: MotionPolicy,
    env: MotionEnvConfig,
    robot: RobotConfig,
    sim: SimConfig,
    motion: MotionConfig,
    seed: int,
) -> float:
    """Quick (torch) hover success; the lower of without and with the payload when
    ``motion.eval.promote_with_payload``."""
    return min(r.success_rate for r in _quick_hovers(policy, env, robot, sim, motion, seed))


def hover_error_score(
    policy: MotionPolicy,
    env: MotionEnvConfig,
    robot: RobotConfig,
    sim: SimConfig,
    motion: MotionConfig,
    seed: int,
) -> float:
    """Quick (torch) hover final error (m), the larger of without and with the payload
    when ``motion.eval.promote_with_payload``; +inf below the hover floor's success rate."""
    results = _quick_hovers(policy, env, robot, sim, motion, seed)
    if min(r.success_rate for r in results) < motion.eval.track_hover_floor:
        return math.inf
    return max(r.final_error_m for r in results)


def _quick_hovers(policy, env, robot, sim, motion: MotionConfig, seed: int) -> list:
    cfg = motion.eval
    payloads = [0.0, cfg.payload_kg] if cfg.promote_with_payload else [0.0]
    return evaluate_hovers(
        policy,
        env,
        robot,
        sim,
        cfg,
        payloads,
        episodes=cfg.promotion_episodes,
        backend="torch",
        seed=seed,
        randomize=_check_draws(motion.randomize),
    )


def _check_draws(randomize: RandomizationConfig) -> RandomizationConfig | None:
    """What the promotion checks draw: training's airframes with ``in_checks`` (each
    check payload at the body centre, as the PyBullet evaluation holds it), else nothing."""
    if not randomize.in_checks:
        return None
    return dataclasses.replace(randomize, payload_offset_m=[0.0, 0.0])


def promotion_score(
    stage: CurriculumStage,
    policy: MotionPolicy,
    env: MotionEnvConfig,
    robot: RobotConfig,
    sim: SimConfig,
    motion: MotionConfig,
    seed: int,
) -> float:
    """The quick (torch-backend) score of ``policy`` on ``stage``'s metric (hover: other
    random starts than the reported evaluation's; track: other start angles)."""
    stage_env = stage_env_config(env, stage.env)
    metric = stage_metric(stage)
    if metric is PromotionMetric.success_rate:
        return hover_score(policy, stage_env, robot, sim, motion, seed)
    if metric is PromotionMetric.hover_error_m:
        hover = stage_env_config(env, "htamp/QuadHover-v0")
        return hover_error_score(policy, hover, robot, sim, motion, seed)
    if stage.speeds:  # a stage of a speed curriculum is judged at its top speed
        track = dataclasses.replace(stage_env.track, speed=float(max(stage.speeds)))
        stage_env = dataclasses.replace(stage_env, track=track)
    floor = motion.eval.track_hover_floor
    if (
        floor > 0
        and hover_score(
            policy, stage_env_config(env, "htamp/QuadHover-v0"), robot, sim, motion, seed
        )
        < floor
    ):
        return math.inf
    # Three starts between each two of the reported evaluation's, so that the policy a stage
    # hands on is not picked on the very flights it is then reported on, and a policy that
    # crashes from a narrow range of start angles is seen.
    phases = [
        a for offset in (0.25, 0.5, 0.75) for a in circle_phases(motion.eval.track_phases, offset)
    ]
    return evaluate_track(
        policy, stage_env, robot, sim, motion.eval, phases=phases, backend="torch"
    ).mean_rmse_m


def train_curriculum(
    motion: MotionConfig,
    curriculum: CurriculumConfig,
    env: MotionEnvConfig,
    robot: RobotConfig,
    sim: SimConfig,
    *,
    seed: int = 0,
    callback: CurriculumCallback | None = None,
    checkpoint_dir: Path | None = None,
    checkpointer: Checkpointer | None = None,
    resume: dict | None = None,
) -> list[CurriculumOutcome]:
    """Train a policy through ``curriculum.stages``, from scratch or from ``resume``.

    Args:
        motion: algorithm, networks, batch of robots, evaluation settings.
        curriculum: the stages.
        env: the motion MDP (workspace already the scenario's).
        robot, sim: the quadrotor and the time steps.
        seed: seeds the networks, the environments and the checks.
        callback: told every episode's return, a learner's own scalars (rsl-rl's), each
            promotion check and each stage's outcome (see :func:`run_curriculum`).
        checkpoint_dir: where each stage's learner state is saved (``<stage>.pt``).
        checkpointer: saves the curriculum's state for a resume (see :func:`run_curriculum`).
        resume: a state the checkpointer saved, to continue from.
    """
    stages = _checked_stages(motion, curriculum)
    learner = build_learner(motion, seed)
    make_env = _stage_envs(stages, motion, env, robot, sim, seed)

    def score(stage: CurriculumStage, policy: MotionPolicy) -> float:
        return promotion_score(stage, policy, env, robot, sim, motion, seed + 1000)

    return run_curriculum(
        stages,
        learner,
        make_env,
        score,
        callback=_SavingStages(callback or CurriculumCallback(), learner, checkpoint_dir),
        progress=motion.progress,
        seed=seed,
        checkpointer=checkpointer,
        resume=resume,
    )


def _checked_stages(motion: MotionConfig, curriculum: CurriculumConfig) -> list[CurriculumStage]:
    """The curriculum's stages resolved, refused when there are none or when a stage sets a
    learner setting the algorithm does not take."""
    if not curriculum.stages:
        raise ValueError(
            "curriculum.stages is empty: nothing to train (pick curriculum=hover_track)"
        )
    stages = curriculum.resolved_stages()
    algo = MotionAlgo(motion.algo).value
    for stage in stages:
        for key in stage.learner_settings():
            if algo not in LEARNER_SETTINGS[key]:
                takers = "/".join(a.upper() for a in LEARNER_SETTINGS[key])
                raise ValueError(
                    f"curriculum stage {stage.name}: {key} is a {takers} setting, not {algo}'s"
                )
    return stages


def _stage_envs(
    stages: list[CurriculumStage],
    motion: MotionConfig,
    env: MotionEnvConfig,
    robot: RobotConfig,
    sim: SimConfig,
    seed: int,
) -> Callable[[CurriculumStage], Any]:
    """Each stage's training environment: its task, shaping and speeds, rehearsing its own
    ``rehearse_env`` or the stage before it."""

    def make_env(stage: CurriculumStage):
        k = stages.index(stage)
        rehearse = stage.rehearse_env or (stages[k - 1].env if k > 0 else None)
        previous = stage_env_config(env, rehearse) if rehearse is not None else None
        return make_training_env(
            motion,
            stage_env_config(env, stage.env),
            robot,
            sim,
            seed,
            shaping=stage.shaping,
            rehearse=previous,
            rehearsal=stage.rehearsal,
            speeds=stage.speeds,
        )

    return make_env


class _SavingStages(CurriculumCallback):
    """The caller's callback, with each stage's learner state saved as the stage ends."""

    def __init__(self, outer: CurriculumCallback, learner: Learner, where: Path | None) -> None:
        self.outer, self.learner, self.where = outer, learner, where

    def on_metrics(self, metrics: dict[str, float], step: int) -> None:
        self.outer.on_metrics(metrics, step)

    def on_check(self, stage: str, episodes: int, score: float) -> None:
        self.outer.on_check(stage, episodes, score)

    def on_stage_end(self, outcome: CurriculumOutcome) -> None:
        if self.where is not None:
            self.where.mkdir(parents=True, exist_ok=True)
            learner = self.learner
            state = {"stage": outcome.name, "algo": learner.algo, "learner": learner.state_dict()}
            atomic.torch_save(state, self.where / f"{outcome.name}.pt")
        self.outer.on_stage_end(outcome)
