"""n-step transitions: sums, discounts, flushing at episode ends, n = 1 is the plain transition."""

from __future__ import annotations

import torch

from htamp.learn.nstep import NStepAccumulator


def _push(acc: NStepAccumulator, t: int, done: bool, terminal: bool = False) -> dict:
    # one env; obs = step index, reward = 10^t so sums show which steps they hold
    obs = torch.tensor([[float(t)]])
    return acc.push(
        obs,
        obs.clone(),
        torch.tensor([10.0**t]),
        obs + 1,
        torch.tensor([terminal]),
        torch.tensor([done]),
    )


def test_one_step_is_the_plain_transition() -> None:
    acc = NStepAccumulator(1, 0.9, 1, 1, 1)
    out = _push(acc, 0, False)
    assert out["reward"].tolist() == [1.0] and torch.allclose(out["discount"], torch.tensor([0.9]))
    assert out["obs"].tolist() == [[0.0]] and out["next_obs"].tolist() == [[1.0]]


def test_window_fills_then_emits_oldest_and_flushes_at_the_end() -> None:
    g = 0.5
    acc = NStepAccumulator(3, g, 1, 1, 1)
    assert _push(acc, 0, False) == {} and _push(acc, 1, False) == {}
    out = _push(acc, 2, False)  # step 0 with rewards of steps 0, 1, 2, bootstrapping from obs 3
    assert out["obs"].tolist() == [[0.0]] and out["next_obs"].tolist() == [[3.0]]
    assert torch.allclose(out["reward"], torch.tensor([1 + g * 10 + g**2 * 100]))
    assert out["discount"].tolist() == [g**3] and out["terminal"].tolist() == [0.0]
    out = _push(
        acc, 3, True, terminal=True
    )  # a crash: steps 1, 2, 3 all end at obs 4, no bootstrap
    assert sorted(out["obs"][:, 0].tolist()) == [1.0, 2.0, 3.0]
    by_start = {
        int(o): (float(r), float(d))
        for o, r, d in zip(out["obs"][:, 0], out["reward"], out["discount"], strict=True)
    }
    assert by_start[3] == (1000.0, g)
    assert abs(by_start[2][0] - (100 + g * 1000)) < 1e-3 and by_start[2][1] == g**2
    assert abs(by_start[1][0] - (10 + g * 100 + g**2 * 1000)) < 1e-2 and by_start[1][1] == g**3
    assert out["terminal"].tolist() == [1.0, 1.0, 1.0] and (out["next_obs"] == 4).all()
    assert _push(acc, 4, False) == {}  # a fresh window after the reset


def test_parallel_envs_are_independent() -> None:
    acc = NStepAccumulator(2, 0.9, 2, 1, 1)
    obs = torch.zeros(2, 1)
    out = acc.push(
        obs, obs, torch.ones(2), obs, torch.zeros(2, dtype=torch.bool), torch.tensor([True, False])
    )
    assert out["reward"].tolist() == [1.0]  # only env 0 ended: one transition, of length 1
    out = acc.push(
        obs, obs, torch.ones(2), obs, torch.zeros(2, dtype=torch.bool), torch.tensor([False, False])
    )
    assert (
        torch.allclose(out["reward"], torch.tensor([1.9])) and len(out["obs"]) == 1
    )  # env 1's window is full now
