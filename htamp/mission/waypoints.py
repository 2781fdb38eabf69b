"""Task action -> primitive, planned from the world as it is at the start of a step.

docs/architecture.md section 6: ``pick`` flies over the next misplaced object's slot at
cruise height, descends until suction can engage, grips, climbs; ``drop`` flies over the
first free slot of the current table, descends, releases, climbs; ``move`` climbs to
cruise height, flies to the destination table and holds over it; ``wait`` holds. The
choices mirror the task model's rules: a pick takes the misplaced colour of lowest index
(then the lowest slot), robots plan in index order and a lower-index robot's pick or drop
reserves its object or slot for the step. A loaded robot's move ends over the slot it will
drop into, an empty one's over the object it will pick next, so the paths between tables
are the scenario's delivery lanes; moves are planned after the step's picks and drops
(:meth:`htamp.mission.executor.MissionExecutor.plan`), so they avoid what those reserve.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import linear_sum_assignment

from htamp.config.mission import DropSlotRule, MissionConfig
from htamp.mission.primitives import Fly, Grip, Hold, Primitive, Release, Segment
from htamp.mission.world import Placement, nearest_table, object_bottom, slot_positions
from htamp.sim.warehouse import Warehouse


@dataclass
class StepView:
    """The world at the start of a step, plus what robots planned so far reserved."""

    placements: dict[str, Placement]
    """Where every object is."""
    refs: np.ndarray
    """(n, 3) every robot's reference point at the start of the step (m)."""
    taken: set[str] = field(default_factory=set)
    """Objects a lower-index robot's pick means to take this step."""
    filled: set[tuple[int, int]] = field(default_factory=set)
    """(table, slot) a lower-index robot's drop means to fill this step."""
    arriving: dict[tuple[int, bool], int] = field(default_factory=dict)
    """(table, loaded) -> robots planned so far to fly there this step, loaded or empty."""
    arrivals: list[tuple[int, np.ndarray]] = field(default_factory=list)
    """(table, xy) where the robots planned so far end their moves this step."""
    bound: set[tuple[int, int]] = field(default_factory=set)
    """(table, slot) a loaded robot planned so far flies to this step."""


def least_travel(starts: np.ndarray, ends: np.ndarray) -> list[int]:
    """For robots at ``starts`` ((k, 2) m) and spots ``ends`` ((k, 2)), the spot index of each
    robot in the assignment of least total straight-line travel (whose paths never cross)."""
    if len(starts) < 2:
        return list(range(len(starts)))
    cost = np.linalg.norm(starts[:, None] - ends[None], axis=2)
    return [int(c) for c in linear_sum_assignment(cost)[1]]


