"""Learning algorithms (DQN, replay; DDPG/TD3 and PPO glue): typed configs and tensors in, no tracking."""
