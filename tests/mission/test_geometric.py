"""The geometric SE(3) tracking controller (the classical baseline) in PyBullet: it hovers,
tracks a circle tightly, and flies a pick in a warehouse like any mission controller."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from htamp.config.mission import GeometricConfig
from htamp.config.motion import MotionConfig
from htamp.config.robot import RobotConfig
from htamp.config.sim import SimConfig
from htamp.mission.geometric import GeometricController
from htamp.motion.evaluate import ControllerSpec, evaluate_hover, evaluate_track
from htamp.sim.params import QuadParams
from tests.mission.helpers import actions

ROBOT, SIM = RobotConfig(), SimConfig()


def _spec(cfg: GeometricConfig | None = None) -> ControllerSpec:
    params = QuadParams.from_config(ROBOT, SIM)
    return ControllerSpec(lambda n: GeometricController(params, cfg, n), "geometric")


def _env(speed: float, radius: float = 1.0):
    env = MotionConfig().env
    return dataclasses.replace(
        env, track=dataclasses.replace(env.track, speed=speed, radius=radius)
    )


def test_hovers_at_random_targets_from_random_starts() -> None:
    ev = MotionConfig().eval
    result = evaluate_hover(_spec(), _env(1.0), ROBOT, SIM, ev, episodes=24, seed=3)
    # about 3 % of far-start hovers crash (README); the rest settle within 2 cm
    assert result.success_rate >= 0.9 and result.final_error_m < 0.05
    heavy = evaluate_hover(_spec(), _env(1.0), ROBOT, SIM, ev, episodes=8, payload_kg=0.005)
    assert heavy.success_rate >= 0.85  # the z integral takes up the payload's weight


@pytest.mark.parametrize("speed, bound", [(1.0, 0.01), (2.0, 0.02)])
def test_tracks_a_circle_within_centimetres(speed: float, bound: float) -> None:
    ev = MotionConfig().eval
    result = evaluate_track(_spec(), _env(speed), ROBOT, SIM, ev, phases=[0.0, 2.0])
    assert max(result.rmse_m) < bound and not any(result.crashed)
    # it catches up from rest before the RMSE window opens (1 s)
    assert max(result.settle_s(ev.success_radius)) < ev.track_transient_s


def test_feedforward_is_what_makes_fast_circles_tight() -> None:
    ev = MotionConfig().eval
    env = _env(3.0, 1.25)
    on = evaluate_track(_spec(), env, ROBOT, SIM, ev).rmse_m[0]
    off = evaluate_track(_spec(GeometricConfig(feedforward=False)), env, ROBOT, SIM, ev).rmse_m[0]
    assert on < 0.5 * off


def test_flies_a_pick_as_a_mission_controller(make_executor) -> None:
    ex = make_executor("paper_setting_a", controller="geometric")
    step = ex.joint_step(actions(ex, "pick", "wait"))
    assert ex.w.suction.held(0) == "r1" and step.pick_failures == []
    assert np.all(np.isfinite(ex.w.state().pos))


def test_bad_gains_name_the_key() -> None:
    with pytest.raises(ValueError, match="mission.geometric.pos_freq"):
        GeometricConfig(pos_freq=0.0)
    with pytest.raises(ValueError, match="mission.geometric.thrust_share"):
        GeometricConfig(thrust_share=1.5)
