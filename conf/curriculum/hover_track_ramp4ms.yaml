# @package _global_
# Hover, then the target speed ramped 0.5 -> 4 m/s in half-m/s steps (one short track
# stage each, 90 % of the robots hovering all along: rehearse_env), then a long stage at
# 3.5-4 m/s judged at 4 m/s; with the motion settings of hover_track_ramp and 128x128
# networks. Measured (`htamp stages=[motion] curriculum=hover_track_ramp4ms
# curriculum.budgets.track=40000`, seed 0): 4 min 56 s; PyBullet hover 1.00, 1.00 with
# 5 g; 4 m/s RMSE 0.257 m, no crash (hover-only 22.1 m); 0.091 m at 2 m/s. Against a
# level target (motion.env.track.attitude_reference=false) the same run reached only
# 1.36 m at 4 m/s, with a crash in the lap.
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
