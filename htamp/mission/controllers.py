"""Low-level controllers that fly the mission: reference point in, rotor commands out.

One contract, :class:`Controller`, two implementations: :class:`PolicyController` runs any
torch actor over the 12-D error state of paper eq. (5) (the learned motion policy, shared
by all robots); :class:`PidController` is the named baseline ``mission.controller=pid``, a
cascaded position PID and geometric attitude PD on rotor commands. Shapes: N robots.
"""

from __future__ import annotations

import math
from typing import Protocol

import numpy as np
import torch
from torch import nn

from htamp.config.mission import PidConfig, TrimConfig
from htamp.config.motion_env import ACTIONS, ObservationConfig
from htamp.envs.motion_terms import error_state, integrate_error
from htamp.learn.networks import InputScaling
from htamp.sim.backend import QuadState
from htamp.sim.params import QuadParams
from htamp.sim.rotations import cross, quat_rotate, quat_rotate_inverse


class Controller(Protocol):
    """Maps the robots' states and their reference points to normalised rotor commands."""

    def reset(self, robots: np.ndarray | None = None) -> None:
        """Forget internal state (integrators) of ``robots`` (all when None)."""

    def act(self, state: QuadState, target_pos: np.ndarray, target_vel: np.ndarray) -> np.ndarray:
        """(N, 4) actions in [-1, 1] for the (N, 3) target positions and velocities (world frame)."""


def _observation_of(actor: nn.Module) -> ObservationConfig:
    """The error state a bare actor observes, read off its input layer."""
    linears = [m for m in actor.modules() if isinstance(m, nn.Linear)]
    scaling = next((m for m in actor.modules() if isinstance(m, InputScaling)), None)
    inputs = linears[0].in_features if linears else 12  # an opaque module: the 12-D state
    factors = scaling.factors if scaling is not None else None
    return ObservationConfig.of_inputs(inputs, factors)


class PolicyController:
    """A torch actor over the 12-D error state (target minus robot, world frame), chasing a
    trimmed reference (:class:`htamp.config.mission.TrimConfig`)."""

    def __init__(
        self,
        actor: nn.Module,
        observation: ObservationConfig | None = None,
        trim: TrimConfig | None = None,
        control_dt: float = 1.0 / 48.0,
        num_robots: int = 1,
    ) -> None:
        """Wrap ``actor`` ((N, 12) -> (N, 4) in [-1, 1]; an actor trained on more inputs
        also sees each robot's position-error integral and its last action, kept here and
        zeroed by :meth:`reset`).

        Args:
            actor: the motion policy's network; any fixed input scaling it was trained with
                is part of it (:class:`htamp.learn.networks.InputScaling`).
            observation: the error state the actor was trained on
                (:attr:`htamp.learn.policy.MotionPolicy.observation`); None reads it off
                the actor's input layer (:meth:`ObservationConfig.of_inputs`).
            trim: the reference trim; ``None`` or a gain of 0 flies the raw policy.
            control_dt: control period (s), the trim's integration step.
            num_robots: N.
        """
        self.actor = actor.eval()
        """The network."""
        self.observation = observation or _observation_of(actor)
        """Error-state construction (raw state; the actor scales its inputs)."""
        self.trim = trim or TrimConfig(gain=0.0)
        """Reference trim settings."""
        self.control_dt = control_dt
        """Control period (s)."""
        self.offset = np.zeros((num_robots, 3))
        """(N, 3) current reference offsets (m)."""
        self.integral = np.zeros((num_robots, 3))
        """(N, 3) position-error integrals (m s), for an actor that observes them."""
        self.last_action = np.zeros((num_robots, ACTIONS))
        """(N, 4) the actions of the previous step, for an actor that observes them."""

    @property
    def integral_limit(self) -> float:
        """The error integral's limit the actor was trained with (m s); 0: the 12-D state."""
        return self.observation.integral_limit

    def reset(self, robots: np.ndarray | None = None) -> None:
        """Zero the reference offsets, error integrals and last actions of ``robots`` (all
        when None)."""
        rows = slice(None) if robots is None else np.asarray(robots)
        self.offset[rows] = 0.0
        self.integral[rows] = 0.0
        self.last_action[rows] = 0.0

    def act(self, state: QuadState, target_pos: np.ndarray, target_vel: np.ndarray) -> np.ndarray:
        """Run the actor on the error state to the trimmed reference; float64 actions in [-1, 1]."""
        target_pos, target_vel = np.asarray(target_pos, float), np.asarray(target_vel, float)
        trim = self.trim
        if trim.gain > 0:
            slow = np.linalg.norm(target_vel, axis=1, keepdims=True) <= trim.max_ref_speed
            err = target_pos - np.asarray(state.pos, float)
            offset = self.offset + np.where(slow, trim.gain * err * self.control_dt, 0.0)
            norm = np.linalg.norm(offset, axis=1, keepdims=True)
            self.offset = offset * np.minimum(1.0, trim.limit / np.maximum(norm, 1e-12))
        reference = target_pos + self.offset
        integral = None
        if self.integral_limit > 0:
            self.integral = integrate_error(
                self.integral,
                reference,
                np.asarray(state.pos, float),
                self.control_dt,
                self.integral_limit,
            )
            integral = self.integral
        obs = error_state(state, reference, target_vel, self.observation, integral=integral)
        if self.observation.last_action:
            obs = np.concatenate([obs, self.last_action], axis=1)
        with torch.no_grad():
            out = self.actor(torch.as_tensor(obs, dtype=torch.float32))
        self.last_action = np.clip(out.double().numpy(), -1.0, 1.0)
        return self.last_action.copy()


