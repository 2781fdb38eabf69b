"""Batched rigid-body quadrotor dynamics in torch (no PyBullet), N robots at once.

Per physics step of length dt, for every robot (body frame b, world frame w):

1. rotor lag: ``rpm += motor_alpha * (rpm_cmd - rpm)`` (exact discretisation of a
   first-order lag; alpha = 1 without lag);
2. body wrench: ``(F_z, tau) = rpm^2 @ mixer`` (thrust kf w^2 at each arm, yaw torque
   +-km w^2), drag ``F_b = -drag * v_b``; with ``sim.ground_effect``, ``rotor_drag`` or
   ``downwash`` on, the loads of :mod:`htamp.sim.aero` (per-rotor thrust gains, a body
   force), the same functions the PyBullet backend applies;
3. accelerations from the state at the start of the step:
   ``a = R (F_z e_z + F_b) / m - g e_z``, ``alpha_b = I^-1 (tau - w_b x I w_b)``;
4. semi-implicit (symplectic) Euler, the scheme of Bullet's multibody integrator:
   velocities first, then positions from the new velocities, and the orientation by
   the exact rotation of the new angular velocity over dt, ``q <- q * exp(w_b dt / 2)``,
   renormalised.

A payload held by suction adds its mass at the body centre (``payload`` below), which
is how the PyBullet fixed constraint acts on the robot too.

Speed: the state is stored component-major, one contiguous (N,) row per coordinate, and
the integrator is written out per component. On CPU an elementwise op on an (N,) row
costs about a microsecond while reductions, stacks and crosses over a trailing axis of
3 cost 20-70 us each (measured with torch.profiler at N = 4096), so the written-out
form is several times faster.
"""

from __future__ import annotations

from typing import Any

import torch

from htamp.sim.aero import body_force, ground_effect_gain, rotor_points
from htamp.sim.backend import QuadState
from htamp.sim.params import QuadParams
from htamp.sim.rotations import quat_rotate, quat_rotate_inverse

_POS, _QUAT, _VEL, _ANGVEL = slice(0, 3), slice(3, 7), slice(7, 10), slice(10, 13)

# Rows of q * e_x, q * e_y, q * e_z (unit pure quaternions) as a linear map of q (x, y, z, w):
# q * e_x = (w, z, -y, -x), q * e_y = (-z, w, x, -y), q * e_z = (y, -x, w, -z).
_QUAT_RIGHT = [
    [0, 0, 0, 1],
    [0, 0, 1, 0],
    [0, -1, 0, 0],
    [-1, 0, 0, 0],
    [0, 0, -1, 0],
    [0, 0, 0, 1],
    [1, 0, 0, 0],
    [0, -1, 0, 0],
    [0, 1, 0, 0],
    [-1, 0, 0, 0],
    [0, 0, 0, 1],
    [0, 0, -1, 0],
]


