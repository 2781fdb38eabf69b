"""The motion curriculum (``curriculum`` group): ordered stages, each a training
environment, a promotion test and a budget (paper section IV-B). A curriculum file holds
its stages and nothing else: the motion settings it trains with are the ``motion``
group's."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from enum import Enum

from omegaconf import MISSING

from htamp.config.motion import ShapingConfig


class PromotionMetric(str, Enum):
    """The evaluation score a curriculum stage is promoted on."""

    success_rate = "success_rate"
    """Hover success rate (docs/architecture.md section 4); promoted at or above the threshold."""
    rmse_m = "rmse_m"
    """Tracking RMSE on the circle (m); promoted at or below the threshold."""
    hover_error_m = "hover_error_m"
    """Hover final error (m): the mean distance to the target at the episode end, the
    larger of without and with the payload (as ``motion.eval.promote_with_payload``
    says), +inf below ``motion.eval.track_hover_floor`` success; at or below the threshold."""


#: Stage settings a learner's ``train`` takes, and the algorithms (``motion.algo``) that take them.
LEARNER_SETTINGS = {"noise_sigma": ("ddpg", "td3"), "lr_scale": ("ddpg", "td3", "apg")}


@dataclass
class CurriculumStage:
    """One stage of the motion curriculum (paper section IV-B)."""

    name: str = MISSING
    """Stage name, used in metric names (``hover``, ``track``)."""
    env: str = MISSING
    """Gymnasium id of the stage's environment (``htamp/QuadHover-v0``, ``htamp/QuadTrack-v0``)."""
    promotion_threshold: float = MISSING
    """Evaluation score at which the curriculum moves to the next stage."""
    max_episodes: int = MISSING
    """Training budget in episodes, counted over all parallel robots (256 robots finishing
    one 5 s episode each are 256 episodes; a crash ends an episode early); the stage ends
    here even below the threshold."""
    metric: PromotionMetric | None = None
    """Score compared with the threshold; null: ``success_rate`` for hover, ``rmse_m`` for track."""
    rehearsal: float = 0.0
    """Fraction of the robots that keep flying the previous stage's environment while this
    stage trains (so that tracking does not erase hovering); 0 = none."""
    rehearse_env: str | None = None
    """Gymnasium id of the environment the rehearsal robots fly; null: the previous
    stage's. A speed ramp of several track stages sets ``htamp/QuadHover-v0`` here, so that
    every one of them keeps hovering (the previous track stage's env would fly
    ``motion.env.track.speed``, not that stage's speeds)."""
    shaping: ShapingConfig | None = None
    """This stage's training-only reward penalties; null: ``motion.shaping``."""
    speeds: list[float] = field(default_factory=list)
    """Track stages: target speeds (m/s) the stage's robots are split over, evenly (a
    spread of speeds eases the step from hovering to 4 m/s); its promotion checks fly the
    top speed. Empty: ``motion.env.track.speed`` only."""
    check_every: int = 500
    """Steps of the batched environment between promotion checks (a quick evaluation in
    the torch backend; 500 steps of 1024 robots are ~2000 full episodes, ~4 s of training)."""
    noise_sigma: float | None = None
    """DDPG/TD3: this stage's exploration noise std (action units); null:
    ``motion.off_policy.noise_sigma``. A last stage at low noise fine-tunes precision."""
    lr_scale: float | None = None
    """DDPG/TD3/APG: this stage's learning rates as a multiple of the algorithm's
    (``motion.off_policy.actor_lr`` and ``critic_lr``, ``motion.apg.actor_lr`` and
    ``critic_lr``); null: 1 (the config's)."""

    def learner_settings(self) -> dict[str, float]:
        """The settings this stage gives its learner's ``train`` (those of
        :data:`LEARNER_SETTINGS` it sets), by key."""
        return {k: getattr(self, k) for k in LEARNER_SETTINGS if getattr(self, k) is not None}

    def __post_init__(self) -> None:
        """Budgets must be positive."""
        if isinstance(self.max_episodes, int) and self.max_episodes < 1:
            raise ValueError(
                f"curriculum stage {self.name}: max_episodes must be >= 1, got {self.max_episodes}"
            )
        if not 0.0 <= self.rehearsal < 1.0:
            raise ValueError(
                f"curriculum stage {self.name}: rehearsal must be in [0, 1), got {self.rehearsal}"
            )
        if self.check_every < 1:
            raise ValueError(
                f"curriculum stage {self.name}: check_every must be >= 1, got {self.check_every}"
            )
        if self.noise_sigma is not None and not self.noise_sigma >= 0:
            raise ValueError(
                f"curriculum stage {self.name}: noise_sigma must be >= 0, got {self.noise_sigma}"
            )
        if self.lr_scale is not None and not self.lr_scale > 0:
            raise ValueError(
                f"curriculum stage {self.name}: lr_scale must be > 0, got {self.lr_scale}"
            )


@dataclass
class CurriculumConfig:
    """The ordered curriculum; each stage starts from its predecessor's weights."""

    stages: list[CurriculumStage] = field(default_factory=list)
    """Stages in training order."""
    budgets: dict[str, int] = field(default_factory=dict)
    """Episode budget per stage name, replacing that stage's ``max_episodes`` (what the
    presets set, so that a preset works with any curriculum); names not in ``stages``
    are ignored."""

    def __post_init__(self) -> None:
        """Stage names must be unique (they prefix metric names); budgets positive."""
        names = [s.name for s in self.stages]
        if len(set(names)) != len(names):
            raise ValueError(f"curriculum.stages: stage names must be unique, got {names}")
        for name, budget in self.budgets.items():
            if budget < 1:
                raise ValueError(f"curriculum.budgets.{name} must be >= 1, got {budget}")

    def resolved_stages(self) -> list[CurriculumStage]:
        """The stages with ``budgets`` applied."""
        return [
            dataclasses.replace(s, max_episodes=self.budgets.get(s.name, s.max_episodes))
            for s in self.stages
        ]
