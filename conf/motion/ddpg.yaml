# The paper's motion learner: DDPG (tanh actor output, linear critic output, MSE, Adam).
# Every motion setting (networks, learning rates, batch, discount, exploration, reward
# shaping, input scaling, evaluation) is a field of htamp.config.motion.MotionConfig,
# which holds its default and a docstring; this option adds nothing to them. Override
# any, e.g. `htamp motion.off_policy.noise=ou motion.num_envs=512`; `htamp --cfg job`
# prints what runs.
{}
