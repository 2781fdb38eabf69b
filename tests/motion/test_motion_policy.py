"""Policy files: round trip, input scaling inside, stages, clear errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch

from htamp.config.motion import MotionConfig
from htamp.learn.actor_critic import ActorCritic
from htamp.learn.policy import MotionPolicy, load_policy
from htamp.motion.pretrained import resolve_pretrained


def _policy(seed: int = 0) -> tuple[MotionPolicy, ActorCritic]:
    torch.manual_seed(seed)
    m = MotionConfig()
    agent = ActorCritic(
        12, 4, m.actor_hidden, m.critic_hidden, m.off_policy, m.algo, m.obs_scale, m.obs_clip
    )
    for p in agent.actor.parameters():  # make the last layer matter
        p.data.normal_()
    return MotionPolicy.from_actor(agent.actor, "ddpg", meta={"note": "test"}), agent


def test_round_trip_keeps_actions_scaling_and_stages(tmp_path: Path) -> None:
    policy, agent = _policy()
    other, _ = _policy(1)
    policy = policy.with_stages({"hover": other})
    path = policy.save(tmp_path / "p.pt")
    loaded = load_policy(path)
    obs = torch.randn(6, 12) * 3
    assert torch.equal(loaded(obs), agent.act(obs)) and torch.equal(loaded(obs), policy(obs))
    assert np.allclose(loaded(obs.double().numpy()), agent.act(obs).numpy(), atol=1e-6)
    assert torch.equal(loaded.stage("hover")(obs), other(obs))
    assert loaded.meta["note"] == "test" and loaded.spec["obs_clip"] == 1.0
    # the input scaling is part of the file: clipping makes far targets look 1 m away
    far, near = torch.zeros(1, 12), torch.zeros(1, 12)
    far[0, 0], near[0, 0] = 30.0, 1.0
    assert torch.equal(loaded(far), loaded(near))
    with pytest.raises(KeyError, match="no curriculum stage 'track'"):
        loaded.stage("track")
    assert resolve_pretrained(str(path))[0](obs).equal(loaded(obs))


def test_errors_name_the_problem(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError, match="does not exist"):
        load_policy(tmp_path / "missing.pt")
    (tmp_path / "junk.pt").write_text("not a checkpoint")
    with pytest.raises(ValueError, match="not a readable motion policy"):
        load_policy(tmp_path / "junk.pt")
    torch.save({"weights": 1}, tmp_path / "other.pt")
    with pytest.raises(ValueError, match="not an htamp motion policy"):
        load_policy(tmp_path / "other.pt")


def _tampered(tmp_path: Path, edit) -> Path:
    from htamp.motion.pretrained import PACKAGED_POLICY

    data = torch.load(PACKAGED_POLICY, weights_only=True)
    edit(data)
    path = tmp_path / "tampered.pt"
    torch.save(data, path)
    return path


def test_oversized_or_mismatched_policy_files_are_refused_before_building(
    tmp_path: Path, htamp
) -> None:
    from htamp.learn.policy import load_policy

    huge = _tampered(tmp_path, lambda d: d.update(hidden=[60000, 60000]))
    with pytest.raises(ValueError, match="hidden layers of 1..4096 units"):
        load_policy(huge)
    wrong = _tampered(tmp_path, lambda d: d.update(hidden=[64, 64]))
    with pytest.raises(ValueError, match="do not match the architecture"):
        load_policy(wrong)
    proc = htamp("stages=[task,mission]", f"motion.pretrained={wrong}", "dry_run=true")
    assert proc.returncode == 2
    (line,) = [x for x in proc.stderr.splitlines() if x.strip()]
    assert "motion.pretrained" in line and "tampered.pt" in line and "Traceback" not in proc.stderr


def _set_weight(value: float, key: str = "3.weight", stage: str | None = None):
    def edit(data: dict) -> None:
        state = data["actor"] if stage is None else data["stages"][stage]
        state[key][0, 0] = value

    return edit


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (_set_weight(float("nan")), r"actor tensor '3.weight' holds values that are not finite"),
        (
            _set_weight(float("inf"), stage="track_2ms"),
            r"stage 'track_2ms' tensor '3.weight' holds values that are not finite",
        ),
        (lambda d: d["obs_scale"].__setitem__(4, 0.0), r"obs_scale needs 15 finite non-zero"),
        (lambda d: d["obs_scale"].__setitem__(0, float("nan")), r"obs_scale needs 15 finite"),
        (lambda d: d["actor"]["0.scale"].zero_(), r"'0.scale' is not the obs_scale"),
        (lambda d: d.update(obs_clip=-1.0), r"obs_clip must be a finite number >= 0"),
        (lambda d: d.update(output="linear"), r"output 'linear'.*\[-1, 1\]"),
    ],
    ids=["nan weight", "inf in a stage", "zero scale", "nan scale", "scale buffer", "clip", "head"],
)
def test_policies_that_cannot_fly_are_refused_when_read(tmp_path: Path, edit, message) -> None:
    path = _tampered(tmp_path, edit)
    with pytest.raises(ValueError, match=message) as caught:
        load_policy(path)
    assert str(path) in str(caught.value) and "\n" not in str(caught.value)


def test_a_policy_that_cannot_fly_fails_the_dry_run_in_one_line(tmp_path: Path, htamp) -> None:
    path = _tampered(tmp_path, _set_weight(float("nan")))
    proc = htamp("stages=[task,mission]", f"motion.pretrained={path}", "dry_run=true")
    assert proc.returncode == 2
    (line,) = [x for x in proc.stderr.splitlines() if x.strip()]
    assert "motion.pretrained" in line and "not finite" in line and str(path) in line
