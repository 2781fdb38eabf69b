"""The PID baseline flies the cf2x in PyBullet; the policy controller feeds an actor the error state."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from torch import nn

from htamp.config.mission import FlightConfig, PidConfig
from htamp.config.robot import RobotConfig
from htamp.config.sim import SimConfig
from htamp.mission.controllers import PidController, PolicyController
from htamp.mission.primitives import Fly, Primitive, PrimitiveRunner
from htamp.sim.bullet import connect_direct, disconnect
from htamp.sim.params import QuadParams
from htamp.sim.pybullet_quad import PyBulletQuads


@pytest.fixture
def quad():
    robot, sim = RobotConfig(), SimConfig()
    params = QuadParams.from_config(robot, sim)
    client = connect_direct(sim)
    quads = PyBulletQuads(params, robot, client, 1, start_positions=np.array([[-0.9, 0.0, 1.0]]))
    yield quads
    disconnect(client)


def _fly(quads, goals: list[np.ndarray], speed: float, max_s: float = 8.0) -> tuple[float, float]:
    """Fly through ``goals`` with the PID; returns (seconds taken, largest distance to the reference)."""
    prm = quads.params
    pid = PidController(prm, PidConfig())
    runner = PrimitiveRunner(
        Primitive("fly", [Fly(g, speed) for g in goals]),
        quads.state().pos[0],
        FlightConfig(),
        prm.control_dt,
    )
    worst, t = 0.0, 0.0
    while not runner.done and t < max_s:
        s = quads.state()
        runner.tick(0, s.pos[0], s.vel[0], None)
        quads.step(prm.action_to_rpm(pid.act(s, runner.ref[None], runner.ref_vel[None])))
        worst = max(worst, float(np.linalg.norm(quads.state().pos[0] - runner.ref)))
        t += prm.control_dt
    assert runner.done, f"did not arrive within {max_s} s"
    return t, worst


def test_pid_hovers_in_place(quad):
    prm, pid = quad.params, PidController(quad.params)
    target = np.array([[-0.9, 0.0, 1.0]])
    for _ in range(96):  # 2 s
        quad.step(prm.action_to_rpm(pid.act(quad.state(), target, np.zeros((1, 3)))))
    assert np.linalg.norm(quad.state().pos[0] - target[0]) < 0.005
    assert np.linalg.norm(quad.state().vel[0]) < 0.01


def test_pid_flies_between_tables_at_cruise_height(quad):
    seconds, worst = _fly(quad, [np.array([0.9, 0.0, 1.0])], speed=0.8)
    assert seconds < 4.0 and worst < 0.10
    assert np.linalg.norm(quad.state().pos[0] - [0.9, 0.0, 1.0]) < FlightConfig().waypoint_tolerance


def test_pid_descends_onto_a_slot(quad):
    slot = np.array([-0.9, -0.5, 0.444])  # just above an object on a 0.4 m table
    _fly(quad, [np.array([-0.9, -0.5, 1.0]), slot], speed=0.5)
    for _ in range(24):  # and holds there
        quad.step(
            quad.params.action_to_rpm(
                PidController(quad.params).act(quad.state(), slot[None], np.zeros((1, 3)))
            )
        )
    assert np.linalg.norm(quad.state().pos[0] - slot) < 0.02


class _Recording(nn.Module):
    def __init__(self) -> None:
        super().__init__()
        self.seen: list[torch.Tensor] = []

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        self.seen.append(x.clone())
        return torch.full((len(x), 4), 2.0)  # out of range: the controller clips


def test_policy_controller_feeds_the_error_state_and_clips(quad):
    actor = _Recording()
    ctrl = PolicyController(actor)
    target = np.array([[0.0, 0.5, 1.5]])
    act = ctrl.act(quad.state(), target, np.array([[0.1, 0.0, 0.0]]))
    assert act.shape == (1, 4) and act.dtype == np.float64 and (act == 1.0).all()
    obs = actor.seen[0][0].double().numpy()
    np.testing.assert_allclose(obs[:3], [0.9, 0.5, 0.5], atol=1e-6)  # target minus robot
    np.testing.assert_allclose(
        obs[6:9], [0.1, 0.0, 0.0], atol=1e-6
    )  # target velocity minus robot's


def test_policy_controller_gives_an_actor_of_15_inputs_the_error_integral(quad):
    from htamp.learn.policy import build_actor

    actor = build_actor(15, 4, [8], [1.0] * 12 + [10.0] * 3, 0.0)  # integral limit 0.1 m s
    seen = []
    actor.register_forward_hook(lambda m, inp, out: seen.append(inp[0].clone()))
    ctrl = PolicyController(actor, control_dt=0.02)
    assert ctrl.integral_limit == pytest.approx(0.1)
    target = quad.state().pos + np.array([[0.5, 0.0, -2.0]])
    for _ in range(3):
        ctrl.act(quad.state(), target, np.zeros((1, 3)))
    # the robot does not move between the calls: 3 steps of 0.02 s, clipped at 0.1 m s
    np.testing.assert_allclose(seen[-1][0, 12:].numpy(), [0.03, 0.0, -0.1], atol=1e-6)
    ctrl.reset()
    ctrl.act(quad.state(), target, np.zeros((1, 3)))
    np.testing.assert_allclose(seen[-1][0, 12:].numpy(), [0.01, 0.0, -0.04], atol=1e-6)


def test_policy_controller_gives_an_actor_of_19_inputs_its_last_action(quad):
    from htamp.learn.policy import build_actor

    actor = build_actor(19, 4, [8], [1.0] * 12 + [10.0] * 3 + [1.0] * 4, 0.0)
    seen = []
    actor.register_forward_hook(lambda m, inp, out: seen.append(inp[0].clone()))
    ctrl = PolicyController(actor, control_dt=0.02)
    assert ctrl.observation.last_action and ctrl.integral_limit == pytest.approx(0.1)
    target = quad.state().pos + np.array([[0.5, 0.0, -2.0]])
    first = ctrl.act(quad.state(), target, np.zeros((1, 3)))
    np.testing.assert_array_equal(seen[-1][0, 15:].numpy(), 0.0)  # nothing flown yet
    ctrl.act(quad.state(), target, np.zeros((1, 3)))
    np.testing.assert_allclose(seen[-1][0, 15:].numpy(), first[0], atol=1e-6)
    assert np.abs(first).max() > 0.01  # the check above could fail
    ctrl.reset()
    ctrl.act(quad.state(), target, np.zeros((1, 3)))
    np.testing.assert_array_equal(seen[-1][0, 15:].numpy(), 0.0)
