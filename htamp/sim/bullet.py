"""Thin helpers around a PyBullet DIRECT client (no GUI, no display, no URDF files)."""

from __future__ import annotations

import os
from types import ModuleType

import numpy as np
import trimesh

from htamp.config.sim import SimConfig


def _import_pybullet_quietly() -> ModuleType:
    """Import pybullet once with stderr muted: its C extension prints a build-time
    banner there on import, which would break one-line error output and clutter logs."""
    try:
        fd = os.dup(2)
    except OSError:
        import pybullet

        return pybullet
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 2)
        import pybullet
    finally:
        os.dup2(fd, 2)
        os.close(fd)
        os.close(devnull)
    return pybullet


p = _import_pybullet_quietly()
"""The pybullet module; the other modules of :mod:`htamp.sim` import it from here."""


def connect_direct(sim: SimConfig) -> int:
    """Open a headless PyBullet client with the simulation's gravity and time step.

    Returns:
        The client id to pass as ``physicsClientId`` everywhere.
    """
    client = p.connect(p.DIRECT)
    if client < 0:
        raise RuntimeError("could not open a PyBullet DIRECT client")
    p.setGravity(0.0, 0.0, -sim.gravity, physicsClientId=client)
    p.setTimeStep(1.0 / sim.physics_hz, physicsClientId=client)
    return client


def disconnect(client: int) -> None:
    """Close a client if it is still open."""
    if p.isConnected(client):
        p.disconnect(client)


def mesh_visual(client: int, mesh: trimesh.Trimesh, rgba: list[float]) -> int:
    """A visual shape from a triangle mesh given as arrays (nothing written to disk)."""
    return p.createVisualShape(
        p.GEOM_MESH,
        vertices=np.asarray(mesh.vertices).tolist(),
        indices=np.asarray(mesh.faces).reshape(-1).tolist(),
        rgbaColor=rgba,
        physicsClientId=client,
    )


def convex_collision(client: int, mesh: trimesh.Trimesh) -> int:
    """A collision shape: the convex hull of the mesh's vertices."""
    return p.createCollisionShape(
        p.GEOM_MESH, vertices=np.asarray(mesh.vertices).tolist(), physicsClientId=client
    )


def free_motion(client: int, body: int, inertia: list[float] | None = None) -> None:
    """Make ``body`` obey only the forces we apply: no damping, never asleep.

    Bullet damps multibody velocities by default (0.04 per second, linear and angular)
    and puts resting bodies to sleep, where external forces are ignored; neither is in
    our equations of motion.
    """
    kwargs = {} if inertia is None else {"localInertiaDiagonal": list(inertia)}
    p.changeDynamics(
        body,
        -1,
        linearDamping=0.0,
        angularDamping=0.0,
        activationState=p.ACTIVATION_STATE_DISABLE_SLEEPING,
        physicsClientId=client,
        **kwargs,
    )


LEVEL = (0.0, 0.0, 0.0, 1.0)
"""The identity quaternion (x, y, z, w): level, yaw 0."""


def place_body(client: int, body: int, pos, quat=LEVEL, at_rest: bool = False) -> None:
    """Move ``body`` to ``pos`` (3,) with orientation ``quat``; ``at_rest`` also zeroes its velocities."""
    p.resetBasePositionAndOrientation(body, list(pos), list(quat), physicsClientId=client)
    if at_rest:
        p.resetBaseVelocity(body, [0.0] * 3, [0.0] * 3, physicsClientId=client)


def body_bounds(client: int, body: int) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """The axis-aligned bounding box of ``body``'s collision shape: (low xyz, high xyz) in m."""
    low, high = p.getAABB(body, physicsClientId=client)
    return tuple(low), tuple(high)
