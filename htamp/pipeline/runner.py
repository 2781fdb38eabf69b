"""Run one invocation: validate, record the invocation run, run each stage in a child run."""

from __future__ import annotations

import json
import logging
import random
import shutil
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from filelock import FileLock, Timeout
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import DictConfig, OmegaConf

from htamp.config.scenario import Scenario
from htamp.config.scenario_file import scenario_from_config
from htamp.config.store import validate_groups
from htamp.pipeline.checks import check_inputs, check_task_size, check_tracking
from htamp.pipeline.context import StageContext, UserError
from htamp.pipeline.dry_run import describe_plan
from htamp.pipeline.results import StageResults
from htamp.pipeline.resume import FINISHED, LOCK_FILE, STATE_DIR, RunRecord
from htamp.pipeline.stages import STAGES, stage_names
from htamp.pipeline.summary import StageLine, closing_summary, headline
from htamp.tracking.provenance import git_tags, owner_tags
from htamp.tracking.sweep import read_sweep_run_id

log = logging.getLogger(__name__)


def seed_everything(seed: int, torch_threads: int = 1, with_torch: bool = True) -> None:
    """Seed Python, NumPy and (``with_torch``: an invocation with stages to run) torch;
    set torch's intra-op thread count."""
    random.seed(seed)
    np.random.seed(seed % 2**32)
    if not with_torch:
        return  # nothing runs that uses torch, and importing it costs a second
    import torch

    torch.manual_seed(seed)
    torch.set_num_threads(max(1, torch_threads))


def _run_name(scenario: Scenario, hc: Any) -> str:
    overrides = hc.job.override_dirname if hc is not None else ""
    return f"{scenario.name} {overrides}".strip() if overrides else scenario.name


