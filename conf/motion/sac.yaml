# SAC through rsl-rl-lib 6's OffPolicyRunner on the same batched environment (settings:
# motion.sac.*, sized for a CPU; see htamp.config.motion.SACConfig).
defaults:
  - ddpg
  - _self_
algo: sac
