# @package _global_
# Hover, then three track stages ramping the target speed up to 2 m/s, 75 % of the
# robots hovering all along (every ramp stage rehearses hovering); the last stage is
# named `track` and judged at its top speed. It sets the motion settings it was measured
# with (1.25 m circle, input scaling, precision reward); measured:
# docs/experiments/2026-12-13-default-curriculum.md.
curriculum:
  stages:
    - {name: hover, env: htamp/QuadHover-v0, promotion_threshold: 0.95, max_episodes: 1000}
    - {name: track_1ms, env: htamp/QuadTrack-v0, promotion_threshold: 0.0, max_episodes: 3000,
       speeds: [0.5, 1.0], rehearsal: 0.75, rehearse_env: htamp/QuadHover-v0}
    - {name: track_15ms, env: htamp/QuadTrack-v0, promotion_threshold: 0.0, max_episodes: 3000,
       speeds: [1.0, 1.5], rehearsal: 0.75, rehearse_env: htamp/QuadHover-v0}
    - {name: track, env: htamp/QuadTrack-v0, promotion_threshold: 0.15, max_episodes: 6000,
       speeds: [1.5, 2.0], rehearsal: 0.75, rehearse_env: htamp/QuadHover-v0}
motion:
  obs_scale: [1, 1, 1, 0.5, 0.5, 0.5, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2]
  env:
    track: {radius: 1.25}
    reward: {precision_weight: 1.0}
