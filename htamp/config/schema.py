"""The top-level config schema and the groups owned by the pipeline itself.

Every config group is a dataclass here or in a sibling module; :mod:`htamp.config.store`
registers them in Hydra's ConfigStore so that composition type-checks every value.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum
from typing import Any

from omegaconf import MISSING

from htamp.config.motion import MotionConfig
from htamp.config.robot import RobotConfig
from htamp.config.sim import SimConfig
from htamp.config.task import TaskConfig, UncertaintyConfig


class Stage(str, Enum):
    """A pipeline stage, run in the order given by ``stages``."""

    motion = "motion"
    task = "task"
    mission = "mission"


@dataclass
class CurriculumStage:
    """One stage of the motion curriculum (paper section IV-B)."""

    name: str = MISSING
    """Stage name, used in metric names (``hover``, ``track``)."""
    env: str = MISSING
    """Gymnasium id of the stage's environment."""
    promotion_threshold: float = MISSING
    """Evaluation score at which the curriculum moves to the next stage."""
    max_episodes: int = MISSING
    """Training budget in episodes; the stage ends here even below the threshold."""


@dataclass
class CurriculumConfig:
    """The ordered curriculum; each stage starts from its predecessor's weights."""

    stages: list[CurriculumStage] = field(default_factory=list)
    """Stages in training order."""


class Controller(str, Enum):
    """Low-level controller flying the mission."""

    policy = "policy"
    pid = "pid"


@dataclass
class MissionConfig:
    """Hierarchical mission execution in PyBullet (paper figure 7)."""

    missions: int = 20
    """Missions flown per configuration."""
    time_limit_s: float = 120.0
    """Simulated time after which a mission counts as failed (s)."""
    controller: Controller = Controller.policy
    """``policy`` flies the learned motion policy; ``pid`` is a named baseline only."""
    cruise_height: float = 1.0
    """Height above the floor at which robots fly between tables (m)."""
    video: bool = True
    """Record a video of the first mission of each configuration."""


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
    tracking: TrackingConfig = field(default_factory=TrackingConfig)
    """MLflow tracking (``tracking`` group)."""
    preset: PresetConfig = field(default_factory=PresetConfig)
    """Budget preset (``preset`` group)."""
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
