"""Ground effect, rotor drag and downwash (htamp.sim.aero) from first principles, in both
backends.

One physics step per control step (``control_hz = physics_hz``), so the acceleration a
step measures is exactly that of the loads at the start state (semi-implicit Euler).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch

from htamp.config.robot import AeroConfig, RobotConfig
from htamp.config.sim import SimConfig
from htamp.sim.aero import AeroParams, table_surfaces
from htamp.sim.rotations import euler_to_quat, quat_rotate, quat_rotate_inverse

ONE_STEP = {"physics_hz": 240, "control_hz": 240}
R = AeroConfig().prop_radius
C = AeroConfig().ground_effect_coeff
TABLE = table_surfaces([(0.0, 0.0, 1.0, 0.6, 0.5)])  # 1 m x 0.6 m, top at 0.5 m


def _acceleration(quad, pos, **state) -> np.ndarray:
    """(n, 3) accelerations over one physics step from ``pos`` at hover rpm."""
    quad.reset(pos, **state)
    v0 = quad.states()["vel"]
    quad.step_rpm(np.full(4, quad.params.hover_rpm))
    return (quad.states()["vel"] - v0) / quad.params.physics_dt


@pytest.mark.parametrize(
    ("multiple", "formula"),
    [(1, 1 + 4 / 15), (2, 1 + C / 64), (4, 1 + C / 256)],
    ids=["z=R (clipped)", "z=2R", "z=4R"],
)
def test_ground_effect_thrust_gain_matches_the_formula(make_quad, multiple, formula):
    quad = make_quad(sim=SimConfig(ground_effect=True, **ONE_STEP))
    clip = quad.params.aero.ground_effect_clip
    assert clip == pytest.approx(0.25 * R * math.sqrt(15 * C / 4))
    assert (multiple * R < clip) == (multiple == 1)  # z = R lies under the clip height
    expected = 1 + C * (R / (4 * max(multiple * R, clip))) ** 2
    assert expected == pytest.approx(formula)
    g = quad.params.gravity
    gain = (_acceleration(quad, [0.3, -0.2, multiple * R])[0, 2] + g) / g  # thrust / weight
    assert gain == pytest.approx(expected, rel=0.01)
    assert gain == pytest.approx(expected, rel=1e-6)  # what is reached: the same equation


def test_without_ground_effect_hover_thrust_is_the_weight(make_quad):
    quad = make_quad(sim=SimConfig(**ONE_STEP))
    assert abs(_acceleration(quad, [0.0, 0.0, R])[0, 2]) < 1e-9


def test_a_table_top_is_ground_where_it_stands(make_quad):
    quad = make_quad(sim=SimConfig(ground_effect=True, **ONE_STEP), n=2, surfaces=TABLE)
    z = 0.5 + 2 * R  # 2R above the top; the second robot is beside the table
    acc = _acceleration(quad, [[0.1, 0.0, z], [0.0, 0.6, z]])
    g = quad.params.gravity
    assert (acc[0, 2] + g) / g == pytest.approx(1 + C / 64, rel=1e-6)
    assert (acc[1, 2] + g) / g == pytest.approx(1 + C * (R / (4 * z)) ** 2, rel=1e-6)


def test_half_over_a_table_edge_the_table_side_lifts(make_quad):
    """Centred on the edge x = 0.5, the two rotors at x < 0 are over the top: their
    extra thrust pitches the body nose-down (+y rotation), by the formula's torque."""
    quad = make_quad(sim=SimConfig(ground_effect=True, **ONE_STEP), surfaces=TABLE)
    prm = quad.params
    z = 0.5 + 2 * R
    quad.reset([0.5, 0.0, z])
    quad.step_rpm(np.full(4, prm.hover_rpm))
    x = prm.rotor_positions[:, 0]
    gain = np.where(x < 0, 1 + C / 64, 1 + C * (R / (4 * z)) ** 2)
    torque_y = -(prm.kf * prm.hover_rpm**2 * gain * x).sum()
    rate = quad.state()["angvel"][1] / prm.physics_dt
    assert torque_y > 0 and rate == pytest.approx(torque_y / prm.inertia[1], rel=1e-6)


