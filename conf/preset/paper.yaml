# @package _global_
# The paper's budgets: 1000 hover and 1100 tracking episodes (figure 4).
preset:
  name: paper
curriculum:
  stages:
    - {name: hover, env: htamp/QuadHover-v0, promotion_threshold: 0.95, max_episodes: 1000}
    - {name: track, env: htamp/QuadTrack-v0, promotion_threshold: 0.15, max_episodes: 1100}
