"""The rsl-rl VecEnv over N robots, both backends."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from rsl_rl.env import VecEnv
from tensordict import TensorDict

from htamp.config.motion_env import HoverConfig, MotionEnvConfig, MotionTask
from htamp.envs.motion import QuadTrack
from htamp.envs.vec_env import MotionVecEnv

BACKENDS = ["torch", "pybullet"]


@pytest.fixture(params=BACKENDS)
def vec(request):
    env = MotionVecEnv(8, backend=request.param, seed=1)
    yield env
    env.close()


def test_contract_shapes_and_types(vec):
    assert isinstance(vec, VecEnv) and vec.num_envs == 8 and vec.num_actions == 4
    assert vec.max_episode_length == 240
    obs = vec.get_observations()
    assert isinstance(obs, TensorDict) and obs["policy"].shape == (8, 12)
    assert obs["policy"].dtype == torch.float32
    obs, rew, dones, extras = vec.step(torch.zeros(8, 4))
    assert rew.shape == (8,) and dones.shape == (8,) and extras["time_outs"].shape == (8,)
    assert extras["final_observation"].shape == (8, 12)
    assert set(extras["log"]) == {"/motion/distance_m", "/motion/crash_rate"}
    assert torch.equal(vec.episode_length_buf, torch.ones(8, dtype=vec.episode_length_buf.dtype))


def test_done_robots_are_reset_and_time_outs_reported(vec):
    vec.episode_length_buf = torch.full((8,), vec.max_episode_length - 1)
    vec.episode_length_buf[:4] = 0
    _, _, dones, extras = vec.step(torch.zeros(8, 4))
    assert dones[4:].all() and not dones[:4].any()
    assert torch.equal(extras["time_outs"], dones)
    assert (vec.episode_length_buf[4:] == 0).all() and (vec.episode_length_buf[:4] == 1).all()


def test_crashes_terminate_and_reset():
    env = MotionVecEnv(
        4, backend="torch", cfg=MotionEnvConfig(hover=HoverConfig(start_margin=0.05))
    )
    actions = torch.tensor([[-1.0, -1.0, 1.0, 1.0]] * 4)
    crashed = torch.zeros(4, dtype=torch.bool)
    for _ in range(48):
        _, rew, dones, extras = env.step(actions)
        crashed |= extras["terminated"]
        assert (rew[extras["terminated"]] == env.cfg.reward.crash_reward).all()
        assert not (extras["time_outs"].bool() & extras["terminated"]).any()
    assert crashed.all()


def test_backends_agree_and_match_the_gymnasium_env():
    cfg = MotionEnvConfig(task=MotionTask.TRACK)
    options = {"position": [[0.2, 0.1, 1.2]], "target": [[0.9, -0.3, 1.6]], "phase": [0.3]}
    envs = [MotionVecEnv(1, cfg, backend=b) for b in BACKENDS]
    gym_env = QuadTrack(cfg)
    try:
        gym_obs, _ = gym_env.reset(options={k: v[0] for k, v in options.items()})
        obs = [e.reset(options)["policy"] for e in envs]
        rng = np.random.default_rng(0)
        for _ in range(24):
            a = rng.uniform(-0.05, 0.05, (1, 4))
            obs = [e.step(torch.as_tensor(a, dtype=torch.float32))[0]["policy"] for e in envs]
            gym_obs, *_ = gym_env.step(a[0])
        torch.testing.assert_close(obs[0], obs[1], atol=1e-4, rtol=0)
        np.testing.assert_allclose(obs[1][0].numpy(), gym_obs, atol=1e-5)
    finally:
        gym_env.close()
        for e in envs:
            e.close()


def test_rsl_rl_ppo_runs_on_it():
    from rsl_rl.runners import OnPolicyRunner

    env = MotionVecEnv(16, backend="torch")
    train_cfg = {
        "num_steps_per_env": 8,
        "save_interval": 1000,
        "obs_groups": {"actor": ["policy"], "critic": ["policy"]},
        "algorithm": {"class_name": "PPO", "num_learning_epochs": 1, "num_mini_batches": 2},
        "actor": {
            "class_name": "MLPModel",
            "hidden_dims": [16, 16],
            "distribution_cfg": {"class_name": "GaussianDistribution", "init_std": 0.3},
        },
        "critic": {"class_name": "MLPModel", "hidden_dims": [16, 16]},
    }
    runner = OnPolicyRunner(env, train_cfg, log_dir=None)
    runner.learn(num_learning_iterations=2, init_at_random_ep_len=True)
    assert runner.current_learning_iteration == 1


def test_randomised_episode_lengths_keep_track_targets_in_place():
    env = MotionVecEnv(4, MotionEnvConfig(task=MotionTask.TRACK), backend="torch")
    before = env.task.target_pos.clone()
    env.episode_length_buf = torch.tensor([0, 10, 100, 200])
    torch.testing.assert_close(env.task.target_pos, before, atol=1e-5, rtol=0)
    assert env.episode_length_buf.tolist() == [0, 10, 100, 200]


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_restored_state_repeats_the_next_steps(backend):
    """Saved mid-flight (through torch's weights-only loading, as a checkpoint is) and
    restored into a freshly built env: the same actions give the same observations,
    rewards, resets and new draws, bit for bit (PyBullet too), as the env that was never stopped."""
    import io

    cfg = MotionEnvConfig(task=MotionTask.TRACK)
    gen = torch.Generator().manual_seed(0)
    actions = [torch.rand(6, 4, generator=gen) * 2 - 1 for _ in range(60)]
    env = MotionVecEnv(6, cfg, backend=backend, seed=2)
    for a in actions[:20]:
        env.step(a)
    buf = io.BytesIO()
    torch.save(env.state_dict(), buf)
    buf.seek(0)
    saved = torch.load(buf, weights_only=True)
    later = [env.step(a) for a in actions[20:]]
    assert any(bool(step[2].any()) for step in later)  # some robot crashed and was redrawn
    env.close()
    fresh = MotionVecEnv(6, cfg, backend=backend, seed=9)
    fresh.load_state_dict(saved)
    again = [fresh.step(a) for a in actions[20:]]
    fresh.close()
    for (obs, rew, done, _), (obs2, rew2, done2, _) in zip(later, again, strict=True):
        assert torch.equal(done, done2) and torch.equal(rew2, rew)
        assert torch.equal(obs2["policy"], obs["policy"])