def test_rotor_drag_opposes_the_body_velocity_with_the_model_coefficient(make_quad):
    quad = make_quad(sim=SimConfig(rotor_drag=True, **ONE_STEP))
    prm = quad.params
    quat = euler_to_quat(np.radians([[25.0, -10.0, 40.0]]))
    vel = np.array([[1.0, -0.5, 0.3]])
    acc = _acceleration(quad, [0.0, 0.0, 1.5], quat=quat, vel=vel)
    spin = 4 * prm.hover_rpm * 2 * math.pi / 60  # sum of the rotor speeds (rad/s)
    drag = quat_rotate(
        quat, -spin * np.array(AeroConfig().drag_coeff) * quat_rotate_inverse(quat, vel)
    )
    thrust = quat_rotate(quat, np.array([[0.0, 0.0, prm.gravity]]))  # hover thrust / m
    expected = thrust - [0.0, 0.0, prm.gravity] + drag / prm.mass
    np.testing.assert_allclose(acc, expected, rtol=1e-6, atol=1e-9)
    assert float((drag * vel).sum()) < 0  # against the motion
    assert np.linalg.norm(drag) / prm.mass > 0.1  # 0.2 m/s^2 at 1.2 m/s: not negligible


@pytest.mark.parametrize("dxy", [0.0, 0.04])
def test_a_robot_under_another_is_pushed_down_by_the_model_force(make_quad, dxy):
    quad = make_quad(sim=SimConfig(downwash=True, **ONE_STEP), n=2, shared_airspace=True)
    prm = quad.params
    c1, c2, c3 = AeroConfig().downwash_coeffs
    acc = _acceleration(quad, [[0.0, 0.0, 1.0], [dxy, 0.0, 2.0]])  # dz = 1 m
    push = c1 * (R / 4) ** 2 * math.exp(-0.5 * (dxy / (c2 + c3)) ** 2)
    assert acc[0, 2] == pytest.approx(-push / prm.mass, rel=1e-6)
    assert push / (prm.mass * prm.gravity) > (0.1 if dxy else 0.25)  # a real fraction of its weight
    np.testing.assert_allclose(acc[1], 0.0, atol=1e-9)  # the upper robot feels nothing
    np.testing.assert_allclose(acc[0, :2], 0.0, atol=1e-9)


@pytest.mark.parametrize(
    ("shared", "dz"), [(False, 1.0), (True, 0.5)], ids=["separate episodes", "below fitted range"]
)
def test_no_downwash_between_separate_episodes_or_outside_the_fit(make_quad, shared, dz):
    quad = make_quad(sim=SimConfig(downwash=True, **ONE_STEP), n=2, shared_airspace=shared)
    acc = _acceleration(quad, [[0.0, 0.0, 1.0], [0.0, 0.0, 1.0 + dz]])
    np.testing.assert_allclose(acc, 0.0, atol=1e-9)


def test_randomised_scale_multiplies_the_coefficients():
    from htamp.sim.dynamics import TorchQuads
    from htamp.sim.params import QuadParams

    prm = QuadParams.from_config(RobotConfig(), SimConfig(ground_effect=True, **ONE_STEP))
    quads = TorchQuads(prm, 2, dtype=torch.float64)
    quads.reset(
        torch.arange(2),
        torch.tensor([[0.0, 0.0, 4 * R], [1.0, 0.0, 4 * R]]),
        torch.tensor([[0.0, 0.0, 0.0, 1.0]] * 2),
        torch.zeros(2, 3),
        torch.zeros(2, 3),
    )
    quads.set_aero_scale(torch.tensor([1]), 2.0)
    quads.step(torch.full((2, 4), prm.hover_rpm, dtype=torch.float64))
    extra = quads.state().vel[:, 2] / prm.physics_dt / prm.gravity
    assert extra[0].item() == pytest.approx(C / 256, rel=1e-6)
    assert extra[1].item() == pytest.approx(2 * C / 256, rel=1e-6)
    assert AeroParams.from_config(RobotConfig(), SimConfig()).any is False