class TorchQuads:
    """N quadrotors integrated in torch; implements :class:`~htamp.sim.backend.QuadBackend`.

    State tensors are preallocated and updated in place, so the views returned by
    :meth:`state` stay valid (and change) across steps. Run it under
    ``torch.inference_mode()`` for speed; it never needs gradients.
    """

    def __init__(
        self,
        params: QuadParams,
        num_robots: int,
        device: str | torch.device = "cpu",
        dtype: torch.dtype = torch.float32,
        surfaces: Any = None,
        shared_airspace: bool = False,
    ) -> None:
        """Allocate N robots at the origin, level, rotors at hover speed; ``surfaces``
        and ``shared_airspace`` as in :class:`~htamp.sim.pybullet_quad.PyBulletQuads`."""
        self.params = params
        self.num_robots = num_robots
        self.device = torch.device(device)
        self.dtype = dtype
        like: dict[str, Any] = {"device": self.device, "dtype": dtype}
        self._x = torch.zeros(13, num_robots, **like)
        self._x[6] = 1.0
        self._angvel_world = torch.zeros(3, num_robots, **like)
        self._rpm = torch.full((params.num_rotors, num_robots), params.hover_rpm, **like)
        self.payload = torch.zeros(num_robots, **like)
        """(N,) extra mass held at the body centre (kg)."""
        self._mixer_t = torch.as_tensor(params.mixer.T.copy(), **like)
        drag = params.linear_drag
        self._linear_drag = None if drag is None else torch.as_tensor(drag, **like)
        self._rotor_positions = torch.as_tensor(params.rotor_positions, **like)
        self._surfaces = None if surfaces is None else torch.as_tensor(surfaces, **like)
        self.shared_airspace = shared_airspace
        """Whether the robots fly in one airspace (downwash reaches from one to another)."""
        self.aero_scale = torch.ones(num_robots, **like)
        """(N,) factor on every aerodynamic coefficient (domain randomisation)."""
        self._scaled = False
        ix, iy, iz = params.inertia.tolist()
        dt = params.physics_dt
        # Diagonal inertia: (w x I w)_x = (Iz - Iy) w_y w_z, and cyclically.
        self._gyro_dt = (
            torch.tensor([[(iz - iy) / ix], [(ix - iz) / iy], [(iy - ix) / iz]], **like) * dt
        )
        self._inv_inertia_dt = torch.tensor([[1.0 / ix], [1.0 / iy], [1.0 / iz]], **like) * dt
        self._next = torch.tensor([1, 2, 0], device=self.device)
        self._prev = torch.tensor([2, 0, 1], device=self.device)
        self._quat_right = torch.as_tensor(_QUAT_RIGHT, **like)

    @property
    def pos(self) -> torch.Tensor:
        """(N, 3) positions (m), a view."""
        return self._x[_POS].T

    @property
    def quat(self) -> torch.Tensor:
        """(N, 4) orientations (x, y, z, w), a view."""
        return self._x[_QUAT].T

    @property
    def vel(self) -> torch.Tensor:
        """(N, 3) world velocities (m/s), a view."""
        return self._x[_VEL].T

    @property
    def angvel_body(self) -> torch.Tensor:
        """(N, 3) angular velocities in the body frame (rad/s), a view."""
        return self._x[_ANGVEL].T

    @property
    def rpm(self) -> torch.Tensor:
        """(N, R) rotor speeds (rpm), a view."""
        return self._rpm.T

    def reset(
        self,
        ids: torch.Tensor,
        pos: torch.Tensor,
        quat: torch.Tensor,
        vel: torch.Tensor,
        angvel: torch.Tensor,
    ) -> None:
        """Place robots ``ids`` at the given world-frame state; rotors at hover speed."""
        quat = quat / quat.norm(dim=-1, keepdim=True)
        x = self._x
        x[_POS, ids] = pos.to(self.dtype).T
        x[_QUAT, ids] = quat.to(self.dtype).T
        x[_VEL, ids] = vel.to(self.dtype).T
        x[_ANGVEL, ids] = quat_rotate_inverse(quat, angvel).to(self.dtype).T
        self._rpm[:, ids] = self.params.hover_rpm

    def set_payload(self, ids: torch.Tensor, mass: torch.Tensor | float) -> None:
        """Set the mass held at the body centre of robots ``ids`` (0 to release)."""
        self.payload[ids] = mass

    def set_aero_scale(self, ids: torch.Tensor, scale: torch.Tensor | float) -> None:
        """Scale the aerodynamic coefficients of robots ``ids`` (1 = the configured ones)."""
        self.aero_scale[ids] = scale
        self._scaled = True

    def step(self, rpm_cmd: torch.Tensor) -> None:
        """Hold the (N, R) rotor command for ``params.substeps`` physics steps."""
        p = self.params
        cmd = rpm_cmd.to(self.dtype).T
        inv_mass = 1.0 / (self.payload + p.mass)
        lag = p.motor_alpha < 1.0
        per_step = lag or p.loads_follow_state  # loads to recompute every physics step
        if not lag:
            self._rpm.copy_(cmd)
        if not per_step:
            loads = self._loads()
        for _ in range(p.substeps):
            if lag:
                self._rpm.add_(cmd - self._rpm, alpha=p.motor_alpha)
            if per_step:
                loads = self._loads()
            self._substep(*loads, inv_mass, p.physics_dt)

    def _loads(self) -> tuple[torch.Tensor, torch.Tensor | None]:
        """(4, N) body wrench (thrust, torque x, y, z) and the (N, 3) body-frame force at
        the centre of mass (drag, downwash; None without), from the current state."""
        w2 = self._rpm * self._rpm
        if not self.params.loads_follow_state:
            return self._mixer_t @ w2, None
        aero = self.params.aero
        scale: Any = self.aero_scale if self._scaled else 1.0
        thrust_w2 = w2
        if aero.ground_effect:
            points = rotor_points(self.pos, self.quat, self._rotor_positions)
            thrust_w2 = w2 * ground_effect_gain(aero, points, self.quat, self._surfaces, scale).T
        wrench = torch.cat([self._mixer_t[:3] @ thrust_w2, self._mixer_t[3:] @ w2])
        force = body_force(
            aero,
            self.quat,
            self.vel,
            self.rpm,
            self.pos,
            self._linear_drag,
            self.shared_airspace,
            scale,
        )
        return wrench, force

    def _substep(
        self, wrench: torch.Tensor, force: torch.Tensor | None, inv_mass: torch.Tensor, dt: float
    ) -> None:
        """One physics step; ``wrench`` is (4, N): thrust, torque x, y, z, and ``force``
        (N, 3) or None the force at the centre of mass (body frame)."""
        x = self._x
        q, vel, w = x[_QUAT], x[_VEL], x[_ANGVEL]
        qx, qy, qz, qw = x[3], x[4], x[5], x[6]
        # Linear: thrust along body z (third column of R), gravity, the body force.
        body_z = torch.stack([qx * qz + qw * qy, qy * qz - qw * qx, (qx * qx + qy * qy).neg_()])
        body_z.mul_(2.0)[2].add_(1.0)
        if force is not None:  # rotated with the orientation at the start of the step
            world = quat_rotate(self.quat, force)
        vel.addcmul_(body_z, wrench[0] * inv_mass, value=dt)
        vel[2].sub_(self.params.gravity * dt)
        if force is not None:
            self.vel.add_(world * (inv_mass * dt).unsqueeze(-1))
        x[_POS].add_(vel, alpha=dt)
        # Angular, body frame: Euler's equations w' = (tau - w x I w) / I, from the old w.
        w_next = w.index_select(0, self._next)
        w_prev = w.index_select(0, self._prev)
        w.add_((wrench[1:] * self._inv_inertia_dt).sub_(w_next.mul_(w_prev).mul_(self._gyro_dt)))
        # q <- q * (sin(h) w/|w|, cos(h)), h = |w| dt / 2; sinc keeps |w| -> 0 exact.
        half = (w * w).sum(0).sqrt_().mul_(0.5 * dt)
        d = w * torch.sinc(half / torch.pi).mul_(0.5 * dt)
        perm = (self._quat_right @ q).view(3, 4, -1)  # q * e_x, q * e_y, q * e_z
        new = q * half.cos_()
        new.addcmul_(perm[0], d[0]).addcmul_(perm[1], d[1]).addcmul_(perm[2], d[2])
        q.copy_(new.mul_((new * new).sum(0).rsqrt_()))

    def state_dict(self) -> dict:
        """Everything that evolves (state, rotor speeds, payloads), copied, for checkpoints."""
        return {
            "x": self._x.clone(),
            "rpm": self._rpm.clone(),
            "payload": self.payload.clone(),
            "aero_scale": self.aero_scale.clone(),
        }

    def load_state_dict(self, state: dict) -> None:
        """Restore :meth:`state_dict` exactly (same N)."""
        self._x.copy_(state["x"])
        self._rpm.copy_(state["rpm"])
        self.payload.copy_(state["payload"])
        if "aero_scale" in state:  # checkpoints before domain randomisation have none
            self.aero_scale.copy_(state["aero_scale"])
            self._scaled = bool((self.aero_scale != 1.0).any())

    def state(self) -> QuadState:
        """Current state (views); ``angvel`` is rotated to the world frame."""
        self._angvel_world.copy_(quat_rotate(self.quat, self.angvel_body).T)
        return QuadState(self.pos, self.quat, self.vel, self._angvel_world.T, self.rpm)

    def state_rows(self) -> list[tuple]:
        """Each robot's (pos, quat, vel, angvel) as tuples of Python floats."""
        rows = torch.cat(self.state()[:4], dim=1).tolist()
        return [(tuple(r[0:3]), tuple(r[3:7]), tuple(r[7:10]), tuple(r[10:13])) for r in rows]
