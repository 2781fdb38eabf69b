"""The pieces of the update by hand (``motion.off_policy.update=fused``); its whole
update against autograd's is tests/learn/test_ddpg.py's."""

from __future__ import annotations

import copy

import pytest
import torch
from torch import nn

from htamp.config.off_policy import OffPolicyConfig
from htamp.learn.actor_critic import ActorCritic
from htamp.learn.fused_update import Dense, adam_step


def test_dense_takes_the_learners_networks_and_refuses_other_activations() -> None:
    learner = ActorCritic(12, 4, [32, 16], [8], OffPolicyConfig(), obs_scale=[0.5] * 12)
    assert [w.shape for w, _ in Dense.of(learner.actor).layers] == [(32, 12), (16, 32), (4, 16)]
    assert [w.shape for w, _ in Dense.of(learner.critics[0]).layers] == [(8, 16), (1, 8)]
    with pytest.raises(ValueError, match="not a Linear/ReLU MLP"):
        Dense.of(nn.Sequential(nn.Linear(2, 3), nn.Sigmoid(), nn.Linear(3, 1)))


def test_dense_backward_is_autograds() -> None:
    torch.manual_seed(0)
    net = nn.Sequential(nn.Linear(5, 7), nn.ReLU(), nn.Linear(7, 3))
    x = torch.randn(9, 5, requires_grad=True)
    weights = torch.randn(9, 3)
    (net(x) * weights).sum().backward()
    expected = [p.grad.clone() for p in net.parameters()]  # type: ignore[union-attr]
    dense = Dense.of(net)
    with torch.no_grad():
        out, inputs = dense.forward(x.detach())
        grad_in = dense.backward(inputs, weights, to_input=True)
    assert torch.allclose(out, net(x).detach())
    assert all(torch.allclose(p.grad, e) for p, e in zip(net.parameters(), expected, strict=True))  # type: ignore[arg-type]
    assert grad_in is not None and torch.allclose(grad_in, x.grad)  # type: ignore[arg-type]


def test_the_direct_adam_step_is_the_optimisers_to_the_bit_and_follows_a_loaded_state() -> None:
    def make() -> tuple[nn.Linear, torch.optim.Adam]:
        torch.manual_seed(0)
        layer = nn.Linear(4, 3)
        return layer, torch.optim.Adam(layer.parameters(), lr=0.01, fused=True)

    (a, opt_a), (b, opt_b) = make(), make()
    grads = [torch.randn(3, 4) for _ in range(6)]
    for i, g in enumerate(grads):
        for layer in (a, b):
            layer.weight.grad, layer.bias.grad = g, g[:, 0].clone()
        opt_a.step()
        adam_step(opt_b)
        if i == 2:  # a resume replaces the optimiser's state tensors
            opt_b.load_state_dict(copy.deepcopy(opt_a.state_dict()))
    assert torch.equal(a.weight, b.weight) and torch.equal(a.bias, b.bias)
    assert opt_a.state_dict()["state"][0]["step"] == opt_b.state_dict()["state"][0]["step"] == 6
