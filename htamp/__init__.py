"""htamp: hierarchical task and motion planning with deep reinforcement learning."""

__version__ = "0.1.0"
