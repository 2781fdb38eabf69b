"""htamp: hierarchical task and motion planning with deep reinforcement learning.

Importing it registers the gymnasium environments (``htamp/QuadHover-v0``,
``htamp/QuadTrack-v0``, ``htamp/Task-v0``).
"""

from htamp.envs.registration import register_envs

__version__ = "0.1.0"

register_envs()
