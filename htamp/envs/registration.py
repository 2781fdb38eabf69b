"""The gymnasium ids of htamp's environments, registered on ``import htamp``.

So ``import htamp; gym.make("htamp/QuadHover-v0")`` works, and so does gymnasium's own
``gym.make("htamp:htamp/QuadHover-v0")`` (it imports ``htamp`` first). Entry points are
strings: registering imports neither torch nor PyBullet.
"""

from __future__ import annotations

#: Environment id -> entry point.
ENVS = {
    "htamp/Task-v0": "htamp.envs.task_env:TaskEnv",
    "htamp/QuadHover-v0": "htamp.envs.motion:QuadHover",
    "htamp/QuadTrack-v0": "htamp.envs.motion:QuadTrack",
}


def register_envs() -> None:
    """Register every id of :data:`ENVS` with gymnasium (once; calling again is a no-op)."""
    import gymnasium as gym

    for env_id, entry_point in ENVS.items():
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point=entry_point)
