"""What the stages hand each other: one typed field per stage, filled as they run.

The motion stage leaves the :class:`~htamp.learn.policy.MotionPolicy` itself (its actor,
input scaling and the observation settings it was trained with travel together); the
uncertainty stage the measured probabilities; the task stage its DQN's weights file
among its artifacts; the mission stage its summary. A resume fills the fields of the
stages that finished before from their files.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from htamp.config.task import TransitionProbabilities
    from htamp.learn.policy import MotionPolicy


@dataclass
class StageOutput:
    """A finished stage's headline numbers, files and details."""

    metrics: dict[str, float] = field(default_factory=dict)
    """The stage's final metrics (docs/architecture.md section 8's names)."""
    artifacts: dict[str, Path] = field(default_factory=dict)
    """Files it wrote into its directory, by name."""
    info: dict[str, Any] = field(default_factory=dict)
    """Plain-data details (sizes, timings, per-mission rows)."""


@dataclass
class MotionOutput(StageOutput):
    """The motion stage's output: the policy, trained or loaded, and its evaluation."""

    policy: MotionPolicy | None = None
    """The policy later stages fly (None only before the stage has run)."""


@dataclass
class UncertaintyOutput(StageOutput):
    """The uncertainty stage's output: the probabilities measured by flying."""

    probabilities: TransitionProbabilities | None = None
    """p_pick, p_drop, p_move and p_collision as estimated."""


@dataclass
class StageResults:
    """The outputs of the stages run so far in one invocation."""

    motion: MotionOutput | None = None
    uncertainty: UncertaintyOutput | None = None
    task: StageOutput | None = None
    mission: StageOutput | None = None
    export: StageOutput | None = None
    robustness: StageOutput | None = None
    pretrained: MotionPolicy | None = None
    """``motion.pretrained``, loaded once by the first stage that needs it."""
    pretrained_source: str = ""
    """Where it came from (``package:...``, a path, ``mlflow-run:<id>``)."""

    def output(self, name: str) -> StageOutput | None:
        """The output of stage ``name`` (None: it has not run)."""
        return getattr(self, name)

    def metrics(self, name: str) -> dict[str, float]:
        """The final metrics of stage ``name`` ({} when it has not run)."""
        out = self.output(name)
        return dict(out.metrics) if out is not None else {}
