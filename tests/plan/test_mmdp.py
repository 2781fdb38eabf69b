"""Each transition rule of docs/architecture.md section 5 on its own, on small hand-made
scenarios."""

from __future__ import annotations

import numpy as np
import pytest

from htamp.config.scenario import parse_scenario
from htamp.config.task import TransitionProbabilities
from htamp.plan.mmdp import TaskMMDP, TaskState

RED, YELLOW, NOTHING = 0, 1, -1
MOVE, PICK, DROP, WAIT = 0, 1, 2, 3  # two tables: the paper's {move, pick, drop, wait}


def make_model(
    robots: list[str],
    tables: int = 2,
    slots: int = 6,
    p_pick: float = 1.0,
    p_drop: float = 1.0,
    p_move: float = 1.0,
    p_collision: float = 0.0,
) -> TaskMMDP:
    """Red goes to table_2, yellow to table_1; one red object on table_1 so the scenario parses.

    Tests build their own states, so the scenario's objects only fix the colour totals:
    three red and three yellow.
    """
    names = [f"table_{k + 1}" for k in range(tables)]
    xs = np.linspace(-1.0, 1.0, tables)
    data = {
        "name": "rules",
        "tables": [
            {"name": n, "position": [float(x), 0.0], "size": [0.3, 1.0, 0.4], "slots": slots}
            for n, x in zip(names, xs, strict=True)
        ],
        "objects": [
            {"name": f"r{i}", "color": "red", "table": "table_1", "slot": i} for i in range(3)
        ]
        + [{"name": f"y{i}", "color": "yellow", "table": "table_2", "slot": i} for i in range(3)],
        "goals": {"red": "table_2", "yellow": "table_1"},
        "robots": [{"name": f"quad_{i + 1}", "start_table": t} for i, t in enumerate(robots)],
    }
    return TaskMMDP(
        parse_scenario(data, "test"), TransitionProbabilities(p_pick, p_drop, p_move, p_collision)
    )


def state(loc: tuple[int, ...], hold: tuple[int, ...], counts: list[list[int]]) -> TaskState:
    return TaskState(tuple(loc), tuple(hold), tuple(map(tuple, counts)))


def only(outcomes):
    assert len(outcomes) == 1, outcomes
    assert outcomes[0].prob == pytest.approx(1.0)
    return outcomes[0]


def by_prob(outcomes) -> dict:
    return {round(o.prob, 10): o for o in outcomes}


# ----------------------------------------------------------------------------- actions


def test_two_tables_have_exactly_the_papers_four_actions():
    m = make_model(["table_1", "table_2"])
    assert m.robot_action_names() == ["move", "pick", "drop", "wait"]
    assert m.n_joint_actions == 16
    for index in range(16):
        assert m.joint_index(tuple(m.joint_actions[index])) == index
    assert m.joint_name(m.joint_index((PICK, MOVE))) == "quad_1: pick, quad_2: move"


def test_three_tables_have_one_move_per_table_in_scenario_order():
    m = make_model(["table_1", "table_3"], tables=3)
    assert m.robot_action_names() == [
        "move_table_1",
        "move_table_2",
        "move_table_3",
        "pick",
        "drop",
        "wait",
    ]
    assert m.n_joint_actions == 36
    s = state((0, 2), (NOTHING, NOTHING), [[3, 0], [0, 0], [0, 3]])
    out = only(m.transition(s, (1, 3 + 2)))  # quad_1 -> table_2, quad_2 waits
    assert out.state.loc == (1, 2)
    own = only(m.transition(s, (0, 2)))  # both "move" to the table they are at
    assert own.state == s and own.reward == -1.0  # nothing happens, and it is not invalid


def test_move_to_the_other_table_succeeds_with_p_move():
    m = make_model(["table_1", "table_2"], p_move=0.95)
    s = state((0, 1), (NOTHING, NOTHING), [[3, 0], [0, 3]])
    out = by_prob(m.transition(s, (MOVE, WAIT)))
    assert set(out) == {0.95, 0.05}
    assert out[0.95].state.loc == (1, 1) and out[0.05].state.loc == (0, 1)
    assert out[0.95].reward == out[0.05].reward == -1.0


# ----------------------------------------------------------------------------- collisions


def test_head_on_moves_collide_with_p_collision():
    m = make_model(["table_1", "table_2"], p_collision=0.3)
    s = state((0, 1), (RED, YELLOW), [[2, 0], [0, 2]])
    out = by_prob(m.transition(s, (MOVE, MOVE)))
    assert set(out) == {0.3, 0.7}
    hit, miss = out[0.3], out[0.7]
    assert hit.state == s and hit.reward == -1 - 20
    assert [f[0] for f in hit.flags] == [True, True]
    assert miss.state.loc == (1, 0) and miss.reward == -1 and not any(f[0] for f in miss.flags)


