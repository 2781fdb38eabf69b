"""The top-level config schema and the groups owned by the pipeline itself.

Every config group is a dataclass here or in a sibling module; :mod:`htamp.config.store`
registers them in Hydra's ConfigStore so that composition type-checks every value.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum
from typing import Any

from omegaconf import MISSING

from htamp.config.checks import require
from htamp.config.curriculum import CurriculumConfig
from htamp.config.mission import MissionConfig
from htamp.config.motion import MotionConfig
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
