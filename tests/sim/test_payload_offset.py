"""An off-centre payload (``TorchQuads.set_payload_offset``) twists the body by its weight."""

from __future__ import annotations

import math

import pytest
import torch

from htamp.config.motion import RandomizationConfig, ShapingConfig
from htamp.config.motion_env import MotionEnvConfig
from htamp.config.robot import RobotConfig
from htamp.config.sim import SimConfig
from htamp.envs.vec_env import MotionVecEnv
from htamp.motion.training_env import TrainingEnv, stage_env_config
from htamp.sim.dynamics import TorchQuads
from htamp.sim.params import QuadParams, hover_rpm


def test_an_off_centre_payload_twists_the_body_by_its_weight_times_its_offset() -> None:
    params = QuadParams.from_config(RobotConfig(), SimConfig())
    quads = TorchQuads(params, 4, dtype=torch.float64)
    tilt = math.radians(30.0)  # robot 3 rolled 30 degrees: world up is (0, sin, cos) in its frame
    quat = torch.tensor(
        [[0.0, 0.0, 0.0, 1.0]] * 3 + [[math.sin(tilt / 2), 0.0, 0.0, math.cos(tilt / 2)]],
        dtype=torch.float64,
    )
    zeros = torch.zeros(4, 3, dtype=torch.float64)
    quads.reset(
        torch.arange(4),
        zeros + torch.tensor([0.0, 0.0, 1.5], dtype=torch.float64),
        quat,
        zeros,
        zeros,
    )
    mp, r = 0.005, 0.02
    quads.set_payload(torch.arange(4), mp)
    quads.set_payload_offset(
        torch.arange(4), torch.tensor([[0.0, 0.0], [0.0, r], [r, 0.0], [r, 0.0]])
    )
    quads.step(torch.full((4, 4), hover_rpm(params.mass + mp, params.kf, params.gravity)))
    # one control step from rest: body rate = torque / inertia * dt, torque = r x (-mp g up)
    rate = mp * params.gravity * r * params.control_dt / params.physics_inertia
    w = quads.angvel_body
    assert w[0].abs().max() < 1e-9
    assert w[1].tolist() == pytest.approx([-rate[0], 0.0, 0.0], rel=1e-3, abs=1e-9)
    assert w[2].tolist() == pytest.approx([0.0, rate[1], 0.0], rel=1e-3, abs=1e-9)
    expected = [0.0, rate[1] * math.cos(tilt), -rate[2] * math.sin(tilt)]
    # (the x rate the two others give through the gyroscopic term is second order: 2e-3)
    assert w[3].tolist() == pytest.approx(expected, rel=1e-3, abs=3e-3)


def test_training_draws_payload_offsets_in_range_in_every_direction() -> None:
    base = MotionVecEnv(256, stage_env_config(MotionEnvConfig(), "htamp/QuadHover-v0"), seed=1)
    randomize = RandomizationConfig(payload_kg=[0.004, 0.006], payload_offset_m=[0.01, 0.02])
    TrainingEnv(base, ShapingConfig(), randomize, seed=0)
    offset = base.quads.payload_offset
    distance, heading = offset.norm(dim=1), torch.atan2(offset[:, 1], offset[:, 0])
    assert distance.min() >= 0.01 - 1e-7 and distance.max() <= 0.02 + 1e-7
    assert torch.histc(heading, bins=4, min=-math.pi, max=math.pi).min() > 40  # every quadrant
    again = MotionVecEnv(256, stage_env_config(MotionEnvConfig(), "htamp/QuadHover-v0"), seed=1)
    TrainingEnv(again, ShapingConfig(), randomize, seed=0)
    assert torch.equal(again.quads.payload_offset, offset)  # the seed reproduces the draws
    with pytest.raises(ValueError, match=r"payload_offset_m"):
        RandomizationConfig(payload_offset_m=[0.02, 0.01])
