"""The ``motion`` pipeline stage: train (or load) the motion policy, evaluate it, record it.

Writes into the stage directory (hence the stage run's MLflow artifacts): ``policy.pt``
(the final policy, carrying every curriculum stage's weights; what ``motion.pretrained``
loads), ``checkpoints/<stage>.pt`` (learner state: weights and optimisers),
``motion_metrics.json`` and the figures 4-6 of the paper. Metrics use docs/architecture.md
section 8's names; tags ``motion.<stage>.promoted_by`` say whether each curriculum stage
ended at its threshold or at its budget. ``ctx.results.motion`` hands later stages the
policy.

:func:`motion_policy` is where every stage gets the policy it flies: this invocation's
motion stage, else ``motion.pretrained``, loaded once.
"""

from __future__ import annotations

import dataclasses
import json
from typing import TYPE_CHECKING, Any

from omegaconf import OmegaConf

from htamp import atomic
from htamp.config.motion import MotionAlgo
from htamp.config.store import typed_group
from htamp.learn.callback import CurriculumCallback
from htamp.pipeline.context import StageContext, UserError
from htamp.pipeline.results import MotionOutput
from htamp.tracking.provenance import peak_rss_mb

if TYPE_CHECKING:
    from htamp.learn.policy import MotionPolicy
    from htamp.motion.curriculum import CurriculumOutcome
    from htamp.motion.evaluate import ControllerSpec

METRICS_FILE = "motion_metrics.json"
"""Summary written next to the policy."""
CHECKPOINT_FILE = "motion.pt"
"""The curriculum's resume file in the stage's state directory."""


def _summary(outcomes: list[CurriculumOutcome]) -> list[dict[str, Any]]:
    return [
        {
            "name": o.name,
            "env": o.env,
            "metric": o.metric,
            "threshold": o.threshold,
            "promoted_by": o.promoted_by,
            "score": o.score,
            "passed": o.passed,
            "best_score": o.best_score,
            "episodes": len(o.train.episode_returns),
            "env_steps": o.train.env_steps,
            "updates": o.train.updates,
            "dropped_updates": o.train.dropped_updates,
            "wall_s": o.train.wall_s,
            "checks": o.checks,
        }
        for o in outcomes
    ]


class _Recording(CurriculumCallback):
    """Training's metrics and promotion scores into the run's recorder (MLflow)."""

    def __init__(self, recorder: Any) -> None:
        self.recorder = recorder

    def on_metrics(self, metrics: dict[str, float], step: int) -> None:
        self.recorder.log_metrics(metrics, step)

    def on_check(self, stage: str, episodes: int, score: float) -> None:
        self.recorder.log_metrics({f"{stage}/train/promotion_score": score}, episodes)


def _checkpoints(ctx: StageContext, motion, curriculum) -> tuple[Any, dict | None]:
    """The checkpointer of this stage's resume file, and the state to resume from (if any)."""
    from htamp.motion.checkpoint import FileCheckpointer, load_checkpoint
    from htamp.motion.curriculum import check_resumable

    if ctx.state_dir is None:
        return None, None
    path = ctx.state_dir / CHECKPOINT_FILE
    try:
        resume = load_checkpoint(path) if ctx.resuming else None
        if resume is not None:
            names = [s.name for s in curriculum.resolved_stages()]
            check_resumable(resume, names, MotionAlgo(motion.algo).value)
    except ValueError as err:
        where = "" if str(path) in str(err) else f"{path}: "
        raise UserError(
            f"resume: {where}{err}; delete it to train this stage from the start"
        ) from err
    return FileCheckpointer(path, motion.checkpoint_every_s), resume


def _train(
    ctx: StageContext, motion, curriculum, env, robot, sim
) -> tuple[MotionPolicy, dict[str, Any]]:
    from htamp.motion import report as rep
    from htamp.motion.train import train_curriculum

    rec = ctx.recorder
    motion = dataclasses.replace(motion, progress=motion.progress and ctx.progress)
    checkpointer, resume = _checkpoints(ctx, motion, curriculum)
    outcomes = train_curriculum(
        motion,
        curriculum,
        env,
        robot,
        sim,
        seed=ctx.seed,
        callback=_Recording(rec),
        checkpoint_dir=ctx.out_dir / "checkpoints",
        checkpointer=checkpointer,
        resume=resume,
    )
    wall = env_steps = 0.0
    for k, o in enumerate(outcomes):
        wall, env_steps = wall + o.train.wall_s, env_steps + o.train.env_steps
        stage_wall = rep.STAGE_WALL.format(stage=o.name)
        rec.log_metrics(
            {rep.TRAIN_WALL: wall, rep.TRAIN_STEPS: env_steps, stage_wall: o.train.wall_s}, k
        )
    rec.set_tags({f"motion.{o.name}.promoted_by": o.promoted_by for o in outcomes})
    policy = outcomes[-1].policy.with_stages({o.name: o.policy for o in outcomes})
    info = {
        "source": "trained",
        "stages": _summary(outcomes),
        "wall_s": wall,
        "env_steps": env_steps,
        "curves": {
            o.name: {
                "episodes": len(o.train.episode_returns),
                "returns": rep.downsample(o.train.episode_returns),
            }
            for o in outcomes
        },
    }
    return policy, info


