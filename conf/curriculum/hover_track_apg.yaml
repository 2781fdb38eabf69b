# The default curriculum's stages for motion=apg: each tracking stage at 0.6 of APG's
# learning rates (0.003), which keeps the hover it starts from, budgets of 4,500 episodes, and
# the Euler-rate penalty uncapped and ten times DDPG's: the gradient of a window then sees
# the spin that flips a robot in a fast start (a crash itself has no gradient).
# Evidence: docs/experiments/2026-12-25-apg-fast-tracking.md.
stages:
  - {name: hover, env: htamp/QuadHover-v0, promotion_threshold: 0.95, max_episodes: 1000}
  - {name: track_1ms, env: htamp/QuadTrack-v0, promotion_threshold: 0.0, max_episodes: 4500,
     lr_scale: 0.6, shaping: &calm {rate_weight: 0.05, rate_cap: 100.0},
     speeds: [0.5, 1.0], rehearsal: 0.9, rehearse_env: htamp/QuadHover-v0}
  - {name: track_15ms, env: htamp/QuadTrack-v0, promotion_threshold: 0.0, max_episodes: 4500,
     lr_scale: 0.6, shaping: *calm,
     speeds: [1.0, 1.5], rehearsal: 0.9, rehearse_env: htamp/QuadHover-v0}
  - {name: track_2ms, env: htamp/QuadTrack-v0, promotion_threshold: 0.0, max_episodes: 4500,
     lr_scale: 0.6, shaping: *calm,
     speeds: [1.5, 2.0], rehearsal: 0.9, rehearse_env: htamp/QuadHover-v0}
  - {name: track_25ms, env: htamp/QuadTrack-v0, promotion_threshold: 0.0, max_episodes: 4500,
     lr_scale: 0.6, shaping: *calm,
     speeds: [2.0, 2.5], rehearsal: 0.9, rehearse_env: htamp/QuadHover-v0}
  - {name: track_3ms, env: htamp/QuadTrack-v0, promotion_threshold: 0.0, max_episodes: 4500,
     lr_scale: 0.6, shaping: *calm,
     speeds: [2.5, 3.0], rehearsal: 0.9, rehearse_env: htamp/QuadHover-v0}
  - {name: track_35ms, env: htamp/QuadTrack-v0, promotion_threshold: 0.0, max_episodes: 4500,
     lr_scale: 0.6, shaping: *calm,
     speeds: [3.0, 3.5], rehearsal: 0.9, rehearse_env: htamp/QuadHover-v0}
  - {name: track, env: htamp/QuadTrack-v0, promotion_threshold: 0.15, max_episodes: 30000,
     lr_scale: 0.6, shaping: *calm,
     speeds: [3.5, 4.0], rehearsal: 0.9, rehearse_env: htamp/QuadHover-v0, check_every: 300}
