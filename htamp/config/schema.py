"""The top-level config schema and the groups owned by the pipeline itself.

Every config group is a dataclass here or in a sibling module; :mod:`htamp.config.store`
registers them in Hydra's ConfigStore so that composition type-checks every value.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

from omegaconf import MISSING

from htamp.config.checks import require
from htamp.config.mission import MissionConfig
from htamp.config.motion import MotionConfig, ShapingConfig
from htamp.config.robot import RobotConfig
from htamp.config.robustness import RobustnessConfig
from htamp.config.sim import SimConfig
from htamp.config.task import TaskConfig, UncertaintyConfig


class Stage(str, Enum):
    """A pipeline stage, run in the order given by ``stages``."""

    motion = "motion"
    uncertainty = "uncertainty"
    """Measure the task model's probabilities by flying; runs before ``task`` on its own
    when ``uncertainty=measured``."""
    task = "task"
    mission = "mission"
    export = "export"
    """Write the motion policy as ONNX, a C header and an MLflow model (checked)."""
    robustness = "robustness"
    """Fly the policy and the classical controllers on airframes that are not the model."""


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
    """DDPG/TD3: this stage's actor and critic learning rates as a multiple of
    ``motion.off_policy.actor_lr`` and ``critic_lr``; null: 1 (the config's)."""

    def off_policy_settings(self) -> dict[str, float]:
        """The DDPG/TD3-only settings this stage sets (``noise_sigma``, ``lr_scale``), by key:
        what the learner's ``train`` takes, and what other algorithms refuse."""
        keys = ("noise_sigma", "lr_scale")
        return {k: getattr(self, k) for k in keys if getattr(self, k) is not None}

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


@dataclass
class TrackingConfig:
    """Where and whether runs are recorded in MLflow."""

    enabled: bool = True
    """``false`` (``tracking=none``) records nothing."""
    uri: str | None = None
    """Tracking URI; default ``$MLFLOW_TRACKING_URI`` or ``sqlite:///outputs/mlflow.db``
    in the directory the command is started from."""
    artifact_root: str | None = None
    """Artifact location for new experiments in the default store; default ``outputs/artifacts``."""
    metric_flush_every: int = 1000
    """Buffered metric values sent to the store in one batch."""
    timeout_s: float = 30.0
    """Longest one call to a tracking server may take, its retries included (MLflow's own
    client retries for minutes); a server is also asked once before any stage runs."""
    on_lost: str = "continue"
    """When the server stops answering mid-run: ``continue`` (the work goes on, recorded
    in the run directory's journal for ``htamp sync``) or ``stop`` (the invocation ends)."""

    def __post_init__(self) -> None:
        """Check the settings, naming the key."""
        require("tracking", self, "positive", "timeout_s")
        if self.on_lost not in ("continue", "stop"):
            raise ValueError(f"tracking.on_lost must be continue or stop, got {self.on_lost!r}")


class Direction(str, Enum):
    """Whether a search wants the objective small or large."""

    minimize = "minimize"
    maximize = "maximize"


@dataclass
class ObjectiveConfig:
    """The number an invocation returns to a sweeper (Hydra's Optuna sweeper minimises or
    maximises it) and that the sweep run ranks its jobs by."""

    metric: str | None = None
    """A metric the stages log (last value), e.g. ``track/eval/rmse_m``; ``null``: none."""
    direction: Direction = Direction.minimize
    """``minimize`` or ``maximize``; a sweeper's own ``direction`` should match it."""


@dataclass
class PresetConfig:
    """Budget presets; a preset file also sets values in other groups."""

    name: str = "quick"
    """Preset name: ``quick`` (minutes on a laptop) or ``paper`` (the paper's budgets)."""


@dataclass
class HtampConfig:
    """The composed configuration of one ``htamp`` invocation."""

    robot: RobotConfig = field(default_factory=RobotConfig)
    """Airframe and rotor model (``robot`` group)."""
    sim: SimConfig = field(default_factory=SimConfig)
    """Physics and control rates shared by every simulator backend."""
    motion: MotionConfig = field(default_factory=MotionConfig)
    """Motion learning (``motion`` group)."""
    curriculum: CurriculumConfig = field(default_factory=CurriculumConfig)
    """Motion curriculum (``curriculum`` group)."""
    task: TaskConfig = field(default_factory=TaskConfig)
    """Task planning (``task`` group)."""
    uncertainty: UncertaintyConfig = field(default_factory=UncertaintyConfig)
    """Task-level success probabilities (``uncertainty`` group)."""
    mission: MissionConfig = field(default_factory=MissionConfig)
    """Mission execution (``mission`` group)."""
    robustness: RobustnessConfig = field(default_factory=RobustnessConfig)
    """The robustness envelope (``stages=[robustness]``)."""
    tracking: TrackingConfig = field(default_factory=TrackingConfig)
    """MLflow tracking (``tracking`` group)."""
    preset: PresetConfig = field(default_factory=PresetConfig)
    """Budget preset (``preset`` group)."""
    objective: ObjectiveConfig = field(default_factory=ObjectiveConfig)
    """What a hyperparameter search optimises (``search`` group sets it)."""
    scenario: Any = MISSING
    """The warehouse scenario (``scenario=NAME`` or ``scenario=PATH.yaml``), validated by
    :func:`htamp.config.scenario.parse_scenario`."""
    stages: list[Stage] = field(default_factory=lambda: [Stage.motion, Stage.task, Stage.mission])
    """Stages to run, in order; ``[]`` records the invocation and runs nothing."""
    seed: int = 0
    """Seed of every random generator in the run."""
    torch_threads: int = 1
    """Intra-op threads of torch. The paper's networks are tiny: one thread is fastest
    (bench: a DDPG update takes 2.4 ms with 1 thread, 57 ms with 2 on a busy 2-core machine)."""
    dry_run: bool = False
    """Validate everything, print the plan and exit without running or recording."""
    resume: str | None = None
    """Set by ``htamp resume=<run id or run directory>``: continue that invocation (its
    config and overrides, its run directory and MLflow runs) instead of starting one."""