class PrimitivePlanner:
    """Plans the primitives of one warehouse."""

    def __init__(self, w: Warehouse, cfg: MissionConfig) -> None:
        """Planner for ``w``; remembers which slots were empty at the mission's start."""
        self.w = w
        self.cfg = cfg
        self.flight = cfg.flight
        """Speeds and tolerances."""
        sc = w.scenario
        self.goal = [sc.table_index(sc.goals[o.color]) for o in sc.objects]
        """Goal table index of each object (scenario order)."""
        self._index = {o.name: k for k, o in enumerate(sc.objects)}
        self._color = {o.name: sc.colors.index(o.color) for o in sc.objects}
        self._slots = [slot_positions(t) for t in sc.tables]
        used = {(sc.table_index(o.table), o.slot) for o in sc.objects}
        self.start_free = [
            [s for s in range(t.slots) if (k, s) not in used] for k, t in enumerate(sc.tables)
        ]
        """Per table, the slots empty when the mission started."""

    # ------------------------------------------------------------------ world queries
    def misplaced_on(self, table: int, view: StepView) -> list[str]:
        """Objects resting on ``table`` away from their goal and not taken, in pick order."""
        found = [
            (self._color[name], where.slot, name)
            for name, where in view.placements.items()
            if where.table == table
            and self.goal[self._index[name]] != table
            and name not in view.taken
        ]
        return [name for *_, name in sorted(found)]

    def free_slots(self, table: int, view: StepView) -> list[int]:
        """Free, unreserved slots of ``table`` in the order ``flight.drop_slots`` prefers."""
        used = {where.slot for where in view.placements.values() if where.table == table}
        free = [
            s
            for s in range(self.w.scenario.tables[table].slots)
            if s not in used and (table, s) not in view.filled
        ]
        if DropSlotRule(self.flight.drop_slots) is DropSlotRule.start_free_first:
            first = set(self.start_free[table])
            free.sort(key=lambda s: (s not in first, s))
        return free

    def robot_table(self, robot: int) -> int:
        """The table robot ``robot`` is over (nearest footprint)."""
        return nearest_table(self.w.scenario, self.w.state().pos[robot])

    # ------------------------------------------------------------------ segments
    def _cruise(self, xy: np.ndarray) -> np.ndarray:
        return np.array([xy[0], xy[1], self.cfg.cruise_height])

    def _climb(self, ref: np.ndarray) -> list[Segment]:
        if abs(ref[2] - self.cfg.cruise_height) <= self.flight.waypoint_tolerance / 2:
            return []
        return [Fly(self._cruise(ref), self.flight.vertical_speed, settle=False)]

    def _descend(self, goal: np.ndarray) -> list[Segment]:
        """Over ``goal`` at cruise height, then down to the start of the slow final approach."""
        fl = self.flight
        return [
            Fly(self._cruise(goal), fl.cruise_speed, settle=False),
            Fly(goal + [0.0, 0.0, fl.approach_distance], fl.vertical_speed, settle=True),
        ]

    def _travel(self, ref: np.ndarray, goal_xy: np.ndarray) -> list[Segment]:
        """Climb, then fly at cruise height to ``goal_xy``, ``lane_offset`` to the right."""
        fl = self.flight
        segs = self._climb(ref)
        start, end = self._cruise(ref), self._cruise(goal_xy)
        heading = end[:2] - start[:2]
        length = float(np.linalg.norm(heading))
        if fl.lane_offset and length > 0:
            right = np.array([heading[1], -heading[0], 0.0]) / length * fl.lane_offset
            segs += [
                Fly(start + right, fl.cruise_speed, settle=False),
                Fly(end + right, fl.cruise_speed, settle=False),
            ]
        return segs + [Fly(end, fl.cruise_speed, settle=True)]

    def hold(self, action: str, valid: bool = True) -> Primitive:
        """Hold position for ``flight.wait_s`` (a wait, or an action that cannot be attempted)."""
        return Primitive(action, [Hold(self.flight.wait_s)], valid=valid)

    # ------------------------------------------------------------------ primitives
    def pick(
        self, robot: int, ref: np.ndarray, view: StepView, target: str | None = None
    ) -> Primitive:
        """Descend over the next misplaced object on this table (or ``target``), grip it, climb."""
        table = self.robot_table(robot)
        targets = self.misplaced_on(table, view) if target is None else [target]
        if self.w.suction.held(robot) is not None or not targets:
            return self.hold("pick", valid=False)
        name = targets[0]
        view.taken.add(name)
        fl, w = self.flight, self.w
        top = w.object_bounds(name)[1][2]
        centre = w.object_position(name)
        bottom = np.array(
            [centre[0], centre[1], top + w.robot.collision_height / 2 + fl.engage_gap]
        )
        segs = (
            self._climb(ref)
            + self._descend(bottom)
            + [
                Grip(name, bottom, fl.approach_speed, fl.engage_timeout_s),
                Fly(self._cruise(bottom), fl.vertical_speed, settle=True),
            ]
        )
        return Primitive("pick", segs, target=name)

    def drop(
        self, robot: int, ref: np.ndarray, view: StepView, slot: int | None = None
    ) -> Primitive:
        """Carry the held object down onto the preferred free slot (or ``slot``), release it, climb."""
        name = self.w.suction.held(robot)
        table = self.robot_table(robot)
        slots = self.free_slots(table, view) if slot is None else [slot]
        if name is None or not slots:
            return self.hold("drop", valid=False)
        slot = self._under(robot, table, slots)
        view.filled.add((table, slot))
        fl, w = self.flight, self.w
        pos, obj = w.state().pos[robot], w.object_position(name)
        # Aim the object, not the robot, at the slot: the grip may have caught it off-centre.
        centre = self._slots[table][slot]
        goal = np.array(
            [
                centre[0] + pos[0] - obj[0],
                centre[1] + pos[1] - obj[1],
                centre[2] + fl.drop_clearance + pos[2] - object_bottom(w, name),
            ]
        )
        segs = (
            self._climb(ref)
            + self._descend(goal)
            + [
                Fly(goal, fl.approach_speed, settle=True, until_set_down=True),
                Release(fl.release_settle_s),
                Fly(self._cruise(goal), fl.vertical_speed, settle=True),
            ]
        )
        return Primitive("drop", segs, target=name)

    def _under(self, robot: int, table: int, slots: list[int]) -> int:
        """The slot of ``slots`` the robot hovers over (where its move ended), else the first."""
        xy = self.w.state().pos[robot][:2]
        dist = np.linalg.norm(self._slots[table][slots][:, :2] - xy, axis=1)
        near = int(np.argmin(dist))
        return slots[near] if dist[near] <= 2 * self.flight.waypoint_tolerance else slots[0]

    def arrival(self, robot: int, ref: np.ndarray, table: int, view: StepView) -> np.ndarray:
        """Where a move to ``table`` ends (xy): over the slot a loaded robot will drop into,
        over the object an empty one will pick, else over the slot farthest from the other
        robots (an idle robot must not park on top of a working one).

        Several robots flying to one table in one step end over different spots: the
        k-th empty one over the k-th object in pick order (the one it gets when they pick
        together), the first loaded one over the first free slot, later loaded ones over
        the free slot farthest from the spots already chosen (a drop takes the free slot
        the robot hovers over, :meth:`drop`)."""
        loaded = self.w.suction.held(robot) is not None
        k = view.arriving.get((table, loaded), 0)
        view.arriving[(table, loaded)] = k + 1
        here = [xy for t, xy in view.arrivals if t == table]  # spots chosen at this table
        xy = None
        if loaded:
            free = [s for s in self.free_slots(table, view) if (table, s) not in view.bound]
            if free:
                spots = self._slots[table][free][:, :2]
                pick = int(np.argmax(self._clearance(spots, here))) if here else 0
                view.bound.add((table, free[pick]))
                xy = spots[pick]
        else:
            targets = self.misplaced_on(table, view)
            if len(targets) > k:
                xy = self.w.object_position(targets[k])[:2]
        if xy is None:
            slots = self._slots[table][:, :2]
            others = [r[:2] for i, r in enumerate(view.refs) if i != robot] + here
            if others:
                xy = slots[int(np.argmax(self._clearance(slots, others)))]
            else:
                xy = slots[int(np.argmin(np.linalg.norm(slots - ref[:2], axis=1)))]
        view.arrivals.append((table, np.asarray(xy, dtype=float)))
        return xy

    def arrivals(
        self, robots: list[int], refs: np.ndarray, table: int, view: StepView
    ) -> dict[int, np.ndarray]:
        """Where the moves of ``robots`` (index order) to ``table`` in one step end (xy).

        The spots are chosen as :meth:`arrival` chooses them; the loaded robots among them
        then trade their drop spots for the assignment of least total travel
        (:func:`least_travel`), so their paths do not cross: two robots leaving one table
        for the same other table would otherwise swap sides on the way."""
        spots = {i: self.arrival(i, refs[i], table, view) for i in robots}
        loaded = [i for i in robots if self.w.suction.held(i) is not None]
        order = least_travel(
            np.array([refs[i][:2] for i in loaded]), np.array([spots[i] for i in loaded])
        )
        spots.update({i: spots[loaded[k]] for i, k in zip(loaded, order, strict=True)})
        return spots

    @staticmethod
    def _clearance(spots: np.ndarray, others: list[np.ndarray]) -> np.ndarray:
        """(S,) distance from each spot (xy) to the nearest of ``others``."""
        return np.linalg.norm(spots[:, None] - np.array(others)[None], axis=2).min(1)

    def move(
        self,
        robot: int,
        ref: np.ndarray,
        table: int,
        view: StepView,
        arrival: np.ndarray | None = None,
    ) -> Primitive:
        """Climb, fly to ``table`` (to ``arrival`` when given) and hold over it."""
        if table == self.robot_table(robot):
            return self.hold("move")  # own table: nothing to do (docs/architecture.md section 5)
        goal = (
            self.arrival(robot, ref, table, view) if arrival is None else np.asarray(arrival, float)
        )
        return Primitive("move", self._travel(ref, goal))

    def retreat(self, ref: np.ndarray, home: np.ndarray) -> Primitive:
        """Back to ``home`` (xy) at cruise height: a colliding robot's action has no effect."""
        return Primitive("retreat", self._travel(ref, home))
