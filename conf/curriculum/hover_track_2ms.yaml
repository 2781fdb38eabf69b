# Hover anywhere, then track a target on the 1 m circle at 1-2 m/s, a quarter of the
# robots still hovering (the default before hover_track, which goes on to 4 m/s). Each
# stage starts from its predecessor's weights and ends at its promotion threshold or
# its episode budget; measured: docs/experiments/2026-12-13-default-curriculum.md.
stages:
  - {name: hover, env: htamp/QuadHover-v0, promotion_threshold: 0.95, max_episodes: 1000}
  - {name: track, env: htamp/QuadTrack-v0, promotion_threshold: 0.15, max_episodes: 1100,
     speeds: [1.0, 1.5, 2.0], rehearsal: 0.25}
