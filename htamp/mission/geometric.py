"""The geometric SE(3) tracking controller (Lee, Leok and McClamroch 2010) as a baseline.

Same contract as every mission controller (:class:`htamp.mission.controllers.Controller`):
the robots' states and their targets' positions and velocities in, normalised rotor
commands out. The gains and what the implementation adds or leaves out are documented
on :class:`htamp.config.mission.GeometricConfig`.
"""

from __future__ import annotations

import math

import numpy as np

from htamp.config.mission import GeometricConfig
from htamp.mission.controllers import rotation_matrices, vee, wrench_to_action
from htamp.sim.backend import QuadState
from htamp.sim.params import QuadParams
from htamp.sim.rotations import cross, quat_rotate_inverse

E3 = np.array([0.0, 0.0, 1.0])


class GeometricController:
    """Lee et al.'s tracking law for ``num_robots`` robots of ``params`` (yaw held at 0)."""

    def __init__(
        self, params: QuadParams, cfg: GeometricConfig | None = None, num_robots: int = 1
    ) -> None:
        self.params = params
        """Airframe constants (mass, inertia, mixer, rpm range, control period)."""
        self.cfg = cfg or GeometricConfig()
        """Gains and limits."""
        c = self.cfg
        self._kx, self._kv = c.pos_freq**2, 2.0 * c.pos_damping * c.pos_freq
        freq = np.array([c.att_freq, c.att_freq, c.yaw_freq])
        self._kr, self._kw = freq**2, 2.0 * c.att_damping * freq
        self._tan_tilt = math.tan(math.radians(c.max_tilt_deg))
        self._unmix = np.linalg.pinv(params.mixer)  # (4, R): rpm^2 = wrench @ unmix
        max_thrust = float(np.sum(params.mixer[:, 0])) * params.max_rpm**2
        self._acc_max = c.thrust_share * max_thrust / params.mass
        """Largest commanded acceleration, gravity's share included (m/s^2)."""
        self.integral = np.zeros(num_robots)
        """(N,) integrated height error (m s)."""
        self._prev_vel = np.full((num_robots, 3), np.nan)
        self._prev_rd = np.full((num_robots, 3, 3), np.nan)

    def reset(self, robots: np.ndarray | None = None) -> None:
        """Zero the integrator and forget the previous reference of ``robots`` (all when None)."""
        rows = slice(None) if robots is None else np.asarray(robots)
        self.integral[rows] = 0.0
        self._prev_vel[rows] = np.nan
        self._prev_rd[rows] = np.nan

    def act(self, state: QuadState, target_pos: np.ndarray, target_vel: np.ndarray) -> np.ndarray:
        """(N, 4) actions in [-1, 1] flying every robot along its reference."""
        prm, cfg, dt = self.params, self.cfg, self.params.control_dt
        pos, vel = np.asarray(state.pos, float), np.asarray(state.vel, float)
        target_pos, target_vel = np.asarray(target_pos, float), np.asarray(target_vel, float)
        e_x, e_v = pos - target_pos, vel - target_vel
        # A far target is approached as if it were max_pos_error away (bounded demand).
        dist = np.linalg.norm(e_x, axis=1, keepdims=True)
        e_x = e_x * np.minimum(1.0, cfg.max_pos_error / np.maximum(dist, 1e-9))
        self.integral = np.clip(
            self.integral + e_x[:, 2] * dt, -cfg.integral_limit, cfg.integral_limit
        )
        acc = -self._kx * e_x - self._kv * e_v + prm.gravity * E3
        acc[:, 2] -= cfg.ki_z * self.integral
        if cfg.feedforward:  # the reference's acceleration, where the last step is known
            acc += np.nan_to_num((target_vel - self._prev_vel) / dt)
        self._prev_vel = target_vel.copy()
        # Height first: at least 20 % of weight up, at most the thrust the rotors leave
        # after the attitude's share; the horizontal part gets what tilt and thrust allow.
        acc[:, 2] = np.clip(acc[:, 2], 0.2 * prm.gravity, self._acc_max)
        room = np.sqrt(np.maximum(self._acc_max**2 - acc[:, 2] ** 2, 0.0))
        limit = np.minimum(acc[:, 2] * self._tan_tilt, room)
        horiz = np.linalg.norm(acc[:, :2], axis=1)
        acc[:, :2] *= np.minimum(1.0, limit / np.maximum(horiz, 1e-9))[:, None]
        force = prm.mass * acc
        quat = np.asarray(state.quat, float)
        rot = rotation_matrices(quat)
        b3 = force / np.linalg.norm(force, axis=1, keepdims=True)
        b2 = cross(b3, np.array([1.0, 0.0, 0.0]))  # yaw 0: b1 towards world x
        b2 /= np.linalg.norm(b2, axis=1, keepdims=True)
        rd = np.stack([cross(b2, b3), b2, b3], -1)
        rd_t_r = np.einsum("nji,njk->nik", rd, rot)  # R_d^T R
        e_r = 0.5 * vee(rd_t_r - rd_t_r.transpose(0, 2, 1))
        omega = quat_rotate_inverse(quat, np.asarray(state.angvel, float))  # body rates
        omega_d = np.zeros_like(omega)
        if cfg.feedforward:  # R_d(t-dt)^T R_d(t) = exp(hat(W_d) dt)
            step = np.einsum("nji,njk->nik", self._prev_rd, rd)
            omega_d = np.nan_to_num(0.5 * vee(step - step.transpose(0, 2, 1)) / dt)
        self._prev_rd = rd
        omega_d_body = np.einsum("nji,njk,nk->ni", rot, rd, omega_d)  # R^T R_d W_d
        e_w = omega - omega_d_body
        inertia = np.asarray(prm.inertia, float)
        torque = (
            inertia * (-self._kr * e_r - self._kw * e_w)
            + cross(omega, inertia * omega)
            - inertia * cross(omega, omega_d_body)
        )
        thrust = (force * rot[:, :, 2]).sum(1)
        return wrench_to_action(prm, self._unmix, thrust, torque)
