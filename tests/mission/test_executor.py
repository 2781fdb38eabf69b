"""The hierarchical executor on real PyBullet warehouses, flown by the PID baseline."""

from __future__ import annotations

import numpy as np
import pybullet as p

from htamp.config.mission import FlightConfig
from htamp.mission.world import attach, place_robots
from tests.mission.helpers import actions, load_scenario, vi_policy

PICKED, DROPPED, COLLISION = 1, 2, 0


def test_pick_catches_the_next_misplaced_object(make_executor):
    ex = make_executor("paper_setting_a")
    step = ex.joint_step(actions(ex, "pick", "wait"))
    assert ex.w.suction.held(0) == "r1"  # lowest colour, lowest slot on table_1
    assert step.flags[0].tolist() == [False, True, False, False] and not step.flags[1].any()
    assert step.pick_failures == [] and step.collisions == [] and step.timed_out == []
    assert step.state.hold == (0, -1)
    assert abs(ex.w.state().pos[0, 2] - ex.cfg.cruise_height) < ex.cfg.flight.waypoint_tolerance


def test_drop_leaves_the_object_in_a_free_slot_of_the_goal_table(make_executor):
    ex = make_executor("paper_setting_a")
    # quad_2 picks too, so that it leaves its start over table_2's middle slots.
    for names in (("pick", "pick"), ("move", "wait")):
        ex.joint_step(actions(ex, *names))
    step = ex.joint_step(actions(ex, "drop", "wait"))
    assert ex.w.suction.held(0) is None and step.flags[0, DROPPED]
    table_2 = ex.w.scenario.tables[1]
    slot = np.array(table_2.slot_position(3))  # the first slot empty at the start
    pos = ex.w.object_position("r1")
    assert np.linalg.norm(pos[:2] - slot[:2]) < 0.01
    assert abs(pos[2] - (table_2.height + 0.015)) < 0.002  # resting on the top
    assert step.state.counts == ((2, 0), (1, 2))


def test_move_ends_over_the_destination_table(make_executor):
    ex = make_executor("paper_setting_a")
    step = ex.joint_step(actions(ex, "move", "wait"))
    assert step.state.loc == (1, 1) and step.timed_out == []
    target = [0.9, -0.5, ex.cfg.cruise_height]  # over y1, the object it would pick next
    assert np.linalg.norm(ex.w.state().pos[0] - target) < ex.cfg.flight.waypoint_tolerance
    assert np.linalg.norm(ex.w.state().vel[0]) < ex.cfg.flight.settle_speed
    assert step.t_end - step.t_start < 6.0  # 1.8 m at 0.8 m/s plus a climb


def test_robots_flying_to_one_table_end_over_the_slots_they_will_drop_into(make_executor):
    ex = make_executor("three_tables")
    ex.joint_step(actions(ex, "pick", "pick"))  # quad_1 holds red, quad_2 yellow
    # both fly to table_3 loaded: the first to its first free slot, the second to the free
    # slot farthest from it
    moves = ex.plan(actions(ex, "move_table_3", "move_table_3"))
    ends = [prim.segments[-1].goal[:2] for prim in moves]
    table_3 = ex.w.scenario.tables[2]
    assert np.allclose(ends[0], table_3.slot_position(0)[:2])
    assert np.allclose(ends[1], table_3.slot_position(table_3.slots - 1)[:2])
    ex.fly(moves, ex.time + 20.0)
    drops = ex.plan(actions(ex, "drop", "drop"))  # each drops into the slot it hovers over
    landed = [d.segments[-3].goal[:2] for d in drops]
    assert all(np.linalg.norm(x - e) < 0.02 for x, e in zip(landed, ends, strict=True))


def test_head_on_moves_in_one_lane_collide_and_retreat(make_executor):
    ex = make_executor("paper_setting_a")
    lane = np.array([[-0.9, -0.5, ex.cfg.cruise_height], [0.9, -0.5, ex.cfg.cruise_height]])
    place_robots(ex.w, np.arange(2), lane)
    ex.refs = lane.copy()
    step = ex.joint_step(actions(ex, "move", "move"))
    assert step.collisions == [(0, 1)]
    assert step.flags[:, COLLISION].all()
    assert step.state.loc == (0, 1)  # both flew back: the action had no effect
    assert np.linalg.norm(ex.w.state().pos - lane, axis=1).max() < ex.cfg.flight.waypoint_tolerance


