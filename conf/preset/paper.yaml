# @package _global_
# The paper's budgets: 1000 hover and 1100 tracking episodes (figure 4), counted over all
# parallel robots. With 1024 robots that would be about one episode each, so this preset
# flies 16 robots (62 and 69 episodes each) with more updates per step.
preset:
  name: paper
curriculum:
  budgets: {hover: 1000, track: 1100}
motion:
  num_envs: 16
