"""Reading the abstract task state out of the PyBullet warehouse, and placing things in it.

The task level never trusts what a primitive meant to do: after every step the executor
asks the world where each object really is (resting on which table, in which slot, or
held), over which table each robot is, and rebuilds the MMDP state from that.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from htamp.config.scenario import Scenario, Table
from htamp.plan.mmdp import TaskState
from htamp.sim.warehouse import Warehouse


@dataclass(frozen=True)
class Placement:
    """Where one object is."""

    table: int | None
    """Index of the table it rests on; None when held or lying elsewhere."""
    slot: int | None
    """Slot nearest to it on that table."""
    holder: int | None
    """Index of the robot holding it, if any."""


def slot_positions(table: Table) -> np.ndarray:
    """(S, 3) world centres of a table's slots on its top."""
    return np.array([table.slot_position(s) for s in range(table.slots)])


def table_distance(table: Table, xy: np.ndarray) -> float:
    """Horizontal distance from ``xy`` to the table's footprint (0 inside it)."""
    half = np.asarray(table.size[:2]) / 2
    gap = np.maximum(np.abs(np.asarray(xy[:2]) - table.position) - half, 0.0)
    return float(np.linalg.norm(gap))


def nearest_table(scenario: Scenario, xy: np.ndarray) -> int:
    """Index of the table whose footprint is closest to ``xy`` (a robot is 'at' it)."""
    return int(np.argmin([table_distance(t, xy) for t in scenario.tables]))


def object_bottom(w: Warehouse, name: str) -> float:
    """Lowest point of an object's collision shape (m)."""
    return float(w.object_bounds(name)[0][2])


def placement(w: Warehouse, name: str, rest_tolerance: float) -> Placement:
    """Where object ``name`` is: held, resting in a table's slot, or neither (fallen)."""
    holder = w.suction.holders().get(name)
    if holder is not None:
        return Placement(None, None, holder)
    pos, bottom = w.object_position(name), object_bottom(w, name)
    for k, table in enumerate(w.scenario.tables):
        if table_distance(table, pos) == 0.0 and abs(bottom - table.height) <= rest_tolerance:
            slot = int(np.argmin(np.linalg.norm(slot_positions(table)[:, :2] - pos[:2], axis=1)))
            return Placement(k, slot, None)
    return Placement(None, None, None)


class LostObjectError(RuntimeError):
    """An object is neither held nor resting on a table (it fell): the task state is undefined."""


def read_placements(w: Warehouse, rest_tolerance: float) -> dict[str, Placement]:
    """Placement of every object, scenario order.

    Raises:
        LostObjectError: naming the first object that is neither held nor on a table.
    """
    out = {}
    for obj in w.scenario.objects:
        where = placement(w, obj.name, rest_tolerance)
        if where.table is None and where.holder is None:
            x, y, z = w.object_position(obj.name)
            raise LostObjectError(
                f"object {obj.name} is off the tables at ({x:.2f}, {y:.2f}, {z:.2f}) m"
            )
        out[obj.name] = where
    return out


def abstract_state(w: Warehouse, placements: dict[str, Placement]) -> TaskState:
    """The MMDP state of the world: robot tables, held colours, objects per table and colour."""
    sc = w.scenario
    colors = sc.colors
    by_name = {o.name: o for o in sc.objects}
    pos = w.state().pos
    loc = tuple(nearest_table(sc, pos[i]) for i in range(len(sc.robots)))
    hold = [-1] * len(sc.robots)
    counts = np.zeros((len(sc.tables), len(colors)), dtype=np.int64)
    for name, where in placements.items():
        color = colors.index(by_name[name].color)
        if where.holder is not None:
            hold[where.holder] = color
        else:
            counts[where.table, color] += 1
    return TaskState(loc, tuple(hold), tuple(map(tuple, counts.tolist())))


def reset_world(w: Warehouse, robot_positions: np.ndarray) -> None:
    """Objects back in their scenario slots at rest, grippers off, robots level at rest."""
    for i in range(len(w.scenario.robots)):
        w.suction.release(i)
    for obj in w.scenario.objects:
        place_object(w, obj.name, w.scenario.table_index(obj.table), obj.slot)
    place_robots(w, np.arange(len(w.scenario.robots)), robot_positions)


def place_object(w: Warehouse, name: str, table: int, slot: int) -> None:
    """Put object ``name`` level and at rest on slot ``slot`` of table ``table`` (index)."""
    x, y, top = w.scenario.tables[table].slot_position(slot)
    # Rest the object on the top whatever its shape: shift by its current bottom offset.
    w.set_object_position(name, [x, y, top])
    lift = top - object_bottom(w, name)
    w.set_object_position(name, [x, y, top + lift])


def place_robots(w: Warehouse, robots: np.ndarray, positions: np.ndarray) -> None:
    """Put ``robots`` level and at rest at ``positions`` ((k, 3), m)."""
    k = len(robots)
    quat = np.tile([0.0, 0.0, 0.0, 1.0], (k, 1))
    w.quads.reset(
        np.asarray(robots),
        np.asarray(positions, float).reshape(k, 3),
        quat,
        np.zeros((k, 3)),
        np.zeros((k, 3)),
    )


def attach(w: Warehouse, robot: int, name: str, gap: float) -> None:
    """Hang object ``name`` under robot ``robot`` (``gap`` below its collision shape) and grip it.

    Raises:
        RuntimeError: the gripper did not catch it (``gap`` beyond the suction reach).
    """
    pos = w.state().pos[robot]
    w.set_object_position(name, pos)
    top = w.object_bounds(name)[1][2]
    drop = top - (pos[2] - w.robot.collision_height / 2 - gap)
    w.set_object_position(name, [pos[0], pos[1], pos[2] - drop])
    if w.suction.engage(robot) != name:
        raise RuntimeError(
            f"could not attach {name} to robot {robot}: gap {gap} m is beyond the suction reach"
        )
