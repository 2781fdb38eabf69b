"""gymnasium's conventions: the environments exist after ``import htamp``, and through
``gym.make("htamp:<id>")`` alone, each in a fresh interpreter."""

from __future__ import annotations

import pytest

from htamp.envs.registration import ENVS

# What a stable-baselines3 user does: make the env by id only, check it, reset and step it.
USE = """
from gymnasium.utils.env_checker import check_env
env = gym.make({spec!r})
check_env(env.unwrapped, skip_render_check=True)
obs, info = env.reset(seed=0)
assert env.observation_space.contains(obs)
for _ in range(5):
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    assert env.observation_space.contains(obs) and isinstance(float(reward), float)
print("ok", env.spec.id)
"""


@pytest.mark.parametrize("env_id", ["htamp/QuadHover-v0", "htamp/QuadTrack-v0"])
def test_gym_make_after_import_htamp(env_id: str, python_run) -> None:
    out = python_run("import htamp\nimport gymnasium as gym\n" + USE.format(spec=env_id))
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["ok", env_id]


def test_gym_make_with_the_module_prefix_alone(python_run) -> None:
    out = python_run("import gymnasium as gym\n" + USE.format(spec="htamp:htamp/QuadHover-v0"))
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["ok", "htamp/QuadHover-v0"]


def test_without_htamp_the_ids_are_unknown(python_run) -> None:
    # the check above could pass for the wrong reason if gymnasium knew the ids itself
    out = python_run(f"import gymnasium as gym\nprint(sorted(set(gym.registry) & {set(ENVS)!r}))")
    assert out.stdout.strip() == "[]"
