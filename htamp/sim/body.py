"""Airframe geometry and mass properties from a :class:`~htamp.config.robot.BodyConfig`.

The airframe is a list of trimesh solids (hub box, arm cylinders, rotor discs) in the
body frame. Their union is the visual mesh; each part, a uniform solid of its relative
mass, contributes its inertia about the common centre of mass (trimesh mass
properties). Overlaps between parts count twice, which at arm/hub joints is a small
fraction of the total.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh

from htamp.config.robot import RobotConfig


@dataclass(frozen=True)
class MassProperties:
    """Mass distribution of the airframe, body frame."""

    center_of_mass: np.ndarray
    """(3,) centre of mass of the parts in the frame they are described in (m); the
    simulators' body frame has its origin there."""
    inertia: np.ndarray
    """(3, 3) inertia tensor about the centre of mass (kg m^2)."""


def rotor_positions(robot: RobotConfig) -> np.ndarray:
    """(4, 3) rotor hub positions in the body frame (m), in rotor order."""
    angles = np.radians(np.asarray(robot.rotor_angles_deg, dtype=float))
    return np.stack([np.cos(angles), np.sin(angles), np.zeros_like(angles)], 1) * robot.arm_length


def airframe_parts(robot: RobotConfig) -> list[tuple[trimesh.Trimesh, float]]:
    """The airframe as (solid, relative mass) pairs, body frame."""
    body = robot.body
    parts = [(trimesh.creation.box(extents=body.hub_size), body.hub_mass)]
    for pos in rotor_positions(robot):
        arm = trimesh.creation.cylinder(
            radius=body.arm_radius, segment=[np.zeros(3), pos], sections=body.disc_sections
        )
        rotor = trimesh.creation.cylinder(
            radius=body.rotor_radius, height=body.rotor_thickness, sections=body.disc_sections
        )
        rotor.apply_translation(pos + [0.0, 0.0, body.rotor_height])
        parts += [(arm, body.arm_mass), (rotor, body.rotor_mass)]
    return parts


def airframe_mesh(robot: RobotConfig) -> trimesh.Trimesh:
    """One mesh of all airframe parts, shifted so that the centre of mass is the origin
    (the body frame of the simulators)."""
    mesh = trimesh.util.concatenate([part for part, _ in airframe_parts(robot)])
    mesh.apply_translation(-mass_properties(robot).center_of_mass)
    return mesh


def mass_properties(robot: RobotConfig) -> MassProperties:
    """Centre of mass and inertia of the airframe parts, scaled to ``robot.mass``."""
    parts = airframe_parts(robot)
    weights = np.array([w for _, w in parts], dtype=float)
    if np.any(weights < 0) or weights.sum() <= 0:
        raise ValueError("robot.body: part masses must be >= 0 and not all zero")
    masses = weights * robot.mass / weights.sum()
    com = sum(m * mesh.center_mass for (mesh, _), m in zip(parts, masses, strict=True)) / robot.mass
    frame = np.eye(4)
    frame[:3, 3] = com
    inertia = np.zeros((3, 3))
    for (mesh, _), m in zip(parts, masses, strict=True):
        if m > 0:
            mesh.density = m / mesh.volume
            inertia += mesh.moment_inertia_frame(frame)
    return MassProperties(center_of_mass=np.asarray(com, dtype=float), inertia=inertia)


def principal_inertia(robot: RobotConfig) -> np.ndarray:
    """(3,) diagonal inertia the simulators use: ``robot.inertia`` if set, else computed.

    Raises:
        ValueError: if the computed inertia is not diagonal in the body axes (the
            simulators take principal moments along body x, y, z).
    """
    if robot.inertia is not None:
        return np.asarray(robot.inertia, dtype=float)
    props = mass_properties(robot)
    diag = np.diag(props.inertia)
    off = np.abs(props.inertia - np.diag(diag)).max()
    if off > 1e-6 * diag.max():
        raise ValueError(
            "robot.body: the airframe's inertia is not diagonal in the body frame; "
            "make it symmetric or set robot.inertia explicitly"
        )
    return diag
