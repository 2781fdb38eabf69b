"""The robustness envelope: cases, controllers side by side, and what it measures."""

from __future__ import annotations

import dataclasses

import pytest

from htamp.config.mission import PidConfig
from htamp.config.motion import MotionEvalConfig
from htamp.config.motion_env import MotionEnvConfig
from htamp.config.robot import RobotConfig
from htamp.config.robustness import RobustnessConfig
from htamp.config.sim import SimConfig
from htamp.learn.policy import load_policy
from htamp.mission.controllers import PidController
from htamp.motion.evaluate import ControllerSpec
from htamp.motion.pretrained import PACKAGED_POLICY
from htamp.motion.robustness import cases, envelope
from htamp.sim.params import QuadParams

SMALL = RobustnessConfig(
    mass_error=[0.2],
    inertia_error=[],
    thrust_error=[0.1],
    motor_lag_s=[],
    latency_steps=[1],
    noise_scale=[1.0],
    draws=2,
    hover_episodes=12,
)


def test_cases_are_nominal_each_perturbation_alone_then_all_drawn_together() -> None:
    robot, sim = RobotConfig(), SimConfig()
    made = list(cases(SMALL, robot, sim, seed=0))
    assert [c.name for c in made] == [
        "nominal",
        "mass_error_0.2",
        "thrust_error_0.1",
        "latency_steps_1",
        "noise_scale_1",
        "all",
    ]
    ((_, frame),) = made[1].airframes
    assert frame.airframe.mass_error == 0.2 and frame.airframe.thrust_error == 0.0
    drawn = made[-1].airframes
    assert len(drawn) == 2 and drawn[0][1].airframe != drawn[1][1].airframe
    for r, s in drawn:
        a = s.airframe
        assert abs(a.mass_error) <= 0.2 and abs(a.thrust_error) <= 0.1 and a.latency_steps == 1
        assert a.position_noise_m == pytest.approx(0.01) and 0 <= r.motor_time_constant <= 0.05
    again = list(cases(SMALL, robot, sim, seed=0))[-1].airframes
    assert again == drawn  # seeded


def test_the_envelope_flies_each_case_for_each_controller() -> None:
    policy = load_policy(PACKAGED_POLICY)
    robot, sim = RobotConfig(), SimConfig()
    params = QuadParams.from_config(robot, sim)
    pid = ControllerSpec(lambda n: PidController(params, PidConfig(), n), "pid")
    env = MotionEnvConfig(observation=policy.observation)
    eval_cfg = dataclasses.replace(MotionEvalConfig(), track_phases=1, extra_track_speeds=[])
    rows = envelope(SMALL, {"policy": policy, "pid": pid}, env, robot, sim, eval_cfg, seed=0)
    by = {(r["case"], r["controller"]): r for r in rows}
    assert len(rows) == 12 and {c for c, _ in by} >= {"nominal", "all"}
    assert by["nominal", "policy"]["hover_success_rate"] >= 0.9
    # one control step of latency is more than the shipped policy, trained without it, takes
    assert by["latency_steps_1", "policy"]["hover_success_rate"] < 0.5
    assert by["noise_scale_1", "policy"]["hover_success_rate"] >= 0.9  # the cited noise is not
