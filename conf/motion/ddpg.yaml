# The paper's motion learner: DDPG (tanh actor output, linear critic output, MSE, Adam).
# Every number (network widths, learning rates, batch, discount, exploration, reward
# shaping, input scaling, evaluation) is a field of htamp.config.motion.MotionConfig with
# its default and a docstring; override any, e.g. `htamp motion.off_policy.noise=ou
# motion.num_envs=512`. The widths default to the paper's two 64-unit ReLU layers; the
# default curriculum (conf/curriculum/hover_track.yaml) sets the motion settings it was
# measured with, two 128-unit layers among them (`htamp --cfg job` shows what runs).
algo: ddpg
backend: torch        # training physics; evaluation always runs in PyBullet
num_envs: 1024        # robots per batched step
pretrained: null      # a policy file, an MLflow run id or `package` skips training