def load_pretrained(ctx: StageContext) -> tuple[MotionPolicy, str]:
    """``motion.pretrained`` loaded (once per invocation, kept in ``ctx.results``), and
    where it came from.

    Raises:
        UserError: it cannot be loaded (the message names ``motion.pretrained``).
    """
    from htamp.motion.pretrained import resolve_pretrained

    spec = str(ctx.cfg.motion.pretrained)
    if ctx.results.pretrained is None:
        try:
            policy, source = resolve_pretrained(spec, ctx.cfg.tracking.get("uri"))
        except (ValueError, LookupError, OSError) as err:
            raise UserError(f"motion.pretrained: {err}") from err
        ctx.results.pretrained = policy
        ctx.results.pretrained_source = source
    return ctx.results.pretrained, ctx.results.pretrained_source


def motion_policy(ctx: StageContext) -> MotionPolicy | None:
    """The policy to fly: this invocation's motion stage's, else ``motion.pretrained``,
    else None."""
    if ctx.results.motion is not None:
        return ctx.results.motion.policy
    if ctx.cfg.motion.get("pretrained"):
        return load_pretrained(ctx)[0]
    return None


def evaluation_env(ctx: StageContext, motion) -> Any:
    """The motion MDP that training and the PyBullet evaluations fly: ``motion.env`` in the
    scenario's workspace."""
    termination = dataclasses.replace(
        motion.env.termination, workspace_size=list(ctx.scenario.workspace.size)
    )
    return dataclasses.replace(motion.env, termination=termination)


def run_motion(ctx: StageContext) -> None:
    """Train the curriculum (or load ``motion.pretrained``), evaluate in PyBullet, record."""
    # torch, PyBullet and matplotlib load only when the stage runs, not with the CLI.
    from htamp.motion import report as rep
    from htamp.motion.pretrained import POLICY_ARTIFACT

    motion = typed_group(ctx.cfg, "motion")
    curriculum = typed_group(ctx.cfg, "curriculum")
    robot, sim = typed_group(ctx.cfg, "robot"), typed_group(ctx.cfg, "sim")
    env = evaluation_env(ctx, motion)
    if motion.pretrained:
        policy, source = load_pretrained(ctx)
        info = {
            **policy.meta.get("train", {}),
            "source": source,
            "curves": policy.meta.get("curves", {}),
        }
        ctx.recorder.set_tags({"motion.source": source})
    else:
        from htamp.motion.training_env import randomisation_problem

        problem = randomisation_problem(motion.randomize, motion.backend.value)
        if problem:
            raise UserError(problem)
        policy, info = _train(ctx, motion, curriculum, env, robot, sim)
    hover_stage = next((s for s in ("hover", *policy.stages) if s in policy.stages), None)
    hover_only = policy.stage(hover_stage) if hover_stage is not None else None
    report = rep.evaluate_policy(policy, env, robot, sim, motion.eval, hover_only)
    metrics = report.metrics
    geometric = None
    if motion.eval.compare_geometric:
        geometric = rep.evaluate_baseline(_geometric(ctx, robot, sim), env, robot, sim, motion.eval)
        metrics.update(rep.prefixed(geometric))
    ctx.recorder.log_metrics(metrics, 0)
    # Apart from the evaluation's metrics: a reloaded policy's evaluation repeats them exactly.
    ctx.recorder.log_metrics({rep.PEAK_RSS: peak_rss_mb()}, 0)
    figures = rep.write_figures(
        report,
        info.get("curves", {}),
        env,
        ctx.out_dir,
        motion.eval.pair_speed,
        None if geometric is None else ("geometric", geometric.track),
    )
    train = {k: v for k, v in info.items() if k != "curves"}
    meta = {**policy.meta, "metrics": metrics, "scenario": ctx.scenario.name}
    if not motion.pretrained:  # a loaded policy keeps the provenance it came with
        meta.update(
            train=train,
            curves=info["curves"],
            config={
                group: OmegaConf.to_container(ctx.cfg[group], resolve=True, enum_to_str=True)
                for group in ("motion", "curriculum", "robot", "sim")
            },
        )
    policy.spec["meta"] = meta
    path = policy.save(ctx.out_dir / POLICY_ARTIFACT)
    atomic.write_json(ctx.out_dir / METRICS_FILE, {"metrics": metrics, "train": train})
    ctx.results.motion = MotionOutput(
        metrics, {"policy": path, **{f.stem: f for f in figures}}, {"train": train}, policy=policy
    )


def _geometric(ctx: StageContext, robot, sim) -> ControllerSpec:
    """The geometric tracking controller of ``mission.geometric``, for the evaluation."""
    from htamp.mission.geometric import GeometricController
    from htamp.motion.evaluate import ControllerSpec
    from htamp.sim.params import QuadParams

    gains = typed_group(ctx.cfg, "mission").geometric
    params = QuadParams.from_config(robot, sim)
    return ControllerSpec(lambda n: GeometricController(params, gains, n), "geometric")


def restore_motion(ctx: StageContext) -> None:
    """Put the result of a finished motion stage, read back from ``ctx.out_dir``, into
    ``ctx.results.motion`` (a resume does this for a stage that finished before)."""
    from htamp.learn.policy import load_policy
    from htamp.motion.pretrained import POLICY_ARTIFACT

    path = ctx.out_dir / POLICY_ARTIFACT
    try:
        policy = load_policy(path)
        summary = json.loads((ctx.out_dir / METRICS_FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError) as err:
        raise UserError(f"resume: the finished motion stage's files are unreadable: {err}") from err
    ctx.results.motion = MotionOutput(
        summary["metrics"], {"policy": path}, {"train": summary["train"]}, policy=policy
    )
