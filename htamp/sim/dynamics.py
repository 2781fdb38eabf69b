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

A payload held by suction adds its mass at the body centre (``payload`` below), as the
PyBullet fixed constraint acts on the robot; held off it (``set_payload_offset``), its
weight twists the body too. Domain randomisation sets each robot's own airframe
(``set_airframe_factor``, ``set_motor_time_constant``): factors on its mass, inertia,
arm length, thrust and yaw-torque coefficients, and its motor lag.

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
from htamp.sim.params import QuadParams, lag_weight
from htamp.sim.rotations import (
    QUAT_RIGHT,
    body_z_components,
    quat_rotate,
    quat_rotate_inverse,
    world_up_components,
)

_POS, _QUAT, _VEL, _ANGVEL = slice(0, 3), slice(3, 7), slice(7, 10), slice(10, 13)

AIRFRAME_FACTORS = ("mass", "inertia", "arm", "thrust", "torque")
"""Per-robot factors of :meth:`TorchQuads.set_airframe_factor`, on top of ``sim.airframe``:
the flown mass, every principal moment of inertia, the arm length (the roll and pitch
torques), the thrust coefficient (thrust and those torques) and the yaw coefficient."""


def put_rows(values: torch.Tensor, ids: Any, new: torch.Tensor | float) -> torch.Tensor:
    """``values`` with ``values[ids] = new``, out of place: a differentiable rollout's graph
    may hold the per-robot values it stepped with, which an episode's reset changes."""
    index = torch.as_tensor(ids, device=values.device)
    return values.index_put(
        (index,), torch.as_tensor(new, dtype=values.dtype, device=values.device)
    )


