"""The curriculum runner (paper section IV-B): stages in order, each from its predecessor's weights.

Each stage trains one learner (the same object for every stage, so the weights carry
over) on its own environment until a promotion check passes or its episode budget is
spent, whichever comes first, and records which. The checks are a caller-supplied score
(a quick evaluation); the comparison direction follows the stage's metric: a success
rate is promoted at or above the threshold, an RMSE at or below it. A stage hands on
the best policy its checks saw (DDPG's policy keeps moving after it is good: the one at
the end of a budget can be worse than one a few checks earlier), or, when every check
failed outright (an infinite score: crashes, or the hover floor lost), the policy its
predecessor handed on; the learner itself carries on from its current weights.

With a :class:`Checkpointer` the runner saves its whole state (finished stages, learner
weights and optimisers, the current stage's checks, and, for learners that resume within
a stage, the training loop's whole state: counters, generators, replay buffer, noise and
the environment's robots) whenever one is due and at every stage end; ``resume``
continues from such a state, on the trajectory the uninterrupted run would have taken.
"""

from __future__ import annotations

import dataclasses
import logging
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol

import torch

from htamp.config.curriculum import CurriculumStage, PromotionMetric
from htamp.learn.callback import CurriculumCallback, TrainingCallback
from htamp.learn.off_policy import TrainResult
from htamp.learn.policy import MotionPolicy, policy_from_data

#: Version of the curriculum state :func:`run_curriculum` checkpoints.
STATE_VERSION = 2

#: Stage environment -> the metric promoted on when the stage names none.
DEFAULT_METRICS = {
    "htamp/QuadHover-v0": PromotionMetric.success_rate,
    "htamp/QuadTrack-v0": PromotionMetric.rmse_m,
}


class Learner(Protocol):
    """What the runner trains: one agent carried through every stage."""

    algo: str
    """Algorithm name, for policy files."""

    def train(self, env: Any, **kwargs: Any) -> TrainResult:
        """Train on ``env`` (keywords as :func:`htamp.learn.off_policy.train_off_policy`)."""

    def policy(self, meta: dict | None = None) -> MotionPolicy:
        """A frozen copy of the current policy."""

    def state_dict(self) -> dict:
        """Weights and optimiser states."""

    def load_state_dict(self, state: dict) -> None:
        """Restore :meth:`state_dict`."""


class Checkpointer(Protocol):
    """Where and how often the curriculum's state is saved."""

    def due(self) -> bool:
        """Whether a checkpoint should be written now."""

    def save(self, state: dict) -> None:
        """Write ``state`` (whole or not at all)."""


def stage_metric(stage: CurriculumStage) -> PromotionMetric:
    """The metric a stage is promoted on (its own, or its environment's default)."""
    if stage.metric is not None:
        return PromotionMetric(stage.metric)
    if stage.env not in DEFAULT_METRICS:
        raise ValueError(
            f"curriculum stage {stage.name}: no default promotion metric for env "
            f"{stage.env!r}; set its metric"
        )
    return DEFAULT_METRICS[stage.env]


def better(metric: PromotionMetric, score: float, than: float | None) -> bool:
    """Whether ``score`` beats ``than`` (None: anything that is not NaN does)."""
    if score != score:
        return False
    if than is None or than != than:
        return True
    return score > than if metric is PromotionMetric.success_rate else score < than


def promoted(metric: PromotionMetric, score: float, threshold: float) -> bool:
    """Whether ``score`` passes ``threshold`` (success: >=, RMSE: <=; NaN never passes)."""
    if score != score:  # NaN
        return False
    return score >= threshold if metric is PromotionMetric.success_rate else score <= threshold


@dataclass
class CurriculumOutcome:
    """What one curriculum stage did."""

    name: str
    """Stage name."""
    env: str
    """Its environment id."""
    metric: str
    """Promotion metric."""
    threshold: float
    """Promotion threshold."""
    promoted_by: str
    """``threshold`` (a check passed) or ``budget`` (the episode budget ran out)."""
    score: float
    """Score of the last check (one is made at the end when the budget runs out)."""
    passed: bool
    """Whether that last score passes the threshold."""
    checks: list[tuple[int, float]]
    """(episodes so far, score) of every check."""
    train: TrainResult
    """Episodes, steps, updates, wall-clock of the stage's training."""
    policy: MotionPolicy
    """The best-scoring policy of the stage's checks (the one that passed, if one did);
    the predecessor's when every check scored inf."""
    best_score: float
    """The best check's score (inf when none held: the policy is then the predecessor's)."""


