# The default curriculum's stages for motion=apg: each tracking stage at a tenth of APG's
# learning rates, which hold the hover the stage starts from, and budgets of about 30 of
# its windows (docs/experiments/2026-12-24-apg-window-cost.md).
stages:
  - {name: hover, env: htamp/QuadHover-v0, promotion_threshold: 0.95, max_episodes: 1000}
  - {name: track_1ms, env: htamp/QuadTrack-v0, promotion_threshold: 0.0, max_episodes: 4500, lr_scale: 0.1,
     speeds: [0.5, 1.0], rehearsal: 0.9, rehearse_env: htamp/QuadHover-v0}
  - {name: track_15ms, env: htamp/QuadTrack-v0, promotion_threshold: 0.0, max_episodes: 4500, lr_scale: 0.1,
     speeds: [1.0, 1.5], rehearsal: 0.9, rehearse_env: htamp/QuadHover-v0}
  - {name: track_2ms, env: htamp/QuadTrack-v0, promotion_threshold: 0.0, max_episodes: 4500, lr_scale: 0.1,
     speeds: [1.5, 2.0], rehearsal: 0.9, rehearse_env: htamp/QuadHover-v0}
  - {name: track_25ms, env: htamp/QuadTrack-v0, promotion_threshold: 0.0, max_episodes: 4500, lr_scale: 0.1,
     speeds: [2.0, 2.5], rehearsal: 0.9, rehearse_env: htamp/QuadHover-v0}
  - {name: track_3ms, env: htamp/QuadTrack-v0, promotion_threshold: 0.0, max_episodes: 4500, lr_scale: 0.1,
     speeds: [2.5, 3.0], rehearsal: 0.9, rehearse_env: htamp/QuadHover-v0}
  - {name: track_35ms, env: htamp/QuadTrack-v0, promotion_threshold: 0.0, max_episodes: 4500, lr_scale: 0.1,
     speeds: [3.0, 3.5], rehearsal: 0.9, rehearse_env: htamp/QuadHover-v0}
  - {name: track, env: htamp/QuadTrack-v0, promotion_threshold: 0.15, max_episodes: 30000, lr_scale: 0.1,
     speeds: [3.5, 4.0], rehearsal: 0.9, rehearse_env: htamp/QuadHover-v0, check_every: 300}
