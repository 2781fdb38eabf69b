"""The task and uncertainty configs: OmegaConf compatibility, validation, effective probabilities."""

from __future__ import annotations

import pytest
from omegaconf import OmegaConf

from htamp.config.task import (
    DQNConfig,
    MeasuredUncertaintyUnavailable,
    TaskConfig,
    TransitionProbabilities,
    UncertaintyConfig,
    UncertaintyKind,
)


def test_configs_are_structured_config_compatible():
    task = OmegaConf.structured(TaskConfig)
    assert task.dqn.hidden_sizes == [16, 16, 16] and task.horizon == 60 and task.gamma == 0.99
    task.dqn.loss = "mse"  # an enum field accepts its string
    obj = OmegaConf.to_object(task)
    assert isinstance(obj, TaskConfig) and obj.dqn.loss.value == "mse"
    unc = OmegaConf.merge(OmegaConf.structured(UncertaintyConfig), {"kind": "fixed", "p_pick": 0.5})
    assert OmegaConf.to_object(unc).effective().p_pick == 0.5


def test_effective_probabilities_per_kind():
    assert UncertaintyConfig(
        kind=UncertaintyKind.none, p_pick=0.2
    ).effective() == TransitionProbabilities(1, 1, 1, 0)
    fixed = UncertaintyConfig(kind=UncertaintyKind.fixed).effective()
    assert (fixed.p_pick, fixed.p_drop, fixed.p_move, fixed.p_collision) == (0.9, 0.95, 0.95, 0.3)
    with pytest.raises(MeasuredUncertaintyUnavailable, match="PyBullet estimates"):
        UncertaintyConfig(kind=UncertaintyKind.measured).effective()
    estimate = TransitionProbabilities(0.8, 0.9, 0.99, 0.1)
    assert UncertaintyConfig(kind=UncertaintyKind.measured).effective(estimate) is estimate
    assert isinstance(MeasuredUncertaintyUnavailable("x"), NotImplementedError)


@pytest.mark.parametrize("field", ["p_pick", "p_drop", "p_move", "p_collision"])
@pytest.mark.parametrize("value", [-0.1, 1.5])
def test_probabilities_outside_the_unit_interval_are_refused(field, value):
    with pytest.raises(
        ValueError, match=rf"uncertainty\.{field} must be a probability in \[0, 1\]"
    ):
        UncertaintyConfig(kind=UncertaintyKind.fixed, **{field: value})


def test_bad_learner_settings_are_refused():
    with pytest.raises(ValueError, match="task.dqn.num_envs"):
        DQNConfig(num_envs=0)
    with pytest.raises(ValueError, match="task.dqn.tau"):
        DQNConfig(tau=0.0)
    with pytest.raises(ValueError, match="task.horizon"):
        TaskConfig(horizon=0)
