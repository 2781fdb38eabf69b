"""Measured uncertainty: the task model's probabilities, flown in PyBullet on the scenario.

DESIGN section 5, ``uncertainty=measured``. With the mission's controller and primitives:

- **deliveries** (p_pick per slot, p_move per direction, p_drop per slot): for every
  misplaced object, a robot starts at cruise height over it, picks it, moves to its goal
  table and drops it in the slot the mission would use (the k-th free slot of the goal
  table in ``flight.drop_slots`` order for the k-th object bound there); the other
  robots are parked at the aisle's end. A move counts only after a successful pick, a
  drop only after a successful move (as in the task model, where each is attempted alone).
- **opposite moves** (p_collision): the k-th delivery from table a to b and the k-th from
  b to a fly at the same time, each robot holding its object, on the scenario's own
  lanes; setting A's paths cross mid-aisle, setting B's run in parallel lanes.
- **one table** (p_collision): two robots start over a table holding two misplaced
  objects, spread along it, and pick at the same time.

Every trial starts each robot within ``estimate.start_jitter`` of its nominal start
(PyBullet would otherwise repeat one outcome). Each case is flown ``estimate.trials``
times; rates carry Wilson intervals.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from htamp.config.schema import MissionConfig
from htamp.config.task import CERTAIN, TransitionProbabilities
from htamp.mission.config import CollisionCombine
from htamp.mission.controllers import Controller
from htamp.mission.executor import MissionExecutor
from htamp.mission.outcome import RobotCrash
from htamp.mission.planning import StepView
from htamp.mission.primitives import Primitive
from htamp.mission.world import attach, nearest_table, place_robots, read_placements
from htamp.plan.mmdp import TaskMMDP
from htamp.sim.warehouse import Warehouse
from htamp.stats.rates import Rate, pooled


@dataclass(frozen=True)
class Delivery:
    """One object's trip from its start slot to the slot it is delivered into."""

    name: str
    """Object."""
    source: tuple[int, int]
    """(table, slot) it starts in."""
    target: tuple[int, int]
    """(table, slot) it is dropped into."""


def deliveries(ex: MissionExecutor) -> list[Delivery]:
    """The scenario's deliveries in pick order: colours by index, then slots."""
    sc, planner = ex.w.scenario, ex.planner
    todo = sorted(
        (sc.colors.index(o.color), sc.table_index(o.table), o.slot, o.name)
        for o in sc.objects
        if sc.table_index(o.table) != sc.table_index(sc.goals[o.color])
    )
    leaving = {t: [s for _, tt, s, _ in todo if tt == t] for t in range(len(sc.tables))}
    view = StepView(read_placements(ex.w, ex.cfg.rest_tolerance), ex.refs)
    # The k-th object bound for a table takes its k-th free slot; slots its own misplaced
    # objects leave come after, in index order.
    order = {t: planner.free_slots(t, view) + leaving[t] for t in range(len(sc.tables))}
    out = []
    for _, table, slot, name in todo:
        goal = sc.table_index(sc.goals[next(o.color for o in sc.objects if o.name == name)])
        out.append(Delivery(name, (table, slot), (goal, order[goal].pop(0))))
    return out


