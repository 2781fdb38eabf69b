"""Quaternion and Euler-angle helpers that run on numpy arrays and torch tensors alike.

Conventions (PyBullet's): quaternions are (x, y, z, w) in the last axis; Euler angles
are (roll, pitch, yaw) with R = Rz(yaw) Ry(pitch) Rx(roll); vectors in the last axis.
The same code serves the PyBullet path (numpy) and the torch backend, so the two cannot
drift apart.
"""

from __future__ import annotations

from types import ModuleType
from typing import Any

import numpy as np
import torch

Array = Any
"""A numpy array or a torch tensor (all arguments of one call of the same kind)."""


def array_module(x: Array) -> ModuleType:
    """``torch`` for tensors, ``numpy`` otherwise."""
    return torch if isinstance(x, torch.Tensor) else np


def cross(a: Array, b: Array) -> Array:
    """Cross product over the last axis (broadcast). For numpy written out per component:
    the same arithmetic as ``np.cross``, bit for bit, at a third of its cost on the small
    arrays of one robot (``np.cross`` moves axes and checks shapes on every call)."""
    if isinstance(a, torch.Tensor):
        return torch.linalg.cross(a, b)
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    out = np.empty(np.broadcast_shapes(a.shape, b.shape), dtype=np.result_type(a, b))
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
    xp = array_module(q)
    x, y, z, w = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    return xp.stack([2.0 * (x * z + w * y), 2.0 * (y * z - w * x), 1.0 - 2.0 * (x * x + y * y)], -1)


def cos_tilt(q: Array) -> Array:
    """Cosine of the angle between body z and world z (R_zz)."""
    return 1.0 - 2.0 * (q[..., 0] ** 2 + q[..., 1] ** 2)


def quat_to_euler(q: Array) -> Array:
    """(roll, pitch, yaw) of unit quaternions, as PyBullet's getEulerFromQuaternion."""
    xp = array_module(q)
    x, y, z, w = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    roll = xp.arctan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    pitch = xp.arcsin((2.0 * (w * y - z * x)).clip(-1.0, 1.0))
    yaw = xp.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return xp.stack([roll, pitch, yaw], -1)


def euler_to_quat(rpy: Array) -> Array:
    """Unit quaternions of (roll, pitch, yaw), as PyBullet's getQuaternionFromEuler."""
    xp = array_module(rpy)
    half = rpy * 0.5
    c, s = xp.cos(half), xp.sin(half)
    cr, cp, cy = c[..., 0], c[..., 1], c[..., 2]
    sr, sp, sy = s[..., 0], s[..., 1], s[..., 2]
    return xp.stack(
        [
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
            cr * cp * cy + sr * sp * sy,
        ],
        -1,
    )


def euler_rates(rpy: Array, angvel_world: Array, min_cos_pitch: float) -> Array:
    """Time derivative of (roll, pitch, yaw) from the world-frame angular velocity.

    From omega = yaw' z + pitch' Rz(yaw) y + roll' Rz(yaw) Ry(pitch) x:
    roll' = (cos(yaw) wx + sin(yaw) wy) / cos(pitch), pitch' = -sin(yaw) wx + cos(yaw) wy,
    yaw' = wz + sin(pitch) roll'. cos(pitch) (>= 0 for pitch in [-90, 90] deg) is floored
    at ``min_cos_pitch`` because the formula is singular at +-90 deg of pitch.
    """
    xp = array_module(rpy)
    pitch, yaw = rpy[..., 1], rpy[..., 2]
    wx, wy, wz = angvel_world[..., 0], angvel_world[..., 1], angvel_world[..., 2]
    cy, sy = xp.cos(yaw), xp.sin(yaw)
    cp = xp.cos(pitch).clip(min_cos_pitch, None)
    roll_rate = (cy * wx + sy * wy) / cp
    pitch_rate = cy * wy - sy * wx
    yaw_rate = wz + xp.sin(pitch) * roll_rate
    return xp.stack([roll_rate, pitch_rate, yaw_rate], -1)


def wrap_angle(a: Array) -> Array:
    """Angles wrapped to [-pi, pi)."""
    return (a + np.pi) % (2.0 * np.pi) - np.pi
