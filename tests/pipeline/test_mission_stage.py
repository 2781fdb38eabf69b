"""The mission stage on a StageContext: metrics, video, snapshots, timeline, clear errors."""

from __future__ import annotations

import json

import imageio.v3 as iio
import pytest
import torch
from torch import nn

from htamp.config.task import TaskConfig
from htamp.envs.task_env import TaskObservation
from htamp.learn.dqn import QNetwork
from htamp.learn.policy import MotionPolicy, load_policy
from htamp.mission.policies import task_table
from htamp.motion.export_check import compiler
from htamp.motion.pretrained import PACKAGED_POLICY
from htamp.pipeline.context import StageContext, UserError
from htamp.pipeline.results import MotionOutput, StageOutput, StageResults
from htamp.pipeline.stages.mission import run_mission
from htamp.task.artifacts import plain
from tests.mission.helpers import load_scenario

METRICS = {
    "mission/success_rate",
    "mission/steps",
    "mission/collisions",
    "mission/pick_failures",
    "mission/wall_s",
}


class _Recorder:
    def __init__(self) -> None:
        self.metrics: list[tuple[dict, int]] = []

    def log_metrics(self, metrics: dict, step: int) -> None:
        self.metrics.append((dict(metrics), step))


def _task_result(scenario, path) -> StageOutput:
    """A task-stage result whose DQN has untrained weights, saved as the task stage saves it."""
    table = task_table(scenario)
    dim = TaskObservation(table).dim
    torch.manual_seed(0)
    q = QNetwork(dim, table.n_actions, TaskConfig().dqn.hidden_sizes)
    torch.save(
        {
            "state_dict": q.state_dict(),
            "obs_dim": dim,
            "num_actions": table.n_actions,
            "task": plain(TaskConfig()),
            "seed": 0,
        },
        path,
    )
    return StageOutput(artifacts={"weights": path})


def _context(compose_cfg, tmp_path, *overrides, results=None) -> StageContext:
    cfg = compose_cfg("scenario=paper_setting_b", *overrides)
    return StageContext(
        "mission",
        cfg,
        load_scenario("paper_setting_b"),
        tmp_path / "mission",
        _Recorder(),
        results if results is not None else StageResults(),
        seed=0,
    )


def test_stage_logs_metrics_and_writes_video_snapshots_timeline(compose_cfg, tmp_path):
    results = StageResults(
        task=_task_result(load_scenario("paper_setting_b"), tmp_path / "task_dqn.pt")
    )
    ctx = _context(
        compose_cfg,
        tmp_path,
        "mission.controller=pid",
        "mission.missions=2",
        "mission.time_limit_s=6",
        "mission.recording.fps=4",
        results=results,
    )
    run_mission(ctx)
    (first, step0), (logged, step1) = ctx.recorder.metrics  # one point per mission: running means
    assert set(logged) == set(first) == METRICS and (step0, step1) == (0, 1)
    assert 0.0 <= logged["mission/success_rate"] <= 1.0 and logged["mission/steps"] >= 1
    art = ctx.results.mission.artifacts
    assert {"video", "snapshots", "timeline", "summary"} <= set(art)
    assert all(p.parent == ctx.out_dir for p in art.values())
    assert art["snapshots"].read_bytes()[:4] == art["timeline"].read_bytes()[:4] == b"\x89PNG"
    assert art["video"].suffix == ".mp4"  # imageio-ffmpeg is a dependency: MP4 by default
    assert iio.improps(art["video"]).shape[0] >= 6 * 4 - 1  # 6 s at 4 frames/s
    summary = json.loads(art["summary"].read_text())
    assert summary["metrics"] == logged == ctx.results.mission.metrics
    rows = summary["missions"]
    assert first["mission/steps"] == rows[0]["steps"]
    assert logged["mission/steps"] == (rows[0]["steps"] + rows[1]["steps"]) / 2
    assert len(summary["missions"]) == 2 and summary["timelines"][0][0]["actions"].keys() == {
        "quad_1",
        "quad_2",
    }
    # 6 s end every mission inside its first flights: failed, with the robots still busy
    failed = summary["failed_timelines"]
    assert set(failed) == {str(k) for k, r in enumerate(rows) if not r["success"]} == {"0", "1"}
    for k, steps in failed.items():
        assert len(steps) == rows[int(k)]["steps"] and steps[-1]["timed_out"]
        assert rows[int(k)]["timed_out"] == sum(len(s["timed_out"]) for s in steps) >= 1


def test_policy_controller_without_a_motion_policy_says_what_to_do(compose_cfg, tmp_path):
    results = StageResults(
        task=_task_result(load_scenario("paper_setting_b"), tmp_path / "task_dqn.pt")
    )
    ctx = _context(compose_cfg, tmp_path, "mission.controller=policy", results=results)
    with pytest.raises(UserError, match=r"run the motion stage.*mission\.controller=pid"):
        run_mission(ctx)


def test_mission_without_the_task_stage_says_what_to_do(compose_cfg, tmp_path):
    with pytest.raises(UserError, match=r"stages=\[task,mission\]"):
        run_mission(_context(compose_cfg, tmp_path, "mission.controller=pid"))


def test_policy_controller_flies_the_motion_stage_actor(compose_cfg, tmp_path):
    # An untrained actor, left by the motion stage as a MotionPolicy, flies the mission
    # through the policy controller; it crashes, and the mission reports why.
    torch.manual_seed(0)
    actor = nn.Sequential(nn.Linear(12, 4), nn.Tanh())
    results = StageResults(
        task=_task_result(load_scenario("paper_setting_b"), tmp_path / "task_dqn.pt"),
        motion=MotionOutput(policy=MotionPolicy(actor, {"obs_dim": 12})),
    )
    ctx = _context(
        compose_cfg,
        tmp_path,
        "mission.controller=policy",
        "mission.missions=1",
        "mission.time_limit_s=3",
        "mission.video=false",
        "mission.snapshots=false",
        results=results,
    )
    run_mission(ctx)
    (row,) = ctx.results.mission.info["missions"]
    assert not row["success"] and ("crashed" in row["reason"] or row["reason"] == "time limit")
    assert ctx.recorder.metrics[0][0]["mission/success_rate"] == 0.0
    assert set(ctx.results.mission.artifacts) == {"timeline", "summary"}


@pytest.mark.skipif(compiler() is None, reason="no C compiler")
def test_policy_h_flies_the_missions_the_torch_policy_flies(compose_cfg, tmp_path):
    shipped = load_policy(PACKAGED_POLICY)
    rows = {}
    for kind in ("policy", "policy_h"):
        results = StageResults(
            task=_task_result(load_scenario("paper_setting_b"), tmp_path / "task_dqn.pt"),
            motion=MotionOutput(policy=shipped),
        )
        ctx = _context(
            compose_cfg,
            tmp_path / kind,
            f"mission.controller={kind}",
            "mission.missions=1",
            "mission.time_limit_s=12",
            "mission.video=false",
            "mission.snapshots=false",
            results=results,
        )
        run_mission(ctx)
        rows[kind] = [
            {k: v for k, v in row.items() if k != "wall_s"}
            for row in ctx.results.mission.info["missions"]
        ]
    assert rows["policy_h"] == rows["policy"]  # the same flights, decision for decision
    assert all(row["steps"] > 0 for row in rows["policy"])
