"""Thin helpers around a PyBullet DIRECT client (no GUI, no display, no URDF files)."""

from __future__ import annotations

import numpy as np
import pybullet as p
import trimesh

from htamp.config.sim import SimConfig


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
