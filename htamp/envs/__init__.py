"""Environments: the motion envs and the task-level MMDP env, registered with gymnasium
(:mod:`htamp.envs.registration`, on ``import htamp``)."""
