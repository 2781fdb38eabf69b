"""The torch backend held to PyBullet: same start, same actions -> same trajectory.

Both integrate the same equations with the same scheme (semi-implicit Euler, exact
rotation of the new angular velocity; see htamp.sim.dynamics), so in float64 they agree
to rounding (~1e-14 m); in float32 the torch backend drifts by ~1e-5 m over 1 s of
aggressive flight. The tolerance asserted is the contract's: 1 cm and 1 degree.
"""

from __future__ import annotations

import numpy as np
import pytest
import torch

from htamp.config.robot import RobotConfig
from htamp.config.sim import SimConfig
from htamp.sim.aero import table_surfaces
from htamp.sim.bullet import connect_direct, disconnect
from htamp.sim.dynamics import TorchQuads
from htamp.sim.params import QuadParams, hover_rpm
from htamp.sim.pybullet_quad import PyBulletQuads
from htamp.sim.rotations import quat_mul


def _angle_between_deg(q1: np.ndarray, q2: np.ndarray) -> np.ndarray:
    # atan2 of the relative rotation's vector part and scalar part: arccos of the scalar part
    # alone cannot resolve angles below ~1.7e-6 deg (one rounding step below 1.0).
    rel = quat_mul(q1, q2 * np.array([-1.0, -1.0, -1.0, 1.0]))
    return np.degrees(2.0 * np.arctan2(np.linalg.norm(rel[..., :3], axis=-1), np.abs(rel[..., 3])))


def _fly(
    robot: RobotConfig,
    dtype: torch.dtype,
    n: int = 3,
    seconds: float = 1.0,
    sim: SimConfig | None = None,
    pos: np.ndarray | None = None,
    **world,
):
    sim = sim or SimConfig()
    prm = QuadParams.from_config(robot, sim)
    client = connect_direct(sim)
    pb = PyBulletQuads(prm, robot, client, n, **world)
    tq = TorchQuads(prm, n, dtype=dtype, **world)
    rng = np.random.default_rng(7)
    if pos is None:
        pos = rng.uniform(-1.0, 1.0, (n, 3)) + [0.0, 0.0, 1.5]
    quat = np.tile([0.0, 0.0, 0.0, 1.0], (n, 1))
    vel = rng.uniform(-0.5, 0.5, (n, 3))
    angvel = rng.uniform(-1.0, 1.0, (n, 3))
    pb.reset(np.arange(n), pos, quat, vel, angvel)
    tq.reset(torch.arange(n), *(torch.as_tensor(x) for x in (pos, quat, vel, angvel)))
    for _ in range(round(seconds * sim.control_hz)):
        rpm = prm.action_to_rpm(rng.uniform(-0.05, 0.05, (n, 4)))
        pb.step(rpm)
        tq.step(torch.as_tensor(rpm))
    a, b = pb.state(), tq.state()
    dpos = np.abs(a.pos - b.pos.double().numpy()).max()
    dang = _angle_between_deg(a.quat, b.quat.double().numpy()).max()
    tilt = _angle_between_deg(a.quat, np.tile([0.0, 0.0, 0.0, 1.0], (n, 1))).max()
    disconnect(client)
    return dpos, dang, tilt


@pytest.mark.parametrize("dtype", [torch.float32, torch.float64])
@pytest.mark.parametrize(
    "robot",
    [RobotConfig(), RobotConfig(motor_time_constant=0.03, drag=[0.005, 0.005, 0.006])],
    ids=["cf2x", "lag_and_drag"],
)
def test_same_actions_same_trajectory(robot, dtype):
    dpos, dang, tilt = _fly(robot, dtype)
    assert tilt > 10.0, "the flight should be non-trivial"
    assert dpos < 0.01 and dang < 1.0
    # what is actually reached (documented in the module docstring)
    assert dpos < (1e-4 if dtype == torch.float32 else 1e-9)


@pytest.mark.parametrize("dtype", [torch.float32, torch.float64])
def test_same_trajectory_with_every_aerodynamic_effect_on(dtype):
    """Ground effect over the floor and a table's edge, rotor drag, and two robots in
    each other's wake (0.8 m apart vertically), all in one airspace."""
    sim = SimConfig(ground_effect=True, rotor_drag=True, downwash=True)
    pos = np.array([[0.45, 0.0, 0.56], [0.45, 0.02, 1.36], [-1.0, 0.5, 0.06], [-1.0, 0.55, 0.9]])
    surfaces = table_surfaces([(0.0, 0.0, 1.0, 0.6, 0.5)])
    dpos, dang, tilt = _fly(
        RobotConfig(),
        dtype,
        n=4,
        seconds=0.5,
        sim=sim,
        pos=pos,
        surfaces=surfaces,
        shared_airspace=True,
    )
    assert tilt > 5.0, "the flight should be non-trivial"
    assert dpos < (1e-4 if dtype == torch.float32 else 1e-9)
    assert dang < (0.1 if dtype == torch.float32 else 1e-6)  # degrees; the contract: 1


def test_torch_payload_hover():
    prm = QuadParams.from_config(RobotConfig(), SimConfig())
    tq = TorchQuads(prm, 2, dtype=torch.float64)
    tq.reset(
        torch.arange(2),
        torch.tensor([[0.0, 0, 1], [1, 0, 1]]),
        torch.tensor([[0.0, 0, 0, 1]] * 2),
        torch.zeros(2, 3),
        torch.zeros(2, 3),
    )
    tq.set_payload(torch.tensor([0]), 0.005)
    rpm = hover_rpm(prm.mass + 0.005, prm.kf, prm.gravity)
    for _ in range(48):
        tq.step(torch.tensor([[rpm] * 4, [prm.hover_rpm] * 4]))
    z = tq.state().pos[:, 2]
    assert abs(z[0] - 1.0) < 0.01 and abs(z[1] - 1.0) < 0.01
