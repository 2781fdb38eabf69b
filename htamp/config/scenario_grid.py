"""Warehouses of any size, written out as scenario mappings (for scaling studies and tests).

:func:`ring_scenario` places ``tables`` tables on a ring, one colour per table, and
deals the objects round-robin so that every object starts one table away from its
goal; robots start at the tables in turn. The result is a plain mapping in the scenario
format of docs/architecture.md section 7 (dump it with ``yaml.safe_dump`` to get a file),
parsed like any user's file.
"""

from __future__ import annotations

import math
from typing import Any


def ring_scenario(
    robots: int, tables: int, objects: int, radius: float | None = None
) -> dict[str, Any]:
    """The scenario mapping of a ring warehouse.

    Args:
        robots: quadrotors (at least 1).
        tables: tables, and colours (at least 2).
        objects: objects, dealt round-robin over the colours.
        radius: of the ring of table centres in m; by default wide enough for
            0.5 m x 1.0 m tables 0.8 m apart.
    """
    if robots < 1 or tables < 2 or objects < 1:
        raise ValueError(
            f"need robots >= 1, tables >= 2, objects >= 1; got {robots}, {tables}, {objects}"
        )
    radius = radius or max(0.9, 1.3 / (2 * math.sin(math.pi / tables)))
    slots = math.ceil(objects / tables) * 2  # room for a table's own objects and its deliveries
    names = [f"table_{k + 1}" for k in range(tables)]
    colors = [f"color_{k + 1}" for k in range(tables)]
    placed = [0] * tables
    objs = []
    for j in range(objects):
        color = j % tables
        start = (color + 1) % tables
        objs.append(
            {
                "name": f"o{j + 1}",
                "color": colors[color],
                "table": names[start],
                "slot": placed[start],
            }
        )
        placed[start] += 1
    angles = [2 * math.pi * k / tables for k in range(tables)]
    size = 2 * radius + 2.0
    return {
        "name": f"ring_{robots}r_{tables}t_{objects}o",
        "workspace": {"size": [round(size, 3), round(size, 3), 3.0]},
        "tables": [
            {
                "name": n,
                "position": [round(radius * math.cos(a), 3), round(radius * math.sin(a), 3)],
                "size": [0.5, 1.0, 0.4],
                "slots": slots,
            }
            for n, a in zip(names, angles, strict=True)
        ],
        "objects": objs,
        "goals": dict(zip(colors, names, strict=True)),
        "robots": [
            {"name": f"quad_{r + 1}", "start_table": names[r % tables]} for r in range(robots)
        ],
    }
