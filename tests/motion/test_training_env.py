"""The training environment: reward shaping, payload randomisation, rehearsal and speed mixes."""

from __future__ import annotations

import pytest
import torch

from htamp.config.motion import MotionConfig, RandomizationConfig, ShapingConfig
from htamp.config.motion_env import MotionEnvConfig
from htamp.config.robot import RobotConfig
from htamp.config.sim import SimConfig
from htamp.envs.vec_env import MotionVecEnv
from htamp.motion.concat_env import ConcatEnv
from htamp.motion.training_env import (
    TrainingEnv,
    make_training_env,
    shaping_penalty,
    stage_env_config,
)


def test_shaping_penalty_formula_and_caps() -> None:
    cfg = ShapingConfig(
        angle_weight=1.0,
        rate_weight=0.1,
        rate_cap=2.0,
        velocity_weight=0.01,
        velocity_cap=3.0,
        action_weight=0.5,
    )
    obs = torch.zeros(2, 12)
    obs[0, 3:6] = torch.tensor([0.1, 0.2, 0.3])  # angles: 0.14 rad^2
    obs[0, 9:12] = 1.0  # rates: 3 (rad/s)^2, under the cap of 4
    obs[1, 6:9] = 10.0  # velocity: 300 (m/s)^2, capped at 9
    obs[1, 9] = 5.0  # rates: 25, capped at 4
    action = torch.tensor([[0.0] * 4, [1.0] * 4])
    expected = torch.tensor([0.14 + 0.3, 0.4 + 0.09 + 2.0])
    assert torch.allclose(shaping_penalty(cfg, obs, action), expected)


def test_training_env_shapes_rewards_but_not_crashes_and_redraws_payloads() -> None:
    torch.manual_seed(0)
    # the paper's environment: its reward is the distance term alone
    base = MotionVecEnv(64, stage_env_config(MotionEnvConfig(), "htamp/QuadHover-v0"), seed=1)
    env = TrainingEnv(base, ShapingConfig(), RandomizationConfig(payload_kg=[0.001, 0.004]), seed=0)
    first = base.quads.payload.clone()
    assert ((first >= 0.001) & (first <= 0.004)).all() and first.std() > 0
    actions = torch.rand(64, 4) * 2 - 1
    _, reward, done, extras = env.step(actions)
    # a level robot at rest with a random action: the env's reward of this first step is
    # 1 / (1 + d / 0.3) for the distance d reached; shaping took the penalty off it
    penalty = shaping_penalty(env.shaping, extras["final_observation"], actions)
    distance = extras["final_observation"][:, :3].norm(dim=-1)
    unshaped = base.cfg.reward.distance_weight / (1 + distance / base.cfg.reward.distance_scale)
    crashed = extras["terminated"]
    assert torch.allclose(reward[~crashed], (unshaped - penalty)[~crashed], atol=1e-5)
    assert torch.all(reward[crashed] == base.cfg.reward.crash_reward) and (penalty > 0).all()
    for _ in range(40):  # violent random actions crash robots; each crash redraws a payload
        _, _, done, _ = env.step(torch.rand(64, 4) * 2 - 1)
    assert not torch.equal(base.quads.payload, first)
    with pytest.raises(ValueError, match=r"payload_kg.*torch"):
        TrainingEnv(
            MotionVecEnv(2, backend="pybullet"),
            ShapingConfig(),
            RandomizationConfig(payload_kg=[0.0, 0.005]),
        )


def test_training_env_redraws_aerodynamic_factors_per_episode() -> None:
    sim = SimConfig(ground_effect=True, rotor_drag=True)
    cfg = stage_env_config(MotionConfig().env, "htamp/QuadHover-v0")
    base = MotionVecEnv(64, cfg, sim=sim, seed=1)
    randomize = RandomizationConfig(payload_kg=[0.0, 0.0], aero_scale=[0.5, 1.5])
    env = TrainingEnv(base, ShapingConfig(), randomize, seed=0)
    first = base.quads.aero_scale.clone()
    assert ((first >= 0.5) & (first <= 1.5)).all() and first.std() > 0.1
    for _ in range(40):
        env.step(torch.rand(64, 4) * 2 - 1)
    assert not torch.equal(base.quads.aero_scale, first)
    with pytest.raises(ValueError, match=r"aero_scale.*torch"):
        TrainingEnv(
            MotionVecEnv(2, backend="pybullet"),
            ShapingConfig(),
            RandomizationConfig(payload_kg=[0.0, 0.0], aero_scale=[0.8, 1.2]),
        )


def test_rehearsal_and_speed_mix_split_the_robots() -> None:
    motion = MotionConfig(num_envs=40)
    hover = stage_env_config(motion.env, "htamp/QuadHover-v0")
    track = stage_env_config(motion.env, "htamp/QuadTrack-v0")
    env = make_training_env(
        motion,
        track,
        RobotConfig(),
        SimConfig(),
        rehearse=hover,
        rehearsal=0.25,
        speeds=[1.0, 2.0, 3.0],
    )
    assert isinstance(env, ConcatEnv) and env.sizes == [10, 10, 10, 10] and env.num_envs == 40
    speeds = [part.env.cfg.track.speed for part in env.envs[:3]]
    assert speeds == [1.0, 2.0, 3.0] and env.envs[3].env.cfg.task.value == "hover"
    obs, reward, done, extras = env.step(torch.zeros(40, 4))
    # twelve states and the three-axis error integral
    assert obs["policy"].shape == (40, 15) and reward.shape == done.shape == (40,)
    assert extras["final_observation"].shape == (40, 15)
    env.episode_length_buf = torch.full((40,), 10_000)
    assert (env.episode_length_buf < env.max_episode_length).all()
    single = make_training_env(motion, hover, RobotConfig(), SimConfig())
    assert isinstance(single, TrainingEnv) and single.num_envs == 40
