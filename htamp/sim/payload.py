"""A held object for motion evaluation: a small cube fixed under each robot, as suction holds it.

In the warehouse, :class:`htamp.sim.suction.SuctionGrippers` holds an object with a
fixed PyBullet constraint in the pose it had when grabbed: under the robot, touching
its collision shape. Here the same constraint is made directly (the motion world has
no tables to pick from), so the policy feels the object's mass and inertia exactly as
in a mission. Payloads never collide (a hundred robots share one evaluation world).
"""

from __future__ import annotations

from htamp.config.robot import RobotConfig
from htamp.config.sim import SuctionConfig
from htamp.sim.bullet import free_motion, p
from htamp.sim.pybullet_quad import PyBulletQuads


def attach_payloads(
    quads: PyBulletQuads,
    robot: RobotConfig,
    mass: float,
    size: float,
    suction: SuctionConfig | None = None,
) -> list[int]:
    """Hang a cube of ``mass`` (kg) and edge ``size`` (m) under every robot.

    Robots must already be where their episode starts (the cube is placed relative to
    each robot's current pose). Returns the cube body ids.
    """
    if mass <= 0 or size <= 0:
        raise ValueError(f"a payload needs a positive mass and size, got {mass} kg, {size} m")
    suction = suction or SuctionConfig()
    client = quads.client
    half = size / 2.0
    drop = robot.collision_height / 2.0 + half  # cube centre below the body centre
    shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=[half] * 3, physicsClientId=client)
    ids = []
    state = quads.state()
    for i, body in enumerate(quads.body_ids):
        pos, orn = p.multiplyTransforms(
            state.pos[i].tolist(), state.quat[i].tolist(), [0.0, 0.0, -drop], [0.0, 0.0, 0.0, 1.0]
        )
        cube = p.createMultiBody(mass, shape, -1, pos, orn, physicsClientId=client)
        free_motion(client, cube)
        p.setCollisionFilterGroupMask(cube, -1, 0, 0, physicsClientId=client)
        p.resetBaseVelocity(
            cube, state.vel[i].tolist(), state.angvel[i].tolist(), physicsClientId=client
        )
        cid = p.createConstraint(
            body,
            -1,
            cube,
            -1,
            p.JOINT_FIXED,
            [0, 0, 0],
            [0.0, 0.0, -drop],
            [0, 0, 0],
            physicsClientId=client,
        )
        p.changeConstraint(cid, maxForce=suction.max_force, physicsClientId=client)
        ids.append(cube)
    quads.invalidate()
    return ids
