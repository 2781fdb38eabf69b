# @package _global_
# Hover, then tracking with the target speed ramped up over three track stages, 75 % of
# the robots hovering all along (rehearse_env: every ramp stage rehearses hovering, not
# its predecessor's circle). Each stage starts from the previous one's weights; the last
# is named `track` (what the presets' budgets and the reports address) and is judged at
# its top speed. This file also sets the motion settings it was measured with: a 1.25 m
# circle (4 m/s needs 1.64 g instead of 1.91 g), angle and velocity inputs scaled 0.5 and
# 0.2 (at 1.0 and 0.5 they stop growing at 57 deg and 2 m/s, short of what fast circles
# need) and a precision reward term.
# Measured against a level target (`htamp stages=[motion] curriculum=hover_track_ramp
# motion.env.track.attitude_reference=false`, seed 0, quick preset): 2 min 24-47 s;
# PyBullet hover success 1.00, 0.99 with 5 g; RMSE at 2 m/s 0.30 m (two robots 0.29 m) vs
# 0.40 m for hover_track_2ms; 4 m/s crashes. With 75 % hovering,
# policies lost hovering above about 2.5 m/s, so this ramp stops at 2 m/s;
# hover_track (the default) goes on to 4 m/s with 90 %.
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