@dataclass
class Invocation:
    """What one invocation leaves behind."""

    results: StageResults = field(default_factory=StageResults)
    """The stages' outputs."""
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
    stage marks its run, the invocation run and any sweep run FAILED and re-raises. With
    ``cfg.resume`` the invocation of the run directory continues (see
    :mod:`htamp.pipeline.resume`): the same MLflow runs are reopened, finished stages are
    restored from their files and the rest continue.
    """
    scenario = scenario_from_config(cfg.scenario)
    validate_groups(cfg)
    stages = stage_names(cfg)
    check_inputs(cfg)
    check_task_size(cfg, scenario)
    check_tracking(cfg)
    hc = HydraConfig.get() if HydraConfig.initialized() else None
    out_dir = Path(hc.runtime.output_dir) if hc else Path.cwd() / "outputs" / "runs" / "adhoc"
    if cfg.dry_run:
        print(describe_plan(cfg, scenario, stages, out_dir))
        return Invocation()
    multirun = hc is not None and hc.mode == RunMode.MULTIRUN
    if cfg.resume and multirun:
        raise UserError("resume: continues one invocation; run it without -m/--multirun")
    start_dir = hc.runtime.cwd if hc else str(Path.cwd())  # a launcher's job runs elsewhere
    record = RunRecord.read(out_dir) if cfg.resume else RunRecord(cwd=str(start_dir))
    if record.status == FINISHED:
        print(
            f"htamp: resume: the invocation in {out_dir} has finished; nothing to do",
            file=sys.stderr,
        )
        return Invocation(run_id=record.run_id)
    out_dir.mkdir(parents=True, exist_ok=True)
    lock = FileLock(out_dir / LOCK_FILE)
    try:
        lock.acquire(timeout=0)
    except Timeout as err:
        raise UserError(
            f"resume: the invocation in {out_dir} is running in another process"
        ) from err
    try:
        return _run(cfg, scenario, stages, hc, out_dir, record, multirun)
    finally:
        lock.release()


def _run(cfg, scenario, stages, hc, out_dir: Path, record: RunRecord, multirun: bool) -> Invocation:
    seed_everything(cfg.seed, cfg.torch_threads, with_torch=bool(stages))
    runs = _Runs(cfg, scenario, hc, out_dir, record, multirun)
    resumed = record.run_id is not None
    parent = runs.open_run(record.run_id, _run_name(scenario, hc), "pipeline", runs.sweep_id)
    record.run_id, record.status = parent.run_id, "RUNNING"
    runs.outcome.run_id = parent.run_id
    status = "FAILED"
    try:  # from here on the run is ended whatever fails, the record's write included
        record.write(out_dir)
        log.info(
            "%s, seed %s: stages %s; run directory %s",
            scenario.name,
            cfg.seed,
            " -> ".join(stages) or "none",
            out_dir,
        )
        if resumed:
            parent.set_tags({"htamp.resumed": "true"})
        else:
            parent.log_params(runs.resolved)
        parent.log_artifacts(out_dir / ".hydra", ".hydra")
        for name in stages:
            runs.stage(name, parent)
        status = FINISHED
        shutil.rmtree(out_dir / STATE_DIR, ignore_errors=True)
    except KeyboardInterrupt:
        status = "KILLED"
        raise
    finally:
        runs.close(parent, status)
    return runs.outcome


class _Runs:
    """One invocation's MLflow runs: the invocation's, and one child run per stage."""

    def __init__(
        self, cfg, scenario: Scenario, hc, out_dir: Path, record: RunRecord, multirun: bool
    ) -> None:
        """Open the tracking store (after validation and dry runs: mlflow takes seconds to
        import) and gather the tags every run carries."""
        from htamp.tracking.runs import open_tracking

        self.cfg, self.scenario, self.out_dir, self.record = cfg, scenario, out_dir, record
        resolved: dict = OmegaConf.to_container(cfg, resolve=True, enum_to_str=True)  # type: ignore[assignment]
        resolved.pop("resume", None)  # params stay those of the first start
        self.resolved = resolved
        tr = cfg.tracking
        # The default store lies where the command started, also for a job a launcher runs elsewhere.
        base = Path(hc.runtime.cwd) if hc else None
        self.tracking = open_tracking(
            tr.enabled, tr.uri, tr.artifact_root, tr.metric_flush_every, base, out_dir, tr.on_lost
        )
        self.sweep_id = read_sweep_run_id(hc.sweep.dir) if multirun else None
        if self.tracking is not None:
            self.tracking.reconcile()
            record.tracking_uri = self.tracking.uri
        overrides = [o for o in (hc.overrides.task if hc else []) if not o.startswith("resume=")]
        self.tags = {
            "htamp.scenario": scenario.name,
            "htamp.seed": cfg.seed,
            "htamp.overrides": " ".join(overrides),
            "htamp.overrides_json": json.dumps(overrides),
            "htamp.output_dir": str(out_dir),
            **owner_tags(),
            **git_tags(),
        }
        self.outcome = Invocation()
        self.lines: list[StageLine] = []
        self.started = time.perf_counter()

    def open_run(self, run_id: str | None, name: str, stage: str, parent: str | None):
        """A recorder of a new run, or of ``run_id`` reopened (a resume)."""
        from htamp.tracking.recorder import NullRecorder

        if self.tracking is None:
            return NullRecorder()
        if run_id is not None:
            return self.tracking.reopen_run(run_id, owner_tags())
        tags = {**self.tags, "htamp.stage": stage}
        return self.tracking.start_run(self.scenario.name, name, tags, parent)

    def stage(self, name: str, parent) -> None:
        """Run stage ``name`` in its child run, or restore it when it finished before a resume."""
        from htamp.tracking.recorder import NullRecorder

        cfg, record, results = self.cfg, self.record, self.outcome.results
        stage_dir, state_root = self.out_dir / name, self.out_dir / STATE_DIR
        ctx = StageContext(
            name,
            cfg,
            self.scenario,
            stage_dir,
            NullRecorder(),
            results,
            cfg.seed,
            progress=sys.stderr.isatty(),
            state_dir=state_root / name,
            resuming=record.stage_status(name) is not None,
        )
        if record.stage_status(name) == FINISHED:
            STAGES[name].restore(ctx)  # finished before the resume: its files hand on
            self.outcome.metrics.update(results.metrics(name))
            run_id = record.stages[name]["run_id"]
            self.lines.append(StageLine(name, FINISHED, results.metrics(name), run_id))
            log.info("stage %s: finished before the resume; restored from %s", name, stage_dir)
            return
        entry = record.stages.get(name) or {}
        child = self.open_run(entry.get("run_id"), name, name, parent.run_id)
        record.stages[name] = {"run_id": child.run_id, "status": "RUNNING"}
        status = "FAILED"
        t0 = time.perf_counter()
        try:  # from here on the run is ended whatever fails, the record's write included
            record.write(self.out_dir)
            log.info("stage %s: started", name)
            if not entry:
                child.log_params(self.resolved)
            stage_dir.mkdir(parents=True, exist_ok=True)
            ctx.recorder = child
            STAGES[name].run(ctx)
            child.log_artifacts(stage_dir)
            status = FINISHED
            self.outcome.metrics.update(child.latest)
        except KeyboardInterrupt:  # Ctrl-C, or SIGTERM (htamp.cli turns it into Terminated)
            status = "KILLED"
            raise
        finally:
            child.end(status)
            record.stages[name]["status"] = status
            record.write(self.out_dir)
            wall = time.perf_counter() - t0
            line = StageLine(name, status, results.metrics(name), child.run_id, wall)
            self.lines.append(line)
            summary = headline(name, line.metrics)
            log.info("stage %s: %s in %.1f s: %s", name, status.lower(), wall, summary)
        shutil.rmtree(state_root / name, ignore_errors=True)

    def close(self, parent, status: str) -> None:
        """End the invocation's run (and a failed sweep's) and log the closing summary."""
        parent.end(status)
        self.record.status = status
        self.record.write(self.out_dir)
        tracking, scenario = self.tracking, self.scenario
        if tracking is not None and self.sweep_id and status != FINISHED:
            tracking.link.call(tracking.client.set_terminated, self.sweep_id, status)
        where = None
        if tracking is not None and parent.run_id is not None and tracking.link.lost is None:
            try:  # the summary must not hide why the invocation failed
                where = (tracking.uri, tracking.experiment_id(scenario.name), parent.run_id)
            except Exception:  # noqa: BLE001
                log.warning(
                    "the store %s did not answer; its run ids are in %s",
                    tracking.uri,
                    self.out_dir,
                )
        summary = closing_summary(
            f"{scenario.name}, seed {self.cfg.seed}",
            status,
            time.perf_counter() - self.started,
            self.lines,
            self.out_dir,
            where,
        )
        log.log(logging.INFO if status == FINISHED else logging.WARNING, summary)
