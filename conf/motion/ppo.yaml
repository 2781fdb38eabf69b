# PPO through rsl-rl-lib's OnPolicyRunner on the same batched environment.
defaults:
  - ddpg
  - _self_
algo: ppo
