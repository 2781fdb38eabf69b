"""The gymnasium motion envs: API, reset options, reward and termination."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import htamp.envs  # noqa: F401  (registers the ids)
from htamp.config.motion_env import MotionEnvConfig, RewardConfig, TrackConfig
from htamp.envs.motion import QuadHover, QuadTrack

IDS = ["htamp/QuadHover-v0", "htamp/QuadTrack-v0"]


@pytest.fixture
def hover():
    env = QuadHover()
    yield env
    env.close()


@pytest.mark.filterwarnings("ignore:.*infinity")  # the error state is unbounded by design
@pytest.mark.parametrize("env_id", IDS)
def test_check_env_passes(env_id):
    env = gym.make(env_id)
    try:
        check_env(env.unwrapped, skip_render_check=True)
        obs, info = env.reset(seed=3)
        assert obs.shape == (12,) and obs.dtype == np.float32
        assert {"position", "target", "rpm", "collision"} <= set(info)
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        assert isinstance(reward, float) and {"position", "target", "rpm", "collision"} <= set(info)
    finally:
        env.close()


@pytest.mark.parametrize("cls", [QuadHover, QuadTrack])
def test_reset_options_place_robot_and_target_exactly(cls):
    env = cls()
    try:
        obs, info = env.reset(
            seed=0, options={"position": [0.1, -0.2, 1.1], "target": [0.5, 0.4, 2.0]}
        )
        np.testing.assert_array_equal(info["position"], [0.1, -0.2, 1.1])
        np.testing.assert_allclose(info["target"], [0.5, 0.4, 2.0], atol=1e-12)
        np.testing.assert_allclose(obs[:3], [0.4, 0.6, 0.9], atol=1e-6)
        # A level robot: the angle error is the target's attitude (level, or the circle's tilt).
        reference = env._task.target_att
        np.testing.assert_allclose(obs[3:6], 0.0 if reference is None else reference[0], atol=1e-6)
        assert (reference is None) == (cls is QuadHover)
    finally:
        env.close()


def test_same_seed_same_episode(hover):
    a, _ = hover.reset(seed=11)
    b, _ = hover.reset(seed=11)
    c, _ = hover.reset(seed=12)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)


def test_reward_grows_as_distance_shrinks(hover):
    rewards = []
    for d in (1.0, 0.5, 0.1, 0.0):
        hover.reset(options={"position": [0.0, 0.0, 1.5], "target": [d, 0.0, 1.5]})
        _, r, term, _, info = hover.step(np.zeros(4))
        assert not term and math.isclose(info["distance"], d, abs_tol=1e-6)
        rewards.append(r)
    assert all(r > 0 for r in rewards) and rewards == sorted(rewards)
    assert math.isclose(rewards[-1], 1.0, rel_tol=1e-6)  # distance_weight at d = 0
    assert math.isclose(rewards[0], 1.0 / (1.0 + 1.0 / 0.1), rel_tol=1e-4)


def test_precision_term_adds_a_sharper_distance_reward():
    cfg = MotionEnvConfig(
        reward=RewardConfig(distance_scale=0.3, precision_weight=2.0, precision_scale=0.05)
    )
    env = QuadHover(cfg)
    try:
        rewards = []
        for d in (1.0, 0.1, 0.0):
            env.reset(options={"position": [0.0, 0.0, 1.5], "target": [d, 0.0, 1.5]})
            _, r, _, _, info = env.step(np.zeros(4))
            d = info["distance"]
            assert math.isclose(
                r, 1.0 / (1.0 + d / 0.3) + 2.0 / (1.0 + d / 0.05), rel_tol=1e-4, abs_tol=1e-6
            )
            rewards.append(r)
        assert all(r > 0 for r in rewards) and rewards == sorted(rewards)
    finally:
        env.close()


def test_flip_ends_the_episode_with_the_crash_reward(hover):
    hover.reset(options={"position": [0.0, 0.0, 1.5], "target": [0.0, 0.0, 1.5]})
    for _ in range(48):
        _, r, terminated, truncated, info = hover.step(np.array([-1.0, -1.0, 1.0, 1.0]))
        if terminated:
            break
    assert terminated and not truncated and info["flipped"] and not info["out_of_bounds"]
    assert r == RewardConfig().crash_reward


def test_leaving_the_workspace_ends_the_episode(hover):
    hover.reset(options={"position": [0.0, 0.0, 0.1], "target": [0.0, 0.0, 1.5]})
    for _ in range(48):
        _, r, terminated, _, info = hover.step(-np.ones(4))  # falls through the floor
        if terminated:
            break
    assert terminated and info["out_of_bounds"] and not info["flipped"] and r < 0
    hover.reset(options={"position": [0.0, 0.0, 2.99], "target": [0.0, 0.0, 1.5]})
    for _ in range(10):
        _, r, terminated, _, info = hover.step(np.ones(4))  # climbs out of the top
        if terminated:
            break
    assert terminated and info["out_of_bounds"] and r == RewardConfig().crash_reward


def test_episode_truncates_at_its_length():
    env = QuadHover(MotionEnvConfig())
    try:
        env.reset(options={"position": [0.0, 0.0, 1.5], "target": [0.0, 0.0, 1.5]})
        assert env.max_episode_steps == 240  # 5 s at 48 Hz
        for k in range(env.max_episode_steps):
            _, _, terminated, truncated, _ = env.step(np.zeros(4))
            assert not terminated and truncated == (k == env.max_episode_steps - 1)
    finally:
        env.close()


def test_track_target_moves_on_the_circle_at_its_speed():
    cfg = MotionEnvConfig(track=TrackConfig(radius=1.0, speed=4.0, center=[0.0, 0.0, 1.5]))
    env = QuadTrack(cfg)
    try:
        _, info = env.reset(seed=0, options={"phase": 0.0})
        np.testing.assert_allclose(info["target"], [1.0, 0.0, 1.5], atol=1e-12)
        np.testing.assert_allclose(info["position"], info["target"])  # starts on the target
        targets = [info["target"]]
        for _ in range(12):
            obs, _, _, _, info = env.step(np.zeros(4))
            targets.append(info["target"])
        targets = np.array(targets)
        np.testing.assert_allclose(np.linalg.norm(targets[:, :2], axis=1), 1.0, atol=1e-12)
        dt = env.params.control_dt
        angle = np.unwrap(np.arctan2(targets[:, 1], targets[:, 0]))
        np.testing.assert_allclose(np.diff(angle), 4.0 * dt, atol=1e-12)  # counter-clockwise
        # the error state carries the target's velocity (4 m/s, tangent)
        assert math.isclose(float(np.linalg.norm(obs[6:9])), 4.0, rel_tol=1e-3)
    finally:
        env.close()


def test_render_rgb_array():
    env = QuadHover(render_mode="rgb_array")
    try:
        env.reset(seed=0)
        frame = env.render()
        assert frame.shape == (240, 320, 3) and frame.dtype == np.uint8
    finally:
        env.close()


def _track_task(track: TrackConfig, n: int):
    """A float64 torch-backend track runner of ``n`` robots: (task, quads, params)."""
    import dataclasses

    import torch

    from htamp.config.motion_env import MotionTask
    from htamp.config.robot import RobotConfig
    from htamp.config.sim import SimConfig
    from htamp.envs.array_kit import ArrayKit
    from htamp.envs.motion_task import MotionTaskRunner
    from htamp.sim.dynamics import TorchQuads
    from htamp.sim.params import QuadParams

    cfg = dataclasses.replace(MotionEnvConfig(), task=MotionTask.TRACK, track=track)
    params = QuadParams.from_config(RobotConfig(), SimConfig())
    quads = TorchQuads(params, n, "cpu", torch.float64)
    return (
        MotionTaskRunner(
            cfg, quads, ArrayKit(torch.Generator().manual_seed(0), "cpu", torch.float64)
        ),
        quads,
        params,
    )


def test_attitude_reference_tilts_the_target_by_its_acceleration():
    import torch

    task, quads, params = _track_task(
        TrackConfig(radius=1.25, speed=4.0, random_phase=False, attitude_reference=True), 3
    )
    task.reset(torch.arange(3), {"phase": [0.0, math.pi / 2, 1.0]})
    att0, rate0 = task.target_att.clone(), task.target_att_rate.clone()
    tilt = math.atan(
        4.0**2 / 1.25 / params.gravity
    )  # 52 deg: the thrust must bend towards the centre
    # At phase 0 the centre lies along -x: pitch back by the tilt; at 90 deg along -y: roll.
    assert att0[0].tolist() == pytest.approx([0.0, -tilt, 0.0], abs=1e-9)
    assert att0[1].tolist() == pytest.approx([tilt, 0.0, 0.0], abs=1e-9)
    obs = task.observe()  # a level robot sees the reference tilt as its attitude error
    assert obs[0, 3:6].tolist() == pytest.approx(att0[0].tolist(), abs=1e-6)
    task.step(torch.zeros(3, 4, dtype=torch.float64))
    finite = (task.target_att - att0) / params.control_dt
    assert torch.allclose(
        0.5 * (rate0 + task.target_att_rate), finite, atol=0.02
    )  # trapezoid vs exact
    assert rate0.abs().max() > 1.0  # the tilt direction turns with the target


@pytest.mark.parametrize("feedforward", [False, True])
def test_thrust_feedforward_holds_the_circle_with_zero_action(feedforward):
    import torch

    from htamp.sim.rotations import euler_to_quat

    task, quads, params = _track_task(
        TrackConfig(radius=1.25, speed=4.0, random_phase=False, thrust_feedforward=feedforward), 1
    )
    task.reset(torch.arange(1), {"phase": [0.0]})
    # Put the robot exactly on the target's state: its position, velocity and tilt.
    quads.reset(
        torch.arange(1),
        task.target_pos.clone(),
        euler_to_quat(task.target_att),
        task.target_vel.clone(),
        torch.zeros(1, 3, dtype=torch.float64),
    )
    before = quads.state().vel.clone()
    task.step(torch.zeros(1, 4, dtype=torch.float64))
    acc = ((quads.state().vel - before) / params.control_dt)[0]
    centripetal = 4.0**2 / 1.25  # 12.8 m/s^2 towards the centre, along -x at phase 0
    if feedforward:
        assert acc[0].item() == pytest.approx(-centripetal, rel=0.01)
        assert abs(acc[2].item()) < 0.05
        # Only the thrust along the body axis is fed forward: a level robot gets its weight.
        quads.reset(
            torch.arange(1),
            task.target_pos.clone(),
            euler_to_quat(task.target_att * 0.0),
            torch.zeros(1, 3, dtype=torch.float64),
            torch.zeros(1, 3, dtype=torch.float64),
        )
        ratio = (
            math.hypot(centripetal, params.gravity) / params.gravity
        )  # thrust / weight on the circle: 1.64
        level = (
            max(1.0, ratio * math.cos(math.atan(centripetal / params.gravity))) ** 0.5 - 1
        ) / params.action_range
        assert task.action_offset()[0, 0].item() == pytest.approx(level) and level < 0.01
    else:  # hover thrust along the tilted axis: too little to hold height or bend the path
        assert task.action_offset() == 0.0
        assert acc[2].item() < -3.0 and -acc[0].item() < 0.7 * centripetal


def test_the_error_integral_accumulates_clips_and_restarts_with_the_episode():
    """With ``observation.integral_limit`` the state has three more inputs: the position
    error integrated over the control steps, clipped per component, zero after a reset."""
    from htamp.config.motion_env import ObservationConfig

    cfg = MotionEnvConfig(observation=ObservationConfig(integral_limit=0.05))
    env = QuadHover(cfg)
    try:
        assert env.observation_space.shape == (15,)
        obs, _ = env.reset(
            seed=0, options={"position": [0.0, 0.0, 1.0], "target": [0.02, -0.5, 1.0]}
        )
        np.testing.assert_array_equal(obs[12:], 0.0)
        dt = env.params.control_dt
        total = np.zeros(3)
        for _ in range(3):
            obs, *_ = env.step(np.zeros(4, dtype=np.float32))
            total = np.clip(total + obs[:3] * dt, -0.05, 0.05)  # obs[:3]: the error after the step
        np.testing.assert_allclose(obs[12:], total, atol=1e-6)
        assert obs[13] == pytest.approx(-3 * 0.5 * dt, rel=1e-2) and 0 < obs[12] < 0.05
        for _ in range(20):
            obs, *_ = env.step(np.zeros(4, dtype=np.float32))
        assert obs[13] == pytest.approx(-0.05)  # clipped
        obs, _ = env.reset(seed=1)
        np.testing.assert_array_equal(obs[12:], 0.0)
    finally:
        env.close()


@pytest.mark.parametrize("backend", ["torch", "pybullet"])
def test_the_last_action_is_observed_and_restarts_with_the_episode(backend):
    """With ``observation.last_action`` the state ends in the previous step's four actions
    (zeros after a reset), on both backends and through a checkpoint."""
    import torch

    from htamp.config.motion_env import ObservationConfig
    from htamp.envs.vec_env import MotionVecEnv

    seen = ObservationConfig(integral_limit=0.05, last_action=True)
    cfg = MotionEnvConfig(observation=seen)
    env = MotionVecEnv(3, cfg, backend=backend, seed=0)
    obs = env.get_observations()["policy"]
    assert obs.shape == (3, 19) and seen.dim == 19
    torch.testing.assert_close(obs[:, 15:], torch.zeros(3, 4))
    actions = torch.tensor([[0.1, -0.2, 0.3, -0.4], [0.5, 0.0, -0.5, 0.2], [0.0, 0.0, 0.0, 1.0]])
    out, *_, extras = env.step(actions)
    torch.testing.assert_close(out["policy"][:, 15:].float(), actions)
    torch.testing.assert_close(extras["final_observation"][:, 15:].float(), actions)
    saved = env.state_dict()
    env.step(actions * 0.5)
    env.load_state_dict(saved)
    torch.testing.assert_close(env.get_observations()["policy"][:, 15:].float(), actions)
    env.reset()
    torch.testing.assert_close(env.get_observations()["policy"][:, 15:].float(), torch.zeros(3, 4))


def test_a_policy_files_inputs_say_what_it_observes():
    from htamp.config.motion_env import ObservationConfig

    for seen in (
        ObservationConfig(),
        ObservationConfig(integral_limit=0.03),
        ObservationConfig(last_action=True),
        ObservationConfig(integral_limit=0.05, last_action=True),
    ):
        scale = seen.input_scale([1.0] * 12)
        back = ObservationConfig.of_inputs(len(scale), scale)
        assert (back.dim, back.last_action) == (seen.dim, seen.last_action)
        assert back.integral_limit == pytest.approx(seen.integral_limit)
    with pytest.raises(ValueError, match="this one has 13 inputs"):
        ObservationConfig.of_inputs(13, [1.0] * 13)
