"""Quaternion and Euler-angle helpers that run on numpy arrays and torch tensors alike.

Conventions (PyBullet's): quaternions are (x, y, z, w) in the last axis; Euler angles
are (roll, pitch, yaw) with R = Rz(yaw) Ry(pitch) Rx(roll); vectors in the last axis.
The same code serves the PyBullet path (numpy) and the torch backend, so the two cannot
drift apart.

The Euler-angle formulas are written once, over *components* (:func:`euler_angles`,
:func:`euler_angle_rates`): tuples whose entries are the columns of an array (numpy or
torch, one row per robot) or plain Python floats. The array functions split, call them
and join the columns; one robot's step uses the floats directly, where numpy would pay
about a microsecond per call on one-row arrays (see :mod:`htamp.envs.motion_task`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from types import ModuleType, SimpleNamespace
from typing import Any

import numpy as np
import torch

Array = Any
"""A numpy array or a torch tensor (all arguments of one call of the same kind)."""
Components = Sequence[Any]
"""The components of a vector: array columns (one row per robot) or Python floats."""


def array_module(x: Array) -> ModuleType:
    """``torch`` for tensors, ``numpy`` otherwise."""
    return torch if isinstance(x, torch.Tensor) else np


def _clip_float(x: float, low: float | None, high: float | None) -> float:
    if low is not None and x < low:
        return low
    if high is not None and x > high:
        return high
    return x


_FLOAT_MATH = SimpleNamespace(
    atan2=math.atan2,
    asin=math.asin,
    acos=math.acos,
    cos=math.cos,
    sin=math.sin,
    clip=_clip_float,
    where=lambda cond, a, b: a if cond else b,
)
_ARRAY_MATH = {
    xp: SimpleNamespace(
        atan2=xp.arctan2,
        asin=xp.arcsin,
        acos=xp.arccos,
        cos=xp.cos,
        sin=xp.sin,
        clip=lambda x, low, high: x.clip(low, high),
        where=xp.where,
    )
    for xp in (np, torch)
}


def math_of(x: Any) -> SimpleNamespace:
    """The functions the component formulas need (``atan2, asin, acos, cos, sin, clip,
    where``) for ``x``'s kind: Python floats, numpy arrays or torch tensors."""
    if type(x) is float or isinstance(x, int):
        return _FLOAT_MATH
    return _ARRAY_MATH[array_module(x)]


def components(a: Array) -> tuple:
    """The columns of ``a``'s last axis, as a tuple (views)."""
    return tuple(a[..., k] for k in range(a.shape[-1]))


def columns(*cols: Array) -> Array:
    """Equal-shaped arrays as the columns of a new last axis, as ``stack(cols, -1)``;
    for numpy by assignment into an empty array, which costs a third of ``np.stack`` on
    one robot's arrays."""
    if isinstance(cols[0], torch.Tensor):
        return torch.stack(cols, -1)
    out = np.empty(np.shape(cols[0]) + (len(cols),), dtype=np.result_type(*cols))
    for k, c in enumerate(cols):
        out[..., k] = c
    return out


def cross(a: Array, b: Array) -> Array:
    """Cross product over the last axis (broadcast). For numpy written out per component:
    the same arithmetic as ``np.cross``, bit for bit, at a third of its cost on the small
    arrays of one robot (``np.cross`` moves axes and checks shapes on every call)."""
    if isinstance(a, torch.Tensor):
        return torch.linalg.cross(a, b)
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    shape = a.shape if a.shape == b.shape else np.broadcast_shapes(a.shape, b.shape)
    out = np.empty(shape, dtype=a.dtype if a.dtype == b.dtype else np.result_type(a, b))
    out[..., 0] = a1 * b2 - a2 * b1
    out[..., 1] = a2 * b0 - a0 * b2
    out[..., 2] = a0 * b1 - a1 * b0
    return out


def quat_mul(q: Array, r: Array) -> Array:
    """Hamilton product q * r (apply r first, then q)."""
    xp = array_module(q)
    qv, qw = q[..., :3], q[..., 3:]
    rv, rw = r[..., :3], r[..., 3:]
    vec = qw * rv + rw * qv + cross(qv, rv)
    w = qw * rw - (qv * rv).sum(-1, keepdims=True)
    return xp.concatenate([vec, w], -1)


def quat_rotate(q: Array, v: Array) -> Array:
    """Rotate body-frame vectors ``v`` into the world frame: R(q) v."""
    qv, qw = q[..., :3], q[..., 3:]
    t = 2.0 * cross(qv, v)
    return v + qw * t + cross(qv, t)


