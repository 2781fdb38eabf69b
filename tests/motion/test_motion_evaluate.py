"""The evaluation protocol of docs/architecture.md section 4, checked with policies whose
outcome is known."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from htamp.config.motion import MotionEvalConfig
from htamp.config.motion_env import HoverConfig, MotionEnvConfig
from htamp.config.robot import RobotConfig
from htamp.config.sim import SimConfig
from htamp.envs.array_kit import ArrayKit
from htamp.envs.motion_task import MotionTaskRunner
from htamp.motion.evaluate import evaluate_hover, evaluate_hovers, evaluate_track, track_steps
from htamp.sim.bullet import connect_direct, disconnect
from htamp.sim.params import QuadParams
from htamp.sim.pybullet_quad import PyBulletQuads


def _zero(obs):
    return obs[:, :4] * 0.0  # hover speed on every rotor: a level robot at rest stays put


def _tight_hover(margin: float = 1.45) -> MotionEnvConfig:
    # starts and targets in a 10 cm box in the middle of the 3 m workspace
    return MotionEnvConfig(hover=HoverConfig(start_margin=margin, target_margin=margin))


@pytest.mark.parametrize("backend", ["pybullet", "torch"])
def test_hover_success_is_the_fraction_that_holds_within_the_radius(backend: str) -> None:
    env, cfg = _tight_hover(), MotionEvalConfig(hover_episodes=64, seed=3)
    res = evaluate_hover(_zero, env, RobotConfig(), SimConfig(), cfg, backend=backend)
    # the same draws as the evaluation makes (PyBullet: numpy generator of the eval seed)
    if backend == "pybullet":
        client = connect_direct(SimConfig())
        try:
            quads = PyBulletQuads(
                QuadParams.from_config(RobotConfig(), SimConfig()), RobotConfig(), client, 64
            )
            task = MotionTaskRunner(env, quads, ArrayKit(np.random.default_rng(3)))
            task.reset(np.arange(64))
            start_error = np.linalg.norm(task.target_pos - quads.state().pos, axis=-1)
        finally:
            disconnect(client)
        assert res.success_rate == pytest.approx(np.mean(start_error <= 0.10))
        assert res.final_error_m == pytest.approx(np.mean(start_error), abs=1e-4)
    assert 0.2 < res.success_rate < 1.0 and res.crash_rate == 0.0 and res.episodes == 64


def test_a_payload_pulls_a_hover_speed_robot_down_and_out_of_the_radius() -> None:
    env, cfg = _tight_hover(), MotionEvalConfig(hover_episodes=16)
    res = evaluate_hover(_zero, env, RobotConfig(), SimConfig(), cfg, payload_kg=0.005)
    # 5 g on 27 g at hover thrust: a = -0.16 g, 0.5 a t^2 ~ 20 m in 5 s: out of the workspace
    assert res.success_rate == 0.0 and res.crash_rate == 1.0 and res.payload_kg == 0.005


def test_track_rmse_of_a_robot_left_behind_is_the_chord_length() -> None:
    env, cfg = MotionEnvConfig(), MotionEvalConfig()
    res = evaluate_track(_zero, env, RobotConfig(), SimConfig(), cfg, phases=[0.0, math.pi])
    dt = QuadParams.from_config(RobotConfig(), SimConfig()).control_dt
    first, length = track_steps(env, cfg, dt)
    assert (first, length) == (48, 75) and res.window == (49, 124)
    # the robot hovers where the target started; the target is omega t further on the circle
    omega, r = env.track.speed / env.track.radius, env.track.radius
    t = np.arange(res.window[0], res.window[1]) * dt
    expected = math.sqrt(np.mean((2 * r * np.sin(omega * t / 2)) ** 2))
    assert res.rmse_m == pytest.approx([expected, expected], rel=1e-4)
    assert res.crashed == [False, False] and res.positions.shape == (124, 2, 3)
    assert np.allclose(res.positions[:, 1, :2], [-1.0, 0.0], atol=1e-4)  # robot 2 half a lap on
    slow = dataclasses.replace(env, track=dataclasses.replace(env.track, speed=2.0))
    assert (
        track_steps(slow, cfg, dt)[1] == 151
    )  # a lap of pi/2 s at 48 Hz is 75.4 steps, at 2 m/s 150.8


def test_settling_time_is_when_the_error_last_leaves_the_radius() -> None:
    from htamp.motion.evaluate import TrackResult

    dt = 0.02
    errors = np.array([0.0, 0.5, 0.2, 0.05, 0.12, 0.05, 0.0])  # out last at step 4
    targets = np.zeros((7, 3, 3))
    positions = targets.copy()
    positions[:, 0, 0] = errors
    positions[:, 1, 1] = errors
    positions[:, 2, 2] = 0.01  # always within
    res = TrackResult([0.0] * 3, [False, True, False], positions, targets, (1, 7), dt)
    assert res.settle_s(0.10) == pytest.approx([5 * dt, 6 * dt, 0.0])  # crashed: the flight
    assert res.settle_s(0.15) == pytest.approx([3 * dt, 6 * dt, 0.0])
    # a real flight: a robot left behind by its target never settles
    env, cfg = MotionEnvConfig(), MotionEvalConfig()
    behind = evaluate_track(_zero, env, RobotConfig(), SimConfig(), cfg)
    assert behind.settle_s(0.10) == pytest.approx([(len(behind.positions) - 1) * behind.control_dt])


def test_report_flies_the_contract_robot_among_robots_around_the_circle() -> None:
    from htamp.motion.evaluate import circle_phases
    from htamp.motion.report import TRACK_RMSE, TRACK_RMSE_PHASES, TRACK_SETTLE, evaluate_policy

    assert circle_phases(4) == pytest.approx([0.0, math.pi / 2, math.pi, 1.5 * math.pi])
    env = MotionEnvConfig()
    cfg = MotionEvalConfig(hover_episodes=2, track_phases=4, pair=False, extra_track_speeds=[])

    def leans_on_x(
        obs,
    ):  # rotors 0 and 1 a little faster: it drifts one way, whatever the target does
        out = obs[:, :4] * 0.0
        out[:, :2] = 0.05
        return out

    report = evaluate_policy(leans_on_x, env, RobotConfig(), SimConfig(), cfg)
    alone = evaluate_track(leans_on_x, env, RobotConfig(), SimConfig(), cfg)
    assert report.track.rmse_m[0] == pytest.approx(
        alone.rmse_m[0], abs=1e-9
    )  # robot 0 starts at angle 0
    assert report.metrics[TRACK_RMSE] == report.track.rmse_m[0]
    assert report.metrics[TRACK_RMSE_PHASES] == pytest.approx(report.track.mean_rmse_m)
    assert report.metrics[TRACK_SETTLE] == np.median(report.track.settle_s(cfg.success_radius))
    assert (
        len(report.track.rmse_m) == 4 and max(report.track.rmse_m) - min(report.track.rmse_m) > 0.01
    )
    with pytest.raises(ValueError, match="motion.eval.track_phases"):
        MotionEvalConfig(track_phases=0)


def test_the_hover_error_score_is_the_final_distance_and_inf_below_the_floor() -> None:
    from htamp.config.motion import MotionConfig
    from htamp.motion.train import hover_error_score

    env, robot, sim = _tight_hover(), RobotConfig(), SimConfig()
    quick = MotionEvalConfig(
        promotion_episodes=64, promote_with_payload=False, track_hover_floor=0.0
    )
    score = hover_error_score(_zero, env, robot, sim, MotionConfig(eval=quick), seed=3)
    direct = evaluate_hover(_zero, env, robot, sim, quick, backend="torch", episodes=64, seed=3)
    assert score == direct.final_error_m and 0.0 < score < 0.15  # a robot at rest stays put
    # with the 5 g payload the zero policy falls out of the workspace: below the floor
    floor = dataclasses.replace(quick, promote_with_payload=True, track_hover_floor=0.5)
    assert hover_error_score(_zero, env, robot, sim, MotionConfig(eval=floor), seed=3) == math.inf


def test_hovers_with_and_without_a_payload_fly_in_one_batch_from_the_same_starts() -> None:
    env, robot, sim, cfg = _tight_hover(), RobotConfig(), SimConfig(), MotionEvalConfig()
    payloads = [0.0, 0.005, 0.0]
    batch = evaluate_hovers(_zero, env, robot, sim, cfg, payloads, episodes=16, backend="torch")
    alone = [
        evaluate_hover(_zero, env, robot, sim, cfg, payload_kg=kg, episodes=16, backend="torch")
        for kg in payloads
    ]
    assert [r.payload_kg for r in batch] == payloads
    for together, single in zip(batch, alone, strict=True):
        assert together.success_rate == single.success_rate
        assert together.crash_rate == single.crash_rate
        assert together.final_error_m == pytest.approx(single.final_error_m, rel=1e-6)
    assert batch[0] == batch[2] and batch[1].crash_rate > batch[0].crash_rate


def test_checks_on_drawn_airframes_fly_the_drawn_robots_and_leave_the_payload_to_the_check():
    from htamp.config.motion import RandomizationConfig

    env, robot, sim, cfg = _tight_hover(), RobotConfig(), SimConfig(), MotionEvalConfig()

    def fly(randomize):
        return evaluate_hovers(
            _zero, env, robot, sim, cfg, [0.0], episodes=16, backend="torch", randomize=randomize
        )[0]

    nominal = fly(None)
    assert fly(RandomizationConfig()) == nominal  # only the payload drawn: the check's own
    heavy = RandomizationConfig(mass_scale=[1.2, 1.3], latency_steps=[0, 1])
    assert fly(heavy) == fly(heavy)  # seeded
    assert fly(heavy).final_error_m > nominal.final_error_m + 0.05  # a heavier robot sinks


@pytest.mark.parametrize("backend", ["torch", "pybullet"])
def test_a_diverging_robot_is_a_failure_with_a_finite_error(backend: str) -> None:
    def diverge(obs):
        return obs[:, :4] * math.nan  # rotor speeds that are not numbers

    env = _tight_hover()
    hover = evaluate_hover(
        diverge, env, RobotConfig(), SimConfig(), MotionEvalConfig(), episodes=4, backend=backend
    )
    diagonal = float(np.linalg.norm(env.termination.workspace_size))
    assert hover.success_rate == 0.0 and hover.crash_rate == 1.0
    assert math.isfinite(hover.final_error_m) and hover.final_error_m <= diagonal
    track = evaluate_track(
        diverge, env, RobotConfig(), SimConfig(), MotionEvalConfig(), phases=[0.0], backend=backend
    )
    assert all(math.isfinite(r) for r in track.rmse_m) and track.crashed == [True]
