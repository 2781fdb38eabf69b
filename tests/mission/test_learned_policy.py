"""The shipped motion policy flies the mission: the reference trim, picks, a whole mission."""

from __future__ import annotations

import numpy as np

from htamp.config.mission import TrimConfig
from htamp.mission.controllers import PolicyController
from htamp.motion.pretrained import PACKAGED_POLICY
from tests.mission.helpers import actions, load_scenario, vi_policy


def _hover_error(ex, seconds: float) -> float:
    """Distance from a fixed reference after ``seconds`` of hovering at it (robot 0)."""
    ref = ex.w.state().pos.copy()
    for _ in range(round(seconds / ex.dt)):
        ex.w.step(ex.controller.act(ex.w.state(), ref, np.zeros_like(ref)))
    return float(np.linalg.norm(ex.w.state().pos[0] - ref[0]))


def test_the_raw_policy_settles_within_suction_reach_and_the_trim_sooner(make_executor):
    # The shipped policy sees its error's integral: on its own it holds a point within
    # about a centimetre after 4 s and within a millimetre after 16 s (a 12-D policy sits
    # 3-6 cm off for good); the trim halves the error at 4 s.
    def raw():
        return make_executor("paper_setting_a", controller="policy", trim=TrimConfig(gain=0.0))

    trimmed = make_executor("paper_setting_a", controller="policy")
    assert isinstance(trimmed.controller, PolicyController)
    assert raw().controller.observation.integral_limit > 0
    soon = _hover_error(raw(), 4.0)
    assert 0.001 < soon < 0.015 and _hover_error(trimmed, 4.0) < soon / 2
    assert _hover_error(raw(), 16.0) < 0.001


def test_the_raw_and_the_trimmed_policy_pick(make_executor):
    for trim in (TrimConfig(gain=0.0), TrimConfig()):
        ex = make_executor("paper_setting_a", controller="policy", trim=trim)
        step = ex.joint_step(actions(ex, "pick", "wait"))
        assert step.pick_failures == [] and ex.w.suction.held(0) == "r1" and step.timed_out == []


def test_a_robot_moving_to_a_busy_table_arrives_over_another_object(make_executor):
    # Robot 0 plans first by index, but quad_2's pick at table_2 is planned before the
    # move, so the move ends over y2, not over y1 which quad_2 is taking.
    ex = make_executor("paper_setting_b")
    move, pick = ex.plan(actions(ex, "move", "pick"))
    assert pick.target == "y1"
    end = move.segments[-1].goal
    assert np.linalg.norm(end[:2] - ex.w.object_position("y2")[:2]) < 1e-9


def test_the_shipped_policy_completes_a_mission_where_paths_cross(make_executor, rng):
    ex = make_executor("paper_setting_a", controller="policy")
    policy, table = vi_policy(load_scenario("paper_setting_a"), p_collision=1.0)
    result = ex.run(policy, table, rng)
    assert result.success, result.reason
    assert result.steps == 10 and result.collisions == 0 and result.pick_failures == 0
    assert PACKAGED_POLICY.is_file()