def test_a_pick_out_of_suction_reach_is_a_pick_failure(make_executor):
    ex = make_executor(
        "paper_setting_a", flight=FlightConfig(engage_gap=0.03, engage_timeout_s=0.3)
    )
    step = ex.joint_step(actions(ex, "pick", "wait"))
    assert step.pick_failures == [0] and not step.flags[0, PICKED]
    assert ex.w.suction.held(0) is None and step.state.counts == ((3, 0), (0, 3))


class _Dead:
    """A controller that cuts the rotors to their slowest."""

    def reset(self, robots=None) -> None:
        pass

    def act(self, state, target_pos, target_vel):
        return -np.ones((len(state.pos), 4))


def test_a_crash_ends_the_mission_as_failed_with_a_reason(make_executor):
    ex = make_executor("paper_setting_b")
    ex.controller = _Dead()
    policy, table = vi_policy(ex.w.scenario)
    result = ex.run(policy, table)
    assert not result.success and "crashed" in result.reason
    assert "quad_" in result.reason and result.steps == 0


def test_optimal_plan_delivers_everything_on_parallel_lanes(make_executor, rng):
    ex = make_executor("paper_setting_b")
    policy, table = vi_policy(load_scenario("paper_setting_b"))
    result = ex.run(policy, table, rng)
    assert result.success and result.reason == "all objects home", result.reason
    assert result.steps == 9 and result.collisions == 0 and result.pick_failures == 0
    assert result.timeline[-1].flags[:, 3].all()  # isFinished


def test_collision_aware_plan_succeeds_where_paths_cross(make_executor, rng):
    # Setting A's delivery paths cross mid-aisle: the plan that fears collisions staggers
    # the moves and gets through without one.
    ex = make_executor("paper_setting_a")
    policy, table = vi_policy(load_scenario("paper_setting_a"), p_collision=1.0)
    result = ex.run(policy, table, rng)
    assert result.success, result.reason
    assert result.collisions == 0 and result.steps == 10


def test_without_uncertainty_crossing_paths_keep_colliding(make_executor, rng):
    # The optimum of uncertainty=none moves both robots at once; on setting A they meet
    # mid-aisle, retreat, and the same plan meets again: the reason for measured uncertainty.
    ex = make_executor("paper_setting_a", time_limit_s=20.0)
    policy, table = vi_policy(load_scenario("paper_setting_a"))
    result = ex.run(policy, table, rng)
    assert not result.success and result.reason == "time limit"
    assert result.collisions >= 3
    assert all(s.flags[:, COLLISION].all() for s in result.timeline[1:] if s.collisions)


def test_keep_right_traffic_rule_lets_the_plain_optimum_through(make_executor, rng):
    ex = make_executor("paper_setting_a", flight=FlightConfig(lane_offset=0.15))
    policy, table = vi_policy(load_scenario("paper_setting_a"))
    result = ex.run(policy, table, rng)
    assert result.success, result.reason
    assert result.steps == 9 and result.collisions == 0


def test_an_object_knocked_off_the_tables_fails_the_mission(make_executor):
    ex = make_executor("paper_setting_b")
    _, table = vi_policy(ex.w.scenario)
    wait = table.mmdp.joint_index(actions(ex, "wait", "wait"))

    def knock_then_wait(state, flags):
        p.resetBasePositionAndOrientation(
            ex.w.object_ids["r1"], [0.0, 0.0, 0.015], [0, 0, 0, 1], physicsClientId=ex.w.client
        )
        return np.array([wait])

    result = ex.run(knock_then_wait, table)
    assert not result.success and "r1 is off the tables" in result.reason


def _crossing(a0, a1, b0, b1) -> bool:
    """Whether the segments a0-a1 and b0-b1 (xy) cross."""

    def side(p, q, r):
        return np.sign((q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]))

    return side(a0, a1, b0) != side(a0, a1, b1) and side(b0, b1, a0) != side(b0, b1, a1)


