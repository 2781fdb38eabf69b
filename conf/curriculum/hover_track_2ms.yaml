# Hover anywhere in the workspace, then track a target on the 1 m circle at 1-2 m/s (the
# earlier default; the default, hover_track, goes on to 4 m/s). Each stage starts from
# its predecessor's weights and ends at its promotion threshold (a quick evaluation every
# `check_every` batched steps: hover success rate >= 0.95 without and with the 5 g
# payload; tracking RMSE <= 0.15 m at the stage's top speed) or at its episode budget,
# whichever comes first. Budgets count episodes over all parallel robots; the preset
# replaces them (curriculum.budgets).
#
# The track stage flies targets at 1-2 m/s, a quarter of its robots still hovering
# (rehearsal): in our measurements, training straight at 4 m/s on the 1 m circle (1.9 g
# of the cf2x's 2.25 g) wrecked hovering within seconds and never tracked
# (curriculum=hover_track_4ms reproduces it). Evaluation still reports 4 m/s (and 2 m/s).
# Seed 0, quick preset: 1 min 37 s (track promoted at its threshold after 15 s); RMSE at
# 2 m/s 0.061 m (hover-only 0.109 m); 4 m/s crashes (12.1 m; 11.3 m over 8 starts).
stages:
  - {name: hover, env: htamp/QuadHover-v0, promotion_threshold: 0.95, max_episodes: 1000}
  - {name: track, env: htamp/QuadTrack-v0, promotion_threshold: 0.15, max_episodes: 1100,
     speeds: [1.0, 1.5, 2.0], rehearsal: 0.25}
