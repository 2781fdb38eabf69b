"""PPO and SAC through rsl-rl's runners: each learns the toy task; logs through the writer hook."""

from __future__ import annotations

import tempfile

import pytest
import torch

from htamp.config.motion import PPOConfig
from htamp.learn.callback import StopWhen
from htamp.learn.rsl_runner import PPOLearner, RecorderLogWriter, SACLearner
from tests.learn.toy_vec_env import PointMassVecEnv, greedy_return


def test_writer_forwards_scalars_with_a_prefix() -> None:
    got = []
    RecorderLogWriter(
        log_dir="ignored", sink=lambda *a: got.append(a), prefix="hover/ppo"
    ).add_scalar("Loss/value", torch.tensor(2.5), 7)
    assert got == [("hover/ppo/Loss/value", 2.5, 7)]


def test_training_leaves_no_scratch_directory(tmp_path, monkeypatch) -> None:
    # rsl-rl's runner needs a log directory; it lives only as long as the training
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    learner = PPOLearner(PPOConfig(num_steps_per_env=4), [8], [8], None, 0.0)
    result = learner.train(
        PointMassVecEnv(8, 10, seed=0),
        max_episodes=8,
        metric_prefix="hover",
        callback=StopWhen(lambda _: False),
    )
    assert len(result.episode_returns) >= 8 and list(tmp_path.glob("htamp-*")) == []


@pytest.mark.slow
def test_ppo_learns_the_toy_task_and_carries_weights_over(capsys) -> None:
    torch.manual_seed(0)
    learner = PPOLearner(PPOConfig(), [32, 32], [32, 32], None, 0.0)
    logged: list[tuple[str, int]] = []
    result = learner.train(
        PointMassVecEnv(64, 50, seed=0),
        max_episodes=2500,
        metric_prefix="hover",
        callback=StopWhen(lambda _: False, lambda m, step: logged.append((next(iter(m)), step))),
    )
    after = greedy_return(PointMassVecEnv(256, 50, seed=1), learner.policy())
    print(
        f"ppo: greedy return {after:.1f} after {len(result.episode_returns)} episodes, {result.wall_s:.1f} s"
    )
    returns = [step for tag, step in logged if tag == "hover/train/episode_return"]
    assert after > 25.0 and len(result.episode_returns) >= 2500 and returns[:3] == [0, 1, 2]
    tags = {tag for tag, _ in logged}
    assert "hover/ppo/Loss/surrogate" in tags
    assert "hover/ppo/Training/mean_reward" in tags
    # a second stage starts from the first one's weights: its policy is as good before training more
    capsys.readouterr()
    stop = learner.train(
        PointMassVecEnv(64, 50, seed=2),
        max_episodes=10**6,
        metric_prefix="track",
        callback=StopWhen(lambda episodes: print(f"check after {episodes} episodes") is None),
        check_every=1,
    )
    assert stop.stopped_by == "threshold"
    # rsl-rl's own console output is kept away; the check's print reaches the caller
    assert capsys.readouterr().out == "check after 0 episodes\n"
    assert greedy_return(PointMassVecEnv(256, 50, seed=1), learner.policy()) > 25.0


@pytest.mark.slow
def test_sac_learns_the_toy_task_and_exports_its_squashed_mean() -> None:
    from htamp.config.motion import SACConfig

    torch.manual_seed(0)
    tags: set[str] = set()
    cfg = SACConfig(learning_starts=1000, batch_size=128, num_updates=2)
    learner = SACLearner(cfg, [32, 32], [32, 32], None, 0.0)
    idle = greedy_return(PointMassVecEnv(256, 50, seed=1), lambda obs: torch.zeros(len(obs), 1))
    told = StopWhen(lambda _: False, lambda metrics, _: tags.update(metrics))
    result = learner.train(
        PointMassVecEnv(64, 50, seed=0), max_episodes=600, metric_prefix="hover", callback=told
    )
    policy = learner.policy()
    after = greedy_return(PointMassVecEnv(256, 50, seed=1), policy)
    print(f"sac: greedy return {after:.1f} (no action: {idle:.1f}), {result.wall_s:.1f} s")
    assert after > 25.0 > idle and result.updates > 500
    assert {"hover/sac/Loss/critic", "hover/sac/Model/alpha"} <= tags
    # the exported actor is rsl-rl's deterministic action: tanh of the Gaussian's mean
    obs = torch.randn(32, 2)
    theirs = learner._mlp(obs)[..., 0, :].tanh()
    assert torch.allclose(policy.actor(obs), theirs, atol=1e-6)