def test_converging_moves_collide_and_chained_or_parallel_ones_do_not():
    m = make_model(["table_1", "table_3", "table_2"], tables=3, p_collision=1.0)
    s = state((0, 2, 1), (NOTHING,) * 3, [[3, 0], [0, 3], [0, 0]])
    wait = m.n_moves + 2
    converging = only(m.transition(s, (1, 1, wait)))  # quad_1 and quad_2 both fly to table_2
    assert converging.state == s and converging.reward == -1 - 20
    assert [f[0] for f in converging.flags] == [True, True, False]
    two = make_model(["table_1", "table_1", "table_2"], tables=3, p_collision=1.0)
    together = state((0, 0, 1), (NOTHING,) * 3, [[3, 0], [0, 3], [0, 0]])
    parallel = only(two.transition(together, (2, 2, wait)))  # both leave table_1 for table_3
    assert parallel.state.loc == (2, 2, 1) and parallel.reward == -1
    chained = only(
        m.transition(s, (1, wait, 2))
    )  # quad_1 -> table_2 while quad_3 leaves it for table_3
    assert chained.state.loc == (1, 2, 2) and chained.reward == -1
    head_on = only(m.transition(s, (wait, 1, 2)))  # quad_2 and quad_3 swap table_2 and table_3
    assert head_on.state == s and head_on.reward == -1 - 20


def test_pick_and_drop_at_one_table_collide_and_are_not_counted_invalid():
    m = make_model(["table_1", "table_1"], p_collision=0.3)
    s = state((0, 0), (NOTHING, NOTHING), [[0, 2], [3, 1]])  # nothing to pick here, nothing held
    out = by_prob(m.transition(s, (PICK, DROP)))
    assert out[0.3].reward == -1 - 20  # colliding actions have no effect and no invalid penalty
    assert out[0.7].reward == -1 - 2 - 2  # otherwise both actions are invalid
    assert out[0.3].state == out[0.7].state == s


def test_each_pair_collides_independently():
    m = make_model(["table_1"] * 3, p_collision=0.5)
    s = state((0, 0, 0), (NOTHING,) * 3, [[3, 0], [0, 3]])
    two = m.transition(s, (PICK, PICK, WAIT))  # only the pair (quad_1, quad_2) is at risk
    assert sorted(round(o.prob, 10) for o in two) == [0.5, 0.5]
    three = m.transition(s, (PICK, PICK, PICK))  # three pairs at risk, three reds to pick
    assert sum(o.prob for o in three) == pytest.approx(1.0)
    # each robot is in two pairs: flagged with 1 - 0.5**2; 1.5 collision events on average
    assert sum(o.prob * sum(f[0] for f in o.flags) for o in three) == pytest.approx(3 * 0.75)
    assert sum(o.prob * o.reward for o in three) == pytest.approx(-1 - 20 * 1.5)


# ----------------------------------------------------------------------------- picks


def test_pick_takes_the_misplaced_colour_of_lowest_index():
    m = make_model(["table_3"], tables=3)
    s = state((2,), (NOTHING,), [[0, 1], [1, 0], [2, 2]])  # table_3 is no colour's goal
    out = only(m.transition(s, (m.n_moves,)))
    assert out.state.hold == (RED,) and out.state.counts[2] == (1, 2)
    assert out.flags[0][1] and out.reward == -1


def test_objects_on_their_goal_table_are_not_picked():
    m = make_model(["table_1"])
    s = state((0,), (NOTHING,), [[0, 2], [3, 1]])  # table_1 holds only delivered yellow
    out = only(m.transition(s, (PICK,)))
    assert out.state == s and out.reward == -1 - 2


def test_lower_index_robots_pick_first_against_the_shrinking_table():
    m = make_model(["table_1", "table_1"])
    s = state((0, 0), (NOTHING, NOTHING), [[1, 0], [2, 3]])  # one misplaced red on table_1
    out = only(m.transition(s, (PICK, PICK)))
    assert out.state.hold == (RED, NOTHING)
    assert out.reward == -1 - 2  # quad_2 finds nothing left: invalid


def test_failed_pick_leaves_the_object_for_the_next_robot():
    m = make_model(["table_1", "table_1"], p_pick=0.5)
    s = state((0, 0), (NOTHING, NOTHING), [[1, 0], [2, 3]])
    out = {o.state.hold: o for o in m.transition(s, (PICK, PICK))}
    assert out[(RED, NOTHING)].prob == pytest.approx(0.5) and out[(RED, NOTHING)].reward == -3
    assert out[(NOTHING, RED)].prob == pytest.approx(0.25) and out[(NOTHING, RED)].reward == -1
    assert (
        out[(NOTHING, NOTHING)].prob == pytest.approx(0.25) and out[(NOTHING, NOTHING)].reward == -1
    )
    assert out[(NOTHING, NOTHING)].state.counts == s.counts
    assert not any(f[1] for f in out[(NOTHING, NOTHING)].flags)


