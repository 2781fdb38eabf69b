# The default curriculum (paper section IV-B): hover anywhere, then track the circle up
# to 4 m/s through half-m/s ramp stages, 90 % of the robots rehearsing hover so that
# tracking does not erase it. Each stage starts from its predecessor's weights and ends
# at its promotion threshold or its episode budget (episodes over all robots; the preset
# replaces them). It trains with the motion group's settings (htamp.config.motion);
# evidence for both: docs/experiments/2026-12-13-default-curriculum.md.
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
  - {name: track, env: htamp/QuadTrack-v0, promotion_threshold: 0.15, max_episodes: 30000,
     speeds: [3.5, 4.0], rehearsal: 0.9, rehearse_env: htamp/QuadHover-v0, check_every: 300}
