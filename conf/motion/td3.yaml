# TD3: DDPG with twin critics, target smoothing and delayed actor updates.
defaults:
  - ddpg
  - _self_
algo: td3
