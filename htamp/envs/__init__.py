"""Environments: the motion envs and the task-level MMDP env, registered with gymnasium."""

import gymnasium as gym

gym.register(id="htamp/Task-v0", entry_point="htamp.envs.task_env:TaskEnv")
gym.register(id="htamp/QuadHover-v0", entry_point="htamp.envs.motion:QuadHover")
gym.register(id="htamp/QuadTrack-v0", entry_point="htamp.envs.motion:QuadTrack")
