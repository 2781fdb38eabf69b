"""Aerodynamic effects near surfaces and other robots: ground effect, rotor drag, downwash.

The three switchable models of gym-pybullet-drones (Panerati et al. 2021, ``BaseAviary``'s
``_groundEffect``, ``_drag`` and ``_downwash``) with its cf2x constants
(:class:`~htamp.config.robot.AeroConfig`), as loads in the body frame that both
simulators apply per physics step from the state at the step's start:

**Ground effect** (``sim.ground_effect``), per rotor ``i`` whose hub is ``h_i`` above the
highest surface beneath it (the floor at z = 0, a table top)::

    T_i = kf w_i^2 (1 + C (R / 4 h_i)^2),     h_i clipped below at h_clip = (R / 4) sqrt(15 C / 4)

along body z at the rotor, so a robot half over a table edge is also rolled. The
inverse-square law is that of the analytical model compared in Shi et al. 2019 (Neural
Lander; Cheeseman and Bennett 1955, ``T / T_inf = 1 / (1 - (R / 4z)^2)``) with a
coefficient fitted to the Crazyflie; the clip (gym-pybullet-drones' ``GND_EFF_H_CLIP``)
caps the gain at 1 + 4/15, reached at h_clip = 3.8 cm for the cf2x. It acts while the
robot is upright (body z above the horizon, gym-pybullet-drones' ``|roll|, |pitch| < 90
deg``).

**Rotor drag** (``sim.rotor_drag``; Forster 2015, identified on the Crazyflie)::

    F_b = -(sum_i w_i) K v_b,     w_i in rad/s, K = diag(drag_coeff), v_b the body-frame velocity

at the centre of mass, on top of the constant ``robot.drag``. gym-pybullet-drones
multiplies K with the world-frame velocity instead; the two agree while level.

**Downwash** (``sim.downwash``, empirical, fitted at the Dynamic Systems Lab), on robot
``i`` from every robot ``j`` of the same airspace above it, ``dz = z_j - z_i > 0`` and
``dxy`` their horizontal distance::

    F_i = -c1 (R / 4 dz)^2 exp(-(dxy / b)^2 / 2),     b = c2 dz + c3

along body -z at the centre of mass (gym-pybullet-drones' ``LINK_FRAME``), summed over
``j``. It is applied only where the wake width ``b`` is positive (``dz > -c3 / c2`` =
0.69 m with the cf2x constants): nearer, the fitted width is zero or negative and the
force grows as ``1 / dz^2`` without bound (about 1,800 N, 7,000 times the robot's weight,
for two robots 30 cm apart whose altitudes differ by a millimetre), outside any range the
fit could have seen. Robots of separate episodes sharing one simulator (the training
VecEnv) are not one airspace and never feel each other.

The functions run on numpy arrays and torch tensors alike (one definition for both
backends); ``scale`` multiplies every coefficient (1, or an (N,) draw for domain
randomisation).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from htamp.config.robot import RobotConfig
from htamp.config.sim import SimConfig
from htamp.sim.rotations import (
    Array,
    array_module,
    body_axes,
    cos_tilt,
    quat_rotate_inverse,
)

RAD_PER_RPM = 2.0 * math.pi / 60.0
"""Rotor speed conversion (the models' w is in rad/s, the simulators' in rpm)."""

FLOOR = np.array([[-np.inf, np.inf, -np.inf, np.inf, 0.0]])
"""The surface table of an open world: the floor at z = 0, everywhere."""


@dataclass(frozen=True)
class AeroParams:
    """Which effects are on and their constants (derived from ``robot.aero`` and ``sim``)."""

    ground_effect: bool
    rotor_drag: bool
    downwash: bool
    prop_radius: float
    """R (m)."""
    ground_effect_coeff: float
    """C."""
    drag_coeff: np.ndarray
    """(3,) K per body axis (N s^2 / m)."""
    downwash_coeffs: tuple[float, float, float]
    """(c1, c2, c3)."""

    @classmethod
    def from_config(cls, robot: RobotConfig, sim: SimConfig) -> AeroParams:
        """The effects ``sim`` switches on, with ``robot.aero``'s constants."""
        a = robot.aero
        c1, c2, c3 = (float(c) for c in a.downwash_coeffs)
        return cls(
            ground_effect=sim.ground_effect,
            rotor_drag=sim.rotor_drag,
            downwash=sim.downwash,
            prop_radius=a.prop_radius,
            ground_effect_coeff=a.ground_effect_coeff,
            drag_coeff=np.asarray(a.drag_coeff, dtype=float),
            downwash_coeffs=(c1, c2, c3),
        )

    @property
    def any(self) -> bool:
        """Whether any effect is on."""
        return self.ground_effect or self.rotor_drag or self.downwash

    @property
    def ground_effect_clip(self) -> float:
        """h_clip (m): below it the gain stays at its cap 1 + 4/15."""
        return 0.25 * self.prop_radius * math.sqrt(15.0 * self.ground_effect_coeff / 4.0)