def rotation_matrices(quat: np.ndarray) -> np.ndarray:
    """(N, 3, 3) body-to-world rotations of (N, 4) quaternions (x, y, z, w)."""
    eye = np.eye(3)
    return np.stack(
        [quat_rotate(quat, np.broadcast_to(eye[k], quat[:, :3].shape)) for k in range(3)], -1
    )


def vee(skew: np.ndarray) -> np.ndarray:
    """(N, 3) vectors of (N, 3, 3) skew-symmetric matrices (the inverse of the hat map)."""
    return np.stack([skew[:, 2, 1], skew[:, 0, 2], skew[:, 1, 0]], -1)


def wrench_to_action(
    params: QuadParams, unmix: np.ndarray, thrust: np.ndarray, torque: np.ndarray
) -> np.ndarray:
    """(N, 4) actions in [-1, 1] for (N,) collective thrusts and (N, 3) body torques: rotor
    speeds solve ``wrench = rpm^2 @ mixer`` by the mixer's pseudo-inverse ``unmix``
    (``np.linalg.pinv(params.mixer)``, computed once by the controller), clipped to the
    rotors' range."""
    wrench = np.concatenate([thrust[:, None], torque], 1)
    rpm_sq = np.clip(wrench @ unmix, params.min_rpm**2, params.max_rpm**2)
    return np.clip(params.rpm_to_action(np.sqrt(rpm_sq)), -1.0, 1.0)