def quat_rotate_inverse(q: Array, v: Array) -> Array:
    """Rotate world-frame vectors ``v`` into the body frame: R(q)^T v."""
    qv, qw = q[..., :3], q[..., 3:]
    t = 2.0 * cross(qv, v)
    return v - qw * t + cross(qv, t)


def body_z(q: Array) -> Array:
    """The body z axis (thrust direction) in world coordinates: third column of R(q)."""
    return columns(*body_z_components(components(q)))


def body_z_components(q: Components) -> tuple:
    """:func:`body_z` over a quaternion's components (x, y, z, w)."""
    x, y, z, w = q
    return 2.0 * (x * z + w * y), 2.0 * (y * z - w * x), 1.0 - 2.0 * (x * x + y * y)


def body_axes(q: Array) -> tuple[Array, Array, Array]:
    """The body x, y and z axes in world coordinates: the columns of R(q)."""
    x, y, z, w = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    return (
        columns(1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y + w * z), 2.0 * (x * z - w * y)),
        columns(2.0 * (x * y - w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z + w * x)),
        body_z(q),
    )


def cos_tilt(q: Array) -> Array:
    """Cosine of the angle between body z and world z (R_zz)."""
    return 1.0 - 2.0 * (q[..., 0] ** 2 + q[..., 1] ** 2)


def euler_angles(q: Components) -> tuple:
    """(roll, pitch, yaw) of a unit quaternion's components (x, y, z, w), as PyBullet's
    getEulerFromQuaternion."""
    x, y, z, w = q
    m = math_of(x)
    roll = m.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    pitch = m.asin(m.clip(2.0 * (w * y - z * x), -1.0, 1.0))
    yaw = m.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return roll, pitch, yaw


def quat_to_euler(q: Array) -> Array:
    """(roll, pitch, yaw) of unit quaternions, as PyBullet's getEulerFromQuaternion."""
    return columns(*euler_angles(components(q)))


def euler_to_quat(rpy: Array) -> Array:
    """Unit quaternions of (roll, pitch, yaw), as PyBullet's getQuaternionFromEuler."""
    xp = array_module(rpy)
    half = rpy * 0.5
    c, s = xp.cos(half), xp.sin(half)
    cr, cp, cy = c[..., 0], c[..., 1], c[..., 2]
    sr, sp, sy = s[..., 0], s[..., 1], s[..., 2]
    return columns(
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
        cr * cp * cy + sr * sp * sy,
    )


def euler_angle_rates(rpy: Components, angvel_world: Components, min_cos_pitch: float) -> tuple:
    """Time derivative of (roll, pitch, yaw) from the world-frame angular velocity, over
    components.

    From omega = yaw' z + pitch' Rz(yaw) y + roll' Rz(yaw) Ry(pitch) x:
    roll' = (cos(yaw) wx + sin(yaw) wy) / cos(pitch), pitch' = -sin(yaw) wx + cos(yaw) wy,
    yaw' = wz + sin(pitch) roll'. cos(pitch) (>= 0 for pitch in [-90, 90] deg) is floored
    at ``min_cos_pitch`` because the formula is singular at +-90 deg of pitch.
    """
    _, pitch, yaw = rpy
    wx, wy, wz = angvel_world
    m = math_of(pitch)
    cy, sy = m.cos(yaw), m.sin(yaw)
    cp = m.clip(m.cos(pitch), min_cos_pitch, None)
    roll_rate = (cy * wx + sy * wy) / cp
    pitch_rate = cy * wy - sy * wx
    yaw_rate = wz + m.sin(pitch) * roll_rate
    return roll_rate, pitch_rate, yaw_rate


def euler_rates(rpy: Array, angvel_world: Array, min_cos_pitch: float) -> Array:
    """:func:`euler_angle_rates` of arrays (last axis: roll, pitch, yaw and wx, wy, wz)."""
    return columns(*euler_angle_rates(components(rpy), components(angvel_world), min_cos_pitch))


_PI, _TWO_PI = math.pi, 2.0 * math.pi


def wrap_angle(a: Array) -> Array:
    """Angles wrapped to [-pi, pi)."""
    return (a + _PI) % _TWO_PI - _PI


# Rows of q * e_x, q * e_y, q * e_z (unit pure quaternions) as a linear map of q (x, y, z, w):
# q * e_x = (w, z, -y, -x), q * e_y = (-z, w, x, -y), q * e_z = (y, -x, w, -z).
QUAT_RIGHT = [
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
"""The right multiplications by the unit pure quaternions, stacked (12, 4)."""


def world_up_components(quat: Components) -> tuple:
    """The world's up axis in the body frame (the third row of the body-to-world rotation)
    from quaternion components (x, y, z, w)."""
    x, y, z, w = quat
    return 2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)
