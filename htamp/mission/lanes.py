"""Delivery lanes: the trips the measured uncertainty flies, and the pairs of them flown at once.

A *delivery* is one misplaced object's trip from its start slot to the slot the mission
would drop it into; its *lane* is (source table, goal table). Two deliveries flown at
the same time meet in one of a few ways (:func:`move_kind`); :func:`move_pairs` lists
the pairs :mod:`htamp.mission.estimate` flies, one list for every pair of lanes.
"""

from __future__ import annotations

from dataclasses import dataclass

from htamp.mission.executor import MissionExecutor
from htamp.mission.waypoints import StepView
from htamp.mission.world import read_placements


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


MODELLED_KINDS = ("opposite", "converging")
"""The kinds of move pairs :meth:`TaskMMDP.at_risk` can put at risk (the others never are)."""


def move_kind(a: Delivery, b: Delivery) -> str:
    """How the lanes of two deliveries flown at once meet: ``opposite``, ``converging``,
    ``same lane``, ``diverging``, ``chained`` (one arrives where the other leaves) or
    ``crossing`` (four different tables)."""
    (a0, a1), (b0, b1) = (a.source[0], a.target[0]), (b.source[0], b.target[0])
    if (a0, a1) == (b1, b0):
        return "opposite"
    if a1 == b1:
        return "same lane" if a0 == b0 else "converging"
    if a0 == b0:
        return "diverging"
    return "chained" if a1 == b0 or b1 == a0 else "crossing"


def move_pairs(trips: list[Delivery]) -> list[tuple[Delivery, Delivery]]:
    """The pairs of deliveries whose moves are flown at once, one list for every pair of lanes.

    Opposite lanes pair their k-th deliveries (the lockstep in which a plan that moves
    both robots at once flies them); one lane pairs its consecutive deliveries; any other
    two lanes pair every delivery of one with every delivery of the other, since which
    of them meet depends on the plan (two robots converging on a table meet over
    neighbouring slots, not over the k-th ones)."""
    lanes: dict[tuple[int, int], list[Delivery]] = {}
    for d in trips:
        lanes.setdefault((d.source[0], d.target[0]), []).append(d)
    keys = sorted(lanes)
    out: list[tuple[Delivery, Delivery]] = []
    for x, first in enumerate(keys):
        for second in keys[x:]:
            ab, ba = lanes[first], lanes[second]
            if first == second:
                out += zip(ab, ab[1:], strict=False)
            elif first == second[::-1]:
                out += zip(ab, ba, strict=False)
            else:
                out += [(a, b) for a in ab for b in ba]
    return out
