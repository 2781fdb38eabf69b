"""Where the mission's policies come from: the motion policy flies on its own observation
settings, and the task table follows the task config."""

from __future__ import annotations

import pytest

from htamp.config.mission import ControllerKind, MissionConfig
from htamp.config.robot import RobotConfig
from htamp.config.sim import SimConfig
from htamp.config.task import TaskConfig, TaskRewardConfig
from htamp.learn.policy import MotionPolicy, build_actor
from htamp.mission.policies import MissingPolicyError, make_controller, task_table
from htamp.sim.params import QuadParams
from tests.mission.helpers import load_scenario

PARAMS = QuadParams.from_config(RobotConfig(), SimConfig())
POLICY = MissionConfig(controller=ControllerKind.policy)


def _policy(obs_dim: int, meta: dict) -> MotionPolicy:
    scale = [1.0] * 12 + [1 / 0.1] * (obs_dim - 12)
    return MotionPolicy.from_actor(build_actor(obs_dim, 4, [8], scale, 1.0), "ddpg", meta)


def test_the_controller_flies_on_the_observation_the_policy_was_trained_on() -> None:
    trained = {"min_cos_pitch": 0.2, "scale": [1.0] * 12}  # an older file's keys are ignored
    meta = {"config": {"motion": {"env": {"observation": trained}}}}
    ctrl = make_controller(POLICY, PARAMS, 2, _policy(15, meta))
    assert ctrl.observation.min_cos_pitch == 0.2
    assert ctrl.observation.integral_limit == pytest.approx(0.1)
    assert make_controller(POLICY, PARAMS, 2, _policy(12, {})).observation.integral_limit == 0.0


def test_no_motion_policy_says_how_to_get_one() -> None:
    with pytest.raises(MissingPolicyError, match=r"motion\.pretrained=.*mission\.controller=pid"):
        make_controller(POLICY, PARAMS, 2, None)


def test_the_task_table_uses_the_configured_rewards_and_state_limit() -> None:
    scenario = load_scenario("paper_setting_a")
    rewards = TaskRewardConfig(step=-2.0)
    assert task_table(scenario, TaskConfig(rewards=rewards)).mmdp.rewards == rewards
    with pytest.raises(Exception, match="max_states"):
        task_table(scenario, TaskConfig(max_states=10))
