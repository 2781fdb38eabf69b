"""Pin PyBullet's external force/torque frames that htamp.sim.pybullet_quad relies on.

Before bullet3 PR #3950, applyExternalTorque on a base swapped LINK_FRAME and
WORLD_FRAME (bullet3 issue #1949); this fails if a PyBullet build behaves that way.
"""

from __future__ import annotations

import numpy as np
import pybullet as p
import pytest

from htamp.config.sim import SimConfig
from htamp.sim.bullet import connect_direct, disconnect, free_motion


@pytest.fixture
def body():
    client = connect_direct(SimConfig(gravity=0.0))
    col = p.createCollisionShape(p.GEOM_SPHERE, radius=0.1, physicsClientId=client)
    b = p.createMultiBody(1.0, col, -1, [0, 0, 1], physicsClientId=client)
    free_motion(client, b, [1.0, 2.0, 3.0])
    # body x = world x, body y = world z, body z = world -y
    q = p.getQuaternionFromEuler([np.pi / 2, 0, 0])
    p.resetBasePositionAndOrientation(b, [0, 0, 1], q, physicsClientId=client)
    yield client, b
    disconnect(client)


def _impulse(client, b, apply) -> tuple[np.ndarray, np.ndarray]:
    apply()
    p.stepSimulation(physicsClientId=client)
    lin, ang = p.getBaseVelocity(b, physicsClientId=client)
    return np.array(lin), np.array(ang)


def test_link_frame_torque_is_about_body_axes(body):
    client, b = body
    impulse = 240.0  # N m over one 1/240 s step -> 1 N m s
    _, ang = _impulse(
        client,
        b,
        lambda: p.applyExternalTorque(b, -1, [0, 0, impulse], p.LINK_FRAME, physicsClientId=client),
    )
    np.testing.assert_allclose(ang, [0, -1 / 3, 0], atol=1e-12)  # about body z = world -y, Izz = 3


def test_world_frame_torque_is_about_world_axes(body):
    client, b = body
    _, ang = _impulse(
        client,
        b,
        lambda: p.applyExternalTorque(b, -1, [0, 0, 240.0], p.WORLD_FRAME, physicsClientId=client),
    )
    np.testing.assert_allclose(ang, [0, 0, 0.5], atol=1e-12)  # world z = body y, Iyy = 2


def test_link_frame_force_at_arm_gives_force_and_moment(body):
    client, b = body
    lin, ang = _impulse(
        client,
        b,
        lambda: p.applyExternalForce(
            b, -1, [0, 0, 240.0], [1, 0, 0], p.LINK_FRAME, physicsClientId=client
        ),
    )
    np.testing.assert_allclose(lin, [0, -1, 0], atol=1e-12)  # along body z = world -y
    np.testing.assert_allclose(ang, [0, 0, -0.5], atol=1e-12)  # r x F = -240 z (world), Iyy = 2
