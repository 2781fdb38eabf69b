"""Quadrotors in a PyBullet DIRECT client, built with createMultiBody (no URDF).

Each robot is one rigid multibody base whose origin is its centre of mass (the
airframe mesh is shifted accordingly), with the mass and the principal inertia of
:class:`~htamp.sim.params.QuadParams`. Per physics step we apply the body wrench of the
rotors, ``(F_z, tau) = w^2 @ mixer`` (docs/architecture.md section 3; the thrusts ``kf w_i^2``
at the arms and the yaw reactions ``spin_i km w_i^2``, the equations of the torch backend), as
one force ``(0, 0, F_z)`` at the centre of mass with ``applyExternalForce`` and one
torque ``tau`` with ``applyExternalTorque``, both in ``LINK_FRAME``, then
``stepSimulation``; PyBullet clears external forces after every step, so they are
re-applied each time. One force and one torque instead of a force at each arm: the same
rigid-body loads in two engine calls instead of five.

Frame quirk: before bullet3 PR #3950 (2021), ``applyExternalTorque`` on a base swapped
LINK_FRAME and WORLD_FRAME (bullet3 issue #1949). PyBullet 3.2.x has the fix; the test
``tests/sim/test_pybullet_frames.py`` pins the behaviour we rely on (LINK_FRAME torque
about a rotated body's own z axis), so a regressed PyBullet fails loudly instead of
yawing the wrong way.
"""

from __future__ import annotations

import numpy as np
import torch

from htamp.config.robot import CollisionShape, RobotConfig
from htamp.sim.aero import body_force, ground_effect_gain, rotor_points
from htamp.sim.backend import QuadState
from htamp.sim.body import airframe_mesh
from htamp.sim.bullet import convex_collision, free_motion, mesh_visual, p
from htamp.sim.params import QuadParams


def collision_shape(client: int, robot: RobotConfig) -> int:
    """The robot's collision shape, per ``robot.collision_shape``."""
    if robot.collision_shape is CollisionShape.DISC:
        return p.createCollisionShape(
            p.GEOM_CYLINDER,
            radius=robot.collision_radius,
            height=robot.collision_height,
            physicsClientId=client,
        )
    if robot.collision_shape is CollisionShape.SPHERE:
        return p.createCollisionShape(
            p.GEOM_SPHERE, radius=robot.collision_radius, physicsClientId=client
        )
    return convex_collision(client, airframe_mesh(robot))


