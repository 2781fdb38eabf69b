"""What a training loop reports to, and asks of, whoever runs it: one object passed
through every motion learner and the curriculum, as Stable-Baselines3's ``BaseCallback``
and rsl-rl's logger are (docs/architecture.md section 2). Each method's default does
nothing, so a caller overrides only what it needs."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any


class TrainingCallback:
    """The hooks of one training loop (a learner's ``train``)."""

    def on_metrics(self, metrics: dict[str, float], step: int) -> None:
        """Metric name -> value at ``step``: each finished episode's
        ``<prefix>/train/episode_return`` (step = episode index), and a learner's own
        scalars (rsl-rl's, step = iteration)."""

    def should_stop(self, episodes: int) -> bool:
        """Asked every ``check_every`` batched steps with the episodes finished so far:
        whether the loop stops now (its result then says ``stopped_by="threshold"``)."""
        return False

    def on_checkpoint(self, state: Callable[[], dict]) -> None:
        """Called after every batched step of a learner that resumes within a stage,
        with a function returning the loop's state; call it when a checkpoint is due."""


class CurriculumCallback(TrainingCallback):
    """A training loop's hooks plus the curriculum's own (:func:`htamp.motion.curriculum.run_curriculum`).
    The curriculum answers :meth:`should_stop` and :meth:`on_checkpoint` itself, from its
    promotion checks and its checkpointer; this object is told about them."""

    def on_check(self, stage: str, episodes: int, score: float) -> None:
        """A promotion check of ``stage`` after ``episodes`` scored ``score``."""

    def on_stage_end(self, outcome: Any) -> None:
        """A stage ended with this :class:`~htamp.motion.curriculum.CurriculumOutcome`."""


class StopWhen(TrainingCallback):
    """Stops the loop when ``stop(episodes)`` is true; metrics to ``on_metrics`` if given."""

    def __init__(
        self,
        stop: Callable[[int], bool],
        on_metrics: Callable[[dict[str, float], int], None] | None = None,
    ) -> None:
        """Ask ``stop``; hand metrics to ``on_metrics``."""
        self._stop, self._metrics = stop, on_metrics

    def on_metrics(self, metrics: dict[str, float], step: int) -> None:
        """To ``on_metrics``, if given."""
        if self._metrics is not None:
            self._metrics(metrics, step)

    def should_stop(self, episodes: int) -> bool:
        """``stop(episodes)``."""
        return self._stop(episodes)
