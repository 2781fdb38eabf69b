# @package _global_
# Hover, then the target speed ramped 0.5 -> 4 m/s in half-m/s steps (one short track
# stage each, 90 % of the robots hovering all along: rehearse_env), then a long stage at
# 3.5-4 m/s judged at 4 m/s; with the motion settings of hover_track_ramp and 128x128
# networks. Measured (`htamp stages=[motion] curriculum=hover_track_ramp4ms
# curriculum.budgets.track=40000`, seed 0): 4 min 49 s; hovering survives (PyBullet 0.99,
# 0.99 with 5 g) but 4 m/s tracking stays at 1.36 m RMSE with a crash during the lap
# (hover-only 19.9 m), far from 0.15 m.
curriculum:
  stages:
    - {name: hover, env: htamp/QuadHover-v0, promotion_threshold: 0.95, max_episodes: 1000}
    - {name: track_1ms, env: htamp/QuadTrack-v0, promotion_threshold: 0.0, max_episodes: 2000,
       speeds: [0.5, 1.0], rehearsal: 0.9, rehearse_env: htamp/QuadHover-v0}
    - {name: track_15ms, env: htamp/QuadTrack-v0, promotion_threshold: 0.0, max_episodes: 2000,
       speeds: [1.0, 1.5], rehearsal: 0.9, rehearse_env: htamp/QuadHover-v0}
    - {name: track_2ms, env: htamp/QuadTrack-v0, promotion_threshold: 0.0, max_episodes: 2000,
       speeds: [1.5, 2.0], rehearsal: 0.9, rehearse_env: htamp/QuadHover-v0}
    - {name: track_25ms, env: htamp/QuadTrack-v0, promotion_threshold: 0.0, max_episodes: 2000,
       speeds: [2.0, 2.5], rehearsal: 0.9, rehearse_env: htamp/QuadHover-v0}
    - {name: track_3ms, env: htamp/QuadTrack-v0, promotion_threshold: 0.0, max_episodes: 2000,
       speeds: [2.5, 3.0], rehearsal: 0.9, rehearse_env: htamp/QuadHover-v0}
    - {name: track_35ms, env: htamp/QuadTrack-v0, promotion_threshold: 0.0, max_episodes: 2000,
       speeds: [3.0, 3.5], rehearsal: 0.9, rehearse_env: htamp/QuadHover-v0}
    - {name: track, env: htamp/QuadTrack-v0, promotion_threshold: 0.15, max_episodes: 40000,
       speeds: [3.5, 4.0], rehearsal: 0.9, rehearse_env: htamp/QuadHover-v0, check_every: 300}
motion:
  actor_hidden: [128, 128]
  critic_hidden: [128, 128]
  obs_scale: [1, 1, 1, 0.5, 0.5, 0.5, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2]
  env:
    track: {radius: 1.25}
    reward: {precision_weight: 1.0}
