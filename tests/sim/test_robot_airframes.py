"""Training across airframes (``motion.randomize``): each robot of the torch simulator flies
its own mass, inertia, arm length, thrust and torque coefficients, motor lag, latency and
noise, drawn inside their ranges and reproduced by the seed."""

from __future__ import annotations

import math

import pytest
import torch

from htamp.config.motion import MotionConfig, RandomizationConfig, ShapingConfig
from htamp.config.robot import RobotConfig
from htamp.config.sim import AirframeConfig, SimConfig
from htamp.envs.array_kit import ArrayKit
from htamp.envs.motion_task import MotionTaskRunner
from htamp.envs.vec_env import MotionVecEnv
from htamp.motion.training_env import TrainingEnv, stage_env_config
from htamp.sim.dynamics import TorchQuads
from htamp.sim.params import QuadParams
from tests.helpers import EVERY_RANGE


def _quads(n: int, robot: RobotConfig | None = None, sim: SimConfig | None = None) -> TorchQuads:
    params = QuadParams.from_config(robot or RobotConfig(), sim or SimConfig())
    quads = TorchQuads(params, n, dtype=torch.float64)
    ids = torch.arange(n)
    level = torch.tensor([[0.0, 0.0, 0.0, 1.0]], dtype=torch.float64).repeat(n, 1)
    zeros = torch.zeros(n, 3, dtype=torch.float64)
    quads.reset(ids, zeros + torch.tensor([0.0, 0.0, 1.0]), level, zeros, zeros)
    return quads


def test_per_robot_factors_fly_as_the_airframe_errors_do() -> None:
    errors = AirframeConfig(mass_error=0.2, inertia_error=-0.1, thrust_error=0.05, torque_error=0.1)
    wrong = _quads(3, RobotConfig(motor_time_constant=0.03), SimConfig(airframe=errors))
    nominal = _quads(3)
    ids = torch.arange(3)
    for name, factor in [("mass", 1.2), ("inertia", 0.9), ("thrust", 1.05), ("torque", 1.1)]:
        nominal.set_airframe_factor(name, ids, factor)
    nominal.set_motor_time_constant(ids, 0.03)
    g = torch.Generator().manual_seed(0)
    for _ in range(20):
        cmd = nominal.params.hover_rpm * (1 + 0.05 * torch.randn(3, 4, generator=g))
        wrong.step(cmd.double())
        nominal.step(cmd.double())
    assert torch.allclose(wrong._x, nominal._x, atol=1e-9)
    assert torch.allclose(wrong._rpm, nominal._rpm, atol=1e-6)


def test_arm_and_inertia_factors_scale_the_roll_acceleration() -> None:
    def flown(speeds: list[float]) -> TorchQuads:
        quads = _quads(3)
        quads.set_airframe_factor("arm", torch.tensor([1]), 2.0)
        quads.set_airframe_factor("inertia", torch.tensor([2]), 2.0)
        quads.step(quads.params.hover_rpm * torch.tensor(speeds, dtype=torch.float64).repeat(3, 1))
        return quads

    rolled = flown([1.01, 1.01, 1.0, 1.0])  # one side faster: a torque about one axis only
    w = rolled.angvel_body
    assert w[0].abs().max() > 0.1
    assert torch.allclose(w[1], 2.0 * w[0], rtol=1e-9) and torch.allclose(w[2], 0.5 * w[0])
    climbed = flown([1.05] * 4)  # the same thrust on every arm: no torque, whatever the arm
    assert climbed.vel[0, 2] > 0.01 and torch.allclose(climbed.vel[:, 2], climbed.vel[0, 2])
    assert climbed.angvel_body.abs().max() < 1e-12


def test_each_robot_has_its_own_motor_lag() -> None:
    quads = _quads(2)
    quads.set_motor_time_constant(torch.tensor([1]), 0.02)
    hover = quads.params.hover_rpm
    quads.step(torch.full((2, 4), 1.1 * hover, dtype=torch.float64))
    dt = quads.params.control_dt
    assert torch.allclose(quads.rpm[0], torch.full((4,), 1.1 * hover, dtype=torch.float64))
    expected = 1.1 * hover - 0.1 * hover * math.exp(-dt / 0.02)  # first-order step response
    assert torch.allclose(quads.rpm[1], torch.full((4,), expected, dtype=torch.float64))


