"""Measured uncertainty: the task model's probabilities, flown in PyBullet on the scenario.

docs/architecture.md section 5, ``uncertainty=measured``. With the mission's controller and
primitives:

- **deliveries** (p_pick per slot, p_move per direction, p_drop per slot): for every
  misplaced object, a robot starts at cruise height over it, picks it, moves to its goal
  table and drops it in the slot the mission would use (the k-th free slot of the goal
  table in ``flight.drop_slots`` order for the k-th object bound there); the other
  robots are parked at the aisle's end. A move counts only after a successful pick, a
  drop only after a successful move (as in the task model, where each is attempted alone).
- **pairs of moves** (p_collision): two deliveries fly their moves at the same time, each
  robot holding its object, on the scenario's own lanes, for every pair of delivery
  lanes the layout has (:func:`htamp.mission.lanes.move_pairs`). The pairs the task model puts at risk
  (:meth:`TaskMMDP.at_risk`) make p_collision: *opposite* moves (setting A's paths cross
  mid-aisle, setting B's run in parallel lanes) and, with more than two tables,
  *converging* ones (two tables' robots arriving over neighbouring slots of a third). The
  others (*same lane*, *diverging*, *chained*, *crossing*) are measured and reported too,
  so that a collision the model does not know shows in the report (and in a warning).
- **one table** (p_collision): two robots start over a table holding two misplaced
  objects, spread along it, and pick at the same time.

Every trial starts each robot within ``estimate.start_jitter`` of its nominal start
(PyBullet would otherwise repeat one outcome). Each case is flown ``estimate.trials``
times; rates carry Wilson intervals.
"""

from __future__ import annotations

import logging
import time
from typing import Any

import numpy as np

from htamp.config.mission import CollisionCombine, MissionConfig
from htamp.config.task import CERTAIN, TransitionProbabilities
from htamp.mission.controllers import Controller
from htamp.mission.executor import MissionExecutor
from htamp.mission.lanes import MODELLED_KINDS, Delivery, deliveries, move_kind, move_pairs
from htamp.mission.primitives import Primitive
from htamp.mission.safety import RobotCrash
from htamp.mission.waypoints import StepView, least_travel
from htamp.mission.world import (
    attach,
    nearest_table,
    place_object,
    place_robots,
    read_placements,
)
from htamp.plan.mmdp import StateBatch, TaskMMDP
from htamp.sim.warehouse import Warehouse
from htamp.stats.rates import Rate, pooled

