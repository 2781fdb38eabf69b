"""The ``motion`` stage end to end on a toy budget: MLflow metrics, artifacts, reloading."""

from __future__ import annotations

import tempfile
from pathlib import Path

import pytest
import torch
import yaml
from mlflow.tracking import MlflowClient

from htamp.cli import CONF_DIR
from htamp.learn.policy import load_policy
from htamp.motion.pretrained import resolve_pretrained
from htamp.pipeline.runner import run_invocation

# The default curriculum's stages between hover and track (its speed ramp), each given a toy budget.
RAMP = [
    s["name"]
    for s in yaml.safe_load((CONF_DIR / "curriculum" / "hover_track.yaml").read_text())["stages"]
][1:-1]
TINY = [
    "stages=[motion]",
    "motion.num_envs=32",
    "curriculum.budgets.hover=40",
    "curriculum.budgets.track=40",
    *[f"+curriculum.budgets.{name}=8" for name in RAMP],
    "motion.off_policy.learning_starts=256",
    "motion.off_policy.batch_size=64",
    "motion.off_policy.updates_per_step=1",
    "motion.eval.hover_episodes=8",
    "motion.eval.promotion_episodes=8",
]
DESIGN_METRICS = {
    "hover/train/episode_return",
    "hover/eval/success_rate",
    "hover/eval/final_error_m",
    "track/train/episode_return",
    "track/eval/rmse_m",
    "track/eval/rmse_hover_only_m",
    "motion/train/wall_s",
    "motion/train/env_steps",
}


@pytest.fixture
def store(tmp_path: Path, monkeypatch) -> Path:
    monkeypatch.chdir(tmp_path)
    return tmp_path / "outputs" / "mlflow.db"


def _runs(store: Path) -> dict[str, object]:
    client = MlflowClient(f"sqlite:///{store}")
    runs = [r for e in client.search_experiments() for r in client.search_runs([e.experiment_id])]
    return {r.data.tags["htamp.stage"]: r for r in runs}


def _assert_stage_seconds_and_memory(metrics: dict[str, float]) -> None:
    """Each curriculum stage's seconds, which add up to the whole curriculum's; the peak memory."""
    stage_walls = [metrics[f"{name}/train/wall_s"] for name in ("hover", *RAMP, "track")]
    assert min(stage_walls) > 0
    assert sum(stage_walls) == pytest.approx(metrics["motion/train/wall_s"])
    assert metrics["motion/peak_rss_mb"] > 100  # torch alone takes more