def test_each_robot_has_its_own_latency() -> None:
    params = QuadParams.from_config(RobotConfig(), SimConfig())
    kit = ArrayKit(torch.Generator().manual_seed(0), device="cpu", dtype=torch.float64)
    task = MotionTaskRunner(
        stage_env_config(MotionConfig().env, "htamp/QuadHover-v0"), _quads(3), kit
    )
    chain = task.airframe_chain(2)
    chain.set_latency(torch.arange(3), torch.tensor([0, 1, 2]))
    steps = torch.ones(3, dtype=torch.long)
    reached = [chain.command(torch.full((3, 4), float(k)), steps)[:, 0] for k in range(1, 5)]
    hover = params.hover_rpm
    assert reached[0].tolist() == [1.0, hover, hover]
    assert [r.tolist() for r in reached[2:]] == [[3.0, 2.0, 1.0], [4.0, 3.0, 2.0]]


def _draws(seed: int) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
    sim = SimConfig(airframe=AirframeConfig(position_noise_m=0.01))
    env_cfg = stage_env_config(MotionConfig().env, "htamp/QuadHover-v0")
    env = TrainingEnv(
        MotionVecEnv(256, env_cfg, sim=sim, seed=1), ShapingConfig(), EVERY_RANGE, seed
    )
    chain = env.env.task.airframe_chain(0)
    quads = env.env.quads
    return (
        quads.airframe_factor.clone(),
        quads.motor_alpha.clone(),
        chain.latency,
        chain.noise_scale,
    )


def test_every_range_is_drawn_inside_itself_and_reproduced_by_its_seed() -> None:
    factors, alpha, latency, noise = _draws(seed=0)
    for row, name in zip(factors, ["mass", "inertia", "arm", "thrust", "torque"], strict=True):
        low, high = getattr(EVERY_RANGE, f"{name}_scale")
        assert low <= row.min() < row.max() <= high and row.std() > 0.03, name
    dt = QuadParams.from_config(RobotConfig(), SimConfig()).physics_dt
    slowest = 1.0 - math.exp(-dt / 0.05)
    assert slowest <= alpha.min() and alpha.max() <= 1.0 and alpha.std() > 0.01
    assert set(latency.tolist()) == {0, 1, 2}
    assert 0.0 <= noise.min() < noise.max() <= 3.0
    again = _draws(seed=0)
    assert all(
        torch.equal(a, b) for a, b in zip((factors, alpha, latency, noise), again, strict=True)
    )
    assert not torch.equal(_draws(seed=1)[0], factors)


def test_a_robot_whose_episode_ends_flies_a_new_airframe() -> None:
    env_cfg = stage_env_config(MotionConfig().env, "htamp/QuadHover-v0")
    env = TrainingEnv(MotionVecEnv(64, env_cfg, seed=1), ShapingConfig(), EVERY_RANGE, seed=0)
    first = env.env.quads.airframe_factor.clone()
    ended = torch.zeros(64, dtype=torch.bool)
    for _ in range(40):  # violent random actions crash robots
        _, _, done, _ = env.step(torch.rand(64, 4) * 2 - 1)
        ended |= done.bool()
    changed = (env.env.quads.airframe_factor != first).any(0)
    assert ended.any() and torch.equal(changed, ended)


def test_a_checkpoint_carries_every_robot_s_drawn_airframe() -> None:
    env_cfg = stage_env_config(MotionConfig().env, "htamp/QuadHover-v0")
    sim = SimConfig(airframe=AirframeConfig(position_noise_m=0.01))

    def make(seed: int) -> TrainingEnv:
        return TrainingEnv(
            MotionVecEnv(64, env_cfg, sim=sim, seed=1), ShapingConfig(), EVERY_RANGE, seed
        )

    flown = make(seed=0)
    for _ in range(40):  # crashes redraw some robots' airframes
        flown.step(torch.rand(64, 4) * 2 - 1)
    restored = make(seed=5)
    restored.load_state_dict(flown.state_dict())
    a, b = flown.env, restored.env
    assert torch.equal(a.quads.airframe_factor, b.quads.airframe_factor)
    assert torch.equal(a.quads.motor_alpha, b.quads.motor_alpha)
    chain_a, chain_b = a.task.airframe_chain(0), b.task.airframe_chain(0)
    assert torch.equal(chain_a.latency, chain_b.latency)
    assert torch.equal(chain_a.noise_scale, chain_b.noise_scale)


@pytest.mark.parametrize(
    ("name", "value"),
    [
        ("mass_scale", [0.0, 1.2]),
        ("latency_steps", [0, 1.5]),
        ("motor_time_constant", [0.05, 0.01]),
    ],
)
def test_a_bad_range_names_its_key(name: str, value: list) -> None:
    with pytest.raises(ValueError, match=rf"^motion\.randomize\.{name} must be"):
        RandomizationConfig(**{name: value})