class PyBulletQuads:
    """N quadrotors in one PyBullet client; implements :class:`~htamp.sim.backend.QuadBackend`.

    Arrays are float64 numpy. The client is stepped by :meth:`step`, so anything else in
    the same world (tables, objects, suction constraints) moves with the robots.
    """

    differentiable = False
    """PyBullet's state is numpy, outside autograd."""

    def __init__(
        self,
        params: QuadParams,
        robot: RobotConfig,
        client: int,
        num_robots: int,
        collide: bool = False,
        visual: bool = False,
        start_positions: np.ndarray | None = None,
        surfaces: np.ndarray | None = None,
        shared_airspace: bool = False,
    ) -> None:
        """Create ``num_robots`` robots in ``client``.

        Args:
            params: derived constants (mass, inertia, rotors, time step).
            robot: the config the geometry comes from.
            client: a PyBullet client (see :func:`htamp.sim.bullet.connect_direct`).
            num_robots: N.
            collide: give the robots collision shapes; without, they pass through
                everything (the collision-free motion environments).
            visual: give the robots the airframe mesh for rendering.
            start_positions: (N, 3) initial positions; default the origin.
            surfaces: what the ground effect pushes against, as
                :func:`htamp.sim.aero.table_surfaces`; default the floor at z = 0.
            shared_airspace: the robots are one world's (a warehouse), so the downwash
                of one reaches the others; False for independent episodes.
        """
        self.params = params
        self.num_robots = num_robots
        self.client = client
        col = collision_shape(client, robot) if collide else -1
        vis = mesh_visual(client, airframe_mesh(robot), robot.body.color) if visual else -1
        starts = np.zeros((num_robots, 3)) if start_positions is None else start_positions
        self.body_ids: list[int] = []
        """PyBullet body id of each robot, in robot order."""
        for i in range(num_robots):
            body = p.createMultiBody(
                params.physics_mass, col, vis, list(map(float, starts[i])), physicsClientId=client
            )
            free_motion(client, body, params.physics_inertia.tolist())
            self.body_ids.append(body)
        self.rpm = np.full((num_robots, params.num_rotors), params.hover_rpm)
        """(N, R) current rotor speeds (rpm)."""
        self._no_gains = [(1.0,) * params.num_rotors] * num_robots  # thrust gains when none
        self._no_forces = [(0.0, 0.0, 0.0)] * num_robots  # centre forces when none
        self.surfaces = surfaces
        """(S, 5) surfaces under the rotors for the ground effect (:mod:`htamp.sim.aero`);
        None: the open floor at z = 0."""
        self.shared_airspace = shared_airspace
        """Whether the robots fly in one airspace (downwash reaches from one to another)."""
        self._rows: list[tuple] | None = None  # state_rows() since the last change; None: stale
        self._array_of: list[tuple] | None = None  # the rows _state was last filled from
        self._state = np.zeros((num_robots, 13))
        s = self._state
        self._views = QuadState(s[:, 0:3], s[:, 3:7], s[:, 7:10], s[:, 10:13], self.rpm)

    def reset(
        self,
        ids: np.ndarray,
        pos: np.ndarray,
        quat: np.ndarray,
        vel: np.ndarray,
        angvel: np.ndarray,
    ) -> None:
        """Place robots ``ids`` at the given world-frame state; rotors at hover speed."""
        for row, i in enumerate(np.asarray(ids).tolist()):
            body = self.body_ids[i]
            p.resetBasePositionAndOrientation(
                body, pos[row].tolist(), quat[row].tolist(), physicsClientId=self.client
            )
            p.resetBaseVelocity(
                body, vel[row].tolist(), angvel[row].tolist(), physicsClientId=self.client
            )
            self.rpm[i] = self.params.hover_rpm
        self._rows = None

    def step(self, rpm_cmd: np.ndarray) -> None:
        """Hold the (N, R) rotor command (an array, or rows of floats) for
        ``params.substeps`` physics steps."""
        prm = self.params
        lag = prm.motor_alpha < 1.0
        per_step = lag or prm.loads_follow_state  # loads to recompute every physics step
        force, torque, advance = p.applyExternalForce, p.applyExternalTorque, p.stepSimulation
        client = self.client
        for k in range(prm.substeps):
            if lag:
                self.rpm += prm.motor_alpha * (rpm_cmd - self.rpm)
            elif k == 0:
                self.rpm[:] = rpm_cmd
            if k == 0 or per_step:
                forces, torques = self._load_calls()
            for args in forces:
                force(*args)
            for args in torques:
                torque(*args)
            advance(physicsClientId=client)
            self._rows = None

    def _load_calls(self) -> tuple[list[tuple], list[tuple]]:
        """The arguments of this physics step's ``applyExternalForce`` calls (each robot's
        summed thrust, with drag and downwash, at its centre of mass) and
        ``applyExternalTorque`` calls (the rotors' moments and yaw reactions), all in
        LINK_FRAME, prepared once so that the substeps only call PyBullet. In Python
        floats and plain loops: PyBullet takes them one robot at a time anyway, and
        numpy's per-call cost on small arrays (or a comprehension's) is what one robot's
        step would pay."""
        prm = self.params
        mixer = prm.physics_mixer_rows
        link, client = p.LINK_FRAME, self.client
        gains = centre_force = None
        if prm.loads_follow_state:
            s = self.state()
            if prm.aero.ground_effect:
                points = rotor_points(s.pos, s.quat, prm.rotor_positions)
                gains = ground_effect_gain(prm.aero, points, s.quat, self.surfaces).tolist()
            f = body_force(
                prm.aero, s.quat, s.vel, self.rpm, s.pos, prm.linear_drag, self.shared_airspace
            )
            centre_force = None if f is None else f.tolist()
        forces, torques, origin = [], [], (0.0, 0.0, 0.0)
        for body, row, gain, (cx, cy, cz) in zip(
            self.body_ids,
            self.rpm.tolist(),
            self._no_gains if gains is None else gains,
            self._no_forces if centre_force is None else centre_force,
            strict=True,
        ):
            fz = tx = ty = tz = 0.0
            for w, (a, b, c, d), g in zip(row, mixer, gain, strict=True):
                w2 = w * w
                thrust_w2 = w2 * g
                fz += a * thrust_w2
                tx += b * thrust_w2
                ty += c * thrust_w2
                tz += d * w2
            forces.append((body, -1, (cx, cy, cz + fz), origin, link, client))
            torques.append((body, -1, (tx, ty, tz), link, client))
        return forces, torques

    def state_dict(self) -> dict:
        """The robots' poses, velocities and rotor speeds, for checkpoints (as tensors)."""
        s = self.state()
        return {
            "state": torch.from_numpy(np.concatenate(s[:4], axis=1)),
            "rpm": torch.from_numpy(self.rpm.copy()),
        }

    def load_state_dict(self, state: dict) -> None:
        """Put every robot back where :meth:`state_dict` saw it (for a free body PyBullet
        keeps no other state: the next steps repeat bit for bit)."""
        s = state["state"].numpy()
        self.reset(np.arange(self.num_robots), s[:, 0:3], s[:, 3:7], s[:, 7:10], s[:, 10:13])
        self.rpm[:] = state["rpm"].numpy()

    def invalidate(self) -> None:
        """Forget the cached state (call after moving robots by other PyBullet calls)."""
        self._rows = None

    def cut_graph(self) -> None:
        """Nothing to detach (see :attr:`differentiable`)."""

    def state_rows(self) -> list[tuple]:
        """Each robot's (pos, quat, vel, angvel), as PyBullet gives them (tuples of Python
        floats), read once per change (one robot's step works on these floats)."""
        if self._rows is None:
            get_pose, get_vel, client = (
                p.getBasePositionAndOrientation,
                p.getBaseVelocity,
                self.client,
            )
            self._rows = [get_pose(body, client) + get_vel(body, client) for body in self.body_ids]
        return self._rows

    def state(self) -> QuadState:
        """Current state (views of arrays that later steps overwrite in place)."""
        rows = self.state_rows()
        if self._array_of is not rows:
            self._state[:] = [pos + orn + lin + ang for pos, orn, lin, ang in rows]
            self._array_of = rows
        return self._views
