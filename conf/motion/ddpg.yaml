# The paper's motion learner: DDPG, actor and critic of two 64-unit ReLU layers.
algo: ddpg
actor_hidden: [64, 64]
critic_hidden: [64, 64]
backend: torch
num_envs: 256
