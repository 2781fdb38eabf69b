# The paper's motion learner: DDPG, actor and critic of two 64-unit ReLU layers (tanh
# actor output, linear critic output, MSE, Adam). Every other number (learning rates,
# batch, discount, exploration, reward shaping, input scaling, evaluation) is a field of
# htamp.config.motion.MotionConfig with its tuned default and a docstring; override any,
# e.g. `htamp motion.off_policy.noise=ou motion.num_envs=512`.
algo: ddpg
actor_hidden: [64, 64]
critic_hidden: [64, 64]
backend: torch        # training physics; evaluation always runs in PyBullet
num_envs: 1024        # robots per batched step
pretrained: null      # a policy file, an MLflow run id or `package` skips training
