# @package _global_
# The default: budgets that finish `htamp stages=[motion]` in a few minutes on a 2-core
# laptop (docs/motion.md). Episode budgets count episodes over all parallel robots
# (1024 robots each finishing one 5 s episode are 1024 episodes; crashes end episodes
# early, so the first minute of training is mostly short episodes); a stage usually
# stops earlier, at its promotion threshold.
preset:
  name: quick
curriculum:
  budgets: {hover: 80000, track: 30000}
