"""Both backends against hand-derived rigid-body predictions (docs/architecture.md section 3)."""

from __future__ import annotations

import math

import numpy as np

from htamp.sim.params import hover_rpm
from htamp.sim.rotations import quat_to_euler


def test_action_zero_hovers(make_quad):
    quad = make_quad()
    quad.reset([0.3, -0.2, 1.5])
    for _ in range(48):  # 1 s at 48 Hz
        quad.step_action(np.zeros(4))
    s = quad.state()
    assert np.linalg.norm(s["pos"] - [0.3, -0.2, 1.5]) < 0.01
    np.testing.assert_allclose(s["rpm"], quad.params.hover_rpm)


def test_minimum_rotor_speed_gives_predicted_vertical_acceleration(make_quad):
    quad = make_quad()
    prm = quad.params
    quad.reset([0.0, 0.0, 2.0])
    steps = 10
    for _ in range(steps):
        quad.step_action(-np.ones(4))
    thrust = 4 * prm.kf * prm.min_rpm**2
    predicted = (thrust - prm.mass * prm.gravity) / prm.mass
    measured = quad.state()["vel"][2] / (steps * prm.control_dt)
    assert math.isclose(measured, predicted, rel_tol=0.02)
    # a = -1 is a quarter of the weight for the default action range (sqrt(2.25) - 1)
    assert math.isclose(predicted, -0.75 * prm.gravity, rel_tol=1e-9)


def test_full_action_reaches_thrust_to_weight(make_quad):
    prm = make_quad().params
    assert math.isclose(4 * prm.kf * prm.max_rpm**2 / (prm.mass * prm.gravity), 2.25, rel_tol=1e-9)


def test_yaw_command_yaws_counter_clockwise(make_quad):
    """Speeding up the rotors whose reaction torque is +z (spin +1) yaws the body +z."""
    quad = make_quad()
    prm = quad.params
    d = 0.1
    action = d * prm.rotor_spin  # [-d, +d, -d, +d]
    quad.reset([0.0, 0.0, 1.5])
    quad.step_action(action)
    h, r = prm.hover_rpm, prm.action_range
    torque = 2 * prm.km * ((h * (1 + r * d)) ** 2 - (h * (1 - r * d)) ** 2)
    predicted = torque / prm.inertia[2]
    s = quad.state()
    assert math.isclose(s["angvel"][2] / prm.control_dt, predicted, rel_tol=0.01)
    assert quat_to_euler(s["quat"])[2] > 0
    assert abs(s["angvel"][0]) < 1e-9 and abs(s["angvel"][1]) < 1e-9


def test_roll_command_accelerates_towards_minus_y(make_quad):
    """More thrust on the +y rotors (2, 3) rolls the body positive about x; its thrust
    then tips towards -y, so the robot accelerates along -y."""
    quad = make_quad()
    prm = quad.params
    d = 0.05
    action = np.array([-d, -d, d, d])
    quad.reset([0.0, 0.0, 1.5])
    quad.step_action(action)
    h, r = prm.hover_rpm, prm.action_range
    y_arm = prm.rotor_positions[2, 1]
    torque = 2 * prm.kf * y_arm * ((h * (1 + r * d)) ** 2 - (h * (1 - r * d)) ** 2)
    s = quad.state()
    assert math.isclose(s["angvel"][0] / prm.control_dt, torque / prm.inertia[0], rel_tol=0.01)
    for _ in range(5):
        quad.step_action(np.zeros(4))  # coast: keep the tilt, thrust = weight
    s = quad.state()
    roll = quat_to_euler(s["quat"])[0]
    assert roll > 0 and s["vel"][1] < 0
    assert abs(s["vel"][0]) < 1e-6


def test_payload_mass_needs_the_predicted_rpm(make_quad):
    """Direct dynamics check of the payload model (torch: extra mass; PyBullet: see
    test_warehouse for the constraint); here rpm for m + mp balances m + mp."""
    quad = make_quad()
    prm = quad.params
    mp = 0.005
    rpm = hover_rpm(prm.mass + mp, prm.kf, prm.gravity)
    assert math.isclose(rpm, math.sqrt((prm.mass + mp) * prm.gravity / (4 * prm.kf)))
    quad.reset([0.0, 0.0, 1.5])
    quad.step_rpm(np.full(4, rpm))
    accel = quad.state()["vel"][2] / prm.control_dt
    assert math.isclose(accel, mp * prm.gravity / prm.mass, rel_tol=1e-6)
