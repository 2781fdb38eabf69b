# Analytic policy gradients through the differentiable torch simulator (SHAC): the
# actor learns from the gradient of the return over short windows of flight, with a
# learned value for the rest (settings: motion.apg.*, see htamp.config.motion.APGConfig).
defaults:
  - ddpg
  - _self_
algo: apg
# The value network (critic_hidden is APG's value): 2 x 64 fits each window's states in
# a third of 2 x 128's time and learns hover as well (docs/experiments/2026-12-24-apg-window-cost.md).
critic_hidden: [64, 64]
# Windows of 16 control steps at half the actor's rate: each costs half a 32-step window
# and the hover stage passes in fewer seconds on every seed tried
# (docs/experiments/2026-12-25-apg-fast-tracking.md).
apg:
  horizon: 16
  actor_lr: 0.005

# Promotion checks fly robots drawn as training draws them (acts where motion.randomize
# draws airframes, e.g. preset=robust): APG passes that check within the hover budget,
# and hands on a policy that holds on every airframe, not only the nominal one
# (docs/experiments/2026-12-25-apg-robust-hover.md).
randomize:
  in_checks: true