def test_pick_with_a_full_hand_is_invalid():
    m = make_model(["table_1"])
    s = state((0,), (RED,), [[2, 0], [0, 3]])
    out = only(m.transition(s, (PICK,)))
    assert out.state == s and out.reward == -1 - 2


# ----------------------------------------------------------------------------- drops


def test_drop_on_the_goal_table_delivers():
    m = make_model(["table_2"], p_drop=0.95)
    s = state((1,), (RED,), [[2, 0], [0, 3]])
    out = by_prob(m.transition(s, (DROP,)))
    ok, failed = out[0.95], out[0.05]
    assert ok.state.counts == ((2, 0), (1, 3)) and ok.state.hold == (NOTHING,)
    assert ok.reward == -1 + 10 and ok.flags[0][2]
    assert (
        failed.state == s and failed.reward == -1 and not failed.flags[0][2]
    )  # kept in hand, not invalid


def test_drop_elsewhere_lands_misplaced_and_can_be_picked_again():
    m = make_model(["table_1"])
    s = state((0,), (YELLOW,), [[0, 0], [3, 2]])  # a yellow held over its goal table_1
    delivered = only(m.transition(s, (DROP,)))
    assert delivered.reward == -1 + 10
    s = state((0,), (RED,), [[2, 0], [0, 3]])
    back = only(m.transition(s, (DROP,)))  # red dropped back on table_1: not delivered
    assert back.reward == -1 and back.state.counts[0] == (3, 0)
    again = only(m.transition(back.state, (PICK,)))
    assert again.state.hold == (RED,)


def test_drop_capacity_counts_start_objects_and_lower_index_drops():
    m = make_model(["table_2", "table_2"], slots=4)
    s = state((1, 1), (RED, RED), [[1, 0], [0, 3]])  # table_2: 3 of 4 slots used
    out = only(m.transition(s, (DROP, DROP)))
    assert out.state.hold == (NOTHING, RED)  # quad_1 takes the last slot, quad_2 finds none
    assert out.reward == -1 + 10 - 2


def test_failed_lower_index_drop_leaves_the_slot_free():
    m = make_model(["table_2", "table_2"], slots=4, p_drop=0.5)
    s = state((1, 1), (RED, RED), [[1, 0], [0, 3]])
    out = {o.state.hold: o for o in m.transition(s, (DROP, DROP))}
    assert (
        out[(NOTHING, RED)].prob == pytest.approx(0.5) and out[(NOTHING, RED)].reward == -1 + 10 - 2
    )
    assert out[(RED, NOTHING)].prob == pytest.approx(0.25) and out[(RED, NOTHING)].reward == -1 + 10
    assert out[(RED, RED)].prob == pytest.approx(0.25) and out[(RED, RED)].reward == -1


def test_a_pick_this_step_does_not_free_a_slot_for_a_drop():
    m = make_model(["table_2", "table_2"], slots=4)
    s = state(
        (1, 1), (NOTHING, RED), [[0, 0], [1, 3]]
    )  # table_2 full: a red and three misplaced yellow
    out = only(m.transition(s, (PICK, DROP)))
    assert out.state.hold == (
        YELLOW,
        RED,
    )  # the pick succeeds, the drop finds the table full at the start
    assert out.reward == -1 - 2


def test_drop_with_nothing_held_is_invalid():
    m = make_model(["table_1", "table_2"])
    s = state((0, 1), (NOTHING, NOTHING), [[3, 0], [0, 3]])
    out = only(m.transition(s, (DROP, DROP)))
    assert out.state == s and out.reward == -1 - 2 - 2


# ----------------------------------------------------------------------------- terminal


def test_last_delivery_is_terminal_with_the_finish_bonus():
    m = make_model(["table_2", "table_1"])
    s = state((1, 0), (RED, YELLOW), [[0, 2], [2, 0]])
    out = only(m.transition(s, (DROP, DROP)))
    assert out.terminal and out.reward == -1 + 2 * 10 + 100
    assert all(f[3] for f in out.flags)  # isFinished for every robot
    assert not only(m.transition(s, (DROP, WAIT))).terminal
    home = only(m.transition(out.state, (PICK, PICK)))  # terminal states are absorbing, reward 0
    assert home.state == out.state and home.terminal and home.reward == 0


def test_encoding_round_trips_and_is_unique():
    m = make_model(["table_1", "table_2"])
    states = [
        state(
            (a, b),
            (h1, h2),
            [[r1, y1], [3 - r1 - (h1 == 0) - (h2 == 0), 3 - y1 - (h1 == 1) - (h2 == 1)]],
        )
        for a in (0, 1)
        for b in (0, 1)
        for h1 in (-1, 0, 1)
        for h2 in (-1, 1)
        for r1 in (0, 1)
        for y1 in (0, 1)
    ]
    batch = m.batch(states)
    codes = m.encode(batch)
    assert len(set(codes.tolist())) == len(states)
    back = m.decode(codes)
    assert [m.state(back, i) for i in range(len(states))] == states
