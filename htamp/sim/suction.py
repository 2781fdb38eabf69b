"""Suction grippers: a fixed constraint between a robot's body and an object.

A robot grabs an object only if the object's surface is within
:attr:`~htamp.config.sim.SuctionConfig.max_distance` of the robot's collision shape
(``getClosestPoints``); the object is then held rigidly in the pose it had relative to
the robot at that moment, so nothing jumps. Bullet solves the constraint with the rest
of the world: the payload's weight and inertia act on the robot, and the motion policy
feels them. Collisions between a robot and the object it holds are switched off while
it holds it.
"""

from __future__ import annotations

from htamp.config.sim import SuctionConfig
from htamp.sim.bullet import p


class SuctionGrippers:
    """One gripper per robot; robots and objects are PyBullet body ids."""

    def __init__(
        self, client: int, robot_ids: list[int], object_ids: dict[str, int], cfg: SuctionConfig
    ) -> None:
        """Grippers for ``robot_ids`` (robot order) over the named objects."""
        self.client = client
        self.robot_ids = list(robot_ids)
        self.object_ids = dict(object_ids)
        self.cfg = cfg
        self._held: list[str | None] = [None] * len(robot_ids)
        self._constraints: list[int | None] = [None] * len(robot_ids)

    def held(self, robot: int) -> str | None:
        """Name of the object robot ``robot`` holds, or None."""
        return self._held[robot]

    def holders(self) -> dict[str, int]:
        """Held object name -> index of the robot holding it."""
        return {name: i for i, name in enumerate(self._held) if name is not None}

    def nearest(self, robot: int) -> tuple[str, float] | None:
        """The free object closest to robot ``robot`` within reach, and its distance (m)."""
        body, taken = self.robot_ids[robot], set(self.holders())
        best: tuple[str, float] | None = None
        for name, obj in self.object_ids.items():
            if name in taken:
                continue
            points = p.getClosestPoints(
                body, obj, self.cfg.max_distance, physicsClientId=self.client
            )
            if points:
                d = min(pt[8] for pt in points)
                if best is None or d < best[1]:
                    best = (name, d)
        return best

    def set_down(self, robot: int) -> bool:
        """Whether the object robot ``robot`` holds touches anything (a table, another
        object) after the last physics step; False with an empty hand."""
        name = self._held[robot]
        if name is None:
            return False
        obj = self.object_ids[name]
        return bool(p.getContactPoints(bodyA=obj, physicsClientId=self.client))

    def engage(self, robot: int) -> str | None:
        """Switch suction on: grab the nearest free object within reach.

        Returns:
            The object's name, or None when the hand is full or nothing is in reach.
        """
        if self._held[robot] is not None:
            return None
        hit = self.nearest(robot)
        if hit is None:
            return None
        name = hit[0]
        body, obj, c = self.robot_ids[robot], self.object_ids[name], self.client
        r_pos, r_orn = p.getBasePositionAndOrientation(body, physicsClientId=c)
        o_pos, o_orn = p.getBasePositionAndOrientation(obj, physicsClientId=c)
        inv_pos, inv_orn = p.invertTransform(r_pos, r_orn)
        rel_pos, rel_orn = p.multiplyTransforms(inv_pos, inv_orn, o_pos, o_orn)
        cid = p.createConstraint(
            body,
            -1,
            obj,
            -1,
            p.JOINT_FIXED,
            [0, 0, 0],
            rel_pos,
            [0, 0, 0],
            rel_orn,
            [0, 0, 0, 1],
            physicsClientId=c,
        )
        p.changeConstraint(cid, maxForce=self.cfg.max_force, physicsClientId=c)
        p.setCollisionFilterPair(body, obj, -1, -1, 0, physicsClientId=c)
        self._held[robot], self._constraints[robot] = name, cid
        return name

    def release(self, robot: int) -> str | None:
        """Switch suction off; returns the name of the object let go, or None."""
        name, cid = self._held[robot], self._constraints[robot]
        if name is None or cid is None:
            return None
        p.removeConstraint(cid, physicsClientId=self.client)
        p.setCollisionFilterPair(
            self.robot_ids[robot], self.object_ids[name], -1, -1, 1, physicsClientId=self.client
        )
        self._held[robot], self._constraints[robot] = None, None
        return name
