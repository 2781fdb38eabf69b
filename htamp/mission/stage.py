"""The ``mission`` stage and the measured-uncertainty step, on a pipeline StageContext.

:func:`run_mission_stage` flies ``mission.missions`` missions of the scenario with the task
stage's DQN and the configured controller, logs the ``mission/*`` metrics and writes the
first mission's video, its start / middle / end snapshots, its timeline plot and a JSON
summary into the stage's directory. :func:`measure_uncertainty` estimates the task
model's probabilities by flying the controller (``uncertainty=measured``).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
from tqdm.auto import tqdm

from htamp import atomic
from htamp.config.mission import MissionConfig
from htamp.config.robot import RobotConfig
from htamp.config.sim import SimConfig
from htamp.config.store import typed_group
from htamp.config.task import TransitionProbabilities
from htamp.mission.estimate import estimate_uncertainty
from htamp.mission.executor import MissionExecutor, MissionResult
from htamp.mission.metrics import mission_metrics, mission_summary
from htamp.mission.policies import MissingPolicyError, dqn_policy, make_controller, task_table
from htamp.mission.recording import MissionRecorder, video_suffix
from htamp.pipeline.context import StageContext, UserError
from htamp.sim.warehouse import Warehouse
from htamp.viz.mission_plots import plot_snapshots, plot_timeline

#: Files written into the stage directory.
TIMELINE_FILE, SNAPSHOTS_FILE, SUMMARY_FILE, VIDEO_STEM = (
    "mission_timeline.png",
    "mission_snapshots.png",
    "mission_summary.json",
    "mission_video",
)
#: File the measured-uncertainty report is written to.
UNCERTAINTY_FILE = "uncertainty_measured.json"


def _configs(ctx: StageContext) -> tuple[MissionConfig, RobotConfig, SimConfig]:
    return (
        typed_group(ctx.cfg, "mission"),
        typed_group(ctx.cfg, "robot"),
        typed_group(ctx.cfg, "sim"),
    )


def _motion_policy(ctx: StageContext) -> Any:
    """The motion stage's policy from this invocation, else ``motion.pretrained``, else None."""
    motion = ctx.results.get("motion")
    spec = ctx.cfg.motion.get("pretrained")
    if motion is None and spec:
        from htamp.motion.pretrained import resolve_pretrained

        motion, _ = resolve_pretrained(str(spec), ctx.cfg.tracking.uri)
    return motion


def _warehouse_and_controller(
    ctx: StageContext, cfg: MissionConfig, robot: RobotConfig, sim: SimConfig
) -> tuple[Warehouse, Any]:
    w = Warehouse(ctx.scenario, robot, sim, cfg.world, cfg.recording.camera)
    try:
        return w, make_controller(cfg, w.params, len(ctx.scenario.robots), _motion_policy(ctx))
    except MissingPolicyError as err:
        w.close()
        raise UserError(str(err)) from err


def run_mission_stage(ctx: StageContext) -> None:
    """Fly the missions; record metrics and artifacts; leave the result in ``ctx.results["mission"]``.

    Raises:
        UserError: no task stage result (run ``stages=[task,mission]``) or no motion policy
            with ``mission.controller=policy``.
    """
    cfg, robot, sim = _configs(ctx)
    task = ctx.results.get("task")
    if not task or "weights" not in task.get("artifacts", {}):
        raise UserError(
            "stages: 'mission' flies the task stage's DQN; run the task stage in the same "
            "invocation, e.g. stages=[task,mission] (with mission.controller=pid) or "
            "stages=[motion,task,mission]"
        )
    table = task_table(ctx.scenario)
    try:
        policy = dqn_policy(task["artifacts"]["weights"], table)
    except MissingPolicyError as err:
        raise UserError(str(err)) from err
    w, controller = _warehouse_and_controller(ctx, cfg, robot, sim)
    out_dir = Path(ctx.out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    results: list[MissionResult] = []
    recorder = None
    if cfg.video or cfg.snapshots:
        video = out_dir / f"{VIDEO_STEM}{video_suffix(cfg.recording)}" if cfg.video else None
        recorder = MissionRecorder(w, cfg.recording, video)
    try:
        ex = MissionExecutor(w, controller, cfg, table.mmdp)
        for k in tqdm(range(cfg.missions), desc="missions", disable=not ctx.progress):
            ex.on_frame = recorder if k == 0 else None  # only the first mission is filmed
            results.append(ex.run(policy, table, np.random.default_rng([ctx.seed, k])))
            ctx.recorder.log_metrics(
                mission_metrics(results), k
            )  # running means: a history per mission
        video = recorder.close() if recorder is not None else None
    finally:
        if recorder is not None:
            recorder.discard()
        w.close()
    names = [r.name for r in ctx.scenario.robots]
    title = f"{ctx.scenario.name}, mission 0"
    artifacts = {"timeline": plot_timeline(results[0], names, out_dir / TIMELINE_FILE, title)}
    if video is not None:
        artifacts["video"] = video
    frames = recorder.snapshots() if recorder is not None and cfg.snapshots else []
    if frames:
        artifacts["snapshots"] = plot_snapshots(frames, out_dir / SNAPSHOTS_FILE, title)
    summary = mission_summary(table.mmdp, results)
    summary_path = out_dir / SUMMARY_FILE
    atomic.write_json(summary_path, summary)
    artifacts["summary"] = summary_path
    ctx.results["mission"] = {
        "metrics": summary["metrics"],
        "artifacts": artifacts,
        "info": {"missions": summary["missions"], "wall_s_total": summary["wall_s_total"]},
    }


def measure_uncertainty(ctx: StageContext) -> TransitionProbabilities:
    """Estimate p_pick, p_drop, p_move and p_collision by flying the controller on this
    scenario's geometry (budget ``mission.estimate``); writes the report into ``ctx.out_dir``.

    Raises:
        UserError: ``mission.controller=policy`` and no motion policy is available.
    """
    cfg, robot, sim = _configs(ctx)
    w, controller = _warehouse_and_controller(ctx, cfg, robot, sim)
    try:
        probs, report = estimate_uncertainty(w, controller, cfg, seed=ctx.seed)
    finally:
        w.close()
    out_dir = Path(ctx.out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    atomic.write_json(out_dir / UNCERTAINTY_FILE, report)
    return probs


def restore_mission_stage(ctx: StageContext) -> None:
    """Put the result of a finished mission stage, read back from ``ctx.out_dir``, into
    ``ctx.results["mission"]`` (a resume does this for a stage that finished before)."""
    try:
        summary = json.loads((Path(ctx.out_dir) / SUMMARY_FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError) as err:
        raise UserError(
            f"resume: the finished mission stage's summary is unreadable: {err}"
        ) from err
    ctx.results["mission"] = {
        "metrics": summary["metrics"],
        "artifacts": {"summary": Path(ctx.out_dir) / SUMMARY_FILE},
        "info": {"missions": summary["missions"], "wall_s_total": summary["wall_s_total"]},
    }
