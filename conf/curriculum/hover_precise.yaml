# Hover precisely from the policy itself (no mission trim): after the hover stage passes, a
# second hover stage keeps training and hands on its most precise check (metric
# hover_error_m: the final distance to the target, the larger of without and with the 5 g
# payload, on other starts than the reported evaluation's). Evidence:
# docs/experiments/2026-12-16-motion-curriculum.md ("Precise hover").
stages:
  - {name: hover, env: htamp/QuadHover-v0, promotion_threshold: 0.95, max_episodes: 1000}
  - {name: hover_fine, env: htamp/QuadHover-v0, promotion_threshold: 0.01, max_episodes: 20000,
     metric: hover_error_m, check_every: 200}
