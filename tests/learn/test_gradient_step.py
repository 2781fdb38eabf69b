"""One optimiser step (``htamp.learn.networks.gradient_step``): clipping, and a gradient
that is not finite dropped where the caller asks (a diverged robot in an APG window)."""

from __future__ import annotations

import torch
from torch import nn

from htamp.learn.networks import gradient_step


def _net_and_opt() -> tuple[nn.Linear, torch.optim.Adam]:
    torch.manual_seed(0)
    net = nn.Linear(3, 2)
    return net, torch.optim.Adam(net.parameters(), lr=0.1)


def test_a_gradient_that_is_not_finite_is_dropped_and_the_weights_kept() -> None:
    net, opt = _net_and_opt()
    before = [p.detach().clone() for p in net.parameters()]
    x = torch.tensor([[1.0, float("nan"), 0.0], [0.5, 0.2, 0.1]])  # one row diverged
    # the loss masks the diverged row out, but its NaN still reaches the weights' gradient
    loss = torch.where(torch.isfinite(x).all(-1), net(x).pow(2).sum(-1), 0.0).sum()
    assert torch.isfinite(loss)
    assert not gradient_step(opt, loss, net.parameters(), 1.0, finite_only=True)
    assert all(torch.equal(a, b) for a, b in zip(net.parameters(), before, strict=True))
    assert all(p.grad is None for p in net.parameters())
    # the next, finite step goes through, from an optimiser state the dropped one left clean
    ok = net(x[1:]).pow(2).sum()
    assert gradient_step(opt, ok, net.parameters(), 1.0, finite_only=True)
    assert all(torch.isfinite(p).all() for p in net.parameters())
    assert any(not torch.equal(a, b) for a, b in zip(net.parameters(), before, strict=True))


def test_without_the_guard_the_same_step_poisons_every_weight() -> None:
    net, opt = _net_and_opt()
    x = torch.tensor([[1.0, float("nan"), 0.0], [0.5, 0.2, 0.1]])
    loss = torch.where(torch.isfinite(x).all(-1), net(x).pow(2).sum(-1), 0.0).sum()
    assert gradient_step(opt, loss, net.parameters(), 1.0)
    assert not torch.isfinite(net.weight).all()


def test_the_gradient_norm_is_clipped() -> None:
    net, opt = _net_and_opt()
    loss = 1e6 * net(torch.ones(4, 3)).sum()
    gradient_step(opt, loss, net.parameters(), 0.5)
    total = torch.sqrt(sum((p.grad**2).sum() for p in net.parameters()))
    assert abs(float(total) - 0.5) < 1e-4
