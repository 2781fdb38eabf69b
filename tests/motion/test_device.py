"""``motion.device``: the training simulator and every learner's tensors on one device,
the policies they hand on on the CPU."""

from __future__ import annotations

import pytest
import torch
from omegaconf import OmegaConf

from htamp.config.motion import MotionConfig
from htamp.config.robot import RobotConfig
from htamp.config.sim import SimConfig
from htamp.learn.callback import StopWhen
from htamp.motion.train import build_learner
from htamp.motion.training_env import make_training_env, stage_env_config
from htamp.pipeline.checks import check_device
from htamp.pipeline.context import UserError

ROBOTS, STEPS = 16, 32


def _motion(algo: str, device: str) -> MotionConfig:
    base = OmegaConf.structured(MotionConfig)
    small = {
        "algo": algo,
        "device": device,
        "num_envs": ROBOTS,
        "actor_hidden": [16, 16],
        "critic_hidden": [16, 16],
        "progress": False,
        "off_policy": {"learning_starts": 4 * ROBOTS, "batch_size": 32},
        "apg": {"horizon": 8},
        "sac": {"learning_starts": 4 * ROBOTS},
    }
    return OmegaConf.to_object(OmegaConf.merge(base, small))  # type: ignore[return-value]


def _train(algo: str, device: str):
    motion = _motion(algo, device)
    env = make_training_env(
        motion, stage_env_config(motion.env, "htamp/QuadHover-v0"), RobotConfig(), SimConfig()
    )
    learner = build_learner(motion, seed=3)
    before = learner.policy().actor.state_dict()
    learner.train(
        env, max_episodes=10**6, callback=StopWhen(lambda _: True), check_every=STEPS, seed=3
    )
    return env, learner, before


def _tensors(learner) -> list[torch.Tensor]:
    owner = getattr(learner, "agent", learner)
    names = ("actor", "critics", "value", "_mlp")  # _mlp: the rsl-rl actor's network
    nets = [getattr(owner, name) for name in names if getattr(owner, name, None) is not None]
    assert nets
    return [t for net in nets for t in net.state_dict().values()]


@pytest.mark.parametrize("algo", ["ddpg", "td3", "apg", "ppo", "sac"])
def test_training_runs_on_the_device_and_hands_on_a_cpu_policy(algo, device) -> None:
    env, learner, before = _train(algo, device)
    where = torch.device(device)
    assert env.get_observations()["policy"].device.type == where.type
    assert all(t.device.type == where.type for t in _tensors(learner))
    policy = learner.policy()
    after = policy.actor.state_dict()
    assert all(t.device.type == "cpu" for t in after.values())
    assert any(not torch.equal(after[k], before[k]) for k in after)  # it learned something
    # Seeded: the same run again gives the same weights bit for bit.
    _, again, _ = _train(algo, device)
    assert all(torch.equal(v, again.policy().actor.state_dict()[k]) for k, v in after.items())


def test_a_device_that_is_not_there_is_refused_in_one_line() -> None:
    with pytest.raises(ValueError, match=r"motion.device must be cpu, cuda"):
        MotionConfig(device="gpu0")
    if not torch.cuda.is_available():
        with pytest.raises(UserError, match=r"motion.device: cuda:1 is not available"):
            check_device("cuda:1")