class UncertaintyEstimator:
    """Flies the measurement trials in one warehouse."""

    def __init__(
        self, w: Warehouse, controller: Controller, cfg: MissionConfig, seed: int = 0
    ) -> None:
        """Estimator over ``w`` flown by ``controller`` with the mission's primitives."""
        self.ex = MissionExecutor(w, controller, cfg, TaskMMDP(w.scenario, CERTAIN))
        self.cfg = cfg
        self.rng = np.random.default_rng([seed, cfg.estimate.seed])
        """Source of the start jitter."""
        sc = w.scenario
        n = len(sc.robots)
        high = np.array(sc.workspace.high)
        park_x = np.linspace(-0.5, 0.5, n) * sc.workspace.size[0] / 2
        # Robots not in a trial wait at the far end of the aisle, clear of every lane.
        self.park = np.stack(
            [
                park_x,
                np.full(n, high[1] - 2 * cfg.safety.safety_distance),
                np.full(n, cfg.cruise_height),
            ],
            1,
        )
        self.sim_time_s = 0.0
        """Simulated time flown so far (s)."""

    def _start(self, starts: dict[int, np.ndarray], holding: dict[int, str]) -> None:
        """A fresh world; robots in ``starts`` there (jittered), the others parked; grips made."""
        ex, jit = self.ex, self.cfg.estimate.start_jitter
        ex.reset()
        pos = self.park.copy()
        for i, p in starts.items():
            pos[i] = np.asarray(p, float) + self.rng.uniform(-jit, jit, 3)
        place_robots(ex.w, np.arange(len(pos)), pos)
        for i, name in holding.items():
            attach(ex.w, i, name, self.cfg.flight.engage_gap)
        ex.refs = pos.copy()

    def _over(self, table: int, slot: int) -> np.ndarray:
        x, y, _ = self.ex.w.scenario.tables[table].slot_position(slot)
        return np.array([x, y, self.cfg.cruise_height])

    def _fly(self, primitives: list[Primitive]) -> tuple[bool, list[tuple[int, int]], list[int]]:
        """Fly one step of ``primitives`` (robots beyond the list hold); returns (crashed,
        colliding pairs, robots that ran out of time)."""
        ex = self.ex
        prims = primitives + [
            ex.planner.hold("wait") for _ in range(len(ex.refs) - len(primitives))
        ]
        t0 = ex.time
        try:
            _, pairs, _, busy = ex.fly(prims, np.inf)
            crashed = False
        except RobotCrash:
            pairs, busy, crashed = [], list(range(len(prims))), True
        self.sim_time_s += ex.time - t0
        return crashed, pairs, busy

    def _view(self) -> StepView:
        return StepView(read_placements(self.ex.w, self.cfg.rest_tolerance), self.ex.refs.copy())

    def delivery(self, d: Delivery, pick: Rate, move: Rate, drop: Rate) -> None:
        """One trial of pick -> move -> drop of ``d`` by robot 0."""
        ex, planner = self.ex, self.ex.planner
        self._start({0: self._over(*d.source)}, {})
        crashed, _, busy = self._fly([planner.pick(0, ex.refs[0], self._view(), target=d.name)])
        pick.add(ok := not crashed and ex.w.suction.held(0) == d.name)
        if not ok:
            return
        arrival = self._over(*d.target)[:2]
        crashed, _, busy = self._fly(
            [planner.move(0, ex.refs[0], d.target[0], self._view(), arrival)]
        )
        move.add(
            ok := not crashed
            and not busy
            and nearest_table(ex.w.scenario, ex.w.state().pos[0]) == d.target[0]
        )
        if not ok:
            return
        crashed, _, _ = self._fly([planner.drop(0, ex.refs[0], self._view(), slot=d.target[1])])
        where = read_placements(ex.w, self.cfg.rest_tolerance).get(d.name) if not crashed else None
        drop.add(where is not None and where.table == d.target[0])

    def opposite_moves(self, a: Delivery, b: Delivery) -> bool:
        """One trial of two loaded robots flying ``a`` and ``b`` (opposite ways) at once; True on a collision."""
        ex, planner = self.ex, self.ex.planner
        self._start({0: self._over(*a.source), 1: self._over(*b.source)}, {0: a.name, 1: b.name})
        view = self._view()
        prims = [
            planner.move(0, ex.refs[0], a.target[0], view, self._over(*a.target)[:2]),
            planner.move(1, ex.refs[1], b.target[0], view, self._over(*b.target)[:2]),
        ]
        crashed, pairs, _ = self._fly(prims)
        return crashed or bool(pairs)

    def one_table(self, table: int) -> bool:
        """One trial of two robots picking at ``table`` at once; True on a collision."""
        ex, planner = self.ex, self.ex.planner
        t = ex.w.scenario.tables[table]
        along = 1 if t.size[1] >= t.size[0] else 0
        starts = {}
        for i, frac in ((0, -0.25), (1, 0.25)):  # spread along the table, as two robots sharing it
            p = np.array([*t.position, self.cfg.cruise_height])
            p[along] += frac * t.size[along]
            starts[i] = p
        self._start(starts, {})
        view = self._view()
        prims = [planner.pick(0, ex.refs[0], view), planner.pick(1, ex.refs[1], view)]
        crashed, pairs, _ = self._fly(prims)
        return crashed or bool(pairs)


