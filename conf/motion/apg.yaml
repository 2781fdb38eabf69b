# Analytic policy gradients through the differentiable torch simulator (SHAC): the
# actor learns from the gradient of the return over short windows of flight, with a
# learned value for the rest (settings: motion.apg.*, see htamp.config.motion.APGConfig).
defaults:
  - ddpg
  - _self_
algo: apg
