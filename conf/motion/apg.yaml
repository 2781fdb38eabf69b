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