@pytest.mark.slow
def test_motion_stage_records_and_reloads(compose_cfg, store: Path, tmp_path, monkeypatch) -> None:
    scratch = tmp_path / "scratch"
    scratch.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(scratch))
    results = run_invocation(compose_cfg(*TINY)).results
    motion = results.motion
    client = MlflowClient(f"sqlite:///{store}")
    runs = _runs(store)
    child, parent = runs["motion"], runs["pipeline"]
    assert child.info.status == "FINISHED"
    assert set(child.data.metrics) >= DESIGN_METRICS
    _assert_stage_seconds_and_memory(child.data.metrics)
    assert set(motion.metrics) >= {
        "hover/eval/payload_success_rate",
        "track/eval/pair_rmse_m",
        "track/eval/settle_s",
        "baseline/geometric/track/eval/settle_s",
    }
    history = client.get_metric_history(child.info.run_id, "hover/train/episode_return")
    assert len(history) >= 40 and sorted(m.step for m in history)[:3] == [
        0,
        1,
        2,
    ]  # one value per episode
    assert child.data.tags["motion.hover.promoted_by"] in ("threshold", "budget")
    assert child.data.tags["motion.track.promoted_by"] in ("threshold", "budget")
    artifacts = {a.path for a in client.list_artifacts(child.info.run_id)}
    assert {
        "policy.pt",
        "motion_metrics.json",
        "fig4_learning_curves.png",
        "fig5_tracking.png",
        "fig5_tracking_error.png",
        "fig6_two_quadrotors.png",
        "checkpoints",
    } <= artifacts
    assert {a.path for a in client.list_artifacts(child.info.run_id, "checkpoints")} == {
        f"checkpoints/{name}.pt" for name in ("hover", *RAMP, "track")
    }
    # the policy comes back from the file, from the stage run and from the invocation run
    saved = load_policy(motion.artifacts["policy"])
    assert (
        set(saved.stages) == {"hover", *RAMP, "track"} and saved.meta["metrics"] == motion.metrics
    )
    obs = torch.randn(5, saved.spec["obs_dim"])  # 15: the default curriculum's integral
    for run_id in (child.info.run_id, parent.info.run_id):
        loaded, source = resolve_pretrained(run_id, f"sqlite:///{store}")
        assert source == f"mlflow-run:{run_id}" and torch.equal(loaded(obs), saved(obs))
        assert torch.equal(loaded.stage("hover")(obs), saved.stage("hover")(obs))
    # a policy downloaded from a run leaves no copy behind
    assert list(scratch.glob("htamp-*")) == []
    # a pretrained run trains nothing but evaluates, logs and plots the same policy
    again = run_invocation(
        compose_cfg(*TINY, f"motion.pretrained={child.info.run_id}")
    ).results.motion
    assert again.metrics == motion.metrics  # same policy, same seeded evaluation
    newest = max(
        (
            r
            for r in client.search_runs([child.info.experiment_id])
            if r.data.tags["htamp.stage"] == "motion"
        ),
        key=lambda r: r.info.start_time,
    )
    assert (
        "hover/train/episode_return" not in newest.data.metrics
        and "track/eval/rmse_m" in newest.data.metrics
    )
    assert newest.data.tags["motion.source"] == f"mlflow-run:{child.info.run_id}"
    assert "fig4_learning_curves.png" in {a.path for a in client.list_artifacts(newest.info.run_id)}


def test_bad_pretrained_value_is_one_line(compose_cfg, store: Path) -> None:
    from htamp.pipeline.context import UserError

    with pytest.raises(UserError, match="neither 'package', a policy file"):
        run_invocation(compose_cfg(*TINY, "motion.pretrained=nonsense"))
    with pytest.raises(UserError, match="no MLflow run"):
        run_invocation(compose_cfg(*TINY, "motion.pretrained=" + "0" * 32))


@pytest.mark.slow
@pytest.mark.parametrize(
    ("algo", "output", "extra"),
    [
        ("ppo", "clip", "motion.ppo.num_steps_per_env=8"),
        ("sac", "tanh", "motion.sac.learning_starts=512"),
    ],
)
def test_rsl_rl_algorithms_run_through_the_same_stage(
    compose_cfg, store: Path, algo: str, output: str, extra: str
) -> None:
    motion = run_invocation(compose_cfg(*TINY, f"motion={algo}", extra)).results.motion
    assert motion.policy.spec["algo"] == algo and motion.policy.spec["output"] == output
    child = _runs(store)["motion"]
    assert set(child.data.metrics) >= DESIGN_METRICS
    _assert_stage_seconds_and_memory(child.data.metrics)
    assert any(
        k.startswith(f"hover/{algo}/") for k in child.data.metrics
    )  # rsl-rl's own scalars, via its writer


def test_packaged_policy_is_evaluated_without_training(compose_cfg, store: Path) -> None:
    import json

    from htamp.motion.pretrained import PACKAGED_POLICY

    shipped = json.loads(PACKAGED_POLICY.with_suffix(".json").read_text())
    assert {"metrics", "train", "config", "regenerate"} <= set(shipped)
    motion = run_invocation(
        compose_cfg(
            "stages=[motion]",
            "motion=pretrained",
            "motion.eval.hover_episodes=8",
            "motion.eval.extra_track_speeds=[]",
        )
    ).results.motion
    assert (
        set(motion.policy.stages) == set(shipped["stages"])
        and motion.info["train"]["source"] == "package:motion_policy.pt"
    )
    child = _runs(store)["motion"]
    assert child.data.tags["motion.source"] == "package:motion_policy.pt"
    assert (
        "hover/train/episode_return" not in child.data.metrics
        and "track/eval/rmse_hover_only_m" in child.data.metrics
    )