log = logging.getLogger(__name__)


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
        self.trips = {d.name: d for d in deliveries(self.ex)}
        """Each misplaced object's delivery."""
        self.occupant = {(sc.table_index(o.table), o.slot): o.name for o in sc.objects}
        """(table, slot) -> the object standing there when the mission starts."""

    def _start(
        self, starts: dict[int, np.ndarray], holding: dict[int, str], trial: list[Delivery]
    ) -> None:
        """A fresh world; robots in ``starts`` there (jittered), the others parked; grips made.

        An object standing in a slot a delivery of ``trial`` drops into stands where its own
        delivery puts it (a goal table fills its slots only after its misplaced objects left).
        """
        ex, jit = self.ex, self.cfg.estimate.start_jitter
        ex.reset()
        for name, (table, slot) in self._cleared(trial).items():
            place_object(ex.w, name, table, slot)
        pos = self.park.copy()
        for i, p in starts.items():
            pos[i] = np.asarray(p, float) + self.rng.uniform(-jit, jit, 3)
        place_robots(ex.w, np.arange(len(pos)), pos)
        for i, name in holding.items():
            attach(ex.w, i, name, self.cfg.flight.engage_gap)
        ex.refs = pos.copy()

    def _cleared(self, trial: list[Delivery]) -> dict[str, tuple[int, int]]:
        """Objects to move out of the way of ``trial``, each to its own delivery's slot."""
        moved: dict[str, tuple[int, int]] = {}
        flying = {d.name for d in trial}
        for d in trial:
            name = self.occupant.get(d.target)
            while name is not None and name not in flying and name not in moved:
                moved[name] = self.trips[name].target
                name = self.occupant.get(moved[name])
        return moved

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
        self._start({0: self._over(*d.source)}, {}, [d])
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

    def modelled(self, a: Delivery, b: Delivery) -> bool:
        """Whether the task model puts the moves of ``a`` and ``b`` at once at risk."""
        m = self.ex.mmdp
        loc = np.zeros((1, m.n_robots), dtype=np.int64)  # the others wait wherever they are
        loc[0, :2] = a.source[0], b.source[0]
        hold = np.zeros_like(loc)  # moves carry their objects; what is held is not read
        batch = StateBatch(loc, hold, np.zeros((1, m.n_tables, m.n_colors), dtype=np.int64))
        actions = np.full_like(loc, m.n_moves + 2)  # wait
        actions[0, :2] = [0 if m.n_moves == 1 else d.target[0] for d in (a, b)]
        return bool(m.at_risk(batch, actions)[0, 0])

    def two_moves(self, a: Delivery, b: Delivery) -> bool:
        """One trial of two loaded robots flying the moves of ``a`` and ``b`` at once; True on a collision."""
        ex, planner = self.ex, self.ex.planner
        self._start(
            {0: self._over(*a.source), 1: self._over(*b.source)}, {0: a.name, 1: b.name}, [a, b]
        )
        view = self._view()
        ends = [self._over(*a.target)[:2], self._over(*b.target)[:2]]
        if a.target[0] == b.target[0]:  # the executor's rule for two robots flying to one table
            ends = [ends[k] for k in least_travel(ex.refs[:2, :2], np.array(ends))]
        prims = [
            planner.move(0, ex.refs[0], a.target[0], view, ends[0]),
            planner.move(1, ex.refs[1], b.target[0], view, ends[1]),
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
        self._start(starts, {}, [])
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
    names = [t.name for t in w.scenario.tables]
    trials = _Trials(list(est.trips.values()))
    trials.fly(est, cfg.estimate.trials, len(w.scenario.robots) >= 2)
    combine = CollisionCombine(cfg.estimate.collision_combine)
    probs = trials.probabilities(combine)
    unknown = [k for k, r in trials.rates().items() if k not in trials.at_risk and r.successes]
    if unknown:
        log.warning(
            "%s: robots collided in move pairs the task model does not put at risk (%s); "
            "see p_collision.other_moves in %s",
            w.scenario.name,
            ", ".join(unknown),
            "the measured-uncertainty report",
        )
    report = {
        "scenario": w.scenario.name,
        "controller": type(controller).__name__,
        "trials_per_case": cfg.estimate.trials,
        "confidence": cfg.estimate.confidence,
        "sim_time_s": round(est.sim_time_s, 2),
        "wall_s": round(time.perf_counter() - wall0, 2),
        "probabilities": {
            "p_pick": probs.p_pick,
            "p_drop": probs.p_drop,
            "p_move": probs.p_move,
            "p_collision": probs.p_collision,
        },
        **trials.report(names, cfg.estimate.confidence),
        "p_collision": {
            "value": probs.p_collision,
            "combine": combine.value,
            **trials.collision_report(names, cfg.estimate.confidence),
        },
    }
    return probs, report


class _Trials:
    """The success counts of every trial kind, by slot, direction, lane pair or table."""

    def __init__(self, trips: list) -> None:
        self.trips = trips
        self.pick = {d: Rate() for d in trips}
        self.move = {(d.source[0], d.target[0]): Rate() for d in trips}
        self.drop = {d: Rate() for d in trips}
        self.pairs: dict[str, dict[tuple[str, str], Rate]] = {}  # kind -> lane pair -> rate
        self.at_risk: set[str] = set()  # kinds the task model puts at risk
        self.same_table: dict[int, Rate] = {}

    def fly(self, est: UncertaintyEstimator, n: int, pairs: bool) -> None:
        """``n`` trials of each delivery, then (with two robots or more) of each pair of
        moves and of two robots at each table that two deliveries leave from."""
        for d in self.trips:
            for _ in range(n):
                est.delivery(d, self.pick[d], self.move[d.source[0], d.target[0]], self.drop[d])
        if not pairs:
            return
        for a, b in move_pairs(self.trips):
            kind = move_kind(a, b)
            rate = self.pairs.setdefault(kind, {}).setdefault((a.name, b.name), Rate())
            if est.modelled(a, b):
                self.at_risk.add(kind)
            for _ in range(n):
                rate.add(est.two_moves(a, b))
        for t in sorted({d.source[0] for d in self.trips}):
            if sum(d.source[0] == t for d in self.trips) >= 2:
                self.same_table[t] = Rate()
                for _ in range(n):
                    self.same_table[t].add(est.one_table(t))

    def pooled(self, kind: str) -> Rate:
        """The pooled rate of ``pick``, ``move`` or ``drop`` over every slot or direction."""
        return pooled(getattr(self, kind).values())

    def rates(self) -> dict[str, Rate]:
        """Each kind of move pair's pooled collision rate."""
        return {kind: pooled(by_pair.values()) for kind, by_pair in self.pairs.items()}

    def probabilities(self, combine: CollisionCombine) -> TransitionProbabilities:
        """The task model's probabilities; p_collision combines the kinds at risk and the
        one-table trials (1.0 where nothing was flown, 0 collision without pairs)."""
        rates = self.rates()
        tables = pooled(self.same_table.values())
        measured = [r for r in (*(rates[k] for k in sorted(self.at_risk)), tables) if r.trials]
        if not measured:
            p_col = 0.0
        elif combine is CollisionCombine.max:
            p_col = max(r.value for r in measured)
        else:
            p_col = pooled(measured).value
        pick, drop, move = (self.pooled(k) for k in ("pick", "drop", "move"))
        return TransitionProbabilities(
            pick.value if pick.trials else 1.0,
            drop.value if drop.trials else 1.0,
            move.value if move.trials else 1.0,
            p_col,
        )

    def report(self, names: list[str], conf: float) -> dict[str, Any]:
        """The pick, move and drop entries of the report (``names``: the tables')."""
        pick, move, drop = (self.pooled(k) for k in ("pick", "move", "drop"))
        slot = _slot_namer(names)
        return {
            "p_pick": {
                **pick.report(conf),
                "per_slot": {slot(d.source): self.pick[d].report(conf) for d in self.trips},
            },
            "p_move": {
                **move.report(conf),
                "per_direction": {
                    f"{names[a]}->{names[b]}": r.report(conf) for (a, b), r in self.move.items()
                },
            },
            "p_drop": {
                **drop.report(conf),
                "per_slot": {slot(d.target): self.drop[d].report(conf) for d in self.trips},
            },
        }

    def collision_report(self, names: list[str], conf: float) -> dict[str, Any]:
        """The move-pair and one-table entries of the report's ``p_collision``."""
        slot = _slot_namer(names)

        def lane(name: str) -> str:
            d = next(d for d in self.trips if d.name == name)
            return f"{name} {slot(d.source)}->{slot(d.target)}"

        def moves_report(kind: str) -> dict[str, Any]:
            by_pair = self.pairs.get(kind, {})
            return {
                **pooled(by_pair.values()).report(conf),
                "in_task_model": kind in self.at_risk if by_pair else kind in MODELLED_KINDS,
                "per_lane_pair": {
                    f"{lane(a)} vs {lane(b)}": r.report(conf) for (a, b), r in by_pair.items()
                },
            }

        pairs = self.pairs
        return {
            **{
                f"{kind}_moves": moves_report(kind)
                for kind in MODELLED_KINDS
                if kind in pairs or kind == "opposite"
            },
            "other_moves": {k: moves_report(k) for k in sorted(pairs) if k not in MODELLED_KINDS},
            "one_table": {
                **pooled(self.same_table.values()).report(conf),
                "per_table": {names[t]: r.report(conf) for t, r in self.same_table.items()},
            },
        }


def _slot_namer(names: list[str]):
    """``(table index, slot) -> "table/slot"``."""
    return lambda where: f"{names[where[0]]}/{where[1]}"
