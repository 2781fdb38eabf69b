"""Atomic writes: a write that fails part-way leaves the old file and no temporary behind."""

from __future__ import annotations

import json

import pytest
import torch

from htamp import atomic


class _Unpicklable:
    def __reduce__(self):
        raise RuntimeError("disk full")  # fails after torch.save has begun writing


def test_failed_write_keeps_previous_file(tmp_path):
    target = tmp_path / "summary.json"
    atomic.write_json(target, {"a": 1})
    with pytest.raises(RuntimeError, match="disk full"), atomic.atomic_path(target) as tmp:
        tmp.write_text('{"a": 2, "trunc')
        raise RuntimeError("disk full")
    assert json.loads(target.read_text()) == {"a": 1}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["summary.json"]


def test_failed_torch_save_leaves_nothing(tmp_path):
    target = tmp_path / "sub" / "policy.pt"
    with pytest.raises(RuntimeError, match="disk full"):
        atomic.torch_save({"w": torch.zeros(1000), "bad": _Unpicklable()}, target)
    assert not target.exists()  # nothing written, not even the temporary file
    assert not target.parent.exists() or list(target.parent.iterdir()) == []
    atomic.torch_save({"w": torch.ones(3)}, target)
    assert torch.load(target, weights_only=True)["w"].sum() == 3


def test_temporary_keeps_suffix(tmp_path):
    tmp = atomic.temporary_beside(tmp_path / "mission_video.mp4")
    assert tmp.suffix == ".mp4" and tmp.name.startswith(".") and tmp.parent == tmp_path
