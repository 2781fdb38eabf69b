# The baseline of the paper's figure 5: hover training only, no tracking stage.
stages:
  - {name: hover, env: htamp/QuadHover-v0, promotion_threshold: 0.95, max_episodes: 1000}