log = logging.getLogger(__name__)

Score = Callable[[CurriculumStage, MotionPolicy], float]
"""(stage, current policy) -> promotion score."""


def outcome_to_data(outcome: CurriculumOutcome) -> dict[str, Any]:
    """A stage outcome as plain data (for a checkpoint loaded with ``weights_only``)."""
    data = {f.name: getattr(outcome, f.name) for f in dataclasses.fields(outcome)}
    return {
        **data,
        "checks": [list(c) for c in outcome.checks],
        "train": dataclasses.asdict(outcome.train),
        "policy": outcome.policy.to_data(),
    }


def outcome_from_data(data: dict[str, Any]) -> CurriculumOutcome:
    """The inverse of :func:`outcome_to_data`."""
    return CurriculumOutcome(
        **{
            **data,
            "checks": [(int(e), float(v)) for e, v in data["checks"]],
            "train": TrainResult(**data["train"]),
            "policy": policy_from_data(data["policy"], f"checkpoint of stage {data['name']}"),
        }
    )


def check_resumable(state: dict, names: list[str], algo: str) -> None:
    """Raise ValueError unless ``state`` was saved by the curriculum of stages ``names``
    trained with ``algo``."""
    if state.get("version") != STATE_VERSION:
        raise ValueError(f"checkpoint version {state.get('version')}, expected {STATE_VERSION}")
    if state.get("stages") != names or state.get("algo") != algo:
        raise ValueError(
            f"the checkpoint is of curriculum {state.get('stages')} with {state.get('algo')}, "
            f"not of {names} with {algo}"
        )


class _StageHooks(TrainingCallback):
    """One stage's training hooks: its promotion checks (which keep the best policy), its
    checkpoints, and the caller's callback told of both."""

    def __init__(self, run: _Run, k: int, current: dict | None) -> None:
        self.run, self.k, self.stage = run, k, run.stages[k]
        self.metric = stage_metric(self.stage)
        self.checks: list[tuple[int, float]] = []
        self.best: dict[str, Any] = {"score": None, "policy": None}
        self.loop_state = None
        if current is not None:  # the stage a resumed checkpoint was saved in
            self.checks = [(int(e), float(v)) for e, v in current["checks"]]
            if current["best_policy"] is not None:
                where = f"checkpoint of {self.stage.name}"
                self.best.update(
                    score=current["best_score"],
                    policy=policy_from_data(current["best_policy"], where),
                )
            self.loop_state = current["loop"]

    def on_metrics(self, metrics: dict[str, float], step: int) -> None:
        self.run.callback.on_metrics(metrics, step)

    def should_stop(self, episodes: int) -> bool:
        stage = self.stage
        policy = self.run.learner.policy({"stage": stage.name, "episodes": episodes})
        value = float(self.run.score(stage, policy))
        self.checks.append((episodes, value))
        if self.best["policy"] is None or better(self.metric, value, self.best["score"]):
            self.best.update(score=value, policy=policy)
        self.run.callback.on_check(stage.name, episodes, value)
        return promoted(self.metric, value, stage.promotion_threshold)

    def on_checkpoint(self, state: Callable[[], dict]) -> None:
        checkpointer = self.run.checkpointer
        if checkpointer is not None and checkpointer.due():
            policy = self.best["policy"]
            stage_state = {
                "checks": [list(c) for c in self.checks],
                "best_score": self.best["score"],
                "best_policy": policy.to_data() if policy is not None else None,
                "loop": state(),
            }
            checkpointer.save(self.run.snapshot(self.k, stage_state))

    def outcome(self, result: TrainResult) -> CurriculumOutcome:
        """What the stage did, after training ``result``."""
        if result.stopped_by != "threshold":
            self.should_stop(len(result.episode_returns))  # the score the stage ends with
        final, stage = self.checks[-1][1], self.stage
        policy = self.best["policy"]
        if not math.isfinite(self.best["score"]) and self.run.outcomes:
            # Every check failed outright (inf: below the hover floor or crashed): hand on
            # what the stage started from, not a policy that lost what came before.
            policy = self.run.outcomes[-1].policy
            log.info(
                "motion: curriculum stage %s: no check held, handing on %s's policy",
                stage.name,
                self.run.outcomes[-1].name,
            )
        return CurriculumOutcome(
            stage.name,
            stage.env,
            self.metric.value,
            stage.promotion_threshold,
            result.stopped_by,
            final,
            promoted(self.metric, final, stage.promotion_threshold),
            self.checks,
            result,
            policy,
            self.best["score"],
        )


