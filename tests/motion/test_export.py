"""The exported policy formats agree with the torch actor they come from."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from torch import nn

from htamp.learn.policy import MotionPolicy, build_actor, load_policy
from htamp.motion import export_check as check
from htamp.motion.export import c_header, onnx_model, policy_layers
from htamp.motion.pretrained import PACKAGED_POLICY


def _torch(policy: MotionPolicy, x: np.ndarray) -> np.ndarray:
    with torch.no_grad():
        return policy.actor(torch.from_numpy(x)).numpy()


def _policies() -> dict[str, MotionPolicy]:
    torch.manual_seed(0)
    return {
        "shipped (tanh, 2x128)": load_policy(PACKAGED_POLICY),
        "PPO-like clip head, 2x64": MotionPolicy.from_actor(
            build_actor(12, 4, [64, 64], [1.0] * 6 + [0.2] * 6, 1.0, "clip"), "ppo"
        ),
        "15 inputs, no input clip": MotionPolicy.from_actor(
            build_actor(15, 4, [32], [1.0] * 12 + [10.0] * 3, 0.0), "ddpg"
        ),
        "analytic policy gradients, 2x64": _apg_policy(),
    }


def _apg_policy() -> MotionPolicy:
    from htamp.config.learners import APGConfig
    from htamp.learn.apg import APGLearner

    learner = APGLearner(APGConfig(), 15, [64, 64], [64, 64], [0.5] * 12 + [30.0] * 3, 1.0, 0.3)
    return learner.policy({"stage": "hover"})


@pytest.mark.parametrize("name", list(_policies()))
def test_onnx_and_numpy_layers_match_torch(name: str) -> None:
    policy = _policies()[name]
    layers = policy_layers(policy)
    x = check.random_error_states(1000, layers.inputs, seed=1)
    expected = _torch(policy, x)
    assert check.max_error(layers.forward(x), expected) <= check.TOLERANCE
    assert (
        check.max_error(check.onnx_outputs(onnx_model(layers, {"k": "v"}), x), expected)
        <= check.TOLERANCE
    )
    assert np.abs(expected).max() <= 1.0 and expected.std() > 1e-3  # not a constant output


@pytest.mark.skipif(check.compiler() is None, reason="no C compiler")
@pytest.mark.parametrize("name", list(_policies()))
def test_c_header_compiles_and_matches_torch(name: str) -> None:
    policy = _policies()[name]
    layers = policy_layers(policy)
    x = check.random_error_states(1000, layers.inputs, seed=2)
    out, us = check.c_outputs(c_header(layers, ["a note", "", "units: m, rad"]), x, calls=20_000)
    assert check.max_error(out, _torch(policy, x)) <= check.TOLERANCE
    assert 0 < us < 10_000


def test_the_metadata_travels_with_the_onnx_model() -> None:
    model = onnx_model(policy_layers(load_policy(PACKAGED_POLICY)), {"action_mapping": "rpm = ..."})
    assert {p.key: p.value for p in model.metadata_props} == {"action_mapping": "rpm = ..."}


def test_an_actor_of_another_shape_is_refused() -> None:
    actor = nn.Sequential(nn.Linear(12, 8), nn.ELU(), nn.Linear(8, 4), nn.Tanh())
    with pytest.raises(ValueError, match="ELU"):
        policy_layers(MotionPolicy(actor, {"obs_dim": 12}))


@pytest.mark.skipif(check.compiler() is None, reason="no C compiler")
def test_the_header_flies_the_torch_policys_flights() -> None:
    from htamp.config.motion import MotionEvalConfig
    from htamp.config.motion_env import MotionEnvConfig
    from htamp.config.robot import RobotConfig
    from htamp.config.sim import SimConfig
    from htamp.motion.header_actor import header_policy
    from htamp.motion.report import baseline_metrics

    shipped = load_policy(PACKAGED_POLICY)
    flown = header_policy(shipped)
    x = torch.from_numpy(check.random_error_states(500, 15, seed=3))
    assert check.max_error(flown(x).numpy(), shipped(x).numpy()) <= check.TOLERANCE
    env = MotionEnvConfig(**{"observation": shipped.observation})
    cfg = MotionEvalConfig(hover_episodes=16, track_phases=2, extra_track_speeds=[])
    robot, sim = RobotConfig(), SimConfig()
    in_torch = baseline_metrics(shipped, env, robot, sim, cfg, "")
    in_c = baseline_metrics(flown, env, robot, sim, cfg, "")
    assert in_torch["hover/eval/success_rate"] > 0.5  # real flights, not crashes
    for key, value in in_torch.items():  # the same flights to the printed digit
        assert f"{in_c[key]:.4g}" == f"{value:.4g}", key
    with pytest.raises(ValueError, match=r"takes \(N, 15\) states"):
        flown.actor(torch.zeros(2, 12))
