# Hover, then three track stages ramping the target speed up to 2 m/s, 75 % of the
# robots hovering all along (every ramp stage rehearses hovering); the last stage is
# named `track` and judged at its top speed; measured (with 2 x 64 networks, no error
# integral, 5 s track episodes): docs/experiments/2026-12-13-default-curriculum.md.
stages:
  - {name: hover, env: htamp/QuadHover-v0, promotion_threshold: 0.95, max_episodes: 1000}
  - {name: track_1ms, env: htamp/QuadTrack-v0, promotion_threshold: 0.0, max_episodes: 3000,
     speeds: [0.5, 1.0], rehearsal: 0.75, rehearse_env: htamp/QuadHover-v0}
  - {name: track_15ms, env: htamp/QuadTrack-v0, promotion_threshold: 0.0, max_episodes: 3000,
     speeds: [1.0, 1.5], rehearsal: 0.75, rehearse_env: htamp/QuadHover-v0}
  - {name: track, env: htamp/QuadTrack-v0, promotion_threshold: 0.15, max_episodes: 6000,
     speeds: [1.5, 2.0], rehearsal: 0.75, rehearse_env: htamp/QuadHover-v0}
