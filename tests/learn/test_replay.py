"""The generic replay buffer: wrap-around, aligned fields, errors."""

from __future__ import annotations

import pytest
import torch

from htamp.learn.replay import ReplayBuffer

FIELDS = {"obs": ((3,), torch.float32), "action": ((), torch.int64)}


def add_range(buf: ReplayBuffer, lo: int, hi: int) -> None:
    ids = torch.arange(lo, hi)
    buf.add(obs=ids[:, None].float().expand(-1, 3), action=ids)


def test_wraps_around_and_keeps_the_newest():
    buf = ReplayBuffer(5, FIELDS)
    add_range(buf, 0, 3)
    assert len(buf) == 3 and buf.position == 3
    add_range(buf, 3, 7)  # 7 transitions into 5 rows: 0 and 1 are overwritten
    assert len(buf) == 5 and buf.position == 2
    assert sorted(buf.storage["action"].tolist()) == [2, 3, 4, 5, 6]
    assert buf.storage["action"].tolist() == [5, 6, 2, 3, 4]


def test_a_batch_larger_than_the_capacity_keeps_its_tail():
    buf = ReplayBuffer(4, FIELDS)
    add_range(buf, 0, 1)
    add_range(buf, 1, 11)
    assert sorted(buf.storage["action"].tolist()) == [7, 8, 9, 10]
    assert len(buf) == 4 and buf.position == (1 + 10) % 4


def test_samples_keep_fields_aligned_and_only_filled_rows():
    buf = ReplayBuffer(100, FIELDS)
    add_range(buf, 10, 20)
    batch = buf.sample(500, torch.Generator().manual_seed(0))
    assert batch["obs"].shape == (500, 3) and batch["action"].shape == (500,)
    assert torch.equal(batch["obs"][:, 0].long(), batch["action"])
    assert set(batch["action"].tolist()) == set(range(10, 20))


def test_sampling_is_reproducible_with_a_generator():
    buf = ReplayBuffer(50, FIELDS)
    add_range(buf, 0, 50)
    a = buf.sample(8, torch.Generator().manual_seed(3))["action"]
    b = buf.sample(8, torch.Generator().manual_seed(3))["action"]
    assert torch.equal(a, b)


def test_errors_are_actionable():
    buf = ReplayBuffer(5, FIELDS)
    with pytest.raises(RuntimeError, match="empty"):
        buf.sample(1)
    with pytest.raises(KeyError, match="fields"):
        buf.add(obs=torch.zeros(1, 3))
    with pytest.raises(ValueError, match="leading dimension"):
        buf.add(obs=torch.zeros(2, 3), action=torch.zeros(3, dtype=torch.int64))
    with pytest.raises(ValueError, match="capacity"):
        ReplayBuffer(0, FIELDS)
