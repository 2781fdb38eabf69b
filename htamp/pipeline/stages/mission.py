"""The ``mission`` stage: the task stage's DQN and the configured controller fly the scenario.

Flies ``mission.missions`` missions, logs the ``mission/*`` metrics (running means, one
point per mission) and writes the first mission's video, its start / middle / end
snapshots, its timeline plot and a JSON summary into the stage's directory.
"""

from __future__ import annotations

from htamp import atomic
from htamp.config.store import typed_group
from htamp.pipeline.context import StageContext, UserError
from htamp.pipeline.results import StageOutput
from htamp.pipeline.stages.world import warehouse_and_controller

#: Files written into the stage directory.
TIMELINE_FILE, SNAPSHOTS_FILE, SUMMARY_FILE, VIDEO_STEM = (
    "mission_timeline.png",
    "mission_snapshots.png",
    "mission_summary.json",
    "mission_video",
)


def _info(summary: dict) -> dict:
    return {"missions": summary["missions"], "wall_s_total": summary["wall_s_total"]}


def run_mission(ctx: StageContext) -> None:
    """Fly the missions; record metrics and artifacts; leave the result in ``ctx.results.mission``.

    Raises:
        UserError: no task stage result (run ``stages=[task,mission]``) or no motion policy
            with ``mission.controller=policy``.
    """
    import numpy as np
    from tqdm.auto import tqdm

    from htamp.mission.executor import MissionExecutor, MissionResult
    from htamp.mission.metrics import mission_metrics, mission_summary
    from htamp.mission.policies import MissingPolicyError, dqn_policy, task_table
    from htamp.mission.recording import MissionRecorder, video_suffix
    from htamp.viz.mission_plots import plot_snapshots, plot_timeline

    task = ctx.results.task
    if task is None or "weights" not in task.artifacts:
        raise UserError(
            "stages: 'mission' flies the task stage's DQN; run the task stage in the same "
            "invocation, e.g. stages=[task,mission] (with mission.controller=pid) or "
            "stages=[motion,task,mission]"
        )
    table = task_table(ctx.scenario, typed_group(ctx.cfg, "task"))
    try:
        policy = dqn_policy(task.artifacts["weights"], table)
    except MissingPolicyError as err:
        raise UserError(str(err)) from err
    w, controller, cfg = warehouse_and_controller(ctx)
    out_dir = ctx.out_dir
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
            ctx.recorder.log_metrics(mission_metrics(results), k)  # running means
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
    atomic.write_json(out_dir / SUMMARY_FILE, summary)
    artifacts["summary"] = out_dir / SUMMARY_FILE
    ctx.results.mission = StageOutput(summary["metrics"], artifacts, _info(summary))


def restore_mission(ctx: StageContext) -> None:
    """Put the result of a finished mission stage, read back from ``ctx.out_dir``, into
    ``ctx.results.mission`` (a resume does this for a stage that finished before)."""
    summary = ctx.read_finished(SUMMARY_FILE)
    artifacts = {"summary": ctx.out_dir / SUMMARY_FILE}
    ctx.results.mission = StageOutput(summary["metrics"], artifacts, _info(summary))