def table_surfaces(tables: list[tuple[float, float, float, float, float]]) -> np.ndarray:
    """(S, 5) surface table ``x_lo, x_hi, y_lo, y_hi, z_top``: the floor and the tops of
    ``tables`` given as (centre x, centre y, size x, size y, height)."""
    rows = [(x - sx / 2, x + sx / 2, y - sy / 2, y + sy / 2, h) for x, y, sx, sy, h in tables]
    return np.concatenate([FLOOR, np.asarray(rows, dtype=float).reshape(-1, 5)])


def rotor_points(pos: Array, quat: Array, rotor_positions: Array) -> Array:
    """(N, R, 3) world positions of the rotor hubs of robots at ``pos`` (N, 3), ``quat`` (N, 4)."""
    points = pos[:, None, :]
    for k, axis in enumerate(body_axes(quat)):
        points = points + rotor_positions[None, :, k : k + 1] * axis[:, None, :]
    return points


def surface_heights(points: Array, surfaces: Array) -> Array:
    """(...,) height of each point (..., 3) above the highest surface top at or below it
    whose footprint contains it (inf where there is none)."""
    xp = array_module(points)
    x, y, z = points[..., 0:1], points[..., 1:2], points[..., 2:3]
    lo_x, hi_x, lo_y, hi_y, top = (surfaces[:, k] for k in range(5))
    under = (x >= lo_x) & (x <= hi_x) & (y >= lo_y) & (y <= hi_y) & (z >= top)
    return z[..., 0] - xp.amax(xp.where(under, top + 0.0 * x, -math.inf + 0.0 * x), -1)


def ground_effect_gain(
    aero: AeroParams,
    points: Array,
    quat: Array,
    surfaces: Array | None,
    scale: Array | float = 1.0,
) -> Array:
    """(N, R) thrust multiplier ``1 + C (R / 4h)^2`` of each rotor (1 when not upright);
    ``surfaces`` None: the open floor (h is the height above z = 0)."""
    xp = array_module(points)
    h = points[..., 2] if surfaces is None else surface_heights(points, surfaces)
    h = h.clip(aero.ground_effect_clip, None)
    ratio = aero.prop_radius / (4.0 * h)
    extra = aero.ground_effect_coeff * ratio * ratio
    if not isinstance(scale, float):
        extra = extra * scale[:, None]
    upright = (cos_tilt(quat) > 0.0)[:, None]
    return 1.0 + xp.where(upright, extra, 0.0 * extra)


def downwash_push(aero: AeroParams, pos: Array, scale: Array | float = 1.0) -> Array:
    """(N,) downward push (N, along body -z) on each robot from the wakes of the others
    above it (module docstring; pairs outside the fitted range give none)."""
    xp = array_module(pos)
    c1, c2, c3 = aero.downwash_coeffs
    dz = pos[None, :, 2] - pos[:, None, 2]  # [i, j]: how far robot j is above robot i
    d = pos[None, :, :2] - pos[:, None, :2]
    dxy2 = (d * d).sum(-1)
    width = c2 * dz + c3
    active = (dz > 0.0) & (width > 0.0)
    one = 1.0 + 0.0 * dz
    dz_safe, width_safe = xp.where(active, dz, one), xp.where(active, width, one)
    ratio = aero.prop_radius / (4.0 * dz_safe)
    push = c1 * ratio * ratio * xp.exp(-0.5 * dxy2 / (width_safe * width_safe))
    total = xp.where(active, push, 0.0 * push).sum(-1)
    return total if isinstance(scale, float) else total * scale


def body_force(
    aero: AeroParams,
    quat: Array,
    vel: Array,
    rpm: Array,
    pos: Array,
    linear_drag: Array | None,
    shared_airspace: bool,
    scale: Array | float = 1.0,
) -> Array | None:
    """(N, 3) body-frame force at the centre of mass: ``linear_drag`` (3,) (``robot.drag``)
    plus rotor drag and downwash where on; None when nothing acts."""
    coeff = linear_drag
    if aero.rotor_drag:
        k = aero.drag_coeff if isinstance(rpm, np.ndarray) else rpm.new_tensor(aero.drag_coeff)
        spin = rpm.sum(-1, keepdims=True) * RAD_PER_RPM
        if not isinstance(scale, float):
            spin = spin * scale[:, None]
        coeff = spin * k if coeff is None else coeff + spin * k
    force = None if coeff is None else -coeff * quat_rotate_inverse(quat, vel)
    if aero.downwash and shared_airspace:
        push = downwash_push(aero, pos, scale)
        force = 0.0 * vel if force is None else force
        force[:, 2] = force[:, 2] - push
    return force