def test_loaded_robots_leaving_one_table_for_another_do_not_swap_sides(make_executor):
    ex = make_executor("paper_setting_a")
    table_1, fl = ex.w.scenario.tables[0], ex.cfg.flight
    # quad_1 holds r3 over slot 2, quad_2 holds r1 over slot 0: the first loaded robot's
    # spot is table_2's first free slot and the second's the one farthest from it, which
    # sends quad_2 across quad_1's path; the spots of least total travel do not cross.
    place_robots(
        ex.w,
        np.arange(2),
        np.array([[*table_1.slot_position(k)[:2], ex.cfg.cruise_height] for k in (2, 0)]),
    )
    attach(ex.w, 0, "r3", fl.engage_gap)
    attach(ex.w, 1, "r1", fl.engage_gap)
    ex.refs = ex.w.state().pos.copy()
    moves = ex.plan(actions(ex, "move", "move"))
    starts, ends = ex.refs[:, :2], [prim.segments[-1].goal[:2] for prim in moves]
    assert not _crossing(starts[0], ends[0], starts[1], ends[1])
    free = {tuple(np.round(ex.w.scenario.tables[1].slot_position(k)[:2], 6)) for k in (3, 5)}
    assert {tuple(np.round(e, 6)) for e in ends} == free  # the same two spots, traded
    _, collided, _, busy = ex.fly(moves, ex.time + 20.0)
    assert collided == [] and busy == []


def test_the_plan_that_fears_converging_moves_gets_three_tables_through(make_executor, rng):
    # Flown by the shipped policy, two robots flying to table_3 from table_1 and table_2
    # at once arrive over its neighbouring slots and meet (the PID stops short of that);
    # the task model puts converging moves at risk, so the plan that fears collisions
    # (at about the rate measured for them, test_estimate) sends them one after the other.
    ex = make_executor("three_tables", controller="policy")
    policy, table = vi_policy(load_scenario("three_tables"), p_collision=0.3)
    result = ex.run(policy, table, rng)
    assert result.success, result.reason
    assert result.collisions == 0
    converging = [
        s
        for before, s in zip(result.timeline, result.timeline[1:], strict=False)
        if all(a == "move" for a in s.actions)
        and before.state.loc[0] != before.state.loc[1]
        and s.state.loc[0] == s.state.loc[1]
    ]
    assert converging == []


class _Ramp:
    """Commands a ramp of actions, one step higher each call, and keeps the positions it
    is shown."""

    def __init__(self) -> None:
        self.seen: list[np.ndarray] = []

    def reset(self, robots=None) -> None:
        self.seen = []

    def act(self, state, target_pos, target_vel):
        self.seen.append(state.pos.copy())
        return np.full((len(state.pos), 4), 0.01 * len(self.seen))


def test_the_airframes_latency_and_noise_act_between_the_controller_and_the_robots(
    make_executor,
):
    from htamp.config.sim import AirframeConfig, SimConfig

    sim = SimConfig(airframe=AirframeConfig(latency_steps=2, position_noise_m=0.01))
    ex = make_executor("paper_setting_a", sim=sim)
    w, ramp = ex.w, _Ramp()
    ex.controller = ramp
    applied, truth = [], []
    step_rpm = w.step_rpm
    w.step_rpm = lambda rpm: (applied.append(rpm.copy()), step_rpm(rpm))
    refs, vels = ex.refs.copy(), np.zeros_like(ex.refs)
    for _ in range(150):
        truth.append(w.state().pos.copy())
        ex._control(w.state(), refs, vels)
    hover = w.params.hover_rpm
    np.testing.assert_allclose(applied[0], hover)  # two steps of latency: hover first
    np.testing.assert_allclose(applied[1], hover)
    for k in (2, 3, 50):  # then the command of two steps before
        np.testing.assert_allclose(
            applied[k], w.params.action_to_rpm(np.full((2, 4), 0.01 * (k - 1)))
        )
    error = np.stack(ramp.seen) - np.stack(truth)  # the controller sees the noisy estimate
    assert abs(error.std() - 0.01) < 0.001 and abs(error.mean()) < 0.001
    ex.reset()
    applied.clear()
    ex._control(w.state(), refs, vels)
    np.testing.assert_allclose(applied[0], hover)  # a new mission starts its queue at hover


def test_a_drop_lets_go_where_the_object_touches_down(make_executor):
    # The descent aims the object 6 cm into table_2's top, beyond the waypoint tolerance:
    # the robot never reaches its goal, and lets go as the object touches the table.
    ex = make_executor("paper_setting_a", flight=FlightConfig(drop_clearance=-0.06))
    for names in (("pick", "pick"), ("move", "wait")):
        ex.joint_step(actions(ex, *names))
    step = ex.joint_step(actions(ex, "drop", "wait"))
    assert ex.w.suction.held(0) is None and step.flags[0, DROPPED] and step.timed_out == []
    table_2 = ex.w.scenario.tables[1]
    assert abs(ex.w.object_position("r1")[2] - (table_2.height + 0.015)) < 0.002
    assert step.collisions == [] and step.state.counts == ((2, 0), (1, 2))