class TorchQuads:
    """N quadrotors integrated in torch; implements :class:`~htamp.sim.backend.QuadBackend`.

    State tensors are preallocated and updated in place by :meth:`step`, so the views
    returned by :meth:`state` stay valid (and change) across steps; run it under
    ``torch.inference_mode()`` for speed. :meth:`advance` is the same step as a pure
    function of a state, which autograd differentiates (analytic policy gradients).
    """

    def __init__(
        self,
        params: QuadParams,
        num_robots: int,
        device: str | torch.device = "cpu",
        dtype: torch.dtype = torch.float32,
        surfaces: Any = None,
        shared_airspace: bool = False,
        compile: bool = False,
    ) -> None:
        """Allocate N robots at the origin, level, rotors at hover speed; ``surfaces``
        and ``shared_airspace`` as in :class:`~htamp.sim.pybullet_quad.PyBulletQuads`.
        ``compile``: :meth:`advance` runs through ``torch.compile``, which fuses the
        step's elementwise operations, forward and backward, into a few kernels (the
        eager step costs one dispatch per operation on rows of N numbers)."""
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
        self.payload_offset = torch.zeros(num_robots, 2, **like)
        """(N, 2) each payload's horizontal offset from the body centre, body frame (m)."""
        self._offcentre = False
        self._mixer_t = torch.as_tensor(params.physics_mixer.T.copy(), **like)
        drag = params.linear_drag
        self._linear_drag = None if drag is None else torch.as_tensor(drag, **like)
        self._rotor_positions = torch.as_tensor(params.rotor_positions, **like)
        self._surfaces = None if surfaces is None else torch.as_tensor(surfaces, **like)
        self.shared_airspace = shared_airspace
        """Whether the robots fly in one airspace (downwash reaches from one to another)."""
        self.aero_scale = torch.ones(num_robots, **like)
        """(N,) factor on every aerodynamic coefficient (domain randomisation)."""
        self._scaled = False
        self.airframe_factor = torch.ones(len(AIRFRAME_FACTORS), num_robots, **like)
        """(5, N) each robot's factors named by :data:`AIRFRAME_FACTORS` (1: as configured)."""
        self.motor_alpha: torch.Tensor | None = None
        """(N,) each robot's rotor-lag weight per physics step, or None: ``params.motor_alpha``."""
        self.differentiable = False
        """Whether :meth:`step` and :meth:`reset` replace the state tensors instead of
        writing into them, so that autograd follows a rollout through them (the views
        of :meth:`state` then hold for one step; :meth:`cut_graph` ends the history)."""
        ix, iy, iz = params.physics_inertia.tolist()
        dt = params.physics_dt
        # Diagonal inertia: (w x I w)_x = (Iz - Iy) w_y w_z, and cyclically.
        self._gyro_dt = (
            torch.tensor([[(iz - iy) / ix], [(ix - iz) / iy], [(iy - ix) / iz]], **like) * dt
        )
        self._inv_inertia_dt = torch.tensor([[1.0 / ix], [1.0 / iy], [1.0 / iz]], **like) * dt
        self._apply_factors(factored=False)
        self._next = torch.tensor([1, 2, 0], device=self.device)
        self._prev = torch.tensor([2, 0, 1], device=self.device)
        self._quat_right = torch.as_tensor(QUAT_RIGHT, **like)
        self._gravity_dt = torch.tensor([[0.0], [0.0], [params.gravity * dt]], **like)
        self._tiny = torch.finfo(dtype).tiny
        self._advance = torch.compile(self._advance_eager, dynamic=False) if compile else None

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
        block = torch.cat([pos, quat, vel, quat_rotate_inverse(quat, angvel)], -1)
        block = block.to(self.dtype).T
        if self.differentiable:
            ids = torch.as_tensor(ids, device=self.device)
            ids = ids.nonzero().squeeze(-1) if ids.dtype == torch.bool else ids
            hover = torch.full((self.params.num_rotors, len(ids)), self.params.hover_rpm)
            self._x = self._x.index_copy(1, ids, block)
            self._rpm = self._rpm.index_copy(1, ids, hover.to(self._rpm))
            return
        self._x[:, ids] = block
        self._rpm[:, ids] = self.params.hover_rpm

    def set_payload(self, ids: torch.Tensor, mass: torch.Tensor | float) -> None:
        """Set the mass held at the body centre of robots ``ids`` (0 to release)."""
        self.payload = put_rows(self.payload, ids, mass)

    def set_payload_offset(self, ids: torch.Tensor, offset: torch.Tensor) -> None:
        """Hold robots ``ids``' payloads at the (n, 2) body-frame horizontal ``offset`` (m):
        their weight then twists the body, as an object gripped off-centre does."""
        self.payload_offset = put_rows(self.payload_offset, ids, offset)
        self._offcentre = True

    def set_aero_scale(self, ids: torch.Tensor, scale: torch.Tensor | float) -> None:
        """Scale the aerodynamic coefficients of robots ``ids`` (1 = the configured ones)."""
        self.aero_scale = put_rows(self.aero_scale, ids, scale)
        self._scaled = True

    def set_airframe_factor(
        self, name: str, ids: torch.Tensor, factor: torch.Tensor | float
    ) -> None:
        """Scale robots ``ids``' airframe quantity ``name`` (one of :data:`AIRFRAME_FACTORS`).
        A uniform factor on the inertia leaves the gyroscopic term's ratios as they are,
        so it divides the angular acceleration alone."""
        self.airframe_factor[AIRFRAME_FACTORS.index(name), ids] = factor
        self._apply_factors(factored=True)

    def _apply_factors(self, factored: bool) -> None:
        """Derive what a step uses from :attr:`airframe_factor`: the flown mass, the
        wrench's factors and the inverse inertia (the configured ones unless ``factored``)."""
        self._mass: Any = self.params.physics_mass  # (N,) once factors are set
        self._wrench_factor: torch.Tensor | None = None  # (4, N) once factors are set
        self._robot_inv_inertia_dt = self._inv_inertia_dt  # (3, N) once factors are set
        if factored:
            mass, inertia, arm, thrust, torque = self.airframe_factor
            self._mass = self.params.physics_mass * mass
            self._wrench_factor = torch.stack([thrust, thrust * arm, thrust * arm, torque])
            self._robot_inv_inertia_dt = self._inv_inertia_dt / inertia

    def set_motor_time_constant(self, ids: torch.Tensor, tau: torch.Tensor | float) -> None:
        """Give robots ``ids`` the rotor time constant ``tau`` (s; 0: no lag)."""
        if self.motor_alpha is None:
            self.motor_alpha = torch.full(
                (self.num_robots,), self.params.motor_alpha, device=self.device, dtype=self.dtype
            )
        tau = torch.as_tensor(tau, device=self.device, dtype=self.dtype)
        self.motor_alpha = put_rows(self.motor_alpha, ids, lag_weight(tau, self.params.physics_dt))

    def step(self, rpm_cmd: torch.Tensor) -> None:
        """Hold the (N, R) rotor command for ``params.substeps`` physics steps (in place:
        :meth:`advance` on the stored state, copied back)."""
        x, rpm = self.advance(self._x, self._rpm, rpm_cmd)
        if self.differentiable:
            self._x, self._rpm = x, rpm
            return
        self._x.copy_(x)
        self._rpm.copy_(rpm)

    def cut_graph(self) -> None:
        """Detach the state from the autograd history that led to it (differentiable
        rollouts back-propagate through a window of steps, not the whole run)."""
        self._x, self._rpm = self._x.detach(), self._rpm.detach()

    def advance(
        self, x: torch.Tensor, rpm: torch.Tensor, rpm_cmd: torch.Tensor
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """The state after holding the (N, R) rotor command for one control step, as a pure
        function: ``x`` (13, N) is the component-major state (position, quaternion x, y,
        z, w, world velocity, body angular velocity), ``rpm`` (R, N) the rotor speeds;
        new tensors are returned and nothing stored changes, so autograd passes through
        (the differentiable simulator, with the payloads and aerodynamic scales as set).
        Crashes and contacts are not modelled here: the motion task ends an episode on
        them (a termination, not a smooth surrogate)."""
        if self._advance is not None:
            return self._advance(x, rpm, rpm_cmd)
        return self._advance_eager(x, rpm, rpm_cmd)

    def _advance_eager(
        self, x: torch.Tensor, rpm: torch.Tensor, rpm_cmd: torch.Tensor
    ) -> tuple[torch.Tensor, torch.Tensor]:
        p = self.params
        cmd = rpm_cmd.to(self.dtype).T
        inv_mass = 1.0 / (self.payload + self._mass)
        alpha: Any = p.motor_alpha if self.motor_alpha is None else self.motor_alpha
        lag = self.motor_alpha is not None or p.motor_alpha < 1.0
        per_step = lag or p.loads_follow_state  # loads to recompute every physics step
        if not lag:
            rpm = cmd
        if not per_step:
            wrench, force = self._loads(x, rpm)
        for _ in range(p.substeps):
            if lag:
                rpm = rpm + alpha * (cmd - rpm)
            if per_step:
                wrench, force = self._loads(x, rpm)
            # an off-centre payload's torque follows the tilt: every physics step, alone
            pull = wrench + self._payload_torque(x) if self._offcentre else wrench
            x = self._substep(x, pull, force, inv_mass, p.physics_dt)
        return x, rpm

    def _loads(
        self, x: torch.Tensor, rpm: torch.Tensor
    ) -> tuple[torch.Tensor, torch.Tensor | None]:
        """(4, N) body wrench (thrust, torque x, y, z) and the (N, 3) body-frame force at
        the centre of mass (drag, downwash; None without), from the state ``x``, ``rpm``,
        the wrench times each robot's airframe factors."""
        wrench, force = self._rotor_loads(x, rpm)
        if self._wrench_factor is not None:
            wrench = wrench * self._wrench_factor
        return wrench, force

    def _payload_torque(self, x: torch.Tensor) -> torch.Tensor:
        """(4, N) the wrench of each payload's weight at its offset r: no thrust, the body
        torque r x (-m g u), u the world's up axis in the body frame."""
        ux, uy, uz = world_up_components(x[_QUAT].unbind(0))
        rx, ry = self.payload_offset.T
        w = self.payload * self.params.gravity
        return torch.stack(
            [torch.zeros_like(w), -w * ry * uz, w * rx * uz, w * (ry * ux - rx * uy)]
        )

    def _rotor_loads(
        self, x: torch.Tensor, rpm: torch.Tensor
    ) -> tuple[torch.Tensor, torch.Tensor | None]:
        w2 = rpm * rpm
        if not self.params.loads_follow_state:
            return self._mixer_t @ w2, None
        aero = self.params.aero
        scale: Any = self.aero_scale if self._scaled else 1.0
        pos, quat = x[_POS].T, x[_QUAT].T
        thrust_w2 = w2
        if aero.ground_effect:
            points = rotor_points(pos, quat, self._rotor_positions)
            thrust_w2 = w2 * ground_effect_gain(aero, points, quat, self._surfaces, scale).T
        wrench = torch.cat([self._mixer_t[:3] @ thrust_w2, self._mixer_t[3:] @ w2])
        force = body_force(
            aero,
            quat,
            x[_VEL].T,
            rpm.T,
            pos,
            self._linear_drag,
            self.shared_airspace,
            scale,
        )
        return wrench, force

    def _substep(
        self,
        x: torch.Tensor,
        wrench: torch.Tensor,
        force: torch.Tensor | None,
        inv_mass: torch.Tensor,
        dt: float,
    ) -> torch.Tensor:
        """The state after one physics step (a new tensor); ``wrench`` is (4, N): thrust,
        torque x, y, z, and ``force`` (N, 3) or None the force at the centre of mass (body
        frame)."""
        q, w = x[_QUAT], x[_ANGVEL]
        # Linear: thrust along body z (third column of R), gravity, the body force, all
        # from the orientation at the start of the step.
        body_z = torch.stack(body_z_components(q.unbind(0)))
        vel = x[_VEL] + body_z * (wrench[0] * inv_mass * dt) - self._gravity_dt
        if force is not None:
            vel = vel + quat_rotate(q.T, force).T * (inv_mass * dt)
        pos = x[_POS] + vel * dt
        # Angular, body frame: Euler's equations w' = (tau - w x I w) / I, from the old w.
        gyro = w.index_select(0, self._next) * w.index_select(0, self._prev) * self._gyro_dt
        w = w + wrench[1:] * self._robot_inv_inertia_dt - gyro
        # q <- q * (sin(h) w/|w|, cos(h)), h = |w| dt / 2; sinc keeps |w| -> 0 exact, and
        # the tiny offset under the root keeps its gradient finite there.
        half = ((w * w).sum(0) + self._tiny).sqrt() * (0.5 * dt)
        d = w * (torch.sinc(half / torch.pi) * (0.5 * dt))
        perm = (self._quat_right @ q).view(3, 4, -1)  # q * e_x, q * e_y, q * e_z
        new = q * half.cos() + perm[0] * d[0] + perm[1] * d[1] + perm[2] * d[2]
        new = new * (new * new).sum(0).rsqrt()
        return torch.cat([pos, new, vel, w])

    def state_dict(self) -> dict:
        """Everything that evolves (state, rotor speeds, payloads), copied, for checkpoints."""
        return {
            "x": self._x.clone(),
            "rpm": self._rpm.clone(),
            "payload": self.payload.clone(),
            "payload_offset": self.payload_offset.clone(),
            "aero_scale": self.aero_scale.clone(),
            "airframe_factor": self.airframe_factor.clone(),
            "motor_alpha": None if self.motor_alpha is None else self.motor_alpha.clone(),
        }

    def load_state_dict(self, state: dict) -> None:
        """Restore :meth:`state_dict` exactly (same N)."""
        self._x = self._x.detach().clone() if self.differentiable else self._x
        self._rpm = self._rpm.detach().clone() if self.differentiable else self._rpm
        self._x.copy_(state["x"])
        self._rpm.copy_(state["rpm"])
        self.payload.copy_(state["payload"])
        if "aero_scale" in state:  # checkpoints before domain randomisation have none
            self.aero_scale.copy_(state["aero_scale"])
            self._scaled = bool((self.aero_scale != 1.0).any())
        if state.get("airframe_factor") is not None:  # checkpoints before per-robot airframes
            self.airframe_factor.copy_(state["airframe_factor"])
            self._apply_factors(factored=bool((self.airframe_factor != 1.0).any()))
        if state.get("motor_alpha") is not None:
            self.motor_alpha = state["motor_alpha"].clone()
        if "payload_offset" in state:  # checkpoints before off-centre payloads have none
            self.payload_offset = state["payload_offset"].clone()
            self._offcentre = bool(self.payload_offset.any())

    def state(self) -> QuadState:
        """Current state (views); ``angvel`` is rotated to the world frame."""
        angvel = quat_rotate(self.quat, self.angvel_body)
        if not self.differentiable:
            angvel = self._angvel_world.copy_(angvel.T).T
        return QuadState(self.pos, self.quat, self.vel, angvel, self.rpm)

    def state_rows(self) -> list[tuple]:
        """Each robot's (pos, quat, vel, angvel) as tuples of Python floats."""
        rows = torch.cat(self.state()[:4], dim=1).tolist()
        return [(tuple(r[0:3]), tuple(r[3:7]), tuple(r[7:10]), tuple(r[10:13])) for r in rows]
