"""The motion task runner: one robot's step on Python floats against the batched step."""

from __future__ import annotations

import numpy as np
import pytest

from htamp.config.motion_env import MotionEnvConfig, MotionTask, ObservationConfig, TrackConfig
from htamp.config.robot import RobotConfig
from htamp.config.sim import SimConfig
from htamp.envs.array_kit import ArrayKit
from htamp.envs.motion_task import MotionTaskRunner
from htamp.sim.bullet import connect_direct, disconnect
from htamp.sim.params import QuadParams
from htamp.sim.pybullet_quad import PyBulletQuads


def _runner(n: int, cfg: MotionEnvConfig, sim: SimConfig) -> tuple[MotionTaskRunner, int]:
    client = connect_direct(sim)
    quads = PyBulletQuads(QuadParams.from_config(RobotConfig(), sim), RobotConfig(), client, n)
    return MotionTaskRunner(cfg, quads, ArrayKit(np.random.default_rng(0))), client


@pytest.mark.parametrize(
    ("cfg", "sim"),
    [
        (  # moving target, attitude reference, thrust fed forward, the error integral
            MotionEnvConfig(
                task=MotionTask.TRACK,
                track=TrackConfig(thrust_feedforward=True),
                observation=ObservationConfig(integral_limit=0.1),
            ),
            SimConfig(),
        ),
        (MotionEnvConfig(task=MotionTask.HOVER), SimConfig(ground_effect=True, rotor_drag=True)),
    ],
    ids=["track", "hover-effects"],
)
def test_one_robots_float_step_is_the_batched_step(cfg, sim):
    """The same robot stepped alone (Python floats) and as the first of two robots (array
    columns) gets the same observations, rewards, terminations and time-outs."""
    (one, c1), (two, c2) = _runner(1, cfg, sim), _runner(2, cfg, sim)
    start = {"position": [0.2, 0.1, 0.3], "target": [0.9, -0.3, 0.4], "phase": 0.3}
    try:
        one.reset(np.arange(1), start)
        two.reset(np.arange(2), start)
        np.testing.assert_allclose(one.observe()[0], two.observe()[0], rtol=0, atol=1e-12)
        rng = np.random.default_rng(0)
        ended = False
        for _ in range(2 * one.max_steps):
            action = rng.uniform(-0.2, 0.2, (2, 4))
            obs1, out1, trunc1 = one.step(action[:1])
            obs2, out2, trunc2 = two.step(action)
            np.testing.assert_allclose(obs1[0], obs2[0], rtol=0, atol=1e-12)
            for a, b in zip(out1, out2, strict=True):
                np.testing.assert_allclose(a[0], b[0], rtol=0, atol=1e-12)
            assert trunc1[0] == trunc2[0]
            if out1.terminated[0] or trunc1[0]:
                ended = True
                break
        assert ended  # the episode ran to its end (a crash or the time-out) on both
    finally:
        disconnect(c1)
        disconnect(c2)
