"""Run one invocation: validate, record the invocation run, run each stage in a child run."""

from __future__ import annotations

import json
import random
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import DictConfig, OmegaConf

from htamp.config.scenario import Scenario
from htamp.config.scenario_file import scenario_from_config
from htamp.config.store import validate_groups
from htamp.pipeline.context import StageContext
from htamp.pipeline.plan import describe_plan
from htamp.pipeline.stages import check_inputs, check_task_size, stage_function, stage_names
from htamp.tracking import NullRecorder, open_tracking
from htamp.tracking.provenance import git_tags, owner_tags
from htamp.tracking.sweep import read_sweep_run_id


def seed_everything(seed: int, torch_threads: int = 1) -> None:
    """Seed Python, NumPy and torch; set torch's intra-op thread count."""
    random.seed(seed)
    np.random.seed(seed % 2**32)
    import torch

    torch.manual_seed(seed)
    torch.set_num_threads(max(1, torch_threads))


def _run_name(scenario: Scenario, hc: HydraConfig | None) -> str:
    overrides = hc.job.override_dirname if hc is not None else ""
    return f"{scenario.name} {overrides}".strip() if overrides else scenario.name


@dataclass
class Invocation:
    """What one invocation leaves behind."""

    results: dict[str, Any] = field(default_factory=dict)
    """The stages' results, keyed by stage name."""
    metrics: dict[str, float] = field(default_factory=dict)
    """The last value of every metric the stages logged."""
    run_id: str | None = None
    """The invocation's MLflow run (None without tracking)."""

    def objective(self, metric: str | None) -> float | None:
        """The value of ``metric`` (None when no metric is asked for; NaN when none was logged)."""
        if not metric:
            return None
        return self.metrics.get(metric, float("nan"))


def run_invocation(cfg: DictConfig) -> Invocation:
    """Validate ``cfg``, then run its stages, recording into MLflow.

    Raises ScenarioError or UserError for bad input before any run is created; a failing
    stage marks its run, the invocation run and any sweep run FAILED and re-raises.
    """
    scenario = scenario_from_config(cfg.scenario)
    validate_groups(cfg)
    stages = stage_names(cfg)
    check_inputs(cfg)
    check_task_size(cfg, scenario)
    hc = HydraConfig.get() if HydraConfig.initialized() else None
    out_dir = Path(hc.runtime.output_dir) if hc else Path.cwd() / "outputs" / "runs" / "adhoc"
    if cfg.dry_run:
        print(describe_plan(cfg, scenario, stages, out_dir))
        return Invocation()

    seed_everything(cfg.seed, cfg.torch_threads)
    resolved = OmegaConf.to_container(cfg, resolve=True, enum_to_str=True)
    tr = cfg.tracking
    # The default store lies where the command started, also for a job a launcher runs elsewhere.
    base = Path(hc.runtime.cwd) if hc else None
    tracking = open_tracking(tr.enabled, tr.uri, tr.artifact_root, tr.metric_flush_every, base)
    sweep_id = None
    if hc is not None and hc.mode == RunMode.MULTIRUN:
        sweep_id = read_sweep_run_id(hc.sweep.dir)
    if tracking is not None:
        tracking.reconcile()
    overrides = list(hc.overrides.task) if hc else []
    tags = {
        "htamp.scenario": scenario.name,
        "htamp.seed": cfg.seed,
        "htamp.overrides": " ".join(overrides),
        "htamp.overrides_json": json.dumps(overrides),
        "htamp.output_dir": str(out_dir),
        **owner_tags(),
        **git_tags(),
    }

    def start(name: str, stage: str, parent: str | None):
        if tracking is None:
            return NullRecorder()
        return tracking.start_run(scenario.name, name, {**tags, "htamp.stage": stage}, parent)

    parent = start(_run_name(scenario, hc), "pipeline", sweep_id)
    outcome = Invocation(run_id=parent.run_id)
    results = outcome.results
    status = "FAILED"
    try:
        parent.log_params(resolved)
        parent.log_artifacts(out_dir / ".hydra", ".hydra")
        for name in stages:
            child = start(name, name, parent.run_id)
            child_status = "FAILED"
            try:
                child.log_params(resolved)
                stage_dir = out_dir / name
                stage_dir.mkdir(parents=True, exist_ok=True)
                ctx = StageContext(
                    name,
                    cfg,
                    scenario,
                    stage_dir,
                    child,
                    results,
                    cfg.seed,
                    progress=sys.stderr.isatty(),
                )
                stage_function(name)(ctx)
                child.log_artifacts(stage_dir)
                child_status = "FINISHED"
                outcome.metrics.update(child.latest)
            except KeyboardInterrupt:  # Ctrl-C, or SIGTERM (htamp.cli turns it into Terminated)
                child_status = "KILLED"
                raise
            finally:
                child.end(child_status)
        status = "FINISHED"
    except KeyboardInterrupt:
        status = "KILLED"
        raise
    finally:
        parent.end(status)
        if tracking is not None and sweep_id and status != "FINISHED":
            tracking.client.set_terminated(sweep_id, status)
    return outcome
