"""What a stage receives: the config, the validated scenario, a recorder, a directory."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from omegaconf import DictConfig

from htamp.config.scenario import Scenario
from htamp.pipeline.results import StageResults


class UserError(Exception):
    """A problem the user can fix; reported as one line, without a traceback."""


@dataclass
class StageContext:
    """Inputs and outputs of one stage."""

    name: str
    """Stage name (``motion``, ``uncertainty``, ``task``, ``mission``)."""
    cfg: DictConfig
    """The composed config of the invocation."""
    scenario: Scenario
    """The validated scenario."""
    out_dir: Path
    """A fresh directory for the stage's files; its contents become artifacts."""
    recorder: Any
    """Records metrics, params and artifacts into the stage's run (see htamp.tracking)."""
    results: StageResults = field(default_factory=StageResults)
    """Outputs of earlier stages; a stage adds its own."""
    seed: int = 0
    """Seed of the invocation."""
    progress: bool = False
    """Show progress bars (on when stderr is a terminal)."""
    state_dir: Path | None = None
    """Where the stage keeps what a resume needs (e.g. the motion checkpoint); not an
    artifact, and cleared once the stage has finished. None: nothing is kept."""
    resuming: bool = False
    """The stage ran before in this invocation and did not finish: continue from what it
    left in ``state_dir``."""

    def read_finished(self, filename: str) -> dict[str, Any]:
        """The JSON file ``filename`` that this stage wrote when it finished before (what a
        resume restores it from).

        Raises:
            UserError: it is missing or not JSON.
        """
        try:
            return json.loads((self.out_dir / filename).read_text(encoding="utf-8"))
        except (OSError, ValueError) as err:
            raise UserError(
                f"resume: the finished {self.name} stage's {filename} is unreadable: {err}"
            ) from err
