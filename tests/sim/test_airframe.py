"""``sim.airframe``: the real airframe's thrust and torque errors in both simulators, and
the latency, battery sag and noise between a controller and the robot."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch

from htamp.config.motion_env import MotionEnvConfig, MotionTask
from htamp.config.robot import RobotConfig
from htamp.config.sim import AirframeConfig, SimConfig
from htamp.envs.array_kit import ArrayKit
from htamp.envs.motion_task import MotionTaskRunner
from htamp.sim.bullet import connect_direct, disconnect
from htamp.sim.dynamics import TorchQuads
from htamp.sim.params import QuadParams
from htamp.sim.pybullet_quad import PyBulletQuads

#: Every deterministic switch on (the noise is checked on its own below).
ALL_ON = AirframeConfig(
    thrust_error=0.1, torque_error=-0.2, battery_sag_per_min=3.0, latency_steps=2
)


def test_thrust_and_torque_errors_change_the_physics_not_the_model(make_quad) -> None:
    sim = SimConfig(airframe=AirframeConfig(thrust_error=0.1, torque_error=-0.2))
    quad = make_quad(sim=sim)
    nominal = QuadParams.from_config(RobotConfig(), SimConfig())
    assert quad.params.hover_rpm == nominal.hover_rpm  # the controller's model is unchanged
    quad.reset([0.0, 0.0, 1.0])
    quad.step_rpm([nominal.hover_rpm] * 4)  # the model's hover speed: 10 % more thrust
    dt = quad.params.control_dt
    assert quad.state()["vel"][2] == pytest.approx(0.1 * 9.81 * dt, rel=1e-6)
    quad.reset([0.0, 0.0, 1.0])
    yaw = nominal.hover_rpm * np.array([1.01, 0.99, 1.01, 0.99])  # a pure yaw command
    quad.step_rpm(yaw)
    spin = quad.state()["angvel"][2]
    torque = float((yaw**2) @ nominal.mixer[:, 3])
    expected = 0.8 * torque / nominal.inertia[2] * dt  # 20 % less yaw torque
    assert spin == pytest.approx(expected, rel=1e-3)


def _runner(backend: str, frame: AirframeConfig, n: int = 3):
    robot, sim = RobotConfig(), SimConfig(airframe=frame)
    params = QuadParams.from_config(robot, sim)
    if backend == "pybullet":
        client = connect_direct(sim)
        quads, kit = PyBulletQuads(params, robot, client, n), ArrayKit(np.random.default_rng(0))
    else:
        client = None
        quads = TorchQuads(params, n, dtype=torch.float64)
        kit = ArrayKit(torch.Generator().manual_seed(0), device="cpu", dtype=torch.float64)
    env = MotionEnvConfig(task=MotionTask.HOVER)
    task = MotionTaskRunner(env, quads, kit)
    ids = np.arange(n) if client is not None else torch.arange(n)
    starts = [[0.3 * k, 0.0, 1.0] for k in range(n)]
    task.reset(ids, {"position": starts, "target": [[0.0, 0.0, 1.2]] * n})
    return task, quads, client


def _fly(task, steps: int, rng_seed: int = 1) -> list[np.ndarray]:
    rng = np.random.default_rng(rng_seed)
    states = []
    for _ in range(steps):
        action = rng.uniform(-0.3, 0.3, (task.num_envs, 4))
        if task.kit.torch:
            action = torch.as_tensor(action)
        task.step(action)
        states.append(np.asarray(task.backend.state().pos, dtype=float).copy())
    return states


def test_both_simulators_fly_the_same_with_every_switch_on() -> None:
    (pb, _, client), (tq, _, _) = _runner("pybullet", ALL_ON), _runner("torch", ALL_ON)
    a, b = _fly(pb, 48), _fly(tq, 48)
    disconnect(client)
    assert np.abs(np.array(a) - np.array(b)).max() < 1e-9
    plain, _, plain_client = _runner("pybullet", AirframeConfig())
    c = _fly(plain, 48)
    disconnect(plain_client)
    assert np.abs(np.array(a) - np.array(c)).max() > 0.01  # the switches change the flight


def test_latency_delays_the_command_and_the_battery_sags() -> None:
    frame = AirframeConfig(latency_steps=2, battery_sag_per_min=6.0)
    task, quads, _ = _runner("torch", frame, n=1)
    hover = task.params.hover_rpm
    seen = []
    for k in range(4):
        task.step(torch.full((1, 4), 0.1 * (k + 1), dtype=torch.float64))
        seen.append(float(quads.rpm[0, 0]))
    commanded = [
        task.params.action_to_rpm(torch.tensor(0.1 * (k + 1), dtype=torch.float64))
        for k in range(2)
    ]
    dt_min = task.params.control_dt / 60.0
    for k in range(2):  # two steps of latency: hover speed (sagging already) reaches the motors
        assert seen[k] == pytest.approx(hover * math.sqrt(1.0 - 6.0 * k * dt_min), rel=1e-9)
    for k, rpm in enumerate(commanded):  # steps 3 and 4 get steps 1 and 2's commands, sagged
        sag = math.sqrt(1.0 - 6.0 * (k + 2) * dt_min)
        assert seen[k + 2] == pytest.approx(float(rpm) * sag, rel=1e-9)


def test_noise_has_the_configured_spread_and_leaves_rewards_true() -> None:
    frame = AirframeConfig(position_noise_m=0.01, velocity_noise_ms=0.02, rate_noise_rads=0.005)
    noisy, _, _ = _runner("torch", frame, n=2000)
    clean, _, _ = _runner("torch", AirframeConfig(), n=2000)
    action = torch.zeros(2000, 4, dtype=torch.float64)
    obs_n, out_n, _ = noisy.step(action)
    obs_c, out_c, _ = clean.step(action)
    diff = (obs_n - obs_c).numpy()
    assert diff[:, 0:3].std() == pytest.approx(0.01, rel=0.1)  # position error
    assert diff[:, 6:9].std() == pytest.approx(0.02, rel=0.1)  # velocity error
    assert torch.equal(out_n.reward, out_c.reward)  # rewards are of the true state


def test_airframe_settings_are_checked() -> None:
    with pytest.raises(ValueError, match=r"sim.airframe.latency_steps must be >= 0"):
        AirframeConfig(latency_steps=-1)
    with pytest.raises(ValueError, match=r"sim.airframe.thrust_error must be in \(-1, 10\)"):
        AirframeConfig(thrust_error=-1.0)


def test_mass_and_inertia_errors_change_the_physics_not_the_model(make_quad) -> None:
    sim = SimConfig(airframe=AirframeConfig(mass_error=0.1, inertia_error=0.25))
    quad = make_quad(sim=sim)
    nominal = QuadParams.from_config(RobotConfig(), SimConfig())
    assert quad.params.hover_rpm == nominal.hover_rpm and quad.params.mass == nominal.mass
    quad.reset([0.0, 0.0, 1.0])
    quad.step_rpm([nominal.hover_rpm] * 4)  # the model's hover speed holds 1 / 1.1 of it
    dt = quad.params.control_dt
    assert quad.state()["vel"][2] == pytest.approx(9.81 * (1 / 1.1 - 1) * dt, rel=1e-6)
    quad.reset([0.0, 0.0, 1.0])
    roll = nominal.hover_rpm * np.array([1.0, 1.0, 1.02, 1.02])
    quad.step_rpm(roll)
    torque = float((roll**2) @ nominal.mixer[:, 1])
    expected = torque / (1.25 * nominal.inertia[0]) * dt
    assert quad.state()["angvel"][0] == pytest.approx(expected, rel=1e-2)