@dataclass
class _Run:
    """What every stage of one curriculum run shares."""

    stages: list[CurriculumStage]
    learner: Learner
    score: Score
    callback: CurriculumCallback
    checkpointer: Checkpointer | None
    outcomes: list[CurriculumOutcome]

    def snapshot(self, k: int, stage_state: dict | None) -> dict:
        """The curriculum's state with ``k`` stages done and the next at ``stage_state``."""
        return {
            "version": STATE_VERSION,
            "stages": [s.name for s in self.stages],
            "algo": self.learner.algo,
            "completed": [outcome_to_data(o) for o in self.outcomes],
            "learner": self.learner.state_dict(),
            "current": stage_state,
            "torch_rng": torch.get_rng_state(),
        }


def run_curriculum(
    stages: list[CurriculumStage],
    learner: Learner,
    make_env: Callable[[CurriculumStage], Any],
    score: Score,
    *,
    callback: CurriculumCallback | None = None,
    progress: bool = False,
    seed: int = 0,
    checkpointer: Checkpointer | None = None,
    resume: dict | None = None,
) -> list[CurriculumOutcome]:
    """Train ``learner`` through ``stages`` in order.

    Args:
        stages: the curriculum.
        learner: trained in place; each stage starts from the weights the previous left.
        make_env: builds the VecEnv of a stage (closed after the stage if it has ``close``).
        score: the promotion check, run every ``stage.check_every`` episodes.
        callback: told each finished episode's ``<stage>/train/episode_return``, every
            check's score and each stage's outcome as soon as it ends.
        progress: show a progress bar per stage.
        seed: base seed (stage k uses ``seed + k``).
        checkpointer: saves the runner's state when due and after every stage.
        resume: a state a checkpointer saved: finished stages are not trained again, and
            the stage it was saved in continues (from its start for learners that do not
            resume within a stage).
    """
    run = _Run(stages, learner, score, callback or CurriculumCallback(), checkpointer, [])
    current = _restore(run, resume, stages, learner) if resume is not None else None
    for k, stage in enumerate(stages):
        if k < len(run.outcomes):
            continue  # finished before the resume
        hooks, current = _StageHooks(run, k, current), None
        result = _train_stage(learner, stage, make_env(stage), hooks, progress, seed + k)
        outcome = hooks.outcome(result)
        run.outcomes.append(outcome)
        log.info(
            "motion: curriculum stage %s ended at its %s after %d episodes in %.0f s (%s %.4g)",
            stage.name,
            result.stopped_by,
            len(result.episode_returns),
            result.wall_s,
            outcome.metric,
            outcome.score,
        )
        if result.dropped_updates:
            log.warning(
                "motion: curriculum stage %s dropped %d of %d updates (gradient not finite)",
                stage.name,
                result.dropped_updates,
                result.updates + result.dropped_updates,
            )
        run.callback.on_stage_end(outcome)
        if checkpointer is not None:
            checkpointer.save(run.snapshot(k + 1, None))
    return run.outcomes


def _restore(
    run: _Run, resume: dict, stages: list[CurriculumStage], learner: Learner
) -> dict | None:
    """The finished stages' outcomes, the learner and the torch RNG as ``resume`` saved
    them; returns the state within the stage it was saved in (None for learners that start
    a stage over)."""
    check_resumable(resume, [s.name for s in stages], learner.algo)
    run.outcomes = [outcome_from_data(d) for d in resume["completed"]]
    learner.load_state_dict(resume["learner"])
    torch.set_rng_state(resume["torch_rng"])
    return resume["current"] if learner_resumes(learner) else None


def _train_stage(
    learner: Learner,
    stage: CurriculumStage,
    env: Any,
    hooks: _StageHooks,
    progress: bool,
    seed: int,
) -> Any:
    """One stage's training on ``env`` (closed afterwards when it can be), continuing from
    the hooks' saved state when the learner resumes within a stage."""
    within = {"resume": hooks.loop_state} if learner_resumes(learner) else {}
    try:
        return learner.train(
            env,
            max_episodes=stage.max_episodes,
            metric_prefix=stage.name,
            callback=hooks,
            check_every=stage.check_every,
            progress=progress,
            seed=seed,
            **within,
            **stage.learner_settings(),
        )
    finally:
        if hasattr(env, "close"):
            env.close()


def learner_resumes(learner: Learner) -> bool:
    """Whether ``learner`` continues a stage from where a checkpoint left it."""
    return bool(getattr(learner, "resumes_within_stage", False))
