"""The warehouse scenario as typed, frozen data, with its geometry helpers.

:func:`htamp.config.scenario.parse_scenario` builds these from a scenario file's mapping.
"""

from __future__ import annotations

from dataclasses import dataclass, field

#: Top-level keys of a scenario that describe the world (they land under ``scenario.``).
WORLD_KEYS = ("name", "description", "workspace", "tables", "objects", "goals", "robots")
#: Top-level keys a scenario may add to override other config groups.
OVERRIDE_KEYS = ("robot", "sim", "motion", "curriculum", "task", "mission", "uncertainty")


class ScenarioError(ValueError):
    """A scenario is invalid. ``str()`` is one line: ``<file>: <key>: <problem>``."""

    def __init__(self, source: str, key: str, problem: str) -> None:
        self.source = source
        self.key = key
        self.problem = problem
        super().__init__(f"{source}: {key}: {problem}" if key else f"{source}: {problem}")


@dataclass(frozen=True)
class Workspace:
    """The flight volume: a box centred on the origin in x and y, standing on the floor."""

    size: tuple[float, float, float] = (3.0, 3.0, 3.0)
    """Extent in x, y, z (m)."""

    @property
    def low(self) -> tuple[float, float, float]:
        """Lower corner (m)."""
        return (-self.size[0] / 2, -self.size[1] / 2, 0.0)

    @property
    def high(self) -> tuple[float, float, float]:
        """Upper corner (m)."""
        return (self.size[0] / 2, self.size[1] / 2, self.size[2])


@dataclass(frozen=True)
class Table:
    """A table with ``slots`` object places in one row along its longer side."""

    name: str
    """Unique table name, referred to by objects, goals and robots."""
    position: tuple[float, float]
    """(x, y) of the table's centre (m)."""
    size: tuple[float, float, float]
    """Extent in x, y and height of the top above the floor (m)."""
    slots: int
    """Number of object places on the top."""

    @property
    def height(self) -> float:
        """Height of the table top above the floor (m)."""
        return self.size[2]

    def slot_position(self, slot: int) -> tuple[float, float, float]:
        """World (x, y, z) of the centre of ``slot`` on the table top.

        Slots are spaced evenly along the longer horizontal side, slot 0 at the most
        negative coordinate, so slots 0..S/2-1 and S/2..S-1 form two lanes.
        """
        if not 0 <= slot < self.slots:
            raise IndexError(f"table {self.name} has slots 0..{self.slots - 1}, not {slot}")
        along_y = self.size[1] >= self.size[0]
        length = self.size[1] if along_y else self.size[0]
        offset = -length / 2 + (slot + 0.5) * length / self.slots
        x, y = self.position
        return (x, y + offset, self.height) if along_y else (x + offset, y, self.height)


@dataclass(frozen=True)
class SceneObject:
    """One coloured object standing in a table slot."""

    name: str
    """Unique object name."""
    color: str
    """Colour name; it must have a goal table."""
    table: str
    """Name of the table it starts on."""
    slot: int
    """Slot index on that table."""
    size: float = 0.03
    """Edge of the cube (m), or the scale of ``mesh``."""
    mass: float = 0.005
    """Mass (kg)."""
    mesh: str | None = None
    """Optional mesh file (any format trimesh reads) instead of a cube."""


@dataclass(frozen=True)
class RobotSpec:
    """A quadrotor of the team and where it starts."""

    name: str
    """Unique robot name."""
    start_table: str
    """Table it hovers over at the start."""


@dataclass(frozen=True)
class Scenario:
    """A validated warehouse scenario."""

    name: str
    """Scenario name; one MLflow experiment per name."""
    workspace: Workspace
    """The flight volume."""
    tables: tuple[Table, ...]
    """Tables in scenario order (the order of the task-level ``move`` actions)."""
    objects: tuple[SceneObject, ...]
    """All objects."""
    goals: dict[str, str] = field(hash=False)
    """Colour -> goal table; colours are ordered as listed here."""
    robots: tuple[RobotSpec, ...] = ()
    """The team, in index order."""
    description: str = ""
    """Free text."""
    source: str = "<config>"
    """File the scenario came from, for messages."""

    @property
    def colors(self) -> tuple[str, ...]:
        """Colours in goal order (the task model's colour index)."""
        return tuple(self.goals)

    def table_index(self, name: str) -> int:
        """Index of the table called ``name``."""
        return [t.name for t in self.tables].index(name)