class PidController:
    """Cascaded position PID / geometric attitude PD for quadrotors of ``params``.

    Position loop: ``a = kp e + kd e_dot + ki int(e)``, horizontal part bounded by
    ``max_accel`` and by the tilt limit; thrust vector ``F = m (a + g z)``. Attitude loop
    (Lee, Leok, McClamroch 2010): desired body z along F, yaw 0; torque
    ``tau = I (-kp_att e_R - kd_att omega - ki_att int(e_R))`` (the integral on roll and
    pitch only, for an off-centre payload); collective thrust ``F . b_z``. Rotor speeds
    solve ``wrench = rpm^2 @ mixer`` by the mixer's pseudo-inverse, clipped to the rotors'
    range. A payload's weight is taken up by the z integrator.
    """

    def __init__(
        self, params: QuadParams, cfg: PidConfig | None = None, num_robots: int = 1
    ) -> None:
        """Controller for ``num_robots`` robots sharing ``params``."""
        self.params = params
        """Airframe constants (mass, inertia, mixer, rpm range, control period)."""
        self.cfg = cfg or PidConfig()
        """Gains and limits."""
        self.integral = np.zeros((num_robots, 3))
        """(N, 3) integrated position error (m s)."""
        self.att_integral = np.zeros((num_robots, 3))
        """(N, 3) integrated attitude error, body axes; yaw stays 0 (rad s)."""
        self._kp, self._kd, self._ki = (
            np.asarray(v, float) for v in (self.cfg.kp_pos, self.cfg.kd_pos, self.cfg.ki_pos)
        )
        c = self.cfg
        self._k_att = np.array([c.kp_att, c.kp_att, c.kp_yaw])
        self._k_rate = np.array([c.kd_att, c.kd_att, c.kd_yaw])
        self._tan_tilt = math.tan(math.radians(c.max_tilt_deg))
        self._unmix = np.linalg.pinv(params.mixer)  # (4, R): rpm^2 = wrench @ unmix

    def reset(self, robots: np.ndarray | None = None) -> None:
        """Zero the integrators of ``robots`` (all when None)."""
        rows = slice(None) if robots is None else np.asarray(robots)
        self.integral[rows] = 0.0
        self.att_integral[rows] = 0.0

    def act(self, state: QuadState, target_pos: np.ndarray, target_vel: np.ndarray) -> np.ndarray:
        """(N, 4) actions in [-1, 1] steering every robot towards its reference."""
        prm, cfg = self.params, self.cfg
        pos, vel = np.asarray(state.pos, float), np.asarray(state.vel, float)
        err = np.asarray(target_pos, float) - pos
        self.integral = np.clip(
            self.integral + err * prm.control_dt, -cfg.integral_limit, cfg.integral_limit
        )
        acc = (
            self._kp * err
            + self._kd * (np.asarray(target_vel, float) - vel)
            + self._ki * self.integral
        )
        acc[:, 2] = np.maximum(
            acc[:, 2], -0.8 * prm.gravity
        )  # never ask for less than 20 % of weight
        # The horizontal demand is bounded by the acceleration limit and the tilt limit.
        limit = np.minimum(cfg.max_accel, (acc[:, 2] + prm.gravity) * self._tan_tilt)
        horiz = np.linalg.norm(acc[:, :2], axis=1)
        acc[:, :2] *= (np.minimum(1.0, limit / np.maximum(horiz, 1e-9)))[:, None]
        force = prm.mass * (acc + np.array([0.0, 0.0, prm.gravity]))
        rot = rotation_matrices(np.asarray(state.quat, float))
        b3 = force / np.linalg.norm(force, axis=1, keepdims=True)
        b2 = cross(b3, np.array([1.0, 0.0, 0.0]))  # yaw 0: body x stays in the world x-z plane
        b2 /= np.linalg.norm(b2, axis=1, keepdims=True)
        desired = np.stack([cross(b2, b3), b2, b3], -1)
        e_mat = np.einsum("nji,njk->nik", desired, rot) - np.einsum("nji,njk->nik", rot, desired)
        e_rot = 0.5 * vee(e_mat)
        omega = quat_rotate_inverse(np.asarray(state.quat, float), np.asarray(state.angvel, float))
        lim = cfg.att_integral_limit
        self.att_integral[:, :2] = np.clip(
            self.att_integral[:, :2] + e_rot[:, :2] * prm.control_dt, -lim, lim
        )
        alpha = -self._k_att * e_rot - self._k_rate * omega - cfg.ki_att * self.att_integral
        torque = prm.inertia * alpha
        thrust = (force * rot[:, :, 2]).sum(1)
        return wrench_to_action(prm, self._unmix, thrust, torque)
