"""Contact reports from PyBullet: robot-robot and robot-world (floor, tables, objects)."""

from __future__ import annotations

from dataclasses import dataclass, field

from htamp.sim.bullet import p


@dataclass
class Contacts:
    """Who touches whom right now (after the last physics step)."""

    robot_robot: list[tuple[int, int]] = field(default_factory=list)
    """Pairs (i, j), i < j, of robot indices in contact."""
    robot_world: list[tuple[int, str]] = field(default_factory=list)
    """(robot index, name of the floor/table/object it touches); the object a robot
    holds does not count."""

    def robot_collided(self, robot: int) -> bool:
        """Whether robot ``robot`` touches another robot or anything in the world."""
        return any(robot in pair for pair in self.robot_robot) or any(
            i == robot for i, _ in self.robot_world
        )


def report_contacts(
    client: int,
    robot_ids: list[int],
    world_names: dict[int, str],
    held: dict[int, int] | None = None,
) -> Contacts:
    """Contacts of every robot.

    Args:
        client: the PyBullet client.
        robot_ids: body id of each robot, robot order.
        world_names: body id -> name of every non-robot body (floor, tables, objects).
        held: robot index -> body id of the object it holds (ignored as a contact).
    """
    held = held or {}
    index = {body: i for i, body in enumerate(robot_ids)}
    out = Contacts()
    for i, body in enumerate(robot_ids):
        touched = {pt[2] for pt in p.getContactPoints(bodyA=body, physicsClientId=client)}
        for other in sorted(touched):
            if other in index:
                if i < index[other]:
                    out.robot_robot.append((i, index[other]))
            elif other != held.get(i) and other in world_names:
                out.robot_world.append((i, world_names[other]))
    return out
