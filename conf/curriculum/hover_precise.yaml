# Hover, then a fine-tuning stage at a fifth of the exploration noise, promoted on the
# hover's final error (the mean distance to the target at the episode end, the larger
# of without and with the 5 g payload) and handing on its most precise check.
stages:
  - {name: hover, env: htamp/QuadHover-v0, promotion_threshold: 0.95, max_episodes: 1000}
  - {name: hover_fine, env: htamp/QuadHover-v0, promotion_threshold: 0.01, max_episodes: 20000,
     metric: hover_error_m, noise_sigma: 0.01, check_every: 200}
