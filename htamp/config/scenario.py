"""The warehouse scenario: validation of a scenario mapping into typed data.

A scenario file (see ``scenarios/*.yaml`` and the README) describes the workspace,
the tables with their slots, the coloured objects, each colour's goal table and the
robots. :func:`parse_scenario` turns the plain mapping read from such a file into a
frozen :class:`Scenario`, or raises :class:`ScenarioError` naming the file and the
offending key. Nothing in a scenario can instantiate code: ``_target_`` is refused
anywhere in it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from htamp.config.scenario_model import (
    OVERRIDE_KEYS,
    WORLD_KEYS,
    RobotSpec,
    Scenario,
    ScenarioError,
    SceneObject,
    Table,
    Workspace,
)

__all__ = [
    "OVERRIDE_KEYS",
    "WORLD_KEYS",
    "RobotSpec",
    "Scenario",
    "ScenarioError",
    "SceneObject",
    "Table",
    "Workspace",
    "find_target",
    "parse_scenario",
]

_ITEM_FIELDS = {
    "tables": ({"name", "position", "size", "slots"}, set()),
    "objects": ({"name", "color", "table", "slot"}, {"size", "mass", "mesh"}),
    "robots": ({"name", "start_table"}, set()),
}


def find_target(node: Any, path: str = "") -> str | None:
    """Return the dotted key of the first ``_target_`` found in ``node``, else None."""
    if isinstance(node, Mapping):
        for k, v in node.items():
            here = f"{path}.{k}" if path else str(k)
            if k == "_target_":
                return here
            hit = find_target(v, here)
            if hit:
                return hit
    elif isinstance(node, list | tuple):
        for i, v in enumerate(node):
            hit = find_target(v, f"{path}.{i}" if path else str(i))
            if hit:
                return hit
    return None


class _Reader:
    """Typed access to a mapping that raises ScenarioError with the dotted key."""

    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, key: str, problem: str) -> ScenarioError:
        return ScenarioError(self.source, key, problem)

    def string(self, value: Any, key: str) -> str:
        if not isinstance(value, str) or not value.strip():
            raise self.fail(key, f"expected a non-empty string, got {value!r}")
        return value

    def number(self, value: Any, key: str, positive: bool = False) -> float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.fail(key, f"expected a number, got {value!r}")
        if not math.isfinite(value):
            raise self.fail(key, f"must be a finite number, got {value!r}")
        if positive and not value > 0:
            raise self.fail(key, f"must be positive, got {value!r}")
        return float(value)

    def integer(self, value: Any, key: str, minimum: int) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.fail(key, f"expected an integer, got {value!r}")
        if value < minimum:
            raise self.fail(key, f"must be >= {minimum}, got {value}")
        return value

    def vector(self, value: Any, key: str, n: int, positive: bool = False) -> Any:
        """A tuple of ``n`` numbers (typed Any: its length is the caller's ``n``)."""
        if not isinstance(value, list | tuple) or len(value) != n:
            raise self.fail(key, f"expected a list of {n} numbers, got {value!r}")
        return tuple(self.number(v, f"{key}.{i}", positive) for i, v in enumerate(value))

    def mapping(self, value: Any, key: str) -> Mapping:
        if not isinstance(value, Mapping):
            raise self.fail(key, f"expected a mapping, got {type(value).__name__}")
        return value

    def items(self, data: Mapping, key: str) -> list[Mapping]:
        value = data.get(key)
        if not isinstance(value, list | tuple) or not value:
            raise self.fail(key, "expected a non-empty list")
        required, optional = _ITEM_FIELDS[key]
        out = []
        for i, item in enumerate(value):
            item = self.mapping(item, f"{key}.{i}")
            for k in item:
                if k not in required | optional:
                    allowed = ", ".join(sorted(required | optional))
                    raise self.fail(f"{key}.{i}.{k}", f"unknown key (allowed: {allowed})")
            for k in sorted(required):
                if k not in item or item[k] is None:
                    raise self.fail(f"{key}.{i}.{k}", "missing required key")
            out.append(item)
        return out


def _unique(reader: _Reader, names: list[str], key: str) -> None:
    seen: dict[str, int] = {}
    for i, n in enumerate(names):
        if n in seen:
            raise reader.fail(f"{key}.{i}.name", f"duplicate name {n!r} (also {key}.{seen[n]})")
        seen[n] = i


def _check_slots_fit(r: _Reader, tables: list, objects: list) -> None:
    """Every table's slots must hold the largest object side by side (any object may be
    brought to any table), and the table must be wider than it."""
    if not objects:
        return
    largest = max(o.size for o in objects)
    for i, table in enumerate(tables):
        length, width = max(table.size[:2]), min(table.size[:2])
        spacing = length / table.slots
        if spacing < largest:
            raise r.fail(
                f"tables.{i}.slots",
                f"{table.slots} slots on {table.name}'s {length:g} m side are "
                f"{spacing:.3g} m apart, less than the largest object ({largest:g} m); at most "
                f"{int(length // largest)} fit",
            )
        if width < largest:
            raise r.fail(
                f"tables.{i}.size",
                f"{table.name} is {width:g} m wide, narrower than the largest "
                f"object ({largest:g} m)",
            )


def parse_scenario(data: Any, source: str = "<config>") -> Scenario:
    """Validate a scenario mapping (world keys only) and return a :class:`Scenario`.

    Raises:
        ScenarioError: on the first problem, naming ``source`` and the dotted key.
    """
    r = _Reader(source)
    _check_keys(r, data)
    name = r.string(data["name"], "name")
    workspace = _workspace(r, data)
    tables = _tables(r, data, workspace)
    by_name = {t.name: t for t in tables}
    goals = _goals(r, data, by_name)
    objects = _objects(r, data, by_name, goals)
    _check_slots_fit(r, tables, objects)
    _unique(r, [o.name for o in objects], "objects")
    for color, goal in goals.items():
        bound = sum(1 for o in objects if goals[o.color] == goal)
        if bound > by_name[goal].slots:
            raise r.fail(
                f"goals.{color}",
                f"{bound} objects have goal {goal}, which has {by_name[goal].slots} slots",
            )
    if len(objects) > sum(t.slots for t in tables):
        raise r.fail("objects", "more objects than slots")
    robots = _robots(r, data, by_name)
    description = data.get("description") or ""
    if not isinstance(description, str):
        raise r.fail("description", f"expected a string, got {description!r}")
    return Scenario(
        name=name,
        workspace=workspace,
        tables=tuple(tables),
        objects=tuple(objects),
        goals=goals,
        robots=tuple(robots),
        description=description,
        source=source,
    )


def _check_keys(r: _Reader, data: Any) -> None:
    """A mapping of known keys with every required one, and no ``_target_`` anywhere."""
    if not isinstance(data, Mapping):
        raise r.fail("", f"a scenario must be a mapping of keys, got {type(data).__name__}")
    target = find_target(data)
    if target:
        raise r.fail(
            target, "'_target_' is not allowed in a scenario (scenarios never instantiate code)"
        )
    for k in data:
        if k not in WORLD_KEYS and k not in OVERRIDE_KEYS:
            raise r.fail(str(k), f"unknown key (allowed: {', '.join(WORLD_KEYS + OVERRIDE_KEYS)})")
    for k in ("name", "tables", "objects", "goals", "robots"):
        if k not in data or data[k] is None:
            raise r.fail(k, "missing required key")


def _workspace(r: _Reader, data: Mapping) -> Workspace:
    ws_data = r.mapping(data.get("workspace", {"size": [3.0, 3.0, 3.0]}), "workspace")
    for k in ws_data:
        if k != "size":
            raise r.fail(f"workspace.{k}", "unknown key (allowed: size)")
    return Workspace(r.vector(ws_data.get("size"), "workspace.size", 3, positive=True))


def _tables(r: _Reader, data: Mapping, workspace: Workspace) -> list[Table]:
    """The tables, each inside the workspace and lower than it, names unique."""
    lo, hi = workspace.low, workspace.high
    tables = []
    for i, t in enumerate(r.items(data, "tables")):
        key = f"tables.{i}"
        table = Table(
            name=r.string(t["name"], f"{key}.name"),
            position=r.vector(t["position"], f"{key}.position", 2),
            size=r.vector(t["size"], f"{key}.size", 3, positive=True),
            slots=r.integer(t["slots"], f"{key}.slots", 1),
        )
        for axis in range(2):
            half = table.size[axis] / 2
            if table.position[axis] - half < lo[axis] or table.position[axis] + half > hi[axis]:
                raise r.fail(
                    f"{key}.position",
                    f"table {table.name!r} extends outside the workspace {workspace.size}",
                )
        if table.height >= hi[2]:
            raise r.fail(
                f"{key}.size", f"table {table.name!r} is not lower than the workspace ({hi[2]} m)"
            )
        tables.append(table)
    _unique(r, [t.name for t in tables], "tables")
    return tables


def _goals(r: _Reader, data: Mapping, by_name: dict[str, Table]) -> dict[str, str]:
    """Colour -> goal table, each table a known one."""
    goals_data = r.mapping(data["goals"], "goals")
    if not goals_data:
        raise r.fail("goals", "expected at least one colour -> table entry")
    goals = {}
    for color, table in goals_data.items():
        color = r.string(color, "goals")
        goals[color] = r.string(table, f"goals.{color}")
        if goals[color] not in by_name:
            raise r.fail(
                f"goals.{color}", f"unknown table {table!r} (tables: {', '.join(by_name)})"
            )
    return goals


def _objects(
    r: _Reader, data: Mapping, by_name: dict[str, Table], goals: dict[str, str]
) -> list[SceneObject]:
    """The objects, each on a known table's free slot, its colour with a goal."""
    objects = []
    occupied: dict[tuple[str, int], int] = {}
    for i, o in enumerate(r.items(data, "objects")):
        key = f"objects.{i}"
        obj = SceneObject(
            name=r.string(o["name"], f"{key}.name"),
            color=r.string(o["color"], f"{key}.color"),
            table=r.string(o["table"], f"{key}.table"),
            slot=r.integer(o["slot"], f"{key}.slot", 0),
            size=r.number(o.get("size", 0.03), f"{key}.size", positive=True),
            mass=r.number(o.get("mass", 0.005), f"{key}.mass", positive=True),
            mesh=r.string(o["mesh"], f"{key}.mesh") if o.get("mesh") is not None else None,
        )
        if obj.table not in by_name:
            raise r.fail(
                f"{key}.table", f"unknown table {obj.table!r} (tables: {', '.join(by_name)})"
            )
        if obj.slot >= by_name[obj.table].slots:
            raise r.fail(
                f"{key}.slot",
                f"slot {obj.slot} out of range: {obj.table} has slots 0..{by_name[obj.table].slots - 1}",
            )
        if obj.color not in goals:
            raise r.fail(f"{key}.color", f"colour {obj.color!r} has no goal table under 'goals'")
        if (obj.table, obj.slot) in occupied:
            other = occupied[(obj.table, obj.slot)]
            raise r.fail(
                f"{key}.slot", f"{obj.table} slot {obj.slot} already holds objects.{other}"
            )
        occupied[(obj.table, obj.slot)] = i
        objects.append(obj)
    return objects


def _robots(r: _Reader, data: Mapping, by_name: dict[str, Table]) -> list[RobotSpec]:
    """The robots, each starting at a known table, names unique."""
    robots = []
    for i, rb in enumerate(r.items(data, "robots")):
        key = f"robots.{i}"
        robot = RobotSpec(
            r.string(rb["name"], f"{key}.name"), r.string(rb["start_table"], f"{key}.start_table")
        )
        if robot.start_table not in by_name:
            raise r.fail(
                f"{key}.start_table",
                f"unknown table {robot.start_table!r} (tables: {', '.join(by_name)})",
            )
        robots.append(robot)
    _unique(r, [rb.name for rb in robots], "robots")
    return robots
