"""The differentiable simulator: :meth:`TorchQuads.advance`, the batched step as a pure
function, with its gradient checked against finite differences."""

from __future__ import annotations

import pytest
import torch

from htamp.config.robot import RobotConfig
from htamp.config.sim import SimConfig
from htamp.sim.aero import table_surfaces
from htamp.sim.dynamics import AIRFRAME_FACTORS, TorchQuads
from htamp.sim.params import QuadParams

#: Every switch of the dynamics on: rotor lag, the three aerodynamic effects, a table.
ALL_ON = dict(ground_effect=True, rotor_drag=True, downwash=True)


def _quads(n: int, dtype: torch.dtype, seed: int = 0, device: str = "cpu", **sim) -> TorchQuads:
    """``n`` robots near a table and each other, tilted, moving, some carrying a payload
    off-centre, each with its own airframe factors and motor lag (drawn on the CPU, then
    placed on ``device``)."""
    params = QuadParams.from_config(RobotConfig(motor_time_constant=0.03), SimConfig(**sim))
    surfaces = table_surfaces([(0.0, 0.0, 0.5, 1.2, 0.4)])
    quads = TorchQuads(params, n, device, dtype, surfaces=surfaces, shared_airspace=True)
    g = torch.Generator().manual_seed(seed)
    pos = torch.rand(n, 3, generator=g, dtype=dtype) * 0.3 + torch.tensor([0.0, 0.0, 0.45])
    pos[:, 2] += torch.arange(n, dtype=dtype) * 0.1  # stacked: downwash reaches the lower ones
    quat = torch.tensor([0.0, 0.0, 0.0, 1.0]) + 0.2 * torch.randn(n, 4, generator=g)
    vel, angvel = (torch.randn(n, 3, generator=g, dtype=dtype) for _ in range(2))
    ids = torch.arange(n, device=device)
    quads.reset(ids, *(t.to(device, dtype) for t in (pos, quat, vel, angvel)))
    quads.set_payload(ids % 2 == 0, 0.005)
    offset = 0.01 * torch.randn(n, 2, generator=g, dtype=dtype)
    quads.set_payload_offset(ids, offset.to(device))
    quads.set_aero_scale(ids, torch.linspace(0.8, 1.2, n, dtype=dtype, device=device))
    for k, name in enumerate(AIRFRAME_FACTORS):
        quads.set_airframe_factor(name, ids, 0.9 + 0.05 * k + 0.02 * ids.to(dtype))
    quads.set_motor_time_constant(ids, torch.linspace(0.02, 0.04, n, dtype=dtype, device=device))
    return quads


def _commands(quads: TorchQuads, steps: int, seed: int = 1) -> torch.Tensor:
    g = torch.Generator().manual_seed(seed)
    noise = torch.randn(steps, quads.num_robots, 4, generator=g, dtype=quads.dtype)
    return quads.params.hover_rpm * (1.0 + 0.1 * noise.to(quads.device))


@pytest.mark.parametrize("dtype", [torch.float32, torch.float64])
@pytest.mark.parametrize("switches", [{}, ALL_ON], ids=["plain", "every effect"])
def test_the_pure_step_is_the_in_place_step_and_changes_nothing_stored(
    dtype, switches, device
) -> None:
    quads = _quads(4, dtype, device=device, **switches)
    x, rpm = quads._x.clone().requires_grad_(True), quads._rpm.clone()
    stored = quads.state_dict()
    for cmd in _commands(quads, 5):
        x, rpm = quads.advance(x, rpm, cmd)  # with autograd recording
    assert all(torch.equal(v, quads.state_dict()[k]) for k, v in stored.items())
    with torch.inference_mode():
        for cmd in _commands(quads, 5):
            quads.step(cmd)
    assert torch.equal(x.detach(), quads._x) and torch.equal(rpm.detach(), quads._rpm)
    assert x.requires_grad and x.grad_fn is not None
    assert x.device == quads._x.device == torch.device(device)
    if device != "cpu":  # the same flight on the CPU, to float round-off
        on_cpu = _quads(4, dtype, **switches)
        with torch.inference_mode():
            for cmd in _commands(on_cpu, 5):
                on_cpu.step(cmd)
        assert torch.allclose(quads._x.cpu(), on_cpu._x, rtol=1e-4, atol=1e-5)


@pytest.mark.parametrize("switches", [{}, ALL_ON], ids=["plain", "every effect"])
def test_the_gradient_matches_finite_differences(switches) -> None:
    quads = _quads(2, torch.float64, **switches)
    commands = _commands(quads, 2)  # two control steps: ten physics steps
    # Three random directions of the final state and rotor speeds: every input's gradient
    # is checked, at three backward passes instead of one per output.
    mix = torch.randn(3, 17 * 2, generator=torch.Generator().manual_seed(2), dtype=torch.float64)

    def rollout(x: torch.Tensor, rpm: torch.Tensor, cmd: torch.Tensor) -> torch.Tensor:
        for k in range(len(cmd)):
            x, rpm = quads.advance(x, rpm, cmd[k])
        return mix @ torch.cat([x, rpm / quads.params.hover_rpm]).flatten()

    inputs = (
        quads._x.clone().requires_grad_(True),
        quads._rpm.clone().requires_grad_(True),
        commands.clone().requires_grad_(True),
    )
    assert torch.autograd.gradcheck(rollout, inputs, eps=1e-6, atol=1e-5, rtol=1e-4)


def test_the_gradient_is_finite_at_rest_and_level() -> None:
    # |w| = 0 exactly (a fresh start) is where a plain norm's gradient would be 0/0.
    params = QuadParams.from_config(RobotConfig(), SimConfig())
    quads = TorchQuads(params, 2, dtype=torch.float64)
    x = quads._x.clone().requires_grad_(True)
    cmd = torch.full((2, 4), params.hover_rpm, dtype=torch.float64, requires_grad=True)
    out, _ = quads.advance(x, quads._rpm, cmd)
    out.sum().backward()
    assert torch.isfinite(x.grad).all() and torch.isfinite(cmd.grad).all()
    assert cmd.grad.abs().sum() > 0  # the command moves the robot


@pytest.mark.slow  # compiling the step takes 5-50 s (inductor caches it on disk)
def test_the_compiled_step_gives_the_eager_states_and_gradients() -> None:
    eager, compiled = (
        TorchQuads(QuadParams.from_config(RobotConfig(), SimConfig()), 8, compile=flag)
        for flag in (False, True)
    )
    commands = _commands(eager, 6)
    ends = []
    for quads in (eager, compiled):
        x, rpm = quads._x.clone().requires_grad_(True), quads._rpm.clone()
        start = x
        for cmd in commands:
            x, rpm = quads.advance(x, rpm, cmd)
        x[:3].square().sum().backward()
        ends.append((x.detach(), start.grad))
    (x_eager, grad_eager), (x_compiled, grad_compiled) = ends
    assert torch.allclose(x_compiled, x_eager, rtol=1e-5, atol=1e-6)
    assert torch.allclose(grad_compiled, grad_eager, rtol=1e-4, atol=1e-5)
    assert grad_eager.abs().sum() > 0
