"""Measured uncertainty flown in PyBullet on a small budget: setting A's lanes cross, B's do not."""

from __future__ import annotations

import pytest

from htamp.config.mission import CollisionCombine, EstimateConfig, MissionConfig
from htamp.mission.controllers import PidController
from htamp.mission.estimate import estimate_uncertainty
from htamp.sim.warehouse import Warehouse
from htamp.stats.rates import Rate, pooled, wilson_interval
from tests.mission.helpers import load_scenario


def test_wilson_interval_matches_the_closed_form():
    assert wilson_interval(0, 10) == pytest.approx((0.0, 0.2775), abs=1e-4)
    assert wilson_interval(10, 10) == pytest.approx((0.7225, 1.0), abs=1e-4)
    lo, hi = wilson_interval(5, 10, 0.95)
    assert lo == pytest.approx(0.2366, abs=1e-4) and hi == pytest.approx(0.7634, abs=1e-4)
    assert wilson_interval(0, 0) == (0.0, 1.0)
    assert pooled([Rate(1, 2), Rate(3, 4)]).value == pytest.approx(4 / 6)


@pytest.fixture(scope="module")
def estimates():
    out = {}
    for name in ("paper_setting_a", "paper_setting_b"):
        cfg = MissionConfig(
            estimate=EstimateConfig(trials=1, collision_combine=CollisionCombine.max)
        )
        w = Warehouse(load_scenario(name))
        try:
            out[name] = estimate_uncertainty(w, PidController(w.params, cfg.pid, 2), cfg, seed=0)
        finally:
            w.close()
    return out


@pytest.mark.slow
def test_pid_flights_pick_move_and_drop_reliably(estimates):
    for probs, report in estimates.values():
        assert probs.p_pick == probs.p_move == probs.p_drop == 1.0
        assert report["p_pick"]["trials"] == 6 and len(report["p_pick"]["per_slot"]) == 6
        assert report["p_drop"]["trials"] == 6 and set(report["p_move"]["per_direction"]) == {
            "table_1->table_2",
            "table_2->table_1",
        }


@pytest.mark.slow
def test_crossing_paths_collide_and_parallel_lanes_do_not(estimates):
    probs_a, report_a = estimates["paper_setting_a"]
    probs_b, report_b = estimates["paper_setting_b"]
    moves_a, moves_b = (
        report_a["p_collision"]["opposite_moves"],
        report_b["p_collision"]["opposite_moves"],
    )
    assert moves_a["trials"] == moves_b["trials"] == 3  # three pairs of delivery lanes
    assert moves_a["value"] == 1.0 and moves_b["value"] == 0.0
    # A's red objects go from table_1's slot 0 to table_2's first empty slot 3: a diagonal.
    assert "r1 table_1/0->table_2/3 vs y1 table_2/0->table_1/3" in moves_a["per_lane_pair"]
    assert "r1 table_1/3->table_2/3 vs y1 table_2/0->table_1/0" in moves_b["per_lane_pair"]
    assert probs_a.p_collision == 1.0 and probs_b.p_collision == 0.0
    ci = moves_b["ci"]
    assert ci[0] == 0.0 and 0.0 < ci[1] < 1.0


@pytest.mark.slow
def test_the_shipped_policy_measures_the_same_geometry():
    # The default controller: the learned motion policy (trimmed) flies the trials.
    from htamp.learn.policy import load_policy
    from htamp.mission.policies import make_controller
    from htamp.motion.pretrained import PACKAGED_POLICY

    rates = {}
    for name in ("paper_setting_a", "paper_setting_b"):
        cfg = MissionConfig(estimate=EstimateConfig(trials=1))
        w = Warehouse(load_scenario(name))
        try:
            probs, report = estimate_uncertainty(
                w, make_controller(cfg, w.params, 2, load_policy(PACKAGED_POLICY)), cfg, seed=0
            )
        finally:
            w.close()
        assert probs.p_pick == probs.p_move == probs.p_drop == 1.0, name
        rates[name] = report["p_collision"]["opposite_moves"]["value"]
    assert rates["paper_setting_a"] >= 0.5 and rates["paper_setting_b"] == 0.0


@pytest.mark.slow
def test_every_pair_of_delivery_lanes_is_flown_and_the_model_knows_converging_moves():
    from htamp.learn.policy import load_policy
    from htamp.mission.estimate import UncertaintyEstimator
    from htamp.mission.lanes import MODELLED_KINDS, move_kind, move_pairs
    from htamp.mission.policies import make_controller
    from htamp.motion.pretrained import PACKAGED_POLICY

    cfg = MissionConfig(estimate=EstimateConfig(trials=1))
    w = Warehouse(load_scenario("three_tables"))
    try:
        est = UncertaintyEstimator(w, PidController(w.params, cfg.pid, 2), cfg)
        trips = est.trips
        pairs = move_pairs(list(trips.values()))
        kinds = {(a.name, b.name): move_kind(a, b) for a, b in pairs}
        # b1 (table_1 -> table_3) meets every delivery into table_3 from table_2
        assert {k for k, v in kinds.items() if v == "converging"} == {
            ("b1", "y1"),
            ("b1", "y2"),
            ("b1", "b2"),
        }
        assert kinds[("r1", "r2")] == "same lane" and kinds[("r1", "y1")] == "chained"
        assert kinds[("r1", "b1")] == "diverging"
        # the estimator asks the task model which pairs it puts at risk
        assert all(est.modelled(a, b) == (move_kind(a, b) in MODELLED_KINDS) for a, b in pairs)
        # r2 drops into table_2's slot 0, where y1 stands until its own delivery: the trial
        # starts with y1 where that delivery puts it
        assert trips["r2"].target == (1, 0)
        assert est._cleared([trips["r2"]]) == {"y1": trips["y1"].target}
        probs, report = estimate_uncertainty(
            w, make_controller(cfg, w.params, 2, load_policy(PACKAGED_POLICY)), cfg, seed=0
        )
    finally:
        w.close()
    coll = report["p_collision"]
    conv = coll["converging_moves"]
    assert conv["in_task_model"] and conv["trials"] == 3
    # each converging pair flown once, by its lanes
    assert sorted(conv["per_lane_pair"]) == [
        "b1 table_1/2->table_3/2 vs b2 table_2/2->table_3/3",
        "b1 table_1/2->table_3/2 vs y1 table_2/0->table_3/0",
        "b1 table_1/2->table_3/2 vs y2 table_2/1->table_3/1",
    ]
    assert all(p["trials"] == 1 for p in conv["per_lane_pair"].values())
    assert probs.p_collision == max(conv["value"], coll["one_table"]["value"])
    assert set(coll["other_moves"]) == {"chained", "diverging", "same lane"}
    assert not any(k["in_task_model"] for k in coll["other_moves"].values())
