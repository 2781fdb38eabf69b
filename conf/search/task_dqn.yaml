# @package _global_
# Hyperparameter search (Hydra's Optuna sweeper, `pip install -e .[search]`): the task DQN's
# learning rate and exploration schedule, minimising its optimality gap against V*.
#   htamp -m search=task_dqn uncertainty=fixed
defaults:
  - override /hydra/sweeper: optuna

stages: [task]
objective:
  metric: task/dqn/optimality_gap
  direction: minimize

hydra:
  sweeper:
    direction: ${objective.direction}
    study_name: task_dqn
    n_trials: 12
    n_jobs: 2
    sampler:
      seed: ${seed}
    params:
      task.dqn.learning_rate: tag(log, interval(3e-4, 1e-2))
      task.dqn.epsilon_decay_steps: range(20000, 80000, step=20000)