def estimate_uncertainty(
    w: Warehouse, controller: Controller, cfg: MissionConfig, seed: int = 0
) -> tuple[TransitionProbabilities, dict[str, Any]]:
    """Fly the trials of the module docstring; returns the probabilities and a report.

    The report holds, per quantity, the value, successes, trials and Wilson interval at
    ``estimate.confidence``, broken down by slot, direction or lane pair.
    """
    wall0 = time.perf_counter()
    est = UncertaintyEstimator(w, controller, cfg, seed)
    sc, n_trials, conf = w.scenario, cfg.estimate.trials, cfg.estimate.confidence
    names = [t.name for t in sc.tables]
    trips = deliveries(est.ex)
    pick = {d: Rate() for d in trips}
    move = {(d.source[0], d.target[0]): Rate() for d in trips}
    drop = {d: Rate() for d in trips}
    for d in trips:
        for _ in range(n_trials):
            est.delivery(d, pick[d], move[d.source[0], d.target[0]], drop[d])
    head_on: dict[tuple[str, str], Rate] = {}
    same_table: dict[int, Rate] = {}
    if len(sc.robots) >= 2:
        for a_, b_ in {tuple(sorted(k)) for k in move if k[::-1] in move}:
            ab = [d for d in trips if (d.source[0], d.target[0]) == (a_, b_)]
            ba = [d for d in trips if (d.source[0], d.target[0]) == (b_, a_)]
            for a, b in zip(ab, ba, strict=False):
                rate = head_on.setdefault((a.name, b.name), Rate())
                for _ in range(n_trials):
                    rate.add(est.opposite_moves(a, b))
        for t in sorted({d.source[0] for d in trips}):
            if sum(d.source[0] == t for d in trips) >= 2:
                same_table[t] = Rate()
                for _ in range(n_trials):
                    same_table[t].add(est.one_table(t))
    p_pick, p_move, p_drop = pooled(pick.values()), pooled(move.values()), pooled(drop.values())
    moves, tables = pooled(head_on.values()), pooled(same_table.values())
    measured = [r for r in (moves, tables) if r.trials]
    combine = CollisionCombine(cfg.estimate.collision_combine)
    if not measured:
        p_col = 0.0
    elif combine is CollisionCombine.max:
        p_col = max(r.value for r in measured)
    else:
        p_col = pooled(measured).value
    probs = TransitionProbabilities(
        p_pick.value if p_pick.trials else 1.0,
        p_drop.value if p_drop.trials else 1.0,
        p_move.value if p_move.trials else 1.0,
        p_col,
    )

    def slot(where: tuple[int, int]) -> str:
        return f"{names[where[0]]}/{where[1]}"

    def lane(name: str) -> str:
        d = next(d for d in trips if d.name == name)
        return f"{name} {slot(d.source)}->{slot(d.target)}"

    report = {
        "scenario": sc.name,
        "controller": type(controller).__name__,
        "trials_per_case": n_trials,
        "confidence": conf,
        "sim_time_s": round(est.sim_time_s, 2),
        "wall_s": round(time.perf_counter() - wall0, 2),
        "probabilities": {
            "p_pick": probs.p_pick,
            "p_drop": probs.p_drop,
            "p_move": probs.p_move,
            "p_collision": probs.p_collision,
        },
        "p_pick": {
            **p_pick.report(conf),
            "per_slot": {slot(d.source): pick[d].report(conf) for d in trips},
        },
        "p_move": {
            **p_move.report(conf),
            "per_direction": {
                f"{names[a]}->{names[b]}": r.report(conf) for (a, b), r in move.items()
            },
        },
        "p_drop": {
            **p_drop.report(conf),
            "per_slot": {slot(d.target): drop[d].report(conf) for d in trips},
        },
        "p_collision": {
            "value": p_col,
            "combine": combine.value,
            "opposite_moves": {
                **moves.report(conf),
                "per_lane_pair": {
                    f"{lane(a)} vs {lane(b)}": r.report(conf) for (a, b), r in head_on.items()
                },
            },
            "one_table": {
                **tables.report(conf),
                "per_table": {names[t]: r.report(conf) for t, r in same_table.items()},
            },
        },
    }
    return probs, report
