# @package _global_
# The default curriculum (paper section IV-B): hover anywhere in the workspace, then
# track a target on the circle up to 4 m/s. Each stage starts from its predecessor's
# weights and ends at its promotion threshold (a quick evaluation every `check_every`
# batched steps: hover success rate >= 0.95 without and with the 5 g payload; tracking
# RMSE <= 0.15 m at the stage's top speed, while hovering still passes) or at its episode
# budget, whichever comes first. Budgets count episodes over all parallel robots; the
# preset replaces them (curriculum.budgets).
#
# The target speed is ramped 0.5 -> 4 m/s in half-m/s steps (one short stage each), then
# a long stage at 3.5-4 m/s is judged at 4 m/s (named `track`: what the presets' budgets
# and the reports address). 90 % of the robots keep hovering all along (rehearse_env):
# with 50 % or 75 % hovering was lost within the first checks at 4 m/s. Straight to
# 4 m/s (curriculum=hover_track_4ms) wrecks hovering and never tracks.
#
# The file also sets the motion settings the curriculum was measured with: a 1.25 m
# circle (4 m/s needs 1.64 g of the cf2x's 2.25 g, against 1.91 g on a 1 m circle);
# the circle's thrust fed forward to the rotors (without it the error state cannot tell
# a robot that is tilted on the circle from one that is level, and the policy has to
# keep an error to find the extra thrust); angle and velocity inputs scaled 0.5 and 0.2
# (at 1.0 and 0.5 they stop growing at 57 deg and 2 m/s); a precision reward term; and
# actor and critic of two 128-unit layers (the paper's 64: 0.41 m instead of 0.26 m at
# 4 m/s without the feedforward, docs/motion.md).
#
# The state carries the position-error integral (three inputs beyond the paper's 12-D
# error state, clipped at +-0.03 m s, zeroed with each episode): over seeds 0-4 it halves
# the 4 m/s error of the 12-D state (median 0.131 m against 0.252 m) and brings the raw
# policy's hover within 1.4 cm (median; 3.7 cm without), so missions pick without the
# reference trim (docs/motion_experiments.md). motion.env.observation.integral_limit=0
# trains on the paper's 12-D state.
#
# Track episodes last 2.5 s (the evaluation keeps its own length): the robot starts at
# rest behind a target that already moves, and most of a good policy's error is that
# first second's catch-up, so shorter episodes train it twice as often. The checks judge,
# and the stages hand on, a slow average of the actor (Polyak 0.001 per update): the
# online actor's checks swing between 0.2 and 10 m at 4 m/s. Over seeds 0-9, against
# 5 s episodes and the online actor: 8-start RMSE median 0.168 m against 0.243 m (worst
# seed 0.220 m against 0.810 m), angle 0 median 0.151 m against 0.159 m, raw hover
# error 1.39 cm against 1.84 cm (docs/motion_experiments.md).
#
# The learning rates stay motion.off_policy's defaults. At 3.3 times them (actor 1e-3,
# critic 3.33e-3) the hover stage is twice as fast (59-71 s against 91-143 s) and a run
# a quarter shorter, but over seeds 0-9 tracking is less robust: angle 0 worst seed
# 0.552 m against 0.198 m, 8 starts worst 0.298 m against 0.220 m, worse on most of the
# held-out seeds 5-9 (docs/motion_experiments.md). Add `motion.off_policy.actor_lr=1e-3
# motion.off_policy.critic_lr=3.33e-3` to trade that robustness for the speed.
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
    - {name: track, env: htamp/QuadTrack-v0, promotion_threshold: 0.15, max_episodes: 30000,
       speeds: [3.5, 4.0], rehearsal: 0.9, rehearse_env: htamp/QuadHover-v0, check_every: 300}
motion:
  actor_hidden: [128, 128]
  critic_hidden: [128, 128]
  off_policy: {policy_average: 0.001}
  obs_scale: [1, 1, 1, 0.5, 0.5, 0.5, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2]
  env:
    observation: {integral_limit: 0.03}
    track: {radius: 1.25, thrust_feedforward: true, episode_s: 2.5}
    reward: {precision_weight: 1.0}
