# The paper's curriculum: hover anywhere in the workspace, then track a 4 m/s circle.
# Each stage starts from its predecessor's weights and ends at the promotion threshold
# (evaluation score) or at its episode budget, whichever comes first.
stages:
  - {name: hover, env: htamp/QuadHover-v0, promotion_threshold: 0.95, max_episodes: 1000}
  - {name: track, env: htamp/QuadTrack-v0, promotion_threshold: 0.15, max_episodes: 1100}
