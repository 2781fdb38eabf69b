# @package _global_
# The paper's budgets: 1000 hover and 1100 tracking episodes (figure 4), counted over all
# parallel robots. With 1024 robots that would be about one episode each, so this preset
# flies 16 robots (62 and 69 episodes each) with more updates per step. The default
# curriculum's speed ramp (not in the paper) gets 100 episodes per ramp stage before
# its 1100-episode `track` stage.
preset:
  name: paper
curriculum:
  budgets: {hover: 1000, track_1ms: 100, track_15ms: 100, track_2ms: 100, track_25ms: 100, track_3ms: 100,
            track_35ms: 100, track: 1100}
motion:
  num_envs: 16
